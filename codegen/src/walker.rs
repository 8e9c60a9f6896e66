//! The walking stage: what the controller and the plants need beyond the reduced model, derived
//! once from a [`Compiled`] robot — the spec's contact points and their Jacobians, the centre of
//! mass, each phase's reduced impact maps (θ⁺, the paper's gain, the exact gain; Eqs. 36-40),
//! θ of a configuration, and the full rigid impact on the floating extended model with
//! relabelling. Emission ([`crate::build`]) only prints these, and the tapes of `pdac-sim`
//! evaluate the same expressions.
//!
//! A robot is a *walker* (it implements `pdac_runtime::Walker`) when all of it exists: one
//! phase, the contacts `stance_foot` and `swing_foot`, a `[relabel]` and an affine passive
//! joint. [`Walking::walker`] says why not otherwise, as a sentence.

use crate::compile::Compiled;
use crate::diagnostics::Diagnostics;
use crate::dynamics::{Dynamics, Options};
use crate::integrate::Antiderivative;
use crate::reduced_impact::{NoImpact, ReducedImpact, reduced_impact};
use crate::spec::{SpecError, SpecErrorKind};
use crate::sym::{Arena, ExprId, SymbolMap};

/// A named contact point of the full model and its Jacobian.
#[derive(Debug, Clone)]
pub struct ContactPoint {
    /// The contact's name in the spec.
    pub name: String,
    /// Its world position as expressions of q.
    pub point: [ExprId; 3],
    /// ∂point/∂q: three rows, one column per joint.
    pub jacobian: [Vec<ExprId>; 3],
}

/// The full rigid impact's ingredients: the extended (floating-base) model and the Jacobians,
/// in the extended model's own arena, and the relabelling in the main arena.
#[derive(Debug, Clone)]
pub struct RigidParts {
    /// The extended model's own arena.
    pub arena: Arena,
    /// The extended model: three base translations, then the joints, derived in
    /// [`RigidParts::arena`].
    pub extended: Dynamics,
    /// The extended model's parameters as the main model's, made where the extended model is
    /// derived (from the same robot, so each number has the same name in both).
    pub parameters: SymbolMap,
    /// Rows of the new stance (swing) foot's Jacobian that are not structurally zero (extended
    /// arena).
    pub swing_jacobian: Vec<Vec<ExprId>>,
    /// Which world axes (0 x, 1 y, 2 z) those rows are.
    pub swing_rows: Vec<usize>,
    /// The old stance foot's Jacobian, three rows (extended arena).
    pub stance_jacobian: Vec<Vec<ExprId>>,
    /// The relabelling R(q), main arena.
    pub relabel: Vec<ExprId>,
    /// ∂R/∂q, main arena, row-major.
    pub relabel_jacobian: Vec<Vec<ExprId>>,
}

/// What makes the robot walk, when it does (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct WalkerParts {
    /// The passive joint's index in q.
    pub passive: usize,
    /// Index of `stance_foot` in [`Walking::contacts`].
    pub stance: usize,
    /// Index of `swing_foot` in [`Walking::contacts`].
    pub swing: usize,
    /// The phase's impact maps.
    pub impact: ReducedImpact,
    /// Whether D(θ) is a Chebyshev expansion tabulated at the compiled parameters (then the
    /// parameters cannot be changed at run time).
    pub tabulated: bool,
    /// The spec's `[gait]`: the parameter gait design solves for and its search interval.
    pub design: Option<(String, (f64, f64))>,
}

/// The walking stage's output.
#[derive(Debug, Clone)]
pub struct Walking {
    /// The compiled robot, handed on: its arena ([`Compiled::arena`]) now also holds the
    /// expressions below (the stage only adds to it; the compiled robot's own expressions and
    /// fields are as [`crate::compile::compile`] left them).
    pub compiled: Compiled,
    /// The spec's contacts, in spec order.
    pub contacts: Vec<ContactPoint>,
    /// The centre of mass, Σ m·c / Σ m.
    pub center_of_mass: [ExprId; 3],
    /// ∂/∂q of the centre of mass.
    pub center_of_mass_jacobian: [Vec<ExprId>; 3],
    /// Each phase's reduced impact maps, or why it has none.
    pub impacts: Vec<Result<ReducedImpact, NoImpact>>,
    /// The full rigid impact, when the spec has the contacts and the relabelling it needs.
    pub rigid: Option<RigidParts>,
    /// The walker, or why the robot is not one (a sentence).
    pub walker: Result<WalkerParts, String>,
    /// The lateral robot in the CIPM form, or why the robot is not one (a sentence).
    pub lateral: Result<LateralParts, String>,
}

/// The run-time parameters of a lateral robot in the CIPM form (`pdac_runtime::LateralWalker`):
/// the step's φ₀…φ₃ and Δl, and the nominal length l₀ (paper Fig. 7(a)).
pub const LATERAL_PARAMETERS: [&str; 6] = ["phi0", "phi1", "phi2", "phi3", "dl", "l0"];

/// What makes the robot a lateral CIPM robot, when it is one: two joints, the passive angle φ
/// first and a prismatic length l, phases named `A` and `B`, and the run-time parameters
/// [`LATERAL_PARAMETERS`].
#[derive(Debug, Clone, PartialEq)]
pub struct LateralParts {
    /// Phase A's index in the compiled phases.
    pub phase_a: usize,
    /// Phase B's index.
    pub phase_b: usize,
}

/// Derive the walking stage of a compiled robot, which it takes over: its expressions are added
/// to the compiled robot's arena, and [`Walking`] hands both on. Errors: a contact on a link the
/// URDF lacks (at its place in the spec).
pub fn derive(mut compiled: Compiled) -> Result<Walking, Diagnostics> {
    // The stage holds the arena while it adds to it, and reads the rest of the robot.
    let mut arena = std::mem::take(&mut compiled.arena);
    let (a, c) = (&mut arena, &compiled);
    let d = &c.dynamics;
    let mut contacts = Vec::new();
    for k in &c.spec.contacts {
        let point = d.link_point(a, &k.link.value, k.point).map_err(|e| {
            let err = SpecError::at(SpecErrorKind::Contact, k.link.loc, e.to_string());
            Diagnostics::from(c.spec.errors(vec![err]))
        })?;
        let jacobian = d.jacobian(a, point);
        contacts.push(ContactPoint {
            name: k.name.clone(),
            point,
            jacobian,
        });
    }
    let inv = a.pow(d.total_mass, -1);
    let com = d.first_moment.map(|x| a.mul(x, inv));
    let com_jacobian = d.jacobian(a, com);
    let impacts: Vec<_> = (0..c.phases.len())
        .map(|i| reduced_impact(a, c, i))
        .collect();
    let rigid = rigid_parts(a, c);
    let walker = walker_parts(c, &contacts, &impacts, rigid.is_some());
    let lateral = lateral_parts(a, c);
    compiled.arena = arena;
    Ok(Walking {
        compiled,
        contacts,
        center_of_mass: com,
        center_of_mass_jacobian: com_jacobian,
        impacts,
        rigid,
        walker,
        lateral,
    })
}

fn lateral_parts(a: &Arena, c: &Compiled) -> Result<LateralParts, String> {
    let d = &c.dynamics;
    let prismatic = d
        .joints()
        .nth(1)
        .is_some_and(|j| matches!(j.kind, crate::model::JointKind::Prismatic { .. }));
    if d.joint_names.len() != 2 || c.passive != 0 || !prismatic {
        return Err(
            "the lateral CIPM needs two joints: the passive angle first, then a \
                    prismatic length"
                .into(),
        );
    }
    let phase = |name: &str| {
        c.phases
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| format!("the lateral CIPM needs a phase named '{name}'"))
    };
    let (phase_a, phase_b) = (phase("A")?, phase("B")?);
    for name in LATERAL_PARAMETERS {
        let is_parameter = a
            .find_symbol(name)
            .is_some_and(|s| a.symbol(s).kind == crate::sym::SymbolKind::Parameter);
        if !is_parameter {
            return Err(format!(
                "the lateral CIPM needs the run-time parameter '{name}' in [parameters]"
            ));
        }
    }
    Ok(LateralParts { phase_a, phase_b })
}

fn walker_parts(
    c: &Compiled,
    contacts: &[ContactPoint],
    impacts: &[Result<ReducedImpact, NoImpact>],
    rigid: bool,
) -> Result<WalkerParts, String> {
    if c.phases.len() != 1 {
        return Err(format!(
            "the spec has {} phases ({}); the sagittal walker needs exactly one",
            c.phases.len(),
            c.phases
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let find = |name: &str| {
        contacts
            .iter()
            .position(|k| k.name == name)
            .ok_or_else(|| format!("the spec has no contact named '{name}' in [contacts]"))
    };
    let stance = find("stance_foot")?;
    let swing = find("swing_foot")?;
    let impact = match &impacts[0] {
        Ok(i) => *i,
        Err(e) => return Err(format!("it has no reduced impact map: {e}")),
    };
    if !rigid {
        return Err("it has no full rigid impact (it needs [relabel])".into());
    }
    Ok(WalkerParts {
        passive: c.passive,
        stance,
        swing,
        impact,
        tabulated: matches!(c.phases[0].reduced.d, Antiderivative::Chebyshev(_)),
        design: c
            .spec
            .gait
            .as_ref()
            .map(|g| (g.design.value.clone(), g.range)),
    })
}

/// The extended (floating-base) model and the Jacobians of the rigid impact, when the spec has
/// `stance_foot` and `swing_foot` contacts and a `[relabel]`.
fn rigid_parts(a: &mut Arena, c: &Compiled) -> Option<RigidParts> {
    if c.relabel.is_empty() {
        return None;
    }
    let find = |name: &str| {
        c.spec
            .contacts
            .iter()
            .find(|k| k.name == name)
            .map(|k| (k.link.value.clone(), k.point))
    };
    let (swing_link, swing_point) = find("swing_foot")?;
    let (stance_link, stance_point) = find("stance_foot")?;
    let mut ext_arena = Arena::new();
    let ext = Dynamics::derive(
        &mut ext_arena,
        &c.robot.with_floating_translation(),
        &Options::default(),
    );
    let sw = ext
        .link_point(&mut ext_arena, &swing_link, swing_point)
        .ok()?;
    let st = ext
        .link_point(&mut ext_arena, &stance_link, stance_point)
        .ok()?;
    let jsw = ext.jacobian(&mut ext_arena, sw);
    let jst = ext.jacobian(&mut ext_arena, st);
    let mut swing_jacobian = Vec::new();
    let mut swing_rows = Vec::new();
    for (r, row) in jsw.iter().enumerate() {
        if row.iter().any(|&e| !ext_arena.is_num(e, 0.0)) {
            swing_jacobian.push(row.clone());
            swing_rows.push(r);
        }
    }
    let q = &c.dynamics.q;
    let relabel_jacobian = c
        .relabel
        .iter()
        .map(|&e| q.iter().map(|&s| a.diff(e, s)).collect())
        .collect();
    let parameters = SymbolMap::parameters(&ext_arena, a);
    Some(RigidParts {
        arena: ext_arena,
        parameters,
        extended: ext,
        swing_jacobian,
        swing_rows,
        stance_jacobian: jst.to_vec(),
        relabel: c.relabel.clone(),
        relabel_jacobian,
    })
}
