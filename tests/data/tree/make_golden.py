"""Golden values for tests/data/tree/tree.urdf, computed by Pinocchio (pip package `pin`).

Run: python3 -m venv venv && venv/bin/pip install pin==4.1.0 && venv/bin/python make_golden.py
Writes tree.json in the format of tests/data/golden/*.json (q in pdac's order: one angle per
continuous joint, where Pinocchio stores (cos, sin)).
"""
import json
import numpy as np
import pinocchio as pin

model = pin.buildModelFromUrdf("tree.urdf")
data = model.createData()
names = [model.names[i] for i in range(1, model.njoints)]
rng = np.random.default_rng(2026)
states = []
for _ in range(8):
    q = rng.uniform(-1.0, 1.0, model.nv)
    v = rng.uniform(-1.5, 1.5, model.nv)
    qp = np.zeros(model.nq)
    k = 0
    for j in range(1, model.njoints):
        jm = model.joints[j]
        if jm.nq == 2:
            qp[jm.idx_q] = np.cos(q[k])
            qp[jm.idx_q + 1] = np.sin(q[k])
        else:
            qp[jm.idx_q] = q[k]
        k += jm.nv
    M = pin.crba(model, data, qp)
    M = np.triu(M) + np.triu(M, 1).T
    g = pin.computeGeneralizedGravity(model, data, qp)
    nle = pin.nonLinearEffects(model, data, qp, v)
    states.append({"q": q.tolist(), "v": v.tolist(), "M": M.tolist(), "g": g.tolist(), "nle": nle.tolist()})
out = {
    "model": "tree",
    "urdf": "tree.urdf",
    "nv": model.nv,
    "gravity": [0.0, 0.0, -9.81],
    "source": "pinocchio " + pin.__version__,
    "conventions": "M qdd + nle = tau; nle = C(q,v) v + g; g = +dV/dq (paper's G = -g); q of a continuous joint is its angle",
    "joint_names": names,
    "states": states,
}
with open("tree.json", "w") as f:
    json.dump(out, f, indent=1)
print("joints:", names)
