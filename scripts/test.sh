#!/usr/bin/env bash
# The test command: setup, formatting, lints, every Rust test, and the cross-checks against Pinocchio.
# Everything builds once, in the release profile.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
VENV="${ASSIST_VENV:-.venv}"

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --release --workspace --all-targets -- -D warnings
echo "== cargo test"
if [ ! -d ../shared/data ]; then
    echo "NOTE: ../shared/data is absent: the tests on recorded data (pupil-apriltags reference, chessboard, Kinect excerpt) skip"
fi
cargo test --release --workspace
echo "== Pinocchio cross-check (frame poses, LOCAL_WORLD_ALIGNED Jacobians, gravity torques)"
cargo build --release -p assist-models
"$VENV/bin/python" scripts/pinocchio/check_models.py --dump-bin target/release/assist-models --samples 50 \
    calibration/human_1.75m_75kg_male.urdf:floating \
    calibration/robot/bimanual_iiwa14.urdf \
    calibration/objects/table.urdf calibration/objects/bottle.urdf:floating \
    calibration/objects/glass.urdf:floating calibration/objects/mug.urdf:floating
echo "== Foxglove: the live view and a recording, checked with Python websockets, mcap and the Foxglove schemas"
scripts/foxglove/check.sh
echo "== ROS 2: the robot driver on the wire against Cyclone DDS, in a loopback-only network namespace"
scripts/ros2/check.sh
echo "== the branch belief through the live pipeline (skeleton adapter replay -> solver daemon), each branch decided"
live_md=$(mktemp)
scripts/belief_live.sh "$live_md" > /dev/null
cat "$live_md"
rm -f "$live_md"
echo "== valgrind: the AprilTag wrapper frees everything (a rendered frame, detection and per-tag poses)"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
target/release/marker-detector --calibration calibration record --out "$tmp/rec" --frames 1 > /dev/null
valgrind --quiet --leak-check=full --errors-for-leak-kinds=definite --error-exitcode=9 \
    target/release/marker-detector detect --json --intrinsics 900,900,640,360 --tag-size-m 0.04 \
    --image "$tmp/rec/frame_00000.png" > /dev/null
echo "== all tests passed"
