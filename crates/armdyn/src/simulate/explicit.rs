//! The explicit integrators: the Runge–Kutta family driven by a Butcher tableau, evaluated by
//! one stepper (explicit Euler, classic RK4 and Dormand–Prince 5(4) with error control), and
//! the symplectic Euler step, which is a partitioned method and has no tableau of its own.
//!
//! ```text
//! k_s = f(t + c_s h, y + h Σ_{j<s} a_sj k_j),   s = 1..S
//! y⁺ = y + (h / d) Σ_s b_s k_s                  (weights b_s / d over a common denominator d)
//! err = h Σ_s e_s k_s                            (embedded pair: e = b − b̂)
//! ```
//!
//! As RigidBodyDynamics.jl's `ButcherTableau` (`ode_integrators.jl`); the tableaux are Hairer,
//! Nørsett & Wanner, *Solving ODEs I*, Tables II.1.1 (RK4) and II.5.2 (DOPRI5). The weights are
//! kept as integers over a common denominator so that RK4 rounds exactly as the textbook
//! formula `y + h/6 (k1 + 2 k2 + 2 k3 + k4)`.
//!
//! The simulator steps RK4 by [`rk4_step`], the same step written out without the tableau's
//! loops (a speed kernel, tested bit for bit against the tableau step).

use std::ops::Range;

use nalgebra::DVector;

use super::guard::divergence_of_error;
use super::rhs::Rhs;
use crate::error::Result;
use crate::scalar::Real;

/// The coefficients of an explicit Runge–Kutta method (at most 7 stages).
#[derive(Debug)]
pub(super) struct ButcherTableau {
    /// Nodes c_s (c_1 = 0).
    pub c: &'static [f64],
    /// Row s: a_sj for j < s (the rest zero).
    pub a: &'static [[f64; 6]],
    /// Weight numerators b_s (for a method whose last stage is y⁺, FSAL, unused).
    pub b: &'static [f64],
    /// The common denominator of the weights.
    pub b_denominator: f64,
    /// Error weights e_s = b_s − b̂_s of an embedded pair (empty for fixed-step methods).
    pub e: &'static [f64],
}

impl ButcherTableau {
    /// The number of stages S.
    pub fn stages(&self) -> usize {
        self.c.len()
    }
}

/// Explicit Euler: `y⁺ = y + h f(t, y)`.
pub(super) const EULER: ButcherTableau =
    ButcherTableau { c: &[0.0], a: &[[0.0; 6]], b: &[1.0], b_denominator: 1.0, e: &[] };

/// The classic fourth-order Runge–Kutta method.
pub(super) const RK4: ButcherTableau = ButcherTableau {
    c: &[0.0, 0.5, 0.5, 1.0],
    a: &[
        [0.0; 6],
        [0.5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
    ],
    b: &[1.0, 2.0, 2.0, 1.0],
    b_denominator: 6.0,
    e: &[],
};

/// Dormand–Prince 5(4): seven stages, the seventh evaluated at y⁺ (first same as last).
pub(super) const DOPRI5: ButcherTableau = ButcherTableau {
    c: &[0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0],
    a: &[
        [0.0; 6],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
        [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
        [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
    ],
    b: &[35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0],
    b_denominator: 1.0,
    // fifth-order weights minus fourth-order weights: the local error estimate
    e: &[71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0],
};

/// The stage buffers of the explicit methods, allocated with the simulator.
pub(super) struct Stages {
    /// Stage derivatives k_1..k_7.
    k: [DVector<f64>; 7],
    /// The argument of the last stage evaluated (dopri5: the new state y⁺).
    y_stage: DVector<f64>,
}

impl Stages {
    /// Buffers for a state of `len` entries.
    pub(super) fn new(len: usize) -> Self {
        let zeros = || DVector::zeros(len);
        Self { k: [zeros(), zeros(), zeros(), zeros(), zeros(), zeros(), zeros()], y_stage: zeros() }
    }

    /// Makes `k_1` the rate at `y` with δ = 0 (on the manifold, after a step is committed:
    /// `δ̇ = q̇`; the velocity part of `k_1` does not depend on where δ is measured from).
    pub(super) fn rebase_first_stage(&mut self, nv: usize, y: &DVector<f64>) {
        self.k[0].as_mut_slice()[..nv].copy_from_slice(&y.as_slice()[nv..2 * nv]);
    }

    /// Stages `stages` (a range of 0..S) of `tableau` from (t, y) with step h into `k` (`k[0]`
    /// may be given, FSAL); the last stage's argument is left in `y_stage`; `step` names the
    /// step in errors. Allocates nothing.
    fn eval(
        &mut self,
        rhs: &mut Rhs<'_>,
        tableau: &ButcherTableau,
        stages: Range<usize>,
        (y, t, h, step): (&DVector<f64>, f64, f64, u64),
    ) -> Result<()> {
        for s in stages {
            // k_s = f(t + c_s h, y + h Σ_j a_sj k_j)
            let (done, rest) = self.k.split_at_mut(s);
            let arg = if s == 0 {
                y.as_slice()
            } else {
                let k: [&[f64]; 7] = std::array::from_fn(|j| done.get(j).map_or(&[][..], |v| v.as_slice()));
                stage_argument(tableau, s, y.as_slice(), &k[..s], h, self.y_stage.as_mut_slice());
                self.y_stage.as_slice()
            };
            rhs.eval(t + tableau.c[s] * h, arg, rest[0].as_mut_slice())
                .map_err(|e| divergence_of_error(e, step, t))?;
        }
        Ok(())
    }
}

/// One step of the fixed-step explicit method `tableau` from (t, y): `y += (h/d) Σ_s b_s k_s`.
pub(super) fn explicit_step(
    rhs: &mut Rhs<'_>,
    st: &mut Stages,
    tableau: &ButcherTableau,
    y: &mut DVector<f64>,
    (t, h, step): (f64, f64, u64),
) -> Result<()> {
    st.eval(rhs, tableau, 0..tableau.stages(), (y, t, h, step))?;
    let k: [&[f64]; 7] = std::array::from_fn(|s| st.k[s].as_slice());
    update(tableau, y.as_mut_slice(), &k[..tableau.stages()], h);
    Ok(())
}

/// One classic RK4 step written out, the [`RK4`] tableau's [`explicit_step`] without the
/// tableau's loops (the same operations in the same order, so bit for bit the same step;
/// tested):
///
/// ```text
/// k1 = f(t, y),  k2 = f(t + h/2, y + (h/2) k1),  k3 = f(t + h/2, y + (h/2) k2),
/// k4 = f(t + h, y + h k3),   y += (h/6) (k1 + 2 k2 + 2 k3 + k4)
/// ```
pub(super) fn rk4_step(
    rhs: &mut Rhs<'_>,
    st: &mut Stages,
    y: &mut DVector<f64>,
    (t, h, step): (f64, f64, u64),
) -> Result<()> {
    let len = y.len();
    let [k1, k2, k3, k4, ..] = &mut st.k;
    let (k1, k2, k3, k4) = (k1.as_mut_slice(), k2.as_mut_slice(), k3.as_mut_slice(), k4.as_mut_slice());
    let (y, arg) = (&mut y.as_mut_slice()[..len], &mut st.y_stage.as_mut_slice()[..len]);
    let at = |e| divergence_of_error(e, step, t);
    // y_s = y + c k (the rounding of `stage_argument`)
    let stage = |arg: &mut [f64], y: &[f64], c: f64, k: &[f64]| {
        for ((a, yi), ki) in arg.iter_mut().zip(y).zip(&k[..len]) {
            *a = c * *ki + *yi;
        }
    };
    rhs.eval(t, y, k1).map_err(at)?;
    stage(arg, y, h * 0.5, k1);
    rhs.eval(t + 0.5 * h, arg, k2).map_err(at)?;
    stage(arg, y, h * 0.5, k2);
    rhs.eval(t + 0.5 * h, arg, k3).map_err(at)?;
    stage(arg, y, h * 1.0, k3);
    rhs.eval(t + h, arg, k4).map_err(at)?;
    update(&RK4, y, &[k1, k2, k3, k4], h);
    Ok(())
}

/// The stage argument `y_s = y + h Σ_{j<s} a_sj k_j` of stage s (the rounding of the f64 path:
/// each term `(h a_sj) k_j` added in turn), for any number type.
#[inline]
pub(super) fn stage_argument<S: Real>(
    tableau: &ButcherTableau,
    s: usize,
    y: &[S],
    k: &[&[S]],
    h: f64,
    out: &mut [S],
) {
    let mut first = true;
    for (j, a) in tableau.a[s].iter().enumerate().take(s) {
        if *a != 0.0 {
            let c = S::from_f64(h * a);
            let (out, kj) = (&mut out[..y.len()], &k[j][..y.len()]);
            if first {
                // the copy of y fused with the first term: the same rounding
                for ((o, yi), kji) in out.iter_mut().zip(y).zip(kj) {
                    *o = c * *kji + *yi;
                }
                first = false;
            } else {
                for (o, kji) in out.iter_mut().zip(kj) {
                    *o = c * *kji + *o;
                }
            }
        }
    }
    if first {
        out.copy_from_slice(y);
    }
}

/// The update `y += (h/d) Σ_s b_s k_s` of a fixed-step method, for any number type: for each
/// entry `y_i += (h/d) (b_1 k_1i + b_2 k_2i + …)`, summed in stage order.
///
/// (Entries go eight at a time through a sum on the stack, stage by stage, so that the loops
/// over entries vectorise; the arithmetic of each entry is the same.)
///
/// (Four stages, as RK4, take one loop over the entries with the same arithmetic.)
#[inline]
pub(super) fn update<S: Real>(tableau: &ButcherTableau, y: &mut [S], k: &[&[S]], h: f64) {
    const CHUNK: usize = 8;
    let scale = S::from_f64(h / tableau.b_denominator);
    let b = tableau.b;
    if let [k0, k1, k2, k3] = k {
        let n = y.len();
        let (k0, k1, k2, k3) = (&k0[..n], &k1[..n], &k2[..n], &k3[..n]);
        let [b0, b1, b2, b3] = [b[0], b[1], b[2], b[3]].map(S::from_f64);
        for i in 0..n {
            let sum = b0 * k0[i] + b1 * k1[i] + b2 * k2[i] + b3 * k3[i];
            y[i] += scale * sum;
        }
        return;
    }
    for (c, yc) in y.chunks_mut(CHUNK).enumerate() {
        let range = c * CHUNK..c * CHUNK + yc.len();
        let mut sum = [S::zero(); CHUNK];
        let b0 = S::from_f64(b[0]);
        for (acc, k0) in sum.iter_mut().zip(&k[0][range.clone()]) {
            *acc = b0 * *k0;
        }
        for (bs, ks) in b.iter().zip(k.iter()).skip(1) {
            let bs = S::from_f64(*bs);
            for (acc, ksi) in sum.iter_mut().zip(&ks[range.clone()]) {
                *acc += bs * *ksi;
            }
        }
        for (yi, acc) in yc.iter_mut().zip(&sum) {
            *yi += scale * *acc;
        }
    }
}

/// One semi-implicit (symplectic) Euler step from (t, y):
/// `q̇ᵗ⁺¹ = q̇ᵗ + h q̈ᵗ;  qᵗ⁺¹ = qᵗ + h q̇ᵗ⁺¹;  W += h Pᵗ`.
pub(super) fn semi_implicit_euler_step(
    rhs: &mut Rhs<'_>,
    st: &mut Stages,
    y: &mut DVector<f64>,
    (t, h, step): (f64, f64, u64),
) -> Result<()> {
    let n = rhs.model.nv();
    let k1 = &mut st.k[0];
    rhs.eval(t, y.as_slice(), k1.as_mut_slice()).map_err(|e| divergence_of_error(e, step, t))?;
    let y = y.as_mut_slice();
    for j in 0..n {
        y[n + j] += h * k1[n + j];
        y[j] += h * y[n + j];
    }
    y[2 * n] += h * k1[2 * n];
    y[2 * n + 1] += h * k1[2 * n + 1];
    Ok(())
}

/// Dormand–Prince 5(4) with its embedded error estimate, one attempt at a time; the step-size
/// control is the simulator's.
pub(super) mod dopri5 {
    use super::*;

    /// `k_1 = f(t, y)` (needed only when the last accepted step's `k_7` is not it: at the
    /// start and after a joint-limit stop).
    pub(crate) fn first_stage(
        rhs: &mut Rhs<'_>,
        st: &mut Stages,
        y: &DVector<f64>,
        (t, step): (f64, u64),
    ) -> Result<()> {
        st.eval(rhs, &DOPRI5, 0..1, (y, t, 0.0, step))
    }

    /// Stages 2..7 of a step h from (t, y) (stage 7's argument, in the stage buffers, is y⁺)
    /// and the scaled error norm `‖e‖ = √(mean (e_i / (atol + rtol max(|y_i|, |y⁺_i|)))²)`
    /// over q and q̇ (`nq` = 2 nv entries), with `e = h Σ_j e_j k_j`.
    pub(crate) fn attempt(
        rhs: &mut Rhs<'_>,
        st: &mut Stages,
        y: &DVector<f64>,
        (t, h, step): (f64, f64, u64),
        (atol, rtol): (f64, f64),
    ) -> Result<f64> {
        let tableau = &DOPRI5;
        st.eval(rhs, tableau, 1..tableau.stages(), (y, t, h, step))?;
        let nq = 2 * rhs.model.nv();
        let mut sum = 0.0;
        for i in 0..nq {
            let e: f64 = h * (0..7).map(|j| tableau.e[j] * st.k[j][i]).sum::<f64>();
            let scale = atol + rtol * y[i].abs().max(st.y_stage[i].abs());
            sum += (e / scale).powi(2);
        }
        Ok((sum / nq as f64).sqrt())
    }

    /// Takes the attempted step: `y = y⁺`, and `k_7` becomes the next step's `k_1` (FSAL).
    pub(crate) fn accept(st: &mut Stages, y: &mut DVector<f64>) {
        y.copy_from(&st.y_stage);
        st.k.swap(0, 6);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Σ_j a_sj = c_s, Σ b_s / d = 1, and for the embedded pair Σ e_s = 0.
    #[test]
    fn tableaux_are_consistent() {
        for tab in [&EULER, &RK4, &DOPRI5] {
            assert_eq!(tab.a.len(), tab.stages());
            for s in 0..tab.stages() {
                let row: f64 = tab.a[s].iter().take(s).sum();
                assert!((row - tab.c[s]).abs() < 1e-15, "{tab:?} row {s}");
                assert!(tab.a[s].iter().skip(s).all(|&a| a == 0.0), "explicit: {tab:?} row {s}");
            }
            let weights: f64 = tab.b.iter().sum::<f64>() / tab.b_denominator;
            let fsal = tab.e.len() == tab.stages();
            assert!(fsal || (weights - 1.0).abs() < 1e-15, "{tab:?}");
        }
        assert!(DOPRI5.e.iter().sum::<f64>().abs() < 1e-15);
        // FSAL: the last row of A is the fifth-order weights
        assert!(DOPRI5.a[6].iter().zip(DOPRI5.b).all(|(a, b)| a == b));
        assert!((DOPRI5.b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }

    /// The fused loops of `stage_argument` (the copy of y with the first term) and `update` (four
    /// stages in one loop) round as the plain formulas, entry by entry, bit for bit.
    #[test]
    fn stage_argument_and_update_round_as_the_plain_formulas() {
        let mut rng = crate::testing::SplitMix64::new(7);
        let mut v = |len: usize| (0..len).map(|_| 10.0 * rng.next_f64() - 5.0).collect::<Vec<f64>>();
        for len in [1, 3, 16, 17, 33] {
            for (tableau, h) in [(&EULER, 1e-3), (&RK4, 1e-3), (&DOPRI5, 0.37)] {
                let y = v(len);
                let k: Vec<Vec<f64>> = (0..tableau.stages()).map(|_| v(len)).collect();
                let k: Vec<&[f64]> = k.iter().map(|k| k.as_slice()).collect();
                for s in 0..tableau.stages() {
                    let mut out = vec![f64::NAN; len];
                    stage_argument(tableau, s, &y, &k[..s], h, &mut out);
                    let mut plain = y.clone();
                    for (j, a) in tableau.a[s].iter().enumerate().take(s).filter(|(_, a)| **a != 0.0) {
                        for i in 0..len {
                            plain[i] += (h * a) * k[j][i];
                        }
                    }
                    assert_eq!(out, plain, "stage {s} of {tableau:?}, {len} entries");
                }
                if tableau.e.is_empty() {
                    let mut y_new = y.clone();
                    update(tableau, &mut y_new, &k, h);
                    for i in 0..len {
                        let mut sum = tableau.b[0] * k[0][i];
                        for s in 1..tableau.stages() {
                            sum += tableau.b[s] * k[s][i];
                        }
                        let plain = y[i] + h / tableau.b_denominator * sum;
                        assert_eq!(y_new[i].to_bits(), plain.to_bits(), "entry {i} of {tableau:?}");
                    }
                }
            }
        }
    }

    /// `rk4_step` is the RK4 tableau's `explicit_step` bit for bit: 300 steps of the Panda
    /// from rest on its lower limits (the joints the limits push held, friction) and of a
    /// random tree under a constant torque.
    #[test]
    fn rk4_step_is_the_tableau_step() {
        use super::super::impacts::RestingWork;
        use super::super::input::Input;
        use crate::model::Friction;
        use crate::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
        let panda = crate::load_model("panda").unwrap();
        let tree = random_model(&RandomModelOptions::everything(9, 4)).unwrap();
        for (model, input) in [(&panda, Input::Zero), (&tree, Input::Constant(vec![0.5; 9]))] {
            let n = model.nv();
            let (mut q, mut qd, _, _) = random_state(model, &mut SplitMix64::new(5));
            if model.name == panda.name {
                // still on the lower limits: the joints whose limit pushes are held
                for (k, j) in model.joints().iter().enumerate() {
                    (q[k], qd[k]) = (j.limits.lower.unwrap(), 0.0);
                }
            }
            let rhs = || {
                let resting = Some(RestingWork::new(model));
                Rhs::new(model, input.clone(), Friction::Full, None, resting)
            };
            let (mut a, mut b) = (rhs(), rhs());
            let (mut st_a, mut st_b) = (Stages::new(2 * n + 2), Stages::new(2 * n + 2));
            let mut y = DVector::zeros(2 * n + 2);
            y.as_mut_slice()[..n].copy_from_slice(&q);
            y.as_mut_slice()[n..2 * n].copy_from_slice(&qd);
            let (mut ya, mut yb) = (y.clone(), y);
            for step in 1..=300u64 {
                let at = ((step - 1) as f64 * 1e-3, 1e-3, step);
                rk4_step(&mut a, &mut st_a, &mut ya, at).unwrap();
                explicit_step(&mut b, &mut st_b, &RK4, &mut yb, at).unwrap();
                let same = ya.iter().zip(yb.iter()).all(|(x, y)| x.to_bits() == y.to_bits());
                assert!(same, "{}: step {step}: {ya} vs {yb}", model.name);
            }
            assert_eq!(a.evaluations, 1200);
            if model.name == panda.name {
                assert!(a.held_evaluations > 100, "{} held", a.held_evaluations);
            }
        }
    }

    /// The order conditions up to order 4 for RK4: Σ b c = 1/2, Σ b c² = 1/3, Σ b a c = 1/6, …
    #[test]
    fn rk4_meets_the_order_conditions() {
        let (c, b) = (RK4.c, RK4.b.iter().map(|b| b / RK4.b_denominator).collect::<Vec<_>>());
        let a = |s: usize, j: usize| RK4.a[s].get(j).copied().unwrap_or(0.0);
        let ac = |s: usize| (0..4).map(|j| a(s, j) * c[j]).sum::<f64>();
        let close = |x: f64, y: f64| (x - y).abs() < 1e-15;
        assert!(close((0..4).map(|s| b[s] * c[s]).sum(), 0.5));
        assert!(close((0..4).map(|s| b[s] * c[s] * c[s]).sum(), 1.0 / 3.0));
        assert!(close((0..4).map(|s| b[s] * ac(s)).sum(), 1.0 / 6.0));
        assert!(close((0..4).map(|s| b[s] * c[s].powi(3)).sum(), 0.25));
        assert!(close((0..4).map(|s| b[s] * c[s] * ac(s)).sum(), 1.0 / 8.0));
        assert!(close(
            (0..4).map(|s| b[s] * (0..4).map(|j| a(s, j) * c[j] * c[j]).sum::<f64>()).sum(),
            1.0 / 12.0
        ));
        assert!(close((0..4).map(|s| b[s] * (0..4).map(|j| a(s, j) * ac(j)).sum::<f64>()).sum(), 1.0 / 24.0));
    }
}
