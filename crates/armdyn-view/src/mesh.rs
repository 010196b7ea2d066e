//! Triangle meshes from STL (binary and ASCII) and Wavefront OBJ files, as an indexed vertex
//! list: identical vertices are shared (welded by their bits), so a page stores each corner once.
//! Pages draw them flat-shaded, as CAD exports are meant to look.
//!
//! ```text
//! binary STL: 80-byte header, u32 n, then n × (normal 3 f32, vertices 9 f32, u16 attribute) = 84 + 50 n bytes
//! ASCII STL:  solid NAME / facet normal .. / outer loop / vertex x y z (×3) / endloop / endfacet / endsolid
//! OBJ:        v x y z [w] / f a b c ... (1-based, negative = relative; a/b/c forms; polygons fanned)
//! ```

use std::collections::HashMap;
use std::path::Path;

use armdyn::spatial::Vec3;

use crate::error::MeshProblem;

/// The most triangles a mesh file may hold (a 100 MB binary STL).
pub const MAX_TRIANGLES: usize = 2_000_000;
/// The largest mesh file read (bytes): an ASCII STL of [`MAX_TRIANGLES`] is about this size.
pub const MAX_FILE_BYTES: u64 = 512 << 20;

/// A triangle mesh: vertex positions (x, y, z per vertex) and three vertex indices per triangle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions, 3 per vertex, in the file's units.
    pub positions: Vec<f32>,
    /// Vertex indices, 3 per triangle.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// The number of triangles.
    pub fn triangles(&self) -> usize {
        self.indices.len() / 3
    }
    /// The number of vertices.
    pub fn vertices(&self) -> usize {
        self.positions.len() / 3
    }
    /// The lowest and the highest corner of the vertices' bounding box (zeros for no vertex).
    pub fn extent(&self) -> (Vec3, Vec3) {
        let mut it =
            self.positions.chunks(3).map(|p| Vec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])));
        let first = it.next().unwrap_or_else(Vec3::zeros);
        it.fold((first, first), |(lo, hi), p| (lo.inf(&p), hi.sup(&p)))
    }
}

/// Welds vertices with identical bits into one index.
#[derive(Default)]
struct Builder {
    mesh: Mesh,
    index: HashMap<[u32; 3], u32>,
}

impl Builder {
    fn vertex(&mut self, p: [f32; 3]) -> u32 {
        let key = p.map(|x| if x == 0.0 { 0 } else { x.to_bits() }); // -0 = +0
        let next = self.mesh.vertices() as u32;
        *self.index.entry(key).or_insert_with(|| {
            self.mesh.positions.extend_from_slice(&p);
            next
        })
    }
    fn triangle(&mut self, t: [[f32; 3]; 3]) {
        let i = t.map(|p| self.vertex(p));
        self.mesh.indices.extend_from_slice(&i);
    }
}

/// Reads a mesh file by its extension (`.stl`, `.obj`, any case).
///
/// # Errors
/// [`MeshProblem`]: the file cannot be read or is larger than [`MAX_FILE_BYTES`], is not a mesh
/// of its kind (with the line or byte count at fault), has no triangle, a coordinate that is not
/// finite, or more than [`MAX_TRIANGLES`] triangles.
pub fn read(path: &Path) -> Result<Mesh, MeshProblem> {
    let io = |e: std::io::Error| MeshProblem::Io { message: e.to_string() };
    check_size(std::fs::metadata(path).map_err(io)?.len())?;
    let bytes = std::fs::read(path).map_err(io)?;
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let mesh = match ext.as_str() {
        "stl" => stl(&bytes)?,
        "obj" => obj(&bytes)?,
        other => return Err(MeshProblem::Format { extension: other.into() }),
    };
    if mesh.indices.is_empty() {
        return Err(MeshProblem::NoTriangles);
    }
    Ok(mesh)
}

/// A file of `bytes` is not read past [`MAX_FILE_BYTES`].
fn check_size(bytes: u64) -> Result<(), MeshProblem> {
    if bytes > MAX_FILE_BYTES {
        return Err(MeshProblem::FileTooLarge { bytes, limit: MAX_FILE_BYTES });
    }
    Ok(())
}

/// Parses an STL file: binary when its length is that of the triangle count in its header,
/// otherwise ASCII (`solid` …).
///
/// # Errors
/// See [`read`].
pub fn stl(bytes: &[u8]) -> Result<Mesh, MeshProblem> {
    let count = (bytes.len() >= 84)
        .then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize);
    let says_solid = bytes.trim_ascii_start().starts_with(b"solid");
    // the length of n triangles; some writers pad the end, but then the text cannot start "solid"
    let fits = |n: usize| {
        bytes.len() as u64 == 84 + 50 * n as u64 || (!says_solid && bytes.len() as u64 > 84 + 50 * n as u64)
    };
    let Some(n) = count.filter(|&n| fits(n)) else {
        if says_solid {
            return stl_ascii(bytes);
        }
        return Err(MeshProblem::Truncated { bytes: bytes.len(), triangles: count });
    };
    if n > MAX_TRIANGLES {
        return Err(MeshProblem::TooLarge { triangles: n, limit: MAX_TRIANGLES });
    }
    let mut b = Builder::default();
    for k in 0..n {
        let at = 84 + 50 * k + 12; // past the facet normal
        let f = |j: usize| {
            let o = at + 4 * j;
            f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]])
        };
        let t = [[f(0), f(1), f(2)], [f(3), f(4), f(5)], [f(6), f(7), f(8)]];
        if t.iter().flatten().any(|x| !x.is_finite()) {
            return Err(MeshProblem::NotFinite { at: format!("triangle {}", k + 1) });
        }
        b.triangle(t);
    }
    Ok(b.mesh)
}

fn stl_ascii(bytes: &[u8]) -> Result<Mesh, MeshProblem> {
    let text = std::str::from_utf8(bytes).map_err(|_| MeshProblem::Syntax {
        line: 1,
        problem: "an ASCII STL (it starts with 'solid') that is not UTF-8 text".into(),
    })?;
    let mut b = Builder::default();
    let mut corners: Vec<[f32; 3]> = Vec::with_capacity(3);
    let mut in_loop = false;
    for (k, line) in text.lines().enumerate() {
        let line_no = k + 1;
        let bad = |problem: String| MeshProblem::Syntax { line: line_no, problem };
        let mut words = line.split_whitespace();
        match words.next() {
            Some("vertex") => {
                if !in_loop {
                    return Err(bad("'vertex' outside 'outer loop'".into()));
                }
                let p = three_numbers(&mut words).map_err(&bad)?;
                if corners.len() == 3 {
                    return Err(bad("a facet with more than 3 vertices".into()));
                }
                corners.push(p);
            }
            Some("outer") => {
                in_loop = true;
                corners.clear();
            }
            Some("endloop") => {
                if corners.len() != 3 {
                    return Err(bad(format!("a facet with {} vertices, expected 3", corners.len())));
                }
                if b.mesh.triangles() == MAX_TRIANGLES {
                    return Err(MeshProblem::TooLarge { triangles: MAX_TRIANGLES + 1, limit: MAX_TRIANGLES });
                }
                b.triangle([corners[0], corners[1], corners[2]]);
                in_loop = false;
            }
            Some("solid" | "facet" | "endfacet" | "endsolid") | None => {}
            Some(other) => return Err(bad(format!("unexpected '{}'", cut(other)))),
        }
    }
    if in_loop {
        return Err(MeshProblem::Syntax {
            line: text.lines().count(),
            problem: "the last facet is not closed".into(),
        });
    }
    Ok(b.mesh)
}

/// Parses a Wavefront OBJ file: its vertices (`v`) and faces (`f`), polygons split into
/// triangles as fans; texture coordinates, normals, groups and materials are ignored.
///
/// # Errors
/// See [`read`].
pub fn obj(bytes: &[u8]) -> Result<Mesh, MeshProblem> {
    let text = String::from_utf8_lossy(bytes);
    let mut vertices: Vec<[f32; 3]> = Vec::new();
    let mut b = Builder::default();
    for (k, line) in text.lines().enumerate() {
        let line_no = k + 1;
        let bad = |problem: String| MeshProblem::Syntax { line: line_no, problem };
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => vertices.push(three_numbers(&mut words).map_err(&bad)?),
            Some("f") => {
                let corners = words
                    .map(|w| {
                        let first = w.split('/').next().unwrap_or("");
                        let i: i64 = first
                            .parse()
                            .map_err(|_| bad(format!("face index '{}' is not an integer", cut(w))))?;
                        let n = vertices.len() as i64;
                        let at = if i > 0 { i - 1 } else { n + i };
                        if i == 0 || at < 0 || at >= n {
                            return Err(bad(format!("face index {i}, but {n} vertices are defined so far")));
                        }
                        Ok(vertices[at as usize])
                    })
                    .collect::<Result<Vec<[f32; 3]>, MeshProblem>>()?;
                if corners.len() < 3 {
                    return Err(bad(format!("a face of {} vertices", corners.len())));
                }
                if b.mesh.triangles() + corners.len() - 2 > MAX_TRIANGLES {
                    return Err(MeshProblem::TooLarge { triangles: MAX_TRIANGLES + 1, limit: MAX_TRIANGLES });
                }
                for j in 1..corners.len() - 1 {
                    b.triangle([corners[0], corners[j], corners[j + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(b.mesh)
}

/// The next three words as finite f32 coordinates.
fn three_numbers<'a>(words: &mut impl Iterator<Item = &'a str>) -> Result<[f32; 3], String> {
    let mut p = [0.0f32; 3];
    for (k, x) in p.iter_mut().enumerate() {
        let w = words.next().ok_or(format!("{} coordinates, expected 3", k))?;
        *x = match w.parse::<f64>() {
            Ok(v) if v.is_finite() && v.abs() <= f32::MAX as f64 => v as f32,
            _ => return Err(format!("'{}' is not a finite number", cut(w))),
        };
    }
    Ok(p)
}

/// At most 30 characters of a word, control characters escaped, for a message.
fn cut(w: &str) -> String {
    armdyn::error::one_line(&w.chars().take(30).collect::<String>()).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut out = vec![0u8; 80];
        out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
        for t in triangles {
            out.extend_from_slice(&[0u8; 12]);
            for x in t.iter().flatten() {
                out.extend_from_slice(&x.to_le_bytes());
            }
            out.extend_from_slice(&[0u8; 2]);
        }
        out
    }

    const SQUARE: [[[f32; 3]; 3]; 2] = [
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
        [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ];

    #[test]
    fn a_binary_stl_square_shares_its_four_corners() {
        let m = stl(&binary(&SQUARE)).unwrap();
        assert_eq!(m.vertices(), 4);
        assert_eq!(m.indices, [0, 1, 2, 0, 2, 3]);
        assert_eq!(&m.positions[6..9], &[1.0, 1.0, 0.0]);
    }

    /// A binary STL whose 80-byte header starts with "solid" (many exporters write that) is read
    /// as binary, since its length matches its triangle count.
    #[test]
    fn a_binary_stl_whose_header_says_solid_is_binary() {
        let mut bytes = binary(&SQUARE);
        bytes[..5].copy_from_slice(b"solid");
        assert_eq!(stl(&bytes).unwrap().triangles(), 2);
    }

    #[test]
    fn an_ascii_stl_gives_the_same_mesh() {
        let text = "solid sq\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n  endloop\n endfacet\n\
                    facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 1 0\n vertex 0 1 0\n endloop\n endfacet\nendsolid sq\n";
        assert_eq!(stl(text.as_bytes()).unwrap(), stl(&binary(&SQUARE)).unwrap());
    }

    #[test]
    fn obj_polygons_are_fanned_and_negative_indices_count_back() {
        let text = "# a square\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n";
        assert_eq!(obj(text.as_bytes()).unwrap(), stl(&binary(&SQUARE)).unwrap());
        let relative = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4/1 -3/2 -2/3 -1/4\n";
        assert_eq!(obj(relative.as_bytes()).unwrap(), stl(&binary(&SQUARE)).unwrap());
    }

    #[test]
    fn broken_files_name_what_is_wrong() {
        let short = &binary(&SQUARE)[..120];
        assert_eq!(
            stl(short).unwrap_err().to_string(),
            "120 bytes: not a binary STL (its header announces 2 triangles, 184 bytes) nor an ASCII one"
        );
        assert_eq!(
            stl(b"abc").unwrap_err().to_string(),
            "3 bytes: too short for a binary STL, and not an ASCII one"
        );
        let two = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\n";
        assert_eq!(stl(two.as_bytes()).unwrap_err().to_string(), "line 5: 'nan' is not a finite number");
        let open = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n";
        assert_eq!(stl(open.as_bytes()).unwrap_err().to_string(), "line 4: the last facet is not closed");
        assert_eq!(
            obj(b"v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap_err().to_string(),
            "line 3: face index 3, but 2 vertices are defined so far"
        );
        assert_eq!(obj(b"v 0 0\n").unwrap_err().to_string(), "line 1: 2 coordinates, expected 3");
        let mut nan = binary(&SQUARE);
        nan[84 + 50 + 12..84 + 50 + 16].copy_from_slice(&f32::INFINITY.to_le_bytes());
        assert_eq!(stl(&nan).unwrap_err().to_string(), "triangle 2 has a coordinate that is not finite");
        assert_eq!(
            check_size(MAX_FILE_BYTES + 1).unwrap_err().to_string(),
            "536870913 bytes, more than the 536870912 a mesh file may have"
        );
        assert!(check_size(MAX_FILE_BYTES).is_ok());
    }
}
