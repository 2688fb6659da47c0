#!/usr/bin/env bash
# The main job. Until the daemon set lands (issue 9): a summary of the loaded models, then the TCC
# solver on the paper's linear pour scenario (coupled, then without the robot's intervention).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo build --release -p assist-models -p tcc-solver
target/release/assist-models summary --calibration calibration
for flag in "" "--no-intervention"; do
  echo "== tcc-solver solve --scenario linear_pour $flag"
  target/release/tcc-solver --calibration calibration solve --scenario linear_pour $flag | tail -8
done
