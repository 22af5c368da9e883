//! Writing outputs so that a reader never sees a half-written file: each file is
//! written to a temporary file in the same directory and renamed into place,
//! and a set of outputs is renamed only once every one of them is complete.
//!
//! Atomicity (a reader sees the old file or the new one, never a mixture, and
//! a failed build replaces nothing) comes from the temporary file and the
//! rename alone. Flushing the data to the disk (`fsync`) before the rename adds
//! durability across a crash of the machine: without it, a file renamed just
//! before a power loss may come back empty or partly written on some file
//! systems. [`write_atomic`] (used to rewrite sources in place, which exist
//! nowhere else) keeps that flush. [`write_all_atomic`] (the outputs of a
//! build) does not: they are derived from the source, `build --check` tells
//! whether the files on disk are the outputs of the source, and building again
//! restores them, while flushing the ~100 MB scene of a large network costs
//! more wall-clock time than building it.

use std::io::Write;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

/// Writes one file atomically (temporary file + rename), flushed to the disk
/// before the rename so that it survives a crash.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = stage(path, bytes, true)?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// Writes every file to a temporary sibling first (in parallel); only when all
/// are written are they renamed into place, in order. On an error nothing is
/// replaced. Not flushed to the disk: see the module documentation.
pub fn write_all_atomic<B: AsRef<[u8]> + Sync>(files: &[(PathBuf, B)]) -> std::io::Result<()> {
    let staged = files
        .par_iter()
        .map(|(path, bytes)| stage(path, bytes.as_ref(), false).map(|tmp| (tmp, path)))
        .collect::<std::io::Result<Vec<_>>>()?;
    for (tmp, path) in staged {
        tmp.persist(path).map_err(|e| e.error)?;
    }
    Ok(())
}

/// `bytes` in a temporary file beside `path`, flushed to the disk if `sync`.
fn stage(path: &Path, bytes: &[u8], sync: bool) -> std::io::Result<tempfile::NamedTempFile> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)?;
    let mut builder = tempfile::Builder::new();
    builder.prefix(".faultline-");
    // A replaced file keeps its permissions (`fmt` rewrites sources in
    // place); a new one is an ordinary file to commit and share,
    // rw-r--r--, not a private temporary (tempfile's rw-------).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path).map_or(0o644, |m| m.permissions().mode() & 0o7777);
        builder.permissions(std::fs::Permissions::from_mode(mode));
    }
    let mut tmp = builder.tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    if sync {
        tmp.as_file().sync_all()?;
    }
    Ok(tmp)
}
