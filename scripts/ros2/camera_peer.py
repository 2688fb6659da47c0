"""Plays a ROS 2 camera driver with Eclipse Cyclone DDS: the PNG frames of a recording (as
`marker-detector record` writes them) published in a loop at --fps (default 5: the Python binding's serialisation of a raw
1280 × 720 image takes ~0.12 s) as sensor_msgs/Image
(--encoding mono8, bgr8 or rgba8, rows padded to a multiple of 64 bytes as some drivers do) on
/camera/image_raw, or as sensor_msgs/CompressedImage (JPEG, --compressed) on
/camera/image_raw/compressed, each stamped with the time it is sent, and sensor_msgs/CameraInfo on
/camera/camera_info. --bad-every K: every K-th image is half the size (the detector must refuse
it). Waits for a subscriber. On SIGTERM writes --report (JSON): images sent, the bad ones."""

import argparse
import io
import json
import signal
import sys
import time
from pathlib import Path

from PIL import Image as PilImage

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_types as rt  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402


def raw(img, encoding):
    mode, bpp = {"mono8": ("L", 1), "bgr8": ("RGB", 3), "rgba8": ("RGBA", 4)}[encoding]
    img = img.convert(mode)
    if encoding == "bgr8":
        img = PilImage.merge("RGB", img.split()[::-1])
    px = img.tobytes()
    w, h = img.size
    row = w * bpp
    step = (row + 63) // 64 * 64
    data = b"".join(px[r * row:(r + 1) * row] + b"\0" * (step - row) for r in range(h))
    return rt.Image(height=h, width=w, encoding=encoding, step=step, data=data)


def jpeg(img):
    buf = io.BytesIO()
    img.save(buf, format="JPEG", quality=95)
    return rt.CompressedImage(format="jpeg", data=buf.getvalue())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--frames", type=Path, required=True, help="folder of frame_*.png")
    ap.add_argument("--encoding", default="bgr8", choices=["mono8", "bgr8", "rgba8"])
    ap.add_argument("--compressed", action="store_true")
    # Cyclone DDS's Python binding takes ~0.12 s to serialise a 1280 × 720 bgr8 Image.
    ap.add_argument("--fps", type=float, default=5.0)
    ap.add_argument("--k", default="900,900,640,360", help="fx,fy,cx,cy for CameraInfo")
    ap.add_argument("--bad-every", type=int, default=0)
    ap.add_argument("--report", type=Path, required=True)
    a = ap.parse_args()
    images = [PilImage.open(p) for p in sorted(a.frames.glob("frame_*.png"))]
    encode = jpeg if a.compressed else (lambda im: raw(im, a.encoding))
    msgs = [encode(im) for im in images]
    small = encode(images[0].resize((images[0].width // 2, images[0].height // 2)))
    dp = DomainParticipant(a.domain)
    qos = rt.QOS_SYSTEM_DEFAULT
    topic = "rt/camera/image_raw" + ("/compressed" if a.compressed else "")
    kind = rt.CompressedImage if a.compressed else rt.Image
    writer = DataWriter(dp, Topic(dp, topic, kind, qos=qos), qos=qos)
    info_writer = DataWriter(dp, Topic(dp, "rt/camera/camera_info", rt.CameraInfo, qos=qos), qos=qos)
    fx, fy, cx, cy = (float(x) for x in a.k.split(","))
    info = rt.CameraInfo(height=images[0].height, width=images[0].width, distortion_model="plumb_bob", d=[0.0] * 5,
                         k=[fx, 0, cx, 0, fy, cy, 0, 0, 1], r=[1.0, 0, 0, 0, 1, 0, 0, 0, 1],
                         p=[fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0])
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    while not stop and not writer.get_matched_subscriptions():
        time.sleep(0.05)
    print(f"camera peer: domain {a.domain}, {len(msgs)} frames on /{topic[3:]}", flush=True)
    sent = bad = 0
    next_t = time.monotonic()
    while not stop:
        m = msgs[sent % len(msgs)]
        sent += 1
        if a.bad_every and sent % a.bad_every == 0:
            m, bad = small, bad + 1
        stamp = rt.now_time()
        m.header = rt.Header(stamp=stamp, frame_id="camera_optical_frame")
        info.header = m.header
        writer.write(m)
        info_writer.write(info)
        next_t += 1.0 / a.fps
        time.sleep(max(0.0, next_t - time.monotonic()))
    a.report.write_text(json.dumps({"sent": sent, "bad": bad}))
    print(f"camera peer: {sent} images sent ({bad} bad)", flush=True)


if __name__ == "__main__":
    main()
