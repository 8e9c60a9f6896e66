//! The 3-D walk (paper Secs. 3.2-3.3 and 4.2, Fig. 9): the sagittal walk of [`crate::walk`]
//! and the lateral Collision Inverted Pendulum Model ([`crate::plant::lateral`]) run side by
//! side on one clock, with one foot-contact event per step shared by both.
//!
//! The two planes are the paper's decoupled models: the sagittal 3-link model and the lateral
//! pendulum share time and the contact, nothing else (the real robot's cross-plane inertial
//! coupling is not modelled, as in the paper). The contact is the sagittal one: the swing foot
//! lands when θ reaches the step angle the stabiliser chose. At that contact, in the order of
//! Fig. 9:
//!
//! 1. the sagittal impact gives the next step's constant C_s; the stabiliser (Eqs. 47-48)
//!    chooses the next step angle, and the next foot-contact period T_s follows (Eq. 49);
//! 2. the lateral pendulum is integrated to the contact time and its state measured;
//! 3. the lateral controller chooses the opening ε of the landing leg (Eq. 77,
//!    `pdac_runtime::coupling`) so that phase B and the next phase A last T_s, and the foot
//!    lands `foot_width + δw` away.
//!
//! At each rest point of the lateral pendulum (the start of phase A) the lateral controller
//! sets Δl (Eq. 68) for the measured rest angle, aiming the next phase B at −φ₀ᵈ (Eq. 70).
//!
//! **Start (Sec. 4.2).** The sagittal start of [`crate::walk`] (the top of the pendulum, the
//! step length ramped over the first steps). The lateral pendulum is lifted to the beginning of
//! phase A, at rest, and released; the release angle is chosen so that the first phase A lasts
//! the first sagittal step (its period predicted by Eq. 49), so that the first contact finds it
//! where it lands.

use pdac_runtime::coupling::{CouplingOptions, foot_width_adjustment, phase_b_after};
use pdac_runtime::lateral::{
    Contact, Gain, Options, Step, amplitude_for_period, approx_amplitude_for_period, linear_dl,
    phase_time, rocking_period, solve_dl,
};
use pdac_runtime::sagittal::{self, separatrix};
use pdac_runtime::{FullModel, LateralWalker, ReducedModel};

use crate::plant::lateral::{LateralPlant, LateralSample, LateralSettings, lateral_planners};
use crate::plant::{FallReason, Sample};
use crate::robot::Walker;
use crate::walk::{
    self, Command, Design, PlantKind, StepRecord, WalkError, WalkOptions, controller, make_plant,
};

/// Options of the 3-D walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Walk3dOptions {
    /// The sagittal walk's options.
    pub sagittal: WalkOptions,
    /// The lateral impact gain the controller predicts with (and the reduced plant applies).
    pub lateral_gain: Gain,
    /// The distance between the feet without opening (m).
    pub foot_width: f64,
    /// ε by Brent's method on Eq. (76) (`true`) or the paper's linear approximation.
    pub exact_coupling: bool,
    /// Δl by Brent's method on Eq. (68) (`true`) or the linear Eq. (69).
    pub exact_dl: bool,
    /// φ₀ᵈ from Eq. (70) exactly (`true`) or the paper's approximation (Eq. 71).
    pub exact_amplitude: bool,
    /// Adjust the foot width (Eqs. 72-77); `false`: ε = 0 at every contact.
    pub coupling: bool,
    /// The largest opening (rad).
    pub eps_max: f64,
    /// The lateral plant's settings.
    pub lateral: LateralSettings,
}

impl Default for Walk3dOptions {
    fn default() -> Self {
        Walk3dOptions {
            sagittal: WalkOptions::default(),
            lateral_gain: Gain::Paper,
            foot_width: 0.16,
            exact_coupling: true,
            exact_dl: true,
            exact_amplitude: true,
            coupling: true,
            eps_max: 0.2,
            lateral: LateralSettings::default(),
        }
    }
}

/// The lateral gait design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralDesign {
    /// φ₀ᵈ(Tᵈ) (Eq. 70 or 71).
    pub phi0_d: f64,
    /// The periodic rocking with φ₀ᵈ: its Δl, φ₁, φ₂ (Eq. 68).
    pub periodic: Step,
    /// Its period by Eq. (70) (exact), whichever way φ₀ᵈ was found (s).
    pub period: f64,
    /// The release angle of the start and its phase A's Δl and φ₁.
    pub start: Step,
    /// The first sagittal step's predicted period, which the first phase A is given (s).
    pub first_period: f64,
}

/// One step of the 3-D walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step3d {
    /// The sagittal record of the step.
    pub sagittal: StepRecord,
    /// The distance between the stance foot and the foot that landed (m).
    pub foot_width: f64,
    /// The opening ε chosen at this contact (rad).
    pub eps: f64,
    /// The time from the previous contact to the lateral pendulum's crossing of its planned
    /// contact angle φ₁ (extrapolated linearly if the contact came first) (s).
    pub lateral_period: f64,
    /// The sagittal period of the next step predicted at this contact, Eq. (49): what the
    /// lateral controller is given (s).
    pub next_sagittal_period: f64,
    /// The lateral time to the next contact predicted with ε (Eq. 76's left side) (s).
    pub next_lateral_period: f64,
    /// The lateral PDAC constant of the phase B that begins (Eq. 61).
    pub c_l: f64,
    /// The rest angle that began the phase A ending here (rad).
    pub phi0: f64,
    /// That phase A's Δl (m).
    pub dl: f64,
    /// Its planned contact angle φ₁ (rad).
    pub phi1_planned: f64,
    /// The lateral φ at the contact (rad).
    pub phi_contact: f64,
    /// The rest angle planned for the phase B that begins (rad).
    pub phi3_planned: f64,
    /// Set when the coupling found no ε and the foot landed unopened.
    pub coupling_failed: Option<&'static str>,
}

/// The lateral plane's part of a [`Step3d`], made at the contact.
struct Lateral3d {
    foot_width: f64,
    eps: f64,
    lateral_period: f64,
    next_sagittal_period: f64,
    next_lateral_period: f64,
    c_l: f64,
    phi0: f64,
    dl: f64,
    phi1_planned: f64,
    phi_contact: f64,
    phi3_planned: f64,
    coupling_failed: Option<&'static str>,
}

/// A finished (or fallen) 3-D walk of a sagittal robot with `N` joints.
#[derive(Debug, Clone)]
pub struct Walk3d<const N: usize> {
    /// The plant walked (both planes).
    pub plant: PlantKind,
    /// The command.
    pub command: Command,
    /// The sagittal gait design.
    pub design: Design,
    /// The lateral gait design.
    pub lateral_design: LateralDesign,
    /// One record per completed step.
    pub steps: Vec<Step3d>,
    /// Why the walk ended early, if it did.
    pub fell: Option<FallReason>,
    /// The sagittal trajectory.
    pub sagittal_trace: Vec<Sample<N>>,
    /// The lateral trajectory.
    pub lateral_trace: Vec<LateralSample>,
    /// The sagittal joint names.
    pub joints: Vec<String>,
    /// The stick figure at a fixed frame rate, for the animation.
    pub frames: Vec<Frame>,
}

/// One picture of the stick figure: the side view (x forward, z up) and the front view
/// (y to the side, z up), in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Time (s).
    pub t: f64,
    /// Side view: stance foot, centre of mass, swing foot.
    pub side: [[f64; 2]; 3],
    /// Front view: stance foot, centre of mass (the hip), swing foot.
    pub front: [[f64; 2]; 3],
}

/// Frames at `fps` from the two traces (the latest sample at or before each frame time): the
/// robot drawn as its centre-of-mass pendulum in both views, the legs from the feet to it.
fn frames<R: Walker<N>, const N: usize>(
    robot: &R,
    sag: &[Sample<N>],
    lat: &[LateralSample],
    steps: &[Step3d],
    fps: f64,
) -> Vec<Frame> {
    let t_end = sag
        .last()
        .map_or(0.0, |s| s.t)
        .min(lat.last().map_or(0.0, |s| s.t));
    let n = (t_end * fps).floor() as usize;
    // The stance foot's x in step k: the sum of the step lengths before it.
    let mut foot_x = vec![0.0];
    for s in steps {
        let last = *foot_x.last().unwrap_or(&0.0);
        foot_x.push(last + s.sagittal.step_length);
    }
    let (mut i, mut j) = (0usize, 0usize);
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = k as f64 / fps;
        while i + 1 < sag.len() && sag[i + 1].t <= t {
            i += 1;
        }
        while j + 1 < lat.len() && lat[j + 1].t <= t {
            j += 1;
        }
        let (s, l) = (&sag[i], &lat[j]);
        let x0 = foot_x.get(s.step - 1).copied().unwrap_or(0.0);
        let st = robot.stance_contact(&s.q);
        let com = robot.center_of_mass(&s.q);
        let sw = robot.swing_contact(&s.q);
        let side = |p: [f64; 3]| [x0 + p[0] - st[0], p[2] - st[2]];
        let lift = (sw[2] - st[2]).max(0.0);
        out.push(Frame {
            t,
            side: [side(st), side(com), side(sw)],
            front: [[l.foot_y, 0.0], l.com, [l.other_foot_y, lift]],
        });
    }
    out
}

pub(crate) fn lateral_options<L: LateralWalker>(lateral: &L, gain: Gain, width: f64) -> Options {
    Options {
        gain,
        contact: Contact::FootWidth {
            l0: lateral.nominal_length(),
            width,
        },
        dl_scale: 0.15,
        dl_step: 1e-6,
    }
}

/// The lateral design: φ₀ᵈ for Tᵈ, and the release angle whose phase A lasts `first_period`.
pub fn lateral_design<L: LateralWalker>(
    lateral: &L,
    period: f64,
    first_period: f64,
    opts: &Walk3dOptions,
) -> Result<LateralDesign, WalkError> {
    let make = |s: &Step| lateral_planners(lateral, s);
    let o = lateral_options(lateral, opts.lateral_gain, opts.foot_width);
    let tmpl = lateral.step();
    let range = (1e-3, 0.1);
    let sd = if opts.exact_amplitude {
        amplitude_for_period(&make, &tmpl, period, range, &o)
    } else {
        approx_amplitude_for_period(&make, &tmpl, period, range, &o)
    }
    .map_err(|e| {
        WalkError::BadCommand(format!(
            "no lateral rocking amplitude in [{}, {}] rad has the period {period} s ({e})",
            range.0, range.1
        ))
    })?;
    let phi0_d = sd.phi0;
    let (t, periodic) = rocking_period(&make, &tmpl, phi0_d, &o)
        .map_err(|e| WalkError::BadCommand(format!("lateral rocking: {e}")))?;
    // The release: at rest at φ, phase A with Δl(φ, −φ₀ᵈ), lasting the first sagittal step.
    let release = |phi: f64| -> Option<(Step, f64)> {
        let s0 = Step {
            phi0: phi,
            phi3: -phi0_d,
            dl: 0.0,
            ..tmpl
        };
        let s = if opts.exact_dl {
            solve_dl(&make, &s0, &o)
        } else {
            linear_dl(&make, &s0, &o)
        }
        .ok()?;
        let (a, _) = make(&s);
        let t = phase_time(&a, -a.d(phi), phi, s.phi1).ok()?;
        Some((s, t))
    };
    let start = pdac_runtime::roots::brent(
        |phi| release(phi).map(|(_, t)| t - first_period),
        2e-3,
        0.12,
        1e-14,
    )
    .ok()
    .and_then(release)
    .map(|(s, _)| s)
    .unwrap_or(periodic);
    Ok(LateralDesign {
        phi0_d,
        periodic,
        period: t,
        start,
        first_period,
    })
}

/// Walk a robot in 3-D: the sagittal robot `robot` with the lateral robot `lateral`.
pub fn walk3d<R: Walker<N>, L: LateralWalker, const N: usize>(
    robot: &R,
    lateral: &L,
    kind: PlantKind,
    cmd: &Command,
    opts: &Walk3dOptions,
    mut progress: impl FnMut(usize),
) -> Result<Walk3d<N>, WalkError> {
    let so = &opts.sagittal;
    let (robot, design) = walk::design(robot, cmd, so.design_gamma)?;
    if !(opts.foot_width > 0.0 && opts.foot_width < 0.5) {
        return Err(WalkError::FootWidth(opts.foot_width));
    }
    let phase = robot.phase();
    let planner = robot.planner();
    let th = design.theta_hat;
    let theta0 = so
        .start_theta
        .unwrap_or_else(|| separatrix(&phase, -th, th).0);
    let mut plant = make_plant(&robot, &robot, kind, theta0, so.start_theta_dot, so);
    let mut ctl = controller(&robot, cmd, &design, so)?;
    let c0 = plant.measured_constant();
    let first = ctl.on_contact(c0);
    let first_period = first
        .and_then(|p| sagittal::period(&planner, c0, theta0, p.theta_minus).ok())
        .unwrap_or(cmd.period);

    let ld = lateral_design(lateral, cmd.period, first_period, opts)?;
    let lo = lateral_options(lateral, opts.lateral_gain, opts.foot_width);
    let copts = CouplingOptions {
        lateral: lo,
        l0: lateral.nominal_length(),
        width: opts.foot_width,
        phi0_d: ld.phi0_d,
        exact_dl: opts.exact_dl,
        eps_max: opts.eps_max,
    };
    let make = |s: &Step| lateral_planners(lateral, s);
    let mut lat = LateralPlant::new(kind, lateral.clone(), ld.start, lo, ld.phi0_d);
    lat.settings = opts.lateral;
    lat.exact_dl = opts.exact_dl;
    if so.record_every > 0 {
        lat.settings.record_every = so.record_every;
    }
    if kind == PlantKind::Reduced {
        lat.settings.dt = so.reduced_dt.min(1e-3);
    }

    let mut trace = vec![plant.sample(1)];
    let mut lat_trace = vec![lat.sample(1)];
    // At each contact, after the sagittal controller's update (Fig. 9: the next step and its
    // period, Eq. 49), the lateral plane.
    let at_contact = |i: usize,
                      contact: &crate::plant::Contact,
                      t_start: f64,
                      next: Option<&pdac_runtime::controller::StepPlan>|
     -> Result<Lateral3d, FallReason> {
        let t_s = next
            .and_then(|p| {
                sagittal::period(&planner, contact.c_after, contact.theta_plus, p.theta_minus).ok()
            })
            .unwrap_or(cmd.period);
        // The lateral plane, brought to the contact and measured …
        lat.advance_to(contact.t, i, &mut lat_trace)?;
        let pre = lat.pre_contact();
        let a = lat.step_a();
        let lateral_period = lat.crossed().unwrap_or_else(|| {
            if pre.phi1_dot > 0.0 {
                contact.t + (a.phi1 - pre.phi1) / pre.phi1_dot
            } else {
                f64::NAN
            }
        }) - t_start;
        // … and the opening of the landing leg (Eq. 77).
        let adjusted = if opts.coupling {
            foot_width_adjustment(&make, &pre, t_s, &copts, opts.exact_coupling)
                .map_err(coupling_code)
        } else {
            Err("coupling off")
        };
        let (plan, eps, next_period, failed) = match adjusted {
            Ok(adj) => (adj.phase_b, adj.eps, adj.period, None),
            Err(why) => {
                let b = phase_b_after(&make, &pre, 0.0, &copts)
                    .map_err(|e| FallReason::LateralController(coupling_code(e)))?;
                let next = pdac_runtime::coupling::next_phase_a(&make, b.step.phi3, &copts)
                    .map(|(_, t)| t + b.t_b)
                    .unwrap_or(f64::NAN);
                (b, 0.0, next, (why != "coupling off").then_some(why))
            }
        };
        let old_foot = lat.foot_y();
        lat.contact(opts.foot_width, &plan)?;
        lat_trace.push(lat.sample(i + 1));
        Ok(Lateral3d {
            foot_width: (lat.foot_y() - old_foot).abs(),
            eps,
            lateral_period,
            next_sagittal_period: t_s,
            next_lateral_period: next_period,
            c_l: plan.c_b,
            phi0: a.phi0,
            dl: a.dl,
            phi1_planned: a.phi1,
            phi_contact: pre.phi1,
            phi3_planned: plan.step.phi3,
            coupling_failed: failed,
        })
    };
    let (records, fell) = walk::step_loop(
        plant.as_mut(),
        &mut ctl,
        first,
        cmd.steps,
        &mut trace,
        walk::plan_step,
        at_contact,
        &mut progress,
    );
    let steps: Vec<Step3d> = records
        .into_iter()
        .map(|(sagittal, l)| Step3d {
            sagittal,
            foot_width: l.foot_width,
            eps: l.eps,
            lateral_period: l.lateral_period,
            next_sagittal_period: l.next_sagittal_period,
            next_lateral_period: l.next_lateral_period,
            c_l: l.c_l,
            phi0: l.phi0,
            dl: l.dl,
            phi1_planned: l.phi1_planned,
            phi_contact: l.phi_contact,
            phi3_planned: l.phi3_planned,
            coupling_failed: l.coupling_failed,
        })
        .collect();
    let frames = frames(&robot, &trace, &lat_trace, &steps, 25.0);
    Ok(Walk3d {
        frames,
        plant: kind,
        command: *cmd,
        design,
        lateral_design: ld,
        steps,
        fell,
        sagittal_trace: trace,
        lateral_trace: lat_trace,
        joints: robot
            .full()
            .joint_names()
            .iter()
            .map(|n| n.to_string())
            .collect(),
    })
}

/// A short code of a coupling failure.
pub fn coupling_code(e: pdac_runtime::coupling::CouplingError) -> &'static str {
    use pdac_runtime::coupling::CouplingError as E;
    match e {
        E::BadGeometry => "bad_geometry",
        E::Backward => "backward",
        E::OverTheTop => "over_the_top",
        E::NoBracket => "no_bracket",
        E::Lateral(e) => crate::plant::lateral::lateral_code(e),
    }
}
