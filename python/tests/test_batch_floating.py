"""Batches on a floating base: q of shape (N, nq) (the free-flyer's position and quaternion
x y z w, then the joints), the other arguments (N, nv). solo12 with a URDF `floating` joint on
a `world` link (written here), against Pinocchio 4.1's floating-base data
(crates/armdyn/tests/data/pinocchio-floating), batch rows = single calls bit for bit, and the
library's errors for a q of the wrong width and a quaternion that is not unit."""

import json
import re

import numpy as np
import pytest

import armdyn
from conftest import REPO, assert_reference

FLOATING = REPO / "crates" / "armdyn" / "tests" / "data" / "pinocchio-floating"


@pytest.fixture(scope="module")
def solo(tmp_path_factory):
    """solo12 on a `floating` joint named as Pinocchio's root joint, and its reference data."""
    text = (FLOATING / "urdf" / "solo12.urdf").read_text()
    root = (
        '<link name="world"/>\n'
        '  <joint name="root_joint" type="floating">'
        '<parent link="world"/><child link="base_link"/></joint>\n'
        '  <link name="base_link">'
    )
    text = text.replace('<link name="base_link">', root, 1)
    path = tmp_path_factory.mktemp("solo") / "solo12_floating.urdf"
    path.write_text(text)
    model = armdyn.load(str(path))
    data = json.loads((FLOATING / "solo12.json").read_text())
    return model, data


def permutations(model, data):
    """Pinocchio's q and v indices → armdyn's (joints matched by name; every joint but the
    free-flyer has one coordinate)."""
    idx_q, idx_v, k_q, k_v = {}, {}, 0, 0
    for name in model.joint_names:
        nq, nv = (7, 6) if name == "root_joint" else (1, 1)
        idx_q[name], idx_v[name] = (k_q, nq), (k_v, nv)
        k_q, k_v = k_q + nq, k_v + nv
    q_perm, v_perm = np.zeros(k_q, dtype=int), np.zeros(k_v, dtype=int)
    for j in data["joints"]:
        (oq, nq), (ov, nv) = idx_q[j["name"]], idx_v[j["name"]]
        assert (nq, nv) == (j["nq"], j["nv"]), j["name"]
        q_perm[j["idx_q"] : j["idx_q"] + nq] = np.arange(oq, oq + nq)
        v_perm[j["idx_v"] : j["idx_v"] + nv] = np.arange(ov, ov + nv)
    return q_perm, v_perm


def cases(model, data):
    """The reference cases as armdyn batches: q (N, nq), v, a, tau (N, nv)."""
    q_perm, v_perm = permutations(model, data)

    def ours(key, perm):
        pin = np.array([c[key] for c in data["cases"]])
        out = np.empty_like(pin)
        out[:, perm] = pin
        return out

    return ours("q", q_perm), ours("v", v_perm), ours("a", v_perm), ours("tau", v_perm), v_perm


def test_batches_take_q_of_width_nq_and_agree_with_pinocchio(solo):
    model, data = solo
    nv = model.nv
    assert nv == data["nv"] == 18
    q, v, a, tau, v_perm = cases(model, data)
    n = len(q)
    assert q.shape == (n, data["nq"])
    batches = {
        "rnea": model.rnea(q, v, a),
        "nle": model.bias(q, v),
        "g": model.gravity(q),
        "aba": model.aba(q, v, tau),
        "M": model.crba(q),
        "C": model.coriolis(q, v),
    }
    assert batches["rnea"].shape == (n, nv) and batches["M"].shape == (n, nv, nv)
    for k, case in enumerate(data["cases"]):
        for key, batch in batches.items():
            row = batch[k]
            pin = row[np.ix_(v_perm, v_perm)] if row.ndim == 2 else row[v_perm]
            assert_reference(pin, case[key], f"{key}, case {k}")
    kinetic = model.kinetic_energy(q, v)
    potential = model.potential_energy(q)
    for k, case in enumerate(data["cases"]):
        assert_reference(kinetic[k], case["kinetic_energy"], f"kinetic energy, case {k}")
        assert_reference(potential[k], case["potential_energy"], f"potential energy, case {k}")


def test_batch_rows_are_single_calls_bit_for_bit_on_a_floating_base(solo):
    model, data = solo
    q, v, a, tau, _ = cases(model, data)
    for name, args in [
        ("rnea", (q, v, a)),
        ("aba", (q, v, tau)),
        ("crba", (q,)),
        ("gravity", (q,)),
        ("bias", (q, v)),
        ("coriolis", (q, v)),
        ("kinetic_energy", (q, v)),
    ]:
        f = getattr(model, name)
        batch = f(*args)
        for k in range(len(q)):
            np.testing.assert_array_equal(batch[k], f(*(x[k] for x in args)), err_msg=f"{name}, state {k}")


def test_a_q_of_width_nv_and_a_non_unit_quaternion_are_the_librarys_errors(solo):
    model, data = solo
    q, v, a, _, _ = cases(model, data)
    nq, nv = q.shape[1], model.nv
    message = f"q has length {nv}, but the model has nq = {nq} configuration coordinates (nv = {nv})"
    with pytest.raises(ValueError, match=re.escape(message)):
        model.rnea(q[:, :nv], v, a)
    with pytest.raises(ValueError, match=re.escape(message)):
        model.gravity(q[0, :nv])
    bad = q.copy()
    bad[5, 3:7] *= 1.01
    with pytest.raises(ValueError, match=r"state 5 of the batch: q\[3\.\.\] of joint 'root_joint' has norm"):
        model.rnea(bad, v, a)
    with pytest.raises(ValueError, match=r"state 5 of the batch: q\[3\.\.\] of joint 'root_joint'"):
        model.crba(bad)


def test_the_regressor_has_a_block_per_joint_on_a_floating_base(solo):
    model, data = solo
    q, v, a, _, v_perm = cases(model, data)
    joints = len(model.joint_names)
    pi = model.parameters()
    assert pi.shape == (10 * joints,) and len(model.parameter_names) == 10 * joints
    y = model.regressor(q, v, a)
    assert y.shape == (len(q), model.nv, 10 * joints)
    for k, case in enumerate(data["cases"]):
        assert_reference((y[k] @ pi)[v_perm], case["rnea"], f"Y pi, case {k}")
