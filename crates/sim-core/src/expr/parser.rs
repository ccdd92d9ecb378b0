//! Tokens → syntax tree, by recursive descent with a depth limit.
//!
//! ```text
//! program  := stmt (';' stmt)* ';'?
//! stmt     := NAME '=' expr | expr
//! expr     := term (('+' | '-') term)*
//! term     := unary (('*' | '/') unary)*
//! unary    := ('-' | '+') unary | power
//! power    := primary ('^' exponent)*          (left to right, as in MATLAB)
//! exponent := ('-' | '+') exponent | primary
//! primary  := NUMBER | IMAG | TEXT | NAME | NAME '(' args? ')' | '(' expr ')' | '[' list? ']'
//! args     := expr (',' expr)*
//! list     := expr ((',' | spaces) expr)*
//! ```
//! `^` binds tighter than unary minus, so `-s^2` is `-(s^2)`, as in MATLAB.

use super::ast::{BinOp, Expr, ExprKind, Program, Stmt};
use super::lexer::{Tok, Token, lex};
use super::{ExprError, MAX_DEPTH, MAX_LEN};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ctx {
    Paren,
    Bracket,
}

struct Parser {
    toks: Vec<Token>,
    pos: usize,
    depth: usize,
    ctx: Vec<Ctx>,
}

/// Parses a whole input.
pub fn parse(src: &str) -> Result<Program, ExprError> {
    let n = src.chars().count();
    if n > MAX_LEN {
        return Err(ExprError::at(
            format!("the input is too long ({n} characters; the limit is {MAX_LEN})"),
            MAX_LEN,
        ));
    }
    let toks = lex(src)?;
    let mut p = Parser { toks, pos: 0, depth: 0, ctx: Vec::new() };
    p.program()
}

fn err(message: impl Into<String>, col: usize) -> ExprError {
    ExprError::at(message, col)
}

impl Parser {
    fn peek(&self) -> &Token {
        // The token list always ends with Eof and `pos` never moves past it.
        self.toks.get(self.pos).or_else(|| self.toks.last()).unwrap_or(&EOF)
    }

    fn peek_at(&self, k: usize) -> &Tok {
        self.toks.get(self.pos + k).map_or(&Tok::Eof, |t| &t.tok)
    }

    fn bump(&mut self) -> Token {
        let t = self.peek().clone();
        if t.tok != Tok::Eof {
            self.pos += 1;
        }
        t
    }

    fn enter(&mut self, col: usize) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH { Err(depth_error(col)) } else { Ok(()) }
    }

    fn leave(&mut self) {
        self.depth = self.depth.saturating_sub(1);
    }

    fn check_height(e: Expr) -> Result<Expr, ExprError> {
        if e.depth > MAX_DEPTH { Err(height_error(e.col)) } else { Ok(e) }
    }
}

#[cold]
#[inline(never)]
fn depth_error(col: usize) -> ExprError {
    err(format!("the expression is nested too deeply (more than {MAX_DEPTH} levels)"), col)
}

#[cold]
#[inline(never)]
fn height_error(col: usize) -> ExprError {
    err(
        format!(
            "the expression is too long or nested too deeply (more than {MAX_DEPTH} operations in a row); split it with named parts, e.g. G = ...; H = ...; G*H"
        ),
        col,
    )
}

impl Parser {
    fn program(&mut self) -> Result<Program, ExprError> {
        let mut stmts = Vec::new();
        loop {
            while self.peek().tok == Tok::Semi {
                self.bump();
            }
            if self.peek().tok == Tok::Eof {
                break;
            }
            stmts.push(self.stmt()?);
            let t = self.peek().clone();
            match t.tok {
                Tok::Semi | Tok::Eof => {}
                Tok::Comma => {
                    return Err(err(
                        "separate statements with `;`, not `,` (commas separate function arguments)",
                        t.col,
                    ));
                }
                Tok::Assign => {
                    return Err(err(
                        "`=` can only give a name to a value at the start of a statement, e.g. G = 1/(s+1)",
                        t.col,
                    ));
                }
                Tok::RParen => {
                    return Err(err("this `)` has no matching `(`", t.col));
                }
                Tok::RBracket => {
                    return Err(err("this `]` has no matching `[`", t.col));
                }
                _ => return Err(missing_operator(&t)),
            }
        }
        if stmts.is_empty() {
            return Err(err("the expression is empty: type a system, e.g. 1/(s+1)", 0));
        }
        Ok(Program { stmts })
    }

    fn stmt(&mut self) -> Result<Stmt, ExprError> {
        if let (Tok::Ident(name), Tok::Assign) = (&self.peek().tok, self.peek_at(1)) {
            let name = name.clone();
            let col = self.peek().col;
            self.bump();
            self.bump();
            if matches!(self.peek().tok, Tok::Semi | Tok::Eof) {
                return Err(err(
                    format!("`{name} =` needs a value after the `=`, e.g. {name} = 1/(s+1)"),
                    self.peek().col,
                ));
            }
            let value = self.expr()?;
            return Ok(Stmt::Assign { name, col, value });
        }
        Ok(Stmt::Expr(self.expr()?))
    }

    /// In a list, `[1 -2]` is two entries: a `+`/`-` with space before and none after starts a
    /// new entry instead of continuing the sum (MATLAB's rule).
    fn starts_new_entry(&self, t: &Token) -> bool {
        self.ctx.last() == Some(&Ctx::Bracket)
            && matches!(t.tok, Tok::Plus | Tok::Minus)
            && t.space_before
            && !t.space_after
    }

    /// The binary operator at the cursor and its binding power (`^` > `* /` > `+ -`).
    fn infix(&self) -> Option<(BinOp, u8)> {
        let t = self.peek();
        let r = match t.tok {
            Tok::Plus => (BinOp::Add, 10),
            Tok::Minus => (BinOp::Sub, 10),
            Tok::Star => (BinOp::Mul, 20),
            Tok::Slash => (BinOp::Div, 20),
            Tok::Caret => (BinOp::Pow, 30),
            _ => return None,
        };
        if r.1 == 10 && self.starts_new_entry(t) {
            return None;
        }
        Some(r)
    }

    fn expr(&mut self) -> Result<Expr, ExprError> {
        self.expr_bp(0)
    }

    /// Precedence climbing: an operand, then every operator that binds tighter than `min_bp`
    /// (left to right). A leading sign applies to what follows up to the next `*`, `/`, `+` or
    /// `-`, so `-s^2` is `-(s^2)` and `-a*b` is `(-a)*b`, as in MATLAB. The frames are kept
    /// small (errors are built in cold helpers) so that the depth limit, not the stack, ends
    /// deep input.
    fn expr_bp(&mut self, min_bp: u8) -> Result<Expr, ExprError> {
        let col = self.peek().col;
        self.enter(col)?;
        let mut lhs = match self.peek().tok {
            Tok::Minus | Tok::Plus => {
                let neg = self.peek().tok == Tok::Minus;
                self.bump_only();
                let inner = self.expr_bp(25)?;
                if neg {
                    Self::check_height(Expr::node(ExprKind::Neg(Box::new(inner)), col))?
                } else {
                    inner
                }
            }
            _ => self.primary()?,
        };
        while let Some((op, bp)) = self.infix() {
            if bp <= min_bp {
                break;
            }
            let op_col = self.peek().col;
            self.bump_only();
            let rhs = if op == BinOp::Pow { self.exponent()? } else { self.expr_bp(bp)? };
            lhs = Self::check_height(Expr::node(
                ExprKind::Bin(op, Box::new(lhs), Box::new(rhs)),
                op_col,
            ))?;
        }
        self.leave();
        Ok(lhs)
    }

    /// The right side of `^`: signs, then one operand (`2^-1`, `s^2`, `(s+1)^(n+1)`).
    fn exponent(&mut self) -> Result<Expr, ExprError> {
        let col = self.peek().col;
        match self.peek().tok {
            Tok::Minus | Tok::Plus => {
                let neg = self.peek().tok == Tok::Minus;
                self.enter(col)?;
                self.bump_only();
                let inner = self.exponent()?;
                self.leave();
                if neg {
                    Self::check_height(Expr::node(ExprKind::Neg(Box::new(inner)), col))
                } else {
                    Ok(inner)
                }
            }
            _ => self.primary(),
        }
    }

    fn bump_only(&mut self) {
        if self.peek().tok != Tok::Eof {
            self.pos += 1;
        }
    }

    fn primary(&mut self) -> Result<Expr, ExprError> {
        let col = self.peek().col;
        let kind = match &self.peek().tok {
            Tok::Num(v) => ExprKind::Num(*v),
            Tok::Imag(v) => ExprKind::Imag(*v),
            Tok::Str(s) => ExprKind::Str(s.clone()),
            Tok::Ident(n) => ExprKind::Var(n.clone()),
            Tok::LParen => {
                self.bump_only();
                return self.paren(col);
            }
            Tok::LBracket => {
                self.bump_only();
                return self.bracket(col);
            }
            _ => return Err(expected_operand(self.peek())),
        };
        self.bump_only();
        match kind {
            ExprKind::Var(name) if self.peek().tok == Tok::LParen => {
                let open = self.peek().col;
                self.bump_only();
                self.call(name, col, open)
            }
            kind => Ok(Expr::leaf(kind, col)),
        }
    }

    fn paren(&mut self, open: usize) -> Result<Expr, ExprError> {
        if self.peek().tok == Tok::RParen {
            return Err(err("empty parentheses `()`: put an expression inside", open));
        }
        self.ctx.push(Ctx::Paren);
        let inner = self.expr()?;
        self.expect_close(Tok::RParen, ')', '(', open)?;
        self.ctx.pop();
        Ok(inner)
    }

    fn bracket(&mut self, open: usize) -> Result<Expr, ExprError> {
        self.ctx.push(Ctx::Bracket);
        let items = self.list(open)?;
        self.ctx.pop();
        Self::check_height(Expr::node(ExprKind::List(items), open))
    }

    fn call(&mut self, name: String, col: usize, open: usize) -> Result<Expr, ExprError> {
        self.ctx.push(Ctx::Paren);
        let args = self.args(&name, open)?;
        self.ctx.pop();
        Self::check_height(Expr::node(ExprKind::Call(name, args), col))
    }

    fn expect_close(
        &mut self,
        close: Tok,
        c: char,
        o: char,
        open_col: usize,
    ) -> Result<(), ExprError> {
        if self.peek().tok == close {
            self.bump_only();
            Ok(())
        } else {
            Err(close_error(self.peek(), c, o, open_col))
        }
    }

    fn args(&mut self, name: &str, open_col: usize) -> Result<Vec<Expr>, ExprError> {
        let mut args = Vec::new();
        if self.peek().tok == Tok::RParen {
            self.bump_only();
            return Ok(args);
        }
        loop {
            if matches!(self.peek().tok, Tok::Comma | Tok::RParen) {
                return Err(missing_argument(self.peek(), name));
            }
            args.push(self.expr()?);
            match self.peek().tok {
                Tok::Comma => self.bump_only(),
                Tok::RParen => {
                    self.bump_only();
                    return Ok(args);
                }
                _ => return Err(args_error(self.peek(), name, open_col)),
            }
        }
    }

    fn list(&mut self, open_col: usize) -> Result<Vec<Expr>, ExprError> {
        let mut items = Vec::new();
        loop {
            match self.peek().tok {
                Tok::RBracket => {
                    self.bump_only();
                    return Ok(items);
                }
                Tok::Comma | Tok::Semi | Tok::Eof | Tok::RParen | Tok::Assign
                    if items.is_empty() || self.peek().tok != Tok::Comma =>
                {
                    return Err(list_error(self.peek(), open_col));
                }
                _ => {}
            }
            if !items.is_empty() {
                if self.peek().tok == Tok::Comma {
                    self.bump_only();
                    if matches!(self.peek().tok, Tok::Comma | Tok::RBracket) {
                        return Err(list_error(self.peek(), open_col));
                    }
                } else if !self.peek().space_before {
                    return Err(missing_operator(self.peek()));
                }
            }
            items.push(self.expr()?);
        }
    }
}

#[cold]
#[inline(never)]
fn close_error(t: &Token, c: char, o: char, open_col: usize) -> ExprError {
    match t.tok {
        Tok::Eof | Tok::Semi | Tok::RParen | Tok::RBracket | Tok::Comma | Tok::Assign => err(
            format!(
                "expected `{c}` to close the `{o}` at column {}, found {}",
                open_col + 1,
                t.tok.describe()
            ),
            t.col,
        ),
        _ => missing_operator(t),
    }
}

#[cold]
#[inline(never)]
fn missing_argument(t: &Token, name: &str) -> ExprError {
    err(format!("missing argument of `{name}` before {}", t.tok.describe()), t.col)
}

#[cold]
#[inline(never)]
fn args_error(t: &Token, name: &str, open_col: usize) -> ExprError {
    match t.tok {
        Tok::Eof | Tok::Semi | Tok::RBracket | Tok::Assign => err(
            format!(
                "expected `,` or `)` to close the `(` of `{name}` at column {}, found {}",
                open_col + 1,
                t.tok.describe()
            ),
            t.col,
        ),
        _ => missing_operator(t),
    }
}

#[cold]
#[inline(never)]
fn list_error(t: &Token, open_col: usize) -> ExprError {
    match t.tok {
        Tok::Comma | Tok::RBracket => {
            err(format!("missing entry before {}", t.tok.describe()), t.col)
        }
        Tok::Semi => err(
            "a coefficient list has a single row: separate entries with spaces or commas, not `;`",
            t.col,
        ),
        _ => err(
            format!(
                "expected `]` to close the `[` at column {}, found {}",
                open_col + 1,
                t.tok.describe()
            ),
            t.col,
        ),
    }
}

static EOF: Token = Token { tok: Tok::Eof, col: 0, space_before: false, space_after: false };

#[cold]
#[inline(never)]
fn expected_operand(t: &Token) -> ExprError {
    let hint = match t.tok {
        Tok::Star | Tok::Slash | Tok::Caret => " (an operator needs a value on each side)",
        Tok::Eof => " (the input ends too early)",
        Tok::RParen => " (empty parentheses, or an operator just before `)`)",
        Tok::Assign => " (`=` names a value at the start of a statement, e.g. G = 1/(s+1))",
        _ => "",
    };
    err(format!("expected a number, a name, `(` or `[`, found {}{hint}", t.tok.describe()), t.col)
}

#[cold]
#[inline(never)]
fn missing_operator(t: &Token) -> ExprError {
    match t.tok {
        Tok::Num(_) | Tok::Imag(_) | Tok::Ident(_) | Tok::LParen | Tok::LBracket | Tok::Str(_) => {
            err(
                format!(
                    "expected an operator before {}: write `*` for a product, e.g. 2*s or (s+1)*(s+2)",
                    t.tok.describe()
                ),
                t.col,
            )
        }
        _ => err(format!("unexpected {}", t.tok.describe()), t.col),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)]
mod tests {
    use super::*;

    fn show(src: &str) -> String {
        parse(src).unwrap().to_string()
    }

    #[test]
    fn precedence_follows_matlab() {
        assert_eq!(show("-s^2"), "(-(s ^ 2.0))");
        assert_eq!(show("2^3^2"), "((2.0 ^ 3.0) ^ 2.0)");
        assert_eq!(show("2^-1"), "(2.0 ^ (-1.0))");
        assert_eq!(show("1+2*3-4/5"), "((1.0 + (2.0 * 3.0)) - (4.0 / 5.0))");
        assert_eq!(show("2*-3"), "(2.0 * (-3.0))");
        assert_eq!(show("+s"), "s");
    }

    #[test]
    fn lists_split_on_spaces_like_matlab() {
        assert_eq!(show("[1 -2]"), "[1.0, (-2.0)]");
        assert_eq!(show("[1 - 2]"), "[(1.0 - 2.0)]");
        assert_eq!(show("[1-2]"), "[(1.0 - 2.0)]");
        assert_eq!(show("[0.1 1]"), "[0.1, 1.0]");
        assert_eq!(show("[0.1, 1]"), "[0.1, 1.0]");
        assert_eq!(show("[-2+4i -2-4i]"), "[((-2.0) + 4.0i), ((-2.0) - 4.0i)]");
        assert_eq!(show("[]"), "[]");
        // Inside parentheses the list rule does not apply.
        assert_eq!(show("[(1 -2) 3]"), "[(1.0 - 2.0), 3.0]");
        assert_eq!(show("[K*wn^2 2*zeta*wn]"), "[(K * (wn ^ 2.0)), ((2.0 * zeta) * wn)]");
    }

    #[test]
    fn statements_and_calls() {
        assert_eq!(
            show("G = 2.5/(0.1*s+1); feedback(G, 1/(0.05*s+1));"),
            "G = (2.5 / ((0.1 * s) + 1.0)); feedback(G, (1.0 / ((0.05 * s) + 1.0)))"
        );
        assert_eq!(show("c2d(G, 0.1, 'tustin')"), "c2d(G, 0.1, 'tustin')");
        assert_eq!(show("c2d(G, 0.1, \"zoh\")"), "c2d(G, 0.1, 'zoh')");
    }

    fn perr(src: &str) -> ExprError {
        parse(src).unwrap_err()
    }

    #[test]
    fn parse_errors_say_where_and_what() {
        let e = perr("G = (s+1");
        assert_eq!(e.column, Some(8));
        assert_eq!(
            e.message,
            "expected `)` to close the `(` at column 5, found the end of the input"
        );
        let e = perr("feedback(G, 1");
        assert!(
            e.message.starts_with("expected `,` or `)` to close the `(` of `feedback` at column 9"),
            "{}",
            e.message
        );
        let e = perr("2s");
        assert_eq!(e.column, Some(1));
        assert!(e.message.contains("write `*` for a product"));
        let e = perr("1 + * 2");
        assert_eq!(e.column, Some(4));
        assert!(e.message.starts_with("expected a number, a name, `(` or `[`, found `*`"));
        let e = perr("[1 2");
        assert!(e.message.starts_with("expected `]` to close the `[` at column 1"));
        let e = perr("[1;2]");
        assert!(e.message.contains("single row"));
        let e = perr("");
        assert!(e.message.contains("empty"));
        let e = perr("1)");
        assert!(e.message.contains("no matching `(`"));
        let e = perr("G = ");
        assert!(e.message.contains("needs a value"));
        let e = perr("tf([1],,[1 1])");
        assert!(e.message.contains("missing argument"));
        let e = perr("[1,,2]");
        assert!(e.message.contains("missing entry"));
        let e = perr("[2s 1]");
        assert!(e.message.contains("write `*`"));
        let e = perr("1, 2");
        assert!(e.message.contains("separate statements with `;`"));
    }

    #[test]
    fn depth_and_length_are_limited() {
        let deep = format!("{}1{}", "(".repeat(MAX_DEPTH + 5), ")".repeat(MAX_DEPTH + 5));
        assert!(perr(&deep).message.contains("nested too deeply"));
        let ok = format!("{}1{}", "(".repeat(MAX_DEPTH - 5), ")".repeat(MAX_DEPTH - 5));
        assert!(parse(&ok).is_ok());
        let chain = vec!["1"; MAX_DEPTH + 5].join("+");
        assert!(perr(&chain).message.contains("too long or nested too deeply"));
        let minus = "-".repeat(MAX_DEPTH + 5) + "1";
        assert!(perr(&minus).message.contains("nested too deeply"));
        let long = "1".repeat(MAX_LEN + 1);
        assert!(perr(&long).message.contains("too long"));
    }
}
