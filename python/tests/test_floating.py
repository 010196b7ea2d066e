"""Floating bases through Python (issue #28): `load(..., root=)`, nq and nv, the configuration
manifold, rnea/aba with `fext`, the centre of mass and the centroidal quantities against
Pinocchio 4.1's floating-base data (solo12, the built-in), and the errors (a batch on a
multi-dof model, q of nv entries, a non-unit quaternion)."""

import numpy as np
import pytest

import armdyn
from conftest import REPO, assert_reference, read_json

FLOATING = REPO / "crates" / "armdyn" / "tests" / "data" / "pinocchio-floating"


class Solo:
    """The built-in solo12 and Pinocchio's data, joints matched by name (Pinocchio orders
    sibling joints by name, armdyn in document order)."""

    def __init__(self):
        self.model = armdyn.load("solo12")
        self.json = read_json(FLOATING / "solo12.json")
        # armdyn's idx_q / idx_v per joint: the free-flyer first (7 / 6), then one each
        ours_q, ours_v, iq, iv = {}, {}, 0, 0
        for name in self.model.joint_names:
            nq, nv = (7, 6) if name == "root_joint" else (1, 1)
            ours_q[name], ours_v[name] = iq, iv
            iq, iv = iq + nq, iv + nv
        self.q_perm = np.zeros(self.model.nq, dtype=int)
        self.v_perm = np.zeros(self.model.nv, dtype=int)
        for j in self.json["joints"]:
            for k in range(j["nq"]):
                self.q_perm[j["idx_q"] + k] = ours_q[j["name"]] + k
            for k in range(j["nv"]):
                self.v_perm[j["idx_v"] + k] = ours_v[j["name"]] + k

    def q_of(self, pin):
        q = np.zeros(len(pin))
        q[self.q_perm] = pin
        return q

    def v_of(self, pin):
        v = np.zeros(len(pin))
        v[self.v_perm] = pin
        return v


@pytest.fixture(scope="module")
def solo():
    return Solo()


def test_sizes_and_the_root_option():
    solo = armdyn.load("solo12")
    assert (solo.nq, solo.nv) == (19, 18)
    ur5 = armdyn.load("ur5", root="free-flyer")
    assert (ur5.nq, ur5.nv) == (13, 12)
    assert ur5.joint_names[0] == "root_joint"
    assert (armdyn.load("ur5").nq, armdyn.load("ur5", root="fixed").nv) == (6, 6)
    with pytest.raises(ValueError, match="root must be 'fixed' or 'free-flyer'"):
        armdyn.load("ur5", root="ball")
    with pytest.raises(armdyn.ModelError, match="random model"):
        armdyn.load("random:3", root="free-flyer")


def test_the_manifold_operations(solo):
    m = solo.model
    q0 = m.neutral()
    assert q0.shape == (19,) and np.array_equal(q0[3:7], [0, 0, 0, 1])
    q1 = m.random_configuration(seed=3)
    assert np.array_equal(q1, m.random_configuration(seed=3))
    assert abs(np.linalg.norm(q1[3:7]) - 1) < 1e-12
    v = m.difference(q0, q1)
    assert v.shape == (18,)
    back = m.integrate(q0, v)
    if np.dot(back[3:7], q1[3:7]) < 0:  # a quaternion and its negative are one rotation
        back[3:7] *= -1
    np.testing.assert_allclose(back, q1, atol=1e-12)
    mid = m.interpolate(q0, q1, 0.5)
    np.testing.assert_allclose(m.difference(q0, mid), 0.5 * v, atol=1e-12)
    scaled = q1.copy()
    scaled[3:7] *= 2
    np.testing.assert_allclose(m.normalize(scaled), q1, atol=1e-15)


def test_against_pinocchio(solo):
    m, json = solo.model, solo.json
    for case in json["cases"]:
        q, v = solo.q_of(case["q"]), solo.v_of(case["v"])
        a, tau = solo.v_of(case["a"]), solo.v_of(case["tau"])
        assert_reference(m.center_of_mass(q), case["com"], "com")
        ag = m.centroidal_map(q)
        assert ag.shape == (6, 18)
        assert_reference(ag[:, solo.v_perm], case["Ag"], "Ag")
        assert_reference(m.centroidal_momentum(q, v), case["hg"], "hg")
        assert_reference(m.rnea(q, v, a)[solo.v_perm], case["rnea"], "rnea")
        assert_reference(m.aba(q, v, tau)[solo.v_perm], case["aba"], "aba")
        # fext: Pinocchio's rows [force, torque] per joint in its joint order, armdyn's in its own
        fext = np.zeros((len(m.joint_names), 6))
        for row, j in zip(case["fext"], json["joints"]):
            fext[m.joint_names.index(j["name"])] = row
        assert_reference(m.rnea(q, v, a, fext=fext)[solo.v_perm], case["rnea_fext"], "rnea_fext")
        assert_reference(m.aba(q, v, tau, fext=fext)[solo.v_perm], case["aba_fext"], "aba_fext")


def test_errors_name_the_argument_and_the_joint(solo):
    m = solo.model
    q = m.neutral()
    with pytest.raises(ValueError, match="q"):
        m.rnea(q[:18], np.zeros(18), np.zeros(18))
    bad = q.copy()
    bad[6] = 2.0
    with pytest.raises(ValueError, match="root_joint"):
        m.center_of_mass(bad)
    # a batch of q with nv columns where nq are asked is the library's ConfigurationDimension
    with pytest.raises(ValueError, match="nq = 19"):
        m.rnea(np.tile(q[:18], (3, 1)), np.zeros((3, 18)), np.zeros((3, 18)))
    with pytest.raises(ValueError, match="fext"):
        m.rnea(q, np.zeros(18), np.zeros(18), fext=np.zeros((13, 5)))
    with pytest.raises(ValueError):
        m.rnea(q, np.zeros(18), np.zeros(18), fext=np.zeros((12, 6)))


def test_forward_kinematics_gives_one_pose_per_joint(solo):
    """On solo12 (13 joints, nv 18): one pose per joint, the free-flyer's the base pose q[:7]
    (position, then quaternion x y z w), each equal to frame_placement of that joint; a batch
    stacks them."""
    m = solo.model
    q = m.random_configuration()
    poses = m.forward_kinematics(q)
    assert poses.shape == (len(m.joint_names), 4, 4)
    x, y, z, w = q[3:7]
    rot = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    assert np.allclose(poses[0][:3, :3], rot, atol=1e-12) and np.allclose(poses[0][:3, 3], q[:3], atol=1e-12)
    for k, name in enumerate(m.joint_names):
        assert np.allclose(poses[k], m.frame_placement(q, name), atol=1e-12), name
    batch = m.forward_kinematics(np.stack([q, m.neutral()]))
    assert batch.shape == (2, len(m.joint_names), 4, 4) and np.array_equal(batch[0], poses)


def test_simulate_on_a_floating_base(tmp_path):
    """solo12 dropped from rest: q is (T, nq) with the free-flyer's quaternion unit at every
    sample, the centre of mass falls freely (only gravity is external) and the energy balance
    closes; its one-axis joints stay within their limits (the stops act on them); held by PD."""
    m = armdyn.load("solo12")
    q0 = m.neutral()
    q0[2] = 1.0
    tr = m.simulate(duration=0.3, dt=1e-3, q0=q0, friction="none")
    assert tr.q.shape == (301, m.nq) and tr.qd.shape == (301, m.nv) and tr.tau.shape == (301, m.nv)
    assert tr.q_names[:7] == ["root_joint." + c for c in ("x", "y", "z", "qx", "qy", "qz", "qw")]
    assert len(tr.qd_names) == m.nv and tr.qd_names[5] == "root_joint.wz"
    assert np.abs(np.linalg.norm(tr.q[:, 3:7], axis=1) - 1.0).max() < 1e-12
    g = 9.81
    c0 = m.center_of_mass(tr.q[0])
    for k in (100, 200, 300):
        c = m.center_of_mass(tr.q[k])
        fall = c0 - np.array([0.0, 0.0, 0.5 * g * tr.t[k] ** 2])
        assert np.abs(c - fall).max() < 1e-9, (tr.t[k], c, fall)
    balance = tr.energy - tr.energy[0] - (tr.actuator_work - tr.friction_work - tr.impact_work)
    assert np.abs(balance).max() < 1e-9 * max(1.0, np.abs(tr.energy).max())
    # PD to the start (one kp: the base unactuated) while falling freely: gravity is uniform, so
    # the legs stay where they are; the setpoint is a configuration, q_ref (T, nq)
    held = m.simulate(duration=0.2, dt=1e-3, q0=q0, friction="none", controller="pd", kp=1.0, kd=0.08)
    assert held.q_ref.shape == (201, m.nq) and np.array_equal(held.q_ref[-1], q0)
    assert np.abs(held.q[:, 7:] - q0[7:]).max() < 1e-9
    assert held.q[-1, 2] < q0[2] - 0.19
    # a q0 of nv entries, a non-unit quaternion, a reference the manifold does not take,
    # controller_model: errors naming what is wrong
    with pytest.raises(ValueError, match="q0"):
        m.simulate(duration=0.01, q0=np.zeros(m.nv))
    bad = q0.copy()
    bad[6] = 2.0
    with pytest.raises(ValueError, match="root_joint"):
        m.simulate(duration=0.01, q0=bad)
    with pytest.raises(ValueError, match="time-varying reference.*root_joint"):
        m.simulate(duration=0.01, q0=q0, controller="computed-torque", amplitude=0.1, frequency=1.0)
    with pytest.raises(ValueError, match="controller_model takes models of one-axis joints"):
        m.simulate(duration=0.01, q0=q0, controller="pd", controller_model=m)
    # the 3-D page draws one coordinate per joint, and says so
    with pytest.raises(ValueError, match="3-D page.*root_joint"):
        tr.to_html(tmp_path / "solo.html")
    with pytest.raises(ValueError, match="3-D page.*root_joint"):
        m.view()


def test_the_floating_base_page_runs(tmp_path, monkeypatch):
    """Every ```python block of docs/floating-base.md runs as written (its console blocks are
    run by crates/armdyn-cli/tests/docs.rs)."""
    import re

    text = (REPO / "docs" / "floating-base.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)
    assert blocks, "docs/floating-base.md has no python example"
    monkeypatch.chdir(tmp_path)
    for k, code in enumerate(blocks):
        exec(compile(code, f"docs/floating-base.md python block {k}", "exec"), {"__name__": "__docs__"})


def test_linearize_and_implicit_euler_on_a_floating_base():
    """solo12's linearisation is in the tangent space: q of nq entries, A and Ad of 2 nv rows,
    x_next of nq + nv; Ad of implicit Euler against central differences of the simulator's own
    step (perturbed with integrate, measured with difference). Implicit Euler on solo12 keeps
    the quaternion unit."""
    m = armdyn.load("solo12")
    q = m.neutral()
    q[2] = 0.4
    q[7:] = [0.1, 0.8, -1.6] * 4
    qd = 0.2 * np.sin(np.arange(m.nv))
    tau = 0.1 * np.cos(np.arange(m.nv))
    h, eps = 2e-3, 1e-6
    lin = m.linearize(q, qd, tau=tau, dt=h, integrator="implicit-euler", friction="none")
    assert lin.A.shape == (36, 36) and lin.B.shape == (36, 18)
    assert lin.Ad.shape == (36, 36) and lin.Bd.shape == (36, 18) and lin.x_next.shape == (37,)

    def step(q0, qd0):
        tr = m.simulate(duration=h, dt=h, integrator="implicit-euler", q0=q0, qd0=qd0, tau=tau,
                        friction="none", joint_limits="ignore")
        return tr.q[-1], tr.qd[-1]

    q1, qd1 = step(q, qd)
    np.testing.assert_allclose(np.concatenate([q1, qd1]), lin.x_next, atol=1e-12)
    ad = np.zeros((36, 36))
    for k in range(36):
        sides = []
        for sign in (1.0, -1.0):
            dx = np.zeros(36)
            dx[k] = sign * eps
            qp, qdp = step(m.integrate(q, dx[:18]), qd + dx[18:])
            sides.append(np.concatenate([m.difference(q1, qp), qdp - qd1]))
        ad[:, k] = (sides[0] - sides[1]) / (2 * eps)
    assert np.abs(lin.Ad - ad).max() <= 1e-6 * np.abs(ad).max()
    tr = m.simulate(duration=0.2, dt=1e-3, integrator="implicit-euler", q0=q)
    assert np.abs(np.linalg.norm(tr.q[:, 3:7], axis=1) - 1.0).max() < 1e-12
    with pytest.raises(ValueError, match="q"):
        m.linearize(q[:18])
