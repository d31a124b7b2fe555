//! Where `essaim ui` may read and write: inside the directory it serves
//! (its root), as a notebook server keeps to its own. Owns the checks on
//! the paths a page sends; it reads and writes no file itself.
//!
//! A path from a page is relative to the root, never climbs above it
//! (`..` is allowed within), and resolves — symbolic links followed — to
//! a place under the root.
//! Reads are of regular files only (a FIFO or a device would block or
//! never end); writes never go through a symbolic link.

use super::UiError;
use std::path::{Component, Path, PathBuf};

fn forbidden(rel: &str, why: &str) -> UiError {
    UiError::Forbidden(format!("{rel}: {why}"))
}

/// `rel` under `root`, if it stays there: relative, not climbing above
/// the root, and the part of it that exists resolving under the root.
pub fn inside(root: &Path, rel: &str) -> Result<PathBuf, UiError> {
    if rel.is_empty() {
        return Err(forbidden(rel, "an empty path"));
    }
    // `..` is read against the path itself (a scenario in `scenarios/`
    // naming `../tests/data/x.map` stays inside); climbing above the root
    // is refused.
    let mut p = PathBuf::new();
    for c in Path::new(rel).components() {
        match c {
            Component::Normal(n) => p.push(n),
            Component::CurDir => {}
            Component::ParentDir => {
                if !p.pop() {
                    return Err(forbidden(
                        rel,
                        "climbs above the directory essaim ui serves; paths stay inside it",
                    ));
                }
            }
            Component::RootDir | Component::Prefix(_) => {
                return Err(forbidden(
                    rel,
                    "an absolute path; give it relative to the directory essaim ui serves",
                ));
            }
        }
    }
    let full = root.join(&p);
    let top = root
        .canonicalize()
        .map_err(|e| UiError::Io(format!("{}: {e}", root.display())))?;
    // The deepest part that exists, links resolved, must be under the root.
    let existing = full
        .ancestors()
        .find(|a| a.symlink_metadata().is_ok())
        .unwrap_or(root);
    let resolved = existing
        .canonicalize()
        .map_err(|e| forbidden(rel, &format!("cannot be resolved: {e}")))?;
    if !resolved.starts_with(&top) {
        return Err(forbidden(
            rel,
            "leads outside the directory essaim ui serves (through a symbolic link)",
        ));
    }
    Ok(full)
}

/// A regular file under the root, to read.
pub fn readable(root: &Path, rel: &str) -> Result<PathBuf, UiError> {
    let full = inside(root, rel)?;
    match full.metadata() {
        Ok(m) if m.is_file() => Ok(full),
        Ok(_) => Err(forbidden(rel, "not a regular file")),
        Err(e) => Err(UiError::Request(format!("cannot read {rel}: {e}"))),
    }
}

/// A place under the root to write a file: not a symbolic link, and not
/// anything but a regular file if it exists.
pub fn writable(root: &Path, rel: &str) -> Result<PathBuf, UiError> {
    let full = inside(root, rel)?;
    match full.symlink_metadata() {
        Ok(m) if m.file_type().is_symlink() => Err(forbidden(
            rel,
            "a symbolic link; essaim ui does not write through links",
        )),
        Ok(m) if !m.is_file() => Err(forbidden(rel, "not a regular file")),
        _ => Ok(full),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn root() -> tempfile::TempDir {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir(d.path().join("sub")).unwrap();
        std::fs::write(d.path().join("sub/a.ron"), "x").unwrap();
        d
    }

    #[test]
    fn paths_stay_under_the_root() {
        let d = root();
        let r = d.path();
        assert!(inside(r, "sub/a.ron").is_ok());
        assert!(inside(r, "sub/new/b.ron").is_ok());
        assert!(readable(r, "sub/a.ron").is_ok());
        assert_eq!(inside(r, "sub/../sub/a.ron").unwrap(), r.join("sub/a.ron"));
        for bad in ["../x.ron", "sub/../../x", "/etc/passwd", ""] {
            assert!(
                matches!(inside(r, bad), Err(UiError::Forbidden(_))),
                "{bad}"
            );
        }
        // A directory is not a file to read.
        assert!(matches!(readable(r, "sub"), Err(UiError::Forbidden(_))));
    }

    #[cfg(unix)]
    #[test]
    fn links_out_and_special_files_are_refused() {
        let d = root();
        let r = d.path();
        let outside = tempfile::tempdir().unwrap();
        std::fs::write(outside.path().join("secret"), "s").unwrap();
        std::os::unix::fs::symlink(outside.path(), r.join("out")).unwrap();
        std::os::unix::fs::symlink(outside.path().join("secret"), r.join("secret.ron")).unwrap();
        std::os::unix::fs::symlink(r.join("sub/a.ron"), r.join("in.ron")).unwrap();
        assert!(matches!(
            readable(r, "out/secret"),
            Err(UiError::Forbidden(_))
        ));
        assert!(matches!(
            writable(r, "out/new.ron"),
            Err(UiError::Forbidden(_))
        ));
        assert!(matches!(
            readable(r, "secret.ron"),
            Err(UiError::Forbidden(_))
        ));
        // A link inside the root reads, but is never written through.
        assert!(readable(r, "in.ron").is_ok());
        assert!(matches!(writable(r, "in.ron"), Err(UiError::Forbidden(_))));
        let fifo = r.join("pipe.map");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            assert!(matches!(
                readable(r, "pipe.map"),
                Err(UiError::Forbidden(_))
            ));
            assert!(matches!(
                writable(r, "pipe.map"),
                Err(UiError::Forbidden(_))
            ));
        }
    }
}
