//! `pdac-sim`: the generic simulator behind the `pdac` binary — the robot adapter
//! ([`robot`]), the reduced and full plants ([`plant`], sagittal and lateral), the sagittal walk
//! ([`walk`]) and the 3-D walk that couples both planes ([`walk3d`]), and the robustness studies
//! ([`study`]).

pub mod plant;
pub mod robot;
pub mod study;
pub mod walk;
pub mod walk3d;
