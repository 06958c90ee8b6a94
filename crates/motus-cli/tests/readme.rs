//! Every command of the README's "Command line" block runs as written from the repository
//! root and exits 0 (the interactive `motus say` is fed an empty input).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("repository root")
}

/// The shell commands of the first `sh` block after `## Command line`, continuation lines
/// joined and comments dropped.
fn commands() -> Vec<Vec<String>> {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README");
    let section = &readme[readme.find("## Command line").expect("section")..];
    let block = &section[section.find("```sh").expect("block") + 5..];
    let block = &block[..block.find("```").expect("end of block")];
    let joined = block.replace("\\\n", " ");
    joined
        .lines()
        .map(|l| l.split(" #").next().unwrap_or("").trim())
        .filter(|l| !l.is_empty())
        .map(|l| {
            let mut words = vec![];
            let mut rest = l;
            while let Some(start) = rest.find(|c: char| !c.is_whitespace()) {
                rest = &rest[start..];
                let (word, tail) = if let Some(quoted) = rest.strip_prefix('"') {
                    let end = quoted.find('"').expect("closing quote");
                    (quoted[..end].to_string(), &quoted[end + 1..])
                } else {
                    let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
                    (rest[..end].to_string(), &rest[end..])
                };
                words.push(word);
                rest = tail;
            }
            words
        })
        .collect()
}

#[test]
fn every_readme_command_runs_as_written() {
    let commands = commands();
    assert!(commands.len() >= 20, "{} commands", commands.len());
    for words in &commands {
        assert_eq!(words[0], "motus", "{words:?}");
        let o = Command::new(env!("CARGO_BIN_EXE_motus"))
            .args(&words[1..])
            .current_dir(root())
            .stdin(Stdio::null())
            .output()
            .expect("motus runs");
        assert!(o.status.success(), "{}: {}", words.join(" "), String::from_utf8_lossy(&o.stderr));
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(!out.contains("Some(") && !out.contains("-0.0°") && !out.contains("(deg or m)"), "{}: debug text or unitless numbers in\n{out}", words.join(" "));
    }
}
