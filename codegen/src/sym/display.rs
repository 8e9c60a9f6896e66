//! Human-readable printing of expressions, for reports and snapshots: `+`/`-` between terms,
//! `*` between factors, `x^2`, `1/x`, function calls. Terms of a sum are printed in a stable
//! order (by degree, then text) that does not depend on node ids.

use super::expr::{Arena, ExprId, Node};

impl Arena {
    /// The expression as text.
    pub fn to_text(&self, e: ExprId) -> String {
        self.fmt_expr(e, 0)
    }

    /// A number to 15 significant digits (f64's `DIGITS`: every 15-digit decimal survives the
    /// round trip through f64), so that the noise of arithmetic on decimal inputs does not show:
    /// 0.7 − 0.8 prints as -0.1, not -0.10000000000000009, and 3 · 0.2 (the derivative of a spec's
    /// 0.2·θ³) as 0.6, not 0.6000000000000001. The noise itself is made where the canonical form
    /// folds numbers ([`Arena::sum`] adding coefficients, [`Arena::product`] multiplying them,
    /// [`Arena::pow`]) on decimals the front ends have already rounded to f64; the emitted code
    /// keeps every bit of those folded values.
    fn fmt_num(x: f64) -> String {
        let x = if x.is_finite() && x != 0.0 {
            format!("{x:.14e}").parse::<f64>().unwrap_or(x)
        } else {
            x
        };
        if x == x.trunc() && x.abs() < 1e15 {
            format!("{}", x as i64)
        } else {
            format!("{x}")
        }
    }

    /// Precedence: 0 sum, 1 product, 2 power/atom.
    fn fmt_expr(&self, e: ExprId, prec: u8) -> String {
        match self.node(e) {
            Node::Num(b) => {
                let x = f64::from_bits(*b);
                let s = Self::fmt_num(x);
                if x < 0.0 && prec > 0 {
                    format!("({s})")
                } else {
                    s
                }
            }
            Node::Sym(s) => self.symbol(*s).name.clone(),
            Node::Add(ts) => {
                let mut parts: Vec<(bool, String)> =
                    ts.iter().map(|&t| self.fmt_signed_term(t)).collect();
                parts.sort_by(|a, b| a.1.len().cmp(&b.1.len()).reverse().then(a.1.cmp(&b.1)));
                // Constants last, to read like the paper.
                parts.sort_by_key(|p| {
                    p.1.chars()
                        .all(|c| c.is_ascii_digit() || c == '.' || c == 'e' || c == '-')
                });
                let mut out = String::new();
                for (i, (neg, s)) in parts.iter().enumerate() {
                    match (i, neg) {
                        (0, true) => out.push('-'),
                        (0, false) => {}
                        (_, true) => out.push_str(" - "),
                        (_, false) => out.push_str(" + "),
                    }
                    out.push_str(s);
                }
                if prec > 0 { format!("({out})") } else { out }
            }
            Node::Mul(_) => {
                let (neg, s) = self.fmt_signed_term(e);
                let s = if neg { format!("-{s}") } else { s };
                if prec > 1 || (neg && prec > 0) {
                    format!("({s})")
                } else {
                    s
                }
            }
            Node::Pow(b, k) => {
                let base = self.fmt_expr(*b, 2);
                if *k < 0 {
                    let p = if *k == -1 {
                        base
                    } else {
                        format!("{base}^{}", -k)
                    };
                    let s = format!("1/{p}");
                    if prec > 0 { format!("({s})") } else { s }
                } else {
                    format!("{base}^{k}")
                }
            }
            Node::Sin(a) => format!("sin({})", self.fmt_expr(*a, 0)),
            Node::Cos(a) => format!("cos({})", self.fmt_expr(*a, 0)),
            Node::Sqrt(a) => format!("sqrt({})", self.fmt_expr(*a, 0)),
        }
    }

    /// A term without its sign, and whether the sign is negative.
    fn fmt_signed_term(&self, t: ExprId) -> (bool, String) {
        match self.node(t) {
            Node::Num(b) => {
                let x = f64::from_bits(*b);
                (x < 0.0, Self::fmt_num(x.abs()))
            }
            Node::Mul(fs) => {
                let (coeff, rest) = match self.as_num(fs[0]) {
                    Some(c) => (c, &fs[1..]),
                    None => (1.0, &fs[..]),
                };
                let mut num: Vec<String> = Vec::new();
                let mut den: Vec<String> = Vec::new();
                for &f in rest {
                    match self.node(f) {
                        Node::Pow(b, k) if *k < 0 => {
                            let base = self.fmt_expr(*b, 2);
                            den.push(if *k == -1 {
                                base
                            } else {
                                format!("{base}^{}", -k)
                            });
                        }
                        _ => num.push(self.fmt_expr(f, 2)),
                    }
                }
                num.sort();
                den.sort();
                let c = coeff.abs();
                if c != 1.0 || num.is_empty() {
                    num.insert(0, Self::fmt_num(c));
                }
                let mut s = num.join("*");
                if !den.is_empty() {
                    s.push('/');
                    if den.len() == 1 {
                        s.push_str(&den[0]);
                    } else {
                        s.push_str(&format!("({})", den.join("*")));
                    }
                }
                (coeff < 0.0, s)
            }
            _ => (false, self.fmt_expr(t, 1)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::expr::Arena;

    #[test]
    fn prints_readably() {
        let mut a = Arena::new();
        let x = a.var("x");
        let y = a.var("y");
        let c = a.cos(x);
        let two = a.num(2.0);
        let t = a.product(&[two, y, c]);
        let inv = a.pow(y, -1);
        let minus_one = a.num(-1.0);
        let minus_inv = a.neg(inv);
        let e = a.sum(&[t, minus_one, minus_inv]);
        assert_eq!(a.to_text(e), "2*cos(x)*y - 1/y - 1");
    }
}
