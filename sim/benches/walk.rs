//! A 25-step walk of the reference robot with the paper's command on each plant, and the
//! controller's per-impact update (stabilising step, Eqs. 47-48) alone, in one run. The
//! reduced walk is the baseline of the full one (docs/BENCHMARKS.md gives the ratio).

use criterion::{Criterion, criterion_group, criterion_main};
use pdac_sim::robot::{Gorilla2, SagittalRobot};
use pdac_sim::walk::{Command, PlantKind, WalkOptions, walk};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Gorilla2::default();
    let cmd = Command::default();
    let opts = WalkOptions::default();
    let mut g = c.benchmark_group("25-step walk");
    g.sample_size(10);
    g.bench_function("reduced plant", |b| {
        b.iter(|| walk(black_box(&robot), PlantKind::Reduced, &cmd, &opts))
    });
    g.bench_function("full plant", |b| {
        b.iter(|| walk(black_box(&robot), PlantKind::Full, &cmd, &opts))
    });
    g.finish();
    let phase = robot.phase();
    c.bench_function("per-impact update (stabilising step)", |b| {
        b.iter(|| {
            pdac_runtime::sagittal::stabilising_step(
                &phase,
                |t| robot.impact(t).1,
                black_box(1.8),
                1.7513,
                0.005,
                0.15,
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
