"""Model.estimate_payload (issue #33): a tool's mass, centre of mass and inertia from a log, with
the log given as arrays or as the CSV the CLI reads; the estimate attaches with with_payload;
bad input raises a ValueError naming the culprit."""

import os
import re

import numpy as np
import pytest

import armdyn
from conftest import REPO

FRAME = "tool0"


def tool():
    """A 1.4 kg tool, its centre of mass off the flange axis, a full inertia."""
    rot = np.array([[0.36, 0.48, -0.8], [-0.8, 0.6, 0.0], [0.48, 0.64, 0.6]])
    inertia = rot @ np.diag([3e-3, 4e-3, 5e-3]) @ rot.T
    return 1.4, np.array([0.04, -0.03, 0.09]), inertia


def sinusoid_log(real, seconds=10.0, dt=1e-3, noise=0.01, seed=0):
    """τ of `real` along a sinusoid per joint (exact q, q̇, q̈), with Gaussian noise of `noise` ×
    each joint's RMS torque."""
    t = np.arange(0.0, seconds + dt / 2, dt)
    n = real.nv
    w = 2 * np.pi * np.linspace(0.11, 0.37, n)
    amp = np.linspace(0.9, 0.6, n)
    phase = np.linspace(0.0, 2.0, n)
    arg = np.outer(t, w) + phase
    q = amp * np.sin(arg)
    qd = amp * w * np.cos(arg)
    qdd = -amp * w * w * np.sin(arg)
    tau = real.inverse_dynamics(q, qd, qdd)
    rng = np.random.default_rng(seed)
    tau = tau + noise * np.sqrt(np.mean(tau**2, axis=0)) * rng.standard_normal(tau.shape)
    return {"t": t, "q": q, "qd": qd, "qdd": qdd, "tau": tau}


def write_csv(path, model, log):
    names = model.joint_names
    header = ["t"] + [f"{p}_{j}" for p in ("q", "qd", "tau") for j in names]
    rows = np.column_stack([log["t"], log["q"], log["qd"], log["tau"]])
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(repr(float(x)) for x in r) + "\n")


def test_a_tool_is_estimated_from_arrays_and_attaches_with_with_payload():
    arm = armdyn.load("ur5")
    mass, com, inertia = tool()
    real = arm.with_payload(mass, com, inertia, frame=FRAME)
    est, report = arm.estimate_payload(sinusoid_log(real), FRAME)
    assert set(est) == {"mass", "com", "inertia", "frame"} and est["frame"] == FRAME
    assert abs(est["mass"] - mass) < 0.02 * mass
    assert np.linalg.norm(est["com"] - com) < 5e-3
    assert est["com"].shape == (3,) and est["inertia"].shape == (3, 3)
    assert report["physically_consistent"] and report["method"] == "physical"
    assert report["unseen"] == [] and report["condition_number"] > 1.0
    assert [p["name"] for p in report["parameters"]][:4] == ["m", "mc_x", "mc_y", "mc_z"]
    # the reported standard deviation describes the error of the mass
    sigma = report["mass"]["std"]
    assert 0 < sigma < 0.01 * mass and abs(est["mass"] - mass) < 5 * sigma
    # the estimate, attached, is the arm carrying the tool
    carried = arm.with_payload(**est)
    assert carried.total_mass == pytest.approx(real.total_mass, rel=1e-3)
    q = np.array([0.3, -0.8, 1.1, -0.4, 0.7, 0.2])
    # its gravity torque is the real arm's to the estimate's accuracy (m g δc: 0.03 N·m for 2 mm),
    # where the arm alone is off by several N·m
    assert np.abs(carried.gravity(q) - real.gravity(q)).max() < 0.03
    assert np.abs(arm.gravity(q) - real.gravity(q)).max() > 3.0


def test_the_csv_log_and_the_same_arrays_give_the_same_estimate(tmp_path):
    arm = armdyn.load("ur5")
    real = arm.with_payload(*tool(), frame=FRAME)
    log = sinusoid_log(real, seconds=4.0, noise=0.0)
    # without qdd: both differentiate q̇ by the same filter, bit for bit
    arrays = {k: v for k, v in log.items() if k != "qdd"}
    from_arrays = arm.estimate_payload(arrays, FRAME, method="ols")
    write_csv(tmp_path / "log.csv", arm, log)
    from_csv = arm.estimate_payload(tmp_path / "log.csv", FRAME, method="ols")
    assert from_csv[0]["mass"] == from_arrays[0]["mass"]
    assert np.array_equal(from_csv[0]["inertia"], from_arrays[0]["inertia"])
    assert from_csv[1]["notes"] == from_arrays[1]["notes"] and len(from_csv[1]["notes"]) == 1


def test_the_arm_friction_is_refitted_alongside():
    arm = armdyn.load("ur5")
    damping, coulomb = np.linspace(2.0, 0.3, 6), np.linspace(3.0, 0.5, 6)
    real = arm.with_friction(damping, coulomb).with_payload(*tool(), frame=FRAME)
    est, report = arm.estimate_payload(sinusoid_log(real), FRAME, friction="full")
    assert np.allclose(report["friction"]["damping"], damping, rtol=0.05)
    assert np.allclose(report["friction"]["coulomb"], coulomb, rtol=0.05)
    assert abs(est["mass"] - 1.4) < 0.03


@pytest.mark.parametrize(
    "log, frame, kwargs, error, message",
    [
        (None, "nowhere", {}, ValueError, "nowhere"),
        (None, "base_link", {}, ValueError, "fixed to the base"),
        (None, FRAME, {"method": "magic"}, ValueError, "unknown method 'magic'"),
        (None, FRAME, {"friction": "sticky"}, ValueError, "unknown friction 'sticky'"),
        ({"t": np.arange(3.0), "q": np.zeros((3, 6))}, FRAME, {}, ValueError, "log has no 'tau'"),
        ({"t": np.arange(3.0), "q": np.zeros((3, 5)), "tau": np.zeros((3, 6))}, FRAME, {}, ValueError,
         r"log\['q'\] has shape \(3, 5\), expected \(3, 6\)"),
        ({"t": np.arange(2.0), "q": np.zeros((2, 6)), "tau": np.zeros((2, 6))}, FRAME, {}, ValueError,
         "2 data rows: at least 3"),
        ("no_such_log.csv", FRAME, {}, FileNotFoundError, "no_such_log.csv"),
        (3.5, FRAME, {}, TypeError, "log must be a CSV path .* or a mapping of arrays, not float"),
        ({"t": np.arange(3.0), "q": np.zeros((3, 6)), "tau": np.zeros((3, 6))}, FRAME, {"friction": "full"},
         ValueError, r"3 samples \(18 equations\) for 22 unknowns"),
    ],
)
def test_bad_payload_estimates_raise_errors_naming_the_culprit(log, frame, kwargs, error, message):
    arm = armdyn.load("ur5")
    if log is None:
        log = sinusoid_log(arm, seconds=0.5)
    with pytest.raises(error, match=message):
        arm.estimate_payload(log, frame, **kwargs)


def test_a_nan_in_the_log_names_the_sample_and_the_column():
    arm = armdyn.load("ur5")
    log = sinusoid_log(arm, seconds=0.5)
    log["qd"][7, 2] = np.nan
    with pytest.raises(ValueError, match="log sample 7: column 'qd_elbow_joint': 'NaN' is not a finite number"):
        arm.estimate_payload(log, FRAME)


def test_the_python_guide_payload_example_runs(capsys):
    text = (REPO / "docs" / "python.md").read_text(encoding="utf-8")
    start = text.index("- Payloads:")
    block = re.search(r"```python\n(.*?)```", text[start:], flags=re.S).group(1)
    code = "\n".join(line[2:] if line.startswith("  ") else line for line in block.splitlines())
    cwd = os.getcwd()
    os.chdir(REPO)
    try:
        exec(compile(code, "docs/python.md payload example", "exec"), {"__name__": "__docs__"})
    finally:
        os.chdir(cwd)
    assert "mass 1.2" in capsys.readouterr().out
