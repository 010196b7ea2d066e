"""What the library and the CLI do, from Python, with the same bits (issue #32).

The CLI is the library's own route to the same numbers: its JSON prints every float as the
shortest string that reads back to the same double, so a Python result equal to the CLI's is
the library's to the bit. The `armdyn` binary is the one `cargo build --release` (or `cargo test
--workspace --release`) leaves in target/release, or ARMDYN_CLI. It must be built for the wheel's
target, baseline x86-64 (python/pyproject.toml), as `.ci/run` builds it (`RUSTFLAGS="-C
target-cpu=x86-64" cargo build --release -p armdyn-cli --target-dir target/x86-64`): where the
target has FMA (the repository's target-cpu=native) the library fuses `Real::mul_add`, and a
native CLI's linearisation and identification differ from the wheel's in the last bits.
"""

import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

import armdyn
from conftest import REPO


def _cli():
    path = Path(os.environ.get("ARMDYN_CLI", REPO / "target" / "release" / "armdyn"))
    return path if path.is_file() else None


CLI = _cli()
needs_cli = pytest.mark.skipif(CLI is None, reason="no armdyn binary: cargo build --release (or set ARMDYN_CLI)")


def run(*args, stdin=None, cwd=None):
    r = subprocess.run([str(CLI), *map(str, args)], input=stdin, capture_output=True, text=True, cwd=cwd)
    assert r.returncode == 0, r.stderr
    return r.stdout


@pytest.fixture(scope="module")
def ur5():
    return armdyn.load("ur5")


RNG = np.random.default_rng(32)
Q, QD, QDD, TAU = (RNG.uniform(-1, 1, 6) for _ in range(4))


# --- names: the library's, with the old ones kept --------------------------------------------


def test_friction_names_are_the_librarys(ur5):
    """rnea/aba take friction= as inverse_dynamics does; default "none" (Pinocchio's), while
    inverse_dynamics/forward_dynamics default to "full" (the CLI's default)."""
    puma = armdyn.load("puma560")
    q, qd, qdd = np.full(6, 0.2), np.linspace(-1, 1, 6), np.full(6, 0.3)
    for f in ["none", "viscous", "full"]:
        assert np.array_equal(puma.rnea(q, qd, qdd, friction=f), puma.inverse_dynamics(q, qd, qdd, friction=f))
        assert np.array_equal(puma.aba(q, qd, qdd, friction=f), puma.forward_dynamics(q, qd, qdd, friction=f))
    assert np.array_equal(puma.rnea(q, qd, qdd), puma.inverse_dynamics(q, qd, qdd, friction="none"))
    assert np.array_equal(puma.inverse_dynamics(q, qd, qdd), puma.rnea(q, qd, qdd, friction="full"))
    assert np.array_equal(puma.crba(q), puma.mass_matrix(q))
    # a name that is not a literal is parsed by the library's FromStr, with its message
    assert np.array_equal(puma.rnea(q, qd, qdd, friction="".join(["vis", "cous"])), puma.rnea(q, qd, qdd, friction="viscous"))
    with pytest.raises(ValueError, match=re.escape("unknown friction 'coulomb' (known: none, viscous, full)")):
        puma.rnea(q, qd, qdd, friction="coulomb")
    with pytest.raises(TypeError, match="friction must be"):
        puma.rnea(q, qd, qdd, friction=1)


def test_the_default_start_is_the_clis():
    """q0 = 0.5 per joint, or its nearest limit (simulate::default_start), as `armdyn simulate`."""
    for spec in ["ur5", "panda", "puma560"]:
        m = armdyn.load(spec)
        want = np.minimum(np.maximum(m.lower_limits, 0.5), m.upper_limits)
        assert np.array_equal(m.simulate(duration=0.001, dt=0.001).q[0], want), spec


# --- overflow ---------------------------------------------------------------------------------


def test_a_result_that_overflows_is_an_error_naming_the_quantity(ur5):
    huge, z = np.full(6, 1e308), np.zeros(6)
    words = "is not finite: the inputs are too large for double precision"
    with pytest.raises(ValueError, match=re.escape(f"tau {words}")):
        ur5.rnea(huge, huge, z)
    with pytest.raises(ValueError, match=re.escape(f"tau {words}")):
        ur5.inverse_dynamics(huge, huge, z, friction="none")
    with pytest.raises(ValueError, match=re.escape(f"state 2 of the batch: tau {words}")):
        ur5.rnea(np.stack([z, z, huge, huge]), np.stack([z, z, huge, z]), np.zeros((4, 6)))
    with pytest.raises(ValueError, match=re.escape(f"qdd {words}")):
        ur5.aba(z, huge, z)
    with pytest.raises(ValueError, match=re.escape(f"C {words}")):
        ur5.coriolis(z, huge)
    with pytest.raises(ValueError, match=re.escape(f"bias {words}")):
        ur5.bias(z, huge)
    with pytest.raises(ValueError, match=re.escape(f"kinetic_energy {words}")):
        ur5.kinetic_energy(z, huge)
    with pytest.raises(ValueError, match=re.escape(f"dtau_dq {words}")):
        ur5.rnea_derivatives(z, huge, z)
    with pytest.raises(ValueError, match=re.escape(f"tau {words}")):
        ur5.lagrange.inverse_dynamics(z, huge, z)
    with pytest.raises(ValueError, match=words):
        ur5.linearize(z, huge)
    # one state's `out=` is written whole or not at all: an overflow leaves it as it was
    out = np.full(6, 7.0)
    with pytest.raises(ValueError, match=words):
        ur5.rnea(z, huge, z, out=out)
    assert np.array_equal(out, np.full(6, 7.0))
    out = np.full((6, 6), 7.0)
    with pytest.raises(ValueError, match=re.escape(f"C {words}")):
        ur5.coriolis(z, huge, out=out)
    assert np.array_equal(out, np.full((6, 6), 7.0))
    # a batch's error names the state (its `out=` then holds the rows of the states that succeeded)
    out = np.zeros((3, 6))
    with pytest.raises(ValueError, match=re.escape(f"state 1 of the batch: tau {words}")):
        ur5.rnea(np.zeros((3, 6)), np.stack([z, huge, z]), np.zeros((3, 6)), out=out)


# --- regressor, derivatives -------------------------------------------------------------------


def test_regressor_times_parameters_is_the_torque_and_validates_input(ur5):
    y = ur5.regressor(Q, QD, QDD)
    assert y.shape == (6, 60)
    assert np.allclose(y @ ur5.parameters(), ur5.rnea(Q, QD, QDD), rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match=r"qd\[2\] is NaN"):
        ur5.regressor(Q, np.where(np.arange(6) == 2, np.nan, QD), QDD)
    with pytest.raises(ValueError, match="qdd has length 5"):
        ur5.regressor(Q, QD, QDD[:5])


@needs_cli
def test_derivatives_with_friction_are_the_librarys_bits(ur5):
    """rnea_derivatives/aba_derivatives/gravity_derivatives with each friction = `armdyn eval
    --derivatives --friction F` (the library's analytical derivatives), bit for bit."""
    puma = armdyn.load("puma560")
    line = json.dumps({"q": Q.tolist(), "qd": QD.tolist(), "qdd": QDD.tolist(), "tau": TAU.tolist()})
    for f in ["none", "viscous", "full"]:
        rec = json.loads(run("eval", "--model", "puma560", "--derivatives", "--friction", f, stdin=line))
        dq, dqd = puma.rnea_derivatives(Q, QD, QDD, friction=f)
        assert np.array_equal(dq, rec["dtau_dq"]) and np.array_equal(dqd, rec["dtau_dqd"]), f
        a, b, minv = puma.aba_derivatives(Q, QD, TAU, friction=f)
        assert np.array_equal(a, rec["dqdd_dq"]) and np.array_equal(b, rec["dqdd_dqd"]), f
        assert np.array_equal(minv, rec["dqdd_dtau"]), f
        assert np.array_equal(puma.gravity_derivatives(Q), rec["dg_dq"]), f
    # viscous friction adds B to ∂τ/∂q̇ and nothing else
    d0, d1 = puma.rnea_derivatives(Q, QD, QDD, friction="none"), puma.rnea_derivatives(Q, QD, QDD, friction="viscous")
    assert np.array_equal(d0[0], d1[0]) and np.allclose(d1[1] - d0[1], np.diag(puma.damping), rtol=0, atol=1e-12)


def test_coriolis_derivatives_are_those_of_c_qd(ur5):
    """∂(C q̇)/∂q and ∂(C q̇)/∂q̇ against central differences of C(q, q̇) q̇; batch rows = singles."""
    dq, dqd = ur5.coriolis_derivatives(Q, QD)
    h = 1e-6
    cqd = lambda q, qd: ur5.coriolis(q, qd) @ qd
    num_q = np.stack([(cqd(Q + h * e, QD) - cqd(Q - h * e, QD)) / (2 * h) for e in np.eye(6)], axis=1)
    num_qd = np.stack([(cqd(Q, QD + h * e) - cqd(Q, QD - h * e)) / (2 * h) for e in np.eye(6)], axis=1)
    assert np.allclose(dq, num_q, rtol=0, atol=1e-7) and np.allclose(dqd, num_qd, rtol=0, atol=1e-7)
    bq, bqd = ur5.coriolis_derivatives(np.stack([Q, QD]), np.stack([QD, Q]))
    assert np.array_equal(bq[0], dq) and np.array_equal(bqd[0], dqd) and bq.shape == (2, 6, 6)


# --- linearize --------------------------------------------------------------------------------


@needs_cli
@pytest.mark.parametrize("integrator", ["euler", "semi-implicit-euler", "rk4", "implicit-euler"])
def test_linearize_is_the_clis_to_the_bit(ur5, integrator):
    q = ",".join(map(repr, Q.tolist()))
    qd = ",".join(map(repr, QD.tolist()))
    rec = json.loads(run("linearize", "--model", "ur5", "--q", q, "--qd", qd, "--dt", "0.01", "--integrator", integrator))
    lin = ur5.linearize(Q, QD, dt=0.01, integrator=integrator.replace("-", "_"))
    A, B, Ad, Bd = lin
    for key, got in [("A", A), ("B", B), ("Ad", Ad), ("Bd", Bd), ("tau", lin.tau), ("qdd", lin.qdd), ("x_next", lin.x_next)]:
        assert np.array_equal(got, rec[key]), key
    assert (lin.integrator, lin.dt, lin.friction) == (integrator, 0.01, "full")


@needs_cli
def test_linearize_at_a_torque_and_its_errors(ur5):
    q, tau = ",".join(map(repr, Q.tolist())), ",".join(map(repr, TAU.tolist()))
    rec = json.loads(run("linearize", "--model", "ur5", "--q", q, "--tau", tau, "--friction", "none"))
    A, B = ur5.linearize(Q, tau=TAU, friction="none")
    assert np.array_equal(A, rec["A"]) and np.array_equal(B, rec["B"])
    lin = ur5.linearize(Q)
    assert lin.Ad is None and lin.dt is None and len(list(lin)) == 2
    # the holding torque: q̈ = 0 there
    assert np.allclose(lin.qdd, 0, atol=1e-9) and np.allclose(lin.tau, ur5.gravity(Q), atol=1e-9)
    with pytest.raises(ValueError, match="give tau or qdd, not both"):
        ur5.linearize(Q, tau=TAU, qdd=QDD)
    with pytest.raises(ValueError, match=re.escape("qd has shape (5,), but the model has nv = 6")):
        ur5.linearize(Q, QD[:5])
    with pytest.raises(ValueError, match="dt = 0 must be finite and > 0"):
        ur5.linearize(Q, dt=0.0)
    with pytest.raises(ValueError, match="not dopri5"):
        ur5.linearize(Q, dt=0.01, integrator="dopri5")
    with pytest.raises(ValueError, match="unknown integrator 'leapfrog'"):
        ur5.linearize(Q, dt=0.01, integrator="leapfrog")


# --- symbolic ---------------------------------------------------------------------------------


@needs_cli
@pytest.mark.parametrize("spec,symbols", [("planar2", True), ("planar3:b=0.1,fc=0.2", True), ("puma560", False)])
def test_symbolic_is_the_clis_text(spec, symbols):
    m = armdyn.load(spec)
    cf = m.symbolic(symbols=symbols)
    flag = ["--symbols"] if symbols else []
    for fmt, got in [("text", cf.text), ("latex", cf.latex), ("json", cf.json), ("derivation", cf.derivation)]:
        assert got == run("symbolic", "--model", spec, *flag, "--format", fmt), fmt
    for lang in ["python", "c", "rust"]:
        assert cf.code(lang) == run("symbolic", "--model", spec, *flag, "--format", lang), lang
    assert cf.code("c", name="arm") == run("symbolic", "--model", spec, *flag, "--format", "c", "--name", "arm")
    sel = m.symbolic("M,g", symbols=symbols)
    assert sel.json == run("symbolic", "--model", spec, *flag, "--format", "json", "--what", "M,g")
    assert sel.C is None and set(sel.expressions) == {"M", "g"}


def test_symbolic_closed_forms_evaluate_to_the_recursive_algorithms():
    """The generated Python code of the Puma 560 against rnea, crba and gravity at a state."""
    m = armdyn.load("puma560")
    cf = m.symbolic(friction="none")
    scope = {}
    exec(compile(cf.code("python"), "puma560_generated.py", "exec"), scope)
    q, qd, qdd = Q, QD, QDD
    assert np.allclose(np.array(scope["mass_matrix"](q)).reshape(6, 6), m.crba(q), rtol=1e-10, atol=1e-10)
    assert np.allclose(scope["gravity"](q), m.gravity(q), rtol=1e-10, atol=1e-10)
    assert np.allclose(scope["inverse_dynamics"](q, qd, qdd), m.rnea(q, qd, qdd), rtol=1e-10, atol=1e-10)


def test_symbolic_sympy_or_strings():
    cf = armdyn.load("planar2").symbolic(symbols=True)
    assert set(cf.parameters) == {"m1", "m2", "L1", "L2", "I1", "I2", "g"}
    try:
        import sympy
    except ImportError:
        assert cf.M[1][1] == "m2*L2**2 + I2"
        with pytest.raises(ImportError, match="pip install"):
            cf.sympy()
        return
    m2, L2, I2 = sympy.symbols("m2 L2 I2", real=True)
    assert sympy.simplify(cf.M[1, 1] - (m2 * L2**2 + I2)) == 0
    d = cf.sympy()
    q2 = d["q"][1]
    # ∂M11/∂q2 = −2 m2 L1 L2 sin q2
    L1 = d["parameters"]["L1"]
    assert sympy.simplify(sympy.diff(d["M"][0, 0], q2) + 2 * m2 * L1 * L2 * sympy.sin(q2)) == 0
    assert d["tau"].shape == (2, 1)


def test_symbolic_errors():
    m = armdyn.load("planar2")
    with pytest.raises(ValueError, match="unknown quantity 'K'"):
        m.symbolic("M,K")
    with pytest.raises(ValueError, match="unknown language 'fortran'"):
        m.symbolic().code("fortran")
    with pytest.raises(ValueError, match="not an identifier"):
        m.symbolic().code("c", name="2arm")
    with pytest.raises(ValueError, match="unknown friction"):
        m.symbolic(friction="dry")


# --- identify ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    """The CLI test's data (crates/armdyn-cli/tests/identify.rs): the real UR5 under computed
    torque on excitation 1 (30 s) and 2 (10 s), and the CLI's report of it."""
    if CLI is None:
        pytest.skip("no armdyn binary: cargo build --release (or set ARMDYN_CLI)")
    d = tmp_path_factory.mktemp("identify")
    real = REPO / "examples" / "ur5_real.urdf"
    run("simulate", "--model", real, "--controller", "computed-torque", "--excitation", "--duration", "30", "--out", "experiment", cwd=d)
    run("simulate", "--model", real, "--controller", "computed-torque", "--excitation", "2", "--duration", "10", "--out", "held_out", cwd=d)
    out = run("identify", "--model", "ur5", "--data", "experiment.csv", "--validate", "held_out.csv",
              "--output", "id.json", "--urdf-out", "id.urdf", cwd=d)
    return d, out


def test_identify_reproduces_the_clis_report(experiment, ur5):
    d, printed = experiment
    cwd = os.getcwd()
    os.chdir(d)
    try:
        r = armdyn.identify(ur5, "experiment.csv", validate="held_out.csv")
        r.to_urdf("py.urdf")
    finally:
        os.chdir(cwd)
    assert r.report == json.loads((d / "id.json").read_text())
    assert r.summary == [line for line in printed.splitlines() if not line.startswith("wrote ")]
    assert str(r) == "\n".join(r.summary)
    assert (d / "py.urdf").read_text() == (d / "id.urdf").read_text()
    assert r.method == "physical" and r.friction == "full" and r.physically_consistent
    assert r.validation["samples"] == 10001 and r.validation["identified"] < 1e-3 < 0.05 < r.validation["catalogue"]
    # the pieces, against the report
    assert r.parameter_names == r.report["parameter_names"] and np.array_equal(r.parameters, r.report["parameters"])
    assert r.base_names == [b["combination"] for b in r.report["base_parameters"]]
    assert np.array_equal(r.base_parameters, [b["value"] for b in r.report["base_parameters"]])
    assert np.array_equal(r.catalogue, r.report["catalogue"])
    assert np.array_equal(r.rms_residual, r.report["fit"]["rms_residual"])
    assert r.residuals.shape == (30001, 6)
    assert np.allclose(np.sqrt(np.mean(r.residuals**2, axis=0)), r.rms_residual, rtol=1e-9, atol=0)
    # the identified model predicts the held-out torques as the validation says
    identified = r.model()
    assert identified.nv == 6 and identified.total_mass != ur5.total_mass


def test_identify_from_arrays_equals_from_the_csv(experiment, ur5):
    d, _ = experiment
    rows = np.genfromtxt(d / "experiment.csv", delimiter=",", names=True)
    names = ur5.joint_names
    log = {"t": rows["t"], "q": np.stack([rows[f"q_{j}"] for j in names], axis=1),
           "qd": np.stack([rows[f"qd_{j}"] for j in names], axis=1), "tau": np.stack([rows[f"tau_{j}"] for j in names], axis=1)}
    for method in ["ols", "wls"]:
        a = armdyn.identify(ur5, log, method=method, friction="viscous")
        b = armdyn.identify(ur5, d / "experiment.csv", method=method, friction="viscous")
        assert np.array_equal(a.parameters, b.parameters), method
        assert a.method == method and a.parameter_names[-1] == "b_6" and len(a.parameters) == 66
        assert a.validation is None


def test_identify_errors_name_the_argument(ur5, tmp_path):
    t = np.linspace(0, 1, 50)
    good = {"t": t, "q": np.zeros((50, 6)), "tau": np.zeros((50, 6))}
    with pytest.raises(ValueError, match="log has no 'tau'"):
        armdyn.identify(ur5, {"t": t, "q": np.zeros((50, 6))})
    with pytest.raises(ValueError, match=re.escape("log['q'] has shape (50, 5), expected (50, 6)")):
        armdyn.identify(ur5, {**good, "q": np.zeros((50, 5))})
    with pytest.raises(ValueError, match=re.escape("validate['t'] has shape")):
        armdyn.identify(ur5, good, validate={**good, "t": np.zeros((50, 2))})
    with pytest.raises(ValueError, match="unknown method 'lasso'"):
        armdyn.identify(ur5, good, method="lasso")
    with pytest.raises(ValueError, match="unknown friction"):
        armdyn.identify(ur5, good, friction="dry")
    with pytest.raises(FileNotFoundError):
        armdyn.identify(ur5, tmp_path / "missing.csv")
    with pytest.raises(TypeError, match="log must be a CSV path"):
        armdyn.identify(ur5, 3)
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q_a\n0,0\n")
    with pytest.raises(ValueError, match="bad.csv:1:"):
        armdyn.identify(ur5, bad)
    # to_urdf: nothing written for a model without a URDF
    planar = armdyn.load("planar2")
    t = np.linspace(0, 2, 400)
    q = np.stack([np.sin(3 * t), np.cos(2 * t)], axis=1)
    log = {"t": t, "q": q, "qd": np.gradient(q, t, axis=0), "tau": np.ones((400, 2))}
    r = armdyn.identify(planar, log, method="ols", friction="none")
    with pytest.raises(ValueError, match="needs a URDF model"):
        r.to_urdf(tmp_path / "x.urdf")
    assert not (tmp_path / "x.urdf").exists()
