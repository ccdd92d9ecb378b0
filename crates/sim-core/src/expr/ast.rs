//! The syntax tree, and a printer whose output parses back to the same tree.

use std::fmt;

/// A binary operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^`
    Pow,
}

impl BinOp {
    /// The operator as typed.
    pub fn symbol(self) -> char {
        match self {
            BinOp::Add => '+',
            BinOp::Sub => '-',
            BinOp::Mul => '*',
            BinOp::Div => '/',
            BinOp::Pow => '^',
        }
    }
}

/// One node of an expression.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A real literal.
    Num(f64),
    /// An imaginary literal (`4i`); the value is the imaginary part.
    Imag(f64),
    /// Quoted text.
    Str(String),
    /// A name.
    Var(String),
    /// Unary minus.
    Neg(Box<Expr>),
    /// A binary operation.
    Bin(BinOp, Box<Expr>, Box<Expr>),
    /// A function call `name(args)`.
    Call(String, Vec<Expr>),
    /// A bracketed list `[a b c]`.
    List(Vec<Expr>),
}

/// An expression node with the column it starts at (for operators: the operator's column).
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// What the node is.
    pub kind: ExprKind,
    /// 0-based character column in the source.
    pub col: usize,
    /// The column of the node's first character (for `1/(s+1)`, the `1`).
    pub start: usize,
    /// Height of the subtree (a leaf is 1); bounded by the parser.
    pub(crate) depth: usize,
}

impl Expr {
    pub(crate) fn leaf(kind: ExprKind, col: usize) -> Self {
        Expr { kind, col, start: col, depth: 1 }
    }

    pub(crate) fn node(kind: ExprKind, col: usize) -> Self {
        let (below, start) = match &kind {
            ExprKind::Neg(a) => (a.depth, col.min(a.start)),
            ExprKind::Bin(_, a, b) => (a.depth.max(b.depth), a.start.min(col)),
            ExprKind::Call(_, args) | ExprKind::List(args) => {
                (args.iter().map(|a| a.depth).max().unwrap_or(0), col)
            }
            _ => (0, col),
        };
        Expr { kind, col, start, depth: below + 1 }
    }
}

/// One statement: `name = expr` or a bare expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Stmt {
    /// `name = value`.
    Assign {
        /// The name assigned.
        name: String,
        /// Its column.
        col: usize,
        /// The value.
        value: Expr,
    },
    /// A bare expression.
    Expr(Expr),
}

/// A whole input: statements separated by `;`; the last one is the result.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    /// The statements, in order (never empty after a successful parse).
    pub stmts: Vec<Stmt>,
}

fn fmt_num(v: f64) -> String {
    // `{:?}` is the shortest text that reads back as the same f64 (1e-7, 0.1, 2.0).
    format!("{v:?}")
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            ExprKind::Num(v) => f.write_str(&fmt_num(*v)),
            ExprKind::Imag(v) => write!(f, "{}i", fmt_num(*v)),
            ExprKind::Str(s) => {
                if s.contains('\'') {
                    write!(f, "\"{s}\"")
                } else {
                    write!(f, "'{s}'")
                }
            }
            ExprKind::Var(n) => f.write_str(n),
            ExprKind::Neg(a) => write!(f, "(-{a})"),
            ExprKind::Bin(op, a, b) => write!(f, "({a} {} {b})", op.symbol()),
            ExprKind::Call(name, args) => {
                write!(f, "{name}(")?;
                for (k, a) in args.iter().enumerate() {
                    if k > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{a}")?;
                }
                f.write_str(")")
            }
            ExprKind::List(items) => {
                f.write_str("[")?;
                for (k, a) in items.iter().enumerate() {
                    if k > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{a}")?;
                }
                f.write_str("]")
            }
        }
    }
}

impl fmt::Display for Program {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, s) in self.stmts.iter().enumerate() {
            if k > 0 {
                f.write_str("; ")?;
            }
            match s {
                Stmt::Assign { name, value, .. } => write!(f, "{name} = {value}")?,
                Stmt::Expr(e) => write!(f, "{e}")?,
            }
        }
        Ok(())
    }
}
