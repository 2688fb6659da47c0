#!/usr/bin/env bash
# The daemon set of calibration/daemons_ros2.toml (the robot adapter with `--driver ros2`) against
# the Cyclone DDS peer playing both iiwa controllers (scripts/ros2/iiwa_peer.py), in a private
# iceoryx2 domain and DDS domain $1; run by check.sh inside a loopback-only network namespace. The
# synthesized person stands still for 30 s (the robot's time to act; the default 10 s lets them walk
# into the arm's way, which the separation monitor answers by holding and aborting, as in simulation).
set -euo pipefail
cd "$(dirname "$0")/../.."
domain="$1"
VENV="${ASSIST_VENV:-.venv}"
tmp=$(mktemp -d)
export ASSIST_IOX2_PREFIX="assist_ros2e2e_$$_" ASSIST_IOX2_ROOT="$tmp/iox2" ASSIST_STATE_DIR="$tmp/state"
ctl=target/release/assistctl
peer=""
cleanup() {
    status=$?
    if [ "$status" != 0 ] && [ -d "$tmp/logs" ]; then
        echo "-- failed ($status): the robot adapter's log"
        tail -n 30 "$tmp"/logs/robot-adapter* || true
    fi
    "$ctl" down --config "$tmp/daemons.toml" > /dev/null 2>&1 || true
    [ -n "$peer" ] && kill "$peer" 2>/dev/null || true
    rm -rf "$tmp"
    rm -f /dev/shm/"$ASSIST_IOX2_PREFIX"* 2>/dev/null || true
}
trap cleanup EXIT
target/release/skeleton-adapter --calibration calibration synthesize \
    --scenario linear_pour_live --hold-s 30 --out "$tmp/kinect.json" > /dev/null
sed -e "s|domain_id = 0|domain_id = $domain|; s|networks = \[\]|networks = [\"127.0.0.1\"]|" \
    calibration/robot/ros2.toml > "$tmp/ros2.toml"
sed -e "s|out/logs|$tmp/logs|; s|out/run|$tmp/run|g; s|out/recordings/kinect.json|$tmp/kinect.json|; s|robot/ros2.toml|$tmp/ros2.toml|" \
    calibration/daemons_ros2.toml > "$tmp/daemons.toml"
"$VENV/bin/python" scripts/ros2/iiwa_peer.py --domain "$domain" --report "$tmp/peer.json" &
peer=$!
"$ctl" up --config "$tmp/daemons.toml"
"$VENV/bin/python" scripts/ros2/check_e2e.py wait --ctl "$ctl" --out "$tmp/seen.json"
"$ctl" status || true
kill -TERM "$peer"
wait "$peer"
peer=""
"$VENV/bin/python" scripts/ros2/check_e2e.py compare --out "$tmp/seen.json" --report "$tmp/peer.json"
"$ctl" down --config "$tmp/daemons.toml"
"$ctl" cleanup > /dev/null
