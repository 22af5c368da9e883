//! Fault colours: `#rgb` / `#rrggbb` in the DSL, a fixed palette otherwise.

/// An sRGB colour, 8 bits per channel, as written in the DSL.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rgb(pub [u8; 3]);

/// The default palette (Tableau 10), assigned by construction order so that a
/// model's colours do not change when a fault is merely renamed.
const PALETTE: [[u8; 3]; 10] = [
    [0x1f, 0x77, 0xb4],
    [0xff, 0x7f, 0x0e],
    [0x2c, 0xa0, 0x2c],
    [0xd6, 0x27, 0x28],
    [0x94, 0x67, 0xbd],
    [0x8c, 0x56, 0x4b],
    [0xe3, 0x77, 0xc2],
    [0x7f, 0x7f, 0x7f],
    [0xbc, 0xbd, 0x22],
    [0x17, 0xbe, 0xcf],
];

impl Rgb {
    /// Parses `#rgb` or `#rrggbb` (case-insensitive); `None` for anything else.
    pub fn parse(text: &str) -> Option<Rgb> {
        let hex = text.strip_prefix('#')?;
        if !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        let digit = |i: usize| u8::from_str_radix(&hex[i..i + 1], 16).ok();
        let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
        match hex.len() {
            3 => Some(Rgb([digit(0)? * 17, digit(1)? * 17, digit(2)? * 17])),
            6 => Some(Rgb([byte(0)?, byte(2)?, byte(4)?])),
            _ => None,
        }
    }

    /// The palette colour for the n-th fault in construction order.
    pub fn palette(n: usize) -> Rgb {
        Rgb(PALETTE[n % PALETTE.len()])
    }

    /// `#rrggbb`, lower case.
    pub fn hex(self) -> String {
        let [r, g, b] = self.0;
        format!("#{r:02x}{g:02x}{b:02x}")
    }

    /// Channels in 0..=1 (still sRGB-encoded).
    pub fn unit(self) -> [f64; 3] {
        self.0.map(|c| f64::from(c) / 255.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_short_and_long_forms() {
        assert_eq!(Rgb::parse("#d62728"), Some(Rgb([0xd6, 0x27, 0x28])));
        assert_eq!(Rgb::parse("#FfF"), Some(Rgb([255, 255, 255])));
    }

    #[test]
    fn rejects_malformed_colours() {
        for bad in ["d62728", "#d6272", "#ggg", "#", "#d627281", "#+1+"] {
            assert_eq!(Rgb::parse(bad), None, "{bad}");
        }
    }
}
