#!/usr/bin/env python3
"""Cross-check assist-model against Pinocchio on the same URDFs.

For each model, `assist-models dump` writes frame poses, LOCAL_WORLD_ALIGNED frame Jacobians and
gravity torques at random configurations; this script recomputes them with Pinocchio (PyPI `pin`),
mapping joints by name, and fails if any entry differs by more than the tolerance.
A floating base is Pinocchio's composite root joint PX·PY·PZ·RZ·RY·RX, which is exactly our
base_px .. base_rx parametrisation.

Usage: check_models.py --dump-bin target/release/assist-models --samples 50 URDF[:floating] ...
"""
import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin

TOL = 1e-9
BASE = ["base_px", "base_py", "base_pz", "base_rz", "base_ry", "base_rx"]


def maxabs(a):
    a = np.abs(np.asarray(a))
    return float(a.max()) if a.size else 0.0


def build(urdf, floating):
    if floating:
        root = pin.JointModelComposite()
        for j in (pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(),
                  pin.JointModelRZ(), pin.JointModelRY(), pin.JointModelRX()):
            root.addJoint(j)
        return pin.buildModelFromUrdf(str(urdf), root)
    return pin.buildModelFromUrdf(str(urdf))


def index_maps(model, joint_names):
    """Our q index -> Pinocchio (idx_q, idx_v)."""
    iq, iv = [], []
    for k, name in enumerate(joint_names):
        if name in BASE:
            j = model.joints[model.getJointId("root_joint")]
            off = BASE.index(name)
            iq.append(j.idx_q + off)
            iv.append(j.idx_v + off)
        else:
            j = model.joints[model.getJointId(name)]
            if j.nq != 1:
                raise SystemExit(f"joint {name}: Pinocchio has nq={j.nq}")
            iq.append(j.idx_q)
            iv.append(j.idx_v)
    return np.array(iq, dtype=int), np.array(iv, dtype=int)


PIN_KIND = {"Link": pin.FrameType.BODY, "Joint": pin.FrameType.JOINT, "FixedJoint": pin.FrameType.FIXED_JOINT}


def check(dump_bin, urdf, floating, samples, seed):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "dump.json"
        cmd = [dump_bin, "dump", "--urdf", str(urdf), "--samples", str(samples), "--seed", str(seed), "--out", str(out)]
        if floating:
            cmd.append("--floating-base")
        subprocess.run(cmd, check=True)
        doc = json.loads(out.read_text())
    model = build(urdf, floating)
    data = model.createData()
    names = doc["joints"]
    if model.nv != len(names):
        raise SystemExit(f"{urdf}: Pinocchio nv={model.nv}, ours {len(names)}")
    iq, iv = index_maps(model, names)
    err = {"pose": 0.0, "jacobian": 0.0, "gravity": 0.0, "com": 0.0}
    nframes = 0
    for s in doc["samples"]:
        q = np.zeros(model.nq)
        q[iq] = s["q"]
        pin.framesForwardKinematics(model, data, q)
        pin.computeJointJacobians(model, data, q)
        g = pin.computeGeneralizedGravity(model, data, q)
        com = pin.centerOfMass(model, data, q)
        # Pinocchio leaves bodies fixed to the universe out of the centre of mass; we include them.
        m0, c0 = model.inertias[0].mass, model.inertias[0].lever
        if m0 > 0:
            total = data.mass[0]
            com = c0 if total == 0 else (total * com + m0 * c0) / (total + m0)
        err["gravity"] = max(err["gravity"], maxabs(g[iv] - np.array(s["gravity"])))
        err["com"] = max(err["com"], maxabs(com - np.array(s["com"])))
        for f in s["frames"]:
            name = f["name"]
            if name in BASE:
                # Pinocchio has one frame for the composite base, placed after all six motions.
                if name != BASE[-1]:
                    continue
                name = "root_joint"
            fid = model.getFrameId(name, PIN_KIND[f["kind"]])
            if fid >= len(model.frames):
                raise SystemExit(f"{urdf}: Pinocchio has no {f['kind']} frame {f['name']}")
            M = data.oMf[fid]
            R = np.array(f["R"]).reshape(3, 3)
            err["pose"] = max(err["pose"], maxabs(M.rotation - R), maxabs(M.translation - np.array(f["t"])))
            if model.nv == 0:  # Pinocchio's getFrameJacobian crashes on a model without DoF
                nframes += 1
                continue
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            err["jacobian"] = max(err["jacobian"], maxabs(J[:, iv] - np.array(f["J"])))
            nframes += 1
    ok = all(v <= TOL for v in err.values())
    print(f"{'PASS' if ok else 'FAIL'} {urdf} ({'floating base' if floating else 'fixed base'}, {model.nv} DoF): "
          f"{len(doc['samples'])} configurations, {nframes} frame checks; max abs error "
          + ", ".join(f"{k} {v:.1e}" for k, v in err.items()) + f" (tolerance {TOL:g})")
    return ok


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dump-bin", required=True)
    ap.add_argument("--samples", type=int, default=50)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("models", nargs="+", help="URDF path, with ':floating' for a floating base")
    a = ap.parse_args()
    print(f"Pinocchio {pin.__version__}")
    ok = True
    for spec in a.models:
        path, _, flag = spec.partition(":")
        ok &= check(a.dump_bin, path, flag == "floating", a.samples, a.seed)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
