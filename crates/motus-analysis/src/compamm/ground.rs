//! The COMPAMM paper's check of the inverse dynamics (its figure 9): the total external
//! reaction the model needs against the force plates, for the three force components and
//! the three moments about the lab origin.
//!
//! The plates are conditioned as the markers are (the same zero-lag Butterworth, at the
//! plates' own rate) before they are interpolated at the model's frames. Frames are compared
//! only where the plates carry at least `contact_threshold_n` vertically (flight phases and
//! trial ends are reported apart), and only inside the trial window when one is given. A
//! plate's centre of pressure counts only while it is loaded beyond the threshold, since an
//! unloaded plate writes (0, 0, 0) or noise there.

use super::dynamics::p_text;
use super::options::CompammOptions;
use anyhow::{anyhow, Result};
use motus_io::plot::{svg, Panel};
use motus_io::results::ResultFile;
use motus_io::table::read_table;
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::path::Path;

/// One plate's columns in an OpenSim ExternalLoads table: force, point and free moment.
struct PlateColumns {
    force: [usize; 3],
    point: Option<[usize; 3]>,
    torque: Option<[usize; 3]>,
}

/// The plates of an ExternalLoads table: every `…force_vx/vy/vz` triple, with the matching
/// `…force_px/py/pz` and `…torque_x/y/z` when present.
fn plate_columns(labels: &[String]) -> Vec<PlateColumns> {
    let find = |l: String| labels.iter().position(|x| *x == l);
    labels
        .iter()
        .filter_map(|l| l.strip_suffix("force_vx"))
        .filter_map(|prefix| {
            let triple = |stem: &str| -> Option<[usize; 3]> { Some([find(format!("{stem}x"))?, find(format!("{stem}y"))?, find(format!("{stem}z"))?]) };
            Some(PlateColumns { force: triple(&format!("{prefix}force_v"))?, point: triple(&format!("{prefix}force_p")), torque: triple(&format!("{prefix}torque_")) })
        })
        .collect()
}

/// Per component: Pearson r with its p-value and the RMS difference.
fn statistics(measured: &[f64], computed: &[f64]) -> (f64, f64, f64) {
    let (r, p) = motus_signal::pearson(measured, computed).map(|x| (x.r, x.p)).unwrap_or((f64::NAN, f64::NAN));
    (r, p, motus_signal::rms_error(measured, computed))
}

/// Compares the model's total external reaction at `times` (force, moment about the lab
/// origin) with the plates of `path`; returns `grf_comparison.csv` and `.svg` and appends the
/// table to `summary`.
pub fn compare(path: &Path, times: &[f64], ground: &[(Vector3<f64>, Vector3<f64>)], args: &CompammOptions, summary: &mut Vec<String>) -> Result<Vec<(String, ResultFile)>> {
    let grf = read_table(path)?;
    let plates = plate_columns(&grf.labels);
    if plates.is_empty() {
        return Err(anyhow!("{}: no force-plate columns (OpenSim ExternalLoads names, e.g. ground_force_vx, ground_force_vy, ground_force_vz)", path.display()));
    }
    if grf.nrows() < 4 {
        return Err(anyhow!("{}: too few rows for force plates", path.display()));
    }
    let up = -args.gravity.normalize();
    let vertical = (0..3).max_by(|&i, &j| up[i].abs().total_cmp(&up[j].abs())).unwrap_or(1);
    let sign = up[vertical].signum();
    let fs = (grf.nrows() - 1) as f64 / (grf.time[grf.nrows() - 1] - grf.time[0]);
    if args.cutoff_hz >= fs / 2.0 {
        return Err(anyhow!("{}: the cut-off {} Hz is not below the plates' Nyquist frequency {} Hz", path.display(), args.cutoff_hz, fs / 2.0));
    }
    let filter = if args.cutoff_hz > 0.0 {
        Some(motus_signal::Filter::butterworth(args.order, motus_signal::Band::LowPass(args.cutoff_hz), fs).map_err(|e| anyhow!("force-plate filter: {e}"))?)
    } else {
        None
    };
    let column = |c: usize| -> Result<Vec<f64>> {
        let v = grf.column_values(c);
        match &filter {
            Some(f) if v.iter().all(|x| x.is_finite()) => f.filtfilt(&v).map_err(|e| anyhow!("{}: filtering {}: {e}", path.display(), grf.labels[c])),
            _ => Ok(v),
        }
    };
    let triple = |c: [usize; 3]| -> Result<[Vec<f64>; 3]> { Ok([column(c[0])?, column(c[1])?, column(c[2])?]) };
    // Per plate, per sample: force and moment about the lab origin, and the vertical load.
    let mut force = vec![Vector3::zeros(); grf.nrows()];
    let mut moment = vec![Vector3::zeros(); grf.nrows()];
    for plate in &plates {
        let f = triple(plate.force)?;
        let p = plate.point.map(triple).transpose()?;
        let t = plate.torque.map(triple).transpose()?;
        for r in 0..grf.nrows() {
            let fr = Vector3::new(f[0][r], f[1][r], f[2][r]);
            force[r] += fr;
            if let Some(t) = &t {
                moment[r] += Vector3::new(t[0][r], t[1][r], t[2][r]);
            }
            if let Some(p) = &p {
                if sign * fr[vertical] >= args.contact_threshold_n {
                    moment[r] += Vector3::new(p[0][r], p[1][r], p[2][r]).cross(&fr);
                }
            }
        }
    }
    let (first, last) = (grf.time[0], grf.time[grf.nrows() - 1]);
    let [t0, t1] = args.time_range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
    let inside: Vec<usize> = (0..times.len()).filter(|&k| (first - 1e-9..=last + 1e-9).contains(&times[k]) && times[k] >= t0 - 1e-9 && times[k] <= t1 + 1e-9).collect();
    if inside.len() < 3 {
        return Err(anyhow!("{}: its times do not overlap the markers' times{}", path.display(), if args.time_range.is_some() { " in --time-range" } else { "" }));
    }
    let at: Vec<f64> = inside.iter().map(|&k| times[k]).collect();
    let sample = |series: &[Vector3<f64>], axis: usize| motus_signal::resample_linear(&grf.time, &series.iter().map(|v| v[axis]).collect::<Vec<_>>(), &at);
    let measured: Vec<[Vec<f64>; 3]> = vec![[sample(&force, 0), sample(&force, 1), sample(&force, 2)], [sample(&moment, 0), sample(&moment, 1), sample(&moment, 2)]];
    let computed_all: Vec<[Vec<f64>; 3]> = (0..2)
        .map(|w| [0, 1, 2].map(|axis| inside.iter().map(|&k| if w == 0 { ground[k].0[axis] } else { ground[k].1[axis] }).collect()))
        .collect();
    let contact: Vec<bool> = measured[0][vertical].iter().map(|f| sign * f >= args.contact_threshold_n).collect();
    let stance: Vec<usize> = (0..at.len()).filter(|&i| contact[i]).collect();
    if stance.len() < 3 {
        return Err(anyhow!("{}: fewer than 3 frames load the plates beyond {} N (--contact-threshold)", path.display(), args.contact_threshold_n));
    }
    let axes = ["x", "y", "z"];
    let mut csv = String::from("time_s,measured_vertical_N,computed_vertical_N,contact");
    for (which, unit) in [("force", "N"), ("moment", "N_m")] {
        for axis in axes {
            let _ = write!(csv, ",measured_{which}_{axis}_{unit},computed_{which}_{axis}_{unit}");
        }
    }
    csv.push('\n');
    for i in 0..at.len() {
        let _ = write!(csv, "{:.6},{:.3},{:.3},{}", at[i], sign * measured[0][vertical][i], sign * computed_all[0][vertical][i], u8::from(contact[i]));
        for w in 0..2 {
            for axis in 0..3 {
                let _ = write!(csv, ",{:.3},{:.3}", measured[w][axis][i], computed_all[w][axis][i]);
            }
        }
        csv.push('\n');
    }
    let pick = |v: &[f64]| stance.iter().map(|&i| v[i]).collect::<Vec<_>>();
    summary.push(format!(
        "  ground reaction vs {} ({} frames with the plates loaded beyond {} N compared{}; plates filtered at {}):",
        path.display(),
        stance.len(),
        args.contact_threshold_n,
        args.time_range.map(|[a, b]| format!(", window {a}-{b} s")).unwrap_or_default(),
        if filter.is_some() { format!("{} Hz like the markers", args.cutoff_hz) } else { "no cut-off".to_string() }
    ));
    let mut panels = vec![];
    for (w, (what, unit)) in [("force", "N"), ("moment about the lab origin", "N·m")].iter().enumerate() {
        for axis in 0..3 {
            let name = if w == 0 && axis == vertical { "vertical force".to_string() } else { format!("{what} {}", axes[axis]) };
            let (m, c) = (pick(&measured[w][axis]), pick(&computed_all[w][axis]));
            let (r, p, rms) = statistics(&m, &c);
            let peak = |v: &[f64]| v.iter().fold(0.0f64, |x, y| x.max(y.abs()));
            let label = if w == 0 && axis == vertical { "vertical r".to_string() } else { format!("{what} {} r", axes[axis]) };
            summary.push(format!("    {label} = {r:.3} ({}), RMS error {rms:.1} {unit}, largest {:.0} {unit} measured / {:.0} {unit} computed", p_text(p), peak(&m), peak(&c)));
            panels.push(Panel {
                title: format!("{name}: r = {r:.3}, RMS {rms:.0} {unit}"),
                curves: vec![
                    ("force plates".into(), "#1f77b4", stance.iter().map(|&i| (at[i], measured[w][axis][i])).collect()),
                    ("inverse dynamics".into(), "#d62728", stance.iter().map(|&i| (at[i], computed_all[w][axis][i])).collect()),
                ],
            });
        }
    }
    let flight: Vec<usize> = (0..at.len()).filter(|&i| !contact[i]).collect();
    if !flight.is_empty() {
        let mean = flight.iter().map(|&i| sign * computed_all[0][vertical][i]).sum::<f64>() / flight.len() as f64;
        summary.push(format!(
            "    {} frames with the plates unloaded (flight or off the plates, t = {:.3}-{:.3} s) left out; the model's vertical force there averages {mean:.0} N",
            flight.len(),
            at[flight[0]],
            at[flight[flight.len() - 1]]
        ));
    }
    let plot = svg("Total external reaction: force plates against the model (the COMPAMM paper, figure 9)", "time (s)", &panels, 3);
    Ok(vec![("grf_comparison.csv".into(), ResultFile::Text(csv)), ("grf_comparison.svg".into(), ResultFile::Text(plot))])
}
