//! The robot contract on the compiler's tapes: a spec compiled at run time walks without
//! recompiling pdac. [`TapeWalker`] evaluates the very expressions the emitter prints (the
//! walking stage of `pdac_codegen::walker`, flattened into [`Tape`]s) and implements the same
//! traits as emitted code — `FullModel`, `ReducedModel` and `Walker` — so that the simulator and
//! the controller run it unchanged. A test walks a shipped robot both ways and holds them equal.
//!
//! Slower than emitted code (an interpreter, with a small allocation per call) and meant for the
//! command line; a robot that walks on hardware is emitted.

use std::sync::Arc;

use pdac_codegen::compile::Compiled;
use pdac_codegen::integrate::{Antiderivative, ChebyshevD};
use pdac_codegen::sym::{ExprId, SymbolKind, Tape, default_values};
use pdac_codegen::walker::Walking;
use pdac_runtime::{FullModel, ImpactMaps, ParameterError, ReducedModel, RigidImpact, Walker};

/// Why a compiled robot cannot be walked on tapes.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TapeError {
    /// The robot is not a walker (the walking stage says why).
    #[error("robot '{robot}' cannot walk: {why}")]
    NotAWalker {
        /// The robot.
        robot: String,
        /// Why.
        why: String,
    },
    /// The robot has another number of joints than asked for.
    #[error("robot '{robot}' has {have} joints, not {want}")]
    Joints {
        /// The robot.
        robot: String,
        /// Its joints.
        have: usize,
        /// Asked for.
        want: usize,
    },
}

/// What a symbol of the extended (floating-base) model's arena stands for in the walker.
#[derive(Debug, Clone, Copy)]
enum ExtendedSymbol {
    /// The main arena's parameter it stands for ([`pdac_codegen::walker::RigidParts::parameters`],
    /// its index).
    Parameter(usize),
    /// Joint j's coordinate.
    Joint(usize),
    /// A base translation (0 at the impact: the stance foot at the origin), or a variable the
    /// extended programs do not read (velocities).
    Zero,
}

/// The programs of one robot, shared by every copy of its walker.
#[derive(Debug)]
struct Programs {
    name: String,
    joints: Vec<String>,
    passive: usize,
    range: (f64, f64),
    /// Which fᵢ are monotone on the range (the compiler's finding).
    monotone: Vec<bool>,
    /// The main arena's symbols: (name, is a parameter).
    symbols: Vec<(String, bool)>,
    q: Vec<usize>,
    qd: Vec<usize>,
    theta: usize,
    /// M (row-major), G, C on (q, q̇).
    full: Tape,
    /// m, g, q (N), f′ (N), f″ (N), and D when exact, on θ.
    phase: Tape,
    /// M, G and D (when exact) alone, each on θ: the period's quadrature evaluates them by the
    /// thousand (M·G ten times a node near a turning point), and the whole phase tape (the
    /// interlock and its two derivatives besides) costs several times one of them.
    m: Tape,
    /// G on θ.
    g: Tape,
    /// D on θ, when exact.
    d: Option<Tape>,
    /// M·G on θ, when D has no closed form (for refitting its Chebyshev expansion).
    mg: Option<Tape>,
    /// θ⁺, H_s, exact gain on θ.
    impact: Tape,
    /// Stance contact (3), swing contact (3), centre of mass (3), on q.
    points: Tape,
    /// The swing contact's Jacobian (3N, row-major) on q.
    swing_jacobian: Tape,
    /// The centre of mass's Jacobian (3N, row-major) on q.
    com_jacobian: Tape,
    /// θ of q (the simulator's hot path reads it at every integration stage).
    theta_of_q: Tape,
    /// The extended model's M_e, swing rows, stance Jacobian, on the extended arena.
    extended: Tape,
    /// What each extended arena symbol reads.
    extended_symbols: Vec<ExtendedSymbol>,
    swing_rows: Vec<usize>,
    /// R(q) (N), ∂R/∂q (N², row-major) on q.
    relabel: Tape,
    design: Option<(String, (f64, f64))>,
    /// The passive interlock is not affine: θ⁺ and θ of q invert it numerically (see
    /// `pdac_codegen::reduced_impact::ReducedImpact::inverse`).
    inverse: bool,
}

/// A compiled robot walking on tapes, with its parameters (see the module doc).
#[derive(Debug, Clone)]
pub struct TapeWalker<const N: usize> {
    programs: Arc<Programs>,
    /// Values of the main arena's symbols: the parameters set, the variables unbound.
    values: Vec<Option<f64>>,
    /// D in Chebyshev form, when D has no closed form: fitted at these parameters.
    chebyshev: Option<Arc<ChebyshevD>>,
}

/// The full model of a [`TapeWalker`].
#[derive(Debug, Clone)]
pub struct TapeFull<const N: usize>(TapeWalker<N>);

/// The reduced phase of a [`TapeWalker`].
#[derive(Debug, Clone)]
pub struct TapePhase<const N: usize>(TapeWalker<N>);

impl<const N: usize> TapeWalker<N> {
    /// The walker of a compiled robot with `N` joints.
    pub fn new(compiled: &Compiled) -> Result<Self, TapeError> {
        // The walking stage takes a compiled robot over; the caller keeps its own.
        let walking =
            pdac_codegen::walker::derive(compiled.clone()).map_err(|e| TapeError::NotAWalker {
                robot: compiled.spec.name.clone(),
                why: e.to_string(),
            })?;
        Self::of_walking(&walking)
    }

    /// The walker of a robot's walking stage.
    pub fn of_walking(w: &Walking) -> Result<Self, TapeError> {
        let c = &w.compiled;
        let robot = c.spec.name.clone();
        let parts = w.walker.clone().map_err(|why| TapeError::NotAWalker {
            robot: robot.clone(),
            why,
        })?;
        let d = &c.dynamics;
        let n = d.dof();
        if n != N {
            return Err(TapeError::Joints {
                robot,
                have: n,
                want: N,
            });
        }
        let arena = c.arena();
        let ph = &c.phases[0];
        let r = &ph.reduced;
        let mut phase_out = vec![r.m, r.g];
        phase_out.extend(&r.q);
        phase_out.extend(&r.dq);
        phase_out.extend(&r.ddq);
        let mut d_alone = None;
        let chebyshev = match (&r.d, ph.d_normalized) {
            (Antiderivative::Exact(_), Some(dn)) => {
                phase_out.push(dn);
                d_alone = Some(dn);
                None
            }
            (Antiderivative::Chebyshev(ch), _) => Some(Arc::new(ch.clone())),
            (Antiderivative::Exact(_), None) => {
                return Err(TapeError::NotAWalker {
                    robot,
                    why: "its D has no normalised form".into(),
                });
            }
        };
        let im = parts.impact;
        let (stance, swing) = (&w.contacts[parts.stance], &w.contacts[parts.swing]);
        let mut points: Vec<ExprId> = stance.point.to_vec();
        points.extend(swing.point);
        points.extend(w.center_of_mass);
        let flat = |j: &[Vec<ExprId>; 3]| j.iter().flatten().copied().collect::<Vec<_>>();
        let Some(rigid) = &w.rigid else {
            return Err(TapeError::NotAWalker {
                robot,
                why: "it has no full rigid impact".into(),
            });
        };
        let ext = &rigid.extended;
        let mut ext_out: Vec<ExprId> = ext.mass_matrix.iter().flatten().copied().collect();
        ext_out.extend(rigid.swing_jacobian.iter().flatten());
        ext_out.extend(rigid.stance_jacobian.iter().flatten());
        // The extended model's parameters are the main model's through the walking stage's
        // symbol map.
        let parameter_of: std::collections::HashMap<usize, usize> = rigid
            .parameters
            .iter()
            .map(|(e, m)| (e.index(), m.index()))
            .collect();
        let mut extended_symbols = Vec::new();
        for (i, s) in rigid.arena.symbols().iter().enumerate() {
            extended_symbols.push(match ext.q.iter().position(|x| x.index() == i) {
                Some(k) if k < 3 => ExtendedSymbol::Zero,
                Some(k) => ExtendedSymbol::Joint(k - 3),
                None if s.kind != SymbolKind::Parameter => ExtendedSymbol::Zero,
                None => match parameter_of.get(&i) {
                    Some(&m) => ExtendedSymbol::Parameter(m),
                    None => {
                        return Err(TapeError::NotAWalker {
                            robot,
                            why: format!(
                                "the rigid impact's parameter '{}' is not one of the model's",
                                s.name
                            ),
                        });
                    }
                },
            });
        }
        let mut relabel_out = rigid.relabel.clone();
        relabel_out.extend(rigid.relabel_jacobian.iter().flatten());
        let programs = Programs {
            name: c.spec.name.clone(),
            joints: d.joint_names.clone(),
            passive: parts.passive,
            range: r.range,
            monotone: r.monotone.clone(),
            symbols: arena
                .symbols()
                .iter()
                .map(|s| (s.name.clone(), s.kind == SymbolKind::Parameter))
                .collect(),
            q: d.q.iter().map(|s| s.index()).collect(),
            qd: d.qd.iter().map(|s| s.index()).collect(),
            theta: r.theta.index(),
            full: Tape::new(arena, &d.outputs()),
            phase: Tape::new(arena, &phase_out),
            m: Tape::new(arena, &[r.m]),
            g: Tape::new(arena, &[r.g]),
            d: d_alone.map(|dn| Tape::new(arena, &[dn])),
            mg: chebyshev.as_ref().map(|_| Tape::new(arena, &[r.mg])),
            impact: Tape::new(arena, &[im.theta_plus, im.paper_gain, im.exact_gain]),
            points: Tape::new(arena, &points),
            swing_jacobian: Tape::new(arena, &flat(&swing.jacobian)),
            com_jacobian: Tape::new(arena, &flat(&w.center_of_mass_jacobian)),
            theta_of_q: Tape::new(arena, &[im.theta_of_q]),
            extended: Tape::new(&rigid.arena, &ext_out),
            extended_symbols,
            swing_rows: rigid.swing_rows.clone(),
            relabel: Tape::new(arena, &relabel_out),
            design: parts.design.clone(),
            inverse: im.inverse,
        };
        Ok(TapeWalker {
            programs: Arc::new(programs),
            values: default_values(arena),
            chebyshev,
        })
    }

    /// Evaluate `tape` with the joint coordinates (and velocities, and θ) given; NaN outputs
    /// where the expressions have no finite value.
    fn eval(
        &self,
        tape: &Tape,
        q: Option<&[f64]>,
        qd: Option<&[f64]>,
        theta: Option<f64>,
    ) -> Vec<f64> {
        let p = &self.programs;
        let mut v = self.values.clone();
        if let Some(q) = q {
            for (s, x) in p.q.iter().zip(q) {
                v[*s] = Some(*x);
            }
        }
        if let Some(qd) = qd {
            for (s, x) in p.qd.iter().zip(qd) {
                v[*s] = Some(*x);
            }
        }
        if let Some(t) = theta {
            v[p.theta] = Some(t);
        }
        match tape.eval(&v) {
            Ok(out) => out,
            // Every output NaN: the plants and the controller treat a non-finite value as a
            // failure, never as a number.
            Err(_) => vec![f64::NAN; tape.output_count()],
        }
    }

    /// A tape of q alone.
    fn of_q(&self, tape: &Tape, q: &[f64; N]) -> Vec<f64> {
        self.eval(tape, Some(q), None, None)
    }
}

fn rows<const N: usize>(flat: &[f64]) -> [[f64; N]; 3] {
    let mut out = [[0.0; N]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        row.copy_from_slice(&flat[r * N..(r + 1) * N]);
    }
    out
}

fn array<const K: usize>(flat: &[f64]) -> [f64; K] {
    let mut out = [0.0; K];
    out.copy_from_slice(&flat[..K]);
    out
}

impl<const N: usize> FullModel<N> for TapeFull<N> {
    fn joint_names(&self) -> [&str; N] {
        Walker::joint_names(&self.0)
    }
    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; N]; N] {
        self.dynamics(q, &[0.0; N]).0
    }
    fn gravity(&self, q: &[f64; N]) -> [f64; N] {
        self.dynamics(q, &[0.0; N]).1
    }
    fn coriolis(&self, q: &[f64; N], qd: &[f64; N]) -> [f64; N] {
        self.dynamics(q, qd).2
    }
    fn dynamics(&self, q: &[f64; N], qd: &[f64; N]) -> ([[f64; N]; N], [f64; N], [f64; N]) {
        let v = self.0.eval(&self.0.programs.full, Some(q), Some(qd), None);
        let mut m = [[0.0; N]; N];
        for (i, row) in m.iter_mut().enumerate() {
            row.copy_from_slice(&v[i * N..(i + 1) * N]);
        }
        (
            m,
            array(&v[N * N..N * N + N]),
            array(&v[N * N + N..N * N + 2 * N]),
        )
    }
}

impl<const N: usize> TapePhase<N> {
    fn at(&self, theta: f64) -> Vec<f64> {
        self.0.eval(&self.0.programs.phase, None, None, Some(theta))
    }
}

impl<const N: usize> ReducedModel<N> for TapePhase<N> {
    fn range(&self) -> (f64, f64) {
        self.0.programs.range
    }
    fn m(&self, theta: f64) -> f64 {
        self.0.eval(&self.0.programs.m, None, None, Some(theta))[0]
    }
    fn g(&self, theta: f64) -> f64 {
        self.0.eval(&self.0.programs.g, None, None, Some(theta))[0]
    }
    fn d(&self, theta: f64) -> f64 {
        match (&self.0.chebyshev, &self.0.programs.d) {
            (Some(ch), _) => {
                let x = (2.0 * theta - ch.range.0 - ch.range.1) / (ch.range.1 - ch.range.0);
                pdac_runtime::math::chebyshev(&ch.coeffs, x)
            }
            (None, Some(d)) => self.0.eval(d, None, None, Some(theta))[0],
            (None, None) => self.at(theta)[2 + 3 * N],
        }
    }
    fn q(&self, theta: f64) -> [f64; N] {
        array(&self.at(theta)[2..2 + N])
    }
    fn dq_dtheta(&self, theta: f64) -> [f64; N] {
        array(&self.at(theta)[2 + N..2 + 2 * N])
    }
    fn d2q_dtheta2(&self, theta: f64) -> [f64; N] {
        array(&self.at(theta)[2 + 2 * N..2 + 3 * N])
    }
    fn monotone(&self, j: usize) -> bool {
        self.0.programs.monotone.get(j).copied().unwrap_or(false)
    }
}

impl<const N: usize> Walker<N> for TapeWalker<N> {
    type Full = TapeFull<N>;
    type Phase = TapePhase<N>;
    type Planner = TapePhase<N>;

    fn name(&self) -> &str {
        &self.programs.name
    }
    fn passive(&self) -> usize {
        self.programs.passive
    }
    fn full(&self) -> TapeFull<N> {
        TapeFull(self.clone())
    }
    fn phase(&self) -> TapePhase<N> {
        TapePhase(self.clone())
    }
    fn planner(&self) -> TapePhase<N> {
        TapePhase(self.clone())
    }
    fn impact(&self, theta_minus: f64) -> ImpactMaps {
        let v = self.eval(&self.programs.impact, None, None, Some(theta_minus));
        if self.programs.inverse {
            let phase = self.phase();
            let theta_plus = phase
                .theta_of(self.programs.passive, v[0])
                .unwrap_or(f64::NAN);
            let m_plus = phase.m(theta_plus);
            return ImpactMaps {
                theta_plus,
                paper_gain: v[1] / m_plus,
                exact_gain: v[2] / m_plus,
            };
        }
        ImpactMaps {
            theta_plus: v[0],
            paper_gain: v[1],
            exact_gain: v[2],
        }
    }
    fn rigid_impact(&self, q: &[f64; N], qd: &[f64; N]) -> Option<RigidImpact<N>> {
        let p = &self.programs;
        let mut ext_values = vec![None; p.extended_symbols.len()];
        for (i, s) in p.extended_symbols.iter().enumerate() {
            ext_values[i] = match *s {
                ExtendedSymbol::Parameter(main) => self.values[main],
                ExtendedSymbol::Zero => Some(0.0),
                ExtendedSymbol::Joint(j) => Some(q[j]),
            };
        }
        let o = p.extended.eval(&ext_values).ok()?;
        let e = N + 3;
        let rows = p.swing_rows.len();
        let k = e + rows;
        let (me, js, jst) = (
            &o[..e * e],
            &o[e * e..e * e + rows * e],
            &o[e * e + rows * e..],
        );
        let mut a = nalgebra::DMatrix::<f64>::zeros(k, k);
        let mut b = nalgebra::DVector::<f64>::zeros(k);
        for i in 0..e {
            for j in 0..e {
                a[(i, j)] = me[i * e + j];
            }
            b[i] = (3..e).map(|j| me[i * e + j] * qd[j - 3]).sum();
        }
        for r in 0..rows {
            for j in 0..e {
                a[(e + r, j)] = js[r * e + j];
                a[(j, e + r)] = -js[r * e + j];
            }
        }
        let x = a.lu().solve(&b)?;
        if x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let qd_plus: [f64; N] = std::array::from_fn(|j| x[j + 3]);
        let stance_foot_velocity =
            std::array::from_fn(|r| (0..e).map(|j| jst[r * e + j] * x[j]).sum());
        let impulse = std::array::from_fn(|axis| {
            p.swing_rows
                .iter()
                .position(|&r| r == axis)
                .map_or(0.0, |r| x[e + r])
        });
        let rl = self.eval(&p.relabel, Some(q), None, None);
        let q_relabelled = array(&rl[..N]);
        let qd_relabelled =
            std::array::from_fn(|i| (0..N).map(|j| rl[N + i * N + j] * qd_plus[j]).sum());
        Some(RigidImpact {
            qd_plus,
            stance_foot_velocity,
            impulse,
            q_relabelled,
            qd_relabelled,
        })
    }
    fn stance_contact(&self, q: &[f64; N]) -> [f64; 3] {
        array(&self.of_q(&self.programs.points, q)[0..3])
    }
    fn swing_contact(&self, q: &[f64; N]) -> [f64; 3] {
        array(&self.of_q(&self.programs.points, q)[3..6])
    }
    fn swing_contact_jacobian(&self, q: &[f64; N]) -> [[f64; N]; 3] {
        rows(&self.of_q(&self.programs.swing_jacobian, q))
    }
    fn center_of_mass(&self, q: &[f64; N]) -> [f64; 3] {
        array(&self.of_q(&self.programs.points, q)[6..9])
    }
    fn center_of_mass_jacobian(&self, q: &[f64; N]) -> [[f64; N]; 3] {
        rows(&self.of_q(&self.programs.com_jacobian, q))
    }
    fn theta_of_q(&self, q: &[f64; N]) -> f64 {
        let v = self.of_q(&self.programs.theta_of_q, q)[0];
        if self.programs.inverse {
            return self
                .phase()
                .theta_of(self.programs.passive, v)
                .unwrap_or(f64::NAN);
        }
        v
    }
    fn parameter_count(&self) -> usize {
        self.parameters().count()
    }
    fn parameter_name(&self, i: usize) -> Option<&str> {
        self.parameters().nth(i).map(|(_, n)| n)
    }
    fn parameter(&self, name: &str) -> Option<f64> {
        let (i, _) = self.parameters().find(|(_, n)| *n == name)?;
        self.values[i]
    }
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ParameterError> {
        if !value.is_finite() {
            return Err(ParameterError::NotFinite);
        }
        let (i, _) = self
            .parameters()
            .find(|(_, n)| *n == name)
            .ok_or(ParameterError::Unknown)?;
        let old = self.values[i];
        self.values[i] = Some(value);
        if self.chebyshev.is_some() {
            // D has no closed form: fit its Chebyshev expansion again at the new parameters,
            // as the compiler does (the same tolerance on M·G).
            match self.refit() {
                Some(ch) => self.chebyshev = Some(Arc::new(ch)),
                None => {
                    self.values[i] = old;
                    return Err(ParameterError::Tabulated);
                }
            }
        }
        Ok(())
    }
    fn joint_names(&self) -> [&str; N] {
        std::array::from_fn(|i| self.programs.joints[i].as_str())
    }
    fn design_parameter(&self) -> Option<(&str, (f64, f64))> {
        self.programs.design.as_ref().map(|(n, r)| (n.as_str(), *r))
    }
}

impl<const N: usize> TapeWalker<N> {
    /// The Chebyshev expansion of D at the current parameters (`None` if M·G has no finite
    /// value somewhere on the range or the fit does not converge).
    fn refit(&self) -> Option<ChebyshevD> {
        let (p, mg) = (&self.programs, self.programs.mg.as_ref()?);
        let mut f = |t: f64| {
            let v = self.eval(mg, None, None, Some(t))[0];
            if v.is_finite() {
                Ok(v)
            } else {
                Err(pdac_codegen::integrate::IntegrateError::NotFinite(t))
            }
        };
        pdac_codegen::integrate::chebyshev_antiderivative(
            &mut f,
            p.range,
            pdac_codegen::integrate::CHEBYSHEV_TOL,
        )
        .ok()
    }

    /// The parameters: (symbol index, name), in declaration order.
    fn parameters(&self) -> impl Iterator<Item = (usize, &str)> {
        self.programs
            .symbols
            .iter()
            .enumerate()
            .filter(|(_, (_, p))| *p)
            .map(|(i, (n, _))| (i, n.as_str()))
    }
}
