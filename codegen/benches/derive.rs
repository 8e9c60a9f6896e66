//! Derivation time of the full dynamics (M, G, C(q, q̇)q̇) for generated serial chains of 3, 6,
//! 12 and 24 joints, folded and with named parameters. Each group also times the URDF front end
//! on the same text, the baseline for the ratios in docs/BENCHMARKS.md. Before timing, it prints
//! each chain's expression size: operations of the shared DAG (after CSE) and DAG nodes.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use pdac_codegen::dynamics::{Dynamics, Options, ParamMode};
use pdac_codegen::sym::{dag_nodes, dag_ops};
use pdac_codegen::testing::synthetic::serial_chain;

const SIZES: [usize; 4] = [3, 6, 12, 24];

fn sizes() {
    eprintln!(
        "{:>3} {:>10} {:>10} {:>10} {:>10} {:>8}",
        "n", "mode", "ops(CSE)", "add", "mul", "nodes"
    );
    for n in SIZES {
        let robot = pdac_codegen::parse_urdf(&serial_chain(n, 1)).expect("valid chain");
        for (label, params) in [
            ("numeric", ParamMode::Numeric),
            ("symbolic", ParamMode::Symbolic),
        ] {
            let mut arena = pdac_codegen::sym::Arena::new();
            let d = Dynamics::derive(
                &mut arena,
                &robot,
                &Options {
                    params,
                    ..Options::default()
                },
            );
            let out = d.outputs();
            let ops = dag_ops(&arena, &out);
            eprintln!(
                "{n:>3} {label:>10} {:>10} {:>10} {:>10} {:>8}",
                ops.total(),
                ops.add,
                ops.mul,
                dag_nodes(&arena, &out)
            );
        }
    }
}

fn bench(c: &mut Criterion) {
    sizes();
    let mut g = c.benchmark_group("derive");
    for n in SIZES {
        let text = serial_chain(n, 1);
        let robot = pdac_codegen::parse_urdf(&text).expect("valid chain");
        g.bench_with_input(BenchmarkId::new("parse_urdf", n), &text, |b, t| {
            b.iter(|| pdac_codegen::parse_urdf(std::hint::black_box(t)))
        });
        for (label, params) in [
            ("numeric", ParamMode::Numeric),
            ("symbolic", ParamMode::Symbolic),
        ] {
            let opts = Options {
                params,
                ..Options::default()
            };
            g.bench_with_input(BenchmarkId::new(label, n), &robot, |b, r| {
                b.iter(|| {
                    let mut arena = pdac_codegen::sym::Arena::new();
                    Dynamics::derive(&mut arena, std::hint::black_box(r), &opts)
                })
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
