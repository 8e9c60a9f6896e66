//! The emitted code of the reference robot against a baseline measured in the same run: the
//! same derived expressions evaluated by the compiler's tape interpreter (`sym::Tape`), which
//! is what `pdac eval` does, in the same run. Reported as ratios in docs/BENCHMARKS.md. (An
//! older emission is compared by checking out its commit and running this bench there, with
//! criterion's `--save-baseline` / `--baseline`, not from a frozen copy in the tree.)

use criterion::{Criterion, criterion_group, criterion_main};
use pdac_codegen::compile::compile_file;
use pdac_codegen::sym::{Tape, default_values};
use pdac_generated::gorilla2_sagittal::{PhaseMain, Robot};
use pdac_runtime::{FullModel, ReducedModel};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/gorilla2/sagittal.toml"
    );
    let compiled = compile_file(std::path::Path::new(spec)).expect("reference robot compiles");
    let d = &compiled.dynamics;
    let robot = Robot::default();
    let phase = PhaseMain::default();
    let (q, qd) = ([0.12, 0.24, 0.12], [1.1, 2.2, 1.1]);

    let mut g = c.benchmark_group("full model (3 joints)");
    g.bench_function("emitted M+G+C", |b| {
        b.iter(|| {
            let q = black_box(&q);
            (
                robot.mass_matrix(q),
                robot.gravity(q),
                robot.coriolis(q, black_box(&qd)),
            )
        })
    });
    g.bench_function("emitted dynamics() (M, G, C in one call)", |b| {
        b.iter(|| robot.dynamics(black_box(&q), black_box(&qd)))
    });
    let pre_robot = robot.precompute();
    g.bench_function("precomputed dynamics() (Robot::precompute)", |b| {
        b.iter(|| black_box(&pre_robot).dynamics(black_box(&q), black_box(&qd)))
    });
    g.bench_function("Robot::precompute()", |b| {
        b.iter(|| black_box(&robot).precompute())
    });
    let tape = Tape::new(compiled.arena(), &d.outputs());
    let mut values = default_values(compiled.arena());
    g.bench_function("interpreted M+G+C (baseline)", |b| {
        b.iter(|| {
            for (s, x) in d.q.iter().zip(black_box(&q)) {
                values[s.index()] = Some(*x);
            }
            for (s, x) in d.qd.iter().zip(black_box(&qd)) {
                values[s.index()] = Some(*x);
            }
            tape.eval(&values)
        })
    });
    g.bench_function("emitted rigid_impact", |b| {
        b.iter(|| robot.rigid_impact(black_box(&q), black_box(&qd)))
    });
    g.finish();

    let mut g = c.benchmark_group("reduced model");
    let r = &compiled.phases[0];
    let mut outs = vec![r.reduced.m];
    outs.extend(r.d_normalized);
    let rtape = Tape::new(compiled.arena(), &outs);
    let mut rvalues = default_values(compiled.arena());
    g.bench_function("emitted f(theta, c)", |b| {
        b.iter(|| phase.f(black_box(0.1), black_box(1.75)))
    });
    g.bench_function("interpreted m, d (baseline)", |b| {
        b.iter(|| {
            rvalues[compiled.theta.index()] = Some(black_box(0.1));
            rtape.eval(&rvalues)
        })
    });
    g.bench_function("emitted d(theta)", |b| b.iter(|| phase.d(black_box(0.1))));
    let pre = phase.precompute();
    g.bench_function("precomputed f(theta, c)", |b| {
        b.iter(|| black_box(&pre).f(black_box(0.1), black_box(1.75)))
    });
    g.bench_function("precomputed d(theta)", |b| {
        b.iter(|| black_box(&pre).d(black_box(0.1)))
    });
    g.bench_function("precompute()", |b| {
        b.iter(|| black_box(&phase).precompute())
    });
    g.bench_function("emitted impact(theta)", |b| {
        b.iter(|| phase.impact(black_box(0.15)))
    });
    g.bench_function("controller: stabilising step", |b| {
        b.iter(|| {
            pdac_runtime::sagittal::stabilising_step(
                &phase,
                |t| phase.impact(t).1,
                black_box(1.8),
                1.7513,
                0.02,
                0.15,
            )
        })
    });
    g.bench_function("controller: period (Eq. 49)", |b| {
        b.iter(|| pdac_runtime::sagittal::period(&phase, black_box(1.75), -0.15, 0.15))
    });
    g.bench_function("controller: stabilising step, precomputed model", |b| {
        b.iter(|| {
            pdac_runtime::sagittal::stabilising_step(
                &pre,
                |t| phase.impact(t).1,
                black_box(1.8),
                1.7513,
                0.02,
                0.15,
            )
        })
    });
    g.bench_function("controller: period (Eq. 49), precomputed model", |b| {
        b.iter(|| pdac_runtime::sagittal::period(&pre, black_box(1.75), -0.15, 0.15))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
