//! Built-in models: the Rusta et al. 2023 sagittal arm and a 40-DOF human.

use crate::function::Function;
use crate::joint::{CustomJoint, TransformAxis};
use crate::model::{BodySpec, Coordinate, CoordinateKind, JointKind, JointSpec, Model, ModelBuilder};
use crate::spatial::Pose;
use nalgebra::{Matrix3, Vector3};

/// Segment parameters of the two-segment arm, for closed-form checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmParameters {
    /// Upper-arm mass (kg).
    pub m1: f64,
    /// Forearm-and-hand mass (kg).
    pub m2: f64,
    /// Shoulder-to-elbow length (m).
    pub l1: f64,
    /// Elbow-to-hand length (m).
    pub l2: f64,
    /// Shoulder to upper-arm centre of mass (m).
    pub d1: f64,
    /// Elbow to forearm centre of mass (m).
    pub d2: f64,
    /// Upper-arm inertia about its centre of mass, sagittal axis (kg·m²).
    pub i1: f64,
    /// Forearm-and-hand inertia about its centre of mass, sagittal axis (kg·m²).
    pub i2: f64,
}

impl ArmParameters {
    /// Winter (2009, Biomechanics and Motor Control of Human Movement, table 4.1) for a body
    /// of `mass` kg and `height` m: upper arm 0.028 M, length 0.186 H, centre of mass 0.436
    /// from the shoulder, radius of gyration 0.322 L; forearm and hand 0.022 M, forearm
    /// 0.146 H, centre of mass 0.682 of it from the elbow, radius of gyration 0.468 of it;
    /// the hand point lies at the hand's centre of mass, 0.506 of the hand length 0.108 H
    /// past the wrist.
    pub fn winter(mass: f64, height: f64) -> Self {
        let l1 = 0.186 * height;
        let forearm = 0.146 * height;
        let l2 = forearm + 0.506 * 0.108 * height;
        let (m1, m2) = (0.028 * mass, 0.022 * mass);
        Self {
            m1,
            m2,
            l1,
            l2,
            d1: 0.436 * l1,
            d2: 0.682 * forearm,
            i1: m1 * (0.322 * l1).powi(2),
            i2: m2 * (0.468 * forearm).powi(2),
        }
    }
}

fn rotational(coord: &str, range_deg: [f64; 2]) -> Coordinate {
    Coordinate { range: [range_deg[0].to_radians(), range_deg[1].to_radians()], ..Coordinate::new(coord, CoordinateKind::Rotational) }
}

fn revolute(name: &str, axis: Vector3<f64>, at: Vector3<f64>, coord: &str, range_deg: [f64; 2]) -> JointSpec {
    JointSpec {
        name: name.into(),
        kind: JointKind::Revolute { axis },
        placement: Pose::new(Matrix3::identity(), at),
        child_placement: Pose::identity(),
        coordinates: vec![rotational(coord, range_deg)],
    }
}

/// The Rusta et al. 2023 two-segment sagittal arm (70 kg, 1.70 m adult, Winter's ratios): shoulder and
/// elbow flexion about `z`, angles from the downward vertical, gravity `(0, −9.81, 0)`, a
/// marker `hand` at the end point. The axial (long-axis) inertia of each segment, absent from
/// the planar model, is set to a tenth of the transverse one.
pub fn arm2() -> Model {
    arm2_with(&ArmParameters::winter(70.0, 1.70))
}

/// The two-segment arm with given parameters.
pub fn arm2_with(p: &ArmParameters) -> Model {
    let inertia = |i: f64| Matrix3::from_diagonal(&Vector3::new(i, 0.1 * i, i));
    let mut b = ModelBuilder::new("arm2");
    b.gravity = Vector3::new(0.0, -9.81, 0.0);
    b.bodies.push(BodySpec {
        name: "upper_arm".into(),
        parent: "ground".into(),
        mass: p.m1,
        com: Vector3::new(0.0, -p.d1, 0.0),
        inertia_com: inertia(p.i1),
        massless: false,
        joint: revolute("shoulder", Vector3::z(), Vector3::zeros(), "shoulder_flexion", [-90.0, 180.0]),
    });
    b.bodies.push(BodySpec {
        name: "forearm".into(),
        parent: "upper_arm".into(),
        mass: p.m2,
        com: Vector3::new(0.0, -p.d2, 0.0),
        inertia_com: inertia(p.i2),
        massless: false,
        joint: revolute("elbow", Vector3::z(), Vector3::new(0.0, -p.l1, 0.0), "elbow_flexion", [0.0, 150.0]),
    });
    b.markers.push(("elbow".into(), "forearm".into(), Vector3::zeros()));
    b.markers.push(("hand".into(), "forearm".into(), Vector3::new(0.0, -p.l2, 0.0)));
    b.compile().expect("the built-in arm is valid")
}

/// One de Leva (1996, J. Biomech. 29(9), table 4, males; head from vertex to cervicale, upper
/// trunk from suprasternale) segment: mass fraction, length (m, for
/// a 1.741 m reference), centre of mass as a fraction of the length from the proximal end,
/// radii of gyration (fractions of the length) about the sagittal (y), transverse (x) and
/// longitudinal axes.
struct Segment {
    mass_fraction: f64,
    length: f64,
    com_fraction: f64,
    r_sagittal: f64,
    r_transverse: f64,
    r_longitudinal: f64,
}

const HEAD: Segment = Segment { mass_fraction: 0.0694, length: 0.2429, com_fraction: 0.5002, r_sagittal: 0.303, r_transverse: 0.315, r_longitudinal: 0.261 };
const UPPER_TRUNK: Segment = Segment { mass_fraction: 0.1596, length: 0.1707, com_fraction: 0.2999, r_sagittal: 0.716, r_transverse: 0.454, r_longitudinal: 0.659 };
const MIDDLE_TRUNK: Segment = Segment { mass_fraction: 0.1633, length: 0.2155, com_fraction: 0.4502, r_sagittal: 0.482, r_transverse: 0.383, r_longitudinal: 0.468 };
const LOWER_TRUNK: Segment = Segment { mass_fraction: 0.1117, length: 0.1457, com_fraction: 0.6115, r_sagittal: 0.615, r_transverse: 0.551, r_longitudinal: 0.587 };
const UPPER_ARM: Segment = Segment { mass_fraction: 0.0271, length: 0.2817, com_fraction: 0.5772, r_sagittal: 0.285, r_transverse: 0.269, r_longitudinal: 0.158 };
const FOREARM: Segment = Segment { mass_fraction: 0.0162, length: 0.2689, com_fraction: 0.4574, r_sagittal: 0.276, r_transverse: 0.265, r_longitudinal: 0.121 };
const HAND: Segment = Segment { mass_fraction: 0.0061, length: 0.0862, com_fraction: 0.7900, r_sagittal: 0.628, r_transverse: 0.513, r_longitudinal: 0.401 };
const THIGH: Segment = Segment { mass_fraction: 0.1416, length: 0.4222, com_fraction: 0.4095, r_sagittal: 0.329, r_transverse: 0.329, r_longitudinal: 0.149 };
const SHANK: Segment = Segment { mass_fraction: 0.0433, length: 0.4340, com_fraction: 0.4459, r_sagittal: 0.255, r_transverse: 0.249, r_longitudinal: 0.103 };
const FOOT: Segment = Segment { mass_fraction: 0.0137, length: 0.2581, com_fraction: 0.4415, r_sagittal: 0.257, r_transverse: 0.245, r_longitudinal: 0.124 };

struct HumanBuilder {
    b: ModelBuilder,
    mass: f64,
    scale: f64,
}

impl HumanBuilder {
    /// Height of the shoulders above the pelvis origin in the standing posture (m).
    fn shoulder_height(&self) -> f64 {
        self.length(&LOWER_TRUNK) + self.length(&MIDDLE_TRUNK) + self.length(&UPPER_TRUNK) - 0.03 * self.scale
    }

    fn length(&self, s: &Segment) -> f64 {
        s.length * self.scale
    }
    /// Inertia of a segment whose long axis is `long` (0 = x, 2 = z).
    fn inertia(&self, s: &Segment, long: usize) -> (f64, Matrix3<f64>) {
        let m = s.mass_fraction * self.mass;
        let l = self.length(s);
        let i = |r: f64| m * (r * l).powi(2);
        let diag = if long == 2 {
            Vector3::new(i(s.r_transverse), i(s.r_sagittal), i(s.r_longitudinal))
        } else {
            Vector3::new(i(s.r_longitudinal), i(s.r_sagittal), i(s.r_transverse))
        };
        (m, Matrix3::from_diagonal(&diag))
    }
    /// Body `name` on joint `joint` at `at` in `parent`: one revolute axis, or several in
    /// sequence on the one body (see [`chain`]).
    #[allow(clippy::too_many_arguments)]
    fn chain(&mut self, parent: &str, name: &str, joint: &str, at: Vector3<f64>, axes: &[(&str, Vector3<f64>, [f64; 2])], mass: f64, com: Vector3<f64>, inertia: Matrix3<f64>) {
        chain(&mut self.b, parent, name, joint, at, axes, mass, com, inertia);
    }
}

/// Body `name` on joint `joint` at `at` in `parent`: a revolute joint for one axis, a joint of
/// several revolute axes in sequence for more (body-fixed, each in the frame its predecessors
/// reach; ranges in degrees), compiled to one [`crate::AxisChain`] with no massless links.
#[allow(clippy::too_many_arguments)]
fn chain(b: &mut ModelBuilder, parent: &str, name: &str, joint: &str, at: Vector3<f64>, axes: &[(&str, Vector3<f64>, [f64; 2])], mass: f64, com: Vector3<f64>, inertia: Matrix3<f64>) {
    let joint = match axes {
        [(coord, axis, range)] => revolute(joint, *axis, at, coord, *range),
        _ => JointSpec {
            name: joint.into(),
            kind: JointKind::Custom(CustomJoint {
                rotations: axes.iter().enumerate().map(|(k, (_, axis, _))| TransformAxis { axis: *axis, coordinate: Some(k), function: Function::identity() }).collect(),
                translations: vec![],
            }),
            placement: Pose::new(Matrix3::identity(), at),
            child_placement: Pose::identity(),
            coordinates: axes.iter().map(|(coord, _, range)| rotational(coord, *range)).collect(),
        },
    };
    b.bodies.push(BodySpec { name: name.into(), parent: parent.into(), mass, com, inertia_com: inertia, massless: false, joint });
}

/// Like [`chain`], but with one massless link body between successive axes, named
/// `{name}_link1`, … (the human's ulna, which the arm muscles reach, between elbow flexion and
/// pronation); each axis is a revolute joint `{coordinate}_joint`.
#[allow(clippy::too_many_arguments)]
fn linked_chain(b: &mut ModelBuilder, parent: &str, name: &str, at: Vector3<f64>, axes: &[(&str, Vector3<f64>, [f64; 2])], mass: f64, com: Vector3<f64>, inertia: Matrix3<f64>) {
    let mut prev = parent.to_string();
    for (k, (coord, axis, range)) in axes.iter().enumerate() {
        let last = k + 1 == axes.len();
        let body = if last { name.to_string() } else { format!("{name}_link{}", k + 1) };
        let offset = if k == 0 { at } else { Vector3::zeros() };
        b.bodies.push(BodySpec {
            name: body.clone(),
            parent: prev.clone(),
            mass: if last { mass } else { 0.0 },
            com: if last { com } else { Vector3::zeros() },
            inertia_com: if last { inertia } else { Matrix3::zeros() },
            massless: !last,
            joint: revolute(&format!("{coord}_joint"), *axis, offset, coord, *range),
        });
        prev = body;
    }
}

/// A 40-DOF human (75 kg, 1.75 m): free-floating pelvis and 34 revolute joints (lumbar 3,
/// thoracic 2, neck 3, each arm 7: shoulder 3, elbow, pronation, wrist 2; each leg 6: hip 3,
/// knee, ankle 2). Segment masses, centres of mass and radii of gyration from de Leva (1996),
/// lengths scaled by height from its 1.741 m reference. Standing posture, palms forward; `z`
/// up, `x` forward, `y` to the left. A multi-axis joint is one joint of several revolute axes
/// on its body (lumbar, thorax, neck, shoulders, wrists, hips, ankles), except at the elbow,
/// where a massless ulna link (`forearm_r_link1`) carries the arm muscles' ulnar points between
/// elbow flexion and pronation: 18 moving bodies. Every coordinate is positive in the motion its name says, on both sides: flexion,
/// adduction, internal rotation, pronation, dorsiflexion, inversion, extension of the trunk
/// and neck (checked against the geometry in `motus-lang/tests/anatomy.rs`).
pub fn human40() -> Model {
    let mut h = HumanBuilder { b: ModelBuilder::new("human40"), mass: 75.0, scale: 1.75 / 1.741 };
    add_human(&mut h);
    h.b.compile().expect("the built-in human is valid")
}

/// The car of Roller et al.'s braking scenario (their figure 4): a plate on a translation
/// joint along the driving direction `x`, carrying a seat, two pedals and a steering wheel,
/// with the dimensions of a typical passenger car's driver package (SAE J1100 terms).
/// The car frame's origin is the seat's H-point region on the cushion surface, `z` up.
pub mod car {
    /// Mass of the car (kg).
    pub const MASS: f64 = 1200.0;
    /// Centre of the seat cushion surface, where the buttocks rest (m); the cushion's
    /// normal is `z`.
    pub const SEAT: [f64; 3] = [0.0, 0.0, 0.0];
    /// Centre of the brake pedal's face (m): 0.80 m ahead of the seat point and 0.22 m
    /// below it (a sedan's H-point height above the heel is about 0.27 m).
    pub const BRAKE_PEDAL: [f64; 3] = [0.80, -0.09, -0.22];
    /// Centre of the clutch pedal's face (m), on the left.
    pub const CLUTCH_PEDAL: [f64; 3] = [0.80, 0.09, -0.22];
    /// The pedal faces' normal, toward the driver: 40° back from the vertical.
    pub const PEDAL_NORMAL: [f64; 3] = [-0.642_787_609_686_539_3, 0.0, 0.766_044_443_118_978];
    /// Steering wheel centre (m): 0.45 m ahead of the seat point and 0.62 m above it.
    pub const WHEEL_CENTRE: [f64; 3] = [0.45, 0.0, 0.62];
    /// Steering wheel radius (m); the hands grip the rim at 3 and 9 o'clock.
    pub const WHEEL_RADIUS: f64 = 0.19;
}

/// Roller et al.'s braking scene: the [`car`] on a translation joint (`car_x`, m) and the
/// 40-DOF [`human40`] (its pelvis free, not attached: seat, pedals and wheel hold it only
/// through the constraints of the problem). Markers on the car: `seat`,
/// `brake_pedal`, `clutch_pedal`, `wheel_centre`, `wheel_r` and `wheel_l` (the rim at 3 and 9
/// o'clock, where the hands grip).
pub fn driver() -> Model {
    let mut h = HumanBuilder { b: ModelBuilder::new("driver"), mass: 75.0, scale: 1.75 / 1.741 };
    let plate = Matrix3::from_diagonal(&Vector3::new(500.0, 2000.0, 2200.0));
    h.b.bodies.push(BodySpec {
        name: "car".into(),
        parent: "ground".into(),
        mass: car::MASS,
        com: Vector3::new(0.3, 0.0, -0.3),
        inertia_com: plate,
        massless: false,
        joint: JointSpec {
            name: "road".into(),
            kind: JointKind::Prismatic { axis: Vector3::x() },
            placement: Pose::new(Matrix3::identity(), Vector3::new(0.0, 0.0, 0.55)),
            child_placement: Pose::identity(),
            coordinates: vec![Coordinate::new("car_x", CoordinateKind::Translational)],
        },
    });
    let v = |a: [f64; 3]| Vector3::from(a);
    let rim = |side: f64| v(car::WHEEL_CENTRE) + Vector3::new(0.0, side * car::WHEEL_RADIUS, 0.0);
    for (name, at) in [("seat", v(car::SEAT)), ("brake_pedal", v(car::BRAKE_PEDAL)), ("clutch_pedal", v(car::CLUTCH_PEDAL)), ("wheel_centre", v(car::WHEEL_CENTRE)), ("wheel_r", rim(-1.0)), ("wheel_l", rim(1.0))] {
        h.b.markers.push((name.into(), "car".into(), at));
    }
    add_human(&mut h);
    h.b.compile().expect("the built-in driver scene is valid")
}

/// Adds the 40-DOF human's bodies and markers to `h` (see [`human40`]).
fn add_human(h: &mut HumanBuilder) {
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    let lt = h.length(&LOWER_TRUNK);
    let (m, i) = h.inertia(&LOWER_TRUNK, 2);
    h.b.bodies.push(BodySpec {
        name: "pelvis".into(),
        parent: "ground".into(),
        mass: m,
        com: Vector3::new(0.0, 0.0, (1.0 - LOWER_TRUNK.com_fraction) * lt),
        inertia_com: i,
        massless: false,
        joint: JointSpec { name: "pelvis_free".into(), kind: JointKind::Free, placement: Pose::identity(), child_placement: Pose::identity(), coordinates: vec![] },
    });
    let mt = h.length(&MIDDLE_TRUNK);
    let (m, i) = h.inertia(&MIDDLE_TRUNK, 2);
    h.chain(
        "pelvis",
        "middle_trunk",
        "lumbar",
        Vector3::new(0.0, 0.0, lt),
        &[("lumbar_extension", -y, [-90.0, 30.0]), ("lumbar_bending", x, [-30.0, 30.0]), ("lumbar_rotation", z, [-45.0, 45.0])],
        m,
        Vector3::new(0.0, 0.0, (1.0 - MIDDLE_TRUNK.com_fraction) * mt),
        i,
    );
    let ut = h.length(&UPPER_TRUNK);
    let (m, i) = h.inertia(&UPPER_TRUNK, 2);
    h.chain(
        "middle_trunk",
        "upper_trunk",
        "thorax",
        Vector3::new(0.0, 0.0, mt),
        &[("thorax_extension", -y, [-30.0, 20.0]), ("thorax_bending", x, [-20.0, 20.0])],
        m,
        Vector3::new(0.0, 0.0, (1.0 - UPPER_TRUNK.com_fraction) * ut),
        i,
    );
    let hd = h.length(&HEAD);
    let (m, i) = h.inertia(&HEAD, 2);
    h.chain(
        "upper_trunk",
        "head",
        "neck",
        Vector3::new(0.0, 0.0, ut),
        &[("neck_extension", -y, [-60.0, 60.0]), ("neck_bending", x, [-45.0, 45.0]), ("neck_rotation", z, [-80.0, 80.0])],
        m,
        Vector3::new(0.0, 0.0, (1.0 - HEAD.com_fraction) * hd),
        i,
    );
    for (side, s) in [("r", -1.0), ("l", 1.0)] {
        let ua = h.length(&UPPER_ARM);
        let (m, i) = h.inertia(&UPPER_ARM, 2);
        h.chain(
            "upper_trunk",
            &format!("upper_arm_{side}"),
            &format!("shoulder_{side}"),
            Vector3::new(0.0, s * 0.19 * h.scale, ut - 0.03 * h.scale),
            &[
                (&format!("shoulder_flexion_{side}"), -y, [-90.0, 180.0]),
                (&format!("shoulder_adduction_{side}"), -x * s, [-180.0, 45.0]),
                (&format!("shoulder_rotation_{side}"), -z * s, [-90.0, 90.0]),
            ],
            m,
            Vector3::new(0.0, 0.0, -UPPER_ARM.com_fraction * ua),
            i,
        );
        let fa = h.length(&FOREARM);
        let (m, i) = h.inertia(&FOREARM, 2);
        linked_chain(
            &mut h.b,
            &format!("upper_arm_{side}"),
            &format!("forearm_{side}"),
            Vector3::new(0.0, 0.0, -ua),
            &[(&format!("elbow_flexion_{side}"), -y, [0.0, 150.0]), (&format!("pronation_{side}"), -z * s, [-90.0, 90.0])],
            m,
            Vector3::new(0.0, 0.0, -FOREARM.com_fraction * fa),
            i,
        );
        let hl = h.length(&HAND);
        let (m, i) = h.inertia(&HAND, 2);
        h.chain(
            &format!("forearm_{side}"),
            &format!("hand_{side}"),
            &format!("wrist_{side}"),
            Vector3::new(0.0, 0.0, -fa),
            &[(&format!("wrist_flexion_{side}"), -y, [-70.0, 70.0]), (&format!("wrist_deviation_{side}"), x * s, [-25.0, 35.0])],
            m,
            Vector3::new(0.0, 0.0, -HAND.com_fraction * hl),
            i,
        );
        let th = h.length(&THIGH);
        let (m, i) = h.inertia(&THIGH, 2);
        h.chain(
            "pelvis",
            &format!("thigh_{side}"),
            &format!("hip_{side}"),
            Vector3::new(0.0, s * 0.085 * h.scale, 0.0),
            &[
                (&format!("hip_flexion_{side}"), -y, [-30.0, 120.0]),
                (&format!("hip_adduction_{side}"), -x * s, [-50.0, 30.0]),
                (&format!("hip_rotation_{side}"), -z * s, [-40.0, 40.0]),
            ],
            m,
            Vector3::new(0.0, 0.0, -THIGH.com_fraction * th),
            i,
        );
        let sh = h.length(&SHANK);
        let (m, i) = h.inertia(&SHANK, 2);
        h.chain(
            &format!("thigh_{side}"),
            &format!("shank_{side}"),
            &format!("knee_{side}"),
            Vector3::new(0.0, 0.0, -th),
            &[(&format!("knee_flexion_{side}"), y, [0.0, 140.0])],
            m,
            Vector3::new(0.0, 0.0, -SHANK.com_fraction * sh),
            i,
        );
        let ft = h.length(&FOOT);
        let (m, i) = h.inertia(&FOOT, 0);
        h.chain(
            &format!("shank_{side}"),
            &format!("foot_{side}"),
            &format!("ankle_{side}"),
            Vector3::new(0.0, 0.0, -sh),
            &[(&format!("ankle_dorsiflexion_{side}"), -y, [-40.0, 30.0]), (&format!("subtalar_inversion_{side}"), -x * s, [-20.0, 20.0])],
            m,
            Vector3::new(-0.05 * h.scale + FOOT.com_fraction * ft, 0.0, -0.05 * h.scale),
            i,
        );
        h.b.markers.push((format!("heel_{side}"), format!("foot_{side}"), Vector3::new(-0.05, 0.0, -0.07) * h.scale));
        h.b.markers.push((format!("toe_{side}"), format!("foot_{side}"), Vector3::new(-0.05 * h.scale + ft, 0.0, -0.07 * h.scale)));
        h.b.markers.push((format!("wrist_{side}"), format!("hand_{side}"), Vector3::zeros()));
    }
    h.b.markers.push(("head_top".into(), "head".into(), Vector3::new(0.0, 0.0, hd)));
}

/// The 5-DOF open-chain right arm of Multon et al. 1997 §5 (no closed loop): shoulder flexion,
/// adduction and rotation, elbow flexion, pronation, with the hand fixed to the forearm.
/// Segments, axes, ranges and the shoulder's place are those of [`human40`]'s right arm
/// (de Leva 1996, 75 kg, 1.75 m); the trunk is fixed in ground, standing upright, `z` up, the
/// origin at human40's pelvis origin (the shoulder 0.50 m above it, 0.19 m to the right).
/// Markers: `elbow`, `wrist`, `hand` (the hand's centre of mass).
pub fn arm5() -> Model {
    let (y, z) = (Vector3::y(), Vector3::z());
    let x = Vector3::x();
    let mut h = HumanBuilder { b: ModelBuilder::new("arm5"), mass: 75.0, scale: 1.75 / 1.741 };
    let s = -1.0;
    let shoulder = h.shoulder_height();
    let ua = h.length(&UPPER_ARM);
    let (m, i) = h.inertia(&UPPER_ARM, 2);
    h.chain(
        "ground",
        "upper_arm",
        "shoulder",
        Vector3::new(0.0, s * 0.19 * h.scale, shoulder),
        &[("shoulder_flexion", -y, [-90.0, 180.0]), ("shoulder_adduction", -x * s, [-180.0, 45.0]), ("shoulder_rotation", -z * s, [-90.0, 90.0])],
        m,
        Vector3::new(0.0, 0.0, -UPPER_ARM.com_fraction * ua),
        i,
    );
    let fa = h.length(&FOREARM);
    let (m, i) = h.inertia(&FOREARM, 2);
    h.chain(
        "upper_arm",
        "forearm",
        "elbow",
        Vector3::new(0.0, 0.0, -ua),
        &[("elbow_flexion", -y, [0.0, 150.0]), ("pronation", -z * s, [-90.0, 90.0])],
        m,
        Vector3::new(0.0, 0.0, -FOREARM.com_fraction * fa),
        i,
    );
    let hl = h.length(&HAND);
    let (m, i) = h.inertia(&HAND, 2);
    h.b.bodies.push(BodySpec {
        name: "hand".into(),
        parent: "forearm".into(),
        mass: m,
        com: Vector3::new(0.0, 0.0, -HAND.com_fraction * hl),
        inertia_com: i,
        massless: false,
        joint: JointSpec { name: "wrist".into(), kind: JointKind::Weld, placement: Pose::new(Matrix3::identity(), Vector3::new(0.0, 0.0, -fa)), child_placement: Pose::identity(), coordinates: vec![] },
    });
    h.b.markers.push(("elbow".into(), "forearm".into(), Vector3::zeros()));
    h.b.markers.push(("wrist".into(), "hand".into(), Vector3::zeros()));
    h.b.markers.push(("hand".into(), "hand".into(), Vector3::new(0.0, 0.0, -HAND.com_fraction * hl)));
    h.b.compile().expect("the built-in arm is valid")
}

/// Sterno-clavicular joint centre in the thorax frame (m).
const SC: Vector3<f64> = Vector3::new(0.0075, 0.0028, 0.0257);
/// Acromio-clavicular joint centre relative to SC.
const AC_FROM_SC: Vector3<f64> = Vector3::new(-0.02917, 0.02394, 0.11907);
/// Glenohumeral centre relative to AC.
const GH_FROM_AC: Vector3<f64> = Vector3::new(0.00416, -0.0337, 0.02527);
/// The scapula mesh's trigonum spinae and angulus inferior relative to AC (m).
const SCAPULA_LANDMARKS: [Vector3<f64>; 2] = [Vector3::new(-0.0815, -0.056, -0.0895), Vector3::new(-0.0918, -0.1248, -0.059)];

/// The scapular contact points relative to AC: the landmarks projected radially onto the
/// thorax ellipsoid at the default posture.
fn scapula_contacts() -> [Vector3<f64>; 2] {
    let ac = SC + AC_FROM_SC;
    SCAPULA_LANDMARKS.map(|p| {
        let d = ac + p - THORAX_CENTRE;
        THORAX_CENTRE + d / d.component_div(&THORAX_RADII).norm() - ac
    })
}
/// Thorax ellipsoid centre (thorax frame) and semi-axes along x, y, z (m).
const THORAX_CENTRE: Vector3<f64> = Vector3::new(-0.0178, -0.1854, 0.0);
const THORAX_RADII: Vector3<f64> = Vector3::new(0.0926, 0.2122, 0.1478);

/// The 11-DOF right shoulder-arm of Multon et al. 1997 (thorax, clavicle, scapula, humerus, forearm,
/// hand): sterno-clavicular elevation and protraction (2), acromio-clavicular (3) and
/// glenohumeral (3) rotations, elbow flexion, pronation and wrist flexion; the scapula glides
/// on a thorax ellipsoid through two contact points ([`shoulder11_constraints`], Multon et al. 1997
/// appendix B). The clavicle's spin about its own axis is left out: it carries only the bone's
/// axial inertia (2e-6 kg·m²) and makes the equations stiff.
///
/// Sources (derived by `tools/models/shoulder11.py` from OpenSim's Arm26 model, whose
/// geometry is Holzbaur et al. 2005's): the thorax ellipsoid is a least-squares fit to Arm26's
/// rib-cage mesh; SC and AC are the ends of its clavicle mesh; the contact points are the
/// scapula mesh's trigonum spinae and angulus inferior projected radially onto the ellipsoid;
/// GH is Arm26's shoulder; clavicle and scapula masses and inertias are their closed meshes as
/// uniform bone (1.8 g/cm³, soft tissue left out); the humerus, the elbow centre and axis are
/// Arm26's; Arm26's forearm-hand body is split at the wrist (on its long axis, at the radial
/// styloid's level) with de Leva's (1996) hand mass ratio and segment, keeping the pair's mass
/// and centre of mass (the forearm keeps Arm26's inertia scaled by its mass share). Frame: the thorax (ground), `x` forward, `y` up, `z` to the
/// right, gravity −y. Ranges are physiological bounds chosen for simulation. Markers:
/// `acromion`, `ts`, `ai` (scapula), `elbow`, `wrist`, `hand` (its centre of mass).
pub fn shoulder11() -> Model {
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    let mut b = ModelBuilder::new("shoulder11");
    b.gravity = Vector3::new(0.0, -9.81, 0.0);
    let sym = |m: [[f64; 3]; 3]| Matrix3::new(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]);
    chain(
        &mut b,
        "ground",
        "clavicle",
        "sternoclavicular",
        SC,
        &[("sc_elevation", -x, [-15.0, 45.0]), ("sc_protraction", y, [-30.0, 30.0])],
        0.0361,
        Vector3::new(-0.01224, 0.01056, 0.05404),
        sym([[5.62e-05, 4.4e-06, 1.61e-05], [4.4e-06, 5.91e-05, -1.24e-05], [1.61e-05, -1.24e-05, 1.03e-05]]),
    );
    chain(
        &mut b,
        "clavicle",
        "scapula",
        "acromioclavicular",
        AC_FROM_SC,
        &[("ac_protraction", y, [-30.0, 30.0]), ("ac_lateral_rotation", x, [-30.0, 45.0]), ("ac_tilt", z, [-30.0, 30.0])],
        0.1134,
        Vector3::new(-0.04104, -0.03697, -0.02675),
        sym([[1.889e-4, -6.95e-5, -7.59e-5], [-6.95e-5, 1.749e-4, -4.42e-5], [-7.59e-5, -4.42e-5, 2.049e-4]]),
    );
    chain(
        &mut b,
        "scapula",
        "humerus",
        "glenohumeral",
        GH_FROM_AC,
        &[("shoulder_abduction", -x, [-30.0, 150.0]), ("shoulder_flexion", z, [-60.0, 180.0]), ("shoulder_rotation", y, [-90.0, 90.0])],
        1.864572,
        Vector3::new(0.0, -0.180496, 0.0),
        Matrix3::from_diagonal(&Vector3::new(0.01481, 0.004551, 0.013193)),
    );
    chain(
        &mut b,
        "humerus",
        "forearm",
        "elbow",
        Vector3::new(0.0061, -0.2904, -0.0123),
        &[("elbow_flexion", Vector3::new(0.04940001, 0.03660001, 0.99810825).normalize(), [0.0, 130.0]), ("pronation", y, [-90.0, 90.0])],
        1.11461,
        Vector3::new(0.0, -0.13546, 0.0),
        Matrix3::from_diagonal(&Vector3::new(0.0140068, 0.0011413, 0.0145742)),
    );
    chain(&mut b, "forearm", "hand", "wrist", Vector3::new(0.0, -0.23559, 0.0), &[("wrist_flexion", z, [-70.0, 80.0])], 0.4197, Vector3::new(0.0, -0.0681, 0.0), Matrix3::from_diagonal(&Vector3::new(0.00122991, 0.00050147, 0.00082071)));
    b.markers.push(("acromion".into(), "scapula".into(), Vector3::new(-0.01256, 0.04, 0.17) - SC - AC_FROM_SC));
    b.markers.push(("ts".into(), "scapula".into(), scapula_contacts()[0]));
    b.markers.push(("ai".into(), "scapula".into(), scapula_contacts()[1]));
    b.markers.push(("elbow".into(), "forearm".into(), Vector3::zeros()));
    b.markers.push(("wrist".into(), "hand".into(), Vector3::zeros()));
    b.markers.push(("hand".into(), "hand".into(), Vector3::new(0.0, -0.0681, 0.0)));
    b.compile().expect("the built-in shoulder is valid")
}

/// The scapulothoracic constraints of [`shoulder11`]: its two scapular contact points on the
/// thorax ellipsoid (the model's default posture satisfies them).
pub fn shoulder11_constraints(model: &Model) -> Vec<crate::constraints::Constraint> {
    let Some(scapula) = model.body_id("scapula") else { return vec![] };
    scapula_contacts()
        .iter()
        .map(|p| crate::constraints::Constraint::PointOnEllipsoid { body: scapula, point: *p, center: THORAX_CENTRE, axes: Matrix3::identity(), radii: THORAX_RADII })
        .collect()
}

/// The constraints a built-in model carries (the shoulder's scapulothoracic contact).
pub fn builtin_constraints(model: &Model) -> Vec<crate::constraints::Constraint> {
    match model.name.as_str() {
        "shoulder11" => shoulder11_constraints(model),
        _ => vec![],
    }
}

/// Looks up a built-in model by name (`arm2`, `arm5`, `human40`, `human40_hill` (its
/// muscles dropped), `driver`, `shoulder11`).
pub fn builtin(name: &str) -> Option<Model> {
    match name {
        "arm2" => Some(arm2()),
        "arm5" => Some(arm5()),
        "human40" | "human40_hill" => Some(human40()),
        "driver" => Some(driver()),
        "shoulder11" => Some(shoulder11()),
        _ => None,
    }
}

/// Names of the built-in models with one-line descriptions.
pub const BUILTIN: [(&str, &str); 6] = [
    ("arm2", "Rusta et al. 2023 two-segment sagittal arm (shoulder and elbow flexion), Winter's ratios, 70 kg, 1.70 m"),
    ("arm5", "Multon et al. 1997 5-DOF open-chain right arm (shoulder 3, elbow, pronation; hand fixed), human40's segments"),
    ("human40", "40-DOF human: free pelvis and 34 revolute joints, de Leva (1996) segments, 75 kg, 1.75 m"),
    ("human40_hill", "human40 with 2 × 27 Hill arm muscles (Holzbaur et al. 2005 parameters, Roller et al.'s law); motus-io adds the muscles"),
    ("driver", "Roller et al.'s braking scene: human40_hill and a car (seat, pedals, steering wheel) on a translation joint"),
    ("shoulder11", "Multon et al. 1997 11-DOF right shoulder-arm: clavicle 2, scapula 3 on a thorax ellipsoid, humerus 3, elbow, pronation, wrist (Arm26 geometry)"),
];
