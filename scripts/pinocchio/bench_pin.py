#!/usr/bin/env python3
"""Pinocchio timings on the human model, for `assist-models bench --pinocchio-json` (same run).

Times through Pinocchio's Python API (best of 5 runs of N calls each, µs per call), with the same
composite floating base as ours. Python adds ~0.2 µs per call and ~1 µs per returned Jacobian.
"""
import json
import sys
import timeit

import numpy as np
import pinocchio as pin

urdf, out = sys.argv[1], sys.argv[2]
root = pin.JointModelComposite()
for j in (pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(), pin.JointModelRZ(), pin.JointModelRY(), pin.JointModelRX()):
    root.addJoint(j)
model = pin.buildModelFromUrdf(urdf, root)
data = model.createData()
rng = np.random.default_rng(7)
q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
fr, fl = model.getFrameId("r_power_grasp"), model.getFrameId("l_power_grasp")
LWA = pin.LOCAL_WORLD_ALIGNED


def fk():
    pin.forwardKinematics(model, data, q)


def fk_jac():
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    pin.getFrameJacobian(model, data, fr, LWA)
    pin.getFrameJacobian(model, data, fl, LWA)


def fk_grav():
    pin.computeGeneralizedGravity(model, data, q)


N = 20000
res = {"version": pin.__version__, "dof": model.nv}
for key, f in (("fk", fk), ("fk_two_hand_jacobians", fk_jac), ("fk_gravity", fk_grav)):
    res[key] = min(timeit.repeat(f, number=N, repeat=5)) / N * 1e6
json.dump(res, open(out, "w"), indent=2)
print(json.dumps(res))
