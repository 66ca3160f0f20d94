//! Output edge: turns a solved lap into bytes (pure formatters in [`csv`], [`summary`] and
//! [`plot`]) and writes them. Every file is written to a temporary name in the target
//! folder, synced, and renamed into place only once all of a run's files are written, so
//! a failed or killed run leaves the old files or the new ones, never half of one.

pub mod csv;
pub mod plot;
pub mod summary;

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Write `files` (name, bytes) into `dir`, creating the folder if needed; returns the
/// paths written. A name may have sub-folders (`endurance/laps.csv`): every folder is
/// checked before any is made, so a refused run leaves nothing behind. All bytes are
/// produced before this is called, so a run that fails earlier writes nothing.
pub fn write_files(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<Vec<PathBuf>> {
    let targets: Vec<PathBuf> = files.iter().map(|(name, _)| dir.join(name)).collect();
    let mut folders: Vec<&Path> = vec![dir];
    for parent in targets.iter().filter_map(|t| t.parent()) {
        if !folders.contains(&parent) {
            folders.push(parent);
        }
    }
    if let Some(f) = folders.iter().find(|f| f.exists() && !f.is_dir()) {
        return Err(Error::NotAFolder { path: f.into() });
    }
    for folder in &folders {
        std::fs::create_dir_all(folder).map_err(|source| Error::Io {
            path: folder.into(),
            action: "cannot create the output folder",
            source,
        })?;
        let here = targets.iter().filter(|t| t.parent() == Some(*folder));
        remove_stale_temps(folder, here.filter_map(|t| t.file_name()?.to_str()));
    }
    let pairs: Vec<(&[u8], &Path)> = files
        .iter()
        .map(|(_, b)| b.as_slice())
        .zip(targets.iter().map(PathBuf::as_path))
        .collect();
    replace_all(&pairs)?;
    Ok(targets)
}

/// Write one file at `path` the same way (temporary name, sync, rename). The folder must
/// exist. A symbolic link is written through to its target, and an existing file keeps its
/// permissions.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<PathBuf> {
    let target = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    replace_all(&[(bytes, &target)])?;
    Ok(path.to_path_buf())
}

/// Write every (bytes, target) to a temporary file beside its target, then — only if all
/// were written — rename each into place. A target that is a folder is refused before
/// anything is renamed.
fn replace_all(files: &[(&[u8], &Path)]) -> Result<()> {
    if let Some((_, t)) = files.iter().find(|(_, t)| t.is_dir()) {
        return Err(Error::Io {
            path: t.to_path_buf(),
            action: "cannot replace (a folder is in the way)",
            source: std::io::Error::from(std::io::ErrorKind::IsADirectory),
        });
    }
    let temps: Vec<PathBuf> = files.iter().map(|(_, t)| temp_name(t)).collect();
    let cleanup = || {
        for t in &temps {
            let _ = std::fs::remove_file(t);
        }
    };
    for ((bytes, target), tmp) in files.iter().zip(&temps) {
        if let Err(source) = write_synced(tmp, bytes, target) {
            cleanup();
            return Err(Error::Io {
                path: target.to_path_buf(),
                action: "cannot write",
                source,
            });
        }
    }
    for ((_, target), tmp) in files.iter().zip(&temps) {
        if let Err(source) = std::fs::rename(tmp, target) {
            cleanup();
            return Err(Error::Io {
                path: target.to_path_buf(),
                action: "cannot replace",
                source,
            });
        }
    }
    Ok(())
}

/// Create `tmp` with `bytes`, with the permissions of `like` if it exists, synced to disk.
fn write_synced(tmp: &Path, bytes: &[u8], like: &Path) -> std::io::Result<()> {
    let mut file = std::fs::File::create(tmp)?;
    file.write_all(bytes)?;
    if let Ok(meta) = std::fs::metadata(like) {
        file.set_permissions(meta.permissions())?;
    }
    file.sync_all()
}

/// Remove the temporary files a killed run left for these names (`.NAME.PID.tmp` of a
/// process that is no longer running). Where processes cannot be looked up (no `/proc`),
/// nothing is removed: such files are never read and are safe to delete by hand.
fn remove_stale_temps<'a>(dir: &Path, names: impl Iterator<Item = &'a str>) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let names: Vec<&str> = names.collect();
    let own = std::process::id().to_string();
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(file) = file.to_str() else { continue };
        let Some(rest) = file.strip_prefix('.').and_then(|f| f.strip_suffix(".tmp")) else {
            continue;
        };
        let Some((name, pid)) = rest.rsplit_once('.') else {
            continue;
        };
        let dead = pid != own
            && !pid.is_empty()
            && pid.bytes().all(|b| b.is_ascii_digit())
            && !Path::new("/proc").join(pid).exists();
        if dead && names.contains(&name) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// A hidden temporary name beside `path`, unique to this process.
fn temp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}
