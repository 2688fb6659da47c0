#!/usr/bin/env python3
"""Reads a recording of `assistctl record` / `view --out` with the Python `mcap` library and the
Foxglove protobuf schemas (an implementation independent of ours) and checks what a viewer relies
on: every channel has a schema and the chunks are compressed; the attachments (URDFs, scenario) and
the metadata (commit) are there; the last camera image decodes to the calibrated size and
pupil-apriltags finds the annotated tags at the annotated corners; each JSON message validates against its channel's JSON schema;
the protobuf messages decode; the transforms on /tf form one tree rooted at `table`; and, with
--grasp, in a converged prediction the person's hand frame is at the object's grasp frame (on
its axis, within the grasp's 2 cm along it, to the rows' tolerances).

With --killed-at (a recording whose recorder got SIGKILL at that time, ns since the Unix epoch), the
file is read as a stream up to its torn end and the newest message must be at most --max-loss-s
older than the kill.
Exit 0 when every check passes; each failure is printed."""
import argparse
import json

import io
import os

import jsonschema
import numpy as np
import pupil_apriltags
from PIL import Image
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap.records import Message
from mcap_protobuf.decoder import DecoderFactory
from mcap.decoder import DecoderFactory as McapDecoderFactory

from checks import FAILURES, check, finish


class JsonDecoderFactory(McapDecoderFactory):
    def decoder_for(self, message_encoding, schema):
        return json.loads if message_encoding == "json" else None


def quat_matrix(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def transform(t):
    m = np.eye(4)
    r, v = t.rotation, t.translation
    m[:3, :3] = quat_matrix((r.x, r.y, r.z, r.w))
    m[:3, 3] = (v.x, v.y, v.z)
    return m


def in_table(frame, parents):
    """The pose of `frame` in `table` by composing parent links (None on a cycle or a gap)."""
    m, seen = np.eye(4), set()
    while frame != "table":
        if frame in seen or frame not in parents:
            return None
        seen.add(frame)
        parent, t = parents[frame]
        m = transform(t) @ m
        frame = parent
    return m


def check_tree(tf_messages):
    parent_of, conflicts = {}, set()
    for msg in tf_messages:
        for t in msg.transforms:
            p = parent_of.setdefault(t.child_frame_id, t.parent_frame_id)
            if p != t.parent_frame_id:
                conflicts.add(t.child_frame_id)
    check(len(parent_of) > 0, f"/tf and /camera/tf name {len(parent_of)} frames")
    check(not conflicts, f"every frame keeps one parent (changed: {sorted(conflicts)[:5]})")
    unrooted = []
    for frame in parent_of:
        f, seen = frame, set()
        while f != "table" and f in parent_of and f not in seen:
            seen.add(f)
            f = parent_of[f]
        if f != "table":
            unrooted.append(frame)
    check(not unrooted, f"every frame reaches `table` (not: {unrooted[:5]})")
    roots = {p for p in parent_of.values() if p not in parent_of}
    check(roots == {"table"}, f"one tree: the only root is `table` (roots {sorted(roots)})")
    bodies = {f.split("/")[0] for f in parent_of}
    check({"human", "robot", "camera"} <= bodies, f"the person, the robot, the objects and the camera are in it ({sorted(bodies)})")


def check_grasp(spec, predictions, prediction_tf):
    keyframe, hand, grasp = spec.split(":")
    converged = [m for m in predictions if m[1].get("max_error_ratio", 2.0) <= 1.0]
    check(bool(converged), f"a converged prediction (of {len(predictions)})")
    if not converged:
        return
    # The view draws the newest prediction at most at 10 Hz: the newest converged one drawn.
    drawn = [prediction_tf[t] for t, _ in converged if t in prediction_tf]
    check(bool(drawn), f"{len(drawn)} of the converged predictions have their keyframes' frames on /prediction/tf")
    if not drawn:
        return
    tf = drawn[-1]
    parents = {t.child_frame_id: (t.parent_frame_id, t) for t in tf.transforms}
    a = in_table(f"keyframe/{keyframe}/{hand}", parents)
    b = in_table(f"keyframe/{keyframe}/{grasp}", parents)
    check(a is not None and b is not None, f"keyframe {keyframe}: frames {hand} and {grasp} reach table")
    if a is not None and b is not None:
        # The grasp task (shared/scenario/src/tasks/objects.rs): the hand's grasp frame on the
        # object's axis, sliding at most 2 cm along it; each row met to 1 mm. In a keyframe whose
        # parent holds the object in the same hand (the pour after the pick), Algorithm 1 replaces
        # the task by "constant from its parent", met to 1 mm too: per axis at most one tolerance
        # more than the parent's (across: 2 mm per axis, along: 2 cm + 2 mm).
        d = b[:3, :3].T @ (a[:3, 3] - b[:3, 3])
        across, along = float(np.hypot(d[0], d[1])), float(abs(d[2]))
        check(across <= 0.002 * np.sqrt(2) and along <= 0.022,
              f"keyframe {keyframe}: {hand} is {1000 * across:.2f} mm off the axis of {grasp} (at most 2.8) "
              f"and {100 * along:.2f} cm along it (at most 2 + 0.2), {100 * float(np.linalg.norm(d)):.2f} cm apart")


def check_camera(images, tags, calibrations):
    """The last shared frame: a JPEG of the calibrated size whose tags, found again by
    pupil-apriltags in the decoded image, match the annotated corners."""
    check(bool(images), f"{len(images)} camera images")
    if not images:
        return
    log_time, image = images[-1]
    check(image.format == "jpeg" and image.frame_id == "camera", f"image format {image.format}, frame {image.frame_id}")
    pixels = np.asarray(Image.open(io.BytesIO(image.data)).convert("L"))
    # The calibration is latched: logged once, at the start.
    calibration = next(iter(calibrations.values()), None)
    check(calibration is not None and pixels.shape == (calibration.height, calibration.width),
          f"the JPEG decodes to {pixels.shape[1]}x{pixels.shape[0]} px, the calibration's size")
    annotated = tags.get(log_time)
    check(annotated is not None and len(annotated.points) > 0,
          f"{len(annotated.points) if annotated else 0} tags annotated on the last image")
    if not annotated:
        return
    found = pupil_apriltags.Detector(families="tag36h11").detect(pixels)
    ours = {int(t.text): p for t, p in zip(annotated.texts, annotated.points)}
    worst = 0.0
    for d in found:
        if d.tag_id in ours:
            mine = np.array([[q.x, q.y] for q in ours[d.tag_id].points])
            worst = max(worst, float(np.abs(mine - d.corners).max()))
    matched = sum(d.tag_id in ours for d in found)
    check(matched == len(ours) and worst <= 2.0,
          f"pupil-apriltags finds {matched} of the {len(ours)} annotated tags in the JPEG, corners within {worst:.2f} px (at most 2)")


def check_complete(path, grasp):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory(), JsonDecoderFactory()])
        summary = reader.get_summary()
        channels, schemas = summary.channels, summary.schemas
        check(len(channels) >= 10, f"{len(channels)} channels")
        for c in channels.values():
            s = schemas.get(c.schema_id)
            check(s is not None and len(s.data) > 0 and s.encoding in ("protobuf", "jsonschema"),
                  f"{c.topic}: schema {s.name if s else None} ({s.encoding if s else '-'}, {c.message_encoding})")
        compressions = {ci.compression for ci in summary.chunk_indexes}
        check(compressions == {"zstd"}, f"chunks compressed: {compressions} ({len(summary.chunk_indexes)} chunks)")
        names = {a.name for a in reader.iter_attachments()}
        check({"human.urdf", "robot.urdf", "scenario.toml"} <= names, f"attachments {sorted(names)}")
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        check("assist" in meta and len(meta["assist"].get("commit", "")) > 0, f"metadata {meta.get('assist')}")
        validators = {}
        counts, tf, predictions, prediction_tf, scenes = {}, [], [], {}, 0
        images, image_tags, calibrations, sizes = [], {}, {}, {}
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            sizes[channel.topic] = sizes.get(channel.topic, 0) + len(message.data)
            if channel.message_encoding == "json" and counts[channel.topic] <= 50:
                v = validators.setdefault(channel.id, jsonschema.Draft7Validator(json.loads(schema.data)))
                errors = list(v.iter_errors(decoded))
                if errors:
                    check(False, f"{channel.topic}: message {counts[channel.topic]} against its schema: {errors[0].message}")
            if channel.topic in ("/tf", "/camera/tf"):
                tf.append(decoded)
            elif channel.topic == "/prediction/tf":
                prediction_tf[message.log_time] = decoded
            elif channel.topic == "assist/prediction":
                predictions.append((message.log_time, decoded))
            elif channel.topic == "/camera/image":
                images.append((message.log_time, decoded))
            elif channel.topic == "/camera/tags":
                image_tags[message.log_time] = decoded
            elif channel.topic == "/camera/calibration":
                calibrations[message.log_time] = decoded
            elif channel.topic == "/prediction/keyframes":
                scenes += 1
                assert all(e.frame_id == "table" for e in decoded.entities)
        stats = summary.statistics
        span_s = (stats.message_end_time - stats.message_start_time) * 1e-9
        size_mb = os.path.getsize(path) / 1e6
        print(f"     {size_mb:.1f} MB over {span_s:.1f} s ({size_mb / max(span_s, 1e-9):.2f} MB/s), "
              f"{sum(c.uncompressed_size for c in summary.chunk_indexes) / 1e6:.1f} MB before compression")
        for topic, n in sorted(counts.items()):
            print(f"     {topic:<28} {n:>7} messages {sizes[topic] / 1e6:7.2f} MB before compression")
        check(not FAILURES, "every JSON message checked validates against its schema")
        check(scenes > 0, f"{scenes} keyframe scene updates decode as foxglove.SceneUpdate")
        check_tree(tf)
        check_camera(images, image_tags, calibrations)
        if grasp:
            check_grasp(grasp, predictions, prediction_tf)


def check_killed(path, killed_at_ns, max_loss_s):
    newest, n = 0, 0
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False).records:
                if isinstance(record, Message):
                    newest, n = max(newest, record.log_time), n + 1
        except Exception as e:  # the torn end of the file
            print(f"     the stream ends in a torn record ({type(e).__name__}), as after SIGKILL")
    check(n > 0, f"{n} messages readable from the killed recording")
    lost = (killed_at_ns - newest) * 1e-9
    check(lost <= max_loss_s, f"the newest readable message is {lost:.2f} s older than the kill (at most {max_loss_s} s)")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mcap")
    ap.add_argument("--grasp", help="KEYFRAME:HAND_FRAME:GRASP_FRAME, e.g. pour:human/r_power_grasp:bottle/bottle_grasp")
    ap.add_argument("--killed-at", type=int, help="ns since the Unix epoch when the recorder was killed")
    ap.add_argument("--max-loss-s", type=float, default=1.0)
    a = ap.parse_args()
    if a.killed_at:
        check_killed(a.mcap, a.killed_at, a.max_loss_s)
    else:
        check_complete(a.mcap, a.grasp)
    finish()


if __name__ == "__main__":
    main()
