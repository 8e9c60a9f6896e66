//! Rewriting sines and cosines of compound angles for emission.
//!
//! A sine or cosine of `k₁a₁ + k₂a₂ + … + c` (integers kᵢ, a number c) is rewritten by the
//! angle-addition formulas into products of sines and cosines of the atoms aᵢ alone, so that the
//! emitted code needs one `sin_cos` per distinct atom (a joint angle, θ, a parameter) however
//! many combinations of them the expressions use. Multiples kᵢ are built by angle addition
//! from the atom's own sine and cosine.

use std::collections::HashMap;

use super::expr::{Arena, ExprId, Node};

/// Largest |k| of a multiple k·a that is built by angle addition; larger multiples stay one call.
const MAX_MULTIPLE: i64 = 8;
/// Most atoms of one angle that are expanded; sums of more stay one call.
const MAX_ATOMS: usize = 4;

/// `roots` with every sine and cosine of a compound angle expanded (see the module docs); the
/// results live in `a`, which gains the nodes they need.
pub fn expand_compound_angles(a: &mut Arena, roots: &[ExprId]) -> Vec<ExprId> {
    let mut memo: HashMap<ExprId, ExprId> = HashMap::new();
    let mut trig: HashMap<ExprId, (ExprId, ExprId)> = HashMap::new();
    for e in a.topo_order(roots) {
        let m = |x: &ExprId| memo[x];
        // A node none of whose operands changed is kept as it is: rebuilding it would
        // re-canonicalise it under the arena's current flatten limit, not the one it was built
        // with.
        let unchanged = a.children(e).iter().all(|c| memo[c] == *c);
        if unchanged && !matches!(a.node(e), Node::Sin(_) | Node::Cos(_)) {
            memo.insert(e, e);
            continue;
        }
        let new = match a.node(e).clone() {
            Node::Num(_) | Node::Sym(_) => e,
            Node::Add(ts) => {
                let ts: Vec<ExprId> = ts.iter().map(m).collect();
                a.sum(&ts)
            }
            Node::Mul(fs) => {
                let fs: Vec<ExprId> = fs.iter().map(m).collect();
                a.product(&fs)
            }
            Node::Pow(b, k) => {
                let b = memo[&b];
                a.pow(b, k)
            }
            Node::Sqrt(x) => {
                let x = memo[&x];
                a.sqrt(x)
            }
            Node::Sin(x) => {
                let x = memo[&x];
                sin_cos_of(a, x, &mut trig).0
            }
            Node::Cos(x) => {
                let x = memo[&x];
                sin_cos_of(a, x, &mut trig).1
            }
        };
        memo.insert(e, new);
    }
    roots.iter().map(|r| memo[r]).collect()
}

/// (sin x, cos x) as expressions in the sines and cosines of x's atoms.
fn sin_cos_of(
    a: &mut Arena,
    x: ExprId,
    cache: &mut HashMap<ExprId, (ExprId, ExprId)>,
) -> (ExprId, ExprId) {
    if let Some(&sc) = cache.get(&x) {
        return sc;
    }
    let terms: Vec<ExprId> = match a.node(x) {
        Node::Add(ts) => ts.to_vec(),
        _ => vec![x],
    };
    let mut constant = 0.0;
    let mut atoms: Vec<(ExprId, i64)> = Vec::new();
    for t in terms {
        let (c, rest) = a.split_coeff(t);
        if a.as_num(t).is_some() {
            constant += c;
        } else if c.fract() == 0.0 && c.abs() <= MAX_MULTIPLE as f64 {
            atoms.push((rest, c as i64));
        } else {
            atoms.push((t, 1));
        }
    }
    let simple = constant == 0.0 && atoms.len() == 1 && atoms[0].1.abs() == 1;
    let out = if simple || atoms.len() > MAX_ATOMS || atoms.is_empty() {
        (a.sin(x), a.cos(x))
    } else {
        let (mut s, mut c) = if constant == 0.0 {
            (a.zero(), a.one())
        } else {
            (a.num(constant.sin()), a.num(constant.cos()))
        };
        for (atom, k) in atoms {
            let (sa, ca) = multiple(a, atom, k, cache);
            let (sc_, cs) = (a.mul(s, ca), a.mul(c, sa));
            let (cc, ss) = (a.mul(c, ca), a.mul(s, sa));
            s = a.add(sc_, cs);
            c = a.sub(cc, ss);
        }
        (s, c)
    };
    cache.insert(x, out);
    out
}

/// (sin ka, cos ka) from (sin a, cos a).
fn multiple(
    a: &mut Arena,
    atom: ExprId,
    k: i64,
    cache: &mut HashMap<ExprId, (ExprId, ExprId)>,
) -> (ExprId, ExprId) {
    let base = (a.sin(atom), a.cos(atom));
    let (mut s, mut c) = base;
    let n = k.unsigned_abs();
    if n >= 2 {
        // Doubling where it is exact in form: sin 2a = 2 sin a cos a, cos 2a = 1 − 2 sin² a.
        let key = a.scale(2.0, atom);
        let two = if let Some(&sc) = cache.get(&key) {
            sc
        } else {
            let sc = a.mul(base.0, base.1);
            let s2 = a.scale(2.0, sc);
            let sq = a.pow(base.0, 2);
            let m2 = a.scale(-2.0, sq);
            let one = a.one();
            let c2 = a.add(one, m2);
            cache.insert(key, (s2, c2));
            (s2, c2)
        };
        (s, c) = two;
        for _ in 2..n {
            let (s_c, c_s) = (a.mul(s, base.1), a.mul(c, base.0));
            let (c_c, s_s) = (a.mul(c, base.1), a.mul(s, base.0));
            s = a.add(s_c, c_s);
            c = a.sub(c_c, s_s);
        }
    }
    if k < 0 {
        s = a.neg(s);
    }
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sym::{Tape, default_values};

    #[test]
    fn compound_angles_expand_to_the_same_values() {
        let mut a = Arena::new();
        let t = a.var("theta");
        let b = a.param("beta", 0.3);
        let g = a.param("gamma", -0.7);
        let m2 = a.scale(-2.0, t);
        let three = a.scale(3.0, b);
        let h = a.num(0.25);
        let args = [
            a.sum(&[t, b]),
            a.sum(&[m2, g, b]),
            a.sum(&[t, h]),
            a.sum(&[three, m2]),
            a.sub(g, b),
            t,
        ];
        let mut roots = Vec::new();
        for x in args {
            roots.push(a.sin(x));
            roots.push(a.cos(x));
        }
        let out = expand_compound_angles(&mut a, &roots);
        let theta = a.find_symbol("theta").unwrap();
        let mut vals = default_values(&a);
        for th in [-1.3, 0.0, 0.4, 2.9] {
            vals[theta.index()] = Some(th);
            let x = Tape::new(&a, &roots).eval(&vals).unwrap();
            let y = Tape::new(&a, &out).eval(&vals).unwrap();
            for (p, q) in x.iter().zip(&y) {
                assert!((p - q).abs() < 1e-14, "{p} vs {q}");
            }
        }
        // Only sines and cosines of the atoms remain.
        for e in a.topo_order(&out) {
            if let Node::Sin(x) | Node::Cos(x) = a.node(e) {
                assert!(matches!(a.node(*x), Node::Sym(_)), "{:?}", a.node(*x));
            }
        }
    }
}
