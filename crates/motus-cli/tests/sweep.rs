//! `motus sweep` on one machine and as a Slurm array job: the emitted script, run by hand
//! with SLURM_ARRAY_TASK_ID set for every task, then collected, gives the local results.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("root")
}

fn write_sweep(dir: &Path, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(root().join("examples/sweeps/reach_gains.toml"))
        .expect("example")
        .replace("base = \"../experiments/reach_computed_torque.toml\"", &format!("base = \"{}\"", root().join("examples/experiments/reach_computed_torque.toml").display()))
        .replace("output = \"results/reach_gains\"", &format!("output = \"{}\"", dir.join(name).display()));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write");
    path
}

fn motus(args: &[&str], env: &[(&str, String)]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_motus"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("motus runs")
}

#[test]
fn a_slurm_array_job_gives_the_local_results() {
    let tmp = tempfile::tempdir().expect("temp");
    let local = write_sweep(tmp.path(), "local");
    let o = motus(&["sweep", local.to_str().expect("path"), "--threads", "2"], &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("12 runs of 12 (12 computed now, 0 done before), 0 failed"));
    let cluster = write_sweep(tmp.path(), "cluster");
    let jobs = tmp.path().join("jobs");
    let o = motus(&["sweep", cluster.to_str().expect("path"), "--emit-slurm", jobs.to_str().expect("path")], &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let script = std::fs::read_to_string(jobs.join("sweep.sbatch")).expect("script");
    assert!(script.contains("#SBATCH --array=0-11") && script.contains("--task \"${SLURM_ARRAY_TASK_ID"), "{script}");
    let o = Command::new("bash").arg(jobs.join("sweep.sbatch")).output().expect("bash");
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("SLURM_ARRAY_TASK_ID"), "a task needs its index");
    for k in 0..12 {
        let o = Command::new("bash").arg(jobs.join("sweep.sbatch")).env("SLURM_ARRAY_TASK_ID", k.to_string()).output().expect("bash");
        assert!(o.status.success(), "task {k}: {}", String::from_utf8_lossy(&o.stderr));
    }
    let o = motus(&["sweep", cluster.to_str().expect("path"), "--collect"], &[]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("collected 12 runs") && String::from_utf8_lossy(&o.stdout).contains("missing: none"), "{}", String::from_utf8_lossy(&o.stdout));
    let (a, b) = (std::fs::read_to_string(tmp.path().join("local/runs.csv")).expect("csv"), std::fs::read_to_string(tmp.path().join("cluster/runs.csv")).expect("csv"));
    assert_eq!(a, b, "the array job's results are the local results");
    let o = motus(&["sweep", cluster.to_str().expect("path"), "--task", "12"], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("runs 0 to 11"));
}
