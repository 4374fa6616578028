//! Loading what a piece names, for `sotc check` and `sotc compile`: the URDF (read and loaded
//! as a model) and the trajectory files, with their paths made relative to the schedule.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use sot_compiler::lower::{files_named, robot_request};
use sot_compiler::paths::relative_path;
use sot_compiler::{Checked, FileInput, Inputs, RobotInput};
use sot_model::model::Model;

/// The robot and files of one piece, owned, to lend to the core as [`Inputs`].
pub struct Loaded {
    urdf_text: String,
    urdf_schedule_path: String,
    urdf_display: String,
    model: Model,
    files: BTreeMap<String, FileInput>,
}

/// Why the robot could not be loaded: the message, and the exit status (1 input, 2 IO).
pub struct LoadFailure {
    /// The exit status.
    pub status: u8,
    /// The rendered message.
    pub message: String,
}

impl Loaded {
    /// The inputs of the core.
    pub fn inputs(&self) -> Inputs<'_> {
        Inputs::new(
            RobotInput {
                urdf_text: &self.urdf_text,
                schedule_path: &self.urdf_schedule_path,
                display_path: &self.urdf_display,
                model: &self.model,
            },
            &self.files,
        )
    }
}

/// The absolute form of `path`, from the current directory when relative.
fn absolute(path: &Path) -> PathBuf {
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    }
}

/// `target` relative to the directory `base`, with `/` separators.
pub fn relative(base: &Path, target: &Path) -> String {
    relative_path(&absolute(base), &absolute(target))
}

/// Loads the robot and files of `piece` (read from `piece_path`) for a schedule written into
/// `schedule_dir`, naming files in messages relative to the current directory. `Ok(None)` when
/// the piece declares no robot.
pub fn load(
    piece_path: &Path,
    checked: &Checked,
    schedule_dir: &Path,
) -> Result<Option<Loaded>, LoadFailure> {
    load_shown_from(piece_path, checked, schedule_dir, Path::new("."))
}

/// [`load`], naming files in messages relative to `shown_from` instead of the current
/// directory (the tests name them from the workspace root, whatever directory they run in).
pub fn load_shown_from(
    piece_path: &Path,
    checked: &Checked,
    schedule_dir: &Path,
    shown_from: &Path,
) -> Result<Option<Loaded>, LoadFailure> {
    let Some(request) = robot_request(&checked.piece) else {
        return Ok(None);
    };
    let piece_dir = piece_path.parent().unwrap_or(Path::new("."));
    let urdf_path = piece_dir.join(&request.urdf);
    let urdf_display = relative(shown_from, &urdf_path);
    let urdf_text = std::fs::read_to_string(&urdf_path).map_err(|error| LoadFailure {
        status: 2,
        message: format!(
            "error: cannot read the URDF `{urdf_display}` named by `{}`: {error}\n  help: the path in `robot ... = urdf \"{}\"` is relative to the piece\n",
            piece_path.display(),
            request.urdf
        ),
    })?;
    let (model, _warnings) = Model::from_urdf_str(&urdf_text, request.base).map_err(|error| {
        let report = miette::Report::new(error.in_file(&urdf_display));
        LoadFailure {
            status: 1,
            message: format!("{report:?}\n"),
        }
    })?;
    let mut files = BTreeMap::new();
    for name in files_named(checked) {
        let path = piece_dir.join(&name);
        let bytes = std::fs::read(&path)
            .map_err(|error| format!("cannot read `{}`: {error}", relative(shown_from, &path)));
        files.insert(
            name,
            FileInput {
                schedule_path: relative(schedule_dir, &path),
                bytes,
            },
        );
    }
    Ok(Some(Loaded {
        urdf_schedule_path: relative(schedule_dir, &urdf_path),
        urdf_text,
        urdf_display,
        model,
        files,
    }))
}
