"""MJCF files through Python: `armdyn.load` reads MuJoCo Menagerie's arms as MuJoCo 4.2 compiles
them (crates/armdyn/tests/data/mujoco/, README there): M, the bias and τ with damping agree with
MuJoCo's `mj_fullM`, `qfrc_bias` and `mj_inverse`, batch and single."""

import numpy as np
import pytest

import armdyn
from conftest import REPO, assert_reference, read_json

MUJOCO = REPO / "crates" / "armdyn" / "tests" / "data" / "mujoco"
MODELS = sorted(read_json(MUJOCO / "index.json")["models"].items())


@pytest.mark.parametrize("name,entry", MODELS, ids=[m[0] for m in MODELS])
def test_menagerie_arms_agree_with_mujoco(name, entry):
    model = armdyn.load(str(MUJOCO / entry["file"]))
    data = read_json(MUJOCO / f"{name}.json")
    assert model.joint_names == data["joints"]
    states = data["states"]
    q = np.array([s["q"] for s in states])
    v = np.array([s["v"] for s in states])
    a = np.array([s["a"] for s in states])
    assert_reference(model.mass_matrix(q), np.array([s["M"] for s in states]), f"{name} M")
    assert_reference(model.bias(q, v), np.array([s["bias"] for s in states]), f"{name} bias")
    tau = model.inverse_dynamics(q, v, a, friction="viscous")
    assert_reference(tau, np.array([s["inverse"] for s in states]), f"{name} inverse")
    for k in range(len(states)):
        assert_reference(model.mass_matrix(q[k]), states[k]["M"], f"{name} M, state {k}")


def test_a_bad_mjcf_file_names_file_line_and_element(tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_text('<mujoco>\n<worldbody>\n<body name="b">\n<joint name="j" type="screw"/>\n</body>\n</worldbody>\n</mujoco>\n')
    with pytest.raises(armdyn.ModelError, match=r"bad.xml:4: <joint> 'j': unknown joint type 'screw'"):
        armdyn.load(str(bad))
