//! The Euler–Lagrange route on Pinocchio's reference robots, each loaded from its URDF in
//! `crates/armdyn/robots/` with `armdyn::load_model`: M, C, g, C q̇ + g, aba and
//! aba_viscous, K and P against the reference JSON, case by case.

use armdyn::load_model;

mod common;
mod lagrange_support;

#[test]
fn pinocchio_reference_robots_loaded_from_urdf() {
    let mut cases = 0;
    for (name, urdf, json) in lagrange_support::robots() {
        let path = urdf.to_str().expect("UTF-8 path");
        let model = load_model(path).unwrap_or_else(|e| panic!("{name}: cannot load {path}: {e}"));
        cases += lagrange_support::check_lagrange_against_reference(&model, &json);
    }
    assert!(cases >= 200, "only {cases} reference cases checked");
}
