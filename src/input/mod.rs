//! Interpretation data files: scattered picks (CSV or whitespace XYZ), fault
//! sticks and GOCAD TSurf. One reader per format; each turns a file's text
//! into fitting samples or a located [`DataError`], never half a result.
//!
//! Reading is pure (text in, samples out); [`Sources`] is the one step that
//! touches the file system, reading every file a model names, relative to the
//! model file's directory, and hashing its bytes (SHA-256) for the manifest.

pub mod points;
pub mod sticks;
pub mod tsurf;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::geometry::fit::{Sample, MAX_POINTS};

/// Largest input file read (bytes): a dense TSurf of a large fault is a few
/// tens of MB; anything beyond this is not an interpretation.
pub const MAX_FILE_BYTES: u64 = 256 << 20;

/// A problem in a data file, located there (1-based line and column) with the
/// row's text.
#[derive(Clone, Debug, PartialEq)]
pub struct DataError {
    pub code: &'static str,
    pub message: String,
    pub line: usize,
    pub column: usize,
    pub row: String,
}

impl DataError {
    pub(crate) fn at(
        code: &'static str,
        message: impl Into<String>,
        line: &Line,
        column: usize,
    ) -> Self {
        DataError {
            code,
            message: message.into(),
            line: line.number,
            column,
            row: line.text.to_string(),
        }
    }

    /// An error about the file as a whole (line 0: no row to show).
    pub(crate) fn whole(code: &'static str, message: impl Into<String>) -> Self {
        DataError {
            code,
            message: message.into(),
            line: 0,
            column: 0,
            row: String::new(),
        }
    }
}

/// What a reader gives: the samples (in file order), the object's name if
/// the file has one, and how many sticks (or objects' faces) they came in.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSet {
    pub samples: Vec<Sample>,
    pub name: Option<String>,
    pub groups: usize,
    /// The 1-based line of each sample, for locating residuals.
    pub lines: Vec<usize>,
    /// A mesh's triangles by sample index (a TSurf's; empty for picks).
    pub triangles: Vec<[usize; 3]>,
}

/// One line of a file with its number.
pub(crate) struct Line<'a> {
    pub number: usize,
    pub text: &'a str,
}

/// Lines with numbers, a trailing `\r` removed.
pub(crate) fn lines(text: &str) -> impl Iterator<Item = Line<'_>> {
    text.split('\n').enumerate().map(|(k, t)| Line {
        number: k + 1,
        text: t.strip_suffix('\r').unwrap_or(t),
    })
}

/// Fields split on commas, semicolons or whitespace, each with its 1-based
/// column.
pub(crate) fn fields(text: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start = None;
    for (k, ch) in text.char_indices() {
        let sep = ch == ',' || ch == ';' || ch.is_whitespace();
        match (sep, start) {
            (true, Some(s)) => {
                out.push((s + 1, &text[s..k]));
                start = None;
            }
            (false, None) => start = Some(k),
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s + 1, &text[s..]));
    }
    out
}

/// A finite number from a field, or a located error.
pub(crate) fn number(field: (usize, &str), line: &Line, what: &str) -> Result<f64, DataError> {
    let v: f64 = field.1.parse().map_err(|_| {
        DataError::at(
            crate::diag::codes::DATA_MALFORMED,
            format!("`{}` is not a number ({what})", field.1),
            line,
            field.0,
        )
    })?;
    if !v.is_finite() || v.abs() > crate::model::MAX_COORDINATE {
        return Err(DataError::at(
            crate::diag::codes::DATA_NOT_FINITE,
            format!(
                "`{}` is not a finite coordinate within ±1e9 ({what})",
                field.1
            ),
            line,
            field.0,
        ));
    }
    Ok(v)
}

/// Refuses a file with more samples than one fit takes, before it is read
/// further (bounded memory).
pub(crate) fn check_count(count: usize, line: &Line) -> Result<(), DataError> {
    if count >= MAX_POINTS {
        return Err(DataError::at(
            crate::diag::codes::DATA_TOO_LARGE,
            format!("more than {MAX_POINTS} points"),
            line,
            1,
        ));
    }
    Ok(())
}

/// An input file as read: its text and the SHA-256 of its bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct InputFile {
    /// The path as the model wrote it.
    pub path: String,
    pub text: String,
    /// Lower-case hex.
    pub sha256: String,
}

/// Every input file a model names, read relative to a base directory (the
/// model file's). Without a base directory nothing is read and a model naming
/// a file gets a located error.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sources {
    pub base: Option<PathBuf>,
    /// By path as written; `Err` holds why the file could not be read.
    pub files: BTreeMap<String, Result<InputFile, String>>,
}

impl Sources {
    /// Reads each of `paths` (as written in the model) under `base`.
    pub fn read<'a>(base: &Path, paths: impl IntoIterator<Item = &'a str>) -> Sources {
        let mut files = BTreeMap::new();
        for path in paths {
            if files.contains_key(path) {
                continue;
            }
            files.insert(path.to_string(), read_one(base, path));
        }
        Sources {
            base: Some(base.to_path_buf()),
            files,
        }
    }

    /// The file at `path`, once read.
    pub fn get(&self, path: &str) -> Option<&Result<InputFile, String>> {
        self.files.get(path)
    }
}

fn read_one(base: &Path, path: &str) -> Result<InputFile, String> {
    use std::io::Read;
    let full = base.join(path);
    let file =
        std::fs::File::open(&full).map_err(|e| format!("cannot open {path}: {}", io_reason(&e)))?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {path}: {}", io_reason(&e)))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(format!(
            "{} is larger than {} MiB",
            full.display(),
            MAX_FILE_BYTES >> 20
        ));
    }
    let sha256 = Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let text = String::from_utf8(bytes).map_err(|e| {
        format!(
            "{} is not UTF-8 text (byte {})",
            full.display(),
            e.utf8_error().valid_up_to()
        )
    })?;
    Ok(InputFile {
        path: path.to_string(),
        text,
        sha256,
    })
}

/// The reason of an I/O error without the OS error number (which differs
/// between systems).
fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        _ => e.kind().to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_with_too_many_points_is_refused_before_it_is_read_on() {
        let line = Line {
            number: 7,
            text: "1 2 3",
        };
        assert!(check_count(MAX_POINTS - 1, &line).is_ok());
        let e = check_count(MAX_POINTS, &line).unwrap_err();
        assert_eq!((e.code, e.line), (crate::diag::codes::DATA_TOO_LARGE, 7));
    }

    #[test]
    fn fields_split_on_commas_and_whitespace_with_columns() {
        assert_eq!(
            fields(" 1, 2\t3;x"),
            vec![(2, "1"), (5, "2"), (7, "3"), (9, "x")]
        );
    }
}
