//! The 27 Hill muscles of each arm of the built-in 40-DOF human, as Roller et al. actuate
//! their digital human's arms (digital human braking, §2.1 and figure 3): 12 about the
//! shoulder, 8 about the elbow, 3 about the forearm's long axis and 4 about the wrist.
//!
//! - **Which 27**: the muscles that move the arm's seven degrees of freedom in Holzbaur et
//!   al. 2005's upper-limb model, one line of action per muscle: the pectoralis major's
//!   sternal and costal parts are merged (PECM2), as are the latissimus dorsi's three parts
//!   (LAT); the extensor carpi radialis brevis and palmaris longus (which duplicate ECRL and
//!   FCR's actions) and the finger and thumb muscles (the human has no fingers) are left out.
//! - **Parameters**: maximum isometric force, optimal fiber length, tendon slack length and
//!   pennation from Holzbaur, Murray & Delp 2005 (Ann. Biomed. Eng. 33:829–840, table 2);
//!   merged parts add their forces and average their lengths and pennations. The force law is Roller et
//!   al.'s ([`crate::force::path_hill`]) with a rigid tendon, and a maximal contraction
//!   velocity of 10 optimal fiber lengths per second.
//! - **Paths**: points placed by Motus on the human's segments from the bony landmarks each
//!   muscle attaches to (origin, insertion, and via points where a muscle runs over a bone),
//!   piecewise linear as in Roller et al.; no wrap surfaces. Because the segments are not
//!   Holzbaur's, each muscle's optimal fiber and tendon slack lengths are scaled by one
//!   common factor so that the fiber is at its optimal length at [`REFERENCE_POSTURE`]; their
//!   ratio stays Holzbaur's (as OpenSim's ScaleTool scales them).
//! - **Points**: in each segment's frame, `(anterior, lateral, superior)` in metres: trunk
//!   points from the shoulder (glenohumeral) centre, upper-arm points from the same centre,
//!   ulna points (on the elbow's link, which does not pronate) and radius points from the
//!   elbow centre, hand points from the wrist. The lateral component is mirrored on the left.
//!
//! Moment arms against published curves (Murray et al. 1995, Kuechle et al. 1997, Ackland et
//! al. 2008, Gonzalez et al. 1997, Haugstvedt et al. 2001) are in this crate's
//! `tests/arm_muscles.rs`; the credits, with the source of every number, are in this crate's
//! `credits/arm_muscles.md`.

use crate::muscle::{Muscle, MuscleCurves, MuscleKind};
use crate::path::{GeometryPath, PathPoint, PointKind};
use crate::Musculoskeletal;
use motus_core::{forward_kinematics_position, Data, Model};
use nalgebra::Vector3;

/// The segment a path point is fixed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Segment {
    /// Thorax, scapula and clavicle (the human's upper trunk).
    Trunk,
    /// Humerus.
    UpperArm,
    /// Ulna: the elbow's link, which flexes but does not pronate.
    Ulna,
    /// Radius: the forearm, which pronates.
    Radius,
    /// Hand.
    Hand,
}

/// One muscle of the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmMuscle {
    /// Holzbaur et al. 2005's abbreviation.
    pub name: &'static str,
    /// The muscle's name in words.
    pub description: &'static str,
    /// Maximum isometric force (N).
    pub max_isometric_force: f64,
    /// Optimal fiber length in Holzbaur's model (m).
    pub optimal_fiber_length: f64,
    /// Tendon slack length in Holzbaur's model (m).
    pub tendon_slack_length: f64,
    /// Pennation at optimal fiber length (degrees).
    pub pennation_deg: f64,
    /// Path points from origin to insertion.
    pub points: &'static [(Segment, [f64; 3])],
}

use Segment::{Hand, Radius, Trunk, Ulna, UpperArm};

/// The arm posture (coordinate suffix without the side, radians) at which every fiber is at
/// its optimal length: the arm 30° forward and 20° out, the elbow at 70°, the forearm half
/// pronated, the wrist straight.
pub const REFERENCE_POSTURE: [(&str, f64); 7] = [
    ("shoulder_flexion", 0.5235987755982988),
    ("shoulder_adduction", -0.3490658503988659),
    ("shoulder_rotation", 0.0),
    ("elbow_flexion", 1.2217304763960306),
    ("pronation", std::f64::consts::FRAC_PI_4),
    ("wrist_flexion", 0.0),
    ("wrist_deviation", 0.0),
];

/// The 27 muscles of one arm.
pub const ARM_MUSCLES: [ArmMuscle; 27] = [
    // shoulder
    ArmMuscle { name: "DELT1", description: "deltoid, anterior part", max_isometric_force: 1142.6, optimal_fiber_length: 0.0976, tendon_slack_length: 0.093, pennation_deg: 22.0, points: &[(Trunk, [0.035, -0.03, 0.035]), (UpperArm, [0.035, 0.015, -0.03]), (UpperArm, [0.01, 0.02, -0.13])] },
    ArmMuscle { name: "DELT2", description: "deltoid, middle part", max_isometric_force: 1142.6, optimal_fiber_length: 0.1078, tendon_slack_length: 0.110, pennation_deg: 15.0, points: &[(Trunk, [0.0, 0.03, 0.04]), (UpperArm, [0.0, 0.04, -0.025]), (UpperArm, [0.005, 0.02, -0.13])] },
    ArmMuscle { name: "DELT3", description: "deltoid, posterior part", max_isometric_force: 259.9, optimal_fiber_length: 0.1367, tendon_slack_length: 0.038, pennation_deg: 18.0, points: &[(Trunk, [-0.045, 0.0, 0.035]), (UpperArm, [-0.035, 0.02, -0.03]), (UpperArm, [0.0, 0.02, -0.13])] },
    ArmMuscle { name: "SUPSP", description: "supraspinatus", max_isometric_force: 487.8, optimal_fiber_length: 0.0682, tendon_slack_length: 0.040, pennation_deg: 7.0, points: &[(Trunk, [-0.04, -0.09, 0.035]), (Trunk, [-0.005, -0.01, 0.035]), (UpperArm, [0.005, 0.02, 0.02])] },
    ArmMuscle { name: "INFSP", description: "infraspinatus", max_isometric_force: 1210.8, optimal_fiber_length: 0.0755, tendon_slack_length: 0.031, pennation_deg: 19.0, points: &[(Trunk, [-0.07, -0.08, -0.03]), (UpperArm, [-0.02, 0.02, 0.0])] },
    ArmMuscle { name: "SUBSC", description: "subscapularis", max_isometric_force: 1377.8, optimal_fiber_length: 0.0873, tendon_slack_length: 0.033, pennation_deg: 20.0, points: &[(Trunk, [-0.05, -0.09, -0.02]), (Trunk, [0.0, -0.045, -0.01]), (UpperArm, [0.02, 0.005, 0.0])] },
    ArmMuscle { name: "TMIN", description: "teres minor", max_isometric_force: 354.3, optimal_fiber_length: 0.0741, tendon_slack_length: 0.0713, pennation_deg: 24.0, points: &[(Trunk, [-0.06, -0.04, -0.06]), (UpperArm, [-0.02, 0.015, -0.015])] },
    ArmMuscle { name: "TMAJ", description: "teres major", max_isometric_force: 425.4, optimal_fiber_length: 0.1624, tendon_slack_length: 0.020, pennation_deg: 16.0, points: &[(Trunk, [-0.07, -0.06, -0.12]), (UpperArm, [-0.01, -0.015, -0.04]), (UpperArm, [0.015, -0.005, -0.05])] },
    ArmMuscle { name: "PECM1", description: "pectoralis major, clavicular part", max_isometric_force: 364.4, optimal_fiber_length: 0.1442, tendon_slack_length: 0.003, pennation_deg: 17.0, points: &[(Trunk, [0.07, -0.13, 0.02]), (UpperArm, [0.015, 0.01, -0.06])] },
    ArmMuscle { name: "PECM2", description: "pectoralis major, sternal and costal parts", max_isometric_force: 906.0, optimal_fiber_length: 0.1385, tendon_slack_length: 0.1105, pennation_deg: 25.5, points: &[(Trunk, [0.10, -0.17, -0.04]), (Trunk, [0.06, -0.05, -0.03]), (UpperArm, [0.015, 0.01, -0.065])] },
    ArmMuscle { name: "LAT", description: "latissimus dorsi (its three parts)", max_isometric_force: 1059.9, optimal_fiber_length: 0.2551, tendon_slack_length: 0.1457, pennation_deg: 21.7, points: &[(Trunk, [-0.10, -0.15, -0.13]), (Trunk, [-0.06, -0.04, -0.10]), (UpperArm, [0.01, -0.005, -0.05])] },
    ArmMuscle { name: "CORB", description: "coracobrachialis", max_isometric_force: 242.5, optimal_fiber_length: 0.0932, tendon_slack_length: 0.097, pennation_deg: 0.0, points: &[(Trunk, [0.03, -0.02, 0.0]), (UpperArm, [0.0, -0.01, -0.14])] },
    // elbow
    ArmMuscle { name: "BIClong", description: "biceps brachii, long head", max_isometric_force: 624.3, optimal_fiber_length: 0.1157, tendon_slack_length: 0.2723, pennation_deg: 0.0, points: &[(Trunk, [0.005, -0.01, 0.025]), (UpperArm, [0.02, 0.0, -0.02]), (UpperArm, [0.03, 0.0, -0.25]), (Radius, [0.005, -0.008, -0.04])] },
    ArmMuscle { name: "BICshort", description: "biceps brachii, short head", max_isometric_force: 435.6, optimal_fiber_length: 0.1321, tendon_slack_length: 0.1923, pennation_deg: 0.0, points: &[(Trunk, [0.04, -0.025, 0.0]), (UpperArm, [0.03, -0.005, -0.25]), (Radius, [0.005, -0.008, -0.04])] },
    ArmMuscle { name: "BRA", description: "brachialis", max_isometric_force: 987.3, optimal_fiber_length: 0.0858, tendon_slack_length: 0.0535, pennation_deg: 0.0, points: &[(UpperArm, [0.01, 0.0, -0.17]), (UpperArm, [0.025, 0.0, -0.26]), (Ulna, [0.01, -0.005, -0.03])] },
    ArmMuscle { name: "BRD", description: "brachioradialis", max_isometric_force: 261.3, optimal_fiber_length: 0.1726, tendon_slack_length: 0.133, pennation_deg: 0.0, points: &[(UpperArm, [0.01, 0.02, -0.22]), (Radius, [0.01, 0.025, -0.25])] },
    ArmMuscle { name: "TRIlong", description: "triceps brachii, long head", max_isometric_force: 798.5, optimal_fiber_length: 0.134, tendon_slack_length: 0.143, pennation_deg: 12.0, points: &[(Trunk, [-0.01, -0.005, -0.03]), (UpperArm, [-0.025, 0.0, -0.26]), (Ulna, [-0.02, -0.005, 0.015])] },
    ArmMuscle { name: "TRIlat", description: "triceps brachii, lateral head", max_isometric_force: 624.3, optimal_fiber_length: 0.1138, tendon_slack_length: 0.098, pennation_deg: 9.0, points: &[(UpperArm, [-0.01, 0.01, -0.06]), (UpperArm, [-0.025, 0.0, -0.26]), (Ulna, [-0.02, -0.005, 0.015])] },
    ArmMuscle { name: "TRImed", description: "triceps brachii, medial head", max_isometric_force: 624.3, optimal_fiber_length: 0.1138, tendon_slack_length: 0.0908, pennation_deg: 9.0, points: &[(UpperArm, [-0.01, -0.01, -0.14]), (UpperArm, [-0.025, 0.0, -0.26]), (Ulna, [-0.02, -0.005, 0.015])] },
    ArmMuscle { name: "ANC", description: "anconeus", max_isometric_force: 350.0, optimal_fiber_length: 0.027, tendon_slack_length: 0.018, pennation_deg: 0.0, points: &[(UpperArm, [-0.02, 0.025, -0.28]), (Ulna, [-0.02, 0.0, -0.03])] },
    // forearm
    ArmMuscle { name: "SUP", description: "supinator", max_isometric_force: 476.0, optimal_fiber_length: 0.033, tendon_slack_length: 0.028, pennation_deg: 0.0, points: &[(Ulna, [-0.01, 0.005, -0.03]), (Radius, [0.01, 0.015, -0.06])] },
    ArmMuscle { name: "PT", description: "pronator teres", max_isometric_force: 557.2, optimal_fiber_length: 0.0492, tendon_slack_length: 0.098, pennation_deg: 10.0, points: &[(UpperArm, [0.0, -0.035, -0.27]), (Radius, [0.018, 0.008, -0.11])] },
    ArmMuscle { name: "PQ", description: "pronator quadratus", max_isometric_force: 284.7, optimal_fiber_length: 0.0282, tendon_slack_length: 0.005, pennation_deg: 10.0, points: &[(Ulna, [0.008, -0.008, -0.23]), (Radius, [0.01, 0.018, -0.23])] },
    // wrist
    ArmMuscle { name: "ECRL", description: "extensor carpi radialis longus", max_isometric_force: 337.3, optimal_fiber_length: 0.081, tendon_slack_length: 0.2241, pennation_deg: 0.0, points: &[(UpperArm, [0.005, 0.025, -0.24]), (Radius, [-0.005, 0.025, -0.24]), (Hand, [-0.01, 0.02, -0.02])] },
    ArmMuscle { name: "ECU", description: "extensor carpi ulnaris", max_isometric_force: 192.9, optimal_fiber_length: 0.0621, tendon_slack_length: 0.2285, pennation_deg: 4.0, points: &[(UpperArm, [-0.005, 0.02, -0.28]), (Radius, [-0.01, -0.02, -0.25]), (Hand, [-0.005, -0.025, -0.02])] },
    ArmMuscle { name: "FCR", description: "flexor carpi radialis", max_isometric_force: 407.9, optimal_fiber_length: 0.0628, tendon_slack_length: 0.244, pennation_deg: 3.0, points: &[(UpperArm, [0.01, -0.03, -0.275]), (Radius, [0.015, 0.01, -0.25]), (Hand, [0.012, 0.015, -0.02])] },
    ArmMuscle { name: "FCU", description: "flexor carpi ulnaris", max_isometric_force: 479.8, optimal_fiber_length: 0.0509, tendon_slack_length: 0.265, pennation_deg: 12.0, points: &[(UpperArm, [0.005, -0.035, -0.28]), (Radius, [0.012, -0.02, -0.25]), (Hand, [0.015, -0.022, -0.01])] },
];

/// Why the arm muscles cannot be added to a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ArmMuscleError {
    /// The model lacks a body or coordinate of the built-in human's arm.
    #[error("the arm muscles need the built-in human's {what} '{name}'")]
    Missing {
        /// Body or coordinate.
        what: &'static str,
        /// Its name.
        name: String,
    },
    /// A path cannot be evaluated.
    #[error(transparent)]
    Path(#[from] crate::PathError),
}

fn segment_body(segment: Segment, side: &str) -> String {
    match segment {
        Trunk => "upper_trunk".into(),
        UpperArm => format!("upper_arm_{side}"),
        Ulna => format!("forearm_{side}_link1"),
        Radius => format!("forearm_{side}"),
        Hand => format!("hand_{side}"),
    }
}

/// `model` (the built-in human, alone or in a scene) with the 27 muscles of each arm,
/// named `NAME_r` and `NAME_l`.
///
/// # Errors
/// A body or arm coordinate of the built-in human is missing.
pub fn with_arm_muscles(model: Model) -> Result<Musculoskeletal, ArmMuscleError> {
    let mut system = Musculoskeletal::from_model(model);
    let mut data = Data::<f64>::new(&system.model);
    for (side, mirror) in [("r", -1.0), ("l", 1.0)] {
        let body = |segment: Segment| {
            let name = segment_body(segment, side);
            system.model.body_id(&name).ok_or(ArmMuscleError::Missing { what: "body", name })
        };
        let (arm, trunk) = (body(UpperArm)?, body(Trunk)?);
        forward_kinematics_position(&system.model, &mut data, &system.model.default_q());
        let shoulder = data.world_from_body[trunk].inverse().transform_point(&data.world_from_body[arm].translation);
        let mut q = system.model.default_q();
        for (coordinate, value) in REFERENCE_POSTURE {
            let name = format!("{coordinate}_{side}");
            let i = system.model.q_index(&name).ok_or(ArmMuscleError::Missing { what: "coordinate", name })?;
            q[i] = value;
        }
        let mut muscles = Vec::with_capacity(ARM_MUSCLES.len());
        for m in &ARM_MUSCLES {
            let mut path = GeometryPath::default();
            for (k, (segment, [a, l, s])) in m.points.iter().enumerate() {
                let mut location = Vector3::new(*a, mirror * l, *s);
                if *segment == Trunk {
                    location += shoulder;
                }
                path.points.push(PathPoint { name: format!("{}_{side}_p{}", m.name, k + 1), body: Some(body(*segment)?), location, kind: PointKind::Fixed });
            }
            let penn = m.pennation_deg.to_radians();
            muscles.push(Muscle {
                name: format!("{}_{side}", m.name),
                kind: MuscleKind::PathHill,
                curves: MuscleCurves::PATH_HILL_DEFAULT,
                source_type: "PathHill".into(),
                path,
                max_isometric_force: m.max_isometric_force,
                optimal_fiber_length: m.optimal_fiber_length,
                tendon_slack_length: m.tendon_slack_length,
                pennation_angle_at_optimal: penn,
                max_contraction_velocity: 10.0,
                activation_time_constant: 0.01,
                deactivation_time_constant: 0.04,
                minimum_activation: 0.0,
                rigid_tendon: true,
            });
        }
        let first = system.muscles.len();
        system.muscles.extend(muscles);
        forward_kinematics_position(&system.model, &mut data, &q);
        let mut entries = Vec::new();
        for m in first..system.muscles.len() {
            let muscle = &system.muscles[m];
            let length = crate::length::path_length(&system, &muscle.name, &muscle.path, &data.world_from_body, &q, &mut entries)?;
            let muscle = &mut system.muscles[m];
            let at_optimal = muscle.optimal_fiber_length * muscle.pennation_angle_at_optimal.cos() + muscle.tendon_slack_length;
            let scale = length / at_optimal;
            muscle.optimal_fiber_length *= scale;
            muscle.tendon_slack_length *= scale;
        }
    }
    Ok(system)
}
