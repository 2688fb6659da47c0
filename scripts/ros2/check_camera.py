"""The marker detector fed by a ROS 2 camera topic, checked from outside: the ObjectPoses it
published (`assistctl echo`) against the recording's ground truth, and its status against what the
Cyclone DDS camera peer sent (every K-th image the wrong size: refused and counted); or, with
--expect-refused, that a CameraInfo unlike our calibration had every image refused."""

import argparse
import json
import sys
from pathlib import Path


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--status", type=Path, required=True, help="assistctl status --json")
    ap.add_argument("--poses", type=Path, required=True, help="assistctl echo assist/object_poses lines")
    ap.add_argument("--truth", type=Path, required=True, help="the recording's ground_truth.jsonl")
    ap.add_argument("--report", type=Path, required=True, help="the peer's report")
    ap.add_argument("--bad-every", type=int, required=True)
    ap.add_argument("--label", required=True)
    ap.add_argument("--expect-refused", metavar="TEXT", help="every image refused, the last error containing TEXT")
    a = ap.parse_args()
    status = next(d for d in json.loads(a.status.read_text()) if d["daemon"] == "marker-detector")
    frames = next(i for i in status["inputs"] if i["topic"] == "camera frames")
    sent = json.loads(a.report.read_text())
    truth = json.loads(a.truth.read_text().splitlines()[0])["objects"]
    poses = [json.loads(ln) for ln in a.poses.read_text().splitlines() if ln.strip()]
    fails = []
    worst = 0.0
    for m in poses:
        for o in m["objects"]:
            t = truth.get(o["name"])
            if t is None:
                fails.append(f"an object {o['name']} that is not in the scene")
                continue
            err = sum((x - y) ** 2 for x, y in zip(o["pose"]["position_m"], t["position_m"])) ** 0.5
            worst = max(worst, err)
    seen = {o["name"] for m in poses for o in m["objects"]}
    got, refused = frames["received"], frames["rejected"]
    print(f"{a.label}: {got} frames processed, {refused} refused (the peer: {sent['sent']} sent, {sent['bad']} of the wrong size); "
          f"{len(poses)} ObjectPoses with {sorted(seen)}, worst position error {worst * 1e3:.2f} mm; last error: {status['last_error']}")
    if a.expect_refused is not None:
        if poses or got > 0 or refused < 20 or a.expect_refused not in (status["last_error"] or ""):
            sys.exit(f"FAIL ({a.label}): expected every image refused for '{a.expect_refused}'")
        return
    if not poses or seen != set(truth):
        fails.append(f"objects seen {sorted(seen)}, the scene has {sorted(truth)}")
    if worst > 0.005:
        fails.append(f"a pose {worst * 1e3:.1f} mm from the ground truth")
    if got < 20:
        fails.append(f"only {got} frames processed")
    if refused == 0 or abs(refused - (got + refused) / a.bad_every) > 2:
        fails.append(f"{refused} refused of {got + refused}, every {a.bad_every}th was the wrong size")
    if "size" not in (status["last_error"] or "") and "1280" not in (status["last_error"] or ""):
        fails.append(f"the last error does not name the size: {status['last_error']}")
    if fails:
        sys.exit(f"FAIL ({a.label}): " + "; ".join(fails))


if __name__ == "__main__":
    main()
