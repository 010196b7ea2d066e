//! Parsing one `armdyn eval` input line into a state (the JSON Lines contract of `eval.rs`).
//!
//! Its own file, free of the rest of the binary, so that the fuzz target `eval_line` and the
//! replay of its findings (`tests/fuzz_regressions.rs`) run this very code.

use armdyn::batch::State;
use armdyn::Model;
use serde::{Deserialize, Deserializer};

/// One input line as written by the user.
#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a JSON object {\"q\": [...], \"qd\": [...], \"qdd\": [...], \"tau\": [...], \"fext\": [[...], ...]}"
)]
struct InputLine {
    q: Vec<f64>,
    #[serde(default, deserialize_with = "some_vector")]
    qd: Option<Vec<f64>>,
    #[serde(default, deserialize_with = "some_vector")]
    qdd: Option<Vec<f64>>,
    #[serde(default, deserialize_with = "some_vector")]
    tau: Option<Vec<f64>>,
    #[serde(default, deserialize_with = "some_forces")]
    fext: Option<Vec<[f64; 6]>>,
}

/// One input line: the state and the external forces, one `[f_x, f_y, f_z, n_x, n_y, n_z]` per
/// joint (force first, in the joint's frame about its origin, Pinocchio's `fext`), when given.
pub struct Line {
    /// The state.
    pub state: State,
    /// `fext`, as written (its length is checked by the library).
    pub fext: Option<Vec<[f64; 6]>>,
}

/// Deserializes a present `fext` as a list of 6-vectors (`null` is an error).
fn some_forces<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<[f64; 6]>>, D::Error> {
    Vec::<[f64; 6]>::deserialize(d).map(Some)
}

/// Deserializes a present key as a vector, so that `null` is an error rather than "absent".
fn some_vector<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<f64>>, D::Error> {
    Vec::<f64>::deserialize(d).map(Some)
}

/// Parses one line (without its line break) into a state; `qd` defaults to zeros (nv of them).
/// A line with `fext` is an error here: [`parse_line`] reads it. (The fuzz target `eval_line`
/// and its replay call this; the binary calls [`parse_line`].)
#[allow(dead_code)]
pub fn parse_state(model: &Model, line: &[u8]) -> Result<State, String> {
    match parse_line(model, line)? {
        Line { state, fext: None } => Ok(state),
        Line { fext: Some(_), .. } => Err("fext is read by parse_line only".into()),
    }
}

/// Parses one line (without its line break) into a state and its external forces; `qd`
/// defaults to zeros (nv of them).
pub fn parse_line(model: &Model, line: &[u8]) -> Result<Line, String> {
    if line.iter().all(u8::is_ascii_whitespace) {
        return Err("empty line: each line must be one JSON object such as {\"q\": [0.1, 0.2]} \
                    (blank lines are not skipped, so that output line k answers input line k)"
            .into());
    }
    // serde would also accept a list of the fields in order (`[[0.1, 0.2]]`): only objects.
    if line.iter().find(|b| !b.is_ascii_whitespace()) != Some(&b'{') {
        let column = line.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(0) + 1;
        return Err(format!("column {column}: expected a JSON object such as {{\"q\": [0.1, 0.2]}}"));
    }
    let input: InputLine = serde_json::from_slice(line).map_err(|e| json_error(&e, line))?;
    let qd = input.qd.unwrap_or_else(|| vec![0.0; model.nv()]);
    Ok(Line { state: State { q: input.q, qd, qdd: input.qdd, tau: input.tau }, fext: input.fext })
}

/// Describes a JSON error by its column and message, without serde's "at line 1 column c".
fn json_error(e: &serde_json::Error, line: &[u8]) -> String {
    let full = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    let message = full.strip_suffix(&suffix).unwrap_or(&full);
    let column = e.column();
    // JSON has no NaN or Infinity: say so rather than only "expected value".
    // (lowercase `nan` fails at its 'a', where serde_json found no `null`: look one back too)
    let from = |k: usize| String::from_utf8_lossy(line.get(k..).unwrap_or_default()).to_lowercase();
    let looks_nan = |r: String| {
        let r = r.trim_start_matches(['-', '+']);
        r.starts_with("nan") || r.starts_with("inf")
    };
    let at = column.saturating_sub(1);
    let start =
        if looks_nan(from(at)) { Some(column) } else { looks_nan(from(at.saturating_sub(1))).then_some(at) };
    if let (true, Some(column)) = (e.is_syntax(), start) {
        return format!(
            "column {column}: NaN and infinite values are not allowed (inputs must be finite numbers; \
             JSON has no NaN or Infinity)"
        );
    }
    format!("column {column}: {message}")
}
