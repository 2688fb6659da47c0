#!/usr/bin/env bash
# The documented deployment across two machines (docs/ROS2.md, "Deployment"; issue 25 item 4), on
# one host: two network namespaces, each with its own network stack, joined by a veth link — the
# "Kinect PC" (10.77.$2.1) runs the Azure Kinect ROS driver's stand-in (scripts/ros2/kinect_peer.py,
# Cyclone DDS bound to its end of the link), the "robot PC" (10.77.$2.2) the daemon set, with the
# skeleton adapter's DDS on its end of the link and the arms' controllers (iiwa_peer.py) on its
# loopback, as the robot PC of the deployment has them. The MarkerArrays cross the link as RTPS over
# UDP between two IP stacks, with a LAN's delay on it (netem, 0.5 ms ± 0.2 ms each way, where the
# kernel has it); then scripts/ros2/e2e.sh's end-to-end check (goal → JointTrajectory → JointState →
# done, every Kinect array accounted for). $1: the DDS domain, $2: the link's subnet (0-255).
# Discovery: `multicast` (both sides' default) or `unicast` ($3): the Kinect side with multicast off
# and the robot PC as its one peer (a network without multicast; our side answers the peer it
# learns of). Needs root (named network namespaces).
set -euo pipefail
cd "$(dirname "$0")/../.."
domain="$1" subnet="$2" discovery="${3:-multicast}"
if [ "$(id -u)" != 0 ]; then
    echo "two_hosts.sh: SKIPPED, needs root for its network namespaces (CI runs it as root)"
    [ "${CI:-}" != true ] || exit 1
    exit 0
fi
kpc="tcc_kinect_pc_$$" rpc="tcc_robot_pc_$$"
cleanup() { ip netns del "$kpc" 2> /dev/null || true; ip netns del "$rpc" 2> /dev/null || true; }
trap cleanup EXIT
ip netns add "$kpc"
ip netns add "$rpc"
ip link add veth_k$$ netns "$kpc" type veth peer name veth_r$$ netns "$rpc"
netem=""
for side in "$kpc veth_k$$ 1" "$rpc veth_r$$ 2"; do
    set -- $side
    ip -n "$1" link set lo up
    ip -n "$1" addr add "10.77.$subnet.$3/24" dev "$2"
    ip -n "$1" link set "$2" up
    ip -n "$1" route add 224.0.0.0/4 dev "$2"
    ip netns exec "$1" tc qdisc add dev "$2" root netem delay 0.5ms 0.2ms 2> /dev/null && netem="$netem+" || netem="$netem-"
done
case "$netem" in
    ++) delay="netem 0.5 ms ± 0.2 ms each way" ;;
    --) delay="no netem in this kernel: no added delay" ;;
    *) delay="netem on one side only ($netem)" ;;
esac
kinect_addr="10.77.$subnet.1" robot_addr="10.77.$subnet.2"
case "$discovery" in
    multicast) peers="" allow=true ;;
    unicast) peers="<Peers><Peer address=\"$robot_addr\"/></Peers>" allow=false ;;
    *) echo "two_hosts.sh: discovery must be multicast or unicast, not $discovery"; exit 2 ;;
esac
echo "-- Kinect PC $kinect_addr, robot PC $robot_addr over veth ($delay), discovery $discovery, domain $domain"
export CYCLONEDDS_URI="$(cat scripts/ros2/cyclonedds_lo.xml)" ASSIST_VENV="$(realpath "${ASSIST_VENV:-.venv}")"
export KINECT_PC="ip netns exec $kpc" ROBOT_PC_ADDR="$robot_addr"
export KINECT_CYCLONEDDS_URI="<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"$kinect_addr\"/></Interfaces><AllowMulticast>$allow</AllowMulticast></General><Discovery>$peers</Discovery></Domain></CycloneDDS>"
ip netns exec "$rpc" scripts/ros2/e2e.sh "$domain"
