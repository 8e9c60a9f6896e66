//! `pdac-sim`: the generic simulator behind the `pdac` binary. It walks any robot through the
//! robot contracts of `pdac-runtime` — `Walker` for the sagittal robot, `LateralWalker` for a
//! lateral one in the CIPM form — and names none: the library does not depend on
//! `pdac-generated` (the binary does, through the default feature `builtin-robots`).
//!
//! - [`robot`]: what it needs of a robot beyond the contract, computed from it;
//! - [`tape`], [`tape_lateral`]: the contracts on the compiler's tapes, for specs compiled at
//!   run time;
//! - [`plant`]: the reduced and full plants, sagittal and lateral, and the spatial plant of the
//!   whole robot in 3-D;
//! - [`walk`]: the sagittal walk; [`walk3d`]: the 3-D walk that couples both planes;
//!   [`walk_spatial`]: the sagittal gait on the spatial plant;
//! - [`spatial_impact`]: the rigid 3-D impact and the relabelling of the legs;
//! - [`study`]: the robustness studies;
//! - [`separation`]: the paper's separation assumption measured on a spatial model along a gait.

//! # Example
//!
//! Any robot from its spec: the kneeless walker of `examples/build-rs-walker`, compiled now and
//! walked on the compiler's tapes. Its gait is designed for the paper's command
//! (Tᵈ = 0.7 s, λᵈ = 0.15 m), and its reduced plant settles on it.
//!
//! ```
//! use pdac_sim::tape::TapeWalker;
//! use pdac_sim::walk::{Command, PlantKind, WalkOptions, design, walk};
//!
//! let compiled = pdac_codegen::compile::compile_file(std::path::Path::new(
//!     "../examples/build-rs-walker/robot/walker.toml",
//! ))?;
//! let robot = TapeWalker::<2>::new(&compiled)?;
//! let cmd = Command { steps: 12, ..Command::default() };
//! let (designed, _) = design(&robot, &cmd, true)?;
//! let w = walk(&designed, PlantKind::Reduced, &cmd, &WalkOptions::default())?;
//! let last = w.steps.last().expect("steps");
//! assert!(w.fell.is_none() && w.steps.len() == 12);
//! assert!((last.step_length - 0.15).abs() < 1e-3 && (last.period - 0.7).abs() < 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

pub mod assess;
pub mod plant;
pub mod robot;
pub mod separation;
pub mod spatial_impact;
pub mod study;
pub mod tape;
pub mod tape_lateral;
pub mod walk;
pub mod walk3d;
pub mod walk_spatial;
