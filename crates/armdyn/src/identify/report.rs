//! What an identification reports: the summary lines `armdyn identify` prints, the JSON it writes
//! (`--output`), the torques a parameter set predicts on a log, and the held-out validation
//! (`--validate`); Python's `armdyn.identify` returns the same.

use super::payload_report::{physical_fit_json, relative_rms};
use super::{predicted_torque, Columns, Identification, Log, Method};
use crate::error::Result;
use crate::model::Model;
use nalgebra::DVector;
use serde_json::{json, Value};

/// How well two parameter sets predict the torques of a held-out log (see [`validate`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Validation {
    /// The log's samples.
    pub samples: usize,
    /// The relative RMS torque error `‖τ_pred − τ‖ / ‖τ‖` of the catalogue parameters.
    pub catalogue: f64,
    /// The same for the identified parameters.
    pub identified: f64,
}

impl Validation {
    /// The line `armdyn identify --validate` prints for the log called `source`.
    pub fn summary(&self, source: &str) -> String {
        format!(
            "validation on {source} ({} samples): relative RMS torque error, catalogue {:.3e}, identified {:.3e}",
            self.samples, self.catalogue, self.identified
        )
    }
}

/// The torques that the parameters `p` predict at every sample of `log`, `Y(q, q̇, q̈) p` per
/// sample (see [`predicted_torque`]). Allocates.
///
/// # Errors
/// As [`predicted_torque`].
pub fn predictions(model: &Model, columns: Columns, p: &DVector<f64>, log: &Log) -> Result<Vec<Vec<f64>>> {
    (0..log.t.len())
        .map(|r| {
            Ok(predicted_torque(model, columns, p, &log.q[r], &log.qd[r], &log.qdd[r])?.as_slice().to_vec())
        })
        .collect()
}

/// The relative RMS torque error of the catalogue and of the identified parameters on a log that
/// the fit did not see (`armdyn identify --validate`).
///
/// # Errors
/// As [`predictions`].
pub fn validate(model: &Model, id: &Identification, held_out: &Log) -> Result<Validation> {
    let error = |p: &DVector<f64>| -> Result<f64> {
        Ok(relative_rms(&predictions(model, id.columns, p, held_out)?, &held_out.tau))
    };
    Ok(Validation {
        samples: held_out.t.len(),
        catalogue: error(&id.catalogue)?,
        identified: error(&id.parameters)?,
    })
}

impl Identification {
    /// The summary `armdyn identify` prints, one line each: the model, samples and counts, the
    /// log's notes, the fit, the physical fit's comparison with least squares, the warnings.
    pub fn summary(&self, model: &Model, log: &Log, method: Method) -> Vec<String> {
        let mut lines = vec![format!(
            "model {}: {} samples, {} parameters, {} base parameters; method {}",
            model.name,
            log.t.len(),
            self.names.len(),
            self.base.len(),
            method.name()
        )];
        lines.extend(log.notes.iter().map(|note| format!("note: {note}")));
        lines.push(format!(
            "fit: relative error {:.3e}; condition number {:.3e}; RMS residual per joint (N·m): {}",
            self.fit.relative_error,
            self.fit.condition_number,
            self.fit.rms_residual.iter().map(|r| format!("{r:.3e}")).collect::<Vec<_>>().join(", ")
        ));
        if let Some(p) = &self.physical {
            lines.push(format!(
                "physical: RMS residual {:.3e} (least squares {:.3e}, ratio {:.4}); barrier and pull toward the catalogue down to {:.0e} of their start",
                p.rms,
                p.least_squares_rms,
                p.rms / p.least_squares_rms.max(f64::MIN_POSITIVE),
                p.final_weight
            ));
        }
        lines.extend(self.warnings.iter().map(|w| format!("warning: {w}")));
        lines
    }

    /// The report `armdyn identify --output` writes: the model, joints, method, samples, notes,
    /// the parameter names and values (identified and catalogue), the base parameters with
    /// their combinations, the bodies of `identified` (the model with the parameters, when they
    /// are physically consistent), the fit, the physical fit and the warnings.
    pub fn report(&self, model: &Model, log: &Log, method: Method, identified: Option<&Model>) -> Value {
        let base_names = self.base.names(&self.names);
        let base: Vec<Value> = base_names
            .iter()
            .zip(self.beta.iter())
            .map(|(name, value)| json!({ "combination": name, "value": value }))
            .collect();
        let bodies: Vec<Value> = identified
            .map(|m| {
                m.joints()
                    .iter()
                    .map(|j| {
                        let inertia = j.body.inertia_com();
                        let rows: Vec<Vec<f64>> =
                            inertia.row_iter().map(|r| r.iter().copied().collect()).collect();
                        json!({
                            "joint": j.name,
                            "link": j.link,
                            "mass": j.body.mass,
                            "com": j.body.com().as_slice(),
                            "inertia_about_com": rows,
                            "damping": j.damping,
                            "friction": j.friction,
                        })
                    })
                    .collect()
            })
            .unwrap_or_default();
        json!({
            "model": model.name,
            "joints": model.joint_names(),
            "method": method.name(),
            "samples": log.t.len(),
            "notes": log.notes,
            "parameter_names": self.names,
            "parameters": self.parameters.as_slice(),
            "catalogue": self.catalogue.as_slice(),
            "base_parameters": base,
            "bodies": bodies,
            "physically_consistent": identified.is_some(),
            "fit": {
                "relative_error": self.fit.relative_error,
                "condition_number": self.fit.condition_number,
                "rms_residual": self.fit.rms_residual,
            },
            "physical_fit": self.physical.as_ref().map(physical_fit_json),
            "warnings": self.warnings,
        })
    }
}
