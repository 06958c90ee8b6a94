//! The medical movement vocabulary and the per-model tables that map body parts and movements
//! to coordinates and directions.

use crate::fuzzy::{Fuzzy, Term};

/// An anatomical movement (one direction of a pair).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Movement {
    /// Flexion (its opposite: extension).
    Flexion,
    /// Extension.
    Extension,
    /// Abduction (its opposite: adduction).
    Abduction,
    /// Adduction.
    Adduction,
    /// Internal rotation (its opposite: external rotation).
    InternalRotation,
    /// External rotation.
    ExternalRotation,
    /// Pronation (its opposite: supination).
    Pronation,
    /// Supination.
    Supination,
    /// Elevation (its opposite: depression); "raise".
    Elevation,
    /// Depression; "lower".
    Depression,
    /// Protraction (its opposite: retraction).
    Protraction,
    /// Retraction.
    Retraction,
    /// Dorsiflexion (its opposite: plantarflexion).
    Dorsiflexion,
    /// Plantarflexion.
    Plantarflexion,
    /// Inversion (its opposite: eversion).
    Inversion,
    /// Eversion.
    Eversion,
}

impl Movement {
    /// The movement a pair's positive direction names, and the sign of this one (+1, −1).
    pub fn canonical(self) -> (Movement, f64) {
        use Movement::*;
        match self {
            Flexion | Abduction | InternalRotation | Pronation | Elevation | Protraction | Dorsiflexion | Inversion => (self, 1.0),
            Extension => (Flexion, -1.0),
            Adduction => (Abduction, -1.0),
            ExternalRotation => (InternalRotation, -1.0),
            Supination => (Pronation, -1.0),
            Depression => (Elevation, -1.0),
            Retraction => (Protraction, -1.0),
            Plantarflexion => (Dorsiflexion, -1.0),
            Eversion => (Inversion, -1.0),
        }
    }

    /// The other movement of the pair (extension for flexion, ...).
    pub fn opposite(self) -> Movement {
        use Movement::*;
        match self {
            Flexion => Extension,
            Extension => Flexion,
            Abduction => Adduction,
            Adduction => Abduction,
            InternalRotation => ExternalRotation,
            ExternalRotation => InternalRotation,
            Pronation => Supination,
            Supination => Pronation,
            Elevation => Depression,
            Depression => Elevation,
            Protraction => Retraction,
            Retraction => Protraction,
            Dorsiflexion => Plantarflexion,
            Plantarflexion => Dorsiflexion,
            Inversion => Eversion,
            Eversion => Inversion,
        }
    }

    /// The English noun.
    pub fn noun(self) -> &'static str {
        use Movement::*;
        match self {
            Flexion => "flexion",
            Extension => "extension",
            Abduction => "abduction",
            Adduction => "adduction",
            InternalRotation => "internal rotation",
            ExternalRotation => "external rotation",
            Pronation => "pronation",
            Supination => "supination",
            Elevation => "elevation",
            Depression => "depression",
            Protraction => "protraction",
            Retraction => "retraction",
            Dorsiflexion => "dorsiflexion",
            Plantarflexion => "plantarflexion",
            Inversion => "inversion",
            Eversion => "eversion",
        }
    }
}

/// Verbs (imperative), nouns and past participles of the movements.
pub const MOVEMENT_WORDS: &[(&str, Movement)] = &[
    ("flex", Movement::Flexion),
    ("bend", Movement::Flexion),
    ("flexion", Movement::Flexion),
    ("flexed", Movement::Flexion),
    ("extend", Movement::Extension),
    ("straighten", Movement::Extension),
    ("extension", Movement::Extension),
    ("extended", Movement::Extension),
    ("abduct", Movement::Abduction),
    ("abduction", Movement::Abduction),
    ("abducted", Movement::Abduction),
    ("adduct", Movement::Adduction),
    ("adduction", Movement::Adduction),
    ("adducted", Movement::Adduction),
    ("pronate", Movement::Pronation),
    ("pronation", Movement::Pronation),
    ("pronated", Movement::Pronation),
    ("supinate", Movement::Supination),
    ("supination", Movement::Supination),
    ("supinated", Movement::Supination),
    ("elevate", Movement::Elevation),
    ("elevation", Movement::Elevation),
    ("elevated", Movement::Elevation),
    ("raise", Movement::Elevation),
    ("lift", Movement::Elevation),
    ("raised", Movement::Elevation),
    ("depress", Movement::Depression),
    ("depression", Movement::Depression),
    ("depressed", Movement::Depression),
    ("lower", Movement::Depression),
    ("lowered", Movement::Depression),
    ("protract", Movement::Protraction),
    ("protraction", Movement::Protraction),
    ("protracted", Movement::Protraction),
    ("retract", Movement::Retraction),
    ("retraction", Movement::Retraction),
    ("retracted", Movement::Retraction),
    ("dorsiflex", Movement::Dorsiflexion),
    ("dorsiflexion", Movement::Dorsiflexion),
    ("dorsiflexed", Movement::Dorsiflexion),
    ("plantarflex", Movement::Plantarflexion),
    ("plantarflexion", Movement::Plantarflexion),
    ("plantarflexed", Movement::Plantarflexion),
    ("invert", Movement::Inversion),
    ("inversion", Movement::Inversion),
    ("inverted", Movement::Inversion),
    ("evert", Movement::Eversion),
    ("eversion", Movement::Eversion),
    ("everted", Movement::Eversion),
];

/// Body parts the tables know.
pub const BODY_PARTS: &[&str] = &["arm", "shoulder", "clavicle", "scapula", "elbow", "forearm", "wrist", "hand", "hip", "thigh", "knee", "leg", "ankle", "foot", "trunk", "back", "neck", "head"];

/// Amplitude words and the fuzzy term they name.
pub const AMPLITUDE_WORDS: &[(&str, &str)] =
    &[("slightly", "slightly"), ("moderately", "moderately"), ("strongly", "strongly"), ("completely", "completely"), ("fully", "completely"), ("maximally", "completely")];

/// Speed words and the fuzzy term they name.
pub const SPEED_WORDS: &[(&str, &str)] = &[("slowly", "slowly"), ("normally", "normally"), ("rapidly", "rapidly"), ("quickly", "rapidly"), ("fast", "rapidly")];

/// Words that carry no meaning in an order.
pub const FILLER_WORDS: &[&str] = &["the", "a", "his", "her", "your", "my", "its", "please", "and", "then", "of", "to", "position", "point", "in", "at", "degrees", "degree", "deg", "radians", "rad", "is", "what", "how", "much", "angle", "move", "bring", "place", "put", "rotate", "rotation", "internally", "externally", "internal", "external", "inward", "outward", "left", "right", "by", "up", "down", "now", "ground", "frame", "world", "laboratory", "lab"];

/// One table row: a body part (and side) and a movement pair's positive direction map to a
/// coordinate and the sign of that direction in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Body part names that select this row.
    pub parts: Vec<&'static str>,
    /// Side (`Some('r')`, `Some('l')`) for models with two sides.
    pub side: Option<char>,
    /// The pair's positive movement.
    pub movement: Movement,
    /// Coordinate name.
    pub coordinate: String,
    /// +1 when the coordinate grows in that movement.
    pub sign: f64,
}

/// The fuzzy sets and speed ranges the planner uses; a vocabulary file may tune them.
#[derive(Debug, Clone, PartialEq)]
pub struct Tuning {
    /// Amplitude terms (fraction of the way to the range limit).
    pub amplitude: Fuzzy,
    /// Speed terms (fraction of the speed range).
    pub speed: Fuzzy,
    /// Peak angular speed at speed 0 and 1 (°/s).
    pub angular_speed_deg_s: [f64; 2],
    /// Peak linear speed at speed 0 and 1 (m/s).
    pub linear_speed_m_s: [f64; 2],
}

impl Default for Tuning {
    fn default() -> Self {
        Self { amplitude: Fuzzy::amplitude(), speed: Fuzzy::speed(), angular_speed_deg_s: [30.0, 300.0], linear_speed_m_s: [0.1, 1.0] }
    }
}

/// Body parts and movements of one model, plus the markers that Cartesian orders move.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BodyTable {
    /// Rows.
    pub entries: Vec<Entry>,
    /// (body part, side, marker name).
    pub markers: Vec<(&'static str, Option<char>, String)>,
    /// Fuzzy sets and speed ranges.
    pub tuning: Tuning,
    /// The side of a one-sided model's rows (the built-in arms and Arm26 are right arms);
    /// `None` for models whose rows name their side, or a midline model.
    pub side: Option<char>,
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct VocabularyFile {
    #[serde(default)]
    joint: Vec<JointWord>,
    #[serde(default)]
    point: Vec<PointWord>,
    fuzzy: Option<FuzzyFile>,
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct JointWord {
    parts: Vec<String>,
    side: Option<String>,
    movement: String,
    coordinate: String,
    #[serde(default = "plus")]
    sign: f64,
}

fn plus() -> f64 {
    1.0
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PointWord {
    part: String,
    side: Option<String>,
    marker: String,
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FuzzyFile {
    #[serde(default)]
    amplitude: std::collections::BTreeMap<String, [f64; 3]>,
    #[serde(default)]
    speed: std::collections::BTreeMap<String, [f64; 3]>,
    angular_speed_deg_s: Option<[f64; 2]>,
    linear_speed_m_s: Option<[f64; 2]>,
}

const ARM: &[&str] = &["arm", "shoulder"];

impl BodyTable {
    /// The built-in table for a model (by its name): `arm2`, `arm5`, `shoulder11`, `human40`,
    /// `arm26`.
    pub fn builtin(model: &str) -> Option<Self> {
        let e = |parts: &'static [&'static str], side: Option<char>, movement: Movement, coordinate: String, sign: f64| Entry { parts: parts.to_vec(), side, movement, coordinate, sign };
        let mut t = BodyTable::default();
        match model {
            "arm2" => {
                t.side = Some('r');
                t.entries.push(e(ARM, None, Movement::Flexion, "shoulder_flexion".into(), 1.0));
                t.entries.push(e(ARM, None, Movement::Elevation, "shoulder_flexion".into(), 1.0));
                t.entries.push(e(&["elbow", "forearm"], None, Movement::Flexion, "elbow_flexion".into(), 1.0));
                t.markers.push(("hand", None, "hand".into()));
                t.markers.push(("wrist", None, "hand".into()));
                t.markers.push(("elbow", None, "elbow".into()));
            }
            "arm5" => {
                t.side = Some('r');
                t.entries.push(e(ARM, None, Movement::Flexion, "shoulder_flexion".into(), 1.0));
                t.entries.push(e(ARM, None, Movement::Elevation, "shoulder_flexion".into(), 1.0));
                t.entries.push(e(ARM, None, Movement::Abduction, "shoulder_adduction".into(), -1.0));
                t.entries.push(e(ARM, None, Movement::InternalRotation, "shoulder_rotation".into(), 1.0));
                t.entries.push(e(&["elbow"], None, Movement::Flexion, "elbow_flexion".into(), 1.0));
                t.entries.push(e(&["forearm", "hand"], None, Movement::Pronation, "pronation".into(), 1.0));
                for (part, marker) in [("wrist", "wrist"), ("hand", "hand"), ("elbow", "elbow")] {
                    t.markers.push((part, None, marker.into()));
                }
            }
            "shoulder11" => {
                t.side = Some('r');
                t.entries.push(e(ARM, None, Movement::Flexion, "shoulder_flexion".into(), 1.0));
                t.entries.push(e(&["arm"], None, Movement::Elevation, "shoulder_flexion".into(), 1.0));
                t.entries.push(e(ARM, None, Movement::Abduction, "shoulder_abduction".into(), 1.0));
                t.entries.push(e(ARM, None, Movement::InternalRotation, "shoulder_rotation".into(), 1.0));
                t.entries.push(e(&["shoulder", "clavicle", "scapula"], None, Movement::Elevation, "sc_elevation".into(), 1.0));
                t.entries.push(e(&["shoulder", "clavicle"], None, Movement::Protraction, "sc_protraction".into(), 1.0));
                t.entries.push(e(&["scapula"], None, Movement::Protraction, "ac_protraction".into(), 1.0));
                t.entries.push(e(&["elbow"], None, Movement::Flexion, "elbow_flexion".into(), 1.0));
                t.entries.push(e(&["forearm"], None, Movement::Pronation, "pronation".into(), 1.0));
                t.entries.push(e(&["wrist", "hand"], None, Movement::Flexion, "wrist_flexion".into(), 1.0));
                for (part, marker) in [("wrist", "wrist"), ("hand", "hand"), ("elbow", "elbow")] {
                    t.markers.push((part, None, marker.into()));
                }
            }
            "arm26" => {
                t.side = Some('r');
                t.entries.push(e(ARM, None, Movement::Flexion, "r_shoulder_elev".into(), 1.0));
                t.entries.push(e(ARM, None, Movement::Elevation, "r_shoulder_elev".into(), 1.0));
                t.entries.push(e(&["elbow", "forearm"], None, Movement::Flexion, "r_elbow_flex".into(), 1.0));
            }
            "human40" => {
                for side in ['r', 'l'] {
                    let c = |n: &str| format!("{n}_{side}");
                    let s = Some(side);
                    t.entries.push(e(ARM, s, Movement::Flexion, c("shoulder_flexion"), 1.0));
                    t.entries.push(e(ARM, s, Movement::Elevation, c("shoulder_flexion"), 1.0));
                    t.entries.push(e(ARM, s, Movement::Abduction, c("shoulder_adduction"), -1.0));
                    t.entries.push(e(ARM, s, Movement::InternalRotation, c("shoulder_rotation"), 1.0));
                    t.entries.push(e(&["elbow"], s, Movement::Flexion, c("elbow_flexion"), 1.0));
                    t.entries.push(e(&["forearm"], s, Movement::Pronation, c("pronation"), 1.0));
                    t.entries.push(e(&["wrist", "hand"], s, Movement::Flexion, c("wrist_flexion"), 1.0));
                    t.entries.push(e(&["hip", "thigh", "leg"], s, Movement::Flexion, c("hip_flexion"), 1.0));
                    t.entries.push(e(&["hip", "thigh", "leg"], s, Movement::Abduction, c("hip_adduction"), -1.0));
                    t.entries.push(e(&["hip", "thigh", "leg"], s, Movement::InternalRotation, c("hip_rotation"), 1.0));
                    t.entries.push(e(&["knee"], s, Movement::Flexion, c("knee_flexion"), 1.0));
                    t.entries.push(e(&["ankle", "foot"], s, Movement::Dorsiflexion, c("ankle_dorsiflexion"), 1.0));
                    t.entries.push(e(&["ankle", "foot"], s, Movement::Inversion, c("subtalar_inversion"), 1.0));
                    t.markers.push(("wrist", s, c("wrist")));
                    t.markers.push(("hand", s, c("wrist")));
                }
                t.entries.push(e(&["trunk", "back"], None, Movement::Flexion, "lumbar_extension".into(), -1.0));
                t.entries.push(e(&["neck", "head"], None, Movement::Flexion, "neck_extension".into(), -1.0));
            }
            _ => return None,
        }
        Some(t)
    }

    /// The table for `model`: a built-in one by model name, else one built from OpenSim's
    /// gait-model coordinate names (Gait2354, Gait10dof18musc, Rajagopal2016: `hip_flexion_r`,
    /// `knee_angle_r`, `ankle_angle_r`, `lumbar_extension`, `arm_flex_r`, `elbow_flex_r`, ...),
    /// each direction taken from the coordinate's range where models differ (the knee flexes
    /// toward its larger limit).
    pub fn for_model(model: &motus_core::Model) -> Option<Self> {
        if let Some(t) = Self::builtin(&model.name.to_lowercase()) {
            return Some(t);
        }
        let mut t = BodyTable::default();
        let has = |n: &str| model.coordinates().find(|c| c.name == n).map(|c| c.range);
        let e = |parts: &'static [&'static str], side: Option<char>, movement: Movement, coordinate: String, sign: f64| Entry { parts: parts.to_vec(), side, movement, coordinate, sign };
        for side in ['r', 'l'] {
            let s = Some(side);
            let rows: [(&'static [&'static str], Movement, &str, f64); 13] = [
                (&["hip", "thigh", "leg"], Movement::Flexion, "hip_flexion", 1.0),
                (&["hip", "thigh", "leg"], Movement::Elevation, "hip_flexion", 1.0),
                (&["arm", "shoulder"], Movement::Elevation, "arm_flex", 1.0),
                (&["hip", "thigh", "leg"], Movement::Abduction, "hip_adduction", -1.0),
                (&["hip", "thigh", "leg"], Movement::InternalRotation, "hip_rotation", 1.0),
                (&["knee"], Movement::Flexion, "knee_angle", 0.0),
                (&["ankle", "foot"], Movement::Dorsiflexion, "ankle_angle", 1.0),
                (&["ankle", "foot"], Movement::Inversion, "subtalar_angle", 1.0),
                (&["arm", "shoulder"], Movement::Flexion, "arm_flex", 1.0),
                (&["arm", "shoulder"], Movement::Abduction, "arm_add", -1.0),
                (&["arm", "shoulder"], Movement::InternalRotation, "arm_rot", 1.0),
                (&["elbow"], Movement::Flexion, "elbow_flex", 1.0),
                (&["forearm"], Movement::Pronation, "pro_sup", 1.0),
            ];
            for (parts, movement, base, sign) in rows {
                let name = format!("{base}_{side}");
                if let Some(range) = has(&name) {
                    let sign = if sign == 0.0 { if range[1].abs() >= range[0].abs() { 1.0 } else { -1.0 } } else { sign };
                    t.entries.push(e(parts, s, movement, name, sign));
                }
            }
        }
        if has("lumbar_extension").is_some() {
            t.entries.push(e(&["trunk", "back"], None, Movement::Flexion, "lumbar_extension".into(), -1.0));
        }
        (!t.entries.is_empty()).then_some(t)
    }

    /// Adds the rows, points and fuzzy tuning of a vocabulary in TOML: the `[vocabulary]`
    /// section of a Motus model file, or a file holding only that section's content.
    /// New rows come before the table's own, so they override them.
    ///
    /// ```toml
    /// [[vocabulary.joint]]
    /// parts = ["elbow", "forearm"]
    /// movement = "flexion"          # the pair's direction the sign refers to
    /// coordinate = "r_elbow_flex"
    /// sign = 1
    /// [[vocabulary.point]]
    /// part = "wrist"
    /// marker = "r_radius_styloid"
    /// [vocabulary.fuzzy]
    /// amplitude = { slightly = [0.0, 0.1, 0.25] }
    /// angular_speed_deg_s = [20, 250]
    /// ```
    pub fn extend_from_toml(&mut self, text: &str) -> Result<(), String> {
        let value: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
        let section = match value.get("vocabulary") {
            Some(v) => v.clone(),
            None if value.keys().any(|k| k == "name" || k == "bodies") => return Ok(()),
            None => toml::Value::Table(value),
        };
        let file: VocabularyFile = section.try_into().map_err(|e: toml::de::Error| format!("vocabulary: {e}"))?;
        let part = |p: &str| BODY_PARTS.iter().find(|b| **b == p).copied().ok_or_else(|| format!("vocabulary: unknown body part '{p}' (known: {})", BODY_PARTS.join(", ")));
        let side = |s: &Option<String>| -> Result<Option<char>, String> {
            match s.as_deref() {
                None => Ok(None),
                Some("r" | "right") => Ok(Some('r')),
                Some("l" | "left") => Ok(Some('l')),
                Some(other) => Err(format!("vocabulary: side '{other}' must be left or right")),
            }
        };
        let mut rows = vec![];
        for j in &file.joint {
            let movement = MOVEMENT_WORDS.iter().find(|(w, _)| *w == j.movement).map(|(_, m)| *m).ok_or_else(|| format!("vocabulary: unknown movement '{}'", j.movement))?;
            let (canonical, flip) = movement.canonical();
            let parts = j.parts.iter().map(|p| part(p)).collect::<Result<Vec<_>, _>>()?;
            rows.push(Entry { parts, side: side(&j.side)?, movement: canonical, coordinate: j.coordinate.clone(), sign: j.sign * flip });
        }
        rows.append(&mut self.entries);
        self.entries = rows;
        for p in &file.point {
            self.markers.insert(0, (part(&p.part)?, side(&p.side)?, p.marker.clone()));
        }
        if let Some(f) = file.fuzzy {
            for (set, terms) in [(&mut self.tuning.amplitude, &f.amplitude), (&mut self.tuning.speed, &f.speed)] {
                for (name, tri) in terms {
                    let slot = set.terms.iter_mut().find(|(n, _)| n == name).ok_or_else(|| format!("vocabulary: unknown fuzzy term '{name}'"))?;
                    if !(tri[0] <= tri[1] && tri[1] <= tri[2]) {
                        return Err(format!("vocabulary: term '{name}' needs a ≤ b ≤ c, got {tri:?}"));
                    }
                    slot.1 = Term { triangle: *tri };
                }
            }
            if let Some(s) = f.angular_speed_deg_s {
                self.tuning.angular_speed_deg_s = s;
            }
            if let Some(s) = f.linear_speed_m_s {
                self.tuning.linear_speed_m_s = s;
            }
        }
        Ok(())
    }

    /// Whether a row (or point) of side `row` answers for side `said`: the same side; no side
    /// said on a one-sided or midline row, or on the right side; the side of a one-sided model.
    fn side_ok(&self, row: Option<char>, said: Option<char>) -> bool {
        match (row, said) {
            (r, s) if r == s => true,
            (None, None) | (Some('r'), None) => true,
            (None, Some(s)) => self.side.is_none_or(|own| own == s),
            _ => false,
        }
    }

    /// Whether row `e` answers for side `said` (see [`BodyTable::lookup`]).
    pub fn side_matches(&self, e: &Entry, said: Option<char>) -> bool {
        self.side_ok(e.side, said)
    }

    /// The coordinate and sign for a movement of a body part. No side said means the model's
    /// only side, or the right side of a two-sided model; the side of a one-sided model (the
    /// built-in arms are right arms) may be said.
    pub fn lookup(&self, part: &str, side: Option<char>, movement: Movement) -> Option<(String, f64)> {
        let (canonical, sign) = movement.canonical();
        self.entries.iter().find(|e| e.parts.contains(&part) && self.side_ok(e.side, side) && e.movement == canonical).map(|e| (e.coordinate.clone(), sign * e.sign))
    }

    /// Why `lookup` found nothing for `part` on side `side`, when the side is at fault: the
    /// model has only the other side.
    pub fn wrong_side(&self, part: &str, side: Option<char>) -> Option<String> {
        let said = side?;
        let other = self.entries.iter().any(|e| e.parts.contains(&part) && !self.side_ok(e.side, Some(said)));
        let any = self.entries.iter().any(|e| e.parts.contains(&part) && self.side_ok(e.side, Some(said)));
        let name = |c: char| if c == 'r' { "right" } else { "left" };
        (other && !any).then(|| format!("this model has no {} {part}; it has the {} one only", name(said), self.side.map_or(if said == 'r' { "left" } else { "right" }, name)))
    }

    /// The marker a Cartesian order on `part` moves.
    pub fn marker(&self, part: &str, side: Option<char>) -> Option<String> {
        self.markers.iter().find(|(p, s, _)| *p == part && self.side_ok(*s, side)).map(|(_, _, m)| m.clone())
    }
}
