//! `motus say "ORDERS"`: orders in natural language, run by a `motus_sim::Session`.

use crate::progress::{print_written, Bar};
use anyhow::Result;
use clap::Args;
use motus_sim::{Cancel, Controllers, Session};
use std::path::PathBuf;

/// Arguments of `motus say`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLES:\n  motus say \"abduct the arm rapidly, and flex the elbow\"\n  motus say \"flex the elbow to 90 degrees slowly, then raise the arm moderately\" --model builtin:arm2\n  motus say \"move the wrist to the position 0.3 -0.25 0.35\"\n  motus say \"abduct the arm rapidly, then flex the elbow\" --model builtin:shoulder11\n  motus say \"is the elbow flexed? what is the elbow angle?\"\n  motus say                               # interactive: one order per line, 'history', 'quit'\n\n\
VOCABULARY:\n  movements  flex/flexion, extend/extension, abduct/abduction, adduct/adduction, rotate ... internally/\n             externally, pronate/supinate, elevate/depress, raise/lower, protract/retract,\n             dorsiflex/plantarflex, invert/evert\n  parts      arm, shoulder, clavicle, scapula, elbow, forearm, wrist, hand,\n             hip, thigh, leg, knee, ankle, foot, trunk, neck\n             (with left/right on two-sided models)\n  amplitude  slightly, moderately (default), strongly, completely   (fuzzy: % of the way to the limit)\n  speed      slowly, normally (default), rapidly                  (fuzzy: peak 30-300 °/s)\n  'and' runs motions together, 'then' in sequence; 'to 90 degrees' gives the angle.\n\n\
Joint orders are tracked by computed torque; Cartesian orders by a kinematic task.\n\
VOCABULARY FILE (--vocabulary, or a [vocabulary] section in a Motus model file):\n  [[joint]]  parts = [\"elbow\"]  movement = \"flexion\"  coordinate = \"r_elbow_flex\"  sign = 1\n  [[point]]  part = \"wrist\"  marker = \"r_radius_styloid\"\n  [fuzzy]    amplitude = { slightly = [0.0, 0.1, 0.25] }  angular_speed_deg_s = [20, 250]\n\n\
METHOD: Multon et al. 1997 §4: orders are parsed, planned with fuzzy amplitude and speed\n  (centroid defuzzification), and run closed loop on the model.\n\nOUTPUT (--output): states.sto (deg, deg/s), torques.sto (N·m), summary.txt")]
pub struct SayArgs {
    /// The orders; none opens an interactive prompt.
    orders: Option<String>,
    /// Model: builtin:arm5 (default), builtin:shoulder11 (scapula on the thorax), builtin:arm2,
    /// builtin:human40, or an .osim/.toml file.
    #[arg(long, default_value = "builtin:arm5")]
    model: String,
    /// Folder for the results.
    #[arg(long, short, default_value = "motus_say")]
    output: PathBuf,
    /// Controller for joint orders: computed_torque (default) or pid; Cartesian orders use the
    /// kinematic task (kinematic_task, default) or constraint-based control (contact).
    #[arg(long, value_delimiter = ',', default_value = "computed_torque,kinematic_task")]
    controller: Vec<String>,
    /// Extra words and fuzzy tuning (TOML: [[joint]], [[point]], [fuzzy]); a Motus model file's
    /// own [vocabulary] section is read too.
    #[arg(long)]
    vocabulary: Option<PathBuf>,
    /// Also write report.html into the results folder.
    #[arg(long)]
    report: bool,
}

/// Runs `motus say`.
pub fn run(args: SayArgs) -> Result<()> {
    let mut session = Session::new(&args.model, args.vocabulary.as_deref())?;
    motus_io::results::check_folder(&args.output)?;
    session.controllers = Controllers::from_names(&args.controller)?;
    let Some(text) = &args.orders else { return interactive(&mut session, &args) };
    let reply = session.say(text, &mut Bar::default(), &Cancel::new())?;
    let notes: String = session.notes.iter().map(|n| format!("note: {n}\n")).collect();
    let summary = format!("{text} on '{}':\n{notes}{}\nfinal: {}\n", session.model.name, reply.text(), session.state_text());
    print!("{summary}");
    let stopped = reply.stopped;
    let written = session.write(&args.output, &summary)?;
    print_written(&written);
    if args.report && !written.is_empty() {
        crate::report::write_for(&args.output)?;
    }
    match stopped {
        Some(why) => anyhow::bail!("the motion stopped: {why}; the motion before it is in {}", args.output.display()),
        None => Ok(()),
    }
}

const PROMPT_HELP: &str = "orders     flex the elbow to 90 degrees slowly, then raise the arm a little
           abduct both arms rapidly; move the hand 10 cm up; lower it
questions  what is the elbow angle? is the knee flexed? where is the hand?
commands   help, history, undo (the last order), reset (back to the start), save [FOLDER], quit
Ctrl-C stops a running motion and keeps what it did; Ctrl-D or quit leaves.";

/// The interactive prompt: line editing and history (rustyline), one order or command per
/// line, results written after every order that moves.
fn interactive(session: &mut Session, args: &SayArgs) -> Result<()> {
    let cancel = crate::progress::cancel_on_interrupt();
    let m = &session.model;
    println!("Motus orders on '{}' ({} coordinates: {}).", m.name, m.nv, m.v_names.join(", "));
    session.notes.iter().for_each(|n| println!("Note: {n}."));
    println!("Type an order or a question, or 'help'. Results go to {} after every order.", args.output.display());
    let mut editor = rustyline::DefaultEditor::new()?;
    let mut log = String::new();
    let mut named = false;
    loop {
        let line = match editor.readline("motus> ") {
            Ok(line) => line,
            Err(rustyline::error::ReadlineError::Interrupted) => {
                println!("(nothing is moving; type quit or press Ctrl-D to leave)");
                continue;
            }
            Err(rustyline::error::ReadlineError::Eof) => break,
            Err(e) => return Err(e.into()),
        };
        let line = line.trim().to_string();
        if !line.is_empty() {
            let _ = editor.add_history_entry(&line);
        }
        let (command, rest) = line.split_once(' ').map_or((line.as_str(), ""), |(c, r)| (c, r.trim()));
        match command {
            "" => {}
            "quit" | "exit" => break,
            "help" | "?" => println!("{PROMPT_HELP}"),
            "history" => session.history.iter().enumerate().for_each(|(k, (order, _))| println!("{:3}  {order}", k + 1)),
            "undo" => match session.undo() {
                Ok(text) => println!("{text}"),
                Err(e) => println!("{e}"),
            },
            "reset" => {
                session.reset();
                println!("back to the start: {}", session.state_text());
            }
            "save" => {
                let dir = if rest.is_empty() { args.output.clone() } else { PathBuf::from(rest) };
                match session.write(&dir, &log) {
                    Ok(written) if written.is_empty() => println!("nothing has moved yet; nothing to save"),
                    Ok(written) => print_written(&written),
                    Err(e) => println!("{e}"),
                }
            }
            _ => {
                cancel.reset();
                match session.say(&line, &mut Bar::default(), &cancel) {
                    Ok(reply) => {
                        println!("{}", reply.text());
                        log.push_str(&format!("> {line}\n{}\n", reply.text()));
                        match session.write(&args.output, &log) {
                            Ok(written) if !written.is_empty() && !named => {
                                print_written(&written);
                                named = true;
                            }
                            Ok(_) => {}
                            Err(e) => println!("{e}"),
                        }
                    }
                    Err(e) => println!("{e}"),
                }
            }
        }
    }
    let written = session.write(&args.output, &log)?;
    print_written(&written);
    if args.report && !written.is_empty() {
        crate::report::write_for(&args.output)?;
    }
    Ok(())
}
