//! Generated fault networks of any size, for benchmarks and scale tests.
//!
//! A network of constant density: `n` steep, gently curved faults about 120 m
//! long with random strikes in a square whose area grows with `n`, so that each
//! fault meets a handful of neighbours whatever the size. Each fault relates to
//! its near older neighbours (lower index) by `cuts`, `abuts` or `after`, so the
//! precedence graph is acyclic by construction. Deterministic for a given seed.
//!
//! [`dense_network`] packs the same faults four times as close (each crosses
//! a dozen neighbours) and relates each to two or three of its nearest older
//! ones: about 2.5 relations per fault whose faults really meet, the case
//! where the consistency checks and the interactions do the most work.
#![allow(dead_code)]

use std::fmt::Write;

/// SplitMix64: small, fast and good enough to scatter faults.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A number below `n` (0 for `n == 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// Options of a generated network.
pub struct NetworkSpec {
    pub faults: usize,
    pub resolution: (u32, u32),
    pub seed: u64,
    /// Add relations between neighbours (else the faults are independent).
    pub relations: bool,
}

/// Plan-view spacing per fault: each fault owns about SPACING^2 of map area.
const SPACING: f64 = 60.0;
const DEPTH: f64 = 200.0;
const HALF_LENGTH: f64 = 60.0;

/// How a network is laid out: map area per fault and how many older
/// neighbours each fault relates to.
#[derive(Clone, Copy)]
struct Layout {
    spacing: f64,
    /// Relations of a fault: `fewest` plus one more on a coin toss.
    fewest: usize,
    coin: bool,
}

const SPARSE: Layout = Layout {
    spacing: SPACING,
    fewest: 3,
    coin: false,
};

const DENSE: Layout = Layout {
    spacing: SPACING / 2.0,
    fewest: 2,
    coin: true,
};

/// The `.fault` text of a generated network.
pub fn network(spec: &NetworkSpec) -> String {
    network_of(spec, SPARSE)
}

/// The `.fault` text of a dense network (see the module docs): faults 30 m
/// apart instead of 60 m, 2.5 relations per fault on average.
pub fn dense_network(spec: &NetworkSpec) -> String {
    network_of(spec, DENSE)
}

fn network_of(spec: &NetworkSpec, layout: Layout) -> String {
    let mut rng = Rng::new(spec.seed);
    let side = layout.spacing * (spec.faults as f64).sqrt().max(1.0);
    let mut s = String::new();
    let (ru, rv) = spec.resolution;
    let _ = writeln!(
        s,
        "model \"generated {n}\" {{\n    bounds (0, 0, 0) to ({side:.0}, {side:.0}, {DEPTH});\n    resolution {ru} x {rv};\n}}\n",
        n = spec.faults,
        side = side.ceil() + 1.0,
    );
    let mut centres = Vec::with_capacity(spec.faults);
    for i in 0..spec.faults {
        let c = [rng.range(0.0, side), rng.range(0.0, side)];
        centres.push(c);
        fault(&mut s, &mut rng, i, c);
    }
    if spec.relations {
        relations(&mut s, &mut rng, &centres, layout);
    }
    s
}

/// Profiles across a generated network, to follow [`network`]'s text: plans
/// at 60 m and 135 m, which cut every fault (each spans the full depth), and
/// a vertical section west to east through the middle of the map, which
/// cuts the faults whose traces reach its line (about 1.3 sqrt(n) of n).
pub fn profiles(spec: &NetworkSpec) -> String {
    profiles_of(spec, SPARSE)
}

/// [`profiles`] across a [`dense_network`].
pub fn dense_profiles(spec: &NetworkSpec) -> String {
    profiles_of(spec, DENSE)
}

fn profiles_of(spec: &NetworkSpec, layout: Layout) -> String {
    let side = layout.spacing * (spec.faults as f64).sqrt().max(1.0);
    let end = side.ceil() + 1.0;
    let mid = (end / 2.0).round();
    format!(
        "profile EL60 {{ elevation 60; }}\nprofile EL135 {{ elevation 135; }}\nprofile WE {{ section (0, {mid:.0}) to ({end:.0}, {mid:.0}); }}\n"
    )
}

fn name(i: usize) -> String {
    format!("g{i:05}")
}

fn fault(s: &mut String, rng: &mut Rng, i: usize, c: [f64; 2]) {
    let strike = rng.range(0.0, std::f64::consts::PI);
    let dip = rng.range(60f64.to_radians(), 88f64.to_radians());
    let (sx, sy) = (strike.sin(), strike.cos());
    let (dx, dy) = (strike.cos(), -strike.sin());
    let bend = rng.range(-4.0, 4.0);
    let _ = writeln!(
        s,
        "fault {} {{\n    thickness {:.2};",
        name(i),
        rng.range(0.2, 2.0)
    );
    let _ = writeln!(
        s,
        "    slip (0, 0, {:.2});\n    through {{",
        -rng.range(0.1, 3.0)
    );
    for zi in 0..4 {
        let z = -10.0 + (DEPTH + 20.0) * zi as f64 / 3.0;
        let off = (DEPTH / 2.0 - z) / dip.tan();
        s.push_str("       ");
        for si in 0..4 {
            let t = -1.0 + 2.0 * si as f64 / 3.0;
            let b = bend * (1.0 - t * t);
            let x = c[0] + t * HALF_LENGTH * sx - (off - b) * dx;
            let y = c[1] + t * HALF_LENGTH * sy - (off - b) * dy;
            let _ = write!(s, " ({x:.2}, {y:.2}, {z:.2})");
        }
        s.push_str(";\n");
    }
    s.push_str("    }\n}\n\n");
}

/// Relations from each fault to up to three older neighbours within reach
/// (the youngest first; in a dense layout two or three, the nearest first),
/// found through a bucket grid so generation stays linear.
fn relations(s: &mut String, rng: &mut Rng, centres: &[[f64; 2]], layout: Layout) {
    let cell = 2.0 * HALF_LENGTH;
    let mut buckets: std::collections::BTreeMap<(i64, i64), Vec<usize>> = Default::default();
    for (i, c) in centres.iter().enumerate() {
        let key = ((c[0] / cell) as i64, (c[1] / cell) as i64);
        let mut near = Vec::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(list) = buckets.get(&(key.0 + dx, key.1 + dy)) {
                    near.extend(
                        list.iter()
                            .copied()
                            .filter(|&j| dist(centres[j], *c) < cell),
                    );
                }
            }
        }
        near.sort_unstable();
        near.reverse();
        let mut take = layout.fewest;
        if layout.coin {
            // Nearest first (a dense fault meets its nearest), ties youngest first.
            near.sort_by(|&a, &b| dist(centres[a], *c).total_cmp(&dist(centres[b], *c)));
            take += (rng.next_u64() % 2) as usize;
        }
        for &j in near.iter().take(take) {
            let verb = match rng.next_u64() % 3 {
                0 => "cuts",
                1 => "abuts",
                _ => "after",
            };
            let _ = writeln!(s, "{} {verb} {};", name(i), name(j));
        }
        buckets.entry(key).or_default().push(i);
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}
