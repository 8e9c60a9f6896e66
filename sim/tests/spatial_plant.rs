//! The spatial plant (`pdac_sim::plant::spatial`) on the reference robot in 3-D: the stance
//! contact's force it reports is the one Newton's law gives from the centre of mass's motion
//! (m (c̈ − g), c̈ by central differences of the compiler's centre of mass along the integrated
//! trajectory), and a step ends at the swing foot's touchdown with the 3-D impact.

use pdac_codegen::dynamics::Dynamics;
use pdac_codegen::sym::{Tape, default_values};
use pdac_generated::gorilla2_lateral::Robot as Lateral;
use pdac_generated::gorilla2_sagittal::Robot as Sagittal;
use pdac_sim::plant::spatial::SpatialSettings;
use pdac_sim::walk::{Command, WalkOptions};
use pdac_sim::walk_spatial::{SpatialLateral, walk_spatial};

mod common;

#[test]
fn the_contact_force_is_newtons_and_a_step_ends_at_touchdown() {
    let spatial = common::robot("spatial.toml");
    let (tree, opts) = (spatial.tree.clone(), spatial.options);
    let settings = SpatialSettings {
        record_every: 1,
        ..SpatialSettings::default()
    };
    let cmd = Command {
        steps: 1,
        ..Command::default()
    };
    let w = walk_spatial(
        &Sagittal::default(),
        &spatial,
        None::<SpatialLateral<'_, Lateral>>,
        &cmd,
        &WalkOptions::default(),
        settings,
        Some((-0.13, 0.0)),
        |_| {},
    )
    .unwrap();
    assert!(w.fell.is_none(), "{:?}", w.fell);
    let step = &w.steps[0];
    assert!(step.theta_minus > 0.0 && step.step_length > 0.0, "{step:?}");
    assert_eq!(w.impacts.len(), 1);
    assert!(
        w.impacts[0].impulse[2] > 0.0,
        "the ground pushes at the impact"
    );

    // The centre of mass by the compiler, on its own tape.
    let mut arena = pdac_codegen::sym::Arena::new();
    let d = Dynamics::derive(&mut arena, &tree, &opts);
    let mut outs: Vec<_> = d.first_moment.to_vec();
    outs.push(d.total_mass);
    let tape = Tape::new(&arena, &outs);
    let mut values = default_values(&arena);
    let mut com = |q: &[f64]| {
        for (s, v) in d.q.iter().zip(q) {
            values[s.index()] = Some(*v);
        }
        let o = tape.eval(&values).unwrap();
        ([o[0] / o[3], o[1] / o[3], o[2] / o[3]], o[3])
    };
    let dt = settings.dt;
    let s = &w.spatial_trace;
    assert!(s.len() > 100);
    let mut checked = 0;
    for k in 1..s.len() - 1 {
        let ((cm, m), (c0, _), (cp, _)) = (com(&s[k - 1].q), com(&s[k].q), com(&s[k + 1].q));
        if (s[k + 1].t - s[k].t - dt).abs() > 1e-12 || (s[k].t - s[k - 1].t - dt).abs() > 1e-12 {
            continue;
        }
        let acc: Vec<f64> = (0..3)
            .map(|i| (cp[i] - 2.0 * c0[i] + cm[i]) / (dt * dt))
            .collect();
        let newton = [m * acc[0], m * acc[1], m * (acc[2] + 9.81)];
        for (i, (f, want)) in s[k].force.iter().zip(newton).enumerate() {
            assert!(
                (f - want).abs() < 1e-5 * 9.81 * m,
                "F[{i}] at t = {}: {f} against m(c̈ − g) = {want}",
                s[k].t
            );
        }
        checked += 1;
    }
    assert!(checked > 100, "{checked} states checked");
}

/// The lateral plane on the spatial plant, driven by the foot placement (Eq. 77 on the swing
/// hip roll): each decision's predicted interval to the next contact is the lateral interval
/// the plant then takes, within 5 % once the start's transient has passed, and the walk takes
/// its first seven steps (without the placement it falls in its fifth).
#[test]
fn the_lateral_placement_times_the_next_contact() {
    let w = common::placed_walk(&common::robot("spatial.toml"), 7);
    assert!(w.fell.is_none(), "{:?}", w.fell);
    assert_eq!(w.placements.len(), 7);
    for k in 2..=6 {
        let (predicted, taken) = (w.placements[k - 1].period, w.steps[k].period);
        assert!(
            (predicted - taken).abs() < 0.05 * taken,
            "decision {k}: predicted {predicted} s, taken {taken} s"
        );
    }
    // Every contact is a genuine one: the foot comes down, the ground pushes.
    for (c, imp) in w.contacts.iter().zip(&w.impacts) {
        assert!(c.min_normal > 0.0 && c.min_clearance > 0.0 && imp.impulse[2] > 0.0);
    }
}
