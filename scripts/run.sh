#!/usr/bin/env bash
# The main job: a summary of the loaded models; the TCC solver on the paper's linear pour scenario
# (coupled, then without the robot's intervention); the daemon set (simulated camera, the skeleton
# adapter on a synthetic Kinect recording of the person, the solver, the robot adapter with its
# simulated robot) for 25 s, recorded to MCAP, with `assistctl status` at the end: the solver
# emits the intervention, the simulated robot moves the glass, the solver predicts with it where
# the robot reports it (the camera sees it there unless the standing bottle hides it, as at the
# current target); the run's report and prediction pictures in out/live/; and the paper's
# evaluation study written to out/results/ (scripts/study.sh regenerates docs/results/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo build --release -p assist-models -p tcc-solver -p assistctl -p marker-detector -p skeleton-adapter -p robot-adapter
target/release/assist-models summary --calibration calibration
for flag in "" "--no-intervention"; do
  echo "== tcc-solver solve --scenario linear_pour $flag"
  target/release/tcc-solver --calibration calibration solve --scenario linear_pour $flag | tail -8
done

echo "== the Kinect recording (synthetic: the person stands still for 10 s, then pours): out/recordings/kinect.json"
mkdir -p out/recordings out/live
target/release/skeleton-adapter --calibration calibration synthesize \
    --scenario linear_pour_live --out out/recordings/kinect.json
echo "== the daemon set (calibration/daemons.toml) for 25 s, every topic recorded to out/live/run.mcap"
target/release/assistctl down > /dev/null 2>&1 || true
trap 'target/release/assistctl down' EXIT
target/release/assistctl up
target/release/assistctl record --out out/live/run.mcap --seconds 25
target/release/assistctl status || echo "assistctl status: exit $? (1 degraded, 2 not answering, 3 not running)"
target/release/assistctl down
trap - EXIT
echo "== the live run's report (out/live/report.md, pictures of the predictions)"
target/release/tcc-solver --calibration calibration live-report --mcap out/live/run.mcap --out out/live

target/release/tcc-solver --calibration calibration study --samples 10 --seed 7 --out out/results
target/release/tcc-solver --calibration calibration belief --out out/results/belief
echo "== the live run: out/live/report.md; the study: out/results/study.md; the branch belief: out/results/belief/belief.md; daemon logs: out/logs/"
