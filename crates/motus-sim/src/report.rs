//! A self-contained HTML report of a results folder (`motus report DIR`): the summary, the
//! stage times, plots of coordinates, torques, muscle excitations, activations and forces, tracking,
//! EMG against activations, ground reactions, energy and constraint forces, tables, and the
//! validation figure each method is known for. No network: plots are inline SVG, and every
//! plotted series is also embedded as JSON (`<script type="application/json"
//! class="series">`) with the file and column it came from, so that a reader (or a test)
//! can check it against the files.

use anyhow::{bail, Result};
use motus_io::plot::{svg, Panel};
use motus_io::table::{read_table, Table};
use serde_json::json;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// What produced a results folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `motus run`: a virtual experiment.
    Experiment,
    /// `motus say`: orders.
    Orders,
    /// `motus analyze`: a gait-lab pipeline.
    Pipeline,
    /// `motus compamm`: natural-coordinate analysis.
    Compamm,
    /// `motus sweep`: many runs of one experiment.
    Sweep,
    /// `motus ocp`: an optimal control problem.
    OptimalControl,
    /// `motus cmc`: computed muscle control.
    MuscleControl,
}

impl Kind {
    /// Recognizes a results folder by its files.
    pub fn of(dir: &Path) -> Option<Self> {
        let has = |n: &str| dir.join(n).is_file();
        let optimal_control = std::fs::read_to_string(dir.join("summary.txt")).is_ok_and(|s| s.starts_with("status:") && s.contains("re-simulation by the variational integrator"));
        if has("runs.csv") && has("sweep.sqlite") {
            Some(Kind::Sweep)
        } else if optimal_control {
            Some(Kind::OptimalControl)
        } else if find_suffix(dir, "_pErr.sto").is_some() && find_suffix(dir, "_controls.sto").is_some() {
            Some(Kind::MuscleControl)
        } else if has("points.trc") {
            Some(Kind::Compamm)
        } else if has("inverse_dynamics.sto") || has("stage_times.csv") {
            Some(Kind::Pipeline)
        } else if has("states.sto") && has("internals.sto") {
            Some(Kind::Experiment)
        } else if has("states.sto") && has("torques.sto") {
            Some(Kind::Orders)
        } else {
            None
        }
    }

    fn title(self) -> &'static str {
        match self {
            Kind::Experiment => "Virtual experiment (Multon et al. 1997)",
            Kind::Orders => "Orders in natural language (Multon et al. 1997 §4)",
            Kind::Pipeline => "Gait-lab pipeline: IK, ID, static optimization, joint reactions, EMG",
            Kind::Compamm => "Whole-body analysis in natural coordinates (the COMPAMM paper)",
            Kind::Sweep => "Sweep: one experiment over a design of parameters",
            Kind::OptimalControl => "Optimal control by discrete mechanics (DMOCC, as in Roller et al.)",
            Kind::MuscleControl => "Computed muscle control (Thelen et al. 2003)",
        }
    }
}

/// The first file of `dir` (by name) whose name ends with `suffix`.
fn find_suffix(dir: &Path, suffix: &str) -> Option<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir).ok()?.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).filter(|n| n.ends_with(suffix)).collect();
    names.sort();
    names.into_iter().next()
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The report being assembled: sections in order, each with an id.
struct Report {
    body: String,
    sections: Vec<(String, String)>,
}

impl Report {
    fn section(&mut self, id: &str, title: &str, html: &str) {
        self.sections.push((id.to_string(), title.to_string()));
        let _ = write!(self.body, "<section id=\"{id}\"><h2>{}</h2>\n{html}</section>\n", escape(title));
    }
}

/// Columns of `table` chosen by `keep`, plotted one panel each, with the plotted data as
/// JSON beside the SVG. Rows beyond 4,000 are thinned to every k-th row (same rows in both).
fn figure(table: &Table, file: &str, title: &str, columns: &[usize], per_row: usize, unit_of: &dyn Fn(&str) -> String) -> String {
    let stride = table.nrows().div_ceil(4000).max(1);
    let rows: Vec<usize> = (0..table.nrows()).step_by(stride).collect();
    let time: Vec<f64> = rows.iter().map(|&r| table.time[r]).collect();
    let mut panels = vec![];
    let mut series = serde_json::Map::new();
    for &c in columns {
        let label = &table.labels[c];
        let values: Vec<f64> = rows.iter().map(|&r| table.row(r)[c]).collect();
        panels.push(Panel { title: format!("{label} ({})", unit_of(label)), curves: vec![(label.clone(), "#1f77b4", time.iter().copied().zip(values.iter().copied()).collect())] });
        series.insert(label.clone(), json!(values.iter().map(|x| if x.is_finite() { json!(x) } else { json!(null) }).collect::<Vec<_>>()));
    }
    let data = json!({ "file": file, "time": time, "series": series });
    format!(
        "<figure>{}<figcaption>{} (from {})</figcaption></figure>\n<script type=\"application/json\" class=\"series\">{}</script>\n",
        svg(title, "time (s)", &panels, per_row),
        escape(title),
        escape(file),
        data.to_string().replace("</", "<\\/")
    )
}

/// A CSV file as an HTML table.
fn csv_table(text: &str) -> String {
    let mut html = String::from("<table>");
    for (k, line) in text.lines().enumerate() {
        let cell = if k == 0 { "th" } else { "td" };
        html.push_str("<tr>");
        for x in line.split(',') {
            let _ = write!(html, "<{cell}>{}</{cell}>", escape(x));
        }
        html.push_str("</tr>");
    }
    html.push_str("</table>\n");
    html
}

/// An SVG file of the folder, inline.
fn inline_svg(dir: &Path, name: &str) -> Option<String> {
    let text = std::fs::read_to_string(dir.join(name)).ok()?;
    Some(format!("<figure>{text}<figcaption>{}</figcaption></figure>\n", escape(name)))
}

/// The unit of an experiment's column, from the file's header and the column's name.
fn experiment_unit(label: &str, degrees: bool) -> String {
    let angle = |u: &str| if degrees { u.replace("rad", "deg") } else { u.to_string() };
    if label.ends_with("_speed") {
        angle("rad/s or m/s")
    } else if label.ends_with("_acceleration") {
        angle("rad/s² or m/s²")
    } else if label.ends_with("_moment") {
        "N·m or N".into()
    } else if label.ends_with("_N_m") || label.ends_with("_Nm") {
        "N·m".into()
    } else if label.ends_with("_friction_ratio") {
        "|F_t|/F_n".into()
    } else if label.ends_with("_N") || label.ends_with("_force") {
        "N".into()
    } else if label.ends_with("_m") || label.ends_with("_length_m") {
        "m".into()
    } else if label.ends_with("_m_s") {
        "m/s".into()
    } else if label.contains("activation") || label.contains("excitation") {
        "fraction".into()
    } else {
        angle("rad or m")
    }
}

fn load(dir: &Path, name: &str) -> Option<Table> {
    let path = dir.join(name);
    path.is_file().then(|| read_table(&path).ok()).flatten()
}

fn all_columns(t: &Table) -> Vec<usize> {
    (0..t.ncols()).collect()
}

/// Builds the report of `dir` as one HTML document.
pub fn build_report(dir: &Path) -> Result<String> {
    let summary_path = dir.join("summary.txt");
    if !dir.is_dir() {
        bail!("{}: no such folder", dir.display());
    }
    let Some(kind) = Kind::of(dir) else {
        bail!("{}: no results to report: expected the files of motus run (states.sto, internals.sto), say (states.sto, torques.sto), analyze (inverse_dynamics.sto), compamm (points.trc) or cmc (NAME_controls.sto, NAME_pErr.sto), and summary.txt", dir.display());
    };
    let summary = std::fs::read_to_string(&summary_path).map_err(|_| anyhow::anyhow!("{}: missing summary.txt (the results are incomplete)", dir.display()))?;
    let mut r = Report { body: String::new(), sections: vec![] };
    r.section("summary", "Summary", &format!("<pre>{}</pre>\n", escape(&summary)));
    let times: Vec<String> = summary.lines().filter(|l| l.contains(" in ") && (l.contains(" s;") || l.contains(" s,") || l.trim_end().ends_with(" s") || l.starts_with("total"))).map(str::to_string).collect();
    let mut stage_html = String::new();
    if let Ok(csv) = std::fs::read_to_string(dir.join("stage_times.csv")) {
        stage_html.push_str(&csv_table(&csv));
    }
    if !times.is_empty() {
        let _ = write!(stage_html, "<ul>{}</ul>\n", times.iter().map(|l| format!("<li>{}</li>", escape(l.trim()))).collect::<String>());
    }
    if !stage_html.is_empty() {
        r.section("stage-times", "Stage times", &stage_html);
    }
    match kind {
        Kind::Experiment | Kind::Orders => experiment_sections(dir, kind, &summary, &mut r),
        Kind::Pipeline => pipeline_sections(dir, &mut r),
        Kind::Compamm => compamm_sections(dir, &mut r),
        Kind::Sweep => sweep_sections(dir, &mut r),
        Kind::OptimalControl => optimal_control_sections(dir, &mut r),
        Kind::MuscleControl => muscle_control_sections(dir, &mut r),
    }
    let files: Vec<PathBuf> = std::fs::read_dir(dir).map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect()).unwrap_or_default();
    let mut names: Vec<String> = files.iter().filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned())).filter(|n| n != "report.html").collect();
    names.sort();
    r.section("files", "Files in this folder", &format!("<ul>{}</ul>\n", names.iter().map(|n| format!("<li>{}</li>", escape(n))).collect::<String>()));
    let toc: String = r.sections.iter().map(|(id, t)| format!("<li><a href=\"#{id}\">{}</a></li>", escape(t))).collect();
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title}: {folder}</title>\n<style>body{{font-family:sans-serif;max-width:1300px;margin:1em auto;padding:0 1em;color:#222}}pre{{background:#f5f5f5;padding:.8em;white-space:pre-wrap}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;text-align:right}}figure{{margin:1em 0;overflow-x:auto}}svg{{max-width:100%;height:auto}}</style></head>\n<body><h1>{title}</h1><p>Results in <code>{folder}</code>.</p><nav><ol>{toc}</ol></nav>\n{body}</body></html>\n",
        title = escape(kind.title()),
        folder = escape(&dir.display().to_string()),
        body = r.body
    ))
}

/// The units of `channels.csv` (written with a state database), by channel name.
fn channel_units(dir: &Path) -> std::collections::HashMap<String, String> {
    let text = std::fs::read_to_string(dir.join("channels.csv")).unwrap_or_default();
    text.lines().skip(1).filter_map(|l| { let mut f = l.split(','); Some((f.next()?.to_string(), f.next()?.to_string())) }).collect()
}

fn experiment_sections(dir: &Path, kind: Kind, summary: &str, r: &mut Report) {
    let units = channel_units(dir);
    let unit_of = |l: &str, degrees: bool| units.get(l).cloned().unwrap_or_else(|| experiment_unit(l, degrees));
    if let Some(states) = load(dir, "states.sto") {
        let deg = states.in_degrees.unwrap_or(false);
        let unit = |l: &str| unit_of(l, deg);
        let coordinates: Vec<usize> = (0..states.ncols()).filter(|&c| !states.labels[c].ends_with("_speed")).collect();
        r.section("coordinates", "Coordinates", &figure(&states, "states.sto", "Coordinates", &coordinates, 4, &unit));
    }
    if let Some(torques) = load(dir, "torques.sto") {
        r.section("torques", "Joint torques", &figure(&torques, "torques.sto", "Joint torques", &all_columns(&torques), 4, &|l| unit_of(l, false)));
    }
    let tracking: Vec<&str> = summary.lines().filter(|l| l.contains("tracking RMS") || l.contains("reached") || l.contains("from the target")).collect();
    if !tracking.is_empty() {
        let title = if kind == Kind::Orders { "Plan against outcome" } else { "Tracking" };
        r.section("tracking", title, &format!("<ul>{}</ul>\n", tracking.iter().map(|l| format!("<li>{}</li>", escape(l.trim()))).collect::<String>()));
    }
    if let Some(internals) = load(dir, "internals.sto") {
        let pick = |f: &dyn Fn(&str) -> bool| (0..internals.ncols()).filter(|&c| f(&internals.labels[c])).collect::<Vec<_>>();
        let driven: Vec<String> = internals.labels.iter().filter_map(|l| l.strip_suffix("_excitation").map(str::to_string)).collect();
        let of_muscle = |l: &str| driven.iter().any(|m| l.strip_prefix(m.as_str()).is_some_and(|rest| ["_excitation", "_activation", "_target_activation", "_force_N"].contains(&rest)));
        let muscles = pick(&|l| of_muscle(l));
        if !muscles.is_empty() {
            r.section("muscles", "Muscle excitations, activations and forces", &figure(&internals, "internals.sto", "Muscle excitations, activations and forces", &muscles, 4, &|l| unit_of(l, false)));
        }
        let constraints = pick(&|l| l.starts_with("constraint_") && l != "constraint_violation");
        let violation = pick(&|l| l == "constraint_violation");
        if !constraints.is_empty() {
            let worst: Vec<&str> = summary.lines().filter(|l| l.contains("largest violation")).collect();
            let mut html = format!("<p>{}</p>{}", escape(&worst.join("; ")), figure(&internals, "internals.sto", "Constraint multipliers", &constraints, 4, &|_| "N per unit of Φ".into()));
            if !violation.is_empty() {
                html.push_str(&figure(&internals, "internals.sto", "Largest constraint violation |Φ|", &violation, 1, &|_| "m, rad or 1".into()));
            }
            r.section("constraints", "Constraint forces and violations", &html);
        }
        let rest = pick(&|l| !(l.starts_with("constraint_") || of_muscle(l)));
        if !rest.is_empty() {
            r.section("internals", "Controller signals", &figure(&internals, "internals.sto", "Controller signals", &rest, 4, &|l| unit_of(l, true)));
        }
    }
    if let Some(muscles) = load(dir, "muscles.sto") {
        let forces: Vec<usize> = (0..muscles.ncols()).filter(|&c| muscles.labels[c].ends_with("_force_N") || muscles.labels[c].ends_with("_activation")).collect();
        if !forces.is_empty() {
            r.section("muscle-forces", "Muscle activations and forces", &figure(&muscles, "muscles.sto", "Muscle activations and forces", &forces, 4, &|l| unit_of(l, false)));
        }
    }
    if let Ok(csv) = std::fs::read_to_string(dir.join("activation_correlation.csv")) {
        r.section("activation-correlation", "Activation correlation matrix (Rusta et al. 2023 §3.6.2)", &csv_table(&csv));
    }
    let figures: String = ["motion.svg", "muscle_activity.svg"].iter().filter_map(|n| inline_svg(dir, n)).collect();
    if !figures.is_empty() {
        r.section("validation", "Figures", &figures);
    }
}

/// Per phase (file prefix `PHASE_` when there are several): coordinates, controls, muscle
/// tensions, and the forces of held points and contacts with their friction ratio.
fn optimal_control_sections(dir: &Path, r: &mut Report) {
    if let Some(svg) = inline_svg(dir, "frames.svg") {
        r.section("frames", "Frames of the motion", &svg);
    }
    let mut prefixes: Vec<String> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok()?.file_name().to_str()?.strip_suffix("states.sto").map(str::to_string)).collect())
        .unwrap_or_default();
    prefixes.sort();
    for prefix in prefixes {
        let phase = prefix.trim_end_matches('_');
        let named = |what: &str| if phase.is_empty() { what.to_string() } else { format!("{what}, phase {phase}") };
        let id = |what: &str| if phase.is_empty() { what.to_string() } else { format!("{what}-{phase}") };
        if let Some(states) = load(dir, &format!("{prefix}states.sto")) {
            let deg = states.in_degrees.unwrap_or(false);
            let coordinates: Vec<usize> = (0..states.ncols()).filter(|&c| !states.labels[c].ends_with("_speed")).collect();
            r.section(&id("coordinates"), &named("Coordinates"), &figure(&states, &format!("{prefix}states.sto"), &named("Coordinates"), &coordinates, 4, &|l| experiment_unit(l, deg)));
        }
        for (file, what) in [("controls.sto", "Controls (torques, forces, activations)"), ("muscles.sto", "Muscle tensions"), ("forces.sto", "Held points and contacts")] {
            if let Some(t) = load(dir, &format!("{prefix}{file}")) {
                let title = named(what);
                r.section(&id(file.trim_end_matches(".sto")), &title, &figure(&t, &format!("{prefix}{file}"), &title, &all_columns(&t), 4, &|l| experiment_unit(l, false)));
            }
        }
    }
}

fn pipeline_sections(dir: &Path, r: &mut Report) {
    let find = |suffix: &str| find_suffix(dir, suffix);
    if let Some(ik) = load(dir, "ik.mot") {
        r.section("coordinates", "Coordinates (inverse kinematics)", &figure(&ik, "ik.mot", "Coordinates (inverse kinematics)", &all_columns(&ik), 5, &|_| if ik.in_degrees.unwrap_or(false) { "deg or m".into() } else { "rad or m".into() }));
    }
    if let Some(id) = load(dir, "inverse_dynamics.sto") {
        r.section("torques", "Generalized forces (inverse dynamics)", &figure(&id, "inverse_dynamics.sto", "Generalized forces (inverse dynamics)", &all_columns(&id), 5, &|l| if l.ends_with("_force") { "N".into() } else { "N·m".into() }));
    }
    if let Some(name) = find("_StaticOptimization_activation.sto") {
        if let Some(t) = load(dir, &name) {
            r.section("muscles", "Muscle activations (static optimization)", &figure(&t, &name, "Muscle activations and actuator controls", &all_columns(&t), 5, &|_| "fraction".into()));
        }
    }
    if let Some(name) = find("_StaticOptimization_force.sto") {
        if let Some(t) = load(dir, &name) {
            r.section("muscle-forces", "Muscle and actuator forces", &figure(&t, &name, "Muscle forces (N) and actuator forces", &all_columns(&t), 5, &|_| "N or N·m".into()));
        }
    }
    if let Some(name) = find("_JointReaction_ReactionLoads.sto") {
        if let Some(t) = load(dir, &name) {
            let forces: Vec<usize> = (0..t.ncols()).filter(|&c| ["_fx", "_fy", "_fz"].iter().any(|s| t.labels[c].ends_with(s))).collect();
            r.section("joint-reactions", "Joint reaction forces", &figure(&t, &name, "Joint reaction forces", &forces, 3, &|_| "N".into()));
        }
    }
    let mut emg = String::new();
    if let Ok(csv) = std::fs::read_to_string(dir.join("emg_correlation.csv")) {
        emg.push_str(&csv_table(&csv));
    }
    if let Some(svg) = inline_svg(dir, "emg_vs_activation.svg") {
        emg.push_str(&svg);
    }
    if !emg.is_empty() {
        r.section("emg", "EMG envelopes against activations (r, p)", &emg);
    }
}

/// `motus cmc`: excitations and controls, tracking errors, activations, kinematics and forces.
fn muscle_control_sections(dir: &Path, r: &mut Report) {
    let table = |suffix: &str| find_suffix(dir, suffix).and_then(|n| load(dir, &n).map(|t| (n, t)));
    if let Some((name, t)) = table("_controls.sto") {
        r.section("excitations", "Muscle excitations and actuator controls", &figure(&t, &name, "Muscle excitations and actuator controls", &all_columns(&t), 5, &|_| "fraction".into()));
    }
    if let Some((name, t)) = table("_pErr.sto") {
        r.section("tracking", "Tracking errors (desired − simulated)", &figure(&t, &name, "Tracking errors", &all_columns(&t), 5, &|_| "rad or m".into()));
    }
    if let Some((name, t)) = table("_states.sto") {
        let activations: Vec<usize> = (0..t.ncols()).filter(|&c| t.labels[c].ends_with("/activation")).collect();
        if !activations.is_empty() {
            r.section("activations", "Muscle activations", &figure(&t, &name, "Muscle activations", &activations, 5, &|_| "fraction".into()));
        }
    }
    if let Some((name, t)) = table("_Kinematics_q.sto") {
        r.section("coordinates", "Simulated coordinates", &figure(&t, &name, "Simulated coordinates", &all_columns(&t), 5, &|_| "deg or m".into()));
    }
    if let Some((name, t)) = table("_Actuation_force.sto") {
        r.section("forces", "Muscle and actuator forces", &figure(&t, &name, "Tendon forces (N) and actuator forces", &all_columns(&t), 5, &|_| "N or N·m".into()));
    }
}

fn compamm_sections(dir: &Path, r: &mut Report) {
    for name in ["nc_angles.sto", "angles.sto"] {
        if let Some(angles) = load(dir, name) {
            r.section("coordinates", "Joint angles", &figure(&angles, name, "Joint angles", &all_columns(&angles), 5, &|_| "deg".into()));
            break;
        }
    }
    if let Some(t) = load(dir, "motor_efforts.sto") {
        r.section("torques", "Joint torques (motor efforts)", &figure(&t, "motor_efforts.sto", "Joint torques", &all_columns(&t), 5, &|_| "N·m".into()));
    }
    if let Some(t) = load(dir, "ground_reaction.sto") {
        let mut html = figure(&t, "ground_reaction.sto", "Total external reaction", &all_columns(&t), 3, &|l| if l.contains("torque") { "N·m".into() } else { "N".into() });
        if let Some(svg) = inline_svg(dir, "grf_comparison.svg") {
            html.push_str(&svg);
        }
        r.section("ground-reaction", "Ground reaction: computed against the force plates", &html);
    }
    if let Some(t) = load(dir, "energy.sto") {
        let totals: Vec<usize> = ["total_kinetic", "total_potential", "total"].iter().filter_map(|n| t.column(n)).collect();
        r.section("energy", "Energy", &figure(&t, "energy.sto", "Whole-body energy", &totals, 3, &|_| "J".into()));
    }
    if let Ok(csv) = std::fs::read_to_string(dir.join("member_lengths.csv")) {
        r.section("member-lengths", "Member lengths", &csv_table(&csv));
    }
    let figures: String = ["grf_comparison.svg", "energy.svg", "motor_efforts.svg", "member_lengths.svg"].iter().filter_map(|n| inline_svg(dir, n)).collect();
    if !figures.is_empty() {
        r.section("validation", "Figures of the method (the COMPAMM paper, figures 9 and 16)", &figures);
    }
}

/// A sweep: the runs table, and each metric against each parameter.
fn sweep_sections(dir: &Path, r: &mut Report) {
    let Ok(csv) = std::fs::read_to_string(dir.join("runs.csv")) else { return };
    r.section("runs", "Runs", &csv_table(&csv));
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).filter(|row: &Vec<&str>| row.get(1) == Some(&"done")).collect();
    let numeric = |row: &Vec<&str>, c: usize| row.get(c).and_then(|x| x.parse::<f64>().ok());
    let error_col = head.len().saturating_sub(1);
    let parameter_names: Vec<String> = rusqlite::Connection::open(dir.join("sweep.sqlite"))
        .and_then(|db| db.prepare("SELECT DISTINCT name FROM parameters")?.query_map([], |row| row.get(0))?.collect())
        .unwrap_or_default();
    let (params, metrics): (Vec<usize>, Vec<usize>) = (2..error_col).partition(|&c| parameter_names.iter().any(|n| n == head[c]));
    let mut panels = vec![];
    for &m in &metrics {
        for &p in &params {
            let mut points: Vec<(f64, f64)> = rows.iter().filter_map(|row| Some((numeric(row, p)?, numeric(row, m)?))).collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut means: Vec<(f64, f64, usize)> = vec![];
            for (x, y) in points {
                match means.last_mut() {
                    Some(last) if last.0 == x => {
                        last.1 += y;
                        last.2 += 1;
                    }
                    _ => means.push((x, y, 1)),
                }
            }
            let curve = means.iter().map(|(x, y, n)| (*x, y / *n as f64)).collect();
            panels.push(Panel { title: format!("{} against {} (mean over the other parameters)", head[m], head[p]), curves: vec![(head[m].to_string(), "#1f77b4", curve)] });
        }
    }
    if !panels.is_empty() {
        r.section("metrics", "Metrics against parameters", &format!("<figure>{}</figure>\n", svg("Each metric against each parameter (done runs)", "parameter value", &panels, 3)));
    }
}

/// Writes the report of `dir` to `out` (default `dir/report.html`) atomically; returns the
/// path.
pub fn write_report(dir: &Path, out: Option<&Path>) -> Result<PathBuf> {
    let html = build_report(dir)?;
    let path = out.map(Path::to_path_buf).unwrap_or_else(|| dir.join("report.html"));
    motus_io::atomic::write_atomic(&path, html.as_bytes())?;
    Ok(path)
}
