//! The per-impact controller of `pdac_runtime` (on the precomputed reduced models the walks
//! run, and on the plain emitted ones) against an oracle written here, over ranges of inputs.
//!
//! The oracle takes only the model functions from the emitted robot: M(θ), G(θ), the interlock
//! q(θ), f′(θ), the impact gain H(θ) and the models' D at one point where an input is defined
//! by it. Its algorithms are its own and none of the runtime's (`quadrature.rs`, `roots.rs`,
//! the closed-form D):
//!
//! - D(b) − D(a) = ∫ₐᵇ M·G (Eq. 9) by a 16-point Gauss–Legendre rule, its nodes found here by
//!   Newton's method on the Legendre recurrence;
//! - every period and phase time ∫ dθ/F(θ) = ∫ M/√(2(D + C)) dθ (Eqs. 49, 70, 76) by adaptive
//!   Gauss–Kronrod (7-15 points, QUADPACK's constants, checked here against the moments of
//!   [−1, 1]), from the point θₐ where D + C is least, in s with θ = θₐ ± s²: the substitution
//!   takes the 1/√ singularity of a turning point out (the integrand is 2s M/√(2(D + C)), finite
//!   at s = 0), and D + C = (C + D(θₐ)) + ∫_{θₐ}^{θₐ±s²} M·G is computed from the exact
//!   offset s²;
//! - θ* = argmin D (the separatrix) from the sign changes of G on a fine grid (M > 0: D′ = M·G),
//!   bisected;
//! - the stabilising step (Eqs. 47-48), the rest angle of Eq. (75), Δl of Eq. (68) and the
//!   opening ε of Eq. (76) by bisection on the oracle's own residuals.
//!
//! Tolerances: periods (Eq. 49) and phase times (Eqs. 70, 76) 10⁻¹⁰ relative (a period near
//! the separatrix also 10⁻¹³/(C − C_min), see below), the stabilising step 10⁻¹² rad, the
//! exact lateral opening 10⁻¹⁰ rad (the linear one, a finite difference, ~4·10⁻⁷ of itself). The
//! oracle's own error is far below them: against closed forms 10⁻¹³ relative, near a
//! separatrix (C − C_min = 10⁻⁸) and from a turning point (`oracle_is_self_consistent`).
//! Measured (2026-12-18, a few runs of the cases): the runtime's periods on the plain model
//! within 10⁻¹² of the oracle; on the precomputed one within 0.7·10⁻¹³/(C − C_min), the
//! difference of the two models' D at θ*, which moves C − C_min; the phase times within
//! 4·10⁻¹⁴; the stabilising step within 3·10⁻¹⁴ rad; the exact opening within 10⁻¹³ rad, the
//! linear one within 1.1·10⁻⁷ of itself (the finite difference amplifies the runtime's
//! quadrature error; its tolerance is derived at the test).

use pdac_generated::gorilla2_lateral::Robot as Lateral;
use pdac_generated::gorilla2_sagittal::Robot as Gorilla2;
use pdac_runtime::ReducedModel;
use pdac_runtime::coupling::foot_width_adjustment;
use pdac_runtime::coupling::{Adjustment, CouplingError, CouplingOptions, PreContact};
use pdac_runtime::lateral::{Contact, Gain, Options, Step, phase_time, solve_dl};
use pdac_runtime::sagittal::{self, Clamp, StepChoice};
use pdac_sim::plant::lateral::{lateral_models, lateral_planners};
use pdac_sim::robot::Walker;
use proptest::prelude::*;
use std::sync::OnceLock;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The oracle's numerical methods: quadrature and bisection, nothing from the runtime.
mod oracle {
    use super::*;

    /// The n-point Gauss–Legendre rule on [−1, 1]: the roots of Pₙ by Newton's method from
    /// cos(π(i + ¾)/(n + ½)), Pₙ and Pₙ′ by the three-term recurrence; wᵢ = 2/((1 − xᵢ²)Pₙ′(xᵢ)²).
    pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
        let (mut x, mut w) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..n {
            let mut t = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, t);
                for k in 2..=n {
                    let k = k as f64;
                    let p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (t * p1 - p0) / (t * t - 1.0);
                let dt = p1 / dp;
                t -= dt;
                if dt.abs() <= 1e-16 {
                    break;
                }
            }
            x.push(t);
            w.push(2.0 / ((1.0 - t * t) * dp * dp));
        }
        (x, w)
    }

    fn gl16() -> &'static (Vec<f64>, Vec<f64>) {
        static R: OnceLock<(Vec<f64>, Vec<f64>)> = OnceLock::new();
        R.get_or_init(|| gauss_legendre(16))
    }

    /// ∫ M·G over [x, x + width] (D(x + width) − D(x), Eq. 9), 16-point Gauss–Legendre, the
    /// width exact. M·G is a smooth trigonometric expression of θ (frequencies ≲ 4 rad⁻¹ on the
    /// sagittal model): on widths up to 0.7 rad the rule's error is ~(1.4)³²/32! of it, far
    /// below rounding.
    pub fn mg<R: ReducedModel<N>, const N: usize>(model: &R, x: f64, width: f64) -> f64 {
        let (nodes, weights) = gl16();
        let h = 0.5 * width;
        let c = x + h;
        let mut s = 0.0;
        for (t, w) in nodes.iter().zip(weights) {
            let th = c + h * t;
            s += w * model.m(th) * model.g(th);
        }
        s * h
    }

    /// The Gauss–Kronrod 7-15 rule (QUADPACK's `qk15`): the Kronrod nodes (the Gauss nodes are
    /// the odd ones), their weights, and the Gauss weights.
    pub const XGK: [f64; 8] = [
        0.991_455_371_120_812_6,
        0.949_107_912_342_758_5,
        0.864_864_423_359_769_1,
        0.741_531_185_599_394_4,
        0.586_087_235_467_691_1,
        0.405_845_151_377_397_2,
        0.207_784_955_007_898_5,
        0.0,
    ];
    pub const WGK: [f64; 8] = [
        0.022_935_322_010_529_22,
        0.063_092_092_629_978_55,
        0.104_790_010_322_250_2,
        0.140_653_259_715_525_9,
        0.169_004_726_639_267_9,
        0.190_350_578_064_785_4,
        0.204_432_940_075_298_9,
        0.209_482_141_084_727_8,
    ];
    pub const WG: [f64; 4] = [
        0.129_484_966_168_869_7,
        0.279_705_391_489_276_7,
        0.381_830_050_505_118_9,
        0.417_959_183_673_469_4,
    ];

    /// (K15, |K15 − G7|) on [a, b].
    pub fn gk15<F: FnMut(f64) -> f64>(f: &mut F, a: f64, b: f64) -> (f64, f64) {
        let h = 0.5 * (b - a);
        let c = a + h;
        let fc = f(c);
        let (mut k, mut g) = (WGK[7] * fc, WG[3] * fc);
        for j in 0..7 {
            let d = h * XGK[j];
            let s = f(c - d) + f(c + d);
            k += WGK[j] * s;
            if j % 2 == 1 {
                g += WG[j / 2] * s;
            }
        }
        (k * h, ((k - g) * h).abs())
    }

    /// ∫ₐᵇ f by adaptive Gauss–Kronrod: a panel is accepted when |K15 − G7| (the error of the
    /// 7-point rule, far above that of K15) is below `tol` times its share of [a, b], or it is
    /// 2⁻⁴⁰ of the interval.
    pub fn integrate<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64, tol: f64) -> f64 {
        fn go<F: FnMut(f64) -> f64>(f: &mut F, a: f64, b: f64, tol: f64, depth: u32) -> f64 {
            let (k, e) = gk15(f, a, b);
            if e <= tol || depth >= 40 {
                return k;
            }
            let m = 0.5 * (a + b);
            go(f, a, m, 0.5 * tol, depth + 1) + go(f, m, b, 0.5 * tol, depth + 1)
        }
        go(&mut f, a, b, tol, 0)
    }

    /// ∫ dθ/F(θ) = ∫ M/√(2(D + C)) dθ between `anchor` and `end` (either order), where
    /// `e0` = D(anchor) + C ≥ 0 is the least D + C on the way: θ = anchor ± s², s from 0 to
    /// √|end − anchor|, D + C = e0 + ∫_{anchor}^{θ} M·G from the exact offset ±s².
    pub fn time<R: ReducedModel<N>, const N: usize>(
        model: &R,
        e0: f64,
        anchor: f64,
        end: f64,
    ) -> f64 {
        if end == anchor {
            return 0.0;
        }
        let sign = (end - anchor).signum();
        let s_end = (end - anchor).abs().sqrt();
        let mut f = |s: f64| {
            if s == 0.0 && e0 == 0.0 {
                // 2s/√(2 M G s²) → 2/√(2 M G) at the turning point (with M).
                let (m, g) = (model.m(anchor), model.g(anchor));
                return 2.0 * m / (2.0 * (m * g * sign).abs()).sqrt();
            }
            let off = sign * s * s;
            let theta = anchor + off;
            let e = 2.0 * (e0 + mg(model, anchor, off));
            assert!(e > 0.0, "the oracle's D + C is {e} at {theta}");
            2.0 * s * model.m(theta) / e.sqrt()
        };
        // A first estimate sets the scale of the absolute tolerance.
        let (scale, _) = gk15(&mut f, 0.0, s_end);
        integrate(f, 0.0, s_end, TOL * scale.abs())
    }

    /// The relative tolerance of [`time`]'s panels.
    pub const TOL: f64 = 1e-14;

    /// A root of `f` on [lo, hi] (f(lo), f(hi) of opposite signs) by bisection, until the
    /// bracket is `tol` wide or no longer shrinks. `f` must be defined on the bracket.
    pub fn bisect<F: FnMut(f64) -> f64>(mut f: F, mut lo: f64, mut hi: f64, tol: f64) -> f64 {
        let mut flo = f(lo);
        assert!(flo * f(hi) <= 0.0, "no sign change on [{lo}, {hi}]");
        while hi - lo > tol {
            let m = 0.5 * (lo + hi);
            if m <= lo || m >= hi {
                break;
            }
            let fm = f(m);
            if fm == 0.0 {
                return m;
            }
            if (fm < 0.0) == (flo < 0.0) {
                lo = m;
                flo = fm;
            } else {
                hi = m;
            }
        }
        0.5 * (lo + hi)
    }

    /// The roots of the partial function `f` on [lo, hi]: the sign changes between neighbours of
    /// an `n`-interval grid where both are defined, each bisected to `tol`.
    pub fn roots<F: FnMut(f64) -> Option<f64>>(
        mut f: F,
        lo: f64,
        hi: f64,
        n: usize,
        tol: f64,
    ) -> Vec<f64> {
        let at = |i: usize| lo + (hi - lo) * i as f64 / n as f64;
        let mut out = Vec::new();
        let mut prev: Option<(f64, f64)> = None;
        for i in 0..=n {
            let t = at(i);
            let v = f(t);
            if let (Some((tp, vp)), Some(v)) = (prev, v) {
                if v == 0.0 {
                    out.push(t);
                } else if vp != 0.0 && (v < 0.0) != (vp < 0.0) {
                    // Defined at both ends; inside, bisection keeps to defined points or fails.
                    out.push(bisect(|x| f(x).expect("defined inside"), tp, t, tol));
                }
            }
            prev = v.map(|v| (t, v));
        }
        out
    }
}

/// The sagittal oracle on a reduced model.
mod sag {
    use super::oracle::{bisect, mg, time};
    use super::*;

    /// θ* = argmin D on [a, b]: the ends and the minima inside, where G (D′ = M·G, M > 0)
    /// changes sign from − to + on a 512-interval grid, bisected; D compared by ∫ M·G from a.
    pub fn theta_star<R: ReducedModel<N>, const N: usize>(model: &R, a: f64, b: f64) -> f64 {
        const K: usize = 512;
        let at = |i: usize| a + (b - a) * i as f64 / K as f64;
        let mut cands = vec![a, b];
        let mut gp = model.g(a);
        for i in 1..=K {
            let g = model.g(at(i));
            if gp < 0.0 && g >= 0.0 {
                cands.push(bisect(|t| model.g(t), at(i - 1), at(i), 1e-16));
            }
            gp = g;
        }
        let mut best = (a, 0.0);
        for t in cands {
            let d = mg(model, a, t - a);
            if d < best.1 {
                best = (t, d);
            }
        }
        best.0
    }

    /// Eq. (49): T = ∫ₐᵇ M/√(2(D + C)) dθ, split at θ* and integrated from it on each side,
    /// with D(θ*) + C from the model's D at θ* (the input C is defined against it).
    pub fn period<R: ReducedModel<N>, const N: usize>(model: &R, c: f64, a: f64, b: f64) -> f64 {
        let ts = theta_star(model, a, b);
        let e0 = c + model.d(ts);
        assert!(e0 >= 0.0, "below the separatrix: {e0}");
        time(model, e0, ts, a) + time(model, e0, ts, b)
    }

    /// D(θ) = ∫₀^θ M·G (the emitted D's normalisation, D(0) = 0).
    pub fn d<R: ReducedModel<N>, const N: usize>(model: &R, theta: f64) -> f64 {
        mg(model, 0.0, theta)
    }

    /// The residual of Eq. (47) at θ⁻ = θ, θ⁺ = −θ (level ground): H(θ)²(D(θ) + ᵢC)/M(θ)² −
    /// (Cᵈ + D(−θ))/M(−θ)², where both energies are ≥ 0 (the step is reached, and Cᵈ exists
    /// after it).
    pub fn step_residual<R: ReducedModel<N>, const N: usize>(
        model: &R,
        h: f64,
        c_actual: f64,
        c_desired: f64,
        theta: f64,
    ) -> Option<f64> {
        let reached = d(model, theta) + c_actual;
        let wanted = d(model, -theta) + c_desired;
        let (mp, mm) = (model.m(theta), model.m(-theta));
        (reached >= 0.0 && wanted >= 0.0 && mp > 0.0 && mm > 0.0)
            .then(|| h * h * reached / (mp * mp) - wanted / (mm * mm))
    }
}

/// The lateral oracle: phase times, Δl of Eq. (68), Eqs. (75)-(77).
mod lat {
    use super::oracle::{bisect, mg, time};
    use super::*;

    /// Fig. 7(a): the contact angles for Δl, the feet `width` apart:
    /// sin φ₁ = (l_A² + w² − l_B²)/(2 w l_A), φ₂ = atan2(l_A sin φ₁ − w, l_A cos φ₁).
    pub fn contact(l0: f64, dl: f64, width: f64) -> (f64, f64) {
        let (la, lb) = (l0 + dl, l0 - dl);
        let s1 = (la * la + width * width - lb * lb) / (2.0 * width * la);
        let phi1 = s1.asin();
        (phi1, (la * s1 - width).atan2(la * phi1.cos()))
    }

    /// Eq. (64) as printed (with l_A = f_A(φ₁) for l + Δl): H_l = √(a₁² + l_A²)
    /// cos(φ₁ − φ₂ − ζ)/l_B, ζ = atan(a₁/l_A).
    pub fn gain(a1: f64, l_a: f64, l_b: f64, phi1: f64, phi2: f64) -> f64 {
        (a1 * a1 + l_a * l_a).sqrt() * (phi1 - phi2 - (a1 / l_a).atan()).cos() / l_b
    }

    /// Eq. (68)'s residual for the step with this Δl: H_l² [D_A(φ₁) − D_A(φ₀)]/M_A(φ₁)² −
    /// [D_B(φ₂) − D_B(φ₃)]/M_B(φ₂)², φ₁, φ₂ from the geometry.
    pub fn eq68(params: &Lateral, s: &Step, l0: f64, width: f64) -> f64 {
        let (phi1, phi2) = contact(l0, s.dl, width);
        let s = Step { phi1, phi2, ..*s };
        let (a, b) = lateral_models(params, &s);
        let h = gain(a.dq_dtheta(phi1)[1], a.q(phi1)[1], b.q(phi2)[1], phi1, phi2);
        let (ma, mb) = (a.m(phi1), b.m(phi2));
        h * h * mg(&a, s.phi0, phi1 - s.phi0) / (ma * ma)
            - mg(&b, s.phi3, phi2 - s.phi3) / (mb * mb)
    }

    /// The root of the partial `f` nearest 0 in [−max, max]: a scan outward from 0 in `k` steps
    /// on both sides in turn, past the points where `f` is undefined, to the first sign change
    /// between defined points on a side, then bisection to `tol`.
    pub fn root_outward<F: Fn(f64) -> Option<f64>>(
        f: F,
        max: f64,
        k: usize,
        tol: f64,
    ) -> Option<f64> {
        let f0 = f(0.0)?;
        if f0 == 0.0 {
            return Some(0.0);
        }
        let h = max / k as f64;
        let (mut last_p, mut last_n) = ((0.0, f0), (0.0, f0));
        for i in 1..=k {
            for (last, x) in [(&mut last_p, h * i as f64), (&mut last_n, -h * i as f64)] {
                let Some(v) = f(x) else { continue };
                if (v < 0.0) != (last.1 < 0.0) || v == 0.0 {
                    let (lo, hi) = if last.0 < x { (last.0, x) } else { (x, last.0) };
                    return Some(bisect(
                        |t| f(t).expect("defined in the bracket"),
                        lo,
                        hi,
                        tol,
                    ));
                }
                *last = (x, v);
            }
        }
        None
    }

    /// Δl of Eq. (68) nearest 0, on ±0.15 m in steps of 10⁻⁴ m, bisected to the last bit.
    /// Returns the step with Δl, φ₁ and φ₂.
    pub fn solve_dl(params: &Lateral, s: &Step, l0: f64, width: f64) -> Option<Step> {
        let r =
            |dl: f64| Some(eq68(params, &Step { dl, ..*s }, l0, width)).filter(|v| v.is_finite());
        let dl = root_outward(r, 0.15, 1500, 0.0)?;
        let (phi1, phi2) = contact(l0, dl, width);
        Some(Step {
            phi1,
            phi2,
            dl,
            ..*s
        })
    }

    /// Eq. (76)'s left side for the opening ε (and phase B's time): the opened leg of Fig. 8,
    /// the gain at it, φ₃ of Eq. (75) by bisection on (φ₂ − ε, 0), phase B's time, the next
    /// phase A (at rest at −φ₃, Δl aiming the next phase B at −φ₀ᵈ) and its time. `None` when
    /// the pendulum falls back or passes over the new foot.
    pub fn interval(
        params: &Lateral,
        pre: &PreContact,
        eps: f64,
        o: &CouplingOptions,
    ) -> Option<(f64, f64)> {
        let (h, y) = (pre.l_a * pre.phi1.cos(), pre.l_a * pre.phi1.sin());
        let phi2 = (y - o.width).atan2(h) - eps;
        let l_b = h / phi2.cos();
        let phi2_dot = gain(pre.a1, pre.l_a, l_b, pre.phi1, phi2) * pre.phi1_dot;
        if !(phi2_dot > 0.0 && phi2 < 0.0 && phi2.cos() > 1e-3) {
            return None;
        }
        let step_for = |phi3: f64| Step {
            phi0: 0.5 * pre.phi1,
            phi1: pre.phi1,
            phi2,
            phi3,
            dl: o.l0 - l_b,
        };
        // Eq. (75) with its ½: D_B(φ₃) − D_B(φ₂) + ½(M_B(φ₂)φ̇₂)², positive while phase B
        // still moves at φ₃. (At φ₃ = φ₂ the model is undefined, Eq. 72 divides by
        // (φ₃ − φ₂)², and the residual is its limit, the kinetic term: M_B(φ₂) = m l_B² + J
        // whatever φ₃ is.)
        let top = 1e-9 * phi2;
        let eq75 = |phi3: f64| {
            let at = if phi3 == phi2 { top } else { phi3 };
            let (_, b) = lateral_models(params, &step_for(at));
            let p = b.m(phi2) * phi2_dot;
            let dd = if phi3 == phi2 {
                0.0
            } else {
                mg(&b, phi2, phi3 - phi2)
            };
            dd + 0.5 * p * p
        };
        if eq75(top) >= 0.0 {
            return None;
        }
        let phi3 = bisect(eq75, phi2, top, 0.0);
        let (_, b) = lateral_models(params, &step_for(phi3));
        let t_b = time(&b, 0.0, phi3, phi2);
        let template = Step {
            phi0: -phi3,
            phi1: 0.0,
            phi2: 0.0,
            phi3: -o.phi0_d,
            dl: 0.0,
        };
        let s = solve_dl(params, &template, o.l0, o.width)?;
        let (a, _) = lateral_models(params, &s);
        let t_a = time(&a, 0.0, s.phi0, s.phi1);
        Some((t_b + t_a, t_b))
    }

    /// Eq. (77) exactly: the ε nearest 0 in [−0.2, 0.2] whose interval lasts `t_s`, by a scan
    /// outward in steps of 0.2/64 and bisection to 10⁻¹⁴ rad.
    pub fn opening(
        params: &Lateral,
        pre: &PreContact,
        t_s: f64,
        o: &CouplingOptions,
    ) -> Option<f64> {
        root_outward(
            |e| interval(params, pre, e, o).map(|(t, _)| t - t_s),
            o.eps_max,
            64,
            1e-14,
        )
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// Eq. (49) on [a, b] for C from 10⁻⁶ above the separatrix to 30 above it, symmetric steps
    /// and others, with the separatrix inside the step or at an end.
    #[test]
    fn period_agrees_with_the_oracle(
        th in 0.01f64..0.34,
        shift in -0.3f64..0.3,
        symmetric in any::<bool>(),
        log_gap in -6.0f64..1.5,
    ) {
        let robot = Gorilla2::default();
        let (plain, planner) = (robot.phase(), robot.planner());
        let (a, b) = if symmetric {
            (-th, th)
        } else {
            let a = (shift - 0.5 * th).max(-0.35);
            (a, (a + th).min(0.35))
        };
        let ts = sag::theta_star(&plain, a, b);
        let gap = 10f64.powf(log_gap);
        let c = -plain.d(ts) + gap;
        let want = sag::period(&plain, c, a, b);
        let new = sagittal::period(&planner, c, a, b).unwrap();
        let new_plain = sagittal::period(&plain, c, a, b).unwrap();
        // C − C_min is known to the models' D at θ* only (its rounding, ~10⁻¹³ for the plain
        // model's closed form, smaller for the precomputed one's): the runtime's θ* and D(θ*)
        // against the oracle's move a period close to the separatrix by ~10⁻¹³/(C − C_min)
        // (T diverges like ln(C − C_min) there); away from it (C − C_min ≥ 0.1) 10⁻¹⁰.
        let tol = 1e-10 + 1e-13 / gap;
        prop_assert!(rel(new_plain, want) < tol, "plain {c} [{a}, {b}]: {new_plain} against {want}");
        prop_assert!(rel(new, want) < tol, "{c} [{a}, {b}]: {new} against {want}");
        if gap >= 0.1 {
            prop_assert!(rel(new_plain, want) < 1e-10 && rel(new, want) < 1e-10, "{c}: {new}, {new_plain} against {want}");
        }
    }

    /// Eqs. (47)-(48): the step chosen for constants around the walk's, from the shortest step
    /// to beyond the nominal one.
    #[test]
    fn stabilising_step_agrees_with_the_oracle(
        c_actual in 0.2f64..3.5,
        c_desired in 0.5f64..2.5,
        theta_min in 0.002f64..0.03,
        nominal in 0.0f64..0.32,
    ) {
        let robot = Gorilla2::default();
        let (plain, planner) = (robot.phase(), robot.planner());
        let gain = |t: f64| robot.impact(t).paper_gain;
        let new = sagittal::stabilising_step(&planner, gain, c_actual, c_desired, theta_min, nominal);
        let (lo, hi) = plain.range();
        let theta_max = hi.min(-lo);
        let r = |t: f64| sag::step_residual(&plain, gain(t), c_actual, c_desired, t);
        let roots = oracle::roots(r, theta_min, theta_max, 1024, 1e-14);
        // The documented search resolves roots more than one interval of its 64-interval grid
        // apart; a pair closer than that (the residual nearly touching 0) it may not see.
        let h = (theta_max - theta_min) / 64.0;
        let resolved = roots.windows(2).all(|w| w[1] - w[0] > h);
        match new {
            Ok(StepChoice::Exact(t)) => {
                // The oracle's root at t: its residual's sign change in the least bracket
                // [t − δ, t + δ] (δ = 10⁻¹³ … 10⁻² rad), bisected to 10⁻¹⁴ rad.
                let root = (0..12).map(|k| 10f64.powi(k - 13)).find_map(|d| {
                    let (lo, hi) = ((t - d).max(theta_min), (t + d).min(theta_max));
                    match (r(lo), r(hi)) {
                        (Some(a), Some(b)) if (a < 0.0) != (b < 0.0) || a == 0.0 || b == 0.0 => {
                            Some(oracle::bisect(|x| r(x).expect("defined"), lo, hi, 1e-14))
                        }
                        _ => None,
                    }
                });
                let Some(root) = root else {
                    return Err(TestCaseError::fail(format!("{t}: the oracle has no root within 10⁻² rad")));
                };
                prop_assert!((t - root).abs() < 1e-12, "{t} against {root}");
                // The root taken is the one nearest the nominal step, to the grid's resolution
                // (the search walks outward from the grid point nearest it).
                if resolved {
                    let nearest = roots.iter().map(|x| (x - nominal).abs()).fold(f64::INFINITY, f64::min);
                    prop_assert!((t - nominal).abs() <= nearest + 2.0 * h, "{t}: {roots:?}, nominal {nominal}");
                }
            }
            Ok(StepChoice::Clamped { theta, why }) => {
                prop_assert!(roots.is_empty() || !resolved, "clamped {theta}, the oracle has {roots:?}");
                // The documented clamp: the end of the defined range on the 64-interval grid.
                let grid: Vec<(f64, f64)> = (0..=64)
                    .map(|i| if i == 64 { theta_max } else { theta_min + h * i as f64 })
                    .filter_map(|t| r(t).map(|v| (t, v)))
                    .collect();
                let too_much = grid.iter().all(|&(_, v)| v > 0.0);
                let want = if too_much { grid.last().unwrap().0 } else { grid[0].0 };
                prop_assert_eq!(why, if too_much { Clamp::TooMuchEnergy } else { Clamp::TooLittleEnergy });
                prop_assert!((theta - want).abs() < 1e-12, "clamped {theta} against {want}");
            }
            Err(e) => {
                let defined = (0..=64).any(|i| r(theta_min + h * i as f64).is_some());
                prop_assert!(!defined, "{e:?}, yet the oracle's residual is defined");
            }
        }
    }

    /// The lateral phase times (Eqs. 70, 76) from a rest point (a turning point at the anchor)
    /// and with more energy than that, for rocking amplitudes 5 mrad to 0.09 rad.
    #[test]
    fn lateral_phase_times_agree_with_the_oracle(
        phi0 in 0.005f64..0.09,
        extra in prop_oneof![Just(0.0), 1e-6f64..1.0],
    ) {
        let params = Lateral::default();
        let o = options();
        let s = Step { phi0, phi1: 0.0, phi2: 0.0, phi3: -phi0, dl: 0.0 };
        let Ok(s) = solve_dl(&|s: &Step| lateral_models(&params, s), &s, &o) else {
            return Ok(());
        };
        let (a, b) = lateral_models(&params, &s);
        let (ap, bp) = lateral_planners(&params, &s);
        let want_a = oracle::time(&a, extra, s.phi0, s.phi1);
        let want_b = oracle::time(&b, extra, s.phi3, s.phi2);
        let new_a = phase_time(&ap, -ap.d(s.phi0) + extra, s.phi0, s.phi1).unwrap();
        let new_b = phase_time(&bp, -bp.d(s.phi3) + extra, s.phi2, s.phi3).unwrap();
        prop_assert!(rel(new_a, want_a) < 1e-10, "A {phi0} {extra}: {new_a} against {want_a}");
        prop_assert!(rel(new_b, want_b) < 1e-10, "B {phi0} {extra}: {new_b} against {want_b}");
        let plain_a = phase_time(&a, -a.d(s.phi0) + extra, s.phi0, s.phi1).unwrap();
        let plain_b = phase_time(&b, -b.d(s.phi3) + extra, s.phi2, s.phi3).unwrap();
        prop_assert!(rel(plain_a, want_a) < 1e-10, "A plain {phi0} {extra}: {plain_a} against {want_a}");
        prop_assert!(rel(plain_b, want_b) < 1e-10, "B plain {phi0} {extra}: {plain_b} against {want_b}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    /// Eq. (77) exactly and linearised, at contacts around the periodic gait's, for sagittal
    /// periods from 0.6 s to 0.8 s.
    #[test]
    fn lateral_opening_agrees_with_the_oracle(
        dphi in -0.01f64..0.01,
        dphi_dot in -0.05f64..0.05,
        t_s in 0.6f64..0.8,
        exact in any::<bool>(),
    ) {
        let params = Lateral::default();
        let o = coupling_options();
        let pre = PreContact {
            phi1: 0.1355466 + dphi,
            phi1_dot: 0.4648847 + dphi_dot,
            l_a: 0.6001465,
            a1: 0.0020532,
        };
        let new = foot_width_adjustment(&|s: &Step| lateral_planners(&params, s), &pre, t_s, &o, exact);
        let new_plain = foot_width_adjustment(&|s: &Step| lateral_models(&params, s), &pre, t_s, &o, exact);
        // The linear ε (the paper's linear approximation in ε, Eq. 77): ε = (T_s − T(0))/T′(0)
        // with T′(0) by the runtime's documented central difference over ±h = 10⁻⁵ rad. The
        // difference divides the runtime's error in T at ±h by h: δε/ε ≈ δT/(h |T′|). The
        // runtime's phase times are accurate to ~10⁻¹¹ of T (its panel tolerance), which makes
        // up to ~10⁻⁷ of ε (1.1·10⁻⁷ seen, i.e. ~10⁻¹¹ of T at ±h); the earlier 10⁻⁷ of ε held
        // against the old controller only because both used
        // the same quadrature, whose errors at ±h were alike. The tolerance is that bound with
        // δT = 5·10⁻¹¹ T (~4·10⁻⁷ of ε at the gait's T′ ≈ 8 s/rad); the period at that ε moves
        // by T′ δε.
        let t = |e: f64| lat::interval(&params, &pre, e, &o).map(|(t, _)| t);
        let h = 1e-5;
        let (want, tol_lin) = if exact {
            (lat::opening(&params, &pre, t_s, &o), 0.0)
        } else {
            match (t(0.0), t(h), t(-h)) {
                (Some(t0), Some(tp), Some(tm)) => {
                    let d = (tp - tm) / (2.0 * h);
                    let eps = ((t_s - t0) / d).clamp(-o.eps_max, o.eps_max);
                    // Undefined where phase B passes over the new foot at that ε.
                    (t(eps).map(|_| eps), 5e-11 * t0 / (h * d.abs()))
                }
                _ => (None, 0.0),
            }
        };
        let (tol_eps, tol_t) = if exact {
            (1e-10, 1e-10)
        } else {
            (tol_lin * eps_scale(&new), 1e-6)
        };
        for (name, got) in [("precomputed", new), ("plain", new_plain)] {
            match (want, got) {
                (Some(eps), Ok(adj)) => {
                    let (period, t_b) = lat::interval(&params, &pre, eps, &o).expect("defined at the oracle's ε");
                    prop_assert!((adj.eps - eps).abs() < tol_eps, "{name}: {} against {eps}", adj.eps);
                    prop_assert!(rel(adj.period, period) < tol_t, "{name}: {} against {period}", adj.period);
                    prop_assert!(rel(adj.phase_b.t_b, t_b) < tol_t, "{name}: {} against {t_b}", adj.phase_b.t_b);
                }
                (None, Err(_)) => {}
                (w, g) => prop_assert!(false, "{name}: {g:?} against the oracle's {w:?}"),
            }
        }
    }
}

/// |ε| (at least 1 mrad) of an adjustment, for a relative tolerance.
fn eps_scale(r: &Result<Adjustment, CouplingError>) -> f64 {
    r.as_ref().map_or(1e-3, |a| a.eps.abs().max(1e-3))
}

fn options() -> Options {
    Options {
        gain: Gain::Paper,
        contact: Contact::FootWidth {
            l0: 0.6,
            width: 0.16,
        },
        dl_scale: 0.15,
        dl_step: 1e-6,
    }
}

fn coupling_options() -> CouplingOptions {
    CouplingOptions {
        lateral: options(),
        l0: 0.6,
        width: 0.16,
        phi0_d: 0.0641812,
        exact_dl: true,
        eps_max: 0.2,
    }
}

/// M = 1, G = kθ + g₀: D = ½kθ² + g₀θ, a model whose periods have closed forms.
struct Quadratic {
    k: f64,
    g0: f64,
}

impl ReducedModel<1> for Quadratic {
    fn range(&self) -> (f64, f64) {
        (-0.35, 0.35)
    }
    fn m(&self, _: f64) -> f64 {
        1.0
    }
    fn g(&self, theta: f64) -> f64 {
        self.k * theta + self.g0
    }
    fn d(&self, theta: f64) -> f64 {
        (0.5 * self.k * theta + self.g0) * theta
    }
    fn q(&self, theta: f64) -> [f64; 1] {
        [theta]
    }
    fn dq_dtheta(&self, _: f64) -> [f64; 1] {
        [1.0]
    }
    fn d2q_dtheta2(&self, _: f64) -> [f64; 1] {
        [0.0]
    }
}

/// The oracle checked against itself: the rules against the moments of [−1, 1], its ∫ M·G
/// against twice as many points and against the emitted D, its periods against closed forms:
/// near a separatrix (D = ½kθ²: T = ∫ dθ/√(2 gap + kθ²) = [asinh(θ √(k/(2 gap)))]/√k) and from a
/// turning point (D = g₀θ: T = [√(2(g₀θ + C))]/g₀).
#[test]
fn oracle_is_self_consistent() {
    for gap in [1e-8, 1e-6, 1e-3, 1.0, 30.0] {
        let m = Quadratic { k: 40.0, g0: 0.0 };
        let (a, b) = (-0.2, 0.3);
        let t = sag::period(&m, gap, a, b);
        let s = (m.k / (2.0 * gap)).sqrt();
        let want = ((b * s).asinh() - (a * s).asinh()) / m.k.sqrt();
        assert!(rel(t, want) < 1e-13, "separatrix {gap}: {t} against {want}");
    }
    for extra in [0.0, 1e-9, 1e-6, 1e-2, 1.0] {
        let m = Quadratic { k: 0.0, g0: 30.0 };
        let (a, b) = (-0.1, 0.25);
        let c = -m.d(a) + extra;
        let t = oracle::time(&m, extra, a, b);
        let want = ((2.0 * (m.d(b) + c)).sqrt() - (2.0 * extra).sqrt()) / m.g0;
        assert!(
            rel(t, want) < 1e-13,
            "turning point {extra}: {t} against {want}"
        );
        // The period takes C + D(a) from the model's D: the extra energy as rounded in C.
        let e0 = c + m.d(a);
        let want = ((2.0 * (m.d(b) + c)).sqrt() - (2.0 * e0).sqrt()) / m.g0;
        let t = sag::period(&m, c, a, b);
        assert!(
            rel(t, want) < 1e-13,
            "turning point, period {extra}: {t} against {want}"
        );
    }
    // Gauss–Legendre n is exact to degree 2n − 1; Kronrod 15 to 22 (odd moments vanish by
    // symmetry), Gauss 7 to 13.
    let (x, w) = oracle::gauss_legendre(16);
    for k in 0..32 {
        let m: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k)).sum();
        let want = if k % 2 == 0 {
            2.0 / (k as f64 + 1.0)
        } else {
            0.0
        };
        assert!((m - want).abs() < 1e-15, "GL16 x^{k}: {m}");
    }
    for k in (0..=22).step_by(2) {
        let mut f = |t: f64| t.powi(k);
        let (kr, e) = oracle::gk15(&mut f, -1.0, 1.0);
        let want = 2.0 / (k as f64 + 1.0);
        assert!((kr - want).abs() < 1e-15, "K15 x^{k}: {kr}");
        if k <= 12 {
            assert!(e < 1e-15, "G7 x^{k}: {e}");
        }
    }
    let robot = Gorilla2::default();
    let plain = robot.phase();
    let (x32, w32) = oracle::gauss_legendre(32);
    for &(a, b) in &[(-0.35, 0.35), (0.0, 0.3), (-0.2, -0.01), (0.1, 0.11)] {
        let d16 = oracle::mg(&plain, a, b - a);
        let h = 0.5 * (b - a);
        let d32: f64 = x32
            .iter()
            .zip(&w32)
            .map(|(t, w)| {
                let th = a + h + h * t;
                w * plain.m(th) * plain.g(th)
            })
            .sum::<f64>()
            * h;
        assert!(
            (d16 - d32).abs() < 1e-14 * (1.0 + d32.abs()),
            "[{a}, {b}]: {d16} {d32}"
        );
        let emitted = plain.d(b) - plain.d(a);
        assert!(
            (d16 - emitted).abs() < 1e-12 * (1.0 + d16.abs()),
            "[{a}, {b}]: {d16} {emitted}"
        );
    }
}
