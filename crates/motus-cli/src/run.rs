//! `motus run EXPERIMENT.toml`: a virtual experiment, run by `motus_sim::Experiment`.

use crate::progress::{cancel_on_interrupt, Bar};
use anyhow::{bail, Result};
use clap::Args;
use motus_sim::Experiment;
use std::path::PathBuf;

/// Arguments of `motus run`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXPERIMENT (TOML; paths relative to the file; angles in degrees):\n\
  model = \"builtin:arm2\"               # or a .osim/.toml/.urdf file\n  duration = 2.0                       # s\n  control_rate = 1000                  # Hz; torques held between control instants\n  step = 0.00025                       # integrator step (s; the largest step for dormand_prince)\n  integrator = \"rk4\"                   # or \"semi_implicit_euler\", or \"dormand_prince\" with tolerance = 1e-8\n  output = \"results/reach\"             # folder for states.sto, accelerations.sto, torques.sto, internals.sto, states.csv, motion.svg, summary.txt\n\n\
  [initial]\n  q = { shoulder_flexion = 10, elbow_flexion = 20 }\n\n\
  [controller]                         # one of:\n  kind = \"computed_torque\"  omega = 8          reference = { to = {..}, start = 0.2, duration = 0.8 }\n  kind = \"pid\"  kp = 300  kd = 30  ki = 100     reference = { to = {..} }\n                 (gains: a number or {coordinate = value}; or omega = 20 for kp = ω²Mₖₖ,\n                 kd = 2ωMₖₖ, ki = 2kp from M at the start; stable = true: the stable PD of\n                 Tan et al. 2011, for stiff gains at long control periods)\n  kind = \"lqr\"  postures = [{..}, {..}]  q_weight = 100  v_weight = 1  r_weight = 0.01\n  kind = \"torque_program\"  file = \"torques.sto\"  time_scale = 1.0  amplitude = 1.0\n  kind = \"kinematic_task\"  marker = \"hand\"  goal = [x, y, z]  start = 0.1  duration = 1.0  criterion = \"joint_limit_comfort\"\n  kind = \"contact\"  body = \"forearm\"  point = [x, y, z]  goal = [x, y, z]  omega = 6\n  kind = \"none\"                                  (passive: gravity, constraints, external forces)\n  kind = \"nmpc\"  horizon = 5  step = 0.01  torque_bounds = 20   reference = {..}   (Rusta et al. 2023 eqs. 35-41)\n\n\
  A reference without `start`/`duration` holds `to`; with them it moves from the initial posture on a\n  minimum-jerk profile; reference = { file = \"angles.mot\", time_scale = 2, amplitude = 0.8 } plays recorded angles.\n\n\
  [[constraints]]                      # closed loops and contacts (optional; builtin:shoulder11 brings its scapulothoracic contact)\n  kind = \"point_on_plane\"  body = \"forearm\"  point = [0, -0.34, 0]  normal = [0, 1, 0]   (offset: from the start)\n  kind = \"point_to_point\"  body = \"link2\"  point = [..]            (pinned where it starts, or other_body/other_point)\n  kind = \"point_on_ellipsoid\"  body = \"scapula\"  point = [..]  radii = [a, b, c]  center = [..]  rotation_deg = [x, y, z]\n  kind = \"coupler\"  dependent = \"q2\"  independent = \"q1\"  ratio = 0.5  offset = 10\n  [enforcement]  kind = \"lagrange\"  alpha = 20  beta = 20     (or kind = \"penalty\"  stiffness = 1e5  damping = 600)\n\n\
  [muscles]          # models with muscles: muscles.sto with lengths and speeds, and with\n  static_optimization = true  reserve = 1.0   activations and forces (Rusta et al. 2023 eqs. 42-45);\n  drive = true       # the muscles make the torques: the controller's demand -> static optimization ->\n                     excitations -> activation dynamics -> muscle forces (+ reserves); internals.sto has them\n\n\
  [six_muscle_arm]                     # the six-muscle stage of Rusta et al. 2023 (eqs. 42-45), 2-DOF arm\n  parameters = \"arm.toml\"              # -> muscles.sto, activation_correlation.csv\n                     (file: upper_arm_length, sigma_max, and per muscle [AD] [PD] [PM] [LBB]\n                     [LOTB] [LATB]: attachments = [d1, d2], pcsa, rest_length, viscosity)\n\n\
  [[external_forces]]                  # force in ground at a body point: constant or from a file (columns fx fy fz)\n  body = \"forearm\"  point = [0, -0.34, 0]  file = \"pushrim.sto\"\n  pushrim_axle = [x, y, z]             # the force is a pushrim reaction (R_r, R_t, R_z) about this axle (Rusta et al.\n                                       2023 eqs. 30-32: rotated by the point's angle about the axle in the x-y plane)")]
pub struct RunArgs {
    /// The experiment file (TOML).
    experiment: PathBuf,
    /// Write the results here instead of the experiment's `output` folder.
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Also write report.html (summary, plots, tables) into the results folder.
    #[arg(long)]
    report: bool,
}

/// Runs `motus run`.
pub fn run(args: RunArgs) -> Result<()> {
    let mut experiment = Experiment::from_file(&args.experiment)?;
    if let Some(out) = args.output {
        experiment.spec.output = std::env::current_dir()?.join(out);
    }
    let out = experiment.prepare_output()?;
    let outcome = experiment.run(&mut Bar::default(), &cancel_on_interrupt())?;
    let written = outcome.write()?;
    let summary = outcome.summary.join("\n");
    if let Some(e) = &outcome.stopped {
        bail!("{}: the simulation stopped: {e}; results up to t = {:.6} s are in {}", experiment.label, outcome.database.time.last().copied().unwrap_or(0.0), out.display());
    }
    println!("{summary}");
    crate::progress::print_written(&written);
    if args.report {
        crate::report::write_for(&out)?;
    }
    Ok(())
}
