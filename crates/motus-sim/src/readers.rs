//! Every reader of Motus behind one entry point, for coverage-guided fuzzing (the `fuzz/`
//! crate, one target per [`Reader`]) and for replaying the fuzzers' corpora in the tests.
//! Whatever the bytes, a reader returns a value or a located error: never a panic, a hang
//! or an unbounded allocation.

use std::path::{Path, PathBuf};

/// A reader of one kind of input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reader {
    /// OpenSim model files (`.osim`, 4.x and 3.x).
    Osim,
    /// OpenSim tool setups: Scale, IK, ID, AnalyzeTool, CMC, force-set, CMC task-set and
    /// control-constraint files.
    Setup,
    /// OpenSim `ExternalLoads` files.
    ExternalLoads,
    /// `.trc` marker files, strictly and leniently.
    Trc,
    /// OpenSim storage files (`.sto`, `.mot`).
    Storage,
    /// C3D files, with their force platforms' ground reactions.
    C3d,
    /// Motion Analysis `.anc` analog files and CSV tables.
    Anc,
    /// Motus model files (TOML, with muscles).
    ModelToml,
    /// URDF models.
    Urdf,
    /// Experiment files (TOML).
    Experiment,
    /// COMPAMM model scripts.
    ModelScript,
    /// Orders in natural language, parsed and planned on the built-in arm.
    Orders,
}

impl Reader {
    /// Every reader.
    pub const ALL: [Reader; 12] = [
        Reader::Osim,
        Reader::Setup,
        Reader::ExternalLoads,
        Reader::Trc,
        Reader::Storage,
        Reader::C3d,
        Reader::Anc,
        Reader::ModelToml,
        Reader::Urdf,
        Reader::Experiment,
        Reader::ModelScript,
        Reader::Orders,
    ];

    /// The name of its fuzz target and corpus folder (`fuzz/corpus/NAME`).
    pub fn name(self) -> &'static str {
        match self {
            Reader::Osim => "osim",
            Reader::Setup => "setup",
            Reader::ExternalLoads => "external_loads",
            Reader::Trc => "trc",
            Reader::Storage => "storage",
            Reader::C3d => "c3d",
            Reader::Anc => "anc",
            Reader::ModelToml => "model_toml",
            Reader::Urdf => "urdf",
            Reader::Experiment => "experiment",
            Reader::ModelScript => "model_script",
            Reader::Orders => "parse_orders",
        }
    }

    /// Reads `data` as this kind of input; the error is the reader's message.
    pub fn read(self, data: &[u8]) -> Result<(), String> {
        let text = String::from_utf8_lossy(data);
        let path = Path::new("fuzz.input");
        let s = |r: Result<(), motus_io::IoError>| r.map_err(|e| e.to_string());
        match self {
            Reader::Osim => s(motus_io::osim::parse(&text, path).map(drop)),
            Reader::Setup => {
                let results = [
                    s(motus_io::scale_setup::parse_scale_setup(&text, path).map(drop)),
                    s(motus_io::setup::parse_ik_setup(&text, path).map(drop)),
                    s(motus_io::setup::parse_id_setup(&text, path).map(drop)),
                    s(motus_io::setup::parse_analyze_setup(&text, path).map(drop)),
                    s(motus_io::setup::parse_force_set(&text, path).map(drop)),
                    s(motus_io::cmc_setup::parse_cmc_setup(&text, path).map(drop)),
                    s(motus_io::cmc_setup::parse_task_set(&text, path).map(drop)),
                    s(motus_io::cmc_setup::parse_control_bounds(&text, path).map(drop)),
                ];
                results.into_iter().find(Result::is_ok).unwrap_or_else(|| Err("no tool setup".into()))
            }
            Reader::ExternalLoads => s(motus_io::setup::parse_external_loads(&text, path).map(drop)),
            Reader::Trc => {
                let strict = s(motus_io::table::parse_trc(&text, path, motus_io::table::Leniency::Strict).map(drop));
                let lenient = s(motus_io::table::parse_trc(&text, path, motus_io::table::Leniency::Lenient).map(drop));
                strict.or(lenient)
            }
            Reader::Storage => s(motus_io::table::parse_storage(&text, path).map(drop)),
            Reader::C3d => {
                let data = motus_io::c3d::parse_c3d(data.to_vec(), path).map_err(|e| e.to_string())?;
                if data.force_platforms.is_empty() {
                    return Ok(());
                }
                s(motus_io::c3d::ground_reactions(&data, path, 20.0).map(drop))
            }
            Reader::Anc => s(motus_io::table::parse_anc(&text, path).map(drop)).or_else(|_| s(motus_io::table::parse_csv(&text, path).map(drop))),
            Reader::ModelToml => s(motus_io::model_toml::read_system_str(&text, path).map(drop)),
            Reader::Urdf => s(motus_io::urdf::read_str(&text, path).map(drop)),
            Reader::Experiment => crate::Experiment::from_toml(&text, PathBuf::from("/nonexistent"), "fuzz.toml".into()).map(drop).map_err(|e| format!("{e:#}")),
            Reader::ModelScript => motus_analysis::script::ModelScript::compile(&text).map(drop).map_err(|e| e.to_string()),
            Reader::Orders => {
                let model = motus_core::models::arm5();
                let table = motus_lang::BodyTable::builtin("arm5").ok_or("no body table for arm5")?;
                let sentence = motus_lang::parse(&text).map_err(|e| e.to_string())?;
                motus_lang::plan(&model, &table, &sentence, &model.default_q(), &text).map(drop).map_err(|e| e.to_string())
            }
        }
    }
}
