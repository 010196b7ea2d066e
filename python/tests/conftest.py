"""Shared paths and the one tolerance of the Python tests."""

import json
import os
import secrets
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
REFERENCE = REPO / "crates" / "armdyn" / "tests" / "data" / "pinocchio"
ROBOTS = REPO / "crates" / "armdyn" / "robots"
UR5 = ROBOTS / "ur5_robot.urdf"

# Ray 2.61 and newer authenticate with a token: one for the whole test session, so that every
# runtime the tests start (local, or the two-node cluster) and this process, their driver, agree.
# Ray reads it once per process, which is why it is set here and not per test.
os.environ.setdefault("RAY_AUTH_TOKEN", secrets.token_hex(32))

# Agreement with Pinocchio (tests/data/pinocchio/README.md): absolute for |x| <= 1, relative above.
REFERENCE_TOL = 1e-9


def assert_reference(got, expected, what):
    got, expected = np.asarray(got, dtype=float), np.asarray(expected, dtype=float)
    assert got.shape == expected.shape, f"{what}: shape {got.shape}, expected {expected.shape}"
    err = np.abs(got - expected)
    bound = REFERENCE_TOL * np.maximum(1.0, np.abs(expected))
    worst = np.unravel_index(np.argmax(err - bound), err.shape) if err.size else ()
    assert np.all(err <= bound), (
        f"{what}{list(worst)}: armdyn {got[worst]!r}, Pinocchio {expected[worst]!r}, difference {err[worst]:e}"
    )


def read_json(path):
    with open(path) as f:
        return json.load(f)


@pytest.fixture(scope="session")
def index():
    return read_json(REFERENCE / "index.json")
