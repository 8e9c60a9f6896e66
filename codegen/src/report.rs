//! The derived equations of a compiled robot as readable text, for review: `pdac derive
//! --robot` prints it and the snapshot tests hold it.
//!
//! Reduced quantities are shown in the trigonometric normal form (see [`crate::sym::trig`]), so
//! that, for the paper's sagittal model, M(θ), G(θ) and D(θ) read as Eqs. (24)-(29).

use std::collections::BTreeMap;
use std::fmt::Write;

use crate::compile::Compiled;
use crate::integrate::Antiderivative;
use crate::sym::{Arena, ExprId, Node, OpCount, SymId, TrigOptions, dag_ops};

/// The longest line a report breaks a sum into (characters).
const WIDTH: usize = 96;

/// `text` broken before its top-level `+` and `-` (outside parentheses) into lines of at most
/// [`WIDTH`] characters where it can, continued after `indent`.
fn wrap(text: &str, indent: &str) -> String {
    let mut pieces = Vec::new();
    let (mut depth, mut start) = (0i32, 0usize);
    let bytes = text.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'(' => depth += 1,
            b')' => depth -= 1,
            b'+' | b'-'
                if depth == 0
                    && i > 0
                    && bytes[i - 1] == b' '
                    && bytes.get(i + 1) == Some(&b' ') =>
            {
                pieces.push(&text[start..i - 1]);
                start = i;
            }
            _ => {}
        }
    }
    pieces.push(&text[start..]);
    let mut out = String::new();
    let mut line = 0usize;
    for (k, piece) in pieces.iter().enumerate() {
        if k > 0 && line + 1 + piece.len() > WIDTH {
            out.push('\n');
            out.push_str(indent);
            line = indent.len();
        } else if k > 0 {
            out.push(' ');
            line += 1;
        }
        out.push_str(piece);
        line += piece.len();
    }
    out
}

fn show(arena: &mut Arena, e: ExprId) -> String {
    match arena.simplify_trig(e, &TrigOptions::default()) {
        Ok(s) => arena.to_text(s),
        Err(_) => format!("<{} operations after CSE>", dag_ops(arena, &[e]).total()),
    }
}

/// A θ-dependent expression in normal form, its terms grouped by their θ-dependent factor:
/// `(c₁ + c₂ + …)*cos(2*theta - gamma) + (…)*theta + …`, the way the paper writes Eq. (29)
/// with its constants E₁…E₄.
fn show_grouped(arena: &mut Arena, e: ExprId, theta: SymId) -> String {
    let Ok(s) = arena.simplify_trig(e, &TrigOptions::default()) else {
        return format!("<{} operations after CSE>", dag_ops(arena, &[e]).total());
    };
    let terms = match arena.node(s) {
        Node::Add(ts) => ts.to_vec(),
        _ => vec![s],
    };
    let mut groups: BTreeMap<String, (ExprId, Vec<ExprId>)> = BTreeMap::new();
    for t in terms {
        let factors = match arena.node(t) {
            Node::Mul(fs) => fs.to_vec(),
            _ => vec![t],
        };
        let (dep, free): (Vec<ExprId>, Vec<ExprId>) = factors
            .into_iter()
            .partition(|&f| arena.free_symbols(&[f]).contains(&theta));
        let dep = arena.product(&dep);
        let free = arena.product(&free);
        groups
            .entry(arena.to_text(dep))
            .or_insert((dep, Vec::new()))
            .1
            .push(free);
    }
    let mut parts = Vec::new();
    for (text, (_, frees)) in groups {
        let coeff = arena.sum(&frees);
        let c = wrap(&arena.to_text(coeff), "          ");
        parts.push(if text == "1" {
            c
        } else {
            format!("({c})*{text}")
        });
    }
    parts.join("\n      + ")
}

fn ops(c: &OpCount) -> String {
    format!(
        "{} ({} add, {} mul, {} div, {} sqrt, {} sin/cos)",
        c.total(),
        c.add,
        c.mul,
        c.div,
        c.sqrt,
        c.trig
    )
}

/// The report of a compiled robot.
pub fn report(c: &Compiled) -> String {
    // A working copy: the report simplifies the expressions it prints.
    let mut a = c.arena().clone();
    let d = &c.dynamics;
    let mut s = String::new();
    let _ = writeln!(s, "robot {}", c.spec.name);
    let _ = writeln!(s, "joints (q order): {}", d.joint_names.join(", "));
    let _ = writeln!(s, "passive joint: {}", d.joint_names[c.passive]);
    let _ = writeln!(s, "parameters:");
    for sym in a.symbols() {
        if let Some(v) = sym.default {
            let _ = writeln!(s, "  {} = {v}", sym.name);
        }
    }
    let _ = writeln!(s, "\nfull model (operations after CSE):");
    let m: Vec<ExprId> = d.mass_matrix.iter().flatten().copied().collect();
    let _ = writeln!(s, "  M(q): {}", ops(&dag_ops(&a, &m)));
    let _ = writeln!(s, "  G(q): {}", ops(&dag_ops(&a, &d.gravity)));
    let _ = writeln!(s, "  C(q, qd) qd: {}", ops(&dag_ops(&a, &d.coriolis)));
    let _ = writeln!(s, "  M, G, C together: {}", ops(&dag_ops(&a, &d.outputs())));
    let _ = writeln!(
        s,
        "\nfull model, entry by entry (M symmetric: its upper triangle; q_j, qd_j the joints):"
    );
    let names = &d.joint_names;
    for (i, row) in d.mass_matrix.iter().enumerate() {
        for (j, &e) in row.iter().enumerate().skip(i) {
            let text = wrap(&show(&mut a, e), "      ");
            let _ = writeln!(s, "  M[{}, {}] = {text}", names[i], names[j]);
        }
    }
    for (i, &e) in d.gravity.iter().enumerate() {
        let text = wrap(&show(&mut a, e), "      ");
        let _ = writeln!(s, "  G[{}] = {text}", names[i]);
    }
    for (i, &e) in d.coriolis.iter().enumerate() {
        let text = wrap(&show(&mut a, e), "      ");
        let _ = writeln!(s, "  (C qd)[{}] = {text}", names[i]);
    }
    let theta = a.symbol(c.theta).name.clone();
    for ph in &c.phases {
        let r = &ph.reduced;
        let _ = writeln!(
            s,
            "\nphase {} on {theta} in [{}, {}]:",
            ph.name, r.range.0, r.range.1
        );
        let _ = writeln!(s, "  interlock (Eq. 2):");
        for (j, &q) in d.joint_names.iter().zip(&r.q) {
            let _ = writeln!(s, "    {j} = {}", show(&mut a, q));
        }
        let _ = writeln!(
            s,
            "  M({theta}) = M1(f({theta})) f'({theta}) (Eq. 7)\n      = {}",
            show_grouped(&mut a, r.m, c.theta)
        );
        let _ = writeln!(
            s,
            "  G({theta}) = G1(f({theta})) (Eq. 8)\n      = {}",
            show_grouped(&mut a, r.g, c.theta)
        );
        match &r.d {
            Antiderivative::Exact(e) => {
                let _ = writeln!(
                    s,
                    "  D({theta}) = integral of M G (Eqs. 9-11), grouped by the factors in {theta}:\n        {}",
                    show_grouped(&mut a, *e, c.theta)
                );
            }
            Antiderivative::Chebyshev(ch) => {
                let _ = writeln!(
                    s,
                    "  D({theta}): no closed form; Chebyshev expansion of degree {} on the range, |error| <= {:.3e} (integrand error {:.3e})",
                    ch.coeffs.len() - 1,
                    ch.error_bound,
                    ch.integrand_error
                );
            }
        }
        let mut outs = vec![r.m, r.g];
        outs.extend(&r.q);
        outs.extend(&r.dq);
        if let Some(dn) = ph.d_normalized {
            outs.push(dn);
        }
        let _ = writeln!(
            s,
            "  operations after CSE (m, g, d, q, dq/dtheta together): {}",
            ops(&dag_ops(&a, &outs))
        );
    }
    if !c.relabel.is_empty() {
        let _ = writeln!(
            s,
            "\nrelabelling at foot contact (new joint = expression of the old ones):"
        );
        for (j, &e) in d.joint_names.iter().zip(&c.relabel) {
            let _ = writeln!(s, "  {j} = {}", show(&mut a, e));
        }
    }
    s
}
