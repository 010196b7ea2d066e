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
them with a leading N axis. The shapes below are written for a model of one-axis joints, where
nq = nv; on a model with multi-dof joints (a floating base) q is (nq,) or (N, nq) everywhere
and q̇, q̈, τ stay (nv,) or (N, nv). On a model with coupled joints (URDF <mimic>, Model.couplings)
q, q̇, q̈, τ and every matrix are the independent joints' (nq, nv < nq_full, nv_full; J = J_full G,
J̇ = J̇_full G, A_g = A_g,full G, Λ of the reduced M), every route included (identify and
estimate_payload take logs of the independent joints). Batches run on all cores with the GIL released, and each row holds
the same bits as a single call on that state. Anything numpy can turn into a float64 array is
accepted (lists, other dtypes, non-contiguous views).

    friction: "full" (viscous + Coulomb, the default) | "viscous" (B q̇) | "none"
    τ_f(q̇) = B q̇ + τ_c sign(q̇)     (sign(0) = 0; τ_c may differ by direction)
"""

import os
from typing import Any, Dict, Iterator, Literal, Mapping, Optional, Sequence, Tuple, TypedDict, Union, final

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "load",
    "identify",
    "Model",
    "Lagrange",
    "Trajectory",
    "View",
    "Identification",
    "Linearization",
    "ClosedForm",
    "ModelError",
    "SimulationError",
    "__version__",
]

_ArrayLike = npt.ArrayLike
_Array = npt.NDArray[np.float64]
_PathLike = Union[str, "os.PathLike[str]"]
_FrictionName = Literal["full", "viscous", "none"]
_Reference = Literal["local_world_aligned", "world", "local"]
_TaskName = Literal["pose", "position"]
_Mimic = Literal["couple", "ignore"]

class _Coupling(TypedDict):
    """One coupled joint: q_joint = multiplier · q_follows + offset (`Model.couplings`)."""

    joint: str
    follows: str
    multiplier: float
    offset: float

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

def load(spec: _PathLike, root: str = "fixed", *, mimic: _Mimic = "couple") -> "Model":
    """Loads a model: a .urdf, .toml or .xml (MJCF) path, or a built-in name with optional parameters.

    Built-ins: planar2, planarN[:m1=..,L1=..,b=..,...], puma560, panda, panda_with_hand (its
    fingers coupled), ur5, ur10, kinova, xarm7, z1, talos_left_arm, finger_edu, double_pendulum,
    solo12 (on a free-flyer) (as the CLI's --model).
    root: "fixed" (the model as described) or "free-flyer" (a floating base; nq = nv + 1), as --root.
    mimic: what a coupled joint (URDF <mimic>, MJCF <equality><joint>, TOML mimic) becomes, as
    --mimic: "couple" (it follows its joint exactly, q_j = multiplier · q_i + offset; q, q̇, τ count the independent joints only, see
    Model.couplings) or "ignore" (an independent joint, with a warning in Model.warnings).
    Another value raises ValueError naming the choices.

    Raises FileNotFoundError (missing file) or ModelError (invalid file, unknown name).
    """

@final
class Model:
    """A robot: constant kinematics and mass properties. Immutable; `with_*` return copies.

    Equation of motion:  τ = M(q) q̈ + C(q, q̇) q̇ + τ_f(q̇) + g(q)
    """

    @property
    def nv(self) -> int:
        """Degrees of freedom: the length of q̇, q̈ and τ (a coupled joint has none of its own)."""
    @property
    def nq(self) -> int:
        """Configuration coordinates: the length of q (nv plus one per quaternion)."""
    @property
    def nv_full(self) -> int:
        """Degrees of freedom of every joint counted as free: nv plus one per coupled joint."""
    @property
    def nq_full(self) -> int:
        """Configuration coordinates of every joint: nq plus one per coupled joint."""
    @property
    def is_coupled(self) -> bool:
        """Whether the model has coupled joints (URDF <mimic> loaded with mimic="couple")."""
    @property
    def couplings(self) -> list[_Coupling]:
        """The coupled joints in joint order: {"joint", "follows", "multiplier", "offset"} each,
        q_joint = multiplier · q_follows + offset (rad or m), q̇_joint = multiplier · q̇_follows;
        `follows` is an independent joint. Empty without coupled joints."""
    def full_configuration(self, q: _ArrayLike) -> _Array:
        """Every joint's coordinates, q_full = G q + c: (nq,) → (nq_full,) (rad, m)."""
    def full_velocity(self, qd: _ArrayLike) -> _Array:
        """Every joint's rates, q̇_full = G q̇ (also q̈): (nv,) → (nv_full,) (rad/s, m/s)."""
    def full_index(self, joint: Union[str, int]) -> Tuple[int, int]:
        """(idx_q_full, idx_v_full): where a joint (a name of joint_names or its index there)
        starts in full_configuration and full_velocity."""
    def neutral(self) -> _Array:
        """The neutral configuration (identity quaternions), (nq,)."""
    def integrate(self, q: _ArrayLike, v: _ArrayLike) -> _Array:
        """q ⊕ v (Pinocchio's integrate): (nq,), (nv,) → (nq,)."""
    def difference(self, q0: _ArrayLike, q1: _ArrayLike) -> _Array:
        """q1 ⊖ q0 (Pinocchio's difference): (nq,), (nq,) → (nv,)."""
    def interpolate(self, q0: _ArrayLike, q1: _ArrayLike, t: float) -> _Array:
        """q0 ⊕ t (q1 ⊖ q0): (nq,), (nq,) → (nq,)."""
    def normalize(self, q: _ArrayLike) -> _Array:
        """q with unit quaternions (and planar (cos, sin) pairs), (nq,)."""
    def random_configuration(self, seed: int = 0) -> _Array:
        """A random configuration (Pinocchio's randomConfiguration), (nq,); the same per seed."""
    def center_of_mass(self, q: _ArrayLike) -> _Array:
        """The whole robot's centre of mass (world), (nq,) → (3,)."""
    def centroidal_map(self, q: _ArrayLike) -> _Array:
        """A_g (computeCentroidalMap), rows linear first: (nq,) → (6, nv)."""
    def centroidal_momentum(self, q: _ArrayLike, qd: _ArrayLike) -> _Array:
        """h_g = A_g q̇ = [m ċ; k_G] (world axes), linear first: (nq,), (nv,) → (6,)."""
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> list[str]:
        """Moving joints in armdyn's order (the order of every q, q̇, τ entry; coupled joints
        included, which have no entry of their own: see couplings)."""
    @property
    def frame_names(self) -> list[str]:
        """Named frames (links and fixed joints), for frame_placement and jacobian."""
    @property
    def base_link(self) -> str: ...
    @property
    def gravity_vector(self) -> _Array:
        """World gravity (m/s²), shape (3,)."""
    @property
    def total_mass(self) -> float:
        """Mass of the moving bodies (kg)."""
    @property
    def warnings(self) -> list[str]: ...
    @property
    def lower_limits(self) -> _Array:
        """One per joint of joint_names ((nv,) for one-axis joints, none coupled); −inf where none."""
    @property
    def upper_limits(self) -> _Array:
        """One per joint of joint_names; +inf where none."""
    @property
    def velocity_limits(self) -> _Array:
        """One per joint of joint_names; +inf where none."""
    @property
    def effort_limits(self) -> _Array:
        """The limits of τ, shape (nv,); +inf where none."""
    @property
    def damping(self) -> _Array:
        """Viscous coefficients b, one per joint of joint_names."""
    @property
    def coulomb_friction(self) -> _Array:
        """τ_c⁺ (torque while q̇ > 0), one per joint of joint_names."""
    @property
    def coulomb_friction_negative(self) -> _Array:
        """τ_c⁻ (the torque is −τ_c⁻ while q̇ < 0), one per joint of joint_names."""
    @property
    def armature(self) -> _Array:
        """Reflected rotor inertia on M's diagonal, one per joint of joint_names."""
    @property
    def lagrange(self) -> "Lagrange":
        """The Euler–Lagrange route to the same quantities (for checking; slower). Raises
        ValueError naming the joint on a model with coupled joints."""
    def with_gravity(self, gravity: _ArrayLike) -> "Model":
        """A copy with another world gravity vector, shape (3,)."""
    def with_friction(self, damping: _ArrayLike, friction: _ArrayLike) -> "Model":
        """A copy with viscous b and symmetric Coulomb τ_c replaced, each one per joint, ≥ 0."""
    def with_armature(self, armature: _ArrayLike) -> "Model":
        """A copy with the armature replaced, one per joint, ≥ 0."""
    def with_payload(
        self,
        mass: float,
        com: _ArrayLike,
        inertia: Optional[_ArrayLike] = None,
        frame: Optional[str] = None,
    ) -> "Model":
        """A copy carrying a payload: `mass` (kg, ≥ 0) with centre of mass `com` (3,) and
        rotational inertia `inertia` (3, 3) about it (default zero: a point mass), both in the
        axes of `frame` (a link, fixed joint or joint; default: the last moving joint's frame),
        added to the body of the joint that moves that frame."""
    def estimate_payload(
        self,
        log: Union[_PathLike, Mapping[str, _ArrayLike]],
        frame: str,
        *,
        method: Literal["physical", "ols", "wls"] = "physical",
        friction: _FrictionName = "none",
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
    def mass_matrix(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """M(q) by CRBA: T = ½ q̇ᵀ M q̇.  q (nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def coriolis(self, q: _ArrayLike, qd: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """C(q, q̇), Christoffel-consistent: c_ij = Σ_k ½(∂m_ij/∂q_k + ∂m_ik/∂q_j − ∂m_jk/∂q_i) q̇_k,
        so Ṁ = C + Cᵀ.  (nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def gravity(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """g(q) = ∂P/∂q, P = −Σ m_i gᵀ c_i.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def bias(self, q: _ArrayLike, qd: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """C(q, q̇) q̇ + g(q) (RNEA with q̈ = 0, no friction).  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def inverse_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        friction: _FrictionName = "full",
        *,
        out: Optional[_Array] = None,
    ) -> _Array:
        """τ = M q̈ + C q̇ + g + τ_f(q̇) by RNEA.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def forward_dynamics(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        tau: _ArrayLike,
        friction: _FrictionName = "full",
        *,
        out: Optional[_Array] = None,
    ) -> _Array:
        """q̈ = M⁻¹ (τ − C q̇ − g − τ_f(q̇)) by ABA.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def rnea(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        qdd: _ArrayLike,
        friction: _FrictionName = "none",
        *,
        out: Optional[_Array] = None,
        fext: Optional[_ArrayLike] = None,
    ) -> _Array:
        """τ = M q̈ + C q̇ + g + τ_f(q̇) by RNEA (the library's `rnea`); friction "none" by default
        (Pinocchio's rnea; `inverse_dynamics` is the same with "full").  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def rnea_derivatives(
        self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike, friction: _FrictionName = "full"
    ) -> Tuple[_Array, _Array]:
        """(∂τ/∂q, ∂τ/∂q̇) of τ = M q̈ + C q̇ + g + τ_f; row = output joint, column = input joint.
        (nv,) → two (nv, nv);  (N, nv) → two (N, nv, nv)."""
    def aba_derivatives(
        self, q: _ArrayLike, qd: _ArrayLike, tau: _ArrayLike, friction: _FrictionName = "full"
    ) -> Tuple[_Array, _Array, _Array]:
        """(∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = M⁻¹) of q̈ = M⁻¹ (τ − C q̇ − g − τ_f).
        (nv,) → three (nv, nv);  (N, nv) → three (N, nv, nv)."""
    def gravity_derivatives(self, q: _ArrayLike) -> _Array:
        """∂g/∂q.  (nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def coriolis_derivatives(self, q: _ArrayLike, qd: _ArrayLike) -> Tuple[_Array, _Array]:
        """(∂(C q̇)/∂q, ∂(C q̇)/∂q̇) of the Coriolis and centrifugal torque (rnea_derivatives at
        q̈ = 0 without gravity or friction; the second is C + (∂C/∂q̇) q̇, not C).
        (nv,) → two (nv, nv);  (N, nv) → two (N, nv, nv)."""
    def regressor(self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike) -> _Array:
        """The joint-torque regressor Y(q, q̇, q̈) (Pinocchio's computeJointTorqueRegressor):
        Y @ parameters() = rnea(q, qd, qdd, friction="none") without armature; column 10 j + k
        is parameter k of body j.  (nv,) → (nv, 10 nv);  (N, nv) → (N, nv, 10 nv)."""
    def parameters(self) -> _Array:
        """Every moving body's [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz] in its
        joint frame, inertia about the joint-frame origin (kg, kg·m, kg·m²), shape (10 nv,)."""
    @property
    def parameter_names(self) -> list[str]:
        """Names of parameters(): m_1, mc_x_1, ..., I_zz_n (1-based joints)."""
    def linearize(
        self,
        q: _ArrayLike,
        qd: Optional[_ArrayLike] = None,
        *,
        tau: Optional[_ArrayLike] = None,
        qdd: Optional[_ArrayLike] = None,
        dt: Optional[float] = None,
        integrator: Literal["euler", "semi-implicit-euler", "rk4", "implicit-euler"] = "implicit-euler",
        friction: _FrictionName = "full",
    ) -> "Linearization":
        """The state-space matrices of ẋ = f(x, τ), x = (q, q̇), at one state (`armdyn linearize`):
        A = ∂f/∂x (2 nv, 2 nv), B = ∂f/∂τ (2 nv, nv); with dt (s) also Ad = ∂x⁺/∂x, Bd = ∂x⁺/∂τ
        of one integrator step with τ held. τ = tau, or the inverse dynamics of qdd (default
        zeros: the torque that holds the state). q: (nq,); qd, tau, qdd: (nv,); qd default
        zeros. With multi-dof joints (nq ≠ nv) the matrices are in the tangent space: their
        state is δx = (δq, δq̇) of 2 nv entries, q perturbed by `integrate(q, δq)`.
        `A, B = m.linearize(q, qd)`;  `A, B, Ad, Bd = m.linearize(q, qd, dt=1e-3)`."""
    def symbolic(
        self,
        what: Union[str, Sequence[str], None] = None,
        *,
        symbols: bool = False,
        friction: _FrictionName = "full",
    ) -> "ClosedForm":
        """The closed forms M(q), C(q, q̇), g(q), τ (`armdyn symbolic`): `what` names them
        ("M,C,g,tau", the default, or a list); symbols=True keeps the model's parameters as
        symbols (the lecture's m1 L1 I1 .. g for a planar arm loaded by name, per-joint names
        otherwise); friction terms in τ when the model has friction."""
    def crba(self, q: _ArrayLike, *, out: Optional[_Array] = None) -> _Array:
        """M(q) by CRBA, the full matrix (= mass_matrix).  (nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def aba(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        tau: _ArrayLike,
        friction: _FrictionName = "none",
        *,
        out: Optional[_Array] = None,
        fext: Optional[_ArrayLike] = None,
    ) -> _Array:
        """q̈ = M⁻¹ (τ − C q̇ − g − τ_f(q̇)) by ABA (the library's `aba`); friction "none" by default
        (Pinocchio's aba; `forward_dynamics` is the same with "full").  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def hybrid_dynamics(
        self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike, tau: _ArrayLike, prescribed: Sequence[bool]
    ) -> Tuple[_Array, _Array]:
        """(q̈, τ) with M q̈ + C q̇ + g = τ: q̈ given at the prescribed joints, τ at the others
        (Featherstone §9.2), no friction.  (nv,) → two (nv,);  (N, nv) → two (N, nv)."""
    def friction_torque(self, qd: _ArrayLike, friction: _FrictionName = "full") -> _Array:
        """τ_f(q̇) alone.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def kinetic_energy(self, q: _ArrayLike, qd: _ArrayLike) -> Union[float, _Array]:
        """T = ½ q̇ᵀ M(q) q̇ (J).  (nv,) → float;  (N, nv) → (N,)."""
    def potential_energy(self, q: _ArrayLike) -> Union[float, _Array]:
        """P = −Σ m_i gᵀ c_i(q) (J), world origin as zero.  (nv,) → float;  (N, nv) → (N,)."""
    def forward_kinematics(self, q: _ArrayLike) -> _Array:
        """World pose of every joint frame, ⁰M_i = ⁰M_λ(i) λ(i)M_i(q_i), as 4×4 matrices, one per
        joint (J of them, `joint_names` order; J = nv on one-axis models).
        (nq,) → (J, 4, 4);  (N, nq) → (N, J, 4, 4)."""
    def frame_placement(self, q: _ArrayLike, frame: str) -> _Array:
        """World pose of a named frame or joint, 4×4.  (nv,) → (4, 4);  (N, nv) → (N, 4, 4)."""
    def jacobian(
        self,
        q: _ArrayLike,
        frame: str,
        reference: _Reference = "local_world_aligned",
    ) -> _Array:
        """Geometric Jacobian, [ω; v] = J q̇ (angular rows first).
        local_world_aligned: world axes, velocity of the frame origin; world: of the point at
        the world origin; local: the frame's axes.  (nv,) → (6, nv);  (N, nv) → (N, 6, nv)."""
    def frame_jacobian(self, q: _ArrayLike, frame: str, reference: _Reference = "local_world_aligned") -> _Array:
        """The frame's Jacobian J, rows linear first [v; ω]: J q̇ is its twist in `reference`.
        (nv,) → (6, nv);  (N, nv) → (N, 6, nv)."""
    def frame_velocity(self, q: _ArrayLike, qd: _ArrayLike, frame: str, reference: _Reference = "local_world_aligned") -> _Array:
        """The frame's twist J q̇, linear first.  → (6,) or (N, 6)."""
    def frame_acceleration(
        self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike, frame: str, reference: _Reference = "local_world_aligned"
    ) -> _Array:
        """The frame's spatial acceleration (no gravity), linear first.  → (6,) or (N, 6)."""
    def frame_classical_acceleration(
        self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike, frame: str, reference: _Reference = "local_world_aligned"
    ) -> _Array:
        """The classical acceleration J q̈ + J̇ q̇ ([p̈; ω̇] in local_world_aligned), linear first.
        → (6,) or (N, 6)."""
    def frame_jacobian_dot(self, q: _ArrayLike, qd: _ArrayLike, frame: str, reference: _Reference = "local_world_aligned") -> _Array:
        """J̇ = dJ/dt along q̇, rows linear first.  → (6, nv) or (N, 6, nv)."""
    def frame_bias_acceleration(
        self, q: _ArrayLike, qd: _ArrayLike, frame: str, reference: _Reference = "local_world_aligned"
    ) -> _Array:
        """The classical acceleration at q̈ = 0 (J̇ q̇ in local_world_aligned), linear first.
        → (6,) or (N, 6)."""
    def kinematic_hessian(self, q: _ArrayLike, frame: str, reference: _Reference = "local_world_aligned") -> _Array:
        """H[i, j, k] = ∂J_ij/∂q_k (rows i linear first).  → (6, nv, nv) or (N, 6, nv, nv)."""
    def osim_inertia(
        self,
        q: _ArrayLike,
        frame: str,
        reference: _Reference = "local_world_aligned",
        *,
        task: _TaskName = "pose",
        damping: float = 0.0,
    ) -> _Array:
        """Λ = (J M⁻¹ Jᵀ)⁻¹ of the task (pose: 6 × 6 linear first; position: 3 × 3). Raises
        ValueError naming σ_min of J when σ_min ≤ 1e-3, unless damping δ > 0: then
        Λ = (Λ⁻¹ + δ² 1)⁻¹.  → (m, m) or (N, m, m)."""
    def osim_inertia_inverse(
        self, q: _ArrayLike, frame: str, reference: _Reference = "local_world_aligned", *, task: _TaskName = "pose"
    ) -> _Array:
        """Λ⁻¹ = J M⁻¹ Jᵀ, from M's sparse factor (no M⁻¹).  → (m, m) or (N, m, m)."""
    def operational_space(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        frame: str,
        reference: _Reference = "local_world_aligned",
        *,
        task: _TaskName = "pose",
        damping: float = 0.0,
    ) -> dict[str, _Array]:
        """Λ ẍ + μ + p = F for M q̈ + C q̇ + g = Jᵀ F, ẍ = J q̈ + J̇ q̇: the keys osim_inertia (Λ),
        osim_inertia_inverse (Λ⁻¹), mu (μ = J̄ᵀ C q̇ − Λ J̇ q̇), p (J̄ᵀ g), jbar (J̄ = M⁻¹ Jᵀ Λ,
        (nv, m)), null_space (N = 1 − J̄ J, (nv, nv)); a leading N for a batch."""
    def simulate(
        self,
        *,
        duration: float = 5.0,
        dt: float = 1e-3,
        integrator: Literal["euler", "semi-implicit-euler", "rk4", "dopri5", "implicit-euler"] = "rk4",
        q0: Optional[_ArrayLike] = None,
        qd0: Optional[_ArrayLike] = None,
        tau: Optional[_ArrayLike] = None,
        tau_file: Optional[_PathLike] = None,
        controller: Optional[Literal["pd", "pd-gravity", "computed-torque"]] = None,
        setpoint: Optional[_ArrayLike] = None,
        kp: Union[float, _ArrayLike, None] = None,
        kd: Union[float, _ArrayLike, None] = None,
        amplitude: Union[float, _ArrayLike, None] = None,
        frequency: Union[float, _ArrayLike, None] = None,
        phase: Union[float, _ArrayLike, None] = None,
        reference_file: Optional[_PathLike] = None,
        torque_limits: bool = False,
        max_tau: Union[float, _ArrayLike, None] = None,
        friction: _FrictionName = "full",
        joint_limits: Literal["stop", "ignore"] = "stop",
        atol: float = 1e-8,
        rtol: float = 1e-8,
        max_state: float = 1e6,
        controller_model: Optional["Model"] = None,
    ) -> "Trajectory":
        """Integrates q̈ = M⁻¹ (τ − C q̇ − τ_f − g) from (q0, qd0) for `duration` s (as the CLI's
        `armdyn simulate`, its options as keywords; underscores may replace hyphens in names).

        dt: the step (fixed-step methods) or the output interval (dopri5, with atol/rtol).
        q0: (nq,), default 0.5 per one-axis joint (or its nearest limit) and a multi-dof joint
        at its neutral; qd0: (nv,), default zero. On a model with multi-dof joints (a floating
        base) every integrator (implicit-euler too) steps on the configuration manifold, with a
        constant torque or a tau_file (the controllers are refused there), the joint-limit stops
        acting on the one-axis joints; the trajectory's q is then (T, nq).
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
        self, q: Optional[_ArrayLike] = None, *, path: Optional[_PathLike] = None, title: Optional[str] = None
    ) -> "View":
        """A 3-D page of the model at q, shape (nv,) (default: 0, or each joint's nearest limit):
        the returned View shows itself in a Jupyter notebook; `path` also writes it (one HTML
        file that opens in a browser with no server). Visual meshes (STL, OBJ) found beside a
        URDF are drawn, other links from the kinematics; each note on what could not be drawn
        is a UserWarning. Raises ValueError for a q of the wrong shape or not finite,
        ModelError for a mesh file that cannot be read, OSError when `path` cannot be written.
        """
    def __repr__(self) -> str: ...

def identify(
    model: Model,
    log: Union[_PathLike, Mapping[str, _ArrayLike]],
    *,
    friction: _FrictionName = "full",
    method: Literal["physical", "ols", "wls"] = "physical",
    validate: Union[_PathLike, Mapping[str, _ArrayLike], None] = None,
) -> "Identification":
    """Identifies the dynamic parameters of `model`'s structure from a log (`armdyn identify`):
    τ = Y(q, q̇, q̈) p, p = the bodies' ten parameters each, then b (viscous) and τ_c (Coulomb,
    symmetric) per joint as `friction` asks ("none", "viscous", "full").

    log: a CSV path (t, q_*, qd_*, tau_*, optional qdd_*: what `armdyn simulate` writes) or a
    mapping of arrays t (N,), q, tau (N, nv), optional qd, qdd (N, nv); missing q̇, q̈ are
    differentiated (7-point Savitzky–Golay). method: "physical" (every body's pseudo-inertia ≻ 0:
    the least-squares optimum when that is physical), "ols", "wls". validate: a held-out log of
    the same kinds, on which the catalogue's and the identified parameters' torque errors are
    reported."""

@final
class Identification:
    """The result of `armdyn.identify`: the CLI's report and its pieces as arrays."""

    @property
    def parameters(self) -> _Array:
        """The full identified parameter set p, shape (P,) (physically consistent for "physical")."""
    @property
    def parameter_names(self) -> list[str]:
        """m_1, mc_x_1, ..., I_zz_n, then b_1.., tc_1.. (1-based joints)."""
    @property
    def catalogue(self) -> _Array:
        """The model's own parameters in the same order, shape (P,)."""
    @property
    def base_parameters(self) -> _Array:
        """The identified base parameters β̂ (identifiable combinations), shape (B,)."""
    @property
    def base_names(self) -> list[str]:
        """Each base parameter's combination of parameter_names, (B,)."""
    @property
    def residuals(self) -> _Array:
        """τ − Y p at every sample of the log (N·m, N), shape (N, nv)."""
    @property
    def rms_residual(self) -> _Array:
        """RMS residual per joint, shape (nv,)."""
    @property
    def relative_error(self) -> float:
        """‖τ − Y p‖ / ‖τ‖ over the log."""
    @property
    def condition_number(self) -> float:
        """Condition number of the base regressor (columns scaled to unit norm)."""
    @property
    def warnings(self) -> list[str]: ...
    @property
    def method(self) -> str: ...
    @property
    def friction(self) -> str: ...
    @property
    def validation(self) -> Optional[Dict[str, Any]]:
        """{"samples", "catalogue", "identified"}: relative RMS torque errors on the held-out log."""
    @property
    def report(self) -> Dict[str, Any]:
        """The JSON of `armdyn identify --output` as a dict."""
    @property
    def summary(self) -> list[str]:
        """The lines `armdyn identify` prints (with the validation line when validated)."""
    @property
    def physically_consistent(self) -> bool: ...
    def model(self) -> Model:
        """The model with the identified parameters (ValueError when they are not physical)."""
    def to_urdf(self, path: _PathLike) -> None:
        """Writes the model's URDF with the identified <inertial> and <dynamics> (a model loaded
        by armdyn.load from a URDF or a built-in arm), whole or not at all."""
    def __str__(self) -> str: ...
    def __repr__(self) -> str: ...

@final
class Linearization:
    """`Model.linearize`: iterating gives (A, B), or (A, B, Ad, Bd) with a step."""

    @property
    def A(self) -> _Array:
        """∂f/∂x = [[0, 1], [∂q̈/∂q, ∂q̈/∂q̇]], shape (2 nv, 2 nv)."""
    @property
    def B(self) -> _Array:
        """∂f/∂τ = [[0], [M⁻¹]], shape (2 nv, nv)."""
    @property
    def Ad(self) -> Optional[_Array]:
        """∂x⁺/∂x of one step, (2 nv, 2 nv); None without dt."""
    @property
    def Bd(self) -> Optional[_Array]:
        """∂x⁺/∂τ of one step, (2 nv, nv); None without dt."""
    @property
    def tau(self) -> _Array:
        """The torque at the point, (nv,)."""
    @property
    def qdd(self) -> _Array:
        """q̈ = f(q, q̇, τ) at the point, (nv,)."""
    @property
    def x_next(self) -> Optional[_Array]:
        """(q⁺, q̇⁺) after the step, (nq + nv,); None without dt."""
    @property
    def dt(self) -> Optional[float]: ...
    @property
    def integrator(self) -> Optional[str]: ...
    @property
    def friction(self) -> str: ...
    def __iter__(self) -> Iterator[_Array]: ...
    def __repr__(self) -> str: ...

@final
class ClosedForm:
    """`Model.symbolic`: the closed forms as text, LaTeX, JSON, code and SymPy matrices."""

    @property
    def text(self) -> str:
        """Plain text, one entry a line, shorthands (c12 = cos(q1 + q2)) declared."""
    @property
    def latex(self) -> str:
        """LaTeX bmatrix displays."""
    @property
    def json(self) -> str:
        """The JSON document: model, nv, variables, parameters, M, C, g, tau in SymPy syntax."""
    @property
    def derivation(self) -> str:
        """The Euler–Lagrange steps, Markdown + LaTeX."""
    @property
    def parameters(self) -> Dict[str, float]:
        """Symbol name → its value in the model (empty without symbols=True)."""
    @property
    def expressions(self) -> Dict[str, Any]:
        """{"M": [[str]], "C": [[str]], "g": [str], "tau": [str]} in SymPy syntax (those selected)."""
    @property
    def M(self) -> Any:
        """M(q): a sympy.Matrix (n × n) when SymPy is installed, else [[str]]; None if not selected."""
    @property
    def C(self) -> Any:
        """C(q, q̇), as M."""
    @property
    def g(self) -> Any:
        """g(q): a sympy.Matrix (n × 1), else [str]; None if not selected."""
    @property
    def tau(self) -> Any:
        """τ = M q̈ + C q̇ + g (+ friction), as g."""
    @property
    def friction(self) -> str: ...
    def sympy(self) -> Dict[str, Any]:
        """{"M", "C", "g", "tau"} as SymPy matrices and the symbols "q", "qd", "qdd" (lists) and
        "parameters" (dict); ImportError without SymPy (pip install "./python[symbolic]")."""
    def code(self, language: Literal["python", "c", "rust"], name: Optional[str] = None) -> str:
        """Generated mass_matrix, coriolis, gravity, inverse_dynamics: Python (math only), C99
        (math.h, no allocation) or Rust (std only); `name` the C prefix / Rust module."""
    def __repr__(self) -> str: ...

@final
class Lagrange:
    """The Euler–Lagrange route (`model.lagrange`): same shapes as Model's functions.

    M = Σ m_i J_v,iᵀ J_v,i + J_ω,iᵀ I_i J_ω,i;  C from the Christoffel symbols of M (∂M/∂q by
    dual numbers);  g = ∂P/∂q (dual numbers).  O(n⁴): for checking, not speed.
    """

    def mass_matrix(self, q: _ArrayLike) -> _Array:
        """(nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def mass_matrix_derivatives(self, q: _ArrayLike) -> _Array:
        """out[k, i, j] = ∂m_ij/∂q_k.  (nv,) → (nv, nv, nv);  (N, nv) → (N, nv, nv, nv)."""
    def coriolis(self, q: _ArrayLike, qd: _ArrayLike) -> _Array:
        """(nv,) → (nv, nv);  (N, nv) → (N, nv, nv)."""
    def gravity(self, q: _ArrayLike) -> _Array:
        """(nv,) → (nv,);  (N, nv) → (N, nv)."""
    def bias(self, q: _ArrayLike, qd: _ArrayLike) -> _Array:
        """C q̇ + g.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def inverse_dynamics(
        self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike, friction: _FrictionName = "full"
    ) -> _Array:
        """τ = M q̈ + C q̇ + g + τ_f.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def forward_dynamics(
        self, q: _ArrayLike, qd: _ArrayLike, tau: _ArrayLike, friction: _FrictionName = "full"
    ) -> _Array:
        """q̈ = M⁻¹ (τ − C q̇ − g − τ_f) by Cholesky.  (nv,) → (nv,);  (N, nv) → (N, nv)."""
    def kinetic_energy(self, q: _ArrayLike, qd: _ArrayLike) -> Union[float, _Array]:
        """(nv,) → float;  (N, nv) → (N,)."""
    def potential_energy(self, q: _ArrayLike) -> Union[float, _Array]:
        """(nv,) → float;  (N, nv) → (N,)."""
    def __repr__(self) -> str: ...

@final
class Trajectory:
    """Samples of a simulation from t = 0 every dt (the last interval may be shorter)."""

    t: _Array
    """Times (s), shape (T,)."""
    q: _Array
    """Configurations, shape (T, nq): nq = nv on a model of one-axis joints; on a floating base
    the free-flyer's x, y, z, qx, qy, qz, qw first (see `q_names`)."""
    qd: _Array
    """Velocities, shape (T, nv)."""
    tau: _Array
    """Torque applied at each sample's state, shape (T, nv)."""
    kinetic_energy: _Array
    """T (J), shape (T,)."""
    potential_energy: _Array
    """P (J), shape (T,)."""
    energy: _Array
    """E = T + P (J), shape (T,)."""
    actuator_work: _Array
    """∫ q̇ᵀ τ dt since t = 0 (J), shape (T,)."""
    friction_work: _Array
    """∫ q̇ᵀ τ_f dt since t = 0 (J), shape (T,)."""
    impact_work: _Array
    """Energy removed by joint-limit stops since t = 0 (J), shape (T,):
    E(t) − E(0) = actuator_work − friction_work − impact_work."""
    q_ref: Optional[_Array]
    """What a controller tracks at each sample (its setpoint, or the computed-torque reference
    q_ref(t)), shape (T, nv); None without a controller."""
    joint_names: list[str]
    q_names: list[str]
    """The names of q's nq columns: a one-axis joint's name, `joint.c` per coordinate of a
    multi-dof joint (a free-flyer's x y z qx qy qz qw), as the CLI's CSV headers."""
    qd_names: list[str]
    """The names of qd's nv columns (a free-flyer's vx vy vz wx wy wz, base frame)."""
    tau_names: list[str]
    """The names of tau's nv columns (a free-flyer's fx fy fz nx ny nz)."""
    steps: int
    rejected: int
    evaluations: int
    limit_stops: int
    def to_html(self, path: _PathLike, *, title: Optional[str] = None, max_frames: int = 1000) -> None:
        """Writes the 3-D page of the run to `path`: one HTML file that opens in a browser with no
        server and no network (the arm moving, play, pause, speed, a time slider, the plots of
        q, qd, tau and the energies, the end effector's path), showing at most `max_frames`
        evenly spaced samples (and the last); the page of `armdyn simulate --html`. Notes on
        what could not be drawn are UserWarnings; OSError when `path` cannot be written."""
    def _repr_html_(self) -> str:
        """The 3-D page in an <iframe srcdoc>: a Jupyter notebook shows a trajectory so."""
    def __len__(self) -> int: ...
    def __repr__(self) -> str: ...

@final
class View:
    """A 3-D page of a model at one configuration (`Model.view`)."""

    html: str
    """The page: one self-contained HTML document (three.js and the data embedded)."""
    notes: list[str]
    """What the page could not draw as the description asks (meshes not found, formats not read)."""
    def save(self, path: _PathLike) -> None:
        """Writes the page to `path`, whole or not at all (OSError when it cannot)."""
    def _repr_html_(self) -> str:
        """The page in an <iframe srcdoc>, for a Jupyter notebook."""
    def __repr__(self) -> str: ...

