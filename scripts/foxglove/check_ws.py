#!/usr/bin/env python3
"""Connects to the live view (`assistctl view`) as a Foxglove client would, with the Python
`websockets` library speaking the server's subprotocol (foxglove.sdk.v1), and checks: the server
advertises the view's channels with schemas; subscribed, it streams a SceneUpdate of the predicted
keyframes and FrameTransforms that decode with the Foxglove protobuf schemas; and the latched
/robot_description and /camera/calibration reach this client although it subscribes long after
they were logged.
Exit 0 when every check passes."""
import argparse
import asyncio
import json
import struct

import websockets
from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

from checks import check, finish

WANTED = {"/tf": FrameTransforms, "/prediction/keyframes": SceneUpdate, "/robot_description": None,
          "/camera/calibration": CameraCalibration}


async def run(url, timeout_s):
    async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"], max_size=None) as ws:
        check(ws.subprotocol == "foxglove.sdk.v1", f"subprotocol {ws.subprotocol}")
        channels = {}
        loop = asyncio.get_running_loop()
        deadline = loop.time() + timeout_s
        while set(WANTED) - {c["topic"] for c in channels.values()} and loop.time() < deadline:
            msg = json.loads(await asyncio.wait_for(ws.recv(), deadline - loop.time()))
            if msg.get("op") == "advertise":
                for c in msg["channels"]:
                    channels[c["id"]] = c
        topics = {c["topic"]: c for c in channels.values()}
        check(set(WANTED) <= set(topics), f"advertised {len(topics)} channels: {sorted(topics)}")
        for t in WANTED:
            if t in topics:
                c = topics[t]
                check(len(c.get("schema", "")) > 0, f"{t}: schema {c.get('schemaName')} ({c.get('encoding')})")
        subs = {i + 1: topics[t] for i, t in enumerate(WANTED) if t in topics}
        await ws.send(json.dumps({"op": "subscribe",
                                  "subscriptions": [{"id": i, "channelId": c["id"]} for i, c in subs.items()]}))
        got = {}
        while len(got) < len(subs) and loop.time() < deadline:
            try:
                frame = await asyncio.wait_for(ws.recv(), deadline - loop.time())
            except (asyncio.TimeoutError, websockets.ConnectionClosed):
                break
            if isinstance(frame, bytes) and frame[0] == 0x01:
                sub, log_time = struct.unpack_from("<IQ", frame, 1)
                topic, payload = subs[sub]["topic"], frame[13:]
                if topic in got:
                    continue
                decoder = WANTED[topic]
                got[topic] = decoder.FromString(payload) if decoder else json.loads(payload)
        tf, scene, urdf = got.get("/tf"), got.get("/prediction/keyframes"), got.get("/robot_description")
        check(tf is not None and len(tf.transforms) > 0,
              f"a FrameTransforms decoded ({len(tf.transforms) if tf else 0} transforms)")
        if tf is not None:
            check(all(t.rotation.w != 0 or t.rotation.z != 0 or t.rotation.x != 0 or t.rotation.y != 0
                      for t in tf.transforms), "every rotation is a quaternion (not all zero)")
        check(scene is not None and len(scene.entities) > 0 and all(e.frame_id == "table" for e in scene.entities),
              f"a SceneUpdate decoded ({len(scene.entities) if scene else 0} keyframe entities in `table`)")
        if scene is not None:
            check(any(len(e.lines) > 0 for e in scene.entities), "the keyframes carry the person's figure")
        check(urdf is not None and "<robot" in urdf.get("data", ""), "the latched /robot_description reached a late subscriber")
        calibration = got.get("/camera/calibration")
        check(calibration is not None and calibration.width > 0 and len(calibration.K) == 9,
              "the latched /camera/calibration reached a late subscriber"
              + (f" ({calibration.width}x{calibration.height}, fx {calibration.K[0]:.1f})" if calibration else ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("url", help="ws://127.0.0.1:PORT")
    ap.add_argument("--timeout-s", type=float, default=20.0)
    a = ap.parse_args()
    asyncio.run(run(a.url, a.timeout_s))
    finish()


if __name__ == "__main__":
    main()
