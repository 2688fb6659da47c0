#!/usr/bin/env bash
# The Foxglove view checked by independent clients (issue 24), on the daemon set of
# calibration/daemons.toml in a private iceoryx2 domain and folder:
#  1. `assistctl view --port 0 --out run.mcap` for 20 s; meanwhile check_ws.py connects with Python
#     `websockets` (subprotocol foxglove.sdk.v1), decodes a SceneUpdate and FrameTransforms and
#     gets the latched /robot_description as a late subscriber;
#  2. check_mcap.py reads run.mcap with the Python `mcap` library and the Foxglove schemas: schemas,
#     zstd chunks, attachments, metadata, JSON messages against their schemas, one transform tree,
#     the right hand at the bottle's grasp in the predicted pour keyframe;
#  3. `assistctl record` killed with SIGKILL after 6 s: the file reads as a stream up to its torn
#     end, and its newest message is at most 1 s older than the kill.
# Needs the release binaries and the venv of scripts/setup.sh. Leaves nothing behind.
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV="${ASSIST_VENV:-.venv}"
source scripts/lib/private_domain.sh fgcheck
ctl=target/release/assistctl
on_exit() { "$ctl" down --config "$tmp/daemons.toml" > /dev/null 2>&1; }
target/release/skeleton-adapter --calibration calibration synthesize \
    --scenario linear_pour_live --out "$tmp/kinect.json" > /dev/null
sed -e "s|out/logs|$tmp/logs|; s|out/run|$tmp/run|g; s|out/recordings/kinect.json|$tmp/kinect.json|" \
    calibration/daemons.toml > "$tmp/daemons.toml"
"$ctl" up --config "$tmp/daemons.toml"

echo "-- the live view, with a Python websockets client"
"$ctl" view --port 0 --out "$tmp/run.mcap" --seconds 20 --config "$tmp/daemons.toml" > "$tmp/view.out" &
view=$!
pids="$view"
for _ in $(seq 100); do grep -q "ws://" "$tmp/view.out" && break; sleep 0.1; done
url=$(grep -o "ws://127.0.0.1:[0-9]*" "$tmp/view.out")
sleep 3 # the one-shot topics were logged at the start: this client subscribes late
"$VENV/bin/python" scripts/foxglove/check_ws.py "$url"
wait "$view"
pids=""
cat "$tmp/view.out"

echo "-- the recording, with the Python mcap library"
"$VENV/bin/python" scripts/foxglove/check_mcap.py "$tmp/run.mcap" \
    --grasp pour:human/r_power_grasp:bottle/bottle_grasp

echo "-- a recorder killed with SIGKILL"
"$ctl" record --out "$tmp/killed.mcap" --config "$tmp/daemons.toml" > /dev/null &
recorder=$!
pids="$recorder"
sleep 6
killed_at=$(date +%s%N)
kill -9 "$recorder"
wait "$recorder" 2>/dev/null || true
pids=""
"$VENV/bin/python" scripts/foxglove/check_mcap.py "$tmp/killed.mcap" --killed-at "$killed_at" --max-loss-s 1.0
"$ctl" down --config "$tmp/daemons.toml"
"$ctl" cleanup > /dev/null
