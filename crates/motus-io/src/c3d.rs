//! C3D motion-capture files through the `c3dio` crate: marker trajectories (converted to
//! metres from `POINT:UNITS`; samples flagged invalid by a negative residual become NaN),
//! analog channels (offset and scale applied) and force-platform geometry.

use crate::table::Table;
use crate::IoError;
use std::path::Path;

/// One force platform's geometry, in the lab frame of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct ForcePlatform {
    /// The four corners (m).
    pub corners: [[f64; 3]; 4],
    /// `FORCE_PLATFORM:ORIGIN`: the sensor origin relative to the plate's surface centre, in
    /// the platform frame (m).
    pub origin: [f64; 3],
    /// The analog channels (1-based, as in the file) of Fx, Fy, Fz, Mx, My, Mz (and more for
    /// some plate types).
    pub channels: Vec<usize>,
    /// `FORCE_PLATFORM:TYPE` (1 to 4; 3 is Kistler's eight-channel platform).
    pub plate_type: u8,
    /// `FORCE_PLATFORM:CAL_MATRIX` of type-4 plates (row-major, output = matrix · channels).
    pub cal_matrix: Option<[[f64; 6]; 6]>,
}

impl ForcePlatform {
    /// The platform frame in the lab: x from corner 2 to corner 1, z normal to the surface
    /// (x × (corner 1 − corner 4)), y = z × x; and the surface centre (mean of the corners).
    fn frame(&self) -> (nalgebra::Matrix3<f64>, nalgebra::Vector3<f64>) {
        let c = self.corners.map(nalgebra::Vector3::from);
        let x = (c[0] - c[1]).normalize();
        let z = x.cross(&(c[0] - c[3])).normalize();
        let y = z.cross(&x);
        (nalgebra::Matrix3::from_columns(&[x, y, z]), (c[0] + c[1] + c[2] + c[3]) / 4.0)
    }
}

/// How a platform's channels give its wrench (`FORCE_PLATFORM:TYPE`).
#[derive(Clone, Copy)]
enum Channels {
    /// Type 1: Fx, Fy, Fz, the centre of pressure (x, y) in the plate frame and the free
    /// moment Tz.
    CentreOfPressure,
    /// Types 2 and 4 (through the calibration matrix): Fx, Fy, Fz, Mx, My, Mz at the sensor
    /// origin.
    Wrench,
    /// Type 3 (Kistler): fx12, fx34, fy14, fy23, fz1 … fz4 from four sensors at (±a, ±b)
    /// (`ORIGIN` x and y).
    Kistler { a: f64, b: f64 },
}

/// Ground reactions of the force platforms of `data` at every analog sample, in the lab frame
/// and SI units, with OpenSim's ExternalLoads column names: `N_ground_force_vx/vy/vz` (N),
/// `N_ground_force_px/py/pz` (centre of pressure, m) and `N_ground_torque_x/y/z` (free
/// moment about the centre of pressure, N·m), `N` the platform number from 1.
///
/// Types 2, 3 and 4 give a force and a moment at the sensor origin: type 2 directly, type 4
/// through its calibration matrix, type 3 (Kistler) from its eight sensor channels as
/// `F = (fx12 + fx34, fy14 + fy23, Σ fzᵢ)`, `Mx = b (fz1 + fz2 − fz3 − fz4)`,
/// `My = a (−fz1 + fz2 + fz3 − fz4)`, `Mz = b (fx34 − fx12) + a (fy14 − fy23)` (Kistler's
/// manual). The moment is moved to the surface (`M + F × r`, `r` the sensor origin below the
/// surface centre: `FORCE_PLATFORM:ORIGIN`, its x and y only for types 2 and 4), the centre
/// of pressure is `(−M_y/F_z, M_x/F_z, 0)` in the plate frame and the free moment
/// `M + F × CoP` (Kwon's and ezc3d's conventions). Type 1 plates give the centre of pressure
/// and the free moment directly. Where `|F_z| < min_vertical_force` the centre of pressure is
/// the surface centre and the torque zero.
pub fn ground_reactions(data: &C3dData, path: &Path, min_vertical_force: f64) -> Result<Table, IoError> {
    let bad = |message: String| IoError::Parse { path: path.to_path_buf(), line: None, message };
    let a = &data.analogs;
    let mut labels = vec![];
    for k in 1..=data.force_platforms.len() {
        labels.extend(["vx", "vy", "vz", "px", "py", "pz"].map(|s| format!("{k}_ground_force_{s}")));
        labels.extend(["x", "y", "z"].map(|s| format!("{k}_ground_torque_{s}")));
    }
    let mut out = Table::new(format!("{} ground reactions", a.name), labels);
    out.in_degrees = Some(false);
    out.metadata = a.metadata.iter().filter(|(k, _)| k == "DataRate").cloned().collect();
    let mut plates = vec![];
    for (k, fp) in data.force_platforms.iter().enumerate() {
        let origin = nalgebra::Vector3::from(fp.origin);
        let cal = match fp.plate_type {
            4 => Some(fp.cal_matrix.ok_or_else(|| bad(format!("force platform {}: type 4 needs FORCE_PLATFORM:CAL_MATRIX", k + 1)))?),
            _ => None,
        };
        let (kind, needed, origin) = match fp.plate_type {
            1 => (Channels::CentreOfPressure, 6, nalgebra::Vector3::zeros()),
            2 | 4 => (Channels::Wrench, 6, origin),
            3 => (Channels::Kistler { a: origin.x.abs(), b: origin.y.abs() }, 8, nalgebra::Vector3::new(0.0, 0.0, origin.z)),
            other => return Err(bad(format!("force platform {}: type {other} is not supported (types 1 to 4 are)", k + 1))),
        };
        if fp.channels.len() < needed {
            return Err(bad(format!("force platform {}: {} channels, a type {} platform has {needed}", k + 1, fp.channels.len(), fp.plate_type)));
        }
        let mut cols = [0usize; 8];
        let mut scale = [1.0; 8];
        for (j, &ch) in fp.channels[..needed].iter().enumerate() {
            if ch == 0 || ch > a.ncols() {
                return Err(bad(format!("force platform {}: channel {ch} does not exist ({} analog channels)", k + 1, a.ncols())));
            }
            cols[j] = ch - 1;
            let is_force = matches!(kind, Channels::Kistler { .. }) || j < 3;
            let is_length = matches!(kind, Channels::CentreOfPressure) && (j == 3 || j == 4);
            let default = if is_force { "N" } else if is_length { "mm" } else { "Nmm" };
            let unit = a.meta(&format!("Units.{}", a.labels[ch - 1])).unwrap_or(default);
            scale[j] = match (unit, is_length) {
                ("N" | "Nm" | "N.m" | "N*m", false) | ("m", true) => 1.0,
                ("Nmm" | "N.mm" | "N*mm", false) | ("mm", true) => 1e-3,
                ("kN", false) => 1e3,
                ("cm", true) => 1e-2,
                (other, _) => {
                    let expected = if is_length { "m, cm or mm" } else { "N, Nm or Nmm" };
                    return Err(bad(format!("force platform {}: channel {ch} is in '{other}', expected {expected}", k + 1)));
                }
            };
        }
        let origin = if origin.z > 0.0 { -origin } else { origin };
        let (rotation, centre) = fp.frame();
        plates.push((kind, needed, cols, scale, origin, rotation, centre, cal));
    }
    let mut row = Vec::with_capacity(out.ncols());
    for r in 0..a.nrows() {
        row.clear();
        for &(kind, needed, cols, scale, origin, rotation, centre, cal) in &plates {
            let mut raw = [0.0; 8];
            for j in 0..needed {
                raw[j] = a.row(r)[cols[j]] * scale[j];
            }
            let f = match (kind, cal) {
                (Channels::Kistler { .. }, _) => nalgebra::Vector3::new(raw[0] + raw[1], raw[2] + raw[3], raw[4] + raw[5] + raw[6] + raw[7]),
                (Channels::Wrench, Some(cal)) => {
                    let v = raw;
                    for (i, x) in raw.iter_mut().take(6).enumerate() {
                        *x = (0..6).map(|j| cal[i][j] * v[j]).sum();
                    }
                    nalgebra::Vector3::new(raw[0], raw[1], raw[2])
                }
                _ => nalgebra::Vector3::new(raw[0], raw[1], raw[2]),
            };
            let (cop, torque) = if f.z.abs() < min_vertical_force {
                (nalgebra::Vector3::zeros(), nalgebra::Vector3::zeros())
            } else if let Channels::CentreOfPressure = kind {
                (nalgebra::Vector3::new(raw[3], raw[4], 0.0), nalgebra::Vector3::new(0.0, 0.0, raw[5]))
            } else {
                let sensor = match kind {
                    Channels::Kistler { a, b } => nalgebra::Vector3::new(
                        b * (raw[4] + raw[5] - raw[6] - raw[7]),
                        a * (-raw[4] + raw[5] + raw[6] - raw[7]),
                        b * (raw[1] - raw[0]) + a * (raw[2] - raw[3]),
                    ),
                    _ => nalgebra::Vector3::new(raw[3], raw[4], raw[5]),
                };
                let m = sensor + f.cross(&origin);
                let cop = nalgebra::Vector3::new(-m.y / f.z, m.x / f.z, 0.0);
                (cop, m + f.cross(&cop))
            };
            let fw = rotation * f;
            let (cop, torque) = (rotation * cop + centre, rotation * torque);
            row.extend(fw.iter().chain(cop.iter()).chain(torque.iter()));
        }
        out.push_row(a.time[r], &row);
    }
    Ok(out)
}

/// The contents of a C3D file.
#[derive(Debug, Clone, PartialEq)]
pub struct C3dData {
    /// Markers as a table with columns `NAME.x`, `NAME.y`, `NAME.z` (m).
    pub markers: Table,
    /// Analog channels (their units as in `ANALOG:UNITS`), at the analog rate.
    pub analogs: Table,
    /// Force platforms.
    pub force_platforms: Vec<ForcePlatform>,
}

fn unit_scale(units: &str) -> f64 {
    match units.trim() {
        "mm" => 1e-3,
        "cm" => 1e-2,
        _ => 1.0,
    }
}

/// Unlinks parameters with an empty dimension (e.g. Vicon's `EVENT:LABELS` of size 32 × 0)
/// from the parameter section: `c3dio` 0.8 rejects them, and they hold no data. Each record's
/// offset field points to the next record, so skipping one only lengthens the previous
/// offset; no bytes move.
fn drop_empty_parameters(bytes: &mut [u8]) {
    let Some(&start_block) = bytes.first() else { return };
    let start = (start_block as usize).saturating_sub(1) * 512;
    let Some(&blocks) = bytes.get(start + 2) else { return };
    let end = (start + blocks as usize * 512).min(bytes.len());
    let little = bytes.get(start + 3) != Some(&86); // 86 = MIPS (big-endian)
    let read16 = |b: &[u8], i: usize| -> Option<i16> {
        let pair = [*b.get(i)?, *b.get(i + 1)?];
        Some(if little { i16::from_le_bytes(pair) } else { i16::from_be_bytes(pair) })
    };
    let mut i = start + 4;
    let mut previous_offset_at: Option<usize> = None;
    while i + 2 <= end {
        let name_len = (bytes[i] as i8).unsigned_abs() as usize;
        let group = bytes[i + 1] as i8;
        if name_len == 0 {
            break;
        }
        let offset_at = i + 2 + name_len;
        let Some(offset) = read16(bytes, offset_at) else { break };
        let next = offset_at as i64 + offset as i64;
        if offset != 0 && next <= i as i64 {
            break;
        }
        if group > 0 {
            let j = offset_at + 2;
            let dims = bytes.get(j + 1).copied().unwrap_or(0) as usize;
            let empty = (0..dims).any(|d| bytes.get(j + 2 + d) == Some(&0));
            if empty {
                if let Some(prev) = previous_offset_at {
                    // The last record ends the chain with offset 0; skipping it makes the
                    // previous record the last.
                    let combined = if offset == 0 { 0 } else { (next - prev as i64) as i16 };
                    let b = if little { combined.to_le_bytes() } else { combined.to_be_bytes() };
                    bytes[prev] = b[0];
                    bytes[prev + 1] = b[1];
                    if offset == 0 {
                        break;
                    }
                    i = next as usize;
                    continue;
                }
            }
        }
        if offset == 0 {
            break;
        }
        previous_offset_at = Some(offset_at);
        i = next as usize;
    }
}

/// Analog labels as OpenSim's Storage can read them back: whitespace inside a label becomes
/// `_` (Storage splits its header on whitespace), and a label made equal to another, or
/// empty, gets its channel number.
fn storage_labels(raw: &[String]) -> Vec<String> {
    let mut out: Vec<String> = vec![];
    for (k, l) in raw.iter().enumerate() {
        let mut label = l.split_whitespace().collect::<Vec<_>>().join("_");
        if label.is_empty() || out.contains(&label) {
            label = format!("{}{}channel_{}", label, if label.is_empty() { "" } else { "_" }, k + 1);
        }
        out.push(label);
    }
    out
}

/// A `c3dio` error in words.
fn describe(e: &c3dio::C3dParseError) -> String {
    use c3dio::C3dParseError as E;
    match e {
        E::ReadError(io) => format!("the file could not be read ({io})"),
        E::InsufficientBlocks(section) => format!("the file ends inside its {section} section: it is truncated or not a C3D file"),
        E::InvalidHeaderStartBlock | E::HeaderNotParsed => "the header is not a C3D header (the first bytes do not point to a parameter section)".into(),
        E::InvalidParameterStartBlock | E::InvalidParametersOffset | E::InvalidNextParameter | E::InvalidParameterData => {
            "the parameter section is corrupt (its records do not chain)".into()
        }
        E::InvalidDataStartBlock => "the header points to a data section outside the file".into(),
        E::InvalidProcessorType => "the processor type (Intel, DEC or MIPS byte order) is not one C3D defines".into(),
        E::MissingGroup(g) | E::GroupNotFound(g) => format!("the parameter group {g} is missing"),
        E::MissingParameter(p) | E::RequiredParameterNotFound(p) => format!("the parameter {p} is missing"),
        E::ParameterNotFound(g, p) => format!("the parameter {g}:{p} is missing"),
        E::NotEnoughData | E::AnalogBytesPerFrameMismatch => "the data section is shorter than the frames the header announces (truncated file)".into(),
        E::NumFramesMismatch(a, b) => format!("the header announces {a} frames but the parameters {b}"),
        E::FrameRateMismatch(a, b) => format!("the header's frame rate {a} Hz differs from POINT:RATE {b} Hz"),
        E::ScaleFactorMismatch(a, b) => format!("the header's scale factor {a} differs from POINT:SCALE {b}"),
        E::AnalogOffsetScaleMismatch | E::InsufficientAnalogOffsets => "ANALOG:OFFSET and ANALOG:SCALE do not cover every analog channel".into(),
        E::InvalidParameterDimensions(p) | E::InvalidParameterType(p) | E::InvalidParameterFormat(p) => format!("the parameter {p} has the wrong size or type"),
        E::InvalidData(_, what) => format!("a parameter holds invalid data ({what})"),
        E::InvalidDataType => "a parameter record has a data type C3D does not define (expected -1 for characters, 1 for bytes, 2 for integers or 4 for reals)".into(),
        other => format!("the file is not a valid C3D file ({other})"),
    }
}

/// Rotates every 3-D quantity of a table written from a C3D file into another lab frame
/// (`rotation` maps the file's axes to the new ones): markers (`NAME.x/.y/.z`) and ground
/// reactions (`N_ground_force_vx/vy/vz`, `N_ground_force_px/py/pz`, `N_ground_torque_x/y/z`).
/// Other columns are left as they are.
pub fn rotate_lab(table: &mut Table, rotation: &nalgebra::Matrix3<f64>) {
    let triples: Vec<[usize; 3]> = table
        .labels
        .iter()
        .enumerate()
        .filter_map(|(c, l)| {
            let stem = l.strip_suffix(".x").map(|s| (s, ".")).or_else(|| l.strip_suffix("_vx").map(|s| (s, "_v"))).or_else(|| l.strip_suffix("_px").map(|s| (s, "_p")));
            let stem = stem.or_else(|| l.strip_suffix("_torque_x").map(|s| (s, "_torque_")));
            let (stem, sep) = stem?;
            let find = |axis: &str| table.column(&format!("{stem}{sep}{axis}"));
            Some([c, find("y")?, find("z")?])
        })
        .collect();
    let n = table.ncols();
    for r in 0..table.nrows() {
        for cols in &triples {
            let v = rotation * nalgebra::Vector3::new(table.data[r * n + cols[0]], table.data[r * n + cols[1]], table.data[r * n + cols[2]]);
            for (k, &c) in cols.iter().enumerate() {
                table.data[r * n + c] = v[k];
            }
        }
    }
}

/// Reads a `.c3d` file.
pub fn read_c3d(path: &Path) -> Result<C3dData, IoError> {
    let bytes = std::fs::read(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    parse_c3d(bytes, path)
}

/// The `(group, parameter)` names of the parameter section, upper-case, after checking that
/// every record lies inside the section as `c3dio` 0.8 walks it (it indexes without bounds
/// checks, and unwraps some parameters it assumes present): from byte 4, each record's
/// offset field pointing to the next, until a record whose group id is 0.
fn parameter_names(bytes: &[u8]) -> Result<Vec<(String, String)>, String> {
    let Some(&start_block) = bytes.first() else { return Ok(vec![]) };
    let start = (start_block as usize).saturating_sub(1) * 512;
    let Some(&blocks) = bytes.get(start + 2) else { return Ok(vec![]) };
    let section = &bytes[start..(start + blocks as usize * 512).min(bytes.len())];
    let little = section.get(3) != Some(&86);
    let corrupt = |k: usize| Err(format!("the parameter section is corrupt: record {k} runs past its end"));
    let (mut groups, mut params) = (std::collections::HashMap::new(), vec![]);
    let (mut i, mut k) = (4usize, 0usize);
    while i + 1 < section.len() {
        let id = section[i + 1] as i8;
        if id == 0 {
            break;
        }
        k += 1;
        if section[i] == 0x80 {
            return Err(format!("the parameter section is corrupt: record {k} has a name length of -128"));
        }
        let n = (section[i] as i8).unsigned_abs() as usize;
        let at = i + 2 + n;
        let Some(pair) = section.get(at..at + 2) else { return corrupt(k) };
        let name = String::from_utf8_lossy(&section[i + 2..at]).to_ascii_uppercase();
        let offset = if little { u16::from_le_bytes([pair[0], pair[1]]) } else { u16::from_be_bytes([pair[0], pair[1]]) } as usize;
        let mut j = at + 2;
        if id > 0 {
            let (Some(&kind), Some(&dims)) = (section.get(j), section.get(j + 1)) else { return corrupt(k) };
            let Some(sizes) = section.get(j + 2..j + 2 + dims as usize) else { return corrupt(k) };
            // Dimensions multiply beyond any file (up to 255^255): an overflow is a corrupt record.
            let Some(data) = sizes.iter().try_fold((kind as i8).unsigned_abs() as usize, |a, &d| a.checked_mul(d as usize)) else { return corrupt(k) };
            j = j.saturating_add(2 + dims as usize).saturating_add(data);
        }
        let Some(&description) = section.get(j) else { return corrupt(k) };
        if j + 1 + description as usize > section.len() {
            return corrupt(k);
        }
        if id < 0 {
            groups.insert(-(id as i16), name);
        } else {
            params.push((id as i16, name));
        }
        i = at + offset;
    }
    Ok(params.into_iter().filter_map(|(g, p)| groups.get(&g).map(|g| (g.clone(), p))).collect())
}

/// Checks the header's section pointers that c3dio does arithmetic on: the parameter
/// section's block number (byte 1, counted from 1) and the data section's (word 9, which must
/// come after the parameter section's first block).
fn check_header(bytes: &[u8]) -> Result<(), String> {
    if bytes.len() < 512 {
        return Ok(());
    }
    let parameters = bytes[0] as usize;
    if parameters == 0 {
        return Err("the header's first byte, the parameter section's block number, is 0 (it counts from 1)".into());
    }
    let little = bytes.get((parameters - 1) * 512 + 3) != Some(&86);
    let data = if little { u16::from_le_bytes([bytes[16], bytes[17]]) } else { u16::from_be_bytes([bytes[16], bytes[17]]) } as usize;
    if data <= parameters {
        return Err(format!("the header puts the data section at block {data}, not after the parameter section at block {parameters}"));
    }
    Ok(())
}

/// Parses the bytes of a `.c3d` file; `path` names it in errors.
pub fn parse_c3d(mut bytes: Vec<u8>, path: &Path) -> Result<C3dData, IoError> {
    drop_empty_parameters(&mut bytes);
    let bad = |message: String| IoError::Parse { path: path.to_path_buf(), line: None, message };
    check_header(&bytes).map_err(|e| bad(format!("cannot read C3D: {e}")))?;
    let names = parameter_names(&bytes).map_err(|e| bad(format!("cannot read C3D: {e}")))?;
    let has = |p: &str| names.iter().any(|(g, n)| g == "FORCE_PLATFORM" && n == p);
    if has("USED") && has("TYPE") && !has("CHANNEL") {
        return Err(bad("cannot read C3D: the force platforms have a FORCE_PLATFORM:TYPE but no FORCE_PLATFORM:CHANNEL".into()));
    }
    let parsed = std::panic::catch_unwind(|| c3dio::C3d::from_bytes(&bytes).map_err(|e| describe(&e)))
        .map_err(|_| bad("cannot read C3D: the file is corrupt".into()))?;
    let c3d = parsed.map_err(|e| bad(format!("cannot read C3D: {e}")))?;
    let p = &c3d.points;
    let units: String = p.units.iter().collect();
    let scale = unit_scale(&units);
    let labels: Vec<String> = p.labels.iter().map(|l| l.trim().to_string()).collect();
    if labels.len() != p.points.cols() && p.points.rows() > 0 {
        return Err(bad(format!("{} point labels for {} points", labels.len(), p.points.cols())));
    }
    if c3d.analog.labels.len() != c3d.analog.analog.cols() && c3d.analog.analog.rows() > 0 {
        return Err(bad(format!("{} analog labels for {} channels", c3d.analog.labels.len(), c3d.analog.analog.cols())));
    }
    let mut markers = Table::new(
        path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
        labels.iter().flat_map(|m| ["x", "y", "z"].map(|a| format!("{m}.{a}"))).collect(),
    );
    markers.metadata = vec![("DataRate".into(), p.frame_rate.to_string()), ("OrigUnits".into(), units.trim().into()), ("Units".into(), "m".into())];
    let rate = f64::from(p.frame_rate);
    let mut row = Vec::with_capacity(markers.ncols());
    for frame in 0..p.points.rows() {
        row.clear();
        for m in 0..p.points.cols() {
            let point = p.points[frame][m];
            for k in 0..3 {
                row.push(if point.residual < 0.0 { f64::NAN } else { f64::from(point.point[k]) * scale });
            }
        }
        let t = if rate > 0.0 { frame as f64 / rate } else { frame as f64 };
        markers.push_row(t, &row);
    }
    let a = &c3d.analog;
    let mut analogs = Table::new(markers.name.clone(), storage_labels(&a.labels));
    analogs.metadata = vec![("DataRate".into(), a.rate.to_string())];
    for (label, unit) in analogs.labels.clone().iter().zip(&a.units) {
        analogs.metadata.push((format!("Units.{label}"), unit.trim().to_string()));
    }
    let arate = f64::from(a.rate);
    for s in 0..a.analog.rows() {
        row.clear();
        row.extend((0..a.analog.cols()).map(|c| a.analog[s][c]));
        analogs.push_row(if arate > 0.0 { s as f64 / arate } else { s as f64 }, &row);
    }
    let force_platforms = c3d
        .forces
        .iter()
        .map(|fp| {
            let c = |k: usize| {
                let v = fp.corners[k];
                [f64::from(v[0]) * scale, f64::from(v[1]) * scale, f64::from(v[2]) * scale]
            };
            let o = &fp.origin;
            ForcePlatform {
                corners: [c(0), c(1), c(2), c(3)],
                origin: [f64::from(o[0]) * scale, f64::from(o[1]) * scale, f64::from(o[2]) * scale],
                channels: fp.channels.iter().map(|&c| c as usize).collect(),
                plate_type: match fp.plate_type {
                    c3dio::ForcePlatformType::Type1 => 1,
                    c3dio::ForcePlatformType::Type2 => 2,
                    c3dio::ForcePlatformType::Type3 => 3,
                    c3dio::ForcePlatformType::Type4 => 4,
                },
                cal_matrix: fp.cal_matrix.map(|m| m.map(|r| r.map(f64::from))),
            }
        })
        .collect();
    Ok(C3dData { markers, analogs, force_platforms })
}
