//! One analysis of a document: the same checks as `sotc check` (parse, checks, then the checks
//! against the robot when the piece has no error without it), plus the index of its names.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use sot_compiler::lower::{files_named, robot_request};
use sot_compiler::{FileInput, Inputs, Problem, RobotInput};
use sot_lang::ast::Piece;
use sot_lang::{ItemCache, Span};

use crate::index::Index;
use crate::robot::{LoadProblem, LoadedRobot};

/// What the server knows of one version of a document.
pub struct Analysis {
    /// The items that parsed (with the standard library's items when the piece parsed).
    pub piece: Piece,
    /// Every problem, sorted by place.
    pub problems: Vec<Problem>,
    /// Why the robot could not be loaded, at the span of the URDF path.
    pub load_problem: Option<(Span, LoadProblem)>,
    /// The robot, when it loaded.
    pub robot: Option<LoadedRobot>,
    /// The absolute paths of the files the piece reads: the URDF, the SRDF, trajectories.
    pub files: Vec<PathBuf>,
    /// The names of the piece.
    pub index: Index,
}

/// Analyses `source`, the text of the piece at `path` (`None` for a piece not on disk, whose
/// robot paths are relative to the current directory). `read` reads a file, from the editor
/// when it is open; `cached` is the previous robot, reused when unchanged; `items` holds the
/// items of the previous version, reused when their text is unchanged. The problems are those
/// of `sotc check`, found without building the schedule.
pub fn analyze(
    source: &str,
    path: Option<&Path>,
    read: &dyn Fn(&Path) -> std::io::Result<String>,
    cached: Option<LoadedRobot>,
    items: &mut ItemCache,
) -> Analysis {
    let checked = sot_compiler::check_parsed(sot_lang::parse_reusing(source, items));
    let index = Index::new(&checked.piece, source);
    let piece_dir = path.and_then(Path::parent).map_or_else(
        || std::env::current_dir().unwrap_or_default(),
        Path::to_path_buf,
    );
    let mut files = Vec::new();
    let mut load_problem = None;
    let robot = robot_request(&checked.piece).and_then(|request| {
        files.push(piece_dir.join(&request.urdf));
        match LoadedRobot::load(&request, &piece_dir, read, cached) {
            Ok(robot) => Some(robot),
            Err(problem) => {
                load_problem = Some((request.span, problem));
                None
            }
        }
    });
    let mut analysis = Analysis {
        piece: Piece {
            items: Vec::new(),
            span: checked.piece.span,
        },
        problems: Vec::new(),
        load_problem,
        robot: None,
        files,
        index,
    };
    let problems = match &robot {
        Some(robot) if !checked.has_errors() => {
            let mut named = BTreeMap::new();
            for name in files_named(&checked) {
                let file = piece_dir.join(&name);
                let bytes =
                    std::fs::read(&file).map_err(|error| format!("cannot read `{name}`: {error}"));
                analysis.files.push(file);
                named.insert(
                    name.clone(),
                    FileInput {
                        schedule_path: name,
                        bytes,
                    },
                );
            }
            let inputs = Inputs::new(
                RobotInput {
                    urdf_text: &robot.text,
                    schedule_path: &robot.display,
                    display_path: &robot.display,
                    model: &robot.model,
                },
                &named,
            );
            let checked = sot_compiler::check_against_robot(checked, inputs);
            analysis.piece = checked.piece;
            checked.problems
        }
        _ => {
            analysis.piece = checked.piece;
            checked.problems
        }
    };
    analysis.problems = problems;
    analysis.robot = robot;
    analysis
}
