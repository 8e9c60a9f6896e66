//! `pdac-macros` will hold the `robot!` procedural macro: a thin layer that reads a robot spec
//! (a path or an inline spec), hands it to `pdac-codegen` at compile time and expands to the
//! emitted module, with errors pointing at the offending token.
//!
//! Nothing is here yet: the interlocking spec and the emitter it needs arrive with issue 3.
