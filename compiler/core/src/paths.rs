//! Lexical path arithmetic for the paths a schedule records: no file system access.

use std::path::{Component, Path, PathBuf};

/// `path` with `.` and `..` components removed lexically (`a/./b/../c` is `a/c`).
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for component in path.components() {
        match component {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// `target` relative to the directory `base`, with `/` separators. Both must be absolute, or
/// both relative to the same directory.
pub fn relative_path(base: &Path, target: &Path) -> String {
    let (base, target) = (normalize(base), normalize(target));
    let base: Vec<_> = base.components().collect();
    let target: Vec<_> = target.components().collect();
    let common = base.iter().zip(&target).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = vec!["..".to_string(); base.len() - common];
    parts.extend(
        target[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    parts.join("/")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_beside_or_above_the_base_is_reached_through_parents() {
        let base = Path::new("/w/examples");
        assert_eq!(relative_path(base, Path::new("/w/examples/a.csv")), "a.csv");
        assert_eq!(
            relative_path(base, Path::new("/w/examples/../models/h.urdf")),
            "../models/h.urdf"
        );
        assert_eq!(
            relative_path(Path::new("/w/a/b"), Path::new("/w/c")),
            "../../c"
        );
    }
}
