//! Sampled trajectories: CSV tables with a header row and a time column, checked on load.

use std::collections::BTreeMap;
use std::path::Path;

use miette::Diagnostic;
use thiserror::Error;

use super::robot::content_hash;

/// A numeric table read from CSV: named columns of equal length.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledTable {
    /// Column names, in file order.
    names: Vec<String>,
    /// Column values, column-major, one `Vec` per name.
    columns: Vec<Vec<f64>>,
}

/// Why a trajectory file cannot be used. Every error names the file.
#[derive(Debug, Error, Diagnostic)]
pub enum TrajectoryError {
    /// The file could not be read.
    #[error("cannot read trajectory file `{file}`: {reason}")]
    #[diagnostic(
        code(sot::trajectory::io),
        help("check that the file exists beside the schedule, at the path the schedule gives")
    )]
    Io {
        /// The file.
        file: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The file is not the one the schedule was compiled with.
    #[error("trajectory file `{file}` changed since the schedule was compiled")]
    #[diagnostic(
        code(sot::trajectory::hash_mismatch),
        help("compile the piece again with `sotc compile` so the schedule records this file (the schedule expects SHA-256 {expected}, the file has {found})")
    )]
    HashMismatch {
        /// The file.
        file: String,
        /// The hash in the schedule.
        expected: String,
        /// The hash of the file.
        found: String,
    },
    /// The file has no header row.
    #[error("trajectory file `{file}` is empty")]
    #[diagnostic(
        code(sot::trajectory::empty),
        help("start the file with a header row naming the columns, like `t,x,y`")
    )]
    Empty {
        /// The file.
        file: String,
    },
    /// The header row has an empty or repeated name.
    #[error("{file}:{line}: column {column} of the header is {problem}")]
    #[diagnostic(
        code(sot::trajectory::bad_header),
        help("give every column a distinct, non-empty name, like `t,x,y`")
    )]
    BadHeader {
        /// The file.
        file: String,
        /// The 1-based line.
        line: usize,
        /// The 1-based column.
        column: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// A row has the wrong number of fields.
    #[error("{file}:{line}: expected {expected} fields like the header, found {found}")]
    #[diagnostic(
        code(sot::trajectory::ragged_row),
        help("give every row one number per header column, separated by commas")
    )]
    RaggedRow {
        /// The file.
        file: String,
        /// The 1-based line.
        line: usize,
        /// The number of header columns.
        expected: usize,
        /// The number of fields in the row.
        found: usize,
    },
    /// A field is not a finite number.
    #[error("{file}:{line}: field {column} (`{name}`) is `{text}`, not a finite number")]
    #[diagnostic(
        code(sot::trajectory::bad_number),
        help("write a decimal number such as `0.25` or `-1e-3`")
    )]
    BadNumber {
        /// The file.
        file: String,
        /// The 1-based line.
        line: usize,
        /// The 1-based field index.
        column: usize,
        /// The column's name.
        name: String,
        /// The field as written.
        text: String,
    },
    /// The time column does not strictly increase.
    #[error("{file}:{line}: time `{time}` does not come after the previous row's `{previous}`")]
    #[diagnostic(
        code(sot::trajectory::time_not_increasing),
        help("sort the rows by time and remove rows with repeated times")
    )]
    TimeNotIncreasing {
        /// The file.
        file: String,
        /// The 1-based line.
        line: usize,
        /// The time on this row.
        time: f64,
        /// The time on the previous row.
        previous: f64,
    },
    /// The file has a header but no data rows.
    #[error("trajectory file `{file}` has a header but no samples")]
    #[diagnostic(
        code(sot::trajectory::no_samples),
        help("add at least one row of numbers below the header")
    )]
    NoSamples {
        /// The file.
        file: String,
    },
    /// The schedule refers to a file that was not loaded.
    #[error("trajectory file `{file}` was not loaded")]
    #[diagnostic(
        code(sot::trajectory::not_loaded),
        help("load the schedule's trajectories with `Trajectories::load` before evaluating it")
    )]
    NotLoaded {
        /// The file.
        file: String,
    },
    /// A column the schedule asks for is not in the file.
    #[error("trajectory file `{file}` has no column `{column}`")]
    #[diagnostic(
        code(sot::trajectory::unknown_column),
        help("use one of the header's columns ({available}), or add the column to the file")
    )]
    UnknownColumn {
        /// The file.
        file: String,
        /// The missing column.
        column: String,
        /// The header's columns, comma-separated.
        available: String,
    },
}

impl SampledTable {
    /// Parses CSV text: a header row of column names, then rows of numbers, separated by commas
    /// (spaces around fields are ignored; blank lines and lines starting with `#` are skipped).
    /// `time_column` must strictly increase. `file` names the file in errors.
    pub fn from_csv_str(
        text: &str,
        file: &str,
        time_column: &str,
    ) -> Result<SampledTable, TrajectoryError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(index, line)| (index + 1, line.trim()))
            .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'));
        let Some((header_line, header)) = lines.next() else {
            return Err(TrajectoryError::Empty { file: file.into() });
        };
        let names: Vec<String> = header
            .split(',')
            .map(|name| name.trim().to_owned())
            .collect();
        for (index, name) in names.iter().enumerate() {
            let problem = if name.is_empty() {
                Some("empty".to_owned())
            } else if names[..index].contains(name) {
                Some(format!("`{name}`, a repeated name"))
            } else {
                None
            };
            if let Some(problem) = problem {
                return Err(TrajectoryError::BadHeader {
                    file: file.into(),
                    line: header_line,
                    column: index + 1,
                    problem,
                });
            }
        }
        let time_index = column_index(&names, file, time_column)?;
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        for (line, row) in lines {
            let fields: Vec<&str> = row.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(TrajectoryError::RaggedRow {
                    file: file.into(),
                    line,
                    expected: names.len(),
                    found: fields.len(),
                });
            }
            for (index, field) in fields.iter().enumerate() {
                let number = field.parse::<f64>().ok().filter(|value| value.is_finite());
                let Some(number) = number else {
                    return Err(TrajectoryError::BadNumber {
                        file: file.into(),
                        line,
                        column: index + 1,
                        name: names[index].clone(),
                        text: (*field).to_owned(),
                    });
                };
                if index == time_index {
                    if let Some(&previous) = columns[index].last() {
                        if number <= previous {
                            return Err(TrajectoryError::TimeNotIncreasing {
                                file: file.into(),
                                line,
                                time: number,
                                previous,
                            });
                        }
                    }
                }
                columns[index].push(number);
            }
        }
        if columns[time_index].is_empty() {
            return Err(TrajectoryError::NoSamples { file: file.into() });
        }
        Ok(SampledTable { names, columns })
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Whether the table has no rows (never true for a table that loaded).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column names, in file order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The column called `name`; `file` names the file in the error.
    pub fn column(&self, name: &str, file: &str) -> Result<&[f64], TrajectoryError> {
        let index = column_index(&self.names, file, name)?;
        Ok(&self.columns[index])
    }
}

fn column_index(names: &[String], file: &str, column: &str) -> Result<usize, TrajectoryError> {
    names
        .iter()
        .position(|name| name == column)
        .ok_or_else(|| TrajectoryError::UnknownColumn {
            file: file.into(),
            column: column.into(),
            available: names
                .iter()
                .map(|name| format!("`{name}`"))
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// The trajectory files a schedule uses, loaded and checked against their hashes, keyed by
/// their path as the schedule writes it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectories {
    /// Tables by relative path, with the time column they were checked for.
    tables: BTreeMap<(String, String), SampledTable>,
}

impl Trajectories {
    /// An empty set, for schedules that use no trajectory file.
    pub fn new() -> Trajectories {
        Trajectories::default()
    }

    /// Adds a table parsed from `text`, checking the content hash `sha256` first. `path` is
    /// the path as the schedule writes it.
    pub fn insert_csv(
        &mut self,
        path: &str,
        sha256: &str,
        time_column: &str,
        text: &str,
    ) -> Result<(), TrajectoryError> {
        let found = content_hash(text.as_bytes());
        if found != sha256 {
            return Err(TrajectoryError::HashMismatch {
                file: path.into(),
                expected: sha256.into(),
                found,
            });
        }
        let table = SampledTable::from_csv_str(text, path, time_column)?;
        self.tables
            .insert((path.to_owned(), time_column.to_owned()), table);
        Ok(())
    }

    /// Loads every trajectory file `schedule` refers to, from paths relative to `base_dir`
    /// (the schedule file's directory).
    pub fn load(
        schedule: &super::Schedule,
        base_dir: &Path,
    ) -> Result<Trajectories, TrajectoryError> {
        let mut trajectories = Trajectories::new();
        for (path, sha256, time_column) in super::eval::sampled_sources(schedule) {
            if trajectories
                .tables
                .contains_key(&(path.to_owned(), time_column.to_owned()))
            {
                continue;
            }
            let text = std::fs::read_to_string(base_dir.join(path)).map_err(|error| {
                TrajectoryError::Io {
                    file: path.into(),
                    reason: error.to_string(),
                }
            })?;
            trajectories.insert_csv(path, sha256, time_column, &text)?;
        }
        Ok(trajectories)
    }

    /// The table loaded for `path` with time column `time_column`.
    pub fn get(&self, path: &str, time_column: &str) -> Option<&SampledTable> {
        self.tables.get(&(path.to_owned(), time_column.to_owned()))
    }
}
