#!/usr/bin/env bash
# Regenerates docs/results/ (the paper's evaluation: four-method study, personalised predictions,
# divergent tree; tables, plots, pictures) with the paper's 10 samples, and the same study over 50
# samples into docs/results/samples50/ (its paired statistics in study_paired.csv, study.md), and
# the branch belief's evaluation (issue 26) into docs/results/belief/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo build --release -p tcc-solver
target/release/tcc-solver --calibration calibration study --samples 10 --seed 7 --out docs/results
target/release/tcc-solver --calibration calibration study --samples 50 --seed 7 --out docs/results/samples50
target/release/tcc-solver --calibration calibration belief --out docs/results/belief
target/release/tcc-solver --calibration calibration belief --rate-hz 10 --out docs/results/belief/rate10
# The across-runs evaluation for a person who always takes the first branch.
target/release/tcc-solver --calibration calibration belief --share 1.0 --out docs/results/belief/share1
