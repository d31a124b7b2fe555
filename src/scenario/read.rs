//! Reading scenario and map files from disk, bounded: a file is checked
//! to be a regular file of a sane size before a byte of it is read. Owns
//! only that; parsing is elsewhere.

use super::ScenarioError;
use std::path::Path;

/// The largest scenario or map file read (256 MiB: an ASCII map of
/// 16 384 × 16 384 cells): a larger file is refused before any of it is
/// read, rather than filling the memory.
pub const MAX_FILE_BYTES: u64 = 1 << 28;

/// Checks that `path` is a regular file of at most [`MAX_FILE_BYTES`]
/// before it is opened: a device (`/dev/zero`) or a FIFO would never end,
/// a huge file would be read whole.
pub(crate) fn check_file(path: &Path) -> Result<(), ScenarioError> {
    let io = |source| ScenarioError::Io {
        path: path.display().to_string(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    let invalid = |message: String| ScenarioError::Invalid {
        path: path.display().to_string(),
        message,
    };
    if !meta.is_file() {
        return Err(invalid(
            "not a regular file (a directory, device or pipe); expected a scenario or map file"
                .into(),
        ));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(invalid(format!(
            "{} bytes; a scenario or map file is at most {} MiB",
            meta.len(),
            MAX_FILE_BYTES >> 20
        )));
    }
    Ok(())
}

pub(crate) fn read(path: &Path) -> Result<String, ScenarioError> {
    use std::io::Read;
    check_file(path)?;
    let io = |source| ScenarioError::Io {
        path: path.display().to_string(),
        source,
    };
    let mut text = String::new();
    // Bounded even if the file grows after the check.
    std::fs::File::open(path)
        .map_err(io)?
        .take(MAX_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(io)?;
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(ScenarioError::Invalid {
            path: path.display().to_string(),
            message: format!("grew past {} MiB while read", MAX_FILE_BYTES >> 20),
        });
    }
    Ok(text)
}
