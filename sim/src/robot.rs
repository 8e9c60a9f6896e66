//! What the simulator needs of a robot beyond the robot contract ([`Walker`], emitted by the
//! compiler for every spec that walks): the step angle of a commanded step length (the
//! runtime's [`step_angle`]) and the fall check's reference height of the centre of mass — all
//! computed from the contract, nothing written for one robot.

pub use pdac_runtime::Walker;

pub use pdac_runtime::controller::step_angle;

/// The height of the centre of mass above the stance contact at θ on the interlock.
pub fn com_height_at<R: Walker<N>, const N: usize>(robot: &R, theta: f64) -> f64 {
    let q = pdac_runtime::ReducedModel::q(&robot.phase(), theta);
    robot.center_of_mass(&q)[2] - robot.stance_contact(&q)[2]
}
