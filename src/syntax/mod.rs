//! The front end: the pest grammar, the AST with spans, and syntax diagnostics.
//!
//! [`parse`] turns source text into an [`ast::File`] or a list of E0101/E0102
//! diagnostics. The grammar is `grammar/faultline.pest`.
//!
//! # Lexical and layout decisions
//!
//! Where the language contract is silent (docs/language.md records it), the front end decides as follows.
//!
//! - **Comments.** `// ...` runs to the end of the line. `/* ... */` does **not**
//!   nest: the first `*/` closes it. An unclosed block comment is an error at its
//!   `/*`. Every comment is kept in [`ast::File::comments`], in source order.
//! - **Whitespace.** Space, tab, CR, LF, and a byte-order mark are whitespace.
//! - **Numbers.** An optional sign (`-` or `+`), digits, an optional fraction
//!   `.digits` (digits are needed on both sides of the point: `1.` and `.5` are
//!   errors) and an optional exponent `e`/`E` with optional sign. The literal text
//!   is kept; `value` is `text.parse::<f64>()`, so `1e999` is `inf` here and
//!   reported by the model stage, not by the parser.
//! - **Strings** end on the line where they start (no raw newlines). The escapes
//!   are `\"` and `\\`; any other `\c` is E0102 on the two characters.
//! - **Identifiers** are `[A-Za-z_][A-Za-z0-9_]*`. **Keywords are contextual**:
//!   a word is a keyword only where the grammar expects that keyword, so a fault
//!   may be called `model`, `fault`, `cuts`, `small` or `slip` (`slip cuts small
//!   large slip (0, 0, 1);` parses). A keyword must not be followed by an
//!   identifier character (`faultx` is not `fault x`).
//! - **Pairs.** `160 x 80`, `160 X 80` and `160x80` are the same. Likewise a net
//!   weight may be written `w 2.0` or `w2.0`.
//! - **Statements.** Properties may appear in any order and may repeat; the parser
//!   keeps them all in source order. A `control`/`through` block is not followed by
//!   `;`; neither is an item's closing `}`.
//! - **A net row missing its `;`** runs into the next row (whitespace is free);
//!   that is a ragged net for the model stage, not a syntax error.
//!
//! # Errors and recovery
//!
//! Syntax errors say what was expected in words and in which statement, e.g.
//! "expected `;` after the thickness". When a statement is unfinished (the next
//! token is on a later line, is `}`, or is the end of the file), the caret goes
//! just after the previous token. After an error the parser skips to the next
//! line whose first token starts an item (`model`, `fault`, `profile`, or
//! `NAME cuts|abuts|after`) and goes on, so each broken item gives one error.
//! An unterminated string or block comment is reported as such, not as whatever
//! the grammar expected at that point.

pub mod ast;
mod errors;
mod fast;
mod lexer;
mod parser;

pub use errors::{decode, NotUtf8};
pub use parser::parse;
