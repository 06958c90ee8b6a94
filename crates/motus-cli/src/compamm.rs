//! `motus compamm SCRIPT --points FILE`: whole-body analysis in natural coordinates (the
//! COMPAMM method), run by `motus_analysis::compamm`.

use crate::progress::{cancel_on_interrupt, print_written, Bar};
use anyhow::Result;
use clap::Args;
use motus_analysis::compamm::{Analysis, CompammOptions};
use nalgebra::Vector3;
use std::path::PathBuf;

/// Arguments of `motus compamm`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus compamm examples/compamm/gait2354_markers.rhai --points tests/data/opensim/subject01_walk1.trc \\\n      --mass 72.6 --grf tests/data/opensim/subject01_walk1_grf.mot\n  motus compamm examples/compamm/gait2354_markers.rhai --points tests/data/opensim/subject01_walk1.trc \\\n      --mass 72.6 --external-loads tests/data/opensim/subject01_walk1_grf.xml --apply-grf calcn_r=RFoot,calcn_l=LFoot\n\n\
SCRIPT (Rhai, sandboxed; see motus_analysis::script): primary points are variables named after the\n  markers (R.ASIS -> R_ASIS); point(name, v), vector(name, v), element(name, p, q) declare outputs.\n  A multibody model: element(name, [points], [vectors]), body(name, kg, com, from, to, k_long,\n  k_transverse), revolute(name, parent, child, point, axis), cardan(name, parent, child, point,\n  parent_axis, child_axis), floating(name); BODY_MASS is --mass.\n  de_leva(element, segment, sex, from, to) declares a body from de Leva (1996);\n  calibrate(name, point, a, b, c) a joint centre from a static trial (--static or static_trial(f)).\n  Functions see their arguments, the markers and BODY_MASS, not the top-level variables.\n  Local frames by hand (the COMPAMM paper figure 6): MeanLength(p, q) (trial mean), local_point(element, p, x, y, z), local_vector(...).\n\n\
OUTPUT (--output): points.trc (primary and derived points, m), points_consistent.trc (projected onto\n  rods of constant length, the COMPAMM paper eq. 2), vectors.csv,\n  angles.sto (the script's dof() values), member_lengths.csv (length m, RMS and max error %\n  on the raw trajectories) and .svg, calibration.csv (calibrate() points in their marker triads, mm), summary.txt.\n  With a multibody model (kinematic simulation and inverse dynamics in natural coordinates):\n  nc_angles.sto (driven angles, deg), nc_points.trc (simulated points, m), motor_efforts.sto (N·m)\n  and .svg, joint_reactions.sto (N, N·m), ground_reaction.sto (N, N·m), energy.sto (J) and .svg, momentum.sto;\n  with --grf: grf_comparison.csv and .svg (forces and moments about the lab origin, plates filtered like\n  the markers, frames with the plates loaded beyond --contact-threshold; r and RMS in summary.txt); with\n  --apply-grf the plates act on the feet and the base keeps only the residual")]
pub struct CompammArgs {
    /// The model script.
    script: PathBuf,
    /// Measured points (.trc, .c3d markers, or a table with NAME.x/y/z columns).
    #[arg(long)]
    points: PathBuf,
    /// Low-pass cut-off of the two-pass Butterworth filter (Hz); 0 for none.
    #[arg(long, default_value_t = 6.0)]
    cutoff_hz: f64,
    /// Filter order (the COMPAMM paper uses 3).
    #[arg(long, default_value_t = 3)]
    order: usize,
    /// Folder for the results.
    #[arg(long, short, default_value = "compamm")]
    output: PathBuf,
    /// Simulation step (s) of the kinematic simulation and inverse dynamics; the measured
    /// frames' times when absent.
    #[arg(long, value_parser = positive)]
    step: Option<f64>,
    /// Body mass (kg), the script's BODY_MASS.
    #[arg(long, default_value_t = 75.0, value_parser = positive)]
    mass: f64,
    /// Gravity in the lab frame (m/s²), "x,y,z".
    #[arg(long, default_value = "0,-9.81,0", value_parser = parse_vector)]
    gravity: Vector3<f64>,
    /// Measured ground reactions (.mot/.sto with OpenSim ExternalLoads columns, e.g.
    /// subject01_walk1_grf.mot) to compare with the computed total external force.
    #[arg(long)]
    grf: Option<PathBuf>,
    /// Apply the --grf plates to elements in the inverse dynamics, FORCE_ID=ELEMENT (OpenSim
    /// ExternalLoads identifiers: the point is FORCE_ID with force_v → force_p, the free moment
    /// with force_v → torque_), e.g. ground_force_v=RFoot,1_ground_force_v=LFoot. With
    /// --external-loads, BODY=ELEMENT instead, e.g. calcn_r=RFoot,calcn_l=LFoot. The base's
    /// reaction is then the residual; plates are filtered like the points, act only while
    /// loaded beyond --contact-threshold, and each plate's centre of pressure is checked to
    /// lie under its element (a warning names swapped feet).
    #[arg(long, value_delimiter = ',')]
    apply_grf: Vec<String>,
    /// An OpenSim ExternalLoads file (e.g. subject01_walk1_grf.xml): each ExternalForce is
    /// applied, with its own force, point and torque columns, to the element its
    /// applied_to_body maps to (--apply-grf BODY=ELEMENT, or an element of that name); its
    /// datafile is the plates unless --grf names them.
    #[arg(long)]
    external_loads: Option<PathBuf>,
    /// Vertical plate load (N) below which a frame counts as unloaded (flight, a foot off the
    /// plates, the trial's ends): such frames are left out of the comparison with --grf and
    /// reported apart, and a plate's centre of pressure is ignored there.
    #[arg(long, default_value_t = 20.0, value_parser = non_negative)]
    contact_threshold: f64,
    /// Static trial (.trc or .c3d) for the script's calibrate(...) points (joint centres from
    /// markers worn only in the static trial, rebuilt from marker triads in the movement), when
    /// the script does not name one with static_trial("FILE"), or to override it.
    #[arg(long = "static")]
    static_trial: Option<PathBuf>,
    /// Rename markers of the trials for the script, OLD=NEW,… (e.g. RHEE=R.Heel,RTOE=R.Toe.Tip),
    /// so that a script written for one marker set reads another lab's.
    #[arg(long, value_delimiter = ',', value_parser = parse_rename)]
    rename: Vec<(String, String)>,
    /// Compare with the plates only between these times (s), "start,end", to trim the ends of
    /// the trial.
    #[arg(long, value_parser = parse_range)]
    time_range: Option<[f64; 2]>,
    /// Also write report.html into the results folder.
    #[arg(long)]
    report: bool,
}

fn parse_rename(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((a, b)) if !a.trim().is_empty() && !b.trim().is_empty() => Ok((a.trim().to_string(), b.trim().to_string())),
        _ => Err(format!("expected OLD=NEW (a marker of the trial and the name the script uses), got '{s}'")),
    }
}

fn non_negative(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x >= 0.0 && x.is_finite() => Ok(x),
        _ => Err(format!("expected a number ≥ 0, got '{s}'")),
    }
}

fn parse_range(s: &str) -> Result<[f64; 2], String> {
    let v: Vec<f64> = s.split(',').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|e| format!("expected \"start,end\" in seconds: {e}"))?;
    match v.as_slice() {
        [a, b] if a < b && a.is_finite() && b.is_finite() => Ok([*a, *b]),
        _ => Err(format!("expected two increasing times \"start,end\" (s), got '{s}'")),
    }
}

fn positive(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x > 0.0 && x.is_finite() => Ok(x),
        _ => Err(format!("expected a positive number, got '{s}'")),
    }
}

fn parse_vector(s: &str) -> Result<Vector3<f64>, String> {
    let v: Vec<f64> = s.split(',').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|e| format!("expected three numbers \"x,y,z\": {e}"))?;
    match v.as_slice() {
        [x, y, z] => Ok(Vector3::new(*x, *y, *z)),
        _ => Err(format!("expected three numbers \"x,y,z\", got {}", v.len())),
    }
}

/// Runs `motus compamm`.
pub fn run(args: CompammArgs) -> Result<()> {
    let options = CompammOptions {
        script: args.script,
        points: args.points,
        cutoff_hz: args.cutoff_hz,
        order: args.order,
        output: args.output,
        step: args.step,
        mass: args.mass,
        gravity: args.gravity,
        grf: args.grf,
        apply_grf: args.apply_grf,
        external_loads: args.external_loads,
        static_trial: args.static_trial,
        rename: args.rename,
        contact_threshold_n: args.contact_threshold,
        time_range: args.time_range,
    };
    let analysis = Analysis::new(options)?;
    motus_io::results::check_folder(&analysis.options.output)?;
    let outcome = analysis.run(&mut Bar::default(), &cancel_on_interrupt())?;
    let written = outcome.write()?;
    outcome.summary.iter().for_each(|l| println!("{l}"));
    print_written(&written);
    if args.report {
        crate::report::write_for(&outcome.output)?;
    }
    Ok(())
}
