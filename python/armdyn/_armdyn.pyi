"""Types and shapes of armdyn's native module (re-exported by `armdyn`).

Conventions: SI units; joints in `Model.joint_names` order (depth-first, base to tip on a
chain; one angle per continuous joint); 6-vectors angular first, [ω; v] (`jacobian`), except
the task-space methods (`frame_*`, `kinematic_hessian`, `osim_*`, `operational_space`), which
are linear first, [v; ω], as Pinocchio and `armdyn eval --frame`; poses as 4×4 homogeneous
matrices with p_world = R p + t; gravity (0, 0, −9.81) unless changed.

    reference: "local_world_aligned" (world axes at the frame origin, the default) | "world"
    (world axes at the world origin) | "local" (the frame's axes at its origin)

Every state function takes one state, arrays of shape (nv,), or a batch, arrays of shape
(N, nv) (all state arguments with the same N), and returns the per-state result or a stack of
them with a leading N axis. Batches run on all cores with the GIL released, and each row holds
the same bits as a single call on that state. Anything numpy can turn into a float64 array is
accepted (lists, other dtypes, non-contiguous views).

    friction: "full" (viscous + Coulomb, the default) | "viscous" (B q̇) | "none"
    τ_f(q̇) = B q̇ + τ_c sign(q̇)     (sign(0) = 0; τ_c may differ by direction)
"""

import os
from typing import Any, Dict, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]
FrictionName = Literal["full", "viscous", "none"]
Reference = Literal["local_world_aligned", "world", "local"]
TaskName = Literal["pose", "position"]

class ModelError(ValueError):
    """A spec that names no valid model (invalid URDF/TOML file, unknown built-in or parameter).

    The message names file, line and culprit; `file` and `line` are `None` where unknown.
    """

    file: Optional[str]
    line: Optional[int]

class SimulationError(ValueError):
    """A simulation that stopped while running (divergence or singular M).

    The message names step, time and joint; `trajectory` holds the samples before the failure.
    """

    trajectory: "Trajectory"

def load(spec: PathLike) -> "Model":
    """Loads a model: a .urdf, .toml or .xml (MJCF) path, or a built-in name with optional parameters.

    Built-ins: planar2, planarN[:m1=..,L1=..,b=..,...], puma560, panda, ur5, ur10, kinova, xarm7,
    z1, talos_left_arm, finger_edu, double_pendulum (as the CLI's --model).

    Raises FileNotFoundError (missing file) or ModelError (invalid file, unknown name).
    """

class Model:
    """A robot: constant kinematics and mass properties. Immutable; `with_*` return copies.

    Equation of motion:  τ = M(q) q̈ + C(q, q̇) q̇ + τ_f(q̇) + g(q)
    """

    @property
    def nv(self) -> int:
        """Degrees of freedom (moving joints)."""
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> list[str]:
        """Moving joints in armdyn's order (the order of every q, q̇, τ entry)."""
    @property
    def frame_names(self) -> list[str]:
        """Named frames (links and fixed joints), for frame_placement and jacobian."""
    @property
    def base_link(self) -> str: ...
    @property
    def gravity_vector(self) -> Array:
        """World gravity (m/s²), shape (3,)."""
    @property
    def total_mass(self) -> float:
        """Mass of the moving bodies (kg)."""
    @property
    def warnings(self) -> list[str]: ...
    @property
    def lower_limits(self) -> Array:
        """Shape (nv,); −inf where none."""
    @property
    def upper_limits(self) -> Array:
        """Shape (nv,); +inf where none."""
    @property
    def velocity_limits(self) -> Array:
        """Shape (nv,); +inf where none."""
    @property
    def effort_limits(self) -> Array:
        """Shape (nv,); +inf where none."""
    @property
    def damping(self) -> Array:
        """Viscous coefficients b, shape (nv,)."""
    @property
    def coulomb_friction(self) -> Array:
        """τ_c⁺ (torque while q̇ > 0), shape (nv,)."""
    @property
    def coulomb_friction_negative(self) -> Array:
        """τ_c⁻ (the torque is −τ_c⁻ while q̇ < 0), shape (nv,)."""
    @property
    def armature(self) -> Array:
        """Reflected rotor inertia on M's diagonal, shape (nv,)."""
    @property
    def lagrange(self) -> "Lagrange":
        """The Euler–Lagrange route to the same quantities (for checking; slower)."""
    def with_gravity(self, gravity: ArrayLike) -> "Model":
        """A copy with another world gravity vector, shape (3,)."""
    def with_friction(self, damping: ArrayLike, friction: ArrayLike) -> "Model":
        """A copy with viscous b and symmetric Coulomb τ_c replaced, each shape (nv,), ≥ 0."""
    def with_armature(self, armature: ArrayLike) -> "Model":
        """A copy with the armature replaced, shape (nv,), ≥ 0."""
    def with_payload(
        self,
        mass: float,
        com: ArrayLike,
        inertia: Optional[ArrayLike] = None,
        frame: Optional[str] = None,
    ) -> "Model":
        """A copy carrying a payload: `mass` (kg, ≥ 0) with centre of mass `com` (3,) and
        rotational inertia `inertia` (3, 3) about it (default zero: a point mass), both in the
        axes of `frame` (a link, fixed joint or joint; default: the last moving joint's frame),
        added to the body of the joint that moves that frame."""
    def estimate_payload(
        self,
        log: Union[PathLike, Mapping[str, ArrayLike]],
        frame: str,
        *,
        method: Literal["physical", "ols", "wls"] = "physical",
        friction: FrictionName = "none",
    ) -> Tuple[Dict[str, Any], Dict[str, Any]]:
        """The payload carried on `frame` (a link, fixed joint or joint), with this model as the
        arm without it: τ − τ_arm(q, q̇, q̈) = Y_frame(q, q̇, q̈) π, π the payload's ten
        parameters [m, m c, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz] in the frame (I about its origin).

        log: a CSV path (t, q_*, qd_*, tau_*, optional qdd_*; what `armdyn simulate` writes) or a
        mapping of arrays t (N,), q, tau (N, nv), optional qd, qdd (N, nv); missing q̇, q̈ are
        differentiated (7-point Savitzky–Golay, uniform sampling). method: "physical" (mass > 0,
        pseudo-inertia ≻ 0; the least-squares optimum when that is physical), "ols", "wls".
        friction: the arm's friction re-fitted alongside ("viscous", "full") or taken as known
        ("none").

        Returns (estimate, report): estimate = {"mass": float, "com": (3,), "inertia": (3, 3)
        about the com, "frame": str}, so that `m.with_payload(**estimate)` carries it; report =
        the JSON of `armdyn identify --payload` (parameters with "std" (None where the log cannot
        see them), "mass", "com", "inertia_about_com", "unseen", "condition_number", "fit",
        "physical_fit", "physically_consistent", "warnings", ...)."""
    def mass_matrix(self, q: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """M(q) by CRBA: T = ½ q̇ᵀ M q̇.  q (nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def coriolis(self, q: ArrayLike, qd: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """C(q, q̇), Christoffel-consistent: c_ij = Σ_k ½(∂m_ij/∂q_k + ∂m_ik/∂q_j − ∂m_jk/∂q_i) q̇_k,
        so Ṁ = C + Cᵀ.  (nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def gravity(self, q: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """g(q) = ∂P/∂q, P = −Σ m_i gᵀ c_i.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def bias(self, q: ArrayLike, qd: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """C(q, q̇) q̇ + g(q) (RNEA with q̈ = 0, no friction).  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def inverse_dynamics(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        qdd: ArrayLike,
        friction: FrictionName = "full",
        *,
        out: Optional[Array] = None,
    ) -> Array:
        """τ = M q̈ + C q̇ + g + τ_f(q̇) by RNEA.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def forward_dynamics(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        tau: ArrayLike,
        friction: FrictionName = "full",
        *,
        out: Optional[Array] = None,
    ) -> Array:
        """q̈ = M⁻¹ (τ − C q̇ − g − τ_f(q̇)) by ABA.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def rnea(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """τ = M q̈ + C q̇ + g by RNEA, no friction (Pinocchio's rnea).  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def rnea_derivatives(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, friction: FrictionName = "full"
    ) -> Tuple[Array, Array]:
        """(∂τ/∂q, ∂τ/∂q̇) of τ = M q̈ + C q̇ + g + τ_f; row = output joint, column = input joint.
        (nv,) → two (nv, nv);  (N, nv) → two (N, nv, nv)."""
    def aba_derivatives(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, friction: FrictionName = "full"
    ) -> Tuple[Array, Array, Array]:
        """(∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = M⁻¹) of q̈ = M⁻¹ (τ − C q̇ − g − τ_f).
        (nv,) → three (nv, nv);  (N, nv) → three (N, nv, nv)."""
    def gravity_derivatives(self, q: ArrayLike) -> Array:
        """∂g/∂q.  (nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def crba(self, q: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """M(q) by CRBA, the full matrix (= mass_matrix).  (nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def aba(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """q̈ = M⁻¹ (τ − C q̇ − g) by ABA, no friction (Pinocchio's aba).  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def hybrid_dynamics(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, tau: ArrayLike, prescribed: Sequence[bool]
    ) -> Tuple[Array, Array]:
        """(q̈, τ) with M q̈ + C q̇ + g = τ: q̈ given at the prescribed joints, τ at the others
        (Featherstone §9.2), no friction.  (nv,) → two (nv,);  (N, nv) → two (N, nv)."""
    def friction_torque(self, qd: ArrayLike, friction: FrictionName = "full") -> Array:
        """τ_f(q̇) alone.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> Union[float, Array]:
        """T = ½ q̇ᵀ M(q) q̇ (J).  (nv,) → float;  (N, nv) → (N,)."""
    def potential_energy(self, q: ArrayLike) -> Union[float, Array]:
        """P = −Σ m_i gᵀ c_i(q) (J), world origin as zero.  (nv,) → float;  (N, nv) → (N,)."""
    def forward_kinematics(self, q: ArrayLike) -> Array:
        """World pose of every joint frame, ⁰M_i = ⁰M_λ(i) λ(i)M_i(q_i), as 4×4 matrices.
        (nv,) → (nv, 4, 4);  (N, nv) → (N, nv, 4, 4)."""
    def frame_placement(self, q: ArrayLike, frame: str) -> Array:
        """World pose of a named frame or joint, 4×4.  (nv,) → (4, 4);  (N, nv) → (N, 4, 4)."""
    def jacobian(
        self,
        q: ArrayLike,
        frame: str,
        reference: Literal["local_world_aligned", "world", "local"] = "local_world_aligned",
    ) -> Array:
        """Geometric Jacobian, [ω; v] = J q̇ (angular rows first).
        local_world_aligned: world axes, velocity of the frame origin; world: of the point at
        the world origin; local: the frame's axes.  (nv,) → (6, nv);  (N, nv) → (N, 6, nv)."""
    def frame_jacobian(self, q: ArrayLike, frame: str, reference: Reference = "local_world_aligned") -> Array:
        """The frame's Jacobian J, rows linear first [v; ω]: J q̇ is its twist in `reference`.
        (nv,) → (6, nv);  (N, nv) → (N, 6, nv)."""
    def frame_velocity(self, q: ArrayLike, qd: ArrayLike, frame: str, reference: Reference = "local_world_aligned") -> Array:
        """The frame's twist J q̇, linear first.  → (6,) or (N, 6)."""
    def frame_acceleration(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, frame: str, reference: Reference = "local_world_aligned"
    ) -> Array:
        """The frame's spatial acceleration (no gravity), linear first.  → (6,) or (N, 6)."""
    def frame_classical_acceleration(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, frame: str, reference: Reference = "local_world_aligned"
    ) -> Array:
        """The classical acceleration J q̈ + J̇ q̇ ([p̈; ω̇] in local_world_aligned), linear first.
        → (6,) or (N, 6)."""
    def frame_jacobian_dot(self, q: ArrayLike, qd: ArrayLike, frame: str, reference: Reference = "local_world_aligned") -> Array:
        """J̇ = dJ/dt along q̇, rows linear first.  → (6, nv) or (N, 6, nv)."""
    def frame_bias_acceleration(
        self, q: ArrayLike, qd: ArrayLike, frame: str, reference: Reference = "local_world_aligned"
    ) -> Array:
        """The classical acceleration at q̈ = 0 (J̇ q̇ in local_world_aligned), linear first.
        → (6,) or (N, 6)."""
    def kinematic_hessian(self, q: ArrayLike, frame: str, reference: Reference = "local_world_aligned") -> Array:
        """H[i, j, k] = ∂J_ij/∂q_k (rows i linear first).  → (6, nv, nv) or (N, 6, nv, nv)."""
    def osim_inertia(
        self,
        q: ArrayLike,
        frame: str,
        reference: Reference = "local_world_aligned",
        *,
        task: TaskName = "pose",
        damping: float = 0.0,
    ) -> Array:
        """Λ = (J M⁻¹ Jᵀ)⁻¹ of the task (pose: 6 × 6 linear first; position: 3 × 3). Raises
        ValueError naming σ_min of J when σ_min ≤ 1e-3, unless damping δ > 0: then
        Λ = (Λ⁻¹ + δ² 1)⁻¹.  → (m, m) or (N, m, m)."""
    def osim_inertia_inverse(
        self, q: ArrayLike, frame: str, reference: Reference = "local_world_aligned", *, task: TaskName = "pose"
    ) -> Array:
        """Λ⁻¹ = J M⁻¹ Jᵀ, from M's sparse factor (no M⁻¹).  → (m, m) or (N, m, m)."""
    def operational_space(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        frame: str,
        reference: Reference = "local_world_aligned",
        *,
        task: TaskName = "pose",
        damping: float = 0.0,
    ) -> dict[str, Array]:
        """Λ ẍ + μ + p = F for M q̈ + C q̇ + g = Jᵀ F, ẍ = J q̈ + J̇ q̇: the keys osim_inertia (Λ),
        osim_inertia_inverse (Λ⁻¹), mu (μ = J̄ᵀ C q̇ − Λ J̇ q̇), p (J̄ᵀ g), jbar (J̄ = M⁻¹ Jᵀ Λ,
        (nv, m)), null_space (N = 1 − J̄ J, (nv, nv)); a leading N for a batch."""
    def simulate(
        self,
        *,
        duration: float = 5.0,
        dt: float = 1e-3,
        integrator: Literal["euler", "semi-implicit-euler", "rk4", "dopri5", "implicit-euler"] = "rk4",
        q0: Optional[ArrayLike] = None,
        qd0: Optional[ArrayLike] = None,
        tau: Optional[ArrayLike] = None,
        tau_file: Optional[PathLike] = None,
        controller: Optional[Literal["pd", "pd-gravity", "computed-torque"]] = None,
        setpoint: Optional[ArrayLike] = None,
        kp: Union[float, ArrayLike, None] = None,
        kd: Union[float, ArrayLike, None] = None,
        amplitude: Union[float, ArrayLike, None] = None,
        frequency: Union[float, ArrayLike, None] = None,
        phase: Union[float, ArrayLike, None] = None,
        reference_file: Optional[PathLike] = None,
        torque_limits: bool = False,
        max_tau: Union[float, ArrayLike, None] = None,
        friction: FrictionName = "full",
        joint_limits: Literal["stop", "ignore"] = "stop",
        atol: float = 1e-8,
        rtol: float = 1e-8,
        max_state: float = 1e6,
        controller_model: Optional["Model"] = None,
    ) -> "Trajectory":
        """Integrates q̈ = M⁻¹ (τ − C q̇ − τ_f − g) from (q0, qd0) for `duration` s (as the CLI's
        `armdyn simulate`, its options as keywords; underscores may replace hyphens in names).

        dt: the step (fixed-step methods) or the output interval (dopri5, with atol/rtol).
        q0: default 0.5 per joint (or its nearest limit); qd0: default zero.
        Input: tau (constant, (nv,)), tau_file (CSV t,tau_<joint>...), or a controller:
          pd               τ = Kp (q* − q) − Kd q̇
          pd-gravity       τ = Kp (q* − q) − Kd q̇ + g(q)
          computed-torque  τ = M (q̈_ref + Kd ė + Kp e) + C q̇ + g + τ_f (Kp in 1/s², Kd in 1/s)
        with q* = setpoint (default q0), kp/kd one value or one per joint (default 100, 20);
        computed-torque tracks setpoint + amplitude sin(2π frequency t + phase), or a
        reference_file CSV t,q_<joint>... (cubic spline). torque_limits=True clamps τ to the
        effort limits, max_tau to given limits. joint_limits: "stop" (inelastic) or "ignore".
        A run that diverges (|q|, |q̇| > max_state or non-finite) raises SimulationError.
        controller_model: a sampled-data controller that computes with this model instead of
        the simulated one (same joints; e.g. the arm without its payload): at each t_k = k dt
        it computes τ_k from the state (M̂, Ĉ, ĝ, τ̂_f of controller_model), held while the
        plant integrates to t_{k+1}; row k of the trajectory holds τ_k.
        """
    def view(
        self, q: Optional[ArrayLike] = None, *, path: Optional[PathLike] = None, title: Optional[str] = None
    ) -> "View":
        """A 3-D page of the model at q, shape (nv,) (default: 0, or each joint's nearest limit):
        the returned View shows itself in a Jupyter notebook; `path` also writes it (one HTML
        file that opens in a browser with no server). Visual meshes (STL, OBJ) found beside a
        URDF are drawn, other links from the kinematics; each note on what could not be drawn
        is a UserWarning. Raises ValueError for a q of the wrong shape or not finite,
        ModelError for a mesh file that cannot be read, OSError when `path` cannot be written.
        """
    def __repr__(self) -> str: ...

class Lagrange:
    """The Euler–Lagrange route (`model.lagrange`): same shapes as Model's functions.

    M = Σ m_i J_v,iᵀ J_v,i + J_ω,iᵀ I_i J_ω,i;  C from the Christoffel symbols of M (∂M/∂q by
    dual numbers);  g = ∂P/∂q (dual numbers).  O(n⁴): for checking, not speed.
    """

    def mass_matrix(self, q: ArrayLike) -> Array:
        """(nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def mass_matrix_derivatives(self, q: ArrayLike) -> Array:
        """out[k, i, j] = ∂m_ij/∂q_k.  (nv,) → (nv, nv, nv);  (N, nv) → (N, nv, nv, nv)."""
    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """(nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def gravity(self, q: ArrayLike) -> Array:
        """(nv,) → (nv,);  (N, nv) → (N, nv)."""
    def bias(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """C q̇ + g.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def inverse_dynamics(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, friction: FrictionName = "full"
    ) -> Array:
        """τ = M q̈ + C q̇ + g + τ_f.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def forward_dynamics(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, friction: FrictionName = "full"
    ) -> Array:
        """q̈ = M⁻¹ (τ − C q̇ − g − τ_f) by Cholesky.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> Union[float, Array]:
        """(nv,) → float;  (N, nv) → (N,)."""
    def potential_energy(self, q: ArrayLike) -> Union[float, Array]:
        """(nv,) → float;  (N, nv) → (N,)."""
    def __repr__(self) -> str: ...

class Trajectory:
    """Samples of a simulation from t = 0 every dt (the last interval may be shorter)."""

    t: Array
    """Times (s), shape (T,)."""
    q: Array
    """Positions, shape (T, nv)."""
    qd: Array
    """Velocities, shape (T, nv)."""
    tau: Array
    """Torque applied at each sample's state, shape (T, nv)."""
    kinetic_energy: Array
    """T (J), shape (T,)."""
    potential_energy: Array
    """P (J), shape (T,)."""
    energy: Array
    """E = T + P (J), shape (T,)."""
    actuator_work: Array
    """∫ q̇ᵀ τ dt since t = 0 (J), shape (T,)."""
    friction_work: Array
    """∫ q̇ᵀ τ_f dt since t = 0 (J), shape (T,)."""
    impact_work: Array
    """Energy removed by joint-limit stops since t = 0 (J), shape (T,):
    E(t) − E(0) = actuator_work − friction_work − impact_work."""
    q_ref: Optional[Array]
    """What a controller tracks at each sample (its setpoint, or the computed-torque reference
    q_ref(t)), shape (T, nv); None without a controller."""
    joint_names: list[str]
    steps: int
    rejected: int
    evaluations: int
    limit_stops: int
    def to_html(self, path: PathLike, *, title: Optional[str] = None, max_frames: int = 1000) -> None:
        """Writes the 3-D page of the run to `path`: one HTML file that opens in a browser with no
        server and no network (the arm moving, play, pause, speed, a time slider, the plots of
        q, qd, tau and the energies, the end effector's path), showing at most `max_frames`
        evenly spaced samples (and the last); the page of `armdyn simulate --html`. Notes on
        what could not be drawn are UserWarnings; OSError when `path` cannot be written."""
    def _repr_html_(self) -> str:
        """The 3-D page in an <iframe srcdoc>: a Jupyter notebook shows a trajectory so."""
    def __len__(self) -> int: ...
    def __repr__(self) -> str: ...

class View:
    """A 3-D page of a model at one configuration (`Model.view`)."""

    html: str
    """The page: one self-contained HTML document (three.js and the data embedded)."""
    notes: list[str]
    """What the page could not draw as the description asks (meshes not found, formats not read)."""
    def save(self, path: PathLike) -> None:
        """Writes the page to `path`, whole or not at all (OSError when it cannot)."""
    def _repr_html_(self) -> str:
        """The page in an <iframe srcdoc>, for a Jupyter notebook."""
    def __repr__(self) -> str: ...

