//! A sweep's SQLite database: `runs` (run, status, error), `parameters` (run, name, value)
//! and `metrics` (run, name, value), in long form so that pandas (`read_sql`) and any SQL
//! client read them; a resumed sweep finds its finished runs there and updates the rest.

use anyhow::{anyhow, Result};
use rusqlite::{params, Connection};
use std::path::Path;

/// One run's result.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// Run number.
    pub run: usize,
    /// Parameter values, in the sweep's order.
    pub parameters: Vec<f64>,
    /// `done` or `failed`.
    pub status: String,
    /// The error of a failed run.
    pub error: Option<String>,
    /// Metric values (NaN for a failed run).
    pub metrics: Vec<f64>,
}

impl RunRecord {
    /// As JSON (the record a cluster task leaves); NaN metrics as null.
    pub fn to_json(&self) -> serde_json::Value {
        let num = |x: &f64| if x.is_finite() { serde_json::json!(x) } else { serde_json::Value::Null };
        serde_json::json!({"run": self.run, "parameters": self.parameters.iter().map(num).collect::<Vec<_>>(), "status": self.status, "error": self.error, "metrics": self.metrics.iter().map(num).collect::<Vec<_>>()})
    }

    /// From [`RunRecord::to_json`]'s text.
    pub fn from_json(text: &str) -> Option<Self> {
        let v: serde_json::Value = serde_json::from_str(text).ok()?;
        let nums = |key: &str| -> Option<Vec<f64>> { v[key].as_array().map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()) };
        Some(Self { run: v["run"].as_u64()? as usize, parameters: nums("parameters")?, status: v["status"].as_str()?.to_string(), error: v["error"].as_str().map(str::to_string), metrics: nums("metrics")? })
    }
}

/// The open database of one sweep.
pub struct SweepDb {
    conn: Connection,
}

impl SweepDb {
    /// Opens (or creates) the database at `path`.
    pub fn open(path: &Path) -> Result<Self> {
        let conn = Connection::open(path).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        conn.execute_batch(
            "CREATE TABLE IF NOT EXISTS runs (run INTEGER PRIMARY KEY, status TEXT NOT NULL, error TEXT);
             CREATE TABLE IF NOT EXISTS parameters (run INTEGER NOT NULL, name TEXT NOT NULL, value REAL NOT NULL, PRIMARY KEY (run, name));
             CREATE TABLE IF NOT EXISTS metrics (run INTEGER NOT NULL, name TEXT NOT NULL, value REAL, PRIMARY KEY (run, name));",
        )
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
        Ok(Self { conn })
    }

    /// The runs recorded as done, with their parameters (in name order of the run's rows) and metrics.
    pub fn done_runs(&self) -> Result<Vec<RunRecord>> {
        let mut out = vec![];
        let mut runs = self.conn.prepare("SELECT run FROM runs WHERE status = 'done' ORDER BY run")?;
        let ids: Vec<i64> = runs.query_map([], |r| r.get(0))?.collect::<Result<_, _>>()?;
        let mut params_q = self.conn.prepare("SELECT value FROM parameters WHERE run = ?1 ORDER BY rowid")?;
        let mut metrics_q = self.conn.prepare("SELECT value FROM metrics WHERE run = ?1 ORDER BY rowid")?;
        for id in ids {
            let parameters: Vec<f64> = params_q.query_map([id], |r| r.get(0))?.collect::<Result<_, _>>()?;
            let metrics: Vec<f64> = metrics_q.query_map([id], |r| r.get::<_, Option<f64>>(0).map(|v| v.unwrap_or(f64::NAN)))?.collect::<Result<_, _>>()?;
            out.push(RunRecord { run: id as usize, parameters, status: "done".into(), error: None, metrics });
        }
        Ok(out)
    }

    /// Records (or replaces) one run.
    pub fn record(&mut self, r: &RunRecord, parameters: &[String], metrics: &[String]) -> Result<()> {
        let tx = self.conn.transaction()?;
        let run = r.run as i64;
        tx.execute("DELETE FROM parameters WHERE run = ?1", [run])?;
        tx.execute("DELETE FROM metrics WHERE run = ?1", [run])?;
        tx.execute("INSERT OR REPLACE INTO runs (run, status, error) VALUES (?1, ?2, ?3)", params![run, r.status, r.error])?;
        for (name, v) in parameters.iter().zip(&r.parameters) {
            tx.execute("INSERT INTO parameters (run, name, value) VALUES (?1, ?2, ?3)", params![run, name, v])?;
        }
        for (name, v) in metrics.iter().zip(&r.metrics) {
            tx.execute("INSERT INTO metrics (run, name, value) VALUES (?1, ?2, ?3)", params![run, name, if v.is_finite() { Some(*v) } else { None }])?;
        }
        tx.commit()?;
        Ok(())
    }
}
