//! The expression tape a traced algorithm writes: every arithmetic operation on a [`Sym`]
//! becomes a node, with constants folded (`0·x = 0`, `1·x = x`, `x + 0 = x`, `(x − y) + y =
//! x`, constant subexpressions evaluated) and equal subexpressions shared (hash-consing), so
//! that the model's constant axes, placements and zero inertia blocks vanish from the
//! program. The rewrites are exact in real arithmetic and change a value by at most a
//! rounding (Rodrigues' `(1 − cos θ) + cos θ` on a coordinate axis becomes 1).
//!
//! Each node also carries its value at a sample point, so that the traced code can read a
//! value (a pivot's sign, a comparison) as the algorithm does; every such read of a
//! non-constant node is recorded, because generated straight-line code cannot branch on it.

use std::cell::RefCell;
use std::collections::HashMap;

/// One operation of the tape; operands are node indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Op {
    /// Entry `k` of the flattened inputs.
    Input(u32),
    /// A constant, by its bits.
    Const(u64),
    /// `a + b`.
    Add(u32, u32),
    /// `a − b`.
    Sub(u32, u32),
    /// `a · b`.
    Mul(u32, u32),
    /// `a / b`.
    Div(u32, u32),
    /// `−a`.
    Neg(u32),
    /// `√a`.
    Sqrt(u32),
    /// `sin a`.
    Sin(u32),
    /// `cos a`.
    Cos(u32),
    /// `tan a`.
    Tan(u32),
    /// `eᵃ`.
    Exp(u32),
    /// `ln a`.
    Ln(u32),
    /// `|a|`.
    Abs(u32),
    /// `atan2(a, b)`.
    Atan2(u32, u32),
    /// `asin a`.
    Asin(u32),
    /// `acos a`.
    Acos(u32),
    /// `atan a`.
    Atan(u32),
    /// `aᶜ` for a constant exponent `c` (bits).
    Powf(u32, u64),
}

impl Op {
    /// The operands, in order.
    pub fn operands(&self) -> ([u32; 2], usize) {
        match *self {
            Op::Input(_) | Op::Const(_) => ([0, 0], 0),
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) | Op::Atan2(a, b) => ([a, b], 2),
            Op::Neg(a) | Op::Sqrt(a) | Op::Sin(a) | Op::Cos(a) | Op::Tan(a) | Op::Exp(a) | Op::Ln(a) | Op::Abs(a) | Op::Asin(a) | Op::Acos(a) | Op::Atan(a) | Op::Powf(a, _) => ([a, 0], 1),
        }
    }

    /// The floating-point operations it counts for: one for every arithmetic operation,
    /// square root or elementary function (these are also counted by
    /// [`crate::Program::transcendentals`]), none for inputs and constants.
    pub fn flops(&self) -> usize {
        match self {
            Op::Input(_) | Op::Const(_) => 0,
            _ => 1,
        }
    }
}

/// The tape of one trace.
#[derive(Debug, Default)]
pub struct Tape {
    /// The operations, operands before their users.
    pub ops: Vec<Op>,
    /// Each node's value at the sample point.
    pub values: Vec<f64>,
    index: HashMap<Op, u32>,
    /// Non-constant nodes whose value the traced code read (a branch or a check).
    pub value_reads: Vec<u32>,
    /// Operations the tracer cannot represent, by name.
    pub unsupported: Vec<&'static str>,
}

thread_local! {
    static TAPE: RefCell<Option<Tape>> = const { RefCell::new(None) };
}

/// Runs `f` with a fresh tape active on this thread and returns the tape with `f`'s result.
/// Traces do not nest.
pub fn record<R>(f: impl FnOnce() -> R) -> (Tape, R) {
    TAPE.with(|t| {
        let previous = t.borrow_mut().replace(Tape::default());
        assert!(previous.is_none(), "traces do not nest");
    });
    let out = f();
    let tape = TAPE.with(|t| t.borrow_mut().take()).unwrap_or_default();
    (tape, out)
}

fn with<R>(f: impl FnOnce(&mut Tape) -> R) -> R {
    TAPE.with(|t| f(t.borrow_mut().as_mut().expect("a Sym is only used inside codegen::tape::record")))
}

/// A symbolic scalar: a node of the active tape.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Sym(pub(crate) u32);

impl Sym {
    /// The node index.
    pub fn id(self) -> u32 {
        self.0
    }
    /// Input entry `k`, sampled at `value`.
    pub fn input(k: u32, value: f64) -> Sym {
        with(|t| t.push_valued(Op::Input(k), value))
    }
    /// The constant `x`.
    pub fn constant(x: f64) -> Sym {
        with(|t| t.constant(x))
    }
    /// The constant value of this node, if it is one.
    pub fn as_constant(self) -> Option<f64> {
        with(|t| t.const_of(self.0))
    }
    /// The sample value, recording the read when the node is not constant.
    pub(crate) fn read(self) -> f64 {
        with(|t| {
            if t.const_of(self.0).is_none() {
                t.value_reads.push(self.0);
            }
            t.values[self.0 as usize]
        })
    }
    pub(crate) fn op(op: Op) -> Sym {
        with(|t| t.push(op))
    }
    pub(crate) fn unary(op: fn(u32) -> Op, a: Sym) -> Sym {
        with(|t| t.push(op(a.0)))
    }
    pub(crate) fn binary(op: fn(u32, u32) -> Op, a: Sym, b: Sym) -> Sym {
        with(|t| t.push(op(a.0, b.0)))
    }
    pub(crate) fn unsupported(what: &'static str) -> Sym {
        with(|t| {
            t.unsupported.push(what);
            t.constant(f64::NAN)
        })
    }
}

impl Tape {
    fn const_of(&self, id: u32) -> Option<f64> {
        match self.ops[id as usize] {
            Op::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn constant(&mut self, x: f64) -> Sym {
        let x = if x == 0.0 { 0.0 } else { x };
        self.push_valued(Op::Const(x.to_bits()), x)
    }

    fn push_valued(&mut self, op: Op, value: f64) -> Sym {
        if let Some(&id) = self.index.get(&op) {
            return Sym(id);
        }
        let id = self.ops.len() as u32;
        self.ops.push(op);
        self.values.push(value);
        self.index.insert(op, id);
        Sym(id)
    }

    /// Appends `op` after folding constants and identities, returning the node that holds it.
    fn push(&mut self, op: Op) -> Sym {
        let c = |id: u32| self.const_of(id);
        let v = |id: u32| self.values[id as usize];
        let folded = match op {
            Op::Add(a, b) => match (c(a), c(b), self.ops[a as usize], self.ops[b as usize]) {
                (Some(x), Some(y), ..) => Fold::Const(x + y),
                (Some(0.0), ..) => Fold::Node(b),
                (_, Some(0.0), ..) => Fold::Node(a),
                (_, _, Op::Sub(x, y), _) if y == b => Fold::Node(x),
                (_, _, _, Op::Sub(x, y)) if y == a => Fold::Node(x),
                _ => Fold::Op(Op::Add(a.min(b), a.max(b))),
            },
            Op::Sub(a, b) => match (c(a), c(b)) {
                (Some(x), Some(y)) => Fold::Const(x - y),
                (_, Some(0.0)) => Fold::Node(a),
                (Some(0.0), _) => Fold::Op(Op::Neg(b)),
                _ if a == b => Fold::Const(0.0),
                _ => Fold::Op(op),
            },
            Op::Mul(a, b) => match (c(a), c(b)) {
                (Some(x), Some(y)) => Fold::Const(x * y),
                (Some(0.0), _) | (_, Some(0.0)) => Fold::Const(0.0),
                (Some(1.0), _) => Fold::Node(b),
                (_, Some(1.0)) => Fold::Node(a),
                (Some(-1.0), _) => Fold::Op(Op::Neg(b)),
                (_, Some(-1.0)) => Fold::Op(Op::Neg(a)),
                _ => Fold::Op(Op::Mul(a.min(b), a.max(b))),
            },
            Op::Div(a, b) => match (c(a), c(b)) {
                (Some(x), Some(y)) => Fold::Const(x / y),
                (Some(0.0), _) => Fold::Const(0.0),
                (_, Some(1.0)) => Fold::Node(a),
                (_, Some(-1.0)) => Fold::Op(Op::Neg(a)),
                _ => Fold::Op(op),
            },
            Op::Neg(a) => match (c(a), self.ops[a as usize]) {
                (Some(x), _) => Fold::Const(-x),
                (_, Op::Neg(inner)) => Fold::Node(inner),
                _ => Fold::Op(op),
            },
            other => {
                let ([a, b], n) = other.operands();
                let all_constant = (0..n).all(|k| c([a, b][k]).is_some());
                if all_constant && n > 0 {
                    Fold::Const(evaluate(&other, v(a), v(b)))
                } else {
                    Fold::Op(other)
                }
            }
        };
        match folded {
            Fold::Const(x) => self.constant(x),
            Fold::Node(id) => Sym(id),
            Fold::Op(op) => {
                let ([a, b], _) = op.operands();
                let value = evaluate(&op, v(a), v(b));
                self.push_valued(op, value)
            }
        }
    }
}

enum Fold {
    Const(f64),
    Node(u32),
    Op(Op),
}

/// The value of `op` with operand values `a` and `b` (inputs and constants excepted).
pub fn evaluate(op: &Op, a: f64, b: f64) -> f64 {
    match *op {
        Op::Input(_) => f64::NAN,
        Op::Const(bits) => f64::from_bits(bits),
        Op::Add(..) => a + b,
        Op::Sub(..) => a - b,
        Op::Mul(..) => a * b,
        Op::Div(..) => a / b,
        Op::Neg(_) => -a,
        Op::Sqrt(_) => a.sqrt(),
        Op::Sin(_) => a.sin(),
        Op::Cos(_) => a.cos(),
        Op::Tan(_) => a.tan(),
        Op::Exp(_) => a.exp(),
        Op::Ln(_) => a.ln(),
        Op::Abs(_) => a.abs(),
        Op::Atan2(..) => a.atan2(b),
        Op::Asin(_) => a.asin(),
        Op::Acos(_) => a.acos(),
        Op::Atan(_) => a.atan(),
        Op::Powf(_, c) => a.powf(f64::from_bits(c)),
    }
}

/// Reverse-mode differentiation on the tape: the nodes `∂output/∂x` for each `x` in `wrt`
/// (input nodes), added to the active tape (Griewank & Walther 2008, §3.2).
pub fn gradient(output: Sym, wrt: &[Sym]) -> Vec<Sym> {
    let n = output.0 as usize + 1;
    let mut adjoint: Vec<Option<Sym>> = vec![None; n];
    adjoint[output.0 as usize] = Some(Sym::constant(1.0));
    let add = |adjoint: &mut Vec<Option<Sym>>, id: u32, g: Sym| {
        let slot = &mut adjoint[id as usize];
        *slot = Some(match *slot {
            Some(s) => s + g,
            None => g,
        });
    };
    for id in (0..n).rev() {
        let Some(g) = adjoint[id] else { continue };
        let out = Sym(id as u32);
        match with(|t| t.ops[id]) {
            Op::Input(_) | Op::Const(_) => {}
            Op::Add(a, b) => {
                add(&mut adjoint, a, g);
                add(&mut adjoint, b, g);
            }
            Op::Sub(a, b) => {
                add(&mut adjoint, a, g);
                add(&mut adjoint, b, -g);
            }
            Op::Mul(a, b) => {
                add(&mut adjoint, a, g * Sym(b));
                add(&mut adjoint, b, g * Sym(a));
            }
            Op::Div(a, b) => {
                add(&mut adjoint, a, g / Sym(b));
                add(&mut adjoint, b, -(g * out) / Sym(b));
            }
            Op::Neg(a) => add(&mut adjoint, a, -g),
            Op::Sqrt(a) => add(&mut adjoint, a, g * Sym::constant(0.5) / out),
            Op::Sin(a) => add(&mut adjoint, a, g * Sym::unary(Op::Cos, Sym(a))),
            Op::Cos(a) => add(&mut adjoint, a, -(g * Sym::unary(Op::Sin, Sym(a)))),
            Op::Tan(a) => add(&mut adjoint, a, g * (Sym::constant(1.0) + out * out)),
            Op::Exp(a) => add(&mut adjoint, a, g * out),
            Op::Ln(a) => add(&mut adjoint, a, g / Sym(a)),
            Op::Abs(a) => add(&mut adjoint, a, g * out / Sym(a)),
            Op::Atan2(y, x) => {
                let r2 = Sym(x) * Sym(x) + Sym(y) * Sym(y);
                add(&mut adjoint, y, g * Sym(x) / r2);
                add(&mut adjoint, x, -(g * Sym(y)) / r2);
            }
            Op::Asin(a) => add(&mut adjoint, a, g / Sym::unary(Op::Sqrt, Sym::constant(1.0) - Sym(a) * Sym(a))),
            Op::Acos(a) => add(&mut adjoint, a, -(g / Sym::unary(Op::Sqrt, Sym::constant(1.0) - Sym(a) * Sym(a)))),
            Op::Atan(a) => add(&mut adjoint, a, g / (Sym::constant(1.0) + Sym(a) * Sym(a))),
            Op::Powf(a, c) => {
                let e = f64::from_bits(c);
                add(&mut adjoint, a, g * Sym::constant(e) * Sym::op(Op::Powf(a, (e - 1.0).to_bits())));
            }
        }
    }
    wrt.iter().map(|x| adjoint.get(x.0 as usize).copied().flatten().unwrap_or_else(|| Sym::constant(0.0))).collect()
}
