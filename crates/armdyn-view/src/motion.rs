//! The samples a page shows: a trajectory cut down to at most `max_frames` evenly spaced samples
//! (every k-th, and the last), with the series the plots draw.

use armdyn::simulate::Trajectory;

use crate::error::ViewError;

/// The most samples a page shows by default: a 10 s run at 1 kHz is shown every 10 ms.
pub const MAX_FRAMES: usize = 1000;

/// The rows a page shows of `len` samples: `0, k, 2k, …` and `len − 1`, with
/// `k = ⌈len / max_frames⌉`, so at most `max_frames + 1` rows.
///
/// ```
/// assert_eq!(armdyn_view::display_rows(10, 4), [0, 3, 6, 9]);
/// assert_eq!(armdyn_view::display_rows(11, 4), [0, 3, 6, 9, 10]);
/// assert_eq!(armdyn_view::display_rows(3, 1000), [0, 1, 2]);
/// ```
pub fn display_rows(len: usize, max_frames: usize) -> Vec<usize> {
    if len == 0 {
        return Vec::new();
    }
    let every = len.div_ceil(max_frames.max(1));
    let mut rows: Vec<usize> = (0..len).step_by(every).collect();
    if rows.last() != Some(&(len - 1)) {
        rows.push(len - 1);
    }
    rows
}

/// Columns of a trajectory, borrowed: times, then row-major `T × nv` joint values, and the
/// optional series (`None`: the plot is left out).
#[derive(Clone, Copy, Debug)]
pub struct Columns<'a> {
    /// Sample times (s), increasing.
    pub t: &'a [f64],
    /// Joint positions, row-major.
    pub q: &'a [f64],
    /// Joint velocities, row-major.
    pub qd: Option<&'a [f64]>,
    /// Applied torques, row-major.
    pub tau: Option<&'a [f64]>,
    /// Kinetic energies (J).
    pub kinetic_energy: Option<&'a [f64]>,
    /// Potential energies (J).
    pub potential_energy: Option<&'a [f64]>,
}

/// The samples a page shows (see [`display_rows`]), each series row-major like [`Trajectory`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Motion {
    /// Number of joints.
    pub nv: usize,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Joint positions, row-major.
    pub q: Vec<f64>,
    /// Joint velocities, row-major (`None`: not plotted).
    pub qd: Option<Vec<f64>>,
    /// Applied torques, row-major (`None`: not plotted).
    pub tau: Option<Vec<f64>>,
    /// Kinetic energies (J) (`None`, with the potential energies: no energy plot).
    pub kinetic_energy: Option<Vec<f64>>,
    /// Potential energies (J).
    pub potential_energy: Option<Vec<f64>>,
    /// How many samples the trajectory has (the page shows `t.len()` of them).
    pub samples: usize,
}

impl Motion {
    /// Picks the displayed rows of a trajectory of `nv` joints (allocates only for those rows).
    ///
    /// # Errors
    /// [`ViewError::EmptyTrajectory`], [`ViewError::TrajectoryShape`] for arrays whose lengths do
    /// not fit, [`ViewError::TimeNotIncreasing`]; a non-finite q is an [`armdyn::Error`] of the
    /// page's forward kinematics.
    pub fn from_columns(nv: usize, c: &Columns, max_frames: usize) -> Result<Motion, ViewError> {
        let len = c.t.len();
        if len == 0 {
            return Err(ViewError::EmptyTrajectory);
        }
        let rows_of = format!("{len} samples × {nv} joints");
        let check = |what: &'static str, got: usize, expected: usize, reason: &str| {
            if got == expected {
                Ok(())
            } else {
                Err(ViewError::TrajectoryShape { what, got, expected, reason: reason.into() })
            }
        };
        check("q", c.q.len(), len * nv, &rows_of)?;
        for (what, v) in [("qd", c.qd), ("tau", c.tau)] {
            if let Some(v) = v {
                check(what, v.len(), len * nv, &rows_of)?;
            }
        }
        for (what, v) in [("kinetic_energy", c.kinetic_energy), ("potential_energy", c.potential_energy)] {
            if let Some(v) = v {
                check(what, v.len(), len, &format!("one per sample, {len} samples"))?;
            }
        }
        if let Some(index) = c.t.iter().position(|t| !t.is_finite()) {
            return Err(ViewError::TimeNotFinite { index, t: c.t[index] });
        }
        for k in 1..len {
            if c.t[k] <= c.t[k - 1] {
                return Err(ViewError::TimeNotIncreasing { index: k, t: c.t[k], previous: c.t[k - 1] });
            }
        }
        let rows = display_rows(len, max_frames);
        let pick = |v: &[f64]| rows.iter().flat_map(|&r| v[r * nv..(r + 1) * nv].iter().copied()).collect();
        let scalars = |v: &[f64]| rows.iter().map(|&r| v[r]).collect();
        let both_energies = c.kinetic_energy.zip(c.potential_energy);
        Ok(Motion {
            nv,
            t: scalars(c.t),
            q: pick(c.q),
            qd: c.qd.map(pick),
            tau: c.tau.map(pick),
            kinetic_energy: both_energies.map(|(k, _)| scalars(k)),
            potential_energy: both_energies.map(|(_, p)| scalars(p)),
            samples: len,
        })
    }

    /// [`Motion::from_columns`] of a simulation's trajectory (every series).
    ///
    /// # Errors
    /// As [`Motion::from_columns`].
    pub fn from_trajectory(tr: &Trajectory, max_frames: usize) -> Result<Motion, ViewError> {
        let c = Columns {
            t: &tr.t,
            q: &tr.q,
            qd: Some(&tr.qd),
            tau: Some(&tr.tau),
            kinetic_energy: Some(&tr.kinetic_energy),
            potential_energy: Some(&tr.potential_energy),
        };
        Motion::from_columns(tr.nv, &c, max_frames)
    }

    /// One pose: a single sample at t = 0 with no plots.
    pub fn pose(q: &[f64]) -> Motion {
        Motion { nv: q.len(), t: vec![0.0], q: q.to_vec(), samples: 1, ..Default::default() }
    }

    /// The columns, borrowed.
    pub fn columns(&self) -> Columns<'_> {
        Columns {
            t: &self.t,
            q: &self.q,
            qd: self.qd.as_deref(),
            tau: self.tau.as_deref(),
            kinetic_energy: self.kinetic_energy.as_deref(),
            potential_energy: self.potential_energy.as_deref(),
        }
    }

    /// The number of displayed samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there is no displayed sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The positions of displayed sample `r`.
    pub fn q_at(&self, r: usize) -> &[f64] {
        &self.q[r * self.nv..(r + 1) * self.nv]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kth_sample_and_the_last_are_shown() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let q: Vec<f64> = (0..20).map(f64::from).collect();
        let c = Columns {
            t: &t,
            q: &q,
            qd: None,
            tau: Some(&q),
            kinetic_energy: Some(&t),
            potential_energy: None,
        };
        let m = Motion::from_columns(2, &c, 4).unwrap();
        assert_eq!(m.t, [0.0, 3.0, 6.0, 9.0]);
        assert_eq!(m.q, [0.0, 1.0, 6.0, 7.0, 12.0, 13.0, 18.0, 19.0]);
        assert_eq!(m.tau.as_deref(), Some(&m.q[..]));
        assert_eq!((m.qd, m.kinetic_energy, m.samples), (None, None, 10), "one energy alone is not plotted");
    }

    #[test]
    fn arrays_that_do_not_fit_are_named() {
        let t = [0.0, 1.0, 1.0];
        let q = [0.0; 6];
        let c = Columns {
            t: &t[..2],
            q: &q[..3],
            qd: None,
            tau: None,
            kinetic_energy: None,
            potential_energy: None,
        };
        assert_eq!(
            Motion::from_columns(2, &c, 10).unwrap_err().to_string(),
            "trajectory q has 3 values, but 4 were expected (2 samples × 2 joints)"
        );
        let c = Columns { t: &t, q: &q, ..c };
        assert_eq!(
            Motion::from_columns(2, &c, 10).unwrap_err().to_string(),
            "trajectory time t[2] = 1 is not after t[1] = 1"
        );
        let c = Columns { t: &[], q: &[], ..c };
        assert_eq!(Motion::from_columns(2, &c, 10).unwrap_err().to_string(), "the trajectory has no samples");
    }
}
