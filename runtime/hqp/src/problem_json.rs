//! A problem written in the JSON form that `sotc hqp solve` reads (`docs/hqp.md`), so that a
//! stack captured from the controller can be solved again, tested and timed beside other solvers.

use std::fmt::Write;

use super::{Problem, Regularization};

impl Problem {
    /// The problem's rows in use as `{"n", "levels": [{"name", "equalities": {"A", "b"},
    /// "inequalities": {"C", "lower", "upper"}, "damping"}]}`, one line: the input of
    /// `sotc hqp solve`.
    ///
    /// Numbers are written in their shortest round-trip form, so the text parses back to the
    /// same bits. An absent (infinite) bound is `null`; so is a non-finite coefficient or target,
    /// which the reader then rejects by its JSON path, as the solver rejects it with
    /// `Status::InvalidInput`. The format has no regularisation: it always reads back as least
    /// norm, so a problem with [`Regularization::Target`] or [`Regularization::Off`] gives `None`.
    pub fn to_json(&self) -> Option<String> {
        if self.regularization != Regularization::LeastNorm {
            return None;
        }
        let mut out = String::new();
        // Writing into a `String` cannot fail.
        let _ = write!(out, "{{\"n\":{},\"levels\":[", self.n());
        for (k, level) in self.levels.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            out.push_str("{\"name\":");
            string(&mut out, &level.name);
            let eq = &level.equalities;
            out.push_str(",\"equalities\":{\"A\":[");
            for i in 0..eq.rows() {
                if i > 0 {
                    out.push(',');
                }
                numbers(&mut out, eq.a.row(i));
            }
            out.push_str("],\"b\":");
            numbers(&mut out, &eq.b[..eq.rows()]);
            let ineq = &level.inequalities;
            out.push_str("},\"inequalities\":{\"C\":[");
            for i in 0..ineq.rows() {
                if i > 0 {
                    out.push(',');
                }
                numbers(&mut out, ineq.c.row(i));
            }
            out.push_str("],\"lower\":");
            numbers(&mut out, &ineq.lower[..ineq.rows()]);
            out.push_str(",\"upper\":");
            numbers(&mut out, &ineq.upper[..ineq.rows()]);
            out.push_str("},\"damping\":");
            number(&mut out, level.damping);
            out.push('}');
        }
        out.push_str("]}");
        Some(out)
    }
}

/// `v` in its shortest round-trip form (Rust's `Debug` of `f64`, which is valid JSON for every
/// finite value), or `null`.
fn number(out: &mut String, v: f64) {
    if v.is_finite() {
        let _ = write!(out, "{v:?}");
    } else {
        out.push_str("null");
    }
}

/// `values` as a JSON array.
fn numbers(out: &mut String, values: &[f64]) {
    out.push('[');
    for (i, &v) in values.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        number(out, v);
    }
    out.push(']');
}

/// `s` as a JSON string, with the escapes JSON requires.
fn string(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

#[cfg(test)]
mod tests {
    use super::super::{LevelCapacity, Problem, Regularization};

    #[test]
    fn numbers_are_written_in_shortest_round_trip_form_and_absent_bounds_as_null() {
        let caps = [LevelCapacity {
            equalities: 1,
            inequalities: 1,
        }];
        let mut problem = Problem::new(2, &caps);
        problem.levels[0].name = "a \"task\"".to_string();
        problem.levels[0]
            .equalities
            .set_row(0, &[0.1, -1e-300], 1e22);
        problem.levels[0]
            .inequalities
            .set_row(0, &[1.0, 0.0], None, Some(2.5));
        problem.levels[0].damping = 0.25;
        assert_eq!(
            problem.to_json().expect("least norm"),
            "{\"n\":2,\"levels\":[{\"name\":\"a \\\"task\\\"\",\
             \"equalities\":{\"A\":[[0.1,-1e-300]],\"b\":[1e22]},\
             \"inequalities\":{\"C\":[[1.0,0.0]],\"lower\":[null],\"upper\":[2.5]},\
             \"damping\":0.25}]}"
        );
        problem.regularization = Regularization::Off;
        assert_eq!(problem.to_json(), None);
    }
}
