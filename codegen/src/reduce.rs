//! Reduction of the full dynamics to PDAC's 1-DOF target dynamics, and the checks that make
//! the reduction meaningful on a step's θ range.
//!
//! Takes the pipeline's arena, the derived [`Dynamics`] (read only), the passive joint, and an
//! interlock q = f(θ) (one expression of θ and runtime parameters per joint, paper Eq. 2), and
//! yields, as new expressions of that arena:
//!
//! - M(θ) = M₁(f(θ)) · f′(θ)  (Eq. 7), M₁ the passive joint's row of the mass matrix;
//! - G(θ) = G₁(f(θ))           (Eq. 8);
//! - D(θ) with D′ = M·G        (Eqs. 9-11), exact in the trigonometric normal form when M·G is a
//!   polynomial in θ times sines and cosines of integer multiples of θ (affine and polynomial
//!   interlocks), otherwise as a Chebyshev expansion with an error bound ([`crate::integrate`]),
//!   so that θ̇ = √(2(D(θ) + C))/M(θ) (Eq. 11).
//!
//! Eq. (4), on which Eq. (6) rests, needs the passive joint's coordinate to be cyclic (∂T/∂q₁ = 0):
//! it must be the joint at the root of the tree, turning the whole robot about the contact point.

use crate::dynamics::Dynamics;
use crate::integrate::{Antiderivative, IntegrateError, antiderivative};
use crate::model::JointKind;
use crate::sym::{Arena, ExprId, SymId, Tape, TrigOptions, dag_ops, default_values};

/// The interlock of one phase: every joint coordinate as an expression of θ.
#[derive(Debug, Clone)]
pub struct Interlock {
    /// The symbol θ.
    pub theta: SymId,
    /// f(θ), in q order.
    pub q_of_theta: Vec<ExprId>,
    /// The θ range of the phase.
    pub range: (f64, f64),
}

/// The reduced model of one phase.
#[derive(Debug, Clone)]
pub struct Reduced {
    /// The symbol θ.
    pub theta: SymId,
    /// f(θ), in q order.
    pub q: Vec<ExprId>,
    /// f′(θ), in q order.
    pub dq: Vec<ExprId>,
    /// f″(θ), in q order (the computed-torque servo's feed-forward along the interlock).
    pub ddq: Vec<ExprId>,
    /// Whether fᵢ is monotone on the range (f′ᵢ keeps its sign, or fᵢ is held constant), in q
    /// order: where it is, the velocity servo of Eq. (15) reads θ from the joint itself through
    /// fᵢ⁻¹ (Eq. 13); where it is not (a swing knee that bends and straightens again), from the
    /// measured θ. The passive joint's always is: θ is measured through it.
    pub monotone: Vec<bool>,
    /// M(θ) (Eq. 7), in normal form where it has one that is not larger.
    pub m: ExprId,
    /// G(θ) (Eq. 8), in normal form where it has one that is not larger.
    pub g: ExprId,
    /// M(θ)·G(θ), the integrand of D.
    pub mg: ExprId,
    /// D(θ) with D′ = M·G.
    pub d: Antiderivative,
    /// The θ range.
    pub range: (f64, f64),
}

/// Why an interlock cannot be reduced, with the θ where it fails.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReduceError {
    /// The passive joint does not turn the whole robot about the contact point.
    #[error(
        "passive joint '{0}' must be the revolute joint at the root of the tree (Eq. 4 needs \
         the whole robot to turn about the contact point)"
    )]
    PassiveNotAtRoot(String),
    /// ∂f₁/∂θ of the passive joint changes sign on the range, so θ cannot be measured through
    /// it (f₁⁻¹, Eq. 14, does not exist there).
    #[error(
        "interlock of the passive joint '{joint}' is not invertible on the range: d{joint}/dθ \
         changes sign near θ = {theta:.6}, so θ cannot be measured through it"
    )]
    NotInvertible {
        /// The joint.
        joint: String,
        /// Where the derivative changes sign.
        theta: f64,
    },
    /// The passive joint's interlock does not depend on θ, so θ cannot be measured through it.
    #[error(
        "interlock of the passive joint '{0}' does not depend on θ on the range: θ cannot be \
         measured through it (the passive joint must turn with θ, Eq. 14)"
    )]
    PassiveConstant(String),
    /// M(θ) ≤ 0, so F(θ) (Eq. 11) is undefined.
    #[error(
        "M(θ) = {value:.6e} ≤ 0 at θ = {theta:.6}: the target dynamics (Eq. 11) is undefined there"
    )]
    NonPositiveInertia {
        /// Where.
        theta: f64,
        /// The value of M.
        value: f64,
    },
    /// A joint leaves its URDF limits.
    #[error("joint '{joint}' = {value:.6} leaves its limits [{lower}, {upper}] at θ = {theta:.6}")]
    JointLimit {
        /// The joint.
        joint: String,
        /// Where.
        theta: f64,
        /// Its value there.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A joint whose URDF limits are inverted (lower above upper): harmless to M, G and C, but
    /// the interlock's range check needs them.
    #[error(
        "joint '{joint}' has lower limit {lower} above its upper limit {upper} in the URDF: the \
         spec's interlock is checked against the joint's limits, so fix them"
    )]
    InvertedLimits {
        /// The joint.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// An expression of the interlock has no finite value on the range.
    #[error("{what} is not finite at θ = {theta:.6}")]
    NotFinite {
        /// What.
        what: String,
        /// Where.
        theta: f64,
    },
    /// D could not be computed.
    #[error("antiderivative of M·G: {0}")]
    Integrate(#[from] IntegrateError),
    /// The range is empty or not finite.
    #[error("the θ range [{0}, {1}] is empty or not finite")]
    BadRange(f64, f64),
}

/// Number of sample points of the range used by the checks.
pub const CHECK_SAMPLES: usize = 2001;

/// Reduce `dynamics` on `interlock`, with `passive` the index of the passive joint in q; the
/// reduced model's expressions are built in `a`, the arena `dynamics` was derived into.
pub fn reduce(
    a: &mut Arena,
    dynamics: &Dynamics,
    passive: usize,
    interlock: &Interlock,
) -> Result<Reduced, ReduceError> {
    let (lo, hi) = interlock.range;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(ReduceError::BadRange(lo, hi));
    }
    let name = dynamics.joint_names[passive].clone();
    if !dynamics.is_root_revolute(passive) {
        return Err(ReduceError::PassiveNotAtRoot(name));
    }
    let theta = interlock.theta;
    let q = interlock.q_of_theta.clone();
    let dq = a.diff_all(&q, theta);
    let ddq = a.diff_all(&dq, theta);
    let map = dynamics.q.iter().copied().zip(q.iter().copied()).collect();
    let row = dynamics.mass_matrix[passive].clone();
    let mut sub = a.subs_all(&row, &map);
    sub.push(a.subs(dynamics.gravity[passive], &map));
    let g_raw = sub.pop().expect("pushed");
    let terms: Vec<ExprId> = sub
        .iter()
        .zip(&dq)
        .map(|(&mij, &fj)| a.mul(mij, fj))
        .collect();
    let m_raw = a.sum(&terms);
    let opts = TrigOptions::default();
    let simplify = |a: &mut Arena, e: ExprId| a.simplify_trig(e, &opts).unwrap_or(e);
    // M and G are emitted: keep the normal form only where it is not larger (it expands
    // products of waves of a non-affine interlock's angles, which it treats as atoms).
    let smaller = |a: &mut Arena, e: ExprId| {
        let s = simplify(a, e);
        if dag_ops(a, &[s]).total() <= dag_ops(a, &[e]).total() {
            s
        } else {
            e
        }
    };
    let m = smaller(a, m_raw);
    let g = smaller(a, g_raw);
    let mg_raw = a.mul(m, g);
    let mg = simplify(a, mg_raw);
    let monotone = check(a, dynamics, passive, theta, &q, &dq, m, interlock.range)?;
    let d = antiderivative(a, mg, theta, interlock.range)?;
    Ok(Reduced {
        theta,
        q,
        dq,
        ddq,
        monotone,
        m,
        g,
        mg,
        d,
        range: interlock.range,
    })
}

/// The checks of an interlock on its range, before integration, at the parameters' default
/// values: the passive joint's f′₁ keeps its sign, M(θ) > 0, joint limits hold. Returns which
/// fᵢ are monotone (f′ᵢ keeps its sign; a joint held constant, f′ᵢ ≡ 0, is).
#[allow(clippy::too_many_arguments)]
fn check(
    arena: &Arena,
    dynamics: &Dynamics,
    passive: usize,
    theta_sym: SymId,
    q: &[ExprId],
    dq: &[ExprId],
    m: ExprId,
    (lo, hi): (f64, f64),
) -> Result<Vec<bool>, ReduceError> {
    let n = q.len();
    let mut monotone = vec![true; n];
    let mut non_positive = None;
    let mut outs = q.to_vec();
    outs.extend(dq);
    outs.push(m);
    let tape = Tape::new(arena, &outs);
    let mut values = default_values(arena);
    let mut sign: Vec<f64> = vec![0.0; n];
    let mut prev_theta = lo;
    for i in 0..CHECK_SAMPLES {
        let theta = lo + (hi - lo) * i as f64 / (CHECK_SAMPLES - 1) as f64;
        values[theta_sym.index()] = Some(theta);
        let v = match tape.eval(&values) {
            Ok(v) => v,
            Err(crate::sym::EvalError::NotFinite { index, .. }) => {
                let what = match index {
                    k if k < n => format!("joint '{}' of the interlock", dynamics.joint_names[k]),
                    k if k < 2 * n => format!(
                        "the θ-derivative of joint '{}'",
                        dynamics.joint_names[k - n]
                    ),
                    _ => "M(θ)".to_string(),
                };
                return Err(ReduceError::NotFinite { what, theta });
            }
            Err(e) => {
                return Err(ReduceError::NotFinite {
                    what: e.to_string(),
                    theta,
                });
            }
        };
        for (k, joint) in dynamics.joints().enumerate() {
            let d = v[n + k];
            let scale = 1e-12 * v[n..2 * n].iter().fold(1.0f64, |m, x| m.max(x.abs()));
            if d.abs() > scale {
                if sign[k] != 0.0 && d.signum() != sign[k] {
                    if k == passive {
                        return Err(ReduceError::NotInvertible {
                            joint: joint.name.clone(),
                            theta: 0.5 * (prev_theta + theta),
                        });
                    }
                    monotone[k] = false;
                }
                sign[k] = d.signum();
            }
            if let JointKind::Revolute { lower, upper } | JointKind::Prismatic { lower, upper } =
                joint.kind
                && !(lower..=upper).contains(&v[k])
            {
                if lower > upper {
                    return Err(ReduceError::InvertedLimits {
                        joint: joint.name.clone(),
                        lower,
                        upper,
                    });
                }
                return Err(ReduceError::JointLimit {
                    joint: joint.name.clone(),
                    theta,
                    value: v[k],
                    lower,
                    upper,
                });
            }
        }
        let m = v[2 * n];
        if m <= 0.0 && non_positive.is_none() {
            non_positive = Some(ReduceError::NonPositiveInertia { theta, value: m });
        }
        prev_theta = theta;
    }
    if sign[passive] == 0.0 {
        return Err(ReduceError::PassiveConstant(
            dynamics.joint_names[passive].clone(),
        ));
    }
    // A passive joint that turns around makes M vanish before it does (M = Σ M₁ⱼ f′ⱼ): the
    // scan goes on past M ≤ 0 so that the cause is reported.
    match non_positive {
        Some(e) => Err(e),
        None => Ok(monotone),
    }
}
