#!/usr/bin/env python3
"""Regenerate (or check) the Pinocchio reference data of armdyn.

Reads the URDFs from the installed example-robot-data wheel (its cmeel prefix,
``share/example-robot-data``), copies the ten of them verbatim into ``crates/armdyn/robots/``,
writes ``panda_fixed_fingers.urdf`` (the Panda with its two finger joints made ``fixed``), and
recomputes with Pinocchio (``pin``) the files of this folder:

  <robot>.json              model data and 20 random states with M, C, g, nle, rnea, aba, ...
  derivatives/<robot>.json  dtau_dq, dtau_dv, ddq_dq, ddq_dv, ddq_dtau, dg_dq, regressor
  index.json                the robots

The states, keys and JSON layout are those documented in README.md and inside the files.

  python regenerate.py            write the files (into the repository)
  python regenerate.py --out DIR  write them under DIR instead (DIR/tests/data/pinocchio/,
                                  DIR/robots/: the layout of crates/armdyn/)
  python regenerate.py --check    write nothing; compare with the files in the repository (or
                                  under --out DIR) and print, per robot and quantity, the largest
                                  absolute and relative difference. Exit status 1 if keys or
                                  structure differ, a URDF differs, or a number differs by more than
                                  1e-12 (relative where |x| > 1).

With the versions of requirements.txt (Python 3.11, Linux x86_64) the output is byte-identical to
the vendored files. Notes on that:
  * Two strings name the peer script that first produced the data, make_reference.py, not this one:
    the ``generator`` field of <robot>.json and the header comment of panda_fixed_fingers.urdf.
    They are kept for byte identity.
  * The stored self-check residuals (``consistency_max_abs``, ``self_check_max``: finite differences,
    M @ a, a LAPACK solve) depend on the order of floating-point operations, so keep the arithmetic
    as it is when editing. The solve also depends on the OpenBLAS kernels numpy picks for the CPU:
    the files come from an AMD Zen machine, and with the AVX-512 kernels of an Intel Xeon,
    ``aba_vs_Minv_rel`` (a residual of about 1e-15) moves by up to 5e-16 for 6 robots. The script
    therefore sets OPENBLAS_CORETYPE=Haswell (the kernels OpenBLAS also uses on Zen) unless the
    variable is already set. Pinocchio's own results (M, C, rnea, the derivatives, ...) do not go
    through BLAS and do not change.
"""
import argparse
import json
import math
import os
import platform
import re
import sys
import xml.etree.ElementTree as ET
import zlib
from importlib import metadata

if platform.machine() in ("x86_64", "AMD64"):  # before numpy loads OpenBLAS: see the docstring
    os.environ.setdefault("OPENBLAS_CORETYPE", "Haswell")
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
CRATE = os.path.normpath(os.path.join(HERE, "..", "..", ".."))  # crates/armdyn
DATA_DIR = os.path.join("tests", "data", "pinocchio")  # relative to the crate
URDF_DIR = "robots"
N_CASES = 20
SEED_BASE = 20240917
TOL = 1e-12
GENERATOR = "make_reference.py"  # provenance string of the vendored files (see the docstring)

# name: (URDF in example-robot-data, tip frame, joints made fixed)
ROBOTS = {
    "double_pendulum": ("robots/double_pendulum_description/urdf/double_pendulum_simple.urdf", "link3", []),
    "double_pendulum_mesh": ("robots/double_pendulum_description/urdf/double_pendulum.urdf", None, []),
    "finger_edu": ("robots/finger_edu_description/robots/finger_edu.urdf", "finger_tip_link", []),
    "ur5": ("robots/ur_description/urdf/ur5_robot.urdf", "tool0", []),
    "ur10": ("robots/ur_description/urdf/ur10_robot.urdf", "tool0", []),
    "panda": ("robots/panda_description/urdf/panda.urdf", "panda_hand_tcp",
              ["panda_finger_joint1", "panda_finger_joint2"]),
    "xarm7": ("robots/xarm_description/urdf/xarm7.urdf", "link_eef", []),
    "talos_left_arm": ("robots/talos_data/robots/talos_left_arm.urdf", None, []),
    "z1": ("robots/z1_description/urdf/z1.urdf", None, []),
    "kinova": ("robots/kinova_description/robots/kinova.urdf", "j2s6s200_end_effector", []),
}

JOINT_ORDER = ("Pinocchio order (depth-first over the kinematic tree = base to tip for these serial chains); "
               "index k of q/v/M rows/cols is joints[k]")
HEADER = {
    "meshes_needed_for_dynamics": False,
    "base": "fixed (root link welded to the world)",
}
CONVENTIONS = {
    "joint_order": JOINT_ORDER,
    "q_convention": "'q' holds one joint angle (rad) / position (m) per dof (length nv); 'q_pinocchio' is "
                    "Pinocchio's configuration vector (length nq): identical for revolute/prismatic joints, "
                    "(cos t, sin t) for URDF 'continuous' joints",
}
PLACEMENT_CONVENTION = ("world_T_frame: p_world = rotation @ p_frame + translation; "
                        "rotation given row-major as 3 rows")
SAMPLING_RNG = ("numpy.random.default_rng(seed); per case in order: q per joint, v~N(0,1)^nv, a~N(0,1)^nv, "
                "tau~N(0,10^2)^nv")
SAMPLING_Q = "uniform in [lower, upper] from the URDF; [-pi, pi] for continuous joints or when upper <= lower"
QUANTITIES = {
    "M": "joint-space inertia matrix (pinocchio.crba, lower triangle filled from upper)",
    "C": "Coriolis matrix pinocchio.computeCoriolisMatrix: C v = nle - g, Mdot - 2C skew; "
         "equals the Christoffel-symbol C",
    "g": "generalized gravity pinocchio.computeGeneralizedGravity",
    "nle": "pinocchio.nonLinearEffects = C v + g",
    "rnea": "pinocchio.rnea(q, v, a) = M a + C v + g (no friction)",
    "aba": "pinocchio.aba(q, v, tau) = M^-1 (tau - nle) (no friction)",
    "aba_viscous": "pinocchio.aba(q, v, tau - damping*v): forward dynamics with URDF <dynamics damping> "
                   "as viscous friction",
    "kinetic_energy": "0.5 v^T M v",
    "potential_energy": "pinocchio.computePotentialEnergy = -sum_i m_i gravity . c_i "
                        "(world COM of each moving body)",
    "ee_joint_placement": "data.oMi of the last joint",
    "tip_frame_placement": "data.oMf of tip_frame (absent when tip_frame is null)",
}
PARAMETERS_CONVENTION = ("per moving body (Pinocchio joint 1..n, fixed links merged), "
                         "[m, m*c_x, m*c_y, m*c_z, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] in the joint frame, "
                         "inertia about the joint-frame origin")
REGRESSOR_CONVENTION = "tau = regressor @ parameters (rnea without friction or armature)"


def erd_root():
    """share/example-robot-data inside the installed wheel."""
    dist = metadata.distribution("example-robot-data")
    xml = next(f for f in dist.files if str(f).endswith("share/example-robot-data/package.xml"))
    return os.path.dirname(str(dist.locate_file(xml)))


def lst(x):
    return np.asarray(x, dtype=float).tolist()


def pose(m):
    return {"translation": lst(m.translation), "rotation": lst(m.rotation)}


def sym(m):
    """Pinocchio fills the upper triangle only."""
    return np.triu(m) + np.triu(m, 1).T


def with_fixed_joints(text, names):
    """The URDF with the named joints turned into fixed joints (only parent, child, origin kept)."""
    root = ET.fromstring(text)
    found = [j for j in root.findall("joint") if j.get("name") in names]
    assert sorted(j.get("name") for j in found) == sorted(names), names
    for j in found:
        j.set("type", "fixed")
        for child in [c for c in j if c.tag not in ("parent", "child", "origin")]:
            j.remove(child)
    return ('<?xml version="1.0" encoding="utf-8"?>\n<!-- Derived from example-robot-data panda.urdf by '
            f'{GENERATOR}: joints {", ".join(names)} turned into fixed joints (== locked at q=0). -->\n'
            + ET.tostring(root, encoding="unicode") + "\n")


def q_of(model, theta):
    """Pinocchio configuration of joint angles: (cos, sin) for continuous joints."""
    q = []
    for jm in model.joints[1:]:
        t = float(theta[jm.idx_v])
        q += [math.cos(t), math.sin(t)] if jm.nq == 2 else [t]
    return np.array(q)


def sample(model, rng):
    theta = np.zeros(model.nv)
    for jm in model.joints[1:]:
        assert jm.nv == 1
        lo, hi = -math.pi, math.pi
        if jm.nq == 1:
            l, u = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
            if np.isfinite(l) and np.isfinite(u) and u > l:
                lo, hi = l, u
        theta[jm.idx_v] = rng.uniform(lo, hi)
    return theta


def mass_matrix(model, data, q):
    return sym(pin.crba(model, data, q).copy())  # a C-ordered copy: M @ a then rounds as for the vendored files


def christoffel(model, data, theta, v, h=1e-6):
    """C from Christoffel symbols and Mdot, with dM/dq by central differences."""
    n = model.nv
    dM = np.zeros((n, n, n))  # dM[i, j, k] = dM_ij / dq_k
    for k in range(n):
        e = np.zeros(n)
        e[k] = h
        dM[:, :, k] = (mass_matrix(model, data, q_of(model, theta + e))
                       - mass_matrix(model, data, q_of(model, theta - e))) / (2 * h)
    gamma = dM + np.einsum("ikj->ijk", dM) - np.einsum("jki->ijk", dM)
    C, Mdot = 0, 0
    for k in range(n):  # accumulate in k order (the stored residuals depend on it)
        C = C + 0.5 * gamma[:, :, k] * v[k]
        Mdot = Mdot + dM[:, :, k] * v[k]
    return C, Mdot


def amax(x):
    return float(np.abs(x).max())


def compute(name, root):
    """(reference doc, derivatives doc, {urdf file name: text})."""
    rel, tip, fixed = ROBOTS[name]
    with open(os.path.join(root, rel), "rb") as f:
        text = f.read().decode("utf-8")  # verbatim (double_pendulum.urdf has CRLF line ends)
    used_name, used = os.path.basename(rel), text
    urdfs = {used_name: text}
    if fixed:
        used_name, used = name + "_fixed_fingers.urdf", with_fixed_joints(text, fixed)
        urdfs[used_name] = used
    model = pin.buildModelFromXML(used)
    if fixed:  # fixing the joints is locking them at q = 0
        full = pin.buildModelFromXML(text)
        red = pin.buildReducedModel(full, [full.getJointId(j) for j in fixed], pin.neutral(full))
        assert (red.nq, red.nv) == (model.nq, model.nv)
        for a, b in zip(red.inertias, model.inertias):
            assert np.allclose(a.matrix(), b.matrix(), atol=1e-12)
        for a, b in zip(red.jointPlacements, model.jointPlacements):
            assert np.allclose(a.homogeneous, b.homogeneous, atol=1e-12)
    assert all(model.parents[i] == i - 1 for i in range(1, model.njoints)), "serial chains only"
    data, ddata = model.createData(), model.createData()
    tip_id = model.getFrameId(tip) if tip else None
    assert tip is None or model.existFrame(tip)

    xml = ET.fromstring(used)
    urdf_joints = {j.get("name"): j for j in xml.findall("joint")}
    joints = []
    for j in range(1, model.njoints):
        jm, I, uj = model.joints[j], model.inertias[j], urdf_joints[model.names[j]]
        axis = uj.find("axis")
        iq, iv = jm.idx_q, jm.idx_v
        joints.append({
            "name": model.names[j], "pinocchio_type": jm.shortname(), "urdf_type": uj.get("type"),
            "urdf_axis": [float(s) for s in axis.get("xyz").split()] if axis is not None else None,
            "parent": int(model.parents[j]), "idx_q": iq, "nq": jm.nq, "idx_v": iv, "nv": jm.nv,
            "lower": float(model.lowerPositionLimit[iq]) if jm.nq == 1 else None,
            "upper": float(model.upperPositionLimit[iq]) if jm.nq == 1 else None,
            "velocity_limit": float(model.velocityLimit[iv]), "effort_limit": float(model.upperEffortLimit[iv]),
            "damping": float(model.damping[iv]), "coulomb_friction": float(model.friction[iv]),
            "armature": float(model.armature[iv]), "placement": pose(model.jointPlacements[j]),
            "body_mass": float(I.mass), "body_com": lst(I.lever), "body_inertia_about_com": lst(I.inertia),
        })

    seed = (SEED_BASE + zlib.crc32(name.encode())) % 2**32
    rng = np.random.default_rng(seed)
    params = np.concatenate([I.toDynamicParameters() for I in model.inertias[1:]])
    cases, dcases = [], []
    check = dict.fromkeys(["rnea_vs_Ma_Cv_g", "nle_vs_Cv_g", "aba_vs_Minv_rel", "C_vs_christoffel",
                           "Mdot_minus_2C_skew"], 0.0)
    dcheck = dict.fromkeys(["dtau_fd", "ddq_fd", "regressor"], 0.0)
    for _ in range(N_CASES):
        theta = sample(model, rng)
        q = q_of(model, theta)
        v, a = rng.normal(0.0, 1.0, model.nv), rng.normal(0.0, 1.0, model.nv)
        tau = rng.normal(0.0, 10.0, model.nv)

        M = mass_matrix(model, data, q)
        C = pin.computeCoriolisMatrix(model, data, q, v).copy()
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        nle = pin.nonLinearEffects(model, data, q, v).copy()
        rnea = pin.rnea(model, data, q, v, a).copy()
        aba = pin.aba(model, data, q, v, tau).copy()
        case = {"q": lst(theta), "q_pinocchio": lst(q), "v": lst(v), "a": lst(a), "tau": lst(tau),
                "M": lst(M), "C": lst(C), "g": lst(g), "nle": lst(nle), "rnea": lst(rnea), "aba": lst(aba),
                "aba_viscous": lst(pin.aba(model, data, q, v, tau - np.array(model.damping) * v)),
                "kinetic_energy": float(pin.computeKineticEnergy(model, data, q, v)),
                "potential_energy": float(pin.computePotentialEnergy(model, data, q))}
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        case["ee_joint_placement"] = pose(data.oMi[model.njoints - 1])
        if tip_id is not None:
            case["tip_frame_placement"] = pose(data.oMf[tip_id])
        cases.append(case)

        Cc, Mdot = christoffel(model, data, theta, v)
        S = Mdot - 2 * C
        for key, r in [("rnea_vs_Ma_Cv_g", amax(M @ a + C @ v + g - rnea)),
                       ("nle_vs_Cv_g", amax(C @ v + g - nle)),
                       ("aba_vs_Minv_rel", amax(np.linalg.solve(M, tau - nle) - aba) / amax(aba)),
                       ("C_vs_christoffel", amax(Cc - C)), ("Mdot_minus_2C_skew", amax(S + S.T))]:
            check[key] = max(check[key], r)

        # derivatives, on their own Data, from the states as stored
        q, v, a, tau = (np.array(case[k]) for k in ("q_pinocchio", "v", "a", "tau"))
        dtau_dq, dtau_dv, _ = (x.copy() for x in pin.computeRNEADerivatives(model, ddata, q, v, a))
        ddq_dq, ddq_dv, minv = (x.copy() for x in pin.computeABADerivatives(model, ddata, q, v, tau))
        dg_dq = pin.computeGeneralizedGravityDerivatives(model, ddata, q).copy()
        Y = pin.computeJointTorqueRegressor(model, ddata, q, v, a).copy()
        h = 1e-6
        fd_tau, fd_ddq = np.zeros((model.nv, model.nv)), np.zeros((model.nv, model.nv))
        for k in range(model.nv):
            dq = np.zeros(model.nv)
            dq[k] = h
            qp, qm = pin.integrate(model, q, dq), pin.integrate(model, q, -dq)
            fd_tau[:, k] = (pin.rnea(model, ddata, qp, v, a) - pin.rnea(model, ddata, qm, v, a)) / (2 * h)
            fd_ddq[:, k] = (pin.aba(model, ddata, qp, v, tau) - pin.aba(model, ddata, qm, v, tau)) / (2 * h)
        for key, r in [("dtau_fd", amax(fd_tau - dtau_dq) / max(1.0, amax(dtau_dq))),
                       ("ddq_fd", amax(fd_ddq - ddq_dq) / max(1.0, amax(ddq_dq))),
                       ("regressor", amax(Y @ params - pin.rnea(model, ddata, q, v, a)))]:
            dcheck[key] = max(dcheck[key], r)
        dcases.append({"dtau_dq": lst(dtau_dq), "dtau_dv": lst(dtau_dv), "ddq_dq": lst(ddq_dq),
                       "ddq_dv": lst(ddq_dv), "ddq_dtau": lst(sym(minv)), "dg_dq": lst(dg_dq),
                       "regressor": lst(Y)})

    meshes = sorted({m.get("filename") for m in xml.iter("mesh")})
    versions = {"pinocchio_version": pin.__version__,
                "example_robot_data_version": metadata.version("example-robot-data")}
    ref = {
        "robot": name, "generator": GENERATOR, **versions,
        "urdf_source": rel, "urdf_file": "urdf/" + used_name, "urdf_original_copy": "urdf/" + os.path.basename(rel),
        "urdf_modification": f"joints {', '.join(fixed)} changed to type=fixed (== locked at q=0)" if fixed else None,
        "urdf_mesh_references": len(meshes), "urdf_mesh_files": meshes, **HEADER,
        "nq": model.nq, "nv": model.nv, "njoints": model.njoints - 1, "gravity": lst(model.gravity.linear),
        **CONVENTIONS, "ee_joint": model.names[model.njoints - 1], "tip_frame": tip,
        "placement_convention": PLACEMENT_CONVENTION,
        "sampling": {"n_cases": N_CASES, "seed": seed, "rng": SAMPLING_RNG, "q": SAMPLING_Q},
        "quantities": QUANTITIES, "consistency_max_abs": check, "joints": joints, "cases": cases,
    }
    der = {
        "robot": name, "pinocchio_version": pin.__version__,
        "states": f"the cases of ../{name}.json, same order (q_pinocchio, v, a, tau)",
        "joint_order": JOINT_ORDER, "parameters": lst(params), "parameters_convention": PARAMETERS_CONVENTION,
        "regressor_convention": REGRESSOR_CONVENTION, "self_check_max": dcheck, "cases": dcases,
    }
    return ref, der, urdfs


def diff(new, old, where, numbers, problems):
    """Walk two JSON values; numbers[quantity] = [max abs, max rel]; structural problems listed."""
    if isinstance(old, dict) and isinstance(new, dict):
        if list(new) != list(old):
            problems.append(f"{where}: keys {list(new)} != {list(old)}")
        for k in [k for k in new if k in old]:
            diff(new[k], old[k], f"{where}.{k}" if where else k, numbers, problems)
    elif isinstance(old, list) and isinstance(new, list):
        if len(new) != len(old):
            problems.append(f"{where}: length {len(new)} != {len(old)}")
        for i, (x, y) in enumerate(zip(new, old)):
            diff(x, y, f"{where}[{i}]", numbers, problems)
    elif {type(new), type(old)} <= {int, float} and float in {type(new), type(old)}:  # not bool
        d = abs(new - old)
        parts = re.sub(r"\[\d+\]", "", where).split(".")  # quantity: cases.<key>, or the top-level key
        q = numbers.setdefault(".".join(parts[:2]) if parts[0] == "cases" else parts[0], [0.0, 0.0])
        q[0] = max(q[0], d)
        if abs(old) > 1:
            q[1] = max(q[1], d / abs(old))
        if not (d / abs(old) if abs(old) > 1 else d) <= TOL:  # NaN fails too
            problems.append(f"{where}: {new!r} != {old!r}")
    elif type(new) is not type(old) or new != old:
        problems.append(f"{where}: {new!r} != {old!r}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with the files under --out, write nothing")
    ap.add_argument("--out", metavar="DIR", default=CRATE,
                    help="write (or --check) DIR/tests/data/pinocchio and DIR/robots (default: crates/armdyn)")
    args = ap.parse_args()
    root = erd_root()
    print(f"pinocchio {pin.__version__}, example-robot-data {metadata.version('example-robot-data')} ({root}), "
          f"numpy {np.__version__}")

    files = {}  # path relative to the crate: text
    index = []
    for name in ROBOTS:
        ref, der, urdfs = compute(name, root)
        files[os.path.join(DATA_DIR, name + ".json")] = json.dumps(ref, indent=1)
        files[os.path.join(DATA_DIR, "derivatives", name + ".json")] = json.dumps(der, indent=1)
        files.update({os.path.join(URDF_DIR, f): t for f, t in urdfs.items()})
        index.append({k: ref[k] for k in ("robot", "urdf_source", "urdf_file", "urdf_modification", "nq", "nv",
                                          "urdf_mesh_references", "ee_joint", "tip_frame")})
        print(f"{name:22s} nq={ref['nq']} nv={ref['nv']} "
              + " ".join(f"{k}={v:.1e}" for k, v in {**ref["consistency_max_abs"], **der["self_check_max"]}.items()))
    files[os.path.join(DATA_DIR, "index.json")] = json.dumps(
        {"pinocchio_version": pin.__version__, "example_robot_data_version": metadata.version("example-robot-data"),
         "robots": index}, indent=1)

    if not args.check:
        for rel, text in files.items():
            path = os.path.join(args.out, rel)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w", encoding="utf-8", newline="\n") as f:
                f.write(text)
        print(f"wrote {len(files)} files under {args.out}")
        return 0

    failed = False
    identical = 0
    for rel, text in files.items():
        path = os.path.join(args.out, rel)
        if not os.path.exists(path):
            print(f"{rel}: MISSING in the repository")
            failed = True
            continue
        with open(path, encoding="utf-8", newline="") as f:
            old = f.read()
        if old == text:
            identical += 1
        if rel.endswith(".urdf"):
            print(f"{rel}: {'byte-identical' if old == text else 'DIFFERS from the generated URDF'}")
            failed |= old != text
            continue
        numbers, problems = {}, []
        diff(json.loads(text), json.loads(old), "", numbers, problems)
        print(f"{rel}: {'byte-identical' if old == text else 'NOT byte-identical'}, "
              f"{len(problems)} problem(s)")
        for q, (d, r) in numbers.items():
            print(f"    {q:32s} max abs {d:.1e}  max rel (|x|>1) {r:.1e}")
        for p in problems[:20]:
            print("    " + p)
        failed |= bool(problems)
    print(f"{identical} of {len(files)} files byte-identical; "
          + ("FAIL: differences above 1e-12 or in structure" if failed else "OK: all within 1e-12"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
