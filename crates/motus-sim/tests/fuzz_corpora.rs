//! Replays what coverage-guided fuzzing found (tools/fuzz; fuzz/corpus/TARGET, minimized and
//! committed) through every reader: each input gives a value or an error message, never a
//! panic, and within a second.

use motus_sim::readers::Reader;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())).flatten() {
        if e.path().is_dir() {
            files(&e.path(), out);
        } else {
            out.push(e.path());
        }
    }
}

#[test]
fn every_reader_survives_its_fuzz_corpus() {
    for reader in Reader::ALL {
        let corpus = root().join("fuzz/corpus").join(reader.name());
        let mut inputs = vec![];
        files(&corpus, &mut inputs);
        assert!(!inputs.is_empty(), "{}: the committed corpus is empty", corpus.display());
        let (mut accepted, mut slowest) = (0, (Duration::ZERO, PathBuf::new()));
        for input in &inputs {
            let data = std::fs::read(input).unwrap();
            let start = Instant::now();
            let result = std::panic::catch_unwind(|| reader.read(&data));
            let took = start.elapsed();
            match result {
                Ok(Ok(())) => accepted += 1,
                Ok(Err(message)) => assert!(!message.trim().is_empty(), "{}: an empty error message", input.display()),
                Err(_) => panic!("{}: panicked on {}", reader.name(), input.display()),
            }
            if took > slowest.0 {
                slowest = (took, input.clone());
            }
        }
        eprintln!("{}: {} inputs, {accepted} accepted, slowest {:.1} ms", reader.name(), inputs.len(), 1e3 * slowest.0.as_secs_f64());
        assert!(slowest.0 < Duration::from_secs(1), "{}: {} took {:?}", reader.name(), slowest.1.display(), slowest.0);
    }
}
