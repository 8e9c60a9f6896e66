//! Zero allocations in the emitted code: a counting global allocator around a loop that calls
//! every emitted function of every shipped robot (full and reduced models, contacts, impact
//! maps, the rigid impact's fixed-size solve, the interlock's inverse) and the sagittal
//! controller's per-tick and per-impact functions, the robot contract (`Walker`) and the
//! computed-torque servo. Only allocations made by the measuring
//! thread while it measures are counted (a thread-local switch), so that the test harness's own
//! threads cannot make the count flaky.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use pdac_generated::gorilla2_sagittal::Robot;
use pdac_runtime::{FullModel, ReducedModel};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether this thread is measuring (const-initialised: reading it does not allocate).
    static MEASURING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if MEASURING.with(Cell::get) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn emitted_code_never_allocates() {
    let robot = Robot::default();
    let phase = robot.phase_main();
    let mut sink = 0.0;
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    MEASURING.with(|m| m.set(true));
    for i in 0..1000 {
        let t = -0.3 + 0.0006 * i as f64;
        let q = [t, 2.0 * t, t];
        let qd = [1.0, -0.5, 0.25];
        let m = robot.mass_matrix(&q);
        let g = robot.gravity(&q);
        let c = robot.coriolis(&q, &qd);
        sink += m[0][0] + g[1] + c[2];
        sink += phase.m(t) + phase.g(t) + phase.d(t) + phase.q(t)[1] + phase.dq_dtheta(t)[0];
        sink += phase.f(t, 3.0).unwrap_or(0.0) + phase.pdac_constant(t, 1.0);
        sink += phase.theta_of(1, 2.0 * t).unwrap_or(0.0);
        let (theta_plus, paper, exact) = phase.impact(t);
        sink += theta_plus + paper + exact;
        sink += robot.contact_swing_foot(&q)[0] + robot.contact_swing_foot_jacobian(&q)[2][1];
        if let Some(r) = robot.rigid_impact(&q, &qd) {
            sink += r.qd_relabelled[0] + r.impulse[2] + r.stance_foot_velocity[2];
        }
        sink += pdac_runtime::cipm::paper_impact_gain(0.01, 0.602, 0.598, 0.15, -0.1);
    }
    // The controller's per-tick and per-impact paths (Eqs. 13-16, 40, 44, 47-49).
    use pdac_runtime::sagittal;
    for i in 0..50 {
        let t = -0.1 + 0.004 * i as f64;
        let joints = [t, 2.0 * t + 0.01, t - 0.005];
        if let Some(v) =
            sagittal::desired_joint_velocities(&phase, 1.75, 0, &joints, t, &[0.0, 10.0, 10.0])
        {
            sink += v[1];
        }
        sink += sagittal::constant_after_impact(&phase, -0.15, 0.965, 1.0 + 0.01 * i as f64)
            .unwrap_or(0.0);
        sink += sagittal::period(&phase, 1.75, -0.15, 0.15).unwrap_or(0.0);
        if let Ok(choice) = sagittal::stabilising_step(
            &phase,
            |th| phase.impact(th).1,
            1.6 + 0.01 * i as f64,
            1.75,
            0.02,
            0.15,
        ) {
            sink += match choice {
                sagittal::StepChoice::Exact(th) => th,
                sagittal::StepChoice::Clamped { theta, .. } => theta,
            };
        }
        sink += sagittal::constant_for_period(&phase, -0.15, 0.15, 0.7).unwrap_or(0.0);
        // The generic stabiliser (θ⁺ from the impact map) and the computed-torque servo.
        if let Ok(choice) = sagittal::stabilising_step_mapped(
            &phase,
            |th| {
                let (tp, h, _) = phase.impact(th);
                (tp, h)
            },
            1.6 + 0.01 * i as f64,
            1.75,
            0.02,
            0.15,
        ) {
            sink += choice.theta();
        }
        let gains = pdac_runtime::servo::ComputedTorqueGains::critically_damped(30.0);
        if let Some(tau) = pdac_runtime::servo::computed_torque(
            &robot,
            &phase,
            0,
            &joints,
            &[1.0, 2.0, 1.0],
            t,
            gains,
        ) {
            sink += tau[1];
        }
        use pdac_runtime::Walker;
        sink += robot.theta_of_q(&joints) + robot.step_length(&joints);
        sink += robot.center_of_mass(&joints)[2] + robot.center_of_mass_jacobian(&joints)[0][1];
        sink += robot.impact(t).exact_gain + robot.parameter("beta").unwrap_or(0.0);
    }
    other_shipped_robots(&mut sink);
    MEASURING.with(|m| m.set(false));
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(sink.is_finite());
    assert_eq!(after - before, 0, "the emitted code allocated");
}

/// Every trait function of a robot's full model and of one reduced phase, across the phase's
/// range, on the interlock and off it.
fn exercise<const N: usize, P: ReducedModel<N>>(
    robot: &impl FullModel<N>,
    phase: &P,
    sink: &mut f64,
) {
    let (lo, hi) = phase.range();
    for i in 0..500 {
        let t = lo + (hi - lo) * i as f64 / 499.0;
        let mut q = phase.q(t);
        let qd = phase.dq_dtheta(t);
        q[0] += 0.01;
        let m = robot.mass_matrix(&q);
        let g = robot.gravity(&q);
        let c = robot.coriolis(&q, &qd);
        *sink += m[0][0] + m[N - 1][0] + g[N - 1] + c[0];
        let (m, g, c) = robot.dynamics(&q, &qd);
        *sink += m[0][N - 1] + g[0] + c[N - 1];
        *sink += phase.m(t) + phase.g(t) + phase.d(t) + phase.q(t)[N - 1];
        *sink += phase.dq_dtheta(t)[N - 1];
        *sink += phase.f(t, 3.0).unwrap_or(0.0) + phase.pdac_constant(t, 1.0);
    }
}

/// The robots shipped after the reference robot's sagittal model.
fn other_shipped_robots(sink: &mut f64) {
    use pdac_generated::{compass, gorilla2_lateral, rabbit};
    let lateral = gorilla2_lateral::Robot::default();
    exercise(&lateral, &lateral.phase_a(), sink);
    exercise(&lateral, &lateral.phase_b(), sink);
    let compass = compass::Robot::default();
    exercise(&compass, &compass.phase_main(), sink);
    exercise(&compass, &compass.phase_main().precompute(), sink);
    exercise(&lateral, &lateral.phase_a().precompute(), sink);
    let sagittal = pdac_generated::gorilla2_sagittal::Robot::default();
    exercise(&sagittal, &sagittal.phase_main().precompute(), sink);
    let rabbit = rabbit::Robot::default();
    exercise(&rabbit, &rabbit.phase_main(), sink);
}

/// The lateral controller's per-contact path: Δl (Eq. 68), and the foot-width opening of the
/// coupling (Eqs. 75-77) with the quadratures and root finds beneath it.
#[test]
fn lateral_controller_and_coupling_never_allocate() {
    use pdac_generated::gorilla2_lateral::{Params, PhaseA, PhaseB};
    use pdac_runtime::coupling::{CouplingOptions, PreContact, foot_width_adjustment};
    use pdac_runtime::lateral::{Contact, Gain, Options, Step, solve_dl};
    let make = |s: &Step| {
        let params = Params {
            phi0: s.phi0,
            phi1: s.phi1,
            phi2: s.phi2,
            phi3: s.phi3,
            dl: s.dl,
            ..Params::default()
        };
        (PhaseA { params }, PhaseB { params })
    };
    let lateral = Options {
        gain: Gain::Paper,
        contact: Contact::FootWidth {
            l0: 0.6,
            width: 0.16,
        },
        dl_scale: 0.15,
        dl_step: 1e-6,
    };
    let o = CouplingOptions {
        lateral,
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
    let mut sink = 0.0;
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    MEASURING.with(|m| m.set(true));
    for i in 0..5 {
        let t_s = 0.6 + 0.04 * i as f64;
        for exact in [true, false] {
            if let Ok(a) = foot_width_adjustment(&make, &pre, t_s, &o, exact) {
                sink += a.eps + a.period;
            }
        }
        let s = Step {
            phi0: 0.05 + 0.005 * i as f64,
            phi1: 0.1,
            phi2: -0.1,
            phi3: -0.0641812,
            dl: 0.0,
        };
        if let Ok(s) = solve_dl(&make, &s, &lateral) {
            sink += s.dl;
        }
    }
    MEASURING.with(|m| m.set(false));
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(sink.is_finite() && sink != 0.0);
    assert_eq!(after - before, 0, "the lateral controller allocated");
}

/// The runtime's controller state machine: per contact (`on_contact`: the stabiliser, the max
/// energy-gain step when short) and per tick (`servo`, both laws), on the emitted reference
/// robot, allocate nothing.
#[test]
fn controller_state_machine_never_allocates() {
    use pdac_runtime::Walker;
    use pdac_runtime::controller::{
        ControllerOptions, GaitCommand, ImpactGain, SagittalController, ServoLaw,
    };
    use pdac_runtime::servo::ComputedTorqueGains;
    let robot = Robot::default();
    let cmd = GaitCommand::level(&robot, 0.7, 0.15, 5, 1.7513).unwrap();
    let laws = [
        ServoLaw::Velocity {
            kv: 600.0,
            connection: 30.0,
        },
        ServoLaw::ComputedTorque(ComputedTorqueGains::critically_damped(30.0)),
    ];
    let mut sink = 0.0;
    for (k, servo) in laws.into_iter().enumerate() {
        let opts = ControllerOptions {
            servo,
            gain: [ImpactGain::Paper, ImpactGain::Rigid][k],
            ..ControllerOptions::default()
        };
        let mut ctl = SagittalController::new(robot, cmd, opts).unwrap();
        let phase = robot.phase();
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        MEASURING.with(|m| m.set(true));
        for i in 0..12 {
            // From near rest (clamped, the max-gain step) to the designed constant.
            let c = 0.2 + 0.15 * i as f64;
            if let Some(plan) = ctl.on_contact(c) {
                sink += plan.theta_minus + plan.c_target;
            }
            for j in 0..50 {
                let t = -0.15 + 0.006 * j as f64;
                let q = phase.q(t);
                let qd = phase.dq_dtheta(t).map(|v| v * 1.2);
                if let Some(tau) = ctl.servo(&q, &qd) {
                    sink += tau[1] + tau[2];
                }
                sink += ctl.measured_constant(&q, &qd);
            }
        }
        MEASURING.with(|m| m.set(false));
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(after - before, 0, "the controller allocated ({servo:?})");
    }
    assert!(sink.is_finite());
}
