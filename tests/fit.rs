//! Least-squares surface fitting (geometry::fit) against known analytic
//! surfaces: scattered picks with seeded Gaussian noise of a known sigma; the
//! fitted surface must lie much closer to the *true* surface than sigma
//! wherever there are data, and not depend on the order of the points.

use faultline::geometry::fit::{closest, fit, Extent, FitError, FitOptions, Fitted, Sample};
use faultline::geometry::nurbs::{interpolate, Surface};
use faultline::geometry::vec3::dist;
use faultline::geometry::vec3::{add, scale};

/// A fixed LCG with Box-Muller normals: the same noise on every run.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// `count` points of `surface(s, t)` at uniform random `(s, t)` in the unit
/// square, each coordinate perturbed by N(0, sigma^2).
fn noisy(
    count: usize,
    sigma: f64,
    seed: u64,
    surface: &dyn Fn(f64, f64) -> [f64; 3],
) -> Vec<Sample> {
    let mut rng = Rng(seed);
    (0..count)
        .map(|_| {
            let p = surface(rng.uniform(), rng.uniform());
            Sample::at([
                p[0] + sigma * rng.normal(),
                p[1] + sigma * rng.normal(),
                p[2] + sigma * rng.normal(),
            ])
        })
        .collect()
}

/// Distances from true points well inside the data (s, t in 0.1..0.9) to
/// the fitted surface: (rms, largest).
fn distance_to_truth(
    fitted: &Fitted,
    samples: &[Sample],
    surface: &dyn Fn(f64, f64) -> [f64; 3],
) -> (f64, f64) {
    let n = 17;
    let mut sum = 0.0;
    let mut largest: f64 = 0.0;
    for a in 0..n {
        for b in 0..n {
            let t = surface(
                0.1 + 0.8 * a as f64 / (n - 1) as f64,
                0.1 + 0.8 * b as f64 / (n - 1) as f64,
            );
            let nearest = (0..samples.len())
                .min_by(|&i, &j| dist(samples[i].point, t).total_cmp(&dist(samples[j].point, t)))
                .unwrap();
            let uv = closest(&fitted.surface, t, fitted.params[nearest]);
            let d = dist(fitted.surface.point(uv[0], uv[1]), t);
            sum += d * d;
            largest = largest.max(d);
        }
    }
    ((sum / (n * n) as f64).sqrt(), largest)
}

fn check_surface(name: &str, sigma: f64, surface: &dyn Fn(f64, f64) -> [f64; 3]) -> Fitted {
    let samples = noisy(2000, sigma, 7, surface);
    let options = FitOptions {
        sigma,
        ..FitOptions::default()
    };
    let fitted = fit(&samples, &options).expect("fits");
    let (rms, largest) = distance_to_truth(&fitted, &samples, surface);
    println!(
        "{name}: net {:?} rms {rms:.3} largest {largest:.3} residual rms {:.3}",
        fitted.size, fitted.residuals.rms
    );
    assert!(
        rms < 0.25 * sigma,
        "{name}: rms to truth {rms} vs sigma {sigma}"
    );
    assert!(
        largest < sigma,
        "{name}: largest to truth {largest} vs sigma {sigma}"
    );
    // The residuals to the noisy points are those of the noise: about
    // sigma * sqrt(3) for isotropic noise, of which the normal part is sigma.
    assert!(
        fitted.residuals.rms > 0.7 * sigma && fitted.residuals.rms < 1.3 * sigma,
        "{name}: {:?}",
        fitted.residuals
    );
    assert!(
        !fitted.folds,
        "{name}: a fault without overhang does not fold"
    );
    fitted
}

/// A plane dipping 35 degrees east, 2 km by 1.2 km, at UTM-sized coordinates.
fn plane(s: f64, t: f64) -> [f64; 3] {
    let (x, y) = (300_000.0 + 2000.0 * s, 3_800_000.0 + 1200.0 * t);
    [x, y, -0.7 * (x - 300_000.0) - 500.0]
}

/// A quarter of a cylinder of radius 1.5 km about a horizontal axis.
fn cylinder(s: f64, t: f64) -> [f64; 3] {
    let angle = -0.6 + 1.2 * s;
    [1500.0 * angle.sin(), 2000.0 * t, -1500.0 * angle.cos()]
}

fn cylinder_distance(p: [f64; 3]) -> f64 {
    ((p[0] * p[0] + p[2] * p[2]).sqrt() - 1500.0).abs()
}

/// A listric fault: 73 degrees at the surface flattening to 37 at 3 km depth.
fn listric(s: f64, t: f64) -> [f64; 3] {
    let depth = 3000.0 * s;
    [0.3 * depth + depth * depth / 6000.0, 2500.0 * t, -depth]
}

#[test]
fn a_noisy_plane_is_recovered_well_under_sigma() {
    let fitted = check_surface("plane", 2.0, &plane);
    // A plane is in the penalty's null space: the heaviest smoothing wins.
    assert!(fitted.smoothing > 1.0, "smoothing {}", fitted.smoothing);
}

#[test]
fn a_noisy_cylinder_is_recovered_well_under_sigma() {
    let samples = noisy(2000, 1.0, 11, &cylinder);
    let fitted = check_surface("cylinder", 1.0, &cylinder);
    // Check against the analytic distance as well (not only the sampled truth).
    let n = 15;
    for a in 1..n {
        for b in 1..n {
            let (u, v) = (a as f64 / n as f64, b as f64 / n as f64);
            let p = fitted.surface.point(0.1 + 0.8 * u, 0.1 + 0.8 * v);
            assert!(cylinder_distance(p) < 1.0, "{p:?} {}", cylinder_distance(p));
        }
    }
    assert_eq!(samples.len(), 2000);
}

#[test]
fn a_noisy_listric_fault_is_recovered_well_under_sigma() {
    check_surface("listric", 3.0, &listric);
}

/// `samples` in a random order (Fisher-Yates, seeded): the same points
/// declared otherwise.
fn shuffled<T: Clone>(samples: &[T], seed: u64) -> Vec<T> {
    let mut out = samples.to_vec();
    let mut rng = Rng(seed);
    for k in (1..out.len()).rev() {
        let m = (rng.uniform() * (k + 1) as f64) as usize;
        out.swap(k, m.min(k));
    }
    out
}

#[test]
fn shuffled_points_give_the_same_bits() {
    let samples = noisy(600, 1.5, 3, &listric);
    let shuffled = shuffled(&samples, 99);
    let options = FitOptions {
        sigma: 1.5,
        size: Some((8, 6)),
        ..FitOptions::default()
    };
    let a = fit(&samples, &options).unwrap();
    let b = fit(&shuffled, &options).unwrap();
    assert_eq!(a.surface, b.surface);
    assert_eq!(a.smoothing.to_bits(), b.smoothing.to_bits());
    assert_eq!(a.residuals.rms.to_bits(), b.residuals.rms.to_bits());
    assert_eq!(samples[a.residuals.at], shuffled[b.residuals.at]);
}

#[test]
fn sparse_points_with_a_gap_give_a_smooth_surface_not_a_singular_system() {
    // Two short sticks far apart on a plane, and a 12 x 10 net: most control
    // points see no data; the penalty keeps the surface planar between them.
    let on_plane = |x: f64, y: f64| [x, y, 0.5 * x - 0.25 * y];
    let mut samples = Vec::new();
    for k in 0..5 {
        samples.push(Sample::at(on_plane(0.0, 100.0 * k as f64)));
        samples.push(Sample::at(on_plane(1000.0, 100.0 * k as f64 + 30.0)));
    }
    let options = FitOptions {
        size: Some((12, 10)),
        sigma: 0.5,
        ..FitOptions::default()
    };
    let fitted = fit(&samples, &options).unwrap();
    for a in 0..=10 {
        for b in 0..=10 {
            let p = fitted.surface.point(a as f64 / 10.0, b as f64 / 10.0);
            let off = p[2] - (0.5 * p[0] - 0.25 * p[1]);
            assert!(off.abs() < 1e-3, "{p:?} is {off} off the plane");
        }
    }
}

#[test]
fn bad_point_sets_are_errors_not_panics() {
    let line: Vec<Sample> = (0..10)
        .map(|k| Sample::at([k as f64, 2.0 * k as f64, 0.0]))
        .collect();
    assert_eq!(fit(&line, &FitOptions::default()), Err(FitError::Collinear));
    let same = vec![Sample::at([1.0, 1.0, 1.0]); 10];
    assert_eq!(fit(&same, &FitOptions::default()), Err(FitError::Collinear));
    let two = vec![Sample::at([0.0; 3]), Sample::at([1.0, 0.0, 0.0])];
    assert!(matches!(
        fit(&two, &FitOptions::default()),
        Err(FitError::TooFewPoints { .. })
    ));
    let mut nan = noisy(20, 1.0, 1, &plane);
    nan[4].point[1] = f64::NAN;
    assert_eq!(
        fit(&nan, &FitOptions::default()),
        Err(FitError::NonFinite { index: 4 })
    );
    let mut heavy = noisy(20, 1.0, 1, &plane);
    heavy[2].weight = 50.0;
    assert!(matches!(
        fit(&heavy, &FitOptions::default()),
        Err(FitError::BadWeight { index: 2, .. })
    ));
    let huge = FitOptions {
        size: Some((500, 500)),
        ..FitOptions::default()
    };
    assert!(matches!(
        fit(&noisy(20, 1.0, 1, &plane), &huge),
        Err(FitError::NetTooLarge { .. })
    ));
}

#[test]
fn a_heavier_point_pulls_the_surface_toward_it() {
    let mut samples = noisy(400, 1.0, 5, &cylinder);
    // Plain least squares: to the robust fit a point 20 sigma off is an
    // outlier, whatever its weight.
    let options = FitOptions {
        size: Some((8, 6)),
        robust: None,
        ..FitOptions::default()
    };
    samples.push(Sample::at([0.0, 1000.0, -1500.0 + 20.0]));
    let light = fit(&samples, &options).unwrap();
    samples.last_mut().unwrap().weight = 10.0;
    let heavy = fit(&samples, &options).unwrap();
    let at = samples.len() - 1;
    let gap = |f: &Fitted| {
        let uv = f.params[at];
        dist(f.surface.point(uv[0], uv[1]), samples[at].point)
    };
    assert!(
        gap(&heavy) < gap(&light),
        "{} vs {}",
        gap(&heavy),
        gap(&light)
    );
}

/// 1,500 noisy picks of a plane dipping 40 degrees, spread over a disc
/// 1,000 m in radius on it (a fault whose data have a round outline), with
/// the disc's centre and the plane's unit vectors along strike and up dip.
fn disc(seed: u64) -> (Vec<Sample>, [f64; 3], [[f64; 3]; 2]) {
    let (c, s) = (40f64.to_radians().cos(), 40f64.to_radians().sin());
    let strike = [0.0, 1.0, 0.0];
    let up = [-c, 0.0, s];
    let centre = [500_000.0, 4_100_000.0, -2000.0];
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    while out.len() < 1500 {
        let (a, b) = (2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0);
        if a * a + b * b > 1.0 {
            continue;
        }
        let mut p = [0.0; 3];
        for k in 0..3 {
            p[k] = centre[k] + 1000.0 * (a * strike[k] + b * up[k]) + 2.0 * rng.normal();
        }
        out.push(Sample::at(p));
    }
    (out, centre, [strike, up])
}

/// The surface through a hull fit's samples, as the construction builds it.
fn trimmed(f: &Fitted) -> Surface {
    let points = f.trimmed.as_ref().expect("a hull fit has samples");
    interpolate(points, f.size.0, f.size.1, f.degree.0, f.degree.1)
        .expect("interpolates")
        .surface
}

/// The surface's rim: its points along the four edges of the parameter
/// square, each as its distance from `centre` within the plane.
fn rim_radii(f: &Surface, centre: [f64; 3], axes: [[f64; 3]; 2]) -> Vec<f64> {
    let n = 64;
    let mut out = Vec::new();
    for k in 0..=n {
        let t = k as f64 / n as f64;
        for (u, v) in [(t, 0.0), (t, 1.0), (0.0, t), (1.0, t)] {
            let p = f.point(u, v);
            let d: Vec<f64> = axes
                .iter()
                .map(|a| (0..3).map(|i| (p[i] - centre[i]) * a[i]).sum::<f64>())
                .collect();
            out.push(d[0].hypot(d[1]));
        }
    }
    out
}

#[test]
fn extent_hull_ends_the_surface_at_the_grown_outline_of_its_data() {
    let (samples, centre, axes) = disc(21);
    let margin = 100.0;
    let hull = FitOptions {
        sigma: 2.0,
        extent: Extent::Hull {
            margin: Some(margin),
        },
        ..FitOptions::default()
    };
    let full = FitOptions {
        extent: Extent::Full,
        ..hull
    };
    let (h, f) = (fit(&samples, &hull).unwrap(), fit(&samples, &full).unwrap());
    assert_eq!(h.margin, Some(margin));
    assert_eq!(f.margin, None);
    // The full rectangle's corners lie ~1,414 m out; the hull's rim stays
    // within the disc grown by the margin (its ends along strike at the
    // disc's first and last point, a margin wide).
    assert!(f.trimmed.is_none());
    let trimmed = trimmed(&h);
    let (hr, fr) = (
        rim_radii(&trimmed, centre, axes),
        rim_radii(&f.surface, centre, axes),
    );
    let widest = |r: &[f64]| r.iter().copied().fold(0.0, f64::max);
    assert!(widest(&fr) > 1350.0, "full: {}", widest(&fr));
    assert!(
        widest(&hr) < 1000.0 + 1.6 * margin,
        "hull rim reaches {} m from the centre",
        widest(&hr)
    );
    // The rim goes round the data: no rim point falls inside the disc.
    let nearest = hr.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        nearest > 1000.0 - 20.0,
        "hull rim passes {nearest} m from the centre"
    );
    // And the surface still honours the data: residuals of the noise, the
    // plane recovered, no fold.
    assert!(h.residuals.rms < 1.3 * 2.0, "{:?}", h.residuals);
    assert!(!h.folds);
    let normal = [
        axes[0][1] * axes[1][2] - axes[0][2] * axes[1][1],
        axes[0][2] * axes[1][0] - axes[0][0] * axes[1][2],
        axes[0][0] * axes[1][1] - axes[0][1] * axes[1][0],
    ];
    for k in 0..=10 {
        for l in 0..=10 {
            let p = trimmed.point(0.1 + 0.08 * k as f64, 0.1 + 0.08 * l as f64);
            let off: f64 = (0..3).map(|i| (p[i] - centre[i]) * normal[i]).sum();
            assert!(off.abs() < 2.0, "{p:?} is {off} m off the plane");
        }
    }
}

#[test]
fn extent_hull_is_independent_of_the_points_order_and_checks_its_margin() {
    let (samples, _, _) = disc(5);
    let mut shuffled = samples.clone();
    shuffled.reverse();
    let options = FitOptions {
        sigma: 2.0,
        size: Some((10, 10)),
        extent: Extent::Hull { margin: None },
        ..FitOptions::default()
    };
    let (a, b) = (
        fit(&samples, &options).unwrap(),
        fit(&shuffled, &options).unwrap(),
    );
    assert_eq!(a.surface, b.surface);
    assert_eq!(a.trimmed, b.trimmed);
    assert_eq!(a.margin.map(f64::to_bits), b.margin.map(f64::to_bits));
    // One mean sample spacing: 1,500 points over pi km^2, about 45 m.
    let m = a.margin.unwrap();
    assert!((40.0..50.0).contains(&m), "{m}");
    for bad in [0.0, -5.0, f64::NAN, f64::INFINITY] {
        let o = FitOptions {
            extent: Extent::Hull { margin: Some(bad) },
            ..options
        };
        assert!(
            matches!(fit(&samples, &o), Err(FitError::BadMargin { .. })),
            "{bad}"
        );
    }
}

/// A vertical fault that runs straight along x and hooks round through 120
/// degrees at its east end (as the SCEC Red Mountain south strand does at
/// its west end): its best-fit plane's projection folds, and so does the
/// one by elevation, but the plane its normals all face parameterises it.
#[test]
fn a_fault_that_hooks_round_is_fitted_on_the_plane_it_faces() {
    let radius = 300.0;
    let trace = |s: f64| {
        if s <= 2000.0 {
            [s, 0.0]
        } else {
            let t = (s - 2000.0) / radius;
            [2000.0 + radius * t.sin(), radius * (1.0 - t.cos())]
        }
    };
    let length = 2000.0 + radius * std::f64::consts::TAU / 3.0;
    let mut samples = Vec::new();
    for i in 0..=60 {
        let [x, y] = trace(length * i as f64 / 60.0);
        for k in 0..=10 {
            samples.push(Sample::at([x, y, -100.0 * k as f64]));
        }
    }
    let options = FitOptions {
        sigma: 2.0,
        ..FitOptions::default()
    };
    let fitted = fit(&samples, &options).expect("fits");
    assert_eq!(fitted.parameters.name(), "facing");
    assert!(!fitted.folds);
    // Every point is near the surface: the hook is followed, not folded.
    assert!(
        fitted.residuals.largest < 10.0 * options.sigma,
        "{:?}",
        fitted.residuals
    );
}

/// `samples` with `spikes` gross outliers inserted among them (every
/// `stride`-th place): the point of `surface` at a pseudo-random parameter
/// moved `offset` along `normal`. Returns the indices of the spikes.
fn with_spikes(
    samples: &mut Vec<Sample>,
    spikes: usize,
    offset: f64,
    normal: [f64; 3],
    surface: &dyn Fn(f64, f64) -> [f64; 3],
) -> Vec<usize> {
    let mut rng = Rng(41);
    let stride = samples.len() / (spikes + 1);
    let mut at = Vec::new();
    for k in 0..spikes {
        let (s, t) = (0.2 + 0.6 * rng.uniform(), 0.2 + 0.6 * rng.uniform());
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let p = add(
            surface(s, t),
            scale(normal, sign * offset * (1.0 + k as f64)),
        );
        let index = (k + 1) * stride + k;
        samples.insert(index, Sample::at(p));
        at.push(index);
    }
    at
}

/// A robust fit of `samples` (with the `spikes` at `at`) lies well under
/// sigma from the true surface inside the hull, where the least-squares fit
/// is pulled off by more than sigma; the spikes, and only they, are
/// reported as outliers.
fn check_robust(
    name: &str,
    samples: &[Sample],
    at: &[usize],
    sigma: f64,
    surface: &dyn Fn(f64, f64) -> [f64; 3],
) -> Fitted {
    let options = FitOptions {
        sigma,
        size: Some((10, 8)),
        ..FitOptions::default()
    };
    let robust = fit(samples, &options).expect("fits");
    let plain = fit(
        samples,
        &FitOptions {
            robust: None,
            ..options
        },
    )
    .expect("fits");
    let (rms, largest) = distance_to_truth(&robust, samples, surface);
    let (_, plain_largest) = distance_to_truth(&plain, samples, surface);
    println!("{name}: robust rms {rms:.3} largest {largest:.3}; least squares largest {plain_largest:.3}");
    assert!(
        plain_largest > sigma,
        "{name}: the spikes do pull a least-squares fit"
    );
    assert!(
        rms < 0.25 * sigma,
        "{name}: rms to truth {rms} vs sigma {sigma}"
    );
    assert!(
        largest < sigma,
        "{name}: largest to truth {largest} vs sigma {sigma}"
    );
    let o = robust.outliers.expect("outliers reported");
    assert_eq!(o.count, at.len(), "{name}: the spikes and nothing else");
    assert_eq!(o.at, *at.last().unwrap(), "{name}: the farthest spike");
    assert!(plain.outliers.is_none());
    // The residuals reported are the kept points': about sigma.
    assert!(
        robust.residuals.rms < 1.5 * sigma,
        "{}",
        robust.residuals.rms
    );
    robust
}

#[test]
fn a_plane_with_gross_outliers_is_recovered_and_the_outliers_reported() {
    let sigma = 2.0;
    let mut samples = noisy(2000, sigma, 11, &plane);
    let normal = [0.7 / 1.49f64.sqrt(), 0.0, 1.0 / 1.49f64.sqrt()];
    let at = with_spikes(&mut samples, 5, 150.0, normal, &plane);
    check_robust("plane", &samples, &at, sigma, &plane);
}

#[test]
fn a_cylinder_with_gross_outliers_is_recovered_and_the_outliers_reported() {
    let sigma = 1.0;
    let mut samples = noisy(2000, sigma, 13, &cylinder);
    // The cylinder's normal at its lowest line, about where the spikes are.
    let at = with_spikes(&mut samples, 3, 80.0, [0.0, 0.0, 1.0], &cylinder);
    let f = check_robust("cylinder", &samples, &at, sigma, &cylinder);
    for &k in &at {
        assert!(cylinder_distance(samples[k].point) > 50.0);
    }
    assert!(f.residuals.largest < 10.0 * sigma);
}

#[test]
fn shuffled_points_with_outliers_give_the_same_bits() {
    let mut samples = noisy(800, 1.5, 17, &listric);
    with_spikes(&mut samples, 4, 100.0, [1.0, 0.0, 0.0], &listric);
    let shuffled = shuffled(&samples, 7);
    let options = FitOptions {
        sigma: 1.5,
        size: Some((8, 6)),
        ..FitOptions::default()
    };
    let a = fit(&samples, &options).unwrap();
    let b = fit(&shuffled, &options).unwrap();
    assert_eq!(a.surface, b.surface);
    let (oa, ob) = (a.outliers.expect("reported"), b.outliers.expect("reported"));
    assert_eq!(oa.count, 4);
    assert_eq!(
        (oa.count, oa.largest.to_bits()),
        (ob.count, ob.largest.to_bits())
    );
    assert_eq!(samples[oa.at], shuffled[ob.at]);
}

/// `count` points of the plane on a jittered grid (a mesh-like spread, one
/// sample per cell), each coordinate perturbed by N(0, sigma^2).
fn gridded(nx: usize, ny: usize, sigma: f64, seed: u64) -> Vec<Sample> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            let s = (i as f64 + 0.5 + 0.3 * (rng.uniform() - 0.5)) / nx as f64;
            let t = (j as f64 + 0.5 + 0.3 * (rng.uniform() - 0.5)) / ny as f64;
            let p = plane(s, t);
            out.push(Sample::at([
                p[0] + sigma * rng.normal(),
                p[1] + sigma * rng.normal(),
                p[2] + sigma * rng.normal(),
            ]));
        }
    }
    out
}

const PLANE_NORMAL: [f64; 3] = [0.573_462_344_363_328_1, 0.0, 0.819_231_920_519_040_1];

/// The distance from the true plane of the fitted surface near `truth`.
fn off_truth(f: &Fitted, samples: &[Sample], truth: [f64; 3]) -> f64 {
    let nearest = (0..samples.len())
        .min_by(|&i, &j| dist(samples[i].point, truth).total_cmp(&dist(samples[j].point, truth)))
        .unwrap();
    let uv = closest(&f.surface, truth, f.params[nearest]);
    let p = f.surface.point(uv[0], uv[1]);
    let d = [p[0] - truth[0], p[1] - truth[1], p[2] - truth[2]];
    (d[0] * PLANE_NORMAL[0] + d[2] * PLANE_NORMAL[2]).abs()
}

/// A lone spike on the default net (a control point per sample spacing),
/// which a plain fit follows most of the way: judged by its residual with
/// it left out (its leverage), it is told, ignored, and the surface under
/// it lies within sigma of the truth.
#[test]
fn a_lone_spike_on_the_default_net_is_told_by_its_leverage() {
    let sigma = 2.0;
    let mut samples = gridded(30, 20, sigma, 5);
    let truth = plane(0.5, 0.5);
    let spike = samples.len() / 2 + 7;
    samples.insert(
        spike,
        Sample::at(add(truth, scale(PLANE_NORMAL, 40.0 * sigma))),
    );
    let options = FitOptions {
        sigma,
        ..FitOptions::default()
    };
    let robust = fit(&samples, &options).expect("fits");
    let plain = fit(
        &samples,
        &FitOptions {
            robust: None,
            ..options
        },
    )
    .expect("fits");
    let (pulled, kept) = (
        off_truth(&plain, &samples, truth),
        off_truth(&robust, &samples, truth),
    );
    println!("net {:?}: plain {pulled:.2}, robust {kept:.2}", robust.size);
    assert!(
        robust.size.0 * robust.size.1 >= samples.len(),
        "the default net: {:?}",
        robust.size
    );
    assert!(
        pulled > 5.0 * sigma,
        "the plain fit follows the spike: {pulled}"
    );
    assert!(kept < sigma, "the robust fit ignores it: {kept}");
    let o = robust.outliers.expect("the spike is reported");
    assert_eq!((o.count, o.at), (1, spike));
}

/// A single gross outlier among a few dozen picks is told (W0803 to be) and
/// given no weight: one point of 41 or 51 is more than 2% of them, which
/// the rule for "outliers are few" once refused. (On the default net, with
/// more control points than picks, the FITPACK rule lets the surface pass
/// through the spike and its leverage is 1: see docs/data-input.md.)
#[test]
fn a_single_outlier_among_a_few_dozen_picks_is_told() {
    let sigma = 2.0;
    for (n, seed) in [(40, 6), (50, 7)] {
        for size in [(4, 4), (5, 5)] {
            let mut samples = noisy(n, sigma, seed, &plane);
            let truth = plane(0.5, 0.5);
            let at = n / 2;
            samples.insert(
                at,
                Sample::at(add(truth, scale(PLANE_NORMAL, 30.0 * sigma))),
            );
            let options = FitOptions {
                sigma,
                size: Some(size),
                ..FitOptions::default()
            };
            let f = fit(&samples, &options).expect("fits");
            let o = f
                .outliers
                .unwrap_or_else(|| panic!("{n} points, {size:?}: not told"));
            assert_eq!((o.count, o.at), (1, at), "{n} points");
            let kept = off_truth(&f, &samples, truth);
            assert!(kept < sigma, "{n} points: {kept} off the truth under it");
            // And no other clean set of that size and net calls a point an
            // outlier.
            let clean = noisy(n, sigma, seed + 100, &plane);
            assert!(fit(&clean, &options).expect("fits").outliers.is_none());
        }
    }
}

/// Clean noisy picks of a plane, 10 to 50 of them, over 1,000 seeds: the
/// left-out residuals stay within the cutoff, and no point is called an
/// outlier.
#[test]
fn clean_noisy_picks_give_no_outliers() {
    let sigma = 2.0;
    let mut told = Vec::new();
    for seed in 0..1000u64 {
        let n = 10 + (seed % 41) as usize;
        let samples = noisy(n, sigma, 1000 + seed, &plane);
        let options = FitOptions {
            sigma,
            ..FitOptions::default()
        };
        let f = fit(&samples, &options).expect("fits");
        if f.outliers.is_some() {
            told.push((seed, n));
        }
    }
    assert!(told.is_empty(), "false outliers: {told:?}");
}
