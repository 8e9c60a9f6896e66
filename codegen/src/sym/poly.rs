//! Expressions of one variable as sums of constant coefficients times monomials.
//!
//! [`separate`] writes an expression as Σⱼ cⱼ · Πₖ aⱼₖ, where the coefficients cⱼ do not depend
//! on the variable and the atoms aⱼₖ are the variable itself or nodes that cannot be split
//! further (its sines and cosines, square roots, negative powers). The emitter computes the
//! coefficients once, ahead of time, and evaluates only the monomials at run time: the reduced
//! model D(θ) becomes a short dot product after one `sin_cos(θ)`.

use std::collections::{BTreeMap, HashMap, HashSet};

use super::expr::{Arena, ExprId, Node, SymId};

/// The sorted atoms of a monomial (with repetition), to its coefficient.
pub type Poly = BTreeMap<Vec<ExprId>, ExprId>;

/// Most monomials of one expression; beyond that a product stays one atom.
const MAX_TERMS: usize = 64;

/// Nodes of `roots` that depend on `var`.
fn dependents(a: &Arena, roots: &[ExprId], var: SymId) -> HashSet<ExprId> {
    let mut dep = HashSet::new();
    for e in a.topo_order(roots) {
        let d = match a.node(e) {
            Node::Sym(s) => *s == var,
            _ => a.children(e).iter().any(|c| dep.contains(c)),
        };
        if d {
            dep.insert(e);
        }
    }
    dep
}

/// Each root as Σ coefficient × monomial (see the module docs); coefficients are nodes of `a`
/// free of `var`.
pub fn separate(a: &mut Arena, roots: &[ExprId], var: SymId) -> Vec<Poly> {
    let dep = dependents(a, roots, var);
    let mut memo: HashMap<ExprId, Poly> = HashMap::new();
    let order = a.topo_order(roots);
    for e in order {
        let p = poly_of(a, e, &dep, &memo);
        memo.insert(e, p);
    }
    roots.iter().map(|r| memo[r].clone()).collect()
}

fn atom(a: &mut Arena, e: ExprId) -> Poly {
    let one = a.one();
    BTreeMap::from([(vec![e], one)])
}

fn poly_of(a: &mut Arena, e: ExprId, dep: &HashSet<ExprId>, memo: &HashMap<ExprId, Poly>) -> Poly {
    if !dep.contains(&e) {
        return BTreeMap::from([(Vec::new(), e)]);
    }
    match a.node(e).clone() {
        Node::Add(ts) => {
            let mut out = Poly::new();
            for t in ts.iter() {
                add_into(a, &mut out, &memo[t]);
            }
            if out.len() > MAX_TERMS {
                return atom(a, e);
            }
            out
        }
        Node::Mul(fs) => {
            let one = a.one();
            let mut out: Poly = BTreeMap::from([(Vec::new(), one)]);
            for f in fs.iter() {
                match mul(a, &out, &memo[f]) {
                    Some(p) => out = p,
                    None => return atom(a, e),
                }
            }
            out
        }
        Node::Pow(b, k) if (2..=4).contains(&k) => {
            let base = memo[&b].clone();
            let mut out = base.clone();
            for _ in 1..k {
                match mul(a, &out, &base) {
                    Some(p) => out = p,
                    None => return atom(a, e),
                }
            }
            out
        }
        _ => atom(a, e),
    }
}

fn add_into(a: &mut Arena, out: &mut Poly, p: &Poly) {
    for (m, c) in p {
        match out.get(m) {
            Some(&old) => {
                let s = a.add(old, *c);
                out.insert(m.clone(), s);
            }
            None => {
                out.insert(m.clone(), *c);
            }
        }
    }
}

fn mul(a: &mut Arena, x: &Poly, y: &Poly) -> Option<Poly> {
    if x.len() * y.len() > MAX_TERMS * 4 {
        return None;
    }
    let mut out = Poly::new();
    for (mx, cx) in x {
        for (my, cy) in y {
            let mut m: Vec<ExprId> = mx.iter().chain(my).copied().collect();
            m.sort();
            let c = a.mul(*cx, *cy);
            add_into(a, &mut out, &BTreeMap::from([(m, c)]));
        }
    }
    (out.len() <= MAX_TERMS).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sym::{Tape, default_values};

    #[test]
    fn separated_form_has_the_same_values() {
        let mut a = Arena::new();
        let t = a.var("theta");
        let b = a.param("beta", 0.3);
        let m = a.param("m", 2.5);
        let st = a.sin(t);
        let ct = a.cos(t);
        let mb = a.mul(m, b);
        let s1 = a.sum(&[st, mb]);
        let s2 = a.sum(&[ct, m, t]);
        let prod = a.mul(s1, s2);
        let sq = a.pow(s1, 2);
        let r = a.sqrt(s2);
        let root = a.sum(&[prod, sq, r, mb]);
        let theta = a.find_symbol("theta").unwrap();
        let p = separate(&mut a, &[root], theta).remove(0);
        // Rebuild Σ c · Π atoms and compare.
        let mut terms = Vec::new();
        for (mono, c) in &p {
            let mut f = vec![*c];
            f.extend(mono);
            terms.push(a.product(&f));
            for x in mono {
                assert!(
                    matches!(
                        a.node(*x),
                        Node::Sym(_) | Node::Sin(_) | Node::Cos(_) | Node::Sqrt(_)
                    ),
                    "{:?}",
                    a.node(*x)
                );
            }
            let free = a.free_symbols(&[*c]);
            assert!(!free.contains(&theta));
        }
        let back = a.sum(&terms);
        let mut vals = default_values(&a);
        for th in [-1.0, 0.2, 0.9] {
            vals[theta.index()] = Some(th);
            let x = Tape::new(&a, &[root]).eval(&vals).unwrap()[0];
            let y = Tape::new(&a, &[back]).eval(&vals).unwrap()[0];
            assert!((x - y).abs() < 1e-12 * x.abs().max(1.0), "{x} vs {y}");
        }
    }
}
