#!/usr/bin/env bash
# The marker detector on a ROS 2 camera topic (issue 25, item 2): a rendered recording published by
# the Cyclone DDS camera peer (scripts/ros2/camera_peer.py), once as raw bgr8 Images with padded
# rows and once as JPEG CompressedImages, every 10th image half the size; the detector's
# ObjectPoses against the ground truth, its refusals against what was sent. A third run sends a
# CameraInfo whose fx is 5.6 % off camera.yml's: every image refused, no ObjectPoses. DDS domains
# $1 to $1 + 2, a private iceoryx2 domain; run by check.sh inside a loopback-only network namespace.
set -euo pipefail
cd "$(dirname "$0")/../.."
base="$1"
VENV="${ASSIST_VENV:-.venv}"
source scripts/lib/private_domain.sh ros2cam
target/release/marker-detector --calibration calibration record --out "$tmp/rec" --frames 30 > /dev/null
k=0
for mode in bgr8 compressed wrong_k; do
    domain=$((base + k)); k=$((k + 1))
    sed -e "s|domain_id = 0|domain_id = $domain|; s|networks = \[\]|networks = [\"127.0.0.1\"]|" \
        calibration/camera_ros2.toml > "$tmp/camera_ros2.toml"
    args=(--encoding bgr8)
    if [ "$mode" = compressed ]; then
        sed -i 's|image_raw"|image_raw/compressed"|; s|compressed = false|compressed = true|' "$tmp/camera_ros2.toml"
        args=(--compressed)
    fi
    expect=()
    if [ "$mode" = wrong_k ]; then
        args=(--encoding bgr8 --k 950,900,640,360)
        expect=(--expect-refused "fx = 950")
    fi
    "$VENV/bin/python" scripts/ros2/camera_peer.py --domain "$domain" --frames "$tmp/rec" "${args[@]}" \
        --bad-every 10 --report "$tmp/peer.json" &
    peer=$!
    target/release/marker-detector --calibration calibration run --ros2 "$tmp/camera_ros2.toml" \
        --image-rate-hz 0 > "$tmp/detector.log" 2>&1 &
    detector=$!
    pids="$peer $detector"
    sleep 8 # the peer's 5 Hz for a few seconds; nothing raises an event for "enough frames"
    target/release/assistctl echo assist/object_poses --count 5 --seconds 5 > "$tmp/poses.jsonl"
    target/release/assistctl status --json > "$tmp/status.json" || true
    kill -TERM "$peer" "$detector"
    wait "$peer" "$detector" || true
    pids=""
    "$VENV/bin/python" scripts/ros2/check_camera.py --status "$tmp/status.json" --poses "$tmp/poses.jsonl" \
        --truth "$tmp/rec/ground_truth.jsonl" --report "$tmp/peer.json" --bad-every 10 --label "$mode" "${expect[@]}" \
        || { tail -n 20 "$tmp/detector.log"; exit 1; }
done
target/release/assistctl cleanup > /dev/null
