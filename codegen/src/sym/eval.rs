//! Numeric evaluation of expressions: a [`Tape`] is the DAG below a set of outputs, flattened
//! into one straight-line program (children before parents, each shared node once), evaluated
//! with a value for every symbol.
//!
//! This is the same straight-line program that the emitter prints as Rust, so evaluating a tape
//! is evaluating the derived expressions themselves.

use super::expr::{Arena, ExprId, Node, SymId};

/// One instruction of a tape; operands are slots of earlier instructions.
#[derive(Debug, Clone, PartialEq)]
pub enum Instr {
    /// A constant.
    Num(f64),
    /// The value of a symbol.
    Sym(SymId),
    /// Sum of slots.
    Add(Vec<u32>),
    /// Product of slots.
    Mul(Vec<u32>),
    /// Integer power of a slot.
    Pow(u32, i32),
    /// Sine of a slot.
    Sin(u32),
    /// Cosine of a slot.
    Cos(u32),
    /// Square root of a slot.
    Sqrt(u32),
}

/// Why an evaluation has no finite value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// A symbol the tape reads was given no value.
    #[error("symbol '{0}' has no value")]
    Unbound(String),
    /// An output came out NaN or infinite (division by zero, √ of a negative number, overflow).
    #[error("output {index} is not finite ({value})")]
    NotFinite {
        /// Index of the output.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// A straight-line program computing a list of outputs.
#[derive(Debug, Clone)]
pub struct Tape {
    instrs: Vec<Instr>,
    outputs: Vec<u32>,
    symbols: Vec<SymId>,
    symbol_names: Vec<String>,
}

impl Tape {
    /// Flatten the DAG below `outputs`.
    pub fn new(arena: &Arena, outputs: &[ExprId]) -> Tape {
        let order = arena.topo_order(outputs);
        let mut slot = vec![u32::MAX; arena.len()];
        let mut instrs = Vec::with_capacity(order.len());
        let mut symbols = Vec::new();
        for e in order {
            let s = |x: &ExprId| slot[x.index()];
            let ins = match arena.node(e) {
                Node::Num(b) => Instr::Num(f64::from_bits(*b)),
                Node::Sym(sy) => {
                    symbols.push(*sy);
                    Instr::Sym(*sy)
                }
                Node::Add(ts) => Instr::Add(ts.iter().map(s).collect()),
                Node::Mul(ts) => Instr::Mul(ts.iter().map(s).collect()),
                Node::Pow(b, k) => Instr::Pow(s(b), *k),
                Node::Sin(b) => Instr::Sin(s(b)),
                Node::Cos(b) => Instr::Cos(s(b)),
                Node::Sqrt(b) => Instr::Sqrt(s(b)),
            };
            slot[e.index()] = instrs.len() as u32;
            instrs.push(ins);
        }
        symbols.sort();
        let symbol_names = symbols
            .iter()
            .map(|&s| arena.symbol(s).name.clone())
            .collect();
        Tape {
            instrs,
            outputs: outputs.iter().map(|o| slot[o.index()]).collect(),
            symbols,
            symbol_names,
        }
    }

    /// The instructions, in order.
    pub fn instrs(&self) -> &[Instr] {
        &self.instrs
    }

    /// The number of outputs.
    pub fn output_count(&self) -> usize {
        self.outputs.len()
    }

    /// The symbols the tape reads, in id order.
    pub fn symbols(&self) -> &[SymId] {
        &self.symbols
    }

    /// Evaluate with `values[s.index()]` the value of symbol `s` (`None`: unbound). Outputs that
    /// are not finite are an error.
    pub fn eval(&self, values: &[Option<f64>]) -> Result<Vec<f64>, EvalError> {
        for (s, name) in self.symbols.iter().zip(&self.symbol_names) {
            if values.get(s.index()).copied().flatten().is_none() {
                return Err(EvalError::Unbound(name.clone()));
            }
        }
        let mut reg = vec![0.0f64; self.instrs.len()];
        for (i, ins) in self.instrs.iter().enumerate() {
            reg[i] = match ins {
                Instr::Num(x) => *x,
                Instr::Sym(s) => values[s.index()].unwrap_or(f64::NAN),
                Instr::Add(xs) => xs.iter().map(|&k| reg[k as usize]).sum(),
                Instr::Mul(xs) => xs.iter().map(|&k| reg[k as usize]).product(),
                Instr::Pow(b, k) => reg[*b as usize].powi(*k),
                Instr::Sin(b) => reg[*b as usize].sin(),
                Instr::Cos(b) => reg[*b as usize].cos(),
                Instr::Sqrt(b) => reg[*b as usize].sqrt(),
            };
        }
        let out: Vec<f64> = self.outputs.iter().map(|&o| reg[o as usize]).collect();
        match out.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(EvalError::NotFinite {
                index,
                value: out[index],
            }),
            None => Ok(out),
        }
    }
}

/// Values of all symbols of an arena: parameters at their defaults, variables unbound.
pub fn default_values(arena: &Arena) -> Vec<Option<f64>> {
    arena.symbols().iter().map(|s| s.default).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluates_shared_dag() {
        let mut a = Arena::new();
        let x = a.var("x");
        let y = a.param("y", 2.0);
        let s = a.add(x, y);
        let sq = a.pow(s, 2);
        let c = a.cos(x);
        let out = a.mul(sq, c);
        let tape = Tape::new(&a, &[out, s]);
        let mut v = default_values(&a);
        v[a.find_symbol("x").unwrap().index()] = Some(0.5);
        let r = tape.eval(&v).unwrap();
        assert!((r[0] - 2.5f64.powi(2) * 0.5f64.cos()).abs() < 1e-15);
        assert_eq!(r[1], 2.5);
    }

    #[test]
    fn unbound_and_non_finite_are_errors() {
        let mut a = Arena::new();
        let x = a.var("x");
        let inv = a.pow(x, -1);
        let tape = Tape::new(&a, &[inv]);
        assert!(matches!(tape.eval(&[None]), Err(EvalError::Unbound(_))));
        assert!(matches!(
            tape.eval(&[Some(0.0)]),
            Err(EvalError::NotFinite { .. })
        ));
    }
}
