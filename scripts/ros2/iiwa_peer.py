"""Plays the robot PC's ROS 2 side with Eclipse Cyclone DDS (an independent DDS implementation):
for each arm a KUKA LBR iiwa joint trajectory controller and its joint_state_broadcaster, and a
gripper controller, as ros2_control's joint_trajectory_controller behaves on its topic interface:

- `<ns>/joint_trajectory_controller/joint_trajectory` and `<ns>/gripper_controller/joint_trajectory`
  (trajectory_msgs/JointTrajectory): validated like `validate_trajectory_msg` (every joint named,
  sizes, strictly increasing time_from_start, zero final velocity, no stamp in the past) and against
  the LBR iiwa 14 R820's data sheet limits (positions, rated speeds, the speed between points);
  a valid one replaces the running one (spline from the current state), an invalid one is
  rejected and counted;
- `<ns>/joint_states` (sensor_msgs/JointState) at --rate-hz with the names `<prefix>A1..A7` and
  the finger joint, positions along the trajectory plus --noise-rad of noise.

Faults on request: --freeze (the controllers accept trajectories but do not follow them, the
broadcaster goes on), --silent-after-trajectory-s T (the broadcaster stops T s after the first
trajectory arrived), --bad-every K (every K-th JointState is malformed:
unknown names, NaN, wrong lengths in turn). On SIGTERM it writes --report (JSON): every
trajectory received with its checks, the JointStates sent, the final positions."""

import argparse
import json
import math
import random
import signal
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ros_types as rt  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402

# KUKA LBR iiwa 14 R820 data sheet: axis ranges and rated speeds (deg, deg/s), A1..A7.
IIWA14_RANGE_DEG = [170, 120, 170, 120, 170, 120, 175]
IIWA14_SPEED_DEG_S = [85, 85, 100, 75, 130, 135, 135]
FINGER_RANGE_M = (0.0, 0.0425 + 1e-6)
FINGER_SPEED_MPS = 0.2


def hermite(t, t0, p0, v0, t1, p1, v1):
    h = t1 - t0
    s = min(max((t - t0) / h, 0.0), 1.0)
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return [h00 * a + h10 * h * b + h01 * c + h11 * h * d for a, b, c, d in zip(p0, v0, p1, v1)]


class Controller:
    """One joint trajectory controller over `joints` (names), with limits (lo, hi, speed)."""

    def __init__(self, name, joints, lower, upper, speed, initial):
        self.name, self.joints = name, joints
        self.lower, self.upper, self.speed = lower, upper, speed
        self.position, self.velocity = list(initial), [0.0] * len(joints)
        self.knots = None  # [(t_abs, p, v)]
        self.received = []

    def check(self, m, now):
        if sorted(m.joint_names) != sorted(self.joints) or len(set(m.joint_names)) != len(m.joint_names):
            return f"joint names {list(m.joint_names)} are not {self.joints}"
        if not m.points:
            return "no points"
        n, prev = len(self.joints), 0.0
        for i, p in enumerate(m.points):
            if len(p.positions) != n or len(p.velocities) not in (0, n):
                return f"point {i}: {len(p.positions)} positions, {len(p.velocities)} velocities for {n} joints"
            t = rt.seconds(p.time_from_start)
            if t <= prev:
                return f"point {i}: time_from_start {t:.4f} s not after {prev:.4f} s"
            prev = t
            for k, x in enumerate(p.positions):
                if not (self.lower[k] <= x <= self.upper[k]):
                    return f"point {i}: {self.joints[k]} = {x:.4f} outside [{self.lower[k]:.4f}, {self.upper[k]:.4f}]"
            for k, v in enumerate(p.velocities):
                if abs(v) > self.speed[k] * 1.001:
                    return f"point {i}: {self.joints[k]} speed {v:.3f} over {self.speed[k]:.3f}"
        if any(abs(v) > 1e-9 for v in m.points[-1].velocities):
            return "non-zero final velocity"
        stamp = rt.seconds(m.header.stamp)
        if stamp != 0.0 and stamp < time.time() - 0.01:
            return f"stamp {stamp:.3f} is in the past"
        pts = [(0.0, self.position)] + [(rt.seconds(p.time_from_start), list(p.positions)) for p in m.points]
        for (t0, a), (t1, b) in zip(pts, pts[1:]):
            for k in range(n):
                if abs(b[k] - a[k]) / (t1 - t0) > self.speed[k] * 1.05 + 1e-3:
                    return f"{self.joints[k]} moves {abs(b[k] - a[k]):.4f} in {t1 - t0:.4f} s: over its rated speed"
        return None

    def on_trajectory(self, m, now, frozen):
        order = [list(m.joint_names).index(j) for j in self.joints] if set(m.joint_names) == set(self.joints) else None
        problem = self.check(m, now)
        entry = {
            "received_s": now, "received_unix_s": time.time(), "joint_names": list(m.joint_names), "points": len(m.points),
            "duration_s": rt.seconds(m.points[-1].time_from_start) if m.points else 0.0,
            "first": [m.points[0].positions[k] for k in order] if order and m.points and problem is None else None,
            "last": [m.points[-1].positions[k] for k in order] if order and m.points and problem is None else None,
            "rejected": problem, "frozen": frozen,
        }
        self.received.append(entry)
        if problem is None and not frozen:
            self.knots = [(now, list(self.position), list(self.velocity))] + [
                (now + rt.seconds(p.time_from_start), [p.positions[k] for k in order],
                 [p.velocities[k] for k in order] if p.velocities else [0.0] * len(order))
                for p in m.points
            ]

    def advance(self, now):
        if not self.knots:
            self.velocity = [0.0] * len(self.joints)
            return
        if now >= self.knots[-1][0]:
            self.position, self.velocity, self.knots = list(self.knots[-1][1]), [0.0] * len(self.joints), None
            return
        i = max(j for j, k in enumerate(self.knots) if k[0] <= now)
        (t0, p0, v0), (t1, p1, v1) = self.knots[i], self.knots[i + 1]
        p = hermite(now, t0, p0, v0, t1, p1, v1)
        q = hermite(now + 1e-3, t0, p0, v0, t1, p1, v1)
        self.position, self.velocity = p, [(b - a) / 1e-3 for a, b in zip(p, q)]


def echo(a, arms, stop):
    """The latency bench's controller: a trajectory's last point is reported at once (a JointState
    written as soon as the trajectory is taken, woken by a Cyclone DDS waitset), and every 10 ms as
    the broadcaster would. Writes each receipt's time (Unix s) to --report."""
    from cyclonedds.core import ReadCondition, SampleState, ViewState, InstanceState, WaitSet
    from cyclonedds.util import duration
    s = arms[a.arms.split(",")[0]]
    ws = WaitSet(s["traj"].participant)
    ws.attach(ReadCondition(s["traj"], SampleState.Any | ViewState.Any | InstanceState.Any))
    received, next_broadcast = [], time.monotonic()

    def publish():
        js = rt.JointState(header=rt.Header(stamp=rt.now_time()))
        js.name = s["ctl"].joints + s["grip"].joints
        js.position = list(s["ctl"].position) + list(s["grip"].position)
        js.velocity = [0.0] * len(js.name)
        s["states"].write(js)

    while not stop:
        ws.wait(duration(milliseconds=10))
        for m in s["traj"].take(N=100):
            if isinstance(m, rt.JointTrajectory) and m.points:
                received.append(time.time())
                order = [list(m.joint_names).index(j) for j in s["ctl"].joints]
                s["ctl"].position = [m.points[-1].positions[k] for k in order]
                publish()
        for m in s["gtraj"].take(N=100):
            pass
        if time.monotonic() >= next_broadcast:
            next_broadcast += 0.01
            publish()
    a.report.write_text(json.dumps({"received_unix_s": received}))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--arms", default="left,right", help="namespaces /<arm>")
    ap.add_argument("--prefix", default="", help="joint name prefix: '' (humble) or 'lbr_' (rolling)")
    ap.add_argument("--finger-joint", default="finger_joint")
    ap.add_argument("--initial-deg", default="0,0,0,-90,0,90,0")
    ap.add_argument("--initial-finger-m", type=float, default=0.0)
    ap.add_argument("--rate-hz", type=float, default=100.0)
    ap.add_argument("--noise-rad", type=float, default=1e-5)
    ap.add_argument("--freeze", action="store_true")
    ap.add_argument("--silent-after-trajectory-s", type=float)
    ap.add_argument("--bad-every", type=int, default=0)
    ap.add_argument("--echo", action="store_true", help="the latency bench's controller (see echo())")
    ap.add_argument("--report", type=Path, required=True)
    ap.add_argument("--seconds", type=float, default=600.0)
    a = ap.parse_args()

    dp = DomainParticipant(a.domain)
    qos = rt.QOS_SYSTEM_DEFAULT
    rng = random.Random(7)
    initial = [math.radians(float(x)) for x in a.initial_deg.split(",")]
    arms = {}
    for arm in a.arms.split(","):
        names = [f"{a.prefix}A{k + 1}" for k in range(7)]
        lim = [math.radians(d) for d in IIWA14_RANGE_DEG]
        spd = [math.radians(d) for d in IIWA14_SPEED_DEG_S]
        ctl = Controller(f"/{arm}/joint_trajectory_controller", names, [-x for x in lim], lim, spd, initial)
        grip = Controller(f"/{arm}/gripper_controller", [a.finger_joint], [FINGER_RANGE_M[0]],
                          [FINGER_RANGE_M[1]], [FINGER_SPEED_MPS], [a.initial_finger_m])
        arms[arm] = {
            "ctl": ctl, "grip": grip,
            "traj": DataReader(dp, Topic(dp, f"rt/{arm}/joint_trajectory_controller/joint_trajectory", rt.JointTrajectory, qos=qos), qos=qos),
            "gtraj": DataReader(dp, Topic(dp, f"rt/{arm}/gripper_controller/joint_trajectory", rt.JointTrajectory, qos=qos), qos=qos),
            "states": DataWriter(dp, Topic(dp, f"rt/{arm}/joint_states", rt.JointState, qos=qos), qos=qos),
            "sent": 0, "bad_sent": 0,
        }
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    if a.echo:
        return echo(a, arms, stop)
    start = time.monotonic()
    period = 1.0 / a.rate_hz
    next_t = start
    print(f"iiwa peer: domain {a.domain}, arms {a.arms}, joints {a.prefix}A1..A7 + {a.finger_joint}", flush=True)
    while not stop and time.monotonic() - start < a.seconds:
        now = time.monotonic()
        frozen = a.freeze
        for arm, s in arms.items():
            for reader, ctl in ((s["traj"], s["ctl"]), (s["gtraj"], s["grip"])):
                for m in reader.take(N=100):
                    # Disposals and unregistrations (a writer that left) come as InvalidSample.
                    if isinstance(m, rt.JointTrajectory):
                        ctl.on_trajectory(m, now, frozen)
                ctl.advance(now)
            first = [r["received_s"] for r in s["ctl"].received]
            if a.silent_after_trajectory_s is not None and first and now - first[0] > a.silent_after_trajectory_s:
                continue
            js = rt.JointState(header=rt.Header(stamp=rt.now_time(), frame_id=""))
            js.name = s["ctl"].joints + s["grip"].joints
            js.position = [x + rng.gauss(0.0, a.noise_rad) for x in s["ctl"].position] + s["grip"].position
            js.velocity = s["ctl"].velocity + s["grip"].velocity
            s["sent"] += 1
            if a.bad_every and s["sent"] % a.bad_every == 0:
                kind = (s["bad_sent"]) % 3
                if kind == 0:
                    js.name = [f"joint_{k}" for k in range(len(js.name))]
                elif kind == 1:
                    js.position = [math.nan] + js.position[1:]
                else:
                    js.velocity = js.velocity[:3]
                s["bad_sent"] += 1
            s["states"].write(js)
        next_t += period
        time.sleep(max(0.0, next_t - time.monotonic()))
    report = {
        arm: {
            "trajectories": s["ctl"].received, "gripper_trajectories": s["grip"].received,
            "joint_states_sent": s["sent"], "bad_joint_states_sent": s["bad_sent"],
            "final_position": s["ctl"].position, "final_finger_m": s["grip"].position[0],
        }
        for arm, s in arms.items()
    }
    a.report.write_text(json.dumps(report, indent=1))
    print(f"iiwa peer: report {a.report}", flush=True)


if __name__ == "__main__":
    main()
