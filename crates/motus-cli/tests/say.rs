//! `motus say`: the seed's orders run to the planned angles, queries are answered, the
//! interactive prompt keeps the state, and errors point at the word.

use std::io::Write;
use std::process::{Command, Stdio};

fn motus(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_motus")).args(args).current_dir(dir).output().unwrap()
}

#[test]
fn seed_orders_run_to_their_planned_angles() {
    let dir = tempfile::tempdir().unwrap();
    let o = motus(&["say", "abduct the arm rapidly, and flex the elbow", "-o", "out"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("abduction of the arm: shoulder_adduction 0.0° → -81.0°"), "{text}");
    assert!(text.contains("→ shoulder_adduction reached -81.00° (target -81.00°)") && text.contains("→ elbow_flexion reached 67.50° (target 67.50°)"), "{text}");
    let states = motus_io::table::read_table(&dir.path().join("out/states.sto")).unwrap();
    let last = states.row(states.nrows() - 1);
    let c = states.column("elbow_flexion").unwrap();
    assert!((last[c] - 67.5).abs() < 0.01);
    let o = motus(&["say", "move the wrist to the position 0.3 -0.25 0.35, then is the elbow flexed?", "-o", "cart"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.contains("0.0 mm from the target") && text.contains("yes, the elbow is"), "{text}");
}

#[test]
fn interactive_prompt_keeps_the_state_and_history() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_motus"))
        .args(["say", "--model", "builtin:arm2", "-o", "session"])
        .current_dir(dir.path())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b"flex the elbow to 60 degrees\nwhat is the elbow angle?\nflx the arm\nhistory\nquit\n").unwrap();
    let o = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    assert!(text.contains("the elbow: elbow_flexion 60.0°"), "the query sees the state after the first order: {text}");
    assert!(text.contains("did you mean 'flex'"), "errors are reported and the session goes on: {text}");
    assert!(text.contains("  1  flex the elbow to 60 degrees") && text.contains("  2  what is the elbow angle?"), "{text}");
    assert!(dir.path().join("session/states.sto").exists());
}

#[test]
fn bad_orders_fail_with_a_caret() {
    let dir = tempfile::tempdir().unwrap();
    let o = motus(&["say", "abduct the arm rapidly, and flx the elbow"], dir.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("unknown word 'flx'; did you mean 'flex'?") && err.contains("^^^"), "{err}");
    let o = motus(&["say", "abduct the knee", "--model", "builtin:arm2"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no abduction of the knee"));
    assert!(!dir.path().join("motus_say").exists());
}

#[test]
fn vocabulary_from_a_file_or_the_model_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("words.toml"), "[[joint]]\nparts = [\"hand\"]\nmovement = \"flexion\"\ncoordinate = \"elbow_flexion\"\n").unwrap();
    let o = motus(&["say", "flex the hand to 30 degrees", "--model", "builtin:arm2", "--vocabulary", "words.toml", "-o", "a"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("→ elbow_flexion reached 30.00°"));
    assert!(motus(&["model", "convert", "builtin:arm2", "arm2.toml"], d).status.success());
    let mut model = std::fs::read_to_string(d.join("arm2.toml")).unwrap();
    model.push_str("\n[vocabulary]\n[[vocabulary.joint]]\nparts = [\"hand\"]\nmovement = \"flexion\"\ncoordinate = \"elbow_flexion\"\n");
    std::fs::write(d.join("arm2.toml"), model).unwrap();
    let o = motus(&["say", "flex the hand to 40 degrees, and raise the arm slightly", "--model", "arm2.toml", "-o", "b"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("→ elbow_flexion reached 40.00°"), "the model file's own words");
    let o = motus(&["say", "flex the hand", "--model", "builtin:arm2", "--vocabulary", "nope.toml"], d);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn controllers_can_be_chosen_and_out_of_range_targets_are_clamped() {
    let dir = tempfile::tempdir().unwrap();
    let o = motus(&["say", "flex the elbow to 200 degrees", "-o", "a"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.contains("outside elbow_flexion's range") && text.contains("reached 150.00°"), "{text}");
    let o = motus(&["say", "flex the elbow to 60 degrees", "--controller", "pid", "-o", "b"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    let reached: f64 = text.split("reached ").nth(1).unwrap().split('°').next().unwrap().parse().unwrap();
    assert!((reached - 60.0).abs() < 2.0, "PID ends within 2° of its target: {text}");
    let o = motus(&["say", "move the wrist to the position 0.3 -0.25 0.35", "--controller", "contact", "-o", "c"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    let mm: f64 = text.split(" mm from the target").next().unwrap().rsplit(", ").next().unwrap().parse().unwrap();
    assert!(mm < 5.0, "constraint-based control ends within 5 mm: {text}");
    let o = motus(&["say", "flex the elbow", "--controller", "magic"], dir.path());
    assert_eq!(o.status.code(), Some(2));
}
