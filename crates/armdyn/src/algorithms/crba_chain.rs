//! A speed kernel of the CRBA: serial chains whose every placement but the root's is DH-shaped
//! (every real arm). The same sweep as [`super::crba::crba_tree`] (Featherstone Table 6.2), with
//! the composite inertia carried in registers, no parent look-ups, and columns i and i − 1
//! walking up together; the test below checks it against the plain path.

use crate::data::Data;
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::{Force, Inertia};

/// The CRBA for a serial chain whose every placement but the root's is DH-shaped (every
/// real arm): the same sweep with the composite inertia carried in registers and no parent
/// look-ups, specialised for chains of revolute joints only. Writes both triangles as it goes.
pub(crate) fn crba_dh_chain<S: Real>(model: &Model, data: &mut Data<S>, q: &[S]) {
    if model.revolute_only {
        crba_dh_chain_impl::<S, true>(model, data, q)
    } else {
        crba_dh_chain_impl::<S, false>(model, data, q)
    }
}

#[inline(always)]
fn crba_dh_chain_impl<S: Real, const REVOLUTE: bool>(model: &Model, data: &mut Data<S>, q: &[S]) {
    let n = model.nv_full();
    crate::joint::sin_cos_angles(&model.jm, q, &mut data.angle, &mut data.sin_q, &mut data.cos_q);
    let dhx = &mut data.dhx[..n];
    let (s, c) = (&data.sin_q[..n], &data.cos_q[..n]);
    for i in 1..n {
        dhx[i] = model.jm[i].dh_at(q[i], s[i], c[i]);
    }
    let dhx = &data.dhx[..n];
    let inertia = &model.inertia[..n];
    // S_k = [e_z; 0] known at compile time for all-revolute chains, else the model's per-joint choice
    let seed = |k: usize, ic: &Inertia<S>| {
        if REVOLUTE {
            ic.times_z_rotation()
        } else {
            model.jm[k].inertia_times_axis(ic)
        }
    };
    let project = |k: usize, f: &Force<S>| if REVOLUTE { f.n.z } else { model.jm[k].project(f) };
    let m = data.mass_matrix.as_mut_slice();
    // Columns i and i − 1 walk up together (two independent chains of the same transforms):
    // F = kX*_(k+1) F,  M_ki = S_kᵀ F.
    let mut ic = inertia[n - 1].lift::<S>();
    let mut i = n - 1;
    loop {
        // F_a = I^c_i S_i,  M_ii = S_iᵀ F_a + armature_i
        let mut fa = seed(i, &ic);
        m[i * n + i] = project(i, &fa) + S::from_f64(model.armature[i]);
        if i == 0 {
            break;
        }
        // I^c_(i−1) = I_(i−1) + (i−1)X*_i I^c_i iX_(i−1)
        let x = &dhx[i];
        ic = x.act_inertia_plus(&ic, &inertia[i - 1]);
        fa = x.act_force(&fa);
        let j = i - 1;
        let m_ji = project(j, &fa);
        m[i * n + j] = m_ji;
        m[j * n + i] = m_ji;
        let mut fb = seed(j, &ic);
        m[j * n + j] = project(j, &fb) + S::from_f64(model.armature[j]);
        for k in (0..j).rev() {
            let x = &dhx[k + 1];
            fa = x.act_force(&fa);
            fb = x.act_force(&fb);
            let (m_ki, m_kj) = (project(k, &fa), project(k, &fb));
            m[i * n + k] = m_ki;
            m[j * n + k] = m_kj;
            m[k * n + i] = m_ki;
            m[k * n + j] = m_kj;
        }
        if j == 0 {
            break;
        }
        ic = dhx[j].act_inertia_plus(&ic, &inertia[j - 1]);
        i = j - 1;
    }
}

#[cfg(test)]
mod tests {
    use crate::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
    use crate::Data;

    /// The kernel equals the textbook CRBA on DH chains: revolute only and with prismatic joints.
    #[test]
    fn chain_kernel_equals_the_textbook_crba() {
        let mut tried = 0;
        for seed in 0..40 {
            let aligned_axes = seed % 3 == 2;
            let opts = RandomModelOptions {
                prismatic: seed % 2 == 1,
                aligned_axes,
                ..RandomModelOptions::chain(7, seed)
            };
            let model = random_model(&opts).unwrap();
            if !model.dh_chain {
                continue;
            }
            tried += 1;
            let (q, ..) = random_state(&model, &mut SplitMix64::new(seed + 100));
            let (mut a, mut b) = (Data::new(&model), Data::new(&model));
            a.reserve_all().unwrap();
            b.reserve_all().unwrap();
            super::crba_dh_chain(&model, &mut a, &q);
            super::super::crba::crba_tree::<f64, super::super::topology::Tree>(&model, &mut b, &q);
            let err = (&a.mass_matrix - &b.mass_matrix).abs().max();
            assert!(err <= 1e-12 * (1.0 + b.mass_matrix.abs().max()), "seed {seed}: {err:e}");
        }
        assert!(tried >= 20, "only {tried} random chains were DH chains");
    }
}
