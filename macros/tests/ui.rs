//! The `robot!` macro as users meet it: one expansion that compiles and runs against
//! `pdac-runtime`, and the errors of the usual mistakes, each compared with its `.stderr`
//! (regenerate with `TRYBUILD=overwrite cargo test -p pdac-macros --test ui`, then review).
//!
//! trybuild builds the cases as a crate of its own under `target/tests/trybuild/`, whose
//! `CARGO_MANIFEST_DIR` is there: the cases name their files relative to `tests/ui/`, the folder
//! of the calling file, which is where `robot!` looks second.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.pass("tests/ui/pass_path.rs");
    t.compile_fail("tests/ui/fail_*.rs");
}
