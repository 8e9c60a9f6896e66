//! Generating a robot's module from its spec: the one-call entry point for the CLI and for
//! build scripts, and the [`Builder`] of build.rs (in the style of prost-build).
//!
//! ```no_run
//! // build.rs of a user's crate:
//! if let Err(e) = pdac_codegen::build::Builder::new()
//!     .spec("robots/walker/sagittal.toml")
//!     .compile()
//! {
//!     eprintln!("{e}"); // `path:line:col: message`, a line a problem
//!     std::process::exit(1);
//! }
//! // then, in the crate: include!(concat!(env!("OUT_DIR"), "/walker_sagittal.rs"));
//! ```
//!
//! `include!` expands to items, among which inner doc comments (`//!`) are not allowed, so the
//! [`Builder`] writes the emitted header as plain `//` comments unless told otherwise
//! ([`Builder::inner_docs`]).

use std::path::{Path, PathBuf};

use crate::compile::{Compiled, compile};
use crate::diagnostics::Diagnostics;
use crate::emit::{EmitInput, PhaseInput, emit};
use crate::spec::load_spec;
use crate::urdf::InertiaPolicy;
use crate::walker::Walking;

/// Why generation failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The spec or its robot was refused.
    #[error("{0}")]
    Compile(#[from] Diagnostics),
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
/// their Jacobians, every phase with its reduced impact maps where the spec allows them, and the
/// robot contract `pdac_runtime::Walker` where the robot walks (see [`crate::walker`]). The
/// derivation is the walking stage's; this only prints it. The compiled robot goes down the
/// rest of the pipeline: the walking stage, then emission, which consumes it.
pub fn emit_compiled(c: Compiled, command: &str) -> Result<String, BuildError> {
    let Walking {
        compiled: c,
        contacts,
        center_of_mass,
        center_of_mass_jacobian,
        impacts,
        rigid,
        walker,
        lateral,
    } = crate::walker::derive(c)?;
    let phases = c
        .phases
        .iter()
        .zip(&impacts)
        .map(|(p, impact)| PhaseInput {
            name: &p.name,
            reduced: &p.reduced,
            d_normalized: p.d_normalized,
            impact: impact.as_ref().ok().copied(),
        })
        .collect();
    Ok(emit(EmitInput {
        robot: &c.spec.name,
        command,
        arena: c.arena,
        dynamics: &c.dynamics,
        phases,
        contacts,
        center_of_mass: Some((center_of_mass, center_of_mass_jacobian)),
        rigid,
        walker,
        // Most robots are not a lateral CIPM; `Walking::lateral` keeps why.
        lateral: lateral.ok(),
    })?)
}

/// Compile a spec file and emit its module; `command` goes in the header.
pub fn generate(spec: &Path, command: &str) -> Result<String, BuildError> {
    Ok(generate_with(spec, command, None)?.source)
}

/// An emitted module and the warnings about its URDF (what was ignored or repaired).
#[derive(Debug, Clone)]
pub struct Generated {
    /// The module's source.
    pub source: String,
    /// The URDF's warnings, one line each.
    pub warnings: Vec<String>,
}

/// [`generate`], with the inertia policy set (over the spec's `[robot].inertia`) and the
/// URDF's warnings returned.
pub fn generate_with(
    spec: &Path,
    command: &str,
    inertia: Option<InertiaPolicy>,
) -> Result<Generated, BuildError> {
    let c = compile_with_policy(spec, inertia)?;
    let warnings = c.robot.warnings.clone();
    Ok(Generated {
        source: emit_compiled(c, command)?,
        warnings,
    })
}

/// Loads and compiles a spec, the inertia policy set over the spec's if given.
fn compile_with_policy(
    spec: &Path,
    inertia: Option<InertiaPolicy>,
) -> Result<Compiled, Diagnostics> {
    let mut spec = load_spec(spec)?;
    if let Some(p) = inertia {
        spec.inertia = p;
    }
    compile(spec, &[])
}

/// Generates robot modules from build.rs: each spec becomes `OUT_DIR/<robot name>.rs`, and cargo
/// is told to re-run when a spec or its URDF changes.
#[derive(Debug, Clone, Default)]
pub struct Builder {
    specs: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
    inner_docs: bool,
    inertia: Option<InertiaPolicy>,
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

    /// Keep the emitted header as inner doc comments (`//!`), for a file that becomes a module
    /// of its own (`#[path = "…"] mod walker;`). The default, `false`, writes it as plain `//`
    /// comments, so that the file can be `include!`d (where `//!` is refused).
    pub fn inner_docs(mut self, keep: bool) -> Builder {
        self.inner_docs = keep;
        self
    }

    /// What to do with inertia tensors no rigid body has, over each spec's `[robot].inertia`
    /// (`strict` by default; see [`InertiaPolicy`]).
    pub fn inertia(mut self, policy: InertiaPolicy) -> Builder {
        self.inertia = Some(policy);
        self
    }

    /// Compile every spec and write its module; returns the files written. The URDF's warnings
    /// are passed to cargo (`cargo:warning=`).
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
            let c = compile_with_policy(spec, self.inertia)?;
            println!("cargo:rerun-if-changed={}", c.spec.urdf.display());
            for w in &c.robot.warnings {
                println!(
                    "cargo:warning={}: {}",
                    c.spec.urdf.display(),
                    crate::emit::comment_text(w)
                );
            }
            let path = out.join(format!(
                "{}.rs",
                crate::emit::sanitize_identifier(&c.spec.name)
                    .to_string()
                    .trim_start_matches("r#")
            ));
            let mut source = emit_compiled(c, "pdac_codegen::build::Builder")?;
            if !self.inner_docs {
                source = outer_header(&source);
            }
            write_atomically(&path, source.as_bytes()).map_err(|error| BuildError::Io {
                path: path.clone(),
                error,
            })?;
            written.push(path);
        }
        Ok(written)
    }
}

/// Writes `bytes` to `path` through a temporary file of an unpredictable name in the same
/// folder, created exclusively (never through a link planted there), then renamed over it.
fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write as _;
    let dir = path.parent().unwrap_or(Path::new("."));
    let file = path
        .file_name()
        .map_or_else(|| "module".into(), |n| n.to_string_lossy().into_owned());
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    for attempt in 0..16u32 {
        let tmp = dir.join(format!(
            ".{file}.{}.{:08x}.tmp",
            std::process::id(),
            nanos.wrapping_mul(2_654_435_761).wrapping_add(attempt)
        ));
        let mut f = match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        };
        let written = f.write_all(bytes).and_then(|_| f.sync_all());
        drop(f);
        return match written.and_then(|_| std::fs::rename(&tmp, path)) {
            Ok(()) => Ok(()),
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(e)
            }
        };
    }
    Err(std::io::Error::new(
        std::io::ErrorKind::AlreadyExists,
        "no free temporary file name",
    ))
}

/// `source` with its leading inner doc comments (`//!` lines) turned into plain `//` comments,
/// so that emitted code can be `include!`d (which refuses inner doc comments).
pub fn outer_header(source: &str) -> String {
    let mut out = String::with_capacity(source.len());
    let mut header = true;
    for line in source.split_inclusive('\n') {
        header = header && line.starts_with("//!");
        match line.strip_prefix("//!") {
            Some(rest) if header => {
                out.push_str("//");
                out.push_str(rest);
            }
            _ => out.push_str(line),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::outer_header;

    #[test]
    fn the_header_becomes_plain_comments() {
        let src = "//! A robot.\n//!\n//! | table |\n\n/// Doc.\npub struct Params;\n//! kept\n";
        assert_eq!(
            outer_header(src),
            "// A robot.\n//\n// | table |\n\n/// Doc.\npub struct Params;\n//! kept\n"
        );
    }
}
