//! What the simulator needs of a robot beyond the robot contract ([`Walker`], emitted by the
//! compiler for every spec that walks): the step angle of a commanded step length, the start's
//! reference height of the centre of mass — all computed from the contract, nothing written for
//! one robot.

pub use pdac_runtime::Walker;
use pdac_runtime::roots::brent;

/// The emitted reference robot `gorilla2_sagittal` (paper Fig. 3), for the studies and the 3-D
/// walk, which are still the reference robot's.
pub type Gorilla2 = pdac_generated::gorilla2_sagittal::Robot;

/// The step angle θ⁻ of a commanded step length λ: the root of the swing contact's horizontal
/// offset from the stance contact on the interlock, λ(θ) = λᵈ (Eq. 43 for any geometry; the
/// paper's θ̂ = asin(λ/(2l₁)) for two equal straight legs). Searched on the phase's range above
/// the θ where λ(θ) changes sign (the legs pass each other) on a 256-interval grid, refined by
/// Brent's method. `None` if no θ in the range makes that step.
pub fn step_angle<R: Walker<N>, const N: usize>(robot: &R, lambda: f64) -> Option<f64> {
    if !(lambda.is_finite() && lambda > 0.0) {
        return None;
    }
    let phase = robot.phase();
    let (lo, hi) = pdac_runtime::ReducedModel::range(&phase);
    let r = |t: f64| {
        let v = robot.step_length_at(t) - lambda;
        v.is_finite().then_some(v)
    };
    const K: usize = 256;
    let at = |i: usize| lo + (hi - lo) * i as f64 / K as f64;
    // From the top of the range down, the first interval where λ(θ) − λᵈ changes sign.
    let mut upper = (at(K), r(at(K))?);
    if upper.1 == 0.0 {
        return Some(upper.0);
    }
    for i in (0..K).rev() {
        let t = at(i);
        let v = r(t)?;
        if v == 0.0 {
            return Some(t);
        }
        if v.signum() != upper.1.signum() {
            return brent(r, t, upper.0, 1e-15).ok();
        }
        upper = (t, v);
    }
    None
}

/// The height of the centre of mass above the stance contact at θ on the interlock.
pub fn com_height_at<R: Walker<N>, const N: usize>(robot: &R, theta: f64) -> f64 {
    let q = pdac_runtime::ReducedModel::q(&robot.phase(), theta);
    robot.center_of_mass(&q)[2] - robot.stance_contact(&q)[2]
}
