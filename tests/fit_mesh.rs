//! Fitting a triangulated surface (a TSurf's vertices and triangles) whose
//! projection onto any plane folds: an overhanging fault that turns through
//! 200 degrees in section. The plane projection, the depth fallback and the
//! facing plane all fold; the mesh's own mean-value parameterisation does
//! not, and the fit lies within sigma of the true surface.

use faultline::geometry::fit::{fit_mesh, FitOptions, Parameters, Sample};

/// Radius of the hook, its length along strike, and how far round it turns
/// on either side of the vertical (degrees).
const RADIUS: f64 = 2000.0;
const LENGTH: f64 = 6000.0;
const TURN: f64 = 100.0;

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

/// The true surface: a cylinder about the y axis, from `TURN` degrees
/// below the horizontal on one side round to `TURN` above it (a C in
/// section: it overhangs at the top and at the bottom).
fn hook(s: f64, t: f64) -> [f64; 3] {
    let a = (2.0 * t - 1.0) * TURN.to_radians();
    [RADIUS * a.cos(), LENGTH * s, RADIUS * a.sin()]
}

fn off_hook(p: [f64; 3]) -> f64 {
    (p[0].hypot(p[2]) - RADIUS).abs()
}

/// A jittered grid of the hook's vertices (each moved off it along its
/// normal by N(0, sigma^2)) and its triangles, the diagonal of each cell
/// alternating as a mesher's does.
fn mesh(nu: usize, nv: usize, sigma: f64, seed: u64) -> (Vec<Sample>, Vec<[usize; 3]>) {
    let mut rng = Rng(seed);
    let mut samples = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let jitter = |k: usize, n: usize, r: &mut Rng| {
                let x = k as f64
                    + if k > 0 && k + 1 < n {
                        0.3 * (r.uniform() - 0.5)
                    } else {
                        0.0
                    };
                x / (n - 1) as f64
            };
            let (s, t) = (jitter(i, nu, &mut rng), jitter(j, nv, &mut rng));
            let p = hook(s, t);
            let radial = [p[0] / RADIUS, 0.0, p[2] / RADIUS];
            let e = sigma * rng.normal();
            samples.push(Sample::at([
                p[0] + e * radial[0],
                p[1],
                p[2] + e * radial[2],
            ]));
        }
    }
    let at = |i: usize, j: usize| i * nv + j;
    let mut triangles = Vec::new();
    for i in 0..nu - 1 {
        for j in 0..nv - 1 {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if (i + j) % 2 == 0 {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            } else {
                triangles.push([a, b, d]);
                triangles.push([b, c, d]);
            }
        }
    }
    (samples, triangles)
}

#[test]
fn an_overhanging_mesh_is_fitted_on_its_own_triangulation_within_sigma() {
    let sigma = 2.0;
    let (samples, triangles) = mesh(25, 29, sigma, 11);
    // The default net: a control point per vertex, as for a real mesh.
    let options = FitOptions {
        sigma,
        ..FitOptions::default()
    };
    let f = fit_mesh(&samples, &triangles, &options).expect("fits");
    assert_eq!(f.parameters, Parameters::Mesh, "net {:?}", f.size);
    assert!(!f.folds, "the mesh parameterisation does not fold");
    // The fitted surface lies within sigma of the true hook in rms over
    // every vertex, and within 2 sigma everywhere a tenth of the domain in
    // from its rim (a net of a control point per vertex follows part of
    // the noise: the FITPACK rule keeps the residuals at sigma).
    let mut inside: f64 = 0.0;
    let n = 40;
    for i in 4..=n - 4 {
        for j in 4..=n - 4 {
            let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
            inside = inside.max(off_hook(f.surface.point(u, v)));
        }
    }
    let squares: f64 = f
        .params
        .iter()
        .map(|uv| off_hook(f.surface.point(uv[0], uv[1])).powi(2))
        .sum();
    let rms = (squares / f.params.len() as f64).sqrt();
    println!(
        "net {:?}: residuals rms {:.3}, largest {:.3}; off the truth inside {inside:.3}, rms {rms:.3}",
        f.size, f.residuals.rms, f.residuals.largest
    );
    assert!(inside < 2.0 * sigma, "{inside} off the true surface inside");
    assert!(rms < sigma, "{rms} rms off the true surface");
    // The surface spans the hook: its ends turn past the horizontal.
    let top = f.surface.point(0.5, 1.0);
    let bottom = f.surface.point(0.5, 0.0);
    assert!(top[0] < 0.0 && bottom[0] < 0.0, "{top:?} {bottom:?}");
}

#[test]
fn the_same_mesh_in_another_order_gives_the_same_bits() {
    let (samples, triangles) = mesh(17, 21, 2.0, 12);
    let options = FitOptions {
        sigma: 2.0,
        ..FitOptions::default()
    };
    let a = fit_mesh(&samples, &triangles, &options).expect("fits");
    // Vertices reversed (triangles renumbered), triangles reversed and each
    // turned to start at another corner.
    let n = samples.len();
    let reversed: Vec<Sample> = samples.iter().rev().copied().collect();
    let renumbered: Vec<[usize; 3]> = triangles
        .iter()
        .rev()
        .map(|t| [n - 1 - t[1], n - 1 - t[2], n - 1 - t[0]])
        .collect();
    let b = fit_mesh(&reversed, &renumbered, &options).expect("fits");
    assert_eq!(a.parameters, Parameters::Mesh);
    assert_eq!(a.surface, b.surface);
}

#[test]
fn a_mesh_that_is_no_disk_falls_back_without_a_panic() {
    // The hook's triangles, each listed twice (every edge then has four):
    // no disk to lay flat, so the projections are tried as for picks.
    let (samples, triangles) = mesh(13, 15, 2.0, 13);
    let doubled: Vec<[usize; 3]> = triangles.iter().chain(&triangles).copied().collect();
    let options = FitOptions {
        sigma: 2.0,
        ..FitOptions::default()
    };
    let f = fit_mesh(&samples, &doubled, &options).expect("fits");
    assert_ne!(f.parameters, Parameters::Mesh);
    // A triangle naming no vertex is no mesh either.
    let bad = vec![[0, 1, samples.len() + 5]];
    let g = fit_mesh(&samples, &bad, &options).expect("fits");
    assert_ne!(g.parameters, Parameters::Mesh);
}
