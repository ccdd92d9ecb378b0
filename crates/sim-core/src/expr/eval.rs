//! Syntax tree → value. Numbers mix with systems (`2*G`, `G + 1`); a number combined with a
//! discrete system takes its sample time.

use num_complex::Complex64;

use super::ast::{BinOp, Expr, ExprKind, Program, Stmt};
use super::names::{self, CONSTANTS, Cost, FUNCTIONS, FunctionDoc};
use super::{Env, ExprError, MAX_ORDER, parse};
use crate::lti::{Domain, TransferFunction};

/// What an expression evaluates to.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A real number (a query such as `overshoot(G)`, or plain arithmetic).
    Number(f64),
    /// A transfer function.
    System(TransferFunction),
}

impl Value {
    /// The value as a system: a number becomes a continuous-time static gain.
    pub fn to_system(&self) -> crate::Result<TransferFunction> {
        match self {
            Value::Number(k) => TransferFunction::gain(*k, Domain::Continuous),
            Value::System(g) => Ok(g.clone()),
        }
    }

    /// The number, if the value is one.
    pub fn as_number(&self) -> Option<f64> {
        match self {
            Value::Number(v) => Some(*v),
            Value::System(_) => None,
        }
    }
}

/// Parses and evaluates `src`, with the parameters in `env`.
pub fn eval(src: &str, env: &Env) -> crate::Result<Value> {
    let program = parse(src)?;
    eval_program(&program, env)
}

/// Evaluates a parsed program (parse once, evaluate for every slider move).
pub fn eval_program(program: &Program, env: &Env) -> crate::Result<Value> {
    let mut ev = Evaluator { env, locals: Locals::default(), work: Work::default() };
    let mut last: Option<(Val, usize)> = None;
    for stmt in &program.stmts {
        match stmt {
            Stmt::Assign { name, col, value } => {
                let v = ev.expr(value)?;
                ev.assign(name, *col, &v)?;
                last = Some((v, value.start));
            }
            Stmt::Expr(e) => last = Some((ev.expr(e)?, e.start)),
        }
    }
    match last {
        Some((Val::Num(v), _)) => Ok(Value::Number(v)),
        Some((Val::Sys(g), _)) => Ok(Value::System(g)),
        Some((Val::Cplx(z), col)) => Err(ExprError::at(
            format!(
                "the result is the complex number {}: a system or a real number is expected (complex poles and zeros go inside zpk, e.g. zpk([], [{0} {}], 1))",
                fmt_c(z),
                fmt_c(z.conj())
            ),
            col,
        )
        .into()),
        Some((Val::List(_), col)) => Err(ExprError::at(
            "the result is a list: wrap it in tf or zpk, e.g. tf([1], [1 2 1])",
            col,
        )
        .into()),
        Some((Val::Str(_), col)) => Err(ExprError::at(
            "the result is text: a system or a number is expected",
            col,
        )
        .into()),
        None => Err(ExprError::at("the expression is empty: type a system, e.g. 1/(s+1)", 0).into()),
    }
}

/// Values inside an evaluation (lists, complex numbers and text exist only as arguments).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Val {
    Num(f64),
    Cplx(Complex64),
    Sys(TransferFunction),
    List(Vec<Complex64>),
    Str(String),
}

impl Val {
    fn kind(&self) -> &'static str {
        match self {
            Val::Num(_) => "a number",
            Val::Cplx(_) => "a complex number",
            Val::Sys(_) => "a system",
            Val::List(_) => "a list [...]",
            Val::Str(_) => "text in quotes",
        }
    }
}

pub(crate) fn complex(z: Complex64) -> Val {
    if z.im == 0.0 { Val::Num(z.re) } else { Val::Cplx(z) }
}

pub(crate) fn fmt_c(z: Complex64) -> String {
    crate::fmt::complex(z)
}

pub(crate) type R<T> = Result<T, ExprError>;

pub(crate) fn sim<T>(r: crate::Result<T>, col: usize) -> R<T> {
    r.map_err(|e| ExprError::from_sim(e, col))
}

pub(crate) fn order(g: &TransferFunction) -> usize {
    g.num_order().max(g.den_order())
}

pub(crate) fn check_order(total: usize, col: usize) -> R<()> {
    if total > MAX_ORDER {
        Err(ExprError::at(
            format!("this would build a model of order {total}; the limit is {MAX_ORDER}"),
            col,
        ))
    } else {
        Ok(())
    }
}

pub(crate) fn finite(v: f64, col: usize, what: &str) -> R<Val> {
    if v.is_finite() {
        Ok(Val::Num(v))
    } else {
        Err(ExprError::at(
            format!("{what} is not a finite number (it overflows or divides by zero)"),
            col,
        ))
    }
}

pub(crate) fn finite_c(z: Complex64, col: usize) -> R<Val> {
    if z.re.is_finite() && z.im.is_finite() {
        Ok(complex(z))
    } else {
        Err(ExprError::at("the result of this operation is not a finite number", col))
    }
}

struct Evaluator<'a> {
    env: &'a Env,
    locals: Locals,
    work: Work,
}

/// The work an evaluation may do, in nanoseconds of native computation (the costs below were
/// fitted to release-build timings; the browser takes about twice as long). An input under the
/// length limit can still ask for a lot: 600 step-response metrics of a 59th-order model took
/// 35 s. Repeated queries are answered from a cache (the same call on the same values is
/// computed once), and every call of a built-in is charged its cost before it runs; an
/// evaluation that would go over the budget stops with an error that says so. 0.3 s allows one
/// step metric of a model of the largest order (100, about 0.22 s) and some 250 of a
/// fifth-order model.
pub const WORK_BUDGET: u64 = 300_000_000;

/// The remaining budget, and the results of the expensive calls made so far.
struct Work {
    left: u64,
    cache: Vec<(&'static str, Vec<Val>, Val)>,
}

impl Default for Work {
    fn default() -> Self {
        Work { left: WORK_BUDGET, cache: Vec::new() }
    }
}

/// Calls cheaper than this are not cached (looking them up would cost more than redoing them).
const CACHE_ABOVE: u64 = 20_000;

/// A rough operation count for a built-in call, from the orders of its system arguments.
fn cost(kind: Cost, args: &[Arg]) -> u64 {
    let n = args
        .iter()
        .map(|a| match &a.val {
            Val::Sys(g) => order(g) as u64,
            Val::List(l) => l.len() as u64,
            _ => 0,
        })
        .max()
        .unwrap_or(0)
        .max(1);
    match kind {
        // A step response to the settling band: an automatic window checked on the response
        // and 20 000 samples for the metrics, each sample an n×n product (0.62 ms and 21.7 µs
        // per n², measured at orders 5 and 20).
        Cost::StepMetric => 620_000 + 21_700 * n * n + 200 * n * n * n,
        // Root finding on polynomials of degree up to 2n.
        Cost::Margins => 20_000 + 160 * n * n * n,
        Cost::Roots => 5_000 + 40 * n * n * n,
        Cost::Discretise => 20_000 + 100 * n * n * n,
        Cost::Cheap => 200 + 4 * n * n,
    }
}

/// The names a program gives with `=`, sorted by name. A program has a handful of them: a
/// sorted vector looks them up as fast as a `BTreeMap` and keeps one more instantiation of the
/// B-tree code (several kilobytes) out of the page's wasm module.
#[derive(Default)]
struct Locals(Vec<(String, Val)>);

impl Locals {
    fn get(&self, name: &str) -> Option<&Val> {
        let i = self.0.binary_search_by(|(k, _)| k.as_str().cmp(name)).ok()?;
        self.0.get(i).map(|(_, v)| v)
    }

    fn insert(&mut self, name: &str, value: Val) {
        match self.0.binary_search_by(|(k, _)| k.as_str().cmp(name)) {
            Ok(i) => {
                if let Some(slot) = self.0.get_mut(i) {
                    slot.1 = value;
                }
            }
            Err(i) => self.0.insert(i, (name.to_owned(), value)),
        }
    }

    fn keys(&self) -> impl Iterator<Item = &str> {
        self.0.iter().map(|(k, _)| k.as_str())
    }
}

/// An evaluated argument and where it was typed.
pub(crate) struct Arg {
    pub(crate) val: Val,
    pub(crate) col: usize,
}

/// A system argument: a number stays a gain until it meets a system, so that it takes that
/// system's domain.
#[derive(Debug, Clone)]
pub(crate) enum SysArg {
    Gain(f64),
    Sys(TransferFunction),
}

impl SysArg {
    pub(crate) fn domain(&self) -> Option<Domain> {
        match self {
            SysArg::Gain(_) => None,
            SysArg::Sys(g) => Some(g.domain()),
        }
    }

    pub(crate) fn order(&self) -> usize {
        match self {
            SysArg::Gain(_) => 0,
            SysArg::Sys(g) => order(g),
        }
    }

    pub(crate) fn into_tf(self, domain: Option<Domain>, col: usize) -> R<TransferFunction> {
        match self {
            SysArg::Sys(g) => Ok(g),
            SysArg::Gain(k) => {
                sim(TransferFunction::gain(k, domain.unwrap_or(Domain::Continuous)), col)
            }
        }
    }
}

/// Two operands in one domain.
pub(crate) fn pair(a: SysArg, b: SysArg, col: usize) -> R<(TransferFunction, TransferFunction)> {
    let d = a.domain().or(b.domain());
    Ok((a.into_tf(d, col)?, b.into_tf(d, col)?))
}

pub(crate) struct Call {
    pub(crate) doc: &'static FunctionDoc,
    pub(crate) args: Vec<Arg>,
    pub(crate) col: usize,
}

impl Call {
    pub(crate) fn arg(&self, i: usize) -> Option<&Arg> {
        self.args.get(i)
    }

    pub(crate) fn param(&self, i: usize) -> &'static str {
        self.doc.params.get(i).or(self.doc.params.last()).copied().unwrap_or("x")
    }

    pub(crate) fn type_error(&self, i: usize, expected: &str) -> ExprError {
        let (kind, col) = self.arg(i).map_or(("missing", self.col), |a| (a.val.kind(), a.col));
        ExprError::at(
            format!(
                "`{}` (argument {} of {}) must be {expected}, but it is {kind}; {} takes {}, e.g. {}",
                self.param(i),
                i + 1,
                self.doc.name,
                self.doc.name,
                self.doc.signature(),
                self.doc.example
            ),
            col,
        )
    }

    pub(crate) fn num(&self, i: usize) -> R<f64> {
        match self.arg(i).map(|a| &a.val) {
            Some(Val::Num(v)) => Ok(*v),
            _ => Err(self.type_error(i, "a number")),
        }
    }

    pub(crate) fn opt_num(&self, i: usize, default: f64) -> R<f64> {
        if self.args.len() > i { self.num(i) } else { Ok(default) }
    }

    pub(crate) fn sys(&self, i: usize) -> R<SysArg> {
        match self.arg(i).map(|a| &a.val) {
            Some(Val::Num(v)) => Ok(SysArg::Gain(*v)),
            Some(Val::Sys(g)) => Ok(SysArg::Sys(g.clone())),
            _ => Err(self.type_error(i, "a system (or a number, for a gain)")),
        }
    }

    /// A system on its own (a number is a continuous-time gain).
    pub(crate) fn system(&self, i: usize) -> R<TransferFunction> {
        self.sys(i)?.into_tf(None, self.col)
    }

    pub(crate) fn roots(&self, i: usize) -> R<Vec<Complex64>> {
        match self.arg(i).map(|a| &a.val) {
            Some(Val::List(v)) => {
                if v.len() > MAX_ORDER {
                    return Err(ExprError::at(
                        format!("this list has {} entries; the limit is {MAX_ORDER}", v.len()),
                        self.arg(i).map_or(self.col, |a| a.col),
                    ));
                }
                Ok(v.clone())
            }
            Some(Val::Num(v)) => Ok(vec![Complex64::new(*v, 0.0)]),
            Some(Val::Cplx(z)) => Ok(vec![*z]),
            _ => Err(self.type_error(i, "a list of numbers such as [-1 -2]")),
        }
    }

    pub(crate) fn coefficients(&self, i: usize) -> R<Vec<f64>> {
        let col = self.arg(i).map_or(self.col, |a| a.col);
        let v = self.roots(i)?;
        if v.len() > MAX_ORDER + 1 {
            return Err(ExprError::at(
                format!("this list has {} coefficients; the limit is {}", v.len(), MAX_ORDER + 1),
                col,
            ));
        }
        if let Some(z) = v.iter().find(|z| z.im != 0.0) {
            return Err(ExprError::at(
                format!(
                    "coefficients must be real, but {} is complex; complex poles and zeros go in zpk, e.g. zpk([], [-2+4i -2-4i], 20)",
                    fmt_c(*z)
                ),
                col,
            ));
        }
        Ok(v.iter().map(|z| z.re).collect())
    }

    pub(crate) fn text(&self, i: usize) -> R<String> {
        match self.arg(i).map(|a| &a.val) {
            Some(Val::Str(s)) => Ok(s.clone()),
            _ => Err(self.type_error(i, "text in quotes such as 'zoh'")),
        }
    }
}

impl Evaluator<'_> {
    fn known_names(&self) -> Vec<&str> {
        let mut v: Vec<&str> = FUNCTIONS.iter().map(|d| d.name).collect();
        v.extend(CONSTANTS.iter().copied());
        v.extend(self.env.keys().map(String::as_str));
        v.extend(self.locals.keys());
        v
    }

    fn unknown(&self, name: &str, col: usize, as_function: bool) -> ExprError {
        let what = if as_function { "unknown function" } else { "unknown name" };
        let mut msg = format!("{what} `{name}`");
        if let Some(hint) = names::known_hint(name) {
            msg.push_str(": ");
            msg.push_str(hint);
        } else {
            let names = if as_function {
                FUNCTIONS.iter().map(|d| d.name).collect()
            } else {
                self.known_names()
            };
            match names::closest(name, names) {
                Some(best) => msg.push_str(&format!("; did you mean `{best}`?")),
                None if as_function => {
                    msg.push_str("; see the list of functions in the expression-language reference")
                }
                None => msg.push_str(&format!(
                    "; define it first, e.g. {name} = 1/(s+1); ... (names are case-sensitive)"
                )),
            }
        }
        ExprError::at(msg, col)
    }

    fn lookup(&self, name: &str, col: usize) -> R<Val> {
        if let Some(v) = self.locals.get(name) {
            return Ok(v.clone());
        }
        match name {
            "s" => return Ok(Val::Sys(TransferFunction::s())),
            "pi" => return Ok(Val::Num(std::f64::consts::PI)),
            _ => {}
        }
        if let Some(&v) = self.env.get(name) {
            if !v.is_finite() {
                return Err(ExprError::at(
                    format!(
                        "the parameter `{name}` is {}, not a finite number",
                        crate::fmt::num(v)
                    ),
                    col,
                ));
            }
            return Ok(Val::Num(v));
        }
        if let Some(doc) = names::lookup(name) {
            return Err(ExprError::at(
                format!("`{name}` is a function: call it with arguments, e.g. {}", doc.example),
                col,
            ));
        }
        Err(self.unknown(name, col, false))
    }

    fn assign(&mut self, name: &str, col: usize, v: &Val) -> R<()> {
        if name == "s" {
            // MATLAB's `s = tf('s')` is harmless: it gives s its usual meaning.
            if *v == Val::Sys(TransferFunction::s()) {
                return Ok(());
            }
            return Err(ExprError::at(
                "`s` is the Laplace variable and cannot be given another value; choose another name, e.g. G",
                col,
            ));
        }
        if name == "pi" {
            return Err(ExprError::at("`pi` is the constant 3.14159…; choose another name", col));
        }
        if names::lookup(name).is_some() {
            return Err(ExprError::at(
                format!("`{name}` is the name of a function; choose another name, e.g. G"),
                col,
            ));
        }
        self.locals.insert(name, v.clone());
        Ok(())
    }

    fn expr(&mut self, e: &Expr) -> R<Val> {
        match &e.kind {
            ExprKind::Num(v) => Ok(Val::Num(*v)),
            ExprKind::Imag(v) => Ok(complex(Complex64::new(0.0, *v))),
            ExprKind::Str(s) => Ok(Val::Str(s.clone())),
            ExprKind::Var(n) => self.lookup(n, e.col),
            ExprKind::Neg(a) => {
                let v = self.expr(a)?;
                neg(v, e.col)
            }
            ExprKind::Bin(op, a, b) => {
                let x = self.expr(a)?;
                let y = self.expr(b)?;
                binop(*op, x, y, e.col, a.start, b.start)
            }
            ExprKind::Call(name, args) => self.call(name, args, e.col),
            ExprKind::List(items) => {
                let mut out = Vec::with_capacity(items.len());
                for it in items {
                    match self.expr(it)? {
                        Val::Num(v) => out.push(Complex64::new(v, 0.0)),
                        Val::Cplx(z) => out.push(z),
                        other => {
                            return Err(ExprError::at(
                                format!(
                                    "entries of a list must be numbers, but this one is {}; e.g. tf([K], [tau 1])",
                                    other.kind()
                                ),
                                it.start,
                            ));
                        }
                    }
                }
                Ok(Val::List(out))
            }
        }
    }

    fn call(&mut self, name: &str, args: &[Expr], col: usize) -> R<Val> {
        let Some(doc) = names::lookup(name) else {
            if let Some(v) = self.locals.get(name) {
                return Err(ExprError::at(
                    format!(
                        "`{name}` is {}, not a function: to multiply, write {name}*(...)",
                        v.kind()
                    ),
                    col,
                ));
            }
            if self.env.contains_key(name) {
                return Err(ExprError::at(
                    format!(
                        "`{name}` is a parameter, not a function: to multiply, write {name}*(...)"
                    ),
                    col,
                ));
            }
            if name == "s" {
                return Err(ExprError::at(
                    "`s` is the Laplace variable, not a function: to multiply, write s*(...)",
                    col,
                ));
            }
            return Err(self.unknown(name, col, true));
        };
        let n = args.len();
        if n < doc.required || n > doc.max_args() {
            let takes = match (doc.required, doc.max_args()) {
                (a, b) if a == b => format!("{a} argument{}", if a == 1 { "" } else { "s" }),
                (a, usize::MAX) => {
                    format!("at least {a} argument{}", if a == 1 { "" } else { "s" })
                }
                (a, b) => format!("{a} to {b} arguments"),
            };
            return Err(ExprError::at(
                format!(
                    "{name} takes {takes}, {}, but was given {n}; e.g. {}",
                    doc.signature(),
                    doc.example
                ),
                col,
            ));
        }
        let mut vals = Vec::with_capacity(n);
        for a in args {
            vals.push(Arg { val: self.expr(a)?, col: a.start });
        }
        let units = cost(doc.cost, &vals);
        if units >= CACHE_ABOVE
            && let Some((_, _, v)) = self.work.cache.iter().find(|(n, a, _)| {
                *n == doc.name
                    && a.len() == vals.len()
                    && a.iter().zip(&vals).all(|(x, y)| *x == y.val)
            })
        {
            return Ok(v.clone());
        }
        if units > self.work.left {
            return Err(ExprError::at(
                format!(
                    "this expression asks for more computation than a page can do at once ({name} of a model of order {} is one call too many): compute fewer queries per expression, or of lower-order models",
                    vals.iter()
                        .filter_map(|a| match &a.val {
                            Val::Sys(g) => Some(order(g)),
                            _ => None,
                        })
                        .max()
                        .unwrap_or(0)
                ),
                col,
            ));
        }
        self.work.left -= units;
        let key: Vec<Val> = if units >= CACHE_ABOVE {
            vals.iter().map(|a| a.val.clone()).collect()
        } else {
            Vec::new()
        };
        let c = Call { doc, args: vals, col };
        let out = (c.doc.imp.0)(&c)?;
        if units >= CACHE_ABOVE {
            self.work.cache.push((doc.name, key, out.clone()));
        }
        Ok(out)
    }
}

fn neg(v: Val, col: usize) -> R<Val> {
    match v {
        Val::Num(x) => Ok(Val::Num(-x)),
        Val::Cplx(z) => Ok(complex(-z)),
        Val::Sys(g) => Ok(Val::Sys(g.neg())),
        other => Err(ExprError::at(format!("cannot negate {}", other.kind()), col)),
    }
}

fn operand_error(op: BinOp, v: &Val, col: usize) -> ExprError {
    let hint = match v {
        Val::List(_) => "; a list [...] is only an argument of tf or zpk, e.g. tf([1], [1 2])",
        Val::Str(_) => "; text in quotes is only the c2d method, e.g. c2d(G, 0.01, 'tustin')",
        Val::Cplx(_) => "; complex poles and zeros go in zpk, e.g. zpk([], [-2+4i -2-4i], 20)",
        _ => "",
    };
    ExprError::at(format!("`{}` cannot be applied to {}{hint}", op.symbol(), v.kind()), col)
}

fn binop(op: BinOp, x: Val, y: Val, col: usize, xcol: usize, ycol: usize) -> R<Val> {
    match (x, y) {
        (Val::Num(a), Val::Num(b)) => num_op(op, a, b, col),
        (Val::Num(a), Val::Cplx(b)) => cplx_op(op, Complex64::new(a, 0.0), b, col),
        (Val::Cplx(a), Val::Num(b)) => cplx_op(op, a, Complex64::new(b, 0.0), col),
        (Val::Cplx(a), Val::Cplx(b)) => cplx_op(op, a, b, col),
        (Val::Sys(g), Val::Num(k)) => sys_op(op, SysArg::Sys(g), SysArg::Gain(k), col, ycol),
        (Val::Num(k), Val::Sys(g)) => sys_op(op, SysArg::Gain(k), SysArg::Sys(g), col, ycol),
        (Val::Sys(g), Val::Sys(h)) => sys_op(op, SysArg::Sys(g), SysArg::Sys(h), col, ycol),
        (x, y) => {
            // Blame a list or text first, then the complex number next to a system.
            let odd = |v: &Val| matches!(v, Val::List(_) | Val::Str(_));
            if odd(&x) || (!odd(&y) && matches!(x, Val::Cplx(_))) {
                Err(operand_error(op, &x, xcol))
            } else {
                Err(operand_error(op, &y, ycol))
            }
        }
    }
}

fn num_op(op: BinOp, a: f64, b: f64, col: usize) -> R<Val> {
    match op {
        BinOp::Add => finite(a + b, col, "the sum"),
        BinOp::Sub => finite(a - b, col, "the difference"),
        BinOp::Mul => finite(a * b, col, "the product"),
        BinOp::Div => {
            if b == 0.0 {
                return Err(ExprError::at("division by zero", col));
            }
            finite(a / b, col, "the quotient")
        }
        BinOp::Pow => {
            if a < 0.0 && b.fract() != 0.0 {
                return Err(ExprError::at(
                    format!(
                        "a negative number to a fractional power is not real: ({})^{}",
                        crate::fmt::num(a),
                        crate::fmt::num(b)
                    ),
                    col,
                ));
            }
            if a == 0.0 && b < 0.0 {
                return Err(ExprError::at("0 to a negative power is infinite", col));
            }
            finite(a.powf(b), col, "the power")
        }
    }
}

fn cplx_op(op: BinOp, a: Complex64, b: Complex64, col: usize) -> R<Val> {
    let r = match op {
        BinOp::Add => a + b,
        BinOp::Sub => a - b,
        BinOp::Mul => a * b,
        BinOp::Div => {
            if b.norm() == 0.0 {
                return Err(ExprError::at("division by zero", col));
            }
            a / b
        }
        BinOp::Pow => {
            if b.im == 0.0 && b.re.fract() == 0.0 && b.re.abs() <= 1024.0 {
                if a.norm() == 0.0 && b.re < 0.0 {
                    return Err(ExprError::at("0 to a negative power is infinite", col));
                }
                #[allow(clippy::cast_possible_truncation)]
                a.powi(b.re as i32)
            } else {
                return Err(ExprError::at(
                    "a complex number can only be raised to a whole-number power",
                    col,
                ));
            }
        }
    };
    finite_c(r, col)
}

fn sys_op(op: BinOp, a: SysArg, b: SysArg, col: usize, exp_col: usize) -> R<Val> {
    if op == BinOp::Pow {
        let SysArg::Sys(g) = a else {
            return Err(ExprError::at(
                "the exponent must be a number, not a system: e.g. s^2 or (s+1)^-1",
                exp_col,
            ));
        };
        let SysArg::Gain(n) = b else {
            return Err(ExprError::at(
                "the exponent must be a number, not a system: e.g. s^2 or (s+1)^-1",
                exp_col,
            ));
        };
        if n.fract() != 0.0 {
            return Err(ExprError::at(
                format!(
                    "the power of a system must be a whole number, e.g. s^2 or (s+1)^-1; {n} is not (a fractional power of s is not a rational transfer function)"
                ),
                exp_col,
            ));
        }
        if n.abs() > 64.0 {
            return Err(ExprError::at(
                format!("the power {n} is too large: use a power between -64 and 64"),
                exp_col,
            ));
        }
        #[allow(clippy::cast_possible_truncation)]
        let n = n as i32;
        check_order(order(&g).saturating_mul(n.unsigned_abs() as usize), col)?;
        return sim(g.powi(n), col).map(Val::Sys);
    }
    check_order(a.order() + b.order(), col)?;
    let (g, h) = pair(a, b, col)?;
    let r = match op {
        BinOp::Add => g.add(&h),
        BinOp::Sub => g.sub(&h),
        BinOp::Mul => g.mul(&h),
        BinOp::Div => {
            if h.num().iter().all(|c| *c == 0.0) {
                return Err(ExprError::at("division by zero: the divisor is 0", col));
            }
            g.div(&h)
        }
        BinOp::Pow => return Err(ExprError::at("unreachable power", col)),
    };
    sim(r, col).map(Val::Sys)
}
