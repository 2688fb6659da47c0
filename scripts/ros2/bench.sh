#!/usr/bin/env bash
# What the ROS 2 edge adds to a robot command (issue 25's bench): `robot-adapter bench-ros2`
# against the Cyclone DDS controller peer in its `--echo` mode, both in a network namespace with only
# `lo`, DDS domain 80; then the round trips split into their legs with the peer's receipts
# (scripts/ros2/bench_legs.py). Two system configurations in one run, as ipc-bench measures them:
# `default` (every process SCHED_OTHER) into docs/bench/ros2.{json,md} (or the folder given as $1),
# and, as root, `realtime` into its ros2_realtime/ — the robot PC's: the robot adapter at its
# daemons.toml SCHED_FIFO priority 70, the controller at 50 (ros2_control's realtime thread; here the
# Python peer), and the PM QoS request of 0 µs held (`assistctl hold-cpu-latency`, as the robot PC's
# assist-cpu-latency.service does).
set -euo pipefail
cd "$(dirname "$0")/../.."
out="${1:-docs/bench}"
VENV="$(realpath "${ASSIST_VENV:-.venv}")"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
export CYCLONEDDS_URI="$(cat scripts/ros2/cyclonedds_lo.xml)" VENV tmp
netns="unshare -n"
[ "$(id -u)" = 0 ] || netns="unshare -rn"

# bench DIR OURS PEER HOLD: OURS / PEER prefix our bench and the peer (a `chrt`), HOLD is 1 to hold
# the CPU latency request meanwhile.
bench() {
    mkdir -p "$1"
    out="$1" ours="$2" peer_prio="$3" hold="$4" $netns sh -c '
        ip link set lo up
        holder=""
        if [ "$hold" = 1 ]; then
            target/release/assistctl hold-cpu-latency --us 0 & holder=$!
            sleep 0.5
            kill -0 "$holder" || { echo "ros2 bench: the CPU latency request could not be held"; exit 1; }
        fi
        $peer_prio "$VENV/bin/python" scripts/ros2/iiwa_peer.py --echo --arms left --domain 80 --report "$tmp/peer.json" &
        peer=$!
        $ours target/release/robot-adapter --calibration calibration bench-ros2 --domain 80 --out "$out"
        status=$?
        kill "$peer" $holder; wait "$peer" $holder 2>/dev/null
        exit $status'
    python3 scripts/ros2/bench_legs.py "$1" "$tmp/peer.json"
}

bench "$out" "" "" 0
if [ "$(id -u)" = 0 ]; then
    bench "$out/ros2_realtime" "chrt -f 70" "chrt -f 50" 1
else
    rm -rf "$out/ros2_realtime"
    echo "ros2 bench: SKIPPED the realtime configuration (SCHED_FIFO and the PM QoS request need root)"
fi
