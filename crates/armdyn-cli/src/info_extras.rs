//! The parts of `armdyn info` that only some models have (MJCF's actuators, joint springs,
//! gravity compensation and keyframes): printed only when present, so the output of every other
//! model is as before.

use armdyn::Model;
use serde_json::{json, Value};

fn range(r: Option<[f64; 2]>, num: fn(f64) -> String) -> String {
    r.map_or_else(|| "-".into(), |[lo, hi]| format!("[{}, {}]", num(lo), num(hi)))
}

/// The text sections (empty for a model without any of them).
pub fn text(
    model: &Model,
    num: fn(f64) -> String,
    table7: fn(&[[String; 7]]) -> String,
    table4: fn(&[[String; 4]]) -> String,
) -> String {
    let mut out = String::new();
    let joints = model.joints();
    if !model.actuators().is_empty() {
        out +=
            "\nactuators (force = (g0 + g1 l + g2 l̇) ctrl + b0 + b1 l + b2 l̇, l = gear q; τ = gear force)\n";
        let mut rows = vec![[
            "actuator".to_string(),
            "joint".into(),
            "gear".into(),
            "gain g0 g1 g2".into(),
            "bias b0 b1 b2".into(),
            "ctrlrange".into(),
            "forcerange".into(),
        ]];
        for a in model.actuators() {
            let three = |v: [f64; 3]| v.map(num).join(" ");
            rows.push([
                a.name.clone(),
                joints[a.joint].name.clone(),
                num(a.gear),
                three(a.gain),
                three(a.bias),
                range(a.ctrl_range, num),
                range(a.force_range, num),
            ]);
        }
        out += &table7(&rows);
        if model.actuator_force_ranges().iter().any(Option::is_some) {
            let r: Vec<String> = model
                .actuator_force_ranges()
                .iter()
                .zip(joints)
                .filter_map(|(r, j)| r.map(|r| format!("{} {}", j.name, range(Some(r), num))))
                .collect();
            out += &format!("  total actuator torque clamped per joint: {}\n", r.join(", "));
        }
    }
    if !model.springs().is_empty() {
        out += "\njoint springs (τ = −k (q − q_ref), a passive torque outside M, bias and τ)\n";
        let mut rows = vec![["joint".to_string(), "k".into(), "q_ref".into(), String::new()]];
        for (j, s) in joints.iter().zip(model.springs()).filter(|(_, s)| s.stiffness != 0.0) {
            rows.push([j.name.clone(), num(s.stiffness), num(s.reference), String::new()]);
        }
        out += &table4(&rows);
    }
    if !model.gravity_compensation().is_empty() {
        out += "\ngravity compensation (a passive force −γ m g on the bodies, outside g(q), bias and τ)\n";
        let mut rows =
            vec![["joint".to_string(), "γ m (kg)".into(), "at (m, joint frame)".into(), String::new()]];
        for (j, g) in joints.iter().zip(model.gravity_compensation()).filter(|(_, g)| g.mass != 0.0) {
            let at = format!("[{}, {}, {}]", num(g.com.x), num(g.com.y), num(g.com.z));
            rows.push([j.name.clone(), num(g.mass), at, String::new()]);
        }
        out += &table4(&rows);
    }
    if !model.keyframes().is_empty() {
        out += "\nkeyframes (q; --keyframe NAME starts a simulation there)\n";
        let mut rows = vec![["key".to_string(), "q".into(), String::new(), String::new()]];
        for k in model.keyframes() {
            rows.push([
                k.name.clone(),
                k.q.iter().map(|x| num(*x)).collect::<Vec<_>>().join(" "),
                String::new(),
                String::new(),
            ]);
        }
        out += &table4(&rows);
    }
    out
}

/// Adds `actuators`, `springs`, `gravity_compensation`, `keyframes` to `out`, each only when
/// the model has some.
pub fn add_json(model: &Model, out: &mut Value) {
    let parts = [
        ("actuators", actuators_json(model)),
        ("springs", springs_json(model)),
        ("gravity_compensation", gravcomp_json(model)),
        ("keyframes", keyframes_json(model)),
    ];
    for (key, value) in parts {
        if value.as_array().is_some_and(|a| !a.is_empty()) {
            out[key] = value;
        }
    }
}

fn actuators_json(model: &Model) -> Value {
    let joints = model.joints();
    model
        .actuators()
        .iter()
        .map(|a| {
            json!({
                "name": a.name, "joint": joints[a.joint].name, "gear": a.gear, "gain": a.gain, "bias": a.bias,
                "ctrlrange": a.ctrl_range, "forcerange": a.force_range,
                "joint_force_range": model.actuator_force_ranges().get(a.joint).copied().flatten(),
            })
        })
        .collect()
}

fn springs_json(model: &Model) -> Value {
    model.springs().iter().map(|s| json!({"stiffness": s.stiffness, "reference": s.reference})).collect()
}

fn gravcomp_json(model: &Model) -> Value {
    model.gravity_compensation().iter().map(|g| json!({"mass": g.mass, "com": g.com.as_slice()})).collect()
}

fn keyframes_json(model: &Model) -> Value {
    model.keyframes().iter().map(|k| json!({"name": k.name, "q": k.q, "qd": k.qd, "ctrl": k.ctrl})).collect()
}
