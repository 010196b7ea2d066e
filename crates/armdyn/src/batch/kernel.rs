//! Batches of states evaluated L states at a time in SIMD lanes ([`Lanes`]), on all cores.
//!
//! A [`Kernel`] is one per-state computation (the mass matrix, inverse or forward dynamics, the
//! gravity torque, ...), written once over [`Real`]: [`fill`] and [`par_fill`] evaluate it on N
//! states given as row-major arrays, `N × nq` for the configuration q and `N × nv` for q̇, q̈, τ
//! (nq = nv on a model of one-axis joints; a free-flyer's q has 7 entries for its 6 dofs),
//!
//! ```text
//! states 0..N  →  groups of L = LANES states (WIDE_LANES for a Kernel::WIDE kernel: RNEA, ABA)
//!                 +  a remainder of N mod L states
//! group g:   x_lanes[j] = [x_{gL}[j], …, x_{gL+L−1}[j]]    (transpose in: one lane per state)
//!            (for q, j = 0..nq: a quaternion's four numbers are four lanes-wide values, and
//!             X_J(q) is computed in lanes as in f64, see `topology::Multi`)
//!            kernel.eval::<Lanes<L>>(model, data_lanes, x_lanes) → y_lanes
//!            y_{gL+l}[k] = y_lanes[k].lane(l)               (transpose out)
//! remainder: kernel.eval::<f64> state by state
//! ```
//! with the groups spread over the rayon pool ([`par_fill`]) or taken in order on the calling
//! thread ([`fill`]). A lane evaluates its state by the same IEEE operations as the f64 path, so
//! every row holds the bits [`Path::Scalar`] gives (tested on random chains, trees and the real
//! arms in `tests/lanes.rs`).
//!
//! Errors stay per state: when a group fails (a non-finite input, a singular articulated
//! inertia in any lane), its states are evaluated again one by one on the f64 path, so the good
//! states of the group are still filled and the error is the f64 path's, naming the joint; the
//! functions return the lowest failing state with its error, after computing every row. A
//! result that is not finite (finite inputs too large for double precision) is the error
//! [`Error::Overflow`] of its state, naming the quantity ([`Kernel::check`], on the rows while
//! they are in cache).
//!
//! Each worker allocates its workspaces (the transposed inputs and outputs) once and takes a
//! `Data<Lanes<L>>` and a `Data<f64>` when it first needs them, from the spares that earlier
//! calls left on its thread (keyed by their sizes) or new; evaluating a group allocates nothing.
//! A model with coupled joints takes and gives the reduced coordinates (q of nq, the others of
//! nv entries, results nv wide), in lanes as in f64: every kernel's algorithm runs on the full
//! tree through `algorithms::coupled::run`.

use std::any::Any;
use std::cell::RefCell;
use std::marker::PhantomData;

use rayon::prelude::*;

use super::kernel_impl::impl_kernel;
use super::pack::{pack, unpack};
use crate::algorithms::aba::aba;
use crate::algorithms::crba::crba;
use crate::algorithms::energy::kinetic_energy;
use crate::algorithms::gravity::{gravity, potential_energy};
use crate::algorithms::rnea::{bias, rnea};
use crate::algorithms::{all_terms::all_terms, coriolis::coriolis};
use crate::data::Data;
use crate::error::{check_finite, AlgorithmError, Error, Result};
use crate::model::Friction;
use crate::model::Model;
use crate::scalar::{Lanes, Real, LANES, WIDE_LANES};

/// A per-state computation, generic over the number type, that the batch functions evaluate.
///
/// `eval` reads `INPUTS` (at most [`MAX_INPUTS`]) vectors (in the order of
/// [`Kernel::input_names`]; their lengths [`Kernel::input_len`]: nq for the configuration `q`,
/// nv for the others) and writes [`Kernel::width`] numbers (matrices row-major). It must check
/// its inputs through the library (lengths, finiteness, unit quaternions) and must not depend
/// on what an earlier call left in `data`.
pub trait Kernel: Sync {
    /// How many vectors one state has (1 for `q`, 2 for `q, qd`, 3 for `q, qd, qdd`).
    const INPUTS: usize;
    /// Whether [`fill`] and [`par_fill`] evaluate this kernel in groups of [`WIDE_LANES`]
    /// states rather than [`LANES`] (the same on AVX-512 builds; 8 instead of 4 on AVX2): set
    /// by the kernels whose lane form pays for the wider group (inverse and forward dynamics).
    const WIDE: bool = false;
    /// The inputs' names, in order (for messages).
    fn input_names(&self) -> &'static [&'static str];
    /// How many numbers one state's result has.
    fn width(&self, model: &Model) -> usize;
    /// How many numbers input `a` has per state: nq for an input named `q` (a configuration:
    /// unit quaternions for spherical joints and free-flyers), nv for every other (q̇, q̈, τ).
    #[inline]
    fn input_len(&self, model: &Model, a: usize) -> usize {
        if self.input_names()[a] == "q" {
            model.nq()
        } else {
            model.nv()
        }
    }
    /// Evaluates one state (f64, duals) or L states ([`Lanes<L>`]): its [`Kernel::width`]
    /// numbers are either left in `data` by the algorithm (M, τ, q̈, …: returned as
    /// `Some(slice of data)`, `out` untouched, so nothing is copied on the way to the transpose
    /// out of lanes) or written into `out` (`width` long) where they had to be rearranged
    /// (`None`).
    ///
    /// # Errors
    /// The library's errors for these inputs.
    fn eval<'d, S: Real>(
        &self,
        model: &Model,
        data: &'d mut Data<S>,
        x: &[&[S]],
        out: &mut [S],
    ) -> Result<Option<&'d [S]>>;

    /// The quantity's name in messages (`M`, `tau`, `qdd`, ...); `the result` unless a kernel
    /// names it (every kernel of the library does).
    fn quantity(&self) -> &'static str {
        "the result"
    }

    /// Checks one state's result (its [`Kernel::width`] numbers): [`Error::Overflow`] naming the
    /// quantity when an entry is not finite (the inputs were finite, so they were too large for
    /// double precision). [`fill`] and [`par_fill`] check every state's result so.
    ///
    /// # Errors
    /// [`Error::Overflow`].
    #[inline]
    fn check(&self, model: &Model, row: &[f64]) -> Result<()> {
        let _ = model;
        check_finite(self.quantity(), row)
    }

    /// [`Kernel::eval_into`] on one state in f64, then [`Kernel::check`]: the single-state
    /// twin of a batch row, with the same error for a result that is not finite.
    ///
    /// # Errors
    /// As [`Kernel::eval`], and [`Error::Overflow`].
    #[inline]
    fn eval_checked(&self, model: &Model, data: &mut Data, x: &[&[f64]], out: &mut [f64]) -> Result<()> {
        self.eval_into(model, data, x, out)?;
        self.check(model, out)
    }

    /// [`Kernel::eval`] with the result always in `out` (copied from `data` where the
    /// algorithm left it there).
    ///
    /// # Errors
    /// As [`Kernel::eval`].
    #[inline]
    fn eval_into<S: Real>(&self, model: &Model, data: &mut Data<S>, x: &[&[S]], out: &mut [S]) -> Result<()> {
        if let Some(y) = self.eval(model, data, x, out)? {
            out.copy_from_slice(y);
        }
        Ok(())
    }
}

/// Which number type a batch is evaluated in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Path {
    /// f64, one state at a time: the reference.
    Scalar,
    /// [`LANES`] states per [`Lanes`] operation ([`WIDE_LANES`] for a [`Kernel::WIDE`] kernel),
    /// the remainder on the f64 path.
    Lanes,
}

/// The kernels, one row each: the type (with its setting, if any), its inputs, the width of one
/// state's result, and the call: `Some(slice)` where the algorithm leaves the result in `data`
/// (row-major already), `None` where the call writes it into `out`.
macro_rules! kernels {
    ($(
        $(#[$doc:meta])*
        $name:ident $(($setting:ty))? [$($input:literal),+] width($wm:ident) $width:expr, quantity $quantity:literal $(, $wide:ident)?;
        |$k:ident, $model:ident, $data:ident, $x:ident, $out:ident| $eval:expr;
        $(@check |$cm:ident, $crow:ident| $check:expr;)?
    )*) => {$(
        $(#[$doc])*
        #[derive(Clone, Copy, Debug)]
        pub struct $name $((pub $setting))?;

        impl_kernel!(
            $name, inputs [$($input),+], width |$wm| $width, quantity $quantity,
            $(wide $wide,)? $(check |$cm, $crow| $check,)?
            |$k, $model, $data, $x, $out| $eval
        );
    )*};
}

kernels! {
    /// The joint-space inertia matrix M(q) by [`crba`]: input `q`, output nv × nv (M is
    /// symmetric: its column-major storage is its row-major form).
    MassMatrix ["q"] width(m) m.nv() * m.nv(), quantity "M";
    |k, model, data, x, out| Ok(Some(crba(model, data, x[0])?.as_slice()));

    /// `τ = M q̈ + C q̇ + g + τ_f(q̇)` by [`rnea`] with the friction it holds: inputs `q, qd,
    /// qdd`, output nv.
    InverseDynamics(Friction) ["q", "qd", "qdd"] width(m) m.nv(), quantity "tau", WIDE;
    |k, model, data, x, out| Ok(Some(rnea(model, data, x[0], x[1], x[2], k.0)?.as_slice()));

    /// `q̈ = M⁻¹ (τ − C q̇ − g − τ_f(q̇))` by [`aba`] with the friction it holds: inputs `q, qd,
    /// tau`, output nv.
    ForwardDynamics(Friction) ["q", "qd", "tau"] width(m) m.nv(), quantity "qdd", WIDE;
    |k, model, data, x, out| Ok(Some(aba(model, data, x[0], x[1], x[2], k.0)?.as_slice()));

    /// The gravity torque g(q) ([`gravity`]): input `q`, output nv.
    GravityTorque ["q"] width(m) m.nv(), quantity "g";
    |k, model, data, x, out| Ok(Some(gravity(model, data, x[0])?.as_slice()));

    /// The bias `C(q, q̇) q̇ + g(q)` ([`bias`]): inputs `q, qd`, output nv.
    Bias ["q", "qd"] width(m) m.nv(), quantity "bias";
    |k, model, data, x, out| Ok(Some(bias(model, data, x[0], x[1])?.as_slice()));

    /// The Coriolis matrix C(q, q̇) ([`coriolis`]): inputs `q, qd`, output nv × nv row-major.
    Coriolis ["q", "qd"] width(m) m.nv() * m.nv(), quantity "C";
    |k, model, data, x, out| {
        row_major(out, coriolis(model, data, x[0], x[1])?);
        Ok(None)
    };

    /// The kinetic energy ½ q̇ᵀ M q̇ ([`kinetic_energy`]): inputs `q, qd`, output 1.
    KineticEnergy ["q", "qd"] width(m) 1, quantity "kinetic_energy";
    |k, model, data, x, out| {
        out[0] = kinetic_energy(model, data, x[0], x[1])?;
        Ok(None)
    };

    /// The potential energy `−Σ m_i gᵀ c_i` ([`potential_energy`]): input `q`, output 1.
    PotentialEnergy ["q"] width(m) 1, quantity "potential_energy";
    |k, model, data, x, out| {
        out[0] = potential_energy(model, data, x[0])?;
        Ok(None)
    };

    /// Every term at once by [`all_terms`]: inputs `q, qd`; output M (nv², symmetric), C (nv²,
    /// row-major), g, bias (nv each), T, P, in that order ([`AllTerms::split`] names them).
    AllTerms ["q", "qd"] width(m) 2 * m.nv() * m.nv() + 2 * m.nv() + 2, quantity "M";
    |k, model, data, x, out| {
        all_terms(model, data, x[0], x[1])?;
        let n = model.nv();
        let (m, rest) = out.split_at_mut(n * n);
        let (c, rest) = rest.split_at_mut(n * n);
        let (g, rest) = rest.split_at_mut(n);
        let (b, e) = rest.split_at_mut(n);
        m.copy_from_slice(data.mass_matrix.as_slice());
        row_major(c, &data.coriolis);
        g.copy_from_slice(data.gravity_torque.as_slice());
        b.copy_from_slice(data.bias.as_slice());
        (e[0], e[1]) = (data.kinetic_energy, data.potential_energy);
        Ok(None)
    };
    @check |model, row| {
        let t = AllTerms::split(row, model.nv());
        check_finite("M", t.mass_matrix)?;
        check_finite("C", t.coriolis)?;
        check_finite("g", t.gravity_torque)?;
        check_finite("bias", t.bias)?;
        check_finite("kinetic_energy", &[t.kinetic_energy])?;
        check_finite("potential_energy", &[t.potential_energy])
    };
}

/// One state's [`AllTerms`] result, by name (M and C as written: M symmetric, C row-major).
#[derive(Clone, Copy, Debug)]
pub struct AllTermsRow<'a> {
    /// M (nv²).
    pub mass_matrix: &'a [f64],
    /// C, row-major (nv²).
    pub coriolis: &'a [f64],
    /// g (nv).
    pub gravity_torque: &'a [f64],
    /// C q̇ + g (nv).
    pub bias: &'a [f64],
    /// T.
    pub kinetic_energy: f64,
    /// P.
    pub potential_energy: f64,
}

impl AllTerms {
    /// One state's [`AllTerms`] result (a row of `2 nv² + 2 nv + 2` numbers) by name.
    pub fn split(row: &[f64], nv: usize) -> AllTermsRow<'_> {
        let (m, rest) = row.split_at(nv * nv);
        let (c, rest) = rest.split_at(nv * nv);
        let (g, rest) = rest.split_at(nv);
        let (b, e) = rest.split_at(nv);
        AllTermsRow {
            mass_matrix: m,
            coriolis: c,
            gravity_torque: g,
            bias: b,
            kinetic_energy: e[0],
            potential_energy: e[1],
        }
    }
}

fn row_major<S: Real>(out: &mut [S], m: &nalgebra::DMatrix<S>) {
    let n = m.nrows();
    for i in 0..n {
        for j in 0..m.ncols() {
            out[i * n + j] = m[(i, j)];
        }
    }
}

/// One worker's workspaces: allocated once, reused for every group it takes. The two `Data`
/// are taken on first use, from the thread's spares when it has one ([`SPARE`]), and given
/// back when the worker is done: a fresh `Data` costs a few µs, which showed as 10–20 ns per
/// state on batches of a few hundred states.
struct Workspace<K: Kernel, const L: usize> {
    scalar: Option<Data>,
    lanes: Option<Data<Lanes<L>>>,
    /// The group's inputs, transposed: `x[a][j]` holds entry j of input a of the L states.
    x: Vec<Vec<Lanes<L>>>,
    /// The result of a group, where the kernel rearranges it ([`Kernel::eval`]'s `out`).
    y: Vec<Lanes<L>>,
    kernel: PhantomData<K>,
}

thread_local! {
    /// `Data` workspaces of finished batch calls on this thread, `(sizes, Data<S>)`, taken again
    /// by the next call for a model of the same sizes (a `Data` depends on them only, and no
    /// kernel reads what an earlier call left in it): a batch of a few hundred states no longer
    /// pays for a fresh `Data` (about 4 µs for the Panda in lanes) on every call.
    static SPARE: RefCell<Vec<(Sizes, Box<dyn Any>)>> = const { RefCell::new(Vec::new()) };
}

/// What a `Data`'s buffers are sized by: nv (the reduced results), the full tree's nv (the
/// per-dof buffers) and, with coupled joints, the full tree's nq (`Data::full`).
type Sizes = (usize, usize, Option<usize>);

/// The most workspaces [`SPARE`] keeps per thread.
const MAX_SPARE: usize = 4;

/// A spare `T` (a `Data<S>`) of `model`'s sizes, or a new one.
fn take_data<S: Real + 'static>(model: &Model) -> Data<S> {
    let sizes = (model.nv(), model.nv_full(), model.is_coupled().then(|| model.nq_full()));
    let spare = SPARE.with_borrow_mut(|v| {
        let k = v.iter().position(|(n, d)| *n == sizes && d.is::<Data<S>>())?;
        v.swap_remove(k).1.downcast::<Data<S>>().ok()
    });
    spare.map_or_else(|| Data::with_scalar(model), |d| *d)
}

/// Keeps `data` for the next batch call on this thread.
fn give_data<S: Real + 'static>(data: Data<S>) {
    let sizes = (data.tau.len(), data.o_m_i.len(), data.full.as_ref().map(|f| f.q.len()));
    SPARE.with_borrow_mut(|v| {
        if v.len() >= MAX_SPARE {
            v.remove(0);
        }
        v.push((sizes, Box::new(data)));
    });
}

impl<K: Kernel, const L: usize> Drop for Workspace<K, L> {
    fn drop(&mut self) {
        if let Some(d) = self.scalar.take() {
            give_data(d);
        }
        if let Some(d) = self.lanes.take() {
            give_data(d);
        }
    }
}

impl<K: Kernel, const L: usize> Workspace<K, L> {
    fn new(s: &Shape) -> Self {
        Self {
            scalar: None,
            lanes: None,
            x: s.lens[..K::INPUTS.min(MAX_INPUTS)].iter().map(|&len| vec![Lanes::default(); len]).collect(),
            y: vec![Lanes::default(); s.width],
            kernel: PhantomData,
        }
    }
}

/// The most inputs a [`Kernel`] may have.
pub const MAX_INPUTS: usize = 4;

/// The checked shape of a batch: N states, input a of `lens[a]` numbers per state (nq or nv),
/// results of `width`.
struct Shape {
    n: usize,
    lens: [usize; MAX_INPUTS],
    width: usize,
}

fn shape<K: Kernel>(model: &Model, kernel: &K, inputs: &[&[f64]], out: &[f64]) -> Result<Shape> {
    let width = kernel.width(model);
    let names = kernel.input_names();
    if inputs.len() != K::INPUTS || K::INPUTS > MAX_INPUTS {
        let (expected, got) = (K::INPUTS.min(MAX_INPUTS), inputs.len());
        return Err(AlgorithmError::Dimension { arg: "inputs", expected, got }.into());
    }
    let lens: [usize; MAX_INPUTS] =
        std::array::from_fn(|a| if a < K::INPUTS { kernel.input_len(model, a) } else { 0 });
    let n = out
        .len()
        .checked_div(width)
        .unwrap_or_else(|| inputs.first().map_or(0, |x| x.len().checked_div(lens[0]).unwrap_or(0)));
    for (a, x) in inputs.iter().enumerate() {
        if x.len() != n * lens[a] {
            return Err(
                AlgorithmError::Dimension { arg: names[a], expected: n * lens[a], got: x.len() }.into()
            );
        }
    }
    if out.len() != n * width {
        return Err(AlgorithmError::Dimension { arg: "out", expected: n * width, got: out.len() }.into());
    }
    Ok(Shape { n, lens, width })
}

/// Evaluates states `first..first + rows.len() / width` into `rows`: by lanes when they are a
/// full group on the lane path, else (and for a group that failed) state by state in f64.
/// Returns the lowest failing state and its error.
fn eval_group<K: Kernel, const L: usize>(
    model: &Model,
    kernel: &K,
    ws: &mut Workspace<K, L>,
    inputs: &[&[f64]],
    s: &Shape,
    first: usize,
    rows: &mut [f64],
    path: Path,
) -> Option<(usize, Error)> {
    let count = rows.len().checked_div(s.width).unwrap_or(L.min(s.n - first));
    if path == Path::Lanes && count == L {
        for (a, x) in inputs.iter().enumerate() {
            let len = s.lens[a];
            pack(&x[first * len..(first + L) * len], &mut ws.x[a], len);
        }
        let x: [&[Lanes<L>]; MAX_INPUTS] = std::array::from_fn(|a| ws.x.get(a).map_or(&[][..], |v| &v[..]));
        let lanes = ws.lanes.get_or_insert_with(|| take_data(model));
        if let Ok(y) = kernel.eval(model, lanes, &x[..K::INPUTS], &mut ws.y) {
            // the result where the algorithm left it, or where the kernel wrote it
            unpack(y.unwrap_or(&ws.y), rows, s.width);
            // every state's result finite (a lane's bits are the f64 path's, so its check is too)
            return (0..L).find_map(|l| {
                let row = &rows[l * s.width..(l + 1) * s.width];
                kernel.check(model, row).err().map(|e| (first + l, e))
            });
        }
    }
    let mut first_error = None;
    for l in 0..count {
        let k = first + l;
        let x: [&[f64]; MAX_INPUTS] = std::array::from_fn(|a| {
            inputs.get(a).map_or(&[][..], |v| &v[k * s.lens[a]..(k + 1) * s.lens[a]])
        });
        let row = &mut rows[l * s.width..(l + 1) * s.width];
        let scalar = ws.scalar.get_or_insert_with(|| take_data(model));
        if let Err(e) = kernel.eval_checked(model, scalar, &x[..K::INPUTS], row) {
            first_error = first_error.or(Some((k, e)));
        }
    }
    first_error
}

/// The lane count [`fill`] and [`par_fill`] evaluate `K` in: [`WIDE_LANES`] for a kernel that
/// declares [`Kernel::WIDE`], else [`LANES`].
pub const fn group_lanes<K: Kernel>() -> usize {
    [LANES, WIDE_LANES][K::WIDE as usize]
}

/// Evaluates `kernel` on every state on the calling thread, groups of [`group_lanes`] (LANES
/// or WIDE_LANES) in order (`Path::Lanes`), or state by state (`Path::Scalar`).
///
/// `inputs`: [`Kernel::INPUTS`] arrays, row-major, of N × [`Kernel::input_len`] (N × nq for
/// `q`, N × nv for the others: state k's vector at `k·len..(k+1)·len`); `out`: N × width.
/// Allocates the workspaces once.
///
/// # Errors
/// A shape mismatch (`Dimension`, state 0), or the lowest failing state with its error (every
/// other row is still written).
pub fn fill<K: Kernel>(
    model: &Model,
    kernel: &K,
    inputs: &[&[f64]],
    out: &mut [f64],
    path: Path,
) -> std::result::Result<(), (usize, Error)> {
    fill_on(model, kernel, inputs, out, path, false)
}

/// Fewest groups a rayon worker takes at once, so that its workspaces are reused.
const MIN_GROUPS_PER_TASK: usize = 4;

/// [`fill`] with the groups spread over the current rayon pool (all cores unless called inside
/// `ThreadPool::install`). The same bits as [`fill`] whatever the scheduling.
///
/// # Errors
/// As [`fill`]: the lowest failing state, after every row is computed.
pub fn par_fill<K: Kernel>(
    model: &Model,
    kernel: &K,
    inputs: &[&[f64]],
    out: &mut [f64],
    path: Path,
) -> std::result::Result<(), (usize, Error)> {
    fill_on(model, kernel, inputs, out, path, true)
}

/// [`fill`] (`parallel` false) or [`par_fill`] (true) in groups of [`group_lanes`].
fn fill_on<K: Kernel>(
    model: &Model,
    kernel: &K,
    inputs: &[&[f64]],
    out: &mut [f64],
    path: Path,
    parallel: bool,
) -> std::result::Result<(), (usize, Error)> {
    if K::WIDE {
        fill_in::<K, WIDE_LANES>(model, kernel, inputs, out, path, parallel)
    } else {
        fill_in::<K, LANES>(model, kernel, inputs, out, path, parallel)
    }
}

/// [`fill_on`] in groups of L: the shape checked, then the groups in order on the calling thread,
/// or spread over the rayon pool (a workspace per worker).
fn fill_in<K: Kernel, const L: usize>(
    model: &Model,
    kernel: &K,
    inputs: &[&[f64]],
    out: &mut [f64],
    path: Path,
    parallel: bool,
) -> std::result::Result<(), (usize, Error)> {
    let s = shape(model, kernel, inputs, out).map_err(|e| (0, e))?;
    let group = L * s.width;
    let groups = s.n.div_ceil(L);
    let init = || Workspace::<K, L>::new(&s);
    let first_error = if !parallel {
        let mut ws = init();
        let mut first_error = None;
        for g in 0..groups {
            let rows = if group == 0 {
                &mut [][..]
            } else {
                &mut out[g * group..((g + 1) * group).min(s.n * s.width)]
            };
            let e = eval_group(model, kernel, &mut ws, inputs, &s, g * L, rows, path);
            first_error = first_error.or(e);
        }
        first_error
    } else if group == 0 {
        (0..groups)
            .into_par_iter()
            .with_min_len(MIN_GROUPS_PER_TASK)
            .map_init(init, |ws, g| eval_group(model, kernel, ws, inputs, &s, g * L, &mut [], path))
            .reduce(|| None, lowest)
    } else {
        out.par_chunks_mut(group)
            .enumerate()
            .with_min_len(MIN_GROUPS_PER_TASK)
            .map_init(init, |ws, (g, rows)| eval_group(model, kernel, ws, inputs, &s, g * L, rows, path))
            .reduce(|| None, lowest)
    };
    first_error.map_or(Ok(()), Err)
}

/// The error of the lower row (a plain reduction: `flatten` would drive a nested parallel
/// iterator per row).
fn lowest<E>(a: Option<(usize, E)>, b: Option<(usize, E)>) -> Option<(usize, E)> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
        (a, b) => a.or(b),
    }
}
