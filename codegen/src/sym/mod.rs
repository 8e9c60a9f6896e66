//! The computer-algebra core of pdac: a hash-consed expression DAG that is canonical at
//! construction ([`expr`]), its numeric evaluation as a straight-line tape ([`eval`]),
//! differentiation and substitution ([`diff`]), symbols of one arena as another's ([`map`]), the trigonometric normal form that proves
//! identities such as sin² + cos² = 1 ([`trig`]), sizes with and without sharing ([`stats`]),
//! and readable printing ([`display`]).

pub mod angles;
pub mod diff;
pub mod display;
pub mod eval;
pub mod expr;
pub mod map;
pub mod poly;
pub mod stats;
pub mod trig;

pub use angles::expand_compound_angles;
pub use eval::{EvalError, Tape, default_values};
pub use expr::{Arena, ExprId, Node, SymId, Symbol, SymbolKind};
pub use map::SymbolMap;
pub use stats::{OpCount, dag_nodes, dag_ops, nodes_ops, tree_ops};
pub use trig::{TrigError, TrigOptions};
