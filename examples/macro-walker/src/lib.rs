//! An example of pdac's `robot!` macro: `robot/rod_walker.toml` (a compass-like walker with rod
//! legs, not one of pdac's shipped robots) is compiled where the macro stands, at compile time,
//! into the module [`rod_walker`]; the crate depends on `pdac-runtime` (and the macro) only.
//!
//! The emitted robot implements the robot contract `pdac_runtime::Walker`, so the generic
//! simulator walks it through the library: the gait design solves the slope that makes 0.15 m
//! steps every 0.7 s periodic, and both plants walk 25 steps of it (the full plant with the
//! computed-torque servo, starting on the gait).
//!
//! ```
//! use pdac_example_macro::rod_walker::Robot;
//! use pdac_sim::plant::full::Servo;
//! use pdac_sim::plant::reduced::ImpactGain;
//! use pdac_sim::walk::{Command, PlantKind, WalkOptions, assess, walk};
//!
//! let robot = Robot::default();
//! let cmd = Command::default(); // Tᵈ = 0.7 s, λᵈ = 0.15 m, 25 steps
//! let mut opts = WalkOptions { design_gamma: true, start_on_gait: true, ..WalkOptions::default() };
//! let w = walk(&robot, PlantKind::Reduced, &cmd, &opts).expect("a periodic gait exists");
//! assert!(assess(&w, &opts).reached && w.design.gamma < 0.0); // downhill
//!
//! opts.full.servo = Servo::ComputedTorque;
//! opts.gain = ImpactGain::Exact;
//! let w = walk(&robot, PlantKind::Full, &cmd, &opts).unwrap();
//! assert_eq!(w.steps.len(), 25);
//! assert!(assess(&w, &opts).reached, "{:?}", assess(&w, &opts));
//! ```
#![no_std]
#![deny(missing_docs)]

/// The rod walker, emitted by the `robot!` macro from its spec and URDF.
pub mod rod_walker {
    pdac_macros::robot!(path = "robot/rod_walker.toml");
}
