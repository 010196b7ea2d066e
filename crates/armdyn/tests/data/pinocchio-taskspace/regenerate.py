#!/usr/bin/env python3
"""Recompute (or check) the task-space quantities of this folder with Pinocchio.

Every <robot>.json keeps its sampled states (q, q_angle, v, a: drawn as its ``sampling`` field
says) and its model metadata; this script recomputes, for each state, every quantity from them
with Pinocchio (``pip install pin``, 4.1.0 as the files record) on the URDFs of
``crates/armdyn/robots/`` (byte for byte the ones the data was computed on, see README.md):

  oMf, jacobian, velocity, acceleration, classical_acceleration, jacobian_time_variation (LOCAL,
  WORLD, LOCAL_WORLD_ALIGNED as FIELDS.md lists them), M, jacobian_singular_values,
  jacobian_sigma_min, Lambda_inv, Lambda (null unless sigma_min > sigma_min_threshold),
  parent_joint_jacobian_lwa, parent_joint_kinematic_hessian_lwa (re-indexed: FIELDS.md,
  Pitfall 1).

  python regenerate.py           rewrite those fields of every <robot>.json in place
  python regenerate.py --check   write nothing; print per robot the largest difference of each
                                 quantity from the stored one; exit 1 if any exceeds 1e-12
                                 (relative where |x| > 1; Lambda, the inverse of a matrix with
                                 condition number up to 1e7, relative to its largest entry: 1e-6)

Run from anywhere; only this folder and crates/armdyn/robots/ are read.
"""
import argparse
import json
import os
import sys

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
ROBOTS = os.path.normpath(os.path.join(HERE, "..", "..", "..", "robots"))
TOL = 1e-12
LAMBDA_TOL = 1e-6
FRAMES = {
    "LOCAL": pin.ReferenceFrame.LOCAL,
    "WORLD": pin.ReferenceFrame.WORLD,
    "LOCAL_WORLD_ALIGNED": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}


def quantities(model, data, frame_id, joint_id, q, v, a, threshold):
    """Every stored quantity of one state, as FIELDS.md defines it."""
    nv = model.nv
    out = {}
    pin.forwardKinematics(model, data, q, v, a)
    pin.updateFramePlacements(model, data)
    oMf = data.oMf[frame_id]
    out["oMf"] = {"translation": oMf.translation.tolist(), "rotation": oMf.rotation.tolist()}
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    out["jacobian"] = {n: pin.getFrameJacobian(model, data, frame_id, f).tolist() for n, f in FRAMES.items()}
    pin.forwardKinematics(model, data, q, v, a)
    out["velocity"] = {n: pin.getFrameVelocity(model, data, frame_id, f).vector.tolist() for n, f in FRAMES.items()}
    out["acceleration"] = {
        n: pin.getFrameAcceleration(model, data, frame_id, f).vector.tolist() for n, f in FRAMES.items()
    }
    out["classical_acceleration"] = {
        n: pin.getFrameClassicalAcceleration(model, data, frame_id, FRAMES[n]).vector.tolist()
        for n in ("LOCAL", "LOCAL_WORLD_ALIGNED")
    }
    pin.computeJointJacobiansTimeVariation(model, data, q, v)
    pin.updateFramePlacements(model, data)
    out["jacobian_time_variation"] = {
        n: pin.getFrameJacobianTimeVariation(model, data, frame_id, f).tolist() for n, f in FRAMES.items()
    }
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    out["M"] = M.tolist()
    J = np.array(out["jacobian"]["LOCAL_WORLD_ALIGNED"])
    s = np.linalg.svd(J, compute_uv=False)
    out["jacobian_singular_values"] = s[: min(6, nv)].tolist()
    sigma_min = float(s[5]) if nv >= 6 else 0.0
    out["jacobian_sigma_min"] = sigma_min
    Minv = pin.computeMinverse(model, data, q)
    Minv = np.triu(Minv) + np.triu(Minv, 1).T
    lambda_inv = J @ Minv @ J.T
    lambda_inv = 0.5 * (lambda_inv + lambda_inv.T)
    out["Lambda_inv"] = lambda_inv.tolist()
    if sigma_min > threshold:
        lam = np.linalg.inv(lambda_inv)
        out["Lambda"] = (0.5 * (lam + lam.T)).tolist()
    else:
        out["Lambda"] = None
    pin.computeJointJacobians(model, data, q)
    out["parent_joint_jacobian_lwa"] = pin.getJointJacobian(
        model, data, joint_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    ).tolist()
    pin.computeJointKinematicHessians(model, data, q)
    h = pin.getJointKinematicHessian(model, data, joint_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    out["parent_joint_kinematic_hessian_lwa"] = np.asarray(h).reshape(-1).reshape((6, nv, nv), order="F").tolist()
    return out


def difference(stored, fresh, relative_to_largest=False):
    """The largest difference of two nested lists (relative where |x| > 1, or to the largest entry)."""
    if stored is None or fresh is None:
        return 0.0 if stored is None and fresh is None else float("inf")
    if isinstance(stored, dict):
        return max(difference(stored[k], fresh[k], relative_to_largest) for k in stored)
    x, y = np.asarray(stored, dtype=float), np.asarray(fresh, dtype=float)
    if x.shape != y.shape:
        return float("inf")
    if relative_to_largest:
        return float(np.max(np.abs(x - y)) / max(1.0, float(np.max(np.abs(x)))))
    return float(np.max(np.abs(x - y) / np.maximum(1.0, np.abs(x))))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="compare, write nothing")
    args = parser.parse_args()
    worst_ok = True
    files = sorted(f for f in os.listdir(HERE) if f.endswith(".json") and f != "index.json")
    for name in files:
        path = os.path.join(HERE, name)
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
        urdf = os.path.join(ROBOTS, os.path.basename(doc["urdf_file"]))
        model = pin.buildModelFromUrdf(urdf)
        data = model.createData()
        frame = doc["frame"]
        frame_id = model.getFrameId(frame["name"], getattr(pin.FrameType, frame["type"]))
        joint_id = model.getJointId(frame["parent_joint"])
        assert frame_id == frame["id"] and joint_id == frame["parent_joint_id"], f"{name}: frame or joint ids differ"
        worst = {}
        for case in doc["cases"]:
            q, v, a = (np.array(case[k]) for k in ("q", "v", "a"))
            fresh = quantities(model, data, frame_id, joint_id, q, v, a, doc["sigma_min_threshold"])
            for key, value in fresh.items():
                d = difference(case[key], value, relative_to_largest=(key == "Lambda"))
                worst[key] = max(worst.get(key, 0.0), d)
                if not args.check:
                    case[key] = value
        bad = {k: d for k, d in worst.items() if d > (LAMBDA_TOL if k == "Lambda" else TOL)}
        worst_ok &= not bad
        print(f"{doc['robot']}: worst {max(worst.values()):.1e} ({max(worst, key=worst.get)})"
              + (f"; over the tolerance: {bad}" if bad else ""))
        if not args.check:
            with open(path, "w", encoding="utf-8") as f:
                json.dump(doc, f, indent=1)
                f.write("\n")
    if args.check and not worst_ok:
        sys.exit(1)


if __name__ == "__main__":
    main()
