//! The commands. Each returns its exit code.

use std::io::IsTerminal;
use std::path::Path;

use super::report::{contents, Reporter};
use super::{Cli, Command};
use crate::diag::{self, Diagnostic};
use crate::emit::SceneFormat;

/// Exit code: success.
pub(super) const OK: u8 = 0;
/// Exit code: the model has errors, or a `--check` found a difference.
pub(super) const FAILED: u8 = 1;
/// Exit code: usage or I/O error.
pub(super) const USAGE: u8 = 2;

pub fn run(cli: &Cli) -> u8 {
    let r = Reporter::new(cli);
    match &cli.command {
        Command::Check { files } => check(&r, files),
        Command::Order { file, dot } => order(&r, file, *dot),
        Command::Fmt { files, check } => fmt(&r, files, *check),
        Command::Diff { old, new } => diff(&r, old, new),
        Command::Where {
            file,
            coords,
            points,
        } => super::locate::run(&r, file, coords, points.as_deref()),
        Command::Build {
            file,
            out_dir,
            gltf,
            format: names,
            check,
            timings,
            max_memory,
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
                formats: names.iter().flat_map(|n| n.formats()).copied().collect(),
                check: *check,
                timings: *timings,
                max_memory: *max_memory,
                open: false,
            },
        ),
        Command::View {
            file,
            out_dir,
            no_open,
        } => build(
            &r,
            file,
            &BuildOptions {
                out_dir,
                format: SceneFormat::Glb,
                formats: vec![crate::emit::Format::Html],
                check: false,
                timings: false,
                max_memory: None,
                open: !*no_open,
            },
        ),
    }
}

/// Why a source file gave no text; either way it has been reported.
pub(super) enum Unread {
    /// An I/O failure: a usage error (exit 2).
    Io,
    /// Bytes that are not UTF-8: an error in the file (E0107, exit 1).
    NotUtf8(Diagnostic),
}

impl Unread {
    /// The exit code, after the closing summary of an error in the file.
    pub(super) fn exit(self, r: &Reporter) -> u8 {
        match self {
            Unread::Io => USAGE,
            Unread::NotUtf8(d) => {
                r.summary(&[d]);
                FAILED
            }
        }
    }
}

/// Reads a source file: I/O problems are usage errors, text that is not
/// UTF-8 is reported as a located error in the file.
pub(super) fn read(r: &Reporter, path: &Path) -> Result<String, Unread> {
    let bytes = std::fs::read(path).map_err(|e| {
        r.failure(&format!("cannot read {}: {e}", path.display()));
        Unread::Io
    })?;
    crate::syntax::decode(bytes).map_err(|bad| {
        let name = path.display().to_string();
        r.diagnostics(&name, &bad.text, std::slice::from_ref(&bad.error));
        Unread::NotUtf8(*bad.error)
    })
}

/// The front end on a model file: its data files are found beside it.
pub(super) fn check_file(source: &str, path: &Path) -> (Option<crate::Checked>, Vec<Diagnostic>) {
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
        let source = match read(r, path) {
            Ok(source) => source,
            Err(Unread::Io) => {
                code = USAGE;
                continue;
            }
            Err(Unread::NotUtf8(d)) => {
                code = code.max(FAILED);
                all.push(d);
                continue;
            }
        };
        let (checked, diags) = check_file(&source, path);
        r.diagnostics(&path.display().to_string(), &source, &diags);
        if diag::has_errors(&diags) && code == OK {
            code = FAILED;
        }
        if let Some(c) = checked {
            let m = c.model();
            let what = contents(m.faults.len(), m.relations.len(), None, &diags);
            r.progress(&format!("checked {}: {what}", path.display()));
        }
        all.extend(diags);
    }
    r.summary(&all);
    code
}

fn order(r: &Reporter, path: &Path, dot: bool) -> u8 {
    let source = match read(r, path) {
        Ok(source) => source,
        Err(e) => return e.exit(r),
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
        let source = match read(r, path) {
            Ok(source) => source,
            Err(e) => {
                code = code.max(e.exit(r));
                continue;
            }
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
        } else if let Err(e) = crate::construct::output::write_atomic(path, formatted.as_bytes()) {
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
    let (old_source, new_source) = match (read(r, old), read(r, new)) {
        (Ok(a), Ok(b)) => (a, b),
        (a, b) => return unread_pair(r, a.err(), b.err()),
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

/// The exit code of `diff` when one of its files gave no text: a usage
/// error if either could not be read, else the errors of both in one summary.
fn unread_pair(r: &Reporter, old: Option<Unread>, new: Option<Unread>) -> u8 {
    let mut errors = Vec::new();
    for e in [old, new].into_iter().flatten() {
        match e {
            Unread::Io => return USAGE,
            Unread::NotUtf8(d) => errors.push(d),
        }
    }
    r.summary(&errors);
    FAILED
}

/// Opens `page` with the system's opener, without waiting for the browser;
/// a failure is reported but the page is written, so it is not an error.
fn open_page(r: &Reporter, page: &Path) {
    let (program, args): (&str, &[&str]) = if cfg!(target_os = "macos") {
        ("open", &[])
    } else if cfg!(windows) {
        ("cmd", &["/C", "start", ""])
    } else {
        ("xdg-open", &[])
    };
    let spawned = std::process::Command::new(program)
        .args(args)
        .arg(page)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    if let Err(e) = spawned {
        r.failure(&format!(
            "cannot open {} with {program}: {e}; open it in a browser",
            page.display()
        ));
    }
}

struct BuildOptions<'a> {
    out_dir: &'a Path,
    format: SceneFormat,
    formats: Vec<crate::emit::Format>,
    check: bool,
    timings: bool,
    max_memory: Option<u64>,
    /// Open the viewer page once written (`view`).
    open: bool,
}

/// Runs `f`, which prints, with the progress line (if any) out of the way.
fn around(progress: &Option<super::progress::Progress>, f: impl FnOnce()) {
    match progress {
        Some(p) => p.suspend(f),
        None => f(),
    }
}

/// `build`: check, build, then write every output atomically or, with
/// `--check`, compare them with the files on disk. Nothing is written unless
/// the whole build succeeded.
fn build(r: &Reporter, path: &Path, opts: &BuildOptions) -> u8 {
    let started = std::time::Instant::now();
    let source = match read(r, path) {
        Ok(source) => source,
        Err(e) => return e.exit(r),
    };
    let name = path.display().to_string();
    let show = super::progress::wanted(
        std::io::stderr().is_terminal(),
        std::env::var_os("CI").is_some(),
        r.quiet(),
        r.json(),
    );
    let progress = super::progress::Progress::start(&name, show);
    let mut timings = match &progress {
        Some(p) => crate::construct::Timings::watched(p.watcher()),
        None => crate::construct::Timings::default(),
    };
    let (checked, diags) = timings.record("check", || check_file(&source, path));
    around(&progress, || r.diagnostics(&name, &source, &diags));
    let Some(checked) = checked else {
        drop(progress);
        r.summary(&diags);
        return FAILED;
    };
    if let Err(e) = within_budget(&checked, &source, opts.max_memory) {
        drop(progress);
        r.diagnostics(&name, &source, std::slice::from_ref(&e));
        r.summary(&[e]);
        return FAILED;
    }
    let built = match crate::construct::construct_timed(&checked, &Default::default(), &mut timings)
    {
        Ok(b) => b,
        Err(errors) => {
            drop(progress);
            r.diagnostics(&name, &source, &errors);
            r.summary(&errors);
            return FAILED;
        }
    };
    around(&progress, || r.diagnostics(&name, &source, &built.warnings));
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".into());
    // A build that writes streams the glb to its temporary file as it is
    // made (renamed with the rest once all are written); `--check` compares
    // every file, so it holds them.
    let mut streamed_files = Vec::new();
    let made = timings.record("emit", || {
        if opts.check {
            crate::emit::outputs_of(&built, &stem, opts.format, &opts.formats).map(|files| {
                crate::emit::Outputs {
                    streamed: Vec::new(),
                    files,
                }
            })
        } else {
            let mut sink = |name: &str,
                            write: &mut dyn FnMut(
                &mut dyn std::io::Write,
            ) -> std::io::Result<()>| {
                let staged = crate::construct::output::stage_with(&opts.out_dir.join(name), write)?;
                streamed_files.push(staged);
                Ok(())
            };
            crate::emit::outputs_streaming(&built, &stem, opts.format, &opts.formats, &mut sink)
        }
    });
    let (streamed, files) = match made {
        Ok(o) => (o.streamed, o.files),
        Err(crate::emit::EmitError::Write { message, .. }) => {
            drop(progress);
            r.failure(&format!(
                "cannot write to {}: {message}",
                opts.out_dir.display()
            ));
            return USAGE;
        }
        Err(e) => {
            drop(progress);
            r.failure(&format!("cannot write the outputs of {name}: {e}"));
            return FAILED;
        }
    };
    let written: Vec<&str> = streamed
        .iter()
        .map(|f| f.name.as_str())
        .chain(files.iter().map(|f| f.name.as_str()))
        .collect();
    // Read before the new manifest replaces the old one.
    let stale = super::stale::stale_outputs(opts.out_dir, &stem, &written);
    let code = if opts.check {
        drop(progress);
        let inputs = changed_inputs(opts.out_dir, &files, &checked.inputs);
        let outputs = compare(r, opts.out_dir, &files).max(report_stale(&stale));
        if outputs == OK && !inputs {
            OK
        } else {
            outputs.max(FAILED)
        }
    } else {
        let staged: Vec<_> = files
            .iter()
            .map(|f| (opts.out_dir.join(&f.name), &f.bytes[..]))
            .collect();
        let written = timings.record("write", || {
            crate::construct::output::write_all_atomic_after(streamed_files, &staged)
        });
        drop(progress);
        match written {
            Ok(()) => {
                let sizes = streamed
                    .iter()
                    .map(|f| (opts.out_dir.join(&f.name), f.len))
                    .chain(staged.iter().map(|(p, b)| (p.clone(), b.len() as u64)));
                for (p, len) in sizes.filter(|_| !r.quiet()) {
                    eprintln!("wrote {} ({} bytes)", p.display(), len);
                }
                let code = remove_stale(r, &stale);
                if opts.open {
                    open_page(r, &opts.out_dir.join(format!("{stem}.html")));
                }
                code
            }
            Err(e) => {
                r.failure(&format!("cannot write to {}: {e}", opts.out_dir.display()));
                USAGE
            }
        }
    };
    if code == OK {
        let m = checked.model();
        let warned: Vec<Diagnostic> = diags.into_iter().chain(built.warnings).collect();
        let what = contents(
            m.faults.len(),
            m.relations.len(),
            Some(built.network.parts.len()),
            &warned,
        );
        let done = if opts.check {
            let dir = opts.out_dir.display();
            format!("checked the outputs of {name} in {dir}: up to date;")
        } else {
            format!("built {name}:")
        };
        let secs = started.elapsed().as_secs_f64();
        r.progress(&format!("{done} {what}, {secs:.2} s"));
    }
    if opts.timings {
        let mut rows: Vec<(&str, f64)> = timings
            .stages
            .iter()
            .map(|(stage, d)| (*stage, d.as_secs_f64() * 1e3))
            .collect();
        rows.push(("total", started.elapsed().as_secs_f64() * 1e3));
        eprint!("{}", timing_table(&rows));
    }
    code
}

/// The budget check before a build: E0313 when the estimated peak memory
/// exceeds `--max-memory` or the memory available. The source is parsed again
/// only to locate the error.
pub(super) fn within_budget(
    checked: &crate::Checked,
    source: &str,
    max_memory: Option<u64>,
) -> Result<(), Diagnostic> {
    use crate::check::budget;
    let Some(limit) = super::memory::limit(max_memory) else {
        return Ok(());
    };
    let model = checked.model();
    if budget::estimate(model).bytes <= limit.bytes {
        return Ok(());
    }
    let file = crate::syntax::parse(source).ok();
    budget::check(model, file.as_ref(), &checked.lowered.spans.faults, limit)
        .map(|_| ())
        .map_err(|d| *d)
}

/// `--timings`: stage names left-aligned, milliseconds right-aligned, each
/// column as wide as its widest entry.
fn timing_table(rows: &[(&str, f64)]) -> String {
    let cells: Vec<(&str, String)> = rows
        .iter()
        .map(|(s, ms)| (*s, format!("{ms:.3}")))
        .collect();
    let name_w = cells.iter().map(|(s, _)| s.len()).max().unwrap_or(0);
    let ms_w = cells.iter().map(|(_, ms)| ms.len()).max().unwrap_or(0);
    cells
        .iter()
        .map(|(s, ms)| format!("{s:<name_w$}  {ms:>ms_w$} ms\n"))
        .collect()
}

/// `build --check`: which data files differ from those the manifest on disk
/// recorded (by SHA-256), printed as `input changed: <path>`; true if any.
/// Outputs made from a changed input differ too, but this names the cause.
fn changed_inputs(
    dir: &Path,
    files: &[crate::emit::OutputFile],
    inputs: &crate::model::Inputs,
) -> bool {
    let Some(manifest) = files.iter().find(|f| f.name.ends_with(".manifest.ron")) else {
        return false;
    };
    let Ok(text) = std::fs::read_to_string(dir.join(&manifest.name)) else {
        return false;
    };
    let Some(recorded) = crate::emit::manifest::input_hashes(&text) else {
        return false;
    };
    let mut changed = false;
    for f in &inputs.files {
        match recorded.iter().find(|(path, _)| *path == f.path) {
            Some((_, sha)) if *sha == f.sha256 => {}
            Some(_) => {
                println!("input changed: {}", f.path);
                changed = true;
            }
            None => {
                println!("input not in the manifest: {}", f.path);
                changed = true;
            }
        }
    }
    for (path, _) in &recorded {
        if !inputs.files.iter().any(|f| f.path == *path) {
            println!("input no longer read: {path}");
            changed = true;
        }
    }
    changed
}

/// `build --check`: the previous build's outputs that this one no longer
/// writes, one `stale:` line each; exit 1 if there are any.
fn report_stale(stale: &[std::path::PathBuf]) -> u8 {
    for path in stale {
        println!("stale: {}", path.display());
    }
    if stale.is_empty() {
        OK
    } else {
        FAILED
    }
}

/// After a successful write: removes the previous build's outputs that this
/// one no longer writes (see [`super::stale`]).
fn remove_stale(r: &Reporter, stale: &[std::path::PathBuf]) -> u8 {
    for path in stale {
        match std::fs::remove_file(path) {
            Ok(()) => {
                if !r.quiet() {
                    eprintln!("removed {} (no longer an output)", path.display());
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => {
                r.failure(&format!("cannot remove {}: {e}", path.display()));
                return USAGE;
            }
        }
    }
    OK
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
