//! The traits that emitted robot code implements. `N` is the number of joints.

/// The full rigid-body model of a robot pinned at its stance foot: M(q) q̈ + C(q,q̇)q̇ − G(q) = τ
/// (paper Eq. 3, with G = −∂V/∂q).
pub trait FullModel<const N: usize> {
    /// Joint names in q order (emitted code also has them as the inherent constant `JOINTS`).
    fn joint_names(&self) -> [&str; N];
    /// M(q).
    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; N]; N];
    /// G(q) = −∂V/∂q.
    fn gravity(&self, q: &[f64; N]) -> [f64; N];
    /// C(q, q̇) q̇.
    fn coriolis(&self, q: &[f64; N], qd: &[f64; N]) -> [f64; N];
    /// (M(q), G(q), C(q, q̇)q̇) in one call. Emitted code overrides it with one straight-line
    /// program that computes what the three share once; this default calls the three.
    fn dynamics(&self, q: &[f64; N], qd: &[f64; N]) -> ([[f64; N]; N], [f64; N], [f64; N]) {
        (self.mass_matrix(q), self.gravity(q), self.coriolis(q, qd))
    }
}

/// The result of a full rigid impact (see the emitted `Robot::rigid_impact`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidImpact<const N: usize> {
    /// Joint velocities just after the impact, in the old labels.
    pub qd_plus: [f64; N],
    /// The velocity of the old stance foot just after the impact (it lifts off when its
    /// vertical component is ≥ 0).
    pub stance_foot_velocity: [f64; 3],
    /// The impulse of the ground on the new stance foot (N·s); it pushes when its vertical
    /// component is > 0.
    pub impulse: [f64; 3],
    /// The joint coordinates after relabelling (the new stance leg is the old swing leg).
    pub q_relabelled: [f64; N],
    /// The joint velocities after relabelling.
    pub qd_relabelled: [f64; N],
}

/// The reduced 1-DOF target dynamics of one phase of an interlocked robot (paper Eqs. 7-12).
pub trait ReducedModel<const N: usize> {
    /// The θ range of the phase (rad); emitted code also has it as the inherent constant
    /// `RANGE`.
    fn range(&self) -> (f64, f64);
    /// M(θ) = M₁(f(θ)) f′(θ) (Eq. 7).
    fn m(&self, theta: f64) -> f64;
    /// G(θ) = G₁(f(θ)) (Eq. 8).
    fn g(&self, theta: f64) -> f64;
    /// D(θ), with D′ = M·G and D(0) = 0 (Eqs. 9-11; D(a) = 0 if the range [a, b] excludes 0).
    fn d(&self, theta: f64) -> f64;
    /// The interlock q = f(θ) (Eq. 2).
    fn q(&self, theta: f64) -> [f64; N];
    /// f′(θ) (Eq. 5).
    fn dq_dtheta(&self, theta: f64) -> [f64; N];
    /// f″(θ): the interlock's curvature, the computed-torque servo's feed-forward along it.
    fn d2q_dtheta2(&self, theta: f64) -> [f64; N];
    /// The target dynamics θ̇ = F(θ) = √(2(D(θ) + C))/M(θ) (Eq. 11) for the PDAC constant `c`;
    /// `None` where D(θ) + C < 0 (the robot cannot get there) or M(θ) is not positive.
    fn f(&self, theta: f64, c: f64) -> Option<f64> {
        let e = 2.0 * (self.d(theta) + c);
        let m = self.m(theta);
        if e >= 0.0 && m > 0.0 && e.is_finite() {
            Some(crate::math::sqrt(e) / m)
        } else {
            None
        }
    }
    /// The PDAC constant of a state (θ, θ̇): C = ½ (M(θ) θ̇)² − D(θ) (Eq. 40).
    fn pdac_constant(&self, theta: f64, theta_dot: f64) -> f64 {
        let p = self.m(theta) * theta_dot;
        0.5 * p * p - self.d(theta)
    }

    /// Whether the interlock fⱼ is monotone on the phase's range (f′ⱼ keeps its sign, or the
    /// joint is held constant), as the compiler found it: only then does θ = fⱼ⁻¹(qⱼ) (Eq. 13)
    /// exist. A joint that turns around on the range (a swing knee that bends to clear the
    /// ground and straightens for touchdown) is not; the passive joint always is. Emitted code
    /// overrides this default where a joint is not.
    fn monotone(&self, j: usize) -> bool {
        j < N
    }

    /// The interlock's inverse θ = fⱼ⁻¹(qⱼ) on the phase's range (needed by Eq. 13), by Newton's
    /// method kept inside a bracket that bisection shrinks. `None` if joint `j` does not exist,
    /// is held constant, is not [`monotone`](Self::monotone), or `value` is not reached on the
    /// range.
    fn theta_of(&self, j: usize, value: f64) -> Option<f64> {
        if j >= N || !value.is_finite() || !self.monotone(j) {
            return None;
        }
        let (mut lo, mut hi) = self.range();
        let g = |t: f64| self.q(t)[j] - value;
        let (mut glo, ghi) = (g(lo), g(hi));
        if glo == 0.0 {
            return Some(lo);
        }
        if ghi == 0.0 {
            return Some(hi);
        }
        if glo.signum() == ghi.signum() || !(glo.is_finite() && ghi.is_finite()) {
            return None;
        }
        let mut t = 0.5 * (lo + hi);
        for _ in 0..100 {
            let gt = g(t);
            if gt == 0.0 {
                return Some(t);
            }
            if gt.signum() == glo.signum() {
                lo = t;
                glo = gt;
            } else {
                hi = t;
            }
            let d = self.dq_dtheta(t)[j];
            let newton = t - gt / d;
            t = if d != 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if (hi - lo).abs() <= 4.0 * f64::EPSILON * t.abs().max(1.0)
                || gt.abs() <= 1e-15 * value.abs().max(1.0)
            {
                return Some(t);
            }
        }
        Some(t)
    }
}
