//! Lowering: expressions of the [`sym`](crate::sym) DAG to straight-line Rust programs.
//!
//! Takes the output expressions of one emitted function, with the tokens its inputs (q, q̇, θ)
//! and its parameters (`p.name`) are read from, and yields a [`Lowered`] program: `let`
//! statements, children before parents, one for every node that is not a leaf, then one
//! expression per output. Every shared subexpression is computed once (the DAG's sharing is the
//! common-subexpression elimination); the program follows the order the derivation built its
//! nodes (ids grow with construction), which keeps fewer values live; sines and cosines of
//! compound angles are expanded into those of their atoms, and a sine and a cosine of the same
//! angle come from one `sin_cos` call. [`hoisted_nodes`] finds the subexpressions a program can
//! take as precomputed values, [`lower_separated`] the program of expressions of θ separated
//! into θ-free coefficients and monomials ([`Separated`]), [`Lowered`] carries the program's operation counts (as trees and
//! as emitted) and [`ops_line`] prints them as a row of the emitted header's table.
//!
//! Emission ([`crate::emit`]) prints the programs into items; the errors are its
//! [`EmitError`]s (a non-finite constant, a symbol with no input).

use std::collections::HashMap;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::emit::{EmitError, comment_text};
use crate::sym::poly::{Poly, separate};
use crate::sym::{
    Arena, ExprId, Node, OpCount, SymId, dag_ops, expand_compound_angles, nodes_ops, tree_ops,
};

/// A number as a literal token, `x` or `(-x)` with an `f64` suffix; a NaN or an infinity is
/// refused ([`EmitError::NonFinite`], naming `function`).
pub(crate) fn float(function: &str, x: f64) -> Result<TokenStream, EmitError> {
    if !x.is_finite() {
        return Err(EmitError::NonFinite {
            function: function.to_string(),
            value: x,
        });
    }
    let lit = Literal::f64_suffixed(x.abs());
    Ok(if x < 0.0 {
        quote!((-#lit))
    } else {
        quote!(#lit)
    })
}

/// Straight-line code for `outputs`: `let` statements, then one expression per output.
pub(crate) struct Lowered {
    /// The `let` statements, children before parents.
    pub(crate) stmts: Vec<TokenStream>,
    /// One expression (a temporary, an input or a literal) per output.
    pub(crate) outputs: Vec<TokenStream>,
    /// Operations as emitted: each node once (after common-subexpression elimination).
    pub(crate) ops: OpCount,
    /// Operations written out as trees (no sharing).
    pub(crate) tree: OpCount,
    /// Calls of `sin`, `cos` and `sin_cos`.
    pub(crate) calls: usize,
    /// Whether the program reads a parameter (`p.name`), so that its function needs
    /// `let p = &self.params;`.
    pub(crate) uses_params: bool,
}

/// The straight-line program of `outputs` (see the module doc), its temporaries named `prefix`
/// followed by a number; inputs read from the tokens of `inputs`, parameters as `p.name` by
/// `params`, and a symbol in neither is refused ([`EmitError::UnboundSymbol`]).
///
/// Sines and cosines of compound angles are first expanded into those of their atoms
/// ([`expand_compound_angles`], in `arena`, which gains the nodes), and a sine and a cosine of
/// the same angle come from one `sin_cos` call.
///
/// Nodes of `cached` are read from the tokens given there (values computed elsewhere, see
/// [`hoisted_nodes`]), and what is reachable only through them is not emitted.
#[allow(clippy::too_many_arguments)]
pub(crate) fn lower(
    arena: &mut Arena,
    function: &str,
    prefix: &str,
    outputs: &[ExprId],
    inputs: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
    cached: &HashMap<ExprId, TokenStream>,
) -> Result<Lowered, EmitError> {
    let outputs = expand_compound_angles(arena, outputs);
    let outputs = &outputs[..];
    let arena: &Arena = arena;
    // Children before parents, in the order the derivation built the nodes (ids grow with
    // construction): the program follows the algorithm's stages, which keeps fewer values live.
    let mut order = arena.topo_order_until(outputs, |e| cached.contains_key(&e));
    order.sort_unstable();
    // The sine and the cosine nodes of each angle.
    let mut pairs: HashMap<ExprId, (Option<ExprId>, Option<ExprId>)> = HashMap::new();
    for &e in &order {
        match arena.node(e) {
            Node::Sin(x) => pairs.entry(*x).or_default().0 = Some(e),
            Node::Cos(x) => pairs.entry(*x).or_default().1 = Some(e),
            _ => {}
        }
    }
    let mut tok: HashMap<ExprId, TokenStream> = cached.clone();
    let mut stmts = Vec::new();
    let mut uses_params = false;
    let mut temp = 0usize;
    let mut calls = 0usize;
    for &e in &order {
        if tok.contains_key(&e) {
            continue;
        }
        if let Node::Sin(x) | Node::Cos(x) = arena.node(e) {
            if let Some(&(Some(sn), Some(cn))) = pairs.get(x) {
                let arg = tok[x].clone();
                let (ns, nc) = (
                    format_ident!("{}{}", prefix, temp),
                    format_ident!("{}{}", prefix, temp + 1),
                );
                temp += 2;
                calls += 1;
                stmts.push(
                    quote!(let (#ns, #nc): (f64, f64) = ::pdac_runtime::math::sin_cos(#arg);),
                );
                tok.insert(sn, quote!(#ns));
                tok.insert(cn, quote!(#nc));
                continue;
            }
            calls += 1;
        }
        let get = |x: &ExprId, tok: &HashMap<ExprId, TokenStream>| tok[x].clone();
        let value = match arena.node(e) {
            Node::Num(b) => {
                tok.insert(e, float(function, f64::from_bits(*b))?);
                continue;
            }
            Node::Sym(s) => {
                let t = if let Some(t) = inputs.get(s) {
                    t.clone()
                } else if let Some(id) = params.get(s) {
                    uses_params = true;
                    quote!(p.#id)
                } else {
                    return Err(EmitError::UnboundSymbol {
                        function: function.to_string(),
                        symbol: arena.symbol(*s).name.clone(),
                    });
                };
                tok.insert(e, t);
                continue;
            }
            Node::Add(ts) => {
                let parts: Vec<TokenStream> = ts.iter().map(|t| get(t, &tok)).collect();
                quote!(#(#parts)+*)
            }
            Node::Mul(fs) => {
                if arena.is_num(fs[0], -1.0) {
                    let parts: Vec<TokenStream> = fs[1..].iter().map(|t| get(t, &tok)).collect();
                    let prod = join_mul(&parts);
                    quote!(-(#prod))
                } else {
                    let parts: Vec<TokenStream> = fs.iter().map(|t| get(t, &tok)).collect();
                    join_mul(&parts)
                }
            }
            Node::Pow(b, k) => {
                let base = get(b, &tok);
                let reps: Vec<TokenStream> = (0..k.unsigned_abs()).map(|_| base.clone()).collect();
                let prod = join_mul(&reps);
                if *k < 0 {
                    quote!(1.0f64 / (#prod))
                } else {
                    prod
                }
            }
            Node::Sin(a) => {
                let a = get(a, &tok);
                quote!(::pdac_runtime::math::sin(#a))
            }
            Node::Cos(a) => {
                let a = get(a, &tok);
                quote!(::pdac_runtime::math::cos(#a))
            }
            Node::Sqrt(a) => {
                let a = get(a, &tok);
                quote!(::pdac_runtime::math::sqrt(#a))
            }
        };
        let name = format_ident!("{}{}", prefix, temp);
        temp += 1;
        stmts.push(quote!(let #name: f64 = #value;));
        tok.insert(e, quote!(#name));
    }
    Ok(Lowered {
        stmts,
        outputs: outputs.iter().map(|o| tok[o].clone()).collect(),
        ops: if cached.is_empty() {
            dag_ops(arena, outputs)
        } else {
            nodes_ops(arena, &order)
        },
        tree: tree_ops(arena, outputs),
        calls,
        uses_params,
    })
}

/// [`lower`] with the usual temporary prefix `t`.
pub(crate) fn lower_t(
    arena: &mut Arena,
    function: &str,
    outputs: &[ExprId],
    inputs: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
) -> Result<Lowered, EmitError> {
    lower(
        arena,
        function,
        "t",
        outputs,
        inputs,
        params,
        &HashMap::new(),
    )
}

/// The nodes of `outputs` that depend on none of `inputs` (only on parameters and numbers)
/// but are operands of nodes that do, or are outputs themselves: what a program of the inputs
/// can take as precomputed values. In children-before-parents order; leaves are left out.
pub(crate) fn hoisted_nodes(
    arena: &Arena,
    outputs: &[ExprId],
    inputs: &HashMap<SymId, TokenStream>,
) -> Vec<ExprId> {
    let order = arena.topo_order(outputs);
    let mut depends = vec![false; arena.len()];
    let mut hoist = vec![false; arena.len()];
    let is_leaf = |e: ExprId| matches!(arena.node(e), Node::Num(_) | Node::Sym(_));
    for &e in &order {
        let children = arena.children(e);
        depends[e.index()] = match arena.node(e) {
            Node::Sym(s) => inputs.contains_key(s),
            _ => children.iter().any(|c| depends[c.index()]),
        };
        if depends[e.index()] {
            for c in children {
                if !depends[c.index()] && !is_leaf(c) {
                    hoist[c.index()] = true;
                }
            }
        }
    }
    for &o in outputs {
        if !depends[o.index()] && !is_leaf(o) {
            hoist[o.index()] = true;
        }
    }
    order.into_iter().filter(|e| hoist[e.index()]).collect()
}

/// `a * b * c` (quote's `#(…)*` cannot take `*` as its separator).
fn join_mul(parts: &[TokenStream]) -> TokenStream {
    let mut it = parts.iter();
    let mut out = it.next().cloned().unwrap_or_else(|| quote!(1.0f64));
    for p in it {
        out = quote!(#out * #p);
    }
    out
}

/// The emitted header's table row for the program `l` of the function `name`: its operations
/// as trees, as emitted, and as emitted by kind, with the number of sine/cosine calls.
pub(crate) fn ops_line(name: &str, l: &Lowered) -> String {
    let name = &comment_text(name);
    format!(
        "//! | `{name}` | {} | {} | {} add, {} mul, {} div, {} sqrt, {} sin/cos in {} calls |\n",
        l.tree.total(),
        l.ops.total(),
        l.ops.add,
        l.ops.mul,
        l.ops.div,
        l.ops.sqrt,
        l.ops.trig,
        l.calls
    )
}

/// Expressions of θ separated for a precomputed program: each root as Σ cⱼ · mⱼ(θ), the cⱼ free
/// of θ and the monomials mⱼ products of θ, sin θ, cos θ, … ([`separate`]), and the coefficients
/// that are not plain numbers, in order of first use, to be computed once.
pub(crate) struct Separated {
    /// Each root's terms: monomial (its atoms, repeated by power) → coefficient.
    polys: Vec<Poly>,
    /// The coefficients that are not plain numbers, in order of first use.
    pub(crate) coeffs: Vec<ExprId>,
    /// Each such coefficient's index in `coeffs`.
    slot: HashMap<ExprId, usize>,
}

impl Separated {
    /// `roots` (with their compound angles already expanded) as polynomials in the atoms of
    /// `theta`; the coefficients' nodes are added to `a`.
    pub(crate) fn new(a: &mut Arena, roots: &[ExprId], theta: SymId) -> Separated {
        let polys = separate(a, roots, theta);
        let mut coeffs: Vec<ExprId> = Vec::new();
        let mut slot: HashMap<ExprId, usize> = HashMap::new();
        for p in &polys {
            for c in p.values() {
                if a.as_num(*c).is_none() && !slot.contains_key(c) {
                    slot.insert(*c, coeffs.len());
                    coeffs.push(*c);
                }
            }
        }
        Separated {
            polys,
            coeffs,
            slot,
        }
    }
}

/// The program of the separated roots `which` of `sep`: the atoms (θ, sin θ, cos θ, …) lowered
/// as by [`lower`], then each monomial once (monomials share their prefixes: [a, a, b] is
/// [a, a] times b, in temporaries `u0`, `u1`, …), then one output a root,
/// Σ cⱼ · mⱼ(θ), the stored coefficients read from `stored` (by their index in
/// [`Separated::coeffs`]) and the others written as numbers. The operation counts are as
/// emitted; there is no tree count.
pub(crate) fn lower_separated(
    a: &mut Arena,
    function: &str,
    sep: &Separated,
    which: &[usize],
    stored: &[TokenStream],
    inputs: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
) -> Result<Lowered, EmitError> {
    let polys = &sep.polys;
    let mut atoms: Vec<ExprId> = Vec::new();
    for &w in which {
        for mono in polys[w].keys() {
            for x in mono {
                if !atoms.contains(x) {
                    atoms.push(*x);
                }
            }
        }
    }
    let la = lower(a, function, "t", &atoms, inputs, params, &HashMap::new())?;
    let atom_tok: HashMap<ExprId, TokenStream> = atoms
        .iter()
        .copied()
        .zip(la.outputs.iter().cloned())
        .collect();
    let mut stmts = la.stmts.clone();
    let mut mono_tok: HashMap<Vec<ExprId>, TokenStream> = HashMap::new();
    let mut count = OpCount::default();
    count.add += la.ops.add;
    count.mul += la.ops.mul;
    count.trig += la.ops.trig;
    count.sqrt += la.ops.sqrt;
    count.div += la.ops.div;
    let mut values = Vec::new();
    for &w in which {
        let mut terms = Vec::new();
        for (mono, c) in &polys[w] {
            // Monomials share their prefixes: [a, a, b] is [a, a] times b.
            for len in 2..=mono.len() {
                let key = mono[..len].to_vec();
                if !mono_tok.contains_key(&key) {
                    let prev = if len == 2 {
                        atom_tok[&mono[0]].clone()
                    } else {
                        mono_tok[&mono[..len - 1]].clone()
                    };
                    let last = &atom_tok[&mono[len - 1]];
                    let name = format_ident!("u{}", mono_tok.len());
                    stmts.push(quote!(let #name: f64 = #prev * #last;));
                    count.mul += 1.0;
                    mono_tok.insert(key, quote!(#name));
                }
            }
            let ctok = match a.as_num(*c) {
                Some(x) => float(function, x)?,
                None => stored[sep.slot[c]].clone(),
            };
            terms.push(match mono.len() {
                0 => ctok,
                1 => {
                    count.mul += 1.0;
                    let t = &atom_tok[&mono[0]];
                    quote!(#ctok * #t)
                }
                _ => {
                    count.mul += 1.0;
                    let t = &mono_tok[mono];
                    quote!(#ctok * #t)
                }
            });
        }
        count.add += terms.len().saturating_sub(1) as f64;
        values.push(if terms.is_empty() {
            quote!(0.0f64)
        } else {
            quote!((#(#terms)+*))
        });
    }
    Ok(Lowered {
        stmts,
        outputs: values,
        ops: count,
        tree: OpCount::default(),
        calls: la.calls,
        uses_params: la.uses_params,
    })
}

/// [`ops_line`] for a program with no tree count (written `—`), its name through
/// [`comment_text`] as every name in a comment of emitted code.
pub(crate) fn ops_line_without_trees(name: &str, l: &Lowered) -> String {
    let name = &comment_text(name);
    format!(
        "//! | `{name}` | — | {} | {} add, {} mul, {} div, {} sqrt, {} sin/cos in {} calls |\n",
        l.ops.total(),
        l.ops.add,
        l.ops.mul,
        l.ops.div,
        l.ops.sqrt,
        l.ops.trig,
        l.calls
    )
}
