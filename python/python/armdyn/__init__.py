"""armdyn: rigid-body dynamics of robot arms, numpy in and out.

    τ = M(q) q̈ + C(q, q̇) q̇ + B q̇ + τ_c sign(q̇) + g(q)

>>> import armdyn
>>> m = armdyn.load("planar2")          # a built-in, a .urdf or a .toml path
>>> m.mass_matrix([0.0, 0.0]).tolist()  # M = [[3 + 2 cos q2, 1 + cos q2], [1 + cos q2, 1]]
[[5.0, 2.0], [2.0, 1.0]]

Every state function takes one state, arrays of shape (nv,), or a batch, shape (N, nv), and
returns the per-state result or a stack of them; batches run in Rust on all cores with the GIL
released. See `armdyn.Model`, `armdyn.Lagrange`, `armdyn.Trajectory` (`to_html`: its 3-D page),
`armdyn.View` (`Model.view(q)`), `armdyn.identify` (`armdyn.Identification`),
`armdyn.Linearization` (`Model.linearize`), `armdyn.ClosedForm` (`Model.symbolic`); `armdyn.sweep` runs many
simulations and dynamics samples at once, in-process or on Ray (`from armdyn import sweep`).
"""

from ._armdyn import (
    ClosedForm,
    Identification,
    Lagrange,
    Linearization,
    Model,
    ModelError,
    SimulationError,
    Trajectory,
    View,
    __version__,
    identify,
    load,
)

__all__ = [
    "ClosedForm",
    "Identification",
    "Lagrange",
    "Linearization",
    "Model",
    "ModelError",
    "SimulationError",
    "Trajectory",
    "View",
    "__version__",
    "identify",
    "load",
]
