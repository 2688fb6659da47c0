#!/usr/bin/env bash
# The linear pour solved by a general NLP solver (CasADi + IPOPT) against our TCC solver, for a few
# base-pose samples: `tcc-solver export` (our solve, median of repeated solves) and the CasADi model
# run in one invocation per sample; writes docs/bench/casadi.{json,md}.
# Usage: scripts/casadi.sh [OUT_DIR]   (env: CASADI_SAMPLES="0 1 2 3 4", CASADI_REPEATS=5)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-docs/bench}"
scripts/setup.sh
cargo build --release -q -p tcc-solver
VENV="${ASSIST_VENV:-.venv}"
# shellcheck disable=SC2086
"$VENV/bin/python" scripts/casadi/linear_pour.py --tcc-bin target/release/tcc-solver --calibration calibration \
    --samples ${CASADI_SAMPLES:-0 1 2 3 4} --repeats "${CASADI_REPEATS:-5}" --out "$OUT"
