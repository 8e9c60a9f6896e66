//! The expression DAG: a hash-consed arena of canonical nodes.
//!
//! Every expression is built through the constructors of [`Arena`], which put it in canonical
//! form before looking it up, so that equal canonical expressions share one [`ExprId`]:
//!
//! - sums are flat (no sum of up to [`FLATTEN_LIMIT`] terms inside a sum), their constant is
//!   folded into one term, like terms `c₁·t + c₂·t` are merged into `(c₁ + c₂)·t`, and terms
//!   with coefficient 0 vanish. A larger sum inside a sum is kept whole, as a shared partial sum,
//!   so that stage-by-stage algorithms stay linear in size; the price is that two large sums may
//!   be equal without being one node, which the normal form of [`super::trig`] decides;
//! - products are flat, their numbers are folded into one leading coefficient, equal bases are
//!   merged into one integer power, and a number times a sum of up to [`FLATTEN_LIMIT`] terms
//!   is distributed over the sum;
//! - powers have integer exponents, `x⁰ = 1`, `x¹ = x`, `(xᵃ)ᵇ = xᵃᵇ`, `(c·x·y)ᵉ = cᵉ·xᵉ·yᵉ`;
//! - `sin` and `cos` of a number are folded, and their argument is made "positive"
//!   (`sin(−x) = −sin x`, `cos(−x) = cos x`) so that `cos(γ − θ)` and `cos(θ − γ)` are one node;
//! - operands of sums and products are sorted by id, which is deterministic for a given order of
//!   construction.
//!
//! Stronger, trigonometric simplification (sin² + cos² = 1, angle sums) lives in
//! [`super::trig`]; it is a normal form computed on demand, not at construction.

use std::collections::{BTreeMap, HashMap};

/// Sums of at most this many terms are flattened into an enclosing sum; larger ones stay one
/// operand of it, as a shared partial sum. Recursive algorithms (composite inertias, velocities
/// along a chain) add a few terms to the previous stage's sum at every stage: flattening those
/// would copy every earlier term into every later sum and make the DAG quadratic in the depth.
pub const FLATTEN_LIMIT: usize = 8;

/// Handle of an expression in an [`Arena`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(pub(crate) u32);

impl ExprId {
    /// The index of the node in its arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Handle of a symbol in an [`Arena`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SymId(pub(crate) u32);

impl SymId {
    /// The index of the symbol in its arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What a symbol stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SymbolKind {
    /// A state variable: a joint coordinate, a joint velocity, θ.
    Variable,
    /// A model parameter with a default value (a mass, a length, an angle of a joint origin).
    Parameter,
}

/// A named symbol.
#[derive(Debug, Clone, PartialEq)]
pub struct Symbol {
    /// Its name, unique in the arena.
    pub name: String,
    /// Variable or parameter.
    pub kind: SymbolKind,
    /// The value a parameter takes unless told otherwise.
    pub default: Option<f64>,
}

/// A node of the DAG. Operands refer to earlier nodes of the same arena.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Node {
    /// A number, stored as its bits (`-0.0` as `0.0`, every NaN as one NaN).
    Num(u64),
    /// A symbol.
    Sym(SymId),
    /// A sum of two or more terms.
    Add(Box<[ExprId]>),
    /// A product of two or more factors; a numeric coefficient, if any, comes first.
    Mul(Box<[ExprId]>),
    /// An integer power; the exponent is neither 0 nor 1.
    Pow(ExprId, i32),
    /// Sine.
    Sin(ExprId),
    /// Cosine.
    Cos(ExprId),
    /// Principal square root.
    Sqrt(ExprId),
}

/// The arena of hash-consed expressions and their symbols.
#[derive(Debug, Clone)]
pub struct Arena {
    nodes: Vec<Node>,
    lookup: HashMap<Node, ExprId>,
    symbols: Vec<Symbol>,
    symbol_lookup: HashMap<String, SymId>,
    flatten_limit: usize,
}

impl Default for Arena {
    fn default() -> Self {
        Arena {
            nodes: Vec::new(),
            lookup: HashMap::new(),
            symbols: Vec::new(),
            symbol_lookup: HashMap::new(),
            flatten_limit: FLATTEN_LIMIT,
        }
    }
}

impl Arena {
    /// An empty arena.
    pub fn new() -> Self {
        Self::default()
    }

    /// The largest sum that is flattened into an enclosing sum, and distributed over when a
    /// number multiplies it ([`FLATTEN_LIMIT`] unless the arena was made with another,
    /// [`Arena::with_flatten_limit`]).
    pub fn flatten_limit(&self) -> usize {
        self.flatten_limit
    }

    /// An empty arena whose canonical form flattens sums of up to `limit` terms into an
    /// enclosing sum (and distributes a number over them). The setting is the arena's for its
    /// life: there is no setter. A limit of 1 keeps every sum one shared operand: a
    /// stage-by-stage algorithm then costs one addition per stage and vector entry, as written,
    /// instead of re-adding the earlier stages' terms (and a number times a sum stays one
    /// multiplication).
    pub fn with_flatten_limit(limit: usize) -> Arena {
        Arena {
            flatten_limit: limit,
            ..Arena::default()
        }
    }

    /// This arena's nodes and symbols, handed to a stage that builds with the flatten limit
    /// `limit` ([`Arena::with_flatten_limit`]): the arena is made over rather than changed in
    /// place, so that the setting under which nodes are built is the one of the arena value
    /// that builds them, visible where the arena changes hands. Nodes already built are kept
    /// as they are.
    pub fn rebuilt_with_flatten_limit(self, limit: usize) -> Arena {
        Arena {
            flatten_limit: limit,
            ..self
        }
    }

    /// Number of nodes created so far.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether no node was created yet.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind an id.
    pub fn node(&self, e: ExprId) -> &Node {
        &self.nodes[e.index()]
    }

    /// All symbols, indexed by [`SymId::index`].
    pub fn symbols(&self) -> &[Symbol] {
        &self.symbols
    }

    /// The symbol behind an id.
    pub fn symbol(&self, s: SymId) -> &Symbol {
        &self.symbols[s.index()]
    }

    /// Look a symbol up by name.
    pub fn find_symbol(&self, name: &str) -> Option<SymId> {
        self.symbol_lookup.get(name).copied()
    }

    /// Declare a symbol, or return the existing one of that name.
    pub fn declare(&mut self, name: &str, kind: SymbolKind, default: Option<f64>) -> SymId {
        if let Some(&s) = self.symbol_lookup.get(name) {
            return s;
        }
        let s = SymId(self.symbols.len() as u32);
        self.symbols.push(Symbol {
            name: name.to_string(),
            kind,
            default,
        });
        self.symbol_lookup.insert(name.to_string(), s);
        s
    }

    /// Change a parameter's default value.
    pub fn set_default(&mut self, s: SymId, value: f64) {
        self.symbols[s.index()].default = Some(value);
    }

    /// A variable symbol as an expression.
    pub fn var(&mut self, name: &str) -> ExprId {
        let s = self.declare(name, SymbolKind::Variable, None);
        self.sym(s)
    }

    /// A parameter symbol with its default value, as an expression.
    pub fn param(&mut self, name: &str, default: f64) -> ExprId {
        let s = self.declare(name, SymbolKind::Parameter, Some(default));
        self.sym(s)
    }

    /// The expression of a symbol.
    pub fn sym(&mut self, s: SymId) -> ExprId {
        self.intern(Node::Sym(s))
    }

    fn intern(&mut self, node: Node) -> ExprId {
        if let Some(&e) = self.lookup.get(&node) {
            return e;
        }
        let e = ExprId(self.nodes.len() as u32);
        self.nodes.push(node.clone());
        self.lookup.insert(node, e);
        e
    }

    // ---- numbers -------------------------------------------------------------------------

    /// A number. `-0.0` is stored as `0.0` and every NaN as one NaN, so that numbers that
    /// compare equal (or are both NaN, e.g. from ∞ − ∞ in folding) share a node; evaluation
    /// reports non-finite results as errors.
    pub fn num(&mut self, x: f64) -> ExprId {
        let x = if x == 0.0 {
            0.0
        } else if x.is_nan() {
            f64::NAN
        } else {
            x
        };
        self.intern(Node::Num(x.to_bits()))
    }

    /// The number 0.
    pub fn zero(&mut self) -> ExprId {
        self.num(0.0)
    }

    /// The number 1.
    pub fn one(&mut self) -> ExprId {
        self.num(1.0)
    }

    /// The value of a numeric node.
    pub fn as_num(&self, e: ExprId) -> Option<f64> {
        match self.node(e) {
            Node::Num(b) => Some(f64::from_bits(*b)),
            _ => None,
        }
    }

    /// Whether `e` is the number `x`.
    pub fn is_num(&self, e: ExprId, x: f64) -> bool {
        self.as_num(e) == Some(x)
    }

    // ---- sums ----------------------------------------------------------------------------

    /// `a + b`.
    pub fn add(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.sum(&[a, b])
    }

    /// `a − b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.sum(&[a, nb])
    }

    /// `−a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        self.scale(-1.0, a)
    }

    /// `c · a` for a number `c`.
    pub fn scale(&mut self, c: f64, a: ExprId) -> ExprId {
        let c = self.num(c);
        self.product(&[c, a])
    }

    /// Split a term into its numeric coefficient and the rest (`1` for a number).
    pub fn split_coeff(&mut self, t: ExprId) -> (f64, ExprId) {
        match self.node(t).clone() {
            Node::Num(b) => {
                let one = self.one();
                (f64::from_bits(b), one)
            }
            Node::Mul(fs) => match self.as_num(fs[0]) {
                Some(c) => {
                    let rest = if fs.len() == 2 {
                        fs[1]
                    } else {
                        self.intern(Node::Mul(fs[1..].into()))
                    };
                    (c, rest)
                }
                None => (1.0, t),
            },
            _ => (1.0, t),
        }
    }

    /// The canonical sum of `terms`.
    pub fn sum(&mut self, terms: &[ExprId]) -> ExprId {
        let mut flat = Vec::with_capacity(terms.len());
        for &t in terms {
            match self.node(t) {
                Node::Add(ts) if ts.len() <= self.flatten_limit => flat.extend_from_slice(ts),
                _ => flat.push(t),
            }
        }
        // Merge like terms; the key `one` collects the constant.
        let one = self.one();
        let mut merged: BTreeMap<ExprId, f64> = BTreeMap::new();
        for t in flat {
            let (c, rest) = self.split_coeff(t);
            *merged.entry(rest).or_insert(0.0) += c;
        }
        let mut out: Vec<ExprId> = Vec::with_capacity(merged.len());
        let mut constant = 0.0;
        for (rest, c) in merged {
            if c == 0.0 {
                continue;
            }
            if rest == one {
                constant = c;
                continue;
            }
            let term = if c == 1.0 {
                rest
            } else {
                let cn = self.num(c);
                self.mul_coeff_rest(cn, rest)
            };
            out.push(term);
        }
        out.sort();
        if constant != 0.0 {
            let cn = self.num(constant);
            out.insert(0, cn);
        }
        match out.len() {
            0 => self.zero(),
            1 => out[0],
            _ => self.intern(Node::Add(out.into())),
        }
    }

    /// `c · rest` where `c` is a number ≠ 0, 1 and `rest` carries no coefficient of its own.
    fn mul_coeff_rest(&mut self, c: ExprId, rest: ExprId) -> ExprId {
        match self.node(rest).clone() {
            Node::Mul(fs) => {
                let mut v = Vec::with_capacity(fs.len() + 1);
                v.push(c);
                v.extend_from_slice(&fs);
                self.intern(Node::Mul(v.into()))
            }
            Node::Add(_) => self.product(&[c, rest]),
            _ => self.intern(Node::Mul(vec![c, rest].into())),
        }
    }

    // ---- products ------------------------------------------------------------------------

    /// `a · b`.
    pub fn mul(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.product(&[a, b])
    }

    /// `a / b`.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let inv = self.pow(b, -1);
        self.product(&[a, inv])
    }

    /// The canonical product of `factors`.
    pub fn product(&mut self, factors: &[ExprId]) -> ExprId {
        let mut coeff = 1.0;
        let mut powers: BTreeMap<ExprId, i64> = BTreeMap::new();
        let mut stack: Vec<ExprId> = factors.to_vec();
        while let Some(f) = stack.pop() {
            match self.node(f).clone() {
                Node::Num(b) => coeff *= f64::from_bits(b),
                Node::Mul(fs) => stack.extend_from_slice(&fs),
                Node::Pow(base, e) => *powers.entry(base).or_insert(0) += e as i64,
                _ => *powers.entry(f).or_insert(0) += 1,
            }
        }
        if coeff == 0.0 || powers.is_empty() {
            return self.num(coeff);
        }
        let mut out: Vec<ExprId> = Vec::with_capacity(powers.len() + 1);
        for (base, e) in powers {
            if e == 0 {
                continue;
            }
            let p = if e == 1 {
                base
            } else {
                self.intern(Node::Pow(base, e as i32))
            };
            out.push(p);
        }
        out.sort();
        if out.is_empty() {
            return self.num(coeff);
        }
        // A number times a single sum distributes over the sum, so that like terms can meet.
        if out.len() == 1
            && coeff != 1.0
            && let Node::Add(ts) = self.node(out[0]).clone()
            && ts.len() <= self.flatten_limit
        {
            let scaled: Vec<ExprId> = ts.iter().map(|&t| self.scale(coeff, t)).collect();
            return self.sum(&scaled);
        }
        if coeff != 1.0 {
            let c = self.num(coeff);
            out.insert(0, c);
        }
        if out.len() == 1 {
            out[0]
        } else {
            self.intern(Node::Mul(out.into()))
        }
    }

    /// `base^e` for an integer exponent.
    pub fn pow(&mut self, base: ExprId, e: i32) -> ExprId {
        if e == 0 {
            return self.one();
        }
        if e == 1 {
            return base;
        }
        match self.node(base).clone() {
            Node::Num(b) => {
                let v = f64::from_bits(b).powi(e);
                if v.is_finite() {
                    self.num(v)
                } else {
                    // 0⁻¹ and overflow stay symbolic; evaluation reports them.
                    self.intern(Node::Pow(base, e))
                }
            }
            Node::Pow(b, e2) => match e2.checked_mul(e) {
                Some(e3) => self.pow(b, e3),
                None => self.intern(Node::Pow(base, e)),
            },
            Node::Mul(fs) => {
                let ps: Vec<ExprId> = fs.iter().map(|&f| self.pow(f, e)).collect();
                self.product(&ps)
            }
            _ => self.intern(Node::Pow(base, e)),
        }
    }

    // ---- functions -----------------------------------------------------------------------

    /// The factors of a term without its numeric coefficient (the term itself if not a product).
    fn term_key(&self, t: ExprId) -> Vec<ExprId> {
        match self.node(t) {
            Node::Mul(fs) if self.as_num(fs[0]).is_some() => fs[1..].to_vec(),
            Node::Mul(fs) => fs.to_vec(),
            _ => vec![t],
        }
    }

    /// Whether an expression is "negative" in a way that `e` and `−e` never both are: a negative
    /// number, a product with a negative coefficient, or a sum whose term with the smallest key
    /// (its factors without coefficient, which negation keeps) is such a product.
    fn leads_negative(&self, e: ExprId) -> bool {
        match self.node(e) {
            Node::Num(b) => f64::from_bits(*b) < 0.0,
            Node::Mul(fs) => self.as_num(fs[0]).is_some_and(|c| c < 0.0),
            Node::Add(ts) => ts
                .iter()
                .filter(|&&t| self.as_num(t).is_none())
                .min_by(|&&x, &&y| self.term_key(x).cmp(&self.term_key(y)))
                .is_some_and(|&t| self.leads_negative(t)),
            _ => false,
        }
    }

    /// `sin a`, with `sin(−x) = −sin x`.
    pub fn sin(&mut self, a: ExprId) -> ExprId {
        if let Some(x) = self.as_num(a) {
            return self.num(x.sin());
        }
        if self.leads_negative(a) {
            let na = self.neg(a);
            let s = self.intern(Node::Sin(na));
            return self.neg(s);
        }
        self.intern(Node::Sin(a))
    }

    /// `cos a`, with `cos(−x) = cos x`.
    pub fn cos(&mut self, a: ExprId) -> ExprId {
        if let Some(x) = self.as_num(a) {
            return self.num(x.cos());
        }
        if self.leads_negative(a) {
            let na = self.neg(a);
            return self.intern(Node::Cos(na));
        }
        self.intern(Node::Cos(a))
    }

    /// `√a`; folded for non-negative numbers.
    pub fn sqrt(&mut self, a: ExprId) -> ExprId {
        if let Some(x) = self.as_num(a).filter(|&x| x >= 0.0) {
            return self.num(x.sqrt());
        }
        self.intern(Node::Sqrt(a))
    }

    /// The operands of a node, in order.
    pub fn children(&self, e: ExprId) -> Vec<ExprId> {
        match self.node(e) {
            Node::Num(_) | Node::Sym(_) => Vec::new(),
            Node::Add(ts) | Node::Mul(ts) => ts.to_vec(),
            Node::Pow(b, _) | Node::Sin(b) | Node::Cos(b) | Node::Sqrt(b) => vec![*b],
        }
    }

    /// Nodes reachable from `roots`, each once, children before parents.
    pub fn topo_order(&self, roots: &[ExprId]) -> Vec<ExprId> {
        self.topo_order_until(roots, |_| false)
    }

    /// As [`Arena::topo_order`], but the nodes `stop` accepts are left out, and so is what is
    /// reachable only through them.
    pub fn topo_order_until(&self, roots: &[ExprId], stop: impl Fn(ExprId) -> bool) -> Vec<ExprId> {
        let mut seen = vec![false; self.nodes.len()];
        let mut order = Vec::new();
        let mut stack: Vec<(ExprId, bool)> = roots.iter().rev().map(|&r| (r, false)).collect();
        while let Some((e, expanded)) = stack.pop() {
            if expanded {
                order.push(e);
                continue;
            }
            if seen[e.index()] || stop(e) {
                continue;
            }
            seen[e.index()] = true;
            stack.push((e, true));
            for c in self.children(e).into_iter().rev() {
                if !seen[c.index()] {
                    stack.push((c, false));
                }
            }
        }
        order
    }

    /// Symbols an expression depends on, in id order.
    pub fn free_symbols(&self, roots: &[ExprId]) -> Vec<SymId> {
        let mut out: Vec<SymId> = self
            .topo_order(roots)
            .into_iter()
            .filter_map(|e| match self.node(e) {
                Node::Sym(s) => Some(*s),
                _ => None,
            })
            .collect();
        out.sort();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn like_terms_merge_and_cancel() {
        let mut a = Arena::new();
        let x = a.var("x");
        let y = a.var("y");
        let two_x = a.scale(2.0, x);
        let s = a.sum(&[x, y, two_x]);
        let three_x = a.scale(3.0, x);
        assert_eq!(s, a.add(three_x, y));
        let d = a.sub(s, s);
        assert!(a.is_num(d, 0.0));
    }

    #[test]
    fn sums_and_products_are_order_independent() {
        let mut a = Arena::new();
        let x = a.var("x");
        let y = a.var("y");
        let z = a.var("z");
        let s1 = a.sum(&[x, y, z]);
        let yz = a.add(z, y);
        let s2 = a.add(yz, x);
        assert_eq!(s1, s2);
        let p1 = a.product(&[x, y, z]);
        let xz = a.mul(z, x);
        let p2 = a.mul(y, xz);
        assert_eq!(p1, p2);
    }

    #[test]
    fn powers_merge() {
        let mut a = Arena::new();
        let x = a.var("x");
        let xx = a.mul(x, x);
        assert_eq!(xx, a.pow(x, 2));
        let inv = a.pow(x, -1);
        let one = a.mul(x, inv);
        assert!(a.is_num(one, 1.0));
    }

    #[test]
    fn number_distributes_over_sum() {
        let mut a = Arena::new();
        let x = a.var("x");
        let y = a.var("y");
        let s = a.add(x, y);
        let minus = a.neg(s);
        let r = a.add(minus, x);
        assert_eq!(r, a.neg(y));
    }

    #[test]
    fn trig_parity() {
        let mut a = Arena::new();
        let t = a.var("t");
        let g = a.var("g");
        let d1 = a.sub(g, t);
        let d2 = a.sub(t, g);
        assert_eq!(a.cos(d1), a.cos(d2));
        let s1 = a.sin(d1);
        let s2 = a.sin(d2);
        let z = a.add(s1, s2);
        assert!(a.is_num(z, 0.0));
    }
}
