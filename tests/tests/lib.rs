//! Cross-crate tests of pdac, one binary with a module per area.

mod common;
mod golden;
mod paper;
mod properties;
