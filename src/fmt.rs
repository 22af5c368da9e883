//! `faultline fmt`: the canonical layout of a `.fault` file.
//!
//! [`format`] prints an AST back as text. It is idempotent
//! (`format(parse(format(x))) == format(x)`) and meaning-preserving (the result
//! parses to the same AST, spans aside), and it keeps every comment exactly once.
//!
//! # Lexical and layout decisions
//!
//! - **Order.** Items and statements stay in source order, never sorted: a
//!   reorder would make every diff noisy. Duplicated properties are kept.
//! - **Indentation** is 4 spaces per block level; one statement per line; a net
//!   row is one line, its points separated by one space.
//! - **Spacing.** `(x, y, z)`, `(x, y)`, `160 x 80` (a pair is always written
//!   with a lower-case `x` between spaces), `(x, y, z) w 2.0`,
//!   `knots u 0 0 0 0 1 1 1 1;`, `bounds (..) to (..);`,
//!   `f31 cuts f304 large slip (0, 0, -12);`.
//! - **Literals.** Numbers are written exactly as their literal text (`2.50`
//!   stays `2.50`, `+3` stays `+3`); strings are re-escaped (`\"`, `\\`).
//! - **Blocks.** `name {` on the header line and `}` on its own line. A block with
//!   nothing inside (no statements, no comments) is written `{}`. A profile with
//!   one statement and no comment inside stays on one line, as docs/language.md writes it:
//!   `profile EL135 { elevation 135; }`.
//! - **Blank lines.** Exactly one blank line between top-level items when either
//!   of them is a block; between two consecutive one-line items (relations,
//!   one-line profiles), one blank line if the source had at least one, else
//!   none (so they stay grouped as written).
//!   Inside blocks, at most one blank line where the source had blank lines, and
//!   never one just after `{` or just before `}`. The file ends with one newline.
//! - **Comments** keep their text byte for byte and stay attached:
//!   - a comment after code on the same source line stays at the end of that
//!     line, after one space;
//!   - a comment on its own line stays on its own line, indented like the next
//!     line in its block (or like the block's content if it is the last thing);
//!   - a one-line `/* */` comment inside a statement stays inline, before the
//!     next element, with a space on each side;
//!   - a `//` comment (or a multi-line `/* */`) inside a statement cannot stay
//!     there without breaking the line, so it moves to its own line just before
//!     that statement (or row).

use crate::diag::Span;
use crate::syntax::ast::*;

/// Formats `file`, which was parsed from `source` (spans and comments refer to it).
pub fn format(file: &File, source: &str) -> String {
    let mut w = Writer::new(source, &file.comments);
    let mut prev: Option<&Item> = None;
    for item in &file.items {
        let both_compact = prev.is_some_and(|p| w.one_line(p)) && w.one_line(item);
        w.force_blank = prev.is_some() && !both_compact;
        match item {
            Item::Model(m) => w.model(m),
            Item::Fault(f) => w.fault(f),
            Item::Relation(r) => w.relation(r),
            Item::Profile(p) => w.profile(p),
            Item::Excavation(e) => w.excavation(e),
        }
        prev = Some(item);
    }
    w.finish()
}

/// The output line being built: it is buffered so that comments met inside it
/// can be hoisted above it.
struct Line {
    text: String,
    hoisted: Vec<String>,
    blank_before: bool,
}

/// Writes lines and interleaves the comments by source position.
struct Writer<'a> {
    src: &'a str,
    comments: &'a [Comment],
    /// Index of the first comment not yet written.
    next: usize,
    out: String,
    line: Line,
    indent: usize,
    /// End of the last source text accounted for (token or comment).
    last_end: usize,
    /// At the start of the file or of a block: no blank line before what comes.
    fresh: bool,
    /// The next own-line element starts a new top-level item group.
    force_blank: bool,
}

/// True when `gap` contains a line holding only whitespace.
fn has_blank_line(gap: &str) -> bool {
    let pieces: Vec<&str> = gap.split('\n').collect();
    pieces.len() > 2
        && pieces[1..pieces.len() - 1]
            .iter()
            .any(|p| p.trim().is_empty())
}

fn escape(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

impl<'a> Writer<'a> {
    fn new(src: &'a str, comments: &'a [Comment]) -> Self {
        Writer {
            src,
            comments,
            next: 0,
            out: String::with_capacity(src.len() + src.len() / 8),
            line: Line {
                text: String::new(),
                hoisted: Vec::new(),
                blank_before: false,
            },
            indent: 0,
            last_end: 0,
            fresh: true,
            force_blank: false,
        }
    }

    fn gap(&self, to: usize) -> &'a str {
        self.src.get(self.last_end.min(to)..to).unwrap_or("")
    }

    /// Whether an own-line element starting at `pos` gets a blank line before it.
    fn take_blank(&mut self, pos: usize) -> bool {
        let blank = !self.fresh && (self.force_blank || has_blank_line(self.gap(pos)));
        self.fresh = false;
        self.force_blank = false;
        blank
    }

    fn pad(&mut self) {
        for _ in 0..self.indent {
            self.out.push_str("    ");
        }
    }

    fn pending(&self, before: usize) -> Option<&'a Comment> {
        self.comments
            .get(self.next)
            .filter(|c| c.span.start < before)
    }

    /// Writes every comment that starts before `pos` on its own line.
    fn own_line_comments(&mut self, pos: usize) {
        while let Some(c) = self.pending(pos) {
            if self.take_blank(c.span.start) {
                self.out.push('\n');
            }
            self.pad();
            self.out.push_str(&c.text);
            self.out.push('\n');
            self.last_end = c.span.end;
            self.next += 1;
        }
    }

    /// Starts an output line for the element at source position `pos`.
    fn begin(&mut self, pos: usize) {
        self.own_line_comments(pos);
        self.line.blank_before = self.take_blank(pos);
    }

    /// Appends `text` for the source token at `span`, first placing the comments
    /// that come before it: inline if they fit on one line, else hoisted.
    fn tok(&mut self, text: &str, span: Span) {
        while let Some(c) = self.pending(span.start) {
            if c.kind == CommentKind::Block && !c.text.contains('\n') {
                if !self.line.text.is_empty() && !self.line.text.ends_with(' ') {
                    self.line.text.push(' ');
                }
                self.line.text.push_str(&c.text);
                self.line.text.push(' ');
            } else {
                self.line.hoisted.push(c.text.clone());
            }
            self.next += 1;
        }
        self.raw(text);
        self.last_end = self.last_end.max(span.end);
    }

    /// Appends text that has no source position of its own (`,`, `to`, `x`).
    fn raw(&mut self, text: &str) {
        self.line.text.push_str(text);
    }

    /// Ends the line whose source ends at `src_end`, taking the comments that
    /// follow it on the same source line as trailing comments.
    fn end(&mut self, src_end: usize) {
        self.last_end = self.last_end.max(src_end);
        while let Some(c) = self.comments.get(self.next) {
            let gap = self.gap(c.span.start);
            if gap.contains('\n') || !gap.trim().is_empty() || c.span.start < self.last_end {
                break;
            }
            self.line.text.push(' ');
            self.line.text.push_str(&c.text);
            self.last_end = c.span.end;
            self.next += 1;
        }
        let line = std::mem::replace(
            &mut self.line,
            Line {
                text: String::new(),
                hoisted: Vec::new(),
                blank_before: false,
            },
        );
        if line.blank_before {
            self.out.push('\n');
        }
        for h in &line.hoisted {
            self.pad();
            self.out.push_str(h);
            self.out.push('\n');
        }
        self.pad();
        self.out.push_str(&line.text);
        self.out.push('\n');
    }

    /// The position of the next code character at or after `from`, skipping
    /// whitespace and comments (used to find a block's `{`, which has no span).
    fn next_code(&self, mut from: usize) -> usize {
        let bytes = self.src.as_bytes();
        loop {
            while from < bytes.len() && bytes[from].is_ascii_whitespace() {
                from += 1;
            }
            let i = self.comments.partition_point(|c| c.span.start < from);
            match self.comments.get(i) {
                Some(c) if c.span.start == from => from = c.span.end,
                _ => return from,
            }
        }
    }

    /// Writes ` {` at `open`; returns false if the block was empty and closed on
    /// the same line as `{}`.
    fn open_block(&mut self, open: usize, close: usize, empty: bool) -> bool {
        self.raw(" ");
        self.tok("{", Span::new(open, open + 1));
        if empty && self.pending(close).is_none() {
            self.tok("}", Span::new(close, close + 1));
            self.end(close + 1);
            return false;
        }
        self.end(open + 1);
        self.indent += 1;
        self.fresh = true;
        true
    }

    fn close_block(&mut self, close: usize) {
        self.own_line_comments(close);
        self.indent = self.indent.saturating_sub(1);
        self.fresh = true;
        self.begin(close);
        self.tok("}", Span::new(close, close + 1));
        self.end(close + 1);
    }

    /// Writes the block around `body` for an item or net spanning `span`, whose
    /// header ends at `header_end`.
    fn block(&mut self, header_end: usize, span: Span, empty: bool, body: impl FnOnce(&mut Self)) {
        let open = self.next_code(header_end);
        let close = span.end.saturating_sub(1);
        if self.open_block(open, close, empty) {
            body(self);
            self.close_block(close);
        }
    }

    fn finish(mut self) -> String {
        self.own_line_comments(usize::MAX);
        self.out
    }

    /// Starts a statement line with its keyword.
    fn keyword(&mut self, kw: &str, stmt: Span) {
        self.begin(stmt.start);
        self.tok(kw, Span::new(stmt.start, stmt.start + kw.len()));
    }

    /// Ends a statement at its `;`.
    fn semi(&mut self, stmt: Span) {
        let end = stmt.end;
        self.tok(";", Span::new(end.saturating_sub(1), end));
        self.end(end);
    }

    fn number(&mut self, n: &Number) {
        self.tok(&n.text, n.span);
    }

    fn string(&mut self, s: &StrLit) {
        self.tok(&escape(&s.value), s.span);
    }

    fn ident(&mut self, i: &Ident) {
        self.tok(&i.name, i.span);
    }

    fn point3(&mut self, p: &Point3) {
        self.tok("(", Span::new(p.span.start, p.span.start + 1));
        self.number(&p.x);
        self.raw(", ");
        self.number(&p.y);
        self.raw(", ");
        self.number(&p.z);
        self.tok(")", Span::new(p.span.end.saturating_sub(1), p.span.end));
    }

    fn point2(&mut self, p: &Point2) {
        self.tok("(", Span::new(p.span.start, p.span.start + 1));
        self.number(&p.x);
        self.raw(", ");
        self.number(&p.y);
        self.tok(")", Span::new(p.span.end.saturating_sub(1), p.span.end));
    }

    fn pair(&mut self, p: &Pair) {
        self.number(&p.u);
        self.raw(" x ");
        self.number(&p.v);
    }

    /// `250 m`: one space between the number and its unit.
    fn spacing(&mut self, s: &Spacing) {
        self.number(&s.value);
        self.raw(" ");
        self.ident(&s.unit);
    }

    /// `kw arg;` for a statement whose argument `arg` writes itself.
    fn simple(&mut self, kw: &str, span: Span, arg: impl FnOnce(&mut Self)) {
        self.keyword(kw, span);
        self.raw(" ");
        arg(self);
        self.semi(span);
    }
}

/// The items and their statements.
impl Writer<'_> {
    fn model(&mut self, m: &ModelBlock) {
        self.begin(m.keyword.start);
        self.tok("model", m.keyword);
        if let Some(name) = &m.name {
            self.raw(" ");
            self.string(name);
        }
        let header_end = m.name.as_ref().map_or(m.keyword.end, |n| n.span.end);
        self.block(header_end, m.span, m.props.is_empty(), |w| {
            for p in &m.props {
                w.model_prop(p);
            }
        });
    }

    fn model_prop(&mut self, p: &ModelProp) {
        let s = p.span;
        match &p.kind {
            ModelPropKind::Units(u) => self.simple("units", s, |w| w.ident(u)),
            ModelPropKind::Crs(c) => self.simple("crs", s, |w| w.string(c)),
            ModelPropKind::Bounds(a, b) => self.simple("bounds", s, |w| {
                w.point3(a);
                w.raw(" to ");
                w.point3(b);
            }),
            ModelPropKind::Resolution(r) => self.simple("resolution", s, |w| w.pair(r)),
            ModelPropKind::Spacing(r) => self.simple("resolution", s, |w| w.spacing(r)),
            ModelPropKind::Tolerance(t) => self.simple("tolerance", s, |w| w.number(t)),
            ModelPropKind::Origin(o) => self.simple("origin", s, |w| w.point3(o)),
        }
    }

    fn fault(&mut self, f: &FaultBlock) {
        self.begin(f.keyword.start);
        self.tok("fault", f.keyword);
        self.raw(" ");
        self.ident(&f.name);
        self.block(f.name.span.end, f.span, f.props.is_empty(), |w| {
            for p in &f.props {
                w.fault_prop(p);
            }
        });
    }

    fn fault_prop(&mut self, p: &FaultProp) {
        let s = p.span;
        match &p.kind {
            FaultPropKind::Label(l) => self.simple("label", s, |w| w.string(l)),
            FaultPropKind::Degree(d) => self.simple("degree", s, |w| w.pair(d)),
            FaultPropKind::Thickness(t) => self.simple("thickness", s, |w| w.number(t)),
            FaultPropKind::Slip(v) => self.simple("slip", s, |w| w.point3(v)),
            FaultPropKind::Color(c) => self.simple("color", s, |w| w.string(c)),
            FaultPropKind::Resolution(r) => self.simple("resolution", s, |w| w.pair(r)),
            FaultPropKind::Spacing(r) => self.simple("resolution", s, |w| w.spacing(r)),
            FaultPropKind::Control(n) => self.net("control", n),
            FaultPropKind::Through(n) => self.net("through", n),
            FaultPropKind::Knots(k) => self.knots(k, s),
            FaultPropKind::Data(d) => self.data(d),
            FaultPropKind::Fit(f) => self.simple("fit", s, |w| w.pair(f)),
            FaultPropKind::Sigma(n) => self.simple("sigma", s, |w| w.number(n)),
            FaultPropKind::Select(n) => self.simple("select", s, |w| w.string(n)),
            FaultPropKind::Extent(e) => self.simple("extent", s, |w| match &e.kind {
                ExtentKind::Full => w.tok("full", e.kind_span),
                ExtentKind::Hull(margin) => {
                    w.tok("hull", e.kind_span);
                    if let Some(m) = margin {
                        w.raw(" ");
                        w.number(m);
                    }
                }
            }),
        }
    }

    /// `points { ... }` one point per line; a file as `points "f";`.
    fn data(&mut self, d: &Data) {
        let kw = d.format.keyword();
        match &d.body {
            DataBody::File(path) => self.simple(kw, d.span, |w| w.string(path)),
            DataBody::Strokes(net) => self.net(kw, net),
            DataBody::Trace(t) => {
                self.begin(d.keyword.start);
                self.tok(kw, d.keyword);
                let close = t.set.end.saturating_sub(1);
                if t.points.is_empty() && self.pending(close).is_none() {
                    self.raw(" ");
                    self.tok("{", Span::new(t.set.start, t.set.start + 1));
                    self.tok("}", Span::new(close, close + 1));
                } else {
                    self.open_block(t.set.start, close, false);
                    for p in &t.points {
                        self.begin(p.span().start);
                        match p {
                            TracePoint::Map(p) => self.point2(p),
                            TracePoint::At(p) => self.point3(p),
                        }
                        self.end(p.span().end);
                    }
                    // `}` with the sweep after it on the same line.
                    self.own_line_comments(close);
                    self.indent = self.indent.saturating_sub(1);
                    self.fresh = true;
                    self.begin(close);
                    self.tok("}", Span::new(close, close + 1));
                }
                self.raw(" dip ");
                self.number(&t.dip);
                self.raw(" dipdir ");
                self.number(&t.dipdir);
                self.raw(" to ");
                self.number(&t.to);
                self.semi(d.span);
            }
            DataBody::Inline(points) => {
                self.begin(d.keyword.start);
                self.tok(kw, d.keyword);
                self.block(d.keyword.end, d.span, points.is_empty(), |w| {
                    for p in points {
                        w.begin(p.span.start);
                        w.point3(&p.point);
                        if let Some(weight) = &p.weight {
                            w.raw(" w ");
                            w.number(weight);
                        }
                        w.end(p.span.end);
                    }
                });
            }
        }
    }

    fn net(&mut self, kw: &str, n: &Net) {
        self.begin(n.keyword.start);
        self.tok(kw, n.keyword);
        self.block(n.keyword.end, n.span, n.rows.is_empty(), |w| {
            for row in &n.rows {
                w.row(row);
            }
        });
    }

    fn row(&mut self, row: &NetRow) {
        self.begin(row.span.start);
        for (i, p) in row.points.iter().enumerate() {
            if i > 0 {
                self.raw(" ");
            }
            self.point3(&p.point);
            if let Some(weight) = &p.weight {
                self.raw(" w ");
                self.number(weight);
            }
        }
        self.semi(row.span);
    }

    fn knots(&mut self, k: &Knots, s: Span) {
        self.keyword("knots", s);
        self.raw(" ");
        let dir = match k.direction {
            Direction::U => "u",
            Direction::V => "v",
        };
        self.tok(dir, k.direction_span);
        for v in &k.values {
            self.raw(" ");
            self.number(v);
        }
        self.semi(s);
    }

    fn relation(&mut self, r: &Relation) {
        self.begin(r.span.start);
        self.ident(&r.younger);
        self.raw(" ");
        let verb = match r.kind {
            RelationKind::Cuts { .. } => "cuts",
            RelationKind::Abuts | RelationKind::AbutsExtend(_) => "abuts",
            RelationKind::After => "after",
        };
        self.tok(verb, r.verb);
        self.raw(" ");
        self.ident(&r.older);
        if let RelationKind::AbutsExtend(span) = r.kind {
            self.raw(" ");
            self.tok("extend", span);
        }
        if let RelationKind::Cuts { mode, slip } = &r.kind {
            if let Some((m, span)) = mode {
                self.raw(" ");
                let word = match m {
                    CutMode::Small => "small",
                    CutMode::Large => "large",
                };
                self.tok(word, *span);
            }
            if let Some(p) = slip {
                self.raw(" slip ");
                self.point3(p);
            }
        }
        self.semi(r.span);
    }

    fn profile(&mut self, p: &ProfileBlock) {
        self.begin(p.keyword.start);
        self.tok("profile", p.keyword);
        self.raw(" ");
        self.ident(&p.name);
        if let [prop] = p.props.as_slice() {
            let close = p.span.end.saturating_sub(1);
            if !self.comment_within(p.keyword.end, close) {
                let open = self.next_code(p.name.span.end);
                self.raw(" ");
                self.tok("{", Span::new(open, open + 1));
                self.raw(" ");
                self.profile_prop(prop, false);
                self.raw(" ");
                self.tok("}", Span::new(close, close + 1));
                self.end(close + 1);
                return;
            }
        }
        self.block(p.name.span.end, p.span, p.props.is_empty(), |w| {
            for prop in &p.props {
                w.profile_prop(prop, true);
            }
        });
    }

    /// One profile statement, on its own line or inside a one-line block.
    fn profile_prop(&mut self, prop: &ProfileProp, own_line: bool) {
        let s = prop.span;
        let (kw, arg): (&str, &dyn Fn(&mut Self)) = match &prop.kind {
            ProfilePropKind::Elevation(e) => ("elevation", &|w: &mut Self| w.number(e)),
            ProfilePropKind::Exaggeration(e) => ("exaggeration", &|w: &mut Self| w.number(e)),
            ProfilePropKind::Section(a, b) => ("section", &|w: &mut Self| {
                w.point2(a);
                w.raw(" to ");
                w.point2(b);
            }),
        };
        if own_line {
            self.simple(kw, s, arg);
        } else {
            self.tok(kw, Span::new(s.start, s.start + kw.len()));
            self.raw(" ");
            arg(self);
            self.tok(";", Span::new(s.end.saturating_sub(1), s.end));
        }
    }

    /// `excavation NAME {` / `tunnel NAME {`, one statement per line, an
    /// axis one point per line.
    fn excavation(&mut self, e: &ExcavationBlock) {
        self.begin(e.keyword.start);
        self.tok(e.kind.text(), e.keyword);
        self.raw(" ");
        self.ident(&e.name);
        self.block(e.name.span.end, e.span, e.props.is_empty(), |w| {
            for p in &e.props {
                w.excavation_prop(p);
            }
        });
    }

    fn excavation_prop(&mut self, p: &ExcavationProp) {
        let s = p.span;
        match &p.kind {
            ExcavationPropKind::Label(l) => self.simple("label", s, |w| w.string(l)),
            ExcavationPropKind::Color(c) => self.simple("color", s, |w| w.string(c)),
            ExcavationPropKind::Box(b) => self.simple("box", s, |w| {
                w.point3(&b.centre);
                w.raw(" size ");
                w.point3(&b.size);
                if let Some(a) = &b.azimuth {
                    w.raw(" azimuth ");
                    w.number(a);
                }
            }),
            ExcavationPropKind::Section(shape) => self.simple("section", s, |w| {
                w.raw(shape.keyword());
                w.raw(" ");
                match shape {
                    ShapeLit::Circle(d) => w.number(d),
                    ShapeLit::Horseshoe(p) | ShapeLit::Rectangle(p) => w.pair(p),
                }
            }),
            ExcavationPropKind::Axis { points, keyword } => {
                self.begin(keyword.start);
                self.tok("axis", *keyword);
                self.block(keyword.end, s, points.is_empty(), |w| {
                    for q in points {
                        w.begin(q.span.start);
                        w.point3(q);
                        w.end(q.span.end);
                    }
                });
            }
        }
    }

    /// Items written on one line: relations, and profiles of one statement
    /// with no comment inside.
    fn one_line(&self, item: &Item) -> bool {
        match item {
            Item::Relation(_) => true,
            Item::Profile(p) => {
                p.props.len() == 1
                    && !self.comment_within(p.keyword.end, p.span.end.saturating_sub(1))
            }
            _ => false,
        }
    }

    /// True when a comment starts strictly between `from` and `to`.
    fn comment_within(&self, from: usize, to: usize) -> bool {
        let i = self.comments.partition_point(|c| c.span.start <= from);
        self.comments.get(i).is_some_and(|c| c.span.start < to)
    }
}
