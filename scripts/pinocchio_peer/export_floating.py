#!/usr/bin/env python3
"""Write Pinocchio's parsed floating-base models as model text files for the peer's
`bench_pin_native32` build (the format of ../shared/peer/export_models.py, with the root
joint's TYPE `FreeFlyer`), one per URDF:

    export_floating.py OUT_DIR NAME=URDF [NAME=URDF ...]

Each model is `pinocchio.buildModelFromUrdf(URDF, pinocchio.JointModelFreeFlyer())`, as the
reference data of crates/armdyn/tests/data/pinocchio-floating was made. Run with the peer's
venv (`$PEER_DIR/.venv/bin/python`); scripts/compare_pinocchio.sh calls it."""
import os
import sys

import pinocchio as pin


def f(x):
    return "%.17g" % float(x)


def export(name, urdf):
    model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
    lines = ["robot " + name, "gravity " + " ".join(f(x) for x in model.gravity.linear)]
    for j in range(1, model.njoints):
        jm = model.joints[j]
        t = jm.shortname().replace("JointModel", "")
        e = jm.extract()
        axis = list(e.axis) if hasattr(e, "axis") else [0.0, 0.0, 0.0]
        P = model.jointPlacements[j]
        Y = model.inertias[j]
        I = Y.inertia
        if jm.nq == 1:
            lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
        else:
            lo, hi = 0.0, 0.0
        vals = axis + list(P.rotation.ravel()) + list(P.translation) + [Y.mass] + list(Y.lever) + \
            [I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2], lo, hi]
        lines.append(" ".join(["joint", model.names[j], t, str(model.parents[j])] + [f(x) for x in vals]))
    return model, "\n".join(lines) + "\n"


def main():
    if len(sys.argv) < 3 or any("=" not in a for a in sys.argv[2:]):
        sys.exit(__doc__)
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    for arg in sys.argv[2:]:
        name, urdf = arg.split("=", 1)
        model, text = export(name, urdf)
        path = os.path.join(out, name + ".txt")
        with open(path, "w") as fh:
            fh.write(text)
        print(f"wrote {path} (nq {model.nq}, nv {model.nv})")


if __name__ == "__main__":
    main()
