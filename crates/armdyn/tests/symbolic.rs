//! The symbolic engine: the lecture's closed forms for the two-link arm, symbolically; the
//! numeric closed forms of real arms and random trees against the recursive algorithms.

use armdyn::symbolic::{self, closed_form, parse_expression, state_values, sym_model, Symbols};
use armdyn::symbolic::{render, Style};
use armdyn::{builtin, load_model, Data, Friction};

/// Closed forms evaluated against the recursive algorithms: rounding of sums of a few hundred
/// terms of size ~ the largest inertia.
const TOL: f64 = 1e-9;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn planar2_prints_as_the_lecture_writes_it() {
    let params = builtin::PlanarParams::default();
    let model = builtin::planar2(&params).unwrap();
    let sym = sym_model(&model, &Symbols::Planar(params), false);
    let cf = closed_form(&sym, Friction::None).unwrap();
    let t = |p: &symbolic::Poly| render(p, &sym, Style::Text);
    assert_eq!(t(&cf.m[0][0]), "m1 L1² + m2 (L1² + L2² + 2 L1 L2 c2) + I1 + I2");
    assert_eq!(t(&cf.m[0][1]), "m2 (L2² + L1 L2 c2) + I2");
    assert_eq!(t(&cf.m[1][1]), "m2 L2² + I2");
    assert_eq!(t(&cf.c[0][0]), "−m2 L1 L2 s2 qd2");
    assert_eq!(t(&cf.c[0][1]), "−m2 L1 L2 s2 (qd1 + qd2)");
    assert_eq!(t(&cf.c[1][0]), "m2 L1 L2 s2 qd1");
    assert_eq!(t(&cf.c[1][1]), "0");
    assert_eq!(t(&cf.g[0]), "m1 L1 g c1 + m2 (L1 g c1 + L2 g c12)");
    assert_eq!(t(&cf.g[1]), "m2 L2 g c12");
    for row in cf.m.iter().chain(&cf.c) {
        for p in row {
            assert_eq!(&parse_expression(&sym, &render(p, &sym, Style::Sympy)).unwrap(), p);
        }
    }
}

#[test]
fn planar2_symbols_give_the_lecture_closed_forms() {
    let params = builtin::PlanarParams::default();
    let model = builtin::planar2(&params).unwrap();
    let sym = sym_model(&model, &Symbols::Planar(params), false);
    assert_eq!(sym.ring.params, ["m1", "m2", "L1", "L2", "I1", "I2", "g"]);
    let cf = closed_form(&sym, Friction::None).unwrap();
    let p = |s: &str| parse_expression(&sym, s).unwrap();
    let h = "m2*L1*L2*sin(q2)";
    assert_eq!(cf.m[0][0], p("m1*L1**2 + m2*(L1**2 + L2**2 + 2*L1*L2*cos(q2)) + I1 + I2"));
    assert_eq!(cf.m[0][1], p("m2*(L2**2 + L1*L2*cos(q2)) + I2"));
    assert_eq!(cf.m[1][0], cf.m[0][1]);
    assert_eq!(cf.m[1][1], p("m2*L2**2 + I2"));
    assert_eq!(cf.c[0][0], p(&format!("-{h}*qd2")));
    assert_eq!(cf.c[0][1], p(&format!("-{h}*(qd1 + qd2)")));
    assert_eq!(cf.c[1][0], p(&format!("{h}*qd1")));
    assert!(cf.c[1][1].is_zero());
    assert_eq!(cf.g[0], p("(m1 + m2)*g*L1*cos(q1) + m2*g*L2*cos(q1 + q2)"));
    assert_eq!(cf.g[1], p("m2*g*L2*cos(q1 + q2)"));
    let tau1 = format!(
        "(m1*L1**2 + m2*(L1**2 + L2**2 + 2*L1*L2*cos(q2)) + I1 + I2)*qdd1 + (m2*(L2**2 + L1*L2*cos(q2)) + I2)*qdd2 \
         - {h}*qd2*qd1 - {h}*(qd1 + qd2)*qd2 + (m1 + m2)*g*L1*cos(q1) + m2*g*L2*cos(q1 + q2)"
    );
    assert_eq!(cf.tau[0], p(&tau1));
    assert_eq!(cf.tau[1], p(&format!("(m2*(L2**2 + L1*L2*cos(q2)) + I2)*qdd1 + (m2*L2**2 + I2)*qdd2 + {h}*qd1**2 + m2*g*L2*cos(q1 + q2)")));
}

/// Compares the numeric closed forms with crba, coriolis, gravity and rnea at random states.
fn check_numeric(spec: &str, friction: Friction, states: usize) {
    let model = load_model(spec).unwrap();
    let sym = sym_model(&model, &Symbols::Numeric, friction != Friction::None);
    assert!(sym.ring.params.is_empty());
    let cf = closed_form(&sym, friction).unwrap();
    let n = model.nv();
    let mut data = Data::new(&model);
    let mut seed = 7u64;
    for _ in 0..states {
        let q: Vec<f64> = (0..n).map(|_| 3.0 * lcg(&mut seed)).collect();
        let qd: Vec<f64> = (0..n).map(|_| 2.0 * lcg(&mut seed)).collect();
        let qdd: Vec<f64> = (0..n).map(|_| 2.0 * lcg(&mut seed)).collect();
        let v = state_values(&sym, &q, &qd, &qdd);
        let m = armdyn::crba(&model, &mut data, &q).unwrap().clone();
        let c = armdyn::coriolis(&model, &mut data, &q, &qd).unwrap().clone();
        let g = armdyn::gravity(&model, &mut data, &q).unwrap().clone();
        let tau = armdyn::rnea(&model, &mut data, &q, &qd, &qdd, friction).unwrap().clone();
        for i in 0..n {
            for j in 0..n {
                assert!((cf.m[i][j].eval(&v) - m[(i, j)]).abs() < TOL, "{spec} M[{i}][{j}]");
                assert!((cf.c[i][j].eval(&v) - c[(i, j)]).abs() < TOL, "{spec} C[{i}][{j}]");
            }
            assert!((cf.g[i].eval(&v) - g[i]).abs() < TOL, "{spec} g[{i}]");
            assert!(
                (cf.tau[i].eval(&v) - tau[i]).abs() < TOL,
                "{spec} tau[{i}]: {} vs {}",
                cf.tau[i].eval(&v),
                tau[i]
            );
        }
    }
}

#[test]
fn numeric_closed_forms_of_puma560_match_the_recursive_algorithms() {
    check_numeric("puma560", Friction::Full, 5);
}

#[test]
fn numeric_closed_forms_of_ur5_match_the_recursive_algorithms() {
    check_numeric("ur5", Friction::Full, 5);
}

#[test]
fn numeric_closed_forms_of_panda_match_the_recursive_algorithms() {
    check_numeric("panda", Friction::Full, 3);
}

#[test]
fn numeric_closed_forms_of_a_random_tree_match_the_recursive_algorithms() {
    check_numeric("random-tree:5:3", Friction::Full, 5);
    check_numeric("planar3:b=0.2,fc=0.1", Friction::Full, 5);
}

#[test]
fn an_arm_too_large_to_expand_is_refused_with_a_typed_error() {
    let model = load_model("planar40").unwrap();
    let sym = sym_model(&model, &Symbols::Numeric, false);
    match closed_form(&sym, Friction::None) {
        Err(armdyn::Error::Symbolic(e)) => assert!(
            matches!(
                *e,
                armdyn::error::SymbolicError::TooMuchWork { .. }
                    | armdyn::error::SymbolicError::TooManyTerms { .. }
            ),
            "{e:?}"
        ),
        other => panic!("planar40 expanded: {:?}", other.map(|_| ())),
    }
}

#[test]
fn bad_expressions_are_typed_errors() {
    let model = builtin::planar2(&Default::default()).unwrap();
    let sym = sym_model(&model, &Symbols::Numeric, false);
    use armdyn::error::SymbolicError;
    let err = |s: &str| match parse_expression(&sym, s) {
        Err(armdyn::Error::Symbolic(e)) => *e,
        other => panic!("'{s}' read as {other:?}"),
    };
    assert!(matches!(err("q1 + 1"), SymbolicError::Parse { position: 0, .. }));
    assert!(matches!(err("cos(q1"), SymbolicError::Parse { .. }));
    assert!(matches!(err("m7*qd1"), SymbolicError::UnknownName { ref name, .. } if name == "m7"));
    assert!(matches!(err("qd1/qd2"), SymbolicError::Parse { .. }));
    assert!(matches!(err("qd1**99"), SymbolicError::Parse { .. }));
    assert!(matches!(err("qd3"), SymbolicError::UnknownName { .. }));
    assert_eq!(
        parse_expression(&sym, "sin(2*q1)").unwrap(),
        parse_expression(&sym, "2*sin(q1)*cos(q1)").unwrap()
    );
    assert_eq!(
        parse_expression(&sym, "cos(q1 - q2)").unwrap(),
        parse_expression(&sym, "cos(q1)*cos(q2) + sin(q1)*sin(q2)").unwrap()
    );
}
