//! Muscle quantities along a finished run: lengths and lengthening speeds of the model's
//! muscles, and with static optimization (Rusta et al. 2023 eqs. 42-45) the activations and
//! forces that make the applied torques, and the activation correlation matrix (§3.6.2).

use crate::muscle_drive::{reserves, SO_OPTIONS};
use crate::spec::MuscleSpec;
use anyhow::{anyhow, Result};
use motus_control::Record;
use motus_io::results::ResultFile;
use motus_io::table::Table;

/// The Pearson correlation (r, two-sided p) of every pair of activation histories, as CSV
/// (Rusta et al. 2023 §3.6.2).
pub(crate) fn activation_correlation(names: &[&str], activations: &[Vec<f64>]) -> String {
    let mut csv = String::from("muscle_a,muscle_b,r,p\n");
    for i in 0..names.len() {
        for j in i + 1..names.len() {
            let (r, p) = motus_signal::pearson(&activations[i], &activations[j]).map(|c| (c.r, c.p)).unwrap_or((f64::NAN, f64::NAN));
            csv.push_str(&format!("{},{},{r:.4},{p:.3e}\n", names[i], names[j]));
        }
    }
    csv
}

/// The model's muscles along a run: `muscles.sto` (lengths m, lengthening speeds m/s, and
/// with static optimization activations, forces N and reserve torques N·m), the activation
/// correlation matrix, and summary lines.
pub(crate) fn muscle_stage(system: &motus_muscle::Musculoskeletal, spec: &MuscleSpec, rec: &Record) -> Result<(Vec<(String, ResultFile)>, Vec<String>)> {
    use motus_analysis::StaticOptimization;
    let m = &system.model;
    let names: Vec<&str> = system.muscles.iter().map(|x| x.name.as_str()).collect();
    let mut labels: Vec<String> = names.iter().flat_map(|n| [format!("{n}_length_m"), format!("{n}_speed_m_s")]).collect();
    if spec.static_optimization {
        labels.extend(names.iter().flat_map(|n| [format!("{n}_activation"), format!("{n}_force_N")]));
        labels.extend(m.v_names.iter().map(|n| format!("{n}_reserve_N_m")));
    }
    let mut table = Table::new("Motus experiment muscles", labels);
    table.in_degrees = Some(false);
    let reserves = reserves(m, spec.reserve);
    let mut so = StaticOptimization::new(system, SO_OPTIONS);
    let mut geometry = motus_muscle::MomentArms::new(system);
    let nm = names.len();
    let (mut lengths, mut arms) = (vec![0.0; nm], nalgebra::DMatrix::zeros(nm, m.nv));
    let (mut peak_activation, mut peak_force) = (vec![0.0f64; nm], vec![0.0f64; nm]);
    let (mut reserve_sq, mut residual) = (0.0, 0.0f64);
    let mut activations: Vec<Vec<f64>> = vec![Vec::with_capacity(rec.time.len()); nm];
    for (k, &t) in rec.time.iter().enumerate() {
        let (q, v, tau) = (&rec.q[k], &rec.v[k], &rec.tau[k]);
        geometry.lengths_and_tension_moment_arms(system, q, Some(&mut lengths), &mut arms).map_err(|e| anyhow!("muscle paths at t = {t} s: {e}"))?;
        let mut row: Vec<f64> = (0..nm).flat_map(|i| [lengths[i], -(0..m.nv).map(|c| arms[(i, c)] * v[c]).sum::<f64>()]).collect();
        if spec.static_optimization {
            let frame = so.solve(system, &reserves, q, v, tau).map_err(|e| anyhow!("static optimization at t = {t} s: {e}"))?;
            for i in 0..nm {
                row.extend([frame.controls[i], frame.forces[i]]);
                activations[i].push(frame.controls[i]);
                peak_activation[i] = peak_activation[i].max(frame.controls[i]);
                peak_force[i] = peak_force[i].max(frame.forces[i]);
            }
            let reserve = &frame.forces[nm..];
            row.extend(reserve);
            reserve_sq += reserve.iter().map(|x| x * x).sum::<f64>() / m.nv as f64;
            for c in 0..m.nv {
                let produced: f64 = (0..nm).map(|i| arms[(i, c)] * frame.forces[i]).sum::<f64>() + reserve[c];
                residual = residual.max((produced - tau[c]).abs());
            }
        }
        table.push_row(t, &row);
    }
    let mut files = vec![("muscles.sto".to_string(), ResultFile::Table(table))];
    let mut lines = vec![format!("  muscles: {nm} ({}) in muscles.sto", names.join(", "))];
    if spec.static_optimization {
        files.push(("activation_correlation.csv".into(), ResultFile::Text(activation_correlation(&names, &activations))));
        lines.push("  activation correlation matrix (r, p) in activation_correlation.csv".into());
        for i in 0..nm {
            lines.push(format!("  {}: peak activation {:.3}, peak force {:.1} N", names[i], peak_activation[i], peak_force[i]));
        }
        lines.push(format!(
            "  static optimization: joint torques reproduced to {residual:.2e} N·m; reserve torques RMS {:.3} N·m",
            (reserve_sq / rec.time.len().max(1) as f64).sqrt()
        ));
    }
    Ok((files, lines))
}

