//! The expression language of robot specs: the interlock `q = f(θ)`, derived parameters and
//! the relabelling at foot contact are written as small arithmetic expressions.
//!
//! ```text
//! expr    := sum
//! sum     := product (('+' | '-') product)*          left-associative
//! product := unary (('*' | '/') unary)*              left-associative
//! unary   := ('-' | '+') unary | power
//! power   := primary ('^' unary)?                    right-associative: 2^3^2 = 2^9
//! primary := number | name | func '(' expr ')' | '(' expr ')'
//! func    := 'sin' | 'cos' | 'sqrt'
//! ```
//!
//! `^` binds tighter than unary minus (`-x^2` is `-(x²)`), and its exponent may itself carry a
//! sign (`x^-1`). Numbers are decimal (`2`, `0.5`, `.5`, `1e-3`) and must be finite. Names are
//! identifiers: letters (any alphabetic Unicode character, so `θ` and `φ` are names), digits
//! and `_`, not starting with a digit.
//!
//! Every node carries its [`Span`], byte offsets into the parsed text. The span of a
//! parenthesised sub-expression includes its parentheses, except for a lone number or name,
//! whose span stays the literal itself (so that errors about a name point at the name).
//!
//! [`Expr::to_sym`] builds the expression in a [`crate::sym::Arena`]; only there are the
//! restrictions of the symbolic engine enforced: an exponent must be a constant (no names)
//! that folds to an integer (`x^2`, `x^-1`, `x^(-2)`, `2^3^2`), and a divisor must not fold
//! to zero.

use std::fmt;

use crate::sym::{Arena, ExprId};

/// Nesting depth beyond which an expression is refused (it keeps the recursive parser, the
/// conversion and the destructor within a small stack).
pub const MAX_DEPTH: usize = 200;

/// The largest magnitude of an integer exponent: the reduction expands powers (products,
/// derivatives, antiderivatives of θᵏ · trig terms), which takes time growing with k.
pub const MAX_EXPONENT: i32 = 64;

/// A byte range `start..end` of an expression's text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Span {
    /// The span `start..end`.
    pub fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
}

/// A function of the language.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Func {
    /// `sin`.
    Sin,
    /// `cos`.
    Cos,
    /// `sqrt`, the principal square root.
    Sqrt,
}

impl Func {
    /// The function of a name, if it is one.
    pub fn from_name(name: &str) -> Option<Func> {
        match name {
            "sin" => Some(Func::Sin),
            "cos" => Some(Func::Cos),
            "sqrt" => Some(Func::Sqrt),
            _ => None,
        }
    }

    /// Its name in the language.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Sqrt => "sqrt",
        }
    }
}

/// The names of the functions, which cannot be used as names of values.
pub const FUNCTION_NAMES: [&str; 3] = ["sin", "cos", "sqrt"];

/// What an expression node is.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A finite, non-negative number literal.
    Num(f64),
    /// A name (the θ symbol, a parameter, a joint, …).
    Name(String),
    /// `-a`.
    Neg(Box<Expr>),
    /// `a + b`.
    Add(Box<Expr>, Box<Expr>),
    /// `a - b`.
    Sub(Box<Expr>, Box<Expr>),
    /// `a * b`.
    Mul(Box<Expr>, Box<Expr>),
    /// `a / b`.
    Div(Box<Expr>, Box<Expr>),
    /// `a ^ b`.
    Pow(Box<Expr>, Box<Expr>),
    /// `f(a)`.
    Call(Func, Box<Expr>),
}

/// An expression with its location in the parsed text.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// The node.
    pub kind: ExprKind,
    /// Where it is, in bytes of the parsed text.
    pub span: Span,
}

/// An error of the expression language, at a span of the expression's text.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct LangError {
    /// What is wrong.
    pub message: String,
    /// Where, in bytes of the expression's text.
    pub span: Span,
}

impl LangError {
    fn new(message: impl Into<String>, span: Span) -> LangError {
        LangError {
            message: message.into(),
            span,
        }
    }
}

/// Whether `c` may start a name.
pub fn is_name_start(c: char) -> bool {
    c == '_' || c.is_alphabetic()
}

/// Whether `c` may continue a name.
pub fn is_name_continue(c: char) -> bool {
    c == '_' || c.is_alphanumeric()
}

/// Whether `s` is a valid name of the language (an identifier that is not a function name).
pub fn is_name(s: &str) -> bool {
    let mut chars = s.chars();
    match chars.next() {
        Some(c) if is_name_start(c) => {}
        _ => return false,
    }
    chars.all(is_name_continue) && Func::from_name(s).is_none()
}

// ---- lexer ---------------------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    Comma,
}

impl Tok {
    fn describe(&self) -> String {
        match self {
            Tok::Num(_) => "number".to_string(),
            Tok::Name(n) => format!("name '{n}'"),
            Tok::Plus => "'+'".to_string(),
            Tok::Minus => "'-'".to_string(),
            Tok::Star => "'*'".to_string(),
            Tok::Slash => "'/'".to_string(),
            Tok::Caret => "'^'".to_string(),
            Tok::LParen => "'('".to_string(),
            Tok::RParen => "')'".to_string(),
            Tok::Comma => "','".to_string(),
        }
    }
}

fn lex(text: &str) -> Result<Vec<(Tok, Span)>, LangError> {
    let mut toks = Vec::new();
    let mut it = text.char_indices().peekable();
    while let Some(&(i, c)) = it.peek() {
        if c.is_whitespace() {
            it.next();
            continue;
        }
        let single = match c {
            '+' => Some(Tok::Plus),
            '-' => Some(Tok::Minus),
            '*' => Some(Tok::Star),
            '/' => Some(Tok::Slash),
            '^' => Some(Tok::Caret),
            '(' => Some(Tok::LParen),
            ')' => Some(Tok::RParen),
            ',' => Some(Tok::Comma),
            _ => None,
        };
        if let Some(t) = single {
            it.next();
            toks.push((t, Span::new(i, i + 1)));
            continue;
        }
        if c.is_ascii_digit() || c == '.' {
            // Digits and dots, an exponent with its sign, and whatever name characters stick
            // to them (so that `2x` and `1.2.3` are reported as one bad number).
            let mut end = i;
            let mut prev = ' ';
            while let Some(&(j, d)) = it.peek() {
                let sign_in_exponent = (d == '+' || d == '-') && (prev == 'e' || prev == 'E');
                if d.is_ascii_digit() || d == '.' || is_name_continue(d) || sign_in_exponent {
                    end = j + d.len_utf8();
                    prev = d;
                    it.next();
                } else {
                    break;
                }
            }
            let lit = &text[i..end];
            let span = Span::new(i, end);
            let valid_shape = lit
                .chars()
                .all(|d| d.is_ascii_digit() || matches!(d, '.' | 'e' | 'E' | '+' | '-'))
                && lit.chars().any(|d| d.is_ascii_digit());
            let value: f64 = match lit.parse() {
                Ok(v) if valid_shape => v,
                _ => return Err(LangError::new(format!("invalid number '{lit}'"), span)),
            };
            if !value.is_finite() {
                return Err(LangError::new(
                    format!("number '{lit}' is not finite"),
                    span,
                ));
            }
            toks.push((Tok::Num(value), span));
            continue;
        }
        if is_name_start(c) {
            let mut end = i;
            while let Some(&(j, d)) = it.peek() {
                if is_name_continue(d) {
                    end = j + d.len_utf8();
                    it.next();
                } else {
                    break;
                }
            }
            toks.push((Tok::Name(text[i..end].to_string()), Span::new(i, end)));
            continue;
        }
        return Err(LangError::new(
            format!("unexpected character '{}'", c.escape_debug()),
            Span::new(i, i + c.len_utf8()),
        ));
    }
    Ok(toks)
}

// ---- parser --------------------------------------------------------------------------------

struct Parser {
    toks: Vec<(Tok, Span)>,
    pos: usize,
    len: usize,
    /// Open parentheses, innermost last.
    open: Vec<Span>,
    /// Depth of recursion of [`Parser::unary`].
    nest: usize,
}

/// A parsed node with the depth of its tree.
type Parsed = (Expr, usize);

/// The node a binary operator makes of its two operands (`ExprKind::Add`, …).
type BinaryNode = fn(Box<Expr>, Box<Expr>) -> ExprKind;

fn node(kind: ExprKind, span: Span, depth: usize) -> Result<Parsed, LangError> {
    if depth > MAX_DEPTH {
        return Err(LangError::new(
            format!("expression is nested too deeply (more than {MAX_DEPTH} levels)"),
            span,
        ));
    }
    Ok((Expr { kind, span }, depth))
}

impl Parser {
    fn peek(&self) -> Option<&(Tok, Span)> {
        self.toks.get(self.pos)
    }

    fn end_span(&self) -> Span {
        Span::new(self.len, self.len)
    }

    fn unexpected_end(&self) -> LangError {
        match self.open.last() {
            Some(&open) => LangError::new("unclosed '('", open),
            None => LangError::new("unexpected end of expression", self.end_span()),
        }
    }

    fn sum(&mut self) -> Result<Parsed, LangError> {
        self.left_associative(Self::product, |t| match t {
            Tok::Plus => Some(ExprKind::Add),
            Tok::Minus => Some(ExprKind::Sub),
            _ => None,
        })
    }

    fn product(&mut self) -> Result<Parsed, LangError> {
        self.left_associative(Self::unary, |t| match t {
            Tok::Star => Some(ExprKind::Mul),
            Tok::Slash => Some(ExprKind::Div),
            _ => None,
        })
    }

    /// One level of left-associative binary operators, `operand (op operand)*`: `operator`
    /// gives the node a token makes (None: not an operator of this level).
    fn left_associative(
        &mut self,
        operand: fn(&mut Self) -> Result<Parsed, LangError>,
        operator: fn(&Tok) -> Option<BinaryNode>,
    ) -> Result<Parsed, LangError> {
        let (mut lhs, mut depth) = operand(self)?;
        while let Some(make) = self.peek().and_then(|(t, _)| operator(t)) {
            self.pos += 1;
            let (rhs, d) = operand(self)?;
            let span = lhs.span.to(rhs.span);
            (lhs, depth) = node(make(Box::new(lhs), Box::new(rhs)), span, depth.max(d) + 1)?;
        }
        Ok((lhs, depth))
    }

    fn unary(&mut self) -> Result<Parsed, LangError> {
        // Every nesting (parentheses, call arguments, exponents) passes here: bound the
        // recursion before it reaches the end of the stack.
        self.nest += 1;
        if self.nest > MAX_DEPTH {
            let span = self.peek().map_or(self.end_span(), |t| t.1);
            return Err(LangError::new(
                format!("expression is nested too deeply (more than {MAX_DEPTH} levels)"),
                span,
            ));
        }
        let r = self.unary_inner();
        self.nest -= 1;
        r
    }

    fn unary_inner(&mut self) -> Result<Parsed, LangError> {
        // Signs are iterative, so that a long run of them reaches the depth check rather than
        // the end of the stack.
        let mut signs: Vec<(bool, Span)> = Vec::new();
        while let Some((t @ (Tok::Minus | Tok::Plus), span)) = self.peek() {
            let (minus, span) = (*t == Tok::Minus, *span);
            signs.push((minus, span));
            self.pos += 1;
            if signs.len() > MAX_DEPTH {
                return Err(LangError::new(
                    format!("expression is nested too deeply (more than {MAX_DEPTH} levels)"),
                    span,
                ));
            }
        }
        let (mut e, mut depth) = self.power()?;
        for (minus, span) in signs.into_iter().rev() {
            if minus {
                let span = span.to(e.span);
                (e, depth) = node(ExprKind::Neg(Box::new(e)), span, depth + 1)?;
            } else if !matches!(e.kind, ExprKind::Num(_) | ExprKind::Name(_)) {
                e.span = span.to(e.span);
            }
        }
        Ok((e, depth))
    }

    fn power(&mut self) -> Result<Parsed, LangError> {
        let (base, depth) = self.primary()?;
        if let Some((Tok::Caret, _)) = self.peek() {
            self.pos += 1;
            let (exp, d) = self.unary()?;
            let span = base.span.to(exp.span);
            return node(
                ExprKind::Pow(Box::new(base), Box::new(exp)),
                span,
                depth.max(d) + 1,
            );
        }
        Ok((base, depth))
    }

    /// `( expr )` after the `(` at `open`; the span of the result includes both parentheses
    /// unless it is a lone number or name.
    fn parenthesised(&mut self, open: Span) -> Result<(Parsed, Span), LangError> {
        if self.open.len() >= MAX_DEPTH {
            return Err(LangError::new(
                format!("expression is nested too deeply (more than {MAX_DEPTH} levels)"),
                open,
            ));
        }
        self.open.push(open);
        let inner = match self.peek() {
            Some((Tok::RParen, span)) => Err(LangError::new("empty parentheses", open.to(*span))),
            _ => self.sum(),
        };
        let (mut e, depth) = inner?;
        let close = match self.peek() {
            Some((Tok::RParen, span)) => *span,
            Some((t, span)) => {
                return Err(LangError::new(
                    format!("expected ')' but found {}", t.describe()),
                    *span,
                ));
            }
            None => return Err(self.unexpected_end()),
        };
        self.pos += 1;
        self.open.pop();
        let whole = open.to(close);
        if !matches!(e.kind, ExprKind::Num(_) | ExprKind::Name(_)) {
            e.span = whole;
        }
        Ok(((e, depth), whole))
    }

    fn primary(&mut self) -> Result<Parsed, LangError> {
        let Some((tok, span)) = self.peek().cloned() else {
            return Err(self.unexpected_end());
        };
        self.pos += 1;
        match tok {
            Tok::Num(x) => node(ExprKind::Num(x), span, 1),
            Tok::Name(name) => {
                let is_call = matches!(self.peek(), Some((Tok::LParen, _)));
                match (Func::from_name(&name), is_call) {
                    (None, false) => node(ExprKind::Name(name), span, 1),
                    (None, true) => Err(LangError::new(format!("unknown function '{name}'"), span)),
                    (Some(_), false) => Err(LangError::new(
                        format!("function '{name}' needs an argument: {name}(...)"),
                        span,
                    )),
                    (Some(f), true) => {
                        let open = self.toks[self.pos].1;
                        self.pos += 1;
                        let ((arg, depth), close) = self.call_argument(f, open)?;
                        node(ExprKind::Call(f, Box::new(arg)), span.to(close), depth + 1)
                    }
                }
            }
            Tok::LParen => Ok(self.parenthesised(span)?.0),
            Tok::RParen => Err(if self.open.is_empty() {
                LangError::new("unmatched ')'", span)
            } else {
                LangError::new("expected an expression but found ')'", span)
            }),
            t => Err(LangError::new(
                format!("expected an expression but found {}", t.describe()),
                span,
            )),
        }
    }

    /// The single argument of a call, after its `(`; returns it and the closing parenthesis.
    fn call_argument(&mut self, f: Func, open: Span) -> Result<(Parsed, Span), LangError> {
        if self.open.len() >= MAX_DEPTH {
            return Err(LangError::new(
                format!("expression is nested too deeply (more than {MAX_DEPTH} levels)"),
                open,
            ));
        }
        self.open.push(open);
        if let Some((Tok::RParen, close)) = self.peek() {
            return Err(LangError::new(
                format!("{} takes one argument", f.name()),
                open.to(*close),
            ));
        }
        let (arg, depth) = self.sum()?;
        let close = match self.peek() {
            Some((Tok::RParen, span)) => *span,
            Some((Tok::Comma, span)) => {
                return Err(LangError::new(
                    format!("{} takes one argument", f.name()),
                    *span,
                ));
            }
            Some((t, span)) => {
                return Err(LangError::new(
                    format!("expected ')' but found {}", t.describe()),
                    *span,
                ));
            }
            None => return Err(self.unexpected_end()),
        };
        self.pos += 1;
        self.open.pop();
        Ok(((arg, depth), close))
    }
}

/// Parse an expression. Errors are located in `text`.
pub fn parse_expr(text: &str) -> Result<Expr, LangError> {
    let toks = lex(text)?;
    if toks.is_empty() {
        return Err(LangError::new("empty expression", Span::new(0, text.len())));
    }
    let mut p = Parser {
        toks,
        pos: 0,
        len: text.len(),
        open: Vec::new(),
        nest: 0,
    };
    let (e, _) = p.sum()?;
    if let Some((t, span)) = p.peek() {
        let message = match t {
            Tok::RParen => "unmatched ')'".to_string(),
            Tok::Comma => "unexpected ','".to_string(),
            Tok::LParen => "unexpected '(' (write '*' to multiply)".to_string(),
            t => format!(
                "unexpected {} after a complete expression (missing operator?)",
                t.describe()
            ),
        };
        return Err(LangError::new(message, *span));
    }
    Ok(e)
}

// ---- queries and conversion ----------------------------------------------------------------

impl Expr {
    /// The operands of this node, in order.
    pub fn children(&self) -> Vec<&Expr> {
        match &self.kind {
            ExprKind::Num(_) | ExprKind::Name(_) => Vec::new(),
            ExprKind::Neg(a) | ExprKind::Call(_, a) => vec![a],
            ExprKind::Add(a, b)
            | ExprKind::Sub(a, b)
            | ExprKind::Mul(a, b)
            | ExprKind::Div(a, b)
            | ExprKind::Pow(a, b) => vec![a, b],
        }
    }

    /// Every use of a name with its span, in text order.
    pub fn name_uses(&self) -> Vec<(&str, Span)> {
        let mut out = Vec::new();
        let mut stack = vec![self];
        while let Some(e) = stack.pop() {
            if let ExprKind::Name(n) = &e.kind {
                out.push((n.as_str(), e.span));
            }
            stack.extend(e.children().into_iter().rev());
        }
        out
    }

    /// The distinct names used, in order of first occurrence.
    pub fn names(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for (n, _) in self.name_uses() {
            if !out.contains(&n) {
                out.push(n);
            }
        }
        out
    }

    /// Build the expression in `arena` with its canonical constructors. `resolve` gives the
    /// expression of each name (`None`: the name is unknown, an error at its span).
    ///
    /// Refused: exponents that are not integer constants (an exponent may not use names, and
    /// must fold to an integer: `2`, `-1`, `(-2)`, `3^2`, `(1+1)`), division by a divisor that
    /// folds to the number 0 (also `0^-k`), and constants that fold to a non-finite number.
    pub fn to_sym(
        &self,
        arena: &mut Arena,
        resolve: &mut dyn FnMut(&str, &mut Arena) -> Option<ExprId>,
    ) -> Result<ExprId, LangError> {
        let e = match &self.kind {
            ExprKind::Num(x) => arena.num(*x),
            ExprKind::Name(n) => resolve(n, arena)
                .ok_or_else(|| LangError::new(format!("unknown name '{n}'"), self.span))?,
            ExprKind::Neg(a) => {
                let a = a.to_sym(arena, resolve)?;
                arena.neg(a)
            }
            ExprKind::Add(a, b) => {
                let (a, b) = (a.to_sym(arena, resolve)?, b.to_sym(arena, resolve)?);
                arena.add(a, b)
            }
            ExprKind::Sub(a, b) => {
                let (a, b) = (a.to_sym(arena, resolve)?, b.to_sym(arena, resolve)?);
                arena.sub(a, b)
            }
            ExprKind::Mul(a, b) => {
                let (a, b) = (a.to_sym(arena, resolve)?, b.to_sym(arena, resolve)?);
                arena.mul(a, b)
            }
            ExprKind::Div(a, b) => {
                let num = a.to_sym(arena, resolve)?;
                let den = b.to_sym(arena, resolve)?;
                if arena.is_num(den, 0.0) {
                    return Err(LangError::new("division by zero", b.span));
                }
                arena.div(num, den)
            }
            ExprKind::Pow(a, b) => {
                let not_integer = || LangError::new("exponent must be an integer number", b.span);
                if !b.names().is_empty() {
                    return Err(not_integer());
                }
                let k = b.to_sym(arena, resolve)?;
                let k = match arena.as_num(k) {
                    Some(k) if k.fract() == 0.0 => k,
                    _ => return Err(not_integer()),
                };
                if k.abs() > f64::from(MAX_EXPONENT) {
                    return Err(LangError::new(
                        format!("exponent {k} is too large (at most {MAX_EXPONENT} in magnitude)"),
                        b.span,
                    ));
                }
                let k = k as i32;
                let base = a.to_sym(arena, resolve)?;
                if k < 0 && arena.is_num(base, 0.0) {
                    return Err(LangError::new("division by zero", self.span));
                }
                arena.pow(base, k)
            }
            ExprKind::Call(f, a) => {
                let a = a.to_sym(arena, resolve)?;
                match f {
                    Func::Sin => arena.sin(a),
                    Func::Cos => arena.cos(a),
                    Func::Sqrt => arena.sqrt(a),
                }
            }
        };
        if arena.as_num(e).is_some_and(|x| !x.is_finite()) {
            return Err(LangError::new(
                "the expression folds to a number that is not finite",
                self.span,
            ));
        }
        Ok(e)
    }

    /// Binding strength for printing: 1 sums, 2 products, 3 signs, 4 powers, 5 atoms.
    fn precedence(&self) -> u8 {
        match &self.kind {
            ExprKind::Add(..) | ExprKind::Sub(..) => 1,
            ExprKind::Mul(..) | ExprKind::Div(..) => 2,
            ExprKind::Neg(_) => 3,
            ExprKind::Num(x) if *x < 0.0 || x.is_sign_negative() => 3,
            ExprKind::Pow(..) => 4,
            ExprKind::Num(_) | ExprKind::Name(_) | ExprKind::Call(..) => 5,
        }
    }
}

fn write_operand(f: &mut fmt::Formatter<'_>, e: &Expr, min: u8) -> fmt::Result {
    if e.precedence() < min {
        write!(f, "({e})")
    } else {
        write!(f, "{e}")
    }
}

/// Prints in the language's own syntax, with the parentheses precedence needs: parsing the
/// text gives back the same tree (up to spans).
impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            ExprKind::Num(x) => write!(f, "{x}"),
            ExprKind::Name(n) => write!(f, "{n}"),
            ExprKind::Neg(a) => {
                write!(f, "-")?;
                write_operand(f, a, 3)
            }
            ExprKind::Add(a, b) | ExprKind::Sub(a, b) => {
                write_operand(f, a, 1)?;
                let op = if matches!(self.kind, ExprKind::Add(..)) {
                    " + "
                } else {
                    " - "
                };
                write!(f, "{op}")?;
                write_operand(f, b, 2)
            }
            ExprKind::Mul(a, b) | ExprKind::Div(a, b) => {
                write_operand(f, a, 2)?;
                let op = if matches!(self.kind, ExprKind::Mul(..)) {
                    "*"
                } else {
                    "/"
                };
                write!(f, "{op}")?;
                write_operand(f, b, 3)
            }
            ExprKind::Pow(a, b) => {
                write_operand(f, a, 5)?;
                write!(f, "^")?;
                write_operand(f, b, 3)
            }
            ExprKind::Call(func, a) => write!(f, "{}({a})", func.name()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> Expr {
        parse_expr(s).unwrap_or_else(|e| panic!("{s:?}: {e} at {:?}", e.span))
    }

    fn err(s: &str) -> LangError {
        match parse_expr(s) {
            Ok(e) => panic!("{s:?} parsed as {e}"),
            Err(e) => e,
        }
    }

    #[test]
    fn precedence_prints_back() {
        for (src, shown) in [
            ("a-b-c", "a - b - c"),
            ("a-(b-c)", "a - (b - c)"),
            ("-x^2", "-x^2"),
            ("(-x)^2", "(-x)^2"),
            ("2^3^2", "2^3^2"),
            ("(2^3)^2", "(2^3)^2"),
            ("x^-1", "x^-1"),
            ("a/b/c", "a/b/c"),
            ("a/(b*c)", "a/(b*c)"),
            ("sin(θ + φ)*2", "sin(θ + φ)*2"),
            ("+x", "x"),
            ("--x", "--x"),
        ] {
            assert_eq!(p(src).to_string(), shown, "{src}");
        }
    }

    #[test]
    fn spans() {
        let e = p("2 * (a + b)");
        let ExprKind::Mul(_, rhs) = &e.kind else {
            panic!()
        };
        assert_eq!(rhs.span, Span::new(4, 11));
        let e = p("(x)");
        assert_eq!(e.span, Span::new(1, 2));
        assert_eq!(p("sin(x)").span, Span::new(0, 6));
    }

    #[test]
    fn errors() {
        assert_eq!(err("").message, "empty expression");
        assert_eq!(err("2 *").span, Span::new(3, 3));
        assert_eq!(err("(2").message, "unclosed '('");
        assert_eq!(err("2)").message, "unmatched ')'");
        assert_eq!(err("2 # 3").span, Span::new(2, 3));
        assert_eq!(err("tan(x)").message, "unknown function 'tan'");
        assert_eq!(err("tan(x)").span, Span::new(0, 3));
        assert_eq!(err("1e999").message, "number '1e999' is not finite");
        assert_eq!(err("2x").message, "invalid number '2x'");
        assert_eq!(err("sin(x, y)").span, Span::new(5, 6));
        assert_eq!(err("sin + 1").span, Span::new(0, 3));
        let deep = "(".repeat(100_000);
        assert!(err(&deep).message.contains("nested too deeply"));
        let long = vec!["x"; 10_000].join("+");
        assert!(err(&long).message.contains("nested too deeply"));
        let pows = "x^".repeat(100_000) + "x";
        assert!(err(&pows).message.contains("nested too deeply"));
        let calls = "sin(".repeat(100_000) + "x";
        assert!(err(&calls).message.contains("nested too deeply"));
        let signs = "-".repeat(100_000) + "x";
        assert!(err(&signs).message.contains("nested too deeply"));
    }
}
