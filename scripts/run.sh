#!/usr/bin/env bash
# The main job. Until the daemon set lands (issue 9): a summary of the loaded models, the TCC solver
# on the paper's linear pour scenario (coupled, then without the robot's intervention), and the
# paper's evaluation study written to out/results/ (scripts/study.sh regenerates docs/results/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo build --release -p assist-models -p tcc-solver
target/release/assist-models summary --calibration calibration
for flag in "" "--no-intervention"; do
  echo "== tcc-solver solve --scenario linear_pour $flag"
  target/release/tcc-solver --calibration calibration solve --scenario linear_pour $flag | tail -8
done
target/release/tcc-solver --calibration calibration study --samples 10 --seed 7 --out out/results
echo "== the study's report: out/results/study.md"
