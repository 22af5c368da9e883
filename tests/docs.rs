//! The documentation is kept true by running it: every ```` ```fault ```` code
//! block of docs/language.md, docs/tutorial.md and README.md is checked as
//! its tags say (the tags are described at the top of docs/language.md).
//!
//! - ```` ```fault ````: a whole model. It passes the front end and builds,
//!   every output is made, and no diagnostic at all is reported (no error,
//!   warning or note).
//! - `error=CODE`, `warn=CODE` (each may repeat): the codes of the
//!   diagnostics reported, by the front end and, when it passes, by the
//!   build, are exactly the ones listed (as a set).
//! - `fragment=items|model|fault|profile`: not a whole model. The block is
//!   wrapped in a `model { }`, `fault f { }` or `profile p { }` block (or
//!   taken as it is, `items`) and only parsed; with `error=`, the parse must
//!   fail with exactly those codes.
//! - `append`: the block continues the previous ```` ```fault ```` block of
//!   the file (a tutorial's next step): that block's whole text (with what
//!   it continued) followed by this one is checked as a whole model.
//!
//! An unknown tag, an indented fence or an unclosed block fails the test too,
//! so that no block is skipped by mistake.

use std::collections::BTreeSet;

use faultline::construct::{construct, ConstructOptions};
use faultline::emit::{outputs, SceneFormat};

/// One ```` ```fault ```` block: where it starts (1-based line of the fence),
/// its tags and its text.
#[derive(Debug)]
struct Block {
    line: usize,
    info: String,
    text: String,
}

/// What a block's tags ask for.
#[derive(Debug, Default, PartialEq)]
struct Expect {
    codes: BTreeSet<String>,
    fragment: Option<Fragment>,
    append: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Fragment {
    Items,
    Model,
    Fault,
    Profile,
}

/// The ```` ```fault ```` blocks of a Markdown text, or why the text cannot
/// be read (a fence inside a list or a quote would be missed by a reader that
/// looks at column 0 only, so it is refused).
fn blocks(markdown: &str) -> Result<Vec<Block>, String> {
    let mut out = Vec::new();
    let mut open: Option<(Block, bool)> = None;
    for (i, line) in markdown.lines().enumerate() {
        let trimmed = line.trim_start();
        let fence = trimmed.starts_with("```");
        match open.take() {
            Some((mut block, is_fault)) => {
                if fence && trimmed.trim() == "```" {
                    if is_fault {
                        out.push(block);
                    }
                } else {
                    block.text.push_str(line);
                    block.text.push('\n');
                    open = Some((block, is_fault));
                }
            }
            None if fence => {
                let info = trimmed.trim_start_matches('`').trim().to_string();
                let is_fault = info == "fault" || info.starts_with("fault,");
                if is_fault && trimmed.len() != line.len() {
                    return Err(format!(
                        "line {}: a ```fault fence must start at column 0",
                        i + 1
                    ));
                }
                let block = Block {
                    line: i + 1,
                    info,
                    text: String::new(),
                };
                open = Some((block, is_fault));
            }
            None => {}
        }
    }
    match open {
        Some((block, _)) => Err(format!("line {}: code block never closed", block.line)),
        None => Ok(out),
    }
}

/// The tags after `fault,` in a block's info string.
fn expect(info: &str) -> Result<Expect, String> {
    let mut e = Expect::default();
    for tag in info.split(',').skip(1).map(str::trim) {
        let (key, value) = tag.split_once('=').unwrap_or((tag, ""));
        match key {
            "error" | "warn" => {
                let severity = if key == "error" { 'E' } else { 'W' };
                let ok = value.len() == 5
                    && value[1..].bytes().all(|b| b.is_ascii_digit())
                    && (value.starts_with(severity) || (key == "warn" && value.starts_with('N')));
                if !ok {
                    return Err(format!("`{tag}`: not a code for `{key}`"));
                }
                e.codes.insert(value.to_string());
            }
            "fragment" => {
                e.fragment = Some(match value {
                    "items" => Fragment::Items,
                    "model" => Fragment::Model,
                    "fault" => Fragment::Fault,
                    "profile" => Fragment::Profile,
                    _ => {
                        return Err(format!(
                            "`{tag}`: a fragment is items, model, fault or profile"
                        ))
                    }
                })
            }
            "append" if value.is_empty() => e.append = true,
            _ => return Err(format!("unknown tag `{tag}`")),
        }
    }
    if e.fragment.is_some() && e.codes.iter().any(|c| !c.starts_with('E')) {
        return Err("a fragment is only parsed: it cannot expect a warning".into());
    }
    if e.fragment.is_some() && e.append {
        return Err("a fragment cannot continue another block".into());
    }
    Ok(e)
}

/// The codes a block gives, or a failure that is not about codes (a build
/// that fails without a diagnostic, an output missing).
fn codes(text: &str, fragment: Option<Fragment>) -> Result<BTreeSet<String>, String> {
    if let Some(f) = fragment {
        let wrapped = match f {
            Fragment::Items => text.to_string(),
            Fragment::Model => format!("model {{\n{text}}}\n"),
            Fragment::Fault => format!("fault f {{\n{text}}}\n"),
            Fragment::Profile => format!("profile p {{\n{text}}}\n"),
        };
        return Ok(match faultline::syntax::parse(&wrapped) {
            Ok(_) => BTreeSet::new(),
            Err(diags) => diags.iter().map(|d| d.code.to_string()).collect(),
        });
    }
    let (checked, diags) = faultline::check(text);
    let mut codes: BTreeSet<String> = diags.iter().map(|d| d.code.to_string()).collect();
    let Some(checked) = checked else {
        return Ok(codes);
    };
    match construct(&checked, &ConstructOptions::default()) {
        Err(diags) => codes.extend(diags.iter().map(|d| d.code.to_string())),
        Ok(built) => {
            codes.extend(built.warnings.iter().map(|d| d.code.to_string()));
            let files = outputs(&built, "doc", SceneFormat::Glb).map_err(|e| e.to_string())?;
            // The scene, one drawing per profile, the manifest; with
            // excavations a wall map each and the crossings report.
            let excavations = checked.model().excavations.len();
            let want =
                2 + checked.model().profiles.len() + excavations + usize::from(excavations > 0);
            if files.len() != want || files.iter().any(|f| f.bytes.is_empty()) {
                return Err(format!("{} outputs instead of {want}", files.len()));
            }
        }
    }
    Ok(codes)
}

/// Every failure of the blocks of one Markdown text, `name:line: why`.
fn failures(name: &str, markdown: &str) -> Vec<String> {
    let blocks = match blocks(markdown) {
        Ok(b) => b,
        Err(e) => return vec![format!("{name}: {e}")],
    };
    if blocks.is_empty() {
        return vec![format!("{name}: no ```fault block found")];
    }
    let mut out = Vec::new();
    // The whole text of the previous block (with what it continued).
    let mut previous: Option<String> = None;
    for b in &blocks {
        let at = format!("{name}:{}", b.line);
        let e = match expect(&b.info) {
            Ok(e) => e,
            Err(why) => {
                out.push(format!("{at}: {why}"));
                previous = None;
                continue;
            }
        };
        let text = match (&previous, e.append) {
            (Some(p), true) => format!("{p}{}", b.text),
            (None, true) => {
                out.push(format!("{at}: `append` with no block before it"));
                continue;
            }
            (_, false) => b.text.clone(),
        };
        previous = Some(text.clone());
        match codes(&text, e.fragment) {
            Ok(got) if got == e.codes => {}
            Ok(got) => out.push(format!(
                "{at}: expected the codes {:?}, got {:?}",
                e.codes, got
            )),
            Err(why) => out.push(format!("{at}: {why}")),
        }
    }
    out
}

fn assert_true(path: &str) {
    let full = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    let text = std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{path}: {e}"));
    let failed = failures(path, &text);
    assert!(
        failed.is_empty(),
        "code blocks that do not do what they say:\n{}",
        failed.join("\n")
    );
}

#[test]
fn language_reference_examples_hold() {
    assert_true("docs/language.md");
}

#[test]
fn tutorial_examples_hold() {
    assert_true("docs/tutorial.md");
}

#[test]
fn readme_examples_hold() {
    assert_true("README.md");
}

/// A tiny model that builds without a diagnostic.
const GOOD: &str = "model { bounds (0, 0, 0) to (10, 10, 10); resolution 4 x 4; }\n\
    fault a { degree 1 x 1; thickness 1; control { (2, 0, 10) (2, 10, 10); (8, 0, 0) (8, 10, 0); } }\n";

fn md(info: &str, body: &str) -> String {
    format!("Text.\n\n```{info}\n{body}```\n\nMore text.\n")
}

#[test]
fn a_good_block_passes() {
    assert_eq!(failures("t.md", &md("fault", GOOD)), Vec::<String>::new());
    let bad_units = GOOD.replace("model {", "model { units yards;");
    assert_eq!(
        failures("t.md", &md("fault,error=E0301", &bad_units)),
        Vec::<String>::new()
    );
    assert_eq!(
        failures("t.md", &md("fault,fragment=fault", "thickness 2;\n")),
        Vec::<String>::new()
    );
    assert_eq!(
        failures(
            "t.md",
            &md("fault,fragment=fault,error=E0101", "thickness 2 m;\n")
        ),
        Vec::<String>::new()
    );
    // A next step: the profile only makes sense after the fault.
    let steps = format!(
        "{}{}",
        md("fault", GOOD),
        md("fault,append", "profile p { elevation 5; }\n")
    );
    assert_eq!(failures("t.md", &steps), Vec::<String>::new());
}

/// The checker is not vacuous: each wrong block is caught, at its line.
#[test]
fn wrong_blocks_are_caught() {
    let bad_units = GOOD.replace("model {", "model { units yards;");
    let cases = [
        // An error nobody announced.
        md("fault", &bad_units),
        // The wrong code announced.
        md("fault,error=E0302", &bad_units),
        // An error announced for a model that has none.
        md("fault,error=E0301", GOOD),
        // A warning nobody announced (the profile lies outside the bounds).
        md("fault", &format!("{GOOD}profile p {{ elevation 50; }}\n")),
        // A fragment that does not parse.
        md("fault,fragment=model", "units m\n"),
        // A tag the checker does not know.
        md("fault,eror=E0301", &bad_units),
        // A wrong kind of code.
        md("fault,warn=E0301", &bad_units),
    ];
    for case in &cases {
        let failed = failures("t.md", case);
        assert_eq!(failed.len(), 1, "{case}: {failed:?}");
        assert!(failed[0].starts_with("t.md:3: "), "{failed:?}");
    }
    // A step that breaks what it continues (a second fault of the same name).
    let steps = format!("{}{}", md("fault", GOOD), md("fault,append", GOOD));
    let failed = failures("t.md", &steps);
    assert_eq!(failed.len(), 1, "{failed:?}");
    assert!(failed[0].contains("E0201"), "{failed:?}");
    // A step with nothing to continue.
    assert_eq!(failures("t.md", &md("fault,append", GOOD)).len(), 1);
    assert_eq!(failures("t.md", "no blocks").len(), 1);
    assert_eq!(failures("t.md", "```fault\nmodel {}\n").len(), 1);
    assert_eq!(
        failures("t.md", "- item\n  ```fault\n  model {}\n  ```\n").len(),
        1
    );
}

/// The GitHub anchor of a Markdown heading: lower case, punctuation dropped,
/// spaces to hyphens.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown file's headings (outside code blocks).
fn anchors(markdown: &str) -> BTreeSet<String> {
    let mut fenced = false;
    let mut out = BTreeSet::new();
    for line in markdown.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced && line.starts_with('#') {
            out.insert(anchor(line.trim_start_matches('#')));
        }
    }
    out
}

/// The targets of the inline links `](target)` of a text.
fn links(markdown: &str) -> Vec<String> {
    markdown
        .split("](")
        .skip(1)
        .filter_map(|rest| rest.split_once(')').map(|(t, _)| t.to_string()))
        .collect()
}

/// The documentation is the repository's own: no pointer to the design
/// contract or anything else outside it, and every relative link (and its
/// anchor) resolves.
#[test]
fn docs_point_inside_the_repository() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<_> = std::fs::read_dir(root.join("docs"))
        .expect("docs/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    let mut failed = Vec::new();
    for file in files.iter().chain([&root.join("grammar/faultline.pest")]) {
        let name = file.strip_prefix(root).unwrap().display().to_string();
        let text = std::fs::read_to_string(file).unwrap();
        for outside in ["DSL.md", "/work/", "../shared"] {
            if text.contains(outside) {
                failed.push(format!("{name}: mentions `{outside}`"));
            }
        }
    }
    for file in &files {
        let name = file.strip_prefix(root).unwrap().display().to_string();
        let text = std::fs::read_to_string(file).unwrap();
        for target in links(&text) {
            if target.starts_with("http://") || target.starts_with("https://") {
                continue;
            }
            let (path, fragment) = target.split_once('#').unwrap_or((&target, ""));
            let dir = file.parent().unwrap();
            let linked = if path.is_empty() {
                file.clone()
            } else {
                dir.join(path)
            };
            let Ok(linked) = linked.canonicalize() else {
                failed.push(format!("{name}: link to `{target}`: no such file"));
                continue;
            };
            if !linked.starts_with(root.canonicalize().unwrap()) {
                failed.push(format!("{name}: link to `{target}` leaves the repository"));
                continue;
            }
            let is_md = linked.extension().is_some_and(|e| e == "md");
            if !fragment.is_empty() && is_md {
                let there = std::fs::read_to_string(&linked).unwrap();
                if !anchors(&there).contains(fragment) {
                    failed.push(format!("{name}: link to `{target}`: no such heading"));
                }
            }
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}
