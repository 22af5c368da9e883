//! Writing outputs so that a reader never sees a half-written file: each file is
//! written to a temporary file in the same directory and renamed into place,
//! and a set of outputs is renamed only once every one of them is complete.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes one file atomically (temporary file + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_all_atomic(&[(path.to_path_buf(), bytes.to_vec())])
}

/// Writes every file to a temporary sibling first; only when all are written
/// and flushed are they renamed into place. On an error nothing is replaced.
pub fn write_all_atomic(files: &[(PathBuf, Vec<u8>)]) -> std::io::Result<()> {
    let mut staged = Vec::with_capacity(files.len());
    for (path, bytes) in files {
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
        tmp.as_file().sync_all()?;
        staged.push((tmp, path));
    }
    for (tmp, path) in staged {
        tmp.persist(path).map_err(|e| e.error)?;
    }
    Ok(())
}
