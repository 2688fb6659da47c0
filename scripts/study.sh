#!/usr/bin/env bash
# Regenerates docs/results/ (the paper's evaluation: four-method study, personalised predictions,
# divergent tree; tables, plots, pictures) with the full 10-sample study.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo build --release -p tcc-solver
target/release/tcc-solver --calibration calibration study --samples 10 --seed 7 --out docs/results
