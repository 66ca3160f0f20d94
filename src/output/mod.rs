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
/// writes nothing. Every file is first written under a temporary name; only when all are
/// written are they renamed into place, so a failure part way leaves the old set whole.
pub fn write_files(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.into(),
        action: "cannot create the output folder",
        source,
    })?;
    let targets: Vec<PathBuf> = files.iter().map(|(name, _)| dir.join(name)).collect();
    let temps: Vec<PathBuf> = targets.iter().map(|p| temp_name(p)).collect();
    let cleanup = |temps: &[PathBuf]| {
        for t in temps {
            let _ = std::fs::remove_file(t);
        }
    };
    for ((_, bytes), (tmp, target)) in files.iter().zip(temps.iter().zip(&targets)) {
        if let Err(source) = std::fs::write(tmp, bytes) {
            cleanup(&temps);
            return Err(Error::Io {
                path: target.clone(),
                action: "cannot write",
                source,
            });
        }
    }
    for (tmp, target) in temps.iter().zip(&targets) {
        if let Err(source) = std::fs::rename(tmp, target) {
            cleanup(&temps);
            return Err(Error::Io {
                path: target.clone(),
                action: "cannot replace",
                source,
            });
        }
    }
    Ok(targets)
}

/// A hidden temporary name beside `path`, unique to this process.
fn temp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Write one file at `path` the same way (temporary name, then rename).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<PathBuf> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let written = write_files(dir, &[(&name, bytes.to_vec())])?;
    Ok(written
        .into_iter()
        .next()
        .unwrap_or_else(|| path.to_path_buf()))
}
