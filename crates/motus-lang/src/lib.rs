//! # motus-lang
//!
//! Orders in natural language (Multon et al. 1997 §4): "abduct the arm rapidly, and flex the elbow",
//! "move the wrist to the position 0.3 -0.2 0.4", "is the elbow flexed?". The text goes
//! through lexical analysis ([`lexer`]), a grammar of orders and queries ([`parser`]) over a
//! medical movement vocabulary ([`vocabulary`]), and semantic analysis against a model's
//! coordinates with fuzzy qualifiers for amplitude and speed ([`fuzzy`]), giving a
//! [`Plan`]: groups of elementary motions run in sequence, the motions of a group together.
//! Errors point at the word with a caret and suggest the closest known word.

#![warn(clippy::unwrap_used)]

pub mod fuzzy;
pub mod lexer;
pub mod parser;
pub mod planner;
pub mod vocabulary;

pub use fuzzy::{Fuzzy, Term};
pub use parser::{parse, Clause, Order, Query, Sentence};
pub use planner::{plan, CartesianMotion, JointMotion, Plan, Step};
pub use vocabulary::{BodyTable, Movement};

/// A language error located in the input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}\n  {text}\n  {caret}")]
pub struct LangError {
    /// What is wrong (and the closest known word, if any).
    pub message: String,
    /// The input.
    pub text: String,
    /// Spaces and carets under the offending word.
    pub caret: String,
    /// Byte range of the offending word.
    pub span: (usize, usize),
}

impl LangError {
    /// An error on `span` of `text`.
    pub fn at(text: &str, span: (usize, usize), message: impl Into<String>) -> Self {
        let start = text[..span.0.min(text.len())].chars().count();
        let width = text[span.0.min(text.len())..span.1.min(text.len())].chars().count().max(1);
        Self { message: message.into(), text: text.to_string(), caret: format!("{}{}", " ".repeat(start), "^".repeat(width)), span }
    }
}
