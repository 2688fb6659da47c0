#!/usr/bin/env bash
# The main job: a summary of the loaded models; the TCC solver on the paper's linear pour scenario
# (coupled, then without the robot's intervention); the daemon set on recordings made here (a
# rendered camera recording of the pour scene and a synthetic Kinect recording of the person) for
# 20 s, with `assistctl status` at the end; and the paper's evaluation study written to out/results/
# (scripts/study.sh regenerates docs/results/). Issue 9 (the full replay with the robot's
# intervention fed back, faults, MCAP) is open: see the README.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo build --release -p assist-models -p tcc-solver -p assistctl -p marker-detector -p skeleton-adapter -p robot-adapter
target/release/assist-models summary --calibration calibration
for flag in "" "--no-intervention"; do
  echo "== tcc-solver solve --scenario linear_pour $flag"
  target/release/tcc-solver --calibration calibration solve --scenario linear_pour $flag | tail -8
done

echo "== recordings (out/recordings): the camera (rendered) and the Kinect (synthetic)"
mkdir -p out/recordings
[ -d out/recordings/camera ] || target/release/marker-detector --calibration calibration record \
    --scenario linear_pour --frames 60 --fps 30 --out out/recordings/camera
[ -f out/recordings/kinect.json ] || target/release/skeleton-adapter --calibration calibration synthesize \
    --scenario linear_pour --out out/recordings/kinect.json
echo "== the daemon set (calibration/daemons.toml) for 20 s"
target/release/assistctl down > /dev/null 2>&1 || true
trap 'target/release/assistctl down' EXIT
target/release/assistctl up
sleep 20
target/release/assistctl status
target/release/assistctl down
trap - EXIT

target/release/tcc-solver --calibration calibration study --samples 10 --seed 7 --out out/results
echo "== the study's report: out/results/study.md; daemon logs: out/logs/"
