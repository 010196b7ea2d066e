//! Trajectory sinks: where the samples of a run go. [`Simulator::run_into`] passes every
//! output sample to a [`Sink`]: a [`Trajectory`] collects them, [`Decimate`] passes on every
//! k-th (and the last) to another sink, a pair `(A, B)` records into both; the command line's
//! CSV writer is one more.
//!
//! [`Simulator::run_into`]: super::Simulator::run_into

/// One output sample: the state, the torque applied at that state and the energies.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// Time (s).
    pub t: f64,
    /// Accepted steps so far.
    pub step: u64,
    /// Joint positions.
    pub q: &'a [f64],
    /// Joint velocities.
    pub qd: &'a [f64],
    /// The torque the input applies at this state (after torque limits).
    pub tau: &'a [f64],
    /// Kinetic energy T (J).
    pub kinetic_energy: f64,
    /// Potential energy P (J).
    pub potential_energy: f64,
    /// Work done by the applied torque since the start, `W_τ = ∫ q̇ᵀ τ dt` (J).
    pub actuator_work: f64,
    /// Energy dissipated by friction since the start, `W_f = ∫ q̇ᵀ τ_f dt` (J).
    pub friction_work: f64,
    /// Energy removed by the joint-limit stops since the start, `W_s = Σ (E⁻ − E⁺)` over the
    /// stops (J). The impulses only remove energy; putting a joint that overshot back onto its
    /// limit can add up to about |g_k q̇_k| Δt per stop. With it the balance closes:
    /// `E(t) − E(0) = W_τ − W_f − W_s` (up to the integrator's error).
    pub impact_work: f64,
}

impl Sample<'_> {
    /// Returns the mechanical energy `E = T + P` (J).
    pub fn energy(&self) -> f64 {
        self.kinetic_energy + self.potential_energy
    }
}

/// Receives the output samples of a run, in time order.
///
/// `E` is the error a sink may return, which stops the run (a file that cannot be written);
/// sinks that cannot fail implement `Sink<E>` for every `E`.
pub trait Sink<E> {
    /// Records one sample.
    ///
    /// # Errors
    /// Whatever the sink cannot do; the run stops with it.
    fn record(&mut self, sample: &Sample<'_>) -> Result<(), E>;
}

impl<E, S: Sink<E> + ?Sized> Sink<E> for &mut S {
    fn record(&mut self, sample: &Sample<'_>) -> Result<(), E> {
        (**self).record(sample)
    }
}

/// A sink that may be absent (records nothing then).
impl<E, S: Sink<E>> Sink<E> for Option<S> {
    fn record(&mut self, sample: &Sample<'_>) -> Result<(), E> {
        self.as_mut().map_or(Ok(()), |s| s.record(sample))
    }
}

impl<E, A: Sink<E>, B: Sink<E>> Sink<E> for (A, B) {
    fn record(&mut self, sample: &Sample<'_>) -> Result<(), E> {
        self.0.record(sample)?;
        self.1.record(sample)
    }
}

/// Passes every `every`-th sample, and the last of a run of known length, on to `inner`: a
/// run of any length kept in memory at a bounded number of rows (for plots and animations).
///
/// ```
/// use armdyn::simulate::{Decimate, Sink, Trajectory, Sample};
/// let mut d = Decimate::new(Trajectory::new(1), 23, 4); // 23 samples: every 4th and the last
/// for r in 0..23u64 {
///     let s = Sample { t: r as f64, step: r, q: &[0.0], qd: &[0.0], tau: &[0.0], kinetic_energy: 0.0,
///                      potential_energy: 0.0, actuator_work: 0.0, friction_work: 0.0, impact_work: 0.0 };
///     Sink::<armdyn::Error>::record(&mut d, &s).unwrap();
/// }
/// assert_eq!(d.into_inner().t, [0.0, 4.0, 8.0, 12.0, 16.0, 20.0, 22.0]);
/// ```
#[derive(Clone, Debug)]
pub struct Decimate<S> {
    inner: S,
    every: u64,
    total: u64,
    seen: u64,
}

impl<S> Decimate<S> {
    /// Keeps rows `0, every, 2·every, …` and row `total − 1` (the last) of a run of `total`
    /// samples (`every` 0 is taken as 1).
    pub fn new(inner: S, total: u64, every: u64) -> Self {
        Self { inner, every: every.max(1), total, seen: 0 }
    }
    /// Keeps at most about `max_rows` of a run of `total` samples: every ⌈total / max_rows⌉-th.
    pub fn at_most(inner: S, total: u64, max_rows: u64) -> Self {
        Self::new(inner, total, total.div_ceil(max_rows.max(1)))
    }
    /// The sink the kept samples went to.
    pub fn inner(&self) -> &S {
        &self.inner
    }
    /// Returns the sink the kept samples went to.
    pub fn into_inner(self) -> S {
        self.inner
    }
}

impl<E, S: Sink<E>> Sink<E> for Decimate<S> {
    fn record(&mut self, sample: &Sample<'_>) -> Result<(), E> {
        let row = self.seen;
        self.seen += 1;
        if row.is_multiple_of(self.every) || row + 1 == self.total {
            self.inner.record(sample)?;
        }
        Ok(())
    }
}

/// Every sample of a run, collected by [`Simulator::run_collect`](super::Simulator::run_collect). Vectors are row-major:
/// `q[r * nq + j]`, `qd[r * nv + j]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Number of velocity coordinates (joints, on a one-axis model).
    pub nv: usize,
    /// Number of configuration coordinates (nv on a one-axis model).
    pub nq: usize,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Joint positions, row-major.
    pub q: Vec<f64>,
    /// Joint velocities, row-major.
    pub qd: Vec<f64>,
    /// Applied torques, row-major.
    pub tau: Vec<f64>,
    /// Kinetic energies (J).
    pub kinetic_energy: Vec<f64>,
    /// Potential energies (J).
    pub potential_energy: Vec<f64>,
    /// Work of the applied torques (J).
    pub actuator_work: Vec<f64>,
    /// Energy dissipated by friction (J).
    pub friction_work: Vec<f64>,
    /// Energy removed by joint-limit stops (J).
    pub impact_work: Vec<f64>,
}

impl Trajectory {
    /// An empty trajectory for `nv` one-axis joints (nq = nv).
    pub fn new(nv: usize) -> Self {
        Self::with_sizes(nv, nv)
    }
    /// An empty trajectory for configurations of `nq` and velocities of `nv` entries.
    pub fn with_sizes(nq: usize, nv: usize) -> Self {
        Self { nv, nq, ..Default::default() }
    }
    /// Appends a sample (allocates).
    pub fn push(&mut self, s: &Sample<'_>) {
        self.t.push(s.t);
        self.q.extend_from_slice(s.q);
        self.qd.extend_from_slice(s.qd);
        self.tau.extend_from_slice(s.tau);
        self.kinetic_energy.push(s.kinetic_energy);
        self.potential_energy.push(s.potential_energy);
        self.actuator_work.push(s.actuator_work);
        self.friction_work.push(s.friction_work);
        self.impact_work.push(s.impact_work);
    }
    /// The number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Returns the positions of sample `r`.
    pub fn q_at(&self, r: usize) -> &[f64] {
        &self.q[r * self.nq..(r + 1) * self.nq]
    }
    /// Returns the velocities of sample `r`.
    pub fn qd_at(&self, r: usize) -> &[f64] {
        &self.qd[r * self.nv..(r + 1) * self.nv]
    }
    /// Returns the torques of sample `r`.
    pub fn tau_at(&self, r: usize) -> &[f64] {
        &self.tau[r * self.nv..(r + 1) * self.nv]
    }
    /// Returns the mechanical energy `T + P` of sample `r` (J).
    pub fn energy(&self, r: usize) -> f64 {
        self.kinetic_energy[r] + self.potential_energy[r]
    }
}

impl<E> Sink<E> for Trajectory {
    /// Appends the sample (allocates).
    fn record(&mut self, sample: &Sample<'_>) -> Result<(), E> {
        self.push(sample);
        Ok(())
    }
}

/// The names of the coordinates of q, q̇ and τ (nq, nv and nv of them), for column headers: a
/// one-axis joint's name, and for a multi-dof joint `joint.c` per coordinate — free-flyer q
/// `x y z qx qy qz qw`, q̇ `vx vy vz wx wy wz`, τ `fx fy fz nx ny nz`; spherical q `qx qy qz qw`,
/// q̇ `wx wy wz`, τ `nx ny nz`; planar q `x y cos sin`, q̇ `vx vy w`, τ `fx fy n`; none for a
/// coupled joint. Allocates.
///
/// ```
/// use armdyn::model::{Inertial, JointKind, ModelBuilder};
/// use armdyn::spatial::{Mat3, Vec3};
/// let mut b = ModelBuilder::new("brick");
/// b.add_link("brick", Some(Inertial { mass: 1.0, com: Vec3::zeros(), inertia: Mat3::identity() }));
/// let model = b.root_joint(JointKind::FreeFlyer).build().unwrap();
/// let [q, qd, tau] = armdyn::simulate::coordinate_names(&model);
/// assert_eq!((q[0].as_str(), q[6].as_str()), ("root_joint.x", "root_joint.qw"));
/// assert_eq!((qd[5].as_str(), tau[0].as_str()), ("root_joint.wz", "root_joint.fx"));
/// ```
pub fn coordinate_names(model: &crate::Model) -> [Vec<String>; 3] {
    use crate::model::JointKind;
    let mut names: [Vec<String>; 3] = Default::default();
    // (a coupled joint has no coordinate of its own)
    for j in model.joints().iter().filter(|j| model.is_independent(j)) {
        let parts: [&[&str]; 3] = match j.kind {
            JointKind::FreeFlyer => [
                &["x", "y", "z", "qx", "qy", "qz", "qw"],
                &["vx", "vy", "vz", "wx", "wy", "wz"],
                &["fx", "fy", "fz", "nx", "ny", "nz"],
            ],
            JointKind::Spherical => [&["qx", "qy", "qz", "qw"], &["wx", "wy", "wz"], &["nx", "ny", "nz"]],
            JointKind::Planar => [&["x", "y", "cos", "sin"], &["vx", "vy", "w"], &["fx", "fy", "n"]],
            _ => {
                names.iter_mut().for_each(|n| n.push(j.name.clone()));
                continue;
            }
        };
        for (n, p) in names.iter_mut().zip(parts) {
            n.extend(p.iter().map(|c| format!("{}.{c}", j.name)));
        }
    }
    names
}
