//! Fault colours: `#rgb` / `#rrggbb` in the DSL, a fixed palette otherwise.

/// An sRGB colour, 8 bits per channel, as written in the DSL.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rgb(pub [u8; 3]);

/// The default palette, assigned by construction order so that a model's
/// colours do not change when a fault is merely renamed: Tableau 10, then ten
/// more (lighter Tableau 20 tones and Kelly's contrast colours, none darker
/// than L* 30 nor lighter than L* 85, so fills and labels stay readable),
/// ordered so that any fault and the three after it in construction order
/// (wrapping round after the twentieth) differ by at least 27 in CIELAB, as
/// much as Tableau 10's own neighbours. Colours repeat from the 21st fault,
/// so the drawings name every fault too (labels and legend), never colour
/// alone.
const PALETTE: [[u8; 3]; 20] = [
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
    [0xf7, 0xb6, 0xd2],
    [0xc2, 0xb2, 0x80],
    [0x00, 0x87, 0x6c],
    [0xae, 0xc7, 0xe8],
    [0xff, 0x98, 0x96],
    [0xff, 0xbb, 0x78],
    [0x98, 0xdf, 0x8a],
    [0xb3, 0x44, 0x6c],
    [0x88, 0x2d, 0x17],
    [0x63, 0x79, 0x39],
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

    /// CIELAB (D65) of an sRGB colour.
    fn lab(c: Rgb) -> [f64; 3] {
        let lin = c.unit().map(|v| {
            if v <= 0.04045 {
                v / 12.92
            } else {
                ((v + 0.055) / 1.055).powf(2.4)
            }
        });
        let [r, g, b] = lin;
        let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
        let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
        let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
        let f = |t: f64| {
            if t > 0.008856 {
                t.cbrt()
            } else {
                7.787 * t + 16.0 / 116.0
            }
        };
        let (fx, fy, fz) = (f(x), f(y), f(z));
        [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
    }

    fn delta_e(a: Rgb, b: Rgb) -> f64 {
        let (a, b) = (lab(a), lab(b));
        (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
    }

    #[test]
    fn neighbours_in_construction_order_stay_distinct_beyond_ten_faults() {
        assert!(PALETTE.len() > 10);
        for n in 0..2 * PALETTE.len() {
            for k in 1..=3 {
                let d = delta_e(Rgb::palette(n), Rgb::palette(n + k));
                assert!(d >= 27.0, "faults {n} and {}: delta E {d:.1}", n + k);
            }
        }
        for (i, a) in PALETTE.iter().enumerate() {
            for b in &PALETTE[i + 1..] {
                assert!(delta_e(Rgb(*a), Rgb(*b)) >= 25.0, "{a:?} {b:?}");
            }
            let l = lab(Rgb(*a))[0];
            assert!((30.0..=85.0).contains(&l), "{a:?}: L* {l:.0}");
        }
    }

    #[test]
    fn rejects_malformed_colours() {
        for bad in ["d62728", "#d6272", "#ggg", "#", "#d627281", "#+1+"] {
            assert_eq!(Rgb::parse(bad), None, "{bad}");
        }
    }
}
