//! Model-specific code generation (Multon et al. 1997 generate each model's simulation code
//! from its parameter file; Rusta et al. 2023 aim at controllers on small embedded computers).
//!
//! The generic algorithms of motus-core and motus-muscle are run once on a symbolic scalar
//! ([`tape::Sym`]): every operation they perform on the model at hand is recorded with its
//! constants folded and equal subexpressions shared, which leaves the straight-line program of
//! that model, emitted as a `#![no_std]` Rust crate or as C99 ([`generate`]). The generated
//! functions compute what the generic ones compute, in the same order of operations up to
//! the folded terms.

mod body_frame;
pub mod emit;
pub mod functions;
pub mod generate;
pub mod program;
mod sym;
pub mod tape;
mod unroll;

pub use emit::{EmitError, Lang};
pub use functions::{program, Function};
pub use generate::{c_sources, rust_crate, sources, write_folder, CodegenError, Generated, Header, WriteError};
pub use program::{Program, TraceError};
