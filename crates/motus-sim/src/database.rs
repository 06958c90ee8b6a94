//! The state database of Multon et al. 1997 (figure 2): every quantity a run records, one
//! named channel with its unit per quantity, sampled at the control instants.
//!
//! Channels hold the values as they are written to files: rotations in degrees (deg, deg/s,
//! deg/s²), translations in metres, torques in N·m or N, muscle quantities in SI units or as
//! fractions. The studio plots them by name, Python reads them by name, and
//! [`StateDatabase::write`] writes the same `.sto` and CSV files the CLI always wrote.

use motus_control::Record;
use motus_core::{CoordinateKind, Model};
use motus_io::results::ResultFile;
use motus_io::table::{csv_to_string, Table};

/// What a channel measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    /// A generalized coordinate (deg or m).
    Coordinate,
    /// A generalized speed (deg/s or m/s).
    Speed,
    /// A generalized acceleration (deg/s² or m/s²).
    Acceleration,
    /// A joint torque or force applied by the controller (N·m or N).
    Torque,
    /// A signal inside the controller (desired angles, integrals, task errors, muscle drive).
    Internal,
    /// A constraint's Lagrange multiplier.
    ConstraintForce,
    /// A muscle quantity computed along the motion (length, speed, activation, force).
    Muscle,
}

/// One recorded quantity.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Channel {
    /// Name, as in the files' column headers (`elbow_flexion`, `elbow_flexion_speed`).
    pub name: String,
    /// Unit of `values` (`deg`, `m/s`, `N·m`, `1` for fractions and counts).
    pub unit: String,
    /// What it measures.
    pub group: Group,
    /// One value per instant of [`StateDatabase::time`].
    pub values: Vec<f64>,
}

/// Named, unit-carrying channels over the control instants of a run.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct StateDatabase {
    /// Control instants (s).
    pub time: Vec<f64>,
    /// Every channel, in the order of the files' columns.
    pub channels: Vec<Channel>,
}

/// Whether each velocity index of `model` is a rotation (degrees in files) or a translation.
pub fn rotational(model: &Model) -> Vec<bool> {
    model.v_names.iter().map(|n| model.coordinates().find(|c| &c.name == n).is_none_or(|c| c.kind == CoordinateKind::Rotational)).collect()
}

fn degrees(x: f64, rotational: bool) -> f64 {
    if rotational {
        x.to_degrees()
    } else {
        x
    }
}

/// The unit a channel name ends with (`_N`, `_N_m`, `_m`, `_m_s`), for muscle and controller
/// signals that carry their unit in their name.
fn unit_from_suffix(name: &str) -> &'static str {
    if name.ends_with("_N_m") {
        "N·m"
    } else if name.ends_with("_m_s") {
        "m/s"
    } else if name.ends_with("_N") {
        "N"
    } else if name.ends_with("_m") {
        "m"
    } else if name.ends_with("_rad2") {
        "rad²"
    } else {
        "1"
    }
}

impl StateDatabase {
    /// The channels of a closed-loop run on `model`: coordinates, speeds, accelerations,
    /// torques, then the controller's internals and the constraint multipliers. Controller
    /// signals indexed by coordinate (`desired_3`, `integral_3`) are named after it and
    /// converted like the coordinate.
    pub fn from_record(model: &Model, record: &Record) -> Self {
        let rot = rotational(model);
        let n = record.time.len();
        let mut channels = vec![];
        let per_coordinate = |suffix: &str, unit: [&str; 2], group: Group, rows: &[Vec<f64>], channels: &mut Vec<Channel>| {
            for (j, name) in model.v_names.iter().enumerate() {
                let convert = group != Group::Torque && rot[j];
                channels.push(Channel {
                    name: format!("{name}{suffix}"),
                    unit: (if rot[j] { unit[0] } else { unit[1] }).to_string(),
                    group,
                    values: rows.iter().map(|r| degrees(r[j], convert)).collect(),
                });
            }
        };
        per_coordinate("", ["deg", "m"], Group::Coordinate, &record.q, &mut channels);
        per_coordinate("_speed", ["deg/s", "m/s"], Group::Speed, &record.v, &mut channels);
        per_coordinate("_acceleration", ["deg/s²", "m/s²"], Group::Acceleration, &record.a, &mut channels);
        per_coordinate("_moment", ["N·m", "N"], Group::Torque, &record.tau, &mut channels);
        for (k, raw) in record.internal_names.iter().enumerate() {
            let indexed = |prefix: &str| raw.strip_prefix(prefix).and_then(|j| j.parse::<usize>().ok()).filter(|j| *j < model.nv);
            let column = || record.internals.iter().map(move |r| r[k]);
            let channel = if let Some(j) = indexed("desired_") {
                let name = &model.v_names[j];
                Channel { name: format!("{name}_desired"), unit: (if rot[j] { "deg" } else { "m" }).into(), group: Group::Internal, values: column().map(|x| degrees(x, rot[j])).collect() }
            } else if let Some(j) = indexed("integral_") {
                let name = &model.v_names[j];
                Channel { name: format!("{name}_error_integral"), unit: (if rot[j] { "deg·s" } else { "m·s" }).into(), group: Group::Internal, values: column().map(|x| degrees(x, rot[j])).collect() }
            } else if raw.starts_with("constraint_") {
                Channel { name: raw.clone(), unit: "N per unit of Φ".into(), group: Group::ConstraintForce, values: column().collect() }
            } else {
                Channel { name: raw.clone(), unit: unit_from_suffix(raw).into(), group: Group::Internal, values: column().collect() }
            };
            channels.push(channel);
        }
        debug_assert!(channels.iter().all(|c| c.values.len() == n));
        Self { time: record.time.clone(), channels }
    }

    /// Adds the columns of `table` (same instants) as channels of `group`, their units read
    /// from their names' suffixes.
    pub fn add_table(&mut self, table: &Table, group: Group) {
        for (c, label) in table.labels.iter().enumerate() {
            self.channels.push(Channel { name: label.clone(), unit: unit_from_suffix(label).into(), group, values: table.column_values(c) });
        }
    }

    /// The channel named `name`.
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// Every channel name, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.channels.iter().map(|c| c.name.as_str())
    }

    /// The channels of `group`.
    pub fn group(&self, group: Group) -> impl Iterator<Item = &Channel> {
        self.channels.iter().filter(move |c| c.group == group)
    }

    /// Number of instants.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The channels of `groups` as one table (`inDegrees=yes` when it holds angles).
    pub fn table(&self, title: &str, groups: &[Group]) -> Table {
        let chosen: Vec<&Channel> = self.channels.iter().filter(|c| groups.contains(&c.group)).collect();
        let mut table = Table::new(title, chosen.iter().map(|c| c.name.clone()).collect());
        table.in_degrees = Some(chosen.iter().any(|c| c.unit.starts_with("deg")) || groups.contains(&Group::Coordinate));
        let mut row = vec![0.0; chosen.len()];
        for (k, &t) in self.time.iter().enumerate() {
            for (x, c) in row.iter_mut().zip(&chosen) {
                *x = c.values[k];
            }
            table.push_row(t, &row);
        }
        table
    }

    /// Coordinates and speeds (`states.sto`, `states.csv`).
    pub fn states(&self) -> Table {
        self.table("Motus experiment states", &[Group::Coordinate, Group::Speed])
    }

    /// Torques (`torques.sto`).
    pub fn torques(&self) -> Table {
        self.table("Motus experiment torques", &[Group::Torque])
    }

    /// Every channel's name, unit, group and file, as CSV (`channels.csv`).
    pub fn channels_csv(&self) -> String {
        let file = |g: Group| match g {
            Group::Coordinate | Group::Speed => "states.sto",
            Group::Acceleration => "accelerations.sto",
            Group::Torque => "torques.sto",
            Group::Internal | Group::ConstraintForce => "internals.sto",
            Group::Muscle => "muscles.sto",
        };
        let mut csv = String::from("channel,unit,group,file\n");
        for c in &self.channels {
            let group = serde_json::to_value(c.group).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default();
            csv.push_str(&format!("{},{},{group},{}\n", c.name, c.unit, file(c.group)));
        }
        csv
    }

    /// The files of the database: `states.sto`, `accelerations.sto`, `torques.sto`,
    /// `internals.sto` (controller signals and constraint multipliers), `states.csv`, and
    /// `channels.csv` (every channel's unit).
    pub fn files(&self) -> Vec<(String, ResultFile)> {
        let states = self.states();
        vec![
            ("states.sto".into(), ResultFile::Text(motus_io::table::storage_to_string(&states))),
            ("accelerations.sto".into(), ResultFile::Table(self.table("Motus experiment accelerations", &[Group::Acceleration]))),
            ("torques.sto".into(), ResultFile::Table(self.torques())),
            ("internals.sto".into(), ResultFile::Table(self.table("Motus controller internals", &[Group::Internal, Group::ConstraintForce]))),
            ("states.csv".into(), ResultFile::Text(csv_to_string(&states))),
            ("channels.csv".into(), ResultFile::Text(self.channels_csv())),
        ]
    }
}
