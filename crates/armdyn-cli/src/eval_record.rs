//! The records `armdyn eval` writes: the contract's keys (M, C, g, bias, τ, q̈, the energies),
//! each present unless `--only` leaves it out, and the extras the options add; rounded by
//! `--digits`, checked finite and formatted as one JSON line.

use crate::eval_frame::FrameRecord;
use armdyn::batch::Evaluation;
use nalgebra::{DMatrix, DVector};
use serde::ser::SerializeSeq;
use serde::{Serialize, Serializer};

/// The contract's keys, in output order.
pub const KEYS: [&str; 8] = ["M", "C", "g", "bias", "tau", "qdd", "kinetic_energy", "potential_energy"];

/// The keys `--only` asks for (every key without it). `tau` and `qdd` are still written only for
/// the lines that give `qdd` and `tau`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Keys(u8);

impl Keys {
    /// Every key.
    pub const ALL: Keys = Keys(0xff);

    /// The keys of a `--only` list, or the unknown key.
    pub fn parse(list: &[String]) -> Result<Keys, String> {
        let mut bits = 0;
        for key in list {
            let k = KEYS
                .iter()
                .position(|name| name == key)
                .ok_or_else(|| format!("--only: unknown key '{key}'; the keys are {}", KEYS.join(", ")))?;
            bits |= 1 << k;
        }
        Ok(Keys(bits))
    }
    /// Whether `key` (one of [`KEYS`]) is asked for.
    pub fn has(self, key: &str) -> bool {
        KEYS.iter().position(|k| *k == key).is_some_and(|k| self.0 & (1 << k) != 0)
    }
    /// Whether every key is asked for (the full evaluation, in SIMD lanes).
    pub fn all(self) -> bool {
        self == Keys::ALL
    }
    /// Whether M or C is asked for (nv² numbers a record).
    pub fn matrices(self) -> bool {
        self.has("M") || self.has("C")
    }
}

/// One output record: the contract's keys that were computed.
#[derive(Default)]
pub struct Record {
    pub mass_matrix: Option<DMatrix<f64>>,
    pub coriolis: Option<DMatrix<f64>>,
    pub gravity_torque: Option<DVector<f64>>,
    pub bias: Option<DVector<f64>>,
    pub tau: Option<DVector<f64>>,
    pub qdd: Option<DVector<f64>>,
    pub kinetic_energy: Option<f64>,
    pub potential_energy: Option<f64>,
}

impl From<Evaluation> for Record {
    fn from(e: Evaluation) -> Self {
        Record {
            mass_matrix: Some(e.mass_matrix),
            coriolis: Some(e.coriolis),
            gravity_torque: Some(e.gravity_torque),
            bias: Some(e.bias),
            tau: e.tau,
            qdd: e.qdd,
            kinetic_energy: Some(e.kinetic_energy),
            potential_energy: Some(e.potential_energy),
        }
    }
}

/// What a line yields besides the contract's keys.
#[derive(Default)]
pub struct Extras {
    pub max_difference: Option<Vec<(&'static str, f64)>>,
    pub christoffel: Option<Vec<Vec<Vec<f64>>>>,
    pub regressor: Option<Vec<Vec<f64>>>,
    pub derivatives: Option<crate::linearize::DerivativeRecord>,
    /// The passive terms of a model with springs or gravity compensation (MJCF).
    pub passive: Option<Passive>,
    /// The task-space keys of `--frame`.
    pub frame: Option<FrameRecord>,
    /// `com` and `centroidal_momentum` of `--centroidal`.
    pub centroidal: Option<CentroidalRecord>,
}

/// `--centroidal`: the whole robot's centre of mass (world) and its centroidal momentum
/// h_g = A_g q̇, linear (m ċ) then angular (about the centre of mass), world axes.
#[derive(Serialize)]
pub struct CentroidalRecord {
    pub com: [f64; 3],
    pub centroidal_momentum: [f64; 6],
}

/// `spring_torque`, `spring_energy`, `gravcomp_torque`: the passive terms, outside M, C, g, bias
/// and τ (as MuJoCo keeps `qfrc_passive` apart from `qfrc_bias` and `mj_inverse`).
#[derive(Serialize)]
pub struct Passive {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spring_torque: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spring_energy: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gravcomp_torque: Option<Vec<f64>>,
}

/// `--digits N`: every number of a record rounded to N significant digits (−0 printed as 0).
pub fn round_record(e: &mut Record, extras: &mut Extras, digits: u32) {
    let round = |x: &mut f64| {
        if x.is_finite() {
            *x = format!("{:.*e}", digits as usize - 1, *x).parse::<f64>().unwrap_or(*x) + 0.0;
        }
    };
    e.mass_matrix.iter_mut().chain(e.coriolis.iter_mut()).flat_map(|m| m.iter_mut()).for_each(round);
    [&mut e.gravity_torque, &mut e.bias, &mut e.tau, &mut e.qdd]
        .into_iter()
        .flat_map(|v| v.iter_mut())
        .flat_map(|v| v.iter_mut())
        .for_each(round);
    e.kinetic_energy.iter_mut().chain(e.potential_energy.iter_mut()).for_each(round);
    extras.max_difference.iter_mut().flatten().for_each(|(_, v)| round(v));
    extras.christoffel.iter_mut().flatten().flatten().flatten().for_each(round);
    extras.regressor.iter_mut().flatten().flatten().for_each(round);
    if let Some(d) = &mut extras.derivatives {
        d.matrices_mut().flatten().flatten().for_each(round);
    }
    if let Some(p) = &mut extras.passive {
        p.spring_torque.iter_mut().chain(p.gravcomp_torque.iter_mut()).flatten().for_each(round);
        p.spring_energy.iter_mut().for_each(round);
    }
    if let Some(f) = &mut extras.frame {
        f.numbers_mut().for_each(round);
    }
    if let Some(c) = &mut extras.centroidal {
        c.com.iter_mut().chain(c.centroidal_momentum.iter_mut()).for_each(round);
    }
}

/// Formats one record as a JSON line; an error if any result is not finite (JSON cannot carry
/// it, and it means the inputs were too large for f64).
pub fn format_record(e: &Record, extras: &Extras) -> Result<Vec<u8>, String> {
    check_record(e, extras)?;
    let mut bytes =
        serde_json::to_vec(&output_line(e, extras)).map_err(|e| format!("cannot format the result: {e}"))?;
    bytes.push(b'\n');
    Ok(bytes)
}

/// An error if any result is not finite (JSON cannot carry it, and it means the inputs were too
/// large for f64).
pub fn check_record(e: &Record, extras: &Extras) -> Result<(), String> {
    let finite = |x: &[f64]| x.iter().all(|v| v.is_finite());
    let matrix = |m: &Option<DMatrix<f64>>| m.as_ref().is_none_or(|m| finite(m.as_slice()));
    let vector = |v: &Option<DVector<f64>>| v.as_ref().is_none_or(|v| finite(v.as_slice()));
    let scalar = |x: Option<f64>| x.is_none_or(f64::is_finite);
    let checks = [
        ("M", matrix(&e.mass_matrix)),
        ("C", matrix(&e.coriolis)),
        ("g", vector(&e.gravity_torque)),
        ("bias", vector(&e.bias)),
        ("tau", vector(&e.tau)),
        ("qdd", vector(&e.qdd)),
        ("kinetic_energy", scalar(e.kinetic_energy)),
        ("potential_energy", scalar(e.potential_energy)),
        ("a derivative", extras.derivatives.as_ref().is_none_or(|d| d.is_finite())),
        ("a frame quantity", extras.frame.as_ref().is_none_or(|f| f.is_finite())),
        (
            "a centroidal quantity",
            extras.centroidal.as_ref().is_none_or(|c| finite(&c.com) && finite(&c.centroidal_momentum)),
        ),
    ];
    if let Some((name, _)) = checks.iter().find(|(_, ok)| !ok) {
        return Err(format!("{name} is not finite: the inputs are too large for double precision"));
    }
    Ok(())
}

/// The output record, keys in contract order.
#[derive(Serialize)]
pub struct OutputLine<'a> {
    #[serde(rename = "M", skip_serializing_if = "Option::is_none")]
    mass_matrix: Option<Rows<'a>>,
    #[serde(rename = "C", skip_serializing_if = "Option::is_none")]
    coriolis: Option<Rows<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    g: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    bias: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tau: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    qdd: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    kinetic_energy: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    potential_energy: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_difference: Option<MaxDifference<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    christoffel: Option<&'a Vec<Vec<Vec<f64>>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    regressor: Option<&'a Vec<Vec<f64>>>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    derivatives: Option<&'a crate::linearize::DerivativeRecord>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    passive: Option<&'a Passive>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    frame: Option<&'a FrameRecord>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    centroidal: Option<&'a CentroidalRecord>,
}

/// `--method both`: the largest |recursive − lagrange| per quantity, as a JSON object.
struct MaxDifference<'a>(&'a [(&'static str, f64)]);

impl Serialize for MaxDifference<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// A matrix serialized as a list of rows (one row in memory at a time).
struct Rows<'a>(&'a DMatrix<f64>);

impl Serialize for Rows<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.nrows()))?;
        for r in 0..self.0.nrows() {
            let row: Vec<f64> = self.0.row(r).iter().copied().collect();
            seq.serialize_element(&row)?;
        }
        seq.end()
    }
}

/// The output record of an evaluation, keys in contract order.
pub fn output_line<'a>(e: &'a Record, extras: &'a Extras) -> OutputLine<'a> {
    OutputLine {
        mass_matrix: e.mass_matrix.as_ref().map(Rows),
        coriolis: e.coriolis.as_ref().map(Rows),
        g: e.gravity_torque.as_ref().map(|v| v.as_slice()),
        bias: e.bias.as_ref().map(|v| v.as_slice()),
        tau: e.tau.as_ref().map(|v| v.as_slice()),
        qdd: e.qdd.as_ref().map(|v| v.as_slice()),
        kinetic_energy: e.kinetic_energy,
        potential_energy: e.potential_energy,
        max_difference: extras.max_difference.as_deref().map(MaxDifference),
        christoffel: extras.christoffel.as_ref(),
        regressor: extras.regressor.as_ref(),
        derivatives: extras.derivatives.as_ref(),
        passive: extras.passive.as_ref(),
        frame: extras.frame.as_ref(),
        centroidal: extras.centroidal.as_ref(),
    }
}
