//! The workspace of the algorithms: every buffer they write, allocated once by [`Data::new`].

use crate::error::AlgorithmError;
use crate::joint::{DhX, JointX};
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::{Force, Inertia, Mat3, Motion, Se3, Vec3, M3, V3};
use nalgebra::{DMatrix, DVector, Matrix3xX, Matrix6xX};

pub use crate::spatial::ArticulatedInertia;

/// Preallocated workspace for one [`Model`] (Pinocchio's `DataTpl<Scalar>`). Create one per
/// thread with [`Data::new`] (f64) or [`Data::with_scalar`] (any [`Real`]); the algorithms then
/// allocate nothing.
///
/// The public fields are results: each says which function writes it, and holds the value of that
/// function's last call (M, C, g, the bias, τ, q̈, the friction torque, the Jacobians and the
/// joint poses `o_m_i`). Everything else is crate-private scratch of the algorithms, whose
/// contents between calls mean nothing; no function reads another's scratch. Per-joint vectors are
/// indexed by joint (model order) and expressed in the joints' internal frames (local z is the
/// joint axis) unless their name starts with `o_` (world frame, about the world origin).
#[derive(Clone, Debug)]
pub struct Data<S: Real = f64> {
    /// Joint rotation angles `q_i + θ_i` and their sines and cosines (every algorithm that
    /// takes q).
    pub(crate) angle: Vec<S>,
    /// Each dof's own coordinate, for models with multi-dof joints (`topology::angles`).
    pub(crate) q_dof: Vec<S>,
    pub(crate) sin_q: Vec<S>,
    pub(crate) cos_q: Vec<S>,
    /// `λ(i)_M_i`: joint i in its parent's frame at the last q (kinetic_energy).
    pub(crate) li_m_i: Vec<Se3<S>>,
    /// `λ(i)_M_i` in its cheapest form (DH steps or general), at the last q (crba, rnea, gravity,
    /// aba).
    pub(crate) xj: Vec<JointX<S>>,
    /// `λ(i)_M_i` as DH steps, for chains whose placements all have the DH form (crba).
    pub(crate) dhx: Vec<DhX<S>>,
    /// `0_M_i`: dof i's internal frame in the world (forward_kinematics, crba, coriolis,
    /// potential_energy); one per degree of freedom (a one-axis model's dofs are its joints; use
    /// [`crate::joint_placement`] for a joint's pose in its description frame).
    pub o_m_i: Vec<Se3<S>>,
    /// Body spatial velocities v_i (rnea, aba, energy).
    pub(crate) v: Vec<Motion<S>>,
    /// Gravity in each joint's frame, `g_i = λR_iᵀ g_λ` (gravity).
    pub(crate) g_local: Vec<V3<S>>,
    /// Body spatial accelerations a_i, gravity included as a base acceleration (rnea, aba).
    pub(crate) a: Vec<Motion<S>>,
    /// Body forces f_i, then subtree forces after the backward pass (rnea).
    pub(crate) f: Vec<Force<S>>,
    /// World motion subspaces S_i (forward_kinematics, crba, coriolis; read by the Jacobians).
    pub(crate) o_s: Vec<Motion<S>>,
    /// World velocities (coriolis).
    pub(crate) o_v: Vec<Motion<S>>,
    /// World composite inertias I^c_i (crba, coriolis), or body masses and first moments
    /// (potential_energy).
    pub(crate) o_i_c: Vec<Inertia<S>>,
    /// Subtree masses and first moments in the joint frames (gravity; rotational part unused).
    pub(crate) i_c: Vec<Inertia<S>>,
    /// World composite Coriolis blocks: `B^c_i = [[b11, 0], [−[l]×, 0]]` (coriolis).
    pub(crate) o_b11_c: Vec<M3<S>>,
    /// Sums of the subtree linear momenta l (coriolis).
    pub(crate) o_l_c: Vec<V3<S>>,
    /// Time derivatives of the world motion subspaces Ṡ_i = v_i × S_i (coriolis).
    pub(crate) o_sdot: Vec<Motion<S>>,
    /// Articulated-body inertias I^A_i (aba).
    pub(crate) i_a: Vec<ArticulatedInertia<S>>,
    /// Articulated bias forces p^A_i (aba).
    pub(crate) p_a: Vec<Force<S>>,
    /// Velocity-product accelerations c_i = v_i × S_i q̇_i (aba).
    pub(crate) c: Vec<Motion<S>>,
    /// U_i = I^A_i S_i (aba).
    pub(crate) u_big: Vec<Force<S>>,
    /// D_i = S_iᵀ U_i + armature_i (aba).
    pub(crate) d: Vec<S>,
    /// u_i = τ_i − S_iᵀ p^A_i (aba).
    pub(crate) u: Vec<S>,
    /// Joint torques τ (rnea, inverse_dynamics).
    pub tau: DVector<S>,
    /// Joint accelerations q̈ (aba, forward_dynamics, forward_dynamics_cholesky).
    pub qdd: DVector<S>,
    /// Mass matrix M, full and symmetric (crba, coriolis, all_terms); allocated (nv × nv) by the
    /// first of them, empty before.
    pub mass_matrix: DMatrix<S>,
    /// Coriolis matrix C, Christoffel-consistent (coriolis, all_terms); allocated by the first of
    /// them, empty before.
    pub coriolis: DMatrix<S>,
    /// Gravity torque g (gravity, all_terms).
    pub gravity_torque: DVector<S>,
    /// Kinetic energy ½ q̇ᵀ M q̇ (all_terms).
    pub kinetic_energy: S,
    /// Potential energy −Σ m_i gᵀ c_i (all_terms).
    pub potential_energy: S,
    /// Bias C q̇ + g (bias, all_terms).
    pub bias: DVector<S>,
    /// Friction torque B q̇ + τ_c sign(q̇) (friction_torque, inverse/forward dynamics).
    pub friction_torque: DVector<S>,
    /// Factor of M (nv × nv, the reduced M with coupled joints) in the lower triangle: Lᵀ L
    /// (forward_dynamics_cholesky, the derivatives on branched trees) or L Lᵀ (cholesky_factor,
    /// the derivatives on serial chains); scratch, written before it is read.
    pub(crate) chol: DMatrix<S>,
    /// A frame Jacobian, rows `[ω; v]` (frame_jacobian).
    pub jacobian: Matrix6xX<S>,
    /// A centre-of-mass Jacobian, linear velocity rows (com_jacobian).
    pub com_jacobian: Matrix3xX<S>,
    /// Scratch vector of length nv (of the full tree, with coupled joints).
    pub(crate) scratch: DVector<S>,
    /// Scratch dof indices (nv of the full tree): a dof's ancestors gathered once, so that the
    /// loops over them do not wait on one parent load after another (`cholesky::ltl_factor`).
    pub(crate) path: Vec<usize>,
    /// The full tree's inputs and results, for a model with coupled joints (`algorithms::coupled`;
    /// the public results above are then the reduced ones, nv = `model.nv()`).
    pub(crate) full: Option<Box<FullTree<S>>>,
}

impl Data {
    /// Allocates a workspace for `model` (f64). The only allocation the algorithms need.
    pub fn new(model: &Model) -> Self {
        Self::with_scalar(model)
    }
}

impl<S: Real> Data<S> {
    /// Allocates a workspace for `model` in the number type `S` (e.g. `Data::<Dual64>::with_scalar`
    /// to differentiate the algorithms with dual numbers). Its sizes depend on the full tree's
    /// nv and the reduced nv only (they differ with coupled joints), and no algorithm reads what
    /// an earlier call left in it, so the batch layer reuses one across models of the same two. The per-joint buffers are allocated here (O(nv)); each nv × nv
    /// result (M, C, the Cholesky factor) by the first algorithm that writes it, so that only
    /// what is asked for needs memory quadratic in nv.
    pub fn with_scalar(model: &Model) -> Self {
        let (n, nv) = (model.nv_full(), model.nv());
        let o = S::zero();
        Self {
            angle: vec![o; n],
            q_dof: vec![o; n],
            sin_q: vec![o; n],
            cos_q: vec![o; n],
            li_m_i: vec![Se3::identity(); n],
            xj: vec![JointX::default(); n],
            dhx: vec![DhX::identity(); n],
            o_m_i: vec![Se3::identity(); n],
            v: vec![Motion::zero(); n],
            g_local: vec![V3::zeros(); n],
            a: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            o_s: vec![Motion::zero(); n],
            o_v: vec![Motion::zero(); n],
            o_i_c: vec![Inertia::zero(); n],
            i_c: vec![Inertia::zero(); n],
            o_b11_c: vec![M3::zeros(); n],
            o_l_c: vec![V3::zeros(); n],
            o_sdot: vec![Motion::zero(); n],
            i_a: vec![ArticulatedInertia::default(); n],
            p_a: vec![Force::zero(); n],
            c: vec![Motion::zero(); n],
            u_big: vec![Force::zero(); n],
            d: vec![o; n],
            u: vec![o; n],
            tau: DVector::zeros(nv),
            qdd: DVector::zeros(nv),
            mass_matrix: DMatrix::zeros(0, 0),
            coriolis: DMatrix::zeros(0, 0),
            gravity_torque: DVector::zeros(nv),
            kinetic_energy: o,
            potential_energy: o,
            bias: DVector::zeros(nv),
            friction_torque: DVector::zeros(nv),
            chol: DMatrix::zeros(0, 0),
            jacobian: Matrix6xX::zeros(nv),
            com_jacobian: Matrix3xX::zeros(nv),
            scratch: DVector::zeros(n),
            path: vec![0; n],
            full: model.is_coupled().then(|| Box::new(FullTree::new(model))),
        }
    }
}

impl<S: Real> Data<S> {
    /// Reserves M (nv × nv) if it is not there yet: the first call of an algorithm that writes
    /// it allocates, later calls do not.
    #[inline]
    pub(crate) fn reserve_mass_matrix(&mut self) -> Result<(), AlgorithmError> {
        reserve_square(&mut self.mass_matrix, self.tau.len(), "the mass matrix")
    }
    /// Reserves C (nv × nv), as [`Data::reserve_mass_matrix`].
    #[inline]
    pub(crate) fn reserve_coriolis(&mut self) -> Result<(), AlgorithmError> {
        reserve_square(&mut self.coriolis, self.tau.len(), "the Coriolis matrix")
    }
    /// Reserves every nv × nv result now (M, C, the Cholesky factor of M), so that no algorithm
    /// allocates afterwards, not even on its first call: for callers that must never allocate
    /// once running (a real-time loop).
    ///
    /// # Errors
    /// [`AlgorithmError::Memory`] naming the result that the machine cannot hold.
    pub fn reserve_all(&mut self) -> Result<(), AlgorithmError> {
        self.reserve_mass_matrix()?;
        self.reserve_coriolis()?;
        self.reserve_cholesky()?;
        let nv = self.tau.len();
        match self.full.as_deref_mut() {
            Some(full) => full.reserve_all(nv),
            None => Ok(()),
        }
    }
    /// Reserves the Cholesky factor (nv × nv), as [`Data::reserve_mass_matrix`].
    #[inline]
    pub(crate) fn reserve_cholesky(&mut self) -> Result<(), AlgorithmError> {
        reserve_square(&mut self.chol, self.tau.len(), "the Cholesky factor of M")
    }
}

/// Gives `m` the shape n × n (zeros) unless it has it: the memory is reserved first with
/// `try_reserve_exact`, so that a size the machine cannot hold is [`AlgorithmError::Memory`]
/// (naming `what`, nv and the bytes), never an abort. (The shape test is inlined into every
/// call: after the first call of an algorithm it is all that runs.)
#[inline(always)]
pub(crate) fn reserve_square<S: Real>(
    m: &mut DMatrix<S>,
    n: usize,
    what: &'static str,
) -> Result<(), AlgorithmError> {
    if m.nrows() == n && m.ncols() == n {
        return Ok(());
    }
    allocate_square(m, n, what)
}

/// The allocation of [`reserve_square`], out of line.
#[cold]
#[inline(never)]
fn allocate_square<S: Real>(m: &mut DMatrix<S>, n: usize, what: &'static str) -> Result<(), AlgorithmError> {
    let too_large = |bytes: usize| AlgorithmError::Memory { what, nv: n, bytes };
    let entries = n.checked_mul(n).ok_or(too_large(usize::MAX))?;
    let bytes = entries.checked_mul(std::mem::size_of::<S>()).ok_or(too_large(usize::MAX))?;
    let mut v: Vec<S> = Vec::new();
    v.try_reserve_exact(entries).map_err(|_| too_large(bytes))?;
    v.resize(entries, S::zero());
    *m = DMatrix::from_vec(n, n, v);
    Ok(())
}

/// A copy of the square `m` whose memory is reserved first (as [`reserve_square`]): a copy the
/// machine cannot hold is [`AlgorithmError::Memory`], never an abort.
pub(crate) fn try_clone_square<S: Real>(
    m: &DMatrix<S>,
    what: &'static str,
) -> Result<DMatrix<S>, AlgorithmError> {
    let mut copy = DMatrix::zeros(0, 0);
    reserve_square(&mut copy, m.nrows(), what)?;
    copy.copy_from(m);
    Ok(copy)
}

impl Data {
    /// Fills every buffer with NaN (for tests that check no algorithm reads stale data).
    #[doc(hidden)]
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
        self.g_local.fill(Vec3::repeat(nan));
        self.i_c.fill(inertia);
        self.o_b11_c.fill(Mat3::repeat(nan));
        self.o_l_c.fill(Vec3::repeat(nan));
        self.i_a.fill(ia);
        self.d.fill(nan);
        for v in [&mut self.angle, &mut self.q_dof, &mut self.sin_q, &mut self.cos_q] {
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
        self.kinetic_energy = nan;
        self.potential_energy = nan;
        self.coriolis.fill(nan);
        self.chol.fill(nan);
        self.jacobian.fill(nan);
        self.com_jacobian.fill(nan);
    }
}

/// The full tree's inputs and results, beside the reduced ones of [`Data`] (allocated by
/// `Data::new` for a model with coupled joints).
#[derive(Clone, Debug)]
pub(crate) struct FullTree<S: Real> {
    pub(crate) q: Vec<S>,
    pub(crate) vectors: [Vec<S>; 3],
    pub(crate) tau: DVector<S>,
    pub(crate) qdd: DVector<S>,
    pub(crate) gravity_torque: DVector<S>,
    pub(crate) bias: DVector<S>,
    pub(crate) friction_torque: DVector<S>,
    pub(crate) mass_matrix: DMatrix<S>,
    pub(crate) coriolis: DMatrix<S>,
    pub(crate) jacobian: Matrix6xX<S>,
    pub(crate) com_jacobian: Matrix3xX<S>,
    /// The reduced M's factor L D Lᵀ (`coupled::factor`).
    pub(crate) chol: DMatrix<S>,
    /// The reduced M with the prescribed dofs' rows and columns made the identity
    /// ([`hybrid_dynamics`]).
    pub(crate) work: DMatrix<S>,
}

impl<S: Real> FullTree<S> {
    pub(crate) fn new(model: &Model) -> Self {
        let (nq, n) = (model.nq_full(), model.nv_full());
        let o = S::zero();
        Self {
            q: vec![o; nq],
            vectors: [vec![o; n], vec![o; n], vec![o; n]],
            tau: DVector::zeros(n),
            qdd: DVector::zeros(n),
            gravity_torque: DVector::zeros(n),
            bias: DVector::zeros(n),
            friction_torque: DVector::zeros(n),
            mass_matrix: DMatrix::zeros(0, 0),
            coriolis: DMatrix::zeros(0, 0),
            jacobian: Matrix6xX::zeros(n),
            com_jacobian: Matrix3xX::zeros(n),
            chol: DMatrix::zeros(0, 0),
            work: DMatrix::zeros(0, 0),
        }
    }

    /// Reserves the full tree's M and C and the reduced M's factor (nv × nv), as
    /// [`Data::reserve_all`] does the reduced results.
    pub(crate) fn reserve_all(&mut self, nv: usize) -> Result<(), AlgorithmError> {
        let n = self.tau.len();
        reserve_square(&mut self.mass_matrix, n, "the mass matrix of the full tree")?;
        reserve_square(&mut self.coriolis, n, "the Coriolis matrix of the full tree")?;
        reserve_square(&mut self.chol, nv, "the Cholesky factor of M")?;
        reserve_square(&mut self.work, nv, "the mass matrix of the free joints")
    }

    /// Exchanges the results with `data`'s (pointers only).
    pub(crate) fn swap(&mut self, data: &mut Data<S>) {
        use std::mem::swap;
        swap(&mut self.tau, &mut data.tau);
        swap(&mut self.qdd, &mut data.qdd);
        swap(&mut self.gravity_torque, &mut data.gravity_torque);
        swap(&mut self.bias, &mut data.bias);
        swap(&mut self.friction_torque, &mut data.friction_torque);
        swap(&mut self.mass_matrix, &mut data.mass_matrix);
        swap(&mut self.coriolis, &mut data.coriolis);
        swap(&mut self.jacobian, &mut data.jacobian);
        swap(&mut self.com_jacobian, &mut data.com_jacobian);
    }
}
