//! The one integrator of the plants: the classical fourth-order Runge–Kutta step of an
//! autonomous ẋ = f(x), and the location of an event (a contact, a turning point) on one step by
//! bisection on the step size.
//!
//! A state is anything that reads as a flat run of numbers ([`State`]): `[f64; K]`,
//! `[[f64; K]; R]` (e.g. (q, q̇) as `[[f64; N]; 2]`) or a `Vec<f64>` of a size known only at run
//! time. Every operation is element by element in the order of that run, so the result does
//! not depend on how the state is laid out: an `[[f64; N]; 2]` steps bit for bit as the
//! `[f64; 2N]` of its entries.
//!
//! The right-hand side returns `None` where it is undefined (a singular mass matrix, a
//! controller outside its range); a step returns `None` then, or when its result is not finite.

/// A state of the integrator: a fixed run of `f64`, read and written as one slice.
pub trait State: Clone {
    /// The state's numbers in order.
    fn values(&self) -> &[f64];
    /// The state's numbers in order, to write.
    fn values_mut(&mut self) -> &mut [f64];
}

impl<const K: usize> State for [f64; K] {
    fn values(&self) -> &[f64] {
        self
    }
    fn values_mut(&mut self) -> &mut [f64] {
        self
    }
}

impl<const K: usize, const R: usize> State for [[f64; K]; R] {
    fn values(&self) -> &[f64] {
        self.as_flattened()
    }
    fn values_mut(&mut self) -> &mut [f64] {
        self.as_flattened_mut()
    }
}

impl State for Vec<f64> {
    fn values(&self) -> &[f64] {
        self
    }
    fn values_mut(&mut self) -> &mut [f64] {
        self
    }
}

/// x + s·d, element by element.
fn shifted<S: State>(x: &S, d: &S, s: f64) -> S {
    let mut o = x.clone();
    for (o, d) in o.values_mut().iter_mut().zip(d.values()) {
        *o += s * d;
    }
    o
}

/// One classical RK4 step of size `h` of ẋ = f(x) from `x`: x + h/6 (k₁ + 2k₂ + 2k₃ + k₄).
/// `None` if f fails at a stage or the result is not finite.
pub fn rk4<S: State>(x: &S, h: f64, f: &mut impl FnMut(&S) -> Option<S>) -> Option<S> {
    let k1 = f(x)?;
    rk4_from(x, &k1, h, f)
}

/// [`rk4`] with its first stage k₁ = f(x) already evaluated (by a caller that needed f(x) for
/// something else, e.g. a contact check on the accelerations).
pub fn rk4_from<S: State>(x: &S, k1: &S, h: f64, f: &mut impl FnMut(&S) -> Option<S>) -> Option<S> {
    let k2 = f(&shifted(x, k1, 0.5 * h))?;
    let k3 = f(&shifted(x, &k2, 0.5 * h))?;
    let k4 = f(&shifted(x, &k3, h))?;
    let mut o = x.clone();
    let parts = (k1.values(), k2.values(), k3.values(), k4.values());
    for (i, o) in o.values_mut().iter_mut().enumerate() {
        *o += h / 6.0 * (parts.0[i] + 2.0 * parts.1[i] + 2.0 * parts.2[i] + parts.3[i]);
    }
    o.values().iter().all(|v| v.is_finite()).then_some(o)
}

/// Event location on one RK4 step: the step size h ∈ (0, h_max] at which `event(rk4(x, h))`
/// crosses zero (negative at h = 0, non-negative at h_max), by bisection (at most 60 halvings,
/// to a relative width of 10⁻¹⁵), and the state there. `None` if a step fails.
pub fn locate<S: State>(
    x: &S,
    h_max: f64,
    f: &mut impl FnMut(&S) -> Option<S>,
    event: impl Fn(&S) -> f64,
) -> Option<(f64, S)> {
    let at_max = rk4(x, h_max, f)?;
    bisect(x, h_max, at_max, f, event)
}

/// [`locate`] with the state at `h_max` already known.
fn bisect<S: State>(
    x: &S,
    h_max: f64,
    at_max: S,
    f: &mut impl FnMut(&S) -> Option<S>,
    event: impl Fn(&S) -> f64,
) -> Option<(f64, S)> {
    let (mut lo, mut hi) = (0.0, h_max);
    let mut best = at_max;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let y = rk4(x, mid, f)?;
        if event(&y) >= 0.0 {
            hi = mid;
            best = y;
        } else {
            lo = mid;
        }
        if hi - lo <= 1e-15 * h_max.max(1e-300) {
            break;
        }
    }
    Some((hi, best))
}

/// One step of an integration that stops at an event.
#[derive(Debug, Clone, PartialEq)]
pub struct Stepped<S> {
    /// The time stepped: `h`, or less if the event came first.
    pub h: f64,
    /// The state after it.
    pub x: S,
    /// Whether the step ended at the event.
    pub event: bool,
}

/// One RK4 step of size `h` from `x` where `event(x) < 0`; if the event is reached
/// (`event ≥ 0` at the step's end) the step is cut where it crosses zero ([`locate`]).
/// `None` if a step fails.
pub fn step_to_event<S: State>(
    x: &S,
    h: f64,
    f: &mut impl FnMut(&S) -> Option<S>,
    event: impl Fn(&S) -> f64,
) -> Option<Stepped<S>> {
    let y = rk4(x, h, f)?;
    if event(&y) >= 0.0 {
        let (h, x) = bisect(x, h, y, f, event)?;
        Some(Stepped { h, x, event: true })
    } else {
        Some(Stepped {
            h,
            x: y,
            event: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẋ = −x stepped as one array, as two rows and as a vector: the same bits.
    #[test]
    fn layouts_step_alike() {
        let flat = [1.0, 0.5, -0.25, 2.0];
        let rows = [[1.0, 0.5], [-0.25, 2.0]];
        let mut f_flat = |x: &[f64; 4]| Some(x.map(|v| -v));
        let mut f_rows = |x: &[[f64; 2]; 2]| Some(x.map(|r| r.map(|v| -v)));
        let mut f_vec = |x: &Vec<f64>| Some(x.iter().map(|v| -v).collect());
        let a = rk4(&flat, 0.1, &mut f_flat).unwrap();
        let b = rk4(&rows, 0.1, &mut f_rows).unwrap();
        let c = rk4(&flat.to_vec(), 0.1, &mut f_vec).unwrap();
        assert_eq!(a.as_slice(), b.as_flattened());
        assert_eq!(a.as_slice(), c.as_slice());
        assert!((a[0] - (-0.1f64).exp()).abs() < 1e-7);
    }

    /// A falling x = 1 − t²/2 reaches 0 at √2, located within the bisection's width.
    #[test]
    fn locates_a_crossing() {
        let mut f = |x: &[f64; 2]| Some([x[1], -1.0]);
        let mut x = [1.0, 0.0];
        let mut t = 0.0;
        loop {
            let s = step_to_event(&x, 0.1, &mut f, |x| -x[0]).unwrap();
            t += s.h;
            x = s.x;
            if s.event {
                break;
            }
        }
        assert!((t - 2f64.sqrt()).abs() < 1e-12, "{t}");
        assert!(x[0].abs() < 1e-12);
    }

    /// A failing right-hand side or a non-finite result is `None`.
    #[test]
    fn failures_are_none() {
        assert!(rk4(&[1.0], 0.1, &mut |_: &[f64; 1]| None).is_none());
        assert!(rk4(&[1.0], 0.1, &mut |_: &[f64; 1]| Some([f64::INFINITY])).is_none());
    }
}
