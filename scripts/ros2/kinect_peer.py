"""Plays the Azure Kinect ROS driver (k4a_ros_device_node with body tracking) with Eclipse Cyclone
DDS: each frame of an offline_processor JSON recording becomes one visualization_msgs/MarkerArray
on /body_tracking_data, as the driver's `getBodyMarker` writes it: per body 32 SPHERE markers,
id = body_id * 100 + joint, position in metres (the file's mm / 1000), the joint's orientation
(the file's [w, x, y, z]), scale 0.05, frame depth_camera_link, the capture time as stamp,
lifetime 0.25 s. Frames go out at the recording's timestamps (--loop: again from the start;
else it waits for SIGTERM).
--bad-every K: every K-th array loses its body's last joint (31 markers: the adapter must refuse
it). Waits for a subscriber before the first frame. On SIGTERM it writes --report (JSON): arrays
sent, the bad ones, the body ids."""

import argparse
import json
import signal
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_types as rt  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402


def markers(frame, stamp):
    out = []
    for body in frame.get("bodies", []):
        bid = int(body["body_id"])
        orients = body.get("joint_orientations") or [[1.0, 0.0, 0.0, 0.0]] * 32
        for j, (p, q) in enumerate(zip(body["joint_positions"], orients)):
            m = rt.Marker(header=rt.Header(stamp=stamp, frame_id="depth_camera_link"), id=bid * 100 + j, type=2, action=0)
            m.pose = rt.Pose(position=rt.Point(x=p[0] * 1e-3, y=p[1] * 1e-3, z=p[2] * 1e-3),
                             orientation=rt.Quaternion(w=q[0], x=q[1], y=q[2], z=q[3]))
            m.scale = rt.Vector3(x=0.05, y=0.05, z=0.05)
            m.color = rt.ColorRGBA(r=0.2, g=0.6, b=1.0, a=1.0)
            m.lifetime = rt.Duration(sec=0, nanosec=250_000_000)
            out.append(m)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--recording", type=Path, required=True)
    ap.add_argument("--topic", default="/body_tracking_data")
    ap.add_argument("--loop", action="store_true")
    ap.add_argument("--bad-every", type=int, default=0)
    ap.add_argument("--report", type=Path, required=True)
    a = ap.parse_args()
    frames = json.loads(a.recording.read_text())["frames"]
    dp = DomainParticipant(a.domain)
    qos = rt.QOS_SYSTEM_DEFAULT
    writer = DataWriter(dp, Topic(dp, "rt" + a.topic, rt.MarkerArray, qos=qos), qos=qos)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    while not stop and not writer.get_matched_subscriptions():
        time.sleep(0.05)
    sent = bad = 0
    ids = set()
    print(f"kinect peer: domain {a.domain}, {len(frames)} frames on {a.topic}", flush=True)
    while not stop:
        t0, start = frames[0]["timestamp_usec"], time.monotonic()
        for f in frames:
            due = start + (f["timestamp_usec"] - t0) * 1e-6
            while not stop and time.monotonic() < due:
                time.sleep(min(0.005, max(0.0, due - time.monotonic())))
            if stop:
                break
            ms = markers(f, rt.now_time())
            sent += 1
            if a.bad_every and sent % a.bad_every == 0 and ms:
                ms = ms[:31]
                bad += 1
            ids.update(m.id // 100 for m in ms)
            writer.write(rt.MarkerArray(markers=ms))
        if not a.loop:
            break
    while not stop:
        time.sleep(0.05)
    a.report.write_text(json.dumps({"sent": sent, "bad": bad, "body_ids": sorted(ids)}))
    print(f"kinect peer: {sent} arrays sent ({bad} bad)", flush=True)


if __name__ == "__main__":
    main()
