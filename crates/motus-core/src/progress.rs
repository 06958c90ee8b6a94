//! Progress and cancellation for long calls: one [`Progress`] sink and one [`Cancel`] token
//! shared by every front-end (the CLI draws a bar, the studio streams, Python calls back).
//!
//! A long call announces each stage with [`Progress::stage`], reports completed units with
//! [`Progress::advance`], and checks [`Cancel::is_cancelled`] at every unit of work (a control
//! instant, a frame). A cancelled call stops within one unit and returns what it had.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Where a long call reports how far it is.
pub trait Progress {
    /// A new stage begins: `name` (e.g. "IK") over `total` units (`unit`: "frames",
    /// "control instants").
    fn stage(&mut self, name: &str, total: u64, unit: &str);
    /// `done` units of the current stage are complete.
    fn advance(&mut self, done: u64);
    /// The current stage is over.
    fn finish(&mut self) {}
}

/// A progress sink that reports nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct Silent;

impl Progress for Silent {
    fn stage(&mut self, _: &str, _: u64, _: &str) {}
    fn advance(&mut self, _: u64) {}
}

/// A cancel token: cheap to clone, shared between the caller (or a signal handler, or a
/// closed browser tab) and the running call.
#[derive(Debug, Default, Clone)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// A token that is not cancelled.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks every call holding this token to stop at its next unit of work.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether [`cancel`](Self::cancel) was called.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// Clears the request, so that the token can serve the next call (an interactive
    /// session's next order).
    pub fn reset(&self) {
        self.0.store(false, Ordering::Relaxed);
    }
}
