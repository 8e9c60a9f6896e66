//! Sizes of expressions: the operations of the shared DAG (what straight-line code after
//! common-subexpression elimination computes) against the operations of the same expressions
//! written out as trees (what they cost without sharing).

use super::expr::{Arena, ExprId, Node};

/// Counts of arithmetic operations.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OpCount {
    /// Additions and subtractions.
    pub add: f64,
    /// Multiplications (including by −1 and by constants).
    pub mul: f64,
    /// Divisions (negative powers).
    pub div: f64,
    /// Square roots.
    pub sqrt: f64,
    /// Sines and cosines.
    pub trig: f64,
}

impl OpCount {
    /// All operations.
    pub fn total(&self) -> f64 {
        self.add + self.mul + self.div + self.sqrt + self.trig
    }

    fn plus(&self, o: &OpCount) -> OpCount {
        OpCount {
            add: self.add + o.add,
            mul: self.mul + o.mul,
            div: self.div + o.div,
            sqrt: self.sqrt + o.sqrt,
            trig: self.trig + o.trig,
        }
    }
}

/// The operations one node performs itself.
fn own_ops(arena: &Arena, e: ExprId) -> OpCount {
    let mut c = OpCount::default();
    match arena.node(e) {
        Node::Num(_) | Node::Sym(_) => {}
        Node::Add(ts) => c.add = (ts.len() - 1) as f64,
        Node::Mul(fs) => c.mul = (fs.len() - 1) as f64,
        Node::Pow(_, k) => {
            let m = k.unsigned_abs();
            // Square-and-multiply: ⌊log₂ m⌋ squarings plus one multiply per extra set bit.
            c.mul = (31 - m.leading_zeros() + m.count_ones() - 1) as f64;
            if *k < 0 {
                c.div = 1.0;
            }
        }
        Node::Sin(_) | Node::Cos(_) => c.trig = 1.0,
        Node::Sqrt(_) => c.sqrt = 1.0,
    }
    c
}

/// Operations of the shared DAG below `roots`: every node counted once.
pub fn dag_ops(arena: &Arena, roots: &[ExprId]) -> OpCount {
    arena
        .topo_order(roots)
        .into_iter()
        .fold(OpCount::default(), |acc, e| acc.plus(&own_ops(arena, e)))
}

/// Operations of the given nodes themselves, each counted once (for a program that reads some
/// of its operands from elsewhere).
pub fn nodes_ops(arena: &Arena, nodes: &[ExprId]) -> OpCount {
    nodes
        .iter()
        .fold(OpCount::default(), |acc, &e| acc.plus(&own_ops(arena, e)))
}

/// Operations of `roots` written out as trees: every node counted as often as it is used.
pub fn tree_ops(arena: &Arena, roots: &[ExprId]) -> OpCount {
    let mut memo: Vec<Option<OpCount>> = vec![None; arena.len()];
    for e in arena.topo_order(roots) {
        let own = own_ops(arena, e);
        let total = arena
            .children(e)
            .iter()
            .fold(own, |acc, c| acc.plus(&memo[c.index()].unwrap_or_default()));
        memo[e.index()] = Some(total);
    }
    roots.iter().fold(OpCount::default(), |acc, r| {
        acc.plus(&memo[r.index()].unwrap_or_default())
    })
}

/// Number of distinct non-leaf nodes below `roots`.
pub fn dag_nodes(arena: &Arena, roots: &[ExprId]) -> usize {
    arena
        .topo_order(roots)
        .into_iter()
        .filter(|&e| !matches!(arena.node(e), Node::Num(_) | Node::Sym(_)))
        .count()
}
