//! A 25-step walk of the reference robot with the paper's command on each plant, sagittal and
//! 3-D, and the controllers' per-impact updates alone (the sagittal stabilising step, Eqs.
//! 47-48; the lateral foot-width opening, Eqs. 75-77), in one run. The reduced sagittal walk
//! is the baseline of the others (docs/BENCHMARKS.md gives the ratios).

use criterion::{Criterion, criterion_group, criterion_main};
use pdac_sim::robot::{Gorilla2, SagittalRobot};
use pdac_sim::walk::{Command, PlantKind, WalkOptions, walk};
use pdac_sim::walk3d::{Walk3dOptions, walk3d};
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
    let opts3 = Walk3dOptions::default();
    g.bench_function("3-D, reduced plants", |b| {
        b.iter(|| walk3d(black_box(&robot), PlantKind::Reduced, &cmd, &opts3, |_| {}))
    });
    g.bench_function("3-D, full plants", |b| {
        b.iter(|| walk3d(black_box(&robot), PlantKind::Full, &cmd, &opts3, |_| {}))
    });
    g.finish();
    lateral_update(c);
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

/// The lateral controller's per-contact update: the opening ε (Eq. 77, exact and linear) at the
/// periodic gait's contact for a changed sagittal period.
fn lateral_update(c: &mut Criterion) {
    use pdac_generated::gorilla2_lateral::Params;
    use pdac_runtime::coupling::{CouplingOptions, PreContact, foot_width_adjustment};
    use pdac_runtime::lateral::{Contact, Gain, Options, Step};
    use pdac_sim::plant::lateral::lateral_models;
    let params = Params::default();
    let make = |s: &Step| lateral_models(&params, s);
    let o = CouplingOptions {
        lateral: Options {
            gain: Gain::Paper,
            contact: Contact::FootWidth {
                l0: 0.6,
                width: 0.16,
            },
            dl_scale: 0.15,
            dl_step: 1e-6,
        },
        l0: 0.6,
        width: 0.16,
        phi0_d: 0.0641812,
        exact_dl: true,
        eps_max: 0.2,
    };
    let pre = PreContact {
        phi1: 0.1355466,
        phi1_dot: 0.4648847,
        l_a: 0.6001465,
        a1: 0.0020532,
    };
    for (name, exact) in [("exact", true), ("linear", false)] {
        c.bench_function(
            &format!("per-contact lateral update (opening, {name})"),
            |b| b.iter(|| foot_width_adjustment(&make, black_box(&pre), 0.72, &o, exact)),
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
