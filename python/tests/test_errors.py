"""Every error class, with the library's message naming argument, joint, file and line; hostile
inputs raise Python exceptions, never a panic (pyo3's PanicException derives from
BaseException, so it would escape every `pytest.raises` here and fail the test)."""

import re

import numpy as np
import pytest

import armdyn
from conftest import UR5

BAD_MASS = """<robot name="bad">
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="-1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""

MASSLESS = """<robot name="massless">
  <link name="base"/>
  <link name="arm"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def ur5():
    return armdyn.load(UR5)


def test_model_error_is_a_value_error():
    assert issubclass(armdyn.ModelError, ValueError)
    assert issubclass(armdyn.SimulationError, ValueError)
    assert armdyn.ModelError.__module__ == "armdyn"


def test_invalid_file_names_file_line_and_culprit(tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text(BAD_MASS)
    with pytest.raises(armdyn.ModelError, match=r"bad\.urdf:4: link 'arm': negative mass -1") as e:
        armdyn.load(path)
    assert e.value.file == str(path) and e.value.line == 4


def test_malformed_xml_names_the_line(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text('<robot name="x">\n<link name="a">\n</robot>\n')
    with pytest.raises(armdyn.ModelError, match=r"broken\.urdf:3: malformed XML") as e:
        armdyn.load(str(path))
    assert e.value.line == 3


def test_invalid_toml_model_file(tmp_path):
    path = tmp_path / "arm.toml"
    path.write_text("[[joint]]\nname = 'j1'\ntype = 'revolute'\nbogus = [\n")
    with pytest.raises(armdyn.ModelError, match=r"arm\.toml"):
        armdyn.load(path)


def test_missing_file_is_file_not_found(tmp_path):
    path = tmp_path / "nothing.urdf"
    with pytest.raises(FileNotFoundError) as e:
        armdyn.load(path)
    assert e.value.filename == str(path) and e.value.errno == 2
    with pytest.raises(FileNotFoundError):
        armdyn.load(str(tmp_path / "nothing.toml"))


def test_unreadable_file_is_a_model_error(tmp_path):
    folder = tmp_path / "folder.urdf"
    folder.mkdir()
    with pytest.raises(armdyn.ModelError, match=r"cannot read .*folder\.urdf") as e:
        armdyn.load(folder)
    assert e.value.file == str(folder)


def test_unknown_builtin_lists_the_builtins():
    with pytest.raises(armdyn.ModelError, match=r"unknown model 'ur6'.*ur5.*planar2"):
        armdyn.load("ur6")
    with pytest.raises(armdyn.ModelError, match=r"m1 = -1"):
        armdyn.load("planar2:m1=-1")
    with pytest.raises(armdyn.ModelError):
        armdyn.load("")


def test_spec_of_the_wrong_type():
    with pytest.raises(TypeError):
        armdyn.load(None)
    with pytest.raises(TypeError):
        armdyn.load(3)
    assert armdyn.load(b"planar2").nv == 2


def test_wrong_length_single_state_has_the_librarys_message(ur5):
    with pytest.raises(ValueError, match=r"^q has length 5, but the model has nv = 6$"):
        ur5.mass_matrix(np.zeros(5))
    with pytest.raises(ValueError, match=r"^qdd has length 7, but the model has nv = 6$"):
        ur5.inverse_dynamics(np.zeros(6), np.zeros(6), np.zeros(7))
    with pytest.raises(ValueError, match=r"^tau has length 0"):
        ur5.lagrange.forward_dynamics(np.zeros(6), np.zeros(6), [])


def test_wrong_batch_shapes(ur5):
    with pytest.raises(ValueError, match=r"q has shape \(3, 5\), but the model has nv = 6 \(joints shoulder_pan_joint"):
        ur5.mass_matrix(np.zeros((3, 5)))
    with pytest.raises(ValueError, match=re.escape("q has shape (3, 6, 1): give one state of shape (6,) or a batch of shape (N, 6)")):
        ur5.mass_matrix(np.zeros((3, 6, 1)))
    with pytest.raises(ValueError, match=re.escape("q has shape ()")):
        ur5.gravity(1.0)
    with pytest.raises(ValueError, match=re.escape("qd has shape (9, 6) but q has shape (10, 6)")):
        ur5.coriolis(np.zeros((10, 6)), np.zeros((9, 6)))
    with pytest.raises(ValueError, match=re.escape("qd has shape (6,) but q has shape (10, 6)")):
        ur5.bias(np.zeros((10, 6)), np.zeros(6))
    with pytest.raises(ValueError, match=re.escape("tau has shape (10, 5), but the model has nv = 6")):
        ur5.forward_dynamics(np.zeros((10, 6)), np.zeros((10, 6)), np.zeros((10, 5)))


def test_non_finite_entries_name_argument_and_joint(ur5):
    q = np.zeros(6)
    q[2] = np.nan
    with pytest.raises(ValueError, match=r"^q\[2\] is NaN \(joint 'elbow_joint'\): inputs must be finite$"):
        ur5.mass_matrix(q)
    qd = np.zeros((10, 6))
    qd[3, 1] = np.inf
    with pytest.raises(ValueError, match=r"^state 3 of the batch: qd\[1\] is inf \(joint 'shoulder_lift_joint'\)"):
        ur5.inverse_dynamics(np.zeros((10, 6)), qd, np.zeros((10, 6)))
    qd[7, 0] = -np.inf  # the first bad state is reported, whatever the scheduling
    with pytest.raises(ValueError, match=r"^state 3 of the batch"):
        ur5.kinetic_energy(np.zeros((10, 6)), qd)
    with pytest.raises(ValueError, match=r"qdd\[0\] is NaN \(joint 'shoulder_pan_joint'\)"):
        ur5.lagrange.inverse_dynamics(np.zeros(6), np.zeros(6), [np.nan] + [0] * 5)


def test_inputs_that_are_not_numbers(ur5):
    with pytest.raises(ValueError, match=r"q cannot be read as an array of floats"):
        ur5.mass_matrix("abc")
    with pytest.raises(ValueError, match=r"q cannot be read as an array of floats"):
        ur5.mass_matrix([1, 2, 3, 4, 5, "x"])
    with pytest.raises(TypeError, match=r"q cannot be read as an array of floats"):
        ur5.mass_matrix({})
    with pytest.raises(ValueError):
        ur5.mass_matrix(None)
    with pytest.raises(ValueError):
        ur5.mass_matrix([[1.0] * 6, [1.0] * 5])  # ragged


def test_unknown_names(ur5):
    z = np.zeros(6)
    with pytest.raises(ValueError, match=r"^unknown friction 'coulomb' \(known: none, viscous, full\)$"):
        ur5.inverse_dynamics(z, z, z, friction="coulomb")
    with pytest.raises(ValueError, match=r"unknown friction"):
        ur5.lagrange.forward_dynamics(z, z, z, friction="Full")
    with pytest.raises(ValueError, match=r"no frame or joint named 'nope'.*tool0"):
        ur5.jacobian(z, "nope")
    with pytest.raises(ValueError, match=r"no frame or joint named"):
        ur5.frame_placement(z, "")
    with pytest.raises(ValueError, match=r"unknown reference 'body'"):
        ur5.jacobian(z, "tool0", reference="body")
    with pytest.raises(ValueError, match=r"^unknown integrator 'rk5' \(known: euler, semi-implicit-euler, rk4, dopri5, implicit-euler\)$"):
        ur5.simulate(integrator="rk5")
    with pytest.raises(ValueError, match=r"unknown controller 'pid'"):
        ur5.simulate(controller="pid")
    with pytest.raises(ValueError, match=r"unknown joint_limits 'soft'"):
        ur5.simulate(joint_limits="soft")
    with pytest.raises(ValueError, match=r"unknown friction"):
        ur5.simulate(friction="dry")


def test_singular_mass_matrix_names_the_joint(tmp_path):
    path = tmp_path / "massless.urdf"
    path.write_text(MASSLESS)
    m = armdyn.load(path)
    assert m.warnings
    with pytest.raises(ValueError, match=r"mass matrix is singular at joint 'j1'"):
        m.forward_dynamics([0.0], [0.0], [1.0])
    with pytest.raises(ValueError, match=r"^state 0 of the batch: the mass matrix is singular at joint 'j1'"):
        m.forward_dynamics(np.zeros((40, 1)), np.zeros((40, 1)), np.ones((40, 1)))
    with pytest.raises(armdyn.SimulationError, match=r"singular at joint 'j1'") as e:
        m.simulate(duration=0.1)
    assert len(e.value.trajectory) >= 1


def test_bad_simulation_options(ur5):
    with pytest.raises(ValueError, match=r"^dt = 0 must be a finite number > 0$"):
        ur5.simulate(dt=0)
    with pytest.raises(ValueError, match=r"dt = NaN"):
        ur5.simulate(dt=float("nan"))
    with pytest.raises(ValueError, match=r"duration = -1"):
        ur5.simulate(duration=-1)
    with pytest.raises(ValueError, match=r"more than 10000000"):
        ur5.simulate(duration=1e9)
    with pytest.raises(ValueError, match=r"q0 = 10 of joint 'shoulder_pan_joint' is outside its limits"):
        ur5.simulate(q0=[10.0] * 6, duration=0.01)
    with pytest.raises(ValueError, match=r"q0 has shape \(5,\), but the model has nv = 6"):
        ur5.simulate(q0=np.zeros(5))
    with pytest.raises(ValueError, match=r"qd0\[1\] is NaN \(joint 'shoulder_lift_joint'\)"):
        ur5.simulate(qd0=[0, np.nan, 0, 0, 0, 0])
    with pytest.raises(ValueError, match=r"kp needs controller="):
        ur5.simulate(kp=3)
    with pytest.raises(ValueError, match=r"kp has shape \(2,\)"):
        ur5.simulate(controller="pd", kp=[1, 2])
    with pytest.raises(ValueError, match=r"amplitude/frequency/phase/reference_file are for controller='computed-torque'"):
        ur5.simulate(controller="pd", amplitude=0.1, frequency=1.0)
    with pytest.raises(ValueError, match=r"needs both amplitude and frequency"):
        ur5.simulate(controller="computed-torque", amplitude=0.1)
    with pytest.raises(ValueError, match=r"not both"):
        ur5.simulate(tau=np.zeros(6), controller="pd")
    with pytest.raises(ValueError, match=r"not both"):
        ur5.simulate(torque_limits=True, max_tau=1.0)
    with pytest.raises(ValueError, match=r"atol = 0 must be finite and > 0"):
        ur5.simulate(integrator="dopri5", atol=0)
    with pytest.raises(ValueError, match=r"torque limit -1 of joint 'shoulder_pan_joint' must be ≥ 0"):
        ur5.simulate(max_tau=-1, duration=0.01)
    with pytest.raises(ValueError, match=r"max_state = -1"):
        ur5.simulate(max_state=-1)
    with pytest.raises(TypeError):
        ur5.simulate(1.0)  # keywords only


def test_missing_and_invalid_input_files(ur5, tmp_path):
    with pytest.raises(FileNotFoundError):
        ur5.simulate(tau_file=tmp_path / "none.csv")
    with pytest.raises(FileNotFoundError):
        ur5.simulate(controller="computed-torque", reference_file=str(tmp_path / "none.csv"))
    bad = tmp_path / "tau.csv"
    bad.write_text("t,tau_nope\n0,1\n")
    with pytest.raises(ValueError, match=r"tau\.csv:1"):
        ur5.simulate(tau_file=bad)


def test_divergence_raises_with_the_samples_before_it(ur5):
    with pytest.raises(armdyn.SimulationError, match=r"simulation diverged at step \d+ \(t = [0-9.]+ s\): joint '") as e:
        ur5.simulate(tau=[1e12] * 6, duration=1.0, joint_limits="ignore")
    tr = e.value.trajectory
    assert isinstance(tr, armdyn.Trajectory) and len(tr) >= 1 and tr.q.shape == (len(tr), 6)


def test_bad_model_edits(ur5):
    with pytest.raises(ValueError, match=r"gravity\[2\] is NaN"):
        ur5.with_gravity([0, 0, np.nan])
    with pytest.raises(ValueError, match=re.escape("gravity has shape (2,), expected (3,)")):
        ur5.with_gravity([0, 0])
    with pytest.raises(ValueError, match=re.escape("gravity [0.0, 0.0, -2000000.0] exceeds the limit 1e6")):
        ur5.with_gravity([0, 0, -2e6])
    with pytest.raises(ValueError, match=r"joint 'shoulder_pan_joint': armature = -1"):
        ur5.with_armature([-1.0] * 6)
    with pytest.raises(ValueError, match=r"damping has shape"):
        ur5.with_friction([0.0], [0.0] * 6)
    with pytest.raises(ValueError, match=r"friction = -1"):
        ur5.with_friction([0.0] * 6, [-1.0] * 6)


def test_hostile_sizes_and_values_do_not_panic(ur5):
    z = np.zeros(6)
    for q in [np.zeros(0), np.zeros((0, 0)), np.zeros((1, 0)), np.zeros((0, 6, 6)), np.full(6, 1e308), np.full(6, -1e308)]:
        for f in [ur5.mass_matrix, ur5.gravity, ur5.forward_kinematics, ur5.potential_energy, ur5.lagrange.mass_matrix]:
            try:
                out = f(q)
            except ValueError:
                continue
            assert np.shape(out)[:1] in [(0,), (6,), (4,), ()]
    # Huge but finite states give finite numbers or a ValueError naming the quantity that is not
    # finite (never inf or NaN in an array, never a crash).
    for call in [
        lambda: ur5.forward_dynamics(np.full(6, 1e300), np.full(6, 1e300), z),
        lambda: ur5.inverse_dynamics(np.full(6, 1e300), np.full(6, 1e300), np.full(6, 1e300)),
        lambda: ur5.jacobian(np.full(6, 1e300), "tool0"),
    ]:
        try:
            out = call()
        except ValueError as e:
            assert "is not finite: the inputs are too large for double precision" in str(e)
            continue
        assert np.all(np.isfinite(out))
