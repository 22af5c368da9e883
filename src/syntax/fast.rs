//! A fast path for the items that make up nearly all of a large model: faults
//! (nets, numbers, the usual properties) and relations.
//!
//! pest stays the one authority on the language. This reader recognises a
//! strict subset of `grammar/faultline.pest` byte for byte and builds the same
//! AST, spans included, that the pest path builds; at anything it is not sure
//! of (a `model` or `profile` block, a string with a backslash, a keyword it
//! does not know, any syntax error) it gives up on the item and the caller
//! parses that item with pest. So a grammar rule added later only needs pest:
//! the fast path never accepts a text pest would read differently, and
//! `tests/syntax.rs` checks both paths against each other.
//!
//! Why it exists: on 10,000 generated faults pest's parse and its pair walk were
//! four fifths of `faultline check`.

use super::ast::*;
use crate::diag::Span;

/// What the fast path found at a position. Returned and taken apart at once,
/// never stored, so the size of an `Item` by value costs nothing.
#[allow(clippy::large_enum_variant)]
pub(super) enum Next {
    /// An item and the byte offset where it ends.
    Item(Item, usize),
    /// Only whitespace and comments are left.
    End,
    /// Not sure: let pest parse the item (or report its error).
    Unsure,
}

/// Reads the item that starts after any whitespace and comments at `pos`.
pub(super) fn next_item(source: &str, pos: usize) -> Next {
    let mut r = Reader {
        src: source,
        b: source.as_bytes(),
        i: pos,
    };
    if r.skip().is_none() {
        return Next::Unsure;
    }
    if r.i >= r.b.len() {
        return Next::End;
    }
    match r.item() {
        Some(item) => Next::Item(item, r.i),
        None => Next::Unsure,
    }
}

/// `None` everywhere below means "not sure, ask pest".
type F<T> = Option<T>;

struct Reader<'s> {
    src: &'s str,
    b: &'s [u8],
    i: usize,
}

fn is_ident_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_'
}

fn is_ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

impl<'s> Reader<'s> {
    fn peek(&self) -> Option<u8> {
        self.b.get(self.i).copied()
    }

    /// The grammar's implicit `WHITESPACE`/`COMMENT` between tokens. An
    /// unclosed block comment is for pest to report.
    fn skip(&mut self) -> F<()> {
        loop {
            match self.peek() {
                Some(b' ' | b'\t' | b'\r' | b'\n') => self.i += 1,
                Some(0xEF) if self.b.get(self.i..self.i + 3) == Some(&[0xEF, 0xBB, 0xBF]) => {
                    self.i += 3
                }
                Some(b'/') if self.b.get(self.i + 1) == Some(&b'/') => {
                    self.i = memchr(b'\n', &self.b[self.i..]).map_or(self.b.len(), |n| self.i + n);
                }
                Some(b'/') if self.b.get(self.i + 1) == Some(&b'*') => {
                    let n = self.src[self.i + 2..].find("*/")?;
                    self.i += 2 + n + 2;
                }
                _ => return Some(()),
            }
        }
    }

    /// The punctuation byte `c` after skipping; its span.
    fn punct(&mut self, c: u8) -> F<Span> {
        self.skip()?;
        if self.peek() != Some(c) {
            return None;
        }
        self.i += 1;
        Some(Span::new(self.i - 1, self.i))
    }

    /// Whether the next token (after skipping) is the punctuation `c`; consumes nothing
    /// but the skipped whitespace.
    fn at(&mut self, c: u8) -> F<bool> {
        self.skip()?;
        Some(self.peek() == Some(c))
    }

    /// The identifier-shaped word at the current position (no skipping), not consumed.
    fn word_here(&self) -> Option<(&'s str, Span)> {
        let start = self.i;
        if !self.peek().is_some_and(is_ident_start) {
            return None;
        }
        let len = self.b[start..]
            .iter()
            .position(|&c| !is_ident_char(c))
            .unwrap_or(self.b.len() - start);
        Some((&self.src[start..start + len], Span::new(start, start + len)))
    }

    /// A word after skipping, consumed.
    fn word(&mut self) -> F<(&'s str, Span)> {
        self.skip()?;
        let (w, span) = self.word_here()?;
        self.i = span.end;
        Some((w, span))
    }

    /// The keyword `kw` after skipping (a keyword is a whole word), consumed only
    /// if present.
    fn keyword(&mut self, kw: &str) -> F<Option<Span>> {
        self.skip()?;
        match self.word_here() {
            Some((w, span)) if w == kw => {
                self.i = span.end;
                Some(Some(span))
            }
            _ => Some(None),
        }
    }

    fn ident(&mut self) -> F<Ident> {
        let (name, span) = self.word()?;
        Some(Ident {
            name: name.to_string(),
            span,
        })
    }

    fn digits(&self, from: usize) -> usize {
        from + self.b[from..]
            .iter()
            .position(|c| !c.is_ascii_digit())
            .unwrap_or(self.b.len() - from)
    }

    /// `("-" | "+")? digits ("." digits)? (^"e" ("+" | "-")? digits)?`
    fn number(&mut self) -> F<Number> {
        self.skip()?;
        let start = self.i;
        let mut j = start;
        if matches!(self.b.get(j), Some(b'-' | b'+')) {
            j += 1;
        }
        let end = self.digits(j);
        if end == j {
            return None;
        }
        j = end;
        if self.b.get(j) == Some(&b'.') && self.b.get(j + 1).is_some_and(u8::is_ascii_digit) {
            j = self.digits(j + 1);
        }
        if matches!(self.b.get(j), Some(b'e' | b'E')) {
            let mut k = j + 1;
            if matches!(self.b.get(k), Some(b'+' | b'-')) {
                k += 1;
            }
            if self.b.get(k).is_some_and(u8::is_ascii_digit) {
                j = self.digits(k);
            }
        }
        self.i = j;
        let text = &self.src[start..j];
        Some(Number {
            value: text.parse::<f64>().unwrap_or(f64::NAN),
            text: text.to_string(),
            span: Span::new(start, j),
        })
    }

    /// A string without backslashes (an escape is for pest and its E0102).
    fn string(&mut self) -> F<StrLit> {
        self.skip()?;
        let start = self.i;
        if self.peek() != Some(b'"') {
            return None;
        }
        let len = self.b[start + 1..]
            .iter()
            .position(|&c| matches!(c, b'"' | b'\\' | b'\n' | b'\r'))?;
        let close = start + 1 + len;
        if self.b[close] != b'"' {
            return None;
        }
        self.i = close + 1;
        Some(StrLit {
            value: self.src[start + 1..close].to_string(),
            span: Span::new(start, close + 1),
        })
    }

    /// `( x , y , z )`
    fn point3(&mut self) -> F<Point3> {
        let open = self.punct(b'(')?;
        let x = self.number()?;
        self.punct(b',')?;
        let y = self.number()?;
        self.punct(b',')?;
        let z = self.number()?;
        let close = self.punct(b')')?;
        Some(Point3 {
            x,
            y,
            z,
            span: Span::new(open.start, close.end),
        })
    }

    /// `u x v` (the `x` in either case, a single character).
    fn pair(&mut self) -> F<Pair> {
        let u = self.number()?;
        self.skip()?;
        if !matches!(self.peek(), Some(b'x' | b'X')) {
            return None;
        }
        self.i += 1;
        let v = self.number()?;
        let span = Span::new(u.span.start, v.span.end);
        Some(Pair { u, v, span })
    }

    /// `point3 (w number)?`; `kw_w` is a `w` not followed by a letter or `_`.
    /// Without a weight, the span runs over the whitespace and comments after
    /// the point, as pest's does (the skip before an absent optional stays).
    fn net_point(&mut self) -> F<NetPoint> {
        let point = self.point3()?;
        self.skip()?;
        let weight = if self.peek() == Some(b'w')
            && !self
                .b
                .get(self.i + 1)
                .is_some_and(|&c| c.is_ascii_alphabetic() || c == b'_')
        {
            self.i += 1;
            Some(self.number()?)
        } else {
            None
        };
        let end = weight.as_ref().map_or(self.i, |w| w.span.end);
        let span = Span::new(point.span.start, end);
        Some(NetPoint {
            point,
            weight,
            span,
        })
    }

    /// Net points up to (not including) `stop`.
    fn net_points(&mut self, stop: u8) -> F<Vec<NetPoint>> {
        let mut points = Vec::new();
        while self.at(b'(')? {
            points.push(self.net_point()?);
        }
        if self.at(stop)? {
            Some(points)
        } else {
            None
        }
    }

    /// `{ (net_point+ ;)* }` after `control`/`through`.
    fn net(&mut self, keyword: Span) -> F<Net> {
        self.punct(b'{')?;
        let mut rows = Vec::new();
        while !self.at(b'}')? {
            let points = self.net_points(b';')?;
            let first = points.first()?.span.start;
            let semi = self.punct(b';')?;
            rows.push(NetRow {
                points,
                span: Span::new(first, semi.end),
            });
        }
        let close = self.punct(b'}')?;
        Some(Net {
            rows,
            keyword,
            span: Span::new(keyword.start, close.end),
        })
    }

    /// `points { .. }` or `points|sticks|tsurf "file";`
    fn data(&mut self, format: DataFormat, keyword: Span) -> F<(Data, usize)> {
        let body = if format == DataFormat::Points && self.at(b'{')? {
            self.punct(b'{')?;
            let points = self.net_points(b'}')?;
            self.punct(b'}')?;
            DataBody::Inline(points)
        } else {
            let path = self.string()?;
            self.punct(b';')?;
            DataBody::File(path)
        };
        let span = Span::new(keyword.start, self.i);
        let data = Data {
            format,
            body,
            keyword,
            span,
        };
        Some((data, self.i))
    }

    /// `knots u|v number* ;`
    fn knots(&mut self) -> F<Knots> {
        let (dir, direction_span) = self.word()?;
        let direction = match dir {
            "u" => Direction::U,
            "v" => Direction::V,
            _ => return None,
        };
        let mut values = Vec::new();
        while !self.at(b';')? {
            values.push(self.number()?);
        }
        self.punct(b';')?;
        Some(Knots {
            direction,
            direction_span,
            values,
        })
    }

    /// One fault property, from its keyword to its end.
    fn fault_prop(&mut self) -> F<FaultProp> {
        let (kw, kw_span) = self.word()?;
        let kind = match kw {
            "label" => FaultPropKind::Label(self.string_stmt()?),
            "color" => FaultPropKind::Color(self.string_stmt()?),
            "select" => FaultPropKind::Select(self.string_stmt()?),
            "degree" => FaultPropKind::Degree(self.pair_stmt()?),
            "resolution" => match self.spacing_stmt()? {
                Ok(spacing) => FaultPropKind::Spacing(spacing),
                Err(pair) => FaultPropKind::Resolution(pair),
            },
            "fit" => FaultPropKind::Fit(self.pair_stmt()?),
            "thickness" => FaultPropKind::Thickness(self.number_stmt()?),
            "sigma" => FaultPropKind::Sigma(self.number_stmt()?),
            "slip" => {
                let p = self.point3()?;
                self.punct(b';')?;
                FaultPropKind::Slip(p)
            }
            "control" => FaultPropKind::Control(self.net(kw_span)?),
            "through" => FaultPropKind::Through(self.net(kw_span)?),
            "knots" => FaultPropKind::Knots(self.knots()?),
            "points" => FaultPropKind::Data(self.data(DataFormat::Points, kw_span)?.0),
            "sticks" => FaultPropKind::Data(self.data(DataFormat::Sticks, kw_span)?.0),
            "tsurf" => FaultPropKind::Data(self.data(DataFormat::Tsurf, kw_span)?.0),
            "extent" => FaultPropKind::Extent(self.extent(kw_span)?),
            _ => return None,
        };
        Some(FaultProp {
            kind,
            span: Span::new(kw_span.start, self.i),
        })
    }

    fn string_stmt(&mut self) -> F<StrLit> {
        let s = self.string()?;
        self.punct(b';')?;
        Some(s)
    }

    fn pair_stmt(&mut self) -> F<Pair> {
        let p = self.pair()?;
        self.punct(b';')?;
        Some(p)
    }

    /// After `resolution`: `u x v ;` (as `Err`, the count) or `250 m ;`
    /// (`length_unit`: `m` or `ft`, a whole word).
    fn spacing_stmt(&mut self) -> F<Result<Spacing, Pair>> {
        let at = self.i;
        let value = self.number()?;
        self.skip()?;
        let unit = match self.word_here() {
            Some((w @ ("m" | "ft"), span)) => Ident {
                name: w.to_string(),
                span,
            },
            _ => {
                self.i = at;
                return Some(Err(self.pair_stmt()?));
            }
        };
        self.i = unit.span.end;
        self.punct(b';')?;
        let span = Span::new(value.span.start, unit.span.end);
        Some(Ok(Spacing { value, unit, span }))
    }

    /// `hull NUMBER?;` or `full;`, after `extent`.
    fn extent(&mut self, keyword: Span) -> F<Extent> {
        let (kind, kind_span) = self.word()?;
        let kind = match kind {
            "full" => ExtentKind::Full,
            "hull" if self.at(b';')? => ExtentKind::Hull(None),
            "hull" => ExtentKind::Hull(Some(self.number()?)),
            _ => return None,
        };
        self.punct(b';')?;
        Some(Extent {
            keyword,
            kind,
            kind_span,
        })
    }

    fn number_stmt(&mut self) -> F<Number> {
        let n = self.number()?;
        self.punct(b';')?;
        Some(n)
    }

    /// `fault NAME { fault_prop* }`, after the keyword.
    fn fault(&mut self, keyword: Span) -> F<FaultBlock> {
        let name = self.ident()?;
        self.punct(b'{')?;
        let mut props = Vec::new();
        while !self.at(b'}')? {
            props.push(self.fault_prop()?);
        }
        let close = self.punct(b'}')?;
        Some(FaultBlock {
            name,
            props,
            keyword,
            span: Span::new(keyword.start, close.end),
        })
    }

    /// `YOUNGER cuts|abuts|after OLDER ... ;`, after the younger name.
    fn relation(&mut self, younger: Ident) -> F<Relation> {
        let (verb_word, verb) = self.word()?;
        let older = self.ident()?;
        let kind = match verb_word {
            "cuts" => {
                let mode = match self.keyword("small")? {
                    Some(s) => Some((CutMode::Small, s)),
                    None => self.keyword("large")?.map(|l| (CutMode::Large, l)),
                };
                let slip = match self.keyword("slip")? {
                    Some(_) => Some(self.point3()?),
                    None => None,
                };
                RelationKind::Cuts { mode, slip }
            }
            "abuts" => match self.keyword("extend")? {
                Some(span) => RelationKind::AbutsExtend(span),
                None => RelationKind::Abuts,
            },
            "after" => RelationKind::After,
            _ => return None,
        };
        let semi = self.punct(b';')?;
        let span = Span::new(younger.span.start, semi.end);
        Some(Relation {
            younger,
            kind,
            verb,
            older,
            span,
        })
    }

    /// A fault or a relation; `model` and `profile` blocks (one or a few per
    /// file) are left to pest, and so is a relation whose younger fault has one
    /// of those names.
    fn item(&mut self) -> F<Item> {
        let (w, span) = self.word()?;
        match w {
            "fault" => Some(Item::Fault(self.fault(span)?)),
            "model" | "profile" => None,
            _ => {
                let younger = Ident {
                    name: w.to_string(),
                    span,
                };
                Some(Item::Relation(self.relation(younger)?))
            }
        }
    }
}

fn memchr(needle: u8, hay: &[u8]) -> Option<usize> {
    hay.iter().position(|&c| c == needle)
}

#[cfg(test)]
mod tests {
    use super::super::parser::{parse, parse_pest_only};

    /// Every model and diagnostics input in the repository.
    fn corpus() -> Vec<(std::path::PathBuf, String)> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut dirs = vec![root.join("examples"), root.join("tests/inputs")];
        let mut out = Vec::new();
        while let Some(dir) = dirs.pop() {
            let Ok(entries) = std::fs::read_dir(&dir) else {
                continue;
            };
            for e in entries.flatten() {
                let path = e.path();
                if path.is_dir() {
                    dirs.push(path);
                } else if path.extension().is_some_and(|x| x == "fault") {
                    if let Ok(text) = std::fs::read_to_string(&path) {
                        out.push((path, text));
                    }
                }
            }
        }
        out.sort();
        out
    }

    fn same(src: &str, what: &str) {
        let (fast, pest) = (parse(src), parse_pest_only(src));
        if let (Ok(f), Ok(p)) = (&fast, &pest) {
            for (a, b) in f.items.iter().zip(&p.items) {
                assert_eq!(a, b, "{what}: an item differs");
            }
        }
        assert_eq!(fast, pest, "{what}: {src:?}");
    }

    #[test]
    fn fast_path_agrees_with_pest_on_every_repository_model() {
        let corpus = corpus();
        assert!(corpus.len() > 20, "found {} models", corpus.len());
        for (path, text) in &corpus {
            same(text, &path.display().to_string());
        }
    }

    #[test]
    fn fast_path_agrees_with_pest_on_tricky_items() {
        for src in [
            "fault f { thickness 1; slip (0,0,-1); through { (1,2,3) w2 (4,5,6)w 3; (1,2,3); } }",
            "fault f { degree 3X3; resolution 160x80; knots u 0 0 1 1; knots v; }",
            "fault f { resolution 250 m; } fault g { resolution 2.5e2ft; resolution 1 mm; }",
            "fault f { resolution 250 m } fault g { resolution 25 /* c */ m; resolution 5 m x 4; }",
            "fault f { resolution 250 m2; resolution m; resolution 3 ftx; }",
            "a abuts b extend; a abuts b extended; a abuts b extend small; a abuts extend;",
            "a abuts b extend /* c */ ; a abuts b extend x; extend abuts extend extend;",
            "fault f { label \"a\"; color \"#fff\"; points { (1,2,3) (4,5,6) w 1 } sticks \"s\"; }",
            "fault f { label \"a\\\"b\"; }",
            "fault f { label \"a\\q\"; }",
            "a cuts b small slip (0, 0, 1); a cuts b large; a cuts b small large; a abuts b; a after b;",
            "a cuts b slip (0,0,1) small; fault cuts model; model cuts fault; profile after x;",
            "fault fault { } fault cuts { } fault x { thickness 1 }",
            "a cuts b;\u{FEFF} /* c */ b abuts c; // d\n/* open",
            "fault f { through { (1,2,3); (1.,2,3); } }",
            "fault f { through { (1e5,2E-3,+3) (-.5,2,3); } } a cuts b",
            "fault f { through { } thickness 1e; } x y z;",
            "fault f { knots w 1; knots u 1 2 x; sigma 0.5; fit 4 x 4; select \"F\"; tsurf \"t\"; }",
            "fault f { points \"p.csv\"; points { } } g abuts f;\n\n",
            "fault f { through { (1,2,3) /* c */ (4,5,6) // d\n ; (1,2,3)w1/**/; } }",
            "fault f { wx } fault g { through { (1,2,3) wx; } } fault h { through { (1,2,3) w; } }",
            "fault f { tsurf \"t\"; extent hull 500; extent hull; extent full; extent hull -1; }",
            "fault f { extent hull /* c */ 2e3 ; extent full\n; } g abuts f;",
            "fault f { extent hull500; } fault g { extent fullx; } fault h { extent; }",
            "fault f { extent hull 1 2; } fault g { extent full 3; } fault h { extent hull x; }",
        ] {
            same(src, "tricky");
        }
    }

    #[test]
    fn the_fast_path_reads_faults_and_relations_itself() {
        use super::{next_item, Next};
        let src = "// c\nfault f { thickness 1; through { (1,2,3) (4,5,6); } }\na cuts f small;";
        let Next::Item(_, end) = next_item(src, 0) else {
            panic!("the fault is for the fast path");
        };
        let Next::Item(_, end) = next_item(src, end) else {
            panic!("the relation is for the fast path");
        };
        assert!(matches!(next_item(src, end), Next::End));
        assert!(matches!(next_item("model { }", 0), Next::Unsure));
    }

    /// A few thousand damaged copies of the examples: a deleted, doubled or
    /// replaced byte at deterministic places. Each must parse (or fail) the same
    /// with and without the fast path.
    #[test]
    fn fast_path_agrees_with_pest_on_damaged_models() {
        let repl = b";,(){}x w-.e/*\"\n0a";
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for (path, text) in corpus().iter().filter(|(p, _)| {
            p.starts_with(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples"))
        }) {
            let bytes = text.as_bytes();
            for _ in 0..300 {
                let at = (next() % bytes.len() as u64) as usize;
                let mut damaged = bytes.to_vec();
                match next() % 3 {
                    0 => {
                        damaged.remove(at);
                    }
                    1 => damaged.insert(at, bytes[at]),
                    _ => damaged[at] = repl[(next() % repl.len() as u64) as usize],
                }
                if let Ok(src) = String::from_utf8(damaged) {
                    same(&src, &path.display().to_string());
                }
            }
        }
    }
}
