#!/usr/bin/env python3
"""Regenerate (or check) the MuJoCo reference data of armdyn's MJCF ball and free joints.

For each model below (a MuJoCo Menagerie quadruped on a free joint, vendored verbatim under
``menagerie/``, and two models of armdyn's own under ``synthetic/``), the script

  1. strips what MuJoCo cannot compile without the absent mesh and texture files
     (``regenerate.strip``: every moving body of these models has an explicit ``<inertial>`` or
     primitive geoms, so no mass came from a mesh);
  2. disables everything but the rigid-body dynamics and the armature: contacts, constraints
     (limits, frictionloss, equalities), actuation, springs and dampers (``opt.disableflags``);
  3. for N_STATES random states (qpos, qvel, qacc) and generalized forces ``qfrc_applied``,
     records in MuJoCo's coordinates M (``mj_fullM``, armature included), ``qfrc_bias``
     (C qvel + g, from ``mj_forward``), ``qfrc_inverse`` (``mj_inverse`` at qacc: M qacc + bias)
     and ``qacc_forward``, the ``qacc`` of ``mj_forward`` with ``qfrc_applied``
     (M⁻¹ (qfrc_applied − bias));
  4. for a model with actuators, at the same states with random controls ``ctrl`` (drawn from a
     second generator, so the states above do not change), compiled again with actuation and
     springs on and the bodies' ``gravcomp`` kept (everything else still off): ``actuator_force``
     (per actuator, clamped), ``qfrc_actuator`` (per dof, after ``actuatorfrcrange``),
     ``qfrc_spring`` and ``qfrc_gravcomp``; and per
     ``<key>`` its ``qpos``, ``qvel``, ``ctrl`` (MuJoCo's ``key_*``) with ``qfrc_actuator``,
     ``qfrc_spring`` and ``qfrc_bias`` there (``mj_resetDataKeyframe``, ``mj_forward``).

Output: ``floating/<model>.json`` and ``floating/index.json``.

  python regenerate_floating.py            write the files
  python regenerate_floating.py --check    write nothing; recompute and compare with the files
                                           here (exit status 1 beyond 1e-12, relative where
                                           |x| > 1, or on a structural difference)
"""
import argparse
import json
import math
import os
import sys
import zlib

import mujoco
import numpy as np

from regenerate import strip, write_or_check

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "floating")
N_STATES = 10
SEED_BASE = 20261224
TOL = 1e-12

# name: path under this folder
MODELS = {
    "go2": "menagerie/unitree_go2/go2.xml",
    "ball_arm": "synthetic/ball_arm.xml",
    "free_bodies": "synthetic/free_bodies.xml",
    "floating_actuated": "synthetic/floating_actuated.xml",
}

DISABLED = ("CONTACT", "CONSTRAINT", "ACTUATION", "SPRING", "DAMPER", "FRICTIONLOSS", "LIMIT", "EQUALITY")

CONVENTIONS = {
    "coordinates": "MuJoCo's: qpos quaternions w x y z; a free joint's qpos = (body position in the world, "
                   "quaternion), its qvel = (linear velocity of the body origin in world axes, angular velocity "
                   "in the body frame); a ball joint's qvel = angular velocity in the body frame; forces are the "
                   "duals of qvel",
    "joint_order": "MuJoCo's (depth-first over the bodies, document order) = armdyn's",
    "disabled": "opt.disableflags |= " + " | ".join("mjDSBL_" + f for f in DISABLED) + "; body_gravcomp = 0; "
                "armature kept (it is in M on both sides)",
    "M": "mj_fullM(m, d, M) after mj_forward: the joint-space inertia, armature included (nv x nv)",
    "bias": "qfrc_bias after mj_forward = C(q, qvel) qvel + g(q) in MuJoCo's velocity coordinates",
    "inverse": "qfrc_inverse of mj_inverse at (qpos, qvel, qacc) = M qacc + bias",
    "forward": "qacc of mj_forward with qfrc_applied = qfrc (and no other force) = M^-1 (qfrc - bias)",
    "states": "numpy.random.default_rng((SEED_BASE + crc32(name)) mod 2^32): per joint, hinge q uniform within "
              "its range if limited, else [-pi, pi]; slide [-0.5, 0.5]; ball a unit quaternion (normalised N(0, "
              "I_4)); free position uniform in [-1, 1]^3 and a unit quaternion; qvel, qacc ~ N(0, 1), qfrc ~ N(0, "
              "2^2)",
}

ACTUATED_CONVENTIONS = {
    "actuated": "compiled again with only mjDSBL_ACTUATION and mjDSBL_SPRING dropped from the flags above and "
                "body_gravcomp kept",
    "ctrl": "numpy.random.default_rng((SEED_BASE + 1 + crc32(name)) mod 2^32), per state: each actuator's control "
            "uniform over 1.2 times its ctrlrange (centred) when limited, else N(0, 1)",
    "actuator_force": "actuator_force after mj_forward at (qpos, qvel, ctrl): per actuator, after ctrlrange and "
                      "forcerange",
    "actuator": "qfrc_actuator after mj_forward (per dof, MuJoCo's coordinates; after actuatorfrcrange)",
    "spring": "qfrc_spring after mj_forward",
    "gravcomp": "qfrc_gravcomp after mj_forward (the bodies' gravcomp, not through actuators)",
    "keys": "per <key>: key_qpos, key_qvel, key_ctrl; actuator, spring and bias (qfrc_bias) after "
            "mj_resetDataKeyframe and mj_forward",
}


def compile_model(path, enabled=()):
    spec = mujoco.MjSpec.from_file(path)
    removed = strip(spec)
    m = spec.compile()
    for f in DISABLED:
        if f not in enabled:
            m.opt.disableflags |= getattr(mujoco.mjtDisableBit, "mjDSBL_" + f)
    if "GRAVCOMP" not in enabled:
        m.body_gravcomp[:] = 0
    return m, removed


def controls(m, name):
    rng = np.random.default_rng((SEED_BASE + 1 + zlib.crc32(name.encode())) % 2**32)
    out = []
    for _ in range(N_STATES):
        u = np.zeros(m.nu)
        for a in range(m.nu):
            if m.actuator_ctrllimited[a]:
                lo, hi = m.actuator_ctrlrange[a]
                mid, half = (lo + hi) / 2, 1.2 * (hi - lo) / 2
                u[a] = rng.uniform(mid - half, mid + half)
            else:
                u[a] = rng.standard_normal()
        out.append(u)
    return out


def actuated(path, m_off, name, records):
    """Adds ctrl, actuator_force, actuator and spring to each state's record; returns the keys."""
    m, _ = compile_model(path, enabled=("ACTUATION", "SPRING", "GRAVCOMP"))
    d = mujoco.MjData(m)
    for rec, u in zip(records, controls(m, name)):
        d.qpos[:], d.qvel[:], d.ctrl[:] = rec["qpos"], rec["qvel"], u
        mujoco.mj_forward(m, d)
        rec["ctrl"] = u.tolist()
        rec["actuator_force"] = d.actuator_force.tolist()
        rec["actuator"] = d.qfrc_actuator.tolist()
        rec["spring"] = d.qfrc_spring.tolist()
        rec["gravcomp"] = d.qfrc_gravcomp.tolist()
    keys = []
    for k in range(m.nkey):
        mujoco.mj_resetDataKeyframe(m, d, k)
        mujoco.mj_forward(m, d)
        keys.append({"name": mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_KEY, k), "qpos": m.key_qpos[k].tolist(),
                     "qvel": m.key_qvel[k].tolist(), "ctrl": m.key_ctrl[k].tolist(),
                     "actuator": d.qfrc_actuator.tolist(), "spring": d.qfrc_spring.tolist(),
                     "bias": d.qfrc_bias.tolist()})
    return keys


def unit_quaternion(rng):
    u = rng.standard_normal(4)
    return u / np.linalg.norm(u)


def states(m, name):
    rng = np.random.default_rng((SEED_BASE + zlib.crc32(name.encode())) % 2**32)
    out = []
    for _ in range(N_STATES):
        q = np.zeros(m.nq)
        for j in range(m.njnt):
            a, t = m.jnt_qposadr[j], m.jnt_type[j]
            if t == mujoco.mjtJoint.mjJNT_FREE:
                q[a:a + 3] = rng.uniform(-1.0, 1.0, 3)
                q[a + 3:a + 7] = unit_quaternion(rng)
            elif t == mujoco.mjtJoint.mjJNT_BALL:
                q[a:a + 4] = unit_quaternion(rng)
            elif t == mujoco.mjtJoint.mjJNT_HINGE:
                lo, hi = m.jnt_range[j] if m.jnt_limited[j] else (-math.pi, math.pi)
                q[a] = rng.uniform(lo, hi)
            else:
                q[a] = rng.uniform(-0.5, 0.5)
        v = rng.standard_normal(m.nv)
        acc = rng.standard_normal(m.nv)
        f = 2.0 * rng.standard_normal(m.nv)
        out.append((q, v, acc, f))
    return out


def evaluate(m, name):
    d = mujoco.MjData(m)
    records = []
    for q, v, acc, f in states(m, name):
        d.qpos[:], d.qvel[:], d.qfrc_applied[:] = q, v, 0.0
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        rec = {"qpos": q.tolist(), "qvel": v.tolist(), "qacc": acc.tolist(), "qfrc": f.tolist(),
               "M": M.tolist(), "bias": d.qfrc_bias.tolist()}
        d.qacc[:] = acc
        mujoco.mj_inverse(m, d)
        rec["inverse"] = d.qfrc_inverse.tolist()
        d.qfrc_applied[:] = f
        mujoco.mj_forward(m, d)
        rec["forward"] = d.qacc.tolist()
        records.append(rec)
    return records


def build():
    files = {}
    index = {"mujoco": mujoco.__version__, "numpy": np.__version__, "n_states": N_STATES, "models": {}}
    kinds = {int(mujoco.mjtJoint.mjJNT_FREE): "free", int(mujoco.mjtJoint.mjJNT_BALL): "ball",
             int(mujoco.mjtJoint.mjJNT_HINGE): "hinge", int(mujoco.mjtJoint.mjJNT_SLIDE): "slide"}
    for name, rel in MODELS.items():
        m, removed = compile_model(os.path.join(HERE, rel))
        joints = [[mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j), kinds[int(m.jnt_type[j])]] for j in range(m.njnt)]
        records = evaluate(m, name)
        conventions = dict(CONVENTIONS)
        extra = {}
        if m.nu > 0:
            conventions.update(ACTUATED_CONVENTIONS)
            extra["actuators"] = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in range(m.nu)]
            extra["keys"] = actuated(os.path.join(HERE, rel), m, name, records)
        data = {
            "generator": "regenerate_floating.py", "mujoco": mujoco.__version__, "file": rel,
            "stripped": removed, "conventions": conventions, "joints": joints, "nq": int(m.nq), "nv": int(m.nv),
            "gravity": m.opt.gravity.tolist(), **extra, "states": records,
        }
        files[f"{name}.json"] = json.dumps(data, indent=1) + "\n"
        index["models"][name] = {"file": rel, "nq": int(m.nq), "nv": int(m.nv), "stripped": removed}
        if m.nu > 0:
            index["models"][name]["nu"] = int(m.nu)
    files["index.json"] = json.dumps(index, indent=1) + "\n"
    return files


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    return write_or_check(build(), OUT, args.check, "floating/")


if __name__ == "__main__":
    sys.exit(main())
