"""Agreement with Pinocchio 4.1 on the ten vendored reference arms, through Python.

Each URDF is loaded from crates/armdyn/robots/ (index.json's urdf_file basename); joints are
matched by name; the 20 states of each robot go in as one batch and one by one. Conventions:
crates/armdyn/tests/data/pinocchio/README.md (continuous joints as one angle `q`, `aba_viscous`
with the URDF damping, i.e. friction="viscous", and `rnea`/`aba` without friction).
"""

import numpy as np
import pytest

import armdyn
from conftest import REFERENCE, ROBOTS, assert_reference, read_json

ROBOT_NAMES = [r["robot"] for r in read_json(REFERENCE / "index.json")["robots"]]


def test_the_index_lists_the_ten_arms():
    assert len(ROBOT_NAMES) == 10


class Robot:
    def __init__(self, entry):
        self.name = entry["robot"]
        self.entry = entry
        self.model = armdyn.load(ROBOTS / entry["urdf_file"].split("/")[-1])
        self.json = read_json(REFERENCE / f"{self.name}.json")
        names = self.model.joint_names
        # perm[k]: the model index of the JSON's joint k.
        self.perm = np.array([names.index(j["name"]) for j in self.json["joints"]])
        self.cases = self.json["cases"]

    def states(self, key):
        """The cases' `key` vectors in model order, shape (20, nv)."""
        out = np.empty((len(self.cases), self.model.nv))
        out[:, self.perm] = np.array([c[key] for c in self.cases])
        return out

    def expected(self, key):
        """The cases' `key` values in model order."""
        x = np.array([c[key] for c in self.cases])
        if x.ndim == 2:
            y = np.empty_like(x)
            y[:, self.perm] = x
            return y
        if x.ndim == 3:
            y = np.empty_like(x)
            y[:, self.perm[:, None], self.perm[None, :]] = x
            return y
        return x


@pytest.fixture(scope="module", params=ROBOT_NAMES)
def robot(request, index):
    entry = next(r for r in index["robots"] if r["robot"] == request.param)
    return Robot(entry)


def test_model_data(robot):
    m = robot.model
    assert m.nv == robot.entry["nv"] == len(robot.json["joints"])
    assert np.array_equal(m.gravity_vector, [0.0, 0.0, -9.81])
    for k, j in enumerate(robot.json["joints"]):
        i = robot.perm[k]
        assert_reference(m.damping[i], j["damping"], f"{robot.name} damping of {j['name']}")
        assert_reference(m.armature[i], j["armature"], f"{robot.name} armature of {j['name']}")
        if j["urdf_type"] != "continuous" and j.get("lower") is not None and j["lower"] < j["upper"]:
            assert_reference(m.lower_limits[i], j["lower"], f"{robot.name} lower limit of {j['name']}")
            assert_reference(m.upper_limits[i], j["upper"], f"{robot.name} upper limit of {j['name']}")


def test_dynamics_batch_and_single(robot):
    m, r = robot.model, robot
    q, v, a, tau = r.states("q"), r.states("v"), r.states("a"), r.states("tau")
    batch = {
        "M": m.mass_matrix(q),
        "C": m.coriolis(q, v),
        "g": m.gravity(q),
        "nle": m.bias(q, v),
        "rnea": m.inverse_dynamics(q, v, a, friction="none"),
        "aba": m.forward_dynamics(q, v, tau, friction="none"),
        "aba_viscous": m.forward_dynamics(q, v, tau, friction="viscous"),
        "rnea ": m.rnea(q, v, a),
        "aba ": m.aba(q, v, tau),
        "M ": m.crba(q),
        "kinetic_energy": m.kinetic_energy(q, v),
        "potential_energy": m.potential_energy(q),
    }
    for key, got in batch.items():
        assert_reference(got, r.expected(key.strip()), f"{r.name} {key}")
    # One state at a time: the same bits as the batch rows.
    for k in range(len(r.cases)):
        assert np.array_equal(m.mass_matrix(q[k]), batch["M"][k])
        assert np.array_equal(m.coriolis(q[k], v[k]), batch["C"][k])
        assert np.array_equal(m.forward_dynamics(q[k], v[k], tau[k], friction="viscous"), batch["aba_viscous"][k])
        assert m.potential_energy(q[k]) == batch["potential_energy"][k]


def check_pose(got, expected, what):
    assert_reference(got[..., :3, :3], np.array(expected["rotation"]), f"{what} rotation")
    assert_reference(got[..., :3, 3], np.array(expected["translation"]), f"{what} translation")
    assert np.array_equal(got[..., 3, :], [0.0, 0.0, 0.0, 1.0])


def test_placements(robot):
    m, r = robot.model, robot
    q = r.states("q")
    ee = m.frame_placement(q, r.entry["ee_joint"])
    fk = m.forward_kinematics(q)
    assert np.array_equal(fk[:, m.joint_names.index(r.entry["ee_joint"])], ee)
    tip = r.entry["tip_frame"]
    tips = m.frame_placement(q, tip) if tip else None
    for k, c in enumerate(r.cases):
        check_pose(ee[k], c["ee_joint_placement"], f"{r.name} case {k} ee joint")
        if tip:
            check_pose(tips[k], c["tip_frame_placement"], f"{r.name} case {k} tip frame {tip}")


def test_the_euler_lagrange_route(robot):
    m, r = robot.model, robot
    q, v, a, tau = r.states("q"), r.states("v"), r.states("a"), r.states("tau")
    lg = m.lagrange
    assert_reference(lg.mass_matrix(q), r.expected("M"), f"{r.name} lagrange M")
    assert_reference(lg.coriolis(q, v), r.expected("C"), f"{r.name} lagrange C")
    assert_reference(lg.gravity(q), r.expected("g"), f"{r.name} lagrange g")
    assert_reference(lg.bias(q, v), r.expected("nle"), f"{r.name} lagrange nle")
    assert_reference(lg.inverse_dynamics(q, v, a, friction="none"), r.expected("rnea"), f"{r.name} lagrange rnea")
    assert_reference(lg.forward_dynamics(q, v, tau, friction="viscous"), r.expected("aba_viscous"), f"{r.name} lagrange aba_viscous")
    assert_reference(lg.kinetic_energy(q, v), r.expected("kinetic_energy"), f"{r.name} lagrange T")
    assert_reference(lg.potential_energy(q), r.expected("potential_energy"), f"{r.name} lagrange P")


def _derivatives(robot):
    return read_json(REFERENCE / "derivatives" / f"{robot.name}.json")


def _matrices(robot, data, key):
    """The cases' `key` matrices of the derivatives file, rows and columns in model order."""
    x = np.array([c[key] for c in data["cases"]])
    y = np.empty_like(x)
    y[:, robot.perm[:, None], robot.perm[None, :]] = x
    return y


def test_derivatives_match_pinocchio(robot):
    """rnea_derivatives, aba_derivatives and gravity_derivatives against Pinocchio's
    computeRNEADerivatives, computeABADerivatives and computeGeneralizedGravityDerivatives."""
    d = _derivatives(robot)
    q, v, a, tau = robot.states("q"), robot.states("v"), robot.states("a"), robot.states("tau")
    dq, dv = robot.model.rnea_derivatives(q, v, a, friction="none")
    assert_reference(dq, _matrices(robot, d, "dtau_dq"), f"{robot.name} dtau_dq")
    assert_reference(dv, _matrices(robot, d, "dtau_dv"), f"{robot.name} dtau_dv")
    ddq, ddv, minv = robot.model.aba_derivatives(q, v, tau, friction="none")
    assert_reference(ddq, _matrices(robot, d, "ddq_dq"), f"{robot.name} ddq_dq")
    assert_reference(ddv, _matrices(robot, d, "ddq_dv"), f"{robot.name} ddq_dv")
    assert_reference(minv, _matrices(robot, d, "ddq_dtau"), f"{robot.name} ddq_dtau")
    assert_reference(robot.model.gravity_derivatives(q), _matrices(robot, d, "dg_dq"), f"{robot.name} dg_dq")
    # one state at a time gives the same bits as the batch
    one = robot.model.rnea_derivatives(q[3], v[3], a[3], friction="none")
    assert np.array_equal(one[0], dq[3]) and np.array_equal(one[1], dv[3])
    assert one[0].shape == (robot.model.nv, robot.model.nv)


def test_regressor_and_parameters_match_pinocchio(robot):
    """regressor and parameters against Pinocchio's computeJointTorqueRegressor and
    toDynamicParameters (rows and body blocks in model order), and Y p = rnea without friction."""
    d = _derivatives(robot)
    nv = robot.model.nv
    blocks = (10 * robot.perm[:, None] + np.arange(10)[None, :]).ravel()  # JSON column → model column
    want_p = np.empty(10 * nv)
    want_p[blocks] = d["parameters"]
    assert_reference(robot.model.parameters(), want_p, f"{robot.name} parameters")
    assert len(robot.model.parameter_names) == 10 * nv and robot.model.parameter_names[0] == "m_1"
    q, v, a = robot.states("q"), robot.states("v"), robot.states("a")
    y = robot.model.regressor(q, v, a)
    assert y.shape == (len(q), nv, 10 * nv)
    want = np.empty_like(y)
    for c, case in enumerate(d["cases"]):
        want[c][np.ix_(robot.perm, blocks)] = np.array(case["regressor"])
    assert_reference(y, want, f"{robot.name} regressor")
    # a single state gives the batch row's bits; Y p is the frictionless rnea without armature
    assert np.array_equal(robot.model.regressor(q[5], v[5], a[5]), y[5])
    if not np.any(robot.model.armature):
        tau = np.einsum("kij,j->ki", y, robot.model.parameters())
        assert_reference(tau, robot.expected("rnea"), f"{robot.name} Y p")
