//! The point stage of the COMPAMM method: measured points conditioned by a zero-phase
//! Butterworth filter, the model script's derived points, vectors and rigid elements frame by
//! frame, the member-length report (each element's constant length and the error against
//! it), and the consistent model (points projected onto rods of constant length).

use super::options::CompammOptions;
use crate::natural::analysis::spec_from_script;
use crate::natural::{consistent_positions, MechanismSpec, Rod};
use crate::script::calibration::Mode;
use crate::script::{member_length, ModelScript};
use anyhow::{anyhow, bail, Context, Result};
use motus_core::{Cancel, Progress};
use motus_io::plot::{svg, Panel};
use motus_io::results::ResultFile;
use motus_io::table::{read_table, Table};
use motus_signal::{Band, Filter};
use nalgebra::Vector3;
use std::path::Path;

/// Marks every marker sample at exactly (0, 0, 0) as missing (NaN); returns the markers
/// concerned and how many frames each.
fn lost_markers_to_nan(table: &mut Table, names: &[String]) -> Vec<(String, usize)> {
    let n = table.ncols();
    let mut out = vec![];
    for name in names {
        let Some(c) = ["x", "y", "z"].iter().map(|a| table.column(&format!("{name}.{a}"))).collect::<Option<Vec<usize>>>() else { continue };
        let mut count = 0;
        for r in 0..table.nrows() {
            if c.iter().all(|&k| table.data[r * n + k] == 0.0) {
                c.iter().for_each(|&k| table.data[r * n + k] = f64::NAN);
                count += 1;
            }
        }
        if count > 0 {
            out.push((name.clone(), count));
        }
    }
    out
}

/// A marker table from a `.trc`, a `.c3d` or a table with NAME.x/y/z columns, its markers
/// renamed (`rename`: trial name, new name; `required`: each must be in the file).
fn read_markers(path: &Path, rename: &[(String, String)], required: bool) -> Result<Table> {
    let mut table = if path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("c3d")) { motus_io::c3d::read_c3d(path)?.markers } else { read_table(path)? };
    for (old, new) in rename {
        let columns: Vec<(usize, &str)> = ["x", "y", "z"].into_iter().filter_map(|a| Some((table.column(&format!("{old}.{a}"))?, a))).collect();
        if columns.is_empty() && required {
            bail!("{}: --rename {old}={new}: the trial has no marker '{old}' (markers: {})", path.display(), table.markers().join(", "));
        }
        if table.column(&format!("{new}.x")).is_some() {
            bail!("{}: --rename {old}={new}: the trial already has a marker '{new}'", path.display());
        }
        for (c, axis) in columns {
            table.labels[c] = format!("{new}.{axis}");
        }
    }
    Ok(table)
}

/// The static calibration (see [`crate::script::calibration`]): when the script calls
/// `calibrate`, the static trial (`--static`, or the script's `static_trial(...)` from its
/// folder) is averaged marker by marker and the script run once on that pose, recording each
/// calibrated point in its triad; the movement trial then rebuilds them. Returns the summary
/// lines and `calibration.csv`.
fn static_calibration(script: &ModelScript, args: &CompammOptions, first: &[(String, Vector3<f64>)], markers: &[String]) -> Result<Option<(Vec<String>, String)>> {
    script.set_calibration_mode(Mode::Probe);
    // The probe only looks for calibrate() and static_trial(); its errors show on the real run.
    let _ = script.evaluate_with(first, &[("BODY_MASS", args.mass)]);
    script.set_calibration_mode(Mode::Dynamic);
    let probed = script.calibration();
    let named = probed.static_trial.as_ref().map(|f| args.script.parent().unwrap_or(Path::new(".")).join(f));
    let Some(path) = args.static_trial.clone().or(named) else {
        if probed.used {
            bail!("{}: the script calibrates points with calibrate(...) but no static trial is given: --static FILE, or static_trial(\"FILE\") in the script", args.script.display());
        }
        return Ok(None);
    };
    if !probed.used {
        return Ok(Some((vec![format!("  static trial {}: not used, the script calls no calibrate(...)", path.display())], String::new())));
    }
    let mut trial = read_markers(&path, &args.rename, false)?;
    let names: Vec<String> = trial.markers().iter().map(|s| s.to_string()).collect();
    lost_markers_to_nan(&mut trial, &names);
    let mean: Vec<(String, Vector3<f64>)> = names
        .iter()
        .map(|n| {
            let c = ["x", "y", "z"].map(|a| trial.column(&format!("{n}.{a}")).unwrap_or(0));
            let seen: Vec<Vector3<f64>> = (0..trial.nrows()).map(|r| trial.row(r)).map(|row| Vector3::new(row[c[0]], row[c[1]], row[c[2]])).filter(|p| p.iter().all(|x| x.is_finite())).collect();
            (n.clone(), if seen.is_empty() { Vector3::repeat(f64::NAN) } else { seen.iter().sum::<Vector3<f64>>() / seen.len() as f64 })
        })
        .collect();
    script.set_calibration_mode(Mode::Static);
    let result = script.evaluate_with(&mean, &[("BODY_MASS", args.mass)]);
    script.set_calibration_mode(Mode::Dynamic);
    result.map_err(|e| anyhow!("{} on the static trial {}: {e}", args.script.display(), path.display()))?;
    script.set_absent(names.iter().filter(|n| !markers.contains(n)).cloned().collect());
    let locals = script.calibration().locals;
    let mut lines = vec![format!("  static calibration on {} ({} frames averaged): {} points in their marker triads (mm)", path.display(), trial.nrows(), locals.len())];
    let mut csv = String::from("point,x_mm,y_mm,z_mm\n");
    for (n, l) in &locals {
        lines.push(format!("    {n:<16} ({:.1}, {:.1}, {:.1})", 1e3 * l.x, 1e3 * l.y, 1e3 * l.z));
        csv.push_str(&format!("{n},{:.3},{:.3},{:.3}\n", 1e3 * l.x, 1e3 * l.y, 1e3 * l.z));
    }
    Ok(Some((lines, csv)))
}

/// What the point stage produced.
pub struct PointStage {
    /// Result files by name.
    pub files: Vec<(String, ResultFile)>,
    /// Summary lines.
    pub summary: Vec<String>,
    /// The script's multibody model, if it declares one.
    pub spec: Option<MechanismSpec>,
    /// The frames' times (s).
    pub times: Vec<f64>,
    /// The measured markers' names as the trial writes them (`R.Heel`; the script and the
    /// mechanism name them `R_Heel`).
    pub markers: Vec<String>,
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

/// The point stage: conditioning, the script over every frame, the member-length report and
/// the consistent model; the script's mechanism when it declares one.
pub fn process(args: &CompammOptions, progress: &mut dyn Progress, cancel: &Cancel) -> Result<PointStage> {
    if let Some(h) = args.step.filter(|h| !(*h > 0.0 && h.is_finite())) {
        bail!("--step must be a positive number of seconds, not {h}");
    }
    if !(args.mass > 0.0 && args.mass.is_finite()) {
        bail!("--mass must be a positive number of kg, not {}", args.mass);
    }
    let source = std::fs::read_to_string(&args.script).with_context(|| format!("reading {}", args.script.display()))?;
    let script = ModelScript::compile(&source).map_err(|e| anyhow!("{}: {e}", args.script.display()))?;
    let mut table = read_markers(&args.points, &args.rename, true)?;
    let names: Vec<String> = table.markers().iter().map(|s| s.to_string()).collect();
    if names.is_empty() || table.nrows() < 2 {
        bail!("{}: no marker trajectories (NAME.x, NAME.y, NAME.z columns)", args.points.display());
    }
    let mut notes = vec![];
    let zeroed = lost_markers_to_nan(&mut table, &names);
    if !zeroed.is_empty() {
        notes.push(format!("  markers at exactly (0, 0, 0), as many systems write a lost marker, taken as missing: {}", zeroed.iter().map(|(n, k)| format!("{n} ({k} frames)")).collect::<Vec<_>>().join(", ")));
    }
    let gaps: Vec<String> = names
        .iter()
        .filter_map(|n| {
            let c = table.column(&format!("{n}.x"))?;
            let missing: Vec<usize> = (0..table.nrows()).filter(|&r| !table.data[r * table.ncols() + c].is_finite()).collect();
            (!missing.is_empty()).then(|| format!("{n} frames {} ({} frames)", super::frame_runs(&missing), missing.len()))
        })
        .collect();
    if !gaps.is_empty() {
        notes.push(format!("  gaps in the measured points: {}", gaps.join("; ")));
    }
    if let Some(uniform) = uniform_times(&table.time, table.meta("DataRate").and_then(|r| r.trim().parse::<f64>().ok())) {
        notes.push(format!("  times: the file's times are rounded; frames are taken {:.6} s apart from {} s", uniform[1] - uniform[0], uniform[0]));
        table.time = uniform;
    }
    let cols: Vec<[usize; 3]> = names.iter().map(|n| ["x", "y", "z"].map(|a| table.column(&format!("{n}.{a}")).unwrap_or(0))).collect();
    let primary_points = |row: &[f64]| -> Vec<(String, Vector3<f64>)> { names.iter().zip(&cols).map(|(n, c)| (n.clone(), Vector3::new(row[c[0]], row[c[1]], row[c[2]]))).collect() };
    let first_frame = primary_points(table.row(0));
    let calibration = static_calibration(&script, args, &first_frame, &names)?;
    let mut unfiltered = vec![];
    let raw = (args.cutoff_hz > 0.0).then(|| table.clone());
    if args.cutoff_hz > 0.0 {
        let fs = (table.nrows() - 1) as f64 / (table.time[table.nrows() - 1] - table.time[0]);
        if args.cutoff_hz >= 0.5 * fs {
            bail!("{}: the filter cut-off {} Hz must be below the Nyquist frequency {:.1} Hz of the {:.1} Hz points", args.points.display(), args.cutoff_hz, 0.5 * fs, fs);
        }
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
    progress.stage("model script", table.nrows() as u64, "frames");
    let evaluate = |primary: &[(String, Vector3<f64>)], r: usize| {
        script.evaluate_with(primary, &[("BODY_MASS", args.mass)]).map_err(|e| anyhow!("{}: frame {} (t = {} s): {e}", args.script.display(), r + 1, table.time[r]))
    };
    let mut frames = vec![];
    for r in 0..table.nrows() {
        let row = table.row(r);
        let primary = primary_points(row);
        let e = evaluate(&primary, r)?;
        frames.push((primary, e));
        progress.advance(r as u64 + 1);
        if cancel.is_cancelled() {
            progress.finish();
            bail!("cancelled at t = {} s; nothing was written", table.time[r]);
        }
    }
    progress.finish();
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
    // The member-length report is on the raw trajectories (the COMPAMM paper figure 11): the
    // script once more on the unfiltered points.
    let raw_evaluated = match &raw {
        Some(raw) => Some(
            (0..raw.nrows())
                .map(|r| {
                    let primary = primary_points(raw.row(r));
                    evaluate(&primary, r).map(|e| (primary, e))
                })
                .collect::<Result<Vec<_>>>()?,
        ),
        None => None,
    };
    let raw_frames = raw_evaluated.as_deref().unwrap_or(&frames);
    let first = &frames[0].1;
    let point_names: Vec<String> = names.iter().cloned().chain(first.points.iter().map(|(n, _)| n.clone())).collect();
    let mut points = Table::new(args.points.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(), point_names.iter().flat_map(|n| ["x", "y", "z"].map(|a| format!("{n}.{a}"))).collect());
    points.metadata = vec![("Units".into(), "m".into())];
    let mut angles = Table::new("degrees of freedom", first.angles.iter().map(|(n, _)| n.clone()).collect());
    angles.in_degrees = Some(true);
    let mut vectors = Table::new("derived vectors", first.vectors.iter().flat_map(|(n, _)| ["x", "y", "z"].map(|a| format!("{n}.{a}"))).collect());
    let mut lengths: Vec<(String, Vec<f64>)> = first.elements.iter().map(|(n, _, _)| (n.clone(), vec![])).collect();
    let find = |(primary, e): &(Vec<(String, Vector3<f64>)>, crate::script::Evaluation), name: &str| -> Option<Vector3<f64>> {
        e.points.iter().find(|(n, _)| n == name).map(|(_, p)| *p).or_else(|| primary.iter().find(|(n, _)| n == name || crate::script::identifier(n) == name).map(|(_, p)| *p))
    };
    let distance = |frame: &(Vec<(String, Vector3<f64>)>, crate::script::Evaluation), p: &str, q: &str| match (find(frame, p), find(frame, q)) {
        (Some(a), Some(b)) => (a - b).norm(),
        _ => f64::NAN,
    };
    for (r, (primary, e)) in frames.iter().enumerate() {
        if e.points.len() != first.points.len() || e.vectors.len() != first.vectors.len() || e.elements.len() != first.elements.len() || e.angles.len() != first.angles.len() {
            bail!("{}: frame {} defines different outputs than frame 1 (outputs must not depend on the data)", args.script.display(), r + 1);
        }
        let row: Vec<f64> = primary.iter().map(|(_, p)| *p).chain(e.points.iter().map(|(_, p)| *p)).flat_map(|p| [p.x, p.y, p.z]).collect();
        points.push_row(table.time[r], &row);
        vectors.push_row(table.time[r], &e.vectors.iter().flat_map(|(_, v)| [v.x, v.y, v.z]).collect::<Vec<_>>());
        angles.push_row(table.time[r], &e.angles.iter().map(|(_, a)| a.to_degrees()).collect::<Vec<_>>());
        for (k, (_, p, q)) in e.elements.iter().enumerate() {
            lengths[k].1.push(distance(&raw_frames[r], p, q));
        }
    }
    let spec = {
        let primaries: Vec<Vec<(String, Vector3<f64>)>> = frames.iter().map(|(p, _)| p.clone()).collect();
        let evaluations: Vec<_> = frames.iter().map(|(_, e)| e.clone()).collect();
        spec_from_script(&primaries, &evaluations)
    };
    let spec = spec.transpose().map_err(|e| anyhow!("{}: {e}", args.script.display()))?;
    // A multibody element is rigid too: the distance from its origin to each of its other
    // points is a member length (unless a rod of the script already measures it).
    let same = |a: &str, b: &str| crate::script::identifier(a) == crate::script::identifier(b);
    let measured_by_rod = |a: &str, b: &str| first.elements.iter().any(|(_, p, q)| (same(p, a) && same(q, b)) || (same(p, b) && same(q, a)));
    for element in spec.iter().flat_map(|s| &s.elements) {
        let Some(origin) = element.points.first() else { continue };
        for other in element.points[1..].iter().filter(|o| !measured_by_rod(origin, o)) {
            lengths.push((format!("{} {origin}-{other}", element.name), raw_frames.iter().map(|f| distance(f, origin, other)).collect()));
        }
    }
    let report: Vec<_> = lengths.iter().map(|(n, l)| member_length(n, l)).collect();
    // The consistent model: every frame's points projected onto rods of constant length.
    let index = |name: &str| point_names.iter().position(|n| n == name || crate::script::identifier(n) == name);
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
        "{} on {}: {} primary points, {} derived points, {} vectors, {} elements, {} measured angles, {} frames",
        args.script.display(),
        args.points.display(),
        names.len(),
        first.points.len(),
        first.vectors.len(),
        first.elements.len(),
        first.angles.len(),
        table.nrows()
    )];
    if !report.is_empty() {
        summary.push(format!("  member lengths on the {} trajectories: constant length, RMS and largest error against it", if raw.is_some() { "raw (unfiltered)" } else { "measured" }));
    }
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
    let calibration_csv = calibration.map(|(lines, csv)| {
        summary.extend(lines);
        csv
    });
    if !unfiltered.is_empty() {
        summary.push(format!("  runs too short to filter, left raw: {}", unfiltered.join(", ")));
    }
    let mut files = vec![("points.trc".to_string(), ResultFile::Table(points)), ("points_consistent.trc".to_string(), ResultFile::Table(consistent))];
    if let Some(csv) = calibration_csv.filter(|c| !c.is_empty()) {
        files.push(("calibration.csv".into(), ResultFile::Text(csv)));
    }
    if angles.ncols() > 0 {
        files.push(("angles.sto".into(), ResultFile::Table(angles)));
    }
    if vectors.ncols() > 0 {
        files.push(("vectors.csv".into(), ResultFile::Text(motus_io::table::csv_to_string(&vectors))));
    }
    if !report.is_empty() {
        let mut csv = String::from("element,length_m,rms_error_percent,max_error_percent,frames\n");
        for m in &report {
            csv.push_str(&format!("{},{:.5},{:.3},{:.3},{}\n", m.name, m.length, m.rms_percent, m.max_percent, m.frames));
        }
        files.push(("member_lengths.csv".into(), ResultFile::Text(csv)));
        let panels: Vec<Panel> = lengths
            .iter()
            .zip(&report)
            .map(|((n, l), m)| Panel {
                title: format!("{n}: {:.3} m, RMS {:.2} %", m.length, m.rms_percent),
                curves: vec![
                    ("raw length (m)".into(), "#1f77b4", table.time.iter().copied().zip(l.iter().copied()).collect()),
                    ("constant (m)".into(), "#d62728", table.time.iter().map(|t| (*t, m.length)).collect()),
                ],
            })
            .collect();
        files.push(("member_lengths.svg".into(), ResultFile::Text(svg("Member lengths: raw trajectories against the constant length", "time (s)", &panels, 3))));
    }
    Ok(PointStage { files, summary, spec, times: table.time.clone(), markers: names })
}
