//! `<stem>.html`: the viewer, one self-contained page that works offline
//! from disk. It holds three.js (the npm package `three`, pinned in
//! scripts/package.json and vendored under assets/three/ with its licence),
//! the viewer's own script (assets/viewer/viewer.js), the glb (base64, in
//! script elements of [`MODEL_CHUNK`] bytes each) and the profile SVGs; its
//! Content-Security-Policy allows no request at all.
//!
//! three.js is vendored rather than fetched when faultline is built, so
//! that a clone builds without Node.js or a network, and the page is the
//! same bytes everywhere; tests/viewer.rs checks the copy against the npm
//! package that `npm ci --prefix scripts` installs. Its modules reach the
//! page as `data:` URLs in an import map: `three` (three.module.min.js, its
//! imports of `./three.core.min.js` renamed `three/core`, since a
//! relative import cannot resolve against a `data:` URL), `three/core` and
//! `three/addons/OrbitControls`; the viewer's excavations part
//! (assets/viewer/excavations.js) comes the same way as
//! `faultline/excavations`, with the facts it shows on pick in a JSON
//! block ([`Card`]).

use std::fmt::Write;

use serde::Serialize;

use crate::construct::network::Network;
use crate::model::ExcavationKind;

/// three.js's licence, kept in the page.
pub const THREE_LICENSE: &str = include_str!("../../assets/three/LICENSE");
/// The vendored modules, byte for byte as in the npm package.
pub const THREE_MODULE: &str = include_str!("../../assets/three/three.module.min.js");
pub const THREE_CORE: &str = include_str!("../../assets/three/three.core.min.js");
pub const ORBIT_CONTROLS: &str = include_str!("../../assets/three/OrbitControls.js");
/// The three.js version vendored (the npm package's, pinned in scripts/package.json).
pub const THREE_VERSION: &str = "0.171.0";

/// The glb bytes base64-encoded per `<script class="model">` element (a
/// multiple of 3, so only the last is padded; 1 MiB of base64). Chromium
/// parses one 176 MB element (1,000 generated faults) in 36 s, the same
/// text in 1 MiB elements in under 2 s.
pub const MODEL_CHUNK: usize = 3 << 18;

const TEMPLATE: &str = include_str!("../../assets/viewer/viewer.html");
const VIEWER: &str = include_str!("../../assets/viewer/viewer.js");
const EXCAVATIONS: &str = include_str!("../../assets/viewer/excavations.js");

/// What the viewer shows of an excavation when it is picked.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Card {
    pub name: String,
    /// `cavern` or `tunnel`.
    pub kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// A cavern's length, width and height.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub size: Option<[f64; 3]>,
    /// A cavern's azimuth, degrees clockwise from north (0 to 180).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub azimuth: Option<f64>,
    /// A tunnel's section as the DSL writes it (`horseshoe 8 x 9`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub section: Option<String>,
    /// Points of the axis.
    pub points: usize,
    /// The axis's length: chainages run from 0 to it.
    pub length: f64,
}

/// The cards of a network's excavations, in its (name) order, lengths
/// rounded to the tolerance.
pub fn cards(network: &Network) -> Vec<Card> {
    let r = super::manifest::Rounder::new(network.info.tolerance);
    network
        .excavations
        .iter()
        .map(|e| {
            let solid = &e.solid;
            let (width, height) = solid.outline.extent();
            let cavern = e.kind == ExcavationKind::Cavern;
            let (p, q) = (solid.axis[0], solid.axis[solid.axis.len() - 1]);
            let azimuth = (q[0] - p[0])
                .atan2(q[1] - p[1])
                .to_degrees()
                .rem_euclid(180.0);
            Card {
                name: e.name.clone(),
                kind: e.kind.word(),
                label: e.label.clone(),
                size: cavern.then(|| [solid.length(), width, height].map(|x| r.round(x))),
                azimuth: cavern.then(|| (azimuth * 1e6).round() / 1e6 % 180.0),
                section: (!cavern).then(|| section(&solid.outline, &r)),
                points: solid.axis.len(),
                length: r.round(solid.length()),
            }
        })
        .collect()
}

/// A section as the DSL writes it.
fn section(o: &crate::geometry::excavation::Outline, r: &super::manifest::Rounder) -> String {
    use crate::geometry::excavation::Outline;
    match *o {
        Outline::Circle { diameter } => format!("circle {}", r.round(diameter)),
        Outline::Horseshoe { width, height } => {
            format!("horseshoe {} x {}", r.round(width), r.round(height))
        }
        Outline::Rectangle { width, height } => {
            format!("rectangle {} x {}", r.round(width), r.round(height))
        }
    }
}

/// The viewer page of a model named `title`: its `glb`, each profile's
/// `(name, svg)` and its excavations' cards.
pub fn html(title: &str, glb: &[u8], profiles: &[(&str, &str)], excavations: &[Card]) -> String {
    let module = THREE_MODULE.replace("\"./three.core.min.js\"", "\"three/core\"");
    let js = |text: &str| format!("data:text/javascript;base64,{}", base64(text.as_bytes()));
    let imports = serde_json::json!({
        "imports": {
            "three": js(&module),
            "three/core": js(THREE_CORE),
            "three/addons/OrbitControls": js(ORBIT_CONTROLS),
            "faultline/excavations": js(EXCAVATIONS),
        }
    });
    let mut figures = String::new();
    for (name, svg) in profiles {
        let name = escape(name);
        let _ = write!(
            figures,
            "<figure><img alt=\"profile {name}\" src=\"data:image/svg+xml;base64,{}\"><figcaption>{name}</figcaption></figure>",
            base64(svg.as_bytes())
        );
    }
    let licence = format!(
        "<!-- three.js {THREE_VERSION} (https://threejs.org), bundled:\n{}-->\n",
        THREE_LICENSE.replace("--", "- -")
    );
    // Filled in this order, each value after its placeholder is replaced, so
    // no value can inject a later placeholder.
    let mut page = String::with_capacity(TEMPLATE.len() + 4 * glb.len() / 3 + 1_000_000);
    let mut rest = TEMPLATE;
    for (key, value) in [
        ("{{TITLE}}", escape(title)),
        ("{{IMPORTMAP}}", imports.to_string()),
        ("{{PROFILES}}", figures),
        ("{{GLB}}", model_scripts(glb)),
        // `</` would end the script block; JSON reads `<\/` as `</`.
        (
            "{{EXCAVATIONS}}",
            serde_json::to_string(excavations)
                .expect("cards serialise")
                .replace("</", "<\\/"),
        ),
        ("{{VIEWER}}", VIEWER.to_string()),
    ] {
        let (before, after) = rest
            .split_once(key)
            .expect("the template has every placeholder");
        page.push_str(before);
        page.push_str(&value);
        rest = after;
    }
    page.push_str(rest);
    page.replacen("<html", &format!("{licence}<html"), 1)
}

/// The glb as script elements the viewer decodes and joins in order.
fn model_scripts(glb: &[u8]) -> String {
    let mut out = String::with_capacity(4 * glb.len() / 3 + 64 * (glb.len() / MODEL_CHUNK + 1));
    for chunk in glb.chunks(MODEL_CHUNK) {
        out.push_str("<script class=\"model\" type=\"application/octet-stream\">");
        out.push_str(&base64(chunk));
        out.push_str("</script>\n");
    }
    out
}

/// `&`, `<`, `>` and `"` as entities.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(ALPHABET[(n >> (18 - 6 * k) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_test_vectors() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded);
        }
    }

    #[test]
    fn the_core_import_is_renamed_and_the_title_is_escaped() {
        // Its import and its re-export of the core; no other relative import.
        assert_eq!(THREE_MODULE.matches("\"./three.core.min.js\"").count(), 2);
        assert_eq!(THREE_MODULE.matches("from\"./").count(), 2);
        let page = html("a <b> & \"c\"", b"glTF", &[("AA", "<svg/>")], &[]);
        assert!(page.contains("<title>a &lt;b&gt; &amp; &quot;c&quot;</title>"));
        assert!(page.contains(&format!(">{}</script>", base64(b"glTF"))));
        assert!(!page.contains("{{"));
        assert!(page.starts_with("<!doctype html>\n<!-- three.js"));
    }
}
