//! The trigonometric normal form: an expression as a finite sum
//!
//! ```text
//!     Σ c · a₁^e₁ ⋯ a_k^e_k · w,    w ∈ { 1, cos(n·s), sin(n·s) }
//! ```
//!
//! where the aᵢ are atoms (symbols, or subexpressions the form cannot see into, such as a square
//! root), eᵢ are non-zero integers, `n·s = Σ nⱼ sⱼ` is an integer combination of symbols with its
//! first non-zero nⱼ positive, and c is a number. Products of waves are turned into sums
//! (cos A cos B = ½[cos(A−B) + cos(A+B)], …), and sin/cos of an argument `n·s + φ` with a
//! numeric phase φ are expanded, so the form is unique: two expressions are equal as
//! trigonometric polynomials exactly when their forms are equal. It is what proves
//! sin² + cos² = 1 and the angle-sum identities, and what makes the derived M₁ and G₁ of the
//! paper's 3-link model read as Eqs. (17)-(20).
//!
//! The form is computed on demand and can grow exponentially with the number of angles in a
//! product, so every conversion has a term budget.

use std::collections::{BTreeMap, HashMap};
use std::rc::Rc;

use super::expr::{Arena, ExprId, Node, SymId};

/// A product of atoms with integer exponents, sorted by atom.
type Monomial = Vec<(ExprId, i32)>;
/// An integer combination of symbol nodes, sorted, first coefficient positive.
type Freq = Vec<(ExprId, i64)>;

/// A harmonic factor.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
enum Wave {
    One,
    Cos(Freq),
    Sin(Freq),
}

/// A trigonometric polynomial in normal form.
#[derive(Debug, Clone, Default, PartialEq)]
struct Poly(BTreeMap<(Monomial, Wave), f64>);

/// Why an expression has no normal form here.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrigError {
    /// The normal form would exceed the term budget.
    #[error("trigonometric normal form exceeds {0} terms")]
    TooLarge(usize),
    /// The integrand is not a polynomial in the variable times waves: a negative power of it,
    /// or a subexpression the form cannot see into (a square root, a quotient) depends on it.
    #[error("not integrable in closed form: {0}")]
    NotIntegrable(String),
}

/// Options of [`Arena::simplify_trig`].
#[derive(Debug, Clone, Copy)]
pub struct TrigOptions {
    /// Largest number of terms of any intermediate polynomial.
    pub max_terms: usize,
    /// Terms whose |coefficient| is at most this fraction of the largest one are dropped
    /// (round-off such as cos²(0.1) + sin²(0.1) − 1). 0 keeps every term.
    pub rel_drop: f64,
}

impl Default for TrigOptions {
    fn default() -> Self {
        TrigOptions {
            max_terms: 20_000,
            rel_drop: 1e-13,
        }
    }
}

fn wave_norm(sin: bool, mut f: Freq) -> Option<(Wave, f64)> {
    f.retain(|&(_, k)| k != 0);
    if f.is_empty() {
        return if sin { None } else { Some((Wave::One, 1.0)) };
    }
    let mut sign = 1.0;
    if f[0].1 < 0 {
        for t in f.iter_mut() {
            t.1 = -t.1;
        }
        if sin {
            sign = -1.0;
        }
    }
    Some((if sin { Wave::Sin(f) } else { Wave::Cos(f) }, sign))
}

fn freq_combine(a: &Freq, b: &Freq, sign: i64) -> Freq {
    let mut m: BTreeMap<ExprId, i64> = a.iter().copied().collect();
    for &(s, k) in b {
        *m.entry(s).or_insert(0) += sign * k;
    }
    m.into_iter().filter(|&(_, k)| k != 0).collect()
}

/// Product of two waves as a list of (sin?, frequency, coefficient).
fn wave_mul(a: &Wave, b: &Wave) -> Vec<(bool, Freq, f64)> {
    use Wave::*;
    match (a, b) {
        (One, One) => vec![(false, Vec::new(), 1.0)],
        (One, Cos(f)) | (Cos(f), One) => vec![(false, f.clone(), 1.0)],
        (One, Sin(f)) | (Sin(f), One) => vec![(true, f.clone(), 1.0)],
        (Cos(x), Cos(y)) => vec![
            (false, freq_combine(x, y, -1), 0.5),
            (false, freq_combine(x, y, 1), 0.5),
        ],
        (Sin(x), Sin(y)) => vec![
            (false, freq_combine(x, y, -1), 0.5),
            (false, freq_combine(x, y, 1), -0.5),
        ],
        (Sin(x), Cos(y)) => vec![
            (true, freq_combine(x, y, 1), 0.5),
            (true, freq_combine(x, y, -1), 0.5),
        ],
        (Cos(x), Sin(y)) => vec![
            (true, freq_combine(x, y, 1), 0.5),
            (true, freq_combine(x, y, -1), -0.5),
        ],
    }
}

fn mono_mul(a: &Monomial, b: &Monomial) -> Monomial {
    let mut m: BTreeMap<ExprId, i32> = a.iter().copied().collect();
    for &(s, e) in b {
        *m.entry(s).or_insert(0) += e;
    }
    m.into_iter().filter(|&(_, e)| e != 0).collect()
}

impl Poly {
    fn constant(c: f64) -> Poly {
        let mut p = Poly::default();
        if c != 0.0 {
            p.0.insert((Vec::new(), Wave::One), c);
        }
        p
    }

    fn atom(e: ExprId) -> Poly {
        let mut p = Poly::default();
        p.0.insert((vec![(e, 1)], Wave::One), 1.0);
        p
    }

    fn push(&mut self, key: (Monomial, Wave), c: f64) {
        let v = self.0.entry(key.clone()).or_insert(0.0);
        *v += c;
        if *v == 0.0 {
            self.0.remove(&key);
        }
    }

    fn add(&self, o: &Poly) -> Poly {
        let mut r = self.clone();
        for (k, &c) in &o.0 {
            r.push(k.clone(), c);
        }
        r
    }

    fn mul(&self, o: &Poly, budget: usize) -> Result<Poly, TrigError> {
        let mut r = Poly::default();
        for ((ma, wa), &ca) in &self.0 {
            for ((mb, wb), &cb) in &o.0 {
                let m = mono_mul(ma, mb);
                for (sin, f, c) in wave_mul(wa, wb) {
                    if let Some((w, sign)) = wave_norm(sin, f) {
                        r.push((m.clone(), w), ca * cb * c * sign);
                    }
                }
                if r.0.len() > budget {
                    return Err(TrigError::TooLarge(budget));
                }
            }
        }
        Ok(r)
    }

    /// The argument as `n·s + φ`, if it is one.
    fn as_linear(&self) -> Option<(Freq, f64)> {
        let mut phase = 0.0;
        let mut f: Freq = Vec::new();
        for ((m, w), &c) in &self.0 {
            if *w != Wave::One {
                return None;
            }
            match m.as_slice() {
                [] => phase = c,
                [(s, 1)] => {
                    let k = c.round();
                    if (c - k).abs() > 1e-12 || k.abs() > 1e6 {
                        return None;
                    }
                    f.push((*s, k as i64));
                }
                _ => return None,
            }
        }
        Some((f, phase))
    }

    /// `sin(n·s + φ)` or `cos(n·s + φ)` with the phase expanded.
    fn wave(sin: bool, f: Freq, phase: f64) -> Poly {
        let mut p = Poly::default();
        let (sp, cp) = phase.sin_cos();
        let (cos_part, sin_part) = if sin { (sp, cp) } else { (cp, -sp) };
        if let Some((w, sign)) = wave_norm(false, f.clone()) {
            p.push((Vec::new(), w), cos_part * sign);
        }
        if let Some((w, sign)) = wave_norm(true, f) {
            p.push((Vec::new(), w), sin_part * sign);
        }
        p.0.retain(|_, c| *c != 0.0);
        p
    }
}

impl Arena {
    fn poly_of(
        &mut self,
        e: ExprId,
        memo: &mut HashMap<ExprId, Rc<Poly>>,
        opts: &TrigOptions,
    ) -> Result<Rc<Poly>, TrigError> {
        for n in self.topo_order(&[e]) {
            if memo.contains_key(&n) {
                continue;
            }
            let p = match self.node(n).clone() {
                Node::Num(b) => Poly::constant(f64::from_bits(b)),
                Node::Sym(_) => Poly::atom(n),
                Node::Add(ts) => {
                    let mut acc = Poly::default();
                    for t in ts.iter() {
                        acc = acc.add(&memo[t]);
                        if acc.0.len() > opts.max_terms {
                            return Err(TrigError::TooLarge(opts.max_terms));
                        }
                    }
                    acc
                }
                Node::Mul(fs) => {
                    let mut acc = Poly::constant(1.0);
                    for f in fs.iter() {
                        acc = acc.mul(&memo[f], opts.max_terms)?;
                    }
                    acc
                }
                Node::Pow(b, k) => {
                    let pb = memo[&b].clone();
                    if k > 0 {
                        let mut acc = Poly::constant(1.0);
                        for _ in 0..k {
                            acc = acc.mul(&pb, opts.max_terms)?;
                        }
                        acc
                    } else {
                        // Only a single monomial term inverts within the form.
                        match pb.0.iter().next() {
                            Some(((m, Wave::One), &c)) if pb.0.len() == 1 => {
                                let inv: Monomial = m.iter().map(|&(s, x)| (s, x * k)).collect();
                                let mut r = Poly::default();
                                r.push((inv, Wave::One), c.powi(k));
                                r
                            }
                            // Any other base: the |k|-th power of one atom, its inverse, so
                            // that s⁻² and (s⁻¹)² have the same form.
                            _ => {
                                let inv = if k == -1 { n } else { self.pow(b, -1) };
                                let mut r = Poly::default();
                                r.push((vec![(inv, -k)], Wave::One), 1.0);
                                r
                            }
                        }
                    }
                }
                Node::Sin(a) | Node::Cos(a) => {
                    let sin = matches!(self.node(n), Node::Sin(_));
                    match memo[&a].as_linear() {
                        Some((f, phase)) => Poly::wave(sin, f, phase),
                        None => Poly::atom(n),
                    }
                }
                Node::Sqrt(_) => Poly::atom(n),
            };
            memo.insert(n, Rc::new(p));
        }
        Ok(memo[&e].clone())
    }

    fn expr_of_poly(&mut self, p: &Poly, rel_drop: f64) -> ExprId {
        let largest = p.0.values().fold(0.0f64, |m, c| m.max(c.abs()));
        let mut terms = Vec::with_capacity(p.0.len());
        for ((m, w), &c) in &p.0 {
            if c.abs() <= rel_drop * largest {
                continue;
            }
            let mut fs = vec![self.num(c)];
            for &(a, e) in m {
                fs.push(self.pow(a, e));
            }
            match w {
                Wave::One => {}
                Wave::Cos(f) | Wave::Sin(f) => {
                    let parts: Vec<ExprId> =
                        f.iter().map(|&(s, k)| self.scale(k as f64, s)).collect();
                    let arg = self.sum(&parts);
                    fs.push(if matches!(w, Wave::Sin(_)) {
                        self.sin(arg)
                    } else {
                        self.cos(arg)
                    });
                }
            }
            terms.push(self.product(&fs));
        }
        self.sum(&terms)
    }

    /// The trigonometric normal form of `e` (see the module documentation), as an expression.
    pub fn simplify_trig(&mut self, e: ExprId, opts: &TrigOptions) -> Result<ExprId, TrigError> {
        Ok(self.simplify_trig_all(&[e], opts)?[0])
    }

    /// [`Arena::simplify_trig`] for several expressions, sharing the work.
    pub fn simplify_trig_all(
        &mut self,
        es: &[ExprId],
        opts: &TrigOptions,
    ) -> Result<Vec<ExprId>, TrigError> {
        let mut memo = HashMap::new();
        let mut out = Vec::with_capacity(es.len());
        for &e in es {
            let p = self.poly_of(e, &mut memo, opts)?;
            out.push(self.expr_of_poly(&p, opts.rel_drop));
        }
        Ok(out)
    }

    /// Whether `a − b` vanishes in the normal form, up to `rel_tol` of the largest coefficient
    /// of `a` and `b`.
    pub fn trig_equal(&mut self, a: ExprId, b: ExprId, rel_tol: f64) -> Result<bool, TrigError> {
        let opts = TrigOptions {
            rel_drop: 0.0,
            ..TrigOptions::default()
        };
        let mut memo = HashMap::new();
        let pa = self.poly_of(a, &mut memo, &opts)?;
        let pb = self.poly_of(b, &mut memo, &opts)?;
        let scale =
            pa.0.values()
                .chain(pb.0.values())
                .fold(0.0f64, |m, c| m.max(c.abs()));
        let mut diff = (*pa).clone();
        for (k, &c) in &pb.0 {
            diff.push(k.clone(), -c);
        }
        Ok(diff
            .0
            .values()
            .all(|c| c.abs() <= rel_tol * scale.max(f64::MIN_POSITIVE)))
    }
}

/// ∫ xᵏ w(n x + ψ) dx for a wave w with x-frequency n ≠ 0, by repeated integration by parts:
/// ∫ xᵏ cos u = xᵏ sin u / n − (k/n) ∫ xᵏ⁻¹ sin u and ∫ xᵏ sin u = −xᵏ cos u / n + (k/n) ∫ xᵏ⁻¹ cos u.
/// Returns (power of x, sine?, coefficient) terms.
fn integrate_wave_power(k: i32, sin: bool, n: f64) -> Vec<(i32, bool, f64)> {
    let mut out = Vec::new();
    let (mut k, mut sin, mut c) = (k, sin, 1.0);
    loop {
        if sin {
            out.push((k, false, -c / n));
            c *= k as f64 / n;
        } else {
            out.push((k, true, c / n));
            c *= -(k as f64) / n;
        }
        if k == 0 {
            break;
        }
        k -= 1;
        sin = !sin;
    }
    out
}

impl Poly {
    /// The antiderivative with respect to the atom `x` (a symbol node), with zero constant term
    /// in the normal form.
    fn integrate(&self, arena: &Arena, x: ExprId) -> Result<Poly, TrigError> {
        let xs = match arena.node(x) {
            Node::Sym(s) => *s,
            _ => return Err(TrigError::NotIntegrable("variable is not a symbol".into())),
        };
        let mut out = Poly::default();
        for ((m, w), &c) in &self.0 {
            let mut k = 0;
            let mut rest: Monomial = Vec::with_capacity(m.len());
            for &(a, e) in m {
                if a == x {
                    k = e;
                } else if arena.free_symbols(&[a]).contains(&xs) {
                    return Err(TrigError::NotIntegrable(arena.to_text(a)));
                } else {
                    rest.push((a, e));
                }
            }
            if k < 0 {
                return Err(TrigError::NotIntegrable(format!(
                    "{}^{k}",
                    arena.to_text(x)
                )));
            }
            let with_power = |j: i32| -> Monomial {
                let mut mm = rest.clone();
                if j != 0 {
                    mm.push((x, j));
                    mm.sort();
                }
                mm
            };
            let (sin, f) = match w {
                Wave::One => (false, Vec::new()),
                Wave::Cos(f) => (false, f.clone()),
                Wave::Sin(f) => (true, f.clone()),
            };
            let n = f.iter().find(|(a, _)| *a == x).map_or(0, |&(_, n)| n);
            if n == 0 {
                out.push((with_power(k + 1), w.clone()), c / (k + 1) as f64);
                continue;
            }
            for (j, s_out, cj) in integrate_wave_power(k, sin, n as f64) {
                if let Some((wave, sign)) = wave_norm(s_out, f.clone()) {
                    out.push((with_power(j), wave), c * cj * sign);
                }
            }
        }
        Ok(out)
    }
}

impl Arena {
    /// ∫ e dx in closed form, for `e` whose normal form is a polynomial in `x` times waves
    /// `cos(n x + ψ)`, `sin(n x + ψ)` with coefficients free of `x` — the class
    /// that the reduced M·G of affine and polynomial interlocks falls in. The constant of
    /// integration is zero in the normal form (no x-free term is added).
    pub fn integrate_trig(
        &mut self,
        e: ExprId,
        x: SymId,
        opts: &TrigOptions,
    ) -> Result<ExprId, TrigError> {
        let mut memo = HashMap::new();
        let p = self.poly_of(e, &mut memo, opts)?;
        let xe = self.sym(x);
        let ip = p.integrate(self, xe)?;
        if ip.0.len() > opts.max_terms {
            return Err(TrigError::TooLarge(opts.max_terms));
        }
        Ok(self.expr_of_poly(&ip, opts.rel_drop))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pythagoras() {
        let mut a = Arena::new();
        let x = a.var("x");
        let s = a.sin(x);
        let c = a.cos(x);
        let s2 = a.pow(s, 2);
        let c2 = a.pow(c, 2);
        let e = a.add(s2, c2);
        let r = a.simplify_trig(e, &TrigOptions::default()).unwrap();
        assert!(a.is_num(r, 1.0));
    }

    #[test]
    fn angle_difference() {
        let mut a = Arena::new();
        let x = a.var("x");
        let y = a.var("y");
        let (sx, cx, sy, cy) = (a.sin(x), a.cos(x), a.sin(y), a.cos(y));
        let t1 = a.mul(cx, cy);
        let t2 = a.mul(sx, sy);
        let e = a.add(t1, t2); // cos(x − y)
        let d = a.sub(x, y);
        let want = a.cos(d);
        assert!(a.trig_equal(e, want, 1e-15).unwrap());
        let r = a.simplify_trig(e, &TrigOptions::default()).unwrap();
        assert_eq!(r, want);
    }

    #[test]
    fn numeric_phase_expands() {
        let mut a = Arena::new();
        let x = a.var("x");
        let p = a.num(0.3);
        let arg = a.add(x, p);
        let e = a.sin(arg);
        let (s, c) = (a.sin(x), a.cos(x));
        let t1 = a.scale(0.3f64.cos(), s);
        let t2 = a.scale(0.3f64.sin(), c);
        let want = a.add(t1, t2);
        assert!(a.trig_equal(e, want, 1e-15).unwrap());
    }

    #[test]
    fn integrates_polynomial_times_waves() {
        let mut a = Arena::new();
        let x = a.var("x");
        let xs = a.find_symbol("x").unwrap();
        let g = a.var("g");
        // ∫ x² cos(2x − g) dx, checked by differentiating back.
        let two_x = a.scale(2.0, x);
        let arg = a.sub(two_x, g);
        let c = a.cos(arg);
        let x2 = a.pow(x, 2);
        let e = a.mul(x2, c);
        let i = a.integrate_trig(e, xs, &TrigOptions::default()).unwrap();
        let back = a.diff(i, xs);
        assert!(a.trig_equal(back, e, 1e-14).unwrap());
        // ∫ (3 + sin x) dx = 3x − cos x.
        let three = a.num(3.0);
        let s = a.sin(x);
        let e2 = a.add(three, s);
        let i2 = a.integrate_trig(e2, xs, &TrigOptions::default()).unwrap();
        let three_x = a.scale(3.0, x);
        let cx = a.cos(x);
        let want = a.sub(three_x, cx);
        assert_eq!(i2, want);
    }

    #[test]
    fn refuses_what_it_cannot_integrate() {
        let mut a = Arena::new();
        let x = a.var("x");
        let xs = a.find_symbol("x").unwrap();
        let r = a.sqrt(x);
        assert!(matches!(
            a.integrate_trig(r, xs, &TrigOptions::default()),
            Err(TrigError::NotIntegrable(_))
        ));
        let inv = a.pow(x, -1);
        assert!(matches!(
            a.integrate_trig(inv, xs, &TrigOptions::default()),
            Err(TrigError::NotIntegrable(_))
        ));
    }
}
