//! Expressions of a lab, parsed once and evaluated for every slider position.

use loopbook_labs::Scalar;
use loopbook_tabular::{NumberError, parse_number};
use sim_core::expr::{Env, Program, Value, eval_program, parse};
use sim_core::{SimError, TransferFunction};

/// A parsed expression and its source, for messages.
#[derive(Debug, Clone)]
pub struct Expr {
    pub src: String,
    program: Program,
}

/// What went wrong with an expression, for the student: the message with a caret under the
/// column when the language knows it.
pub fn explain(src: &str, e: &SimError) -> String {
    match e {
        SimError::Expr(x) => x.render(src),
        other => other.to_string(),
    }
}

impl Expr {
    /// Parses `src`; the error is the rendered message with its caret.
    pub fn parse(src: &str) -> Result<Expr, String> {
        match parse(src) {
            Ok(program) => Ok(Expr { src: src.to_string(), program }),
            Err(e) => Err(e.render(src)),
        }
    }

    /// The value with the variables in `env`.
    pub fn value(&self, env: &Env) -> Result<Value, String> {
        eval_program(&self.program, env).map_err(|e| explain(&self.src, &e))
    }

    /// The value as a system (a number is a static gain).
    pub fn system(&self, env: &Env) -> Result<TransferFunction, String> {
        self.value(env)?.to_system().map_err(|e| e.to_string())
    }

    /// The value as a number; a system is an error that says so.
    pub fn number(&self, env: &Env) -> Result<f64, String> {
        match self.value(env)? {
            Value::Number(x) if x.is_finite() => Ok(x),
            Value::Number(x) => Err(format!("`{}` is {x}, not a finite number", self.src)),
            Value::System(_) => {
                Err(format!("`{}` is a system, but a number is needed here", self.src))
            }
        }
    }
}

/// A scalar field: a literal, or an expression parsed once.
#[derive(Debug, Clone)]
pub enum Num {
    Lit(f64),
    Expr(Box<Expr>),
}

impl Num {
    pub fn new(s: &Scalar) -> Result<Num, String> {
        Ok(match s {
            Scalar::Number(x) => Num::Lit(*x),
            Scalar::Expr(e) => Num::Expr(Box::new(Expr::parse(e)?)),
        })
    }

    pub fn opt(s: &Option<Scalar>) -> Result<Option<Num>, String> {
        s.as_ref().map(Num::new).transpose()
    }

    pub fn get(&self, env: &Env) -> Result<f64, String> {
        match self {
            Num::Lit(x) => Ok(*x),
            Num::Expr(e) => e.number(env),
        }
    }
}

/// A step signal with its three scalars parsed.
#[derive(Debug, Clone)]
pub struct Step {
    pub initial: Num,
    pub final_value: Num,
    pub at: Num,
}

/// A step signal evaluated: `initial` until `at`, then `final_value`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepValues {
    pub initial: f64,
    pub final_value: f64,
    pub at: f64,
}

impl Step {
    pub fn new(s: &Option<loopbook_labs::StepSignal>) -> Result<Step, String> {
        let d = loopbook_labs::StepSignal::default();
        let s = s.as_ref().unwrap_or(&d);
        Ok(Step {
            initial: Num::new(&s.initial)?,
            final_value: Num::new(&s.final_value)?,
            at: Num::new(&s.at)?,
        })
    }

    pub fn get(&self, env: &Env) -> Result<StepValues, String> {
        let v = StepValues {
            initial: self.initial.get(env)?,
            final_value: self.final_value.get(env)?,
            at: self.at.get(env)?,
        };
        if v.at < 0.0 {
            return Err(format!("the step time must not be negative (it is {} s)", v.at));
        }
        Ok(v)
    }
}

/// Reads a number a student typed: a plain number as `loopbook_tabular::parse_number` reads
/// it (`0.0705`, `7.05e-2`, `1e3`, `1 000`, a decimal comma `0,0705`, `1.000,5`; `1,000` is
/// refused as ambiguous, with both readings), or else arithmetic in the expression language
/// (`1/14.5`, `2*pi*3`, and `1/14,5` with one decimal comma).
pub fn parse_answer(text: &str) -> Result<f64, String> {
    let t = text.trim();
    if t.is_empty() {
        return Err("type a number first".into());
    }
    let refused = match parse_number(t) {
        Ok(x) => return Ok(x),
        Err(NumberError::NotANumber) => match decimal_comma(t) {
            Ok(src) => return Expr::parse(&src)?.number(&Env::new()),
            Err(e) => e,
        },
        Err(e) => e,
    };
    Err(format!("{refused}"))
}

/// Arithmetic with one decimal comma (`1/14,5`) as the expression language spells it
/// (`1/14.5`). Left alone where a comma can separate arguments or entries (`max(1,5)`,
/// `[1,5]`), or where there is a point already; refused where it may separate thousands
/// (`2*1,000`), as in a plain answer.
fn decimal_comma(t: &str) -> Result<String, NumberError> {
    let b = t.as_bytes();
    let mut commas = b.iter().enumerate().filter(|p| *p.1 == b',').map(|p| p.0);
    let (Some(i), None) = (commas.next(), commas.next()) else {
        return Ok(t.to_string());
    };
    if b.iter().any(|c| matches!(c, b'(' | b'[' | b'.')) {
        return Ok(t.to_string());
    }
    // The number around the comma: the digits on either side of it.
    let digit = |k: &usize| b.get(*k).is_some_and(u8::is_ascii_digit);
    let start = (0..i).rev().take_while(digit).last().unwrap_or(i);
    let end = (i + 1..b.len()).take_while(digit).last().map_or(i + 1, |k| k + 1);
    if let Some(Err(e @ NumberError::Ambiguous { .. })) = t.get(start..end).map(parse_number) {
        return Err(e);
    }
    Ok(t.replacen(',', ".", 1))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn answers_accept_numbers_commas_and_arithmetic() {
        assert_eq!(parse_answer(" 0.0705 ").unwrap(), 0.0705);
        assert_eq!(parse_answer("7.05e-2").unwrap(), 0.0705);
        assert_eq!(parse_answer("0,0705").unwrap(), 0.0705);
        assert_eq!(parse_answer("1 000").unwrap(), 1000.0);
        assert_eq!(parse_answer("1e3").unwrap(), 1000.0);
        assert_eq!(parse_answer("1000.0").unwrap(), 1000.0);
        assert_eq!(parse_answer("\u{2212}2,5").unwrap(), -2.5);
        assert_eq!(parse_answer("1.000,5").unwrap(), 1000.5);
        let e = parse_answer("1,000").unwrap_err();
        assert!(e.contains("ambiguous") && e.contains("write 1000"), "{e}");
        assert!(parse_answer("1,00,0").unwrap_err().contains("group the digits in threes"));
        assert!((parse_answer("1/14.5").unwrap() - 1.0 / 14.5).abs() < 1e-15);
        assert!((parse_answer("1/14,5").unwrap() - 1.0 / 14.5).abs() < 1e-15);
        assert!((parse_answer("2*pi*3").unwrap() - 6.0 * std::f64::consts::PI).abs() < 1e-12);
        assert!((parse_answer("2*pi*0,5").unwrap() - std::f64::consts::PI).abs() < 1e-12);
        assert!(parse_answer("2*1,000").unwrap_err().contains("ambiguous"));
        assert_eq!(parse_answer("max(1,5)").unwrap(), 5.0);
        assert!(parse_answer("").is_err());
        assert!(parse_answer("abc").is_err());
        assert!(parse_answer("1/s").is_err());
        assert!(parse_answer("1/0").is_err());
    }

    #[test]
    fn parse_errors_carry_a_caret() {
        let e = Expr::parse("feedback(G, 1").unwrap_err();
        assert!(e.contains('^'), "{e}");
        assert!(e.starts_with("feedback(G, 1\n"), "{e}");
    }

    #[test]
    fn scalars_evaluate_with_the_environment() {
        let mut env = Env::new();
        env.insert("u_step".into(), 7.0);
        let n = Num::new(&Scalar::Expr("2*u_step".into())).unwrap();
        assert_eq!(n.get(&env).unwrap(), 14.0);
        assert!(n.get(&Env::new()).is_err());
    }
}
