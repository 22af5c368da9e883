//! Deterministic mutations of source text for robustness tests: truncations,
//! deletions, insertions of tokens or raw bytes, and byte flips.

use super::generate::Rng;

/// Fragments that are likely to reach deep into the grammar and the checks.
const TOKENS: &[&str] = &[
    "{",
    "}",
    "(",
    ")",
    ";",
    ",",
    "x",
    "w",
    "-",
    "1e999",
    "-1e400",
    "0",
    "1e12",
    "NaN",
    "\"",
    "\\",
    "/*",
    "*/",
    "//",
    "\n",
    "fault",
    "model",
    "profile",
    "cuts",
    "abuts",
    "after",
    "small",
    "large",
    "slip",
    "control",
    "through",
    "knots u",
    "knots v",
    "degree 7 x 7",
    "degree 0 x 0",
    "resolution 4096 x 4096",
    "thickness -1",
    "w 0",
    "bounds",
    "to",
    "elevation",
    "section",
    "(0, 0, 0)",
    "(1, 1)",
    "\u{feff}",
    "é",
    "f304",
    "f49 cuts f304;",
    "f304 cuts f49;",
];

/// `count` mutants of `src`, each from one to three mutations.
pub fn mutants(src: &str, seed: u64, count: usize) -> Vec<Vec<u8>> {
    let mut rng = Rng::new(seed);
    let base = src.as_bytes();
    let mut out = Vec::with_capacity(count);
    // Every truncation point on a coarse grid, and every one near the end.
    let step = (base.len() / 200).max(1);
    for cut in (0..base.len()).step_by(step) {
        out.push(base[..cut].to_vec());
    }
    while out.len() < count {
        let mut m = base.to_vec();
        for _ in 0..1 + rng.below(3) {
            mutate(&mut m, &mut rng);
        }
        out.push(m);
    }
    out
}

fn mutate(m: &mut Vec<u8>, rng: &mut Rng) {
    let at = rng.below(m.len() + 1);
    match rng.below(5) {
        0 => m.truncate(at),
        1 => {
            let len = 1 + rng.below(24);
            let end = (at + len).min(m.len());
            m.drain(at..end);
        }
        2 => {
            let t = TOKENS[rng.below(TOKENS.len())].as_bytes();
            m.splice(at..at, t.iter().copied());
        }
        3 => {
            if at < m.len() {
                m[at] ^= 1 << rng.below(8);
            }
        }
        _ => {
            let b = (rng.next_u64() & 0xff) as u8;
            m.insert(at, b);
        }
    }
}
