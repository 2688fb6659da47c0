#!/usr/bin/env bash
# The daemon set of calibration/daemons_ros2.toml (the skeleton adapter with `--ros2`, the robot
# adapter with `--driver ros2`) against Cyclone DDS peers playing the Azure Kinect ROS driver
# (scripts/ros2/kinect_peer.py) and both iiwa controllers (scripts/ros2/iiwa_peer.py), in a private
# iceoryx2 domain and DDS domain $1; run by check.sh inside a loopback-only network namespace. The
# synthesized person stands still for 30 s (the robot's time to act; the default 10 s lets them walk
# into the arm's way, which the separation monitor answers by holding and aborting, as in simulation).
# The watchdog's deadline is 300 ms here, not 200: the two Python DDS peers share the 2 cores with
# the daemons, and a posture 205 ms old was seen to abort a motion (1 run in 4). For the same reason
# the driver's feedback timeout is 300 ms here, not 100: the iiwa peer's JointState was seen 110 ms
# apart once (in one of four runs on 2026-12-24), which faults the controller and aborts the motion, as it
# should on a real arm (the wire tests check that fault with the real 100 ms).
# Two machines (scripts/ros2/two_hosts.sh): KINECT_PC prefixes the Kinect peer's command (an
# `ip netns exec` of the Kinect PC's network stack), KINECT_CYCLONEDDS_URI is that peer's Cyclone
# DDS configuration, ROBOT_PC_ADDR the address the skeleton adapter's DDS uses (its `networks`);
# by default all three keep everything on this machine's loopback.
set -euo pipefail
cd "$(dirname "$0")/../.."
domain="$1"
VENV="${ASSIST_VENV:-.venv}"
source scripts/lib/private_domain.sh ros2e2e
ctl=target/release/assistctl
on_exit() {
    if [ "$1" != 0 ] && [ -d "$tmp/logs" ]; then
        echo "-- failed ($1): the robot adapter's log"
        tail -n 30 "$tmp"/logs/robot-adapter* "$tmp"/logs/skeleton-adapter* || true
    fi
    "$ctl" down --config "$tmp/daemons.toml" > /dev/null 2>&1
}
target/release/skeleton-adapter --calibration calibration synthesize \
    --scenario linear_pour_live --hold-s 30 --out "$tmp/kinect.json" > /dev/null
sed -e "s|domain_id = 0|domain_id = $domain|; s|networks = \[\]|networks = [\"127.0.0.1\"]|" \
    calibration/robot/ros2.toml > "$tmp/ros2.toml"
sed -e "s|domain_id = 0|domain_id = $domain|; s|networks = \[\]|networks = [\"${ROBOT_PC_ADDR:-127.0.0.1}\"]|" \
    calibration/kinect_ros2.toml > "$tmp/kinect_ros2.toml"
sed -i "s|feedback_timeout_s = 0.1|feedback_timeout_s = 0.3|" "$tmp/ros2.toml"
grep -q "feedback_timeout_s = 0.3" "$tmp/ros2.toml"
sed -e "s|out/logs|$tmp/logs|; s|out/run|$tmp/run|g; s|out/recordings/kinect.json|$tmp/kinect.json|; s|robot/ros2.toml|$tmp/ros2.toml|; s|\"kinect_ros2.toml\"|\"$tmp/kinect_ros2.toml\"|; s|\"run\", \"--driver\"|\"run\", \"--deadline-ms\", \"300\", \"--driver\"|" \
    calibration/daemons_ros2.toml > "$tmp/daemons.toml"
"$VENV/bin/python" scripts/ros2/iiwa_peer.py --domain "$domain" --report "$tmp/peer.json" &
peer=$!
pids="$peer"
# The Kinect ROS driver: the recording as MarkerArrays, every 50th one malformed (31 joints).
CYCLONEDDS_URI="${KINECT_CYCLONEDDS_URI:-${CYCLONEDDS_URI:-}}" ${KINECT_PC:-} "$VENV/bin/python" \
    scripts/ros2/kinect_peer.py --domain "$domain" --recording "$tmp/kinect.json" --loop \
    --bad-every 50 --report "$tmp/kinect_peer.json" &
kinect=$!
pids="$pids $kinect"
"$ctl" up --config "$tmp/daemons.toml"
# The loop's state out to ROS 2 while the goal is valid and the arm moves, read by a Cyclone DDS
# listener (RViz's place): at least one PoseArray carries the goal.
sed -e "s|domain_id = 0|domain_id = $domain|; s|networks = \[\]|networks = [\"127.0.0.1\"]|" \
    calibration/ros2_out.toml > "$tmp/ros2_out.toml"
"$VENV/bin/python" scripts/ros2/listener.py --domain "$domain" --seconds 20 --min-poses 1 > "$tmp/listener.log" 2>&1 &
listener=$!
pids="$pids $listener"
"$ctl" ros2-out --ros2-config "$tmp/ros2_out.toml" --seconds 18 --scenario linear_pour_live \
    --config "$tmp/daemons.toml" > "$tmp/ros2_out.log" 2>&1 &
ros2_out=$!
pids="$pids $ros2_out"
waited=0
"$VENV/bin/python" scripts/ros2/check_e2e.py wait --ctl "$ctl" --out "$tmp/seen.json" || waited=$?
wait "$ros2_out" || waited=$?
wait "$listener" || waited=$?
pids="$peer $kinect"
cat "$tmp/ros2_out.log" "$tmp/listener.log"
"$ctl" status || true
kill -TERM "$peer" "$kinect"
wait "$peer" "$kinect"
pids=""
if [ "$waited" != 0 ]; then
    "$VENV/bin/python" -c 'import json, sys
for arm, s in json.load(open(sys.argv[1])).items():
    for t in s["trajectories"] + s["gripper_trajectories"]:
        if t["rejected"]: print(arm, "controller rejected:", t["rejected"])' "$tmp/peer.json"
    exit "$waited"
fi
"$VENV/bin/python" scripts/ros2/check_e2e.py compare --out "$tmp/seen.json" --report "$tmp/peer.json" \
    --kinect-report "$tmp/kinect_peer.json"
"$ctl" down --config "$tmp/daemons.toml"
"$ctl" cleanup > /dev/null
