#!/usr/bin/env bash
# The main job. Until the daemon set lands (issue 9), it prints a summary of the loaded models.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo build --release -p assist-models
target/release/assist-models summary --calibration calibration
