//! Time series tables: OpenSim `.sto` and `.mot` (OpenSim 3 and 4 headers, `inDegrees`),
//! `.trc` marker files (units from the header, converted to metres), `.anc` analog files
//! (EMG), and CSV.
//!
//! A [`Table`] holds a time column and named scalar columns. Marker tables name their
//! columns `MARKER.x`, `MARKER.y`, `MARKER.z` (m); missing marker samples are NaN.
//! Writers produce files OpenSim reads; every write is atomic.

use crate::atomic::write_atomic;
use crate::IoError;
use std::fmt::Write as _;
use std::path::Path;

/// A table of samples over time.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Name (first header line of `.sto`/`.mot`, file name of `.trc`).
    pub name: String,
    /// Column labels, time excluded.
    pub labels: Vec<String>,
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Values, row-major: `data[row * labels.len() + column]`.
    pub data: Vec<f64>,
    /// Whether rotational columns are in degrees (`.sto`/`.mot` `inDegrees`), when stated.
    pub in_degrees: Option<bool>,
    /// Other header entries, in file order (e.g. `DataRate`, `OrigUnits`).
    pub metadata: Vec<(String, String)>,
}

impl Table {
    /// An empty table with these columns.
    pub fn new(name: impl Into<String>, labels: Vec<String>) -> Self {
        Self { name: name.into(), labels, time: vec![], data: vec![], in_degrees: None, metadata: vec![] }
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.time.len()
    }

    /// Number of columns, time excluded.
    pub fn ncols(&self) -> usize {
        self.labels.len()
    }

    /// Appends a row; `values.len()` must equal [`Table::ncols`].
    pub fn push_row(&mut self, time: f64, values: &[f64]) {
        assert_eq!(values.len(), self.ncols(), "row length");
        self.time.push(time);
        self.data.extend_from_slice(values);
    }

    /// The row `r`.
    pub fn row(&self, r: usize) -> &[f64] {
        let n = self.ncols();
        &self.data[r * n..(r + 1) * n]
    }

    /// The index of column `label`.
    pub fn column(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// The values of column `c` over time.
    pub fn column_values(&self, c: usize) -> Vec<f64> {
        (0..self.nrows()).map(|r| self.data[r * self.ncols() + c]).collect()
    }

    /// Marker names of a marker table (columns `NAME.x`, `NAME.y`, `NAME.z`).
    pub fn markers(&self) -> Vec<&str> {
        self.labels.iter().filter_map(|l| l.strip_suffix(".x")).collect()
    }

    /// A header entry.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.metadata.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
}

fn parse_err(path: &Path, line: usize, message: String) -> IoError {
    IoError::Parse { path: path.to_path_buf(), line: Some(line), message }
}

/// Values beyond this magnitude are overflows at the edge of double precision (whose
/// largest value is 1.8e308), not numbers: corrupt data.
const ABSURD: f64 = 1e300;

/// A field: empty or `NaN` is a missing sample; infinite, absurd (beyond ±1e300) or
/// unparsable values are errors naming the line.
fn number(path: &Path, line: usize, field: &str, what: &str) -> Result<f64, IoError> {
    let f = field.trim();
    if f.is_empty() || f.eq_ignore_ascii_case("nan") {
        return Ok(f64::NAN);
    }
    let v = f.parse::<f64>().map_err(|_| parse_err(path, line, format!("{what}: '{f}' is not a number")))?;
    if !v.is_finite() || v.abs() > ABSURD {
        return Err(parse_err(path, line, format!("{what}: '{f}' is not a plausible value (infinite or beyond ±1e300)")));
    }
    Ok(v)
}

/// Checks that a sample time is known and later than the previous one, as OpenSim requires.
fn check_time(path: &Path, line: usize, time: &[f64]) -> Result<(), IoError> {
    let t = time[time.len() - 1];
    if t.is_nan() {
        return Err(parse_err(path, line, "the time is missing".into()));
    }
    if time.len() > 1 && t <= time[time.len() - 2] {
        let verb = if t == time[time.len() - 2] { "repeats" } else { "goes back from" };
        return Err(parse_err(path, line, format!("the time {t} {verb} the previous row's {}: times must increase", time[time.len() - 2])));
    }
    Ok(())
}

/// Checks that no column label appears twice.
fn check_unique(path: &Path, line: usize, names: &[String], what: &str) -> Result<(), IoError> {
    let mut seen = std::collections::HashSet::new();
    match names.iter().find(|n| !seen.insert(n.as_str())) {
        Some(n) => Err(parse_err(path, line, format!("the {what} '{n}' appears twice"))),
        None => Ok(()),
    }
}

/// Reads a `.sto`, `.mot`, `.trc` or `.csv` file by its extension.
pub fn read_table(path: &Path) -> Result<Table, IoError> {
    let text = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("sto") | Some("mot") => parse_storage(&text, path),
        Some("trc") => parse_trc(&text, path, Leniency::Strict),
        Some("csv") => parse_csv(&text, path),
        Some("anc") => parse_anc(&text, path),
        _ => Err(IoError::UnknownFormat { path: path.to_path_buf(), expected: ".sto, .mot, .trc, .anc or .csv" }),
    }
}

/// Parses a Motion Analysis `.anc` analog file (e.g. raw EMG): header `key:\tvalue` pairs,
/// then `Name`, `Rate` and `Range` rows, then a time column and one column per channel.
/// Values are the recorded A/D counts; `Range` (mV full scale) and `BitDepth` are kept in the
/// metadata (`Range.CHANNEL`), and a millivolt value is `count · Range / 2^(BitDepth − 1)`.
pub fn parse_anc(text: &str, path: &Path) -> Result<Table, IoError> {
    let lines: Vec<&str> = text.lines().collect();
    let mut metadata = vec![];
    let mut k = 0;
    while k < lines.len() && !lines[k].starts_with("Name") {
        let fields: Vec<&str> = lines[k].split('\t').map(str::trim).filter(|f| !f.is_empty()).collect();
        for pair in fields.chunks(2) {
            if let [key, value] = pair {
                metadata.push((key.trim_end_matches(':').to_string(), value.to_string()));
            }
        }
        k += 1;
    }
    if k + 2 >= lines.len() || !lines[k + 1].starts_with("Rate") || !lines[k + 2].starts_with("Range") {
        return Err(parse_err(path, (k + 1).min(lines.len()).max(1), "expected the 'Name', 'Rate' and 'Range' rows of an .anc file".into()));
    }
    let row = |line: &str| -> Vec<String> { line.split('\t').skip(1).map(str::trim).filter(|f| !f.is_empty()).map(str::to_string).collect() };
    let names = row(lines[k]);
    let rates = row(lines[k + 1]);
    let ranges = row(lines[k + 2]);
    if rates.len() != names.len() || ranges.len() != names.len() {
        return Err(parse_err(path, k + 2, format!("{} channel names but {} rates and {} ranges", names.len(), rates.len(), ranges.len())));
    }
    if let Some(rate) = rates.first() {
        metadata.push(("DataRate".into(), rate.clone()));
    }
    for (n, r) in names.iter().zip(&ranges) {
        metadata.push((format!("Range.{n}"), r.clone()));
    }
    let mut table = Table { name: path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(), labels: names, time: vec![], data: vec![], in_degrees: None, metadata };
    let n = table.ncols();
    for (j, line) in lines.iter().enumerate().skip(k + 3) {
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.is_empty() {
            continue;
        }
        if fields.len() != n + 1 {
            return Err(parse_err(path, j + 1, format!("expected {} values (time and {n} channels), got {}", n + 1, fields.len())));
        }
        table.time.push(number(path, j + 1, fields[0], "time")?);
        for (c, f) in fields[1..].iter().enumerate() {
            table.data.push(number(path, j + 1, f, &table.labels[c])?);
        }
    }
    Ok(table)
}

/// Parses OpenSim storage text (`.sto`/`.mot`, OpenSim 3 or 4 header up to `endheader`).
pub fn parse_storage(text: &str, path: &Path) -> Result<Table, IoError> {
    let mut lines = text.lines().enumerate();
    let mut name = String::new();
    let mut in_degrees = None;
    let mut metadata = vec![];
    let mut header_rows = None;
    let mut found_end = false;
    for (k, line) in lines.by_ref() {
        let t = line.trim();
        if t == "endheader" {
            found_end = true;
            break;
        }
        if let Some((key, value)) = t.split_once('=') {
            let (key, value) = (key.trim(), value.trim());
            match key {
                "inDegrees" => in_degrees = Some(value.eq_ignore_ascii_case("yes") || value.eq_ignore_ascii_case("true")),
                "nRows" => {
                    header_rows =
                        Some(value.parse::<usize>().map_err(|_| parse_err(path, k + 1, format!("nRows '{value}' is not a count")))?)
                }
                _ => metadata.push((key.to_string(), value.to_string())),
            }
        } else if k == 0 {
            name = t.to_string();
        }
    }
    if !found_end {
        return Err(parse_err(path, text.lines().count().max(1), "no 'endheader' line: not an OpenSim storage file".into()));
    }
    let Some((k, header)) = lines.find(|(_, l)| !l.trim().is_empty()) else {
        return Err(parse_err(path, text.lines().count().max(1), "missing the column labels after 'endheader'".into()));
    };
    let fields: Vec<&str> = if header.contains('\t') { header.split('\t').collect() } else { header.split_whitespace().collect() };
    let labels: Vec<String> = fields.iter().map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect();
    if labels.first().map(|l| l.to_ascii_lowercase()) != Some("time".into()) {
        return Err(parse_err(path, k + 1, format!("the first column must be 'time', got {:?}", labels.first())));
    }
    let mut table = Table { name, labels: labels[1..].to_vec(), time: vec![], data: vec![], in_degrees, metadata };
    check_unique(path, k + 1, &table.labels, "column")?;
    let n = table.ncols();
    for (k, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() != n + 1 {
            return Err(parse_err(path, k + 1, format!("expected {} values (time and {n} columns), got {}", n + 1, fields.len())));
        }
        table.time.push(number(path, k + 1, fields[0], "time")?);
        check_time(path, k + 1, &table.time)?;
        for (c, f) in fields[1..].iter().enumerate() {
            table.data.push(number(path, k + 1, f, &table.labels[c])?);
        }
    }
    if let Some(rows) = header_rows {
        if rows != table.nrows() {
            table.metadata.push(("nRowsInHeader".into(), rows.to_string()));
        }
    }
    Ok(table)
}

/// How a `.trc` reader treats incomplete rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Leniency {
    /// As OpenSim reads: a row with fewer or more fields than the markers' coordinates, or
    /// fewer rows than the header's `NumFrames`, is an error naming the line.
    Strict,
    /// Short rows are padded with missing samples and a frame count that disagrees with
    /// `NumFrames` is accepted.
    Lenient,
}

/// Reads a `.trc` marker file with the given [`Leniency`].
pub fn read_trc(path: &Path, leniency: Leniency) -> Result<Table, IoError> {
    let text = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    parse_trc(&text, path, leniency)
}

/// Parses a `.trc` marker file; coordinates are converted to metres from the header's
/// `Units` (`mm`, `cm` or `m`). Empty fields and `NaN` are missing samples; a marker at
/// exactly (0, 0, 0), how many capture systems write a lost one, is kept as read so that
/// the tools can report it, and taken as missing by inverse kinematics and COMPAMM. Times
/// must increase and marker names be unique.
pub fn parse_trc(text: &str, path: &Path, leniency: Leniency) -> Result<Table, IoError> {
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() < 5 || !lines[0].starts_with("PathFileType") {
        return Err(parse_err(path, 1, "not a .trc file (expected 'PathFileType' on the first line and 5 header lines)".into()));
    }
    let keys: Vec<&str> = lines[1].split_whitespace().collect();
    let values: Vec<&str> = lines[2].split_whitespace().collect();
    let metadata: Vec<(String, String)> =
        keys.iter().zip(&values).filter(|(k, _)| !k.is_empty()).map(|(k, v)| (k.to_string(), v.to_string())).collect();
    let get = |key: &str| metadata.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str());
    let units = get("Units").unwrap_or("m");
    let scale = match units {
        "mm" => 1e-3,
        "cm" => 1e-2,
        "m" => 1.0,
        other => return Err(parse_err(path, 3, format!("Units '{other}' must be mm, cm or m"))),
    };
    let names: Vec<String> = lines[3].split('\t').skip(2).map(str::trim).filter(|s| !s.is_empty()).map(str::to_string).collect();
    if let Some(n) = get("NumMarkers").and_then(|v| v.parse::<usize>().ok()) {
        if n != names.len() {
            return Err(parse_err(path, 4, format!("NumMarkers is {n} but {} marker names are listed", names.len())));
        }
    }
    check_unique(path, 4, &names, "marker name")?;
    let frames = get("NumFrames").and_then(|v| v.parse::<usize>().ok());
    let labels = names.iter().flat_map(|m| ["x", "y", "z"].map(|a| format!("{m}.{a}"))).collect();
    let file_name = path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
    let mut table = Table { name: file_name, labels, time: vec![], data: vec![], in_degrees: None, metadata: vec![] };
    table.metadata = metadata.into_iter().map(|(k, v)| if k == "Units" { ("OrigUnits".into(), v) } else { (k, v) }).collect();
    table.metadata.push(("Units".into(), "m".into()));
    let n = table.ncols();
    table.time.reserve(lines.len().saturating_sub(5));
    table.data.reserve(lines.len().saturating_sub(5) * n);
    for (k, line) in lines.iter().enumerate().skip(5) {
        if line.trim().is_empty() {
            continue;
        }
        let mut fields = line.trim_end_matches('\r').split('\t');
        let (Some(_frame), Some(time)) = (fields.next(), fields.next()) else {
            return Err(parse_err(path, k + 1, "expected a frame number and a time".into()));
        };
        table.time.push(number(path, k + 1, time, "Time")?);
        check_time(path, k + 1, &table.time)?;
        let mut given = 0;
        for (label, field) in table.labels.iter().zip(fields.by_ref()) {
            table.data.push(number(path, k + 1, field, label)? * scale);
            given += 1;
        }
        if given < n {
            if leniency == Leniency::Strict {
                let marker = &names[given / 3];
                return Err(parse_err(
                    path,
                    k + 1,
                    format!("{given} of the {n} marker coordinates (the row stops at {marker}); write missing samples as empty fields between tabs, or read leniently"),
                ));
            }
            table.data.resize(table.data.len() + n - given, f64::NAN);
        }
        if fields.any(|f| !f.trim().is_empty()) {
            return Err(parse_err(path, k + 1, format!("more values than the {} markers' coordinates", n / 3)));
        }
    }
    if let (Some(frames), Leniency::Strict) = (frames, leniency) {
        if frames != table.nrows() {
            return Err(parse_err(
                path,
                lines.len(),
                format!("the header's NumFrames is {frames} but the file has {} frames (truncated?); read leniently to accept it", table.nrows()),
            ));
        }
    }
    Ok(table)
}

/// Parses CSV with a header row whose first column is time.
pub fn parse_csv(text: &str, path: &Path) -> Result<Table, IoError> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else { return Err(parse_err(path, 1, "empty file".into())) };
    let labels: Vec<String> = header.split(',').map(|s| s.trim().trim_matches('"').to_string()).collect();
    let mut table = Table::new(path.file_stem().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(), labels[1..].to_vec());
    let n = table.ncols();
    for (k, line) in lines {
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != n + 1 {
            return Err(parse_err(path, k + 1, format!("expected {} values, got {}", n + 1, fields.len())));
        }
        table.time.push(number(path, k + 1, fields[0], "time")?);
        for (c, f) in fields[1..].iter().enumerate() {
            table.data.push(number(path, k + 1, f, &table.labels[c])?);
        }
    }
    Ok(table)
}

fn fmt(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else {
        format!("{x:.10}")
    }
}

/// OpenSim 4 storage text (`.sto`; also valid as a `.mot`).
pub fn storage_to_string(t: &Table) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{}", if t.name.is_empty() { "motus" } else { &t.name });
    let _ = writeln!(s, "version=1\nnRows={}\nnColumns={}", t.nrows(), t.ncols() + 1);
    let _ = writeln!(s, "inDegrees={}", if t.in_degrees == Some(true) { "yes" } else { "no" });
    for (k, v) in &t.metadata {
        if !matches!(k.as_str(), "version" | "nColumns" | "nRowsInHeader") {
            let _ = writeln!(s, "{k}={v}");
        }
    }
    let _ = writeln!(s, "endheader\ntime\t{}", t.labels.join("\t"));
    for r in 0..t.nrows() {
        let _ = write!(s, "{}", fmt(t.time[r]));
        for x in t.row(r) {
            let _ = write!(s, "\t{}", fmt(*x));
        }
        s.push('\n');
    }
    s
}

/// `.trc` text of a marker table (metres), with the data rate from the `DataRate` entry or
/// the sample times.
pub fn trc_to_string(t: &Table) -> String {
    let markers = t.markers();
    let rate = t.meta("DataRate").map(str::to_string).unwrap_or_else(|| {
        if t.nrows() > 1 {
            format!("{:.6}", (t.nrows() - 1) as f64 / (t.time[t.nrows() - 1] - t.time[0]))
        } else {
            "0".into()
        }
    });
    let mut s = String::new();
    let _ = writeln!(s, "PathFileType\t4\t(X/Y/Z)\t{}", t.name);
    let _ = writeln!(s, "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames");
    let _ = writeln!(s, "{rate}\t{rate}\t{}\t{}\tm\t{rate}\t1\t{}", t.nrows(), markers.len(), t.nrows());
    let _ = writeln!(s, "Frame#\tTime\t{}", markers.iter().map(|m| format!("{m}\t\t")).collect::<String>().trim_end());
    let _ = writeln!(s, "\t\t{}", (1..=markers.len()).map(|k| format!("X{k}\tY{k}\tZ{k}")).collect::<Vec<_>>().join("\t"));
    s.push('\n');
    for r in 0..t.nrows() {
        let _ = write!(s, "{}\t{}", r + 1, fmt(t.time[r]));
        for m in &markers {
            for a in ["x", "y", "z"] {
                let v = t.column(&format!("{m}.{a}")).map_or(f64::NAN, |c| t.row(r)[c]);
                if v.is_nan() {
                    s.push('\t');
                } else {
                    let _ = write!(s, "\t{}", fmt(v));
                }
            }
        }
        s.push('\n');
    }
    s
}

/// CSV text with a `time` column first.
pub fn csv_to_string(t: &Table) -> String {
    let mut s = format!("time,{}\n", t.labels.join(","));
    for r in 0..t.nrows() {
        let _ = write!(s, "{}", fmt(t.time[r]));
        for x in t.row(r) {
            let _ = write!(s, ",{}", fmt(*x));
        }
        s.push('\n');
    }
    s
}

/// Writes `table` atomically in the format of `path`'s extension (`.sto`, `.mot`, `.trc`,
/// `.csv`).
pub fn write_table(table: &Table, path: &Path) -> Result<(), IoError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let text = match ext.as_deref() {
        Some("sto") | Some("mot") => storage_to_string(table),
        Some("trc") => trc_to_string(table),
        Some("csv") => csv_to_string(table),
        _ => return Err(IoError::UnknownFormat { path: path.to_path_buf(), expected: ".sto, .mot, .trc or .csv" }),
    };
    write_atomic(path, text.as_bytes())
}
