"""One state or a batch: every function's batch rows are the same bits as single calls, inputs
of any layout give the same answer, and the shapes are as the stub says."""

import numpy as np
import pytest

import armdyn
from conftest import UR5

rng = np.random.default_rng(20241215)


@pytest.fixture(scope="module", params=["ur5-urdf", "panda", "planar3:b=0.3,fc=0.2", "talos_left_arm"])
def model(request):
    return armdyn.load(UR5 if request.param == "ur5-urdf" else request.param)


def states(m, n):
    lo = np.where(np.isfinite(m.lower_limits), m.lower_limits, -np.pi)
    hi = np.where(np.isfinite(m.upper_limits), m.upper_limits, np.pi)
    q = rng.uniform(lo, hi, size=(n, m.nv))
    return q, rng.normal(size=(n, m.nv)), rng.normal(size=(n, m.nv)), rng.normal(0, 10, size=(n, m.nv))


def every_other(nv):
    """Joints 0, 2, 4, … prescribed (hybrid dynamics)."""
    return [k % 2 == 0 for k in range(nv)]


def test_hybrid_dynamics_satisfies_the_equation_of_motion(model):
    nv = model.nv
    q, v, a, t = states(model, 9)
    mask = every_other(nv)
    qdd, tau = model.hybrid_dynamics(q, v, a, t, mask)
    assert qdd.shape == tau.shape == (9, nv)
    given = np.array(mask)
    np.testing.assert_array_equal(qdd[:, given], a[:, given])
    np.testing.assert_array_equal(tau[:, ~given], t[:, ~given])
    # rnea of its q̈ is its τ; nothing prescribed is aba bit for bit
    np.testing.assert_allclose(model.rnea(q, v, qdd), tau, rtol=1e-10, atol=1e-10 * np.abs(tau).max())
    free, _ = model.hybrid_dynamics(q, v, a, t, [False] * nv)
    np.testing.assert_array_equal(free, model.aba(q, v, t))
    with pytest.raises(ValueError, match=r"prescribed has %d entries, but the model has nv = %d" % (nv + 1, nv)):
        model.hybrid_dynamics(q, v, a, t, [True] * (nv + 1))
    with pytest.raises(ValueError, match=r"qdd"):
        model.hybrid_dynamics(q, v, a[:, :1], t, mask)


def calls(m, frame):
    """(name, function of (q, qd, qdd, tau), per-state shape)."""
    nv = m.nv
    lg = m.lagrange
    return [
        ("mass_matrix", lambda q, v, a, t: m.mass_matrix(q), (nv, nv)),
        ("coriolis", lambda q, v, a, t: m.coriolis(q, v), (nv, nv)),
        ("gravity", lambda q, v, a, t: m.gravity(q), (nv,)),
        ("bias", lambda q, v, a, t: m.bias(q, v), (nv,)),
        ("inverse_dynamics", lambda q, v, a, t: m.inverse_dynamics(q, v, a), (nv,)),
        ("inverse_dynamics none", lambda q, v, a, t: m.inverse_dynamics(q, v, a, friction="none"), (nv,)),
        ("forward_dynamics", lambda q, v, a, t: m.forward_dynamics(q, v, t), (nv,)),
        ("forward_dynamics viscous", lambda q, v, a, t: m.forward_dynamics(q, v, t, friction="viscous"), (nv,)),
        ("friction_torque", lambda q, v, a, t: m.friction_torque(v), (nv,)),
        ("rnea", lambda q, v, a, t: m.rnea(q, v, a), (nv,)),
        ("crba", lambda q, v, a, t: m.crba(q), (nv, nv)),
        ("aba", lambda q, v, a, t: m.aba(q, v, t), (nv,)),
        ("hybrid_dynamics qdd", lambda q, v, a, t: m.hybrid_dynamics(q, v, a, t, every_other(nv))[0], (nv,)),
        ("hybrid_dynamics tau", lambda q, v, a, t: m.hybrid_dynamics(q, v, a, t, every_other(nv))[1], (nv,)),
        ("kinetic_energy", lambda q, v, a, t: m.kinetic_energy(q, v), ()),
        ("potential_energy", lambda q, v, a, t: m.potential_energy(q), ()),
        ("forward_kinematics", lambda q, v, a, t: m.forward_kinematics(q), (nv, 4, 4)),
        ("frame_placement", lambda q, v, a, t: m.frame_placement(q, frame), (4, 4)),
        ("jacobian", lambda q, v, a, t: m.jacobian(q, frame), (6, nv)),
        ("jacobian world", lambda q, v, a, t: m.jacobian(q, frame, "world"), (6, nv)),
        ("jacobian local", lambda q, v, a, t: m.jacobian(q, frame, reference="local"), (6, nv)),
        ("lagrange.mass_matrix", lambda q, v, a, t: lg.mass_matrix(q), (nv, nv)),
        ("lagrange.mass_matrix_derivatives", lambda q, v, a, t: lg.mass_matrix_derivatives(q), (nv, nv, nv)),
        ("lagrange.coriolis", lambda q, v, a, t: lg.coriolis(q, v), (nv, nv)),
        ("lagrange.gravity", lambda q, v, a, t: lg.gravity(q), (nv,)),
        ("lagrange.bias", lambda q, v, a, t: lg.bias(q, v), (nv,)),
        ("lagrange.inverse_dynamics", lambda q, v, a, t: lg.inverse_dynamics(q, v, a), (nv,)),
        ("lagrange.forward_dynamics", lambda q, v, a, t: lg.forward_dynamics(q, v, t), (nv,)),
        ("lagrange.kinetic_energy", lambda q, v, a, t: lg.kinetic_energy(q, v), ()),
        ("lagrange.potential_energy", lambda q, v, a, t: lg.potential_energy(q), ()),
    ]


def test_batch_rows_are_single_calls_bit_for_bit(model):
    n = 100  # several rayon tasks
    q, v, a, t = states(model, n)
    frame = model.frame_names[-1]
    for name, f, shape in calls(model, frame):
        batch = f(q, v, a, t)
        assert isinstance(batch, np.ndarray) and batch.dtype == np.float64, name
        assert batch.shape == (n, *shape), name
        assert np.all(np.isfinite(batch)), name
        for k in range(0, n, 7):
            one = f(q[k], v[k], a[k], t[k])
            if shape == ():
                assert isinstance(one, float), name
            else:
                assert one.shape == shape, name
            assert np.array_equal(one, batch[k]), f"{name}: state {k}"
        # Rerunning gives the same bits (no state kept between calls).
        assert np.array_equal(f(q, v, a, t), batch), name


def test_the_two_routes_agree(model):
    q, v, a, t = states(model, 8)
    lg = model.lagrange
    for fast, slow in [
        (model.mass_matrix(q), lg.mass_matrix(q)),
        (model.coriolis(q, v), lg.coriolis(q, v)),
        (model.gravity(q), lg.gravity(q)),
        (model.inverse_dynamics(q, v, a), lg.inverse_dynamics(q, v, a)),
        (model.forward_dynamics(q, v, t), lg.forward_dynamics(q, v, t)),
    ]:
        assert np.allclose(fast, slow, rtol=1e-9, atol=1e-9)


def test_identities(model):
    """τ = M q̈ + C q̇ + g (+ friction), forward dynamics undoes inverse dynamics, T = ½ q̇ᵀ M q̇."""
    q, v, a, _ = states(model, 10)
    M, C, g = model.mass_matrix(q), model.coriolis(q, v), model.gravity(q)
    tau = model.inverse_dynamics(q, v, a, friction="none")
    assert np.allclose(tau, np.einsum("nij,nj->ni", M, a) + np.einsum("nij,nj->ni", C, v) + g, atol=1e-9)
    assert np.allclose(model.bias(q, v), np.einsum("nij,nj->ni", C, v) + g, atol=1e-9)
    assert np.allclose(M, np.transpose(M, (0, 2, 1)))
    assert np.array_equal(model.rnea(q, v, a), tau)
    assert np.array_equal(model.crba(q), M)
    assert np.array_equal(model.aba(q, v, tau), model.forward_dynamics(q, v, tau, friction="none"))
    full = model.inverse_dynamics(q, v, a)
    assert np.allclose(full - tau, model.friction_torque(v), atol=1e-12)
    assert np.allclose(model.forward_dynamics(q, v, full), a, atol=1e-8)
    assert np.allclose(model.kinetic_energy(q, v), 0.5 * np.einsum("ni,nij,nj->n", v, M, v))


def test_any_layout_and_dtype_gives_the_same_answer(model):
    q, v, _, _ = states(model, 12)
    expected = model.coriolis(q, v)
    assert np.array_equal(model.coriolis(np.asfortranarray(q), np.asfortranarray(v)), expected)
    wide_q, wide_v = np.zeros((12, 2 * model.nv)), np.zeros((12, 2 * model.nv))
    wide_q[:, ::2], wide_v[:, ::2] = q, v
    assert np.array_equal(model.coriolis(wide_q[:, ::2], wide_v[:, ::2]), expected)
    assert np.array_equal(model.coriolis(q.tolist(), v.tolist()), expected)
    assert np.array_equal(model.coriolis(q[3].tolist(), list(v[3])), expected[3])
    ints = np.arange(model.nv) % 2
    assert np.array_equal(model.mass_matrix(ints), model.mass_matrix(ints.astype(float)))
    assert np.array_equal(model.mass_matrix(q.astype(np.float32)), model.mass_matrix(q.astype(np.float32).astype(float)))
    # Read-only input arrays are fine; inputs are never written.
    ro = q.copy()
    ro.setflags(write=False)
    assert np.array_equal(model.mass_matrix(ro), model.mass_matrix(q))


def test_an_empty_batch(model):
    empty = np.zeros((0, model.nv))
    assert model.mass_matrix(empty).shape == (0, model.nv, model.nv)
    assert model.inverse_dynamics(empty, empty, empty).shape == (0, model.nv)
    assert model.kinetic_energy(empty, empty).shape == (0,)


def test_results_are_fresh_arrays(model):
    q = np.zeros(model.nv)
    a, b = model.gravity(q), model.gravity(q)
    a[0] = 123.0
    assert b[0] != 123.0 and model.gravity(q)[0] != 123.0


def test_threads_share_a_model():
    """Single calls from many Python threads (the model's workspace is locked, or a fresh one is
    used) and batches in threads give the same answers as serial calls."""
    from concurrent.futures import ThreadPoolExecutor

    m = armdyn.load(UR5)
    q, v, a, _ = states(m, 200)
    expected = m.inverse_dynamics(q, v, a)

    def one(k):
        return m.inverse_dynamics(q[k], v[k], a[k])

    with ThreadPoolExecutor(4) as ex:
        singles = list(ex.map(one, range(200)))
        batches = list(ex.map(lambda _: m.inverse_dynamics(q, v, a), range(4)))
    assert np.array_equal(np.array(singles), expected)
    for b in batches:
        assert np.array_equal(b, expected)


def out_calls(m):
    """(name, function of (q, qd, qdd, tau, out), per-state shape) for the functions with out=."""
    nv = m.nv
    return [
        ("mass_matrix", lambda q, v, a, t, o: m.mass_matrix(q, out=o), (nv, nv)),
        ("crba", lambda q, v, a, t, o: m.crba(q, out=o), (nv, nv)),
        ("coriolis", lambda q, v, a, t, o: m.coriolis(q, v, out=o), (nv, nv)),
        ("gravity", lambda q, v, a, t, o: m.gravity(q, out=o), (nv,)),
        ("bias", lambda q, v, a, t, o: m.bias(q, v, out=o), (nv,)),
        ("inverse_dynamics", lambda q, v, a, t, o: m.inverse_dynamics(q, v, a, out=o), (nv,)),
        ("rnea", lambda q, v, a, t, o: m.rnea(q, v, a, out=o), (nv,)),
        ("forward_dynamics", lambda q, v, a, t, o: m.forward_dynamics(q, v, t, "viscous", out=o), (nv,)),
        ("aba", lambda q, v, a, t, o: m.aba(q, v, t, out=o), (nv,)),
    ]


def fresh(m, name):
    """The same call without out=."""
    return {
        "mass_matrix": lambda q, v, a, t: m.mass_matrix(q),
        "crba": lambda q, v, a, t: m.crba(q),
        "coriolis": lambda q, v, a, t: m.coriolis(q, v),
        "gravity": lambda q, v, a, t: m.gravity(q),
        "bias": lambda q, v, a, t: m.bias(q, v),
        "inverse_dynamics": lambda q, v, a, t: m.inverse_dynamics(q, v, a),
        "rnea": lambda q, v, a, t: m.rnea(q, v, a),
        "forward_dynamics": lambda q, v, a, t: m.forward_dynamics(q, v, t, "viscous"),
        "aba": lambda q, v, a, t: m.aba(q, v, t),
    }[name]


def test_out_is_written_and_returned_with_the_same_bits(model):
    q, v, a, t = states(model, 37)
    for name, f, shape in out_calls(model):
        g = fresh(model, name)
        # a batch (37 states: lane groups and a remainder) and one state
        for args, full in [((q, v, a, t), (37, *shape)), ((q[5], v[5], a[5], t[5]), shape)]:
            out = np.full(full, np.nan)
            r = f(*args, out)
            assert r is out, name
            np.testing.assert_array_equal(out, g(*args), err_msg=name)


def test_out_may_be_an_input(model):
    # out= is given the very array q: the inputs are read before anything is written
    q, *_ = states(model, 20)
    expected = model.gravity(q)
    model.gravity(q, out=q)
    np.testing.assert_array_equal(q, expected)


def test_a_bad_out_is_refused_by_name(model):
    nv = model.nv
    q, v, a, t = states(model, 4)
    with pytest.raises(ValueError, match=r"out has shape \(3, %d\) but the result has shape \(4, %d\)" % (nv, nv)):
        model.gravity(q, out=np.empty((3, nv)))
    with pytest.raises(ValueError, match=r"out has shape"):
        model.mass_matrix(q[0], out=np.empty((nv,)))
    with pytest.raises(ValueError, match=r"out must be a float64 numpy array of shape \(4, %d\), not a ndarray of dtype float32" % nv):
        model.gravity(q, out=np.empty((4, nv), dtype=np.float32))
    with pytest.raises(ValueError, match=r"out must be a float64 numpy array"):
        model.gravity(q, out=[[0.0] * nv] * 4)
    with pytest.raises(ValueError, match=r"out must be C-contiguous"):
        model.gravity(q, out=np.empty((nv, 4)).T)
    ro = np.empty((4, nv))
    ro.flags.writeable = False
    with pytest.raises(ValueError, match=r"out cannot be written"):
        model.gravity(q, out=ro)
    # the inputs are still checked first, by name
    with pytest.raises(ValueError, match=r"qd"):
        model.bias(q, v[:3], out=np.empty((4, nv)))


def test_one_state_out_is_written_in_place_or_refused_by_name(model):
    """One state with out= is read and written in place; an out sharing memory with an input (all
    of it or a part), read-only, strided or of the wrong shape still gets the general path's
    copies and checks."""
    nv = model.nv
    q, v, a, t = states(model, 3)
    q0, v0, a0 = q[0].copy(), v[0].copy(), a[0].copy()
    tau = model.rnea(q0, v0, a0)
    out = np.full(nv, np.nan)
    assert model.rnea(q0, v0, a0, out=out) is out
    np.testing.assert_array_equal(out, tau)
    # out is an input
    x = v0.copy()
    model.rnea(q0, x, a0, out=x)
    np.testing.assert_array_equal(x, tau)
    # out overlaps an input by half
    buf = np.concatenate([q0, np.zeros(nv)])
    shifted = buf[nv // 2 : nv // 2 + nv]
    model.gravity(buf[:nv], out=shifted)
    np.testing.assert_array_equal(shifted, model.gravity(q0))
    ro = np.empty(nv)
    ro.flags.writeable = False
    with pytest.raises(ValueError, match=r"out cannot be written"):
        model.gravity(q0, out=ro)
    with pytest.raises(ValueError, match=r"out must be C-contiguous"):
        model.gravity(q0, out=np.empty(2 * nv)[::2])
    with pytest.raises(ValueError, match=r"out has shape \(%d,\) but the result has shape \(%d,\)" % (nv + 1, nv)):
        model.gravity(q0, out=np.empty(nv + 1))
    with pytest.raises(ValueError, match=r"q\[1\] is NaN \(joint "):
        model.gravity(np.array([0.0, np.nan] + [0.0] * (nv - 2)), out=np.empty(nv))


def test_large_results_reuse_dropped_memory_and_never_share_a_live_one():
    """A batch result of a megabyte or more takes the memory of one numpy has dropped (no fresh
    pages to fault in and zero); a result still alive is never handed out again, and the values
    are the single calls' whatever the buffer held before."""
    m = armdyn.load("panda")
    q1, *_ = states(m, 3000)  # 3000 × 7 × 7 float64: 1.2 MB
    q2, *_ = states(m, 3000)
    first = m.mass_matrix(q1)
    where = first.ctypes.data
    del first
    second = m.mass_matrix(q2)
    assert second.ctypes.data == where
    kept = m.mass_matrix(q1)
    assert kept.ctypes.data != second.ctypes.data
    for k in (0, 1234, 2999):
        np.testing.assert_array_equal(second[k], m.mass_matrix(q2[k]))
        np.testing.assert_array_equal(kept[k], m.mass_matrix(q1[k]))
    # a view keeps the memory alive after its array is gone
    view = second[10:20]
    where = second.ctypes.data
    del second
    third = m.mass_matrix(q1)
    assert third.ctypes.data != where
    np.testing.assert_array_equal(view[0], m.mass_matrix(q2[10]))
    # results that are zeroed by design (not kernels) are not pooled: derivatives of a large batch
    d = m.gravity_derivatives(q1)
    assert d.shape == (3000, 7, 7) and np.isfinite(d).all()
