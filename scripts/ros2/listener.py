"""Plays RViz on another PC with Eclipse Cyclone DDS: subscribes to `assistctl ros2-out`'s topics
for --seconds and checks what arrives: the person as JointState (names and finite positions of
the same length, at least --min-joints), the goals as PoseArray (one with at least --min-poses
goals), the prediction as MarkerArray (a
DELETEALL, then one cylinder per object and keyframe, a namespace per keyframe), every header in
frame `table` with a stamp at most 2 s old."""

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_types as rt  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.types import sequence  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402


@dataclass
class PoseArray(IdlStruct, typename="geometry_msgs::msg::dds_::PoseArray_"):
    header: rt.Header = field(default_factory=rt.Header)
    poses: sequence[rt.Pose] = field(default_factory=list)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--seconds", type=float, default=6.0)
    ap.add_argument("--min-joints", type=int, default=20)
    ap.add_argument("--min-poses", type=int, default=0, help="a PoseArray with at least this many goals")
    a = ap.parse_args()
    dp = DomainParticipant(a.domain)
    qos = rt.QOS_SYSTEM_DEFAULT
    readers = {
        "posture": DataReader(dp, Topic(dp, "rt/assist/human/joint_states", rt.JointState, qos=qos), qos=qos),
        "goals": DataReader(dp, Topic(dp, "rt/assist/goals", PoseArray, qos=qos), qos=qos),
        "prediction": DataReader(dp, Topic(dp, "rt/assist/prediction", rt.MarkerArray, qos=qos), qos=qos),
    }
    got = {k: [] for k in readers}
    end = time.monotonic() + a.seconds
    while time.monotonic() < end:
        for k, r in readers.items():
            got[k] += [m for m in r.take(N=100) if not type(m).__name__ == "InvalidSample"]
        time.sleep(0.02)
    fails = []
    now = time.time()

    def header_ok(kind, h):
        age = now - rt.seconds(h.stamp)
        if h.frame_id != "table" or not (-0.05 <= age <= 2.0 + a.seconds):
            fails.append(f"{kind}: frame {h.frame_id!r}, stamp {age:.2f} s old")

    for k in got:
        if not got[k]:
            fails.append(f"no {k} message")
    if got["posture"]:
        m = got["posture"][-1]
        header_ok("JointState", m.header)
        if len(m.name) != len(m.position) or len(m.name) < a.min_joints or not all(math.isfinite(x) for x in m.position):
            fails.append(f"JointState with {len(m.name)} names, {len(m.position)} positions")
    most = max((len(m.poses) for m in got["goals"]), default=0)
    if got["goals"]:
        header_ok("PoseArray", got["goals"][-1].header)
        if most < a.min_poses:
            fails.append(f"at most {most} poses in a PoseArray, expected {a.min_poses}")
    if got["prediction"]:
        m = got["prediction"][-1]
        header_ok("MarkerArray", m.markers[0].header)
        rest = m.markers[1:]
        spaces = {x.ns for x in rest}
        if m.markers[0].action != 3 or not rest or any(x.type != 3 or x.action != 0 for x in rest) or len(spaces) < 2:
            fails.append(f"MarkerArray of {len(m.markers)} markers, namespaces {sorted(spaces)}")
    last = got["prediction"][-1].markers[1:] if got["prediction"] else []
    print(f"listener: {len(got['posture'])} JointState ({len(got['posture'][-1].name) if got['posture'] else 0} joints), "
          f"{len(got['goals'])} PoseArray (at most {most} poses, {len(got['goals'][-1].poses) if got['goals'] else 0} in the last), "
          f"{len(got['prediction'])} MarkerArray ({len(last)} cylinders in {len({x.ns for x in last})} keyframes)")
    if fails:
        sys.exit("FAIL: " + "; ".join(fails))


if __name__ == "__main__":
    main()
