//! The controller before the per-impact speed-up (commit 58017d2): the sagittal and lateral
//! controllers and the coupling as they were, for the in-run baseline of `benches/walk.rs` and
//! the accuracy tests of `tests/controller_accuracy.rs`.
#![allow(dead_code, clippy::all, missing_docs)]

pub mod coupling;
pub mod lateral;
pub mod sagittal;
