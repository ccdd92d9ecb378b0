//! Expressions compiled for repeated numeric evaluation: the right-hand sides of a block
//! model's `ode` equations, which the integrator evaluates thousands of times per simulation.
//!
//! [`eval_program`](super::eval_program) interprets the whole language (systems, complex
//! numbers, a work budget, messages that point at a column) and looks every name up in a map;
//! for `v` or `-5/7*g*sin(alpha)` that is some microseconds per call. A [`NumericProgram`] is
//! the same tree with each name resolved once to a slot of a slice of values and only real
//! arithmetic and the real functions left, so an evaluation is a walk over a few nodes.
//! Anything else (a system, a complex literal, an assignment, an unknown name or function) does
//! not compile, and the caller keeps the interpreter for it. Where the interpreter refuses a
//! value (division by zero, a square root of a negative number, a result that is not finite),
//! the compiled program gives NaN, which the caller treats as the interpreter's refusal.

use super::ast::{BinOp, Expr, ExprKind, Program, Stmt};

#[derive(Debug, Clone)]
enum Node {
    Const(f64),
    Slot(usize),
    Neg(Box<Node>),
    Bin(BinOp, Box<Node>, Box<Node>),
    Fn1(fn(f64) -> f64, Box<Node>),
    Atan2(Box<Node>, Box<Node>),
    Min(Vec<Node>),
    Max(Vec<Node>),
}

/// A one-expression program over named real values, compiled to slots (see the module doc).
#[derive(Debug, Clone)]
pub struct NumericProgram {
    root: Node,
}

fn function(name: &str) -> Option<fn(f64) -> f64> {
    Some(match name {
        "sqrt" => f64::sqrt,
        "exp" => f64::exp,
        "ln" | "log" => f64::ln,
        "log10" => f64::log10,
        "abs" => f64::abs,
        "sin" => f64::sin,
        "cos" => f64::cos,
        "tan" => f64::tan,
        "asin" => f64::asin,
        "acos" => f64::acos,
        "atan" => f64::atan,
        _ => return None,
    })
}

fn compile(e: &Expr, names: &[&str]) -> Option<Node> {
    Some(match &e.kind {
        ExprKind::Num(v) => Node::Const(*v),
        // The last of a repeated name, as a map filled in the same order keeps it.
        ExprKind::Var(name) => match names.iter().rposition(|n| n == name) {
            Some(k) => Node::Slot(k),
            None if name == "pi" => Node::Const(std::f64::consts::PI),
            None => return None,
        },
        ExprKind::Neg(a) => Node::Neg(Box::new(compile(a, names)?)),
        ExprKind::Bin(op, a, b) => {
            Node::Bin(*op, Box::new(compile(a, names)?), Box::new(compile(b, names)?))
        }
        ExprKind::Call(name, args) => {
            let args: Vec<Node> = args.iter().map(|a| compile(a, names)).collect::<Option<_>>()?;
            match (name.as_str(), args.len()) {
                ("min", 1..) => Node::Min(args),
                ("max", 1..) => Node::Max(args),
                ("atan2", 2) => {
                    let mut it = args.into_iter();
                    Node::Atan2(Box::new(it.next()?), Box::new(it.next()?))
                }
                (f, 1) => Node::Fn1(function(f)?, Box::new(args.into_iter().next()?)),
                _ => return None,
            }
        }
        ExprKind::Imag(_) | ExprKind::Str(_) | ExprKind::List(_) => return None,
    })
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

fn eval(n: &Node, slots: &[f64]) -> Option<f64> {
    match n {
        Node::Const(v) => Some(*v),
        Node::Slot(k) => slots.get(*k).copied(),
        Node::Neg(a) => Some(-eval(a, slots)?),
        Node::Bin(op, a, b) => {
            let (x, y) = (eval(a, slots)?, eval(b, slots)?);
            finite(match op {
                BinOp::Add => x + y,
                BinOp::Sub => x - y,
                BinOp::Mul => x * y,
                // As the interpreter: no division by zero, no negative base to a fractional power.
                BinOp::Div if y == 0.0 => return None,
                BinOp::Div => x / y,
                BinOp::Pow if x < 0.0 && y.fract() != 0.0 => return None,
                BinOp::Pow => x.powf(y),
            })
        }
        Node::Fn1(f, a) => finite(f(eval(a, slots)?)),
        Node::Atan2(y, x) => finite(eval(y, slots)?.atan2(eval(x, slots)?)),
        Node::Min(args) | Node::Max(args) => {
            let max = matches!(n, Node::Max(_));
            let mut best: Option<f64> = None;
            for a in args {
                let v = eval(a, slots)?;
                best = Some(match best {
                    None => v,
                    Some(b) if max => b.max(v),
                    Some(b) => b.min(v),
                });
            }
            best
        }
    }
}

impl NumericProgram {
    /// Compiles `program` over the values named `names` (slot `k` is `names[k]`; of a name given
    /// twice, the later slot); `None` when
    /// the program is more than one real expression of those names.
    pub fn compile(program: &Program, names: &[&str]) -> Option<NumericProgram> {
        match program.stmts.as_slice() {
            [Stmt::Expr(e)] => Some(NumericProgram { root: compile(e, names)? }),
            _ => None,
        }
    }

    /// The value with `slots[k]` for `names[k]`; NaN where the interpreter would refuse.
    pub fn eval(&self, slots: &[f64]) -> f64 {
        eval(&self.root, slots).unwrap_or(f64::NAN)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::float_cmp, clippy::panic)]
    use super::*;
    use crate::expr::{Env, Value, eval_program, parse};

    /// The compiled program gives what the interpreter gives, bit for bit, on a grid of values,
    /// and NaN exactly where the interpreter refuses.
    #[test]
    fn compiled_programs_agree_with_the_interpreter() {
        let sources = [
            "v",
            "-5/7*g*sin(max(-a, min(a, 4*r + 2*v)))",
            "(m*r*(0.1*cos(2*t))^2 - m*g*sin(alpha))/(0.4*m + m)",
            "sqrt(r) + ln(v) - log10(g) + exp(-t) + abs(r - v)",
            "atan2(r, v) + atan(r) + tan(v) + asin(0.1*r) + acos(0.1*v)",
            "r^v + 1/r - 2^-t + pi*r",
            "min(r) + max(r, v, t)",
        ];
        let names = ["g", "a", "m", "alpha", "t", "r", "v"];
        let grid = [-2.0, -0.5, 0.0, 0.3, 1.0, 2.5];
        for src in sources {
            let p = parse(src).unwrap();
            let fast = NumericProgram::compile(&p, &names).unwrap_or_else(|| panic!("{src}"));
            for &r in &grid {
                for &v in &grid {
                    let slots = [9.81, 0.25, 0.111, 0.05, 0.7, r, v];
                    let env: Env = names.iter().map(|n| n.to_string()).zip(slots).collect();
                    let slow = match eval_program(&p, &env) {
                        Ok(Value::Number(x)) => x,
                        _ => f64::NAN,
                    };
                    let got = fast.eval(&slots);
                    assert!(
                        got == slow || (got.is_nan() && slow.is_nan()),
                        "{src} at r = {r}, v = {v}: {got} vs {slow}"
                    );
                }
            }
        }
    }

    #[test]
    fn what_is_not_a_real_expression_of_the_names_does_not_compile() {
        for src in ["1/(s + 1)", "2i", "x = 1; x", "unknown + 1", "dcgain(1/(s+1))", "[1 2]"] {
            let p = parse(src).unwrap();
            assert!(NumericProgram::compile(&p, &["r", "v"]).is_none(), "{src}");
        }
    }
}
