//! The Motus TOML format round-trips losslessly; bad model files give located, clear errors.

use motus_core::models;
use motus_io::{load_model, model_toml, urdf, IoError};
use std::path::Path;

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn toml_round_trip_is_lossless() {
    let tree = load_model(root().join("tests/models/tree30.toml").to_str().unwrap()).unwrap();
    let arm7 = load_model(root().join("tests/models/arm7.urdf").to_str().unwrap()).unwrap();
    let knee = load_model(root().join("tests/models/custom_knee.toml").to_str().unwrap()).unwrap();
    for model in [models::arm2(), models::human40(), tree, arm7, knee] {
        let text = model_toml::to_string(&model);
        let back = model_toml::read_str(&text, Path::new("roundtrip.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(back, model, "{} changed through the TOML format", model.name);
        assert_eq!(model_toml::to_string(&back), text, "writing is not idempotent");
    }
}

#[test]
fn child_offsets_round_trip() {
    let text = BASE.replace(
        "type = \"revolute\"\naxis = [1.0, 0.0, 0.0]",
        "type = \"revolute\"\naxis = [1.0, 0.0, 0.0]\nchild_translation = [0.0, 0.1, 0.02]\nchild_rotation = [0.3, -0.1, 0.2]",
    );
    let model = model_toml::read_str(&text, Path::new("child.toml")).unwrap();
    assert!(!model.joints[1].child_is_identity);
    let written = model_toml::to_string(&model);
    assert!(written.contains("child_translation") && written.contains("child_rotation"), "{written}");
    assert_eq!(model_toml::read_str(&written, Path::new("again.toml")).unwrap(), model);
}

#[test]
fn write_file_is_atomic_and_readable() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("arm.toml");
    model_toml::write_file(&models::arm2(), &path).unwrap();
    assert_eq!(load_model(path.to_str().unwrap()).unwrap(), models::arm2());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left behind");
    let nested = dir.path().join("missing_dir/arm.toml");
    model_toml::write_file(&models::arm2(), &nested).unwrap();
    assert!(nested.exists(), "a missing folder is created");
    let bad = path.join("under_a_file.toml");
    assert!(matches!(model_toml::write_file(&models::arm2(), &bad), Err(IoError::Write { .. })), "a folder that cannot be made is an error");
    use std::os::unix::fs::PermissionsExt;
    let mode = |p: &std::path::Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&path), 0o644, "a new file gets the usual permissions, not the temporary file's 0600");
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
    model_toml::write_file(&models::arm2(), &path).unwrap();
    assert_eq!(mode(&path), 0o640, "a replaced file keeps its permissions");
    let system = motus_muscle::Musculoskeletal::from_model(models::arm2());
    let e = model_toml::write_system_file(&system, &dir.path().join("arm.osim")).unwrap_err();
    assert!(e.to_string().contains("arm.osim") && e.to_string().contains(".toml"), "{e}");
    assert!(!dir.path().join("arm.osim").exists(), "no TOML written under another extension");
}

const BASE: &str = r#"name = "bad"
[[bodies]]
name = "a"
parent = "ground"
mass = 1.0
inertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]
[bodies.joint]
name = "ja"
type = "revolute"
axis = [0.0, 0.0, 1.0]
[[bodies.joint.coordinates]]
name = "qa"

[[bodies]]
name = "b"
parent = "a"
mass = 1.0
inertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]
[bodies.joint]
name = "jb"
type = "revolute"
axis = [1.0, 0.0, 0.0]
[[bodies.joint.coordinates]]
name = "qb"
"#;

fn error_of(text: &str) -> String {
    let err = model_toml::read_str(text, Path::new("bad.toml")).expect_err("the file must be rejected");
    err.to_string()
}

#[test]
fn the_base_file_is_valid() {
    let m = model_toml::read_str(BASE, Path::new("ok.toml")).unwrap();
    assert_eq!(m.nv, 2);
}

#[test]
fn bad_model_files_are_reported_with_file_line_and_element() {
    let cases: Vec<(String, &[&str])> = vec![
        (BASE.replace("mass = 1.0\ninertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]\n[bodies.joint]\nname = \"jb\"", "mass = -2.0\ninertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]\n[bodies.joint]\nname = \"jb\""), &["bad.toml:15", "body[b]", "mass must be positive", "-2"]),
        (BASE.replace("parent = \"a\"", "parent = \"nowhere\""), &["bad.toml:15", "body[b]", "parent body 'nowhere' does not exist"]),
        (BASE.replace("parent = \"ground\"", "parent = \"b\""), &["cycle", "\"a\"", "\"b\""]),
        (BASE.replacen("inertia = [0.1, 0.1, 0.1,", "inertia = [0.1, -0.1, 0.1,", 1), &["bad.toml:3", "body[a]", "negative principal moment"]),
        (BASE.replace("type = \"revolute\"\naxis = [1.0", "type = \"hinge\"\naxis = [1.0"), &["bad.toml", "joint[jb]", "unknown joint type 'hinge'", "revolute"]),
        (BASE.replace("axis = [1.0, 0.0, 0.0]", "axis = [0.0, 0.0, 0.0]"), &["joint[jb]", "axis must be a non-zero"]),
        (BASE.replace("name = \"qb\"", "name = \"qa\""), &["qa", "used twice"]),
        (BASE.replace("mass = 1.0\ninertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]\n[bodies.joint]\nname = \"jb\"", "mass = 0.0\ninertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]\n[bodies.joint]\nname = \"jb\""), &["body[b]", "mass must be positive", "massless = true"]),
        (BASE.replace("[[bodies.joint.coordinates]]\nname = \"qb\"\n", ""), &["joint[jb]", "needs 1 coordinate", "got 0"]),
        (BASE.replace("name = \"bad\"", "name = \"bad\"\ncolour = 3"), &["bad.toml:2", "unknown field `colour`"]),
        (BASE.replace("mass = 1.0", "mass = \"heavy\""), &["bad.toml:5", "invalid type"]),
        (BASE.replace("axis = [1.0, 0.0, 0.0]", "axis = [1.0, 0.0]"), &["bad.toml:22"]),
        ("name = \"x\"\n[[bodies]\n".to_string(), &["bad.toml:2"]),
        (BASE.replace("mass = 1.0", "mass = nan"), &["mass must be positive and finite"]),
    ];
    for (text, needles) in cases {
        let msg = error_of(&text);
        for n in needles {
            assert!(msg.contains(n), "expected {n:?} in the error message: {msg}");
        }
    }
}

/// Degenerate but usable mass properties load, as OpenSim loads them, with one warning that
/// names the body; forward dynamics then says which joint is singular.
#[test]
fn degenerate_mass_properties_load_with_a_warning() {
    let warnings_of = |text: &str| model_toml::read_str(text, Path::new("odd.toml")).expect("loads").warnings;
    let w = warnings_of(&BASE.replacen("inertia = [0.1, 0.1, 0.1,", "inertia = [0.1, 0.1, 0.5,", 1));
    assert!(w.len() == 1 && w[0].contains("body[a]") && w[0].contains("triangle inequality"), "{w:?}");
    let w = warnings_of(&BASE.replacen("inertia = [0.1, 0.1, 0.1,", "inertia = [0.0, 0.0, 0.1,", 1));
    assert!(w.len() == 1 && w[0].contains("body[a]") && w[0].contains("degenerate"), "{w:?}");
    let leaf = BASE.replace("mass = 1.0\ninertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]\n[bodies.joint]\nname = \"jb\"", "mass = 0.0\nmassless = true\n[bodies.joint]\nname = \"jb\"");
    let w = warnings_of(&leaf);
    assert!(w.len() == 1 && w[0].contains(": b;") && w[0].contains("forward dynamics fails"), "{w:?}");
    let model = model_toml::read_str(&leaf, Path::new("odd.toml")).expect("loads");
    let mut data = motus_core::Data::new(&model);
    let err = motus_core::aba(&model, &mut data, &[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0], None).expect_err("singular");
    assert!(err.to_string().contains("'jb'"), "{err}");
    let mut data = motus_core::Data::new(&model);
    motus_core::forward_kinematics(&model, &mut data, &[0.3, 0.2], &[0.0, 0.0], &[0.0, 0.0]);
    let expected = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), 0.3) * nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), 0.2);
    let b = model.body_id("b").expect("b");
    assert!((data.world_from_body[b].rotation - expected.matrix()).abs().max() < 1e-15, "the massless body's kinematics");
}

#[test]
fn custom_joint_errors_name_the_axis() {
    let text = r#"name = "c"
[[bodies]]
name = "shank"
parent = "ground"
mass = 3.0
inertia = [0.05, 0.01, 0.05, 0.0, 0.0, 0.0]
[bodies.joint]
name = "knee"
type = "custom"
[[bodies.joint.coordinates]]
name = "knee_angle"
[[bodies.joint.rotations]]
axis = [0.0, 0.0, 1.0]
coordinate = "knee_angle"
function = { type = "linear", slope = 1.0, intercept = 0.0 }
[[bodies.joint.translations]]
axis = [1.0, 0.0, 0.0]
coordinate = "knee_angle"
function = { type = "natural_cubic_spline", x = [0.0, 1.0, 0.5], y = [0.0, 0.1, 0.2] }
"#;
    let msg = error_of(text);
    assert!(msg.contains("knee") && msg.contains("strictly increasing"), "{msg}");
    let msg = error_of(&text.replace("x = [0.0, 1.0, 0.5], y = [0.0, 0.1, 0.2]", "x = [0.0], y = [0.0]"));
    assert!(msg.contains("at least 2 points"), "{msg}");
    let msg = error_of(&text.replace("coordinate = \"knee_angle\"\nfunction = { type = \"natural", "coordinate = \"hip\"\nfunction = { type = \"natural"));
    assert!(msg.contains("coordinate 'hip' is not one of this joint's coordinates"), "{msg}");
    let ok = text.replace("x = [0.0, 1.0, 0.5], y = [0.0, 0.1, 0.2]", "x = [0.0, 0.5, 1.0], y = [0.0, 0.1, 0.2]");
    let model = model_toml::read_str(&ok, Path::new("c.toml")).unwrap();
    assert_eq!(model.nv, 1);
}

#[test]
fn bad_urdf_and_unknown_formats() {
    let msg = urdf::read_str("<robot name='r'><link name='a'>", Path::new("r.urdf")).unwrap_err().to_string();
    assert!(msg.contains("r.urdf") && msg.contains("not a valid URDF"), "{msg}");
    let two_roots = "<robot name='r'><link name='a'/><link name='b'/></robot>";
    let msg = urdf::read_str(two_roots, Path::new("r.urdf")).unwrap_err().to_string();
    assert!(msg.contains("exactly one root link"), "{msg}");
    let msg = load_model("model.xyz").unwrap_err().to_string();
    assert!(msg.contains("unknown model format"), "{msg}");
    let msg = load_model("builtin:octopus").unwrap_err().to_string();
    assert!(msg.contains("arm2") && msg.contains("human40"), "{msg}");
    let msg = load_model("/nonexistent/model.toml").unwrap_err().to_string();
    assert!(msg.contains("/nonexistent/model.toml") && msg.contains("cannot read"), "{msg}");
}

#[test]
fn urdf_gravity_and_structure() {
    let arm7 = load_model(root().join("tests/models/arm7.urdf").to_str().unwrap()).unwrap();
    assert_eq!(arm7.gravity, nalgebra::Vector3::new(0.0, 0.0, -9.81));
    assert_eq!(arm7.nv, 7);
    assert_eq!(arm7.nbodies(), 9);
    let j1 = arm7.coordinates().next().unwrap();
    assert_eq!(j1.range, [-2.9, 2.9]);
}

/// A URDF shoulder written as three revolute joints through two massless links at one point
/// is read as one three-axis joint: two bodies, not four, the coordinates named by the URDF
/// joints, and the mass matrix and inverse dynamics of the links as written.
#[test]
fn urdf_massless_links_fold_into_one_multi_axis_joint() {
    let link = |name: &str, inertial: bool| {
        let i = if inertial { r#"<inertial><origin xyz="0 0 -0.15"/><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.01"/></inertial>"# } else { "" };
        format!(r#"<link name="{name}">{i}</link>"#)
    };
    let joint = |name: &str, parent: &str, child: &str, xyz: &str, axis: &str| {
        format!(r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>"#)
    };
    let text = format!(
        r#"<robot name="shoulder">{}{}{}{}{}{}{}{}{}</robot>"#,
        link("trunk", true),
        link("l1", false),
        link("l2", false),
        link("arm", true),
        link("tool", false),
        joint("flexion", "trunk", "l1", "0 0.2 0.4", "0 -1 0"),
        joint("adduction", "l1", "l2", "0 0 0", "1 0 0"),
        joint("rotation", "l2", "arm", "0 0 0", "0 0 1"),
        joint("wrist", "arm", "tool", "0 0 -0.3", "0 1 0"),
    );
    let model = urdf::read_str(&text, Path::new("shoulder.urdf")).unwrap();
    assert_eq!((model.nbodies(), &model.q_names[..3]), (3, &["flexion".to_string(), "adduction".into(), "rotation".into()][..]));
    assert!(matches!(model.joints[model.body_id("arm").unwrap()].model, motus_core::JointModel::Axes(_)));
    assert!(model.body_id("tool").is_some(), "a massless end link carries no joint to fold into");
    // The same links compiled unfolded.
    let mut as_written = motus_core::ModelBuilder::new("links");
    let spec = model.to_builder().bodies.into_iter().find(|b| b.name == "arm").unwrap();
    for (name, parent, mass, axis, at) in [("l1", "trunk", 0.0, -nalgebra::Vector3::y(), nalgebra::Vector3::new(0.0, 0.2, 0.4)), ("l2", "l1", 0.0, nalgebra::Vector3::x(), nalgebra::Vector3::zeros()), ("arm", "l2", 2.0, nalgebra::Vector3::z(), nalgebra::Vector3::zeros())] {
        as_written.bodies.push(motus_core::BodySpec {
            name: name.into(),
            parent: parent.into(),
            mass,
            com: if mass > 0.0 { spec.com } else { nalgebra::Vector3::zeros() },
            inertia_com: if mass > 0.0 { spec.inertia_com } else { nalgebra::Matrix3::zeros() },
            massless: mass == 0.0,
            joint: motus_core::JointSpec {
                name: format!("{name}_joint"),
                kind: motus_core::JointKind::Revolute { axis },
                placement: motus_core::Pose::new(nalgebra::Matrix3::identity(), at),
                child_placement: motus_core::Pose::identity(),
                coordinates: vec![motus_core::Coordinate::new(format!("{name}_q"), motus_core::CoordinateKind::Rotational)],
            },
        });
    }
    let trunk = model.to_builder().bodies.into_iter().find(|b| b.name == "trunk").unwrap();
    let tool = model.to_builder().bodies.into_iter().find(|b| b.name == "tool").unwrap();
    as_written.bodies.insert(0, trunk);
    as_written.bodies.push(tool);
    let links = as_written.compile().unwrap();
    assert_eq!((links.nbodies(), links.nv), (5, model.nv));
    let (mut a, mut b) = (motus_core::Data::<f64>::new(&model), motus_core::Data::<f64>::new(&links));
    let q = [0.4, -0.7, 1.1, 0.3];
    let v = [0.5, -1.0, 0.8, 2.0];
    let acc = [1.0, 0.2, -0.6, 0.1];
    let m = motus_core::crba(&model, &mut a, &q).clone();
    let err = (m - motus_core::crba(&links, &mut b, &q)).abs().max();
    let tau = motus_core::rnea(&model, &mut a, &q, &v, &acc, None).clone();
    let tau_err = (tau - motus_core::rnea(&links, &mut b, &q, &v, &acc, None)).abs().max();
    assert!(err < 1e-14 && tau_err < 1e-13, "mass matrix {err:e}, inverse dynamics {tau_err:e}");
}
