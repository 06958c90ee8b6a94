//! The plots of an experiment, drawn from its state database so that every plotted value is
//! the value in the files.

use crate::database::{Group, StateDatabase};
use motus_io::plot::{svg, Panel};
use motus_muscle::Musculoskeletal;

fn series(db: &StateDatabase, name: &str, scale: f64) -> Option<Vec<(f64, f64)>> {
    db.channel(name).map(|c| db.time.iter().copied().zip(c.values.iter().map(|x| x * scale)).collect())
}

/// Each coordinate's trajectory and its torque, one panel each (`motion.svg`).
pub fn motion_plot(model_name: &str, db: &StateDatabase) -> String {
    let mut panels = vec![];
    for (q, tau) in db.group(Group::Coordinate).zip(db.group(Group::Torque)) {
        panels.push(Panel { title: format!("{} ({})", q.name, q.unit), curves: vec![("coordinate".into(), "#1f77b4", series(db, &q.name, 1.0).unwrap_or_default())] });
        panels.push(Panel { title: format!("{} torque ({})", q.name, tau.unit), curves: vec![("torque".into(), "#d62728", series(db, &tau.name, 1.0).unwrap_or_default())] });
    }
    svg(&format!("Experiment on '{model_name}': coordinates and torques"), "time (s)", &panels, 4)
}

/// Muscle-actuated runs: each muscle's excitation, activation and force as a fraction of its
/// maximum isometric force (`muscle_activity.svg`); `None` without a muscle drive.
pub fn muscle_plot(system: &Musculoskeletal, db: &StateDatabase) -> Option<String> {
    let panels: Vec<Panel> = system
        .muscles
        .iter()
        .filter_map(|muscle| {
            let u = series(db, &format!("{}_excitation", muscle.name), 1.0)?;
            let a = series(db, &format!("{}_activation", muscle.name), 1.0)?;
            let f = series(db, &format!("{}_force_N", muscle.name), 1.0 / muscle.max_isometric_force)?;
            Some(Panel { title: muscle.name.clone(), curves: vec![("excitation".into(), "#7f7f7f", u), ("activation".into(), "#1f77b4", a), ("force / F₀".into(), "#d62728", f)] })
        })
        .collect();
    (!panels.is_empty()).then(|| svg("Muscle excitations, activations and forces (fraction of F₀)", "time (s)", &panels, 3))
}
