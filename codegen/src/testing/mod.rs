//! Test oracles and fixtures: not a stage of the pipeline, and nothing in it reads them. The
//! tests and benchmarks of the workspace check the compiler against these.
//!
//! - [`impact`]: the numeric model of the foot-contact maps, built from evaluated building
//!   blocks of the full model; the oracle of the impact maps that
//!   [`crate::reduced_impact`] derives and the emitter prints.
//! - [`synthetic`]: synthetic robots (spatial serial chains of any length) for benchmarks and
//!   tests.

pub mod impact;
pub mod synthetic;
