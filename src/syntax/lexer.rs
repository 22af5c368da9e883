//! A small tokenizer that mirrors the grammar's lexical rules.
//!
//! pest parses characters, not tokens, and keeps comments silent. This lexer
//! exists beside it for three jobs that need a token view of the whole file:
//! collecting comments (so the grammar need not thread them through every rule),
//! describing what was found where the grammar failed, and finding the lines
//! where the parser can resynchronise after an error. Its rules for strings and
//! comments must stay identical to `grammar/faultline.pest`.

use crate::diag::Span;

/// What a token is, as far as error reporting and comments need to know.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TokKind {
    Ident,
    Number,
    /// A string; `closed` is false when the line ends before the closing quote.
    Str {
        closed: bool,
    },
    LineComment,
    /// A block comment; `closed` is false when the file ends inside it.
    BlockComment {
        closed: bool,
    },
    /// One character of punctuation, or any character the language does not use.
    Punct,
}

/// A token with its byte span.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tok {
    pub kind: TokKind,
    pub span: Span,
}

impl Tok {
    pub fn is_comment(&self) -> bool {
        matches!(
            self.kind,
            TokKind::LineComment | TokKind::BlockComment { .. }
        )
    }

    pub fn text<'s>(&self, source: &'s str) -> &'s str {
        source.get(self.span.start..self.span.end).unwrap_or("")
    }
}

fn is_ident_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_'
}

fn is_ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// Splits `source` into tokens, comments included, whitespace dropped. Never fails:
/// anything unknown becomes a one-character `Punct`.
pub fn tokenize(source: &str) -> Vec<Tok> {
    Tokens::new(source).collect()
}

/// The tokens of a source one at a time, for the passes that keep only a few
/// (the comments of a file that parses).
pub struct Tokens<'s> {
    source: &'s str,
    i: usize,
}

impl<'s> Tokens<'s> {
    pub fn new(source: &'s str) -> Self {
        Tokens { source, i: 0 }
    }
}

impl Iterator for Tokens<'_> {
    type Item = Tok;

    fn next(&mut self) -> Option<Tok> {
        let bytes = self.source.as_bytes();
        while self.i < bytes.len() && bytes[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
        if self.i >= bytes.len() {
            return None;
        }
        let start = self.i;
        let (kind, end) = lex_one(self.source, start);
        self.i = end;
        Some(Tok {
            kind,
            span: Span::new(start, end),
        })
    }
}

/// Lexes the token that starts at byte `i` (not whitespace); returns its end.
fn lex_one(source: &str, i: usize) -> (TokKind, usize) {
    let bytes = source.as_bytes();
    let c = bytes[i];
    let next = bytes.get(i + 1).copied();
    let ident_end = |from: usize| {
        (from..bytes.len())
            .find(|&j| !is_ident_char(bytes[j]))
            .unwrap_or(bytes.len())
    };
    match (c, next) {
        (b'/', Some(b'/')) => {
            let end = source[i..].find('\n').map_or(source.len(), |n| i + n);
            (TokKind::LineComment, end)
        }
        (b'/', Some(b'*')) => match source[i + 2..].find("*/") {
            Some(n) => (TokKind::BlockComment { closed: true }, i + 2 + n + 2),
            None => (TokKind::BlockComment { closed: false }, source.len()),
        },
        (b'"', _) => lex_string(bytes, i),
        _ if is_ident_start(c) => (TokKind::Ident, ident_end(i)),
        _ if c.is_ascii_digit() => (TokKind::Number, lex_number(bytes, i)),
        (b'-' | b'+', Some(d)) if d.is_ascii_digit() => (TokKind::Number, lex_number(bytes, i + 1)),
        _ => {
            let len = source[i..].chars().next().map_or(1, char::len_utf8);
            (TokKind::Punct, i + len)
        }
    }
}

/// `"` up to the closing quote on the same line; a backslash escapes any character.
fn lex_string(bytes: &[u8], start: usize) -> (TokKind, usize) {
    let mut j = start + 1;
    while j < bytes.len() {
        match bytes[j] {
            b'"' => return (TokKind::Str { closed: true }, j + 1),
            b'\n' | b'\r' => break,
            b'\\' if matches!(bytes.get(j + 1), Some(b'\n' | b'\r') | None) => {
                j += 1;
                break;
            }
            b'\\' => j += 2,
            _ => j += 1,
        }
    }
    // Keep the end on a char boundary: an escaped multi-byte char may be split.
    let mut end = j.min(bytes.len());
    while end < bytes.len() && (bytes[end] & 0xC0) == 0x80 {
        end += 1;
    }
    (TokKind::Str { closed: false }, end)
}

/// Digits, an optional fraction and an optional exponent, from `i` (past any sign).
fn lex_number(bytes: &[u8], i: usize) -> usize {
    let digits = |from: usize| {
        (from..bytes.len())
            .find(|&j| !bytes[j].is_ascii_digit())
            .unwrap_or(bytes.len())
    };
    let mut end = digits(i);
    if bytes.get(end) == Some(&b'.') && bytes.get(end + 1).is_some_and(u8::is_ascii_digit) {
        end = digits(end + 1);
    }
    if matches!(bytes.get(end), Some(b'e' | b'E')) {
        let mut k = end + 1;
        if matches!(bytes.get(k), Some(b'+' | b'-')) {
            k += 1;
        }
        if bytes.get(k).is_some_and(u8::is_ascii_digit) {
            end = digits(k);
        }
    }
    end
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(src: &str) -> Vec<TokKind> {
        tokenize(src).into_iter().map(|t| t.kind).collect()
    }

    #[test]
    fn comments_inside_strings_are_not_comments() {
        assert_eq!(
            kinds(r#"label "a // b" // c"#),
            vec![
                TokKind::Ident,
                TokKind::Str { closed: true },
                TokKind::LineComment
            ]
        );
    }

    #[test]
    fn unterminated_string_stops_at_line_end() {
        let toks = tokenize("\"abc\nx");
        assert_eq!(toks[0].kind, TokKind::Str { closed: false });
        assert_eq!(toks[0].span, Span::new(0, 4));
        assert_eq!(toks[1].kind, TokKind::Ident);
    }

    #[test]
    fn block_comments_do_not_nest() {
        let toks = tokenize("/* a /* b */ c */");
        assert_eq!(toks[0].span, Span::new(0, 12));
    }

    #[test]
    fn numbers_with_sign_and_exponent() {
        let toks = tokenize("-2.5E+2 160x80");
        assert_eq!(toks[0].span, Span::new(0, 7));
        assert_eq!(toks[1].kind, TokKind::Number);
        assert_eq!(toks[2].kind, TokKind::Ident);
    }
}
