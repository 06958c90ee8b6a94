//! The muscle stage of Rusta et al. 2023 in experiments (`[six_muscle_arm]`): the six-muscle
//! arm's parameter file, and the forces, activations and activation correlations at every
//! recorded instant (`motus_analysis::six_muscle_arm`, eqs. 42-45).

use crate::muscle_stage::activation_correlation;
use anyhow::{anyhow, bail, Context, Result};
use motus_control::Record;
use motus_io::results::ResultFile;
use motus_io::table::Table;
use serde::Deserialize;
use std::path::Path;

/// The parameter file of the six-muscle arm of Rusta et al. 2023.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SixMuscleArmFile {
    /// L₁ (m).
    upper_arm_length: f64,
    /// σ_max (N/m²).
    sigma_max: f64,
    #[serde(rename = "AD")]
    ad: SixMuscleFile,
    #[serde(rename = "PD")]
    pd: SixMuscleFile,
    #[serde(rename = "PM")]
    pm: SixMuscleFile,
    #[serde(rename = "LBB")]
    lbb: SixMuscleFile,
    #[serde(rename = "LOTB")]
    lotb: SixMuscleFile,
    #[serde(rename = "LATB")]
    latb: SixMuscleFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SixMuscleFile {
    /// The two distances of eq. 1 (m).
    attachments: [f64; 2],
    /// PCSA (m²).
    pcsa: f64,
    /// Hill rest length l₀ (m).
    rest_length: f64,
    /// Intrinsic viscosity c₀ (N·s/m).
    viscosity: f64,
}

/// Reads and checks a six-muscle arm file.
pub(crate) fn six_muscle_arm(path: &Path) -> Result<motus_analysis::SixMuscleArm> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let f: SixMuscleArmFile = toml::from_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let list = [&f.ad, &f.pd, &f.pm, &f.lbb, &f.lotb, &f.latb];
    for (name, x) in motus_muscle::paper_models::SixMuscleGeometry::MUSCLES.iter().zip(list) {
        if !(x.attachments.iter().all(|d| *d > 0.0) && x.pcsa > 0.0 && x.rest_length > 0.0 && x.viscosity >= 0.0) {
            bail!("{}: [{name}]: attachments, pcsa and rest_length must be positive and viscosity non-negative", path.display());
        }
    }
    if !(f.upper_arm_length > 0.0 && f.sigma_max > 0.0) {
        bail!("{}: upper_arm_length and sigma_max must be positive", path.display());
    }
    Ok(motus_analysis::SixMuscleArm {
        geometry: motus_muscle::paper_models::SixMuscleGeometry { attachments: list.map(|x| x.attachments), upper_arm_length: f.upper_arm_length },
        muscles: list.map(|x| motus_muscle::paper_models::ViscoHill { max_force: f.sigma_max * x.pcsa, rest_length: x.rest_length, viscosity: x.viscosity }),
    })
}

/// The muscle stage at every recorded instant: `muscles.sto` (lengths, contraction speeds,
/// forces, activations), the activation correlation matrix (r, p) of Rusta et al. 2023
/// §3.6.2 in `activation_correlation.csv`, and summary lines.
pub(crate) fn six_muscle_stage(arm: &motus_analysis::SixMuscleArm, rec: &Record) -> Result<(Vec<(String, ResultFile)>, Vec<String>)> {
    let names = motus_muscle::paper_models::SixMuscleGeometry::MUSCLES;
    let labels = names.iter().flat_map(|n| [format!("{n}_length_m"), format!("{n}_speed_m_s"), format!("{n}_force_N"), format!("{n}_activation")]).collect();
    let mut table = Table::new("Motus six-muscle arm stage (Rusta et al. 2023)", labels);
    table.in_degrees = Some(false);
    let mut work = motus_analysis::SixMuscleWorkspace::default();
    let (mut residual, mut peak_force, mut peak_activation) = (0.0f64, [0.0f64; 6], [0.0f64; 6]);
    let mut activations: Vec<Vec<f64>> = (0..6).map(|_| Vec::with_capacity(rec.time.len())).collect();
    for (k, &t) in rec.time.iter().enumerate() {
        let (q, v, tau) = ([rec.q[k][0], rec.q[k][1]], [rec.v[k][0], rec.v[k][1]], [rec.tau[k][0], rec.tau[k][1]]);
        let frame = arm.solve(&mut work, q, v, tau).map_err(|e| anyhow!("muscle stage at t = {t} s: {e}"))?;
        let lengths = arm.geometry.lengths(q);
        let row: Vec<f64> = (0..6).flat_map(|i| [lengths[i], frame.speeds[i], frame.forces[i], frame.activations[i]]).collect();
        table.push_row(t, &row);
        residual = residual.max(frame.residual);
        for i in 0..6 {
            peak_force[i] = peak_force[i].max(frame.forces[i]);
            peak_activation[i] = peak_activation[i].max(frame.activations[i]);
            activations[i].push(frame.activations[i]);
        }
    }
    let files = vec![("muscles.sto".to_string(), ResultFile::Table(table)), ("activation_correlation.csv".to_string(), ResultFile::Text(activation_correlation(&names, &activations)))];
    let mut lines = vec![format!("  six-muscle arm (Rusta et al. 2023): {} in muscles.sto; activation correlation matrix (r, p) in activation_correlation.csv", names.join(", "))];
    for i in 0..6 {
        lines.push(format!("  {}: peak force {:.1} N of {:.1} N (σ_max·PCSA), peak activation {:.3}", names[i], peak_force[i], arm.muscles[i].max_force, peak_activation[i]));
    }
    lines.push(format!("  muscle stage: joint torques reproduced to {residual:.2e} N·m (T = −W F)"));
    Ok((files, lines))
}
