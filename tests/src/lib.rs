//! Cross-crate tests of pdac live in `tests/` of this crate, one binary (`tests/lib.rs`) with a
//! module per area. This library is empty on purpose.
