//! Output edge: turns a solved lap into bytes (pure formatters in [`csv`] and
//! [`summary`]) and writes them. Every file is written to a temporary name in the target
//! folder and renamed into place, so a failed or killed run leaves either the old file or
//! the new one, never a mix.

pub mod csv;
pub mod plot;
pub mod summary;

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Write `files` (name, bytes) into `dir`, creating it if needed; returns the paths
/// written. All bytes are produced before this is called, so a run that fails earlier
/// writes nothing.
pub fn write_files(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.into(),
        action: "cannot create the output folder",
        source,
    })?;
    files
        .iter()
        .map(|(name, bytes)| write_atomic(&dir.join(name), bytes))
        .collect()
}

/// Write `bytes` to `path` through a temporary file in the same folder and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<PathBuf> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let io = |action: &'static str, p: &Path| {
        let p = p.to_path_buf();
        move |source| Error::Io {
            path: p,
            action,
            source,
        }
    };
    let result = std::fs::write(&tmp, bytes)
        .map_err(io("cannot write", path))
        .and_then(|()| std::fs::rename(&tmp, path).map_err(io("cannot replace", path)));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map(|()| path.to_path_buf())
}
