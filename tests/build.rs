//! Emits the full model of spatial golden robots (named parameters, as `pdac codegen` does)
//! into `OUT_DIR`, for `tests/emitted_spatial.rs`, which checks the emitted code, plain and
//! precomputed, against Pinocchio's values. The shipped robots in `generated/` are planar; these
//! have rotated joint frames, oblique axes, full inertia tensors, a branching tree, fixed,
//! continuous and prismatic joints. And a spec whose passive joint is not interlocked affinely
//! (`data/nonaffine/`), for `tests/nonaffine.rs`.

use std::path::PathBuf;

use pdac_codegen::dynamics::{Dynamics, Options};
use pdac_codegen::emit::{EmitInput, emit};

/// (module name, URDF relative to this crate).
const ROBOTS: &[(&str, &str)] = &[
    ("chain6", "data/golden/chain6.urdf"),
    ("tree", "data/tree/tree.urdf"),
];

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    for (name, rel) in ROBOTS {
        println!("cargo::rerun-if-changed={rel}");
        let text = std::fs::read_to_string(rel).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let robot = pdac_codegen::parse_urdf(&text).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let mut arena = pdac_codegen::sym::Arena::new();
        let dynamics = Dynamics::derive(&mut arena, &robot, &Options::default());
        let source = emit(EmitInput {
            robot: name,
            command: "tests/build.rs",
            arena,
            dynamics: &dynamics,
            phases: Vec::new(),
            contacts: Vec::new(),
            rigid: None,
            center_of_mass: None,
            walker: Err("a golden model without a spec".into()),
            lateral: None,
        })
        .unwrap_or_else(|e| panic!("{rel}: {e}"));
        let source = pdac_codegen::build::outer_header(&source);
        std::fs::write(out.join(format!("{name}.rs")), source).expect("write the emitted module");
    }
    // A spec whose passive joint is not affine in theta: the emitted numeric inverse.
    let spec = "data/nonaffine/nonaffine.toml";
    println!("cargo::rerun-if-changed={spec}");
    let source = pdac_codegen::build::generate(std::path::Path::new(spec), "tests/build.rs")
        .unwrap_or_else(|e| panic!("{spec}: {e}"));
    let source = pdac_codegen::build::outer_header(&source);
    std::fs::write(out.join("nonaffine.rs"), source).expect("write the emitted module");
}
