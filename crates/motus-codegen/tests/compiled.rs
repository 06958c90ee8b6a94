//! The generated sources compiled by the real compilers (gcc -std=c99 -Wall -Wextra -Werror,
//! rustc on the `#![no_std]` crate) and run at random states: they equal the generic
//! algorithms to 1e-12 relative.

use motus_codegen::functions::{generic, random_inputs};
use motus_codegen::generate::identifier;
use motus_codegen::{c_sources, program, rust_crate, write_folder, Function, Header, Program};
use motus_muscle::Musculoskeletal;
use std::path::Path;
use std::process::Command;

const STATES: usize = 5;

/// The built-in models, compiled and run.
const MODELS: [&str; 5] = ["builtin:arm2", "builtin:arm5", "builtin:shoulder11", "builtin:human40_hill", "builtin:driver"];

/// Every function that applies to `spec`: the muscle functions need muscles, and the
/// driver's moment arms are refused (a free joint inside the tree; `traced.rs` checks the
/// refusal).
fn setup(spec: &str) -> (Musculoskeletal, Header, Vec<(Function, Program)>) {
    let system = motus_io::load_system(spec).unwrap().system;
    let m = &system.model;
    let header = Header { model: m.name.clone(), source: spec.into(), sizes: [m.nq, m.nv, m.nbodies(), system.muscles.len()], notes: vec![] };
    let refused = |f: &Function| (f.needs_muscles() && system.muscles.is_empty()) || (spec == "builtin:driver" && *f == Function::MomentArms);
    let applies = |f: &Function| !refused(f);
    let programs = Function::ALL.into_iter().filter(applies).map(|f| (f, program(&system, f).unwrap())).collect();
    (system, header, programs)
}

/// The command's standard output and error.
fn run(command: &mut Command, stdin: &str) -> (String, String) {
    use std::io::Write;
    let mut child = command.stdin(std::process::Stdio::piped()).stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn().unwrap();
    child.stdin.take().unwrap().write_all(stdin.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{:?} failed:\n{}", command, String::from_utf8_lossy(&out.stderr));
    (String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

/// Feeds every function its states, compares each printed line with the generic algorithm.
fn check(system: &Musculoskeletal, programs: &[(Function, Program)], execute: impl Fn(&str) -> String) {
    let mut stdin = String::new();
    let mut expected = vec![];
    for (f, p) in programs {
        for x in random_inputs(&system.model, p, STATES, 11) {
            stdin += &x.iter().map(|v| format!("{v:e}")).collect::<Vec<_>>().join(" ");
            stdin += "\n";
            expected.push((*f, generic(system, *f, &x).unwrap()));
        }
    }
    let printed = execute(&stdin);
    let lines: Vec<&str> = printed.lines().collect();
    assert_eq!(lines.len(), expected.len(), "{printed}");
    for (line, (f, want)) in lines.iter().zip(&expected) {
        let got: Vec<f64> = line.split_whitespace().map(|v| v.parse().unwrap()).collect();
        let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        let err = got.iter().zip(want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale;
        assert_eq!(got.len(), want.len(), "{}", f.name());
        assert!(err < 1e-12, "{} {}: relative error {err:e}", system.model.name, f.name());
    }
}

#[test]
fn generated_c_compiles_cleanly_and_equals_the_generic_algorithms() {
    for spec in MODELS {
        c_case(spec);
    }
}

fn c_case(spec: &str) {
    let (system, header, programs) = setup(spec);
    let list: Vec<Program> = programs.iter().map(|(_, p)| p.clone()).collect();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    write_folder(&out, &c_sources(&header, &list).unwrap()).unwrap();
    let id = identifier(&header.model);
    let mut main = format!("#include <stdio.h>\n#include \"{id}.h\"\nstatic void get(double *x, int n) {{ for (int k = 0; k < n; ++k) if (scanf(\"%lf\", &x[k]) != 1) x[k] = 0.0; }}\nstatic void put(const double *x, int n) {{ for (int k = 0; k < n; ++k) printf(\"%.17g \", x[k]); }}\nint main(void) {{\n");
    for (_, p) in &programs {
        let args: Vec<String> = p.inputs.iter().chain(&p.outputs).map(|a| a.name.clone()).collect();
        main += &format!("    for (int s = 0; s < {STATES}; ++s) {{\n");
        for a in p.inputs.iter().chain(&p.outputs) {
            main += &format!("        static double {}[{}];\n", a.name, a.len);
        }
        for a in &p.inputs {
            main += &format!("        get({}, {});\n", a.name, a.len);
        }
        main += &format!("        {id}_{}({});\n", p.name, args.join(", "));
        for a in &p.outputs {
            main += &format!("        put({}, {});\n", a.name, a.len);
        }
        main += "        printf(\"\\n\");\n    }\n";
    }
    main += "    return 0;\n}\n";
    std::fs::write(dir.path().join("main.c"), main).unwrap();
    let exe = dir.path().join("run");
    let status = Command::new("gcc")
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-O0", "-o"])
        .arg(&exe)
        .arg(out.join(format!("{id}.c")))
        .arg(dir.path().join("main.c"))
        .arg(format!("-I{}", out.display()))
        .arg("-lm")
        .output()
        .unwrap();
    assert!(status.status.success(), "gcc:\n{}", String::from_utf8_lossy(&status.stderr));
    check(&system, &programs, |stdin| run(&mut Command::new(&exe), stdin).0);
}

fn rustc() -> Command {
    Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
}

#[test]
fn generated_rust_is_a_no_std_crate_that_equals_the_generic_algorithms() {
    for spec in MODELS {
        rust_case(spec);
    }
}

fn rust_case(spec: &str) {
    let (system, header, programs) = setup(spec);
    let list: Vec<Program> = programs.iter().map(|(_, p)| p.clone()).collect();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("crate");
    let files = rust_crate(&header, &list).unwrap();
    let lib = &files.iter().find(|(p, _)| p == Path::new("src/lib.rs")).unwrap().1;
    assert!(lib.contains("#![no_std]"));
    write_folder(&out, &files).unwrap();
    let built = rustc()
        .args(["--edition", "2021", "--crate-type", "rlib", "--crate-name", "generated", "-C", "opt-level=0", "-D", "warnings", "--out-dir"])
        .arg(dir.path())
        .arg(out.join("src/lib.rs"))
        .output()
        .unwrap();
    assert!(built.status.success(), "rustc:\n{}", String::from_utf8_lossy(&built.stderr));
    let mut main = String::from("use std::io::Read;\nfn main() {\n    let mut text = String::new();\n    std::io::stdin().read_to_string(&mut text).unwrap();\n    let mut x = text.split_whitespace().map(|v| v.parse::<f64>().unwrap());\n    let put = |v: &[f64]| print!(\"{} \", v.iter().map(|x| format!(\"{x:e}\")).collect::<Vec<_>>().join(\" \"));\n");
    for (_, p) in &programs {
        main += &format!("    for _ in 0..{STATES} {{\n");
        for a in &p.inputs {
            main += &format!("        let mut {0} = [0.0; {1}];\n        for e in {0}.iter_mut() {{ *e = x.next().unwrap(); }}\n", a.name, a.len);
        }
        for a in &p.outputs {
            main += &format!("        let mut {} = [0.0; {}];\n", a.name, a.len);
        }
        let args: Vec<String> = p.inputs.iter().map(|a| format!("&{}", a.name)).chain(p.outputs.iter().map(|a| format!("&mut {}", a.name))).collect();
        let call = format!("generated::{}({})", p.name, args.join(", "));
        main += &if p.checks.is_empty() { format!("        {call};\n") } else { format!("        assert!({call});\n") };
        for a in &p.outputs {
            main += &format!("        put(&{});\n", a.name);
        }
        main += "        println!();\n    }\n";
    }
    main += "    let (mut trig, mut root) = (0.0f64, 0.0f64);\n";
    main += "    for k in 0..200001 { let x = -100.0 + 1e-3 * k as f64; let (s, c) = generated::math::sin_cos(x); trig = trig.max((s - x.sin()).abs()).max((c - x.cos()).abs()); }\n";
    main += "    for k in 0..20001 { let x = 10f64.powf(-12.0 + 1.2e-3 * k as f64); root = root.max((generated::math::sqrt(x) - x.sqrt()).abs() / x.sqrt()); }\n";
    main += "    eprintln!(\"{trig:e} {root:e}\");\n}\n";
    std::fs::write(dir.path().join("main.rs"), main).unwrap();
    let exe = dir.path().join("run");
    let built = rustc()
        .args(["--edition", "2021", "-C", "opt-level=0", "--extern"])
        .arg(format!("generated={}", dir.path().join("libgenerated.rlib").display()))
        .arg("-o")
        .arg(&exe)
        .arg(dir.path().join("main.rs"))
        .output()
        .unwrap();
    assert!(built.status.success(), "rustc:\n{}", String::from_utf8_lossy(&built.stderr));
    let errors = std::cell::RefCell::new(String::new());
    check(&system, &programs, |stdin| {
        let (out, err) = run(&mut Command::new(&exe), stdin);
        *errors.borrow_mut() = err;
        out
    });
    let errors = errors.into_inner();
    let [trig, root]: [f64; 2] = errors.split_whitespace().map(|v| v.parse().unwrap()).collect::<Vec<_>>().try_into().unwrap();
    assert!(trig < 2e-15, "the generated sin and cos differ from the standard library's by {trig:e} on [-100, 100]");
    assert!(root < 3e-16, "the generated square root differs from the standard library's by {root:e} (relative)");
}
