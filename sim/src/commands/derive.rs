//! `pdac derive`: prints derived equations readably.
//!
//! - `pdac derive --robot SPEC`: the full model's sizes and, for each phase, the interlock,
//!   M(θ), G(θ) and D(θ) in the trigonometric normal form (the report of
//!   `pdac_codegen::report`);
//! - `pdac derive --urdf FILE [--numeric] [--stats]`: M(q), G(q) and C(q, q̇)q̇ of a URDF (in the
//!   normal form where it stays small) and their sizes, operations of the shared DAG (after
//!   common-subexpression elimination) and of the expressions written out as trees.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use pdac_codegen::dynamics::{Dynamics, Options, ParamMode};
use pdac_codegen::sym::{OpCount, TrigOptions, dag_ops, tree_ops};

use crate::CliError;

/// Arguments of `pdac derive`.
#[derive(Args)]
#[command(group = clap::ArgGroup::new("model").required(true).args(["urdf", "robot"]))]
pub struct DeriveArgs {
    /// The robot's URDF.
    #[arg(long)]
    pub urdf: Option<PathBuf>,
    /// The robot's spec.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Fold the URDF's numbers into the expressions instead of naming them (with --urdf).
    #[arg(long, requires = "urdf")]
    pub numeric: bool,
    /// Print only the sizes, not the equations (with --urdf).
    #[arg(long, requires = "urdf")]
    pub stats: bool,
    /// What to do with inertia tensors no rigid body has; with --robot, over the spec's
    /// `[robot].inertia`.
    #[arg(long, value_enum)]
    pub inertia: Option<super::InertiaArg>,
}

fn fmt_ops(c: &OpCount) -> String {
    format!(
        "{} ops ({} add, {} mul, {} div, {} trig, {} sqrt)",
        c.total(),
        c.add,
        c.mul,
        c.div,
        c.trig,
        c.sqrt
    )
}

/// Run `pdac derive`.
pub fn run(a: &DeriveArgs) -> Result<(), CliError> {
    if let Some(spec) = &a.robot {
        // clap's `requires` lets these through with --robot, where they would be ignored.
        let urdf_only: Vec<&str> = [("--numeric", a.numeric), ("--stats", a.stats)]
            .iter()
            .filter(|(_, given)| *given)
            .map(|(flag, _)| *flag)
            .collect();
        if !urdf_only.is_empty() {
            return Err(CliError::msg(format!(
                "{} go{} with --urdf, not with --robot",
                urdf_only.join(", "),
                if urdf_only.len() == 1 { "es" } else { "" }
            )));
        }
        let mut spec_file = pdac_codegen::spec::load_spec(spec)?;
        if let Some(p) = a.inertia {
            spec_file.inertia = p.into();
        }
        let compiled = pdac_codegen::compile::compile(spec_file, &[])?;
        super::print_warnings(&compiled.spec.urdf, &compiled.robot.warnings);
        print!("{}", pdac_codegen::report::report(&compiled));
        return Ok(());
    }
    let Some(urdf) = &a.urdf else {
        return Err(CliError::msg("give --urdf or --robot"));
    };
    let options = pdac_codegen::UrdfOptions {
        inertia: a.inertia.map(Into::into).unwrap_or_default(),
        ..Default::default()
    };
    let robot = pdac_codegen::load_urdf_with(urdf, &options)?;
    super::print_warnings(urdf, &robot.warnings);
    let singular = pdac_codegen::urdf::check_for_evaluation(&robot)
        .map_err(|e| CliError::msg(format!("{}: {e}", urdf.display())))?;
    super::print_warnings(urdf, &singular);
    let params = if a.numeric {
        ParamMode::Numeric
    } else {
        ParamMode::Symbolic
    };
    let start = Instant::now();
    let mut arena = pdac_codegen::sym::Arena::new();
    let d = Dynamics::derive(
        &mut arena,
        &robot,
        &Options {
            params,
            ..Options::default()
        },
    );
    let elapsed = start.elapsed();
    let outputs = d.outputs();
    println!(
        "robot {} ({} joints: {})",
        robot.name,
        d.dof(),
        d.joint_names.join(", ")
    );
    println!("derived in {:.3} ms", elapsed.as_secs_f64() * 1e3);
    println!("M, G, C after CSE: {}", fmt_ops(&dag_ops(&arena, &outputs)));
    println!(
        "M, G, C as trees:  {}",
        fmt_ops(&tree_ops(&arena, &outputs))
    );
    if a.stats {
        return Ok(());
    }
    let names = d.joint_names.clone();
    let (m, g, c) = (d.mass_matrix.clone(), d.gravity.clone(), d.coriolis.clone());
    let opts = TrigOptions::default();
    // An equation is printed when it reads as one: a tree of at most PRINTABLE operations (a
    // 16-joint chain's entries are millions as trees, and printing them took minutes).
    const PRINTABLE: f64 = 4000.0;
    let mut show = |label: String, e| {
        let tree = tree_ops(&arena, &[e]).total();
        let text = if tree > PRINTABLE {
            format!(
                "<{} ops after CSE, {tree} as a tree: too long to read as an equation (the \
                 emitted code shares the common subexpressions)>",
                dag_ops(&arena, &[e]).total()
            )
        } else {
            match arena.simplify_trig(e, &opts) {
                Ok(s) => arena.to_text(s),
                Err(_) => format!("<{} ops after CSE>", dag_ops(&arena, &[e]).total()),
            }
        };
        println!("{label} = {text}");
    };
    let n = names.len();
    for i in 0..n {
        for j in i..n {
            show(format!("M[{},{}]", names[i], names[j]), m[i][j]);
        }
    }
    for i in 0..n {
        show(format!("G[{}]", names[i]), g[i]);
    }
    for i in 0..n {
        show(format!("C[{}]", names[i]), c[i]);
    }
    Ok(())
}
