//! A traced function as a straight-line program: named input and output arrays and the tape
//! nodes that the outputs need, in order (dead nodes dropped).

use crate::tape::{evaluate, record, Op, Sym, Tape};

/// A named array argument of a generated function.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    /// Argument name (`q`, `v`, `tau`, …).
    pub name: String,
    /// Length.
    pub len: usize,
    /// What it holds, with units, for the generated documentation.
    pub doc: String,
}

impl Array {
    /// An array argument.
    pub fn new(name: &str, len: usize, doc: &str) -> Array {
        Array { name: name.into(), len, doc: doc.into() }
    }
}

/// One generated function.
#[derive(Debug, Clone)]
pub struct Program {
    /// Function name.
    pub name: String,
    /// What it computes, for the generated documentation.
    pub doc: String,
    /// Input arrays, flattened in order into input indices.
    pub inputs: Vec<Array>,
    /// Output arrays.
    pub outputs: Vec<Array>,
    /// The live operations, operands first; operand indices refer to positions in this list.
    pub ops: Vec<Op>,
    /// For each output entry (flattened), the operation that gives it.
    pub results: Vec<u32>,
    /// Operations whose value must be positive and finite at run time (the pivots of a
    /// factorization); the generated function reports failure otherwise.
    pub checks: Vec<u32>,
}

/// Why a function could not be traced into straight-line code.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TraceError {
    /// The algorithm branched on a computed value that is not a checked pivot.
    #[error("{function}: the algorithm branches on computed values ({count} reads), which straight-line code cannot reproduce{hint}")]
    Branches {
        /// Function name.
        function: String,
        /// How many reads.
        count: usize,
        /// What in the model causes it, when known.
        hint: String,
    },
    /// The algorithm used an operation the generator does not emit.
    #[error("{function}: uses {what}, which the generator does not emit")]
    Unsupported {
        /// Function name.
        function: String,
        /// The operation.
        what: String,
    },
}

/// How a traced function treats the values its algorithm reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reads {
    /// None allowed.
    Refuse,
    /// Every read is a pivot that must be positive (a Cholesky factorization's diagonal).
    Pivots,
}

/// Traces `f` on inputs sampled at `sample` (flattened `inputs`) and keeps the nodes its
/// outputs need.
pub fn trace(
    name: &str,
    doc: &str,
    inputs: Vec<Array>,
    outputs: Vec<Array>,
    sample: &[f64],
    reads: Reads,
    f: impl FnOnce(&[Sym]) -> Vec<Sym>,
) -> Result<Program, TraceError> {
    debug_assert_eq!(sample.len(), inputs.iter().map(|a| a.len).sum::<usize>());
    let (tape, results) = record(|| {
        let x: Vec<Sym> = sample.iter().enumerate().map(|(k, &v)| Sym::input(k as u32, v)).collect();
        f(&x)
    });
    debug_assert_eq!(results.len(), outputs.iter().map(|a| a.len).sum::<usize>());
    if let Some(what) = tape.unsupported.first() {
        return Err(TraceError::Unsupported { function: name.into(), what: (*what).into() });
    }
    if reads == Reads::Refuse && !tape.value_reads.is_empty() {
        return Err(TraceError::Branches { function: name.into(), count: tape.value_reads.len(), hint: String::new() });
    }
    let checks: Vec<u32> = match reads {
        Reads::Refuse => vec![],
        Reads::Pivots => tape.value_reads.clone(),
    };
    Ok(compact(name, doc, inputs, outputs, &tape, &results, &checks))
}

/// Keeps the nodes reachable from `results` and `checks`, renumbered in order.
fn compact(name: &str, doc: &str, inputs: Vec<Array>, outputs: Vec<Array>, tape: &Tape, results: &[Sym], checks: &[u32]) -> Program {
    let mut live = vec![false; tape.ops.len()];
    let mut stack: Vec<u32> = results.iter().map(|s| s.id()).chain(checks.iter().copied()).collect();
    while let Some(id) = stack.pop() {
        if std::mem::replace(&mut live[id as usize], true) {
            continue;
        }
        let ([a, b], n) = tape.ops[id as usize].operands();
        stack.extend(&[a, b][..n]);
    }
    let mut renumber = vec![u32::MAX; tape.ops.len()];
    let mut ops = vec![];
    for (id, op) in tape.ops.iter().enumerate().filter(|(id, _)| live[*id]) {
        renumber[id] = ops.len() as u32;
        let r = |x: u32| renumber[x as usize];
        ops.push(match *op {
            Op::Add(a, b) => Op::Add(r(a), r(b)),
            Op::Sub(a, b) => Op::Sub(r(a), r(b)),
            Op::Mul(a, b) => Op::Mul(r(a), r(b)),
            Op::Div(a, b) => Op::Div(r(a), r(b)),
            Op::Atan2(a, b) => Op::Atan2(r(a), r(b)),
            Op::Neg(a) => Op::Neg(r(a)),
            Op::Sqrt(a) => Op::Sqrt(r(a)),
            Op::Sin(a) => Op::Sin(r(a)),
            Op::Cos(a) => Op::Cos(r(a)),
            Op::Tan(a) => Op::Tan(r(a)),
            Op::Exp(a) => Op::Exp(r(a)),
            Op::Ln(a) => Op::Ln(r(a)),
            Op::Abs(a) => Op::Abs(r(a)),
            Op::Asin(a) => Op::Asin(r(a)),
            Op::Acos(a) => Op::Acos(r(a)),
            Op::Atan(a) => Op::Atan(r(a)),
            Op::Powf(a, c) => Op::Powf(r(a), c),
            leaf => leaf,
        });
    }
    let mut live_checks: Vec<u32> = checks.iter().map(|&c| renumber[c as usize]).collect();
    live_checks.sort_unstable();
    live_checks.dedup();
    let checks = live_checks;
    Program { name: name.into(), doc: doc.into(), inputs, outputs, ops, results: results.iter().map(|s| renumber[s.id() as usize]).collect(), checks }
}

impl Program {
    /// Evaluates the program (the reference for the emitted code): the flattened outputs, or
    /// `None` when a check fails.
    pub fn evaluate(&self, input: &[f64]) -> Option<Vec<f64>> {
        let mut value = vec![0.0; self.ops.len()];
        for (k, op) in self.ops.iter().enumerate() {
            let ([a, b], _) = op.operands();
            value[k] = match *op {
                Op::Input(i) => input[i as usize],
                _ => evaluate(op, value[a as usize], value[b as usize]),
            };
        }
        if self.checks.iter().any(|&c| !(value[c as usize] > 0.0 && value[c as usize].is_finite())) {
            return None;
        }
        Some(self.results.iter().map(|&r| value[r as usize]).collect())
    }

    /// Floating-point operations per call (each arithmetic operation and square root one;
    /// elementary functions one each as well, listed by [`Program::transcendentals`]).
    pub fn flops(&self) -> usize {
        self.ops.iter().map(Op::flops).sum()
    }

    /// The number of sines, cosines and other elementary functions per call.
    pub fn transcendentals(&self) -> usize {
        self.ops.iter().filter(|op| matches!(op, Op::Sin(_) | Op::Cos(_) | Op::Tan(_) | Op::Exp(_) | Op::Ln(_) | Op::Atan2(..) | Op::Asin(_) | Op::Acos(_) | Op::Atan(_) | Op::Powf(..))).count()
    }
}
