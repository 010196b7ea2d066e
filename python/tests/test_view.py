"""The 3-D page from Python: Trajectory.to_html, Trajectory._repr_html_ (Jupyter), Model.view.

The page is the one `armdyn view` writes (crates/armdyn-view; opened in Chromium by
crates/armdyn-cli/tests/browser.rs): here, what Python hands it and gets back — the file, the
data it embeds (the shown samples and the end effector by the library's forward kinematics),
the notebook frame, the notes as warnings, and the errors.
"""

import base64
import html
import json
import re
import warnings

import numpy as np
import pytest

import armdyn


def page_data(text):
    """The JSON the page embeds for its script."""
    m = re.search(r'<script id="armdyn-data" type="application/json">(.*?)</script>', text, re.S)
    assert m, "no data script"
    return json.loads(m.group(1))


def floats(b64, dtype):
    return np.frombuffer(base64.b64decode(b64), dtype=dtype)


@pytest.fixture(scope="module")
def ur5_run():
    m = armdyn.load("ur5")
    return m, m.simulate(duration=3.0, dt=1e-3)


def test_to_html_writes_the_page_of_the_run(ur5_run, tmp_path):
    m, tr = ur5_run
    path = tmp_path / "ur5.html"
    with pytest.warns(UserWarning, match="7 visual meshes are not drawn"):
        assert tr.to_html(path, max_frames=300) is None
    text = path.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    assert len(text) < 2_000_000
    data = page_data(text)
    assert data["model"] == "ur5" and data["joints"] == m.joint_names
    assert data["frames"]["samples"] == len(tr) == 3001
    t = floats(data["frames"]["t"], "<f8")
    assert len(t) == data["frames"]["count"] <= 301
    assert t[0] == 0.0 and t[-1] == tr.t[-1], "the first and the last sample are shown"
    rows = np.searchsorted(tr.t, t)
    np.testing.assert_array_equal(tr.t[rows], t)
    # the end effector's path is the library's forward kinematics of the shown samples
    frame = data["scene"]["end_effector"]["frame"]
    tips = floats(data["frames"]["tip"], "<f4").reshape(-1, 3)
    for k in range(0, len(t), 37):
        x = m.frame_placement(tr.q[rows[k]], frame)
        np.testing.assert_allclose(tips[k], x[:3, 3], atol=1e-6)
    series = {s["name"]: floats(s["values"], "<f4") for s in data["series"]}
    assert list(series) == ["q", "qd", "tau", "energy"]
    np.testing.assert_allclose(series["q"].reshape(-1, 6), tr.q[rows], atol=1e-6)
    energy = series["energy"].reshape(-1, 3)
    np.testing.assert_allclose(energy[:, 2], tr.energy[rows], rtol=1e-6, atol=1e-6)
    assert data["title"] == "ur5 — t = 0 … 3 s"


def test_to_html_takes_a_title_and_an_os_path(ur5_run, tmp_path):
    _, tr = ur5_run
    with pytest.warns(UserWarning):
        tr.to_html(str(tmp_path / "a.html"), title="<UR5> & friends")
    text = (tmp_path / "a.html").read_text(encoding="utf-8")
    assert "<title>&lt;UR5&gt; &amp; friends</title>" in text


def test_a_notebook_shows_a_trajectory_in_a_frame(ur5_run):
    _, tr = ur5_run
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a notebook's display warns of nothing: the page lists its notes
        frame = tr._repr_html_()
    assert frame.startswith('<iframe srcdoc="&lt;!DOCTYPE html&gt;')
    page = html.unescape(re.search(r'srcdoc="([^"]*)"', frame).group(1))
    data = page_data(page)
    assert data["frames"]["samples"] == len(tr)
    assert "7 visual meshes are not drawn" in data["scene"]["notes"][0]


def test_model_view_is_a_page_of_one_configuration(tmp_path):
    m = armdyn.load("ur5")
    q = np.array([0.0, -1.2, 1.5, 0.0, 0.8, 0.0])
    with pytest.warns(UserWarning, match="only STL and OBJ files are read"):
        v = m.view(q, path=tmp_path / "ur5.html")
    assert isinstance(v, armdyn.View)
    assert (tmp_path / "ur5.html").read_text(encoding="utf-8") == v.html
    assert len(v.notes) == 1 and "7 visual meshes are not drawn" in v.notes[0]
    data = page_data(v.html)
    assert data["frames"]["count"] == 1 and data["series"] == []
    poses = floats(data["frames"]["bodies"], "<f4").reshape(6, 7)
    np.testing.assert_allclose(poses[:, :3], m.forward_kinematics(q)[:, :3, 3], atol=1e-6)
    assert v._repr_html_().startswith("<iframe srcdoc=")
    v.save(tmp_path / "again.html")
    assert (tmp_path / "again.html").read_text(encoding="utf-8") == v.html
    assert repr(v).startswith("armdyn.View(")


def test_model_view_defaults_to_zero_or_the_nearest_limit():
    m = armdyn.load("panda")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        v = m.view()
    q = np.minimum(np.maximum(0.0, m.lower_limits), m.upper_limits)
    assert q[3] < 0, "the Panda's joint 4 cannot be at 0"
    poses = floats(page_data(v.html)["frames"]["bodies"], "<f4").reshape(7, 7)
    np.testing.assert_allclose(poses[:, :3], m.forward_kinematics(q)[:, :3, 3], atol=1e-6)


URDF = """<robot name="plate">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.2 0 0"/><geometry><mesh filename="meshes/plate.obj" scale="0.1 0.1 0.1"/></geometry></visual>
    <visual><geometry><box size="0.05 0.05 0.05"/></geometry></visual>
  </link>
  <joint name="hinge" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/></joint>
</robot>
"""
PLATE = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"


def test_meshes_beside_a_urdf_are_drawn(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "plate.obj").write_text(PLATE)
    (tmp_path / "plate.urdf").write_text(URDF)
    m = armdyn.load(tmp_path / "plate.urdf")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no note: everything is drawn
        v = m.view([0.3])
    assert v.notes == []
    scene = page_data(v.html)["scene"]
    assert [(x["file"], x["triangles"]) for x in scene["meshes"]] == [("plate.obj", 2)]
    assert [s["kind"] for s in scene["bodies"][0]["shapes"]] == ["mesh", "box"]
    assert scene["bodies"][0]["shapes"][0]["size"] == pytest.approx([0.1, 0.1, 0.1])


def test_bad_input_raises_and_writes_nothing(tmp_path):
    m = armdyn.load("planar2")
    with pytest.raises(ValueError, match=r"q has shape \(3,\), but the model has nv = 2"):
        m.view([0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match=r"q\[1\] is NaN \(joint 'joint2'\): it must be finite"):
        m.view([0.1, float("nan")])
    with pytest.raises(OSError, match="cannot write"):
        m.view([0.1, 0.2], path=tmp_path / "no" / "such" / "page.html")
    assert list(tmp_path.iterdir()) == []
    tr = m.simulate(duration=0.1)
    with pytest.raises(ValueError, match="max_frames must be"):
        tr.to_html(tmp_path / "p.html", max_frames=0)
    assert list(tmp_path.iterdir()) == []
    # a mesh file that is there but is no mesh
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "plate.obj").write_text("v 0 0 0\nf 1 2 3\n")
    (tmp_path / "plate.urdf").write_text(URDF)
    with pytest.raises(armdyn.ModelError, match=r"mesh '.*plate.obj' of link 'arm': line 2: face index 2, but 1 vertices"):
        armdyn.load(tmp_path / "plate.urdf").view([0.0])
