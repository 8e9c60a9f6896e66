//! `pdac-generated`: the code pdac emits for each robot shipped in `robots/`, one module a
//! robot, committed and reviewed. Regenerate with `pdac codegen` (the command is in each
//! module's header); the test `generated_code_is_fresh` in `pdac-tests` fails when a module is
//! stale, and rewrites it when run outside CI.
#![no_std]

// Emitted code is formatted by prettyplease, and the staleness test compares it byte for byte.
#[rustfmt::skip]
pub mod gorilla2_sagittal;
#[rustfmt::skip]
pub mod gorilla2_lateral;
#[rustfmt::skip]
pub mod compass;
#[rustfmt::skip]
pub mod rabbit;
