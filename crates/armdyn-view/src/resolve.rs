//! Where a mesh file name of a description points on disk.
//!
//! | file name | tried, in order |
//! |---|---|
//! | `package://PKG/REL` | for each folder `A` from the description's folder up to 6 levels above it, then each folder of the package path (`ROS_PACKAGE_PATH`): `A/REL` when `A` is named `PKG`, `A/PKG/REL`; then `A/REL` for the description's folder and its ancestors (meshes copied beside the description without their package) |
//! | `file:///abs/path`, `/abs/path` | the path |
//! | `rel/path` | the description's folder joined with it |
//!
//! A built-in model was not read from a file and has no folder: its meshes are not looked for.

use std::path::{Path, PathBuf};

/// How many folders above the description's `package://` names are looked for.
const ANCESTORS: usize = 6;

/// Where to look for a mesh file: the candidates in order (see the module docs). Empty when there
/// is nowhere to look (no folder for a relative name).
pub(crate) fn candidates(filename: &str, directory: Option<&Path>, package_path: &[PathBuf]) -> Vec<PathBuf> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, relative) = rest.split_once('/').unwrap_or((rest, ""));
        let relative = Path::new(relative);
        let ancestors: Vec<&Path> =
            directory.map(|d| d.ancestors().take(ANCESTORS + 1).collect()).unwrap_or_default();
        let mut out = Vec::new();
        for root in ancestors.iter().copied().chain(package_path.iter().map(PathBuf::as_path)) {
            if root.file_name().is_some_and(|n| n == package) {
                out.push(root.join(relative));
            }
            out.push(root.join(package).join(relative));
        }
        out.extend(ancestors.iter().map(|a| a.join(relative)));
        return dedup(out);
    }
    let path = filename.strip_prefix("file://").unwrap_or(filename);
    let path = Path::new(path);
    if path.is_absolute() {
        return vec![path.to_path_buf()];
    }
    directory.map(|d| vec![d.join(path)]).unwrap_or_default()
}

/// The first candidate that is a file.
pub(crate) fn find(candidates: &[PathBuf]) -> Option<&PathBuf> {
    candidates.iter().find(|p| p.is_file())
}

fn dedup(paths: Vec<PathBuf>) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = Vec::with_capacity(paths.len());
    for p in paths {
        if !out.contains(&p) {
            out.push(p);
        }
    }
    out
}

/// The package path from `ROS_PACKAGE_PATH` (folders separated by `:`), as ROS tools read it.
pub fn package_path_from_env() -> Vec<PathBuf> {
    std::env::var_os("ROS_PACKAGE_PATH")
        .map(|v| std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()).collect())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_package_uri_is_looked_for_in_the_package_above_the_description() {
        let dir = Path::new("/data/example-robot-data/robots/pendulum/urdf");
        let c = candidates("package://example-robot-data/robots/pendulum/meshes/base.stl", Some(dir), &[]);
        assert_eq!(
            c.iter().position(|p| p == Path::new("/data/example-robot-data/robots/pendulum/meshes/base.stl")),
            Some(3),
            "{c:?}"
        );
        assert_eq!(c[0], Path::new("/data/example-robot-data/robots/pendulum/urdf/example-robot-data/robots/pendulum/meshes/base.stl"));
        let beside =
            Path::new("/data/example-robot-data/robots/pendulum/urdf/robots/pendulum/meshes/base.stl");
        assert!(c.contains(&beside.to_path_buf()), "the name without its package, beside the file");
    }

    #[test]
    fn the_package_path_is_searched_after_the_description_folders() {
        let c = candidates(
            "package://arm/meshes/a.stl",
            Some(Path::new("/x")),
            &[PathBuf::from("/opt/ros/share")],
        );
        assert_eq!(
            c,
            [
                Path::new("/x/arm/meshes/a.stl"),
                Path::new("/arm/meshes/a.stl"),
                Path::new("/opt/ros/share/arm/meshes/a.stl"),
                Path::new("/x/meshes/a.stl"),
                Path::new("/meshes/a.stl")
            ]
        );
    }

    #[test]
    fn relative_absolute_and_file_names() {
        let dir = Some(Path::new("/robots"));
        assert_eq!(candidates("meshes/a.obj", dir, &[]), [Path::new("/robots/meshes/a.obj")]);
        assert_eq!(candidates("/abs/a.stl", dir, &[]), [Path::new("/abs/a.stl")]);
        assert_eq!(candidates("file:///abs/a.stl", None, &[]), [Path::new("/abs/a.stl")]);
        assert!(candidates("meshes/a.obj", None, &[]).is_empty(), "a built-in model has no folder");
        assert!(candidates("package://p/a.stl", None, &[]).is_empty());
    }
}
