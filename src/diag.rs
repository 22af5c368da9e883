//! Diagnostics: what every stage reports, with stable codes and source spans.
//!
//! Stages never print; they return `Diagnostic`s. The CLI renders them either like
//! rustc (`file:line:col`, the source line, carets) or as JSON for tools. The
//! catalogue of codes lives in [`codes`], so a code is never reused for another
//! meaning.

use std::fmt;

use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term;
use serde::Serialize;

pub mod codes;

/// A byte range in the source text, `start..end`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }

    /// The smallest span covering both.
    pub fn join(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
}

impl From<pest::Span<'_>> for Span {
    fn from(s: pest::Span<'_>) -> Self {
        Span::new(s.start(), s.end())
    }
}

/// How bad a diagnostic is. Only errors fail a command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Error,
    Warning,
    Note,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
            Severity::Note => "note",
        })
    }
}

/// A span with a short message; the primary label is where the caret goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    pub span: Span,
    pub message: String,
    pub primary: bool,
}

/// One finding about the source: a code, a message, labelled spans, notes and help.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub code: &'static str,
    pub message: String,
    pub labels: Vec<Label>,
    pub notes: Vec<String>,
    pub help: Option<String>,
}

impl Diagnostic {
    fn new(severity: Severity, code: &'static str, message: impl Into<String>) -> Self {
        Diagnostic {
            severity,
            code,
            message: message.into(),
            labels: Vec::new(),
            notes: Vec::new(),
            help: None,
        }
    }

    pub fn error(code: &'static str, message: impl Into<String>) -> Self {
        Self::new(Severity::Error, code, message)
    }

    pub fn warning(code: &'static str, message: impl Into<String>) -> Self {
        Self::new(Severity::Warning, code, message)
    }

    pub fn note(code: &'static str, message: impl Into<String>) -> Self {
        Self::new(Severity::Note, code, message)
    }

    /// The main location, where the caret goes.
    pub fn primary(mut self, span: Span, message: impl Into<String>) -> Self {
        self.labels.push(Label {
            span,
            message: message.into(),
            primary: true,
        });
        self
    }

    /// A related location that explains the main one.
    pub fn secondary(mut self, span: Span, message: impl Into<String>) -> Self {
        self.labels.push(Label {
            span,
            message: message.into(),
            primary: false,
        });
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// The first primary span, used to sort diagnostics by position.
    pub fn primary_span(&self) -> Option<Span> {
        self.labels.iter().find(|l| l.primary).map(|l| l.span)
    }
}

/// Sorts diagnostics by position of their primary label, then code, so that the
/// report of a file does not depend on the order in which checks ran.
pub fn sort(diags: &mut [Diagnostic]) {
    diags.sort_by(|a, b| {
        let ka = (a.primary_span().unwrap_or_default(), a.code, &a.message);
        let kb = (b.primary_span().unwrap_or_default(), b.code, &b.message);
        ka.cmp(&kb)
    });
}

/// True when any diagnostic is an error.
pub fn has_errors(diags: &[Diagnostic]) -> bool {
    diags.iter().any(Diagnostic::is_error)
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(source.len());
    let offset = (0..=offset)
        .rev()
        .find(|&o| source.is_char_boundary(o))
        .unwrap_or(0);
    let before = &source[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = source[line_start..offset].chars().count() + 1;
    (line, column)
}

/// Renders diagnostics like rustc. `color` adds ANSI colours (terminals only).
pub fn render_human(diags: &[Diagnostic], file: &str, source: &str, color: bool) -> String {
    let files = SimpleFile::new(file, source);
    let config = term::Config::default();
    let mut out = String::new();
    for d in diags {
        let cs = to_codespan(d, source.len());
        if color {
            let mut buf = Vec::new();
            let mut w = term::termcolor::Ansi::new(&mut buf);
            let _ = term::emit_to_write_style(&mut w, &config, &files, &cs);
            out.push_str(&String::from_utf8_lossy(&buf));
        } else {
            let _ = term::emit_to_string(&mut out, &config, &files, &cs);
        }
    }
    out
}

fn to_codespan(d: &Diagnostic, len: usize) -> cs::Diagnostic<()> {
    let severity = match d.severity {
        Severity::Error => cs::Severity::Error,
        Severity::Warning => cs::Severity::Warning,
        Severity::Note => cs::Severity::Note,
    };
    let labels = d
        .labels
        .iter()
        .map(|l| {
            let range = l.span.start.min(len)..l.span.end.min(len);
            let style = if l.primary {
                cs::LabelStyle::Primary
            } else {
                cs::LabelStyle::Secondary
            };
            cs::Label::new(style, (), range).with_message(l.message.clone())
        })
        .collect();
    let mut notes = d
        .notes
        .iter()
        .map(|n| format!("note: {n}"))
        .collect::<Vec<_>>();
    if let Some(h) = &d.help {
        notes.push(format!("help: {h}"));
    }
    cs::Diagnostic::new(severity)
        .with_code(d.code)
        .with_message(d.message.clone())
        .with_labels(labels)
        .with_notes(notes)
}

#[derive(Serialize)]
struct JsonLabel<'a> {
    message: &'a str,
    primary: bool,
    line: usize,
    column: usize,
    start: usize,
    end: usize,
}

#[derive(Serialize)]
struct JsonDiagnostic<'a> {
    code: &'a str,
    severity: Severity,
    message: &'a str,
    file: &'a str,
    line: Option<usize>,
    column: Option<usize>,
    labels: Vec<JsonLabel<'a>>,
    notes: &'a [String],
    help: Option<&'a str>,
}

/// Renders diagnostics as JSON lines, one object per diagnostic.
pub fn render_json(diags: &[Diagnostic], file: &str, source: &str) -> String {
    let mut out = String::new();
    for d in diags {
        let labels: Vec<JsonLabel> = d
            .labels
            .iter()
            .map(|l| {
                let (line, column) = line_col(source, l.span.start);
                JsonLabel {
                    message: &l.message,
                    primary: l.primary,
                    line,
                    column,
                    start: l.span.start,
                    end: l.span.end,
                }
            })
            .collect();
        let primary = labels.iter().find(|l| l.primary);
        let json = JsonDiagnostic {
            code: d.code,
            severity: d.severity,
            message: &d.message,
            file,
            line: primary.map(|l| l.line),
            column: primary.map(|l| l.column),
            notes: &d.notes,
            help: d.help.as_deref(),
            labels,
        };
        out.push_str(&serde_json::to_string(&json).expect("diagnostic serialises"));
        out.push('\n');
    }
    out
}

/// A number for a message: three decimals, no trailing zeros, never `-0`.
pub fn round(x: f64) -> String {
    let s = format!("{:.3}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// A point for a message: `(x, y, z)`, each as [`round`] writes it.
pub fn point(p: [f64; 3]) -> String {
    format!("({}, {}, {})", round(p[0]), round(p[1]), round(p[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_characters_not_bytes() {
        let src = "ab\nçd e";
        assert_eq!(line_col(src, 0), (1, 1));
        assert_eq!(line_col(src, 3), (2, 1));
        assert_eq!(line_col(src, 6), (2, 3));
    }

    #[test]
    fn sort_orders_by_position() {
        let mut d = vec![
            Diagnostic::error("E0201", "b").primary(Span::new(9, 10), ""),
            Diagnostic::error("E0201", "a").primary(Span::new(1, 2), ""),
        ];
        sort(&mut d);
        assert_eq!(d[0].message, "a");
    }
}
