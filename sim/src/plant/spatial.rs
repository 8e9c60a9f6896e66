//! The whole robot as one spatial plant: a tree rooted at its stance foot's point contact
//! (as the reference robot's `spatial.urdf`), integrated in full 3-D dynamics, its joints driven by
//! servos that realise the sagittal robot's interlock, its steps ended by the swing foot's
//! touchdown and the 3-D rigid impact ([`crate::spatial_impact`]).
//!
//! **The servos** are computed torque on every joint but the contact's two passive ones (the
//! stance ankle's pitch, the sagittal model's passive joint, and its roll, the CIPM's angle).
//! The targets are q*(θ) = A q_s(θ) + e_k κ(θ): the sagittal interlock q_s(θ) of the walker
//! (Eq. 4) through the views' map A, and the swing knee's clearance bend κ = a sin⁴(πx), x the
//! step's progress in θ from its start to θ⁻, zero with its first two derivatives at the ends. The actuated joints follow q̈ₐ = q̈*ₐ + K_d(q̇*ₐ − q̇ₐ) + K_p(q*ₐ − qₐ), with q̈* from θ̈;
//! θ is read off the sagittal passive joint, so the passive rows M_pp q̈_p + M_pa q̈ₐ = G_p − C_p
//! (τ_p = 0) become a 2 × 2 system for the passive accelerations, solved at every stage. The
//! lateral plane is not actuated: the robot rocks on its ankle roll as the CIPM does between
//! contacts, and its hip rolls are held at zero (the lateral controller's Δl and foot-width
//! opening are not mapped onto the 3-D joints yet).
//!
//! **The stance contact** is checked at every integration step: the ground's force and yaw
//! moment on the foot are the floating-base rows of the floating model's equations,
//! (F, M_z) = (Mₑ q̈ₑ + Cₑ − Gₑ)_base with the base at rest. A negative normal force is
//! [`FallReason::Flight`]; more tangential force than `friction` times the normal force is
//! [`FallReason::Slipped`].
//!
//! The plant implements [`Plant`] in the sagittal robot's coordinates (s = A⁺q), so that the
//! walk's step loop, the sagittal PDAC controller and its records run on it unchanged.

use nalgebra::DMatrix;

use pdac_codegen::dynamics::{Dynamics, Evaluator, Options};
use pdac_codegen::model::Robot;
use pdac_codegen::sym::{SymId, Tape, default_values};
use pdac_runtime::ReducedModel;

use crate::plant::{Contact, FallReason, Plant, Sample};
use crate::robot::Walker;
use crate::separation::Views;
use crate::spatial_impact::{LegMap, SpatialImpactError, SpatialImpactModel, with_floating_base};

/// Settings of the spatial plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialSettings {
    /// RK4 step (s).
    pub dt: f64,
    /// The computed-torque servo's bandwidth ω (rad/s): K_p = ω², K_d = 2ω.
    pub bandwidth: f64,
    /// The swing knee: its joint index and the largest bend of its clearance (rad).
    pub clearance: Option<(usize, f64)>,
    /// The friction coefficient the stance foot has (tangential over normal force).
    pub friction: f64,
    /// Record every this many integration steps.
    pub record_every: usize,
    /// |lateral joint| beyond which the robot has fallen sideways (rad).
    pub max_roll: f64,
}

impl Default for SpatialSettings {
    fn default() -> Self {
        SpatialSettings {
            dt: 2e-4,
            bandwidth: 60.0,
            clearance: None,
            friction: 1.0,
            record_every: 10,
            max_roll: 0.6,
        }
    }
}

/// One recorded state of the spatial plant.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialSample {
    /// Time (s).
    pub t: f64,
    /// The step (1-based).
    pub step: usize,
    /// The spatial joints.
    pub q: Vec<f64>,
    /// Their velocities.
    pub qd: Vec<f64>,
    /// The ground's force on the stance foot (N, stance frame).
    pub force: [f64; 3],
    /// The ground's yaw moment about the contact (N m).
    pub yaw_moment: f64,
}

/// The worst of the stance contact over a step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactReport {
    /// The smallest normal force (N).
    pub min_normal: f64,
    /// The largest tangential over normal force.
    pub max_friction: f64,
    /// The largest |yaw moment| (N m).
    pub max_yaw_moment: f64,
}

/// The spatial plant (module doc).
pub struct SpatialPlant<R: Walker<N>, const N: usize> {
    robot: R,
    phase: R::Phase,
    views: Views,
    /// A⁺: s = A⁺ q.
    left_inverse: DMatrix<f64>,
    /// M, G, C of the tree; in a cell, as [`Plant::measured_constant`] evaluates it from `&self`.
    model: std::cell::RefCell<Evaluator>,
    floating: Evaluator,
    swing: (Tape, Vec<Option<f64>>, Vec<SymId>),
    impact: SpatialImpactModel,
    n: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
    t: f64,
    /// The settings.
    pub settings: SpatialSettings,
    /// Every recorded 3-D state.
    pub trace: Vec<SpatialSample>,
    /// The stance contact's worst, one per step walked.
    pub contacts: Vec<ContactReport>,
    /// The impacts, one per step walked.
    pub impacts: Vec<crate::spatial_impact::SpatialImpact>,
    peak_torque: f64,
}

/// Why a spatial plant cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpatialPlantError {
    /// The impact model.
    #[error(transparent)]
    Impact(#[from] SpatialImpactError),
    /// The views or the state do not fit.
    #[error("the spatial plant does not fit: {0}")]
    Fit(String),
}

impl<R: Walker<N>, const N: usize> SpatialPlant<R, N> {
    /// A plant of the spatial `tree` walking the sagittal `robot`'s interlock through `views`,
    /// started on the interlock at θ₀ with θ̇₀ and the lateral joint at `roll` = (angle, rate).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: R,
        tree: &Robot,
        views: Views,
        legs: LegMap,
        opts: &Options,
        theta0: f64,
        theta_dot0: f64,
        roll: (f64, f64),
    ) -> Result<Self, SpatialPlantError> {
        let mut dynamics = Dynamics::derive(tree, opts);
        let n = dynamics.dof();
        views
            .check(n, N)
            .map_err(|e| SpatialPlantError::Fit(e.to_string()))?;
        let a = DMatrix::from_fn(n, N, |i, j| views.sagittal_map[i][j]);
        let left_inverse = a
            .clone()
            .pseudo_inverse(1e-12)
            .map_err(|e| SpatialPlantError::Fit(e.to_string()))?;
        let p = dynamics
            .link_point(&legs.swing_link, legs.swing_point)
            .map_err(SpatialImpactError::from)?;
        let swing = (
            Tape::new(&dynamics.arena, &p),
            default_values(&dynamics.arena),
            dynamics.q.clone(),
        );
        let model = dynamics.evaluator();
        let floating = Dynamics::derive(&with_floating_base(tree), opts).evaluator();
        let impact = SpatialImpactModel::new(tree, legs, opts)?;
        let phase = robot.phase();
        let s0 = phase.q(theta0);
        let ds = phase.dq_dtheta(theta0);
        let mut q: Vec<f64> = (0..n)
            .map(|i| (0..N).map(|j| a[(i, j)] * s0[j]).sum())
            .collect();
        let mut qd: Vec<f64> = (0..n)
            .map(|i| (0..N).map(|j| a[(i, j)] * ds[j] * theta_dot0).sum())
            .collect();
        q[views.lateral_joint] += roll.0;
        qd[views.lateral_joint] += roll.1;
        Ok(SpatialPlant {
            robot,
            phase,
            views,
            left_inverse,
            model: std::cell::RefCell::new(model),
            floating,
            swing,
            impact,
            n,
            q,
            qd,
            t: 0.0,
            settings: SpatialSettings::default(),
            trace: Vec::new(),
            contacts: Vec::new(),
            impacts: Vec::new(),
            peak_torque: 0.0,
        })
    }

    /// The sagittal coordinates s = A⁺ q of spatial joint values.
    fn sagittal(&self, q: &[f64]) -> [f64; N] {
        let mut s = [0.0; N];
        for (j, sj) in s.iter_mut().enumerate() {
            *sj = (0..self.n).map(|i| self.left_inverse[(j, i)] * q[i]).sum();
        }
        s
    }

    /// θ and θ̇ of a spatial state (the sagittal passive joint's interlock inverted).
    fn theta_of(&self, q: &[f64], qd: &[f64]) -> (f64, f64) {
        let theta = self.robot.theta_of_q(&self.sagittal(q));
        let p = self.robot.passive();
        let slope = self.phase.dq_dtheta(theta)[p];
        (theta, self.sagittal(qd)[p] / slope)
    }

    /// The swing foot's position (stance frame).
    fn swing_point(&mut self, q: &[f64]) -> Option<[f64; 3]> {
        let (tape, values, syms) = &mut self.swing;
        for (s, v) in syms.iter().zip(q) {
            values[s.index()] = Some(*v);
        }
        tape.eval(values).ok().map(|v| [v[0], v[1], v[2]])
    }

    /// The targets q*, and q̇* = u θ̇, q̈* = u θ̈ + w θ̇² with u, w (module doc); the clearance
    /// bend over the step from θ_start to θ⁻ (after θ⁻ the knee is straight).
    fn targets(&self, theta: f64, span: (f64, f64)) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (qs, d1, d2) = (
            self.phase.q(theta),
            self.phase.dq_dtheta(theta),
            self.phase.d2q_dtheta2(theta),
        );
        let map = |v: &[f64; N]| -> Vec<f64> {
            (0..self.n)
                .map(|i| (0..N).map(|j| self.views.sagittal_map[i][j] * v[j]).sum())
                .collect()
        };
        let (mut q, mut u, mut w) = (map(&qs), map(&d1), map(&d2));
        if let Some((k, amp)) = self.settings.clearance {
            let width = span.1 - span.0;
            let x = ((theta - span.0) / width).clamp(0.0, 1.0);
            if width > 0.0 && x > 0.0 && x < 1.0 {
                // κ = a sin⁴(πx): its first two derivatives vanish at the step's ends, so the
                // targets' accelerations are continuous.
                let pi = core::f64::consts::PI;
                let (sn, cs) = (pi * x).sin_cos();
                q[k] += amp * sn.powi(4);
                u[k] += amp * 4.0 * pi * sn.powi(3) * cs / width;
                w[k] += amp * 4.0 * pi * pi * sn * sn * (3.0 * cs * cs - sn * sn) / (width * width);
            }
        }
        (q, u, w)
    }

    /// q̈ at (q, q̇) under the servos (module doc), and the actuated torques' largest magnitude.
    fn accelerations(
        &mut self,
        q: &[f64],
        qd: &[f64],
        span: (f64, f64),
    ) -> Option<(Vec<f64>, f64)> {
        let n = self.n;
        let s = self.model.get_mut().eval(q, qd).ok()?;
        let (theta, theta_dot) = self.theta_of(q, qd);
        let (qt, u, w) = self.targets(theta, span);
        let (pitch, roll) = (self.views.sagittal_passive, self.views.lateral_joint);
        let slope = u[pitch];
        if slope.abs() < 1e-9 {
            return None;
        }
        let (kp, kd) = (
            self.settings.bandwidth * self.settings.bandwidth,
            2.0 * self.settings.bandwidth,
        );
        // q̈ₐ = kₐ q̈_pitch + rₐ: θ̈ = (q̈_pitch − w_pitch θ̇²)/u_pitch.
        let mut k = vec![0.0; n];
        let mut r = vec![0.0; n];
        for i in 0..n {
            if i == pitch || i == roll {
                continue;
            }
            k[i] = u[i] / slope;
            let pd = kp * (qt[i] - q[i]) + kd * (u[i] * theta_dot - qd[i]);
            r[i] = w[i] * theta_dot * theta_dot - k[i] * w[pitch] * theta_dot * theta_dot + pd;
        }
        // The passive rows: unknowns (q̈_roll, q̈_pitch).
        let mut a = [[0.0; 2]; 2];
        let mut b = [0.0; 2];
        for (row, &p) in [roll, pitch].iter().enumerate() {
            let m = &s.mass_matrix[p];
            a[row][0] = m[roll];
            a[row][1] = m[pitch] + (0..n).map(|j| m[j] * k[j]).sum::<f64>();
            b[row] = s.gravity[p] - s.coriolis[p] - (0..n).map(|j| m[j] * r[j]).sum::<f64>();
        }
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        if det.is_nan() || det.abs() <= 1e-12 {
            return None;
        }
        let qdd_roll = (b[0] * a[1][1] - a[0][1] * b[1]) / det;
        let qdd_pitch = (a[0][0] * b[1] - a[1][0] * b[0]) / det;
        let mut qdd: Vec<f64> = (0..n).map(|i| k[i] * qdd_pitch + r[i]).collect();
        qdd[roll] = qdd_roll;
        qdd[pitch] = qdd_pitch;
        let mut peak = 0.0f64;
        for i in 0..n {
            if i != pitch && i != roll {
                let tau: f64 = (0..n).map(|j| s.mass_matrix[i][j] * qdd[j]).sum::<f64>()
                    + s.coriolis[i]
                    - s.gravity[i];
                peak = peak.max(tau.abs());
            }
        }
        qdd.iter().all(|v| v.is_finite()).then_some((qdd, peak))
    }

    /// The ground's force and yaw moment on the stance foot at (q, q̇, q̈): the floating
    /// model's base rows with the base at rest.
    fn contact_wrench(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Option<([f64; 3], f64)> {
        let n = self.n;
        let mut qe = vec![0.0; n + 4];
        qe[4..].copy_from_slice(q);
        let mut qde = vec![0.0; n + 4];
        qde[4..].copy_from_slice(qd);
        let s = self.floating.eval(&qe, &qde).ok()?;
        let row = |r: usize| -> f64 {
            (0..n)
                .map(|j| s.mass_matrix[r][4 + j] * qdd[j])
                .sum::<f64>()
                + s.coriolis[r]
                - s.gravity[r]
        };
        Some(([row(0), row(1), row(2)], row(3)))
    }

    /// One RK4 step of the servoed dynamics from (q, q̇), whose accelerations `a1` the caller
    /// has already evaluated (for the contact check).
    fn rk4(
        &mut self,
        q: &[f64],
        qd: &[f64],
        a1: &[f64],
        h: f64,
        span: (f64, f64),
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let n = self.n;
        let f = |x: &[f64], v: &[f64], me: &mut Self| {
            me.accelerations(x, v, span).map(|(a, p)| {
                me.peak_torque = me.peak_torque.max(p);
                a
            })
        };
        let add = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(x, y)| x + s * y).collect()
        };
        let (q2, v2) = (add(q, qd, 0.5 * h), add(qd, a1, 0.5 * h));
        let a2 = f(&q2, &v2, self)?;
        let (q3, v3) = (add(q, &v2, 0.5 * h), add(qd, &a2, 0.5 * h));
        let a3 = f(&q3, &v3, self)?;
        let (q4, v4) = (add(q, &v3, h), add(qd, &a3, h));
        let a4 = f(&q4, &v4, self)?;
        let qn = (0..n)
            .map(|i| q[i] + h / 6.0 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]))
            .collect();
        let vn = (0..n)
            .map(|i| qd[i] + h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]))
            .collect();
        Some((qn, vn))
    }
}

impl<R: Walker<N>, const N: usize> Plant<N> for SpatialPlant<R, N> {
    fn time(&self) -> f64 {
        self.t
    }

    fn theta(&self) -> f64 {
        self.theta_of(&self.q, &self.qd).0
    }

    fn measured_constant(&self) -> f64 {
        let p = self.views.sagittal_passive;
        let l: f64 = match self.model.borrow_mut().eval(&self.q, &self.qd) {
            Ok(s) => (0..self.n).map(|j| s.mass_matrix[p][j] * self.qd[j]).sum(),
            Err(_) => return f64::NAN,
        };
        0.5 * l * l - self.phase.d(self.theta())
    }

    fn sample(&self, step: usize) -> Sample<N> {
        let (theta, theta_dot) = self.theta_of(&self.q, &self.qd);
        Sample {
            t: self.t,
            theta,
            theta_dot,
            q: self.sagittal(&self.q),
            qd: self.sagittal(&self.qd),
            c: self.measured_constant(),
            step,
        }
    }

    fn step(
        &mut self,
        step: usize,
        theta_minus: f64,
        _c_ctrl: f64,
        trace: &mut Vec<Sample<N>>,
    ) -> Result<Contact, FallReason> {
        let st = self.settings;
        let (lo, hi) = self.phase.range();
        let theta_start = self.theta();
        let span = (theta_start, theta_minus);
        let t0 = self.t;
        self.peak_torque = 0.0;
        let mut report = ContactReport {
            min_normal: f64::INFINITY,
            ..ContactReport::default()
        };
        let c_before;
        let mut count = 0usize;
        loop {
            let (q, qd) = (self.q.clone(), self.qd.clone());
            let (theta, theta_dot) = self.theta_of(&q, &qd);
            if !(lo..=hi).contains(&theta) {
                return Err(FallReason::ThetaOutOfRange { theta });
            }
            if theta_dot < 0.0 {
                return Err(FallReason::FellBackward { theta });
            }
            if q[self.views.lateral_joint].abs() > st.max_roll {
                return Err(FallReason::LateralFell {
                    phi: q[self.views.lateral_joint] + self.views.lateral_rest,
                });
            }
            if self.t - t0 > 5.0 {
                return Err(FallReason::Stalled { time: self.t - t0 });
            }
            // The stance contact at this state.
            let (qdd, peak) = self
                .accelerations(&q, &qd, span)
                .ok_or(FallReason::ControllerUndefined { theta })?;
            self.peak_torque = self.peak_torque.max(peak);
            let (force, yaw) = self
                .contact_wrench(&q, &qd, &qdd)
                .ok_or(FallReason::NumericalFailure)?;
            let tangential = force[0].hypot(force[1]);
            report.min_normal = report.min_normal.min(force[2]);
            if force[2] <= 0.0 {
                return Err(FallReason::Flight { theta });
            }
            let ratio = tangential / force[2];
            report.max_friction = report.max_friction.max(ratio);
            report.max_yaw_moment = report.max_yaw_moment.max(yaw.abs());
            if ratio > st.friction {
                return Err(FallReason::Slipped { ratio });
            }
            if count.is_multiple_of(st.record_every.max(1)) {
                trace.push(self.sample(step));
                self.trace.push(SpatialSample {
                    t: self.t,
                    step,
                    q: q.clone(),
                    qd: qd.clone(),
                    force,
                    yaw_moment: yaw,
                });
            }
            let before = self.swing_point(&q).ok_or(FallReason::NumericalFailure)?;
            let (qn, vn) = self
                .rk4(&q, &qd, &qdd, st.dt, span)
                .ok_or(FallReason::ControllerUndefined { theta })?;
            let after = self.swing_point(&qn).ok_or(FallReason::NumericalFailure)?;
            count += 1;
            let past_middle = 2.0 * theta > theta_start + theta_minus;
            if past_middle && after[2] <= 0.0 && before[2] > 0.0 {
                // Touchdown inside this step: the fraction where the height crosses zero, by
                // the secant on re-integrated sub-steps.
                let (mut a, mut b) = (0.0, 1.0);
                let (mut za, mut zb) = (before[2], after[2]);
                let mut best = (qn, vn, st.dt);
                for _ in 0..40 {
                    let x = (a + (b - a) * za / (za - zb))
                        .clamp(a + 1e-3 * (b - a), b - 1e-3 * (b - a));
                    let (qx, vx) = self
                        .rk4(&q, &qd, &qdd, x * st.dt, span)
                        .ok_or(FallReason::NumericalFailure)?;
                    let z = self.swing_point(&qx).ok_or(FallReason::NumericalFailure)?[2];
                    best = (qx, vx, x * st.dt);
                    if z.abs() < 1e-12 || (b - a) < 1e-12 {
                        break;
                    }
                    if z > 0.0 {
                        (a, za) = (x, z);
                    } else {
                        (b, zb) = (x, z);
                    }
                }
                self.q = best.0;
                self.qd = best.1;
                self.t += best.2;
                c_before = self.measured_constant();
                break;
            }
            self.q = qn;
            self.qd = vn;
            self.t += st.dt;
            if !self.q.iter().chain(&self.qd).all(|v| v.is_finite()) {
                return Err(FallReason::NumericalFailure);
            }
        }
        let (theta_m, theta_dot_m) = self.theta_of(&self.q, &self.qd);
        let imp = self.impact.impact(&self.q, &self.qd).map_err(|e| match e {
            SpatialImpactError::NoCommonMotion(_) => FallReason::SingularImpact,
            _ => FallReason::NumericalFailure,
        })?;
        let admissible = imp.impulse[2] > 0.0 && imp.old_foot_velocity[2] >= -1e-9;
        let impulse_ratio = imp.impulse[0].hypot(imp.impulse[1]) / imp.impulse[2].max(1e-300);
        if imp.impulse[2] > 0.0 && impulse_ratio > st.friction {
            return Err(FallReason::Slipped {
                ratio: impulse_ratio,
            });
        }
        self.q = imp.q.clone();
        self.qd = imp.qd.clone();
        let step_length = imp.contact[0];
        self.impacts.push(imp);
        self.contacts.push(report);
        let (theta_plus, theta_dot_plus) = self.theta_of(&self.q, &self.qd);
        Ok(Contact {
            t: self.t,
            theta_minus: theta_m,
            theta_dot_minus: theta_dot_m,
            theta_plus,
            theta_dot_plus,
            c_before,
            c_after: self.measured_constant(),
            step_length,
            impact_admissible: admissible,
            peak_torque: self.peak_torque,
        })
    }
}
