//! Which robot a `--robot` argument is, recognised by its content, never by its path: a spec
//! whose text and URDF are byte for byte those of a robot compiled into this binary runs that
//! robot's emitted code; any other spec is compiled now and runs on the compiler's tapes
//! (`pdac_sim::tape`). A folder is the 3-D walk of the reference robot when its `sagittal.toml`
//! and `lateral.toml` (and their URDFs) are the shipped ones. The binary is the only place that
//! knows the shipped robots.

use std::path::{Path, PathBuf};

use pdac_codegen::compile::{Compiled, compile};
use pdac_codegen::spec::{Spec, load_spec};

use crate::CliError;

/// A robot compiled into the binary: its spec name, and its spec's and URDF's text.
struct Shipped {
    name: &'static str,
    spec: &'static str,
    urdf: &'static str,
    robot: Builtin,
}

/// The robots compiled in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Builtin {
    /// `robots/gorilla2/sagittal.toml`.
    Gorilla2Sagittal,
    /// `robots/compass/compass.toml`.
    Compass,
    /// `robots/rabbit/rabbit.toml`.
    Rabbit,
}

const SHIPPED: &[Shipped] = &[
    Shipped {
        name: "gorilla2_sagittal",
        spec: include_str!("../../robots/gorilla2/sagittal.toml"),
        urdf: include_str!("../../robots/gorilla2/sagittal.urdf"),
        robot: Builtin::Gorilla2Sagittal,
    },
    Shipped {
        name: "compass",
        spec: include_str!("../../robots/compass/compass.toml"),
        urdf: include_str!("../../robots/compass/compass.urdf"),
        robot: Builtin::Compass,
    },
    Shipped {
        name: "rabbit",
        spec: include_str!("../../robots/rabbit/rabbit.toml"),
        urdf: include_str!("../../robots/rabbit/rabbit.urdf"),
        robot: Builtin::Rabbit,
    },
];

const LATERAL_SPEC: &str = include_str!("../../robots/gorilla2/lateral.toml");
const LATERAL_URDF: &str = include_str!("../../robots/gorilla2/lateral.urdf");

/// The compiled-in reference robot's lateral URDF (what [`Robot::Gorilla2ThreeD`]'s lateral
/// robot was compiled from).
pub const REFERENCE_LATERAL_URDF: &str = LATERAL_URDF;

impl Builtin {
    /// Whether the robot's D is a Chebyshev expansion tabulated at its compiled parameters.
    pub fn is_tabulated(self) -> bool {
        matches!(self, Builtin::Rabbit)
    }
}

/// What a `--robot` argument is.
pub enum Robot {
    /// The reference robot's 3-D walk (a folder with its two plane models).
    Gorilla2ThreeD,
    /// A robot compiled into the binary.
    Builtin(Builtin),
    /// A spec compiled now, to run on tapes.
    Compiled(Box<Compiled>),
    /// A folder of two plane models compiled now, for the 3-D walk on tapes: the sagittal robot
    /// and the lateral one (in the CIPM form), with the folder's name.
    Pair(Box<Compiled>, Box<Compiled>, String),
}

/// Read a file the spec refers to, with a message that names it.
fn read(path: &Path) -> Result<String, CliError> {
    pdac_codegen::input::read_input(path)
        .map_err(|e| CliError::msg(format!("cannot read {}: {e}", path.display())))
}

/// Compiles a spec and prints its URDF's warnings.
fn compile_reporting(spec: Spec, overrides: &[(String, f64)]) -> Result<Compiled, CliError> {
    let compiled = compile(spec, overrides)?;
    crate::commands::print_warnings(&compiled.spec.urdf, &compiled.robot.warnings);
    Ok(compiled)
}

/// The spec text and its URDF's text, when `path` is a spec file.
fn texts(path: &Path) -> Result<(String, String), CliError> {
    let spec = load_spec(path)?;
    Ok((spec.source.clone(), read(&spec.urdf)?))
}

/// Resolve `--robot` (a spec file, a robot folder, or a compiled-in robot's name) with the
/// `--set` overrides applied at compile time for specs compiled now.
pub fn resolve(arg: &str, overrides: &[(String, f64)]) -> Result<Robot, CliError> {
    let path = PathBuf::from(arg);
    if path.is_dir() {
        let (sag, lat) = (path.join("sagittal.toml"), path.join("lateral.toml"));
        if sag.is_file() && lat.is_file() {
            let (s, su) = texts(&sag)?;
            let (l, lu) = texts(&lat)?;
            let shipped = &SHIPPED[0];
            if s == shipped.spec && su == shipped.urdf && l == LATERAL_SPEC && lu == LATERAL_URDF {
                return Ok(Robot::Gorilla2ThreeD);
            }
            let compile_one = |p: &Path| -> Result<Compiled, CliError> {
                let spec = load_spec(p)?;
                compile_reporting(spec, overrides)
            };
            let name = path
                .file_name()
                .map_or_else(|| arg.to_string(), |n| n.to_string_lossy().into_owned());
            return Ok(Robot::Pair(
                Box::new(compile_one(&sag)?),
                Box::new(compile_one(&lat)?),
                name,
            ));
        }
        return Err(CliError::msg(format!(
            "{arg} is a folder without sagittal.toml and lateral.toml: give a spec file"
        )));
    }
    if !path.exists() {
        if let Some(s) = SHIPPED.iter().find(|s| s.name == arg) {
            return Ok(Robot::Builtin(s.robot));
        }
        if arg == "gorilla2" {
            return Ok(Robot::Gorilla2ThreeD);
        }
        return Err(CliError::msg(format!(
            "{arg}: no such spec file (nor a compiled-in robot: {})",
            SHIPPED
                .iter()
                .map(|s| s.name)
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    let spec = load_spec(&path)?;
    let urdf = read(&spec.urdf)?;
    if overrides.is_empty()
        && let Some(s) = SHIPPED
            .iter()
            .find(|s| s.spec == spec.source && s.urdf == urdf)
    {
        return Ok(Robot::Builtin(s.robot));
    }
    let compiled = compile_reporting(spec, overrides)?;
    Ok(Robot::Compiled(Box::new(compiled)))
}

/// [`resolve`], and the `--set` values still to apply at run time (`set_parameter`): all of
/// them for a compiled-in robot, none for a spec compiled now (they were its overrides). A
/// compiled-in robot whose D is tabulated (the rabbit: its emitted code cannot change a
/// parameter) is compiled now instead when the command changes parameters (`--design`,
/// `--free`): the tapes fit D again at each value.
pub fn resolve_with_sets(
    arg: &str,
    sets: &[(String, f64)],
    changes_parameters: bool,
) -> Result<(Robot, Vec<(String, f64)>), CliError> {
    let mut robot = resolve(arg, sets)?;
    if changes_parameters
        && let Robot::Builtin(b) = robot
        && b.is_tabulated()
        && let Some(s) = SHIPPED.iter().find(|s| s.robot == b)
    {
        let spec = if std::path::Path::new(arg).exists() {
            load_spec(std::path::Path::new(arg))?
        } else {
            return Err(CliError::msg(format!(
                "'{}' is tabulated and compiled in: give its spec file to change its parameters",
                s.name
            )));
        };
        let compiled = compile_reporting(spec, sets)?;
        robot = Robot::Compiled(Box::new(compiled));
    }
    let remaining = match robot {
        Robot::Compiled(_) => Vec::new(),
        _ => sets.to_vec(),
    };
    // Run-time settings of a compiled-in robot are checked against its URDF's links as a
    // compile checks its overrides: no negative mass, no tensor a rigid body cannot have.
    let urdfs: Vec<&str> = match robot {
        Robot::Builtin(b) => SHIPPED
            .iter()
            .filter(|s| s.robot == b)
            .map(|s| s.urdf)
            .collect(),
        Robot::Gorilla2ThreeD => vec![SHIPPED[0].urdf, LATERAL_URDF],
        _ => Vec::new(),
    };
    if !remaining.is_empty() {
        let mut problems = Vec::new();
        for text in urdfs {
            let urdf = pdac_codegen::parse_urdf(text)?;
            problems.extend(pdac_codegen::urdf::inertia::physical_overrides(
                &urdf,
                &remaining,
                pdac_codegen::InertiaPolicy::Strict,
            ));
        }
        if !problems.is_empty() {
            return Err(CliError::msg(problems.join("\n")));
        }
    }
    Ok((robot, remaining))
}

/// Run `$body` with `$r` bound to the walker of a resolved robot (emitted code for a builtin,
/// tapes for a spec compiled now, for 1 to 16 joints); `$gorilla3d` for the 3-D walk.
#[macro_export]
macro_rules! with_walker {
    ($robot:expr, |$r:ident| $body:expr, $gorilla3d:expr) => {{
        use $crate::registry::{Builtin, Robot};
        match $robot {
            Robot::Gorilla2ThreeD | Robot::Pair(..) => $gorilla3d,
            Robot::Builtin(Builtin::Gorilla2Sagittal) => {
                let $r = pdac_generated::gorilla2_sagittal::Robot::default();
                $body
            }
            Robot::Builtin(Builtin::Compass) => {
                let $r = pdac_generated::compass::Robot::default();
                $body
            }
            Robot::Builtin(Builtin::Rabbit) => {
                let $r = pdac_generated::rabbit::Robot::default();
                $body
            }
            Robot::Compiled(c) => {
                $crate::with_walker!(@tape c, $r, $body, 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
            }
        }
    }};
    (@tape $c:ident, $r:ident, $body:expr, $($n:literal)*) => {{
        let n = $c.dynamics.dof();
        match n {
            $($n => {
                let $r = pdac_sim::tape::TapeWalker::<$n>::new(&$c)
                    ?;
                $body
            })*
            _ => Err($crate::CliError::msg(format!(
                "robot '{}' has {n} joints; the command line walks robots of 1 to 16 joints \
                 (emit a larger one with `pdac codegen` and walk it through the library)",
                $c.spec.name
            ))),
        }
    }};
}
