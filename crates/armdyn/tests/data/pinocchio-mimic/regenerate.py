#!/usr/bin/env python3
"""Recompute (or check) the mimic-joint Pinocchio reference data of this folder.

For each robot of index.json the model is built as README.md says,
``pinocchio.buildModelFromUrdf("urdf/<robot>.urdf", mimic=True)`` (and the independent-joint model
of the ``*_full`` fields without ``mimic``), the inputs of every case (q, v, a, tau) are redrawn
from the documented seed procedure (README "Sampling") and compared with the stored ones, and every
stored per-case output (q_angle, rnea, M, nle, g, forward_dynamics, q_full, q_full_angle, v_full,
a_full) and the top-level G and offset_full are recomputed from the stored inputs.

  python regenerate.py            same as --check
  python regenerate.py --check    write nothing; print per robot and field the largest difference
                                  relative to max(1, max|ref|); exit status 1 if any exceeds 1e-12,
                                  or a shape differs
  python regenerate.py --write    put the recomputed values into <robot>.json (the joint table and
                                  ``consistency_max_abs`` are kept as stored) and the file sizes
                                  into index.json

Needs only ``pin==4.1.0`` and ``numpy==2.4.6`` from PyPI. With them --write leaves the files
byte-identical (numbers are written with Python's repr of IEEE doubles, as the peer generator
make_reach.py 1.0.0 wrote them).
"""
import argparse
import json
import os
import sys
import zlib

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
TOL = 1e-12


def lst(x):
    return np.asarray(x, dtype=float).tolist()


def g_matrix(model, full, mimic_joints):
    """G (nv_full x nv) and offset_full (nv_full), from the mimic table and the joints' names."""
    g = np.zeros((full.nv, model.nv))
    offset = np.zeros(full.nv)
    table = {m["joint"]: m for m in mimic_joints}
    for jid in range(1, full.njoints):
        name = full.names[jid]
        k_full = full.joints[jid].idx_v
        if name in table:
            m = table[name]
            primary = model.joints[model.getJointId(m["primary"])]
            g[k_full, primary.idx_v] = m["multiplier"]
            offset[k_full] = m["offset"]
        else:
            g[k_full, model.joints[model.getJointId(name)].idx_v] = 1.0
    return g, offset


def angles(model, q):
    """q with each continuous joint's (cos, sin) as one angle."""
    out = []
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.nq == 2 and j.nv == 1:
            out.append(float(np.arctan2(q[j.idx_q + 1], q[j.idx_q])))
        elif j.nq > 0:
            out.extend(q[j.idx_q : j.idx_q + j.nq])
    return np.array(out)


def recompute(ref):
    urdf = os.path.join(HERE, ref["urdf_file"])
    model = pin.buildModelFromUrdf(urdf, mimic=True)
    full = pin.buildModelFromUrdf(urdf)
    data, data_full = model.createData(), full.createData()
    s = ref["sampling"]
    seed = (20251222 + zlib.crc32(f"{ref['group']}/{ref['robot']}".encode())) % 2**32
    assert seed == s["seed"], (seed, s["seed"])
    pin.seed(seed)
    lower, upper = np.array(s["lower"]), np.array(s["upper"])
    qs = [pin.randomConfiguration(model, lower, upper) for _ in range(s["n_cases"])]
    rng = np.random.default_rng(seed)
    g, offset = g_matrix(model, full, ref["mimic_joints"])
    cases = []
    for c in range(s["n_cases"]):
        v, a = rng.standard_normal(model.nv), rng.standard_normal(model.nv)
        tau = 10.0 * rng.standard_normal(model.nv)
        stored = ref["cases"][c]
        q = np.array(stored["q"])
        v_s, a_s, tau_s = (np.array(stored[k]) for k in ("v", "a", "tau"))
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        nle = pin.nonLinearEffects(model, data, q, v_s)
        q_full_angle = g @ angles(model, q) + offset
        q_full = np.array(q_full_angle)  # the Panda has no continuous joint (README)
        cases.append(
            {
                "q": qs[c],
                "q_angle": angles(model, q),
                "v": v,
                "a": a,
                "tau": tau,
                "rnea": pin.rnea(model, data, q, v_s, a_s),
                "M": m,
                "nle": nle,
                "g": pin.computeGeneralizedGravity(model, data, q),
                "forward_dynamics": np.linalg.solve(m, tau_s - nle),
                "q_full": q_full,
                "q_full_angle": q_full_angle,
                "v_full": g @ v_s,
                "a_full": g @ a_s,
            }
        )
        # the independent-joint model agrees through G (the README's identities)
        tau_full = pin.rnea(full, data_full, q_full, g @ v_s, g @ a_s)
        assert np.abs(g.T @ tau_full - cases[-1]["rnea"]).max() <= 1e-9 * max(1.0, np.abs(tau_full).max())
    return {"G": g, "offset_full": offset}, cases


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--write", action="store_true")
    p.add_argument("--check", action="store_true")
    args = p.parse_args()
    index = json.load(open(os.path.join(HERE, "index.json")))
    worst_all = 0.0
    for entry in index["robots"]:
        path = os.path.join(HERE, entry["file"])
        ref = json.load(open(path))
        top, cases = recompute(ref)
        worst = {}
        for key, value in top.items():
            e = np.abs(np.asarray(value) - np.asarray(ref[key])).max() / max(1.0, np.abs(ref[key]).max())
            worst[key] = e
        for c, case in enumerate(cases):
            for key, value in case.items():
                r = np.asarray(ref["cases"][c][key], dtype=float)
                value = np.asarray(value, dtype=float)
                if value.shape != r.shape:
                    print(f"{entry['robot']}: case {c} {key}: shape {value.shape} != {r.shape}")
                    sys.exit(1)
                e = np.abs(value - r).max() / max(1.0, np.abs(r).max()) if r.size else 0.0
                worst[key] = max(worst.get(key, 0.0), e)
        for key, e in worst.items():
            print(f"{entry['robot']:8} {key:18} {e:.1e}")
            worst_all = max(worst_all, e)
        if args.write:
            for key, value in top.items():
                ref[key] = lst(value)
            for c, case in enumerate(cases):
                for key, value in case.items():
                    ref["cases"][c][key] = lst(value)
            text = json.dumps(ref, indent=1)
            open(path, "w").write(text)
            entry["bytes"] = len(text.encode())
    if args.write:
        open(os.path.join(HERE, "index.json"), "w").write(json.dumps(index, indent=1))
    if worst_all > TOL:
        print(f"largest relative difference {worst_all:.1e} > {TOL:.0e}")
        sys.exit(1)


if __name__ == "__main__":
    main()
