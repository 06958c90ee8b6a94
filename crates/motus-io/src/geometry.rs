//! Display geometry of OpenSim models: the `<Mesh>` elements a model attaches to its bodies
//! (`attached_geometry`, mesh file and scale factors), and the VTK PolyData (`.vtp`, ASCII)
//! files they name, as triangles.

use crate::IoError;
use std::path::Path;

/// A mesh attached to a body (or to ground) of an OpenSim model.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshRef {
    /// The `<Mesh>` element's name.
    pub name: String,
    /// The body, `None` for ground.
    pub body: Option<String>,
    /// The mesh file as the model names it (searched for by the caller).
    pub file: String,
    /// Scale factors along the body axes.
    pub scale: [f64; 3],
}

/// A triangle mesh.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions (m, in the mesh's frame).
    pub points: Vec<[f32; 3]>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

fn parse_error(path: &Path, line: Option<usize>, message: impl Into<String>) -> IoError {
    IoError::Parse { path: path.to_path_buf(), line, message: message.into() }
}

/// The meshes attached directly to the bodies and ground of the `.osim` file at `path`
/// (those whose `socket_frame` is the body itself, `..`).
pub fn attached_meshes(path: &Path) -> Result<Vec<MeshRef>, IoError> {
    let text = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    let doc = roxmltree::Document::parse(&text).map_err(|e| parse_error(path, Some(e.pos().row as usize), e.to_string()))?;
    meshes_in(&doc, path)
}

/// The meshes attached directly to the bodies and ground of a parsed `.osim` document
/// (`path` names it in errors).
pub fn meshes_in(doc: &roxmltree::Document, path: &Path) -> Result<Vec<MeshRef>, IoError> {
    let mut out = vec![];
    for mesh in doc.descendants().filter(|n| n.has_tag_name("Mesh")) {
        let child = |tag: &str| mesh.children().find(|c| c.has_tag_name(tag)).and_then(|c| c.text()).map(str::trim);
        let Some(file) = child("mesh_file").filter(|f| !f.is_empty()) else { continue };
        if child("socket_frame").is_some_and(|f| f != "..") {
            continue;
        }
        let Some(owner) = mesh.ancestors().find(|a| a.has_tag_name("Body") || a.has_tag_name("Ground")) else { continue };
        let scale = match child("scale_factors") {
            Some(s) => {
                let v: Vec<f64> = s.split_whitespace().filter_map(|x| x.parse().ok()).collect();
                match v.as_slice() {
                    [x, y, z] if v.iter().all(|x| x.is_finite()) => [*x, *y, *z],
                    _ => return Err(parse_error(path, Some(doc.text_pos_at(mesh.range().start).row as usize), format!("Mesh '{}': scale_factors must be three numbers", mesh.attribute("name").unwrap_or("")))),
                }
            }
            None => [1.0; 3],
        };
        let body = owner.has_tag_name("Body").then(|| owner.attribute("name").unwrap_or("").to_string());
        out.push(MeshRef { name: mesh.attribute("name").unwrap_or("").to_string(), body, file: file.to_string(), scale });
    }
    Ok(out)
}

/// Most vertices read from one file.
pub const MAX_POINTS: usize = 2_000_000;

/// Reads an ASCII VTK PolyData file: its points and its polygons (split into triangle fans).
pub fn read_vtp(path: &Path) -> Result<Mesh, IoError> {
    let text = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    let doc = roxmltree::Document::parse(&text).map_err(|e| parse_error(path, Some(e.pos().row as usize), e.to_string()))?;
    let piece = doc.descendants().find(|n| n.has_tag_name("Piece")).ok_or_else(|| parse_error(path, None, "no <Piece> in <PolyData>"))?;
    let line = |n: roxmltree::Node| Some(doc.text_pos_at(n.range().start).row as usize);
    let array = |section: &str, name: Option<&str>| -> Result<Vec<f64>, IoError> {
        let Some(s) = piece.children().find(|c| c.has_tag_name(section)) else { return Ok(vec![]) };
        let node = s.children().find(|c| c.has_tag_name("DataArray") && name.is_none_or(|n| c.attribute("Name") == Some(n))).ok_or_else(|| parse_error(path, line(s), format!("<{section}> has no DataArray{}", name.map(|n| format!(" '{n}'")).unwrap_or_default())))?;
        if node.attribute("format").unwrap_or("ascii") != "ascii" {
            return Err(parse_error(path, line(node), "only ASCII DataArrays are read (this one is binary or appended)"));
        }
        node.text().unwrap_or("").split_whitespace().map(|x| x.parse::<f64>().map_err(|_| parse_error(path, line(node), format!("'{x}' is not a number")))).collect()
    };
    let coords = array("Points", None)?;
    if coords.len() % 3 != 0 || coords.len() / 3 > MAX_POINTS || coords.iter().any(|x| !x.is_finite()) {
        return Err(parse_error(path, line(piece), format!("{} point coordinates: expected finite x y z triples, at most {MAX_POINTS} points", coords.len())));
    }
    let points: Vec<[f32; 3]> = coords.chunks(3).map(|c| [c[0] as f32, c[1] as f32, c[2] as f32]).collect();
    let connectivity = array("Polys", Some("connectivity"))?;
    let offsets = array("Polys", Some("offsets"))?;
    let mut triangles = vec![];
    let mut start = 0usize;
    for &end in &offsets {
        let end = end as usize;
        if end < start || end > connectivity.len() {
            return Err(parse_error(path, line(piece), format!("polygon offsets go past the {} connectivity entries", connectivity.len())));
        }
        let poly: Vec<u32> = connectivity[start..end].iter().map(|&i| i as u32).collect();
        if poly.iter().any(|&i| i as usize >= points.len()) {
            return Err(parse_error(path, line(piece), format!("a polygon names a point beyond the {} points", points.len())));
        }
        for k in 1..poly.len().saturating_sub(1) {
            triangles.push([poly[0], poly[k], poly[k + 1]]);
        }
        start = end;
    }
    Ok(Mesh { points, triangles })
}
