//! Profile drawings of generated networks whose faults all cross the plan:
//! 100, 1,000 and 10,000 faults at 40 x 30 without relations, built once,
//! then the plan at 135 m (which cuts every fault) cut and drawn as SVG in
//! memory, and the vertical section through the middle. Label placement and
//! the legend used to grow with the cube of the faults in a section; with
//! the spatial index the drawing should grow about as n log n.
//! `profile_svg/EL135/1000` is the case that caught it (1,000 faults across
//! one plan: 176 s of drawing before the index). At 10,000 the lines are
//! dense on the fixed width of paper (about 20 a 3 mm cell of the line grid);
//! smaller cells were tried and were no faster (README, Speed).

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};

#[path = "support/generate.rs"]
mod generate;

fn bench_sections(c: &mut Criterion) {
    let mut g = c.benchmark_group("profile_svg");
    g.sample_size(10);
    for faults in [100, 1_000, 10_000] {
        let spec = generate::NetworkSpec {
            faults,
            resolution: (40, 30),
            seed: 11,
            relations: false,
        };
        let src = generate::network(&spec) + &generate::profiles(&spec);
        let (checked, _) = faultline::check(&src);
        let checked = checked.expect("model checks");
        let built =
            faultline::construct::construct(&checked, &Default::default()).expect("model builds");
        for profile in built.profiles.iter().filter(|p| p.name != "EL60") {
            let id = format!("{}/{faults}", profile.name);
            g.bench_with_input(BenchmarkId::from_parameter(id), profile, |b, p| {
                b.iter(|| {
                    black_box(
                        faultline::emit::svg::profile_svg(&built.network, p, &Default::default())
                            .len(),
                    )
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_sections);
criterion_main!(benches);
