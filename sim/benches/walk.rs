//! A 25-step walk of the reference robot with the paper's command on each plant, sagittal and
//! 3-D, and the controllers' per-impact updates alone, in one run: the sagittal update as the
//! walks run it at each impact (`SagittalController::choose_step`: the stabilising step of
//! Eqs. 47-48 on the precomputed reduced model), its pieces, the sagittal period of Eq. (49)
//! the 3-D walk predicts at each contact, and the lateral foot-width opening (Eqs. 75-77).
//!
//! The in-run baselines (docs/BENCHMARKS.md gives the ratios): the reduced sagittal walk for the
//! other walks, and each update on the plain emitted models (`Walker::phase`,
//! `lateral_models`) for the same update on the precomputed ones the walks run
//! (`Walker::planner`, `lateral_planners`), on the same inputs. Numbers against an earlier
//! commit come from criterion baselines, not from copies of old code:
//! `bench/walk-before-after.sh REV` saves REV's run as the baseline `before` in a git worktree
//! and compares this tree's with it. The benches named "per-impact update (stabilising step)"
//! and "per-contact lateral update (opening, …)" keep their names from 58017d2 (the update as
//! the walks run it, whatever model that is at a commit), so that such a comparison reaches
//! back to the controller before the per-impact speed-up.

use criterion::{Criterion, criterion_group, criterion_main};
use pdac_generated::gorilla2_sagittal::Robot as Gorilla2;
use pdac_sim::robot::{Walker, step_angle};
use pdac_sim::walk::{Command, PlantKind, WalkOptions, controller, design, walk};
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
    let lateral = pdac_generated::gorilla2_lateral::Robot::default();
    g.bench_function("3-D, reduced plants", |b| {
        b.iter(|| {
            walk3d(
                black_box(&robot),
                &lateral,
                PlantKind::Reduced,
                &cmd,
                &opts3,
                |_| {},
            )
        })
    });
    g.bench_function("3-D, full plants", |b| {
        b.iter(|| {
            walk3d(
                black_box(&robot),
                &lateral,
                PlantKind::Full,
                &cmd,
                &opts3,
                |_| {},
            )
        })
    });
    g.finish();
    sagittal_update(c, &robot, &cmd, &opts);
    lateral_update(c);
}

/// The sagittal per-impact update at the impact that begins step 10 of the full-plant walk
/// (its measured constant, the nominal step, C^d), on the precomputed model and on the plain
/// one (the baseline), and the period of that step (Eq. 49).
fn sagittal_update(c: &mut Criterion, robot: &Gorilla2, cmd: &Command, opts: &WalkOptions) {
    let w = walk(robot, PlantKind::Full, cmd, opts).expect("the reference walk");
    let (robot, d) = design(robot, cmd, false).expect("the design");
    let ctl = controller(&robot, cmd, &d, opts).expect("a controller");
    let i = 10;
    let c_actual = w.steps[i - 2].c_after;
    let c_desired = ctl.target_of(i + 1);
    let nominal = step_angle(&robot, cmd.step_length).expect("a step angle");
    let (plain, planner) = (robot.phase(), robot.planner());
    let gain = |t: f64| opts.gain.gain(&robot, t);
    let theta = ctl.choose_step(i, c_actual).expect("a step").1;

    // The name and inputs of 58017d2's bench (nominal 0.15 rad, C = 1.8), on the model the
    // walks run: a baseline saved at that commit compares with it.
    c.bench_function("per-impact update (stabilising step)", |b| {
        b.iter(|| {
            pdac_runtime::sagittal::stabilising_step(
                &planner,
                |t| robot.impact(t).paper_gain,
                black_box(1.8),
                1.7513,
                0.005,
                0.15,
            )
        })
    });
    let mut g = c.benchmark_group("per-impact update");
    g.bench_function("choose_step (what the walk runs at each impact)", |b| {
        b.iter(|| ctl.choose_step(i, black_box(c_actual)))
    });
    g.bench_function("stabilising step, precomputed model", |b| {
        b.iter(|| {
            pdac_runtime::sagittal::stabilising_step(
                &planner,
                gain,
                black_box(c_actual),
                c_desired,
                opts.theta_min,
                nominal,
            )
        })
    });
    g.bench_function("stabilising step, plain model", |b| {
        b.iter(|| {
            pdac_runtime::sagittal::stabilising_step(
                &plain,
                gain,
                black_box(c_actual),
                c_desired,
                opts.theta_min,
                nominal,
            )
        })
    });
    // What the 3-D walk predicts at that contact: the step from θ⁺ ≈ −θ to θ with C.
    let c_next = c_actual;
    g.bench_function("period (Eq. 49), precomputed model", |b| {
        b.iter(|| pdac_runtime::sagittal::period(&planner, black_box(c_next), -theta, theta))
    });
    g.bench_function("period (Eq. 49), plain model", |b| {
        b.iter(|| pdac_runtime::sagittal::period(&plain, black_box(c_next), -theta, theta))
    });
    g.finish();
}

/// The lateral controller's per-contact update: the opening ε (Eq. 77, exact and linear) at the
/// periodic gait's contact for a changed sagittal period, on the precomputed models the 3-D
/// walk uses (under 58017d2's names) and on the plain models (the baseline).
fn lateral_update(c: &mut Criterion) {
    use pdac_generated::gorilla2_lateral::Robot as Lateral;
    use pdac_runtime::coupling::{CouplingOptions, PreContact, foot_width_adjustment};
    use pdac_runtime::lateral::{Contact, Gain, Options, Step};
    use pdac_sim::plant::lateral::{lateral_models, lateral_planners};
    let params = Lateral::default();
    let make = |s: &Step| lateral_planners(&params, s);
    let make_plain = |s: &Step| lateral_models(&params, s);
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
    let mut g = c.benchmark_group("per-contact lateral update");
    for (name, exact) in [("exact", true), ("linear", false)] {
        g.bench_function(format!("opening, {name}, plain models"), |b| {
            b.iter(|| foot_width_adjustment(&make_plain, black_box(&pre), 0.72, &o, exact))
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
