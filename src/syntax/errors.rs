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
    "points",
    "sticks",
    "tsurf",
    "fit",
    "sigma",
    "select",
    "trace",
    "strokes",
    "extent",
];
const MODEL_PROPS: &[&str] = &[
    "units",
    "crs",
    "bounds",
    "resolution",
    "tolerance",
    "origin",
];
const PROFILE_PROPS: &[&str] = &["elevation", "section", "exaggeration"];
const EXCAVATION_PROPS: &[&str] = &["box", "label", "color"];
const TUNNEL_PROPS: &[&str] = &["axis", "section", "label", "color"];
const SHAPES: &[&str] = &["circle", "horseshoe", "rectangle"];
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
    if context(a).as_deref() == Some("resolution") {
        return Some(spacing_unit_help(number.text(a.source), word));
    }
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

/// `resolution 250 km;`: a spacing is written in the model's units, `m` or
/// `ft` (a count is `u x v`).
fn spacing_unit_help(number: &str, word: &str) -> String {
    let factor = match word.to_ascii_lowercase().as_str() {
        "km" => Some(("m", 1000.0)),
        "cm" => Some(("m", 0.01)),
        "mm" => Some(("m", 0.001)),
        "meter" | "meters" | "metre" | "metres" | "M" => Some(("m", 1.0)),
        "feet" | "foot" => Some(("ft", 1.0)),
        "yd" | "yard" | "yards" => Some(("ft", 3.0)),
        "mi" => Some(("ft", 5280.0)),
        _ => None,
    };
    let value = number.parse::<f64>().ok().filter(|v| v.is_finite());
    match (factor, value) {
        (Some((unit, f)), Some(v)) => format!(
            "a sample spacing is in the model's units, `m` or `ft`: write `resolution {} {unit};` \
             (or a count, `resolution 160 x 80;`)",
            v * f
        ),
        _ => "a sample spacing is in the model's units, `m` or `ft` (`resolution 250 m;`), \
              a count is `u x v` (`resolution 160 x 80;`)"
            .to_string(),
    }
}

/// `(1, 2)` where `(x, y, z)` is needed, and `(1, 2, 3)` where `(x, y)` is.
fn coordinate_count(a: &Around, positives: &[Rule]) -> Option<Diagnostic> {
    let found = a.found()?;
    let text = found.text(a.source);
    if positives == [Rule::comma_z] && text == ")" {
        return Some(
            Diagnostic::error(
                codes::SYNTAX,
                "expected a third coordinate: a point here is `(x, y, z)`",
            )
            .primary(found.span, "expected `,` and a z coordinate"),
        );
    }
    if positives == [Rule::rparen2] && text == "," {
        return Some(
            Diagnostic::error(
                codes::SYNTAX,
                "expected `)`: a section point is `(x, y)`, without z",
            )
            .primary(found.span, "expected `)`"),
        );
    }
    None
}

/// `}` is missing: say which block is open and point at its `{`.
fn unclosed_block(a: &Around, caret: Span) -> Diagnostic {
    let mut open: Vec<usize> = Vec::new();
    for i in a.item..a.found.min(a.toks.len()) {
        match a.text(i) {
            "{" => open.push(i),
            "}" => {
                open.pop();
            }
            _ => {}
        }
    }
    let what = match open.last() {
        Some(&b) if b > 0 && matches!(a.text(b - 1), "control" | "through") => {
            format!("the `{}` net", a.text(b - 1))
        }
        _ => match a.text(a.item) {
            "model" => "the model block".to_string(),
            kw @ ("fault" | "profile") => format!("{kw} `{}`", a.text(a.item + 1)),
            _ => "the block".to_string(),
        },
    };
    let mut d = Diagnostic::error(codes::SYNTAX, format!("expected `}}` to close {what}"))
        .primary(caret, "expected `}`");
    if let Some(&b) = open.last() {
        d = d.secondary(a.toks[b].span, "this `{` is not closed");
    }
    d
}

/// What the statement around the error is, in words ("thickness", "row").
fn context(a: &Around) -> Option<String> {
    let end = a.found.min(a.toks.len());
    let mut start = a.item;
    for i in (a.item..end).rev() {
        if matches!(a.text(i), ";" | "{" | "}") {
            start = i + 1;
            break;
        }
    }
    let start = (start..end).find(|&i| !a.toks[i].is_comment())?;
    let first = a.text(start);
    let next = (start + 1..end)
        .find(|&i| !a.toks[i].is_comment())
        .map(|i| a.text(i));
    Some(match first {
        "(" => "row".to_string(),
        "knots" => "knot vector".to_string(),
        "control" | "through" => format!("`{first}` net"),
        "model" | "fault" | "profile" => format!("{first} header"),
        _ if next.is_some_and(|n| VERBS.contains(&n)) => "relation".to_string(),
        _ if [FAULT_PROPS, MODEL_PROPS, PROFILE_PROPS]
            .concat()
            .contains(&first) =>
        {
            first.to_string()
        }
        _ => return None,
    })
}

/// True when token `i` starts a top-level item on its own line, which is where
/// the parser resynchronises after an error.
fn is_item_start(a: &Around, i: usize) -> bool {
    let Some(t) = a.toks.get(i) else {
        return false;
    };
    if t.kind != TokKind::Ident {
        return false;
    }
    let line_start = a.source[..t.span.start].rfind('\n').map_or(0, |n| n + 1);
    if !a.source[line_start..t.span.start].trim().is_empty() {
        return false;
    }
    let text = t.text(a.source);
    if matches!(
        text,
        "model" | "fault" | "profile" | "excavation" | "tunnel"
    ) {
        return true;
    }
    let next = (i + 1..a.toks.len()).find(|&j| !a.toks[j].is_comment());
    next.is_some_and(|j| a.toks[j].kind == TokKind::Ident && VERBS.contains(&a.text(j)))
}

/// Where to resume after the item that starts at `item_start` failed at `at`:
/// the next line whose first token starts an item, or `None` if there is none.
pub(super) fn resync(source: &str, toks: &[Tok], item_start: usize, at: usize) -> Option<usize> {
    let item = first_token_at(toks, item_start);
    let a = Around {
        source,
        toks,
        item,
        found: toks.len(),
    };
    let from = toks.partition_point(|t| t.span.start < at).max(item + 1);
    (from..toks.len())
        .find(|&i| is_item_start(&a, i))
        .map(|i| toks[i].span.start)
}

fn describe_found(a: &Around) -> String {
    match a.found() {
        None => "end of file".to_string(),
        Some(t) => match t.kind {
            TokKind::Str { .. } => "a string".to_string(),
            TokKind::LineComment | TokKind::BlockComment { .. } => "a comment".to_string(),
            _ => format!("`{}`", t.text(a.source)),
        },
    }
}

/// Each expected rule in words, in grammar order, without duplicates.
fn words(positives: &[Rule]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    // Closing punctuation reads best last: "a fault property or `}`".
    let mut rules = positives.to_vec();
    rules.sort_by_key(|r| matches!(r, Rule::semi | Rule::rbrace));
    for r in &rules {
        for w in rule_words(*r) {
            if !out.contains(&w) {
                out.push(w);
            }
        }
    }
    if out.is_empty() {
        out.push("something else".to_string());
    }
    out
}

fn code(s: &str) -> String {
    format!("`{s}`")
}

fn list(names: &[&str]) -> String {
    names.iter().map(|n| code(n)).collect::<Vec<_>>().join(", ")
}

fn rule_words(r: Rule) -> Vec<String> {
    let w = match r {
        Rule::semi => code(";"),
        Rule::lbrace => code("{"),
        Rule::rbrace => code("}"),
        Rule::comma | Rule::comma_z => code(","),
        Rule::rparen | Rule::rparen2 => code(")"),
        Rule::pair_x => "`x` (as in `160 x 80`)".to_string(),
        Rule::number => "a number".to_string(),
        Rule::ident => "a name".to_string(),
        Rule::string => "a string".to_string(),
        Rule::point3 | Rule::net_point => "a point `(x, y, z)`".to_string(),
        Rule::point2 => "a point `(x, y)`".to_string(),
        Rule::pair => "a pair `n x m`".to_string(),
        Rule::length_unit => "a unit `m` or `ft` (as in `resolution 250 m`)".to_string(),
        Rule::net_row => "a row of points".to_string(),
        Rule::point_set => "a block of points `{ (x, y, z) ... }`".to_string(),
        Rule::trace_set => "a block of trace points `{ (x, y) ... }`".to_string(),
        Rule::trace_point => "a point `(x, y)` or `(x, y, z)`".to_string(),
        Rule::item | Rule::next_item => {
            "an item (`model`, `fault`, `profile`, `excavation`, `tunnel`, or a relation such as `f2 cuts f1;`)".to_string()
        }
        Rule::model_prop => format!("a model property ({})", list(MODEL_PROPS)),
        Rule::fault_prop => format!("a fault property ({})", list(FAULT_PROPS)),
        Rule::profile_prop => format!("a profile property ({})", list(PROFILE_PROPS)),
        Rule::excavation_prop => format!("an excavation property ({})", list(EXCAVATION_PROPS)),
        Rule::tunnel_prop => format!("a tunnel property ({})", list(TUNNEL_PROPS)),
        Rule::shape => format!("a section shape ({})", list(SHAPES)),
        Rule::axis_points => "a block of points `{ (x, y, z) ... }`".to_string(),
        Rule::azimuth | Rule::kw_azimuth => code("azimuth"),
        Rule::cut_mode => return vec![code("small"), code("large")],
        Rule::knot_dir => "`u` or `v`".to_string(),
        Rule::weight | Rule::kw_w => "a weight `w`".to_string(),
        Rule::EOI => return Vec::new(),
        other => match keyword(other) {
            Some(k) => code(k),
            None => return Vec::new(),
        },
    };
    vec![w]
}

fn keyword(r: Rule) -> Option<&'static str> {
    Some(match r {
        Rule::kw_model => "model",
        Rule::kw_fault => "fault",
        Rule::kw_profile => "profile",
        Rule::kw_to => "to",
        Rule::kw_slip => "slip",
        Rule::kw_cuts => "cuts",
        Rule::kw_abuts => "abuts",
        Rule::kw_after => "after",
        Rule::kw_small => "small",
        Rule::kw_large => "large",
        Rule::kw_dip => "dip",
        Rule::kw_dipdir => "dipdir",
        Rule::kw_size => "size",
        Rule::kw_extend => "extend",
        _ => return None,
    })
}

/// "X", "X or Y", "one of X, Y, Z".
fn join(words: &[String]) -> String {
    match words {
        [one] => one.clone(),
        [a, b] => format!("{a} or {b}"),
        _ => format!("one of {}", words.join(", ")),
    }
}

/// The primary label: what was expected, unless that is too long for a label
/// (the message says it in full).
fn short(words: &[String]) -> String {
    let all = join(words);
    if all.len() <= 48 {
        format!("expected {all}")
    } else {
        "not expected here".to_string()
    }
}

/// The keyword closest to a misspelt identifier, when the grammar wanted one.
fn suggestion(a: &Around, positives: &[Rule]) -> Option<&'static str> {
    let found = a.found().filter(|t| t.kind == TokKind::Ident)?;
    let text = found.text(a.source);
    let mut candidates: Vec<&'static str> = Vec::new();
    for r in positives {
        match r {
            Rule::fault_prop => candidates.extend(FAULT_PROPS),
            Rule::model_prop => candidates.extend(MODEL_PROPS),
            Rule::profile_prop => candidates.extend(PROFILE_PROPS),
            Rule::excavation_prop => candidates.extend(EXCAVATION_PROPS),
            Rule::tunnel_prop => candidates.extend(TUNNEL_PROPS),
            Rule::shape => candidates.extend(SHAPES),
            Rule::item => candidates.extend(["model", "fault", "profile", "excavation", "tunnel"]),
            Rule::cut_mode => candidates.extend(["small", "large"]),
            other => candidates.extend(keyword(*other)),
        }
    }
    candidates
        .into_iter()
        .map(|c| (strsim::levenshtein(c, text), c))
        .filter(|&(d, c)| d > 0 && d <= 2 && d < c.len())
        .min()
        .map(|(_, c)| c)
}

/// A source file whose bytes are not UTF-8: the text to show the user (each
/// invalid sequence replaced by U+FFFD, so every byte before the first one is
/// where it was) and the E0107 error at the first invalid byte.
#[derive(Clone, Debug)]
pub struct NotUtf8 {
    pub text: String,
    pub error: Box<Diagnostic>,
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
    let (what, help) = match e.utf8_error().error_len() {
        Some(_) => (
            format!("byte {} is not UTF-8", hex.join(" ")),
            "save the file as UTF-8, e.g. `iconv -f LATIN1 -t UTF-8 old.fault > new.fault`",
        ),
        None => (
            format!("the file ends inside a character ({})", hex.join(" ")),
            "the file looks cut short: restore its end, or remove the incomplete character",
        ),
    };
    let text = String::from_utf8_lossy(bytes).into_owned();
    let replacement = '\u{FFFD}'.len_utf8();
    let error = Diagnostic::error(codes::NOT_UTF8, "the file is not valid UTF-8")
        .primary(Span::new(at, at + replacement), what)
        .with_note(format!(
            "at byte offset {at}; a .fault file is UTF-8 text (ASCII is UTF-8)"
        ))
        .with_help(help);
    Err(NotUtf8 {
        text,
        error: Box::new(error),
    })
}
