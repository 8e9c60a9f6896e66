//! The bent-knee spatial robot (`robots/gorilla2/spatial-bent.toml`): its target offsets and
//! balance against the compiler's centre of mass, its lateral pendulum read in the offset pose,
//! and the swing foot's height task ending the step where the sagittal controller planned it.

use pdac_codegen::dynamics::Dynamics;
use pdac_codegen::sym::{Tape, default_values};
use pdac_sim::walk_spatial::SpatialRobot;

mod common;

fn robot() -> SpatialRobot {
    common::robot("spatial-bent.toml")
}

/// The centre of mass at q, from the compiler's first moment and total mass (not G).
fn com(spatial: &SpatialRobot) -> impl FnMut(&[f64]) -> [f64; 3] {
    let mut arena = pdac_codegen::sym::Arena::new();
    let d = Dynamics::derive(&mut arena, &spatial.tree, &spatial.options);
    let mut outs: Vec<_> = d.first_moment.to_vec();
    outs.push(d.total_mass);
    let tape = Tape::new(&arena, &outs);
    let mut values = default_values(&arena);
    let q_syms = d.q.clone();
    move |q: &[f64]| {
        for (s, v) in q_syms.iter().zip(q) {
            values[s.index()] = Some(*v);
        }
        let o = tape.eval(&values).unwrap();
        [o[0] / o[3], o[1] / o[3], o[2] / o[3]]
    }
}

#[test]
fn the_balance_keeps_the_centre_of_mass_over_the_straight_robots() {
    let spatial = robot();
    let n = spatial.offsets.len();
    assert!(spatial.offsets.iter().any(|b| *b != 0.0));
    let mut com = com(&spatial);
    let (bent, straight) = (com(&spatial.offsets), com(&vec![0.0; n]));
    assert!(
        (bent[0] - straight[0]).abs() < 1e-9,
        "x_c bent {} straight {}",
        bent[0],
        straight[0]
    );
    // The bend lowers the centre of mass.
    assert!(bent[2] < straight[2] - 1e-3);
}

#[test]
fn the_lateral_pendulum_is_read_in_the_offset_pose() {
    let spatial = robot();
    let mut com = com(&spatial);
    let mut pose = spatial.offsets.clone();
    pose[spatial.views.lateral_joint] = 0.0;
    let c = com(&pose);
    // The roll joint is the root, at the contact: l₀ and φᵣ are the centre of mass's distance
    // from its axis and its angle from the vertical, toward the swing foot (+y).
    let (l0, rest) = (c[1].hypot(c[2]), c[1].atan2(c[2]));
    assert!(
        (spatial.cipm.l0 - l0).abs() < 1e-9,
        "{} {l0}",
        spatial.cipm.l0
    );
    assert!((spatial.cipm.rest - rest).abs() < 1e-9);
    assert!((spatial.views.lateral_rest - rest).abs() < 1e-9);
    assert!(spatial.cipm.inertia > 0.0);
}

#[test]
fn the_swing_foots_height_task_ends_the_step_at_the_planned_angle() {
    let w = common::placed_walk(&robot(), 1);
    assert!(w.fell.is_none(), "{:?}", w.fell);
    let (got, planned) = (w.steps[0].theta_minus, w.planned_theta_minus[0]);
    assert!(
        (got - planned).abs() < 1e-3,
        "touchdown at θ = {got}, planned θ⁻ = {planned}"
    );
    // The placement chose an opening for the contact.
    assert_eq!(w.openings.len(), 1);
    assert!(w.placements[0].eps.is_finite());
}
