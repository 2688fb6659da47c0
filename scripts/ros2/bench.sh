#!/usr/bin/env bash
# What the ROS 2 edge adds to a robot command (issue 25's bench): `robot-adapter bench-ros2`
# against the Cyclone DDS controller peer in its `--echo` mode, both in a network namespace with only
# `lo`, DDS domain 80. Writes docs/bench/ros2.json and ros2.md (or the folder given as $1).
set -euo pipefail
cd "$(dirname "$0")/../.."
out="${1:-docs/bench}"
VENV="$(realpath "${ASSIST_VENV:-.venv}")"
export CYCLONEDDS_URI="$(cat scripts/ros2/cyclonedds_lo.xml)" VENV out
netns="unshare -n"
[ "$(id -u)" = 0 ] || netns="unshare -rn"
$netns sh -c '
    ip link set lo up
    "$VENV/bin/python" scripts/ros2/iiwa_peer.py --echo --arms left --domain 80 --report /dev/null &
    peer=$!
    target/release/robot-adapter --calibration calibration bench-ros2 --domain 80 --out "$out"
    status=$?
    kill "$peer"; wait "$peer" 2>/dev/null
    exit $status'
