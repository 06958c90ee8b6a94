//! The CLI's side of the progress and cancel contract: an indicatif bar per stage, and
//! Ctrl-C as a cancel request (the run stops at its next instant and keeps what it had).

use indicatif::{ProgressBar, ProgressStyle};
use motus_sim::{Cancel, Progress};
use std::path::PathBuf;

/// A progress bar on standard error, one per stage.
#[derive(Default)]
pub struct Bar {
    bar: Option<ProgressBar>,
}

impl Progress for Bar {
    fn stage(&mut self, name: &str, total: u64, unit: &str) {
        self.finish();
        let bar = ProgressBar::new(total);
        let template = format!("{name} {{bar:40}} {{pos}}/{{len}} {unit} {{elapsed}} (eta {{eta}})");
        bar.set_style(ProgressStyle::with_template(&template).unwrap_or_else(|_| ProgressStyle::default_bar()));
        self.bar = Some(bar);
    }

    fn advance(&mut self, done: u64) {
        if let Some(bar) = &self.bar {
            bar.set_position(done);
        }
    }

    fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.finish();
    }
}

/// A cancel token that Ctrl-C sets (a second Ctrl-C ends the process at once).
pub fn cancel_on_interrupt() -> Cancel {
    let cancel = Cancel::new();
    let flag = cancel.clone();
    let _ = ctrlc::set_handler(move || {
        if flag.is_cancelled() {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: stopping at the next instant and keeping the results so far (Ctrl-C again to quit at once)");
        flag.cancel();
    });
    cancel
}

/// Names the files written, grouped by folder.
pub fn print_written(paths: &[PathBuf]) {
    let Some(dir) = paths.first().and_then(|p| p.parent()) else { return };
    if paths.iter().all(|p| p.parent() == Some(dir)) {
        let names: Vec<String> = paths.iter().filter_map(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()).collect();
        println!("wrote in {}: {}", dir.display(), names.join(", "));
    } else {
        println!("wrote {}", paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "));
    }
}
