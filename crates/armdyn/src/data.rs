//! The workspace of the algorithms: every buffer they write, allocated once by [`Data::new`].

use crate::dh::{DhX, JointX};
use crate::model::Model;
use crate::spatial::{Force, Inertia, Mat3, Motion, Se3, Vec3};
use nalgebra::{DMatrix, DVector, Matrix3xX, Matrix6xX};

/// A 6×6 symmetric articulated-body inertia `[[A, B], [Bᵀ, D]]` acting on `[ω; v]`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ArticulatedInertia {
    /// Angular–angular block (symmetric).
    pub a: Mat3,
    /// Angular–linear block.
    pub b: Mat3,
    /// Linear–linear block (symmetric).
    pub d: Mat3,
}

/// Preallocated workspace for one [`Model`]. Create one per thread with [`Data::new`]; the
/// algorithms then allocate nothing. Each field says which function writes it. Per-joint vectors
/// are indexed by joint (model order) and are expressed in the joints' internal frames (local z
/// is the joint axis) unless their name starts with `o_` (world frame, about the world origin).
#[derive(Clone, Debug)]
pub struct Data {
    /// Joint rotation angles `q_i + θ_i` and their sines and cosines (every algorithm that
    /// takes q).
    pub(crate) angle: Vec<f64>,
    pub(crate) sin_q: Vec<f64>,
    pub(crate) cos_q: Vec<f64>,
    /// `λ(i)_M_i`: joint i in its parent's frame at the last q (kinetic_energy).
    pub li_m_i: Vec<Se3>,
    /// `λ(i)_M_i` in its cheapest form (DH steps or general), at the last q (crba, rnea, gravity,
    /// aba).
    pub(crate) xj: Vec<JointX>,
    /// `λ(i)_M_i` as DH steps, for chains whose placements all have the DH form (crba).
    pub(crate) dhx: Vec<DhX>,
    /// `0_M_i`: joint i's internal frame in the world (forward_kinematics, crba, coriolis,
    /// potential_energy).
    pub o_m_i: Vec<Se3>,
    /// Body spatial velocities v_i (rnea, aba, energy).
    pub v: Vec<Motion>,
    /// Body spatial accelerations a_i, gravity included as a base acceleration (rnea, aba).
    pub a: Vec<Motion>,
    /// Body forces f_i, then subtree forces after the backward pass (rnea).
    pub f: Vec<Force>,
    /// World motion subspaces S_i (forward_kinematics, crba, coriolis; read by the Jacobians).
    pub o_s: Vec<Motion>,
    /// World velocities (coriolis).
    pub o_v: Vec<Motion>,
    /// World composite inertias I^c_i (crba, coriolis), or body masses and first moments
    /// (potential_energy).
    pub o_i_c: Vec<Inertia>,
    /// Subtree masses and first moments in the joint frames (gravity; rotational part unused).
    pub i_c: Vec<Inertia>,
    /// World composite Coriolis blocks: `B^c_i = [[b11, 0], [−[l]×, 0]]` (coriolis).
    pub o_b11_c: Vec<Mat3>,
    /// Sums of the subtree linear momenta l (coriolis).
    pub o_l_c: Vec<Vec3>,
    /// Time derivatives of the world motion subspaces Ṡ_i = v_i × S_i (coriolis).
    pub o_sdot: Vec<Motion>,
    /// Articulated-body inertias I^A_i (aba).
    pub i_a: Vec<ArticulatedInertia>,
    /// Articulated bias forces p^A_i (aba).
    pub p_a: Vec<Force>,
    /// Velocity-product accelerations c_i = v_i × S_i q̇_i (aba).
    pub c: Vec<Motion>,
    /// U_i = I^A_i S_i (aba).
    pub u_big: Vec<Force>,
    /// D_i = S_iᵀ U_i + armature_i (aba).
    pub d: Vec<f64>,
    /// u_i = τ_i − S_iᵀ p^A_i (aba).
    pub u: Vec<f64>,
    /// Joint torques τ (rnea, inverse_dynamics).
    pub tau: DVector<f64>,
    /// Joint accelerations q̈ (aba, forward_dynamics, forward_dynamics_cholesky).
    pub qdd: DVector<f64>,
    /// Mass matrix M, full and symmetric (crba, coriolis_and_mass).
    pub mass_matrix: DMatrix<f64>,
    /// Coriolis matrix C, Christoffel-consistent (coriolis).
    pub coriolis: DMatrix<f64>,
    /// Gravity torque g (gravity).
    pub gravity_torque: DVector<f64>,
    /// Bias C q̇ + g (bias).
    pub bias: DVector<f64>,
    /// Friction torque B q̇ + τ_c sign(q̇) (friction_torque, inverse/forward dynamics).
    pub friction_torque: DVector<f64>,
    /// Cholesky factor L of M = L Lᵀ, lower triangle (forward_dynamics_cholesky).
    pub chol: DMatrix<f64>,
    /// A frame Jacobian, rows `[ω; v]` (frame_jacobian).
    pub jacobian: Matrix6xX<f64>,
    /// A centre-of-mass Jacobian, linear velocity rows (com_jacobian).
    pub com_jacobian: Matrix3xX<f64>,
    /// Scratch vector of length nv.
    pub scratch: DVector<f64>,
    /// Derivatives of the dynamics and their scratch (`algorithms::derivatives`).
    pub derivatives: crate::algorithms::derivatives::Derivatives,
}

impl Data {
    /// Allocates a workspace for `model`. The only allocation the algorithms need.
    pub fn new(model: &Model) -> Self {
        let n = model.nv();
        Self {
            angle: vec![0.0; n],
            sin_q: vec![0.0; n],
            cos_q: vec![0.0; n],
            li_m_i: vec![Se3::identity(); n],
            xj: vec![JointX::default(); n],
            dhx: vec![DhX::IDENTITY; n],
            o_m_i: vec![Se3::identity(); n],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            o_s: vec![Motion::zero(); n],
            o_v: vec![Motion::zero(); n],
            o_i_c: vec![Inertia::zero(); n],
            i_c: vec![Inertia::zero(); n],
            o_b11_c: vec![Mat3::zeros(); n],
            o_l_c: vec![Vec3::zeros(); n],
            o_sdot: vec![Motion::zero(); n],
            i_a: vec![ArticulatedInertia::default(); n],
            p_a: vec![Force::zero(); n],
            c: vec![Motion::zero(); n],
            u_big: vec![Force::zero(); n],
            d: vec![0.0; n],
            u: vec![0.0; n],
            tau: DVector::zeros(n),
            qdd: DVector::zeros(n),
            mass_matrix: DMatrix::zeros(n, n),
            coriolis: DMatrix::zeros(n, n),
            gravity_torque: DVector::zeros(n),
            bias: DVector::zeros(n),
            friction_torque: DVector::zeros(n),
            chol: DMatrix::zeros(n, n),
            jacobian: Matrix6xX::zeros(n),
            com_jacobian: Matrix3xX::zeros(n),
            scratch: DVector::zeros(n),
            derivatives: crate::algorithms::derivatives::Derivatives::new(n),
        }
    }

    /// Fills every buffer with NaN (for tests that check no algorithm reads stale data).
    pub fn fill_nan(&mut self) {
        let nan = f64::NAN;
        let m = Motion::new(Vec3::repeat(nan), Vec3::repeat(nan));
        let f = Force::new(Vec3::repeat(nan), Vec3::repeat(nan));
        let x = Se3::new(Mat3::repeat(nan), Vec3::repeat(nan));
        let ia = ArticulatedInertia { a: Mat3::repeat(nan), b: Mat3::repeat(nan), d: Mat3::repeat(nan) };
        let inertia = Inertia { mass: nan, h: Vec3::repeat(nan), i_o: Mat3::repeat(nan) };
        self.li_m_i.fill(x);
        self.o_m_i.fill(x);
        self.xj.fill(JointX::General(x));
        for v in [&mut self.v, &mut self.a, &mut self.o_s, &mut self.o_v, &mut self.o_sdot, &mut self.c] {
            v.fill(m);
        }
        for v in [&mut self.f, &mut self.p_a, &mut self.u_big] {
            v.fill(f);
        }
        self.o_i_c.fill(inertia);
        self.i_c.fill(inertia);
        self.o_b11_c.fill(Mat3::repeat(nan));
        self.o_l_c.fill(Vec3::repeat(nan));
        self.i_a.fill(ia);
        self.d.fill(nan);
        for v in [&mut self.angle, &mut self.sin_q, &mut self.cos_q] {
            v.fill(nan);
        }
        self.u.fill(nan);
        for v in [
            &mut self.tau,
            &mut self.qdd,
            &mut self.gravity_torque,
            &mut self.bias,
            &mut self.friction_torque,
            &mut self.scratch,
        ] {
            v.fill(nan);
        }
        self.mass_matrix.fill(nan);
        self.coriolis.fill(nan);
        self.chol.fill(nan);
        self.jacobian.fill(nan);
        self.com_jacobian.fill(nan);
        self.derivatives.fill_nan();
    }
}
