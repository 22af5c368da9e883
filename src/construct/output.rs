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
    write_all_atomic_after(Vec::new(), files)
}

/// A file already written to its temporary sibling ([`stage_with`]), renamed
/// into place by [`write_all_atomic_after`] (removed if dropped unrenamed).
pub struct Staged {
    tmp: tempfile::NamedTempFile,
    path: PathBuf,
}

/// Writes the file `path` to a temporary sibling through `write` (buffered),
/// without renaming it: for a file too large to hold, written as it is made.
pub fn stage_with(
    path: &Path,
    write: &mut dyn FnMut(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<Staged> {
    let mut tmp = temporary_beside(path)?;
    let mut out = std::io::BufWriter::with_capacity(1 << 20, tmp.as_file_mut());
    write(&mut out)?;
    out.flush()?;
    drop(out);
    Ok(Staged {
        tmp,
        path: path.to_path_buf(),
    })
}

/// [`write_all_atomic`], with files already staged: those are renamed into
/// place first, once every file is written; on an error nothing is replaced.
pub fn write_all_atomic_after<B: AsRef<[u8]> + Sync>(
    already: Vec<Staged>,
    files: &[(PathBuf, B)],
) -> std::io::Result<()> {
    let staged = files
        .par_iter()
        .map(|(path, bytes)| stage(path, bytes.as_ref(), false).map(|tmp| (tmp, path)))
        .collect::<std::io::Result<Vec<_>>>()?;
    for s in already {
        s.tmp.persist(&s.path).map_err(|e| e.error)?;
    }
    for (tmp, path) in staged {
        tmp.persist(path).map_err(|e| e.error)?;
    }
    Ok(())
}

/// `bytes` in a temporary file beside `path`, flushed to the disk if `sync`.
fn stage(path: &Path, bytes: &[u8], sync: bool) -> std::io::Result<tempfile::NamedTempFile> {
    let mut tmp = temporary_beside(path)?;
    tmp.write_all(bytes)?;
    if sync {
        tmp.as_file().sync_all()?;
    }
    Ok(tmp)
}

/// An empty temporary file beside `path`, with the permissions `path` has
/// (or rw-r--r-- for a new file).
fn temporary_beside(path: &Path) -> std::io::Result<tempfile::NamedTempFile> {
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
    builder.tempfile_in(dir)
}
