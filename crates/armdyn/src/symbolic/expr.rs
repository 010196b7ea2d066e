//! A scalar expression graph for code generation: hash-consed (every subexpression built once,
//! so common subexpressions are shared) and folded as it is built (`0·x = 0`, `1·x = x`,
//! `x + 0 = x`, constants combined, negations pushed into subtractions).

use std::collections::HashMap;

use super::poly::{MonoMap, Poly, Ring, Var};

/// A node's index in its [`Graph`].
pub type Id = usize;

/// An input of the generated functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Input {
    /// qᵢ (0-based).
    Q(usize),
    /// q̇ᵢ.
    Qd(usize),
    /// q̈ᵢ.
    Qdd(usize),
    /// A named parameter (emitted as a local constant).
    Param(usize),
}

/// A node of the graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Node {
    /// A constant (its bits).
    Const(u64),
    /// An input.
    Input(Input),
    /// sin qᵢ.
    Sin(usize),
    /// cos qᵢ.
    Cos(usize),
    /// sign(q̇ᵢ), with sign(0) = 0.
    Sign(usize),
    /// a + b.
    Add(Id, Id),
    /// a − b.
    Sub(Id, Id),
    /// a · b.
    Mul(Id, Id),
    /// −a.
    Neg(Id),
}

/// Operation counts of generated code.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCount {
    /// Multiplications.
    pub mul: usize,
    /// Additions, subtractions and negations.
    pub add: usize,
    /// Calls of sin and cos.
    pub trig: usize,
}

/// The expression graph.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    /// The nodes; operands always come before the nodes that use them.
    pub nodes: Vec<Node>,
    index: HashMap<Node, Id>,
}

impl Graph {
    fn intern(&mut self, n: Node) -> Id {
        if let Some(&id) = self.index.get(&n) {
            return id;
        }
        self.nodes.push(n);
        self.index.insert(n, self.nodes.len() - 1);
        self.nodes.len() - 1
    }
    /// The constant `c` (−0 is 0).
    pub fn constant(&mut self, c: f64) -> Id {
        let c = if c == 0.0 { 0.0 } else { c };
        self.intern(Node::Const(c.to_bits()))
    }
    /// The value of `a` when it is a constant.
    pub fn value(&self, a: Id) -> Option<f64> {
        match self.nodes[a] {
            Node::Const(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }
    /// An input.
    pub fn input(&mut self, i: Input) -> Id {
        self.intern(Node::Input(i))
    }
    /// sin qᵢ.
    pub fn sin(&mut self, i: usize) -> Id {
        self.intern(Node::Sin(i))
    }
    /// cos qᵢ.
    pub fn cos(&mut self, i: usize) -> Id {
        self.intern(Node::Cos(i))
    }
    /// sign(q̇ᵢ).
    pub fn sign(&mut self, i: usize) -> Id {
        self.intern(Node::Sign(i))
    }
    /// `a + b`, folded.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.value(a), self.value(b), self.nodes[a], self.nodes[b]) {
            (Some(x), Some(y), ..) => self.constant(x + y),
            (Some(0.0), ..) => b,
            (_, Some(0.0), ..) => a,
            (.., Node::Neg(y)) => self.sub(a, y),
            (_, _, Node::Neg(x), _) => self.sub(b, x),
            _ => self.intern(Node::Add(a.min(b), a.max(b))),
        }
    }
    /// `a − b`, folded.
    pub(crate) fn sub(&mut self, a: Id, b: Id) -> Id {
        if a == b {
            return self.constant(0.0);
        }
        match (self.value(a), self.value(b), self.nodes[b]) {
            (Some(x), Some(y), _) => self.constant(x - y),
            (_, Some(0.0), _) => a,
            (Some(0.0), ..) => self.neg(b),
            (.., Node::Neg(y)) => self.add(a, y),
            _ => self.intern(Node::Sub(a, b)),
        }
    }
    /// `a · b`, folded.
    pub(crate) fn mul(&mut self, a: Id, b: Id) -> Id {
        match (self.value(a), self.value(b)) {
            (Some(x), Some(y)) => return self.constant(x * y),
            (Some(x), _) | (_, Some(x)) if x == 0.0 => return self.constant(0.0),
            (Some(1.0), _) => return b,
            (_, Some(1.0)) => return a,
            (Some(-1.0), _) => return self.neg(b),
            (_, Some(-1.0)) => return self.neg(a),
            _ => {}
        }
        if let Node::Neg(x) = self.nodes[a] {
            let p = self.mul(x, b);
            return self.neg(p);
        }
        if let Node::Neg(y) = self.nodes[b] {
            let p = self.mul(a, y);
            return self.neg(p);
        }
        // a negative constant factor becomes a negation of the positive one
        if let Some(x) = self.value(a).filter(|x| *x < 0.0) {
            let k = self.constant(-x);
            let p = self.mul(k, b);
            return self.neg(p);
        }
        if let Some(y) = self.value(b).filter(|y| *y < 0.0) {
            let k = self.constant(-y);
            let p = self.mul(a, k);
            return self.neg(p);
        }
        self.intern(Node::Mul(a.min(b), a.max(b)))
    }
    /// `−a`, folded.
    pub(crate) fn neg(&mut self, a: Id) -> Id {
        match self.nodes[a] {
            Node::Const(b) => self.constant(-f64::from_bits(b)),
            Node::Neg(x) => x,
            Node::Sub(x, y) => self.sub(y, x),
            _ => self.intern(Node::Neg(a)),
        }
    }

    /// The nodes `outputs` depend on, in order (operands first).
    pub(crate) fn reachable(&self, outputs: &[Id]) -> Vec<Id> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<Id> = outputs.to_vec();
        while let Some(a) = stack.pop() {
            if seen[a] {
                continue;
            }
            seen[a] = true;
            match self.nodes[a] {
                Node::Add(x, y) | Node::Sub(x, y) | Node::Mul(x, y) => stack.extend([x, y]),
                Node::Neg(x) => stack.push(x),
                _ => {}
            }
        }
        (0..self.nodes.len()).filter(|&k| seen[k]).collect()
    }

    /// The operations needed to compute `outputs`.
    pub fn count(&self, outputs: &[Id]) -> OpCount {
        let mut c = OpCount::default();
        for a in self.reachable(outputs) {
            match self.nodes[a] {
                Node::Mul(..) => c.mul += 1,
                Node::Add(..) | Node::Sub(..) | Node::Neg(..) => c.add += 1,
                Node::Sin(_) | Node::Cos(_) => c.trig += 1,
                _ => {}
            }
        }
        c
    }
}

/// Builds polynomials into a graph, sharing the monomials' partial products between them.
pub struct PolyBuilder<'r> {
    ring: &'r Ring,
    monomials: MonoMap<Id>,
}

impl<'r> PolyBuilder<'r> {
    /// A builder for polynomials of `ring`.
    pub fn new(ring: &'r Ring) -> Self {
        Self { ring, monomials: MonoMap::default() }
    }
    fn var(&self, g: &mut Graph, k: usize) -> Id {
        match self.ring.var(k) {
            Var::Sin(i) => g.sin(i),
            Var::Cos(i) => g.cos(i),
            Var::Q(i) => g.input(Input::Q(i)),
            Var::Qd(i) => g.input(Input::Qd(i)),
            Var::Qdd(i) => g.input(Input::Qdd(i)),
            Var::Sign(i) => g.sign(i),
            Var::Param(k) => g.input(Input::Param(k)),
        }
    }
    /// The product of a monomial: the monomial without its last factor, times that factor.
    fn monomial(&mut self, g: &mut Graph, m: &[u8]) -> Id {
        if let Some(&id) = self.monomials.get(m) {
            return id;
        }
        let id = match m.iter().rposition(|&e| e > 0) {
            None => g.constant(1.0),
            Some(k) => {
                let mut shorter = m.to_vec();
                shorter[k] -= 1;
                let rest = self.monomial(g, &shorter);
                let v = self.var(g, k);
                g.mul(rest, v)
            }
        };
        self.monomials.insert(m.to_vec().into_boxed_slice(), id);
        id
    }
    /// `Σ coef · monomial` into `g` (terms in a fixed order, so that the output is reproducible).
    pub fn build(&mut self, g: &mut Graph, p: &Poly) -> Id {
        let mut terms: Vec<(&[u8], f64)> = p.terms.iter().map(|(m, c)| (&m[..], *c)).collect();
        terms.sort_by(|a, b| a.0.cmp(b.0));
        let mut acc = g.constant(0.0);
        for (m, c) in terms {
            let mono = self.monomial(g, m);
            let k = g.constant(c);
            let t = g.mul(k, mono);
            acc = g.add(acc, t);
        }
        acc
    }
}
