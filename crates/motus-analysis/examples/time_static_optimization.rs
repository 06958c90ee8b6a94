//! Times static optimization per frame: Rajagopal2016 (80 muscles, its 17 torque actuators,
//! tests/data/opensim/rajagopal_Reserve_Actuators.xml) driven by the Gait2354 subject01 walk
//! (its IK coordinates by name, 6 Hz filter, force plates), because the Rajagopal trial's
//! markers belong to a scaled model that is not distributed.
//!
//! Timed per frame, after the first (which sets up the solver): coordinates from the splines,
//! inverse dynamics with the force plates, muscle lengths and tension moment arms, actuator
//! columns and the quadratic program (Clarabel). Loading and filtering are excluded.
//!
//! Run: cargo run --release -p motus-analysis --example time_static_optimization

use motus_analysis::{ActuatorKind, CoordinateTrajectories, ExternalLoadTrajectory, IdealActuator, InverseDynamics, SampledVector, StaticOptimization, StaticOptimizationOptions};
use motus_core::CoordinateKind;
use motus_io::setup::{read_external_loads, read_force_set, ActuatorSpec};
use std::path::Path;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let system = motus_io::osim::read_file(&root.join("tests/models/opensim/Rajagopal2016.osim"))?.system;
    let m = &system.model;
    let mut actuators: Vec<IdealActuator> = system
        .actuators
        .iter()
        .map(|a| IdealActuator { name: a.name.clone(), kind: ActuatorKind::Coordinate(a.coordinate), optimal_force: a.optimal_force, control_range: a.control_range })
        .collect();
    for spec in read_force_set(&root.join("tests/data/opensim/rajagopal_Reserve_Actuators.xml"))?.0 {
        if let ActuatorSpec::Coordinate { name, coordinate, optimal_force, control_range } = spec {
            let v = m.v_index(&coordinate).ok_or("reserve on a missing coordinate")?;
            actuators.push(IdealActuator { name, kind: ActuatorKind::Coordinate(v), optimal_force, control_range });
        }
    }
    let motion = motus_io::table::read_table(&root.join("tests/data/opensim/subject01_walk1_ik.mot"))?;
    let columns: Vec<(String, Vec<f64>)> = motion
        .labels
        .iter()
        .enumerate()
        .filter_map(|(c, l)| {
            let coord = m.coordinates().find(|k| &k.name == l)?;
            let mut v = motion.column_values(c);
            if coord.kind == CoordinateKind::Rotational {
                v.iter_mut().for_each(|x| *x = x.to_radians());
            }
            Some((l.clone(), v))
        })
        .collect();
    let spec = read_external_loads(&root.join("tests/data/opensim/subject01_walk1_grf.xml"))?;
    let grf = motus_io::table::read_table(&spec.datafile)?;
    let vector = |prefix: &str| -> Result<SampledVector, Box<dyn std::error::Error>> {
        let col = |axis: &str| grf.column(&format!("{prefix}{axis}")).map(|c| grf.column_values(c)).ok_or("missing force-plate column");
        Ok(SampledVector::new(&grf.time, [col("x")?, col("y")?, col("z")?])?)
    };
    let mut loads = vec![];
    for f in &spec.forces {
        loads.push(ExternalLoadTrajectory {
            name: f.name.clone(),
            body: m.body_id(&f.applied_to_body).ok_or("missing body")?,
            force_frame: None,
            point_frame: None,
            force: vector(&f.force_identifier)?,
            point: f.point_identifier.as_deref().map(vector).transpose()?,
            torque: f.torque_identifier.as_deref().map(vector).transpose()?,
        });
    }
    let mut traj = CoordinateTrajectories::new(m, &motion.time, &columns, Some(6.0))?;
    traj.respline_speeds()?;
    let grid: Vec<f64> = traj.times().iter().copied().filter(|t| (0.4..=1.6).contains(t)).collect();
    let options = StaticOptimizationOptions { muscle_physiology: true, passive_forces: false, opensim_millard_pennation: false, exponent: 2.0 };
    let mut so = StaticOptimization::new(&system, options);
    let mut id = InverseDynamics::new(m);
    let (mut q, mut v, mut a) = (m.default_q(), vec![0.0; m.nv], vec![0.0; m.nv]);
    let mut times = vec![];
    for (k, &t) in grid.iter().enumerate() {
        let start = Instant::now();
        traj.state(t, &mut q, &mut v, &mut a);
        system.apply_coupler_motion(&mut q, &mut v, &mut a);
        let applied: Vec<_> = loads.iter().map(|l| l.at(t)).collect();
        let tau = id.solve(m, &q, &v, &a, &applied).as_slice().to_vec();
        so.solve(&system, &actuators, &q, &v, &tau)?;
        if k > 0 {
            times.push(start.elapsed().as_secs_f64());
        }
    }
    times.sort_by(f64::total_cmp);
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    println!(
        "static optimization, Rajagopal2016 ({} muscles, {} actuators, {} frames): mean {:.3} ms, median {:.3} ms, max {:.3} ms per frame",
        system.muscles.len(),
        actuators.len(),
        times.len(),
        1e3 * mean,
        1e3 * times[times.len() / 2],
        1e3 * times[times.len() - 1]
    );
    Ok(())
}
