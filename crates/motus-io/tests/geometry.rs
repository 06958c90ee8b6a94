//! OpenSim display geometry: the meshes a model attaches to its bodies, and ASCII VTK
//! PolyData read against the counts the files declare, with bad files refused by line.

use motus_io::geometry::{attached_meshes, read_vtp};
use std::path::{Path, PathBuf};

fn models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/models/opensim")
}

/// The value of `attribute="N"` in the file's `<Piece>`.
fn declared(path: &Path, attribute: &str) -> usize {
    let text = std::fs::read_to_string(path).expect("file");
    let at = text.find(&format!("{attribute}=\"")).expect("attribute") + attribute.len() + 2;
    text[at..].split('"').next().expect("value").parse().expect("number")
}

#[test]
fn meshes_read_with_the_counts_their_files_declare() {
    for name in ["arm_r_humerus.vtp", "arm_r_ulna.vtp", "arm_r_radius.vtp", "ground_r_clavicle.vtp"] {
        let path = models().join("Geometry").join(name);
        let mesh = read_vtp(&path).expect("mesh");
        assert_eq!(mesh.points.len(), declared(&path, "NumberOfPoints"), "{name}");
        assert!(mesh.triangles.len() >= declared(&path, "NumberOfPolys"), "{name}: every polygon gives at least one triangle");
        assert!(mesh.triangles.iter().flatten().all(|&i| (i as usize) < mesh.points.len()));
        let extent = |k: usize| mesh.points.iter().map(|p| p[k]).fold(f32::MIN, f32::max) - mesh.points.iter().map(|p| p[k]).fold(f32::MAX, f32::min);
        let longest = (0..3).map(extent).fold(0.0f32, f32::max);
        assert!((0.05..0.5).contains(&longest), "{name}: a bone's size in metres, {longest}");
    }
    let humerus = read_vtp(&models().join("Geometry/arm_r_humerus.vtp")).expect("mesh");
    let length = humerus.points.iter().map(|p| p[1]).fold(f32::MAX, f32::min).abs();
    assert!((0.25..0.35).contains(&length), "the humerus hangs about 0.3 m along -y from the shoulder: {length}");
}

#[test]
fn arm26_attaches_its_meshes_to_its_bodies_and_ground() {
    let refs = attached_meshes(&models().join("arm26.osim")).expect("meshes");
    assert_eq!(refs.len(), 36);
    assert!(refs.iter().any(|r| r.body.as_deref() == Some("r_humerus") && r.file == "arm_r_humerus.vtp"));
    assert!(refs.iter().any(|r| r.body.as_deref() == Some("base") && r.file == "ground_r_clavicle.vtp"), "the thorax's geometry on the base body");
    assert!(refs.iter().all(|r| r.scale.iter().all(|s| *s > 0.0)));
}

#[test]
fn bad_meshes_are_refused_with_the_line() {
    let dir = tempfile::tempdir().expect("temp");
    let cases = [
        ("binary.vtp", "<VTKFile><PolyData><Piece>\n<Points><DataArray format=\"binary\">AAAA</DataArray></Points></Piece></PolyData></VTKFile>", "only ASCII"),
        ("index.vtp", "<VTKFile><PolyData><Piece>\n<Points><DataArray format=\"ascii\">0 0 0 1 0 0 0 1 0</DataArray></Points>\n<Polys><DataArray Name=\"connectivity\" format=\"ascii\">0 1 7</DataArray><DataArray Name=\"offsets\" format=\"ascii\">3</DataArray></Polys></Piece></PolyData></VTKFile>", "beyond the 3 points"),
        ("offsets.vtp", "<VTKFile><PolyData><Piece>\n<Points><DataArray format=\"ascii\">0 0 0 1 0 0 0 1 0</DataArray></Points>\n<Polys><DataArray Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray><DataArray Name=\"offsets\" format=\"ascii\">9</DataArray></Polys></Piece></PolyData></VTKFile>", "go past"),
        ("nan.vtp", "<VTKFile><PolyData><Piece>\n<Points><DataArray format=\"ascii\">0 0 zero</DataArray></Points></Piece></PolyData></VTKFile>", "'zero' is not a number"),
        ("cut.vtp", "<VTKFile><PolyData><Piece><Points>", "never closed"),
        ("nopiece.vtp", "<VTKFile><PolyData></PolyData></VTKFile>", "no <Piece>"),
    ];
    for (name, text, needle) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, text).expect("write");
        let e = read_vtp(&path).expect_err(name).to_string();
        assert!(e.contains(name) && e.contains(needle), "{name}: {e}");
    }
}
