"""Golden values for robots/gorilla2/spatial.urdf (the reference robot in 3-D), computed by
Pinocchio (pip package `pin`).

Run from this folder: python3 -m venv venv && venv/bin/pip install pin==4.1.0 &&
venv/bin/python make_golden.py
Writes spatial.json in the format of tests/data/golden/*.json (8 random states, joints in the
URDF's order, which is also pdac's for this serial-in-the-file tree).
"""
import json
import numpy as np
import pinocchio as pin

URDF = "../../../robots/gorilla2/spatial.urdf"
model = pin.buildModelFromUrdf(URDF)
data = model.createData()
names = [model.names[i] for i in range(1, model.njoints)]
assert model.nq == model.nv == 10, (model.nq, model.nv)
rng = np.random.default_rng(2027)
states = []
for _ in range(8):
    q = rng.uniform(-1.0, 1.0, model.nv)
    v = rng.uniform(-1.5, 1.5, model.nv)
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    g = pin.computeGeneralizedGravity(model, data, q)
    nle = pin.nonLinearEffects(model, data, q, v)
    states.append({"q": q.tolist(), "v": v.tolist(), "M": M.tolist(), "g": g.tolist(), "nle": nle.tolist()})
out = {
    "model": "gorilla2_spatial",
    "urdf": "robots/gorilla2/spatial.urdf",
    "nv": model.nv,
    "gravity": [0.0, 0.0, -9.81],
    "source": "pinocchio " + pin.__version__,
    "conventions": "M qdd + nle = tau; nle = C(q,v) v + g; g = +dV/dq (paper's G = -g)",
    "joint_names": names,
    "states": states,
}
with open("spatial.json", "w") as f:
    json.dump(out, f, indent=1)
print("joints:", names)
