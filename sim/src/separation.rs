//! The paper's separation assumption measured on a spatial model: along a gait, the terms of the
//! spatial robot's passive-joint equations that the planar sagittal and lateral models leave out.
//!
//! PDAC walks a 3-D robot as two planar 1-DOF systems, assuming "that lateral motion and
//! sagittal one can be separated and controlled independently" (Sec. 3.2). Each plane's PDAC
//! dynamics is the equation of its passive joint at the contact: the angular momentum about the
//! contact along the joint's axis, L = Mₚ(q)·q̇ (row p of M times q̇), obeys Lagrange's equation
//! with no joint torque,
//!
//!   dL/dt − ∂T/∂qₚ = Gₚ(q),      T = ½ q̇ᵀ M(q) q̇,
//!
//! which in the plane is d/dt(M(θ)θ̇) = G(θ) (Eqs. 7-9; ∂T/∂θ = 0 for the root joint of a
//! planar tree). On a spatial robot whose joint coordinates are q = A s + e (φ − φᵣ) — the
//! sagittal coordinates s through a constant map A, the lateral angle φ on one joint (the stance
//! ankle roll, the CIPM's angle, φᵣ its value at q = 0) — each plane's equation gains terms
//! from the other plane. [`Terms`] measures them sample by sample:
//!
//! - **momentum**: L = L_view + (Mₚ(q) − Mₚ(q_view))·(the plane's own velocity) + Mₚ(q)·(the
//!   other plane's velocity), where q_view is the configuration with the other plane's
//!   coordinates at zero. L_view is exactly the planar model's momentum (the planar models are
//!   these views: `tests/tests/spatial.rs`);
//! - **gravity**: Gₚ(q) = Gₚ(q_view) + (Gₚ(q) − Gₚ(q_view));
//! - **velocity**: ∂T/∂qₚ, which is zero in the plane and quadratic in the velocities.
//!
//! [`summarise`] divides each coupling term by the RMS, over the step, of the term the planar
//! model keeps (L_view for the momenta, Gₚ(q_view) for gravity and the velocity term), so that
//! the numbers read as "this fraction of what the planar model integrates". The module knows
//! no robot: the views come from the caller ([`Views`]), the model from the compiler
//! ([`Evaluator`], the very expressions the emitter prints).

use pdac_codegen::dynamics::Evaluator;
use pdac_codegen::sym::EvalError;

use crate::plant::Sample;
use crate::plant::lateral::LateralSample;

/// The step of the central differences of M in [`kinetic_gradient`].
pub const GRADIENT_STEP: f64 = 1e-5;

/// How a spatial robot's joints carry the two planar views (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Views {
    /// A: one row per spatial joint, one column per sagittal coordinate.
    pub sagittal_map: Vec<Vec<f64>>,
    /// The spatial joint that is the sagittal model's passive joint (the stance ankle pitch).
    pub sagittal_passive: usize,
    /// The spatial joint whose coordinate carries the lateral angle (the stance ankle roll).
    pub lateral_joint: usize,
    /// φᵣ: the CIPM's φ with every spatial joint at zero (rad); φ = q(lateral_joint) + φᵣ.
    pub lateral_rest: f64,
}

/// Why the views cannot be used with a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SeparationError {
    /// The views do not fit the model's joints.
    #[error("the views do not fit the spatial model: {0}")]
    Views(String),
    /// The model could not be evaluated.
    #[error("the spatial model cannot be evaluated: {0}")]
    Eval(#[from] EvalError),
}

/// One state of a gait in the views' coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitState {
    /// Time (s).
    pub t: f64,
    /// The step (1-based).
    pub step: usize,
    /// Where in the step: 0 at its first sample, 1 at its last.
    pub phase: f64,
    /// The sagittal coordinates s.
    pub s: Vec<f64>,
    /// Their velocities ṡ.
    pub s_dot: Vec<f64>,
    /// φ, positive toward the spatial model's swing side (rad).
    pub phi: f64,
    /// φ̇ (rad/s).
    pub phi_dot: f64,
}

/// One plane's passive-joint equation at one state, split into the planar view's terms and the
/// coupling terms (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlaneTerms {
    /// L_view: the planar model's momentum about the contact.
    pub momentum_view: f64,
    /// (Mₚ(q) − Mₚ(q_view))·(own velocity): the change of the plane's own inertia.
    pub momentum_from_pose: f64,
    /// Mₚ(q)·(the other plane's velocity).
    pub momentum_from_other: f64,
    /// Gₚ(q_view): the planar model's gravity term.
    pub gravity_view: f64,
    /// Gₚ(q) − Gₚ(q_view).
    pub gravity_from_pose: f64,
    /// ∂T/∂qₚ (zero in the plane).
    pub velocity: f64,
}

/// Both planes' terms at one gait state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Terms {
    /// Time (s).
    pub t: f64,
    /// The step (1-based).
    pub step: usize,
    /// Where in the step (0 to 1).
    pub phase: f64,
    /// The sagittal passive joint's equation.
    pub sagittal: PlaneTerms,
    /// The lateral passive joint's equation.
    pub lateral: PlaneTerms,
}

/// ∂T/∂q_k = ½ q̇ᵀ (∂M/∂q_k) q̇ for every k, by central differences of M with step
/// [`GRADIENT_STEP`] (error O(h²) plus rounding of about 10⁻¹⁶/h relative).
pub fn kinetic_gradient(
    model: &mut Evaluator,
    q: &[f64],
    qd: &[f64],
) -> Result<Vec<f64>, EvalError> {
    let h = GRADIENT_STEP;
    let mut out = Vec::with_capacity(q.len());
    let mut x = q.to_vec();
    for k in 0..q.len() {
        x[k] = q[k] + h;
        let plus = model.eval(&x, qd)?.mass_matrix;
        x[k] = q[k] - h;
        let minus = model.eval(&x, qd)?.mass_matrix;
        x[k] = q[k];
        out.push(quadratic(&plus, qd) / (4.0 * h) - quadratic(&minus, qd) / (4.0 * h));
    }
    Ok(out)
}

/// ∂T/∂q_k alone (two evaluations of M).
fn kinetic_partial(
    model: &mut Evaluator,
    q: &[f64],
    qd: &[f64],
    k: usize,
) -> Result<f64, EvalError> {
    let h = GRADIENT_STEP;
    let mut x = q.to_vec();
    x[k] = q[k] + h;
    let plus = model.eval(&x, qd)?.mass_matrix;
    x[k] = q[k] - h;
    let minus = model.eval(&x, qd)?.mass_matrix;
    Ok((quadratic(&plus, qd) - quadratic(&minus, qd)) / (4.0 * h))
}

/// vᵀ M v.
fn quadratic(m: &[Vec<f64>], v: &[f64]) -> f64 {
    m.iter()
        .zip(v)
        .map(|(row, vi)| vi * row.iter().zip(v).map(|(a, b)| a * b).sum::<f64>())
        .sum()
}

/// Row `p` of M times v.
fn row_times(m: &[Vec<f64>], p: usize, v: &[f64]) -> f64 {
    m[p].iter().zip(v).map(|(a, b)| a * b).sum()
}

impl Views {
    /// Check the views against a model with `dof` joints and `s` sagittal coordinates.
    pub fn check(&self, dof: usize, s: usize) -> Result<(), SeparationError> {
        let bad = |m: String| Err(SeparationError::Views(m));
        if self.sagittal_map.len() != dof {
            return bad(format!(
                "the sagittal map has {} rows for {dof} joints",
                self.sagittal_map.len()
            ));
        }
        if let Some(r) = self.sagittal_map.iter().position(|r| r.len() != s) {
            return bad(format!("row {r} of the sagittal map has not {s} columns"));
        }
        if self.sagittal_passive >= dof || self.lateral_joint >= dof {
            return bad(format!("a passive joint is not among the {dof} joints"));
        }
        if self.sagittal_map[self.lateral_joint]
            .iter()
            .any(|a| *a != 0.0)
        {
            return bad("the lateral joint carries a sagittal coordinate".into());
        }
        if !self.lateral_rest.is_finite() {
            return bad("the lateral rest angle is not finite".into());
        }
        Ok(())
    }

    /// A s (+ e (φ − φᵣ) when `phi` is given).
    fn joints(&self, s: &[f64], phi: Option<f64>) -> Vec<f64> {
        let mut q: Vec<f64> = self
            .sagittal_map
            .iter()
            .map(|r| r.iter().zip(s).map(|(a, x)| a * x).sum())
            .collect();
        if let Some(phi) = phi {
            q[self.lateral_joint] += phi - self.lateral_rest;
        }
        q
    }

    /// A ṡ (+ e φ̇ when given).
    fn rates(&self, s_dot: &[f64], phi_dot: Option<f64>) -> Vec<f64> {
        let mut qd = self.joints(s_dot, None);
        if let Some(v) = phi_dot {
            qd[self.lateral_joint] += v;
        }
        qd
    }
}

/// The CIPM a spatial model is about its lateral joint with every other joint at zero: one
/// rigid body of mass m turning about the contact, G = m g l₀ sin(φᵣ + q) and M = m l₀² + J
/// (Eqs. 58-59 at a fixed length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralView {
    /// l₀: the centre of mass's distance from the contact (m).
    pub l0: f64,
    /// φᵣ: the CIPM's φ at q = 0 (rad).
    pub rest: f64,
    /// J: the inertia about the centre of mass about the lateral axis (kg m²).
    pub inertia: f64,
}

/// The [`LateralView`] of a model of total mass `mass` under gravity `g`, read off the
/// compiler's G and M: G(0) = m g l₀ sin φᵣ and G(π/2) = m g l₀ cos φᵣ give l₀ and φᵣ, and
/// M(0) − m l₀² gives J.
pub fn lateral_view(
    model: &mut Evaluator,
    dof: usize,
    joint: usize,
    mass: f64,
    g: f64,
) -> Result<LateralView, SeparationError> {
    lateral_view_at(model, &vec![0.0; dof], joint, mass, g)
}

/// [`lateral_view`] of the robot in `pose` (its lateral joint's entry ignored): the pendulum
/// the robot is when every other joint holds its value in `pose`.
pub fn lateral_view_at(
    model: &mut Evaluator,
    pose: &[f64],
    joint: usize,
    mass: f64,
    g: f64,
) -> Result<LateralView, SeparationError> {
    let dof = pose.len();
    if joint >= dof || !(mass > 0.0 && g > 0.0) || pose.iter().any(|v| !v.is_finite()) {
        return Err(SeparationError::Views(format!(
            "no lateral view of joint {joint} of {dof} with mass {mass} and gravity {g}"
        )));
    }
    let zero = vec![0.0; dof];
    let mut upright = pose.to_vec();
    upright[joint] = 0.0;
    let mut quarter = upright.clone();
    quarter[joint] = core::f64::consts::FRAC_PI_2;
    let at_zero = model.eval(&upright, &zero)?;
    let at_quarter = model.eval(&quarter, &zero)?;
    let (s, c) = (at_zero.gravity[joint], at_quarter.gravity[joint]);
    let l0 = s.hypot(c) / (mass * g);
    Ok(LateralView {
        l0,
        rest: s.atan2(c),
        inertia: at_zero.mass_matrix[joint][joint] - mass * l0 * l0,
    })
}

/// Both planes' terms at one gait state (module doc). Evaluates the model eight times.
pub fn terms(
    model: &mut Evaluator,
    views: &Views,
    g: &GaitState,
) -> Result<Terms, SeparationError> {
    let (p, r) = (views.sagittal_passive, views.lateral_joint);
    let q = views.joints(&g.s, Some(g.phi));
    let qd = views.rates(&g.s_dot, Some(g.phi_dot));
    let own_sagittal = views.rates(&g.s_dot, None);
    let mut own_lateral = vec![0.0; q.len()];
    own_lateral[r] = g.phi_dot;
    let sagittal_view = views.joints(&g.s, None);
    let mut lateral_view = vec![0.0; q.len()];
    lateral_view[r] = g.phi - views.lateral_rest;
    let zero = vec![0.0; q.len()];

    let full = model.eval(&q, &zero)?;
    let sv = model.eval(&sagittal_view, &zero)?;
    let lv = model.eval(&lateral_view, &zero)?;
    let m_view_s = row_times(&sv.mass_matrix, p, &own_sagittal);
    let m_view_l = row_times(&lv.mass_matrix, r, &own_lateral);
    let sagittal = PlaneTerms {
        momentum_view: m_view_s,
        momentum_from_pose: row_times(&full.mass_matrix, p, &own_sagittal) - m_view_s,
        momentum_from_other: row_times(&full.mass_matrix, p, &own_lateral),
        gravity_view: sv.gravity[p],
        gravity_from_pose: full.gravity[p] - sv.gravity[p],
        velocity: kinetic_partial(model, &q, &qd, p)?,
    };
    let lateral = PlaneTerms {
        momentum_view: m_view_l,
        momentum_from_pose: row_times(&full.mass_matrix, r, &own_lateral) - m_view_l,
        momentum_from_other: row_times(&full.mass_matrix, r, &own_sagittal),
        gravity_view: lv.gravity[r],
        gravity_from_pose: full.gravity[r] - lv.gravity[r],
        velocity: kinetic_partial(model, &q, &qd, r)?,
    };
    Ok(Terms {
        t: g.t,
        step: g.step,
        phase: g.phase,
        sagittal,
        lateral,
    })
}

/// The gait of a 3-D walk in the views' coordinates: each sagittal sample with the lateral
/// state at its time, interpolated linearly between the two lateral samples around it when
/// both are of the sample's step and at most `max_gap` apart (the plants integrate on their own
/// grids, shifted at events). φ is the lateral plant's world angle about its stance foot,
/// turned to the spatial model's sense (positive toward the side of the previous stance foot,
/// which is the swing foot).
pub fn gait_states<const N: usize>(
    sagittal: &[Sample<N>],
    lateral: &[LateralSample],
    max_gap: f64,
) -> Vec<GaitState> {
    let mut out = Vec::with_capacity(sagittal.len());
    let mut j = 0usize;
    for s in sagittal {
        while j + 1 < lateral.len() && lateral[j + 1].t <= s.t {
            j += 1;
        }
        let (Some(a), Some(b)) = (lateral.get(j), lateral.get(j + 1).or(lateral.get(j))) else {
            break;
        };
        let same = a.step == s.step && b.step == s.step && a.foot_y == b.foot_y;
        if !same || b.t - a.t > max_gap || s.t < a.t || s.t > b.t {
            continue;
        }
        let w = if b.t > a.t {
            (s.t - a.t) / (b.t - a.t)
        } else {
            0.0
        };
        let side = if a.other_foot_y >= a.foot_y {
            1.0
        } else {
            -1.0
        };
        let lerp = |x: f64, y: f64| x + w * (y - x);
        out.push(GaitState {
            t: s.t,
            step: s.step,
            phase: 0.0,
            s: s.q.to_vec(),
            s_dot: s.qd.to_vec(),
            phi: side * lerp(a.phi_world, b.phi_world),
            phi_dot: side * lerp(a.phi_world_dot, b.phi_world_dot),
        });
    }
    // The phase within each step, from its first and last states.
    let mut i = 0;
    while i < out.len() {
        let k = out[i].step;
        let end = out[i..]
            .iter()
            .position(|g| g.step != k)
            .map_or(out.len(), |n| i + n);
        let (t0, t1) = (out[i].t, out[end - 1].t);
        for g in &mut out[i..end] {
            g.phase = if t1 > t0 { (g.t - t0) / (t1 - t0) } else { 0.0 };
        }
        i = end;
    }
    out
}

/// One coupling term over a step, relative to the RMS of the planar term it joins.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Relative {
    /// RMS of the term over the step, over the RMS of the planar term.
    pub rms: f64,
    /// Largest |term| over the step, over the RMS of the planar term.
    pub max: f64,
    /// Where in the step the largest |term| is (0 to 1).
    pub at: f64,
}

/// One plane's coupling terms over a step, each [`Relative`] to the planar term it joins.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlaneSummary {
    /// (Mₚ(q) − Mₚ(q_view))·(own velocity) over L_view.
    pub momentum_from_pose: Relative,
    /// Mₚ(q)·(other velocity) over L_view.
    pub momentum_from_other: Relative,
    /// Gₚ(q) − Gₚ(q_view) over Gₚ(q_view).
    pub gravity_from_pose: Relative,
    /// ∂T/∂qₚ over Gₚ(q_view).
    pub velocity: Relative,
    /// The angular impulse about the passive axis that the spatial robot would need at its
    /// passive joint to follow the planar motion from the step's first state: the coupling part
    /// of its momentum, (momentum from pose + from the other plane)(t) − (the same at the first
    /// state), less ∫ (Gₚ(q) − Gₚ(q_view) + ∂T/∂qₚ) dt (trapezoidal), over the largest |L_view|
    /// of the step. Its value at the step's end is how far the momentum carried into the next
    /// contact is from the planar model's (δC/C ≈ 2 δL/L for C = ½L² − D).
    pub impulse: Impulse,
}

/// [`PlaneSummary::impulse`]: at the step's end and its largest magnitude over the step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Impulse {
    /// At the step's last state.
    pub end: f64,
    /// The largest |impulse| over the step.
    pub max: f64,
    /// Where in the step the largest is (0 to 1).
    pub at: f64,
}

/// Both planes' coupling terms over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSummary {
    /// The step (1-based).
    pub step: usize,
    /// States measured.
    pub samples: usize,
    /// The sagittal plane.
    pub sagittal: PlaneSummary,
    /// The lateral plane.
    pub lateral: PlaneSummary,
}

/// The RMS of a term and its largest magnitude with its place, over `rows`.
fn relative<'a>(
    rows: impl Iterator<Item = &'a Terms> + Clone,
    term: impl Fn(&Terms) -> f64,
    planar: impl Fn(&Terms) -> f64,
) -> Relative {
    let n = rows.clone().count().max(1) as f64;
    let rms =
        |f: &dyn Fn(&Terms) -> f64| (rows.clone().map(|t| f(t).powi(2)).sum::<f64>() / n).sqrt();
    let scale = rms(&planar);
    let (mut max, mut at) = (0.0f64, 0.0);
    for t in rows.clone() {
        if term(t).abs() > max {
            max = term(t).abs();
            at = t.phase;
        }
    }
    if scale > 0.0 {
        Relative {
            rms: rms(&term) / scale,
            max: max / scale,
            at,
        }
    } else {
        Relative::default()
    }
}

/// A plane's summary over `rows`; `plane` picks the plane.
fn plane_summary<'a>(
    rows: impl Iterator<Item = &'a Terms> + Clone,
    plane: impl Fn(&Terms) -> PlaneTerms + Copy,
) -> PlaneSummary {
    PlaneSummary {
        momentum_from_pose: relative(
            rows.clone(),
            |t| plane(t).momentum_from_pose,
            |t| plane(t).momentum_view,
        ),
        momentum_from_other: relative(
            rows.clone(),
            |t| plane(t).momentum_from_other,
            |t| plane(t).momentum_view,
        ),
        gravity_from_pose: relative(
            rows.clone(),
            |t| plane(t).gravity_from_pose,
            |t| plane(t).gravity_view,
        ),
        velocity: relative(
            rows.clone(),
            |t| plane(t).velocity,
            |t| plane(t).gravity_view,
        ),
        impulse: impulse(rows, plane),
    }
}

/// [`PlaneSummary::impulse`] over `rows`.
fn impulse<'a>(
    rows: impl Iterator<Item = &'a Terms> + Clone,
    plane: impl Fn(&Terms) -> PlaneTerms,
) -> Impulse {
    let drive = |t: &Terms| plane(t).gravity_from_pose + plane(t).velocity;
    let coupled = |t: &Terms| plane(t).momentum_from_pose + plane(t).momentum_from_other;
    let scale = rows
        .clone()
        .fold(0.0f64, |m, t| m.max(plane(t).momentum_view.abs()));
    if scale == 0.0 {
        return Impulse::default();
    }
    let mut out = Impulse::default();
    let mut integral = 0.0;
    let mut first: Option<&Terms> = None;
    let mut last: Option<&Terms> = None;
    for t in rows {
        if let Some(p) = last {
            integral += 0.5 * (drive(p) + drive(t)) * (t.t - p.t);
        }
        let a = *first.get_or_insert(t);
        let now = (coupled(t) - coupled(a) - integral) / scale;
        if now.abs() > out.max {
            (out.max, out.at) = (now.abs(), t.phase);
        }
        out.end = now;
        last = Some(t);
    }
    out
}

/// The coupling terms step by step (the rows in time order).
pub fn summarise(rows: &[Terms]) -> Vec<StepSummary> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < rows.len() {
        let k = rows[i].step;
        let end = rows[i..]
            .iter()
            .position(|t| t.step != k)
            .map_or(rows.len(), |n| i + n);
        let step = &rows[i..end];
        out.push(StepSummary {
            step: k,
            samples: step.len(),
            sagittal: plane_summary(step.iter(), |t| t.sagittal),
            lateral: plane_summary(step.iter(), |t| t.lateral),
        });
        i = end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step of 101 states over 1 s with the given sagittal terms at time t.
    fn step(f: impl Fn(f64) -> PlaneTerms) -> Vec<Terms> {
        (0..=100)
            .map(|i| {
                let t = i as f64 / 100.0;
                Terms {
                    t,
                    step: 3,
                    phase: t,
                    sagittal: f(t),
                    lateral: PlaneTerms::default(),
                }
            })
            .collect()
    }

    /// The impulse is the coupling momentum's change less the integral of the coupling drive:
    /// a drive that exactly accounts for the change needs none; one that does not leaves the
    /// integral (here ∫₀¹ 2t dt = 1 against L = 2: 50 %).
    #[test]
    fn the_impulse_is_the_coupling_momentum_the_drive_does_not_explain() {
        let consistent = step(|t| PlaneTerms {
            momentum_view: 2.0,
            momentum_from_other: t * t,
            velocity: 2.0 * t,
            ..PlaneTerms::default()
        });
        let s = summarise(&consistent);
        assert_eq!(s.len(), 1);
        assert_eq!((s[0].step, s[0].samples), (3, 101));
        // Trapezoids of 2t are exact.
        assert!(s[0].sagittal.impulse.end.abs() < 1e-12);
        let unexplained = step(|t| PlaneTerms {
            momentum_view: 2.0,
            gravity_view: 1.0,
            velocity: 2.0 * t,
            ..PlaneTerms::default()
        });
        let s = summarise(&unexplained)[0].sagittal;
        assert!((s.impulse.end + 0.5).abs() < 1e-12, "{:?}", s.impulse);
        assert!((s.impulse.max - 0.5).abs() < 1e-12 && s.impulse.at == 1.0);
        // RMS of 2t over the grid against the RMS of 1: √(4·Σt²/101).
        let rms = (4.0 * (0..=100).map(|i| (i as f64 / 100.0).powi(2)).sum::<f64>() / 101.0).sqrt();
        assert!((s.velocity.rms - rms).abs() < 1e-12);
        assert!((s.velocity.max - 2.0).abs() < 1e-12 && s.velocity.at == 1.0);
    }
}
