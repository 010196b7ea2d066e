"""Model.simulate: shapes, energy conservation of the passive arm, the energy balance with
torques and friction, every integrator and input of the CLI."""

import numpy as np
import pytest

import armdyn
from conftest import UR5


def test_result_arrays_and_counters():
    m = armdyn.load("planar2")
    tr = m.simulate(duration=1.0, dt=1e-3, integrator="rk4", q0=[0.5, 0.5], qd0=[0.0, 0.0])
    assert len(tr) == 1001 and tr.t.shape == (1001,)
    for a in [tr.q, tr.qd, tr.tau]:
        assert a.shape == (1001, 2) and a.dtype == np.float64
    for a in [tr.energy, tr.kinetic_energy, tr.potential_energy, tr.actuator_work, tr.friction_work, tr.impact_work]:
        assert a.shape == (1001,)
    assert np.array_equal(tr.energy, tr.kinetic_energy + tr.potential_energy)
    assert tr.t[0] == 0.0 and tr.t[-1] == 1.0
    assert np.array_equal(tr.q[0], [0.5, 0.5]) and np.array_equal(tr.qd[0], [0.0, 0.0])
    assert tr.steps == 1000 and tr.evaluations == 4000 and tr.rejected == 0
    assert tr.joint_names == m.joint_names
    assert np.all(tr.tau == 0.0)
    # The recorded states are the model's: T and P agree with the functions.
    assert np.allclose(tr.kinetic_energy, m.kinetic_energy(tr.q, tr.qd), rtol=0, atol=1e-12)
    assert np.allclose(tr.potential_energy, m.potential_energy(tr.q), rtol=0, atol=1e-12)


@pytest.mark.parametrize("spec", ["planar2", "planar3", UR5, "panda"])
def test_passive_arm_conserves_energy(spec):
    m = armdyn.load(spec)
    tr = m.simulate(duration=2.0, dt=1e-3, integrator="rk4", friction="none", joint_limits="ignore")
    drift = np.max(np.abs(tr.energy - tr.energy[0]))
    scale = max(1.0, np.max(np.abs(tr.kinetic_energy)))
    assert drift < 1e-6 * scale, f"{spec}: energy drift {drift:e} J"


def test_drift_shrinks_with_the_step_as_rk4_should():
    m = armdyn.load("planar2")
    drift = []
    for dt in [4e-3, 2e-3]:
        tr = m.simulate(duration=2.0, dt=dt, friction="none")
        drift.append(np.max(np.abs(tr.energy - tr.energy[0])))
    assert drift[1] < drift[0] / 8  # order 4: 16× in theory


def test_dopri5_conserves_energy_with_tight_tolerances():
    m = armdyn.load("planar2")
    tr = m.simulate(duration=2.0, dt=0.01, integrator="dopri5", atol=1e-11, rtol=1e-11, friction="none")
    assert len(tr) == 201
    assert np.max(np.abs(tr.energy - tr.energy[0])) < 1e-7


def test_energy_balance_with_torques_and_friction():
    """E(t) − E(0) = W_τ − W_f, to the integrator's error (larger where Coulomb friction jumps
    at q̇ = 0 inside a step, and shrinking with dt)."""
    m = armdyn.load("planar2:b=0.3,fc=0.2")
    for dt, bound in [(1e-3, 1e-7), (1e-4, 1e-9)]:
        tr = m.simulate(duration=1.0, dt=dt, tau=[1.0, 0.5])
        assert np.all(tr.tau == [1.0, 0.5])
        assert tr.friction_work[-1] > 0 and tr.actuator_work[-1] != 0
        balance = (tr.energy - tr.energy[0]) - (tr.actuator_work - tr.friction_work)
        assert np.max(np.abs(balance)) < bound, dt


@pytest.mark.parametrize("integrator", ["euler", "semi-implicit-euler", "semi_implicit_euler", "rk4", "dopri5"])
def test_every_integrator_runs(integrator):
    tr = armdyn.load("planar2").simulate(duration=0.1, dt=1e-3, integrator=integrator)
    assert len(tr) == 101 and np.all(np.isfinite(tr.q))


def test_pd_gravity_reaches_the_setpoint():
    m = armdyn.load("planar2")
    tr = m.simulate(duration=10.0, controller="pd-gravity", setpoint=[1.0, -0.5], kp=[50, 20], kd=[10, 5])
    assert np.allclose(tr.q[-1], [1.0, -0.5], atol=1e-4)
    tr = m.simulate(duration=10.0, controller="pd_gravity", setpoint=[1.0, -0.5], kp=50, kd=10)
    assert np.allclose(tr.q[-1], [1.0, -0.5], atol=1e-3)


def test_computed_torque_tracks_a_sinusoid():
    m = armdyn.load(UR5)
    tr = m.simulate(
        duration=1.0, controller="computed-torque", q0=np.zeros(6), qd0=np.full(6, 0.3 * np.pi),
        setpoint=np.zeros(6), amplitude=0.3, frequency=0.5, kp=400, kd=40,
    )
    ref = 0.3 * np.sin(2 * np.pi * 0.5 * tr.t)
    assert np.max(np.abs(tr.q - ref[:, None])) < 1e-6


def test_torque_and_reference_files(tmp_path):
    m = armdyn.load("planar2")
    tau_csv = tmp_path / "tau.csv"
    tau_csv.write_text("t,tau_joint1,tau_joint2\n0,1,0\n1,1,0\n")
    a = m.simulate(duration=0.5, tau_file=tau_csv)
    b = m.simulate(duration=0.5, tau=[1.0, 0.0])
    assert np.array_equal(a.q, b.q)
    ref = tmp_path / "ref.csv"
    ref.write_text("t,q_joint1,q_joint2\n0,0.5,0.5\n1,0.6,0.4\n2,0.7,0.3\n")
    tr = m.simulate(duration=2.0, controller="computed-torque", reference_file=str(ref), kp=100, kd=20)
    assert np.allclose(tr.q[-1], [0.7, 0.3], atol=1e-3)


def test_torque_limits_clamp_the_input():
    m = armdyn.load(UR5)
    tr = m.simulate(duration=0.2, controller="pd", setpoint=np.full(6, 1.0), q0=np.zeros(6), max_tau=5.0)
    assert np.max(np.abs(tr.tau)) <= 5.0
    tr = m.simulate(duration=0.2, controller="pd", setpoint=np.full(6, 1.0), q0=np.zeros(6), torque_limits=True)
    assert np.all(np.abs(tr.tau) <= m.effort_limits)


def test_joint_limits_stop_the_arm():
    m = armdyn.load("panda")
    tr = m.simulate(duration=1.0, tau=[0, 0, 0, 20, 0, 0, 0], q0=np.zeros(7) + [0, 0, 0, -1.0, 0, 1.0, 0])
    assert tr.limit_stops > 0 and tr.impact_work[-1] > 0
    assert np.all(tr.q <= m.upper_limits + 1e-12) and np.all(tr.q >= m.lower_limits - 1e-12)
    balance = (tr.energy - tr.energy[0]) - (tr.actuator_work - tr.friction_work - tr.impact_work)
    assert np.max(np.abs(balance)) < 1e-6


def test_default_initial_state_is_the_clis():
    m = armdyn.load("panda")
    tr = m.simulate(duration=0.001)
    assert np.array_equal(tr.q[0], np.clip(0.5, m.lower_limits, m.upper_limits))
    assert np.array_equal(tr.qd[0], np.zeros(7))


def test_simulation_is_deterministic():
    m = armdyn.load(UR5)
    a, b = m.simulate(duration=0.3), m.simulate(duration=0.3)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.energy, b.energy)
