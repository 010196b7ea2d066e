//! The numbers, vectors and matrices of the reference JSON files; anything else panics naming
//! it. Shared with the CLI's tests (`#[path]`).
#![allow(dead_code)]

use serde_json::Value;

/// A number.
pub fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// An array of numbers.
pub fn vector(v: &Value) -> Vec<f64> {
    v.as_array().unwrap_or_else(|| panic!("not an array: {v}")).iter().map(num).collect()
}

/// An array of rows, each an array of numbers.
pub fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap_or_else(|| panic!("not an array: {v}")).iter().map(vector).collect()
}

/// Every number of `v` in order: nested arrays flattened, an object's values in its key order.
pub fn numbers(v: &Value) -> Vec<f64> {
    fn flat(v: &Value, out: &mut Vec<f64>) {
        match v {
            Value::Array(a) => a.iter().for_each(|x| flat(x, out)),
            Value::Object(o) => o.values().for_each(|x| flat(x, out)),
            x => out.push(num(x)),
        }
    }
    let mut out = Vec::new();
    flat(v, &mut out);
    out
}
