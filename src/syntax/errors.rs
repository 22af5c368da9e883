//! Syntax errors in words, and where to resume after one.
//!
//! pest tells us the furthest position it reached and the rules it tried there.
//! This module turns that into what a user can act on: the expected things named
//! as they are written (`;`, "a point `(x, y, z)`"), the statement they belong to
//! (found with the token view of [`super::lexer`]), and a caret at the end of the
//! previous token when a statement is merely unfinished. Rule names never reach
//! the user.

use super::lexer::{Tok, TokKind};
use super::parser::Rule;
use crate::diag::{codes, Diagnostic, Span};

const FAULT_PROPS: &[&str] = &[
    "label",
    "degree",
    "thickness",
    "slip",
    "color",
    "resolution",
    "control",
    "through",
    "knots",
];
const MODEL_PROPS: &[&str] = &[
    "units",
    "crs",
    "bounds",
    "resolution",
    "tolerance",
    "origin",
];
const PROFILE_PROPS: &[&str] = &["elevation", "section"];
const VERBS: &[&str] = &["cuts", "abuts", "after"];

/// The tokens around an error position.
struct Around<'a> {
    source: &'a str,
    toks: &'a [Tok],
    /// Index of the first non-comment token of the item being parsed.
    item: usize,
    /// Index of the token at (or after) the error position; `toks.len()` at EOF.
    found: usize,
}

impl<'a> Around<'a> {
    fn found(&self) -> Option<&'a Tok> {
        self.toks.get(self.found)
    }

    fn text(&self, i: usize) -> &'a str {
        self.toks.get(i).map_or("", |t| t.text(self.source))
    }

    /// The last non-comment token before the error, within the item.
    fn prev(&self) -> Option<usize> {
        (self.item..self.found.min(self.toks.len()))
            .rev()
            .find(|&i| !self.toks[i].is_comment())
    }

    fn on_later_line(&self, prev: usize, found: &Tok) -> bool {
        let from = self.toks[prev].span.end;
        self.source
            .get(from..found.span.start)
            .is_some_and(|gap| gap.contains('\n'))
    }
}

/// Describes the failure of the item starting at byte `item_start`, where pest
/// stopped at byte `at` expecting one of `positives`.
pub(super) fn describe(
    source: &str,
    toks: &[Tok],
    item_start: usize,
    at: usize,
    positives: &[Rule],
) -> Diagnostic {
    let around = Around {
        source,
        toks,
        item: first_token_at(toks, item_start),
        found: toks.partition_point(|t| t.span.end <= at),
    };
    match around.found().map(|t| t.kind) {
        Some(TokKind::BlockComment { closed: false }) => unterminated_comment(&around),
        Some(TokKind::Str { closed: false }) => unterminated_string(&around),
        _ => expected(&around, at, positives),
    }
}

fn first_token_at(toks: &[Tok], pos: usize) -> usize {
    let i = toks.partition_point(|t| t.span.start < pos);
    (i..toks.len())
        .find(|&i| !toks[i].is_comment())
        .unwrap_or(toks.len())
}

fn unterminated_comment(a: &Around) -> Diagnostic {
    let start = a.found().map_or(0, |t| t.span.start);
    Diagnostic::error(codes::SYNTAX, "unterminated block comment")
        .primary(Span::new(start, start + 2), "this comment is never closed")
        .with_note("block comments do not nest: the first `*/` closes a comment")
        .with_help("close the comment with `*/`")
}

fn unterminated_string(a: &Around) -> Diagnostic {
    let span = a.found().map_or_else(Span::default, |t| t.span);
    Diagnostic::error(codes::SYNTAX, "unterminated string")
        .primary(span, "this string has no closing `\"` on its line")
        .with_note("a string must end on the line where it starts")
}

fn expected(a: &Around, at: usize, positives: &[Rule]) -> Diagnostic {
    let prev = a.prev();
    let found = a.found();
    let unfinished = match (prev, found) {
        (_, None) => true,
        (Some(p), Some(f)) => a.on_later_line(p, f) || f.text(a.source) == "}",
        (None, Some(_)) => false,
    };
    let prev_end = prev.map_or(at, |p| a.toks[p].span.end);
    let caret_after_prev = Span::new(prev_end, prev_end);
    if positives.contains(&Rule::semi) && (unfinished || positives.len() == 1) {
        let ctx = context(a).map_or(String::new(), |c| format!(" after the {c}"));
        let d = Diagnostic::error(codes::SYNTAX, format!("expected `;`{ctx}"))
            .primary(caret_after_prev, "expected `;`")
            .with_note("every statement ends with `;`");
        return match unit_after_number(a) {
            Some(help) => d.with_help(help),
            None => d,
        };
    }
    if positives.contains(&Rule::rbrace) && (found.is_none() || is_item_start(a, a.found)) {
        return unclosed_block(a, caret_after_prev);
    }
    if let Some(d) = coordinate_count(a, positives) {
        return d;
    }
    let words = words(positives);
    let what = join(&words);
    let ctx = context(a).map_or(String::new(), |c| format!(" in the {c}"));
    let found_desc = describe_found(a);
    let span = found.map_or(caret_after_prev, |t| t.span);
    let mut d = Diagnostic::error(
        codes::SYNTAX,
        format!("expected {what}{ctx}, found {found_desc}"),
    )
    .primary(span, short(&words));
    if let Some(help) = unit_after_number(a) {
        d = d.with_help(help);
    } else if let Some(s) = suggestion(a, positives) {
        d = d.with_help(format!("did you mean `{s}`?"));
    }
    d
}

/// `thickness 2 m;`: a unit written after a number, on the same line. A
/// number never carries a unit; the model block sets one for the whole file.
fn unit_after_number(a: &Around) -> Option<String> {
    let found = a.found().filter(|t| t.kind == TokKind::Ident)?;
    let prev = a.prev()?;
    let number = &a.toks[prev];
    if number.kind != TokKind::Number || a.on_later_line(prev, found) {
        return None;
    }
    let word = found.text(a.source);
    let unit = match word.to_ascii_lowercase().as_str() {
        "m" | "meter" | "meters" | "metre" | "metres" => "m",
        "ft" | "foot" | "feet" => "ft",
        "km" | "cm" | "mm" | "in" | "inch" | "inches" | "yd" | "yard" | "yards" | "mi" => {
            return Some(format!(
                "a number carries no unit: units are model-wide (`units m;` or `units ft;` \
                 in the model block); give the value in the model's units, without `{word}`"
            ))
        }
        _ => return None,
    };
    Some(format!(
        "a number carries no unit: units are model-wide (`units {unit};` in the model block), \
         so write `{}` without `{word}`",
        number.text(a.source)
    ))
}

/// A source file whose bytes are not UTF-8: the text to show the user (each
/// invalid sequence replaced by U+FFFD, so every byte before the first one is
/// where it was) and the E0107 error at the first invalid byte.
#[derive(Clone, Debug)]
pub struct NotUtf8 {
    pub text: String,
    pub error: Diagnostic,
}

/// The text of a source file. A file that is not UTF-8 is a located error in
/// the file, not an I/O failure: the user has a file to fix, at a place.
pub fn decode(bytes: Vec<u8>) -> Result<String, NotUtf8> {
    let e = match String::from_utf8(bytes) {
        Ok(text) => return Ok(text),
        Err(e) => e,
    };
    let at = e.utf8_error().valid_up_to();
    let bytes = e.as_bytes();
    let bad = match e.utf8_error().error_len() {
        Some(n) => &bytes[at..at + n],
        None => &bytes[at..],
    };
    let hex: Vec<String> = bad.iter().map(|b| format!("0x{b:02X}")).collect();
    let what = match e.utf8_error().error_len() {
        Some(_) => format!("byte {} is not UTF-8", hex.join(" ")),
        None => format!("the file ends inside a character ({})", hex.join(" ")),
    };
    let text = String::from_utf8_lossy(bytes).into_owned();
    let replacement = '\u{FFFD}'.len_utf8();
    let error = Diagnostic::error(codes::NOT_UTF8, "the file is not valid UTF-8")
        .primary(Span::new(at, at + replacement), what)
        .with_note(format!(
            "at byte offset {at}; a .fault file is UTF-8 text (ASCII is UTF-8)"
        ))
        .with_help(
            "save the file as UTF-8, e.g. `iconv -f LATIN1 -t UTF-8 old.fault > new.fault`",
        );
    Err(NotUtf8 { text, error })
}
