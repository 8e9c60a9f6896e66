//! The computed-torque servo (`pdac_runtime::servo::computed_torque`) against independent
//! facts: with its torques the full model's accelerations (solved here, from the emitted M, C, G)
//! keep the interlock, ÿ = −K_p y − K_d ẏ for every active joint, and on the interlock the
//! passive motion is the reduced model's, d(M(θ)θ̇)/dt = G(θ) (the momentum form of Eqs. 7-12),
//! with M′ by central differences of the emitted M(θ).

use pdac_runtime::servo::{ComputedTorqueGains, computed_torque};
use pdac_runtime::{FullModel, ReducedModel, Walker};
use proptest::prelude::*;

/// q̈ of the full model under τ: M q̈ = τ − C q̇ + G.
fn accelerations<F: FullModel<N>, const N: usize>(
    full: &F,
    q: &[f64; N],
    qd: &[f64; N],
    tau: &[f64; N],
) -> [f64; N] {
    let (m, g, c) = full.dynamics(q, qd);
    let mut rhs = [0.0; N];
    for i in 0..N {
        rhs[i] = tau[i] - c[i] + g[i];
    }
    let mut a = m;
    assert!(pdac_runtime::linalg::solve(&mut a, &mut rhs));
    rhs
}

/// The closed loop ÿ = −K_p y − K_d ẏ and, on the interlock, the reduced dynamics.
fn check<W: Walker<N>, const N: usize>(
    robot: &W,
    theta: f64,
    theta_dot: f64,
    dq: &[f64; N],
    dqd: &[f64; N],
) -> Result<(), TestCaseError> {
    let gains = ComputedTorqueGains::critically_damped(25.0);
    let phase = robot.phase();
    let p = robot.passive();
    let (f, d1) = (phase.q(theta), phase.dq_dtheta(theta));
    let mut q = f;
    let mut qd = [0.0; N];
    for i in 0..N {
        qd[i] = d1[i] * theta_dot;
        if i != p {
            q[i] += dq[i];
            qd[i] += dqd[i];
        }
    }
    let th = robot.theta_of_q(&q);
    prop_assert!((th - theta).abs() < 1e-12);
    let full = robot.full();
    let tau = computed_torque(&full, &phase, p, &q, &qd, th, gains).unwrap();
    prop_assert_eq!(tau[p], 0.0);
    let qdd = accelerations(&full, &q, &qd, &tau);
    let d2 = phase.d2q_dtheta2(th);
    let td = qd[p] / d1[p];
    let tdd = (qdd[p] - d2[p] * td * td) / d1[p];
    for a in 0..N {
        if a == p {
            continue;
        }
        let y = q[a] - f[a];
        let yd = qd[a] - d1[a] * td;
        let ydd = qdd[a] - d2[a] * td * td - d1[a] * tdd;
        let want = -gains.kp * y - gains.kd * yd;
        prop_assert!(
            (ydd - want).abs() < 1e-7 * (1.0 + want.abs()),
            "joint {}: {} vs {}",
            a,
            ydd,
            want
        );
    }
    if dq.iter().chain(dqd).all(|v| *v == 0.0) {
        // d(Mθ̇)/dt = M θ̈ + M′ θ̇² = G on the interlock.
        let h = 1e-6;
        let m_prime = (phase.m(theta + h) - phase.m(theta - h)) / (2.0 * h);
        let lhs = phase.m(theta) * tdd + m_prime * td * td;
        let g = phase.g(theta);
        prop_assert!((lhs - g).abs() < 1e-6 * (1.0 + g.abs()), "{} vs {}", lhs, g);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn reference_robot_keeps_the_interlock(
        theta in -0.3f64..0.3,
        theta_dot in -2.0f64..2.0,
        dq in prop::array::uniform3(-0.05f64..0.05),
        dqd in prop::array::uniform3(-0.5f64..0.5),
        on in any::<bool>(),
    ) {
        let robot = pdac_generated::gorilla2_sagittal::Robot::default();
        let (dq, dqd) = if on { ([0.0; 3], [0.0; 3]) } else { (dq, dqd) };
        check(&robot, theta, theta_dot, &dq, &dqd)?;
    }

    #[test]
    fn compass_keeps_the_interlock_on_a_slope(
        theta in -0.25f64..0.25,
        theta_dot in -2.0f64..2.0,
        dq in prop::array::uniform2(-0.05f64..0.05),
        dqd in prop::array::uniform2(-0.5f64..0.5),
        on in any::<bool>(),
    ) {
        let mut robot = pdac_generated::compass::Robot::default();
        robot.set_parameter("beta", -0.05).unwrap();
        let (dq, dqd) = if on { ([0.0; 2], [0.0; 2]) } else { (dq, dqd) };
        check(&robot, theta, theta_dot, &dq, &dqd)?;
    }
}
