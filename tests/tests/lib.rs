//! Cross-crate tests of pdac, one binary with a module per area.
// Index loops read like the equations they check (G[k], C[k], J[r][k]).
#![allow(clippy::needless_range_loop)]

mod cipm;
mod common;
mod compass;
mod constrained;
mod coupling;
mod emitted_spatial;
mod generated;
mod golden;
mod impact;
mod lateral;
mod lateral_controller;
mod mimic;
mod nonaffine;
mod paper;
mod properties;
mod rabbit;
mod reduce;
mod reliability;
mod sagittal_controller;
mod servo;
mod shipped;
mod snapshots;
mod spatial;
mod spec_checks;
mod urdf_tolerance;
