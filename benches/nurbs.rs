//! Grid evaluation throughput: a bicubic 8 x 8 rational net sampled at
//! 160 x 80 (the default fault resolution), positions alone and with unit
//! normals, on a one-thread pool and on the default pool (and with the
//! portable kernel alone, without the run-time AVX2 choice). Pointwise first
//! derivatives (the foot-point searches' call) at 1,024 scattered
//! parameters, on that net and on a degree 2 x 5 one (the general path).

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use faultline::geometry::nurbs::Surface;

const NU: usize = 160;
const NV: usize = 80;

/// A wavy 8 x 8 net ~400 units across with weights between 0.5 and 2.
fn surface() -> Surface {
    wavy(3, 3)
}

fn wavy(p: usize, q: usize) -> Surface {
    let n = 8;
    let mut pts = Vec::new();
    let mut w = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (50.0 * i as f64, 40.0 * j as f64);
            pts.push([x, y, 200.0 + 30.0 * (x / 90.0).sin() * (y / 70.0).cos()]);
            w.push(1.25 + 0.75 * ((i * 7 + j * 3) as f64).sin());
        }
    }
    Surface::clamped_uniform(p, q, n, n, pts, w).expect("valid bench surface")
}

/// 1,024 parameters scattered over the unit square (a fixed LCG).
fn scattered() -> Vec<(f64, f64)> {
    let mut x: u64 = 0x2545_F491_4F6C_DD1D;
    let mut next = || {
        x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..1024).map(|_| (next(), next())).collect()
}

fn bench_first_derivatives(c: &mut Criterion) {
    let params = scattered();
    let mut g = c.benchmark_group("nurbs_first_derivatives");
    g.throughput(Throughput::Elements(params.len() as u64));
    for (name, s) in [("bicubic", wavy(3, 3)), ("degree_2x5", wavy(2, 5))] {
        g.bench_function(name, |b| {
            b.iter(|| {
                for &(u, v) in &params {
                    black_box(s.first_derivatives(black_box(u), v));
                }
            })
        });
    }
    g.finish();
}

fn bench_grid(c: &mut Criterion) {
    let s = surface();
    let single = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let mut g = c.benchmark_group("nurbs_grid_bicubic_8x8_160x80");
    g.throughput(Throughput::Elements((NU * NV) as u64));
    for (name, normals) in [("positions", false), ("normals", true)] {
        g.bench_function(format!("{name}/1thread"), |b| {
            single.install(|| b.iter(|| black_box(s.grid(black_box(NU), NV, normals))))
        });
        g.bench_function(format!("{name}/default_pool"), |b| {
            b.iter(|| black_box(s.grid(black_box(NU), NV, normals)))
        });
        g.bench_function(format!("{name}/1thread_portable"), |b| {
            single.install(|| b.iter(|| black_box(s.grid_portable(black_box(NU), NV, normals))))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_grid, bench_first_derivatives);
criterion_main!(benches);
