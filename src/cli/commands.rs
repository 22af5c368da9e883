//! The commands. Each returns its exit code.

use std::path::Path;

use super::report::Reporter;
use super::{Cli, Command};
use crate::diag::{self, Diagnostic};
use crate::emit::SceneFormat;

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
        Command::Diff { old, new } => diff(&r, old, new),
        Command::Build {
            file,
            out_dir,
            gltf,
            check,
            timings,
        } => build(
            &r,
            file,
            &BuildOptions {
                out_dir,
                format: if *gltf {
                    SceneFormat::GltfSeparate
                } else {
                    SceneFormat::Glb
                },
                check: *check,
                timings: *timings,
            },
        ),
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

/// The front end on a model file: its data files are found beside it.
fn check_file(source: &str, path: &Path) -> (Option<crate::Checked>, Vec<Diagnostic>) {
    let base = path.parent().unwrap_or(Path::new(""));
    let base = if base.as_os_str().is_empty() {
        Path::new(".")
    } else {
        base
    };
    crate::check_in(source, base)
}

fn check(r: &Reporter, files: &[std::path::PathBuf]) -> u8 {
    let mut code = OK;
    let mut all: Vec<Diagnostic> = Vec::new();
    for path in files {
        let Some(source) = read(r, path) else {
            code = USAGE;
            continue;
        };
        let (_, diags) = check_file(&source, path);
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
    let (checked, diags) = check_file(&source, path);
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

/// `diff`: check both models (a model with errors prints its diagnostics, as
/// `check` does, and nothing is compared), build both, print the changes.
/// Warnings of the two models are not printed: `check` shows them.
fn diff(r: &Reporter, old: &Path, new: &Path) -> u8 {
    let (Some(old_source), Some(new_source)) = (read(r, old), read(r, new)) else {
        return USAGE;
    };
    let sides = [(old, &old_source), (new, &new_source)];
    let mut checked = Vec::new();
    let mut errors: Vec<Diagnostic> = Vec::new();
    for (path, source) in sides {
        let (c, diags) = check_file(source, path);
        if c.is_none() {
            r.diagnostics(&path.display().to_string(), source, &diags);
            errors.extend(diags);
        }
        checked.push(c);
    }
    let (Some(a), Some(b)) = (&checked[0], &checked[1]) else {
        r.summary(&errors);
        return FAILED;
    };
    match crate::diff::diff(a, b) {
        Ok(d) => {
            if r.json() {
                print!("{}", d.json_lines());
            } else {
                print!("{}", d.text());
            }
            if d.is_empty() {
                OK
            } else {
                FAILED
            }
        }
        Err(failed) => {
            for ((path, source), diags) in sides.iter().zip([&failed.old, &failed.new]) {
                r.diagnostics(&path.display().to_string(), source, diags);
            }
            errors.extend(failed.old);
            errors.extend(failed.new);
            r.summary(&errors);
            FAILED
        }
    }
}

struct BuildOptions<'a> {
    out_dir: &'a Path,
    format: SceneFormat,
    check: bool,
    timings: bool,
}

/// `build`: check, build, then write every output atomically or, with
/// `--check`, compare them with the files on disk. Nothing is written unless
/// the whole build succeeded.
fn build(r: &Reporter, path: &Path, opts: &BuildOptions) -> u8 {
    let started = std::time::Instant::now();
    let Some(source) = read(r, path) else {
        return USAGE;
    };
    let name = path.display().to_string();
    let mut timings = crate::build::Timings::default();
    let (checked, diags) = timings.record("check", || check_file(&source, path));
    r.diagnostics(&name, &source, &diags);
    let Some(checked) = checked else {
        r.summary(&diags);
        return FAILED;
    };
    let built = match crate::build::build(&checked, &mut timings) {
        Ok(b) => b,
        Err(errors) => {
            r.diagnostics(&name, &source, &errors);
            r.summary(&errors);
            return FAILED;
        }
    };
    r.diagnostics(&name, &source, &built.warnings);
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".into());
    let files = match timings.record("emit", || crate::emit::outputs(&built, &stem, opts.format)) {
        Ok(f) => f,
        Err(e) => {
            r.failure(&format!("cannot write the outputs of {name}: {e}"));
            return FAILED;
        }
    };
    let code = if opts.check {
        compare(r, opts.out_dir, &files)
    } else {
        let staged: Vec<_> = files
            .iter()
            .map(|f| (opts.out_dir.join(&f.name), &f.bytes[..]))
            .collect();
        match timings.record("write", || crate::build::output::write_all_atomic(&staged)) {
            Ok(()) => {
                for (p, bytes) in &staged {
                    eprintln!("wrote {} ({} bytes)", p.display(), bytes.len());
                }
                OK
            }
            Err(e) => {
                r.failure(&format!("cannot write to {}: {e}", opts.out_dir.display()));
                USAGE
            }
        }
    };
    if opts.timings {
        for (stage, d) in &timings.stages {
            eprintln!("{stage:>10} {:>9.3} ms", d.as_secs_f64() * 1e3);
        }
        eprintln!(
            "{:>10} {:>9.3} ms",
            "total",
            started.elapsed().as_secs_f64() * 1e3
        );
    }
    code
}

/// `build --check`: which outputs are missing or differ from what is on disk.
fn compare(r: &Reporter, dir: &Path, files: &[crate::emit::OutputFile]) -> u8 {
    let mut code = OK;
    for f in files {
        let path = dir.join(&f.name);
        match std::fs::read(&path) {
            Ok(bytes) if bytes == f.bytes => {}
            Ok(_) => {
                println!("differs: {}", path.display());
                code = FAILED;
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                println!("missing: {}", path.display());
                code = FAILED;
            }
            Err(e) => {
                r.failure(&format!("cannot read {}: {e}", path.display()));
                return USAGE;
            }
        }
    }
    code
}
