//! Analytical first-order derivatives of the dynamics: inverse dynamics ([`rnea`]), forward
//! dynamics ([`aba`]) and the gravity torque ([`gravity`]).
//!
//! Carpentier & Mansard, "Analytical Derivatives of Rigid Body Dynamics Algorithms", RSS 2018;
//! Pinocchio `computeRNEADerivatives`, `computeABADerivatives`,
//! `computeGeneralizedGravityDerivatives`. The chain rule is taken through the spatial algebra
//! in the world frame, where a change of q_k turns everything beyond joint k about the world
//! axis S_k (see [`rnea::rnea_derivatives`] for the equations).
//!
//! Every matrix is nv × nv, row i = output velocity index i, column k = input velocity index k,
//! model joint order. Derivatives with respect to q are in the tangent space, as Pinocchio's:
//! column k is `d/dε f(q ⊕ ε e_k)` at ε = 0 ([`crate::Model::integrate`]); on one-axis models that
//! is the derivative in the joint coordinates themselves (one angle per continuous joint).
//!
//! Joints of several dofs (spherical, free-flyer, planar) run through the same per-dof
//! equations with two differences, both because every dof of such a joint is attached to the
//! child body: a tangent motion of any of its dofs turns all of its axes (`∂S_j/∂q_k = S_k × S_j`
//! for k in j's joint, after j too, not only for strict ancestors), so the same-joint block takes
//! the "k ⪯ i" entries; and ψ_k, α_k take the joint parent's v_λ, a_λ, while ∂a/∂q̇_k takes
//! `χ_k = (v_λ + v) × S_k` (2 ψ_k for a one-axis joint) with the body's velocity v. Results are stored in a [`Derivatives`] workspace of their own (made
//! once with [`Derivatives::new`], beside the model's [`crate::Data`]), and the functions return
//! them by name ([`InverseDynamicsDerivatives`], [`ForwardDynamicsDerivatives`]).

pub mod aba;
mod coupled;
pub mod gravity;
pub mod rnea;

use crate::data::reserve_square;
use crate::error::AlgorithmError;
use crate::model::Model;
use crate::spatial::{Force, Inertia, Mat3, Motion, Vec3};
use nalgebra::DMatrix;

/// The derivatives of the inverse dynamics that [`rnea::rnea_derivatives`] (and
/// [`rnea::coriolis_derivatives`], of `C(q, q̇) q̇`) return: borrows of the [`Derivatives`]
/// workspace, nv × nv, row i = torque i, column k = coordinate k.
#[derive(Clone, Copy, Debug)]
pub struct InverseDynamicsDerivatives<'a> {
    /// ∂τ/∂q.
    pub dtau_dq: &'a DMatrix<f64>,
    /// ∂τ/∂q̇.
    pub dtau_dqd: &'a DMatrix<f64>,
}

/// The derivatives of the forward dynamics that [`aba::aba_derivatives`] returns: borrows of the
/// [`Derivatives`] workspace, nv × nv, row i = acceleration i, column k = coordinate k.
#[derive(Clone, Copy, Debug)]
pub struct ForwardDynamicsDerivatives<'a> {
    /// ∂q̈/∂q.
    pub dqdd_dq: &'a DMatrix<f64>,
    /// ∂q̈/∂q̇.
    pub dqdd_dqd: &'a DMatrix<f64>,
    /// ∂q̈/∂τ = M⁻¹, full and symmetric.
    pub minv: &'a DMatrix<f64>,
}

/// The results and the scratch of the derivative algorithms: a workspace of its own beside
/// [`crate::Data`] (as the regressor's is), so that a `Data` carries none of it. [`Derivatives::new`]
/// allocates the per-joint scratch; each nv × nv result is allocated by the first call that
/// computes it (an allocation that cannot be met is [`AlgorithmError::Memory`]), and no call
/// allocates after that. Matrices are nv × nv, row i = output joint i, column k = input joint k;
/// a result not computed yet is empty (0 × 0).
#[derive(Clone, Debug)]
pub struct Derivatives {
    /// ∂τ/∂q (rnea_derivatives; coriolis_derivatives: ∂(C q̇)/∂q).
    pub dtau_dq: DMatrix<f64>,
    /// ∂τ/∂q̇ (rnea_derivatives, + B with viscous friction;
    /// coriolis_derivatives: ∂(C q̇)/∂q̇).
    pub dtau_dqd: DMatrix<f64>,
    /// ∂q̈/∂q (aba_derivatives).
    pub dqdd_dq: DMatrix<f64>,
    /// ∂q̈/∂q̇ (aba_derivatives).
    pub dqdd_dqd: DMatrix<f64>,
    /// ∂q̈/∂τ = M⁻¹, full and symmetric (aba_derivatives).
    pub minv: DMatrix<f64>,
    /// ∂g/∂q (gravity_derivatives).
    pub dg_dq: DMatrix<f64>,
    // Per dof, world frame, about the world origin (see rnea.rs for the symbols).
    /// Body velocities v_i.
    pub(crate) v: Vec<Motion>,
    /// Body accelerations a_i (gravity as the base acceleration).
    pub(crate) a: Vec<Motion>,
    /// ψ_k = v_λ(k) × S_k (= Ṡ_k).
    pub(crate) psi: Vec<Motion>,
    /// α_k = a_λ(k) × S_k + v_λ(k) × ψ_k (= S̈_k).
    pub(crate) alpha: Vec<Motion>,
    /// χ_k = (v_λ(k) + v_k) × S_k, ∂a/∂q̇_k − S_k × v (multi-dof models only; 2 ψ_k for a
    /// one-axis joint).
    pub(crate) chi: Vec<Motion>,
    /// Body inertias I_i in the world.
    pub(crate) o_i: Vec<Inertia>,
    /// Composite inertias I^c_i.
    pub(crate) i_c: Vec<Inertia>,
    /// Composite inertia rates İ^c_i = Σ (v_j ×* I_j − I_j v_j ×) (mass part zero).
    pub(crate) di_c: Vec<Inertia>,
    /// Composite momenta H^c_i = Σ I_j v_j.
    pub(crate) h_c: Vec<Force>,
    /// Composite forces F_i = Σ f_j.
    pub(crate) f_c: Vec<Force>,
    /// U_i = I^c_i S_i.
    pub(crate) u: Vec<Force>,
    /// W_i = İ^c_i S_i − S_i ×* H^c_i.
    pub(crate) w: Vec<Force>,
    /// Γ_k = I^c_k α_k + İ^c_k ψ_k + ψ_k ×* H^c_k + S_k ×* F_k.
    pub(crate) gamma: Vec<Force>,
    /// Λ_k = 2 I^c_k ψ_k + İ^c_k S_k + S_k ×* H^c_k.
    pub(crate) lambda: Vec<Force>,
    /// 1 / L_kk of the factor `M = Lᵀ L` (the sparse forward-dynamics route).
    pub(crate) inv_diag: Vec<f64>,
    /// With coupled joints, the full tree's results (`coupled`), exchanged with the reduced ones
    /// above around each run.
    pub(crate) full: Option<Box<FullResults>>,
    /// The model's nv (reduced, with coupled joints).
    pub(crate) nv: usize,
}

/// The full tree's results of the derivatives of a coupled model (nv_full × nv_full), of which
/// the reduced ones are the projections `Gᵀ D G` ([`coupled`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct FullResults {
    dtau_dq: DMatrix<f64>,
    dtau_dqd: DMatrix<f64>,
    dg_dq: DMatrix<f64>,
}

impl Derivatives {
    /// Exchanges the inverse-dynamics and gravity results with the full tree's.
    pub(crate) fn swap_full(&mut self) {
        let full = self.full.get_or_insert_with(Default::default);
        std::mem::swap(&mut self.dtau_dq, &mut full.dtau_dq);
        std::mem::swap(&mut self.dtau_dqd, &mut full.dtau_dqd);
        std::mem::swap(&mut self.dg_dq, &mut full.dg_dq);
    }
}

impl Derivatives {
    /// Allocates the per-joint scratch for `model` (the nv × nv results follow on first use).
    pub fn new(model: &Model) -> Self {
        let n = model.nv_full();
        let m = || DMatrix::zeros(0, 0);
        Self {
            dtau_dq: m(),
            dtau_dqd: m(),
            dqdd_dq: m(),
            dqdd_dqd: m(),
            minv: m(),
            dg_dq: m(),
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            psi: vec![Motion::zero(); n],
            alpha: vec![Motion::zero(); n],
            chi: vec![Motion::zero(); n],
            o_i: vec![Inertia::zero(); n],
            i_c: vec![Inertia::zero(); n],
            di_c: vec![Inertia::zero(); n],
            h_c: vec![Force::zero(); n],
            f_c: vec![Force::zero(); n],
            u: vec![Force::zero(); n],
            w: vec![Force::zero(); n],
            gamma: vec![Force::zero(); n],
            lambda: vec![Force::zero(); n],
            inv_diag: vec![0.0; n],
            full: model.is_coupled().then(Default::default),
            nv: model.nv(),
        }
    }

    /// Reserves the results that the derivatives of the inverse dynamics write (∂τ/∂q, ∂τ/∂q̇).
    pub(crate) fn reserve_inverse(&mut self, nv: usize) -> Result<(), AlgorithmError> {
        reserve_square(&mut self.dtau_dq, nv, "∂τ/∂q")?;
        reserve_square(&mut self.dtau_dqd, nv, "∂τ/∂q̇")
    }

    /// Reserves the results of the derivatives of the forward dynamics (and of the inverse
    /// dynamics, which they pass through).
    pub(crate) fn reserve_forward(&mut self, nv: usize) -> Result<(), AlgorithmError> {
        self.reserve_inverse(nv)?;
        reserve_square(&mut self.dqdd_dq, nv, "∂q̈/∂q")?;
        reserve_square(&mut self.dqdd_dqd, nv, "∂q̈/∂q̇")?;
        reserve_square(&mut self.minv, nv, "M⁻¹")
    }

    /// Reserves every result now (the derivatives of the inverse and forward dynamics and of g),
    /// so that no call allocates afterwards, not even the first.
    ///
    /// # Errors
    /// [`AlgorithmError::Memory`] naming the result that the machine cannot hold.
    pub fn reserve_all(&mut self) -> Result<(), AlgorithmError> {
        let nv = self.v.len();
        if let Some(full) = self.full.as_deref_mut() {
            // a coupled model's: the full tree's results, then the reduced ones
            reserve_square(&mut full.dtau_dq, nv, "∂τ/∂q")?;
            reserve_square(&mut full.dtau_dqd, nv, "∂τ/∂q̇")?;
            reserve_square(&mut full.dg_dq, nv, "∂g/∂q")?;
            let nv = self.nv;
            self.reserve_forward(nv)?;
            return reserve_square(&mut self.dg_dq, nv, "∂g/∂q");
        }
        self.reserve_forward(nv)?;
        reserve_square(&mut self.dg_dq, nv, "∂g/∂q")
    }

    /// Fills every buffer with NaN (for tests that check no algorithm reads stale data).
    #[doc(hidden)]
    pub fn fill_nan(&mut self) {
        let nan = f64::NAN;
        let m = Motion::new(Vec3::repeat(nan), Vec3::repeat(nan));
        let f = Force::new(Vec3::repeat(nan), Vec3::repeat(nan));
        let inertia = Inertia { mass: nan, h: Vec3::repeat(nan), i_o: Mat3::repeat(nan) };
        for x in [
            &mut self.dtau_dq,
            &mut self.dtau_dqd,
            &mut self.dqdd_dq,
            &mut self.dqdd_dqd,
            &mut self.minv,
            &mut self.dg_dq,
        ] {
            x.fill(nan);
        }
        for x in [&mut self.v, &mut self.a, &mut self.psi, &mut self.alpha, &mut self.chi] {
            x.fill(m);
        }
        for x in [&mut self.o_i, &mut self.i_c, &mut self.di_c] {
            x.fill(inertia);
        }
        for x in [&mut self.h_c, &mut self.f_c, &mut self.u, &mut self.w, &mut self.gamma, &mut self.lambda] {
            x.fill(f);
        }
    }
}

/// `out = −a b` for square matrices of one size (nalgebra's `gemm` may allocate packing
/// buffers). Up to 8 × 8 the columns of `out` are accumulated in registers (one vector of 4 or 8
/// lanes: the matrices are copied into zero-padded 4 × 4 or 8 × 8 arrays first); larger sizes go
/// column by column. Each entry is the same sum in the same order either way (callgrind on the
/// double pendulum: 200 instructions a product padded to 4 × 4, 367 by the column loop).
pub(super) fn neg_product(a: &DMatrix<f64>, b: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let n = a.nrows();
    if n <= 4 {
        return padded_neg_product::<4>(a.as_slice(), b.as_slice(), out.as_mut_slice(), n);
    }
    if n <= 8 {
        return padded_neg_product::<8>(a.as_slice(), b.as_slice(), out.as_mut_slice(), n);
    }
    for j in 0..n {
        let col = &mut out.as_mut_slice()[j * n..(j + 1) * n];
        col.fill(0.0);
        for k in 0..n {
            let x = -b[(k, j)];
            let a_k = &a.as_slice()[k * n..(k + 1) * n];
            for (o, a) in col.iter_mut().zip(a_k) {
                *o += a * x;
            }
        }
    }
}

/// [`neg_product`] for n ≤ W, in zero-padded W × W arrays: column j of `out` is
/// `−Σ_k a_{:,k} b_kj`, summed in increasing k, in one W-lane accumulator.
fn padded_neg_product<const W: usize>(a: &[f64], b: &[f64], out: &mut [f64], n: usize) {
    let mut pa = [[0.0f64; W]; W];
    for (k, col) in pa.iter_mut().enumerate().take(n) {
        col[..n].copy_from_slice(&a[k * n..(k + 1) * n]);
    }
    for j in 0..n {
        let bj = &b[j * n..(j + 1) * n];
        let mut acc = [0.0f64; W];
        for (col, x) in pa.iter().zip(bj) {
            for (o, a) in acc.iter_mut().zip(col) {
                *o -= a * x;
            }
        }
        out[j * n..(j + 1) * n].copy_from_slice(&acc[..n]);
    }
}
