//! `sotc retarget`: from a motion capture (BVH, C3D or marker CSV) to a piece: reads the capture, the robot and the
//! mapping, retargets every frame through `sot-retarget`, and writes `dance.sot`, its CSV
//! trajectories and `retarget.json` into the output directory, with a summary on stdout.
//!
//! Exit status: 0 when the piece was written, 1 when the capture, the mapping, the robot or a
//! flag has errors, 2 on IO errors.

use std::path::{Component, Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use nalgebra::DVector;
use serde_json::json;
use sot_compiler::lower::srdf::Srdf;
use sot_model::model::{BaseKind, Model};
use sot_retarget::piece::RobotPaths;
use sot_retarget::pipeline::{self, Request};
use sot_retarget::{Capture, CaptureOptions, LengthUnit, MappingSpec, UpAxis};

use crate::progress::Progress;

/// Arguments of `sotc retarget`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The capture: a BVH file, a C3D file (`.c3d`) or a marker CSV file (`.csv`).
    capture: PathBuf,
    /// The robot's URDF.
    #[arg(long)]
    robot: PathBuf,
    /// The robot's SRDF, whose `--start` state the piece starts in.
    #[arg(long)]
    srdf: Option<PathBuf>,
    /// The SRDF state the piece starts in (`half_sitting`).
    #[arg(long, requires = "srdf")]
    start: Option<String>,
    /// A mapping file (TOML, `docs/retarget.md`); without it the robot's built-in mapping (a
    /// marker capture needs one).
    #[arg(long, value_name = "FILE.toml")]
    map: Option<PathBuf>,
    /// The output directory.
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    output: PathBuf,
    /// The capture's length unit, instead of detecting it.
    #[arg(long, value_parser = ["m", "mm", "cm", "in"])]
    unit: Option<String>,
    /// The capture's up axis, instead of detecting it.
    #[arg(long, value_parser = ["y", "z"])]
    up: Option<String>,
    /// Retarget from this time of the capture (seconds).
    #[arg(long)]
    from: Option<f64>,
    /// Retarget up to this time of the capture (seconds).
    #[arg(long)]
    to: Option<f64>,
}

/// Runs `sotc retarget`.
pub fn run(args: Args) -> ExitCode {
    match retarget(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, message)) => {
            eprintln!("{message}");
            ExitCode::from(code)
        }
    }
}

type Failure = (u8, String);

fn input(error: impl std::fmt::Display) -> Failure {
    (1, format!("error: {error}"))
}

fn retarget(args: &Args) -> Result<(), Failure> {
    let shown = args.capture.display().to_string();
    let bytes = std::fs::read(&args.capture)
        .map_err(|e| (2, format!("error: cannot read `{shown}`: {e}")))?;
    let options = CaptureOptions {
        unit: args.unit.as_deref().and_then(LengthUnit::parse),
        up: args.up.as_deref().and_then(UpAxis::parse),
    };
    let (model, _) = Model::from_urdf_file(&args.robot, BaseKind::FreeFlyer).map_err(input)?;
    let read_map = |path: &PathBuf| -> Result<MappingSpec, Failure> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| (2, format!("error: cannot read `{file}`: {e}")))?;
        MappingSpec::parse(&text, &file).map_err(input)
    };
    let extension = args
        .capture
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    let marker_file = matches!(extension.as_deref(), Some("c3d") | Some("csv"));
    let mut filled = Vec::new();
    let (mut capture, mapping) = if marker_file {
        let markers = if extension.as_deref() == Some("c3d") {
            sot_retarget::c3d::read(&bytes, &shown).map_err(input)?
        } else {
            let text = String::from_utf8(bytes).map_err(|e| {
                input(format!(
                    "{shown}: the marker CSV is not UTF-8 text (byte {})\nhelp: give a CSV text file",
                    e.utf8_error().valid_up_to()
                ))
            })?;
            sot_retarget::marker_csv::read(&text, &shown).map_err(input)?
        };
        // Without `--map`, the robot's built-in Plug-in Gait mapping.
        let spec = match &args.map {
            Some(map) => read_map(map)?,
            None => MappingSpec::built_in_markers(model.name()).map_err(input)?,
        };
        let made = sot_retarget::markers::capture(&spec, &model, &markers, &options).map_err(
            |error| match &args.map {
                Some(_) => input(error),
                None => input(format!(
                    "{error}\nhelp: without `--map`, the markers are taken for the Plug-in Gait set; for another marker set pass `--map markers.toml` (`docs/retarget.md`)"
                )),
            },
        )?;
        filled = made.filled;
        (made.capture, made.mapping)
    } else {
        let text = String::from_utf8(bytes).map_err(|e| {
            input(format!(
                "{shown}: the capture is not UTF-8 text (byte {})\nhelp: give a BVH text file, a C3D file or a marker CSV file",
                e.utf8_error().valid_up_to()
            ))
        })?;
        let capture = Capture::from_bvh(&text, &shown, &options).map_err(input)?;
        let spec = match &args.map {
            Some(path) => read_map(path)?,
            None => MappingSpec::built_in(model.name()).map_err(input)?,
        };
        let mapping = spec.resolve(&model, &capture).map_err(input)?;
        (capture, mapping)
    };
    if args.from.is_some() || args.to.is_some() {
        capture.window(args.from, args.to).map_err(|reason| {
            input(format!(
                "`--from`/`--to`: {reason}\nhelp: give times inside the capture"
            ))
        })?;
    }
    let q_start = start_posture(&model, args)?;

    let robot = RobotPaths {
        urdf: relative(&args.output, &args.robot),
        srdf: args.srdf.as_ref().map(|s| relative(&args.output, s)),
        start: args.start.clone(),
    };
    let source = args
        .capture
        .file_name()
        .map_or(shown.clone(), |n| n.to_string_lossy().into_owned());
    let request = Request {
        model: &model,
        capture: &capture,
        mapping: &mapping,
        q_start,
        robot,
        source,
    };
    let nframes = capture.nframes();
    let mut progress =
        Progress::counting(nframes as u64, "{bar:30} {pos}/{len} frames, {eta} left");
    let started = Instant::now();
    let mut output = pipeline::run(&request, &mut |done, _| progress.cycle(done as u64));
    let seconds = started.elapsed().as_secs_f64();
    progress.finish();
    let fps = nframes as f64 / seconds.max(1e-9);
    output.report["frames_per_second"] = json!(fps);
    if marker_file {
        output.report["filled_gaps"] = filled
            .iter()
            .map(|(marker, frames)| json!({ "marker": marker, "frames": frames }))
            .collect::<Vec<_>>()
            .into();
    }

    std::fs::create_dir_all(&args.output).map_err(|e| {
        (
            2,
            format!("error: cannot create `{}`: {e}", args.output.display()),
        )
    })?;
    for (name, text) in &output.written.files {
        let path = args.output.join(name);
        std::fs::write(&path, text)
            .map_err(|e| (2, format!("error: cannot write `{}`: {e}", path.display())))?;
    }
    let path = args.output.join("retarget.json");
    let text = serde_json::to_string_pretty(&output.report).unwrap_or_default();
    std::fs::write(&path, text + "\n")
        .map_err(|e| (2, format!("error: cannot write `{}`: {e}", path.display())))?;
    let (quality, written, retargeted) = (&output.quality, &output.written, &output.retargeted);
    let e = &quality.overall;
    println!(
        "retargeted {nframes} frames ({:.1} s of capture, {} with {} up) in {seconds:.2} s: {fps:.0} frames/s",
        nframes.saturating_sub(1) as f64 * retargeted.frame_time,
        unit_name(capture.unit),
        if capture.up == UpAxis::Y { "y" } else { "z" },
    );
    println!(
        "position error: mean {:.1} mm, max {:.1} mm; orientation error: mean {:.3} rad, max {:.3} rad",
        e.position_mean * 1000.0,
        e.position_max * 1000.0,
        e.orientation_mean,
        e.orientation_max
    );
    println!(
        "feet: {} left and {} right supports, sliding up to {:.1} mm, penetration {:.1} mm; {} single supports, {} walks of {} steps",
        quality.supports[0].len(),
        quality.supports[1].len(),
        quality.foot_sliding_mm,
        quality.ground_penetration_mm,
        written.lifts.len(),
        written.walks.len(),
        written.walks.iter().map(Vec::len).sum::<usize>()
    );
    if !quality.long_at_limit.is_empty() {
        println!(
            "at a joint limit for over 0.5 s: `{}`",
            quality.long_at_limit.join("`, `")
        );
    }
    for (marker, frames) in &filled {
        println!(
            "marker `{marker}` not seen in {frames} frames: filled between the frames that saw it"
        );
    }
    for k in &written.kept {
        println!(
            "not as captured, {:.2} s to {:.2} s: {}",
            k.from, k.to, k.reason
        );
    }
    println!("wrote {}", args.output.join("dance.sot").display());
    Ok(())
}

fn unit_name(unit: LengthUnit) -> &'static str {
    match unit {
        LengthUnit::Metre => "m",
        LengthUnit::Millimetre => "mm",
        LengthUnit::Centimetre => "cm",
        LengthUnit::Inch => "in",
    }
}

/// The start posture: the SRDF state `--start` on the neutral configuration, (nq).
fn start_posture(model: &Model, args: &Args) -> Result<DVector<f64>, Failure> {
    let mut q = model.neutral();
    let (Some(path), Some(name)) = (&args.srdf, &args.start) else {
        return Ok(q);
    };
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| (2, format!("error: cannot read `{file}`: {e}")))?;
    let srdf = Srdf::parse(&text)
        .map_err(|e| input(format!("{file}:{}: {}\nhelp: {}", e.line, e.reason, e.help)))?;
    let Some(state) = srdf.state(name) else {
        let names: Vec<&str> = srdf.states.iter().map(|s| s.name.as_str()).collect();
        let help = match sot_suggest::did_you_mean(name, names.iter().copied()) {
            Some(near) => format!("did you mean `{near}`?"),
            None => format!("the SRDF's states are `{}`", names.join("`, `")),
        };
        return Err(input(format!("{file}: no state `{name}`\nhelp: {help}")));
    };
    for joint in &state.joints {
        if let (Some(id), Some(&value)) = (model.joint_id(&joint.name), joint.values.first()) {
            let j = model.joint(id);
            if j.nq == 1 {
                q[j.idx_q] = value;
            }
        }
    }
    Ok(q)
}

/// `target` relative to the directory `from`, with `/` separators.
fn relative(from: &Path, target: &Path) -> String {
    let absolute = |p: &Path| {
        std::fs::canonicalize(p).unwrap_or_else(|_| {
            std::env::current_dir()
                .map(|d| d.join(p))
                .unwrap_or_else(|_| p.to_path_buf())
        })
    };
    let (from, target) = (absolute(from), absolute(target));
    let a: Vec<Component> = from.components().collect();
    let b: Vec<Component> = target.components().collect();
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut parts: Vec<String> = vec!["..".to_string(); a.len() - common];
    parts.extend(
        b[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    parts.join("/")
}
