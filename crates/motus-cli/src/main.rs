//! The `motus` command-line tool.

mod analyze;
mod c3d;
mod cmc;
mod codegen;
mod compamm;
mod eval;
mod id;
mod ik;
mod info;
mod jr;
mod ocp;
mod progress;
mod report;
mod run;
mod say;
mod scale;
mod simulate;
mod so;
mod studio;
mod sweep;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Motus: virtual experiments on human motion.
///
/// Models are given as a file (`.osim` OpenSim model, `.toml` Motus model, `.urdf`) or as `builtin:NAME`
/// (`builtin:arm2`, `builtin:human40`). Units are SI throughout: metres, kilograms,
/// seconds, radians, newtons.
#[derive(Parser, Debug)]
#[command(name = "motus", version, about = "Motus: virtual experiments on human motion. OpenSim's tools (Scale, IK, ID, SO, CMC, JR) on OpenSim's files, controller patterns and orders in natural language (Multon et al. 1997), NMPC and muscle stages (Rusta et al. 2023), whole-body analysis in natural coordinates (the COMPAMM method), HTML reports.", long_about = None, propagate_version = true, after_help = "Start with: motus say \"abduct the arm rapidly, and flex the elbow\"   or   motus run examples/experiments/reach_computed_torque.toml --report\nEvery command has examples and the method it follows in `motus COMMAND --help`.")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Evaluate model quantities (mass matrix, inverse/forward dynamics, poses, ...) at given states.
    Eval(eval::EvalArgs),
    /// Scale a generic model to a subject from an OpenSim ScaleTool setup file (measurements, manual scales, marker placement; .osim out).
    Scale(scale::ScaleArgs),
    /// Inverse kinematics from an OpenSim InverseKinematicsTool setup file (.mot and marker errors out).
    Ik(ik::IkArgs),
    /// Inverse dynamics from an OpenSim InverseDynamicsTool setup file (generalized forces .sto out).
    Id(id::IdArgs),
    /// Static optimization from an OpenSim AnalyzeTool setup file (activations and forces .sto out).
    So(so::SoArgs),
    /// Computed muscle control from an OpenSim CMCTool setup file (excitations, states, tracking errors .sto out).
    Cmc(cmc::CmcArgs),
    /// Joint reaction loads from an OpenSim AnalyzeTool setup file with a JointReaction analysis.
    Jr(jr::JrArgs),
    /// Orders in natural language ("abduct the arm rapidly, and flex the elbow"), planned and run.
    Say(say::SayArgs),
    /// Run a virtual experiment: a model driven by a controller pattern of Multon et al. 1997 (PID, computed torque, LQR, torque program, kinematic task, contact point) or the NMPC of Rusta et al. 2023.
    Run(run::RunArgs),
    /// Whole-body analysis in natural coordinates from marker trajectories (the COMPAMM method): joint angles, torques, reactions, energy, ground reaction against force plates.
    Compamm(compamm::CompammArgs),
    /// Convert a C3D file: markers (.trc), analogs, force-platform ground reactions (.mot).
    C3d(c3d::C3dArgs),
    /// Run a whole pipeline (IK, ID, SO, JR, EMG comparison) described in a TOML file.
    Analyze(analyze::AnalyzeArgs),
    /// Optimal control by discrete mechanics (DMOCC, Roller et al.): torques, contacts with friction, phases, free final time; IPOPT.
    Ocp(ocp::OcpArgs),
    /// Run one experiment over a grid or random design of parameters, in parallel; results as CSV and SQLite.
    Sweep(sweep::SweepArgs),
    /// The interactive platform in a browser: 3D view, order box, live plots, runs and results.
    Studio(studio::StudioArgs),
    /// Write one self-contained HTML report of a results folder (run, say, analyze, compamm, cmc).
    Report(report::ReportArgs),
    /// Simulate a model falling under gravity with optional joint damping; writes a .sto file.
    Simulate(simulate::SimulateArgs),
    /// Generate model-specific straight-line code (no_std Rust or C99) for kinematics, dynamics and muscle paths.
    Codegen(codegen::CodegenArgs),
    /// Inspect and convert models.
    Model {
        #[command(subcommand)]
        command: info::ModelCommand,
    },
}

fn main() -> ExitCode {
    // Exit quietly (status 141, as for SIGPIPE) when the reader of our output goes away
    // (`motus say ... | head`), instead of reporting `print!`'s broken-pipe panic.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload.downcast_ref::<String>().map(String::as_str).or_else(|| payload.downcast_ref::<&str>().copied()).unwrap_or("");
        if message.contains("Broken pipe") {
            std::process::exit(141);
        }
        default_hook(info);
    }));
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Eval(args) => eval::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Scale(args) => scale::run(args),
        Command::Ik(args) => ik::run(args),
        Command::Id(args) => id::run(args),
        Command::So(args) => so::run(args),
        Command::Cmc(args) => cmc::run(args),
        Command::Jr(args) => jr::run(args),
        Command::Analyze(args) => analyze::run(args),
        Command::C3d(args) => c3d::run(args),
        Command::Compamm(args) => compamm::run(args),
        Command::Run(args) => run::run(args),
        Command::Say(args) => say::run(args),
        Command::Report(args) => report::run(args),
        Command::Studio(args) => studio::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Ocp(args) => ocp::run(args),
        Command::Codegen(args) => codegen::run(args),
        Command::Model { command } => info::run(command),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", message(&e));
            ExitCode::from(2)
        }
    }
}

/// An error and its causes, each said once: a cause whose text the message already holds
/// (a file error that quotes its OS error) is left out.
fn message(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if !text.contains(&part) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&part);
        }
    }
    text
}
