//! `pdac-sim`: the generic simulator behind the `pdac` binary. It walks any robot through the
//! robot contracts of `pdac-runtime` — `Walker` for the sagittal robot, `LateralWalker` for a
//! lateral one in the CIPM form — and names none: the library does not depend on
//! `pdac-generated` (the binary does, through the default feature `builtin-robots`).
//!
//! - [`robot`]: what it needs of a robot beyond the contract, computed from it;
//! - [`tape`], [`tape_lateral`]: the contracts on the compiler's tapes, for specs compiled at
//!   run time;
//! - [`plant`]: the reduced and full plants, sagittal and lateral;
//! - [`walk`]: the sagittal walk; [`walk3d`]: the 3-D walk that couples both planes;
//! - [`study`]: the robustness studies.

pub mod plant;
pub mod robot;
pub mod study;
pub mod tape;
pub mod tape_lateral;
pub mod walk;
pub mod walk3d;
