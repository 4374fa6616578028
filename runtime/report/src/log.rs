//! The run log `log.csv` read back into columns, with errors that name the file and the line.

use std::collections::HashMap;
use std::path::Path;

use crate::ReportError;

/// The log's columns, by name, each one value per cycle (NaN for an empty field).
#[derive(Debug)]
pub struct Log {
    /// Column names, in file order.
    pub names: Vec<String>,
    /// Column values, (columns × rows).
    pub columns: Vec<Vec<f64>>,
    index: HashMap<String, usize>,
}

impl Log {
    /// Parses the text of a log written by `sotc run`; `path` only names the file in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Log, ReportError> {
        let mut lines = text.lines();
        let header = lines.next().ok_or_else(|| ReportError::Log {
            path: path.to_path_buf(),
            line: 1,
            problem: "the file is empty, without a header".into(),
        })?;
        let names: Vec<String> = header.split(',').map(str::to_string).collect();
        if names.first().map(String::as_str) != Some("t") {
            return Err(ReportError::Log {
                path: path.to_path_buf(),
                line: 1,
                problem: "the header does not start with `t`, so this is not a run log".into(),
            });
        }
        let mut columns = vec![Vec::new(); names.len()];
        for (n, line) in lines.enumerate() {
            if line.is_empty() {
                continue;
            }
            let mut fields = 0;
            for (k, field) in line.split(',').enumerate() {
                fields += 1;
                let Some(column) = columns.get_mut(k) else {
                    break;
                };
                let value = if field.is_empty() {
                    f64::NAN
                } else {
                    field.parse::<f64>().map_err(|_| ReportError::Log {
                        path: path.to_path_buf(),
                        line: n + 2,
                        problem: format!(
                            "field {} (`{}`) is not a number: `{field}`",
                            k + 1,
                            names[k]
                        ),
                    })?
                };
                column.push(value);
            }
            if fields != names.len() {
                return Err(ReportError::Log {
                    path: path.to_path_buf(),
                    line: n + 2,
                    problem: format!(
                        "the row has {fields} fields but the header names {}",
                        names.len()
                    ),
                });
            }
        }
        let index = names
            .iter()
            .enumerate()
            .map(|(k, n)| (n.clone(), k))
            .collect();
        Ok(Log {
            names,
            columns,
            index,
        })
    }

    /// The number of rows (cycles).
    pub fn rows(&self) -> usize {
        self.columns[0].len()
    }

    /// The column called `name`, if the log has it.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.index.get(name).map(|&k| self.columns[k].as_slice())
    }

    /// The columns whose names start with `prefix`, in file order, with the rest of the name.
    pub fn with_prefix<'a>(
        &'a self,
        prefix: &'a str,
    ) -> impl Iterator<Item = (&'a str, &'a [f64])> {
        self.names
            .iter()
            .zip(&self.columns)
            .filter_map(move |(n, c)| n.strip_prefix(prefix).map(|rest| (rest, c.as_slice())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_fields_are_nan_and_short_rows_are_errors() {
        let log = Log::parse("t,a,b\n0,1,\n0.5,,2\n", Path::new("log.csv")).unwrap();
        assert_eq!(log.rows(), 2);
        assert!(log.column("b").unwrap()[0].is_nan());
        assert_eq!(log.column("b").unwrap()[1], 2.0);
        let error = Log::parse("t,a\n0\n", Path::new("log.csv")).unwrap_err();
        assert!(error.to_string().contains("log.csv:2"), "{error}");
        let error = Log::parse("t,a\n0,x\n", Path::new("log.csv")).unwrap_err();
        assert!(error.to_string().contains("`x`"), "{error}");
        assert!(matches!(error, ReportError::Log { .. }), "{error}");
    }
}
