//! Properties of the NURBS core, one per test.

use faultline::geometry::nurbs::basis::{basis_and_first, basis_funs, ders_basis_funs, find_span};
use faultline::geometry::nurbs::{
    interpolate, sample_parameters, Direction, NurbsError, Surface, MAX_DEGREE, MAX_ORDER,
};

/// SplitMix64: a tiny deterministic generator, so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn index(&mut self, lo: usize, hi_inclusive: usize) -> usize {
        lo + (self.next_u64() % (hi_inclusive - lo + 1) as u64) as usize
    }
}

/// A clamped knot vector on [a, b] for `count` control points with random
/// interior knots, some repeated (multiplicity up to `degree`).
fn random_knots(rng: &mut Rng, count: usize, degree: usize, a: f64, b: f64) -> Vec<f64> {
    let interior = count - degree - 1;
    let mut inner: Vec<f64> = Vec::new();
    while inner.len() < interior {
        let k = rng.range(a, b);
        let mult = rng.index(1, degree).min(interior - inner.len());
        if k > a && k < b {
            inner.extend(std::iter::repeat_n(k, mult));
        }
    }
    inner.sort_by(f64::total_cmp);
    let mut knots = vec![a; degree + 1];
    knots.extend(inner);
    knots.extend(std::iter::repeat_n(b, degree + 1));
    knots
}

/// A random rational surface with a wavy, roughly planar net of size ~100.
fn random_surface(rng: &mut Rng, max_degree: usize, wmin: f64, wmax: f64) -> Surface {
    let (p, q) = (rng.index(1, max_degree), rng.index(1, max_degree));
    let (nu, nv) = (rng.index(p + 1, p + 5), rng.index(q + 1, q + 5));
    let ku = random_knots(rng, nu, p, 0.0, 1.0);
    let kv = random_knots(rng, nv, q, -2.0, 3.0);
    let mut pts = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let (x, y) = (100.0 * i as f64 / nu as f64, 100.0 * j as f64 / nv as f64);
            pts.push([
                x + rng.range(-5.0, 5.0),
                y + rng.range(-5.0, 5.0),
                rng.range(-20.0, 20.0),
            ]);
        }
    }
    let w = (0..nu * nv).map(|_| rng.range(wmin, wmax)).collect();
    Surface::new(p, q, ku, kv, nu, nv, pts, w).expect("random surface is valid")
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn len(a: &[f64; 3]) -> f64 {
    dist(a, &[0.0; 3])
}

/// Distance in units in the last place (same-sign finite doubles).
fn ulps(a: f64, b: f64) -> u64 {
    if a == b {
        return 0;
    }
    let key = |x: f64| {
        let bits = x.to_bits() as i64;
        if bits < 0 {
            i64::MIN - bits
        } else {
            bits
        }
    };
    key(a).abs_diff(key(b))
}

/// A quarter cylinder of radius `r`, height `h`: rational quadratic in u
/// (weights 1, sqrt(2)/2, 1), linear in v.
fn quarter_cylinder(r: f64, h: f64) -> Surface {
    let w = std::f64::consts::FRAC_1_SQRT_2;
    let arc = [[r, 0.0], [r, r], [0.0, r]];
    let mut pts = Vec::new();
    let mut weights = Vec::new();
    for (i, a) in arc.iter().enumerate() {
        for z in [0.0, h] {
            pts.push([a[0], a[1], z]);
            weights.push(if i == 1 { w } else { 1.0 });
        }
    }
    Surface::clamped_uniform(2, 1, 3, 2, pts, weights).expect("valid cylinder")
}

#[test]
fn quarter_cylinder_points_stay_on_radius() {
    let r = 5.0;
    let s = quarter_cylinder(r, 3.0);
    let g = s.grid(400, 40, false);
    for p in &g.positions {
        let rho = (p[0] * p[0] + p[1] * p[1]).sqrt();
        assert!((rho - r).abs() <= 1e-12 * r, "radius {rho} at {p:?}");
    }
}

#[test]
fn quarter_cylinder_normals_are_radial() {
    let r = 5.0;
    let g = quarter_cylinder(r, 3.0).grid(200, 20, true);
    for (p, n) in g.positions.iter().zip(&g.normals) {
        let radial = [p[0] / r, p[1] / r, 0.0];
        assert!(dist(n, &radial) <= 1e-12, "normal {n:?} at {p:?}");
    }
}

#[test]
fn basis_functions_partition_unity() {
    let mut rng = Rng(1);
    for _ in 0..500 {
        let p = rng.index(1, MAX_DEGREE);
        let count = rng.index(p + 1, p + 10);
        let knots = random_knots(&mut rng, count, p, -1.0, 4.0);
        for t in 0..20 {
            let u = if t < 3 {
                [knots[0], knots[count], knots[p + 1]][t]
            } else {
                rng.range(-1.0, 4.0)
            };
            let span = find_span(&knots, p, u);
            let mut n = [0.0; MAX_ORDER];
            basis_funs(span, u, p, &knots, &mut n);
            let sum: f64 = n.iter().sum();
            assert!(
                (sum - 1.0).abs() <= 1e-14,
                "sum {sum}, p {p}, u {u}, knots {knots:?}"
            );
            assert!(n.iter().all(|&x| x >= -1e-15), "negative basis {n:?}");
        }
    }
}

#[test]
fn basis_derivatives_sum_to_zero() {
    let mut rng = Rng(2);
    for _ in 0..500 {
        let p = rng.index(1, MAX_DEGREE);
        let count = rng.index(p + 1, p + 10);
        let knots = random_knots(&mut rng, count, p, 0.0, 1.0);
        let u = rng.unit();
        let span = find_span(&knots, p, u);
        let mut d = [[0.0; MAX_ORDER]; 3];
        ders_basis_funs(span, u, p, 2, &knots, &mut d);
        for (k, row) in d.iter().enumerate().skip(1) {
            let sum: f64 = row.iter().sum();
            let scale: f64 = row.iter().map(|x| x.abs()).sum::<f64>().max(1.0);
            assert!(
                sum.abs() <= 1e-12 * scale,
                "order {k}: sum {sum}, scale {scale}"
            );
        }
        let mut n = [0.0; MAX_ORDER];
        basis_funs(span, u, p, &knots, &mut n);
        assert_eq!(n, d[0], "A2.3 order 0 must equal A2.2 bit for bit");
    }
}

#[test]
fn find_span_handles_domain_ends() {
    let knots = [0.0, 0.0, 0.0, 0.3, 0.3, 0.7, 1.0, 1.0, 1.0];
    assert_eq!(find_span(&knots, 2, 0.0), 2);
    assert_eq!(find_span(&knots, 2, 0.3), 4);
    assert_eq!(find_span(&knots, 2, 0.7), 5);
    assert_eq!(find_span(&knots, 2, 1.0), 5);
    assert_eq!(find_span(&knots, 2, 2.0), 5);
    assert_eq!(find_span(&knots, 2, -1.0), 2);
    let _ = find_span(&knots, 2, f64::NAN);
}

/// Central differences with step h have truncation error ~h^2 |S'''| / 6 and
/// rounding error ~eps |S| / h. With h = 1e-5 of the domain and derivatives
/// of order size / domain, both are below 1e-6 of the derivative scale.
#[test]
fn derivatives_match_central_differences() {
    let mut rng = Rng(3);
    for _ in 0..60 {
        let s = random_surface(&mut rng, 5, 0.3, 3.0);
        let ((u0, u1), (v0, v1)) = (s.domain_u(), s.domain_v());
        let (hu, hv) = (1e-5 * (u1 - u0), 1e-5 * (v1 - v0));
        for _ in 0..10 {
            let u = rng.range(u0 + 0.01, u1 - 0.01);
            let v = rng.range(v0 + 0.01, v1 - 0.01);
            let near_knot = |k: &[f64], t: f64, h: f64| k.iter().any(|&x| (x - t).abs() < 2.0 * h);
            if near_knot(s.knots_u(), u, hu) || near_knot(s.knots_v(), v, hv) {
                continue;
            }
            let d = s.derivatives(u, v);
            let fd = |f: &dyn Fn(f64, f64) -> [f64; 3], du: f64, dv: f64, h: f64| {
                let (a, b) = (f(u + du, v + dv), f(u - du, v - dv));
                [
                    (a[0] - b[0]) / (2.0 * h),
                    (a[1] - b[1]) / (2.0 * h),
                    (a[2] - b[2]) / (2.0 * h),
                ]
            };
            let pos = |a: f64, b: f64| s.point(a, b);
            let su = |a: f64, b: f64| s.derivatives(a, b).du;
            let sv = |a: f64, b: f64| s.derivatives(a, b).dv;
            let scale_u = s.size() / (u1 - u0);
            let scale_v = s.size() / (v1 - v0);
            let checks = [
                (d.du, fd(&pos, hu, 0.0, hu), scale_u),
                (d.dv, fd(&pos, 0.0, hv, hv), scale_v),
                (d.duu, fd(&su, hu, 0.0, hu), scale_u * scale_u),
                (d.duv, fd(&su, 0.0, hv, hv), scale_u * scale_v),
                (d.duv, fd(&sv, hu, 0.0, hu), scale_u * scale_v),
                (d.dvv, fd(&sv, 0.0, hv, hv), scale_v * scale_v),
            ];
            for (k, (exact, approx, scale)) in checks.iter().enumerate() {
                let tol = 1e-6 * scale.max(len(exact));
                assert!(
                    dist(exact, approx) <= tol,
                    "check {k}: {exact:?} vs {approx:?}"
                );
            }
        }
    }
}

#[test]
fn derivative_paths_agree() {
    let mut rng = Rng(4);
    for _ in 0..50 {
        let s = random_surface(&mut rng, 7, 0.1, 10.0);
        let ((u0, u1), (v0, v1)) = (s.domain_u(), s.domain_v());
        let (u, v) = (rng.range(u0, u1), rng.range(v0, v1));
        let d = s.derivatives(u, v);
        let (p, du, dv) = s.first_derivatives(u, v);
        let scale = s.size() / (u1 - u0).min(v1 - v0);
        assert!(dist(&d.point, &s.point(u, v)) <= 1e-12 * s.size());
        assert!(dist(&d.point, &p) <= 1e-12 * s.size());
        assert!(dist(&d.du, &du) <= 1e-11 * scale);
        assert!(dist(&d.dv, &dv) <= 1e-11 * scale);
    }
}

/// The general path for `(S, S_u, S_v)`: A2.3 (`ders_basis_funs`, n = 1),
/// the net contracted in u once per basis row, then in v, then the
/// first-order A4.4 (`S = A/w` by one reciprocal).
#[allow(clippy::needless_range_loop)] // indices as in the book
fn first_derivatives_reference(s: &Surface, u: f64, v: f64) -> [[f64; 3]; 3] {
    let ((u0, u1), (v0, v1)) = (s.domain_u(), s.domain_v());
    let (u, v) = (u.clamp(u0, u1), v.clamp(v0, v1));
    let (p, q) = (s.degree_u(), s.degree_v());
    let (su, sv) = (find_span(s.knots_u(), p, u), find_span(s.knots_v(), q, v));
    let mut bu = [[0.0; MAX_ORDER]; 3];
    let mut bv = [[0.0; MAX_ORDER]; 3];
    ders_basis_funs(su, u, p, 1, s.knots_u(), &mut bu);
    ders_basis_funs(sv, v, q, 1, s.knots_v(), &mut bv);
    let ctrl = s.homogeneous_points();
    let contract = |b: &[f64; MAX_ORDER], j: usize| {
        let mut acc = [0.0; 4];
        for k in 0..=p {
            for c in 0..4 {
                acc[c] += b[k] * ctrl[(su - p + k) * s.nv() + j][c];
            }
        }
        acc
    };
    let (mut a, mut au, mut av) = ([0.0; 4], [0.0; 4], [0.0; 4]);
    for l in 0..=q {
        let (t, tu) = (contract(&bu[0], sv - q + l), contract(&bu[1], sv - q + l));
        for c in 0..4 {
            a[c] += bv[0][l] * t[c];
            au[c] += bv[0][l] * tu[c];
            av[c] += bv[1][l] * t[c];
        }
    }
    let inv = 1.0 / a[3];
    let pt = [a[0] * inv, a[1] * inv, a[2] * inv];
    let d = |h: [f64; 4]| std::array::from_fn(|c| (h[c] - h[3] * pt[c]) * inv);
    [pt, d(au), d(av)]
}

/// Random parameters in `[lo, hi]`, plus every knot and the ends exactly
/// (span boundaries, where basis functions vanish and zeros have signs).
fn test_parameters(rng: &mut Rng, knots: &[f64], lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let mut ts: Vec<f64> = (0..n).map(|_| rng.range(lo, hi)).collect();
    ts.extend(knots.iter().copied());
    ts.extend([lo - 1.0, hi + 1.0]);
    ts
}

#[test]
fn fast_first_derivative_basis_is_bit_identical() {
    let mut rng = Rng(40);
    for p in 1..=MAX_DEGREE {
        for _ in 0..20 {
            let count = rng.index(p + 1, p + 8);
            let knots = random_knots(&mut rng, count, p, -1.5, 2.5);
            for u in test_parameters(&mut rng, &knots, -1.5, 2.5, 50) {
                let u = u.clamp(-1.5, 2.5);
                let span = find_span(&knots, p, u);
                let mut general = [[0.0; MAX_ORDER]; 3];
                ders_basis_funs(span, u, p, 1, &knots, &mut general);
                let (mut n, mut d) = ([f64::NAN; MAX_ORDER], [f64::NAN; MAX_ORDER]);
                basis_and_first(span, u, p, &knots, &mut n, &mut d);
                for r in 0..=p {
                    assert_eq!(
                        n[r].to_bits(),
                        general[0][r].to_bits(),
                        "N p={p} u={u} r={r}"
                    );
                    assert_eq!(
                        d[r].to_bits(),
                        general[1][r].to_bits(),
                        "N' p={p} u={u} r={r}"
                    );
                }
            }
        }
    }
}

/// A random rational surface of degree `p` x `q` (u in [0, 1], v in
/// [-2, 3], weights 0.1 to 10) and 12 test parameters along each direction
/// (every knot, random values, and points outside the domain).
fn surface_with_test_parameters(
    rng: &mut Rng,
    p: usize,
    q: usize,
) -> (Surface, Vec<f64>, Vec<f64>) {
    let (nu, nv) = (rng.index(p + 1, p + 6), rng.index(q + 1, q + 6));
    let ku = random_knots(rng, nu, p, 0.0, 1.0);
    let kv = random_knots(rng, nv, q, -2.0, 3.0);
    let pts = (0..nu * nv)
        .map(|_| std::array::from_fn(|_| rng.range(-300.0, 300.0)))
        .collect();
    let w = (0..nu * nv).map(|_| rng.range(0.1, 10.0)).collect();
    let s = Surface::new(p, q, ku.clone(), kv.clone(), nu, nv, pts, w)
        .expect("random surface is valid");
    let us = test_parameters(rng, &ku, 0.0, 1.0, 12);
    let vs = test_parameters(rng, &kv, -2.0, 3.0, 12);
    (s, us, vs)
}

#[test]
fn fast_first_derivatives_are_bit_identical() {
    let mut rng = Rng(41);
    for p in 1..=MAX_DEGREE {
        for q in 1..=MAX_DEGREE {
            for _ in 0..3 {
                let (s, us, vs) = surface_with_test_parameters(&mut rng, p, q);
                for &u in &us {
                    for &v in &vs {
                        let (pt, du, dv) = s.first_derivatives(u, v);
                        let fast = [pt, du, dv].map(|x| x.map(f64::to_bits));
                        let general =
                            first_derivatives_reference(&s, u, v).map(|x| x.map(f64::to_bits));
                        assert_eq!(fast, general, "degree {p} x {q} at ({u}, {v})");
                    }
                }
            }
        }
    }
}

/// `first_partials` (what the tip tapers' tangents read) stops
/// `derivatives` before the second order: the same bits for the position and
/// both tangents, at random parameters, every knot and outside the domain,
/// for every pair of degrees and random weights.
#[test]
fn first_partials_are_the_bits_of_derivatives() {
    let mut rng = Rng(42);
    for p in 1..=MAX_DEGREE {
        for q in 1..=MAX_DEGREE {
            for _ in 0..3 {
                let (s, us, vs) = surface_with_test_parameters(&mut rng, p, q);
                for &u in &us {
                    for &v in &vs {
                        let d = s.derivatives(u, v);
                        let full = [d.point, d.du, d.dv].map(|x| x.map(f64::to_bits));
                        let first = s.first_partials(u, v).map(|x| x.map(f64::to_bits));
                        assert_eq!(first, full, "degree {p} x {q} at ({u}, {v})");
                    }
                }
            }
        }
    }
}

#[test]
fn interpolated_surfaces_pass_through_points() {
    let mut rng = Rng(5);
    for _ in 0..200 {
        let (rows, cols) = (rng.index(2, 9), rng.index(2, 9));
        let (p, q) = (rng.index(1, 3), rng.index(1, 3));
        let pts = smooth_grid(&mut rng, rows, cols);
        let it = interpolate(&pts, rows, cols, p, q).expect("interpolation");
        assert_eq!(
            (it.degree_u, it.degree_v),
            (p.min(rows - 1), q.min(cols - 1))
        );
        let size = it.surface.size().max(1.0);
        for k in 0..rows {
            for l in 0..cols {
                let s = it.surface.point(it.params_u[k], it.params_v[l]);
                let e = dist(&s, &pts[k * cols + l]);
                assert!(
                    e <= 1e-9 * size,
                    "{rows}x{cols} deg {p}x{q}: miss {e} at ({k},{l})"
                );
            }
        }
    }
}

#[test]
fn interpolation_lowers_degree_on_small_grids() {
    let mut rng = Rng(6);
    let pts = smooth_grid(&mut rng, 2, 3);
    let it = interpolate(&pts, 2, 3, 3, 3).expect("interpolation");
    assert_eq!((it.degree_u, it.degree_v), (1, 2));
    assert_eq!((it.surface.degree_u(), it.surface.degree_v()), (1, 2));
}

#[test]
fn interpolation_parameters_are_averaged_chord_length() {
    let mut rng = Rng(7);
    let (rows, cols) = (5, 4);
    let pts = smooth_grid(&mut rng, rows, cols);
    let it = interpolate(&pts, rows, cols, 3, 3).expect("interpolation");
    let at = |k: usize, l: usize| pts[k * cols + l];
    let mut expect_u = vec![0.0; rows];
    for l in 0..cols {
        let d: Vec<f64> = (1..rows).map(|k| dist(&at(k, l), &at(k - 1, l))).collect();
        let total: f64 = d.iter().sum();
        for k in 1..rows {
            expect_u[k] += d[..k].iter().sum::<f64>() / total / cols as f64;
        }
    }
    let mut expect_v = vec![0.0; cols];
    for k in 0..rows {
        let d: Vec<f64> = (1..cols).map(|l| dist(&at(k, l), &at(k, l - 1))).collect();
        let total: f64 = d.iter().sum();
        for l in 1..cols {
            expect_v[l] += d[..l].iter().sum::<f64>() / total / rows as f64;
        }
    }
    for (a, b) in it
        .params_u
        .iter()
        .zip(&expect_u)
        .chain(it.params_v.iter().zip(&expect_v))
    {
        assert!((a - b).abs() <= 1e-14, "{a} vs {b}");
    }
    // Knots by averaging (eq. 9.8), degree 3, 5 points: one interior knot.
    let k = it.surface.knots_u();
    let mean = (it.params_u[1] + it.params_u[2] + it.params_u[3]) / 3.0;
    assert_eq!(k.len(), 9);
    assert!((k[4] - mean).abs() <= 1e-15);
}

#[test]
fn interpolation_rejects_coincident_points() {
    let same = vec![[1.0, 2.0, 3.0]; 12];
    assert!(matches!(
        interpolate(&same, 3, 4, 2, 2),
        Err(NurbsError::CoincidentPoints {
            direction: Direction::U,
            ..
        })
    ));
    let mut rng = Rng(8);
    let mut pts = smooth_grid(&mut rng, 4, 4);
    for l in 0..4 {
        pts[4 + l] = pts[l]; // row 1 repeats row 0
    }
    assert_eq!(
        interpolate(&pts, 4, 4, 3, 3),
        Err(NurbsError::CoincidentPoints {
            direction: Direction::U,
            index: 1
        })
    );
}

#[test]
fn interpolation_skips_zero_length_lines() {
    // Column 0 collapses to one point (a fault tip); the others are regular.
    let mut pts = Vec::new();
    for k in 0..4 {
        for l in 0..3 {
            let x = if l == 0 { 0.0 } else { k as f64 * k as f64 };
            pts.push([x, l as f64, 0.5 * x]);
        }
    }
    let it = interpolate(&pts, 4, 3, 2, 2).expect("interpolation");
    assert!(it.params_u.windows(2).all(|w| w[1] > w[0]));
    assert!(dist(&it.surface.point(it.params_u[2], 0.0), &pts[6]) <= 1e-9);
}

#[test]
fn through_point_weight_pulls_surface_toward_control_point() {
    let mut rng = Rng(9);
    let (rows, cols) = (5, 5);
    let pts = smooth_grid(&mut rng, rows, cols);
    let mut it = interpolate(&pts, rows, cols, 3, 3).expect("interpolation");
    let (u, v) = (it.params_u[2], it.params_v[2]);
    let ctrl = it.surface.control_point(2, 2).expect("in range");
    let before = dist(&it.surface.point(u, v), &ctrl);
    let mut w = vec![1.0; rows * cols];
    w[2 * cols + 2] = 5.0;
    it.apply_weights(&w).expect("valid weights");
    let after = dist(&it.surface.point(u, v), &ctrl);
    assert!(after < 0.75 * before, "before {before}, after {after}");
    let data = pts[2 * cols + 2];
    assert!(
        dist(&it.surface.point(u, v), &data) > 1e-3,
        "no longer passes through it"
    );
    assert_eq!(it.surface.weight(2, 2), Some(5.0));
    assert!(it.apply_weights(&[1.0; 3]).is_err());
    w[0] = -1.0;
    assert!(matches!(
        it.apply_weights(&w),
        Err(NurbsError::InvalidWeight { .. })
    ));
}

/// A smooth height field over a slightly irregular grid, ~100 units across.
fn smooth_grid(rng: &mut Rng, rows: usize, cols: usize) -> Vec<[f64; 3]> {
    let (a, b, c) = (
        rng.range(0.5, 2.0),
        rng.range(0.5, 2.0),
        rng.range(-30.0, 30.0),
    );
    let mut pts = Vec::new();
    for k in 0..rows {
        for l in 0..cols {
            let x = 100.0 * k as f64 / (rows - 1) as f64 + rng.range(-3.0, 3.0);
            let y = 80.0 * l as f64 / (cols - 1) as f64 + rng.range(-3.0, 3.0);
            let z = c * (a * x / 100.0).sin() * (b * y / 80.0).cos() + 0.1 * x;
            pts.push([x, y, z]);
        }
    }
    pts
}

#[test]
fn bilinear_surface_is_exactly_bilinear() {
    let c = [
        [0.0, 0.0, 1.0],
        [3.0, -1.0, 2.0],
        [1.0, 4.0, -2.0],
        [5.0, 6.0, 7.0],
    ];
    let s = Surface::clamped_uniform(1, 1, 2, 2, c.to_vec(), vec![1.0; 4]).expect("valid");
    for &u in &sample_parameters(17, 0.0, 1.0) {
        for &v in &sample_parameters(13, 0.0, 1.0) {
            let b = |k: usize| {
                (1.0 - u) * (1.0 - v) * c[0][k]
                    + (1.0 - u) * v * c[1][k]
                    + u * (1.0 - v) * c[2][k]
                    + u * v * c[3][k]
            };
            let p = s.point(u, v);
            assert!(
                dist(&p, &[b(0), b(1), b(2)]) <= 1e-14 * 10.0,
                "{p:?} at ({u}, {v})"
            );
        }
    }
}

/// Degree elevation of a homogeneous Bezier polygon by one.
fn elevate(poly: &[[f64; 4]]) -> Vec<[f64; 4]> {
    let p = poly.len() - 1;
    (0..=p + 1)
        .map(|i| {
            let a = i as f64 / (p + 1) as f64;
            let prev = if i > 0 { poly[i - 1] } else { [0.0; 4] };
            let cur = if i <= p { poly[i] } else { [0.0; 4] };
            [0, 1, 2, 3].map(|c| a * prev[c] + (1.0 - a) * cur[c])
        })
        .collect()
}

#[test]
fn degree_elevated_description_evaluates_the_same() {
    let s = quarter_cylinder(2.0, 1.5);
    let h = s.homogeneous_points();
    let (nu, nv) = (s.nu(), s.nv());
    // Elevate u (2 -> 3) for each column, then v (1 -> 2) for each row.
    let cols: Vec<Vec<[f64; 4]>> = (0..nv)
        .map(|j| elevate(&(0..nu).map(|i| h[i * nv + j]).collect::<Vec<_>>()))
        .collect();
    let nu2 = cols[0].len();
    let rows: Vec<Vec<[f64; 4]>> = (0..nu2)
        .map(|i| elevate(&(0..nv).map(|j| cols[j][i]).collect::<Vec<_>>()))
        .collect();
    let nv2 = rows[0].len();
    let flat: Vec<[f64; 4]> = rows.concat();
    let pts = flat
        .iter()
        .map(|q| [q[0] / q[3], q[1] / q[3], q[2] / q[3]])
        .collect();
    let w = flat.iter().map(|q| q[3]).collect();
    let e = Surface::clamped_uniform(3, 2, nu2, nv2, pts, w).expect("valid elevated");
    let (a, b) = (s.grid(37, 11, true), e.grid(37, 11, true));
    for k in 0..a.positions.len() {
        assert!(dist(&a.positions[k], &b.positions[k]) <= 1e-13 * s.size());
        assert!(dist(&a.normals[k], &b.normals[k]) <= 1e-12);
    }
}

#[test]
fn grid_equals_pointwise_evaluation() {
    let mut rng = Rng(10);
    for _ in 0..30 {
        let s = random_surface(&mut rng, 7, 0.1, 10.0);
        let (nu, nv) = (rng.index(1, 40), rng.index(1, 40));
        let with_normals = rng.unit() < 0.5;
        let g = s.grid(nu, nv, with_normals);
        let us = sample_parameters(nu, s.domain_u().0, s.domain_u().1);
        let vs = sample_parameters(nv, s.domain_v().0, s.domain_v().1);
        for (i, &u) in us.iter().enumerate() {
            for (j, &v) in vs.iter().enumerate() {
                let k = g.index(i, j);
                let (p, n) = (s.point(u, v), s.normal(u, v));
                for c in 0..3 {
                    assert!(
                        ulps(g.positions[k][c], p[c]) <= 4,
                        "{:?} vs {p:?}",
                        g.positions[k]
                    );
                    if with_normals {
                        assert!(
                            ulps(g.normals[k][c], n[c]) <= 4,
                            "{:?} vs {n:?}",
                            g.normals[k]
                        );
                    }
                }
            }
        }
        assert_eq!(g.normals.len(), if with_normals { nu * nv } else { 0 });
    }
}

/// The bits of a grid's positions and normals.
fn grid_bits(g: &faultline::geometry::sampled::SurfaceGrid) -> Vec<u64> {
    g.positions
        .iter()
        .chain(&g.normals)
        .flatten()
        .map(|x| x.to_bits())
        .collect()
}

/// A random surface whose first control row collapses to one point (a pole:
/// its normals take the fallback of `Surface::normal`).
fn random_pole_surface(rng: &mut Rng) -> Surface {
    let s = random_surface(rng, 4, 0.5, 2.0);
    let (nu, nv) = (s.nu(), s.nv());
    let mut pts: Vec<[f64; 3]> = (0..nu * nv)
        .map(|k| s.control_point(k / nv, k % nv).expect("inside the net"))
        .collect();
    for p in pts.iter_mut().take(nv) {
        *p = [1.0, 2.0, 3.0];
    }
    let w = (0..nu * nv)
        .map(|k| s.weight(k / nv, k % nv).expect("inside the net"))
        .collect();
    let (ku, kv) = (s.knots_u().to_vec(), s.knots_v().to_vec());
    Surface::new(s.degree_u(), s.degree_v(), ku, kv, nu, nv, pts, w).expect("valid pole surface")
}

/// Which grid kernel `Surface::grid` runs here: the AVX2 one where the CPU
/// has it (src/geometry/nurbs/grid.rs decides the same way), else the
/// portable one, and then `grid` against `grid_portable` compares a path with
/// itself: said on stderr, and a failure in CI (FAULTLINE_VALIDATE=1), whose
/// machines have AVX2.
fn grid_kernel() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        return "avx2";
    }
    "portable"
}

#[test]
fn grid_kernels_are_bit_identical_to_pointwise() {
    let kernel = grid_kernel();
    eprintln!("grid kernel: {kernel}");
    if kernel == "portable" {
        eprintln!("no AVX2 here: grid() is grid_portable(), that comparison checks nothing");
        assert!(
            std::env::var("FAULTLINE_VALIDATE").as_deref() != Ok("1"),
            "CI expects the AVX2 grid kernel to be compared with the portable one"
        );
    }
    let mut rng = Rng(42);
    for round in 0..80 {
        let s = if round % 5 == 4 {
            random_pole_surface(&mut rng)
        } else {
            random_surface(&mut rng, 7, 0.1, 10.0)
        };
        let (nu, nv) = (rng.index(1, 50), rng.index(1, 90));
        let with_normals = round % 4 != 0;
        let g = s.grid(nu, nv, with_normals);
        assert_eq!(
            grid_bits(&g),
            grid_bits(&s.grid_portable(nu, nv, with_normals))
        );
        let us = sample_parameters(nu, s.domain_u().0, s.domain_u().1);
        let vs = sample_parameters(nv, s.domain_v().0, s.domain_v().1);
        for (i, &u) in us.iter().enumerate() {
            for (j, &v) in vs.iter().enumerate() {
                let k = g.index(i, j);
                let bits = |x: [f64; 3]| x.map(f64::to_bits);
                assert_eq!(
                    bits(g.positions[k]),
                    bits(s.point(u, v)),
                    "point at ({u}, {v})"
                );
                if with_normals {
                    assert_eq!(
                        bits(g.normals[k]),
                        bits(s.normal(u, v)),
                        "normal at ({u}, {v})"
                    );
                }
            }
        }
    }
}

fn grid_in_pool(s: &Surface, threads: usize) -> Vec<u64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    let g = pool.install(|| s.grid(161, 83, true));
    g.positions
        .iter()
        .chain(&g.normals)
        .flatten()
        .map(|x| x.to_bits())
        .collect()
}

#[test]
fn grid_is_identical_across_thread_counts() {
    let mut rng = Rng(11);
    for _ in 0..5 {
        let s = random_surface(&mut rng, 5, 0.1, 10.0);
        let one = grid_in_pool(&s, 1);
        assert_eq!(one, grid_in_pool(&s, 2));
        assert_eq!(one, grid_in_pool(&s, 3));
    }
}

#[test]
fn normal_at_pole_uses_nearby_parameter() {
    // Row 0 collapses to the origin: a fan in the plane z = 0 (a fault tip).
    let mut pts = Vec::new();
    for i in 0..3 {
        for j in 0..4 {
            let r = i as f64 * 10.0;
            pts.push([r, r * (j as f64 - 1.5) * 0.5, 0.0]);
        }
    }
    let s = Surface::clamped_uniform(2, 3, 3, 4, pts, vec![1.0; 12]).expect("valid");
    let (_, _, sv) = s.first_derivatives(0.0, 0.3);
    assert_eq!(len(&sv), 0.0, "S_v vanishes at the pole");
    for v in [0.0, 0.3, 1.0] {
        assert!(dist(&s.normal(0.0, v), &[0.0, 0.0, 1.0]) <= 1e-9);
    }
    let g = s.grid(5, 5, true);
    assert!(g.normals.iter().all(|n| dist(n, &[0.0, 0.0, 1.0]) <= 1e-9));
}

#[test]
fn normal_of_collapsed_surface_is_finite() {
    let s = Surface::clamped_uniform(1, 1, 2, 2, vec![[1.0, 2.0, 3.0]; 4], vec![1.0; 4])
        .expect("valid");
    assert_eq!(s.normal(0.5, 0.5), [0.0, 0.0, 1.0]);
    let g = s.grid(3, 3, true);
    assert!(g.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]));
}

#[test]
fn evaluation_at_odd_parameters_does_not_panic() {
    let mut rng = Rng(12);
    let s = random_surface(&mut rng, 4, 0.1, 10.0);
    for (u, v) in [
        (f64::NAN, 0.5),
        (0.5, f64::INFINITY),
        (-1e300, 1e300),
        (f64::NEG_INFINITY, f64::NAN),
    ] {
        let _ = (s.point(u, v), s.normal(u, v), s.derivatives(u, v));
    }
    // Outside the domain: clamped to it.
    let (u1, v0) = (s.domain_u().1, s.domain_v().0);
    assert_eq!(s.point(u1 + 5.0, v0 - 5.0), s.point(u1, v0));
    assert!(s.grid(0, 10, true).positions.is_empty());
}

fn plane(nu: usize, nv: usize) -> Vec<[f64; 3]> {
    (0..nu * nv)
        .map(|k| [(k / nv) as f64, (k % nv) as f64, 0.0])
        .collect()
}

#[test]
fn constructor_rejects_invalid_input() {
    use Direction::{U, V};
    use NurbsError::*;
    let k4 = vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0];
    let k3 = vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
    let w = vec![1.0; 12];
    let build = |p, q, ku: Vec<f64>, kv: Vec<f64>, pts: Vec<[f64; 3]>, w: Vec<f64>| {
        Surface::new(p, q, ku, kv, 4, 3, pts, w)
    };
    assert!(build(3, 2, k4.clone(), k3.clone(), plane(4, 3), w.clone()).is_ok());
    type Case = (Result<Surface, NurbsError>, fn(&NurbsError) -> bool);
    let cases: Vec<Case> = vec![
        (
            build(0, 2, k4.clone(), k3.clone(), plane(4, 3), w.clone()),
            |e| {
                matches!(
                    e,
                    DegreeOutOfRange {
                        direction: U,
                        degree: 0
                    }
                )
            },
        ),
        (
            build(3, 8, k4.clone(), k3.clone(), plane(4, 3), w.clone()),
            |e| {
                matches!(
                    e,
                    DegreeOutOfRange {
                        direction: V,
                        degree: 8
                    }
                )
            },
        ),
        (
            build(3, 3, k4.clone(), k4.clone(), plane(4, 3), w.clone()),
            |e| matches!(e, DegreeTooHigh { direction: V, .. }),
        ),
        (
            build(3, 2, k4[1..].to_vec(), k3.clone(), plane(4, 3), w.clone()),
            |e| {
                matches!(
                    e,
                    KnotCount {
                        direction: U,
                        expected: 8,
                        found: 7
                    }
                )
            },
        ),
        (
            build(
                3,
                2,
                k4.clone(),
                vec![0.0, 0.0, 0.0, 1.0, 1.0, 0.5],
                plane(4, 3),
                w.clone(),
            ),
            |e| {
                matches!(
                    e,
                    DecreasingKnots {
                        direction: V,
                        index: 5
                    }
                )
            },
        ),
        (
            build(
                3,
                2,
                vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0, 1.0],
                k3.clone(),
                plane(4, 3),
                w.clone(),
            ),
            |e| matches!(e, NotClamped { direction: U }),
        ),
        (
            build(
                3,
                2,
                vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 2.0],
                k3.clone(),
                plane(4, 3),
                w.clone(),
            ),
            |e| matches!(e, NotClamped { direction: U }),
        ),
        (
            build(3, 2, vec![1.0; 8], k3.clone(), plane(4, 3), w.clone()),
            |e| matches!(e, NotClamped { direction: U }),
        ),
        (
            build(
                3,
                2,
                k4.clone(),
                vec![0.0, 0.0, 0.0, f64::NAN, 1.0, 1.0],
                plane(4, 3),
                w.clone(),
            ),
            |e| {
                matches!(
                    e,
                    NonFiniteKnot {
                        direction: V,
                        index: 3
                    }
                )
            },
        ),
        (
            build(3, 2, k4.clone(), k3.clone(), plane(3, 3), w.clone()),
            |e| {
                matches!(
                    e,
                    CountMismatch {
                        what: "control points",
                        ..
                    }
                )
            },
        ),
        (
            build(3, 2, k4.clone(), k3.clone(), plane(4, 3), vec![1.0; 11]),
            |e| {
                matches!(
                    e,
                    CountMismatch {
                        what: "weights",
                        ..
                    }
                )
            },
        ),
        (
            build(
                3,
                2,
                k4.clone(),
                k3.clone(),
                plane(4, 3),
                [vec![0.0], vec![1.0; 11]].concat(),
            ),
            |e| matches!(e, InvalidWeight { index: 0, .. }),
        ),
        (
            build(
                3,
                2,
                k4.clone(),
                k3.clone(),
                plane(4, 3),
                [vec![1.0; 11], vec![-2.0]].concat(),
            ),
            |e| matches!(e, InvalidWeight { index: 11, .. }),
        ),
        (
            build(
                3,
                2,
                k4.clone(),
                k3.clone(),
                plane(4, 3),
                [vec![f64::INFINITY], vec![1.0; 11]].concat(),
            ),
            |e| matches!(e, InvalidWeight { .. }),
        ),
        (
            build(
                3,
                2,
                k4.clone(),
                k3.clone(),
                plane(4, 3),
                [vec![f64::NAN], vec![1.0; 11]].concat(),
            ),
            |e| matches!(e, InvalidWeight { .. }),
        ),
        (
            build(
                3,
                2,
                k4.clone(),
                k3.clone(),
                [
                    plane(4, 3)[..5].to_vec(),
                    vec![[0.0, f64::NAN, 0.0]],
                    plane(4, 3)[6..].to_vec(),
                ]
                .concat(),
                w.clone(),
            ),
            |e| matches!(e, NonFiniteCoordinate { index: 5 }),
        ),
        (
            build(
                3,
                2,
                k4.clone(),
                k3.clone(),
                [vec![[1e308, 0.0, 0.0]], plane(4, 3)[1..].to_vec()].concat(),
                [vec![10.0], vec![1.0; 11]].concat(),
            ),
            |e| matches!(e, NonFiniteCoordinate { index: 0 }),
        ),
        (
            Surface::new(
                1,
                1,
                vec![0.0, 0.0, 1.0],
                vec![0.0, 0.0, 1.0, 1.0],
                1,
                2,
                plane(1, 2),
                vec![1.0; 2],
            ),
            |e| {
                matches!(
                    e,
                    TooFewPoints {
                        direction: U,
                        count: 1
                    }
                )
            },
        ),
    ];
    for (k, (result, expected)) in cases.iter().enumerate() {
        match result {
            Err(e) => assert!(expected(e), "case {k}: wrong error {e:?}"),
            Ok(_) => panic!("case {k}: accepted"),
        }
    }
}

#[test]
fn constructor_rejects_excess_interior_multiplicity() {
    let ku = vec![0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0];
    let kv = vec![0.0, 0.0, 1.0, 1.0];
    let r = Surface::new(2, 1, ku, kv, 6, 2, plane(6, 2), vec![1.0; 12]);
    assert!(matches!(
        r,
        Err(NurbsError::KnotMultiplicity {
            direction: Direction::U,
            multiplicity: 3,
            ..
        })
    ));
    let ok = Surface::new(
        2,
        1,
        vec![0.0, 0.0, 0.0, 0.5, 0.5, 1.0, 1.0, 1.0],
        vec![0.0, 0.0, 1.0, 1.0],
        5,
        2,
        plane(5, 2),
        vec![1.0; 10],
    );
    assert!(ok.is_ok());
}

#[test]
fn errors_display_a_message() {
    let e = NurbsError::KnotCount {
        direction: Direction::V,
        expected: 8,
        found: 7,
    };
    assert_eq!(
        e.to_string(),
        "knot vector in v has 7 knots; expected 8 (control points + degree + 1)"
    );
}

#[test]
fn random_inputs_never_panic() {
    let mut rng = Rng(13);
    for _ in 0..2000 {
        let (p, q) = (rng.index(0, 9), rng.index(0, 9));
        let (nu, nv) = (rng.index(0, 8), rng.index(0, 8));
        let ku: Vec<f64> = (0..rng.index(0, 14))
            .map(|_| rng.range(-1.0, 2.0))
            .collect();
        let mut kv: Vec<f64> = (0..rng.index(0, 14))
            .map(|_| rng.range(-1.0, 2.0))
            .collect();
        kv.sort_by(f64::total_cmp);
        let pts = (0..rng.index(0, 64))
            .map(|_| [rng.range(-1.0, 1.0); 3])
            .collect();
        let w = (0..rng.index(0, 64))
            .map(|_| rng.range(-0.5, 2.0))
            .collect();
        if let Ok(s) = Surface::new(p, q, ku, kv, nu, nv, pts, w) {
            let _ = s.grid(3, 3, true);
        }
    }
}

#[derive(serde::Deserialize)]
struct Reference {
    tools: std::collections::BTreeMap<String, String>,
    surfaces: Vec<RefSurface>,
}

#[derive(serde::Deserialize)]
struct RefSurface {
    name: String,
    degree_u: usize,
    degree_v: usize,
    knots_u: Vec<f64>,
    knots_v: Vec<f64>,
    nu: usize,
    nv: usize,
    points: Vec<[f64; 3]>,
    weights: Vec<f64>,
    samples: Vec<RefSample>,
}

#[derive(serde::Deserialize)]
struct RefSample {
    u: f64,
    v: f64,
    point: [f64; 3],
    normal: [f64; 3],
    normal_defined: bool,
}

/// Points and normals computed by NURBS-Python (cross-checked against
/// OpenCascade) by `scripts/nurbs_reference.py`; see the note in the file.
#[test]
fn points_and_normals_match_reference_kernel() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/nurbs_reference.json"
    );
    let text = std::fs::read_to_string(path).expect("reference data is committed");
    let reference: Reference = serde_json::from_str(&text).expect("reference data parses");
    assert!(reference.tools.contains_key("geomdl"));
    assert!(reference.surfaces.len() >= 6);
    let (mut worst_point, mut worst_normal) = (0.0f64, 0.0f64);
    for r in &reference.surfaces {
        let s = Surface::new(
            r.degree_u,
            r.degree_v,
            r.knots_u.clone(),
            r.knots_v.clone(),
            r.nu,
            r.nv,
            r.points.clone(),
            r.weights.clone(),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", r.name));
        let scale = r
            .points
            .iter()
            .flatten()
            .fold(0.0f64, |m, c| m.max(c.abs()));
        for t in &r.samples {
            let p = s.point(t.u, t.v);
            let e = dist(&p, &t.point);
            assert!(
                e <= 1e-9 * scale,
                "{} at ({}, {}): point off by {e}",
                r.name,
                t.u,
                t.v
            );
            worst_point = worst_point.max(e / scale);
            if t.normal_defined {
                let e = dist(&s.normal(t.u, t.v), &t.normal);
                worst_normal = worst_normal.max(e);
                assert!(
                    e <= 1e-9,
                    "{} at ({}, {}): normal off by {e}",
                    r.name,
                    t.u,
                    t.v
                );
            }
        }
    }
    eprintln!("largest deviation: points {worst_point:e} of size, normals {worst_normal:e}");
}
