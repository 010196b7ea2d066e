"""Cases and comparisons shared by the Ray tests of armdyn.sweep."""

import numpy as np

import armdyn


def varied_cases(n, seed=0):
    """n UR5 cases that use every kind of change: states, torques, three controllers,
    payloads with and without a nominal controller, gravity, friction scales, integrators."""
    m = armdyn.load("ur5")
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(n):
        q0 = rng.uniform(-1.0, 1.0, 6)
        kind = k % 5
        if kind == 0:
            case = dict(q0=q0, qd0=rng.normal(size=6), friction="none")
        elif kind == 1:
            case = dict(q0=q0, tau=rng.uniform(-5, 5, 6), gravity=[0.0, 0.0, -rng.uniform(1.0, 10.0)])
        elif kind == 2:
            case = dict(q0=q0, controller="pd-gravity", setpoint=q0 + 0.1, kp=200.0, kd=30.0,
                        friction_scale=rng.uniform(0.5, 1.5, 6))
        elif kind == 3:
            case = dict(q0=q0, qd0=np.full(6, 0.3 * np.pi), controller="computed-torque", setpoint=q0,
                        amplitude=0.3, frequency=0.5, kp=100.0, kd=20.0,
                        payload={"mass": rng.uniform(0, 3), "com": [0, 0, 0.05], "frame": "tool0"},
                        controller_model="nominal")
        else:
            case = dict(q0=q0, controller="pd", setpoint=q0, kp=50.0, kd=5.0, integrator="semi-implicit-euler",
                        payload={"mass": 1.0, "com": rng.uniform(-0.05, 0.05, 3)})
        cases.append(case)
    assert all(len(c["q0"]) == m.nv for c in cases)
    return cases


def assert_same_summaries(got, expected):
    """Equal bit for bit: every number, array and message."""
    assert len(got) == len(expected)
    for g, e in zip(got, expected):
        assert g.keys() == e.keys(), (g.keys(), e.keys())
        for key in e:
            a, b = g[key], e[key]
            if isinstance(b, np.ndarray):
                assert a.dtype == b.dtype and np.array_equal(a, b), (e["case"], key, a, b)
            else:
                assert type(a) is type(b) and a == b, (e["case"], key, a, b)
