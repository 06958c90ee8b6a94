//! HTML reports of the results of `run`, `say`, `analyze`, `compamm` and `cmc`, parsed with an
//! HTML5 parser: every expected section and plot is there, and every plotted series equals
//! the values of the file it names.

use motus_sim::{Cancel, Experiment, Session, Silent};
use scraper::{Html, Selector};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn selector(s: &str) -> Selector {
    Selector::parse(s).expect("selector")
}

/// Parses the report of `dir`, checks its sections (each with content) and returns the
/// number of plotted series checked against their files.
fn check_report(dir: &Path, sections: &[&str]) -> usize {
    let path = motus_sim::report::write_report(dir, None).expect("report");
    let html = std::fs::read_to_string(&path).expect("report file");
    assert!(!html.contains("http://") || html.matches("http://").all(|_| html.contains("xmlns=\"http://www.w3.org/2000/svg\"")), "no network resource");
    assert!(!html.contains("<script src") && !html.contains("<link"), "self-contained");
    let doc = Html::parse_document(&html);
    assert!(doc.errors.is_empty() || doc.errors.iter().all(|e| !e.contains("Unexpected token")), "{:?}", doc.errors);
    for id in sections {
        let section = doc.select(&selector(&format!("section#{id}"))).next().unwrap_or_else(|| panic!("{}: section {id}", dir.display()));
        assert!(section.text().collect::<String>().trim().len() > 10, "{id} has content");
    }
    let mut checked = 0;
    for figure in doc.select(&selector("section")) {
        let plots = figure.select(&selector("svg polyline")).count();
        let data: Vec<_> = figure.select(&selector("script.series")).collect();
        if !data.is_empty() {
            assert!(plots > 0, "a data block comes with its plot");
        }
        for block in data {
            let json: serde_json::Value = serde_json::from_str(&block.text().collect::<String>()).expect("series JSON");
            let file = json["file"].as_str().expect("file");
            let table = motus_io::table::read_table(&dir.join(file)).expect("the plotted file");
            let time: Vec<f64> = json["time"].as_array().expect("time").iter().map(|t| t.as_f64().expect("time value")).collect();
            let rows: Vec<usize> = time.iter().map(|t| table.time.iter().position(|x| x == t).unwrap_or_else(|| panic!("{file}: t = {t} is a row"))).collect();
            for (column, values) in json["series"].as_object().expect("series") {
                let c = table.column(column).unwrap_or_else(|| panic!("{file}: column {column}"));
                for (k, v) in values.as_array().expect("values").iter().enumerate() {
                    let x = table.row(rows[k])[c];
                    match v.as_f64() {
                        Some(v) => assert_eq!(v, x, "{file} {column} row {}", rows[k]),
                        None => assert!(!x.is_finite()),
                    }
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 0, "{}: some series", dir.display());
    checked
}

#[test]
fn experiment_reports_show_the_database() {
    let tmp = tempfile::tempdir().expect("temp dir");
    for (name, sections) in [
        ("reach_computed_torque.toml", &["summary", "stage-times", "coordinates", "torques", "tracking", "internals", "validation", "files"][..]),
        ("arm26_reach_muscle_driven.toml", &["summary", "coordinates", "torques", "muscles", "internals", "validation"][..]),
        ("arm26_reach_muscles.toml", &["summary", "coordinates", "torques", "muscle-forces", "activation-correlation"][..]),
        ("shoulder11_abduction.toml", &["summary", "coordinates", "constraints"][..]),
    ] {
        let mut e = Experiment::from_file(&root().join("examples/experiments").join(name)).expect("experiment");
        let out = tmp.path().join(name);
        e.spec.output = out.clone();
        e.run(&mut Silent, &Cancel::new()).expect("run").write().expect("write");
        assert!(check_report(&out, sections) >= 4, "{name}");
    }
}

#[test]
fn order_reports_show_plan_and_outcome() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let mut session = Session::new("builtin:arm2", None).expect("session");
    let reply = session.say("flex the elbow to 90 degrees, then raise the arm slightly", &mut Silent, &Cancel::new()).expect("reply");
    session.write(tmp.path(), &reply.text()).expect("write");
    check_report(tmp.path(), &["summary", "coordinates", "torques", "tracking"]);
}

#[test]
fn pipeline_and_compamm_reports_show_their_validation() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let mut p = motus_analysis::pipeline::Pipeline::from_file(&root().join("examples/pipelines/rajagopal_walk_emg.toml")).expect("pipeline");
    p.spec.results = tmp.path().join("pipeline");
    p.run(&mut Silent, &Cancel::new()).expect("pipeline").write().expect("write");
    check_report(&tmp.path().join("pipeline"), &["summary", "stage-times", "coordinates", "torques", "muscles", "muscle-forces", "emg"]);
    let html = std::fs::read_to_string(tmp.path().join("pipeline/report.html")).expect("report");
    assert!(html.contains("<th>r</th>") && html.contains("<th>p</th>"), "EMG r/p table");

    let data = root().join("tests/data/opensim");
    let options = motus_analysis::compamm::CompammOptions {
        script: root().join("examples/compamm/gait2354_markers.rhai"),
        points: data.join("subject01_walk1.trc"),
        cutoff_hz: 6.0,
        order: 3,
        output: tmp.path().join("compamm"),
        step: None,
        mass: 72.6,
        gravity: nalgebra::Vector3::new(0.0, -9.81, 0.0),
        grf: Some(data.join("subject01_walk1_grf.mot")),
        apply_grf: vec![],
        external_loads: None,
        static_trial: None,
        rename: vec![],
        contact_threshold_n: 20.0,
        time_range: None,
    };
    motus_analysis::compamm::Analysis::new(options).expect("options").run(&mut Silent, &Cancel::new()).expect("compamm").write().expect("write");
    check_report(&tmp.path().join("compamm"), &["summary", "coordinates", "torques", "ground-reaction", "energy", "member-lengths", "validation"]);
}

#[test]
fn a_folder_without_results_says_what_is_missing() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let e = motus_sim::report::write_report(tmp.path(), None).expect_err("no results");
    assert!(e.to_string().contains("no results to report") && e.to_string().contains("states.sto"), "{e}");
    std::fs::write(tmp.path().join("states.sto"), "x").expect("write");
    std::fs::write(tmp.path().join("torques.sto"), "x").expect("write");
    let e = motus_sim::report::write_report(tmp.path(), None).expect_err("no summary");
    assert!(e.to_string().contains("summary.txt"), "{e}");
    assert!(!tmp.path().join("report.html").exists());
}

#[test]
fn muscle_control_reports_show_excitations_and_tracking() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let overrides = motus_analysis::tools::CmcOverrides { results: Some(tmp.path().join("cmc")), ..Default::default() };
    motus_analysis::tools::cmc_tool(&root().join("tests/data/opensim/arm26_Setup_CMC.xml"), &overrides, &mut Silent, &Cancel::new()).expect("cmc").write().expect("write");
    let series = check_report(&tmp.path().join("cmc"), &["summary", "excitations", "tracking", "activations", "coordinates", "forces"]);
    assert!(series >= 8 + 2 + 6 + 2 + 8, "every control, error, activation, coordinate and force is plotted: {series}");
}
