//! Printing diagnostics the way the user asked: human or JSON, coloured or not.

use std::io::{IsTerminal, Write};

use super::{Cli, Color, MessageFormat};
use crate::diag::{self, Diagnostic};

/// Where diagnostics go and how they look.
pub struct Reporter {
    format: MessageFormat,
    color: bool,
    quiet: bool,
}

impl Reporter {
    pub fn new(cli: &Cli) -> Self {
        let color = match cli.color {
            Color::Always => true,
            Color::Never => false,
            Color::Auto => {
                std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none()
            }
        };
        Reporter {
            format: cli.message_format,
            color,
            quiet: cli.quiet,
        }
    }

    /// Prints diagnostics of one file: human to stderr, JSON to stdout (so that
    /// tools can read it while humans still see the command's own errors).
    pub fn diagnostics(&self, file: &str, source: &str, diags: &[Diagnostic]) {
        // Nothing to print: the renderer would still index the source's
        // lines (20 ms of a 0.3 s `check` of 10,000 faults).
        if diags.is_empty() {
            return;
        }
        match self.format {
            MessageFormat::Human => {
                let text = diag::render_human(diags, file, source, self.color);
                let _ = std::io::stderr().write_all(text.as_bytes());
            }
            MessageFormat::Json => {
                let text = diag::render_json(diags, file, source);
                let _ = std::io::stdout().write_all(text.as_bytes());
            }
        }
    }

    /// Whether output is JSON lines (`--message-format json`).
    pub fn json(&self) -> bool {
        self.format == MessageFormat::Json
    }

    /// A usage or I/O problem that is not about the source text.
    pub fn failure(&self, message: &str) {
        match self.format {
            MessageFormat::Human => eprintln!("error: {message}"),
            MessageFormat::Json => {
                let obj =
                    serde_json::json!({ "severity": "error", "code": null, "message": message });
                println!("{obj}");
            }
        }
    }

    /// `--quiet`: only diagnostics and errors.
    pub fn quiet(&self) -> bool {
        self.quiet
    }

    /// The one-line summary of a success, for a human: stderr, not with
    /// `--quiet` nor in JSON mode (a tool reads the result, not a sentence).
    pub fn progress(&self, line: &str) {
        if !self.quiet && self.format == MessageFormat::Human {
            eprintln!("{line}");
        }
    }

    /// The closing summary line of a check (human format only).
    pub fn summary(&self, diags: &[Diagnostic]) {
        if self.format != MessageFormat::Human {
            return;
        }
        let errors = diags.iter().filter(|d| d.is_error()).count();
        let warnings = diags
            .iter()
            .filter(|d| d.severity == diag::Severity::Warning)
            .count();
        if errors > 0 {
            eprintln!("error: {}", counted(errors, "error", warnings));
        } else if warnings > 0 {
            eprintln!("warning: {}", counted(0, "", warnings));
        }
    }
}

fn counted(errors: usize, _: &str, warnings: usize) -> String {
    let plural = |n: usize, w: &str| format!("{n} {w}{}", if n == 1 { "" } else { "s" });
    match (errors, warnings) {
        (0, w) => format!("{} emitted", plural(w, "warning")),
        (e, 0) => format!("could not compile: {}", plural(e, "error")),
        (e, w) => format!(
            "could not compile: {} and {}",
            plural(e, "error"),
            plural(w, "warning")
        ),
    }
}

/// What a model holds, for the one-line summary of a success:
/// "7 faults, 13 relations, 0 warnings".
pub fn contents(
    faults: usize,
    relations: usize,
    parts: Option<usize>,
    diags: &[Diagnostic],
) -> String {
    let plural = |n: usize, w: &str| format!("{n} {w}{}", if n == 1 { "" } else { "s" });
    let warnings = diags
        .iter()
        .filter(|d| d.severity == diag::Severity::Warning)
        .count();
    let notes = diags
        .iter()
        .filter(|d| d.severity == diag::Severity::Note)
        .count();
    let mut items = vec![plural(faults, "fault"), plural(relations, "relation")];
    items.extend(parts.map(|p| plural(p, "part")));
    items.push(plural(warnings, "warning"));
    if notes > 0 {
        items.push(plural(notes, "note"));
    }
    items.join(", ")
}
