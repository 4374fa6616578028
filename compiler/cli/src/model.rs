//! `sotc model`: inspect a robot model loaded from URDF (`info`), evaluate its dynamics on given
//! states (`eval`), and time each algorithm on seeded random states (`bench`).

#![allow(non_snake_case)]

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use nalgebra::{DMatrix, DVector, Matrix6xX};
use serde_json::{json, Value};
use sot_model::dynamics::{self, Data, ReferenceFrame, StateSampler};
use sot_model::model::{
    resolve_mesh_uri, BaseKind, FrameId, JointKind, LoadOptions, Model, ModelError, ModelWarning,
    Shape, Strictness,
};

/// Subcommands of `sotc model`.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Print the name, sizes, total mass, joints, frames and warnings of a model.
    Info(InfoArgs),
    /// Evaluate the dynamics on states given as JSON and print the results as JSON.
    Eval(EvalArgs),
    /// Print, as JSON, the median nanoseconds per call of each algorithm on random states.
    Bench(BenchArgs),
}

/// How the root link is attached to the world, as the command line writes it: the model's
/// [`BaseKind`] for clap (`sotc model` and `sotc sim`).
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Base {
    /// Welded to the world (unless the URDF's root joint is `floating`).
    Fixed,
    /// Attached by a free-flyer joint `root_joint`.
    FreeFlyer,
}

impl From<Base> for BaseKind {
    fn from(base: Base) -> Self {
        match base {
            Base::Fixed => BaseKind::Fixed,
            Base::FreeFlyer => BaseKind::FreeFlyer,
        }
    }
}

/// Output format of `sotc model info`.
#[derive(Debug, Clone, Copy, Default, clap::ValueEnum)]
pub enum Format {
    /// Aligned text for people.
    #[default]
    Text,
    /// One JSON object.
    Json,
}

/// The URDF and base shared by every subcommand.
#[derive(Debug, clap::Args)]
pub struct ModelArgs {
    /// The URDF file.
    urdf: PathBuf,
    /// How the root link is attached to the world.
    #[arg(long, value_enum, default_value = "fixed")]
    base: Base,
    /// Accept physically impossible inertias and massless moving subtrees with a warning.
    #[arg(long)]
    lenient: bool,
}

/// Arguments of `sotc model info`.
#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    format: Format,
    /// Directories searched for `package://` mesh URIs (after them, `ROS_PACKAGE_PATH`).
    #[arg(long = "package-path")]
    package_paths: Vec<PathBuf>,
}

/// Arguments of `sotc model eval`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// A JSON array of states `{"q": [...], "v": [...], "a": [...], "tau": [...]}`, in the
    /// order `sotc model info` reports; `v`, `a` and `tau` default to zeros.
    #[arg(long)]
    states: PathBuf,
    /// A frame whose placement and LOCAL_WORLD_ALIGNED Jacobian to report (repeatable).
    #[arg(long = "frame")]
    frames: Vec<String>,
}

/// Arguments of `sotc model bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Number of timed batches per algorithm; the median batch is reported.
    #[arg(long, default_value_t = 101)]
    samples: usize,
    /// Seed of the random states.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Time on these states (the `eval` format) instead of random ones.
    #[arg(long)]
    states: Option<PathBuf>,
    /// The frame of the `frame_jacobian` benchmark (default: the last frame).
    #[arg(long)]
    frame: Option<String>,
}

/// Runs `sotc model`.
pub fn run(command: Command) -> ExitCode {
    let result = match command {
        Command::Info(args) => info(&args),
        Command::Eval(args) => eval(&args),
        Command::Bench(args) => bench(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(report)) => {
            eprintln!("{report:?}");
            ExitCode::from(1)
        }
        Err(Failure::Usage(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}

/// Why a subcommand failed, which decides the exit status.
enum Failure {
    /// The input (URDF or states) has errors: exit 1.
    Input(miette::Report),
    /// A file could not be read, or a flag is wrong: exit 2.
    Usage(String),
}

fn input_error(message: String, help: &str) -> Failure {
    Failure::Input(miette::miette!(help = help.to_string(), "{message}"))
}

fn load(args: &ModelArgs) -> Result<(Model, Vec<ModelWarning>), Failure> {
    let options = LoadOptions {
        base: args.base.into(),
        strictness: if args.lenient {
            Strictness::Lenient
        } else {
            Strictness::Strict
        },
    };
    Model::from_urdf_file_with(&args.urdf, &options).map_err(|e| match e {
        ModelError::Io { .. } => Failure::Usage(e.to_string()),
        other => Failure::Input(miette::Report::new(other)),
    })
}

fn print_warnings(warnings: &[ModelWarning]) {
    for warning in warnings {
        eprintln!("{:?}", miette::Report::new(warning.clone()));
    }
}

/// JSON cannot hold infinities: an unbounded limit is `null`.
fn limit(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn joint_type(kind: &JointKind) -> &'static str {
    kind.name()
}

fn info(args: &InfoArgs) -> Result<(), Failure> {
    let (model, warnings) = load(&args.model)?;
    let urdf_dir = args.model.urdf.parent().unwrap_or(Path::new("."));
    let unresolved: Vec<&str> = model
        .visuals()
        .iter()
        .chain(model.collisions())
        .filter_map(|g| match &g.shape {
            Shape::Mesh { uri, .. } => resolve_mesh_uri(uri, urdf_dir, &args.package_paths)
                .is_none()
                .then_some(uri.as_str()),
            _ => None,
        })
        .collect();
    match args.format {
        Format::Json => {
            let joints: Vec<Value> = model
                .joints()
                .iter()
                .skip(1)
                .map(|j| {
                    let limits = (j.nv == 1).then(|| {
                        json!({
                            "lower": limit(model.lower_position_limit()[j.idx_q]),
                            "upper": limit(model.upper_position_limit()[j.idx_q]),
                            "velocity": limit(model.velocity_limit()[j.idx_v]),
                            "effort": limit(model.effort_limit()[j.idx_v]),
                        })
                    });
                    json!({
                        "name": j.name, "type": joint_type(&j.kind), "idx_q": j.idx_q, "nq": j.nq,
                        "idx_v": j.idx_v, "nv": j.nv, "limits": limits,
                    })
                })
                .collect();
            let frames: Vec<Value> = model
                .frames()
                .iter()
                .map(|f| {
                    let X = &f.placement;
                    json!({
                        "name": f.name, "kind": f.kind.name(),
                        "joint": model.joints()[f.joint.0].name,
                        "xyz": X.translation.as_slice(),
                        "rpy": rpy(&X.rotation),
                    })
                })
                .collect();
            let out = json!({
                "name": model.name(), "nq": model.nq(), "nv": model.nv(),
                "total_mass": model.total_mass(), "joints": joints, "frames": frames,
                "collisions": model.collisions().len(), "visuals": model.visuals().len(),
                "unresolved_meshes": unresolved,
                "warnings": warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
            });
            println!(
                "{}",
                serde_json::to_string_pretty(&out).expect("JSON values serialise")
            );
        }
        Format::Text => {
            println!(
                "model `{}`: nq {}, nv {}, total mass {} kg",
                model.name(),
                model.nq(),
                model.nv(),
                model.total_mass()
            );
            println!("\njoints:");
            println!(
                "  {:<24} {:<11} {:>3} {:>3} {:>3} {:>3} {:>10} {:>10} {:>9} {:>9}",
                "name", "type", "iq", "nq", "iv", "nv", "lower", "upper", "velocity", "effort"
            );
            let num = |x: f64| {
                if x.is_finite() {
                    format!("{x:.4}")
                } else {
                    "-".into()
                }
            };
            for j in model.joints().iter().skip(1) {
                let (lo, up, vel, eff) = if j.nv == 1 {
                    (
                        num(model.lower_position_limit()[j.idx_q]),
                        num(model.upper_position_limit()[j.idx_q]),
                        num(model.velocity_limit()[j.idx_v]),
                        num(model.effort_limit()[j.idx_v]),
                    )
                } else {
                    ("-".into(), "-".into(), "-".into(), "-".into())
                };
                println!(
                    "  {:<24} {:<11} {:>3} {:>3} {:>3} {:>3} {:>10} {:>10} {:>9} {:>9}",
                    j.name,
                    joint_type(&j.kind),
                    j.idx_q,
                    j.nq,
                    j.idx_v,
                    j.nv,
                    lo,
                    up,
                    vel,
                    eff
                );
            }
            println!("\nframes:");
            println!(
                "  {:<24} {:<11} {:<24} {:<28} rpy",
                "name", "kind", "joint", "xyz"
            );
            for f in model.frames() {
                let t = &f.placement.translation;
                let r = rpy(&f.placement.rotation);
                println!(
                    "  {:<24} {:<11} {:<24} {:<28} {:.4} {:.4} {:.4}",
                    f.name,
                    f.kind.name(),
                    model.joints()[f.joint.0].name,
                    format!("{:.4} {:.4} {:.4}", t.x, t.y, t.z),
                    r[0],
                    r[1],
                    r[2]
                );
            }
            println!(
                "\ngeometry: {} collision and {} visual shapes, {} unresolved mesh URIs (not needed for dynamics)",
                model.collisions().len(),
                model.visuals().len(),
                unresolved.len()
            );
        }
    }
    print_warnings(&warnings);
    Ok(())
}

/// Roll, pitch and yaw of a rotation (URDF convention).
fn rpy(R: &nalgebra::Matrix3<f64>) -> [f64; 3] {
    let (r, p, y) = nalgebra::Rotation3::from_matrix_unchecked(*R).euler_angles();
    // Adding zero turns -0 into 0, so that printed angles are stable.
    [r + 0.0, p + 0.0, y + 0.0]
}

/// One state read from the `--states` file.
struct State {
    q: DVector<f64>,
    v: DVector<f64>,
    a: DVector<f64>,
    tau: DVector<f64>,
}

/// Tolerance on the norm of a free-flyer quaternion in `--states`.
const QUATERNION_NORM_TOLERANCE: f64 = 1e-6;

fn read_states(path: &Path, model: &Model) -> Result<Vec<State>, Failure> {
    let shown = path.display();
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::Usage(format!("cannot read `{shown}`: {e}")))?;
    let value: Value = serde_json::from_str(&text).map_err(|e| {
        input_error(
            format!(
                "`{shown}` is not valid JSON at line {}, column {}: {e}",
                e.line(),
                e.column()
            ),
            "write a JSON array of objects with `q`, `v`, `a` and `tau`",
        )
    })?;
    let items = value.as_array().ok_or_else(|| {
        input_error(
            format!("`{shown}` must hold a JSON array of states"),
            "wrap the states in `[...]`",
        )
    })?;
    let mut states = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let vector = |key: &str, n: usize, required: bool| -> Result<DVector<f64>, Failure> {
            let field = match item.get(key) {
                Some(field) => field,
                None if !required => return Ok(DVector::zeros(n)),
                None => {
                    return Err(input_error(
                        format!("state {i} in `{shown}` has no `{key}`"),
                        &format!("add `\"{key}\": [...]` with {n} numbers"),
                    ))
                }
            };
            let numbers: Option<Vec<f64>> = field
                .as_array()
                .and_then(|a| a.iter().map(Value::as_f64).collect());
            let numbers = numbers.ok_or_else(|| {
                input_error(
                    format!("`{key}` of state {i} in `{shown}` is not an array of numbers"),
                    &format!("write `\"{key}\": [...]` with {n} numbers"),
                )
            })?;
            if numbers.len() != n {
                return Err(input_error(
                    format!(
                        "`{key}` of state {i} in `{shown}` has {} entries, but the model needs {n}",
                        numbers.len()
                    ),
                    "list the entries in the order `sotc model info` reports",
                ));
            }
            Ok(DVector::from_vec(numbers))
        };
        let state = State {
            q: vector("q", model.nq(), true)?,
            v: vector("v", model.nv(), false)?,
            a: vector("a", model.nv(), false)?,
            tau: vector("tau", model.nv(), false)?,
        };
        for joint in model.joints() {
            if joint.kind == JointKind::FreeFlyer {
                let norm = state.q.rows(joint.idx_q + 3, 4).norm();
                if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
                    return Err(input_error(
                        format!(
                            "the quaternion of `{}` in state {i} of `{shown}` has norm {norm}, not 1",
                            joint.name
                        ),
                        "normalise q[3..7] of the free-flyer (x, y, z, w)",
                    ));
                }
            }
        }
        states.push(state);
    }
    Ok(states)
}

fn rows_of(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn eval(args: &EvalArgs) -> Result<(), Failure> {
    let (model, warnings) = load(&args.model)?;
    print_warnings(&warnings);
    let mut frames: Vec<(String, FrameId)> = Vec::new();
    for name in &args.frames {
        frames.push((name.clone(), frame_by_name(&model, name)?));
    }
    let states = read_states(&args.states, &model)?;
    let mut data = Data::new(&model);
    let mut J = Matrix6xX::zeros(model.nv());
    let mut results = Vec::with_capacity(states.len());
    for s in &states {
        let rnea = dynamics::rnea(&model, &mut data, &s.q, &s.v, &s.a).clone();
        let nle = dynamics::nle(&model, &mut data, &s.q, &s.v).clone();
        let gravity = dynamics::gravity(&model, &mut data, &s.q).clone();
        let crba = dynamics::crba(&model, &mut data, &s.q).clone();
        let aba = dynamics::aba(&model, &mut data, &s.q, &s.v, &s.tau).clone();
        let Ag = dynamics::centroidal_map(&model, &mut data, &s.q).clone();
        let com = data.com;
        let Jcom = data.Jcom.clone();
        dynamics::compute_joint_jacobians(&model, &mut data, &s.q);
        let mut frame_results = serde_json::Map::new();
        for (name, id) in &frames {
            let X = dynamics::frame_placement(&model, &data, *id).to_homogeneous();
            dynamics::frame_jacobian(
                &model,
                &data,
                *id,
                ReferenceFrame::LocalWorldAligned,
                &mut J,
            );
            frame_results.insert(
                name.clone(),
                json!({
                    "placement": rows_of(&DMatrix::from_column_slice(4, 4, X.as_slice())),
                    "jacobian": rows_of(&DMatrix::from_column_slice(6, model.nv(), J.as_slice())),
                }),
            );
        }
        results.push(json!({
            "rnea": rnea.as_slice(), "nle": nle.as_slice(), "gravity": gravity.as_slice(),
            "crba": rows_of(&crba), "aba": aba.as_slice(), "com": com.as_slice(),
            "com_jacobian": rows_of(&DMatrix::from_column_slice(3, model.nv(), Jcom.as_slice())),
            "centroidal_matrix": rows_of(&DMatrix::from_column_slice(6, model.nv(), Ag.as_slice())),
            "frames": frame_results,
        }));
    }
    println!(
        "{}",
        serde_json::to_string(&results).expect("JSON values serialise")
    );
    Ok(())
}

/// The frame of this name, or an error with a "did you mean" suggestion.
fn frame_by_name(model: &Model, name: &str) -> Result<FrameId, Failure> {
    model.frame_id(name).ok_or_else(|| {
        let help = match sot_lang::suggest::did_you_mean(
            name,
            model.frames().iter().map(|f| f.name.as_str()),
        ) {
            Some(c) => format!("did you mean `{c}`?"),
            None => "list the frames with `sotc model info`".to_string(),
        };
        input_error(format!("the model has no frame `{name}`"), &help)
    })
}

/// Calls per timed batch, and number of distinct random states cycled through.
const BATCH: usize = 64;
const STATES: usize = 16;

fn bench(args: &BenchArgs) -> Result<(), Failure> {
    if args.samples == 0 {
        return Err(Failure::Usage("`--samples` must be at least 1".into()));
    }
    let (model, warnings) = load(&args.model)?;
    print_warnings(&warnings);
    let states: Vec<State> = match &args.states {
        Some(path) => read_states(path, &model)?,
        None => {
            let mut sampler = StateSampler::new(args.seed);
            (0..STATES)
                .map(|_| State {
                    q: sampler.configuration(&model),
                    v: sampler.vector(model.nv(), 1.0),
                    a: sampler.vector(model.nv(), 1.0),
                    tau: sampler.vector(model.nv(), 10.0),
                })
                .collect()
        }
    };
    if states.is_empty() {
        return Err(input_error(
            "the states file holds no state".into(),
            "add at least one state",
        ));
    }
    let frame = match &args.frame {
        Some(name) => frame_by_name(&model, name)?,
        None => FrameId(model.frames().len() - 1),
    };
    let mut data = Data::new(&model);
    let mut J = Matrix6xX::zeros(model.nv());
    let mut medians = serde_json::Map::new();
    let mut time = |name: &str, f: &mut dyn FnMut(&State, &mut Data)| {
        let mut per_call: Vec<f64> = (0..args.samples)
            .map(|_| {
                let start = Instant::now();
                for k in 0..BATCH {
                    f(&states[k % states.len()], &mut data);
                }
                start.elapsed().as_nanos() as f64 / BATCH as f64
            })
            .collect();
        per_call.sort_by(f64::total_cmp);
        medians.insert(name.to_string(), json!(per_call[per_call.len() / 2]));
    };
    time("forward_kinematics_with_frames", &mut |s, d| {
        dynamics::forward_kinematics_positions(&model, d, &s.q);
        dynamics::update_frame_placements(&model, d);
    });
    time("joint_jacobians", &mut |s, d| {
        dynamics::compute_joint_jacobians(&model, d, &s.q)
    });
    time("frame_jacobian", &mut |s, d| {
        dynamics::compute_joint_jacobians(&model, d, &s.q);
        dynamics::frame_jacobian(&model, d, frame, ReferenceFrame::LocalWorldAligned, &mut J);
    });
    time("rnea", &mut |s, d| {
        dynamics::rnea(&model, d, &s.q, &s.v, &s.a);
    });
    time("crba", &mut |s, d| {
        dynamics::crba(&model, d, &s.q);
    });
    time("aba", &mut |s, d| {
        dynamics::aba(&model, d, &s.q, &s.v, &s.tau);
    });
    let mut x = DVector::zeros(model.nv());
    time("crba_factor_solve", &mut |s, d| {
        dynamics::crba(&model, d, &s.q);
        dynamics::mass_factor(&model, d);
        x.copy_from(&s.tau);
        dynamics::mass_solve(&model, d, &mut x);
    });
    time("com_jacobian", &mut |s, d| {
        dynamics::com_jacobian(&model, d, &s.q);
    });
    time("centroidal_map", &mut |s, d| {
        dynamics::centroidal_map(&model, d, &s.q);
    });
    let out = json!({
        "model": model.name(), "nq": model.nq(), "nv": model.nv(), "samples": args.samples,
        "calls_per_sample": BATCH, "median_ns": medians,
    });
    println!(
        "{}",
        serde_json::to_string_pretty(&out).expect("JSON values serialise")
    );
    Ok(())
}
