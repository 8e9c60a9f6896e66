//! `pdac-sim`: the generic simulator behind the `pdac` binary — what it needs of a robot beyond
//! the robot contract `pdac_runtime::Walker` ([`robot`]), the contract on the compiler's tapes
//! for specs compiled at run time ([`tape`]), the reduced and full plants ([`plant`], sagittal and lateral), the sagittal walk
//! ([`walk`]) and the 3-D walk that couples both planes ([`walk3d`]), and the robustness studies
//! ([`study`]).

pub mod plant;
pub mod robot;
pub mod study;
pub mod tape;
pub mod walk;
pub mod walk3d;
