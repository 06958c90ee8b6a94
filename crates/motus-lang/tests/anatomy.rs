//! Every row of every body table, checked against the model's own geometry: the coordinate
//! is moved by its sign in the row's movement direction from the model's neutral posture, and
//! the moved segment must go where anatomy says, in the body's anatomical frame (anterior =
//! +x, superior = against gravity, left = superior × anterior):
//!
//! - flexion of the hip, shoulder, elbow, wrist, trunk and neck: the distal segments' centre of
//!   mass moves anteriorly; knee flexion moves it posteriorly;
//! - elevation (raising the arm, the shoulder girdle): it moves superiorly;
//! - abduction: laterally (away from the midline, on the row's side);
//! - protraction: anteriorly; dorsiflexion: superiorly;
//! - internal rotation and pronation: the segment turns about its long axis (pointing
//!   proximally) positively on the right side and negatively on the left; inversion (the
//!   medial border of the foot rising) turns the foot about the anterior axis positively on
//!   the right and negatively on the left.

use motus_core::{forward_kinematics_position, Data, Model};
use motus_lang::vocabulary::{BodyTable, Movement};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::path::Path;

/// Mass-weighted centre of the bodies in the subtree of `body`, and the subtree's mass.
fn subtree_com(m: &Model, d: &Data<f64>, body: usize) -> Vector3<f64> {
    let (mut sum, mut mass) = (Vector3::zeros(), 0.0);
    for b in 0..m.nbodies() {
        let mut a = Some(b);
        while let Some(x) = a {
            if x == body {
                let w = m.bodies[b].mass.max(1e-6);
                sum += w * d.world_from_body[b].transform_point(&m.bodies[b].com);
                mass += w;
                break;
            }
            a = m.bodies[x].parent;
        }
    }
    sum / mass
}

fn rotation(d: &Data<f64>, b: usize) -> Matrix3<f64> {
    d.world_from_body[b].rotation
}

/// Checks one row; returns a description of the failure.
fn check(m: &Model, table: &BodyTable, row: usize) -> Result<(), String> {
    let e = &table.entries[row];
    let v = m.v_index(&e.coordinate).ok_or_else(|| format!("no coordinate {}", e.coordinate))?;
    let qi = m.q_index(&e.coordinate).ok_or("no q entry")?;
    let body = m.dof_body[v];
    let up = -m.gravity.normalize();
    let anterior = Vector3::x();
    let left = up.cross(&anterior);
    let side = e.side.or(table.side).unwrap_or('r');
    let lateral = if side == 'r' { -left } else { left };
    let q0 = m.default_q();
    let c = m.coordinates().find(|c| c.name == e.coordinate).ok_or("no coordinate")?;
    let delta = 20f64.to_radians().min(0.5 * (c.range[1] - c.range[0]));
    let mut q1 = q0.clone();
    q1[qi] += e.sign * delta;
    let (mut d0, mut d1) = (Data::new(m), Data::new(m));
    forward_kinematics_position(m, &mut d0, &q0);
    forward_kinematics_position(m, &mut d1, &q1);
    let (p0, p1) = (subtree_com(m, &d0, body), subtree_com(m, &d1, body));
    let moved = p1 - p0;
    let proximal = (d0.world_from_body[body].translation - p0).normalize();
    let turn = UnitQuaternion::from_matrix(&(rotation(&d1, body) * rotation(&d0, body).transpose())).scaled_axis();
    let handed = if side == 'r' { 1.0 } else { -1.0 };
    let part = e.parts[0];
    let (what, value) = match e.movement {
        Movement::Flexion if part == "knee" => ("posterior displacement", -moved.dot(&anterior)),
        Movement::Flexion => ("anterior displacement", moved.dot(&anterior)),
        Movement::Elevation | Movement::Dorsiflexion => ("superior displacement", moved.dot(&up)),
        Movement::Abduction => ("lateral displacement", moved.dot(&lateral)),
        Movement::Protraction => ("anterior displacement", moved.dot(&anterior)),
        Movement::InternalRotation | Movement::Pronation => ("rotation about the proximal axis (right +, left −)", handed * turn.dot(&proximal)),
        Movement::Inversion => ("rotation about the anterior axis (right +, left −)", handed * turn.dot(&anterior)),
        other => return Err(format!("no check for {other:?}")),
    };
    if value > 1e-4 {
        Ok(())
    } else {
        Err(format!("{} of the {part} ({side}) via {} {:+}: {what} is {value:.4}", e.movement.noun(), e.coordinate, e.sign))
    }
}

fn models() -> Vec<Model> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/models/opensim");
    let mut out: Vec<Model> = ["arm2", "arm5", "shoulder11", "human40"].iter().map(|n| motus_io::load_model(&format!("builtin:{n}")).expect("builtin")).collect();
    for f in ["arm26.osim", "gait2354_simbody.osim", "gait10dof18musc_subject01.osim", "Rajagopal2016.osim"] {
        out.push(motus_io::load_model(root.join(f).to_str().expect("path")).expect("model"));
    }
    out
}

#[test]
fn every_body_table_row_moves_the_segment_the_anatomical_way() {
    let mut failures = vec![];
    let mut checked = 0;
    for m in models() {
        let table = BodyTable::for_model(&m).unwrap_or_else(|| panic!("{}: a body table", m.name));
        assert!(!table.entries.is_empty(), "{}", m.name);
        for row in 0..table.entries.len() {
            checked += 1;
            if let Err(e) = check(&m, &table, row) {
                failures.push(format!("{}: {e}", m.name));
            }
        }
    }
    assert!(failures.is_empty(), "{} of {checked} rows disagree with the geometry:\n{}", failures.len(), failures.join("\n"));
    assert!(checked >= 100, "{checked} rows");
}
