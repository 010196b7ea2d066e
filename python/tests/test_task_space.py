"""The task-space methods against Pinocchio 4.1's task-space data of the ten reference arms
(crates/armdyn/tests/data/pinocchio-taskspace, provenance in its README), one batch and one by
one; linear-first 6-vectors and rows; batch rows = single calls bit for bit; Λ refused near a
singularity (or damped); the operational-space relations; the errors.
"""

import numpy as np
import pytest

import armdyn
from conftest import REPO, ROBOTS, read_json

TASKSPACE = REPO / "crates" / "armdyn" / "tests" / "data" / "pinocchio-taskspace"
INDEX = read_json(TASKSPACE / "index.json")
REFERENCES = {"LOCAL": "local", "WORLD": "world", "LOCAL_WORLD_ALIGNED": "local_world_aligned"}
# relative to the largest entry of each array, as the issue asks
TOL = 1e-9


def close(got, expected, what):
    got, expected = np.asarray(got, dtype=float), np.asarray(expected, dtype=float)
    assert got.shape == expected.shape, f"{what}: shape {got.shape}, expected {expected.shape}"
    scale = max(np.abs(expected).max(), 1e-300)
    err = np.abs(got - expected).max()
    assert err <= TOL * scale, f"{what}: difference {err:e}, {err / scale:e} of the largest entry"


class Arm:
    def __init__(self, entry):
        self.name = entry["robot"]
        self.model = armdyn.load(ROBOTS / entry["urdf_file"].split("/")[-1])
        self.json = read_json(TASKSPACE / entry["file"])
        self.frame = self.json["frame"]["name"]
        self.parent = self.json["frame"]["parent_joint"]
        names = self.model.joint_names
        # perm[c]: armdyn's dof of the JSON's velocity index c
        self.perm = np.empty(self.model.nv, dtype=int)
        for j in self.json["joints"]:
            self.perm[j["idx_v"]] = names.index(j["name"])
        self.cases = self.json["cases"]

    def states(self, key):
        out = np.empty((len(self.cases), self.model.nv))
        out[:, self.perm] = np.array([c[key] for c in self.cases])
        return out

    def columns(self, x):
        """A Jacobian-shaped array's columns (last axis) in the JSON's order."""
        return np.asarray(x)[..., self.perm]


@pytest.fixture(scope="module", params=[r["robot"] for r in INDEX["robots"]])
def arm(request):
    return Arm(next(r for r in INDEX["robots"] if r["robot"] == request.param))


def test_the_index_lists_the_ten_arms():
    assert len(INDEX["robots"]) == 10


def test_frame_quantities_agree_with_pinocchio(arm):
    m = arm.model
    q, v, a = arm.states("q_angle"), arm.states("v"), arm.states("a")
    for key, ref in REFERENCES.items():
        jac = m.frame_jacobian(q, arm.frame, ref)
        jd = m.frame_jacobian_dot(q, v, arm.frame, ref)
        vel = m.frame_velocity(q, v, arm.frame, ref)
        acc = m.frame_acceleration(q, v, a, arm.frame, ref)
        cla = m.frame_classical_acceleration(q, v, a, arm.frame, ref)
        for c, case in enumerate(arm.cases):
            what = f"{arm.name} case {c} {key}"
            close(arm.columns(jac[c]), case["jacobian"][key], f"{what} jacobian")
            close(arm.columns(jd[c]), case["jacobian_time_variation"][key], f"{what} jacobian_time_variation")
            close(vel[c], case["velocity"][key], f"{what} velocity")
            close(acc[c], case["acceleration"][key], f"{what} acceleration")
            if case["classical_acceleration"].get(key) is not None:
                close(cla[c], case["classical_acceleration"][key], f"{what} classical_acceleration")
        # one state at a time: the same bits as the batch's row
        assert np.array_equal(m.frame_jacobian(q[3], arm.frame, ref), jac[3])
        assert np.array_equal(m.frame_classical_acceleration(q[3], v[3], a[3], arm.frame, ref), cla[3])
    # the bias is the classical acceleration at q̈ = 0
    bias = m.frame_bias_acceleration(q, v, arm.frame)
    cla0 = m.frame_classical_acceleration(q, v, np.zeros_like(a), arm.frame)
    assert np.array_equal(bias, cla0)
    # the parent joint's Hessian (its Jacobian's derivative), local_world_aligned
    h = m.kinematic_hessian(q, arm.parent)
    for c, case in enumerate(arm.cases):
        got = h[c][:, arm.perm[:, None], arm.perm[None, :]]
        close(got, case["parent_joint_kinematic_hessian_lwa"], f"{arm.name} case {c} hessian")


def test_lambda_and_its_inverse_agree_with_pinocchio(arm):
    m = arm.model
    q = arm.states("q_angle")
    li = m.osim_inertia_inverse(q, arm.frame)
    refused = 0
    for c, case in enumerate(arm.cases):
        close(li[c], case["Lambda_inv"], f"{arm.name} case {c} Lambda_inv")
        if case["Lambda"] is None:
            with pytest.raises(ValueError, match="smallest singular value"):
                m.osim_inertia(q[c], arm.frame)
            refused += 1
        else:
            lam = m.osim_inertia(q[c], arm.frame)
            close(lam, case["Lambda"], f"{arm.name} case {c} Lambda")
            assert np.abs(lam @ li[c] - np.eye(6)).max() < 1e-8
    assert refused == next(r for r in INDEX["robots"] if r["robot"] == arm.name)["lambda_null_cases"]


def test_operational_space_relations_and_batches():
    m = armdyn.load("panda")
    rng = np.random.default_rng(7)
    q = rng.uniform(m.lower_limits, m.upper_limits, size=(9, 7))
    qd = rng.normal(size=(9, 7))
    for task, d in [("pose", 6), ("position", 3)]:
        os = m.operational_space(q, qd, "panda_hand_tcp", task=task, damping=1e-6)
        assert set(os) == {"osim_inertia", "osim_inertia_inverse", "mu", "p", "jbar", "null_space"}
        assert os["osim_inertia"].shape == (9, d, d) and os["jbar"].shape == (9, 7, d) and os["null_space"].shape == (9, 7, 7)
        rows = slice(0, 6) if task == "pose" else slice(0, 3)
        for k in range(9):
            j = m.frame_jacobian(q[k], "panda_hand_tcp")[rows]
            assert np.abs(j @ os["null_space"][k]).max() < 1e-8
            minv = np.linalg.inv(m.mass_matrix(q[k]))
            close(os["osim_inertia_inverse"][k], j @ minv @ j.T, f"{task} Λ⁻¹")
            close(os["jbar"][k], minv @ j.T @ os["osim_inertia"][k], f"{task} J̄")
            close(os["p"][k], os["jbar"][k].T @ m.gravity(q[k]), f"{task} p")
            single = m.operational_space(q[k], qd[k], "panda_hand_tcp", task=task, damping=1e-6)
            for key in os:
                assert np.array_equal(single[key], os[key][k]), key
    # damping makes Λ = (Λ⁻¹ + δ² 1)⁻¹ at a singularity (the UR5's wrist, q5 = 0)
    ur5 = armdyn.load("ur5")
    qs = np.array([0.3, -1.0, 1.2, -0.5, 0.0, 0.4])
    with pytest.raises(ValueError, match="tool0"):
        ur5.osim_inertia(qs, "tool0")
    lam = ur5.osim_inertia(qs, "tool0", damping=0.1)
    assert np.abs(lam @ (ur5.osim_inertia_inverse(qs, "tool0") + 0.01 * np.eye(6)) - np.eye(6)).max() < 1e-9


def test_task_space_errors_name_the_culprit():
    m = armdyn.load("ur5")
    q = np.zeros(6)
    with pytest.raises(ValueError, match="no frame or joint named 'hand'.*tool0"):
        m.frame_jacobian(q, "hand")
    with pytest.raises(ValueError, match="unknown reference 'body'"):
        m.frame_velocity(q, q, "tool0", "body")
    with pytest.raises(ValueError, match="unknown task 'orientation'"):
        m.osim_inertia(q, "tool0", task="orientation")
    with pytest.raises(ValueError, match="damping = -1 must be finite and ≥ 0"):
        m.osim_inertia(q, "tool0", damping=-1.0)
    with pytest.raises(ValueError, match="qd has length 5"):
        m.frame_velocity(q, np.zeros(5), "tool0")
    bad = np.zeros((4, 6))
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="state 2 of the batch: q\\[1\\] is NaN"):
        m.frame_jacobian_dot(bad, np.zeros((4, 6)), "tool0")
    singular = np.tile([0.3, -1.0, 1.2, -0.5, 0.0, 0.4], (3, 1))
    with pytest.raises(ValueError, match="state 0 of the batch: the operational-space inertia of frame 'tool0' is refused"):
        m.osim_inertia(singular, "tool0")
