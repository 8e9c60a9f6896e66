//! Servo laws that hold the active joints on the interlock, `no_std` and allocation-free.
//!
//! The paper drives the active joints with velocity servos that track θ̇ᵢᵈ (Eqs. 13-16, in
//! [`crate::sagittal::desired_joint_velocities`]). [`computed_torque`] is the alternative the
//! emitted full model allows: feedback linearisation of the interlock as a virtual constraint.
//! With the passive joint p, θ measured from it (q_p = f_p(θ)) and the error of each active
//! joint a from the interlock, y_a = q_a − f_a(θ), it chooses the torques τ_a that make
//! ÿ_a = −K_p y_a − K_d ẏ_a exactly for the model M(q)q̈ + C(q,q̇)q̇ − G(q) = τ (Eq. 3, τ_p = 0):
//!
//! - θ̇ = q̇_p / f_p′, ẏ_a = q̇_a − f_a′ θ̇, and θ̈ = (q̈_p − f_p″ θ̇²)/f_p′;
//! - ÿ_a = v_a gives q̈_a = r_a + s_a q̈_p with s_a = f_a′/f_p′ and
//!   r_a = v_a + θ̇² (f_a″ − s_a f_p″);
//! - the passive row, Σⱼ M_pj q̈ⱼ = −h_p (h = C q̇ − G), then fixes
//!   q̈_p = −(h_p + Σ_a M_pa r_a)/(M_pp + Σ_a M_pa s_a);
//! - and τ_a = Σⱼ M_aj q̈ⱼ + h_a.
//!
//! On the interlock (y = ẏ = 0) the robot then moves exactly as the reduced model says: the
//! passive row is the reduced dynamics of Eqs. 7-12, and the PDAC constant is conserved. Off it
//! (after an impact) the errors decay with the closed loop's poles.

use crate::model::{FullModel, ReducedModel};

/// The feedback gains of [`computed_torque`]: ÿ = −K_p y − K_d ẏ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComputedTorqueGains {
    /// K_p (s⁻²).
    pub kp: f64,
    /// K_d (s⁻¹).
    pub kd: f64,
}

impl ComputedTorqueGains {
    /// Critically damped gains of bandwidth ω (rad/s): K_p = ω², K_d = 2ω.
    pub fn critically_damped(omega: f64) -> Self {
        ComputedTorqueGains {
            kp: omega * omega,
            kd: 2.0 * omega,
        }
    }
}

/// The computed-torque servo's joint torques at (q, q̇) (see the module doc); τ_p = 0. `theta`
/// is θ of q (the walker's `theta_of_q`). `None` if the state is not finite or the passive row
/// is singular (M_pp + Σ M_pa s_a = 0).
pub fn computed_torque<F, P, const N: usize>(
    full: &F,
    phase: &P,
    passive: usize,
    q: &[f64; N],
    qd: &[f64; N],
    theta: f64,
    gains: ComputedTorqueGains,
) -> Option<[f64; N]>
where
    F: FullModel<N>,
    P: ReducedModel<N>,
{
    if passive >= N || !theta.is_finite() {
        return None;
    }
    let (f, d1, d2) = (
        phase.q(theta),
        phase.dq_dtheta(theta),
        phase.d2q_dtheta2(theta),
    );
    let fp1 = d1[passive];
    if fp1 == 0.0 || !fp1.is_finite() {
        return None;
    }
    let theta_dot = qd[passive] / fp1;
    let (m, g, c) = full.dynamics(q, qd);
    let mut r = [0.0; N];
    let mut s = [0.0; N];
    for a in 0..N {
        if a == passive {
            continue;
        }
        let y = q[a] - f[a];
        let yd = qd[a] - d1[a] * theta_dot;
        let v = -gains.kp * y - gains.kd * yd;
        s[a] = d1[a] / fp1;
        r[a] = v + theta_dot * theta_dot * (d2[a] - s[a] * d2[passive]);
    }
    let mut num = -(c[passive] - g[passive]);
    let mut den = m[passive][passive];
    for a in 0..N {
        if a != passive {
            num -= m[passive][a] * r[a];
            den += m[passive][a] * s[a];
        }
    }
    if den == 0.0 || !(num / den).is_finite() {
        return None;
    }
    let qdd_p = num / den;
    let mut qdd = [0.0; N];
    for a in 0..N {
        qdd[a] = if a == passive {
            qdd_p
        } else {
            r[a] + s[a] * qdd_p
        };
    }
    let mut tau = [0.0; N];
    for a in 0..N {
        if a == passive {
            continue;
        }
        let mut t = c[a] - g[a];
        for j in 0..N {
            t += m[a][j] * qdd[j];
        }
        tau[a] = t;
    }
    tau.iter().all(|t| t.is_finite()).then_some(tau)
}
