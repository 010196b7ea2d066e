//! Time series read from CSV: torques `t,tau_<joint>...` (linear interpolation) and reference
//! trajectories `t,q_<joint>...` (natural cubic spline, so q̇_ref and q̈_ref exist).

use crate::error::{Error, Result, TableProblem};
use crate::model::Model;

/// Samples of one value per joint at increasing times, parsed from a CSV with header
/// `t,<prefix>_<joint>...`. Columns may come in any order; every joint appears exactly once.
#[derive(Clone, Debug, PartialEq)]
struct JointTable {
    /// Sample times (s), strictly increasing.
    times: Vec<f64>,
    /// Values, row-major: `values[r * nv + joint]`.
    values: Vec<f64>,
    nv: usize,
}

/// Parses a joint table. `source` names the file in errors; `prefix` is `tau` or `q`.
fn parse_table(text: &str, source: &str, model: &Model, prefix: &str) -> Result<JointTable> {
    parse_named(text, source, &model.joint_names(), prefix)
}

/// Parses a table of one value per name (joints, or actuators for `ctrl`).
fn parse_named(text: &str, source: &str, names_expected: &[&str], prefix: &str) -> Result<JointTable> {
    let columns: Vec<String> = names_expected.iter().map(|j| format!("{prefix}_{j}")).collect();
    parse_columns(text, source, &columns, names_expected)
}

/// Parses a table with header `t` and the columns `columns` (any order, each once); `labels[k]`
/// names column k's joint (or component) in errors.
fn parse_columns(text: &str, source: &str, columns: &[String], labels: &[&str]) -> Result<JointTable> {
    let nv = columns.len();
    let err = |line: usize, problem: TableProblem| Error::parse(source, Some(line), problem);
    let (header_line, CsvRow { fields: names, .. }, rows) = csv_rows(text, source)?;
    if names[0] != "t" {
        return Err(err(header_line, TableProblem::FirstColumn { found: names[0].into() }));
    }
    let mut column_of = vec![0usize; names.len()];
    let mut seen = vec![false; nv];
    let expected = || columns.to_vec();
    let index: std::collections::HashMap<&str, usize> =
        columns.iter().enumerate().map(|(k, c)| (c.as_str(), k)).collect();
    for (c, name) in names.iter().enumerate().skip(1) {
        let Some(j) = index.get(name).copied() else {
            let problem =
                TableProblem::UnknownColumn { column: c + 1, name: name.to_string(), expected: expected() };
            return Err(err(header_line, problem));
        };
        if seen[j] {
            return Err(err(header_line, TableProblem::DuplicateColumn { name: name.to_string() }));
        }
        seen[j] = true;
        column_of[c] = j;
    }
    if let Some(j) = seen.iter().position(|s| !s) {
        let (column, joint) = (columns[j].clone(), labels[j].to_string());
        return Err(err(
            header_line,
            TableProblem::MissingJointColumn { column, joint, expected: expected() },
        ));
    }
    let mut times = Vec::new();
    let mut values = Vec::new();
    for (line, CsvRow { fields, .. }) in rows {
        if fields.len() != names.len() {
            return Err(err(line, TableProblem::FieldCount { got: fields.len(), header: names.len() }));
        }
        let start = values.len();
        values.resize(start + nv, 0.0);
        for (c, f) in fields.iter().enumerate() {
            let v: f64 = f.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| {
                err(line, TableProblem::NotAFiniteNumber { column: names[c].into(), text: f.to_string() })
            })?;
            if c == 0 {
                if let Some(&last) = times.last() {
                    if v <= last {
                        return Err(err(line, TableProblem::TimeNotAfter { t: v, previous: last }));
                    }
                }
                times.push(v);
            } else {
                values[start + column_of[c]] = v;
            }
        }
    }
    if times.is_empty() {
        return Err(err(header_line, TableProblem::NoRows));
    }
    Ok(JointTable { times, values, nv })
}

/// A line of a CSV table: its text (trimmed) and its comma-separated fields (each trimmed).
pub(super) struct CsvRow<'a> {
    pub text: &'a str,
    pub fields: Vec<&'a str>,
}

/// Splits CSV text into its header and rows, each with its line number (from 1): blank lines
/// and lines starting with `#` are skipped, and so is a byte-order mark before the header (as
/// editors on Windows write; URDF accepts it too).
///
/// # Errors
/// [`TableProblem::Empty`] when there is no header.
pub(super) fn csv_rows<'a>(
    text: &'a str,
    source: &str,
) -> Result<(usize, CsvRow<'a>, impl Iterator<Item = (usize, CsvRow<'a>)>)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
        .map(|(k, text)| (k, CsvRow { text, fields: text.split(',').map(str::trim).collect() }));
    let (header_line, header) = rows.next().ok_or_else(|| Error::parse(source, None, TableProblem::Empty))?;
    Ok((header_line, header, rows))
}

fn read_file(path: &str) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::io(path, &e))
}

/// Index of the segment `[t_i, t_{i+1}]` holding `t`, for `times[0] ≤ t < times[last]`.
#[inline]
fn segment(times: &[f64], t: f64) -> usize {
    (times.partition_point(|&x| x <= t) - 1).min(times.len() - 2)
}

/// A torque time series `τ(t)` per joint, linearly interpolated between samples and held
/// constant before the first and after the last sample.
///
/// ```text
/// τ(t) = τ_i + (t − t_i) / (t_{i+1} − t_i) · (τ_{i+1} − τ_i),   t_i ≤ t ≤ t_{i+1}
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueSeries {
    table: JointTable,
}

impl TorqueSeries {
    /// Parses CSV text with header `t,tau_<joint>...` (joint names as in the model, any column
    /// order, every joint once), one row per time, times strictly increasing. Blank lines and
    /// lines starting with `#` are skipped. `source` names the text in errors.
    ///
    /// # Errors
    /// [`Error::Parse`] with the line number: a header that does not name every joint exactly
    /// once, a row of the wrong width, a non-finite number, times not increasing, no rows.
    ///
    /// ```
    /// use armdyn::{builtin, simulate::TorqueSeries};
    /// let model = builtin::planar2(&Default::default()).unwrap();
    /// let s = TorqueSeries::from_csv("t,tau_joint2,tau_joint1\n0,0,1\n1,2,3\n", "mem", &model).unwrap();
    /// let mut tau = [0.0; 2];
    /// s.eval(0.5, &mut tau);
    /// assert_eq!(tau, [2.0, 1.0]);
    /// ```
    pub fn from_csv(text: &str, source: &str, model: &Model) -> Result<Self> {
        Ok(Self { table: parse_table(text, source, model, "tau")? })
    }
    /// Parses CSV text with header `t,<prefix>_<name>...`, one column per name of `names`
    /// (actuator controls: `ctrl` and the actuator names), interpolated as torques are.
    ///
    /// # Errors
    /// As [`TorqueSeries::from_csv`].
    pub fn from_csv_named(text: &str, source: &str, names: &[&str], prefix: &str) -> Result<Self> {
        Ok(Self { table: parse_named(text, source, names, prefix)? })
    }
    /// Parses CSV text with header `t` and exactly the columns `columns` (any order), as the
    /// wrench series (`fx` … `nz`).
    pub(super) fn from_csv_columns(text: &str, source: &str, columns: &[&str]) -> Result<Self> {
        let owned: Vec<String> = columns.iter().map(|c| c.to_string()).collect();
        Ok(Self { table: parse_columns(text, source, &owned, columns)? })
    }
    /// Reads and parses a CSV file (see [`TorqueSeries::from_csv`]).
    ///
    /// # Errors
    /// [`Error::Io`] if unreadable, else as [`TorqueSeries::from_csv`].
    pub fn from_csv_file(path: &str, model: &Model) -> Result<Self> {
        Self::from_csv(&read_file(path)?, path, model)
    }
    /// The number of joints (columns).
    pub fn nv(&self) -> usize {
        self.table.nv
    }
    /// Writes `τ(t)` into `tau` (length nv). Allocates nothing.
    pub fn eval(&self, t: f64, tau: &mut [f64]) {
        let JointTable { times, values, nv } = &self.table;
        let nv = *nv;
        let last = times.len() - 1;
        if times.len() == 1 || t <= times[0] {
            tau.copy_from_slice(&values[..nv]);
        } else if t >= times[last] {
            tau.copy_from_slice(&values[last * nv..]);
        } else {
            let i = segment(times, t);
            let s = (t - times[i]) / (times[i + 1] - times[i]);
            for j in 0..nv {
                let (a, b) = (values[i * nv + j], values[(i + 1) * nv + j]);
                tau[j] = a + s * (b - a);
            }
        }
    }
}

/// A reference trajectory `q_ref(t)` per joint through CSV samples, interpolated by a natural
/// cubic spline (C², zero second derivative at both ends), which gives `q̇_ref` and `q̈_ref`
/// analytically. Before the first sample and after the last the reference holds the end
/// position with zero velocity and acceleration.
///
/// ```text
/// on [t_i, t_{i+1}], h = t_{i+1} − t_i, A = (t_{i+1} − t)/h, B = 1 − A, m = q̈ at the knots:
/// q   = A q_i + B q_{i+1} + ((A³ − A) m_i + (B³ − B) m_{i+1}) h²/6
/// q̇   = (q_{i+1} − q_i)/h − (3A² − 1) h m_i / 6 + (3B² − 1) h m_{i+1} / 6
/// q̈   = A m_i + B m_{i+1}
/// h_{i−1} m_{i−1} + 2 (h_{i−1} + h_i) m_i + h_i m_{i+1} = 6 (Δq_i / h_i − Δq_{i−1} / h_{i−1}),  m_0 = m_N = 0
/// ```
/// (Press et al., *Numerical Recipes*, §3.3.)
#[derive(Clone, Debug, PartialEq)]
pub struct SplineReference {
    table: JointTable,
    /// Second derivatives at the knots, row-major like the values.
    m: Vec<f64>,
}

impl SplineReference {
    /// Parses CSV text with header `t,q_<joint>...` (rules as [`TorqueSeries::from_csv`]) and
    /// fits the spline. Needs at least two rows.
    ///
    /// # Errors
    /// As [`TorqueSeries::from_csv`], and fewer than two rows.
    pub fn from_csv(text: &str, source: &str, model: &Model) -> Result<Self> {
        let table = parse_table(text, source, model, "q")?;
        if table.times.len() < 2 {
            return Err(Error::parse(source, None, TableProblem::ReferenceTooShort));
        }
        Ok(Self::fit(table))
    }
    /// Reads and parses a CSV file (see [`SplineReference::from_csv`]).
    ///
    /// # Errors
    /// [`Error::Io`] if unreadable, else as [`SplineReference::from_csv`].
    pub fn from_csv_file(path: &str, model: &Model) -> Result<Self> {
        Self::from_csv(&read_file(path)?, path, model)
    }
    /// The spline through `values` (row-major, `width` per sample) at the strictly increasing
    /// `times` (at least two), for other tables than joint values (the task-space targets).
    pub(super) fn through(times: Vec<f64>, values: Vec<f64>, width: usize) -> Self {
        Self::fit(JointTable { times, values, nv: width })
    }
    /// Fits the natural spline by the Thomas algorithm on the tridiagonal system above.
    fn fit(table: JointTable) -> Self {
        let (t, y, nv) = (&table.times, &table.values, table.nv);
        let n = t.len();
        let mut m = vec![0.0; n * nv];
        let mut c_prime = vec![0.0; n];
        let mut d_prime = vec![0.0; n];
        for j in 0..nv {
            // Interior rows i = 1..n−2; m_0 = m_{n−1} = 0.
            for i in 1..n - 1 {
                let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
                let rhs = 6.0
                    * ((y[(i + 1) * nv + j] - y[i * nv + j]) / h1
                        - (y[i * nv + j] - y[(i - 1) * nv + j]) / h0);
                let (a, b, c) =
                    (if i > 1 { h0 } else { 0.0 }, 2.0 * (h0 + h1), if i < n - 2 { h1 } else { 0.0 });
                let denom = b - a * c_prime[i - 1];
                c_prime[i] = c / denom;
                d_prime[i] = (rhs - a * d_prime[i - 1]) / denom;
            }
            for i in (1..n - 1).rev() {
                let next = if i < n - 2 { m[(i + 1) * nv + j] } else { 0.0 };
                m[i * nv + j] = d_prime[i] - c_prime[i] * next;
            }
        }
        Self { table, m }
    }
    /// The number of joints.
    pub fn nv(&self) -> usize {
        self.table.nv
    }
    /// The time span `(first, last)` of the samples (s).
    pub fn span(&self) -> (f64, f64) {
        (self.table.times[0], *self.table.times.last().unwrap_or(&0.0))
    }
    /// Writes `q_ref(t)`, `q̇_ref(t)`, `q̈_ref(t)` (each of length nv). Allocates nothing.
    pub fn eval(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let JointTable { times, values: y, nv } = &self.table;
        let nv = *nv;
        let last = times.len() - 1;
        if t < times[0] || t > times[last] {
            let r = if t < times[0] { 0 } else { last };
            q.copy_from_slice(&y[r * nv..(r + 1) * nv]);
            qd.fill(0.0);
            qdd.fill(0.0);
            return;
        }
        let i = segment(times, t);
        let h = times[i + 1] - times[i];
        let a = (times[i + 1] - t) / h;
        let b = 1.0 - a;
        for j in 0..nv {
            let (y0, y1) = (y[i * nv + j], y[(i + 1) * nv + j]);
            let (m0, m1) = (self.m[i * nv + j], self.m[(i + 1) * nv + j]);
            q[j] = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
            qd[j] = (y1 - y0) / h - (3.0 * a * a - 1.0) * h * m0 / 6.0 + (3.0 * b * b - 1.0) * h * m1 / 6.0;
            qdd[j] = a * m0 + b * m1;
        }
    }
}
