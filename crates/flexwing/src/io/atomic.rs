//! Atomic file output: temp file in the target's directory, then rename.

use std::path::{Path, PathBuf};

use crate::error::{Error, InputError};

/// Temporary sibling of `path`, keeping its extension (plot backends pick the format by it).
fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}{ext}", std::process::id()))
}

/// Checks that `path` may be written: its directory exists, and it does not exist unless `force`.
pub fn check_target(path: &Path, force: bool) -> Result<(), Error> {
    if path.exists() && !force {
        return Err(InputError::new(
            "",
            format!("{}: output file already exists", path.display()),
        )
        .hint("pass --force to overwrite it")
        .into());
    }
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(InputError::new(
            "",
            format!(
                "{}: output directory {} does not exist",
                path.display(),
                dir.display()
            ),
        )
        .into());
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8], force: bool) -> Result<(), Error> {
    write_atomic_with(path, force, |tmp| {
        std::fs::write(tmp, bytes).map_err(|e| e.to_string())
    })
}

/// Lets `write` produce the file at a temporary path, then renames it to `path`. The temporary
/// file is removed when `write` fails.
pub fn write_atomic_with(
    path: &Path,
    force: bool,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), Error> {
    check_target(path, force)?;
    let tmp = temp_path(path);
    if let Err(message) = write(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::Write {
            path: path.to_path_buf(),
            message,
        });
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::Io {
            path: path.to_path_buf(),
            source: e,
        }
    })
}
