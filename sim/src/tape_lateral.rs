//! The lateral robot contract (`pdac_runtime::LateralWalker`) on the compiler's tapes, for a
//! lateral spec in the CIPM form compiled at run time: the same expressions the emitter prints
//! (the full model, the two phases' M, G, interlock and closed-form D), interpreted, with the
//! step's φ₀…φ₃ and Δl set as parameter values. The lateral twin of [`crate::tape`].

use std::sync::Arc;

use pdac_codegen::compile::Compiled;
use pdac_codegen::integrate::Antiderivative;
use pdac_codegen::sym::{SymbolKind, Tape};
use pdac_codegen::walker::LATERAL_PARAMETERS;
use pdac_runtime::lateral::Step;
use pdac_runtime::{FullModel, LateralWalker, Precompute, ReducedModel};

use crate::tape::TapeError;

/// The programs of one lateral robot, shared by every copy.
#[derive(Debug)]
struct Programs {
    name: String,
    joints: [String; 2],
    q: [usize; 2],
    qd: [usize; 2],
    theta: usize,
    /// M (row-major), G, C on (q, q̇).
    full: Tape,
    /// Phases A and B.
    phases: [PhaseProgram; 2],
    /// The symbols of φ₀, φ₁, φ₂, φ₃, Δl, l₀ ([`LATERAL_PARAMETERS`]).
    parameters: [usize; 6],
    /// Every parameter: (name, symbol index).
    named: Vec<(String, usize)>,
}

/// One phase's program: m, g, q (2), f′ (2), f″ (2), D on θ; its range and which fᵢ are
/// monotone.
type PhaseProgram = (Tape, (f64, f64), [bool; 2]);

/// A compiled lateral robot on tapes, with its parameter values.
#[derive(Debug, Clone)]
pub struct TapeLateral {
    programs: Arc<Programs>,
    values: Arc<Vec<Option<f64>>>,
}

/// The full 2-DOF model of a [`TapeLateral`].
#[derive(Debug, Clone)]
pub struct TapeLateralFull(TapeLateral);

/// One phase of a [`TapeLateral`] for one step (0: A, 1: B).
#[derive(Debug, Clone)]
pub struct TapeLateralPhase {
    robot: TapeLateral,
    which: usize,
}

impl TapeLateral {
    /// The lateral robot of a compiled spec in the CIPM form.
    pub fn new(compiled: &Compiled) -> Result<Self, TapeError> {
        let robot = compiled.spec.name.clone();
        let not = |why: String| TapeError::NotAWalker {
            robot: robot.clone(),
            why,
        };
        // The walking stage takes a compiled robot over; the caller keeps its own.
        let w = pdac_codegen::walker::derive(compiled.clone()).map_err(|e| not(e.to_string()))?;
        let parts = w.lateral.clone().map_err(&not)?;
        let c = &w.compiled;
        let d = &c.dynamics;
        let arena = c.arena();
        let phase = |i: usize| -> Result<PhaseProgram, TapeError> {
            let ph = &c.phases[i];
            let r = &ph.reduced;
            let dn = match (&r.d, ph.d_normalized) {
                (Antiderivative::Exact(_), Some(dn)) => dn,
                _ => {
                    return Err(not(format!(
                        "its phase '{}' has no closed-form D, which a lateral step's \
                         parameters need",
                        ph.name
                    )));
                }
            };
            let mut out = vec![r.m, r.g];
            out.extend(&r.q);
            out.extend(&r.dq);
            out.extend(&r.ddq);
            out.push(dn);
            Ok((
                Tape::new(arena, &out),
                r.range,
                [r.monotone[0], r.monotone[1]],
            ))
        };
        let symbol = |name: &str| {
            arena
                .find_symbol(name)
                .filter(|s| arena.symbol(*s).kind == SymbolKind::Parameter)
                .map(|s| s.index())
                .ok_or_else(|| not(format!("it has no parameter '{name}'")))
        };
        let mut parameters = [0usize; 6];
        for (slot, name) in parameters.iter_mut().zip(LATERAL_PARAMETERS) {
            *slot = symbol(name)?;
        }
        let programs = Programs {
            name: robot.clone(),
            joints: [d.joint_names[0].clone(), d.joint_names[1].clone()],
            q: [d.q[0].index(), d.q[1].index()],
            qd: [d.qd[0].index(), d.qd[1].index()],
            theta: c.theta.index(),
            full: Tape::new(arena, &d.outputs()),
            phases: [phase(parts.phase_a)?, phase(parts.phase_b)?],
            parameters,
            named: arena
                .symbols()
                .iter()
                .enumerate()
                .filter(|(_, s)| s.kind == SymbolKind::Parameter)
                .map(|(i, s)| (s.name.clone(), i))
                .collect(),
        };
        Ok(TapeLateral {
            programs: Arc::new(programs),
            values: Arc::new(pdac_codegen::sym::default_values(arena)),
        })
    }

    fn eval(
        &self,
        tape: &Tape,
        q: Option<&[f64; 2]>,
        qd: Option<&[f64; 2]>,
        theta: Option<f64>,
    ) -> Vec<f64> {
        let p = &self.programs;
        let mut v = (*self.values).clone();
        for (syms, x) in [(p.q, q), (p.qd, qd)] {
            if let Some(x) = x {
                v[syms[0]] = Some(x[0]);
                v[syms[1]] = Some(x[1]);
            }
        }
        if let Some(t) = theta {
            v[p.theta] = Some(t);
        }
        tape.eval(&v)
            .unwrap_or_else(|_| vec![f64::NAN; tape.output_count()])
    }

    /// Set a parameter by name (a spec parameter, or a URDF number such as `m_LINK`).
    pub fn set_parameter(
        &mut self,
        name: &str,
        value: f64,
    ) -> Result<(), pdac_runtime::ParameterError> {
        if !value.is_finite() {
            return Err(pdac_runtime::ParameterError::NotFinite);
        }
        let (_, i) = self
            .programs
            .named
            .iter()
            .find(|(n, _)| n == name)
            .ok_or(pdac_runtime::ParameterError::Unknown)?;
        Arc::make_mut(&mut self.values)[*i] = Some(value);
        Ok(())
    }

    fn parameter(&self, k: usize) -> f64 {
        self.values[self.programs.parameters[k]].unwrap_or(f64::NAN)
    }
}

impl LateralWalker for TapeLateral {
    type Full = TapeLateralFull;
    type PhaseA = TapeLateralPhase;
    type PhaseB = TapeLateralPhase;

    fn name(&self) -> &str {
        &self.programs.name
    }
    fn full(&self) -> TapeLateralFull {
        TapeLateralFull(self.clone())
    }
    fn phases(&self, s: &Step) -> (TapeLateralPhase, TapeLateralPhase) {
        let mut values = (*self.values).clone();
        let p = &self.programs.parameters;
        for (k, v) in [s.phi0, s.phi1, s.phi2, s.phi3, s.dl]
            .into_iter()
            .enumerate()
        {
            values[p[k]] = Some(v);
        }
        let robot = TapeLateral {
            programs: self.programs.clone(),
            values: Arc::new(values),
        };
        (
            TapeLateralPhase {
                robot: robot.clone(),
                which: 0,
            },
            TapeLateralPhase { robot, which: 1 },
        )
    }
    fn step(&self) -> Step {
        Step {
            phi0: self.parameter(0),
            phi1: self.parameter(1),
            phi2: self.parameter(2),
            phi3: self.parameter(3),
            dl: self.parameter(4),
        }
    }
    fn nominal_length(&self) -> f64 {
        self.parameter(5)
    }
}

impl FullModel<2> for TapeLateralFull {
    fn joint_names(&self) -> [&str; 2] {
        let j = &self.0.programs.joints;
        [&j[0], &j[1]]
    }
    fn mass_matrix(&self, q: &[f64; 2]) -> [[f64; 2]; 2] {
        self.dynamics(q, &[0.0; 2]).0
    }
    fn gravity(&self, q: &[f64; 2]) -> [f64; 2] {
        self.dynamics(q, &[0.0; 2]).1
    }
    fn coriolis(&self, q: &[f64; 2], qd: &[f64; 2]) -> [f64; 2] {
        self.dynamics(q, qd).2
    }
    fn dynamics(&self, q: &[f64; 2], qd: &[f64; 2]) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
        let v = self.0.eval(&self.0.programs.full, Some(q), Some(qd), None);
        ([[v[0], v[1]], [v[2], v[3]]], [v[4], v[5]], [v[6], v[7]])
    }
}

impl TapeLateralPhase {
    fn at(&self, theta: f64) -> Vec<f64> {
        let tape = &self.robot.programs.phases[self.which].0;
        self.robot.eval(tape, None, None, Some(theta))
    }
}

impl ReducedModel<2> for TapeLateralPhase {
    fn range(&self) -> (f64, f64) {
        self.robot.programs.phases[self.which].1
    }
    fn m(&self, theta: f64) -> f64 {
        self.at(theta)[0]
    }
    fn g(&self, theta: f64) -> f64 {
        self.at(theta)[1]
    }
    fn d(&self, theta: f64) -> f64 {
        self.at(theta)[8]
    }
    fn q(&self, theta: f64) -> [f64; 2] {
        let v = self.at(theta);
        [v[2], v[3]]
    }
    fn dq_dtheta(&self, theta: f64) -> [f64; 2] {
        let v = self.at(theta);
        [v[4], v[5]]
    }
    fn d2q_dtheta2(&self, theta: f64) -> [f64; 2] {
        let v = self.at(theta);
        [v[6], v[7]]
    }
    fn monotone(&self, j: usize) -> bool {
        self.robot.programs.phases[self.which]
            .2
            .get(j)
            .copied()
            .unwrap_or(false)
    }
}

/// On tapes the plain form is the evaluated one: precomputing changes nothing.
impl Precompute<2> for TapeLateralPhase {
    type Out = TapeLateralPhase;
    fn precompute(&self) -> TapeLateralPhase {
        self.clone()
    }
}
