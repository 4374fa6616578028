//! A recorded torque trajectory read from CSV, replayed with a zero-order hold.
//!
//! The format: a header `t,<joint>,<joint>,…` naming actuated joints of the model, then one row
//! per sample with the time in seconds (strictly increasing) and the torques. Joints not named get
//! zero torque. Blank lines and lines starting with `#` are skipped. Fields are plain numbers
//! (no quoting).

/// A problem in a torque CSV file, located by line and column (both 1-based).
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
#[error("line {line}, column {column}: {message}")]
#[diagnostic(code(sot::sim::torque_csv), help("{help}"))]
pub struct TorqueCsvError {
    /// Line of the problem.
    pub line: usize,
    /// Column (field number) of the problem.
    pub column: usize,
    /// What is wrong.
    pub message: String,
    /// What to change.
    pub help: String,
}

/// Torque samples for the actuated joints, in the model's actuated order.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueTable {
    /// Sample times (s), strictly increasing, (nsamples).
    times: Vec<f64>,
    /// Torques, row-major (nsamples × n_actuated).
    torques: Vec<f64>,
    /// Number of actuated joints.
    n_actuated: usize,
    /// Index of the last sample returned, so that monotone queries take constant time.
    cursor: usize,
}

impl TorqueTable {
    /// Parses `text`, mapping header names onto `actuated_joints` (the model's order).
    pub fn parse(text: &str, actuated_joints: &[String]) -> Result<Self, TorqueCsvError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (header_line, header) = lines.next().ok_or_else(|| TorqueCsvError {
            line: 1,
            column: 1,
            message: "the file has no header".into(),
            help: "start with a header `t,<joint>,…` naming actuated joints".into(),
        })?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        if names[0] != "t" {
            return Err(TorqueCsvError {
                line: header_line,
                column: 1,
                message: format!("the first column is `{}`, expected `t`", names[0]),
                help: "name the first column `t` (time in seconds)".into(),
            });
        }
        let mut column_joint = Vec::with_capacity(names.len() - 1);
        for (c, name) in names.iter().enumerate().skip(1) {
            let Some(j) = actuated_joints.iter().position(|a| a == name) else {
                let suggestion =
                    crate::error::closest_name(name, actuated_joints.iter().map(String::as_str));
                return Err(TorqueCsvError {
                    line: header_line,
                    column: c + 1,
                    message: format!("`{name}` is not an actuated joint of the model"),
                    help: match suggestion {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => "name actuated joints of the URDF".into(),
                    },
                });
            };
            if column_joint.contains(&j) {
                return Err(TorqueCsvError {
                    line: header_line,
                    column: c + 1,
                    message: format!("joint `{name}` has two columns"),
                    help: "keep one column per joint".into(),
                });
            }
            column_joint.push(j);
        }
        let n_actuated = actuated_joints.len();
        let mut times = Vec::new();
        let mut torques = Vec::new();
        for (line, row) in lines {
            let fields: Vec<&str> = row.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(TorqueCsvError {
                    line,
                    column: fields.len().min(names.len()) + 1,
                    message: format!(
                        "the row has {} fields, the header has {}",
                        fields.len(),
                        names.len()
                    ),
                    help: "give one value per header column".into(),
                });
            }
            let mut values = fields.iter().enumerate().map(|(c, f)| {
                f.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| TorqueCsvError {
                        line,
                        column: c + 1,
                        message: format!("`{f}` is not a finite number"),
                        help: "write a decimal number such as `-1.5e-2`".into(),
                    })
            });
            let t = values.next().expect("the row has a time field")?;
            if let Some(&last) = times.last() {
                if t <= last {
                    return Err(TorqueCsvError {
                        line,
                        column: 1,
                        message: format!("time {t} does not follow the previous time {last}"),
                        help: "sort the rows by strictly increasing time".into(),
                    });
                }
            }
            times.push(t);
            let start = torques.len();
            torques.resize(start + n_actuated, 0.0);
            for (value, &j) in values.zip(&column_joint) {
                torques[start + j] = value?;
            }
        }
        if times.is_empty() {
            return Err(TorqueCsvError {
                line: header_line + 1,
                column: 1,
                message: "the file has a header but no samples".into(),
                help: "add at least one row of torques".into(),
            });
        }
        Ok(Self {
            times,
            torques,
            n_actuated,
            cursor: 0,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether the table has no samples (never true for a parsed table).
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Time of the last sample (s).
    pub fn end_time(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// Writes into `tau` (n_actuated) the torques of the last sample at or before `t`, zero before
    /// the first sample (zero-order hold).
    pub fn torques_at(&mut self, t: f64, tau: &mut [f64]) {
        debug_assert_eq!(tau.len(), self.n_actuated);
        if t < self.times[0] {
            tau.fill(0.0);
            return;
        }
        if self.times[self.cursor] > t {
            self.cursor = 0;
        }
        while self.cursor + 1 < self.times.len() && self.times[self.cursor + 1] <= t {
            self.cursor += 1;
        }
        let row = &self.torques[self.cursor * self.n_actuated..(self.cursor + 1) * self.n_actuated];
        tau.copy_from_slice(row);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joints() -> Vec<String> {
        vec!["hip".into(), "knee".into()]
    }

    #[test]
    fn holds_each_sample_until_the_next() {
        let mut table =
            TorqueTable::parse("# recorded\nt,knee,hip\n0.0,1,2\n0.5,3,4\n", &joints()).unwrap();
        let mut tau = [9.0; 2];
        table.torques_at(-0.1, &mut tau);
        assert_eq!(tau, [0.0, 0.0]);
        table.torques_at(0.2, &mut tau);
        assert_eq!(tau, [2.0, 1.0]);
        table.torques_at(0.5, &mut tau);
        assert_eq!(tau, [4.0, 3.0]);
        table.torques_at(0.1, &mut tau);
        assert_eq!(tau, [2.0, 1.0]);
        assert_eq!(table.end_time(), 0.5);
    }

    #[test]
    fn missing_joints_get_zero() {
        let mut table = TorqueTable::parse("t,knee\n0,5\n", &joints()).unwrap();
        let mut tau = [9.0; 2];
        table.torques_at(1.0, &mut tau);
        assert_eq!(tau, [0.0, 5.0]);
    }

    #[test]
    fn errors_name_line_column_and_fix() {
        let cases = [
            ("", 1, 1, "no header"),
            ("time,hip\n", 1, 1, "expected `t`"),
            ("t,hp\n0,1\n", 1, 2, "`hp` is not an actuated joint"),
            ("t,hip,hip\n", 1, 3, "two columns"),
            ("t,hip\n0,1\n0.1\n", 3, 2, "1 fields"),
            ("t,hip\n0,abc\n", 2, 2, "`abc` is not a finite number"),
            ("t,hip\n0,nan\n", 2, 2, "not a finite number"),
            ("t,hip\n0.2,1\n0.1,1\n", 3, 1, "does not follow"),
            ("t,hip\n", 2, 1, "no samples"),
        ];
        for (text, line, column, message) in cases {
            let error = TorqueTable::parse(text, &joints()).unwrap_err();
            assert_eq!(
                (error.line, error.column),
                (line, column),
                "{text:?}: {error}"
            );
            assert!(error.message.contains(message), "{text:?}: {error}");
        }
        let error = TorqueTable::parse("t,hp\n0,1\n", &joints()).unwrap_err();
        assert_eq!(error.help, "did you mean `hip`?");
    }
}
