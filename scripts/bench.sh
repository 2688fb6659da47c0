#!/usr/bin/env bash
# Regenerates the benchmark reports under docs/bench/: model kinematics (against Pinocchio) and the
# TCC solver (paper scenarios, scaling, sparse against dense), the IPC latency per message type,
# retargeting, robot planning and marker detection.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
VENV="${ASSIST_VENV:-.venv}"
cargo build --release -p assist-models -p tcc-solver -p ipc-bench -p skeleton-adapter -p robot-adapter -p marker-detector
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
"$VENV/bin/python" scripts/pinocchio/bench_pin.py calibration/human_1.75m_75kg_male.urdf "$tmp/pin.json"
target/release/assist-models bench --urdf calibration/human_1.75m_75kg_male.urdf --pinocchio-json "$tmp/pin.json" --out-dir docs/bench
target/release/tcc-solver --calibration calibration bench --out docs/bench
target/release/ipc-bench run --out docs/bench
target/release/robot-adapter --calibration calibration bench --out docs/bench
target/release/marker-detector --calibration calibration bench --out docs/bench
kinect=../shared/data/kinect/guenterg_excerpt90_offline_processor_format.json
if [ -f "$kinect" ]; then
  target/release/skeleton-adapter --calibration calibration retarget --input "$kinect" --bench-out docs/bench > /dev/null
else
  echo "bench: SKIPPED the retargeting bench: $kinect is absent"
fi
