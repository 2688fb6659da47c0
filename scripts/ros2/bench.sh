#!/usr/bin/env bash
# What the ROS 2 edge adds to a robot command (issue 25's bench): `robot-adapter bench-ros2`
# against the Cyclone DDS controller peer in its `--echo` mode, both in a network namespace with only
# `lo`, DDS domain 80; then the round trips split into their legs with the peer's receipts
# (scripts/ros2/bench_legs.py). Writes docs/bench/ros2.json and ros2.md (or the folder given as $1).
set -euo pipefail
cd "$(dirname "$0")/../.."
out="${1:-docs/bench}"
VENV="$(realpath "${ASSIST_VENV:-.venv}")"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
export CYCLONEDDS_URI="$(cat scripts/ros2/cyclonedds_lo.xml)" VENV out tmp
netns="unshare -n"
[ "$(id -u)" = 0 ] || netns="unshare -rn"
$netns sh -c '
    ip link set lo up
    "$VENV/bin/python" scripts/ros2/iiwa_peer.py --echo --arms left --domain 80 --report "$tmp/peer.json" &
    peer=$!
    target/release/robot-adapter --calibration calibration bench-ros2 --domain 80 --out "$out"
    status=$?
    kill "$peer"; wait "$peer" 2>/dev/null
    exit $status'
python3 scripts/ros2/bench_legs.py "$out" "$tmp/peer.json"
