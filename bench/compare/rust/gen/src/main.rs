//! Writes the URDFs of the comparison and our emitted code for each of them.
//!
//! `pdac-compare-gen REPO_ROOT OUT_DIR` writes, for every robot of the comparison,
//! `OUT_DIR/urdf/NAME.urdf`, `OUT_DIR/emitted/NAME.rs`, `NAME_folded.rs` (every number folded) and
//! `NAME_angles.rs` (named parameters, joint-origin angles folded) (the full model M, G, C(q,q̇)q̇ as
//! `pdac_runtime::FullModel`, emitted by `pdac_codegen::emit::emit` from the same derivation
//! `pdac codegen` uses: symbolic (named) parameters, gravity (0, 0, −9.81)), and
//! `OUT_DIR/emitted/precomputed.rs` and `OUT_DIR/precomputed.txt`: the named models that have a
//! `Robot::precompute` (timed as `NAME_pre`), and `OUT_DIR/manifest.tsv`: one line a robot with its joint names in q order, the time the
//! derivation and emission took, and the emitted functions' operation counts.
//!
//! The paper's 3-link model and the 5-link biped are read from `robots/`; the spatial chains
//! come from `pdac_codegen::testing::synthetic::serial_chain(n, 1)` (joints `j1 … jn` in URDF
//! order).

use std::path::{Path, PathBuf};
use std::time::Instant;

use pdac_codegen::dynamics::{Dynamics, Options, ParamMode};
use pdac_codegen::emit::{EmitInput, emit};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 3 {
        eprintln!("usage: pdac-compare-gen REPO_ROOT OUT_DIR");
        std::process::exit(2);
    }
    let root = PathBuf::from(&args[1]);
    let out = PathBuf::from(&args[2]);
    for sub in ["urdf", "emitted"] {
        std::fs::create_dir_all(out.join(sub)).expect("create output folders");
    }
    let mut robots: Vec<(String, String)> = Vec::new();
    for (name, rel) in [
        ("paper3link", "robots/gorilla2/sagittal.urdf"),
        ("rabbit5", "robots/rabbit/rabbit.urdf"),
    ] {
        let text = std::fs::read_to_string(root.join(rel))
            .unwrap_or_else(|e| panic!("cannot read {rel}: {e}"));
        robots.push((name.to_string(), text));
    }
    for n in [6usize, 12, 24] {
        robots.push((
            format!("chain{n}"),
            pdac_codegen::testing::synthetic::serial_chain(n, 1),
        ));
    }
    let mut manifest = String::new();
    // The named-parameter models that have a `Robot::precompute` (the emitter leaves it out when
    // there is little to precompute), for the timer's `precomputed!` list.
    let mut precomputed: Vec<String> = Vec::new();
    for (base, text) in &robots {
        let urdf_path = out.join("urdf").join(format!("{base}.urdf"));
        write(&urdf_path, text);
        for (mode, suffix) in [
            (ParamMode::Symbolic, ""),
            (ParamMode::Numeric, "_folded"),
            (ParamMode::SymbolicFoldedAngles, "_angles"),
        ] {
            let name = &format!("{base}{suffix}");
            let t0 = Instant::now();
            let robot = pdac_codegen::parse_urdf(text).unwrap_or_else(|e| panic!("{name}: {e}"));
            let opts = Options {
                params: mode,
                ..Options::default()
            };
            let mut arena = pdac_codegen::sym::Arena::new();
            let dynamics = Dynamics::derive(&mut arena, &robot, &opts);
            let command = format!("bench/compare (pdac-compare-gen) for {name}");
            let source = emit(EmitInput {
                robot: name,
                command: &command,
                arena,
                dynamics: &dynamics,
                phases: Vec::new(),
                contacts: Vec::new(),
                rigid: None,
                center_of_mass: None,
                walker: Err("a full model without a spec".into()),
                lateral: None,
            })
            .unwrap_or_else(|e| panic!("{name}: {e}"));
            let elapsed = t0.elapsed().as_secs_f64() * 1e3;
            // `include!` refuses inner doc comments: the header becomes plain comments.
            let source = pdac_codegen::build::outer_header(&source);
            let ops: Vec<String> = source
                .lines()
                .filter(|l| l.starts_with("// | `"))
                .map(|l| l.trim_start_matches("// ").to_string())
                .collect();
            write(&out.join("emitted").join(format!("{name}.rs")), &source);
            if mode == ParamMode::Symbolic && source.contains("pub struct RobotPrecomputed") {
                precomputed.push(name.clone());
            }
            manifest.push_str(&format!(
                "{name}\t{}\t{}\t{elapsed:.1}\t{}\n",
                dynamics.dof(),
                dynamics.joint_names.join(","),
                ops.join(";")
            ));
            eprintln!(
                "{name}: {} joints, derive + emit {elapsed:.1} ms",
                dynamics.dof()
            );
        }
    }
    write(&out.join("manifest.tsv"), &manifest);
    write(
        &out.join("emitted").join("precomputed.rs"),
        &format!("precomputed!({});\n", precomputed.join(", ")),
    );
    write(&out.join("precomputed.txt"), &(precomputed.join("\n") + "\n"));
}

/// Writes `text` unless the file already holds it (so that cargo does not rebuild the timer).
fn write(path: &Path, text: &str) {
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return;
    }
    std::fs::write(path, text).unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}
