//! Reading back a trajectory CSV in the layout `armdyn simulate` writes, for a page:
//!
//! ```text
//! t,q_<joint>...,qd_<joint>...,tau_<joint>...,kinetic_energy,potential_energy,energy
//! ```
//!
//! `t` and a `q_<joint>` for every joint of the model are required; the `qd_`, `tau_` groups and
//! the two energies are plotted when present (a group is all there or not at all); other columns
//! are ignored. Every row is read and checked (its width, finite numbers, increasing times);
//! the file is streamed, keeping only evenly spaced rows, so a long run takes little memory.

use std::io::BufRead;
use std::path::Path;

use armdyn::error::{ParseCause, TableProblem};
use armdyn::{Error, Model};

use crate::motion::{Columns, Motion};

/// The joint-value groups, in the order of [`Motion`]'s fields.
const GROUPS: [&str; 3] = ["q", "qd", "tau"];

/// Reads the trajectory CSV at `path` for `model`, keeping at most `max_frames` + 1 evenly spaced
/// rows (see [`crate::display_rows`]).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; [`Error::Parse`] naming the file, the line and
/// the [`TableProblem`]: an empty file, no `t` column, a column given twice, a missing
/// `q_<joint>` column (a trajectory of another model) or a partial `qd_`/`tau_` group, a row of
/// another width than the header, a cell that is not a finite number, a time not after the
/// previous one, no data rows.
pub fn read_trajectory(path: &Path, model: &Model, max_frames: usize) -> Result<Motion, Error> {
    let file = path.display().to_string();
    let io = |e: std::io::Error| Error::Io { path: file.clone(), kind: e.kind(), message: e.to_string() };
    let reader = std::io::BufReader::new(std::fs::File::open(path).map_err(io)?);
    let err = |line: usize, problem: TableProblem| Error::Parse {
        file: file.clone(),
        line: Some(line),
        cause: Box::new(ParseCause::from(problem)),
    };
    let mut lines = reader.lines().enumerate().map(|(k, l)| (k + 1, l));
    let (header_line, header) = loop {
        match lines.next() {
            None => return Err(err(1, TableProblem::Empty)),
            Some((k, l)) => {
                let l = l.map_err(io)?;
                if !l.trim().is_empty() {
                    break (k, l);
                }
            }
        }
    };
    let names: Vec<String> =
        header.trim_start_matches('\u{feff}').split(',').map(|c| c.trim().to_string()).collect();
    for (k, name) in names.iter().enumerate() {
        if names[..k].contains(name) {
            return Err(err(header_line, TableProblem::DuplicateColumn { name: name.clone() }));
        }
    }
    let column = |name: &str| names.iter().position(|c| c == name);
    let t_col = column("t").ok_or_else(|| err(header_line, TableProblem::NoTimeColumn))?;
    let joints = model.joint_names();
    let mut groups: Vec<Option<Vec<usize>>> = Vec::new();
    for (g, prefix) in GROUPS.iter().enumerate() {
        let found: Vec<Option<usize>> = joints.iter().map(|j| column(&format!("{prefix}_{j}"))).collect();
        if g > 0 && found.iter().all(Option::is_none) {
            groups.push(None);
            continue;
        }
        if let Some(k) = found.iter().position(Option::is_none) {
            let expected = joints.iter().map(|j| format!("{prefix}_{j}")).collect();
            let problem = TableProblem::MissingJointColumn {
                column: format!("{prefix}_{}", joints[k]),
                joint: joints[k].into(),
                expected,
            };
            return Err(err(header_line, problem));
        }
        groups.push(Some(found.into_iter().flatten().collect()));
    }
    let energies = match (column("kinetic_energy"), column("potential_energy")) {
        (Some(k), Some(p)) => Some([k, p]),
        (None, None) => None,
        _ => {
            let expected = vec!["kinetic_energy".into(), "potential_energy".into()];
            return Err(err(header_line, TableProblem::MissingColumns { expected }));
        }
    };
    let mut keep = Kept::new(groups.iter().map(|g| g.is_some()).collect(), energies.is_some());
    let mut values: Vec<f64> = Vec::new();
    let mut previous: Option<f64> = None;
    let mut row = 0usize;
    for (line, text) in lines {
        let text = text.map_err(io)?;
        if text.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = text.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(err(line, TableProblem::FieldCount { got: cells.len(), header: names.len() }));
        }
        let value = |c: usize| -> Result<f64, Error> {
            cells[c].parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                let cut: String = cells[c].chars().take(40).collect();
                err(line, TableProblem::NotAFiniteNumber { column: names[c].clone(), text: cut })
            })
        };
        let t = value(t_col)?;
        if let Some(p) = previous.filter(|&p| t <= p) {
            return Err(err(line, TableProblem::TimeNotAfter { t, previous: p }));
        }
        previous = Some(t);
        values.clear();
        values.push(t);
        for cols in groups.iter().flatten() {
            for &c in cols {
                values.push(value(c)?);
            }
        }
        for c in energies.iter().flatten() {
            values.push(value(*c)?);
        }
        keep.offer(row, &values);
        row += 1;
    }
    if row == 0 {
        return Err(err(header_line, TableProblem::NoRows));
    }
    Ok(keep.finish(joints.len(), row, max_frames))
}

/// The rows kept while streaming: every `stride`-th, the stride doubling whenever more than
/// [`Kept::CAP`] are held, and the last row offered.
struct Kept {
    present: Vec<bool>,
    energies: bool,
    stride: usize,
    rows: Vec<(usize, Vec<f64>)>,
    last: Option<(usize, Vec<f64>)>,
}

impl Kept {
    const CAP: usize = 8192;

    fn new(present: Vec<bool>, energies: bool) -> Self {
        Kept { present, energies, stride: 1, rows: Vec::new(), last: None }
    }

    fn offer(&mut self, row: usize, values: &[f64]) {
        if row.is_multiple_of(self.stride) {
            self.rows.push((row, values.to_vec()));
            self.last = None;
            if self.rows.len() > Self::CAP {
                self.stride *= 2;
                let stride = self.stride;
                self.rows.retain(|(r, _)| r.is_multiple_of(stride));
                if !row.is_multiple_of(stride) {
                    self.last = Some((row, values.to_vec()));
                }
            }
        } else {
            match &mut self.last {
                Some((r, v)) => {
                    *r = row;
                    v.clear();
                    v.extend_from_slice(values);
                }
                None => self.last = Some((row, values.to_vec())),
            }
        }
    }

    /// The kept rows as a [`Motion`] of `samples` rows, thinned to `max_frames`.
    fn finish(mut self, nv: usize, samples: usize, max_frames: usize) -> Motion {
        if let Some(last) = self.last.take() {
            self.rows.push(last);
        }
        let mut t = Vec::new();
        let mut groups: Vec<Vec<f64>> = vec![Vec::new(); GROUPS.len()];
        let (mut kinetic, mut potential) = (Vec::new(), Vec::new());
        for (_, v) in &self.rows {
            t.push(v[0]);
            let mut at = 1;
            for (g, present) in self.present.iter().enumerate() {
                if *present {
                    groups[g].extend_from_slice(&v[at..at + nv]);
                    at += nv;
                }
            }
            if self.energies {
                kinetic.push(v[at]);
                potential.push(v[at + 1]);
            }
        }
        let opt = |g: usize| self.present[g].then_some(&groups[g][..]);
        let c = Columns {
            t: &t,
            q: &groups[0],
            qd: opt(1),
            tau: opt(2),
            kinetic_energy: self.energies.then_some(&kinetic[..]),
            potential_energy: self.energies.then_some(&potential[..]),
        };
        // the kept rows are evenly spaced (and the last): thinning them keeps them so
        let m = Motion::from_columns(nv, &c, max_frames).expect("rows read and checked above");
        Motion { samples, ..m }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_file_keeps_evenly_spaced_rows_and_the_last() {
        let mut k = Kept::new(vec![true, false, false], false);
        for row in 0..100_003 {
            k.offer(row, &[row as f64, 0.0]);
        }
        let m = k.finish(1, 100_003, 1000);
        let step = m.t[1] - m.t[0];
        assert!(m.t.windows(2).rev().skip(1).all(|w| w[1] - w[0] == step), "evenly spaced");
        assert_eq!(*m.t.last().unwrap(), 100_002.0);
        assert!(m.len() <= 1001, "{}", m.len());
        assert_eq!(m.samples, 100_003);
    }
}
