//! `armdyn info`: describe a model as a person (or, with `--json`, a program) wants to read it.
//!
//! Joints in model order (depth-first from the root, children in document order) with type,
//! parent, axis, limits, friction and armature; the body each joint moves (mass and centre of
//! mass in the joint frame, fixed links merged); total mass; degrees of freedom; warnings from
//! loading (massless ends that make M singular, ignored elements such as `<mimic>` under
//! `--mimic ignore`); the coupled joints (`<mimic>`) with what they follow.

use armdyn::model::Joint;
use armdyn::Model;
use serde_json::{json, Value};

/// Arguments of `armdyn info`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub model: crate::args::ModelArg,
    /// Print JSON instead of text: {"name", "nq", "nv", "nq_full", "nv_full" (every joint counted,
    /// coupled ones included), "couplings": [{"joint", "follows", "multiplier", "offset"}],
    /// "joints": [names in order], "joint_details" (per joint: type, idx_q, idx_v (a coupled
    /// joint: its primary's), idx_q_full, idx_v_full, follows, parent, axis, limits, damping, friction = τ_c⁺ while q̇ > 0,
    /// friction_negative = τ_c⁻ with τ = −τ_c⁻ while q̇ < 0, armature, body mass and com),
    /// "parameters" (the 10·nv dynamic parameters π of the bodies, as `eval --regressor` orders them),
    /// "total_mass", "gravity", "base_link", "warnings"}; for a model that has them (MJCF),
    /// "actuators", "springs", "gravity_compensation", "keyframes".
    #[arg(long)]
    pub json: bool,
}

/// Runs `armdyn info`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let model = args.model.load()?;
    if args.json {
        crate::outln!("{}", serde_json::to_string_pretty(&to_json(&model))?);
    } else {
        crate::out!("{}", to_text(&model));
    }
    Ok(())
}

fn opt(x: Option<f64>) -> Value {
    x.map(Value::from).unwrap_or(Value::Null)
}

fn to_json(model: &Model) -> Value {
    let joints = model.joints();
    let details: Vec<Value> = joints
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let (idx_q_full, idx_v_full) = model.full_index(k);
            let follows = model.coupling_of(&j.name).map(|c| Value::from(c.follows.as_str()));
            json!({
                "name": j.name,
                "type": j.kind.as_str(),
                "kind": j.kind.as_str(),
                "idx_q": j.idx_q,
                "idx_v": j.idx_v,
                "idx_q_full": idx_q_full,
                "idx_v_full": idx_v_full,
                "follows": follows.unwrap_or(Value::Null),
                "parent": j.parent.map(|p| Value::from(joints[p].name.as_str())).unwrap_or(Value::Null),
                "link": j.link,
                "axis": j.axis.as_slice(),
                "lower": opt(j.limits.lower),
                "upper": opt(j.limits.upper),
                "velocity_limit": opt(j.limits.velocity),
                "effort_limit": opt(j.limits.effort),
                "damping": j.damping,
                "friction": j.friction,
                "friction_negative": j.friction_negative,
                "armature": j.armature,
                "body_mass": j.body.mass,
                "body_com": j.body.com().as_slice(),
            })
        })
        .collect();
    let mut out = json!({
        "name": model.name,
        "nq": model.nq(),
        "nv": model.nv(),
        "nq_full": model.nq_full(),
        "nv_full": model.nv_full(),
        "couplings": couplings(model),
        "joints": model.joint_names(),
        "joint_details": details,
        "total_mass": model.total_mass(),
        "gravity": model.gravity().as_slice(),
        "base_link": model.base_link(),
        "warnings": model.warnings(),
        "parameters": armdyn::algorithms::regressor::parameters(model).as_slice(),
    });
    crate::info_extras::add_json(model, &mut out);
    out
}

/// The coupled joints: `[{"joint", "follows", "multiplier", "offset"}]` (q = multiplier · q_follows
/// + offset).
fn couplings(model: &Model) -> Value {
    let rows = model.couplings().iter().map(
        |c| json!({"joint": c.joint, "follows": c.follows, "multiplier": c.multiplier, "offset": c.offset}),
    );
    Value::Array(rows.collect())
}

pub(crate) fn num(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// Coulomb friction: `τ_c` when symmetric, else `τ_c⁺/−τ_c⁻` (the torques while q̇ > 0 and q̇ < 0).
fn coulomb(positive: f64, negative: f64) -> String {
    if positive == negative {
        num(positive)
    } else {
        format!("{}/{}", num(positive), num(-negative))
    }
}

fn vec3(v: &[f64]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

fn limit(x: Option<f64>) -> String {
    x.map(num).unwrap_or_else(|| "-".into())
}

fn to_text(model: &Model) -> String {
    let joints = model.joints();
    let header = [
        "#", "joint", "type", "parent", "axis", "lower", "upper", "velocity", "effort", "damping",
        "friction", "armature",
    ];
    let rows = joint_table(model, header, |k, j| {
        [
            k.to_string(),
            j.name.clone(),
            j.kind.as_str().into(),
            j.parent.map(|p| joints[p].name.clone()).unwrap_or_else(|| format!("({})", model.base_link())),
            vec3(j.axis.as_slice()),
            limit(j.limits.lower),
            limit(j.limits.upper),
            limit(j.limits.velocity),
            limit(j.limits.effort),
            num(j.damping),
            coulomb(j.friction, j.friction_negative),
            num(j.armature),
        ]
    });
    let header = ["#", "joint", "link", "mass (kg)", "centre of mass (m, joint frame)"];
    let bodies = joint_table(model, header, |k, j| {
        [k.to_string(), j.name.clone(), j.link.clone(), num(j.body.mass), vec3(j.body.com().as_slice())]
    });
    let mut out = String::new();
    let dofs = match model.nq() == model.nv() {
        true => model.nv().to_string(),
        false => format!("{} (nq = {})", model.nv(), model.nq()),
    };
    let coupled = match model.couplings().len() {
        0 => String::new(),
        n => format!(
            " ({} joint coordinates, {n} coupled joint{})",
            model.nv_full(),
            if n == 1 { "" } else { "s" }
        ),
    };
    out += &format!(
        "model {}: {} degrees of freedom{}, base link '{}', gravity {} m/s²\n\n",
        model.name,
        dofs,
        coupled,
        model.base_link(),
        vec3(model.gravity().as_slice())
    );
    out += "joints (depth-first from the base; axis in the joint frame; limits in rad or m, rad/s or m/s, N·m or N;\n";
    out += "        damping b: τ = b q̇; friction τ_c: τ = τ_c sign(q̇), or a/b: τ = a while q̇ > 0, b while q̇ < 0;\n";
    out += "        armature added to M's diagonal)\n";
    out += &table(&rows);
    out += "\nbodies (each joint moves its child link and every link fixed to it)\n";
    out += &table(&bodies);
    if model.is_coupled() {
        out += "\ncoupled joints (q = multiplier · q_follows + offset; q̇ = multiplier · q̇_follows;\n";
        out += "        q, q̇, q̈ and τ are the independent joints')\n";
        let mut rows = vec![["joint", "follows", "multiplier", "offset"].map(String::from)];
        for c in model.couplings() {
            rows.push([c.joint.clone(), c.follows.clone(), num(c.multiplier), num(c.offset)]);
        }
        out += &table(&rows);
    }
    out += &format!("\ntotal mass: {} kg\n", num(model.total_mass()));
    out += &crate::info_extras::text(model, num, table::<7>, table::<4>);
    if model.warnings().is_empty() {
        out += "warnings: none\n";
    } else {
        out += "warnings:\n";
        for w in model.warnings() {
            out += &format!("  - {w}\n");
        }
    }
    out
}

/// The rows of a table of the joints: `header`, then `cells(k, joint)` of each joint in order.
fn joint_table<const N: usize>(
    model: &Model,
    header: [&str; N],
    cells: impl Fn(usize, &Joint) -> [String; N],
) -> Vec<[String; N]> {
    let rows = model.joints().iter().enumerate().map(|(k, j)| cells(k, j));
    std::iter::once(header.map(String::from)).chain(rows).collect()
}

/// Left-aligned columns separated by two spaces.
pub(crate) fn table<const N: usize>(rows: &[[String; N]]) -> String {
    let mut width = [0usize; N];
    for r in rows {
        for (c, cell) in r.iter().enumerate() {
            width[c] = width[c].max(cell.chars().count());
        }
    }
    let mut out = String::new();
    for r in rows {
        let mut line = String::from("  ");
        for (c, cell) in r.iter().enumerate() {
            line += cell;
            if c + 1 < N {
                line += &" ".repeat(width[c] - cell.chars().count() + 2);
            }
        }
        out += line.trim_end();
        out += "\n";
    }
    out
}
