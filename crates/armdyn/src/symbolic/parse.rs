//! Reads an expression in the Python/SymPy syntax the engine prints (`+ - * / **`, `sin(...)`,
//! `cos(...)`, `sign(...)`, decimal numbers, `q1.. qd1.. qdd1..` and parameter names) back into
//! canonical form, so that printed closed forms can be checked against the engine and against
//! hand-written textbook formulas.
//!
//! `sin` and `cos` take a sum of joint angles with integer factors (`cos(q1 + q2)`,
//! `sin(2*q3 - q1)`), expanded by the angle-sum formulas; `/` divides by a number only; `**`
//! takes a nonnegative integer.

use super::poly::{Poly, Var};
use super::SymModel;
use crate::error::{echo, Result, SymbolicError};

struct Parser<'a> {
    text: &'a str,
    chars: Vec<char>,
    pos: usize,
    model: &'a SymModel,
}

/// Reads `text` into a polynomial of `model`'s ring.
///
/// # Errors
/// [`SymbolicError::Parse`] at the first character that does not fit the grammar,
/// [`SymbolicError::UnknownName`] for a name that is neither a variable nor a parameter.
///
/// ```
/// use armdyn::{builtin, symbolic};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let sym = symbolic::sym_model(&model, &symbolic::Symbols::Numeric, false);
/// let a = symbolic::parse_expression(&sym, "cos(q1 + q2)").unwrap();
/// let b = symbolic::parse_expression(&sym, "cos(q1)*cos(q2) - sin(q1)*sin(q2)").unwrap();
/// assert_eq!(a, b);
/// ```
pub fn parse_expression(model: &SymModel, text: &str) -> Result<Poly> {
    let mut p = Parser { text, chars: text.chars().collect(), pos: 0, model };
    let e = p.sum()?;
    p.skip_space();
    if p.pos < p.chars.len() {
        return Err(p.error("unexpected character"));
    }
    Ok(e)
}

impl Parser<'_> {
    fn error(&self, problem: &'static str) -> crate::Error {
        SymbolicError::Parse { position: self.pos, problem, text: echo(self.text).into_owned() }.into()
    }
    fn skip_space(&mut self) {
        while self.pos < self.chars.len() && self.chars[self.pos].is_whitespace() {
            self.pos += 1;
        }
    }
    fn peek(&mut self) -> Option<char> {
        self.skip_space();
        self.chars.get(self.pos).copied()
    }
    fn eat(&mut self, s: &str) -> bool {
        self.skip_space();
        let n = s.chars().count();
        if self.chars.len() >= self.pos + n
            && self.chars[self.pos..self.pos + n].iter().copied().eq(s.chars())
        {
            self.pos += n;
            return true;
        }
        false
    }
    fn sum(&mut self) -> Result<Poly> {
        let mut acc = self.product()?;
        loop {
            if self.eat("+") {
                acc = acc.add(&self.product()?)?;
            } else if self.eat("-") {
                acc = acc.sub(&self.product()?)?;
            } else {
                return Ok(acc);
            }
        }
    }
    fn product(&mut self) -> Result<Poly> {
        let mut acc = self.unary()?;
        loop {
            if self.peek() == Some('*') && self.chars.get(self.pos + 1) != Some(&'*') {
                self.pos += 1;
                acc = acc.mul(&self.unary()?, &self.model.ring)?;
            } else if self.eat("/") {
                let d = self
                    .unary()?
                    .as_constant()
                    .filter(|d| *d != 0.0)
                    .ok_or_else(|| self.error("division by anything but a nonzero number"))?;
                acc = acc.scale(1.0 / d);
            } else {
                return Ok(acc);
            }
        }
    }
    fn unary(&mut self) -> Result<Poly> {
        if self.eat("-") {
            return Ok(self.unary()?.scale(-1.0));
        }
        if self.eat("+") {
            return self.unary();
        }
        let base = self.atom()?;
        if self.eat("**") {
            let start = self.pos;
            let k = self.number()?;
            if k < 0.0 || k.fract() != 0.0 || k > 64.0 {
                self.pos = start;
                return Err(self.error("a power must be an integer from 0 to 64"));
            }
            let mut out = Poly::constant(&self.model.ring, 1.0);
            for _ in 0..k as usize {
                out = out.mul(&base, &self.model.ring)?;
            }
            return Ok(out);
        }
        Ok(base)
    }
    fn number(&mut self) -> Result<f64> {
        self.skip_space();
        let start = self.pos;
        while self.pos < self.chars.len()
            && (self.chars[self.pos].is_ascii_digit()
                || self.chars[self.pos] == '.'
                || ((self.chars[self.pos] == 'e' || self.chars[self.pos] == 'E') && self.pos > start)
                || ((self.chars[self.pos] == '-' || self.chars[self.pos] == '+')
                    && self.pos > start
                    && matches!(self.chars[self.pos - 1], 'e' | 'E')))
        {
            self.pos += 1;
        }
        let s: String = self.chars[start..self.pos].iter().collect();
        s.parse().map_err(|_| {
            self.pos = start;
            self.error("expected a number")
        })
    }
    fn name(&mut self) -> String {
        self.skip_space();
        let start = self.pos;
        while self.pos < self.chars.len()
            && (self.chars[self.pos].is_alphanumeric() || self.chars[self.pos] == '_')
        {
            self.pos += 1;
        }
        self.chars[start..self.pos].iter().collect()
    }
    /// The 0-based joint index of `q<k>`, `qd<k>`, `qdd<k>` named by `rest` (the digits): the
    /// joint of independent coordinate k (joint k without coupled joints).
    fn joint(&self, rest: &str) -> Option<usize> {
        let k: usize = rest.parse().ok()?;
        (k >= 1 && k <= self.model.nv()).then(|| self.model.dofs[k - 1])
    }
    fn atom(&mut self) -> Result<Poly> {
        let ring = &self.model.ring;
        match self.peek() {
            Some('(') => {
                self.pos += 1;
                let e = self.sum()?;
                if !self.eat(")") {
                    return Err(self.error("expected ')'"));
                }
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => Ok(Poly::constant(ring, self.number()?)),
            Some(c) if c.is_alphabetic() => {
                let start = self.pos;
                let name = self.name();
                if matches!(name.as_str(), "sin" | "cos" | "sign") {
                    if !self.eat("(") {
                        return Err(self.error("expected '(' after a function name"));
                    }
                    let out = if name == "sign" {
                        let arg = self.name();
                        let k = arg
                            .strip_prefix("qd")
                            .and_then(|r| self.joint(r))
                            .ok_or_else(|| self.error("sign takes one qdK"))?;
                        Poly::var(ring, Var::Sign(k))
                    } else {
                        let angles = self.angle_sum()?;
                        trig_of_sum(self.model, &angles, name == "sin")?
                    };
                    if !self.eat(")") {
                        return Err(self.error("expected ')'"));
                    }
                    return Ok(out);
                }
                if let Some(k) = name.strip_prefix("qdd").and_then(|r| self.joint(r)) {
                    return Ok(Poly::var(ring, Var::Qdd(k)));
                }
                if let Some(k) = name.strip_prefix("qd").and_then(|r| self.joint(r)) {
                    return Ok(Poly::var(ring, Var::Qd(k)));
                }
                if let Some(k) = name.strip_prefix('q').and_then(|r| self.joint(r)) {
                    if self.model.joints[k].is_revolute() {
                        self.pos = start;
                        return Err(
                            self.error("a revolute joint's angle may only appear inside sin() or cos()")
                        );
                    }
                    return Ok(Poly::var(ring, Var::Q(k)));
                }
                match ring.param(&name) {
                    Some(k) => Ok(Poly::var(ring, Var::Param(k))),
                    None => Err(SymbolicError::UnknownName { name, position: start }.into()),
                }
            }
            _ => Err(self.error("expected a number, a name or '('")),
        }
    }
    /// Reads `±[k*]qI ± ...` into (joint, integer factor) pairs.
    fn angle_sum(&mut self) -> Result<Vec<(usize, i32)>> {
        let mut out = Vec::new();
        let mut sign = if self.eat("-") { -1 } else { 1 };
        loop {
            let mut factor = 1;
            if self.peek().is_some_and(|c| c.is_ascii_digit()) {
                let k = self.number()?;
                if k.fract() != 0.0 || k.abs() > 64.0 || !self.eat("*") {
                    return Err(self.error("an angle factor must be an integer times a joint angle"));
                }
                factor = k as i32;
            }
            let name = self.name();
            let k = name
                .strip_prefix('q')
                .and_then(|r| self.joint(r))
                .filter(|&k| self.model.joints[k].is_revolute())
                .ok_or_else(|| self.error("sin() and cos() take a sum of revolute joint angles qK"))?;
            out.push((k, sign * factor));
            if self.eat("+") {
                sign = 1;
            } else if self.eat("-") {
                sign = -1;
            } else {
                return Ok(out);
            }
        }
    }
}

/// sin or cos of `Σ f_k q_k`, by `sin(a + b) = sa cb + ca sb`, `cos(a + b) = ca cb − sa sb`.
fn trig_of_sum(model: &SymModel, angles: &[(usize, i32)], want_sin: bool) -> Result<Poly> {
    let ring = &model.ring;
    let (mut s, mut c) = (Poly::zero(), Poly::constant(ring, 1.0));
    for &(k, f) in angles {
        let (sk, ck) = (Poly::var(ring, Var::Sin(k)), Poly::var(ring, Var::Cos(k)));
        let (sk, ck) = if f < 0 { (sk.scale(-1.0), ck) } else { (sk, ck) };
        for _ in 0..f.unsigned_abs() {
            let s_new = s.mul(&ck, ring)?.add(&c.mul(&sk, ring)?)?;
            let c_new = c.mul(&ck, ring)?.sub(&s.mul(&sk, ring)?)?;
            s = s_new;
            c = c_new;
        }
    }
    Ok(if want_sin { s } else { c })
}
