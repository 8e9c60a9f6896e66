//! Generating a robot's module from its spec: the one-call entry point for the CLI and for
//! build scripts, and the [`Builder`] of build.rs (in the style of prost-build).
//!
//! ```no_run
//! // build.rs of a user's crate:
//! pdac_codegen::build::Builder::new()
//!     .spec("robots/walker/sagittal.toml")
//!     .compile()
//!     .expect("robot compiles");
//! // then, in the crate: include!(concat!(env!("OUT_DIR"), "/walker_sagittal.rs"));
//! ```

use std::path::{Path, PathBuf};

use crate::compile::{Compiled, compile_file};
use crate::emit::{ContactInput, EmitInput, PhaseInput, emit};
use crate::reduced_impact::reduced_impact;
use crate::spec::SpecErrors;

/// Why generation failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The spec or its robot was refused.
    #[error("{0}")]
    Spec(#[from] SpecErrors),
    /// The emitter failed.
    #[error("{0}")]
    Emit(#[from] crate::emit::EmitError),
    /// Writing the output failed.
    #[error("cannot write {path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        error: std::io::Error,
    },
    /// `OUT_DIR` is not set (not run from a build script) and no output folder was given.
    #[error("OUT_DIR is not set: call Builder::out_dir or run from a build script")]
    NoOutDir,
}

/// The emitted module of a compiled robot: its full model with the spec's contact points and
/// their Jacobians, and every phase with its reduced impact maps where the spec allows them
/// (see [`crate::reduced_impact`]).
pub fn emit_compiled(c: &Compiled, command: &str) -> Result<String, BuildError> {
    let mut c = c.clone();
    let mut contacts = Vec::new();
    for k in c.spec.contacts.clone() {
        let point = match c.dynamics.link_point(&k.link.value, k.point) {
            Ok(p) => p,
            Err(e) => {
                let err = crate::spec::SpecError::at(k.link.loc, e.to_string());
                return Err(BuildError::Spec(c.spec.errors(vec![err])));
            }
        };
        let jacobian = c.dynamics.jacobian(point);
        contacts.push(ContactInput {
            name: k.name.clone(),
            point,
            jacobian,
        });
    }
    let impacts: Vec<_> = (0..c.phases.len())
        .map(|i| reduced_impact(&mut c, i).ok())
        .collect();
    let phases = c
        .phases
        .iter()
        .zip(impacts)
        .map(|(p, impact)| PhaseInput {
            name: &p.name,
            reduced: &p.reduced,
            d_normalized: p.d_normalized,
            impact,
        })
        .collect();
    Ok(emit(&EmitInput {
        robot: &c.spec.name,
        command,
        dynamics: &c.dynamics,
        phases,
        contacts,
    })?)
}

/// Compile a spec file and emit its module; `command` goes in the header.
pub fn generate(spec: &Path, command: &str) -> Result<String, BuildError> {
    let c = compile_file(spec)?;
    emit_compiled(&c, command)
}

/// Generates robot modules from build.rs: each spec becomes `OUT_DIR/<robot name>.rs`, and cargo
/// is told to re-run when a spec or its URDF changes.
#[derive(Debug, Clone, Default)]
pub struct Builder {
    specs: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
}

impl Builder {
    /// A builder with no specs.
    pub fn new() -> Builder {
        Builder::default()
    }

    /// Add a spec file.
    pub fn spec(mut self, path: impl AsRef<Path>) -> Builder {
        self.specs.push(path.as_ref().to_path_buf());
        self
    }

    /// Write to this folder instead of `OUT_DIR`.
    pub fn out_dir(mut self, dir: impl AsRef<Path>) -> Builder {
        self.out_dir = Some(dir.as_ref().to_path_buf());
        self
    }

    /// Compile every spec and write its module; returns the files written.
    pub fn compile(self) -> Result<Vec<PathBuf>, BuildError> {
        let out = match self
            .out_dir
            .clone()
            .or_else(|| std::env::var_os("OUT_DIR").map(PathBuf::from))
        {
            Some(d) => d,
            None => return Err(BuildError::NoOutDir),
        };
        let mut written = Vec::new();
        for spec in &self.specs {
            println!("cargo:rerun-if-changed={}", spec.display());
            let c = compile_file(spec)?;
            println!("cargo:rerun-if-changed={}", c.spec.urdf.display());
            let source = emit_compiled(&c, "pdac_codegen::build::Builder")?;
            let path = out.join(format!(
                "{}.rs",
                crate::emit::sanitize_identifier(&c.spec.name)
                    .to_string()
                    .trim_start_matches("r#")
            ));
            let tmp = path.with_extension("rs.tmp");
            std::fs::write(&tmp, source)
                .and_then(|_| std::fs::rename(&tmp, &path))
                .map_err(|error| BuildError::Io {
                    path: path.clone(),
                    error,
                })?;
            written.push(path);
        }
        Ok(written)
    }
}
