//! Segment inertia parameters of young adults: Zatsiorsky and Seluyanov's gamma-ray scanning
//! data as adjusted by de Leva (1996, J. Biomech. 29(9):1223-1230, table 4) to joint centres
//! and common landmarks. Each segment runs from an origin to an other endpoint; its mass is a
//! fraction of the body mass, its centre of mass lies on the line between the endpoints at a
//! fraction of the length from the origin, and its radii of gyration (sagittal, transverse,
//! longitudinal) are fractions of the length.

/// One segment's parameters for one sex, as fractions (de Leva's percentages / 100).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentInertia {
    /// Origin landmark (de Leva's abbreviation, e.g. `HJC`).
    pub origin: &'static str,
    /// Other endpoint (e.g. `KJC`).
    pub other: &'static str,
    /// Mass / body mass.
    pub mass: f64,
    /// Centre of mass: distance from the origin / length.
    pub com: f64,
    /// Radius of gyration about the sagittal axis / length.
    pub r_sagittal: f64,
    /// Radius of gyration about the transverse axis / length.
    pub r_transverse: f64,
    /// Radius of gyration about the long axis / length.
    pub r_longitudinal: f64,
}

/// Sex of the sample a table row comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sex {
    /// de Leva's female sample.
    Female,
    /// de Leva's male sample.
    Male,
}

/// (name, origin, other, female [mass, com, r_sag, r_trans, r_long] %, male %).
type Row = (&'static str, &'static str, &'static str, [f64; 5], [f64; 5]);

/// de Leva (1996) table 4.
const TABLE: [Row; 12] = [
    ("head", "VERT", "CERV", [6.68, 48.41, 27.1, 29.5, 26.1], [6.94, 50.02, 30.3, 31.5, 26.1]),
    ("trunk", "CERV", "MIDH", [42.57, 49.64, 30.7, 29.2, 14.7], [43.46, 51.38, 32.8, 30.6, 16.9]),
    ("upper_trunk", "CERV", "XYPH", [15.45, 50.50, 46.6, 31.4, 44.9], [15.96, 50.66, 50.5, 32.0, 46.5]),
    ("middle_trunk", "XYPH", "OMPH", [14.65, 45.12, 43.3, 35.4, 41.5], [16.33, 45.02, 48.2, 38.3, 46.8]),
    ("lower_trunk", "OMPH", "MIDH", [12.47, 49.20, 43.3, 40.2, 44.4], [11.17, 61.15, 61.5, 55.1, 58.7]),
    ("upper_arm", "SJC", "EJC", [2.55, 57.54, 27.8, 26.0, 14.8], [2.71, 57.72, 28.5, 26.9, 15.8]),
    ("forearm", "EJC", "WJC", [1.38, 45.59, 26.1, 25.7, 9.4], [1.62, 45.74, 27.6, 26.5, 12.1]),
    ("hand", "WJC", "MET3", [0.56, 74.74, 53.1, 45.4, 33.5], [0.61, 79.00, 62.8, 51.3, 40.1]),
    ("thigh", "HJC", "KJC", [14.78, 36.12, 36.9, 36.4, 16.2], [14.16, 40.95, 32.9, 32.9, 14.9]),
    ("shank", "KJC", "AJC", [4.81, 43.52, 26.7, 26.3, 9.2], [4.33, 43.95, 25.1, 24.6, 10.2]),
    ("shank_lmal", "KJC", "LMAL", [4.81, 44.16, 27.1, 26.7, 9.3], [4.33, 44.59, 25.5, 24.9, 10.3]),
    ("foot", "HEEL", "TTIP", [1.29, 40.14, 29.9, 27.9, 13.9], [1.37, 44.15, 25.7, 24.5, 12.4]),
];

/// The segments of the table, with their endpoints.
pub fn segments() -> impl Iterator<Item = (&'static str, &'static str, &'static str)> {
    TABLE.iter().map(|(n, o, e, _, _)| (*n, *o, *e))
}

/// The parameters of `segment` (a name of [`segments`]) for `sex`.
pub fn de_leva(segment: &str, sex: Sex) -> Option<SegmentInertia> {
    let (_, origin, other, female, male) = TABLE.iter().find(|(n, ..)| *n == segment)?;
    let p = if sex == Sex::Female { female } else { male };
    Some(SegmentInertia { origin, other, mass: p[0] / 100.0, com: p[1] / 100.0, r_sagittal: p[2] / 100.0, r_transverse: p[3] / 100.0, r_longitudinal: p[4] / 100.0 })
}
