//! Workspace hygiene: no algorithm depends on what its `Data` held before. A second call gives
//! the same bits as the first; a workspace filled with NaN, or left dirty by every other
//! algorithm at another state, gives the same bits as a fresh one.

mod hygiene;
use hygiene::{models_with_couplings, outputs, states, State, Workspace, ALGORITHMS};

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Runs `check(name, model, s)` for every algorithm, model and state and reports every failure
/// at once.
fn for_all(mut check: impl FnMut(&str, &armdyn::Model, &State) -> Option<String>) {
    let mut failures = Vec::new();
    for model in models_with_couplings() {
        for s in states(&model, 3, 3) {
            for name in ALGORITHMS {
                if let Some(msg) = check(name, &model, &s) {
                    failures.push(format!("{name} on {} (nv = {}): {msg}", model.name, model.nv()));
                }
            }
        }
    }
    failures.dedup();
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

fn compare(what: &str, reference: &[f64], got: &[f64]) -> Option<String> {
    if bits(reference) == bits(got) {
        return None;
    }
    let k = reference.iter().zip(got).position(|(a, b)| a.to_bits() != b.to_bits()).unwrap_or(0);
    Some(format!(
        "{what}: entry {k} is {:?}, expected {:?} ({} vs {} entries)",
        got.get(k),
        reference.get(k),
        got.len(),
        reference.len()
    ))
}

#[test]
fn results_are_finite() {
    for_all(|name, model, s| {
        let out = outputs(name, model, &mut Workspace::new(model), s);
        let bad = out.iter().position(|x| !x.is_finite());
        bad.map(|k| format!("entry {k} of {} is {}", out.len(), out[k]))
    });
}

#[test]
fn calling_twice_gives_identical_bits() {
    for_all(|name, model, s| {
        let mut data = Workspace::new(model);
        let first = outputs(name, model, &mut data, s);
        let second = outputs(name, model, &mut data, s);
        compare("second call (expected: the first call)", &first, &second)
    });
}

#[test]
fn nan_filled_workspace_gives_identical_bits() {
    for_all(|name, model, s| {
        let fresh = outputs(name, model, &mut Workspace::new(model), s);
        let mut data = Workspace::new(model);
        data.data.fill_nan();
        data.derivatives.fill_nan();
        compare("NaN-filled workspace (expected: a fresh one)", &fresh, &outputs(name, model, &mut data, s))
    });
}

#[test]
fn workspace_dirtied_by_every_algorithm_gives_identical_bits() {
    for_all(|name, model, s| {
        let fresh = outputs(name, model, &mut Workspace::new(model), s);
        let mut data = Workspace::new(model);
        // Every algorithm at another state first, this one last of all.
        let other = &states(model, 99, 1)[0];
        for prior in ALGORITHMS {
            outputs(prior, model, &mut data, other);
        }
        compare("dirty workspace (expected: a fresh one)", &fresh, &outputs(name, model, &mut data, s))
    });
}
