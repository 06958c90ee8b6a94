//! `motus say`: the orders of Multon et al. 1997 run to the planned angles, queries are answered, the
//! interactive prompt keeps the state, and errors point at the word.

use std::io::Write;
use std::process::{Command, Stdio};

fn motus(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_motus")).args(args).current_dir(dir).output().unwrap()
}

#[test]
fn the_papers_orders_run_to_their_planned_angles() {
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
fn controllers_can_be_chosen_and_out_of_range_targets_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let o = motus(&["say", "flex the elbow to 200 degrees", "-o", "a"], dir.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("to 200.0° is out of range: elbow_flexion allows 0.0° to 150.0° of flexion"), "{err}");
    assert!(!dir.path().join("a").exists(), "nothing moved, nothing written");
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

/// The end-to-end checks on the 11-DOF shoulder-arm, whose scapula glides on the
/// thorax: the joint orders end within 2° of their defuzzified targets, the Cartesian one
/// within 5 mm, and the scapular contact holds throughout.
#[test]
fn orders_run_on_the_eleven_dof_shoulder() {
    let dir = tempfile::tempdir().unwrap();
    let m = motus_core::models::shoulder11();
    let contact_error = |path: &std::path::Path| {
        let states = motus_io::table::read_table(path).unwrap();
        let mut set = motus_core::ConstraintSet::new(&m, motus_core::models::shoulder11_constraints(&m), motus_core::Enforcement::Lagrange { alpha: 20.0, beta: 20.0 });
        (0..states.nrows())
            .map(|r| {
                let q: Vec<f64> = m.v_names.iter().map(|n| states.row(r)[states.column(n).unwrap()].to_radians()).collect();
                set.largest_violation(&m, &q)
            })
            .fold(0.0, f64::max)
    };
    let o = motus(&["say", "abduct the arm rapidly, then flex the elbow", "--model", "builtin:shoulder11", "-o", "joint"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let reached = |name: &str| -> (f64, f64) {
        let line = text.lines().find(|l| l.contains(&format!("→ {name} reached"))).unwrap_or_else(|| panic!("{text}"));
        let nums: Vec<f64> = line.split(['°', ' ', '(']).filter_map(|w| w.parse().ok()).collect();
        (nums[0], nums[1])
    };
    for name in ["shoulder_abduction", "elbow_flexion"] {
        let (got, target) = reached(name);
        assert!((got - target).abs() < 2.0 && target > 20.0, "{name}: {got}° for {target}°\n{text}");
    }
    let states = motus_io::table::read_table(&dir.path().join("joint/states.sto")).unwrap();
    let last = states.row(states.nrows() - 1);
    assert!((last[states.column("shoulder_abduction").unwrap()] - reached("shoulder_abduction").1).abs() < 2.0);
    let joint_contact = contact_error(&dir.path().join("joint/states.sto"));
    assert!(joint_contact < 1e-6, "scapular contact error {joint_contact:e}");
    let o = motus(&["say", "move the wrist to the position 0.25 -0.25 0.25", "--model", "builtin:shoulder11", "-o", "cart"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mm: f64 = text.lines().find(|l| l.contains("mm from the target")).and_then(|l| l.split(", ").last()).and_then(|w| w.split(' ').next()).and_then(|w| w.parse().ok()).unwrap_or_else(|| panic!("{text}"));
    assert!(mm < 5.0, "wrist {mm} mm from the target\n{text}");
    let cart_contact = contact_error(&dir.path().join("cart/states.sto"));
    assert!(cart_contact < 1e-6, "scapular contact error {cart_contact:e}");
    // PID on the closed-loop arm: the stable PD servo at 1 kHz.
    let o = motus(&["say", "abduct the arm", "--model", "builtin:shoulder11", "--controller", "pid", "-o", "pid"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let line = text.lines().find(|l| l.contains("→ shoulder_abduction reached")).unwrap_or_else(|| panic!("{text}"));
    let nums: Vec<f64> = line.split(['°', ' ', '(']).filter_map(|w| w.parse().ok()).collect();
    assert!((nums[0] - nums[1]).abs() < 2.0, "{line}");
    let states = motus_io::table::read_table(&dir.path().join("pid/states.sto")).unwrap();
    assert!((states.time[1] - states.time[0] - 1e-3).abs() < 1e-9, "results at 1 kHz");
    // Protracting the scapula alone would lift it off the thorax: the contact holds it back,
    // and the outcome says so.
    let o = motus(&["say", "protract the scapula", "--model", "builtin:shoulder11", "-o", "scap"], dir.path());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.contains("held back by the model's constraints"), "{text}");
    eprintln!("contact error: joint orders {joint_contact:.1e}, Cartesian order {cart_contact:.1e}; wrist {mm} mm");
}
