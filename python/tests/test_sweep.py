"""armdyn.sweep with the serial backend (no Ray needed), and the bindings it stands on:
Model.with_payload, Trajectory.q_ref, simulate(controller_model=...)."""

import numpy as np
import pytest

import armdyn
from armdyn import sweep


def ct_case(**extra):
    """A computed-torque case on the UR5 that starts on its sinusoidal reference."""
    a, f = 0.4, 0.5
    case = dict(
        controller="computed-torque", q0=np.zeros(6), qd0=np.full(6, a * 2 * np.pi * f),
        setpoint=np.zeros(6), amplitude=a, frequency=f, kp=100.0, kd=20.0,
    )
    case.update(extra)
    return case


# --- the bindings -----------------------------------------------------------------------------


def test_a_payload_adds_its_mass_and_its_gravity_torque():
    m = armdyn.load("ur5")
    q = np.array([0.3, -0.8, 1.1, -0.4, 0.7, 0.2])
    g_vec = m.gravity_vector
    p = m.with_payload(2.5, [0.0, 0.0, 0.0], frame="tool0")
    assert p.total_mass == pytest.approx(m.total_mass + 2.5, abs=1e-12)
    # P = −m gᵀ c  ⇒  Δg(q) = −m J_v(tool0)ᵀ g for a point mass at tool0's origin.
    jv = m.jacobian(q, "tool0")[3:]
    assert np.allclose(p.gravity(q) - m.gravity(q), -2.5 * jv.T @ g_vec, rtol=0, atol=1e-12)
    # The same payload given in the last joint's frame, through tool0's placement there.
    x = np.linalg.inv(m.frame_placement(q, m.joint_names[-1])) @ m.frame_placement(q, "tool0")
    same = m.with_payload(2.5, x[:3, 3])
    assert np.allclose(same.mass_matrix(q), p.mass_matrix(q), rtol=0, atol=1e-12)
    assert np.allclose(same.gravity(q), p.gravity(q), rtol=0, atol=1e-12)
    # A massless payload changes nothing.
    assert np.array_equal(m.with_payload(0.0, [0.1, 0.0, 0.0]).mass_matrix(q), m.mass_matrix(q))
    # A rotational inertia about the centre of mass adds to M.
    heavy = m.with_payload(1.0, [0, 0, 0.1], inertia=np.diag([0.01, 0.01, 0.02]))
    assert heavy.mass_matrix(q)[5, 5] > m.with_payload(1.0, [0, 0, 0.1]).mass_matrix(q)[5, 5]


@pytest.mark.parametrize(
    "args, message",
    [
        ((-1.0, [0, 0, 0]), "payload mass = -1"),
        ((1.0, [0, 0]), "com"),
        ((1.0, [0, 0, np.nan]), "com"),
        ((1.0, [0, 0, 0], np.eye(2)), "inertia has shape (2, 2)"),
        ((1.0, [0, 0, 0], None, "no_such_link"), "no_such_link"),
        ((1.0, [0, 0, 0], None, "world"), "fixed to the base"),
        ((1.0, [0, 0, 0], -np.eye(3)), "inertia"),
    ],
)
def test_bad_payloads_raise_value_error(args, message):
    m = armdyn.load("ur5")
    if isinstance(args[-1], str) and args[-1] == "world" and "world" not in m.frame_names:
        args = args[:-1] + (m.base_link,)
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        m.with_payload(*args)


def test_q_ref_is_what_the_controller_tracks():
    m = armdyn.load("planar2")
    assert m.simulate(duration=0.1).q_ref is None
    tr = m.simulate(duration=0.1, controller="pd", setpoint=[0.2, -0.1])
    assert tr.q_ref.shape == (101, 2) and np.all(tr.q_ref == [0.2, -0.1])
    tr = m.simulate(duration=0.5, controller="computed-torque", setpoint=[0.1, 0.2], amplitude=[0.3, 0.1],
                    frequency=2.0, phase=[0.0, 1.0])
    expected = np.array([0.1, 0.2]) + np.array([0.3, 0.1]) * np.sin(2 * np.pi * 2.0 * tr.t[:, None] + [0.0, 1.0])
    assert np.allclose(tr.q_ref, expected, rtol=0, atol=1e-15)


def test_a_nominal_controller_with_the_exact_model_tracks_as_the_continuous_one():
    m = armdyn.load("ur5")
    kw = ct_case()
    continuous = m.simulate(duration=1.0, **kw)
    sampled = m.simulate(duration=1.0, controller_model=m, **kw)
    assert len(sampled) == len(continuous) == 1001
    # The held torque differs from the continuous law by O(dt): both track to well under 1e-3.
    assert np.max(np.abs(continuous.q - continuous.q_ref)) < 1e-6
    assert np.max(np.abs(sampled.q - sampled.q_ref)) < 1e-3
    assert sampled.steps == 1000 and sampled.evaluations == 4000
    # The torque recorded at each sample is the one held over the next interval: with it the
    # energy balance closes to the integrator's error.
    balance = (sampled.energy - sampled.energy[0]) - (sampled.actuator_work - sampled.friction_work - sampled.impact_work)
    assert np.max(np.abs(balance)) < 1e-8


def test_a_controller_that_does_not_know_the_payload_tracks_worse():
    m = armdyn.load("ur5")
    errors = []
    for mass in [0.0, 1.0, 3.0]:
        tr = m.with_payload(mass, [0, 0, 0.05]).simulate(duration=1.0, controller_model=m, **ct_case())
        errors.append(np.max(np.abs(tr.q - tr.q_ref)))
    assert errors[0] < 1e-3 < errors[1] < errors[2]
    # The controller that knows it (the default: the simulated model) still tracks.
    tr = m.with_payload(3.0, [0, 0, 0.05]).simulate(duration=1.0, **ct_case())
    assert np.max(np.abs(tr.q - tr.q_ref)) < 1e-6


def test_controller_model_errors():
    m = armdyn.load("ur5")
    with pytest.raises(ValueError, match="controller_model needs controller"):
        m.simulate(duration=0.1, controller_model=m)
    with pytest.raises(ValueError, match="controller_model has joints"):
        m.simulate(duration=0.1, controller="pd", controller_model=armdyn.load("panda"))
    with pytest.raises(armdyn.SimulationError, match="control interval") as e:
        m.simulate(duration=0.5, controller="pd", kp=1e12, kd=0.0, controller_model=m, setpoint=np.ones(6))
    assert len(e.value.trajectory) >= 1


# --- simulate_many ----------------------------------------------------------------------------


def test_summaries_are_those_of_each_simulation_in_case_order():
    m = armdyn.load("ur5")
    cases = [ct_case(payload={"mass": mass, "com": [0, 0, 0.05]}, controller_model="nominal") for mass in [2.0, 0.0, 1.0]]
    cases.append(dict(q0=np.full(6, 0.2), friction="none"))
    cases.append(dict(controller="pd-gravity", setpoint=np.full(6, 0.1), gravity=[0, 0, -1.62], friction_scale=2.0))
    results = sweep.simulate_many("ur5", cases, duration=0.5, dt=1e-3)
    assert [r["case"] for r in results] == list(range(len(cases)))
    for case, r in zip(cases, results):
        model = m
        if "payload" in case:
            model = m.with_payload(case["payload"]["mass"], case["payload"]["com"])
        if "gravity" in case:
            model = model.with_gravity(case["gravity"])
        kw = {k: v for k, v in case.items() if k in sweep.SIMULATE_KEYS}
        tr = model.simulate(duration=0.5, dt=1e-3, controller_model=m if "payload" in case else None, **kw)
        assert r["error"] is None and r["steps"] == tr.steps == 500 and r["t_final"] == 0.5
        assert np.array_equal(r["q_final"], tr.q[-1]) and np.array_equal(r["qd_final"], tr.qd[-1])
        balance = (tr.energy - tr.energy[0]) - (tr.actuator_work - tr.friction_work - tr.impact_work)
        assert r["energy_drift"] == np.max(np.abs(balance))
        if "controller" in case:
            assert r["max_tracking_error"] == np.max(np.abs(tr.q - tr.q_ref))
        else:
            assert r["max_tracking_error"] is None
    # More payload, more error (the controller does not know it); the passive arm's energy holds.
    e = [r["max_tracking_error"] for r in results[:3]]
    assert e[1] < e[2] < e[0]
    assert results[3]["energy_drift"] < 1e-8


def test_friction_scale_scales_both_coefficients():
    cases = [dict(friction_scale=s, qd0=np.ones(7)) for s in [0.0, 1.0, [1.0] * 6 + [10.0]]]
    r = sweep.simulate_many("panda", cases, duration=0.2)
    m = armdyn.load("panda")
    for scale, res in zip([0.0, 1.0, np.array([1.0] * 6 + [10.0])], r):
        tr = m.with_friction(m.damping * scale, m.coulomb_friction * scale).simulate(duration=0.2, qd0=np.ones(7))
        assert np.array_equal(res["q_final"], tr.q[-1])
    assert not np.array_equal(r[0]["qd_final"], r[1]["qd_final"])


def test_a_failing_case_reports_its_error_and_the_others_complete(tmp_path):
    cases = [dict(tau=np.full(6, 1.0)) for _ in range(4)]
    cases[1] = dict(tau=np.full(6, 1e9))  # diverges within a step
    cases[2] = dict(tau_file=str(tmp_path / "missing.csv"))
    results = sweep.simulate_many("ur5", cases, duration=0.2)
    assert results[1]["error"].startswith("SimulationError: simulation diverged at step 1")
    assert results[1]["steps"] == 1 and results[1]["t_final"] == 0.0 and results[1]["q_final"].shape == (6,)
    assert results[2]["error"].startswith("FileNotFoundError") and results[2]["q_final"] is None
    for k in (0, 3):
        assert results[k]["error"] is None and results[k]["steps"] == 200
    assert np.array_equal(results[0]["q_final"], results[3]["q_final"])


def test_trajectories_go_to_parquet_with_the_csv_columns(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    m = armdyn.load("planar2")
    cases = [dict(tau=[1.0, 0.0]), dict(tau=[1e12, 0.0])]
    results = sweep.simulate_many("planar2", cases, duration=0.1, out_dir=tmp_path / "runs")
    assert results[0]["path"] == str(tmp_path / "runs" / "case-000000.parquet")
    table = pq.read_table(results[0]["path"])
    names = m.joint_names
    header = ["t"] + [f"{p}_{j}" for p in ["q", "qd", "tau"] for j in names] + ["kinetic_energy", "potential_energy", "energy"]
    assert table.column_names == header
    tr = m.simulate(duration=0.1, tau=[1.0, 0.0])
    assert table.num_rows == len(tr) == 101
    assert np.array_equal(table["t"].to_numpy(), tr.t)
    assert np.array_equal(table[f"qd_{names[1]}"].to_numpy(), tr.qd[:, 1])
    assert np.array_equal(table["energy"].to_numpy(), tr.energy)
    # The diverged case keeps the samples before the failure.
    assert pq.read_table(results[1]["path"]).num_rows == len(armdyn.load("planar2").simulate(duration=1e-3, tau=[1.0, 0.0])) - 1
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == ["case-000000.parquet", "case-000001.parquet"]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(cases=[dict(q_0=[0] * 6)]), r"cases\[0\]: unknown key 'q_0'"),
        (dict(cases=[{}, dict(q0=[0.0] * 5)]), r"cases\[1\]\['q0'\] has shape \(5,\), expected \(6,\)"),
        (dict(cases=[dict(kp=[1.0, 2.0])]), r"cases\[0\]\['kp'\] must be one number or one per joint"),
        (dict(cases=[dict(gravity=[0, 0])]), r"cases\[0\]\['gravity'\] has shape"),
        (dict(cases=[dict(payload={"mass": 1.0, "centre": [0, 0, 0]})]), r"cases\[0\]\['payload'\]: unknown key 'centre'"),
        (dict(cases=[dict(payload={"com": [0, 0, 0]})]), r"needs a 'mass'"),
        (dict(cases=[dict(payload={"mass": 1.0, "frame": "nowhere"})]), r"cases\[0\]: .*nowhere"),
        (dict(cases=[dict(controller="lqr")]), r"cases\[0\]\['controller'\] = 'lqr'"),
        (dict(cases=[dict(controller_model="nominal")]), r"controller_model='nominal' needs a controller"),
        (dict(cases=[dict(friction_scale=-1.0)]), r"scales must be ≥ 0"),
        (dict(cases=[[1, 2]]), r"cases\[0\] is a list"),
        (dict(cases=[{}], backend="dask"), r"unknown backend 'dask'"),
        (dict(cases=[{}], num_cpus=0), r"num_cpus = 0"),
        (dict(cases=[{}], dt=0.0), r"dt = 0.0"),
        (dict(cases=[{}], integrator="leapfrog"), r"integrator = 'leapfrog'"),
        (dict(cases=[{}], cases_per_task=0), r"cases_per_task = 0"),
    ],
)
def test_bad_input_raises_value_error_naming_the_culprit(kwargs, message):
    with pytest.raises(ValueError, match=message):
        sweep.simulate_many("ur5", duration=0.1, **kwargs)


def test_friction_scale_refuses_direction_dependent_friction():
    with pytest.raises(ValueError, match=r"cases\[0\]: friction_scale: joint .* direction-dependent"):
        sweep.simulate_many("puma560", [dict(friction_scale=0.5)], duration=0.1)


def test_an_unknown_model_raises_model_error():
    with pytest.raises(armdyn.ModelError):
        sweep.simulate_many("no_such_robot", [{}], duration=0.1)


def test_progress_goes_to_stderr(capsys):
    sweep.simulate_many("planar2", [{}] * 3, duration=0.01, progress=True)
    err = capsys.readouterr().err
    assert "sweep: 3/3 cases" in err and err.endswith("\n")
    sweep.simulate_many("planar2", [{}] * 3, duration=0.01, progress=False)
    assert capsys.readouterr().err == ""


# --- sample_dynamics --------------------------------------------------------------------------


def test_samples_are_the_batch_functions_on_states_within_the_limits():
    m = armdyn.load("panda")
    s = sweep.sample_dynamics("panda", n=2500, seed=3, shard_size=1000, include=("M", "g", "C", "bias"))
    assert s["q"].shape == (2500, 7) and s["M"].shape == (2500, 7, 7)
    assert np.array_equal(s["sample"], np.arange(2500))
    assert np.all(s["q"] >= m.lower_limits) and np.all(s["q"] <= m.upper_limits)
    assert np.all(np.abs(s["qd"]) <= m.velocity_limits) and np.all(np.abs(s["tau"]) <= m.effort_limits)
    assert np.array_equal(s["qdd"], m.forward_dynamics(s["q"], s["qd"], s["tau"]))
    assert np.array_equal(s["M"], m.mass_matrix(s["q"]))
    assert np.array_equal(s["g"], m.gravity(s["q"]))
    assert np.array_equal(s["C"], m.coriolis(s["q"], s["qd"]))
    assert np.array_equal(s["bias"], m.bias(s["q"], s["qd"]))
    # q̈ solves the equation of motion.
    k = 1234
    tau = m.inverse_dynamics(s["q"][k], s["qd"][k], s["qdd"][k])
    assert np.allclose(tau, s["tau"][k], rtol=1e-9, atol=1e-9)


def test_samples_depend_on_seed_and_shard_only():
    a = sweep.sample_dynamics("ur5", n=300, seed=1, shard_size=100, include=())
    b = sweep.sample_dynamics("ur5", n=300, seed=1, shard_size=100, include=())
    c = sweep.sample_dynamics("ur5", n=300, seed=2, shard_size=100, include=())
    assert set(a) == {"sample", "q", "qd", "tau", "qdd"}
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not np.array_equal(a["q"], c["q"])
    # Shard 1 is its own stream: the first 200 samples of a 200-sample run are the same.
    d = sweep.sample_dynamics("ur5", n=200, seed=1, shard_size=100, include=())
    assert np.array_equal(d["q"], a["q"][:200])
    # Bounds where a model has no limits, and given ones.
    e = sweep.sample_dynamics("planar2", n=1000, seed=0, qd_max=0.5, tau_max=[1.0, 2.0], include=("g",))
    assert np.all(np.abs(e["q"]) <= np.pi) and np.all(np.abs(e["qd"]) <= 0.5)
    assert np.all(np.abs(e["tau"]) <= [1.0, 2.0]) and np.max(np.abs(e["tau"][:, 1])) > 1.0


def test_shards_go_to_parquet(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    m = armdyn.load("ur5")
    paths = sweep.sample_dynamics("ur5", n=250, seed=4, shard_size=100, out_dir=str(tmp_path))
    assert paths == [str(tmp_path / f"shard-0000{k}.parquet") for k in range(3)]
    tables = [pq.read_table(p) for p in paths]
    assert [t.num_rows for t in tables] == [100, 100, 50]
    names = m.joint_names
    assert tables[0].column_names == (
        ["sample"] + [f"{p}_{j}" for p in ["q", "qd", "tau", "qdd"] for j in names]
        + [f"M_{i}_{j}" for i in range(6) for j in range(6)] + [f"g_{j}" for j in names]
    )
    mem = sweep.sample_dynamics("ur5", n=250, seed=4, shard_size=100)
    assert np.array_equal(np.concatenate([t["sample"].to_numpy() for t in tables]), np.arange(250))
    assert np.array_equal(tables[2][f"qdd_{names[3]}"].to_numpy(), mem["qdd"][200:, 3])
    assert np.array_equal(tables[1]["M_2_4"].to_numpy(), mem["M"][100:200, 2, 4])
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"shard-0000{k}.parquet" for k in range(3)]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(n=0), r"n = 0 must be a positive integer"),
        (dict(n=-5), r"n = -5"),
        (dict(n=2.5), r"n = 2.5"),
        (dict(n=10, shard_size=0), r"shard_size = 0"),
        (dict(n=10, include=("M", "J")), r"include: unknown 'J'"),
        (dict(n=10, seed=-1), r"seed = -1"),
        (dict(n=10, backend="spark"), r"unknown backend 'spark'"),
        (dict(n=10, friction="dry"), r"friction = 'dry'"),
        (dict(n=10, qd_max=[1.0, 2.0]), r"qd_max must be one number or one per joint"),
    ],
)
def test_bad_sample_input_raises_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        sweep.sample_dynamics("ur5", **kwargs)


# --- starting a local Ray runtime ---------------------------------------------------------------


class FakeRay:
    """Stands in for the `ray` module: its first `failures` starts fail as Ray's do on a loaded
    machine (an assertion inside ray/_private/node.py)."""

    def __init__(self, failures):
        self.failures, self.inits, self.shutdowns, self.up = failures, 0, 0, False

    def is_initialized(self):
        return self.up

    def init(self, **kwargs):
        self.inits += 1
        if self.inits <= self.failures:
            raise AssertionError("internal_kv not initialized")
        self.up = True

    def shutdown(self):
        self.shutdowns += 1
        self.up = False


def test_a_local_runtime_that_fails_to_start_once_is_started_again(monkeypatch):
    fake = FakeRay(failures=1)
    monkeypatch.setitem(__import__("sys").modules, "ray", fake)
    assert sweep._connect(None, 2) is fake
    assert fake.up and fake.inits == 2 and fake.shutdowns == 1


def test_a_local_runtime_that_never_starts_is_a_runtime_error_naming_the_cause(monkeypatch):
    fake = FakeRay(failures=5)
    monkeypatch.setitem(__import__("sys").modules, "ray", fake)
    with pytest.raises(RuntimeError, match="could not start or join a local Ray runtime in 2 attempts.*internal_kv"):
        sweep._connect(None, 2)
    assert not fake.up and fake.inits == 2


def test_a_cluster_connection_that_fails_once_is_made_again(monkeypatch):
    fake = FakeRay(failures=1)
    monkeypatch.setitem(__import__("sys").modules, "ray", fake)
    assert sweep._connect("ray://127.0.0.1:10001", None) is fake
    assert fake.up and fake.inits == 2 and fake.shutdowns == 1
