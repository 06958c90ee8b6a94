//! Straight-line source for [`Program`]s: a `#![no_std]` Rust crate without dependencies, or
//! one C99 source and header. Every tape node is one `let` (or `const double`) assignment;
//! constants are written inline with all their digits.

use crate::program::Program;
use crate::tape::Op;
use std::fmt::Write;

/// What the emitted code cannot express.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{function}: needs {what}, which the no_std Rust output does not provide (generate C, which uses <math.h>)")]
pub struct EmitError {
    /// Function name.
    pub function: String,
    /// The operation.
    pub what: &'static str,
}

fn literal(x: f64, lang: Lang) -> String {
    if x.is_nan() {
        return lang.word("f64::NAN", "NAN").into();
    }
    if x.is_infinite() {
        let inf = lang.word("f64::INFINITY", "INFINITY");
        return if x > 0.0 { inf.into() } else { format!("(-{inf})") };
    }
    let s = format!("{x:?}");
    if x < 0.0 {
        format!("({s})")
    } else {
        s
    }
}

/// Node `id` as an operand: its literal when constant, else its variable.
fn operand(p: &Program, id: u32, lang: Lang) -> String {
    match p.ops[id as usize] {
        Op::Const(bits) => literal(f64::from_bits(bits), lang),
        _ => format!("t{id}"),
    }
}

/// The target language.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lang {
    /// A `#![no_std]` Rust crate.
    Rust,
    /// C99.
    C,
}

impl Lang {
    /// `rust` or `c`, as the language says it.
    fn word(self, rust: &'static str, c: &'static str) -> &'static str {
        match self {
            Lang::Rust => rust,
            Lang::C => c,
        }
    }
}

/// The right-hand side of node `k`.
fn expression(p: &Program, k: usize, lang: Lang, input: &[(String, usize)]) -> Result<String, EmitError> {
    let t = |id: u32| operand(p, id, lang);
    let call = |f: &str, a: u32| format!("{f}({})", t(a));
    Ok(match (p.ops[k], lang) {
        (Op::Input(i), _) => {
            let (name, at) = &input[i as usize];
            format!("{name}[{at}]")
        }
        (Op::Const(bits), _) => literal(f64::from_bits(bits), lang),
        (Op::Add(a, b), _) => format!("{} + {}", t(a), t(b)),
        (Op::Sub(a, b), _) => format!("{} - {}", t(a), t(b)),
        (Op::Mul(a, b), _) => format!("{} * {}", t(a), t(b)),
        (Op::Div(a, b), _) => format!("{} / {}", t(a), t(b)),
        (Op::Neg(a), _) => format!("-{}", t(a)),
        (Op::Sqrt(a), _) => call("sqrt", a),
        (Op::Sin(a), _) => call("sin", a),
        (Op::Cos(a), _) => call("cos", a),
        (Op::Abs(a), _) => call(lang.word("abs", "fabs"), a),
        (Op::Tan(a), Lang::C) => call("tan", a),
        (Op::Exp(a), Lang::C) => call("exp", a),
        (Op::Ln(a), Lang::C) => call("log", a),
        (Op::Asin(a), Lang::C) => call("asin", a),
        (Op::Acos(a), Lang::C) => call("acos", a),
        (Op::Atan(a), Lang::C) => call("atan", a),
        (Op::Atan2(a, b), Lang::C) => format!("atan2({}, {})", t(a), t(b)),
        (Op::Powf(a, c), Lang::C) => format!("pow({}, {})", t(a), literal(f64::from_bits(c), lang)),
        (op, Lang::Rust) => {
            let what = match op {
                Op::Tan(_) => "tan",
                Op::Exp(_) => "exp",
                Op::Ln(_) => "ln",
                Op::Asin(_) => "asin",
                Op::Acos(_) => "acos",
                Op::Atan(_) => "atan",
                Op::Atan2(..) => "atan2",
                _ => "powf",
            };
            return Err(EmitError { function: p.name.clone(), what });
        }
    })
}

/// Input index → (argument name, position).
fn input_slots(p: &Program) -> Vec<(String, usize)> {
    p.inputs.iter().flat_map(|a| (0..a.len).map(move |k| (a.name.clone(), k))).collect()
}

/// Output entries: (argument name, position, result node).
fn output_slots(p: &Program) -> Vec<(String, usize, u32)> {
    let names = p.outputs.iter().flat_map(|a| (0..a.len).map(move |k| (a.name.clone(), k)));
    names.zip(&p.results).map(|((n, k), &r)| (n, k, r)).collect()
}

/// Each sine node with a cosine node of the same angle, and back.
fn sine_cosine_pairs(p: &Program) -> std::collections::HashMap<usize, usize> {
    let mut cosine_of = std::collections::HashMap::new();
    for (k, op) in p.ops.iter().enumerate() {
        if let Op::Cos(a) = op {
            cosine_of.insert(*a, k);
        }
    }
    let mut pairs = std::collections::HashMap::new();
    for (k, op) in p.ops.iter().enumerate() {
        if let Some(&c) = if let Op::Sin(a) = op { cosine_of.get(a) } else { None } {
            pairs.insert(k, c);
            pairs.insert(c, k);
        }
    }
    pairs
}

/// The function body: one assignment per node. Without checks, each output is stored as
/// soon as its node is computed (short live ranges); with checks, all are stored after them,
/// so that a failed check leaves the outputs untouched. In Rust, a sine and a cosine of the
/// same angle are computed by one `sin_cos`.
fn body(p: &Program, lang: Lang, indent: &str) -> Result<String, EmitError> {
    let input = input_slots(p);
    let value = |id: u32| operand(p, id, lang);
    let slots = output_slots(p);
    let early = p.checks.is_empty();
    let mut stores: Vec<Vec<(String, usize)>> = vec![vec![]; p.ops.len()];
    let mut out = String::new();
    for (name, k, r) in &slots {
        match p.ops[*r as usize] {
            Op::Const(_) if early => writeln!(out, "{indent}{name}[{k}] = {};", value(*r)).expect("writing to a String"),
            _ if early => stores[*r as usize].push((name.clone(), *k)),
            _ => {}
        }
    }
    let partner = if lang == Lang::Rust { sine_cosine_pairs(p) } else { std::collections::HashMap::new() };
    for k in 0..p.ops.len() {
        if matches!(p.ops[k], Op::Const(_)) || partner.get(&k).is_some_and(|&other| other < k) {
            continue;
        }
        let defined = match partner.get(&k) {
            Some(&other) => {
                let (sin, cos) = if matches!(p.ops[k], Op::Sin(_)) { (k, other) } else { (other, k) };
                writeln!(out, "{indent}let (t{sin}, t{cos}) = sin_cos(t{});", p.ops[k].operands().0[0]).expect("writing to a String");
                vec![k, other]
            }
            None => {
                let declare = lang.word("let", "const double");
                writeln!(out, "{indent}{declare} t{k} = {};", expression(p, k, lang, &input)?).expect("writing to a String");
                vec![k]
            }
        };
        for d in defined {
            for (name, at) in &stores[d] {
                writeln!(out, "{indent}{name}[{at}] = t{d};").expect("writing to a String");
            }
        }
    }
    if !p.checks.is_empty() {
        let max = lang.word("f64::MAX", "DBL_MAX");
        let conditions: Vec<String> = p.checks.iter().map(|&c| format!("({0} > 0.0 && {0} <= {max})", value(c))).collect();
        let all = conditions.join(&format!(" &&\n{indent}    "));
        let test = match lang {
            Lang::Rust => format!("!({all})"),
            Lang::C => format!("(!({all}))"),
        };
        writeln!(out, "{indent}if {test} {{\n{indent}    return {};\n{indent}}}", lang.word("false", "0")).expect("writing to a String");
        for (name, k, r) in &slots {
            writeln!(out, "{indent}{name}[{k}] = {};", value(*r)).expect("writing to a String");
        }
        writeln!(out, "{indent}return {};", lang.word("true", "1")).expect("writing to a String");
    }
    Ok(out)
}

fn doc_lines(p: &Program, prefix: &str) -> String {
    let mut s = format!("{prefix} {}\n{prefix}\n", p.doc);
    for a in &p.inputs {
        s += &format!("{prefix} - `{}` ({}): {}\n", a.name, a.len, a.doc);
    }
    for a in &p.outputs {
        s += &format!("{prefix} - `{}` ({}, written): {}\n", a.name, a.len, a.doc);
    }
    s += &format!("{prefix}\n{prefix} {} floating-point operations ({} elementary functions).\n", p.flops(), p.transcendentals());
    s
}

/// The Rust function for `p`.
pub fn rust_function(p: &Program) -> Result<String, EmitError> {
    let mut args: Vec<String> = p.inputs.iter().map(|a| format!("{}: &[f64; {}]", a.name, a.len)).collect();
    args.extend(p.outputs.iter().map(|a| format!("{}: &mut [f64; {}]", a.name, a.len)));
    let ret = if p.checks.is_empty() { "" } else { " -> bool" };
    Ok(format!(
        "{}#[allow(clippy::all, unused_parens)]\n#[inline(never)]\npub fn {}({}){ret} {{\n{}}}\n",
        doc_lines(p, "///"),
        p.name,
        args.join(", "),
        body(p, Lang::Rust, "    ")?
    ))
}

/// The C declaration (without `;`) for `p`, with `prefix` before the name.
pub fn c_declaration(p: &Program, prefix: &str) -> String {
    let mut args: Vec<String> = p.inputs.iter().map(|a| format!("const double {}[{}]", a.name, a.len)).collect();
    args.extend(p.outputs.iter().map(|a| format!("double {}[{}]", a.name, a.len)));
    let ret = if p.checks.is_empty() { "void" } else { "int" };
    format!("{ret} {prefix}{}({})", p.name, args.join(", "))
}

/// The C header comment for `p`.
pub fn c_doc(p: &Program) -> String {
    let mut s = String::from("/*\n");
    s += &doc_lines(p, " *");
    if !p.checks.is_empty() {
        s += " * Returns 1, or 0 (outputs untouched) when a pivot is not positive and finite.\n";
    }
    s + " */\n"
}

/// The C definition for `p`.
pub fn c_function(p: &Program, prefix: &str) -> Result<String, EmitError> {
    let unused: String = p.inputs.iter().chain(&p.outputs).map(|a| format!("    (void){};\n", a.name)).collect();
    Ok(format!("{} {{\n{unused}{}}}\n", c_declaration(p, prefix), body(p, Lang::C, "    ")?))
}
