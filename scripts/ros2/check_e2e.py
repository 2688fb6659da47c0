"""The daemon set with the ROS 2 robot edge, end to end (issue 25, item 6), checked from outside:
`wait` follows our topics with `assistctl echo` until the first RobotCommand's goal is in
RobotState's done goals; `compare` then checks the Cyclone DDS peer's report against it: the
motion arrived on the wire as JointTrajectory, the controllers accepted it (names, timing, the
iiwa's limits), and the arm ended where the command ends."""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path


def echo(ctl, topic, seconds, count=1):
    """The newest of `count` messages of `topic` (the first may come from the topic's history)."""
    out = subprocess.run([ctl, "echo", topic, "--count", str(count), "--seconds", str(seconds)],
                         capture_output=True, text=True, check=True).stdout.strip()
    return json.loads(out.splitlines()[-1]) if out else None


def daemon_status(ctl, name):
    out = subprocess.run([ctl, "status", "--json"], capture_output=True, text=True).stdout
    return next((d for d in json.loads(out) if d["daemon"] == name and d["answered"]), None)


def adapter_status(ctl):
    d = daemon_status(ctl, "robot-adapter")
    return d["robot"] if d else None


def wait(a):
    """Follows RobotCommand until the adapter has completed a motion (the recorded person may walk
    into the arm's way first: the separation monitor holds it and aborts after 5 s, as in the
    simulation); the last command is the completed one."""
    t0 = time.monotonic()
    echo_cmds = subprocess.Popen([a.ctl, "echo", "assist/robot_command", "--seconds", str(a.timeout_s)],
                                 stdout=subprocess.PIPE, text=True)
    robot = None
    while time.monotonic() - t0 < a.timeout_s:
        robot = adapter_status(a.ctl)
        if robot and robot["completed"] >= 1 and robot["mode"] == "idle":
            break
        if robot and robot["mode"] == "fault":
            echo_cmds.kill()
            sys.exit(f"FAIL: the robot adapter's driver is in fault: {robot}")
        time.sleep(0.5)
    else:
        echo_cmds.kill()
        sys.exit(f"FAIL: no motion completed within {a.timeout_s} s: {robot}")
    echo_cmds.terminate()
    lines = [ln for ln in echo_cmds.communicate()[0].splitlines() if ln.strip()]
    if not lines:
        sys.exit("FAIL: a motion completed but no RobotCommand was seen")
    cmds = [json.loads(ln) for ln in lines]
    cmd = cmds[-1]
    goal = cmd["goal_id"]
    print(f"{len(cmds)} RobotCommand(s); {robot['aborted']} motion(s) aborted before (separation: the "
          f"recorded person in the way), the last for goal {goal} ({cmd['object']}, arm {cmd['arm']}, "
          f"{len(cmd['points'])} points, {cmd['points'][-1]['time_s']:.2f} s) completed after "
          f"{time.monotonic() - t0:.1f} s")
    state = echo(a.ctl, "assist/robot_state", 5, count=10)
    if goal not in state["done_goals"]:
        sys.exit(f"FAIL: goal {goal} is not among RobotState's done goals {state['done_goals']}")
    print(f"RobotState: goal {goal} among the done goals, mode {state['mode']}")
    skeleton = daemon_status(a.ctl, "skeleton-adapter")
    a.out.write_text(json.dumps({"command": cmd, "state": state, "commands": len(cmds), "skeleton": skeleton}))


def compare(a):
    seen = json.loads(a.out.read_text())
    cmd = seen["command"]
    report = json.loads(a.report.read_text())
    arm = ["left", "right"][cmd["arm"]]
    sent = report[arm]["trajectories"]
    fails = []
    accepted = [t for t in sent if t["rejected"] is None]
    rejected = [t["rejected"] for side in report.values() for t in side["trajectories"] + side["gripper_trajectories"]
                if t["rejected"] is not None]
    if rejected:
        fails.append(f"the controllers rejected: {rejected}")
    end = cmd["points"][-1]
    if not accepted:
        fails.append(f"no JointTrajectory reached the {arm} controller")
    else:
        # The command as sent first: its duration and end (later ones are re-timed rests, stops).
        def same(x):
            return abs(x["duration_s"] - end["time_s"]) < 1e-6 and \
                max(abs(p - q) for p, q in zip(x["last"], end["q"])) < 1e-9
        matching = [x for x in accepted if same(x)]
        print(f"{arm} controller: {len(accepted)} JointTrajectory accepted (motions, re-timed rests, stops), "
              f"{len(matching)} of them the last command as planned ({end['time_s']:.3f} s)")
        if not matching:
            fails.append("the last command never reached the controller as planned")
        else:
            t = matching[-1]
            print(f"  {t['points']} points, joints {t['joint_names']}")
        final = report[arm]["final_position"]
        off = max(abs(x - y) for x, y in zip(final, end["q"]))
        print(f"the peer's arm ended {off:.2e} rad from the command's last point (tolerance 5e-3)")
        if off > 5e-3:
            fails.append(f"the arm ended {off} rad from the command's end")
        grip = report[arm]["gripper_trajectories"]
        print(f"{arm} gripper: {len(grip)} JointTrajectory, finger at {report[arm]['final_finger_m']:.4f} m "
              f"(command ends at {end['gripper_m']:.4f} m)")
        if abs(report[arm]["final_finger_m"] - end["gripper_m"]) > 1e-6:
            fails.append("the gripper did not end where the command does")
    if a.kinect_report:
        fails += check_kinect(seen["skeleton"], json.loads(a.kinect_report.read_text()))
    if fails:
        sys.exit("FAIL: " + "; ".join(fails))
    print("end to end: goal -> RobotCommand -> JointTrajectory on the wire -> JointState back -> RobotState done: OK")


def check_kinect(skeleton, sent):
    """The skeleton adapter fed by the Kinect driver's MarkerArrays: every 50th malformed one
    refused, the rest fitted."""
    frames = next(i for i in skeleton["inputs"] if i["topic"] == "kinect frames")
    got, refused = frames["received"], frames["rejected"]
    print(f"skeleton adapter: {got} MarkerArrays fitted, {refused} refused (the peer: {sent['sent']} sent, "
          f"{sent['bad']} malformed, every 50th), last error: {skeleton['last_error']}")
    fails = []
    if got < 100:
        fails.append(f"only {got} Kinect frames fitted")
    if abs(refused - (got + refused) / 50) > 2 or refused == 0:
        fails.append(f"{refused} MarkerArrays refused of {got + refused}, every 50th was malformed")
    if got + refused > sent["sent"]:
        fails.append("more frames than the peer sent")
    return fails


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("phase", choices=["wait", "compare"])
    ap.add_argument("--ctl", default="target/release/assistctl")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--report", type=Path)
    ap.add_argument("--kinect-report", type=Path)
    ap.add_argument("--timeout-s", type=float, default=60.0)
    a = ap.parse_args()
    wait(a) if a.phase == "wait" else compare(a)


if __name__ == "__main__":
    main()
