//! What the 3D view draws: each body as segments from its origin to its children's joints
//! (or to twice its centre of mass for a leaf), markers, muscle paths; and, per frame, the
//! body poses, marker positions and muscle path points in the lab frame. The page does no
//! kinematics of its own.

use motus_core::{forward_kinematics_position, Data};
use motus_muscle::Musculoskeletal;
use serde::Serialize;

/// A body as the page draws it.
#[derive(Debug, Clone, Serialize)]
pub struct BodyShape {
    /// Body name.
    pub name: String,
    /// Segment ends in the body frame (m): the children's joint origins.
    pub segments: Vec<[f64; 3]>,
    /// Mass (kg); massless links are drawn thin.
    pub mass: f64,
}

/// The static part of a scene.
#[derive(Debug, Clone, Serialize)]
pub struct SceneShape {
    /// Bodies, in model order.
    pub bodies: Vec<BodyShape>,
    /// Marker names.
    pub markers: Vec<String>,
    /// Muscle names.
    pub muscles: Vec<String>,
    /// The lab's up direction (against gravity).
    pub up: [f64; 3],
    /// Display meshes (OpenSim `.vtp` geometry) found for the bodies.
    pub meshes: Vec<MeshShape>,
    /// Mesh files the model names that were not found or not read.
    pub missing_meshes: Vec<String>,
}

/// A mesh on a body (or on ground), drawn in place of the body's segments.
#[derive(Debug, Clone, Serialize)]
pub struct MeshShape {
    /// The body index, `None` for ground.
    pub body: Option<usize>,
    /// Scale factors along the body axes.
    pub scale: [f64; 3],
    /// Vertex coordinates, x y z per vertex (m).
    pub points: Vec<f32>,
    /// Triangles, three vertex indices each.
    pub triangles: Vec<u32>,
}

/// Most vertices sent for one model, so that a page loads in reasonable time.
pub const MAX_MESH_POINTS: usize = 400_000;

/// The meshes an `.osim` model attaches to its bodies, found in `folders` (the first that
/// holds the file wins); the files not found or not read are listed.
pub fn meshes(system: &Musculoskeletal, model_file: &std::path::Path, folders: &[std::path::PathBuf]) -> (Vec<MeshShape>, Vec<String>) {
    let (mut found, mut missing, mut total) = (vec![], vec![], 0usize);
    let Ok(refs) = motus_io::geometry::attached_meshes(model_file) else { return (found, missing) };
    for r in refs {
        let body = match &r.body {
            Some(name) => match system.model.body_id(name) {
                Some(b) => Some(b),
                None => continue,
            },
            None => None,
        };
        let Some(path) = folders.iter().map(|f| f.join(&r.file)).find(|p| p.is_file()) else {
            missing.push(r.file);
            continue;
        };
        match motus_io::geometry::read_vtp(&path) {
            Ok(mesh) if total + mesh.points.len() <= MAX_MESH_POINTS => {
                total += mesh.points.len();
                found.push(MeshShape { body, scale: r.scale, points: mesh.points.iter().flatten().copied().collect(), triangles: mesh.triangles.iter().flatten().copied().collect() });
            }
            _ => missing.push(r.file),
        }
    }
    (found, missing)
}

/// One frame of a scene in the lab frame.
#[derive(Debug, Clone, Serialize, Default)]
pub struct ScenePose {
    /// Per body: position (m) and orientation quaternion `[x, y, z, w]`.
    pub bodies: Vec<[f64; 7]>,
    /// Marker positions (m).
    pub markers: Vec<[f64; 3]>,
    /// Muscle paths (m), one polyline each (empty where the path cannot be computed).
    pub muscles: Vec<Vec<[f64; 3]>>,
    /// Centre of mass (m).
    pub com: [f64; 3],
}

/// The shapes of `system`'s bodies.
pub fn shape(system: &Musculoskeletal) -> SceneShape {
    let m = &system.model;
    let bodies = (0..m.nbodies())
        .map(|b| {
            let mut segments: Vec<[f64; 3]> = m.children[b].iter().map(|&c| m.joints[c].placement.translation.into()).collect();
            if segments.is_empty() && m.bodies[b].com.norm() > 1e-9 {
                segments.push((2.0 * m.bodies[b].com).into());
            }
            BodyShape { name: m.bodies[b].name.clone(), segments, mass: m.bodies[b].mass }
        })
        .collect();
    let up = if m.gravity.norm() > 0.0 { -m.gravity.normalize() } else { nalgebra::Vector3::z() };
    SceneShape { bodies, markers: m.markers.iter().map(|k| k.name.clone()).collect(), muscles: system.muscles.iter().map(|k| k.name.clone()).collect(), up: up.into(), meshes: vec![], missing_meshes: vec![] }
}

/// Reusable buffers for posing a scene.
pub struct Poser {
    data: Data<f64>,
    entries: Vec<motus_muscle::length::Entry<f64>>,
}

impl Poser {
    /// Buffers for `system`.
    pub fn new(system: &Musculoskeletal) -> Self {
        Self { data: Data::new(&system.model), entries: vec![] }
    }

    /// The scene at configuration `q`.
    pub fn pose(&mut self, system: &Musculoskeletal, q: &[f64]) -> ScenePose {
        let m = &system.model;
        forward_kinematics_position(m, &mut self.data, q);
        let d = &self.data;
        let bodies = d
            .world_from_body
            .iter()
            .take(m.nbodies())
            .map(|p| {
                let r = nalgebra::UnitQuaternion::from_matrix(&p.rotation);
                [p.translation.x, p.translation.y, p.translation.z, r.i, r.j, r.k, r.w]
            })
            .collect();
        let markers = m.markers.iter().map(|k| k.body.map_or(k.offset, |b| d.world_from_body[b].transform_point(&k.offset)).into()).collect();
        let muscles = system
            .muscles
            .iter()
            .map(|mu| match motus_muscle::length::path_length(system, &mu.name, &mu.path, &d.world_from_body, q, &mut self.entries) {
                Ok(_) => self.entries.iter().map(|e| e.world().into()).collect(),
                Err(_) => vec![],
            })
            .collect();
        let (mut com, mut mass) = (nalgebra::Vector3::zeros(), 0.0);
        for (b, body) in m.bodies.iter().enumerate() {
            com += body.mass * d.world_from_body[b].transform_point(&body.com);
            mass += body.mass;
        }
        let com = if mass > 0.0 { com / mass } else { com };
        ScenePose { bodies, markers, muscles, com: com.into() }
    }
}
