#!/usr/bin/env bash
# The live part of scripts/bench.sh (issue 20's loop): three 25 s live runs of the daemon set
# (docs/bench/live/: the first in full, all three in runs/), robot planning on the runs' goals beside
# random ones (docs/bench/robot.*), and the CPU of each daemon idle and busy (docs/bench/live/cpu.*).
# Run alone after a change to the loop; scripts/performance.py then regenerates docs/PERFORMANCE.md.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p skeleton-adapter -p robot-adapter -p marker-detector -p tcc-solver -p assistctl
tmp=$(mktemp -d)
echo "bench: three 25 s live runs of the daemon set (docs/bench/live/: the first in full, all three in runs/)"
mkdir -p out/recordings docs/bench/live/runs
target/release/skeleton-adapter --calibration calibration synthesize --scenario linear_pour_live \
    --out out/recordings/kinect.json
target/release/assistctl down > /dev/null 2>&1 || true
trap 'target/release/assistctl down > /dev/null 2>&1; rm -rf "$tmp"' EXIT
for run in 1 2 3; do
  target/release/assistctl up
  # CPU per daemon while the set runs (from /proc, 20 s of the 25 s recorded).
  (sleep 3; python3 scripts/cpu_bench.py busy --assistctl target/release/assistctl --seconds 20 \
      --out "$tmp/busy$run.json") &
  busy=$!
  target/release/assistctl record --out "$tmp/live$run.mcap" --seconds 25
  wait "$busy"
  target/release/assistctl down
  dir=docs/bench/live
  [ "$run" = 1 ] || dir="$tmp/live$run"
  target/release/tcc-solver --calibration calibration live-report --mcap "$tmp/live$run.mcap" --out "$dir" > /dev/null
  cp "$dir/report.json" "docs/bench/live/runs/run$run.json"
done
# The paper's robot experiment from the three runs (docs/results/robot_experiment.*).
python3 scripts/robot_experiment.py --runs docs/bench/live/runs/run1.json docs/bench/live/runs/run2.json \
    docs/bench/live/runs/run3.json --out docs/results
# Robot planning: random goals, and the goals of the three live runs in the worlds they showed.
target/release/robot-adapter --calibration calibration bench --out docs/bench \
    --recording "$tmp/live1.mcap" --recording "$tmp/live2.mcap" --recording "$tmp/live3.mcap"
echo "bench: CPU of each daemon idle (alone, nothing to do) and busy (the live runs)"
python3 scripts/cpu_bench.py idle --bin target/release --calibration calibration --seconds 10 --out "$tmp/idle.json"
python3 scripts/cpu_bench.py table --idle "$tmp/idle.json" --busy "$tmp"/busy?.json \
    --out-json docs/bench/live/cpu.json --out-md docs/bench/live/cpu.md
