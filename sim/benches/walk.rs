//! A 25-step walk of the reference robot with the paper's command on each plant, sagittal and
//! 3-D, and the controllers' per-impact updates alone, in one run: the sagittal update as the
//! walks run it at each impact (`SagittalController::choose_step`: the stabilising step of Eqs. 47-48 on the
//! precomputed reduced model), its pieces, the sagittal period of Eq. (49) the 3-D walk
//! predicts at each contact, and the lateral foot-width opening (Eqs. 75-77). Each update is
//! measured beside the controller as it was before (`before/`, commit 58017d2: the plain
//! reduced models, the grid-walk step search, D + C always as an integral of M·G) on the same
//! inputs, the in-run baseline of the ratios in docs/BENCHMARKS.md. The reduced sagittal walk
//! is the baseline of the other walks.

#[path = "before/mod.rs"]
mod before;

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
/// (its measured constant, the nominal step, C^d), and the period of that step (Eq. 49).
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
    g.bench_function("before: stabilising step, plain model (baseline)", |b| {
        b.iter(|| {
            before::sagittal::stabilising_step(
                &plain,
                gain,
                black_box(c_actual),
                c_desired,
                opts.theta_min,
                nominal,
            )
        })
    });
    // The old bench's inputs (nominal 0.15 rad, C = 1.8), for continuity with earlier runs.
    g.bench_function("stabilising step, precomputed model, C = 1.8", |b| {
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
    g.bench_function(
        "before: stabilising step, plain model, C = 1.8 (baseline)",
        |b| {
            b.iter(|| {
                before::sagittal::stabilising_step(
                    &plain,
                    |t| robot.impact(t).paper_gain,
                    black_box(1.8),
                    1.7513,
                    0.005,
                    0.15,
                )
            })
        },
    );
    // What the 3-D walk predicts at that contact: the step from θ⁺ ≈ −θ to θ with C.
    let c_next = c_actual;
    g.bench_function("period (Eq. 49), precomputed model", |b| {
        b.iter(|| pdac_runtime::sagittal::period(&planner, black_box(c_next), -theta, theta))
    });
    g.bench_function("period (Eq. 49), plain model", |b| {
        b.iter(|| pdac_runtime::sagittal::period(&plain, black_box(c_next), -theta, theta))
    });
    g.bench_function("before: period (Eq. 49), plain model (baseline)", |b| {
        b.iter(|| before::sagittal::period(&plain, black_box(c_next), -theta, theta))
    });
    g.finish();
}

/// The lateral controller's per-contact update: the opening ε (Eq. 77, exact and linear) at the
/// periodic gait's contact for a changed sagittal period, on the precomputed models the 3-D
/// walk uses, and as before (the plain models, the old module).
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
    let (old_o, old_pre) = before_options(&o, &pre);
    let make_old = |s: &before::lateral::Step| {
        lateral_models(
            &params,
            &Step {
                phi0: s.phi0,
                phi1: s.phi1,
                phi2: s.phi2,
                phi3: s.phi3,
                dl: s.dl,
            },
        )
    };
    let mut g = c.benchmark_group("per-contact lateral update");
    for (name, exact) in [("exact", true), ("linear", false)] {
        g.bench_function(format!("opening, {name}, precomputed models"), |b| {
            b.iter(|| foot_width_adjustment(&make, black_box(&pre), 0.72, &o, exact))
        });
        g.bench_function(format!("opening, {name}, plain models"), |b| {
            b.iter(|| foot_width_adjustment(&make_plain, black_box(&pre), 0.72, &o, exact))
        });
        g.bench_function(
            format!("before: opening, {name}, plain models (baseline)"),
            |b| {
                b.iter(|| {
                    before::coupling::foot_width_adjustment(
                        &make_old,
                        black_box(&old_pre),
                        0.72,
                        &old_o,
                        exact,
                    )
                })
            },
        );
    }
    g.finish();
}

/// The options and the contact in the old module's types.
fn before_options(
    o: &pdac_runtime::coupling::CouplingOptions,
    pre: &pdac_runtime::coupling::PreContact,
) -> (
    before::coupling::CouplingOptions,
    before::coupling::PreContact,
) {
    use before::lateral as l;
    let pdac_runtime::lateral::Contact::FootWidth { l0, width } = o.lateral.contact else {
        unreachable!("the bench's contact is by foot width")
    };
    (
        before::coupling::CouplingOptions {
            lateral: l::Options {
                gain: l::Gain::Paper,
                contact: l::Contact::FootWidth { l0, width },
                dl_scale: o.lateral.dl_scale,
                dl_step: o.lateral.dl_step,
            },
            l0: o.l0,
            width: o.width,
            phi0_d: o.phi0_d,
            exact_dl: o.exact_dl,
            eps_max: o.eps_max,
        },
        before::coupling::PreContact {
            phi1: pre.phi1,
            phi1_dot: pre.phi1_dot,
            l_a: pre.l_a,
            a1: pre.a1,
        },
    )
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
