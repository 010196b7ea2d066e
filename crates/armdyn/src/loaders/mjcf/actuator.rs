//! `<actuator>` (`general`, `motor`, `position`, `velocity`) and `<keyframe>`.
//!
//! MuJoCo keeps one actuator record per default class, which each actuator default writes in
//! turn, and an actuator starts from its class's record. A `position` (`velocity`) actuator
//! takes kp and kv (kv) from that record when the class's last actuator default was a
//! `position` (`velocity`) or a `general` one with fixed gain and affine bias, and kp = 1, kv = 0
//! (kv = 1) otherwise; `dampratio` (stored, as MuJoCo does, as a positive `biasprm[2]`) becomes
//! `kv = 2 ζ √(kp m)` with m = 1 / (G² (M⁻¹)_jj) at the reference pose (the inertia the actuator
//! sees with every other joint free; armature included). This is MuJoCo 4.2's behaviour,
//! checked against it.

use super::compiler::{Attrs, Files};
use super::defaults::Class;
use super::xml::El;
use crate::error::{MjcfProblem, Result};

/// An actuator as MJCF defines it, before it is tied to a joint of the model.
#[derive(Clone, Debug)]
pub(crate) struct Record {
    pub gaintype: &'static str,
    pub biastype: &'static str,
    pub dyntype: &'static str,
    pub gainprm: [f64; 10],
    pub biasprm: [f64; 10],
    pub gear: f64,
    pub ctrlrange: Option<[f64; 2]>,
    pub ctrllimited: Option<bool>,
    pub forcerange: Option<[f64; 2]>,
    pub forcelimited: Option<bool>,
    pub inheritrange: f64,
    /// The joint named, and which other transmission (tendon, site, body) was named instead.
    pub joint: Option<String>,
    pub other_transmission: Option<&'static str>,
    /// The tag of the last element written into the record.
    last: Option<&'static str>,
}

impl Default for Record {
    fn default() -> Self {
        let mut gainprm = [0.0; 10];
        gainprm[0] = 1.0;
        Self {
            gaintype: "fixed",
            biastype: "none",
            dyntype: "none",
            gainprm,
            biasprm: [0.0; 10],
            gear: 1.0,
            ctrlrange: None,
            ctrllimited: None,
            forcerange: None,
            forcelimited: None,
            inheritrange: 0.0,
            joint: None,
            other_transmission: None,
            last: None,
        }
    }
}

impl Record {
    /// The class's record (its actuator defaults replayed), then `el` applied.
    pub fn of(el: &El, class: &Class, files: &Files, body: Option<&str>) -> Result<Self> {
        let mut r = Record::default();
        for d in &class.actuators {
            r.apply(&Attrs { el: d, class: &[], body, files })?;
        }
        r.apply(&Attrs { el, class: &[], body, files })?;
        Ok(r)
    }

    /// Whether a shortcut of kind `tag` starts from the record's gain and bias.
    fn inherits(&self, tag: &str) -> bool {
        matches!(self.last, Some(t) if t == tag || t == "general")
            && self.gaintype == "fixed"
            && self.biastype == "affine"
    }

    fn apply(&mut self, a: &Attrs) -> Result<()> {
        let tag: &'static str = match a.el.tag.as_str() {
            "general" => "general",
            "motor" => "motor",
            "position" => "position",
            "velocity" => "velocity",
            _ => "general",
        };
        if let Some(r) = a.numbers("ctrlrange", &[2], "2")? {
            self.ctrlrange = Some([r[0], r[1]]);
        }
        if let Some(r) = a.numbers("forcerange", &[2], "2")? {
            self.forcerange = Some([r[0], r[1]]);
        }
        if a.get("ctrllimited").is_some() {
            self.ctrllimited = a.tristate("ctrllimited")?;
        }
        if a.get("forcelimited").is_some() {
            self.forcelimited = a.tristate("forcelimited")?;
        }
        if let Some(g) = a.numbers("gear", &[1, 2, 3, 4, 5, 6], "1 to 6")? {
            if g[1..].iter().any(|x| *x != 0.0) {
                let problem = MjcfProblem::Unsupported {
                    what: "a gear with more than one entry".into(),
                    why: "a joint transmission uses the first entry only",
                };
                return Err(a.fail(problem));
            }
            self.gear = g[0];
        }
        if let Some(j) = a.get("joint") {
            self.joint = Some(j.to_string());
        }
        for other in ["tendon", "site", "body", "jointinparent", "cranksite"] {
            if a.get(other).is_some() {
                self.other_transmission = Some(other);
            }
        }
        let prm = |name: &str, into: &mut [f64; 10]| -> Result<()> {
            if let Some(v) = a.numbers(name, &[1, 2, 3, 4, 5, 6, 7, 8, 9, 10], "1 to 10")? {
                into[..v.len()].copy_from_slice(&v);
            }
            Ok(())
        };
        match tag {
            "general" => {
                let types = |name, allowed: &[&'static str], expected| a.keyword(name, allowed, expected);
                if let Some(t) = types(
                    "gaintype",
                    &["fixed", "affine", "muscle", "user"],
                    "fixed, affine, muscle or user",
                )? {
                    self.gaintype = t;
                }
                if let Some(t) =
                    types("biastype", &["none", "affine", "muscle", "user"], "none, affine, muscle or user")?
                {
                    self.biastype = t;
                }
                let dyn_types = ["none", "integrator", "filter", "filterexact", "muscle", "user"];
                if let Some(t) =
                    types("dyntype", &dyn_types, "none, integrator, filter, filterexact, muscle or user")?
                {
                    self.dyntype = t;
                }
                prm("gainprm", &mut self.gainprm)?;
                prm("biasprm", &mut self.biasprm)?;
            }
            "motor" => {
                self.gainprm = [0.0; 10];
                self.gainprm[0] = 1.0;
                self.biasprm = [0.0; 10];
                (self.gaintype, self.biastype, self.dyntype) = ("fixed", "none", "none");
            }
            "position" => {
                let inherit = self.inherits("position");
                let kp = a.number("kp")?.unwrap_or(if inherit { self.gainprm[0] } else { 1.0 });
                let mut bias2 = if inherit { self.biasprm[2] } else { 0.0 };
                let (kv, ratio) = (a.number("kv")?, a.number("dampratio")?);
                if kv.is_some() && ratio.is_some() {
                    return Err(a.fail(MjcfProblem::Conflict { first: "kv", second: "dampratio" }));
                }
                for (attr, v) in [("kp", Some(kp)), ("kv", kv), ("dampratio", ratio)] {
                    if let Some(v) = v.filter(|v| *v < 0.0) {
                        return Err(a.fail(MjcfProblem::Negative { attr, value: v }));
                    }
                }
                if let Some(kv) = kv {
                    bias2 = -kv;
                }
                if let Some(r) = ratio {
                    bias2 = r;
                }
                if let Some(t) = a.number("timeconst")? {
                    self.dyntype = if t > 0.0 { "filterexact" } else { "none" };
                }
                self.inheritrange = a.number("inheritrange")?.unwrap_or(self.inheritrange);
                self.gainprm[0] = kp;
                self.biasprm[..3].copy_from_slice(&[0.0, -kp, bias2]);
                (self.gaintype, self.biastype) = ("fixed", "affine");
            }
            _ => {
                let inherit = self.inherits("velocity");
                let kv = a.number("kv")?.unwrap_or(if inherit { self.gainprm[0] } else { 1.0 });
                self.gainprm[0] = kv;
                self.biasprm[..3].copy_from_slice(&[0.0, 0.0, -kv]);
                (self.gaintype, self.biastype) = ("fixed", "affine");
            }
        }
        self.last = Some(tag);
        Ok(())
    }

    /// What keeps armdyn from applying it, in words (`None`: it can be applied).
    pub fn unsupported(&self) -> Option<String> {
        if let Some(t) = self.other_transmission {
            return Some(format!("a {t} transmission"));
        }
        if self.dyntype != "none" {
            return Some(format!("dyntype {}", self.dyntype));
        }
        if !matches!(self.gaintype, "fixed" | "affine") {
            return Some(format!("gaintype {}", self.gaintype));
        }
        if !matches!(self.biastype, "none" | "affine") {
            return Some(format!("biastype {}", self.biastype));
        }
        None
    }

    /// `[g₀, g₁, g₂]` and `[b₀, b₁, b₂]` as the force law uses them.
    pub fn gain_bias(&self) -> ([f64; 3], [f64; 3]) {
        let gain = match self.gaintype {
            "fixed" => [self.gainprm[0], 0.0, 0.0],
            _ => [self.gainprm[0], self.gainprm[1], self.gainprm[2]],
        };
        let bias = match self.biastype {
            "none" => [0.0; 3],
            _ => [self.biasprm[0], self.biasprm[1], self.biasprm[2]],
        };
        (gain, bias)
    }
}
