//! The reduced plant: the target dynamics θ̇ = F(θ) of the phase (Eq. 11) between contacts and
//! the reduced impact map at contact (Eqs. 38-40) — the paper's own model of the walk.
//!
//! Integrated in the momentum form θ̇ = P/M(θ), Ṗ = G(θ) (P = M(θ)θ̇; differentiating
//! C = ½P² − D(θ) with D′ = M·G gives Ṗ = G), which has C as its first integral, starts from
//! rest without the square root's non-uniqueness at a turning point, and lets a motion that
//! lacks the energy to get over the top turn back (a fall, not a NaN). Fixed-step RK4 with the
//! contact located by bisection on the last step. At contact θ⁺ and the gain H come from the
//! emitted `impact` map (the paper's H_s, or the exact gain on the interlock), θ̇⁺ = H θ̇⁻ and
//! C⁺ = ½(M(θ⁺)θ̇⁺)² − D(θ⁺) (Eq. 40).

use pdac_runtime::ReducedModel;

use super::integrate::step_to_event;
use super::{Contact, FallReason, Plant, Sample};
use crate::robot::Walker;

/// Which impact gain the reduced plant (and the stabiliser) uses: the runtime's.
pub use pdac_runtime::controller::{ImpactGain, rigid_gain};

/// The reduced plant of a robot.
#[derive(Debug, Clone)]
pub struct ReducedPlant<R: Walker<N>, const N: usize> {
    robot: R,
    phase: R::Phase,
    /// The impact gain used at contact.
    pub gain: ImpactGain,
    /// The RK4 step (s).
    pub dt: f64,
    /// Record every this many integration steps.
    pub record_every: usize,
    /// The longest a step may take (s).
    pub max_step_time: f64,
    t: f64,
    theta: f64,
    p: f64,
}

impl<R: Walker<N>, const N: usize> ReducedPlant<R, N> {
    /// A plant at θ with velocity θ̇ at time 0.
    pub fn new(robot: R, theta: f64, theta_dot: f64) -> Self {
        let phase = robot.phase();
        let p = phase.m(theta) * theta_dot;
        ReducedPlant {
            robot,
            phase,
            gain: ImpactGain::Paper,
            dt: 1e-3,
            record_every: 1,
            max_step_time: 10.0,
            t: 0.0,
            theta,
            p,
        }
    }

    /// θ̇ of the current state.
    pub fn theta_dot(&self) -> f64 {
        self.p / self.phase.m(self.theta)
    }

    fn rhs(phase: &R::Phase) -> impl FnMut(&[f64; 2]) -> Option<[f64; 2]> + '_ {
        move |x: &[f64; 2]| {
            let m = phase.m(x[0]);
            if m.is_nan() || m <= 0.0 {
                return None;
            }
            Some([x[1] / m, phase.g(x[0])])
        }
    }
}

impl<R: Walker<N>, const N: usize> Plant<N> for ReducedPlant<R, N> {
    fn time(&self) -> f64 {
        self.t
    }
    fn theta(&self) -> f64 {
        self.theta
    }
    fn measured_constant(&self) -> f64 {
        0.5 * self.p * self.p - self.phase.d(self.theta)
    }
    fn sample(&self, step: usize) -> Sample<N> {
        let td = self.theta_dot();
        let dq = self.phase.dq_dtheta(self.theta);
        let mut qd = [0.0; N];
        for i in 0..N {
            qd[i] = dq[i] * td;
        }
        Sample {
            t: self.t,
            theta: self.theta,
            theta_dot: td,
            q: self.phase.q(self.theta),
            qd,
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
        let (lo, hi) = self.phase.range();
        let t0 = self.t;
        let mut x = [self.theta, self.p];
        let mut n = 0usize;
        let phase = self.phase.clone();
        let mut f = Self::rhs(&phase);
        let mut flight = super::FlightWatch::new(self.robot.parameter("g").unwrap_or(9.81));
        flight.check_state(&self.robot, &phase, x[0], x[1] / phase.m(x[0]))?;
        loop {
            if x[0] >= theta_minus {
                break;
            }
            let y = step_to_event(&x, self.dt, &mut f, |s| s[0] - theta_minus)
                .ok_or(FallReason::NumericalFailure)?;
            self.t += y.h;
            x = y.x;
            if y.event {
                break;
            }
            self.theta = x[0];
            self.p = x[1];
            n += 1;
            if n.is_multiple_of(self.record_every) {
                trace.push(self.sample(step));
            }
            if x[1] <= 0.0 {
                return Err(FallReason::FellBackward { theta: x[0] });
            }
            if x[0] < lo || x[0] > hi {
                return Err(FallReason::ThetaOutOfRange { theta: x[0] });
            }
            let q = phase.q(x[0]);
            let height = self.robot.center_of_mass(&q)[2] - self.robot.stance_contact(&q)[2];
            flight.push(height, self.dt, x[0])?;
            if self.t - t0 > self.max_step_time {
                return Err(FallReason::Stalled { time: self.t - t0 });
            }
        }
        self.theta = x[0];
        self.p = x[1];
        if self.t - t0 < super::MIN_STEP_INTEGRATION_STEPS * self.dt {
            return Err(FallReason::StepTooShort { time: self.t - t0 });
        }
        trace.push(self.sample(step));
        let c_before = self.measured_constant();
        let td_minus = self.theta_dot();
        let (theta_plus, h) = self.gain.at(&self.robot, self.theta);
        let td_plus = h * td_minus;
        let q_minus = self.phase.q(self.theta);
        let step_length = self.robot.step_length(&q_minus);
        let theta_minus_reached = self.theta;
        self.theta = theta_plus;
        self.p = self.phase.m(theta_plus) * td_plus;
        let c_after = self.measured_constant();
        if !(c_after.is_finite() && self.p.is_finite()) {
            return Err(FallReason::NumericalFailure);
        }
        trace.push(self.sample(step + 1));
        Ok(Contact {
            t: self.t,
            theta_minus: theta_minus_reached,
            theta_dot_minus: td_minus,
            theta_plus,
            theta_dot_plus: td_plus,
            c_before,
            c_after,
            step_length,
            impact_admissible: true,
            peak_torque: 0.0,
        })
    }
}
