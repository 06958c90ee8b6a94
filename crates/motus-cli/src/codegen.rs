//! `motus codegen MODEL --lang rust|c --out DIR`: model-specific straight-line code.

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use motus_codegen::{sources, write_folder, Function, Lang};
use std::path::PathBuf;

/// The output language.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum Language {
    /// A `#![no_std]` Rust crate without dependencies.
    Rust,
    /// One C99 source and header.
    C,
}

/// Arguments of `motus codegen`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus codegen builtin:human40 --lang c --out generated/human40_c\n  motus codegen builtin:human40_hill --lang rust --out generated/human40 --functions rnea,aba,moment_arms\n\nWHAT IT DOES (Multon et al. 1997 generate each model's simulation code from its parameter file):\n  Motus's own algorithms run once on a symbolic number: every operation they would perform on\n  this model is recorded, with the model's constants folded in (axes, placements, masses),\n  terms that are zero dropped and repeated subexpressions computed once. What is left is the\n  model's straight-line program, without loops, branches, allocation or dependencies: for\n  controllers on small embedded computers (Rusta et al. 2023) or for speed.\n\nFUNCTIONS (--functions, comma-separated; all that apply by default):\n  fk              every body's pose in ground: rotation (row-major) and origin (m)\n  rnea            inverse dynamics tau = M(q) a + C(q, v) v + g(q)\n  crba            the joint-space inertia matrix M(q), row-major\n  aba             forward dynamics a = M(q)^-1 (tau - C(q, v) v - g(q)); it returns false\n                  (Rust) or 0 (C) when a joint's articulated inertia is not positive definite\n  rnea_derivatives  dtau/dq and dtau/dv, row-major nv x nv, along the velocity directions (as\n                  Motus's analytic derivatives: free and ball joints turn in the child frame)\n  muscle_lengths  muscle-tendon lengths along via-point paths (m)\n  moment_arms     moment arms r = -dl/dq, muscles x nv (m)\n  Muscles over wrap surfaces or through conditional or moving path points are left out of the\n  muscle functions and listed in the header. Joints driven by spline functions (OpenSim's knees)\n  and moment arms about ball joints other than a free base are refused by name.\n\nOUTPUT (written all at once; a folder from an earlier run is replaced, any other is refused):\n  rust  Cargo.toml, src/lib.rs (the functions, on fixed-size arrays), src/math.rs (no_std sqrt,\n        sin, cos); `#![no_std]`, no dependencies, no allocation.\n  c     MODEL.h and MODEL.c: C99 (gcc -std=c99 -Wall -Wextra -Werror clean), <math.h> only;\n        functions named MODEL_rnea and so on.")]
pub struct CodegenArgs {
    /// The model: builtin:NAME, a .osim, .toml or .urdf file.
    model: String,
    /// The language of the generated code.
    #[arg(long, value_enum)]
    lang: Language,
    /// The folder to write.
    #[arg(long)]
    out: PathBuf,
    /// The functions to generate, comma-separated (fk, rnea, crba, aba, rnea_derivatives, muscle_lengths, moment_arms).
    #[arg(long, value_delimiter = ',')]
    functions: Option<Vec<String>>,
}

/// Runs `motus codegen`.
pub fn run(args: CodegenArgs) -> Result<()> {
    let functions = match &args.functions {
        Some(names) => {
            let mut list = vec![];
            for name in names {
                match Function::parse(name.trim()) {
                    Some(f) => list.push(f),
                    None => bail!("--functions: unknown function '{name}'; expected some of {}", Function::ALL.map(Function::name).join(", ")),
                }
            }
            Some(list)
        }
        None => None,
    };
    let loaded = motus_io::load_system(&args.model).with_context(|| format!("loading {}", args.model))?;
    let lang = match args.lang {
        Language::Rust => Lang::Rust,
        Language::C => Lang::C,
    };
    let generated = sources(&loaded.system, &args.model, lang, functions.as_deref())?;
    write_folder(&args.out, &generated.files)?;
    for p in &generated.programs {
        println!("{}: {} floating-point operations ({} elementary functions)", p.name, p.flops(), p.transcendentals());
    }
    for r in &generated.left_out {
        println!("left out: {r}");
    }
    println!("wrote {}", args.out.display());
    Ok(())
}
