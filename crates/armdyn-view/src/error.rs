//! The errors of the viewer: [`ViewError`], one line each, naming the culprit (the mesh file
//! and its link, the trajectory file and its line, the page being written).

use std::path::PathBuf;

use thiserror::Error;

/// Why a page could not be made or written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ViewError {
    /// A mesh file that was found but cannot be read as a mesh.
    #[error("mesh '{}' of link '{link}': {problem}", path.display())]
    Mesh {
        /// The file.
        path: PathBuf,
        /// The link whose visual names it.
        link: String,
        /// What is wrong.
        problem: MeshProblem,
    },
    /// A joint vector of the wrong length, a non-finite value, a trajectory file that does not
    /// fit the model (the library's errors, which name the file, line, column or joint).
    #[error(transparent)]
    Armdyn(#[from] armdyn::Error),
    /// A trajectory with no sample.
    #[error("the trajectory has no samples")]
    EmptyTrajectory,
    /// Trajectory arrays whose lengths do not fit each other or the model.
    #[error("trajectory {what} has {got} values, but {expected} were expected ({reason})")]
    TrajectoryShape {
        /// Which array (`q`, `qd`, `tau`, `kinetic_energy`, …).
        what: &'static str,
        /// Its length.
        got: usize,
        /// The length expected.
        expected: usize,
        /// Why (`T samples × nv joints`, …).
        reason: String,
    },
    /// A time that is NaN or infinite.
    #[error("trajectory time t[{index}] = {t} is not finite")]
    TimeNotFinite {
        /// The sample (0-based).
        index: usize,
        /// Its time.
        t: f64,
    },
    /// Times that do not increase.
    #[error("trajectory time t[{index}] = {t} is not after t[{}] = {previous}", index - 1)]
    TimeNotIncreasing {
        /// The sample (0-based).
        index: usize,
        /// Its time (s).
        t: f64,
        /// The previous sample's time (s).
        previous: f64,
    },
    /// The page could not be written.
    #[error("cannot write '{}': {message}", path.display())]
    Write {
        /// The page's path.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
}

/// What is wrong with a mesh file.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum MeshProblem {
    /// The file cannot be read.
    #[error("cannot read it: {message}")]
    Io {
        /// The system's message.
        message: String,
    },
    /// A file of a kind the viewer does not read.
    #[error("'.{extension}' files are not read (STL and OBJ are)")]
    Format {
        /// The file's extension.
        extension: String,
    },
    /// A binary STL shorter than its triangle count says, and not an ASCII STL either.
    #[error("{}", truncated_words(*bytes, *triangles))]
    Truncated {
        /// The file's length.
        bytes: usize,
        /// The triangle count of its header, when it has one.
        triangles: Option<usize>,
    },
    /// A line of an ASCII STL or an OBJ file that cannot be read.
    #[error("line {line}: {problem}")]
    Syntax {
        /// The line (1-based).
        line: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// A binary STL coordinate that is NaN or infinite.
    #[error("{at} has a coordinate that is not finite")]
    NotFinite {
        /// Where (`triangle N`).
        at: String,
    },
    /// More triangles than [`crate::mesh::MAX_TRIANGLES`].
    #[error("{triangles} triangles, more than the {limit} a page takes")]
    TooLarge {
        /// The triangles in the file.
        triangles: usize,
        /// The bound.
        limit: usize,
    },
    /// A file larger than [`crate::mesh::MAX_FILE_BYTES`].
    #[error("{bytes} bytes, more than the {limit} a mesh file may have")]
    FileTooLarge {
        /// The file's size.
        bytes: u64,
        /// The bound.
        limit: u64,
    },
    /// A file with no triangle.
    #[error("it holds no triangle")]
    NoTriangles,
}

fn truncated_words(bytes: usize, triangles: Option<usize>) -> String {
    match triangles {
        Some(n) => format!(
            "{bytes} bytes: not a binary STL (its header announces {n} triangles, {} bytes) nor an ASCII one",
            84 + 50 * n as u64
        ),
        None => format!("{bytes} bytes: too short for a binary STL, and not an ASCII one"),
    }
}
