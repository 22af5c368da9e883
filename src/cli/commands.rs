//! The commands. Each returns its exit code.

use std::path::Path;

use super::report::Reporter;
use super::{Cli, Command};
use crate::diag::{self, Diagnostic};

/// Exit code: success.
const OK: u8 = 0;
/// Exit code: the model has errors, or a `--check` found a difference.
const FAILED: u8 = 1;
/// Exit code: usage or I/O error.
const USAGE: u8 = 2;

pub fn run(cli: &Cli) -> u8 {
    let r = Reporter::new(cli);
    match &cli.command {
        Command::Check { files } => check(&r, files),
        Command::Order { file, dot } => order(&r, file, *dot),
        Command::Fmt { files, check } => fmt(&r, files, *check),
    }
}

/// Reads a source file, reporting I/O problems as usage errors.
fn read(r: &Reporter, path: &Path) -> Option<String> {
    match std::fs::read_to_string(path) {
        Ok(s) => Some(s),
        Err(e) => {
            r.failure(&format!("cannot read {}: {e}", path.display()));
            None
        }
    }
}

fn check(r: &Reporter, files: &[std::path::PathBuf]) -> u8 {
    let mut code = OK;
    let mut all: Vec<Diagnostic> = Vec::new();
    for path in files {
        let Some(source) = read(r, path) else {
            code = USAGE;
            continue;
        };
        let (_, diags) = crate::check(&source);
        r.diagnostics(&path.display().to_string(), &source, &diags);
        if diag::has_errors(&diags) && code == OK {
            code = FAILED;
        }
        all.extend(diags);
    }
    r.summary(&all);
    code
}

fn order(r: &Reporter, path: &Path, dot: bool) -> u8 {
    let Some(source) = read(r, path) else {
        return USAGE;
    };
    let (checked, diags) = crate::check(&source);
    r.diagnostics(&path.display().to_string(), &source, &diags);
    let Some(checked) = checked else {
        r.summary(&diags);
        return FAILED;
    };
    let model = checked.model();
    if dot {
        print!("{}", crate::check::to_dot(model));
    } else {
        for id in &checked.plan.order {
            println!("{}", model.fault(*id).name);
        }
    }
    OK
}

fn fmt(r: &Reporter, files: &[std::path::PathBuf], check_only: bool) -> u8 {
    let mut code = OK;
    for path in files {
        let Some(source) = read(r, path) else {
            code = USAGE;
            continue;
        };
        let file = match crate::syntax::parse(&source) {
            Ok(file) => file,
            Err(diags) => {
                r.diagnostics(&path.display().to_string(), &source, &diags);
                code = code.max(FAILED);
                continue;
            }
        };
        let formatted = crate::fmt::format(&file, &source);
        if formatted == source {
            continue;
        }
        if check_only {
            println!("{}", path.display());
            code = code.max(FAILED);
        } else if let Err(e) = crate::build::output::write_atomic(path, formatted.as_bytes()) {
            r.failure(&format!("cannot write {}: {e}", path.display()));
            code = USAGE;
        }
    }
    code
}
