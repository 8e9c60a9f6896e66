//! Snapshots of the derived equations, for review (`cargo insta review` after a change; CI runs
//! with `INSTA_UPDATE=no`). For the reference robot the report shows M_s = E₁ + E₂cos(γ − θ)
//! and G_s = E₃ + E₄ sin θ (Eqs. 24-27, γ = pitch_hip_trunk), and in D the term
//! `(…)*theta` whose coefficient holds E₂E₄·sin γ/2: Eq. (29) prints it as sin(γθ)/2, a misprint.

use pdac_codegen::compile::compile_file;

use crate::common::root;

#[test]
fn gorilla2_sagittal_report() {
    let c = compile_file(&root().join("robots/gorilla2/sagittal.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    insta::assert_snapshot!(pdac_codegen::report::report(&c));
}
