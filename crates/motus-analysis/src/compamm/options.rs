//! What a COMPAMM analysis is given: the model script, the measured points, the conditioning
//! filter, the body mass, gravity, and optionally force plates to compare with or to apply.

use nalgebra::Vector3;
use std::path::PathBuf;

/// The inputs of [`super::Analysis`].
#[derive(Debug, Clone)]
pub struct CompammOptions {
    /// The model script (Rhai).
    pub script: PathBuf,
    /// Measured points (.trc, .c3d markers, or a table with NAME.x/y/z columns).
    pub points: PathBuf,
    /// Low-pass cut-off of the two-pass Butterworth filter (Hz); 0 for none.
    pub cutoff_hz: f64,
    /// Filter order (the COMPAMM paper uses 3).
    pub order: usize,
    /// Results folder.
    pub output: PathBuf,
    /// Simulation step (s); the measured frames' times when absent.
    pub step: Option<f64>,
    /// Body mass (kg), the script's `BODY_MASS`.
    pub mass: f64,
    /// Gravity in the lab frame (m/s²).
    pub gravity: Vector3<f64>,
    /// Measured ground reactions (OpenSim ExternalLoads columns) to compare with.
    pub grf: Option<PathBuf>,
    /// Plates applied to elements: `FORCE_ID=ELEMENT` with [`Self::grf`]; with
    /// [`Self::external_loads`], `BODY=ELEMENT` for each force's OpenSim body.
    pub apply_grf: Vec<String>,
    /// An OpenSim `ExternalLoads` file: its forces are applied to the elements their bodies
    /// map to, and its data file is the plates when [`Self::grf`] is absent.
    pub external_loads: Option<PathBuf>,
    /// Vertical load (N) below which the plates are taken as unloaded: those frames (flight,
    /// off the plates) are left out of the comparison and reported apart.
    pub contact_threshold_n: f64,
    /// The static trial for the script's `calibrate` points, when the script does not name
    /// it with `static_trial(...)` (or to override it).
    pub static_trial: Option<PathBuf>,
    /// Marker renamings `(trial name, script name)`, applied to the movement and static
    /// trials, so that a script written for one marker set reads another.
    pub rename: Vec<(String, String)>,
    /// The part of the trial compared with the plates (s), when not all of it.
    pub time_range: Option<[f64; 2]>,
}
