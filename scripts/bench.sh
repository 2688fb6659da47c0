#!/usr/bin/env bash
# Regenerates the benchmark reports under docs/bench/: model kinematics (against Pinocchio's C++ and
# Python APIs) and the
# TCC solver (paper scenarios, scaling, sparse against dense; the chains' work counted by cachegrind), the IPC latency per message type,
# retargeting, robot planning, marker detection (against pupil-apriltags), the linear pour in CasADi/IPOPT against ours, and
# a 25 s live run of the daemon set (end-to-end latency); then docs/PERFORMANCE.md from all of them.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
VENV="${ASSIST_VENV:-.venv}"
cargo build --release -p assist-models -p tcc-solver -p ipc-bench -p skeleton-adapter -p robot-adapter -p marker-detector -p assistctl
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
scripts/pinocchio/build_cpp.sh "$tmp/bench_pin_cpp"
"$VENV/bin/python" scripts/pinocchio/bench_pin.py calibration/human_1.75m_75kg_male.urdf "$tmp/pin.json"
target/release/assist-models bench --urdf calibration/human_1.75m_75kg_male.urdf --pinocchio-json "$tmp/pin.json" \
    --pinocchio-cpp-bin "$tmp/bench_pin_cpp" --out-dir docs/bench
target/release/tcc-solver --calibration calibration bench --out docs/bench
# The same chains counted under cachegrind (instructions and simulated L2 misses per keyframe).
python3 scripts/solver_work.py target/release/tcc-solver docs/bench
target/release/ipc-bench run --out docs/bench --runs 3
# Marker detection on a rendered recording (the motion of marker-detector's bench::BENCH_MOTION),
# timed by us and by pupil-apriltags on the same frames.
frames="$tmp/marker-frames"
target/release/marker-detector --calibration calibration record --frames 60 --move "glass:-0.05,0.05,25@0.5+1" \
    --out "$frames" > /dev/null
"$VENV/bin/python" scripts/pupil/bench_pupil.py "$frames" "$tmp/pupil.json"
target/release/marker-detector --calibration calibration bench --out docs/bench --images "$frames" --pupil-json "$tmp/pupil.json"
kinect=../shared/data/kinect/guenterg_excerpt90_offline_processor_format.json
if [ -f "$kinect" ]; then
  target/release/skeleton-adapter --calibration calibration retarget --input "$kinect" --bench-out docs/bench --repeats 5 > /dev/null
else
  echo "bench: SKIPPED the retargeting bench: $kinect is absent"
fi
scripts/casadi.sh docs/bench
scripts/bench_live.sh
python3 scripts/performance.py
