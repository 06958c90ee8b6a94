//! The interactive `motus say` prompt driven through a pseudo-terminal, as a person types:
//! banner, orders, line-editing history (the up arrow), undo, help, Ctrl-C at the prompt,
//! and the results written as the session goes.

use rexpect::session::spawn_command;
use std::process::Command;

#[test]
fn the_prompt_is_a_tool_people_can_work_in() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("session");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_motus"));
    cmd.args(["say", "--model", "builtin:arm2", "--output", out.to_str().expect("path")]);
    let mut p = spawn_command(cmd, Some(30_000)).expect("spawn in a pseudo-terminal");
    p.exp_string("Motus orders on 'arm2' (2 coordinates: shoulder_flexion, elbow_flexion)").expect("banner");
    p.exp_string("motus> ").expect("prompt");
    p.send_line("flex the elbow to 90 degrees").expect("send");
    p.exp_string("elbow_flexion reached 90.00").expect("the order runs");
    p.exp_string("states.sto").expect("the files are named when first written");
    assert!(out.join("states.sto").exists(), "results written as the session goes");
    p.exp_string("motus> ").expect("prompt");
    p.send_line("where is the elbow?").expect("send");
    p.exp_string("is at [").expect("a position query");
    p.send_line("undo").expect("send");
    p.exp_string("undid \"flex the elbow to 90 degrees\"").expect("undo");
    p.exp_string("motus> ").expect("prompt");
    p.send_control('c').expect("Ctrl-C");
    p.exp_string("nothing is moving").expect("Ctrl-C at the prompt keeps the session");
    p.exp_string("motus> ").expect("prompt");
    // Up arrow three times: "undo", "where is the elbow?", then the first order again.
    for _ in 0..3 {
        p.send("\x1b[A").expect("up arrow");
        p.flush().expect("flush");
        std::thread::sleep(std::time::Duration::from_millis(150));
    }
    p.send("\r").expect("enter");
    p.flush().expect("flush");
    p.exp_string("elbow_flexion reached 90.00").expect("the recalled order runs again");
    p.exp_string("motus> ").expect("prompt");
    p.send_line("extend it by 30 degrees").expect("send");
    p.exp_string("elbow_flexion reached 60.00").expect("'it' is the elbow of the previous order");
    p.send_line("flex the tail").expect("send");
    p.exp_string("unknown word 'tail'").expect("a located refusal, the session goes on");
    p.send_line("help").expect("send");
    p.exp_string("commands   help, history, undo").expect("help");
    p.send_line("history").expect("send");
    p.exp_string("flex the elbow to 90 degrees").expect("history lists the orders");
    p.send_line("quit").expect("send");
    p.exp_eof().expect("quit ends the session");
    let states = motus_io::table::read_table(&out.join("states.sto")).expect("states.sto");
    let elbow = states.column("elbow_flexion").expect("column");
    assert!((states.row(states.nrows() - 1)[elbow] - 60.0).abs() < 0.01, "the session's motion is in the results");
    let peak = states.column_values(elbow).iter().copied().fold(f64::MIN, f64::max);
    assert!((peak - 90.0).abs() < 0.05 && states.nrows() < 3000, "the undone order is not in the results ({} rows)", states.nrows());
}
