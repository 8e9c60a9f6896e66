#!/usr/bin/env python3
"""Golden values of the coupled (mimic) model of gripper.urdf, from Pinocchio.

Run from anywhere:  python3 tests/data/mimic/make_golden.py
Needs Pinocchio's wheel (`pip install pin`, 4.1.0 was used); writes gripper.json beside this
file. CI does not run this script: the Rust test reads the committed JSON.

Pinocchio builds the mimic model with `buildModelFromUrdf(path, mimic=True)`: the mimic joint
finger_r becomes a JointModelMimic sharing finger_l's coordinate, q_r = k q_l + c, and the
algorithms work in the independent coordinates (nv = 4 here). For every state this script
writes, in the independent coordinates (shoulder, elbow, wrist, finger_l):

  M   = crba(q)                       (Pinocchio fills the upper triangle; mirrored here)
  g   = computeGeneralizedGravity(q)  (Pinocchio's sign, +dV/dq; pdac's G is -g)
  nle = nonLinearEffects(q, v)        (C(q, v) v + g)

and, as a second check that needs no mimic support, the same from the model without mimic
(mimic=False) restricted by hand: q_full = S q + s0, M_ind = S^T M S, g_ind = S^T g,
nle_ind = S^T nle(q_full, S v). The script asserts the two agree to 1e-12 before writing.
The continuous joint 'wrist' has two configuration entries in Pinocchio (cos, sin); the JSON
holds its angle, as pdac's q does.
"""

import json
import os

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
URDF = os.path.join(HERE, "gripper.urdf")
OUT = os.path.join(HERE, "gripper.json")

INDEPENDENT = ["shoulder", "elbow", "wrist", "finger_l"]
FULL = ["shoulder", "elbow", "wrist", "finger_l", "finger_r"]
# finger_r = MULT * finger_l + OFFSET, as in the URDF.
MULT, OFFSET = -1.0, 0.005


def config(model, names, angles):
    """Pinocchio's configuration vector for joint values `angles` (continuous joints as cos, sin)."""
    q = pin.neutral(model)
    for name, x in zip(names, angles):
        j = model.joints[model.getJointId(name)]
        if j.nq == 2:
            q[j.idx_q : j.idx_q + 2] = [np.cos(x), np.sin(x)]
        elif j.nq == 1:
            q[j.idx_q] = x
    return q


def velocity_order(model, names):
    """Index in v of each named joint (one DOF each)."""
    return [model.joints[model.getJointId(n)].idx_v for n in names]


def main():
    coupled = pin.buildModelFromUrdf(URDF, mimic=True)
    full = pin.buildModelFromUrdf(URDF)
    assert coupled.nv == len(INDEPENDENT), coupled.nv
    assert full.nv == len(FULL), full.nv
    cd, fd = coupled.createData(), full.createData()
    iv = velocity_order(coupled, INDEPENDENT)
    fv = velocity_order(full, FULL)
    assert iv == list(range(4)) and fv == list(range(5)), (iv, fv)

    # S and s0 of q_full = S q + s0, rows in FULL order, columns in INDEPENDENT order.
    S = np.zeros((5, 4))
    S[:4, :4] = np.eye(4)
    S[4, 3] = MULT
    s0 = np.zeros(5)
    s0[4] = OFFSET

    rng = np.random.default_rng(20240611)
    states = []
    worst = 0.0
    for _ in range(8):
        q = np.concatenate([rng.uniform(-2.5, 2.5, 3), rng.uniform(0.0, 0.04, 1)])
        v = np.concatenate([rng.uniform(-2.0, 2.0, 3), rng.uniform(-0.2, 0.2, 1)])
        qc = config(coupled, INDEPENDENT, q)
        M = pin.crba(coupled, cd, qc)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(coupled, cd, qc).copy()
        nle = pin.nonLinearEffects(coupled, cd, qc, v).copy()

        qf = S @ q + s0
        qfc = config(full, FULL, qf)
        Mf = pin.crba(full, fd, qfc)
        Mf = np.triu(Mf) + np.triu(Mf, 1).T
        gf = pin.computeGeneralizedGravity(full, fd, qfc)
        nlef = pin.nonLinearEffects(full, fd, qfc, S @ v)
        for a, b in [(M, S.T @ Mf @ S), (g, S.T @ gf), (nle, S.T @ nlef)]:
            err = np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b)))
            worst = max(worst, err)
            assert err < 1e-12, err
        states.append(
            {
                "q": q.tolist(),
                "qd": v.tolist(),
                "M": M.tolist(),
                "g": g.tolist(),
                "nle": nle.tolist(),
            }
        )

    doc = {
        "PROVENANCE": (
            "Pinocchio %s mimic model of gripper.urdf (buildModelFromUrdf(path, mimic=True)), "
            "written by tests/data/mimic/make_golden.py; agrees with S^T (.) S of Pinocchio's "
            "model without mimic to %.1e. M = crba, g = computeGeneralizedGravity (+dV/dq; "
            "pdac's G = -g), nle = nonLinearEffects = C(q, qd) qd + g. Gravity 9.81 m/s^2 "
            "along -z. Coordinates in the order of 'joints'; 'mimic' is finger_r = "
            "multiplier * finger_l + offset."
        )
        % (pin.__version__, worst),
        "pinocchio": pin.__version__,
        "joints": INDEPENDENT,
        "full_joints": FULL,
        "mimic": {"joint": "finger_r", "leader": "finger_l", "multiplier": MULT, "offset": OFFSET},
        "states": states,
    }
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print("wrote %s: %d states, mimic vs S^T(.)S agreement %.2e" % (OUT, len(states), worst))


if __name__ == "__main__":
    main()
