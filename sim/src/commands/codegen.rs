//! `pdac codegen --robot SPEC -o FILE`: compiles a spec and writes the emitted Rust module.
//! The write is atomic (a temporary file in the same folder, then a rename), so that a failed
//! run never leaves a half-written file.

use std::path::PathBuf;

use clap::Args;

use crate::CliError;

/// Arguments of `pdac codegen`.
#[derive(Args)]
#[command(allow_negative_numbers = true)]
pub struct CodegenArgs {
    /// The robot's spec.
    #[arg(long)]
    pub robot: PathBuf,
    /// Where to write the module.
    #[arg(short = 'o', long = "out")]
    pub out: PathBuf,
    /// What to do with inertia tensors no rigid body has, over the spec's `[robot].inertia`.
    #[arg(long, value_enum)]
    pub inertia: Option<super::InertiaArg>,
}

/// Run `pdac codegen`.
pub fn run(a: &CodegenArgs) -> Result<(), CliError> {
    let command = format!(
        "pdac codegen --robot {} -o {}",
        a.robot.display(),
        a.out.display()
    );
    let g = pdac_codegen::build::generate_with(&a.robot, &command, a.inertia.map(Into::into))?;
    let urdf = pdac_codegen::spec::load_spec(&a.robot)
        .map(|s| s.urdf)
        .unwrap_or_else(|_| a.robot.clone());
    super::print_warnings(&urdf, &g.warnings);
    crate::atomic::write(&a.out, g.source.as_bytes())?;
    eprintln!(
        "{}",
        super::terminal_text(&format!("wrote {}", a.out.display()))
    );
    Ok(())
}
