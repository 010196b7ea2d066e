"""The calling convention of the state functions (python/src/call.rs): Python's own argument
rules and messages, signatures for inspect/help, and one state read from any float64 vector
(contiguous, strided, a row of a Fortran-ordered batch, big-endian) with the same bits."""

import inspect
import re

import numpy as np
import pytest

import armdyn


@pytest.fixture(scope="module")
def ur5():
    return armdyn.load("ur5")


STATE_FUNCTIONS = [
    "crba", "mass_matrix", "coriolis", "gravity", "bias", "rnea", "inverse_dynamics", "aba",
    "forward_dynamics", "kinetic_energy", "potential_energy", "friction_torque", "hybrid_dynamics",
    "rnea_derivatives", "aba_derivatives", "gravity_derivatives", "coriolis_derivatives", "regressor",
    "forward_kinematics", "frame_placement", "jacobian", "frame_jacobian", "frame_velocity",
    "frame_acceleration", "frame_classical_acceleration", "frame_jacobian_dot", "frame_bias_acceleration",
    "kinematic_hessian", "osim_inertia", "osim_inertia_inverse", "operational_space",
]


@pytest.mark.parametrize("name", STATE_FUNCTIONS)
def test_every_state_function_has_a_signature_and_a_docstring(name):
    f = getattr(armdyn.Model, name)
    sig = inspect.signature(f)
    assert list(sig.parameters)[0] == "self"
    assert "q" in sig.parameters or "qd" in sig.parameters
    doc = f.__doc__
    assert doc and ("(nv,)" in doc or "(nq,)" in doc), doc  # the shapes (q: nq, the rest: nv)
    assert name in repr(f)


def test_keywords_and_positions_give_the_same_bits(ur5):
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.normal(size=(3, 6))
    a = ur5.inverse_dynamics(q, qd, qdd, "none")
    for call in [
        lambda: ur5.inverse_dynamics(q, qd, qdd, friction="none"),
        lambda: ur5.inverse_dynamics(q=q, qd=qd, qdd=qdd, friction="none"),
        lambda: ur5.inverse_dynamics(qdd=qdd, friction="none", qd=qd, q=q),
        lambda: ur5.rnea(q, qd, qdd),
        lambda: ur5.rnea(q, qd, qdd, friction="".join(["no", "ne"])),  # not interned
    ]:
        assert np.array_equal(call(), a)
    assert np.array_equal(ur5.jacobian(q, "tool0", reference="world"), ur5.jacobian(q, "tool0", "world"))


def test_python_s_argument_rules(ur5):
    z = np.zeros(6)
    cases = [
        (lambda: ur5.rnea(z), "rnea() missing required argument 'qd'"),
        (lambda: ur5.rnea(z, z, z, "none", z), "rnea() takes at most 4 positional arguments (5 given)"),
        (lambda: ur5.rnea(z, z, z, frictio="none"), "rnea() got an unexpected keyword argument 'frictio'"),
        (lambda: ur5.rnea(z, z, z, q=z), "rnea() got multiple values for argument 'q'"),
        (lambda: ur5.crba(z, z), "crba() takes at most 1 positional arguments (2 given)"),
        (lambda: ur5.gravity(out=np.zeros(6)), "gravity() missing required argument 'q'"),
        (lambda: armdyn.Model.rnea(3, z, z, z), "Model"),
    ]
    for call, message in cases:
        with pytest.raises(TypeError, match=re.escape(message)):
            call()
    with pytest.raises(TypeError):
        ur5.rnea(z, z, z, **{"friction": "none", "x": 1})


def test_a_state_from_any_float64_vector_gives_the_same_bits(ur5):
    rng = np.random.default_rng(6)
    batch = rng.normal(size=(3, 5, 6))
    fortran = [np.asfortranarray(b) for b in batch]
    want = ur5.rnea(*batch, friction="full")
    for k in range(5):
        rows = [b[k] for b in batch]
        assert np.array_equal(ur5.rnea(*[f[k] for f in fortran], friction="full"), want[k])  # strided rows
        wide = [np.repeat(r, 3)[::3] for r in rows]                                          # a strided view
        assert not wide[0].flags.c_contiguous
        assert np.array_equal(ur5.rnea(*wide, friction="full"), want[k])
        big = [r.astype(">f8") for r in rows]                                                # another byte order
        assert np.array_equal(ur5.rnea(*big, friction="full"), want[k])
        assert np.array_equal(ur5.rnea(*[r.tolist() for r in rows], friction="full"), want[k])
        out = np.empty(6)
        assert ur5.rnea(*[f[k] for f in fortran], friction="full", out=out) is out
        assert np.array_equal(out, want[k])
    # a batch of Fortran order (the columns strided) equals the C-ordered one
    assert np.array_equal(ur5.rnea(*fortran, friction="full"), want)


def test_methods_are_the_class_s(ur5):
    """The table's methods sit on the class (bound per instance, unbound callable with self)."""
    q = np.full(6, 0.2)
    assert np.array_equal(armdyn.Model.gravity(ur5, q), ur5.gravity(q))
    assert "gravity" in dir(ur5)
    lg = ur5.lagrange
    assert np.array_equal(armdyn.Lagrange.gravity(lg, q), lg.gravity(q))
    with pytest.raises(TypeError):
        armdyn.Lagrange.gravity(ur5, q)  # another class's object
