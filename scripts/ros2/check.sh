#!/usr/bin/env bash
# The ROS 2 edges on the wire against Eclipse Cyclone DDS (issue 25): the robot driver and the
# Kinect input (Rust wire tests), the camera input (camera.sh), the daemon set end to end
# (e2e.sh); every test in its own DDS
# domain, all inside a network namespace with only `lo` (discovery cannot leave the machine; the
# recipe of ../shared/reference/ros2-dds-interop.md); then the end-to-end run across two network
# namespaces joined by a veth link, the Kinect PC and the robot PC (two_hosts.sh, root only). Needs root (or unprivileged user namespaces:
# `unshare -rn`), the release test binaries and the venv of scripts/setup.sh.
set -euo pipefail
cd "$(dirname "$0")/../.."
export ASSIST_VENV="$(realpath "${ASSIST_VENV:-.venv}")"
export CYCLONEDDS_URI="$(cat scripts/ros2/cyclonedds_lo.xml)"
netns="unshare -n"
[ "$(id -u)" = 0 ] || netns="unshare -rn"
echo "-- the driver against the Cyclone DDS controllers (domains 61-64), the body tracking input (65)"
$netns sh -c 'ip link set lo up && cargo test --release -p assist-ros2 --test wire --test kinect_wire -- --ignored --test-threads 2'
echo "-- the marker detector on a ROS 2 camera topic: raw, compressed, a CameraInfo of another camera (domains 71-73)"
$netns sh -c 'ip link set lo up && scripts/ros2/camera.sh 71'
echo "-- the daemon set with the ROS 2 robot edge, end to end (domain 70)"
$netns sh -c 'ip link set lo up && scripts/ros2/e2e.sh 70'
echo "-- two machines: the Kinect PC and the robot PC as two network stacks on a veth link (domains 74, 75)"
scripts/ros2/two_hosts.sh 74 74 multicast
scripts/ros2/two_hosts.sh 75 75 unicast
