//! The compiler's driver: a robot spec and its URDF to the full and reduced models.
//!
//! Takes a parsed [`Spec`], loads its URDF, derives the full dynamics with named parameters,
//! checks the spec against the robot (the passive joint, every DOF joint interlocked exactly once,
//! no unknown joints, parameter names that do not clash with the model's), builds the interlock
//! of each phase and reduces it ([`crate::reduce`]). Every problem is reported at its place in
//! the spec file, collected rather than first-fail where the stages allow it.
//!
//! The driver owns the pipeline's one arena: it makes it, lends it (`&mut Arena`) to each stage
//! in turn, and hands it to the result, [`Compiled`], which shows it read-only
//! ([`Compiled::arena`]). The stages' outputs hold only expression ids.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use crate::diagnostics::{Diagnostic, Diagnostics, SourceFile, urdf_leaves};
use crate::dynamics::{Dynamics, Options, ParamMode};
use crate::integrate::{Antiderivative, normalize};
use crate::model::Robot;
use crate::reduce::{Interlock, Reduced, reduce};
use crate::spec::{Located, Spec, SpecError, SpecErrorKind as Kind, load_spec};
use crate::sym::{Arena, ExprId, SymId};
use crate::urdf::UrdfError;

/// One reduced phase.
#[derive(Debug, Clone)]
pub struct CompiledPhase {
    /// The phase's name.
    pub name: String,
    /// Its reduced model.
    pub reduced: Reduced,
    /// D(θ) − D(θ₀) in closed form (θ₀ = 0 in the range, else its lower end), when D is exact.
    pub d_normalized: Option<ExprId>,
}

/// A compiled robot: the spec, the URDF's tree, the full model and every phase reduced, and
/// the arena that holds all their expressions ([`Compiled::arena`]).
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The pipeline's arena: every expression of the fields below. Read it through
    /// [`Compiled::arena`]; only the walking stage ([`crate::walker::derive`]), which takes the
    /// compiled robot by value, adds to it.
    pub(crate) arena: Arena,
    /// The spec.
    pub spec: Spec,
    /// The robot tree from the URDF.
    pub robot: Robot,
    /// The full model.
    pub dynamics: Dynamics,
    /// The symbol θ.
    pub theta: SymId,
    /// The passive joint's index in q.
    pub passive: usize,
    /// The phases, in spec order.
    pub phases: Vec<CompiledPhase>,
    /// The relabelling at foot contact: each joint's new value as an expression of the old
    /// joint coordinates (q symbols), in q order; empty if the spec has no `[relabel]`.
    pub relabel: Vec<ExprId>,
}

impl Compiled {
    /// The arena of every expression of the compiled robot.
    pub fn arena(&self) -> &Arena {
        &self.arena
    }

    /// A phase by name.
    pub fn phase(&self, name: &str) -> Option<&CompiledPhase> {
        self.phases.iter().find(|p| p.name == name)
    }
}

/// Load a spec file and compile it: [`load_spec`], then [`compile`] without overrides.
pub fn compile_file(path: &Path) -> Result<Compiled, Diagnostics> {
    compile(load_spec(path)?, &[])
}

/// Compile a spec: the one entry point of the pipeline, from a parsed spec to the full and
/// reduced models. `overrides` set parameter values (the spec's runtime parameters or the
/// URDF's named parameters) before the reduction, which matters for the checks and for a
/// Chebyshev D, both evaluated at the parameters' values.
///
/// Every problem is a typed [`crate::diagnostics::Diagnostic`]: a [`SpecError`] with its kind
/// and place in the spec, or the [`UrdfError`] that refused the spec's URDF, with its place in
/// the URDF.
pub fn compile(spec: Spec, overrides: &[(String, f64)]) -> Result<Compiled, Diagnostics> {
    let spec_file = Arc::new(SourceFile::new(spec.path.as_deref(), spec.source.clone()));
    let fail = |e: Vec<SpecError>| {
        Err(Diagnostics::new(
            Arc::clone(&spec_file),
            e.into_iter()
                .map(|e| Diagnostic::spec(&spec_file, e))
                .collect(),
        ))
    };
    let robot = match load_robot(&spec) {
        Ok(r) => r,
        Err(diagnostics) => return Err(Diagnostics::new(Arc::clone(&spec_file), diagnostics)),
    };
    let mut opts = Options {
        params: ParamMode::Symbolic,
        ..Options::default()
    };
    if let Some(g) = spec.gravity {
        opts.gravity = g;
    }
    // The pipeline's one arena: every stage below builds its expressions here, and the result
    // owns it.
    let mut arena = Arena::new();
    let dynamics = Dynamics::derive(&mut arena, &robot, &opts);
    let joints = dynamics.joint_names.clone();
    let mut errors = Vec::new();

    let passive = joints.iter().position(|j| *j == spec.passive.value);
    if passive.is_none() {
        errors.push(unknown_joint(&spec.passive, &joints));
    }
    for contact in &spec.contacts {
        if robot.find_link(&contact.link.value).is_none() {
            let mut links: Vec<&str> = robot
                .bodies
                .iter()
                .flat_map(|b| b.parts.iter().map(|p| p.link.as_str()))
                .collect();
            links.truncate(20);
            errors.push(SpecError::at(
                Kind::UnknownLink,
                contact.link.loc,
                format!(
                    "contact '{}': unknown link '{}' (the URDF's links: {})",
                    contact.name,
                    contact.link.value,
                    links.join(", ")
                ),
            ));
        }
    }
    // The spec's names must not clash with the model's own symbols.
    for name in spec
        .parameters
        .iter()
        .map(|(n, _)| n)
        .chain(spec.derived.iter().map(|(n, _)| n))
    {
        if arena.find_symbol(&name.value).is_some() || name.value == spec.theta {
            errors.push(SpecError::at(
                Kind::NameClash,
                name.loc,
                format!(
                    "'{}' is already a name of the robot model; choose another",
                    name.value
                ),
            ));
        }
    }
    // The gait design's parameter is a parameter of the model or of the spec.
    if let Some(g) = &spec.gait {
        let name = &g.design.value;
        let known = arena
            .find_symbol(name)
            .is_some_and(|s| arena.symbol(s).default.is_some())
            || spec.parameters.iter().any(|(n, _)| n.value == *name);
        if !known {
            let mut names: Vec<String> = dynamics
                .parameters(&arena)
                .into_iter()
                .map(|(n, _)| n)
                .collect();
            names.extend(spec.parameters.iter().map(|(n, _)| n.value.clone()));
            errors.push(SpecError::at(
                Kind::UnknownParameter,
                g.design.loc,
                format!(
                    "[gait] design: '{name}' is not a parameter of the robot (its parameters: {})",
                    names.join(", ")
                ),
            ));
        }
    }
    if !errors.is_empty() {
        return fail(errors);
    }
    let table = spec.sym_table(&mut arena)?;
    let theta = arena
        .find_symbol(&spec.theta)
        .expect("declared by sym_table");

    let mut phases_q: Vec<(String, Vec<ExprId>, (f64, f64))> = Vec::new();
    for phase in &spec.phases {
        let mut q: Vec<Option<ExprId>> = vec![None; joints.len()];
        for (joint, expr) in &phase.interlock {
            let Some(k) = joints.iter().position(|j| *j == joint.value) else {
                errors.push(unknown_joint(joint, &joints));
                continue;
            };
            if q[k].is_some() {
                errors.push(SpecError::at(
                    Kind::DuplicateInterlock,
                    joint.loc,
                    format!("joint '{}' is interlocked twice", joint.value),
                ));
                continue;
            }
            let mut resolve = |n: &str, _: &mut crate::sym::Arena| table.get(&spec.theta, n);
            match expr.value.to_sym(&mut arena, &mut resolve) {
                Ok(e) => q[k] = Some(e),
                Err(e) => errors.push(spec.expr_error(Kind::Expression, expr, e.span, e.message)),
            }
        }
        let missing: Vec<&str> = joints
            .iter()
            .zip(&q)
            .filter(|(_, e)| e.is_none())
            .map(|(j, _)| j.as_str())
            .filter(|j| !phase.interlock.iter().any(|(n, _)| n.value == *j))
            .collect();
        if !missing.is_empty() {
            errors.push(SpecError::whole(
                Kind::MissingJoint,
                format!(
                    "phase '{}': no interlock for joint{} {} (every DOF joint needs one, Eq. 2)",
                    phase.name,
                    if missing.len() > 1 { "s" } else { "" },
                    missing.join(", ")
                ),
            ));
        }
        if q.iter().all(Option::is_some) {
            phases_q.push((
                phase.name.clone(),
                q.into_iter().flatten().collect(),
                phase.range,
            ));
        }
    }
    let relabel = relabel(&spec, &mut arena, &dynamics, &joints, &mut errors);
    if !errors.is_empty() {
        return fail(errors);
    }
    for (name, value) in overrides {
        if !value.is_finite() {
            errors.push(SpecError::whole(
                Kind::BadOverride,
                format!("--set: the value {value} of '{name}' is not finite"),
            ));
            continue;
        }
        match arena.find_symbol(name) {
            Some(s) if arena.symbol(s).default.is_some() => arena.set_default(s, *value),
            _ => errors.push(SpecError::whole(
                Kind::UnknownParameter,
                format!("--set: '{name}' is not a parameter of the model"),
            )),
        }
    }
    errors.extend(
        crate::urdf::inertia::physical_overrides(&robot, overrides, spec.inertia)
            .into_iter()
            .map(|m| SpecError::whole(Kind::BadOverride, m)),
    );
    if !errors.is_empty() {
        return fail(errors);
    }
    for phase in &spec.phases {
        for (_, expr) in &phase.interlock {
            errors.extend(vanishing_divisors(
                &spec, &table, &mut arena, theta, phase, expr,
            ));
        }
    }
    if !errors.is_empty() {
        return fail(errors);
    }
    let passive = passive.expect("checked above");
    let mut phases = Vec::new();
    for (name, q, range) in phases_q {
        let interlock = Interlock {
            theta,
            q_of_theta: q,
            range,
        };
        match reduce(&mut arena, &dynamics, passive, &interlock) {
            Ok(reduced) => {
                let d_normalized = match reduced.d {
                    Antiderivative::Exact(d) => Some(normalize(&mut arena, d, theta, range)),
                    Antiderivative::Chebyshev(_) => None,
                };
                phases.push(CompiledPhase {
                    name,
                    reduced,
                    d_normalized,
                });
            }
            Err(e) => errors.push(SpecError::whole(
                Kind::Reduction,
                format!("phase '{name}': {e}"),
            )),
        }
    }
    if !errors.is_empty() {
        return fail(errors);
    }
    Ok(Compiled {
        arena,
        spec,
        robot,
        dynamics,
        theta,
        passive,
        phases,
        relabel,
    })
}

/// The spec's URDF, read, validated and checked for the dynamics ([`check_for_dynamics`]), or
/// a diagnostic for each of its errors, each with its place in the URDF's text.
///
/// [`check_for_dynamics`]: crate::urdf::check_for_dynamics
fn load_robot(spec: &Spec) -> Result<Robot, Vec<Diagnostic>> {
    let options = crate::urdf::UrdfOptions {
        inertia: spec.inertia,
        ..Default::default()
    };
    let text = crate::input::read_input(&spec.urdf).map_err(|error| {
        vec![Diagnostic::urdf(
            None,
            UrdfError::Io {
                path: spec.urdf.clone(),
                error,
            },
        )]
    })?;
    let file = Arc::new(SourceFile::new(Some(&spec.urdf), text));
    let refused = |error: UrdfError| {
        let mut leaves = Vec::new();
        urdf_leaves(error, &mut leaves);
        leaves
            .into_iter()
            .map(|e| Diagnostic::urdf(Some(&file), e))
            .collect::<Vec<_>>()
    };
    let robot = crate::urdf::parse_urdf_with(&file.text, &options).map_err(refused)?;
    crate::urdf::check_for_dynamics(&robot).map_err(refused)?;
    Ok(robot)
}

/// Samples of θ per phase at which a divisor of the interlock is checked for a zero.
const DIVISOR_SAMPLES: usize = 4096;

/// Errors for the divisors of `expr` (the `b` of `a/b`, the base of `a^-k`) that vanish, or
/// change sign, somewhere on the phase's range: the interlock divides by zero there.
/// A divisor that folds to the number 0 has been refused by the parser already.
fn vanishing_divisors(
    spec: &Spec,
    table: &crate::spec::SymTable,
    arena: &mut crate::sym::Arena,
    theta: SymId,
    phase: &crate::spec::Phase,
    expr: &Located<crate::spec::Expr>,
) -> Vec<SpecError> {
    use crate::spec::ExprKind;
    let mut divisors: Vec<&crate::spec::Expr> = Vec::new();
    let mut stack = vec![&expr.value];
    let mut resolve = |n: &str, _: &mut crate::sym::Arena| table.get(&spec.theta, n);
    while let Some(e) = stack.pop() {
        match &e.kind {
            ExprKind::Div(_, b) => divisors.push(b),
            ExprKind::Pow(a, k) => {
                let negative = k
                    .to_sym(arena, &mut resolve)
                    .ok()
                    .and_then(|k| arena.as_num(k))
                    .is_some_and(|k| k < 0.0);
                if negative {
                    divisors.push(a);
                }
            }
            _ => {}
        }
        stack.extend(e.children());
    }
    let (lo, hi) = phase.range;
    let mut errors = Vec::new();
    for d in divisors {
        let Ok(id) = d.to_sym(arena, &mut resolve) else {
            continue;
        };
        let tape = crate::sym::Tape::new(arena, &[id]);
        let mut values = crate::sym::default_values(arena);
        let mut at = |t: f64| {
            values[theta.index()] = Some(t);
            tape.eval(&values).ok().map(|v| v[0])
        };
        let mut previous: Option<(f64, f64)> = None;
        for k in 0..=DIVISOR_SAMPLES {
            let t = lo + (hi - lo) * k as f64 / DIVISOR_SAMPLES as f64;
            let v = at(t);
            let vanishes = match (v, previous) {
                // Not finite there: the reduction reports it.
                (None, _) => None,
                (Some(0.0), _) => Some(t),
                (Some(v), Some((tp, vp))) if v.signum() != vp.signum() => {
                    // The zero between the two samples, by bisection.
                    let (mut a, mut b) = (tp, t);
                    for _ in 0..60 {
                        let m = 0.5 * (a + b);
                        match at(m) {
                            Some(w) if w.signum() == vp.signum() && w != 0.0 => a = m,
                            _ => b = m,
                        }
                    }
                    Some(0.5 * (a + b))
                }
                _ => None,
            };
            if let Some(t) = vanishes {
                errors.push(spec.expr_error(
                    Kind::DivisionByZero,
                    expr,
                    d.span,
                    format!(
                        "division by zero: the divisor '{d}' vanishes at θ = {t:.6} in phase \
                         '{}''s range [{lo}, {hi}]",
                        phase.name
                    ),
                ));
                break;
            }
            previous = v.map(|v| (t, v));
        }
    }
    errors
}

/// The `[relabel]` expressions, in q order, as functions of the old joint coordinates.
fn relabel(
    spec: &Spec,
    arena: &mut Arena,
    dynamics: &Dynamics,
    joints: &[String],
    errors: &mut Vec<SpecError>,
) -> Vec<ExprId> {
    if spec.relabel.is_empty() {
        return Vec::new();
    }
    let by_name: HashMap<String, ExprId> = joints
        .iter()
        .zip(&dynamics.q)
        .map(|(j, &s)| (j.clone(), arena.sym(s)))
        .collect();
    let mut out: Vec<Option<ExprId>> = vec![None; joints.len()];
    for (joint, expr) in &spec.relabel {
        let Some(k) = joints.iter().position(|j| *j == joint.value) else {
            errors.push(unknown_joint(joint, joints));
            continue;
        };
        let mut resolve = |n: &str, _: &mut crate::sym::Arena| by_name.get(n).copied();
        match expr.value.to_sym(arena, &mut resolve) {
            Ok(e) => out[k] = Some(e),
            Err(e) => errors.push(spec.expr_error(
                Kind::Expression,
                expr,
                e.span,
                format!("{} (relabel expressions use joint names)", e.message),
            )),
        }
    }
    for (j, e) in joints.iter().zip(&out) {
        if e.is_none() && !spec.relabel.iter().any(|(n, _)| n.value == *j) {
            errors.push(SpecError::whole(
                Kind::MissingJoint,
                format!("[relabel] has no entry for joint '{j}'"),
            ));
        }
    }
    out.into_iter().flatten().collect()
}

fn unknown_joint(joint: &Located<String>, joints: &[String]) -> SpecError {
    SpecError::at(
        Kind::UnknownJoint,
        joint.loc,
        format!(
            "unknown joint '{}' (the URDF's joints: {})",
            joint.value,
            joints.join(", ")
        ),
    )
}

/// The reduced model of one phase at one θ, as `pdac eval --robot` reports it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedPoint {
    /// θ.
    pub theta: f64,
    /// M(θ) (Eq. 7).
    pub m: f64,
    /// G(θ) (Eq. 8).
    pub g: f64,
    /// D(θ) with D(θ₀) = 0 (θ₀ = 0 in the range, else its lower end).
    pub d: f64,
    /// q = f(θ).
    pub q: Vec<f64>,
    /// f′(θ).
    pub dq_dtheta: Vec<f64>,
}

/// Why a reduced model could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PointError {
    /// No phase of that name.
    #[error("no phase '{name}' (phases: {phases})")]
    UnknownPhase {
        /// The name asked for.
        name: String,
        /// The phases there are.
        phases: String,
    },
    /// A θ outside the range of a phase whose D is a Chebyshev expansion.
    #[error("θ = {theta} is outside phase '{phase}''s range [{lo}, {hi}], where its D is defined")]
    OutOfRange {
        /// The phase.
        phase: String,
        /// θ.
        theta: f64,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// The model has no finite value there.
    #[error("at θ = {theta}: {error}")]
    Eval {
        /// θ.
        theta: f64,
        /// What failed.
        error: crate::sym::EvalError,
    },
}

impl Compiled {
    /// Evaluate the derived expressions of a phase's reduced model at each θ, with the
    /// parameters at their (possibly overridden) defaults.
    pub fn eval_phase(&self, phase: &str, thetas: &[f64]) -> Result<Vec<ReducedPoint>, PointError> {
        let ph = self.phase(phase).ok_or_else(|| PointError::UnknownPhase {
            name: phase.to_string(),
            phases: self
                .phases
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })?;
        let r = &ph.reduced;
        let n = r.q.len();
        let mut outs = vec![r.m, r.g];
        outs.extend(&r.q);
        outs.extend(&r.dq);
        if let Some(d) = ph.d_normalized {
            outs.push(d);
        }
        let arena = &self.arena;
        let tape = crate::sym::Tape::new(arena, &outs);
        let mut values = crate::sym::default_values(arena);
        thetas
            .iter()
            .map(|&theta| {
                values[r.theta.index()] = Some(theta);
                let v = tape
                    .eval(&values)
                    .map_err(|error| PointError::Eval { theta, error })?;
                let d = match &r.d {
                    Antiderivative::Exact(_) => v[2 + 2 * n],
                    Antiderivative::Chebyshev(c) => {
                        let (lo, hi) = c.range;
                        if !(lo..=hi).contains(&theta) {
                            return Err(PointError::OutOfRange {
                                phase: ph.name.clone(),
                                theta,
                                lo,
                                hi,
                            });
                        }
                        c.eval(theta)
                    }
                };
                Ok(ReducedPoint {
                    theta,
                    m: v[0],
                    g: v[1],
                    d,
                    q: v[2..2 + n].to_vec(),
                    dq_dtheta: v[2 + n..2 + 2 * n].to_vec(),
                })
            })
            .collect()
    }
}
