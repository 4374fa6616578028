//! The CSV log of a simulation: one row per period with t, q, v, contact forces and fall events.
//!
//! The header names every column: `t`, then `q:<name>` for each configuration entry, `v:<name>`
//! for each velocity entry (base entries are `base_x … base_qw` and `base_vx … base_wz`, joint
//! entries are the joint names), then `f:<body>:x|y|z` for the net ground contact force on each
//! body that has contact candidates (world frame, N), and last `fall`: the fall events of the row,
//! as `base_low`, `touch:<body>` or `slip:<foot frame>`, separated by `;`. Numbers are written in
//! their shortest round-trip form, so a log is deterministic and can be read back exactly.

use std::io::{self, Write};

use nalgebra::Vector3;

use crate::fall::FallKind;
use crate::Simulator;

/// Writes a simulation log as CSV. Rows are written without allocation.
#[derive(Debug)]
pub struct CsvLog<W: Write> {
    out: W,
    /// Bodies with candidates, in column order.
    bodies: Vec<usize>,
    /// Net force on each of `bodies` (scratch), (nbodies with candidates).
    forces: Vec<Vector3<f64>>,
    /// Fall events already written.
    events_written: usize,
}

impl<W: Write> CsvLog<W> {
    /// Starts a log of `sim` on `out`, writing the header.
    pub fn new(mut out: W, sim: &Simulator) -> io::Result<Self> {
        let mut bodies: Vec<usize> = sim.candidates().iter().map(|c| c.body).collect();
        bodies.dedup();
        write!(out, "t")?;
        for name in sim.robot.q_names() {
            write!(out, ",q:{name}")?;
        }
        for name in sim.robot.v_names() {
            write!(out, ",v:{name}")?;
        }
        for &b in &bodies {
            let name = sim.body_name(b);
            write!(out, ",f:{name}:x,f:{name}:y,f:{name}:z")?;
        }
        writeln!(out, ",fall")?;
        Ok(Self {
            forces: vec![Vector3::zeros(); bodies.len()],
            bodies,
            out,
            events_written: 0,
        })
    }

    /// Writes the row of the current state of `sim`, with the events since the last row.
    pub fn write_row(&mut self, sim: &Simulator) -> io::Result<()> {
        write!(self.out, "{}", sim.time())?;
        for x in sim.q().iter().chain(sim.v().iter()) {
            write!(self.out, ",{x}")?;
        }
        self.forces.iter_mut().for_each(|f| *f = Vector3::zeros());
        let mut k = 0;
        for (c, f) in sim.candidates().iter().zip(sim.contact_forces()) {
            while self.bodies[k] != c.body {
                k += 1;
            }
            self.forces[k] += f;
        }
        for f in &self.forces {
            write!(self.out, ",{},{},{}", f.x, f.y, f.z)?;
        }
        write!(self.out, ",")?;
        let events = sim.fall_events();
        for (i, event) in events[self.events_written..].iter().enumerate() {
            if i > 0 {
                write!(self.out, ";")?;
            }
            match event.kind {
                FallKind::BaseLow { .. } => write!(self.out, "base_low")?,
                FallKind::BodyTouch { body } => write!(self.out, "touch:{}", sim.body_name(body))?,
                FallKind::FootSlip { foot, .. } => {
                    write!(self.out, "slip:{}", sim.options().feet[foot].frame)?
                }
            }
        }
        self.events_written = events.len();
        writeln!(self.out)
    }

    /// Flushes the output.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    /// The output, after flushing.
    pub fn into_inner(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}
