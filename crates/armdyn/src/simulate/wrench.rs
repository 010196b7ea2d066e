//! An external wrench on a named frame during a simulation ([`Settings::wrench`]): constant, or
//! a time series read from CSV and linearly interpolated.
//!
//! The wrench `(n, f)` is given in **world-aligned axes at the frame's origin** p (the axes of
//! the world, the point moving with the frame), and enters the equation of motion as the joint
//! torques of the Jacobian transpose (Pinocchio's `τ = Jᵀ f`, the same as [`crate::aba_with_forces`]
//! with the wrench carried into the joint's frame; tested):
//!
//! ```text
//! n_O = n + p × f,  f_O = f                (the wrench about the world origin)
//! τ_ext,k = ⁰S_k · (n_O, f_O)              for every dof k that moves the frame
//! q̈ = FD(q, q̇, τ + τ_ext − τ_f)
//! ```
//! Its power `q̇ᵀ τ_ext` is counted in the actuator work `W_τ`, so the energy balance
//! `E(t) − E(0) = W_τ − W_f` still closes.
//!
//! [`Settings::wrench`]: super::Settings::wrench

use super::series::TorqueSeries;
use crate::algorithms::kinematics::world_pass;
use crate::data::Data;
use crate::error::{AlgorithmError, Error, Result, SimulationError};
use crate::model::Model;
use crate::spatial::{Force, Se3, Vec3};

/// The columns of a wrench CSV after `t`.
pub const WRENCH_COLUMNS: [&str; 6] = ["fx", "fy", "fz", "nx", "ny", "nz"];

/// A wrench applied to a frame of the model during a simulation (see [`crate::simulate`]'s
/// external wrench section): world-aligned axes, about the frame's origin.
#[derive(Clone, Debug, PartialEq)]
pub struct Wrench {
    /// The frame (a link or fixed joint of [`Model::frames`]) the wrench acts on, at its origin.
    pub frame: String,
    /// Its value over time.
    pub source: WrenchSource,
}

/// The value of a [`Wrench`] over time.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum WrenchSource {
    /// A constant wrench (N·m, N): `n` the moment about the frame origin, `f` the force, in
    /// world axes.
    Constant(Force),
    /// A time series.
    Series(WrenchSeries),
}

impl WrenchSource {
    /// The wrench at time t (N·m, N), world axes.
    pub fn at(&self, t: f64) -> Force {
        match self {
            WrenchSource::Constant(f) => *f,
            WrenchSource::Series(s) => s.eval(t),
        }
    }
}

/// A wrench time series: CSV rows `t, fx, fy, fz, nx, ny, nz` (N, N·m, world axes), linearly
/// interpolated between rows and held constant before the first and after the last.
///
/// ```
/// use armdyn::simulate::WrenchSeries;
/// let s = WrenchSeries::from_csv("t,fx,fy,fz,nx,ny,nz\n0,0,0,0,0,0,0\n2,2,0,-4,0,0,1\n", "mem").unwrap();
/// let w = s.eval(0.5);
/// assert_eq!((w.f.x, w.f.z, w.n.z), (0.5, -1.0, 0.25));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct WrenchSeries {
    series: TorqueSeries,
}

impl WrenchSeries {
    /// Parses CSV text with header `t,fx,fy,fz,nx,ny,nz` (any column order, each once), times
    /// strictly increasing; `source` names the text in errors. Blank lines and `#` lines are
    /// skipped.
    ///
    /// # Errors
    /// [`Error::Parse`] with the line: a missing, unknown or repeated column, a row of the wrong
    /// width, a non-finite number, times not increasing, no rows.
    pub fn from_csv(text: &str, source: &str) -> Result<Self> {
        Ok(Self { series: TorqueSeries::from_csv_columns(text, source, &WRENCH_COLUMNS)? })
    }
    /// Reads and parses a CSV file (see [`WrenchSeries::from_csv`]).
    ///
    /// # Errors
    /// [`Error::Io`] if unreadable, else as [`WrenchSeries::from_csv`].
    pub fn from_csv_file(path: &str) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, &e))?;
        Self::from_csv(&text, path)
    }
    /// The wrench at time t. Allocates nothing.
    pub fn eval(&self, t: f64) -> Force {
        let mut w = [0.0; 6];
        self.series.eval(t, &mut w);
        Force { f: Vec3::new(w[0], w[1], w[2]), n: Vec3::new(w[3], w[4], w[5]) }
    }
}

/// The wrench resolved against the model once: its joint's body dof and the frame's pose in
/// that dof's internal frame.
#[derive(Clone, Debug)]
pub(super) struct WrenchWork {
    source: WrenchSource,
    /// The dof carrying the frame's body.
    body: usize,
    /// The frame in the body dof's internal frame.
    local: Se3,
}

impl WrenchWork {
    /// Resolves `wrench` on `model`.
    ///
    /// # Errors
    /// [`AlgorithmError::UnknownFrame`] for a name that is no frame of the model,
    /// [`SimulationError::WrenchOnFixedBase`] for a frame on the fixed base (no dof moves it),
    /// [`SimulationError::InputNotFinite`] for a constant wrench that is not finite.
    pub(super) fn new(model: &Model, wrench: &Wrench) -> Result<Self> {
        let f = model
            .frame_index(&wrench.frame)
            .map(|k| &model.frames()[k])
            .ok_or_else(|| AlgorithmError::UnknownFrame { name: wrench.frame.clone() })?;
        let Some(joint) = f.joint else {
            let (frame, base) = (wrench.frame.clone(), model.base_link().to_string());
            return Err(SimulationError::WrenchOnFixedBase { frame, base }.into());
        };
        if let WrenchSource::Constant(w) = &wrench.source {
            let values = [w.f.x, w.f.y, w.f.z, w.n.x, w.n.y, w.n.z];
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                let value = values[index];
                return Err(SimulationError::InputNotFinite { what: "wrench", index, value }.into());
            }
        }
        let local = model.frame_in_internal(f);
        Ok(Self { source: wrench.source.clone(), body: model.body_dof(joint), local })
    }

    /// Adds `τ_ext = Jᵀ (n_O, f_O)` at (t, q) to `tau` (the forward kinematics at q first, into
    /// `data`). Allocates nothing.
    pub(super) fn add_torques(&self, model: &Model, data: &mut Data, t: f64, q: &[f64], tau: &mut [f64]) {
        world_pass(model, data, q);
        let w = self.source.at(t);
        let p = (data.o_m_i[self.body] * self.local).trans;
        let (n_o, f_o) = (w.n + p.cross(&w.f), w.f);
        for k in 0..=self.body {
            if model.is_ancestor(k, self.body) {
                let s = &data.o_s[k];
                tau[k] += s.w.dot(&n_o) + s.v.dot(&f_o);
            }
        }
    }
}
