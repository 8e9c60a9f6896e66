//! `pdac-macros`: the `robot!` procedural macro, which compiles a robot spec at compile time and
//! expands to the module pdac emits for it, in place.
//!
//! The macro is thin, in the manner of `pest_derive`: it hands its tokens to `expand::robot` (a
//! normal function on `proc_macro2` tokens, unit-tested without a compiler), which reads the spec,
//! runs `pdac-codegen` (`compile` then `emit`) and returns the emitted items.
//!
//! # Forms
//!
//! ```ignore
//! mod gorilla {
//!     // A spec file: its `[robot].urdf` is relative to the spec file, as everywhere in pdac.
//!     pdac_macros::robot!(path = "robots/gorilla2/sagittal.toml");
//! }
//!
//! mod pendulum {
//!     // An inline spec: the full TOML text of a spec, `[robot]` included; its `urdf` is
//!     // looked up like `path` below.
//!     pdac_macros::robot!(spec = r#"
//!         [robot]
//!         name = "pendulum"
//!         urdf = "robots/pendulum.urdf"
//!         # ... [theta], [interlock], as in any spec file
//!     "#);
//! }
//! ```
//!
//! The arguments are `key = "string literal"` pairs: exactly one of `path` or `spec`, and
//! optionally `inertia = "strict" | "as-given" | "balance"`, what to do with the URDF's inertia
//! tensors that no rigid body has (over the spec's `[robot].inertia`; see
//! `pdac_codegen::InertiaPolicy`). The URDF's warnings (content the dynamics does not read,
//! tensors kept or balanced) cannot be printed by a macro on stable Rust: `pdac derive --robot`
//! shows them. A relative
//! path (`path`, or the `urdf` of an inline spec) is looked up in the calling crate's
//! `CARGO_MANIFEST_DIR` first and then in the folder of the source file that calls `robot!`
//! (the way `include_str!` resolves paths); the first that exists is used.
//!
//! # Expansion
//!
//! The emitted items (`Params`, `Robot` with its `pdac_runtime::FullModel` impl, a `Phase…`
//! struct a phase with its `pdac_runtime::ReducedModel` impl, …) appear where the macro is
//! called, so that a robot usually gets a module of its own; the calling crate needs
//! `pdac-runtime` as a dependency, and nothing of the compiler. The emitted header (the `//!`
//! table of operation counts) is dropped. The expansion also holds
//! `const _: &[u8] = ::core::include_bytes!("…");` for the spec file and the URDF, so that
//! cargo rebuilds the crate when either changes.
//!
//! # Errors
//!
//! Every error is one `compile_error!` at the token it is about, and nothing else is expanded.
//! No stub item is needed: rustc reports no unresolved names for the items a failed macro call
//! would have defined, so users see the one error (the `fail_*` cases of `tests/ui` check it).
//!
//! | mistake | where | message |
//! |---|---|---|
//! | unknown key | the key | ``unknown argument `pth` (did you mean `path`?): robot! takes …`` |
//! | key given twice, or both `path` and `spec` | the second key | ``` `path` is given twice ``` |
//! | an unknown `inertia` policy | the value | `unknown inertia policy 'loose' (expected strict, as-given or balance)` |
//! | a value that is not a string literal | the value | `expected string literal` |
//! | no argument | the call | ``robot! needs `path = "<spec file>"` or `spec = "<spec text>"` `` |
//! | spec file not found | the path | ``cannot find the robot spec `x.toml`: neither `$CARGO_MANIFEST_DIR/x.toml` nor `src/x.toml` exists`` |
//! | spec file unreadable | the path | ``cannot read the robot spec `x.toml`: <the OS's reason>`` |
//! | problems of a spec file | the path | `x.toml:16:1: unknown joint 'knee' (the URDF's joints: …)` |
//! | problems of an inline spec | the literal | `<spec>:13:23: unexpected end of expression` |
//! | the emitter fails | the literal | `cannot emit the robot's code: …` |
//!
//! A spec's problems are all reported, one line each, `<name>:line:col: message` (or
//! `<name>: message` for a problem of the whole spec, such as an unreadable URDF); `<name>` is
//! the path as written, or `<spec>` for an inline spec. For an inline spec, line 1 is the line of
//! the opening quote, and columns count the characters of the string's value: stable Rust
//! cannot point inside a string literal, hence the line and column. Paths in messages are shown
//! relative to `CARGO_MANIFEST_DIR` (or to the calling file's folder), never absolute.

#![deny(missing_docs)]

use std::path::PathBuf;

mod expand;

/// Compile a robot spec at compile time and expand to its emitted model. See the
/// [crate documentation](crate) for the forms, the expansion and the errors.
#[proc_macro]
pub fn robot(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    let cx = expand::Context {
        manifest_dir: std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from),
        call_file: proc_macro::Span::call_site().local_file(),
    };
    expand::robot(input.into(), &cx).into()
}
