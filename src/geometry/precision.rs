//! How far the glb's positions can be from the model's: the glb stores each
//! position as three f32, relative to the model's origin, and an f32 keeps
//! 24 significant bits. A position `d` from the origin along an axis is off
//! by up to half an ulp of `d`: 1.95 mm at 37 km, 3.9 mm at 74 km. So the
//! default origin is the bounds' centre (the smallest largest `d`), rounded
//! to a round number of model units so that it reads well in the manifest
//! and the glb's extras; and a build warns when even that can miss the
//! model tolerance (the exchange formats keep full f64 coordinates).

/// Bounds as `(min, max)`.
pub type Bounds = ([f64; 3], [f64; 3]);

/// The default origin: the bounds' centre, each coordinate rounded to a
/// multiple of the largest power of ten that is at most a thousandth of the
/// bounds' largest half-extent (at least 1 model unit), so that rounding
/// moves the farthest corner by at most 0.1 %.
pub fn default_origin(bounds: Bounds) -> [f64; 3] {
    let (lo, hi) = bounds;
    let half = (0..3).map(|k| (hi[k] - lo[k]) / 2.0).fold(0.0, f64::max);
    let exponent = if half > 0.0 {
        (half / 1000.0).log10().floor().max(0.0)
    } else {
        0.0
    };
    let step = 10f64.powi(exponent as i32);
    [0, 1, 2].map(|k| ((lo[k] + (hi[k] - lo[k]) / 2.0) / step).round() * step + 0.0)
}

/// The largest error of a position inside `bounds` once written relative to
/// `origin` as f32: half an ulp of the largest coordinate distance from the
/// origin (0 when every corner is the origin).
pub fn f32_error(bounds: Bounds, origin: [f64; 3]) -> f64 {
    let (lo, hi) = bounds;
    let far = (0..3)
        .map(|k| (lo[k] - origin[k]).abs().max((hi[k] - origin[k]).abs()))
        .fold(0.0, f64::max);
    half_ulp_f32(far)
}

/// Half the spacing of f32 values at magnitude `x` (normal range).
fn half_ulp_f32(x: f64) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return 0.0;
    }
    let exponent = x.log2().floor() as i32;
    // The f32 values in [2^e, 2^(e+1)) are 2^(e-23) apart.
    2f64.powi(exponent - 24)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_centre_is_rounded_to_a_round_number() {
        let b = (
            [431_250.7, 2_500_100.2, -1200.0],
            [505_250.7, 2_540_100.2, 300.0],
        );
        assert_eq!(default_origin(b), [468_250.0, 2_520_100.0, -450.0]);
        assert_eq!(
            default_origin(([0.0; 3], [400.0, 300.0, 400.0])),
            [200.0, 150.0, 200.0]
        );
    }

    #[test]
    fn the_error_is_half_an_ulp_at_the_farthest_corner() {
        // 74 km across: 3.9 mm from a corner, 1.95 mm from the centre.
        let b = ([0.0; 3], [74_000.0, 1000.0, 1000.0]);
        assert_eq!(f32_error(b, [0.0; 3]), 2f64.powi(-8));
        assert_eq!(f32_error(b, default_origin(b)), 2f64.powi(-9));
        // The bound is tight: an f32 near 74 km really is that far off.
        let x = 73_999.998_f64;
        assert!(((x as f32) as f64 - x).abs() <= 2f64.powi(-8));
        assert_eq!(f32_error(([0.0; 3], [0.0; 3]), [0.0; 3]), 0.0);
    }
}
