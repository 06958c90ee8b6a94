//! The multibody part of the COMPAMM method: the script's mechanism in natural
//! coordinates is built, driven by its measured angles (kinematic simulation by
//! Newton-Raphson), and its joint torques, joint reactions, energies, momentum and total
//! external (ground) reaction are computed; the ground reaction is compared with force
//! plates when given, or the plates are applied to the feet.

use super::frame_runs;
use super::options::CompammOptions;
use crate::natural::analysis::{analyse, channel_name, Analysis as NcAnalysis, AnalysisOptions};
use crate::natural::gaps::GapFrame;
use crate::natural::{Channel, ExternalLoad, Mechanism, MechanismSpec};
use anyhow::{anyhow, bail, Result};
use motus_core::{Cancel, Progress};
use motus_io::plot::{svg, Panel};
use motus_io::results::ResultFile;
use motus_io::table::{read_table, Table};
use nalgebra::Vector3;
use std::path::Path;

/// A p-value for people: `p < 1e-300` below what a double holds.
pub fn p_text(p: f64) -> String {
    if p < 1e-300 {
        "p < 1e-300".into()
    } else {
        format!("p = {p:.1e}")
    }
}

/// Builds the mechanism and runs the analysis; returns the result files and appends to
/// `summary`. `markers` are the trial's marker names, which the simulated points keep.
pub fn run(args: &CompammOptions, spec: &MechanismSpec, times: &[f64], markers: &[String], summary: &mut Vec<String>, progress: &mut dyn Progress, cancel: &Cancel) -> Result<Vec<(String, ResultFile)>> {
    let script = args.script.display();
    let mech = Mechanism::build(spec).map_err(|e| anyhow!("{script}: {e}"))?;
    let steps = args.step.map(|h| ((times[times.len() - 1] - times[0]) / h + 1e-9).floor() as usize + 1).unwrap_or(times.len());
    progress.stage("kinematics and inverse dynamics", steps as u64, "instants");
    let start = std::time::Instant::now();
    let external = args.external_loads.as_ref().map(|p| motus_io::setup::read_external_loads(p)).transpose()?;
    let grf = args.grf.clone().or_else(|| external.as_ref().map(|e| e.datafile.clone()));
    let applied = match (&external, args.external_loads.as_deref()) {
        (Some(loads), Some(path)) => external_plates(path, loads, &args.apply_grf, &mech)?,
        _ => args.apply_grf.iter().map(|spec| applied_plate(spec, &mech)).collect::<Result<_>>()?,
    };
    let plates = match &grf {
        Some(path) if !applied.is_empty() => plates(path, &applied, args)?,
        _ => vec![],
    };
    let loads = |t: f64| -> Vec<ExternalLoad> { plates.iter().map(|p| p.at(t)).collect() };
    let options = AnalysisOptions { step: args.step, gravity: args.gravity, loads: (!plates.is_empty()).then_some(&loads as &dyn Fn(f64) -> Vec<ExternalLoad>) };
    let result = analyse(&mech, spec, times, &options, |k| {
        progress.advance(k as u64 + 1);
        !cancel.is_cancelled()
    })
    .map_err(|e| anyhow!("{script}: {e}"));
    progress.finish();
    let a = result?;
    let elapsed = start.elapsed().as_secs_f64();
    let angle_channels: Vec<usize> = (0..mech.channels.len()).filter(|&k| matches!(mech.channels[k], Channel::Angle { .. } | Channel::BaseRotation(_))).collect();
    let mut angles = Table::new("driven angles", angle_channels.iter().map(|&k| channel_name(&mech, k)).collect());
    angles.in_degrees = Some(true);
    let efforts_labels: Vec<String> = mech.channels.iter().filter_map(|c| if let Channel::Angle { name, .. } = c { Some(format!("{name}_moment")) } else { None }).collect();
    let mut efforts = Table::new("joint torques (N·m)", efforts_labels);
    let mut ground = Table::new("total external reaction on the body: force (N), moment about the lab origin (N·m)", ["ground_force_vx", "ground_force_vy", "ground_force_vz", "ground_torque_x", "ground_torque_y", "ground_torque_z"].map(String::from).to_vec());
    let mut reactions = Table::new(
        "joint reactions on the child at the joint point, lab frame: force (N), moment (N·m)",
        mech.joints.iter().flat_map(|j| ["fx", "fy", "fz", "mx", "my", "mz"].map(|c| format!("{}_on_{}_{c}", j.name, mech.elements[j.child].name))).collect(),
    );
    let mut energy = Table::new(
        "energy (J)",
        mech.elements.iter().flat_map(|e| [format!("{}_kinetic", e.name), format!("{}_potential", e.name)]).chain(["total_kinetic", "total_potential", "total"].map(String::from)).collect(),
    );
    let mut momentum = Table::new(
        "momentum: linear (kg·m/s), angular about the centre of mass (kg·m²/s), centre of mass (m)",
        ["linear_x", "linear_y", "linear_z", "angular_x", "angular_y", "angular_z", "com_x", "com_y", "com_z"].map(String::from).to_vec(),
    );
    let trial_name = |n: &String| markers.iter().find(|m| crate::script::identifier(m) == *n).unwrap_or(n).clone();
    let point_labels: Vec<String> = mech.point_names.iter().map(trial_name).flat_map(|n| ["x", "y", "z"].map(|c| format!("{n}.{c}"))).collect();
    let mut points = Table::new("kinematic simulation", point_labels);
    points.metadata = vec![("Units".into(), "m".into())];
    let total_mass: f64 = mech.elements.iter().filter_map(|e| e.inertia.as_ref().map(|i| i.mass)).sum();
    for (k, &t) in a.times.iter().enumerate() {
        angles.push_row(t, &angle_channels.iter().map(|&c| a.channels[k][c].to_degrees()).collect::<Vec<_>>());
        efforts.push_row(t, &a.efforts[k]);
        let (f, m) = a.ground[k];
        ground.push_row(t, &[f.x, f.y, f.z, m.x, m.y, m.z]);
        reactions.push_row(t, &a.joints[k].iter().flat_map(|l| [l.force.x, l.force.y, l.force.z, l.moment.x, l.moment.y, l.moment.z]).collect::<Vec<_>>());
        let s = &a.elements[k];
        let (kin, pot): (f64, f64) = (s.iter().map(|e| e.kinetic).sum(), s.iter().map(|e| e.potential).sum());
        energy.push_row(t, &s.iter().flat_map(|e| [e.kinetic, e.potential]).chain([kin, pot, kin + pot]).collect::<Vec<_>>());
        let l: Vector3<f64> = s.iter().map(|e| e.momentum).sum();
        let h: Vector3<f64> = s.iter().map(|e| e.angular_momentum).sum();
        let com: Vector3<f64> = s.iter().map(|e| e.first).sum::<Vector3<f64>>() / total_mass.max(1e-300);
        let hg = h - com.cross(&l);
        momentum.push_row(t, &[l.x, l.y, l.z, hg.x, hg.y, hg.z, com.x, com.y, com.z]);
        points.push_row(t, &a.q[k][..3 * mech.point_names.len()]);
    }
    let efforts_plot = {
        let panels: Vec<Panel> = efforts
            .labels
            .iter()
            .enumerate()
            .map(|(c, label)| Panel { title: format!("{label} (N·m)"), curves: vec![("torque".into(), "#1f77b4", efforts.time.iter().copied().zip(efforts.column_values(c)).collect())] })
            .collect();
        svg("Motor efforts at the driven angles (N·m)", "time (s)", &panels, 4)
    };
    let energy_plot = {
        let series = |label: &str| energy.column(label).map(|c| energy.time.iter().copied().zip(energy.column_values(c)).collect::<Vec<_>>()).unwrap_or_default();
        let mut panels = vec![Panel {
            title: "whole body (J)".into(),
            curves: vec![("kinetic".into(), "#1f77b4", series("total_kinetic")), ("potential".into(), "#2ca02c", series("total_potential")), ("total".into(), "#d62728", series("total"))],
        }];
        for e in mech.elements.iter().filter(|e| e.inertia.is_some()) {
            panels.push(Panel { title: format!("{}: kinetic energy (J)", e.name), curves: vec![("kinetic".into(), "#1f77b4", series(&format!("{}_kinetic", e.name)))] });
        }
        svg("Energy distribution (the COMPAMM paper, figure 16)", "time (s)", &panels, 4)
    };
    let mut outputs: Vec<(String, ResultFile)> = [("nc_angles.sto", angles), ("motor_efforts.sto", efforts), ("ground_reaction.sto", ground), ("joint_reactions.sto", reactions), ("energy.sto", energy), ("momentum.sto", momentum), ("nc_points.trc", points)]
        .into_iter()
        .map(|(n, t)| (n.to_string(), ResultFile::Table(t)))
        .collect();
    outputs.push(("motor_efforts.svg".into(), ResultFile::Text(efforts_plot)));
    outputs.push(("energy.svg".into(), ResultFile::Text(energy_plot)));
    let dofs = mech.channels.len();
    summary.push(format!(
        "  multibody: {} elements, {} joints, {} driven degrees of freedom, {} coordinates, {} constraint equations, {:.1} kg; {} instants in {:.3} s ({:.0} instants/s, {:.1} Newton-Raphson iterations per instant)",
        mech.elements.len(),
        mech.joints.len(),
        dofs,
        mech.ncoords(),
        mech.nconstraints(),
        total_mass,
        a.times.len(),
        elapsed,
        a.times.len() as f64 / elapsed.max(1e-9),
        a.iterations as f64 / a.times.len().max(1) as f64
    ));
    summary.extend(gap_summary(&mech, &a.gaps, times));
    if args.step.is_none() {
        summary.push(format!("  restitution: measured points against the kinematic simulation, RMS {:.1} mm", 1e3 * restitution_rms(&mech, spec, &a)));
    }
    if !plates.is_empty() {
        let weight = total_mass * args.gravity.norm();
        let n = a.ground.len().max(1) as f64;
        let force = (a.ground.iter().map(|g| g.0.norm_squared()).sum::<f64>() / n).sqrt();
        let origin = mech.elements[mech.base].points[0];
        let moment = (a.ground.iter().zip(&a.q).map(|((f, m), q)| (m - mech.point(q, origin).cross(f)).norm_squared()).sum::<f64>() / n).sqrt();
        summary.push(format!(
            "  force plates applied to {}: residual force on the base RMS {force:.1} N ({:.1} % of the weight), residual moment about the base origin RMS {moment:.1} N·m",
            plates.iter().map(|p| mech.elements[p.element].name.as_str()).collect::<Vec<_>>().join(", "),
            100.0 * force / weight
        ));
        summary.extend(foot_check(&mech, &a, &plates));
        let total: Vec<(Vector3<f64>, Vector3<f64>)> = a
            .times
            .iter()
            .zip(&a.ground)
            .map(|(&t, &(f, m))| {
                plates.iter().map(|p| p.at(t)).fold((f, m), |(f, m), l| (f + l.force, m + l.moment + l.point.cross(&l.force)))
            })
            .collect();
        if let Some(grf) = &grf {
            outputs.extend(super::ground::compare(grf, &a.times, &total, args, summary)?);
        }
    } else if let Some(grf) = &grf {
        outputs.extend(super::ground::compare(grf, &a.times, &a.ground, args, summary)?);
    }
    Ok(outputs)
}

/// A force plate's filtered samples, applied to one element while it is loaded.
struct Plate {
    /// The plate's force identifier (`ground_force_v`).
    id: String,
    element: usize,
    times: Vec<f64>,
    /// Force, point and free moment columns (x, y, z each).
    columns: [[Vec<f64>; 3]; 3],
    /// The lab's up direction and the vertical load below which the plate is unloaded (N).
    up: Vector3<f64>,
    threshold: f64,
}

impl Plate {
    fn at(&self, t: f64) -> ExternalLoad {
        let n = self.times.len();
        let k = self.times.partition_point(|&x| x < t).clamp(1, n - 1);
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        let w = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        let v = |c: &[Vec<f64>; 3]| Vector3::new((1.0 - w) * c[0][k - 1] + w * c[0][k], (1.0 - w) * c[1][k - 1] + w * c[1][k], (1.0 - w) * c[2][k - 1] + w * c[2][k]);
        let force = v(&self.columns[0]);
        if force.dot(&self.up) < self.threshold {
            return ExternalLoad { element: self.element, force: Vector3::zeros(), point: Vector3::zeros(), moment: Vector3::zeros() };
        }
        ExternalLoad { element: self.element, force, point: v(&self.columns[1]), moment: v(&self.columns[2]) }
    }
}

/// Checks that each applied plate's centre of pressure lies under the element it is applied
/// to: the median, over the loaded frames, of the horizontal distance from the centre of
/// pressure to the element's nearest point. Warns when another plate's element is nearer
/// (feet swapped) or when the distance exceeds 0.15 m; returns the summary lines.
fn foot_check(mech: &Mechanism, a: &NcAnalysis, plates: &[Plate]) -> Vec<String> {
    let mut lines = vec![];
    let median = |mut v: Vec<f64>| -> f64 {
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            f64::NAN
        } else {
            v[v.len() / 2]
        }
    };
    for plate in plates {
        let distance_to = |element: usize| -> f64 {
            let d: Vec<f64> = a
                .times
                .iter()
                .zip(&a.q)
                .filter_map(|(&t, q)| {
                    let load = plate.at(t);
                    (load.force != Vector3::zeros()).then(|| {
                        mech.elements[element]
                            .points
                            .iter()
                            .map(|&p| {
                                let gap = mech.point(q, p) - load.point;
                                (gap - plate.up * gap.dot(&plate.up)).norm()
                            })
                            .fold(f64::INFINITY, f64::min)
                    })
                })
                .collect();
            median(d)
        };
        let own = distance_to(plate.element);
        let name = &mech.elements[plate.element].name;
        let nearer = plates.iter().map(|p| p.element).filter(|&e| e != plate.element).map(|e| (e, distance_to(e))).filter(|&(_, d)| d < own).min_by(|x, y| x.1.total_cmp(&y.1));
        match nearer {
            Some((e, d)) => lines.push(format!(
                "  warning: plate {}'s centre of pressure lies under {} (median {d:.3} m from its points), not under {name} ({own:.3} m) it is applied to: are the feet swapped?",
                plate.id, mech.elements[e].name
            )),
            None if own > 0.15 => lines.push(format!("  warning: plate {}'s centre of pressure lies a median {own:.3} m from the points of {name}, which it is applied to", plate.id)),
            None => lines.push(format!("  plate {} under {name}: centre of pressure a median {own:.3} m from its points", plate.id)),
        }
    }
    lines
}

/// A plate to apply: its name, the element, and the column prefixes of its force, centre of
/// pressure and free moment (with whether the moment's columns must exist).
struct Applied {
    id: String,
    element: usize,
    prefixes: [String; 2],
    torque: Option<(String, bool)>,
}

fn element_named(mech: &Mechanism, name: &str) -> Option<usize> {
    mech.elements.iter().position(|e| e.name == name)
}

/// `FORCE_ID=ELEMENT` (`--apply-grf`): the point is FORCE_ID with `force_v` → `force_p`, the
/// free moment with `force_v` → `torque_` (OpenSim's plate columns).
fn applied_plate(spec: &str, mech: &Mechanism) -> Result<Applied> {
    let (id, element) = spec.trim().split_once('=').map(|(a, b)| (a.trim(), b.trim())).ok_or_else(|| anyhow!("--apply-grf '{spec}': expected FORCE_ID=ELEMENT, e.g. ground_force_v=RFoot"))?;
    let element = element_named(mech, element).ok_or_else(|| anyhow!("--apply-grf '{spec}': the model has no element '{element}'"))?;
    Ok(Applied { id: id.to_string(), element, prefixes: [id.to_string(), id.replace("force_v", "force_p")], torque: Some((id.replace("force_v", "torque_"), false)) })
}

/// The forces of an OpenSim `ExternalLoads` file, each on the element its `applied_to_body`
/// maps to: `BODY=ELEMENT` in `map`, or the element of the body's own name.
fn external_plates(path: &Path, loads: &motus_io::setup::ExternalLoadsSpec, map: &[String], mech: &Mechanism) -> Result<Vec<Applied>> {
    let pairs: Vec<(&str, &str)> = map
        .iter()
        .map(|m| m.trim().split_once('=').map(|(a, b)| (a.trim(), b.trim())).ok_or_else(|| anyhow!("--apply-grf '{m}': with --external-loads, expected BODY=ELEMENT, e.g. calcn_r=RFoot")))
        .collect::<Result<_>>()?;
    if let Some((body, _)) = pairs.iter().find(|(b, _)| !loads.forces.iter().any(|f| f.applied_to_body == *b)) {
        let bodies: Vec<&str> = loads.forces.iter().map(|f| f.applied_to_body.as_str()).collect();
        bail!("--apply-grf '{body}=…': no force of {} is applied to body '{body}' (its bodies: {})", path.display(), bodies.join(", "));
    }
    let elements = || mech.elements.iter().map(|e| e.name.as_str()).collect::<Vec<_>>().join(", ");
    loads
        .forces
        .iter()
        .map(|f| {
            let body = f.applied_to_body.as_str();
            let target = pairs.iter().find(|(b, _)| *b == body).map_or(body, |(_, e)| *e);
            let element = element_named(mech, target).ok_or_else(|| {
                anyhow!("{}: ExternalForce '{}' is applied to body '{body}', which is not an element of the script; map it with --apply-grf {body}=ELEMENT (elements: {})", path.display(), f.name, elements())
            })?;
            for (what, frame) in [("force", &f.force_expressed_in_body), ("point", &f.point_expressed_in_body)] {
                if frame != "ground" {
                    bail!("{}: ExternalForce '{}' gives its {what} in body '{frame}'; the plates must be expressed in ground", path.display(), f.name);
                }
            }
            let point = f.point_identifier.clone().ok_or_else(|| anyhow!("{}: ExternalForce '{}' has no <point_identifier>; a plate needs its centre of pressure", path.display(), f.name))?;
            Ok(Applied { id: f.name.clone(), element, prefixes: [f.force_identifier.clone(), point], torque: f.torque_identifier.clone().map(|t| (t, true)) })
        })
        .collect()
}

/// Reads the plates `applied` from `path`, filtered with the points' Butterworth; each acts
/// only while it carries at least the contact threshold vertically, so an unloaded plate's
/// drift and its (0, 0, 0) centre of pressure never reach a foot in the air.
fn plates(path: &Path, applied: &[Applied], args: &CompammOptions) -> Result<Vec<Plate>> {
    let grf = read_table(path)?;
    if grf.nrows() < 4 {
        return Err(anyhow!("{}: too few rows for force plates", path.display()));
    }
    let fs = (grf.nrows() - 1) as f64 / (grf.time[grf.nrows() - 1] - grf.time[0]);
    let filter = if args.cutoff_hz > 0.0 { Some(motus_signal::Filter::butterworth(args.order, motus_signal::Band::LowPass(args.cutoff_hz), fs).map_err(|e| anyhow!("force-plate filter: {e}"))?) } else { None };
    applied
        .iter()
        .map(|plate| {
            let mut columns: [[Vec<f64>; 3]; 3] = Default::default();
            let wanted = plate.prefixes.iter().map(|p| Some((p.as_str(), true))).chain([plate.torque.as_ref().map(|(p, required)| (p.as_str(), *required))]);
            for (slot, prefix) in columns.iter_mut().zip(wanted) {
                for (axis, col) in ["x", "y", "z"].iter().zip(slot.iter_mut()) {
                    let label = prefix.map(|(p, _)| format!("{p}{axis}")).unwrap_or_default();
                    let values = match (prefix, grf.column(&label)) {
                        (Some(_), Some(c)) => grf.column_values(c),
                        (Some((_, true)), None) => return Err(anyhow!("{}: no column '{label}' for the plate '{}'", path.display(), plate.id)),
                        _ => vec![0.0; grf.nrows()],
                    };
                    *col = match &filter {
                        Some(f) if values.iter().all(|x| x.is_finite()) => f.filtfilt(&values).map_err(|e| anyhow!("{}: filtering {label}: {e}", path.display()))?,
                        _ => values,
                    };
                }
            }
            let up = -args.gravity.normalize();
            Ok(Plate { id: plate.id.clone(), element: plate.element, times: grf.time.clone(), columns, up, threshold: args.contact_threshold_n })
        })
        .collect()
}

/// How the frames with missing entities were solved, one line per set of channels.
fn gap_summary(mech: &Mechanism, gaps: &[GapFrame], times: &[f64]) -> Vec<String> {
    if gaps.is_empty() {
        return vec![];
    }
    let names = |c: &[usize]| c.iter().map(|&k| channel_name(mech, k)).collect::<Vec<_>>().join(", ");
    let frames: Vec<usize> = gaps.iter().map(|g| g.frame).collect();
    let mut out = vec![format!(
        "  frames with missing points: {} (frames {}, t {:.3}–{:.3} s), each solved with the points it has",
        gaps.len(),
        frame_runs(&frames),
        times[frames[0]],
        times[frames[frames.len() - 1]]
    )];
    let mut groups: Vec<(&[usize], &[usize], Vec<&GapFrame>)> = vec![];
    for g in gaps {
        match groups.iter_mut().find(|(s, i, _)| *s == g.solved.as_slice() && *i == g.interpolated.as_slice()) {
            Some((_, _, members)) => members.push(g),
            None => groups.push((&g.solved, &g.interpolated, vec![g])),
        }
    }
    for (solved, interpolated, members) in groups {
        let at = frame_runs(&members.iter().map(|g| g.frame).collect::<Vec<_>>());
        if !solved.is_empty() {
            let (rms, largest) = (members.iter().map(|g| g.rms * g.rms).sum::<f64>() / members.len() as f64, members.iter().map(|g| g.rms).fold(0.0, f64::max));
            out.push(format!("    frames {at}: {} solved by least squares over the points present (fit RMS {:.1} mm, largest {:.1} mm)", names(solved), 1e3 * rms.sqrt(), 1e3 * largest));
        }
        if !interpolated.is_empty() {
            out.push(format!("    frames {at}: {} interpolated by the splines through the other frames (the points present do not determine them)", names(interpolated)));
        }
    }
    out
}

fn restitution_rms(mech: &Mechanism, spec: &MechanismSpec, a: &NcAnalysis) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for k in 0..a.q.len() {
        for p in 0..spec.points.len() {
            let m = spec.points[p].1[k];
            if m.iter().all(|x| x.is_finite()) && mech.elements.iter().any(|e| e.points.contains(&p)) {
                sum += (mech.point(&a.q[k], p) - m).norm_squared();
                n += 1;
            }
        }
    }
    (sum / n.max(1) as f64).sqrt()
}
