//! Differentiation and substitution on the DAG, both memoised so that shared subexpressions
//! are visited once and the results stay shared.

use std::collections::HashMap;

use super::expr::{Arena, ExprId, Node, SymId};

impl Arena {
    /// ∂e/∂s.
    pub fn diff(&mut self, e: ExprId, s: SymId) -> ExprId {
        let mut memo = HashMap::new();
        self.diff_memo(e, s, &mut memo)
    }

    /// ∂eᵢ/∂s for several expressions, sharing one memo.
    pub fn diff_all(&mut self, es: &[ExprId], s: SymId) -> Vec<ExprId> {
        let mut memo = HashMap::new();
        es.iter()
            .map(|&e| self.diff_memo(e, s, &mut memo))
            .collect()
    }

    fn diff_memo(&mut self, e: ExprId, s: SymId, memo: &mut HashMap<ExprId, ExprId>) -> ExprId {
        // Children first, iteratively, so that deep DAGs cannot overflow the stack.
        for n in self.topo_order(&[e]) {
            if memo.contains_key(&n) {
                continue;
            }
            let d = match self.node(n).clone() {
                Node::Num(_) => self.zero(),
                Node::Sym(t) => {
                    if t == s {
                        self.one()
                    } else {
                        self.zero()
                    }
                }
                Node::Add(ts) => {
                    let ds: Vec<ExprId> = ts.iter().map(|t| memo[t]).collect();
                    self.sum(&ds)
                }
                Node::Mul(fs) => {
                    let mut terms = Vec::new();
                    for (i, f) in fs.iter().enumerate() {
                        let df = memo[f];
                        if self.is_num(df, 0.0) {
                            continue;
                        }
                        let mut others: Vec<ExprId> = fs.to_vec();
                        others[i] = df;
                        terms.push(self.product(&others));
                    }
                    self.sum(&terms)
                }
                Node::Pow(b, k) => {
                    let db = memo[&b];
                    if self.is_num(db, 0.0) {
                        self.zero()
                    } else {
                        let p = self.pow(b, k - 1);
                        let c = self.num(k as f64);
                        self.product(&[c, p, db])
                    }
                }
                Node::Sin(a) => {
                    let da = memo[&a];
                    let c = self.cos(a);
                    self.mul(c, da)
                }
                Node::Cos(a) => {
                    let da = memo[&a];
                    let si = self.sin(a);
                    let m = self.neg(si);
                    self.mul(m, da)
                }
                Node::Sqrt(a) => {
                    let da = memo[&a];
                    let r = self.sqrt(a);
                    let half = self.num(0.5);
                    let inv = self.pow(r, -1);
                    self.product(&[half, inv, da])
                }
            };
            memo.insert(n, d);
        }
        memo[&e]
    }

    /// Replace symbols by expressions (`map`), rebuilding through the canonical constructors.
    pub fn subs(&mut self, e: ExprId, map: &HashMap<SymId, ExprId>) -> ExprId {
        self.subs_all(&[e], map)[0]
    }

    /// [`Arena::subs`] for several expressions, sharing one memo.
    pub fn subs_all(&mut self, es: &[ExprId], map: &HashMap<SymId, ExprId>) -> Vec<ExprId> {
        let mut memo: HashMap<ExprId, ExprId> = HashMap::new();
        for n in self.topo_order(es) {
            let r = match self.node(n).clone() {
                Node::Num(_) => n,
                Node::Sym(t) => map.get(&t).copied().unwrap_or(n),
                Node::Add(ts) => {
                    let v: Vec<ExprId> = ts.iter().map(|t| memo[t]).collect();
                    self.sum(&v)
                }
                Node::Mul(fs) => {
                    let v: Vec<ExprId> = fs.iter().map(|t| memo[t]).collect();
                    self.product(&v)
                }
                Node::Pow(b, k) => {
                    let b = memo[&b];
                    self.pow(b, k)
                }
                Node::Sin(a) => {
                    let a = memo[&a];
                    self.sin(a)
                }
                Node::Cos(a) => {
                    let a = memo[&a];
                    self.cos(a)
                }
                Node::Sqrt(a) => {
                    let a = memo[&a];
                    self.sqrt(a)
                }
            };
            memo.insert(n, r);
        }
        es.iter().map(|e| memo[e]).collect()
    }

    /// Fold every parameter symbol to its default value.
    pub fn fold_params(&mut self, es: &[ExprId]) -> Vec<ExprId> {
        let map: HashMap<SymId, ExprId> = (0..self.symbols().len())
            .filter_map(|i| {
                let s = SymId(i as u32);
                self.symbol(s).default.map(|v| (s, v))
            })
            .collect::<Vec<_>>()
            .into_iter()
            .map(|(s, v)| (s, self.num(v)))
            .collect();
        self.subs_all(es, &map)
    }
}

#[cfg(test)]
mod tests {
    use super::super::expr::Arena;
    use std::collections::HashMap;

    #[test]
    fn product_and_chain_rules() {
        let mut a = Arena::new();
        let x = a.var("x");
        let sx = a.find_symbol("x").unwrap();
        let s = a.sin(x);
        let x2 = a.pow(x, 2);
        let e = a.mul(x2, s); // x² sin x
        let d = a.diff(e, sx);
        let two_x = a.scale(2.0, x);
        let t1 = a.mul(two_x, s);
        let c = a.cos(x);
        let t2 = a.mul(x2, c);
        assert_eq!(d, a.add(t1, t2));
    }

    #[test]
    fn substitution_recanonicalises() {
        let mut a = Arena::new();
        let x = a.var("x");
        let y = a.var("y");
        let sy = a.find_symbol("y").unwrap();
        let e = a.sub(x, y);
        let map = HashMap::from([(sy, x)]);
        let r = a.subs(e, &map);
        assert!(a.is_num(r, 0.0));
    }
}
