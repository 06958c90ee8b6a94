//! `motus compamm SCRIPT --points FILE`: seed 003's point processing, step by step.
//! Measured points are conditioned (zero-phase Butterworth). The model script then derives
//! points, vectors and rigid elements frame by frame. Last comes the member-length report,
//! each element's constant length and the raw error against it.

use crate::plot::{svg, Panel};
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use motus_analysis::natural::analysis::spec_from_script;
use motus_analysis::natural::{consistent_positions, Rod};
use motus_analysis::script::{member_length, ModelScript};
use motus_io::table::{read_table, write_table, Table};
use motus_signal::{Band, Filter};
use nalgebra::Vector3;
use std::path::PathBuf;

/// Arguments of `motus compamm`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus compamm examples/compamm/gait2354_markers.rhai --points tests/data/opensim/subject01_walk1.trc \\\n      --mass 72.6 --grf tests/data/opensim/subject01_walk1_grf.mot\n\n\
SCRIPT (Rhai, sandboxed; see motus_analysis::script): primary points are variables named after the\n  markers (R.ASIS -> R_ASIS); point(name, v), vector(name, v), element(name, p, q) declare outputs.\n  A multibody model: element(name, [points], [vectors]), body(name, kg, com, from, to, k_long,\n  k_transverse), revolute(name, parent, child, point, axis), cardan(name, parent, child, point,\n  parent_axis, child_axis), floating(name); BODY_MASS is --mass. Local frames by hand (seed 003\n  figure 6): MeanLength(p, q) (trial mean), local_point(element, p, x, y, z), local_vector(...).\n\n\
OUTPUT (--output): points.trc (primary and derived points, m), points_consistent.trc (projected onto\n  rods of constant length, seed 003 eq. 2), vectors.csv, angles.sto (the script's dof() values),\n  member_lengths.csv (length m, RMS and max error %), member_lengths.svg, summary.txt.\n  With a multibody model (kinematic simulation and inverse dynamics in natural coordinates):\n  nc_angles.sto (driven angles, deg), nc_points.trc (simulated points, m), motor_efforts.sto (N·m)\n  and .svg, joint_reactions.sto (N, N·m), ground_reaction.sto (N, N·m), energy.sto (J) and .svg, momentum.sto;\n  with --grf: grf_comparison.csv and .svg (vertical force, r and RMS in summary.txt); with\n  --apply-grf the plates act on the feet and the base keeps only the residual")]
pub struct CompammArgs {
    /// The model script.
    pub(crate) script: PathBuf,
    /// Measured points (.trc, .c3d markers, or a table with NAME.x/y/z columns).
    #[arg(long)]
    pub(crate) points: PathBuf,
    /// Low-pass cut-off of the two-pass Butterworth filter (Hz); 0 for none.
    #[arg(long, default_value_t = 6.0)]
    pub(crate) cutoff_hz: f64,
    /// Filter order (seed 003 uses 3).
    #[arg(long, default_value_t = 3)]
    pub(crate) order: usize,
    /// Folder for the results.
    #[arg(long, short, default_value = "compamm")]
    pub(crate) output: PathBuf,
    /// Simulation step (s) of the kinematic simulation and inverse dynamics; the measured
    /// frames' times when absent.
    #[arg(long)]
    pub(crate) step: Option<f64>,
    /// Body mass (kg), the script's BODY_MASS.
    #[arg(long, default_value_t = 75.0)]
    pub(crate) mass: f64,
    /// Gravity in the lab frame (m/s²), "x,y,z".
    #[arg(long, default_value = "0,-9.81,0", value_parser = parse_vector)]
    pub(crate) gravity: Vector3<f64>,
    /// Measured ground reactions (.mot/.sto with OpenSim ExternalLoads columns, e.g.
    /// subject01_walk1_grf.mot) to compare with the computed total external force.
    #[arg(long)]
    pub(crate) grf: Option<PathBuf>,
    /// Apply the --grf plates to elements in the inverse dynamics, FORCE_ID=ELEMENT (OpenSim
    /// ExternalLoads identifiers: the point is FORCE_ID with force_v → force_p, the free moment
    /// with force_v → torque_), e.g. ground_force_v=RFoot,1_ground_force_v=LFoot. The base's
    /// reaction is then the residual; plates are filtered like the points.
    #[arg(long, value_delimiter = ',', requires = "grf")]
    pub(crate) apply_grf: Vec<String>,
}

/// Uniform frame times when the file's times are the rounding of a constant rate (`rate`, or
/// the mean step): rounded times make spline accelerations jitter.
fn uniform_times(time: &[f64], rate: Option<f64>) -> Option<Vec<f64>> {
    let n = time.len();
    let mean_step = (time[n - 1] - time[0]) / (n - 1) as f64;
    let step = rate.filter(|r| *r > 0.0 && (1.0 / r - mean_step).abs() < 1e-3 * mean_step).map(|r| 1.0 / r).unwrap_or(mean_step);
    let uniform: Vec<f64> = (0..n).map(|k| time[0] + k as f64 * step).collect();
    let off = time.iter().zip(&uniform).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    (off > 1e-9 && off < 0.05 * step).then_some(uniform)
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
    if let Some(h) = args.step.filter(|h| !(*h > 0.0 && h.is_finite())) {
        bail!("--step must be a positive number of seconds, not {h}");
    }
    if !(args.mass > 0.0 && args.mass.is_finite()) {
        bail!("--mass must be a positive number of kg, not {}", args.mass);
    }
    let source = std::fs::read_to_string(&args.script).with_context(|| format!("reading {}", args.script.display()))?;
    let script = ModelScript::compile(&source).map_err(|e| anyhow!("{}: {e}", args.script.display()))?;
    let mut table = if args.points.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("c3d")) {
        motus_io::c3d::read_c3d(&args.points)?.markers
    } else {
        read_table(&args.points)?
    };
    let names: Vec<String> = table.markers().iter().map(|s| s.to_string()).collect();
    if names.is_empty() || table.nrows() < 2 {
        bail!("{}: no marker trajectories (NAME.x, NAME.y, NAME.z columns)", args.points.display());
    }
    let mut notes = vec![];
    if let Some(uniform) = uniform_times(&table.time, table.meta("DataRate").and_then(|r| r.trim().parse::<f64>().ok())) {
        notes.push(format!("  times: the file's times are rounded; frames are taken {:.6} s apart from {} s", uniform[1] - uniform[0], uniform[0]));
        table.time = uniform;
    }
    let mut unfiltered = vec![];
    if args.cutoff_hz > 0.0 {
        let fs = (table.nrows() - 1) as f64 / (table.time[table.nrows() - 1] - table.time[0]);
        let filter = Filter::butterworth(args.order, Band::LowPass(args.cutoff_hz), fs).map_err(|e| anyhow!("filter: {e}"))?;
        // Each run of seen samples is filtered on its own; gaps stay NaN (occluded).
        let n = table.ncols();
        for c in 0..n {
            let col = table.column_values(c);
            let mut start = 0;
            let mut short = false;
            while start < col.len() {
                if !col[start].is_finite() {
                    start += 1;
                    continue;
                }
                let end = (start..col.len()).find(|&k| !col[k].is_finite()).unwrap_or(col.len());
                match filter.filtfilt(&col[start..end]) {
                    Ok(f) => {
                        for (k, x) in f.iter().enumerate() {
                            table.data[(start + k) * n + c] = *x;
                        }
                    }
                    Err(_) => short = true,
                }
                start = end;
            }
            if short {
                unfiltered.push(table.labels[c].clone());
            }
        }
    }
    let cols: Vec<[usize; 3]> = names.iter().map(|n| ["x", "y", "z"].map(|a| table.column(&format!("{n}.{a}")).unwrap_or(0))).collect();
    let bar = ProgressBar::new(table.nrows() as u64);
    bar.set_style(ProgressStyle::with_template("script {bar:40} {pos}/{len} frames {elapsed}").unwrap_or_else(|_| ProgressStyle::default_bar()));
    let evaluate = |primary: &[(String, Vector3<f64>)], r: usize| {
        script.evaluate_with(primary, &[("BODY_MASS", args.mass)]).map_err(|e| anyhow!("{}: frame {} (t = {} s): {e}", args.script.display(), r + 1, table.time[r]))
    };
    let mut frames = vec![];
    for r in 0..table.nrows() {
        let row = table.row(r);
        let primary: Vec<(String, Vector3<f64>)> = names.iter().zip(&cols).map(|(n, c)| (n.clone(), Vector3::new(row[c[0]], row[c[1]], row[c[2]]))).collect();
        let e = evaluate(&primary, r)?;
        frames.push((primary, e));
        bar.inc(1);
    }
    bar.finish_and_clear();
    if source.contains("mean_length") || source.contains("MeanLength") {
        // Trial-wide averages need every frame's points: a second pass with them known.
        let mut trajectories: std::collections::HashMap<String, Vec<Vector3<f64>>> = std::collections::HashMap::new();
        for (primary, e) in &frames {
            for (n, p) in primary.iter().chain(&e.points) {
                trajectories.entry(n.clone()).or_default().push(*p);
            }
        }
        script.set_trajectories(trajectories);
        for (r, (primary, e)) in frames.iter_mut().enumerate() {
            *e = evaluate(primary, r)?;
        }
    }
    let first = &frames[0].1;
    let point_names: Vec<String> = names.iter().cloned().chain(first.points.iter().map(|(n, _)| n.clone())).collect();
    let mut points = Table::new(args.points.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(), point_names.iter().flat_map(|n| ["x", "y", "z"].map(|a| format!("{n}.{a}"))).collect());
    points.metadata = vec![("Units".into(), "m".into())];
    let mut angles = Table::new("degrees of freedom", first.angles.iter().map(|(n, _)| n.clone()).collect());
    angles.in_degrees = Some(true);
    let mut vectors = Table::new("derived vectors", first.vectors.iter().flat_map(|(n, _)| ["x", "y", "z"].map(|a| format!("{n}.{a}"))).collect());
    let mut lengths: Vec<(String, Vec<f64>)> = first.elements.iter().map(|(n, _, _)| (n.clone(), vec![])).collect();
    for (r, (primary, e)) in frames.iter().enumerate() {
        let find = |name: &str| -> Option<Vector3<f64>> {
            e.points.iter().find(|(n, _)| n == name).map(|(_, p)| *p).or_else(|| primary.iter().find(|(n, _)| n == name || motus_analysis::script::identifier(n) == name).map(|(_, p)| *p))
        };
        if e.points.len() != first.points.len() || e.vectors.len() != first.vectors.len() || e.elements.len() != first.elements.len() || e.angles.len() != first.angles.len() {
            bail!("{}: frame {} defines different outputs than frame 1 (outputs must not depend on the data)", args.script.display(), r + 1);
        }
        let row: Vec<f64> = primary.iter().map(|(_, p)| *p).chain(e.points.iter().map(|(_, p)| *p)).flat_map(|p| [p.x, p.y, p.z]).collect();
        points.push_row(table.time[r], &row);
        vectors.push_row(table.time[r], &e.vectors.iter().flat_map(|(_, v)| [v.x, v.y, v.z]).collect::<Vec<_>>());
        angles.push_row(table.time[r], &e.angles.iter().map(|(_, a)| a.to_degrees()).collect::<Vec<_>>());
        for (k, (_, p, q)) in e.elements.iter().enumerate() {
            let d = match (find(p), find(q)) {
                (Some(a), Some(b)) => (a - b).norm(),
                _ => f64::NAN,
            };
            lengths[k].1.push(d);
        }
    }
    let report: Vec<_> = lengths.iter().map(|(n, l)| member_length(n, l)).collect();
    // The consistent model: every frame's points projected onto rods of constant length.
    let index = |name: &str| point_names.iter().position(|n| n == name || motus_analysis::script::identifier(n) == name);
    let rods: Vec<Rod> = first
        .elements
        .iter()
        .zip(&report)
        .filter_map(|((_, p, q), m)| Some(Rod { a: index(p)?, b: index(q)?, length: m.length }))
        .filter(|r| r.length.is_finite() && r.a != r.b)
        .collect();
    let mut consistent = Table::new(points.name.clone(), points.labels.clone());
    consistent.metadata = points.metadata.clone();
    let (mut skipped, mut largest, mut iterations) = (0usize, 0.0f64, 0usize);
    for r in 0..points.nrows() {
        let row = points.row(r);
        let measured: Vec<Vector3<f64>> = (0..point_names.len()).map(|k| Vector3::new(row[3 * k], row[3 * k + 1], row[3 * k + 2])).collect();
        match consistent_positions(&measured, &rods) {
            Ok((q, it)) => {
                iterations += it;
                largest = q.iter().zip(&measured).filter(|(_, m)| m.iter().all(|x| x.is_finite())).map(|(a, b)| (a - b).norm()).fold(largest, f64::max);
                consistent.push_row(points.time[r], &q.iter().flat_map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>());
            }
            Err(_) => {
                skipped += 1;
                consistent.push_row(points.time[r], row);
            }
        }
    }
    let mut summary = vec![format!(
        "{} on {}: {} primary points, {} derived points, {} vectors, {} elements, {} degrees of freedom, {} frames",
        args.script.display(),
        args.points.display(),
        names.len(),
        first.points.len(),
        first.vectors.len(),
        first.elements.len(),
        first.angles.len(),
        table.nrows()
    )];
    for m in &report {
        summary.push(format!("  {:<16} {:.4} m  RMS {:.2} %  max {:.2} %", m.name, m.length, m.rms_percent, m.max_percent));
    }
    summary.push(format!(
        "  consistent model: {} frames projected onto {} rods ({:.1} Newton-Raphson iterations per frame), largest displacement {:.1} mm{}",
        points.nrows() - skipped,
        rods.len(),
        iterations as f64 / (points.nrows() - skipped).max(1) as f64,
        1e3 * largest,
        if skipped > 0 { format!(", {skipped} frames with missing points left raw") } else { String::new() }
    ));
    summary.extend(notes);
    if !unfiltered.is_empty() {
        summary.push(format!("  runs too short to filter, left raw: {}", unfiltered.join(", ")));
    }
    let mut multibody = vec![];
    let spec = {
        let primaries: Vec<Vec<(String, Vector3<f64>)>> = frames.iter().map(|(p, _)| p.clone()).collect();
        let evaluations: Vec<_> = frames.iter().map(|(_, e)| e.clone()).collect();
        spec_from_script(&primaries, &evaluations)
    };
    if let Some(spec) = spec {
        let spec = spec.map_err(|e| anyhow!("{}: {e}", args.script.display()))?;
        multibody = crate::compamm_dynamics::run(&args, &spec, &table.time, &mut summary)?;
    }
    std::fs::create_dir_all(&args.output).with_context(|| format!("creating {}", args.output.display()))?;
    write_table(&points, &args.output.join("points.trc"))?;
    write_table(&consistent, &args.output.join("points_consistent.trc"))?;
    if angles.ncols() > 0 {
        write_table(&angles, &args.output.join("angles.sto"))?;
    }
    motus_io::atomic::write_atomic(&args.output.join("vectors.csv"), motus_io::table::csv_to_string(&vectors).as_bytes())?;
    let mut csv = String::from("element,length_m,rms_error_percent,max_error_percent,frames\n");
    for m in &report {
        csv.push_str(&format!("{},{:.5},{:.3},{:.3},{}\n", m.name, m.length, m.rms_percent, m.max_percent, m.frames));
    }
    motus_io::atomic::write_atomic(&args.output.join("member_lengths.csv"), csv.as_bytes())?;
    let panels: Vec<Panel> = lengths
        .iter()
        .zip(&report)
        .map(|((n, l), m)| Panel {
            title: format!("{n}: {:.3} m, RMS {:.2} %", m.length, m.rms_percent),
            curves: vec![
                ("raw length".into(), "#1f77b4", table.time.iter().copied().zip(l.iter().copied()).collect()),
                ("constant".into(), "#d62728", table.time.iter().map(|t| (*t, m.length)).collect()),
            ],
        })
        .collect();
    motus_io::atomic::write_atomic(&args.output.join("member_lengths.svg"), svg("Member lengths: raw trajectories against the consistent model", "s", &panels, 3).as_bytes())?;
    crate::compamm_dynamics::write_outputs(&args.output, &multibody)?;
    let text = summary.join("\n") + "\n";
    motus_io::atomic::write_atomic(&args.output.join("summary.txt"), text.as_bytes())?;
    print!("{text}");
    Ok(())
}
