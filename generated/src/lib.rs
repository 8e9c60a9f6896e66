//! `pdac-generated` will hold the code pdac emits for each robot shipped in `robots/`, one module
//! a robot, committed and reviewed, with a test in `pdac-tests` that regenerates it and fails on
//! any difference.
//!
//! Nothing is emitted yet: the emitter arrives with issue 3.
#![no_std]
