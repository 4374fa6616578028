//! The registry of every diagnostic code of sot, with its long explanation.
//!
//! Every phase (syntax, checks, the checks against the robot, and the runtime) takes its codes
//! from this one list. A code is never reused; `sotc explain CODE` prints the explanation,
//! which lives in `codes/CODE.md`. The runtime does not depend on this crate, so its errors
//! write their codes in their `#[diagnostic(code(...))]` attributes: the URDF loader's
//! `urdf::NAME` and the runtime's `sot::MODULE::NAME` are listed here under those names, with
//! their explanations in `codes/urdf_NAME.md` and `codes/sot_MODULE_NAME.md`. A test scans
//! every Rust file of the workspace for these attributes and fails on a code missing here.

/// Whether a code is an error or a warning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// The piece cannot be compiled.
    Error,
    /// The piece compiles, but probably does not do what its author means.
    Warning,
}

impl Severity {
    /// The severity as a word.
    pub fn word(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// One diagnostic code.
#[derive(Clone, Copy, Debug)]
pub struct Code {
    /// The code, e.g. `E0102`.
    pub code: &'static str,
    /// Whether it is an error or a warning.
    pub severity: Severity,
    /// A few words naming the problem.
    pub summary: &'static str,
    /// The long explanation, in Markdown, with an example and its fix.
    pub explanation: &'static str,
}

/// Every code, in order.
pub const CODES: &[Code] = &[
    Code {
        code: "E0001",
        severity: Severity::Error,
        summary: "syntax error",
        explanation: include_str!("codes/E0001.md"),
    },
    Code {
        code: "E0002",
        severity: Severity::Error,
        summary: "unterminated string",
        explanation: include_str!("codes/E0002.md"),
    },
    Code {
        code: "E0003",
        severity: Severity::Error,
        summary: "unknown unit",
        explanation: include_str!("codes/E0003.md"),
    },
    Code {
        code: "E0004",
        severity: Severity::Error,
        summary: "number too large",
        explanation: include_str!("codes/E0004.md"),
    },
    Code {
        code: "E0101",
        severity: Severity::Error,
        summary: "duplicate name",
        explanation: include_str!("codes/E0101.md"),
    },
    Code {
        code: "E0102",
        severity: Severity::Error,
        summary: "undefined name",
        explanation: include_str!("codes/E0102.md"),
    },
    Code {
        code: "E0103",
        severity: Severity::Error,
        summary: "unknown function",
        explanation: include_str!("codes/E0103.md"),
    },
    Code {
        code: "E0104",
        severity: Severity::Error,
        summary: "wrong kind of name",
        explanation: include_str!("codes/E0104.md"),
    },
    Code {
        code: "E0105",
        severity: Severity::Error,
        summary: "unknown property",
        explanation: include_str!("codes/E0105.md"),
    },
    Code {
        code: "E0106",
        severity: Severity::Error,
        summary: "missing property",
        explanation: include_str!("codes/E0106.md"),
    },
    Code {
        code: "E0107",
        severity: Severity::Error,
        summary: "duplicate property",
        explanation: include_str!("codes/E0107.md"),
    },
    Code {
        code: "E0108",
        severity: Severity::Error,
        summary: "wrong arguments",
        explanation: include_str!("codes/E0108.md"),
    },
    Code {
        code: "E0109",
        severity: Severity::Error,
        summary: "cyclic definition",
        explanation: include_str!("codes/E0109.md"),
    },
    Code {
        code: "E0110",
        severity: Severity::Error,
        summary: "unknown module",
        explanation: include_str!("codes/E0110.md"),
    },
    Code {
        code: "E0201",
        severity: Severity::Error,
        summary: "mismatched dimensions",
        explanation: include_str!("codes/E0201.md"),
    },
    Code {
        code: "E0202",
        severity: Severity::Error,
        summary: "wrong dimension",
        explanation: include_str!("codes/E0202.md"),
    },
    Code {
        code: "E0203",
        severity: Severity::Error,
        summary: "wrong type",
        explanation: include_str!("codes/E0203.md"),
    },
    Code {
        code: "E0204",
        severity: Severity::Error,
        summary: "unknown axes",
        explanation: include_str!("codes/E0204.md"),
    },
    Code {
        code: "E0205",
        severity: Severity::Error,
        summary: "unknown option",
        explanation: include_str!("codes/E0205.md"),
    },
    Code {
        code: "E0206",
        severity: Severity::Error,
        summary: "reference does not fit the task",
        explanation: include_str!("codes/E0206.md"),
    },
    Code {
        code: "E0207",
        severity: Severity::Error,
        summary: "not a constant",
        explanation: include_str!("codes/E0207.md"),
    },
    Code {
        code: "E0301",
        severity: Severity::Error,
        summary: "lower bound above upper bound",
        explanation: include_str!("codes/E0301.md"),
    },
    Code {
        code: "E0302",
        severity: Severity::Error,
        summary: "non-positive gain",
        explanation: include_str!("codes/E0302.md"),
    },
    Code {
        code: "E0303",
        severity: Severity::Error,
        summary: "non-positive parameter",
        explanation: include_str!("codes/E0303.md"),
    },
    Code {
        code: "E0304",
        severity: Severity::Error,
        summary: "mixed comparisons",
        explanation: include_str!("codes/E0304.md"),
    },
    Code {
        code: "E0305",
        severity: Severity::Error,
        summary: "too few contact points",
        explanation: include_str!("codes/E0305.md"),
    },
    Code {
        code: "E0306",
        severity: Severity::Error,
        summary: "tolerance that does not fit the task",
        explanation: include_str!("codes/E0306.md"),
    },
    Code {
        code: "E0401",
        severity: Severity::Error,
        summary: "timeline out of order",
        explanation: include_str!("codes/E0401.md"),
    },
    Code {
        code: "E0402",
        severity: Severity::Error,
        summary: "empty interval",
        explanation: include_str!("codes/E0402.md"),
    },
    Code {
        code: "E0403",
        severity: Severity::Error,
        summary: "overlapping transitions",
        explanation: include_str!("codes/E0403.md"),
    },
    Code {
        code: "E0404",
        severity: Severity::Error,
        summary: "spline keys out of order",
        explanation: include_str!("codes/E0404.md"),
    },
    Code {
        code: "E0405",
        severity: Severity::Error,
        summary: "entry after the end",
        explanation: include_str!("codes/E0405.md"),
    },
    Code {
        code: "E0406",
        severity: Severity::Error,
        summary: "second timeline",
        explanation: include_str!("codes/E0406.md"),
    },
    Code {
        code: "E0407",
        severity: Severity::Error,
        summary: "duplicate stack entry",
        explanation: include_str!("codes/E0407.md"),
    },
    Code {
        code: "E0420",
        severity: Severity::Error,
        summary: "flight without a time window",
        explanation: include_str!("codes/E0420.md"),
    },
    Code {
        code: "E0421",
        severity: Severity::Error,
        summary: "piece of zero length",
        explanation: include_str!("codes/E0421.md"),
    },
    Code {
        code: "E0501",
        severity: Severity::Error,
        summary: "unknown link or frame of the URDF",
        explanation: include_str!("codes/E0501.md"),
    },
    Code {
        code: "E0502",
        severity: Severity::Error,
        summary: "unknown joint of the URDF",
        explanation: include_str!("codes/E0502.md"),
    },
    Code {
        code: "E0503",
        severity: Severity::Error,
        summary: "posture reference outside the URDF range",
        explanation: include_str!("codes/E0503.md"),
    },
    Code {
        code: "E0504",
        severity: Severity::Error,
        summary: "joint bound outside the URDF limit",
        explanation: include_str!("codes/E0504.md"),
    },
    Code {
        code: "E0505",
        severity: Severity::Error,
        summary: "URDF limit missing for `within urdf`",
        explanation: include_str!("codes/E0505.md"),
    },
    Code {
        code: "E0506",
        severity: Severity::Error,
        summary: "unusable trajectory file",
        explanation: include_str!("codes/E0506.md"),
    },
    Code {
        code: "E0507",
        severity: Severity::Error,
        summary: "trajectory shorter than its use",
        explanation: include_str!("codes/E0507.md"),
    },
    Code {
        code: "E0508",
        severity: Severity::Error,
        summary: "reference with the wrong number of components",
        explanation: include_str!("codes/E0508.md"),
    },
    Code {
        code: "E0509",
        severity: Severity::Error,
        summary: "task or limit not in the stack",
        explanation: include_str!("codes/E0509.md"),
    },
    Code {
        code: "E0510",
        severity: Severity::Error,
        summary: "contact in the wrong state",
        explanation: include_str!("codes/E0510.md"),
    },
    Code {
        code: "E0511",
        severity: Severity::Error,
        summary: "contact on a body that does not move",
        explanation: include_str!("codes/E0511.md"),
    },
    Code {
        code: "E0512",
        severity: Severity::Error,
        summary: "not supported by the schedule yet",
        explanation: include_str!("codes/E0512.md"),
    },
    Code {
        code: "E0513",
        severity: Severity::Error,
        summary: "timeline without end",
        explanation: include_str!("codes/E0513.md"),
    },
    Code {
        code: "E0514",
        severity: Severity::Error,
        summary: "joint listed twice",
        explanation: include_str!("codes/E0514.md"),
    },
    Code {
        code: "E0520",
        severity: Severity::Error,
        summary: "contact during a declared flight",
        explanation: include_str!("codes/E0520.md"),
    },
    Code {
        code: "E0521",
        severity: Severity::Error,
        summary: "flight of a fixed-base robot",
        explanation: include_str!("codes/E0521.md"),
    },
    Code {
        code: "E0530",
        severity: Severity::Error,
        summary: "walk without both feet in contact",
        explanation: include_str!("codes/E0530.md"),
    },
    Code {
        code: "E0531",
        severity: Severity::Error,
        summary: "footprint beyond the legs' reach",
        explanation: include_str!("codes/E0531.md"),
    },
    Code {
        code: "E0532",
        severity: Severity::Error,
        summary: "feet that overlap",
        explanation: include_str!("codes/E0532.md"),
    },
    Code {
        code: "E0533",
        severity: Severity::Error,
        summary: "step too short in time",
        explanation: include_str!("codes/E0533.md"),
    },
    Code {
        code: "E0534",
        severity: Severity::Error,
        summary: "walk past the end of the piece",
        explanation: include_str!("codes/E0534.md"),
    },
    Code {
        code: "E0601",
        severity: Severity::Error,
        summary: "SRDF cannot be read",
        explanation: include_str!("codes/E0601.md"),
    },
    Code {
        code: "E0602",
        severity: Severity::Error,
        summary: "malformed SRDF",
        explanation: include_str!("codes/E0602.md"),
    },
    Code {
        code: "E0603",
        severity: Severity::Error,
        summary: "unknown SRDF state",
        explanation: include_str!("codes/E0603.md"),
    },
    Code {
        code: "E0604",
        severity: Severity::Error,
        summary: "unknown joint in the start state",
        explanation: include_str!("codes/E0604.md"),
    },
    Code {
        code: "E0605",
        severity: Severity::Error,
        summary: "start state outside the URDF limits",
        explanation: include_str!("codes/E0605.md"),
    },
    Code {
        code: "E0606",
        severity: Severity::Error,
        summary: "`start` without `srdf`",
        explanation: include_str!("codes/E0606.md"),
    },
    Code {
        code: "E0607",
        severity: Severity::Error,
        summary: "start posture outside the URDF limits",
        explanation: include_str!("codes/E0607.md"),
    },
    Code {
        code: "E0608",
        severity: Severity::Error,
        summary: "start posture gives a joint twice",
        explanation: include_str!("codes/E0608.md"),
    },
    Code {
        code: "W0001",
        severity: Severity::Warning,
        summary: "unused declaration",
        explanation: include_str!("codes/W0001.md"),
    },
    Code {
        code: "W0002",
        severity: Severity::Warning,
        summary: "instantaneous transition",
        explanation: include_str!("codes/W0002.md"),
    },
    Code {
        code: "W0501",
        severity: Severity::Warning,
        summary: "no contact on a free-flyer robot",
        explanation: include_str!("codes/W0501.md"),
    },
    Code {
        code: "W0502",
        severity: Severity::Warning,
        summary: "level without freedom",
        explanation: include_str!("codes/W0502.md"),
    },
    Code {
        code: "sot::backend::command_size",
        severity: Severity::Error,
        summary: "command vector of the wrong length",
        explanation: include_str!("codes/sot_backend_command_size.md"),
    },
    Code {
        code: "sot::backend::state_size",
        severity: Severity::Error,
        summary: "state buffer of the wrong size",
        explanation: include_str!("codes/sot_backend_state_size.md"),
    },
    Code {
        code: "sot::backend::stopped",
        severity: Severity::Error,
        summary: "the backend stopped",
        explanation: include_str!("codes/sot_backend_stopped.md"),
    },
    Code {
        code: "sot::controller::bad_index",
        severity: Severity::Error,
        summary: "unknown frame or joint in the controller",
        explanation: include_str!("codes/sot_controller_bad_index.md"),
    },
    Code {
        code: "sot::controller::base_mismatch",
        severity: Severity::Error,
        summary: "base kind differs from the schedule's",
        explanation: include_str!("codes/sot_controller_base_mismatch.md"),
    },
    Code {
        code: "sot::controller::unsupported_feature",
        severity: Severity::Error,
        summary: "task feature without a kernel",
        explanation: include_str!("codes/sot_controller_unsupported_feature.md"),
    },
    Code {
        code: "sot::controller::unsupported_limit",
        severity: Severity::Error,
        summary: "limit the controller cannot enforce",
        explanation: include_str!("codes/sot_controller_unsupported_limit.md"),
    },
    Code {
        code: "sot::report::column",
        severity: Severity::Error,
        summary: "run log lacks a column",
        explanation: include_str!("codes/sot_report_column.md"),
    },
    Code {
        code: "sot::report::json",
        severity: Severity::Error,
        summary: "run summary or schedule malformed",
        explanation: include_str!("codes/sot_report_json.md"),
    },
    Code {
        code: "sot::report::log",
        severity: Severity::Error,
        summary: "run log malformed",
        explanation: include_str!("codes/sot_report_log.md"),
    },
    Code {
        code: "sot::report::mcap",
        severity: Severity::Error,
        summary: "MCAP log not written",
        explanation: include_str!("codes/sot_report_mcap.md"),
    },
    Code {
        code: "sot::report::model_mismatch",
        severity: Severity::Error,
        summary: "run log does not fit the robot",
        explanation: include_str!("codes/sot_report_model_mismatch.md"),
    },
    Code {
        code: "sot::report::read",
        severity: Severity::Error,
        summary: "run directory unreadable",
        explanation: include_str!("codes/sot_report_read.md"),
    },
    Code {
        code: "sot::run::log",
        severity: Severity::Error,
        summary: "run log not written",
        explanation: include_str!("codes/sot_run_log.md"),
    },
    Code {
        code: "sot::run::no_base_estimate",
        severity: Severity::Error,
        summary: "robot reports neither its base nor an IMU to estimate it",
        explanation: include_str!("codes/sot_run_no_base_estimate.md"),
    },
    Code {
        code: "sot::run::period_mismatch",
        severity: Severity::Error,
        summary: "backend and schedule periods differ",
        explanation: include_str!("codes/sot_run_period_mismatch.md"),
    },
    Code {
        code: "sot::run::start_frame",
        severity: Severity::Error,
        summary: "start contact frame not in the model",
        explanation: include_str!("codes/sot_run_start_frame.md"),
    },
    Code {
        code: "sot::run::start_joint",
        severity: Severity::Error,
        summary: "joint cannot take a start value",
        explanation: include_str!("codes/sot_run_start_joint.md"),
    },
    Code {
        code: "sot::run::start_tilted",
        severity: Severity::Error,
        summary: "sole tilted at the start posture",
        explanation: include_str!("codes/sot_run_start_tilted.md"),
    },
    Code {
        code: "sot::schedule::bad_hash",
        severity: Severity::Error,
        summary: "malformed content hash",
        explanation: include_str!("codes/sot_schedule_bad_hash.md"),
    },
    Code {
        code: "sot::schedule::bad_index",
        severity: Severity::Error,
        summary: "index disagrees with the schedule's table",
        explanation: include_str!("codes/sot_schedule_bad_index.md"),
    },
    Code {
        code: "sot::schedule::bad_transition",
        severity: Severity::Error,
        summary: "transition does not match its phases",
        explanation: include_str!("codes/sot_schedule_bad_transition.md"),
    },
    Code {
        code: "sot::schedule::dimension_mismatch",
        severity: Severity::Error,
        summary: "value with the wrong number of components",
        explanation: include_str!("codes/sot_schedule_dimension_mismatch.md"),
    },
    Code {
        code: "sot::schedule::duplicate_name",
        severity: Severity::Error,
        summary: "name repeated where names must be unique",
        explanation: include_str!("codes/sot_schedule_duplicate_name.md"),
    },
    Code {
        code: "sot::schedule::empty_phase",
        severity: Severity::Error,
        summary: "phase of zero length",
        explanation: include_str!("codes/sot_schedule_empty_phase.md"),
    },
    Code {
        code: "sot::schedule::horizon_mismatch",
        severity: Severity::Error,
        summary: "last phase does not end at the horizon",
        explanation: include_str!("codes/sot_schedule_horizon_mismatch.md"),
    },
    Code {
        code: "sot::schedule::index_mismatch",
        severity: Severity::Error,
        summary: "schedule's table does not fit the model",
        explanation: include_str!("codes/sot_schedule_index_mismatch.md"),
    },
    Code {
        code: "sot::schedule::invalid",
        severity: Severity::Error,
        summary: "schedule breaks a rule of the format",
        explanation: include_str!("codes/sot_schedule_invalid.md"),
    },
    Code {
        code: "sot::schedule::json",
        severity: Severity::Error,
        summary: "schedule is not valid JSON",
        explanation: include_str!("codes/sot_schedule_json.md"),
    },
    Code {
        code: "sot::schedule::missing_version",
        severity: Severity::Error,
        summary: "schedule without a version",
        explanation: include_str!("codes/sot_schedule_missing_version.md"),
    },
    Code {
        code: "sot::schedule::negative_duration",
        severity: Severity::Error,
        summary: "negative duration",
        explanation: include_str!("codes/sot_schedule_negative_duration.md"),
    },
    Code {
        code: "sot::schedule::no_phases",
        severity: Severity::Error,
        summary: "schedule without phases",
        explanation: include_str!("codes/sot_schedule_no_phases.md"),
    },
    Code {
        code: "sot::schedule::out_of_range",
        severity: Severity::Error,
        summary: "number outside its range",
        explanation: include_str!("codes/sot_schedule_out_of_range.md"),
    },
    Code {
        code: "sot::schedule::overlapping_transitions",
        severity: Severity::Error,
        summary: "two blends of one item at once",
        explanation: include_str!("codes/sot_schedule_overlapping_transitions.md"),
    },
    Code {
        code: "sot::schedule::phase_gap",
        severity: Severity::Error,
        summary: "gap between two phases",
        explanation: include_str!("codes/sot_schedule_phase_gap.md"),
    },
    Code {
        code: "sot::schedule::phase_not_at_zero",
        severity: Severity::Error,
        summary: "first phase does not start at zero",
        explanation: include_str!("codes/sot_schedule_phase_not_at_zero.md"),
    },
    Code {
        code: "sot::schedule::phases_out_of_order",
        severity: Severity::Error,
        summary: "phases not in time order",
        explanation: include_str!("codes/sot_schedule_phases_out_of_order.md"),
    },
    Code {
        code: "sot::schedule::phases_overlap",
        severity: Severity::Error,
        summary: "phases overlap",
        explanation: include_str!("codes/sot_schedule_phases_overlap.md"),
    },
    Code {
        code: "sot::schedule::undeclared_flight",
        severity: Severity::Error,
        summary: "phase without contact not declared a flight",
        explanation: include_str!("codes/sot_schedule_undeclared_flight.md"),
    },
    Code {
        code: "sot::schedule::unexplained_change",
        severity: Severity::Error,
        summary: "change between phases without a transition",
        explanation: include_str!("codes/sot_schedule_unexplained_change.md"),
    },
    Code {
        code: "sot::schedule::unknown_name",
        severity: Severity::Error,
        summary: "name that refers to nothing",
        explanation: include_str!("codes/sot_schedule_unknown_name.md"),
    },
    Code {
        code: "sot::schedule::unknown_version",
        severity: Severity::Error,
        summary: "unsupported schedule version",
        explanation: include_str!("codes/sot_schedule_unknown_version.md"),
    },
    Code {
        code: "sot::schedule::unsorted_table",
        severity: Severity::Error,
        summary: "table not sorted by index",
        explanation: include_str!("codes/sot_schedule_unsorted_table.md"),
    },
    Code {
        code: "sot::schedule::urdf_changed",
        severity: Severity::Error,
        summary: "URDF changed since compilation",
        explanation: include_str!("codes/sot_schedule_urdf_changed.md"),
    },
    Code {
        code: "sot::sim::bad_option",
        severity: Severity::Error,
        summary: "simulator option out of range",
        explanation: include_str!("codes/sot_sim_bad_option.md"),
    },
    Code {
        code: "sot::sim::non_finite_state",
        severity: Severity::Error,
        summary: "initial state with NaN or infinity",
        explanation: include_str!("codes/sot_sim_non_finite_state.md"),
    },
    Code {
        code: "sot::sim::quaternion_norm",
        severity: Severity::Error,
        summary: "base quaternion not of unit norm",
        explanation: include_str!("codes/sot_sim_quaternion_norm.md"),
    },
    Code {
        code: "sot::sim::state_size",
        severity: Severity::Error,
        summary: "initial state of the wrong length",
        explanation: include_str!("codes/sot_sim_state_size.md"),
    },
    Code {
        code: "sot::sim::torque_csv",
        severity: Severity::Error,
        summary: "torque CSV file malformed",
        explanation: include_str!("codes/sot_sim_torque_csv.md"),
    },
    Code {
        code: "sot::sim::unknown_frame",
        severity: Severity::Error,
        summary: "simulator frame not in the model",
        explanation: include_str!("codes/sot_sim_unknown_frame.md"),
    },
    Code {
        code: "sot::sim::unknown_joint",
        severity: Severity::Error,
        summary: "simulator joint not actuated",
        explanation: include_str!("codes/sot_sim_unknown_joint.md"),
    },
    Code {
        code: "sot::trajectory::bad_header",
        severity: Severity::Error,
        summary: "trajectory header with an empty or repeated name",
        explanation: include_str!("codes/sot_trajectory_bad_header.md"),
    },
    Code {
        code: "sot::trajectory::bad_number",
        severity: Severity::Error,
        summary: "trajectory field not a finite number",
        explanation: include_str!("codes/sot_trajectory_bad_number.md"),
    },
    Code {
        code: "sot::trajectory::empty",
        severity: Severity::Error,
        summary: "trajectory file empty",
        explanation: include_str!("codes/sot_trajectory_empty.md"),
    },
    Code {
        code: "sot::trajectory::hash_mismatch",
        severity: Severity::Error,
        summary: "trajectory changed since compilation",
        explanation: include_str!("codes/sot_trajectory_hash_mismatch.md"),
    },
    Code {
        code: "sot::trajectory::io",
        severity: Severity::Error,
        summary: "trajectory file unreadable",
        explanation: include_str!("codes/sot_trajectory_io.md"),
    },
    Code {
        code: "sot::trajectory::no_samples",
        severity: Severity::Error,
        summary: "trajectory without samples",
        explanation: include_str!("codes/sot_trajectory_no_samples.md"),
    },
    Code {
        code: "sot::trajectory::not_loaded",
        severity: Severity::Error,
        summary: "trajectory not loaded before evaluation",
        explanation: include_str!("codes/sot_trajectory_not_loaded.md"),
    },
    Code {
        code: "sot::trajectory::ragged_row",
        severity: Severity::Error,
        summary: "trajectory row with the wrong number of fields",
        explanation: include_str!("codes/sot_trajectory_ragged_row.md"),
    },
    Code {
        code: "sot::trajectory::time_not_increasing",
        severity: Severity::Error,
        summary: "trajectory time not increasing",
        explanation: include_str!("codes/sot_trajectory_time_not_increasing.md"),
    },
    Code {
        code: "sot::trajectory::unknown_column",
        severity: Severity::Error,
        summary: "trajectory column missing",
        explanation: include_str!("codes/sot_trajectory_unknown_column.md"),
    },
    Code {
        code: "sot::udp::joint_mismatch",
        severity: Severity::Error,
        summary: "robot's joints differ from the schedule's",
        explanation: include_str!("codes/sot_udp_joint_mismatch.md"),
    },
    Code {
        code: "sot::udp::mode",
        severity: Severity::Error,
        summary: "robot does not accept the command mode asked for",
        explanation: include_str!("codes/sot_udp_mode.md"),
    },
    Code {
        code: "sot::udp::model_mismatch",
        severity: Severity::Error,
        summary: "robot's model hash differs",
        explanation: include_str!("codes/sot_udp_model_mismatch.md"),
    },
    Code {
        code: "sot::udp::no_robot",
        severity: Severity::Error,
        summary: "robot bridge did not answer",
        explanation: include_str!("codes/sot_udp_no_robot.md"),
    },
    Code {
        code: "sot::udp::period_mismatch",
        severity: Severity::Error,
        summary: "robot's control period differs",
        explanation: include_str!("codes/sot_udp_period_mismatch.md"),
    },
    Code {
        code: "sot::udp::size_mismatch",
        severity: Severity::Error,
        summary: "robot's state sizes differ",
        explanation: include_str!("codes/sot_udp_size_mismatch.md"),
    },
    Code {
        code: "sot::udp::socket",
        severity: Severity::Error,
        summary: "UDP socket unusable",
        explanation: include_str!("codes/sot_udp_socket.md"),
    },
    Code {
        code: "urdf::accepted",
        severity: Severity::Warning,
        summary: "defect accepted in lenient mode",
        explanation: include_str!("codes/urdf_accepted.md"),
    },
    Code {
        code: "urdf::bad_dynamics",
        severity: Severity::Error,
        summary: "negative or non-finite joint damping or friction",
        explanation: include_str!("codes/urdf_bad_dynamics.md"),
    },
    Code {
        code: "urdf::cycle",
        severity: Severity::Error,
        summary: "joints form a cycle",
        explanation: include_str!("codes/urdf_cycle.md"),
    },
    Code {
        code: "urdf::duplicate_name",
        severity: Severity::Error,
        summary: "name defined twice",
        explanation: include_str!("codes/urdf_duplicate_name.md"),
    },
    Code {
        code: "urdf::empty",
        severity: Severity::Error,
        summary: "URDF without links",
        explanation: include_str!("codes/urdf_empty.md"),
    },
    Code {
        code: "urdf::invalid",
        severity: Severity::Error,
        summary: "invalid URDF",
        explanation: include_str!("codes/urdf_invalid.md"),
    },
    Code {
        code: "urdf::invalid_inertia",
        severity: Severity::Error,
        summary: "physically impossible inertia",
        explanation: include_str!("codes/urdf_invalid_inertia.md"),
    },
    Code {
        code: "urdf::inverted_limit",
        severity: Severity::Error,
        summary: "lower limit above the upper limit",
        explanation: include_str!("codes/urdf_inverted_limit.md"),
    },
    Code {
        code: "urdf::io",
        severity: Severity::Error,
        summary: "URDF file unreadable",
        explanation: include_str!("codes/urdf_io.md"),
    },
    Code {
        code: "urdf::lumped_inertia",
        severity: Severity::Warning,
        summary: "impossible link inertia inside a real body",
        explanation: include_str!("codes/urdf_lumped_inertia.md"),
    },
    Code {
        code: "urdf::massless_link",
        severity: Severity::Warning,
        summary: "massless moving link",
        explanation: include_str!("codes/urdf_massless_link.md"),
    },
    Code {
        code: "urdf::massless_subtree",
        severity: Severity::Error,
        summary: "joint moves a massless subtree",
        explanation: include_str!("codes/urdf_massless_subtree.md"),
    },
    Code {
        code: "urdf::mimic",
        severity: Severity::Warning,
        summary: "mimic joint loaded as independent",
        explanation: include_str!("codes/urdf_mimic.md"),
    },
    Code {
        code: "urdf::missing_limit",
        severity: Severity::Warning,
        summary: "joint without limits",
        explanation: include_str!("codes/urdf_missing_limit.md"),
    },
    Code {
        code: "urdf::missing_link",
        severity: Severity::Error,
        summary: "joint names a missing link",
        explanation: include_str!("codes/urdf_missing_link.md"),
    },
    Code {
        code: "urdf::negative_mass",
        severity: Severity::Error,
        summary: "negative mass",
        explanation: include_str!("codes/urdf_negative_mass.md"),
    },
    Code {
        code: "urdf::not_finite",
        severity: Severity::Error,
        summary: "non-finite number",
        explanation: include_str!("codes/urdf_not_finite.md"),
    },
    Code {
        code: "urdf::sensor_frame",
        severity: Severity::Warning,
        summary: "sensor on a link or joint the URDF lacks",
        explanation: include_str!("codes/urdf_sensor_frame.md"),
    },
    Code {
        code: "urdf::several_parents",
        severity: Severity::Error,
        summary: "link with two parent joints",
        explanation: include_str!("codes/urdf_several_parents.md"),
    },
    Code {
        code: "urdf::several_roots",
        severity: Severity::Error,
        summary: "several root links",
        explanation: include_str!("codes/urdf_several_roots.md"),
    },
    Code {
        code: "urdf::too_deep",
        severity: Severity::Error,
        summary: "elements nested too deep",
        explanation: include_str!("codes/urdf_too_deep.md"),
    },
    Code {
        code: "urdf::unsupported_joint",
        severity: Severity::Error,
        summary: "unsupported joint type",
        explanation: include_str!("codes/urdf_unsupported_joint.md"),
    },
    Code {
        code: "urdf::xml",
        severity: Severity::Error,
        summary: "malformed XML",
        explanation: include_str!("codes/urdf_xml.md"),
    },
    Code {
        code: "urdf::zero_axis",
        severity: Severity::Error,
        summary: "zero joint axis",
        explanation: include_str!("codes/urdf_zero_axis.md"),
    },
    Code {
        code: "urdf::zero_range",
        severity: Severity::Warning,
        summary: "joint with a zero range",
        explanation: include_str!("codes/urdf_zero_range.md"),
    },
];

/// The code with this name, e.g. `lookup("E0102")` or `lookup("urdf::cycle")`; case does not
/// matter.
pub fn lookup(code: &str) -> Option<&'static Code> {
    CODES
        .iter()
        .find(|candidate| candidate.code.eq_ignore_ascii_case(code))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_unique_and_sorted_within_their_severity() {
        for pair in CODES.windows(2) {
            assert!(
                pair[0].code != pair[1].code,
                "duplicate code {}",
                pair[0].code
            );
            if pair[0].code[..1] == pair[1].code[..1] {
                assert!(
                    pair[0].code < pair[1].code,
                    "{} before {}",
                    pair[0].code,
                    pair[1].code
                );
            }
        }
    }

    #[test]
    fn severity_follows_the_prefix() {
        // The runtime's codes (`urdf::*`, `sot::*`) keep the runtime's names and severities.
        for code in CODES
            .iter()
            .filter(|code| !code.code.starts_with("urdf::") && !code.code.starts_with("sot::"))
        {
            let expected = if code.code.starts_with('W') {
                Severity::Warning
            } else {
                Severity::Error
            };
            assert_eq!(code.severity, expected, "{}", code.code);
        }
    }
}
