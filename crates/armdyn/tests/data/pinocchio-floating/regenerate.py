#!/usr/bin/env python3
"""Recompute (or check) the floating-base Pinocchio reference data of this folder.

For each robot of index.json the model is built as README.md says,
``pinocchio.buildModelFromUrdf("urdf/<robot>.urdf", pinocchio.JointModelFreeFlyer())``, and every
stored per-case quantity (rnea, M, nle, g, C, aba, energies, com, Ag, hg, rnea_fext, aba_fext, the
derivatives, Minv, integrate_q_v, difference_q_q2, base_rotation, q_angle) and the top-level
``neutral`` are recomputed with Pinocchio from the stored inputs of each case (q, v, a, tau, fext, q2).
The inputs themselves are redrawn from the documented seed procedure (README "Sampling") and compared
with the stored ones, so the draw is checked too.

  python regenerate.py            same as --check
  python regenerate.py --check    write nothing; print per robot and field the largest difference,
                                  absolute and relative to max(1, max|ref|) (per case and field);
                                  exit status 1 if any relative difference exceeds 1e-12 or a shape
                                  differs
  python regenerate.py --write    put the recomputed values into <robot>.json (everything else, e.g.
                                  the joint table and ``consistency_max_abs``, is kept as stored) and
                                  update the file sizes in index.json

With Pinocchio 4.1.0 and numpy 2.4.6 (PyPI ``pin``, ``numpy``) --write leaves the files byte-identical.
The stored ``consistency_max_abs`` (the peer generator's self-checks, make_reach.py) are not recomputed.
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
INPUTS = ("q", "q2", "v", "a", "tau", "fext")


def lst(x):
    return np.asarray(x, dtype=float).tolist()


def sym(m):
    """Pinocchio fills the upper triangle only."""
    return np.triu(m) + np.triu(m, 1).T


def q_angle(model, q):
    """q with every continuous joint's (cos t, sin t) replaced by t."""
    out = []
    for jm in model.joints[1:]:
        x = q[jm.idx_q:jm.idx_q + jm.nq]
        out += [float(np.arctan2(x[1], x[0]))] if (jm.nq, jm.nv) == (2, 1) else list(x)
    return np.array(out)


def redraw(model, doc):
    """The inputs of every case, drawn again as README "Sampling" says."""
    s = doc["sampling"]
    seed = (20251222 + zlib.crc32(f"{doc['group']}/{doc['robot']}".encode())) % 2**32
    assert seed == s["seed"], (seed, s["seed"])
    lo, hi = np.array(s["lower"]), np.array(s["upper"])
    pin.seed(seed)  # all configurations first: q, q2 per case
    qs = [(pin.randomConfiguration(model, lo, hi), pin.randomConfiguration(model, lo, hi))
          for _ in range(s["n_cases"])]
    rng = np.random.default_rng(seed)
    cases = []
    for q, q2 in qs:
        v, a = rng.normal(0.0, 1.0, model.nv), rng.normal(0.0, 1.0, model.nv)
        tau = rng.normal(0.0, 10.0, model.nv)
        fext = rng.normal(0.0, 1.0, (model.njoints - 1, 6))  # joint by joint, [force, torque]
        cases.append(dict(zip(INPUTS, (q, q2, v, a, tau, fext))))
    return cases


def compute(model, case, scale):
    """Every stored per-case output, from the stored inputs of one case."""
    data = model.createData()
    q, q2, v, a, tau, fext = (np.array(case[k], dtype=float) for k in INPUTS)
    forces = pin.StdVec_Force()
    forces.append(pin.Force.Zero())  # the universe: ignored by Pinocchio, not stored
    for f in fext:
        forces.append(pin.Force(f[:3], f[3:]))
    out = {"q_angle": q_angle(model, q)}
    pin.forwardKinematics(model, data, q)
    out["base_rotation"] = data.oMi[1].rotation.copy()
    out["rnea"] = pin.rnea(model, data, q, v, a).copy()
    out["M"] = sym(pin.crba(model, data, q))
    out["nle"] = pin.nonLinearEffects(model, data, q, v).copy()
    out["g"] = pin.computeGeneralizedGravity(model, data, q).copy()
    out["C"] = pin.computeCoriolisMatrix(model, data, q, v).copy()
    out["aba"] = pin.aba(model, data, q, v, tau).copy()
    out["kinetic_energy"] = float(pin.computeKineticEnergy(model, data, q, v))
    out["potential_energy"] = float(pin.computePotentialEnergy(model, data, q))
    out["com"] = pin.centerOfMass(model, data, q).copy()
    out["Ag"] = pin.computeCentroidalMap(model, data, q).copy()
    out["hg"] = pin.computeCentroidalMomentum(model, data, q, v).vector.copy()
    out["rnea_fext"] = pin.rnea(model, data, q, v, a, forces).copy()
    out["aba_fext"] = pin.aba(model, data, q, v, tau, forces).copy()
    dtau_dq, dtau_dv, _ = (x.copy() for x in pin.computeRNEADerivatives(model, data, q, v, a))
    ddq_dq, ddq_dv, minv = (x.copy() for x in pin.computeABADerivatives(model, data, q, v, tau))
    out.update(dtau_dq=dtau_dq, dtau_dv=dtau_dv, ddq_dq=ddq_dq, ddq_dv=ddq_dv, Minv=sym(minv))
    out["integrate_q_v"] = pin.integrate(model, q, scale * v)
    out["difference_q_q2"] = pin.difference(model, q, q2)
    return out


def compare(new, ref, worst, problems, where):
    """worst[field] = [max abs, max rel to max(1, max|ref|)]; shape mismatches go to problems."""
    for k, x in new.items():
        x, r = np.asarray(x, dtype=float), np.asarray(ref[k], dtype=float)
        w = worst.setdefault(k, [0.0, 0.0])
        if x.shape != r.shape:
            problems.append(f"{where}.{k}: shape {x.shape} != {r.shape}")
            continue
        d = float(np.abs(x - r).max()) if x.size else 0.0
        rel = d / max(1.0, float(np.abs(r).max()) if r.size else 0.0)
        if not rel <= TOL:  # NaN fails too
            problems.append(f"{where}.{k}: max diff {d:.3e} (relative {rel:.3e})")
        w[0], w[1] = max(w[0], d), max(w[1], rel)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="compare with the stored files (the default)")
    mode.add_argument("--write", action="store_true", help="write the recomputed values into the files")
    args = ap.parse_args()
    print(f"pinocchio {pin.__version__}, numpy {np.__version__}")

    index_path = os.path.join(HERE, "index.json")
    with open(index_path, encoding="utf-8") as f:
        index = json.load(f)
    failed = False
    for entry in index["robots"]:
        path = os.path.join(HERE, entry["file"])
        with open(path, encoding="utf-8") as f:
            old_text = f.read()
        doc = json.loads(old_text)
        model = pin.buildModelFromUrdf(os.path.join(HERE, doc["urdf_file"]), pin.JointModelFreeFlyer())
        assert (model.nq, model.nv, model.njoints - 1) == (doc["nq"], doc["nv"], doc["njoints"]), entry["robot"]

        worst, problems = {}, []
        compare({"neutral": pin.neutral(model)}, doc, worst, problems, "neutral")
        for i, (case, drawn) in enumerate(zip(doc["cases"], redraw(model, doc))):
            compare({f"redrawn {k}": drawn[k] for k in INPUTS}, {f"redrawn {k}": case[k] for k in INPUTS},
                    worst, problems, f"cases[{i}]")
            new = compute(model, case, doc["integrate_scale"])
            compare(new, case, worst, problems, f"cases[{i}]")
            if args.write:
                case.update({k: lst(x) if not isinstance(x, float) else x for k, x in new.items()})
        fields = set(worst) - {"neutral"} - {f"redrawn {k}" for k in INPUTS}
        missing = set(doc["cases"][0]) - fields - set(INPUTS)
        if missing:
            problems.append(f"stored fields not recomputed: {sorted(missing)}")

        print(f"{entry['robot']} (nq={model.nq}, nv={model.nv}, {len(doc['cases'])} cases): "
              f"{len(problems)} problem(s)")
        for k, (d, r) in sorted(worst.items(), key=lambda kv: -kv[1][1]):
            print(f"    {k:18s} max abs {d:.2e}   max rel {r:.2e}")
        for p in problems[:20]:
            print("    " + p)
        failed |= bool(problems)

        if args.write:
            doc["neutral"] = lst(pin.neutral(model))
            text = json.dumps(doc, indent=1)
            with open(path, "w", encoding="utf-8", newline="\n") as f:
                f.write(text)
            entry["bytes"] = len(text.encode("utf-8"))
            print(f"    wrote {entry['file']} ({'unchanged' if text == old_text else 'CHANGED'})")
    if args.write:
        with open(index_path, "w", encoding="utf-8", newline="\n") as f:
            f.write(json.dumps(index, indent=1))
        return 0
    print("OK: all within 1e-12" if not failed else "FAIL: differences above 1e-12 or in shape")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
