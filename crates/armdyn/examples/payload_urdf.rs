//! Writes a built-in arm's URDF carrying a tool: the payload as a link of its own, fixed to a
//! frame (`armdyn::loaders::urdf_payload::with_payload_link`), for payload-estimation
//! walk-throughs.
//!
//! ```text
//! cargo run --release --example payload_urdf -- ur5 tool0 1.2 0.03,-0.02,0.08 4e-3,2e-4,-3e-4,5e-3,1e-4,3e-3 examples/ur5_tool.urdf
//! ```
//!
//! (model, frame, mass in kg, centre of mass in the frame in m, inertia about the centre of
//! mass ixx,ixy,ixz,iyy,iyz,izz in kg·m², output file; this is how `examples/ur5_tool.urdf` was
//! made). The arm with the payload is checked to load as `Model::with_payload` of the same tool.

use armdyn::spatial::{Mat3, Vec3};

fn numbers(s: &str, count: usize) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    let v: Vec<f64> = s.split(',').map(|x| x.trim().parse()).collect::<Result<_, _>>()?;
    if v.len() != count {
        return Err(format!("'{s}': expected {count} comma-separated numbers").into());
    }
    Ok(v)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [name, frame, mass, com, inertia, out] = args.as_slice() else {
        return Err(
            "usage: payload_urdf MODEL FRAME MASS CX,CY,CZ IXX,IXY,IXZ,IYY,IYZ,IZZ OUTPUT.urdf".into()
        );
    };
    let robot =
        armdyn::builtin::robots::find(name).ok_or_else(|| format!("'{name}' is not a built-in arm"))?;
    let mass: f64 = mass.parse()?;
    let c = numbers(com, 3)?;
    let i = numbers(inertia, 6)?;
    let com = Vec3::new(c[0], c[1], c[2]);
    let inertia = Mat3::new(i[0], i[1], i[2], i[1], i[3], i[4], i[2], i[4], i[5]);
    let arm = armdyn::load_model(name)?;
    let expected = arm.with_payload(frame, mass, com, inertia)?;
    let text = armdyn::loaders::urdf_payload::with_payload_link(
        robot.urdf, name, frame, "tool", mass, com, inertia,
    )?;
    let written = armdyn::loaders::urdf::from_str(&text, out)?;
    let same = written.joints().iter().zip(expected.joints()).all(|(a, b)| {
        let (pa, pb) = (
            armdyn::algorithms::regressor::body_parameters(&a.body),
            armdyn::algorithms::regressor::body_parameters(&b.body),
        );
        pa.iter().zip(&pb).all(|(x, y)| (x - y).abs() <= 1e-12 * (1.0 + y.abs()))
    });
    if !same {
        return Err("the written URDF does not load as the arm with the payload".into());
    }
    std::fs::write(out, text)?;
    println!("wrote {out}: {name} carrying {mass} kg on {frame} (a link 'tool' fixed there)");
    Ok(())
}
