//! The run log: one CSV row per control cycle, with a header naming every column.

use std::io::{self, Write};

use nalgebra::Vector3;

/// The columns of one cycle, borrowed from the run loop.
pub struct Row<'a> {
    /// Time (s).
    pub t: f64,
    /// Configuration (nq).
    pub q: &'a [f64],
    /// Velocity (nv).
    pub v: &'a [f64],
    /// Actuated torques (n actuated).
    pub tau: &'a [f64],
    /// Contact-point forces of the controller, world frame, padded to the log's capacity.
    pub forces: &'a [Vector3<f64>],
    /// Measured CoM (m).
    pub com: Vector3<f64>,
    /// Measured ZMP (m), NaN when there is no normal force.
    pub zmp: Vector3<f64>,
    /// The plan of the phase's CoM task on `x` and `y` (a walk's pattern generator): its
    /// reference `c_ref` and the ZMP of the cart-table model `c_ref − (z_c/g) c̈_ref`, as
    /// `[c_x, c_y, p_x, p_y]` (m), NaN without such a task.
    pub plan: [f64; 4],
    /// Error norm of each task (NaN when inactive).
    pub task_errors: &'a [f64],
    /// Reference value of each task, its components in order, tasks in the order of
    /// [`Columns::references`] (NaN when the task is not in the phase).
    pub references: &'a [f64],
    /// Slack norm of each level (NaN past the phase's levels).
    pub slacks: &'a [f64],
    /// Wall-clock time of the control cycle (s).
    pub cycle_time: f64,
    /// Wall-clock time of the HQP solve inside the cycle (s).
    pub solve_time: f64,
}

/// The column names of the log, in order.
pub struct Columns {
    /// Names of the configuration entries.
    pub q: Vec<String>,
    /// Names of the velocity entries.
    pub v: Vec<String>,
    /// Names of the actuated joints.
    pub tau: Vec<String>,
    /// Number of contact-point force columns (3 each).
    pub points: usize,
    /// Task names.
    pub tasks: Vec<String>,
    /// Reference dimension of each task of `tasks`.
    pub references: Vec<usize>,
    /// Number of level slack columns.
    pub levels: usize,
}

/// Writes the header line.
pub fn write_header(out: &mut dyn Write, columns: &Columns) -> io::Result<()> {
    write!(out, "t")?;
    for name in &columns.q {
        write!(out, ",q:{name}")?;
    }
    for name in &columns.v {
        write!(out, ",v:{name}")?;
    }
    for name in &columns.tau {
        write!(out, ",tau:{name}")?;
    }
    for point in 0..columns.points {
        for axis in ["x", "y", "z"] {
            write!(out, ",f:{point}:{axis}")?;
        }
    }
    write!(
        out,
        ",com:x,com:y,com:z,zmp:x,zmp:y,plan:com:x,plan:com:y,plan:zmp:x,plan:zmp:y"
    )?;
    for name in &columns.tasks {
        write!(out, ",error:{name}")?;
    }
    for (name, &dim) in columns.tasks.iter().zip(&columns.references) {
        for k in 0..dim {
            write!(out, ",ref:{name}:{k}")?;
        }
    }
    for level in 0..columns.levels {
        write!(out, ",slack:{level}")?;
    }
    writeln!(out, ",cycle_us,solve_us")
}

fn number(out: &mut dyn Write, x: f64) -> io::Result<()> {
    if x.is_finite() {
        write!(out, ",{x}")
    } else {
        write!(out, ",")
    }
}

/// Writes one row; non-finite values are written as empty fields.
pub fn write_row(out: &mut dyn Write, row: &Row) -> io::Result<()> {
    write!(out, "{}", row.t)?;
    for &x in row.q.iter().chain(row.v).chain(row.tau) {
        number(out, x)?;
    }
    for f in row.forces {
        for &x in f.iter() {
            number(out, x)?;
        }
    }
    for &x in row
        .com
        .iter()
        .chain(row.zmp.iter().take(2))
        .chain(&row.plan)
    {
        number(out, x)?;
    }
    for &x in row
        .task_errors
        .iter()
        .chain(row.references)
        .chain(row.slacks)
    {
        number(out, x)?;
    }
    number(out, row.cycle_time * 1e6)?;
    number(out, row.solve_time * 1e6)?;
    writeln!(out)
}
