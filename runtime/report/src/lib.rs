//! The HTML report of a run directory (`sotc run`'s `log.csv`, `summary.json` and
//! `schedule.json`): one self-contained file with the verdict, a 3D replay whose body poses come
//! from the project's forward kinematics, and the seed paper's plots, synchronised.
//!
//! three.js and uPlot are vendored in `vendor/` with their licences and inlined with
//! `include_str!`, so the file opens without network access.

#![allow(non_snake_case)]

pub mod log;
pub mod mcap_log;
pub mod mcap_schemas;
pub mod mcap_writer;
pub mod mesh;
pub mod plots;
pub mod scene;
pub mod series;

use std::path::{Path, PathBuf};

use serde::Serialize;
use sot_model::model::Model;
use sot_schedule::Schedule;

use crate::log::Log;
use crate::series::Run;

/// How much of the run is displayed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportOptions {
    /// Replay frames per second of simulated time, at most.
    pub frame_rate: f64,
    /// Replay frames in all, at most (a long run is shown at a lower rate).
    pub max_frames: usize,
    /// Samples per plot, at most (min/max envelope of each bucket of cycles).
    pub max_points: usize,
}

impl Default for ReportOptions {
    /// 50 frames per second up to 6000 frames, 4000 samples per plot: a ten-minute 200 Hz run
    /// stays well under 30 MB.
    fn default() -> Self {
        ReportOptions {
            frame_rate: 50.0,
            max_frames: 6000,
            max_points: 4000,
        }
    }
}

/// Why a report cannot be built.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum ReportError {
    /// A file of the run directory cannot be read.
    #[error("cannot read `{}`: {source}", path.display())]
    #[diagnostic(
        code(sot::report::read),
        help("give the directory that `sotc run --out DIR` wrote (it holds `log.csv`, `summary.json` and `schedule.json`)")
    )]
    Read {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: std::io::Error,
    },
    /// The log is not a run log.
    #[error("{}:{line}: {problem}", path.display())]
    #[diagnostic(
        code(sot::report::log),
        help("run the piece again with `sotc run`; the log is written whole rows at a time")
    )]
    Log {
        /// The file.
        path: PathBuf,
        /// Its 1-based line.
        line: usize,
        /// What is wrong.
        problem: String,
    },
    /// A column the report needs is missing.
    #[error("the log has no column `{column}`")]
    #[diagnostic(
        code(sot::report::column),
        help("run the piece again with this version of `sotc run`")
    )]
    MissingColumn {
        /// The column's name.
        column: String,
    },
    /// The log's configuration does not match the robot.
    #[error("the log has {log} configuration columns but the robot has nq = {model}")]
    #[diagnostic(
        code(sot::report::model_mismatch),
        help("the URDF changed since the run; run the piece again")
    )]
    ModelMismatch {
        /// Columns `q:*` of the log.
        log: usize,
        /// The model's nq.
        model: usize,
    },
    /// `summary.json` or `schedule.json` is not what `sotc run` writes.
    #[error("`{}` is not valid: {problem}", path.display())]
    #[diagnostic(
        code(sot::report::json),
        help("run the piece again with `sotc run` to rewrite the run directory")
    )]
    Json {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// The MCAP file cannot be written.
    #[error("cannot write the MCAP log `{}`: {problem}", path.display())]
    #[diagnostic(
        code(sot::report::mcap),
        help("check that the `--out` directory is writable and the disk has room")
    )]
    Mcap {
        /// The file.
        path: PathBuf,
        /// What failed.
        problem: String,
    },
    /// The robot cannot be loaded.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Model(#[from] sot_model::model::ModelError),
}

/// A moment of the run the verdict links to.
#[derive(Debug, Serialize)]
pub struct Event {
    /// When (s).
    pub t: f64,
    /// What happened.
    pub text: String,
}

/// A phase of the schedule, as a band behind the plots.
#[derive(Debug, Serialize)]
pub struct PhaseBand {
    /// Start (s).
    pub start: f64,
    /// End (s).
    pub end: f64,
    /// Its contacts, or `flight`.
    pub label: String,
}

/// Everything the page shows: the data section of the HTML file.
#[derive(Debug, Serialize)]
pub struct ReportData {
    /// The robot's name.
    pub robot: String,
    /// The control period (s).
    pub period: f64,
    /// `summary.json` as written by the run.
    pub summary: serde_json::Value,
    /// The fall and the diagnostics, each at its time.
    pub events: Vec<Event>,
    /// The phases.
    pub phases: Vec<PhaseBand>,
    /// The replay.
    pub scene: scene::Scene,
    /// The plots.
    pub plots: Vec<plots::Plot>,
}

fn read(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|source| ReportError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// The time a diagnostic sentence names (`… at t = 1.234 s)`), if any.
pub(crate) fn time_in(text: &str) -> Option<f64> {
    let rest = &text[text.rfind("at t = ")? + "at t = ".len()..];
    rest.split(' ').next()?.parse().ok()
}

/// A run directory read back: what `sotc run --out DIR` wrote, and the robot it ran.
pub struct RunDir {
    /// `schedule.json`, the schedule as run, its derived frames added to `model`.
    pub schedule: Schedule,
    /// `summary.json`.
    pub summary: serde_json::Value,
    /// `log.csv`.
    pub log: Log,
    /// The robot of the schedule, loaded from its URDF.
    pub model: Model,
    /// The URDF's path, which its meshes are found from.
    pub urdf: PathBuf,
}

/// Reads the run directory `dir`: its schedule, summary, log and robot.
pub fn load(dir: &Path) -> Result<RunDir, ReportError> {
    let mut run_dir = load_without_summary(dir)?;
    let summary_path = dir.join("summary.json");
    run_dir.summary =
        serde_json::from_str(&read(&summary_path)?).map_err(|e| ReportError::Json {
            path: summary_path.clone(),
            problem: e.to_string(),
        })?;
    Ok(run_dir)
}

/// Reads the run directory `dir` of a run that ended in an error, before its summary was
/// written: its schedule, log and robot; `summary` is `null` (a `summary.json` there is older).
pub fn load_without_summary(dir: &Path) -> Result<RunDir, ReportError> {
    let schedule_path = dir.join("schedule.json");
    let schedule_text = read(&schedule_path)?;
    let schedule = Schedule::from_json_str(&schedule_text).map_err(|e| ReportError::Json {
        path: schedule_path.clone(),
        problem: e.to_string(),
    })?;
    let log_path = dir.join("log.csv");
    let log = Log::parse(&read(&log_path)?, &log_path)?;
    let urdf = dir.join(&schedule.robot.urdf);
    let (mut model, _warnings) = Model::from_urdf_file(&urdf, schedule.robot.base)?;
    schedule
        .add_derived_frames(&mut model)
        .map_err(|e| ReportError::Json {
            path: schedule_path.clone(),
            problem: e.to_string(),
        })?;
    Ok(RunDir {
        schedule,
        summary: serde_json::Value::Null,
        log,
        model,
        urdf,
    })
}

/// Reads the run directory `dir` and builds the report's data.
pub fn build(dir: &Path, options: &ReportOptions) -> Result<ReportData, ReportError> {
    build_from(load(dir)?, options)
}

/// Builds the report's data of a run directory read with [`load`].
pub fn build_from(run_dir: RunDir, options: &ReportOptions) -> Result<ReportData, ReportError> {
    let RunDir {
        schedule,
        summary,
        log,
        model,
        urdf,
    } = run_dir;
    let run = Run::new(&log, &model, &schedule)?;
    let rows = log.rows();
    let duration = if rows > 0 { run.t[rows - 1] } else { 0.0 };
    let frames = ((duration * options.frame_rate).ceil() as usize + 1)
        .min(options.max_frames)
        .min(rows)
        .max(rows.min(1));
    let shown: Vec<usize> = (0..frames)
        .map(|k| {
            if frames > 1 {
                (k * (rows - 1)) / (frames - 1)
            } else {
                0
            }
        })
        .collect();
    let mut events = Vec::new();
    if let Some(fall) = summary.get("fall").filter(|f| !f.is_null()) {
        events.push(Event {
            t: fall["t"].as_f64().unwrap_or(0.0),
            text: format!("fell: {}", fall["how"].as_str().unwrap_or("")),
        });
    }
    for line in summary["diagnostics"].as_array().into_iter().flatten() {
        let text = line.as_str().unwrap_or("").to_string();
        events.push(Event {
            t: time_in(&text).unwrap_or(0.0),
            text,
        });
    }
    Ok(ReportData {
        robot: model.name().to_string(),
        period: schedule.control_period,
        events,
        phases: schedule
            .phases
            .iter()
            .map(|p| PhaseBand {
                start: p.start,
                end: p.end,
                label: if p.contacts.is_empty() {
                    "flight".to_string()
                } else {
                    p.contacts
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(" + ")
                },
            })
            .collect(),
        scene: scene::build(&model, &schedule, &run, &shown, Some(&urdf)),
        plots: plots::build(&model, &schedule, &log, &run, options.max_points),
        summary,
    })
}

const TEMPLATE: &str = include_str!("../assets/report.html");
const STYLE: &str = include_str!("../assets/report.css");
const SCRIPT: &str = include_str!("../assets/report.js");
const THREE: &str = include_str!("../vendor/three.min.js");
const UPLOT: &str = include_str!("../vendor/uPlot.iife.min.js");
const UPLOT_STYLE: &str = include_str!("../vendor/uPlot.min.css");

/// The data section's JSON: compact, with `</` escaped so it cannot close its script element.
pub fn data_json(data: &ReportData) -> String {
    serde_json::to_string(data)
        .expect("the report's data has only string keys")
        .replace("</", "<\\/")
}

/// The whole HTML file: the template with the styles, the libraries, the data and the page's
/// script inlined.
pub fn render(data: &ReportData, title: &str) -> String {
    let escaped_title = title
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    let mut html = String::with_capacity(THREE.len() + UPLOT.len() + (1 << 20));
    // Replaced one at a time, in order, so that no inlined text is searched for a placeholder.
    let mut rest = TEMPLATE;
    for (placeholder, value) in [
        ("{{title}}", escaped_title.as_str()),
        ("{{uplot_style}}", UPLOT_STYLE),
        ("{{style}}", STYLE),
        ("{{three}}", THREE),
        ("{{uplot}}", UPLOT),
        ("{{data}}", &data_json(data)),
        ("{{script}}", SCRIPT),
    ] {
        let at = rest
            .find(placeholder)
            .expect("the template holds every placeholder in order");
        html.push_str(&rest[..at]);
        html.push_str(value);
        rest = &rest[at + placeholder.len()..];
    }
    html.push_str(rest);
    html
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_diagnostic_names_its_time() {
        let text = "`com` (level 1) gives way to a higher level: error norm 1e-2 (SI units); its own rows conflict (phase 2, 3 of 40 cycles, max slack 1.0e-2 at t = 4.125 s)";
        assert_eq!(time_in(text), Some(4.125));
        assert_eq!(time_in("no time here"), None);
    }

    /// A scratch folder of this test process.
    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("sot-report-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a scratch folder");
        dir
    }

    #[test]
    fn a_folder_that_is_not_a_run_is_refused_with_the_file_it_lacks() {
        let dir = scratch("empty");
        let error = load(&dir).err().expect("no run files");
        assert!(matches!(error, ReportError::Read { .. }), "{error}");
        assert!(error.to_string().contains("schedule.json"), "{error}");
        std::fs::remove_dir_all(&dir).expect("the scratch folder is removed");
    }

    #[test]
    fn a_cut_schedule_is_refused_as_invalid_json() {
        let dir = scratch("cut");
        std::fs::write(dir.join("schedule.json"), "{\"schema_version\": ").expect("written");
        let error = load(&dir).err().expect("a cut schedule");
        assert!(matches!(error, ReportError::Json { .. }), "{error}");
        std::fs::remove_dir_all(&dir).expect("the scratch folder is removed");
    }
}
