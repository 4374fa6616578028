//! The robot of a piece as the server sees it: the URDF read from disk (or from the editor,
//! when the URDF is open), loaded as a model, whose raw-XML index (`Model::urdf_index`) says
//! where each link and joint is written. A loaded robot is kept while its text does not change.

use std::path::{Path, PathBuf};

use sot_compiler::lower::RobotRequest;
use sot_model::model::{BaseKind, Model};

/// A URDF loaded as a model, with its text.
pub struct LoadedRobot {
    /// The absolute path of the URDF.
    pub path: PathBuf,
    /// The path as messages name it (as written in the piece).
    pub display: String,
    /// The URDF text.
    pub text: String,
    /// The model with the base the piece asks for.
    pub model: Model,
    /// How the base is attached.
    pub base: BaseKind,
}

/// Why a piece's robot could not be loaded: a message for the diagnostic at the URDF path.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadProblem {
    /// The absolute path of the URDF.
    pub path: PathBuf,
    /// What went wrong, lowercase, without a period.
    pub message: String,
    /// What to change.
    pub help: String,
}

impl LoadedRobot {
    /// Loads the robot `request` names, relative to the directory `piece_dir`, reading the
    /// URDF with `read` (which looks at open documents before the disk). `cached` is reused
    /// when its path, base and text are unchanged.
    pub fn load(
        request: &RobotRequest,
        piece_dir: &Path,
        read: &dyn Fn(&Path) -> std::io::Result<String>,
        cached: Option<LoadedRobot>,
    ) -> Result<LoadedRobot, LoadProblem> {
        let path = piece_dir.join(&request.urdf);
        let text = read(&path).map_err(|error| LoadProblem {
            path: path.clone(),
            message: format!("cannot read the URDF `{}`: {error}", request.urdf),
            help: "the path in `robot ... = urdf \"...\"` is relative to the piece".to_string(),
        })?;
        if let Some(cached) = cached {
            if cached.path == path && cached.base == request.base && cached.text == text {
                return Ok(cached);
            }
        }
        let model = match Model::from_urdf_str(&text, request.base) {
            Ok((model, _warnings)) => model,
            Err(error) => {
                return Err(LoadProblem {
                    path,
                    message: format!("the URDF `{}` does not load: {error}", request.urdf),
                    help: format!(
                        "`sotc model info {}` shows the problem in full",
                        request.urdf
                    ),
                })
            }
        };
        Ok(LoadedRobot {
            display: request.urdf.clone(),
            path,
            text,
            model,
            base: request.base,
        })
    }

    /// The link a frame moves with: the child link of the frame's joint.
    pub fn parent_link(&self, frame: &str) -> Option<&str> {
        let id = self.model.frame_id(frame)?;
        let joint = self.model.joint(self.model.frame(id).joint);
        Some(joint.child_link.as_str()).filter(|link| !link.is_empty())
    }

    /// The byte range of the `name` value of the URDF element that defines `name`: a link, a
    /// joint, or the fixed joint `<name>_joint` of a frame.
    pub fn element(&self, name: &str) -> Option<(usize, usize)> {
        self.model
            .urdf_index()
            .name_range(name)
            .filter(|(start, end)| end > start)
    }

    /// The names of the links, in model order.
    pub fn links(&self) -> Vec<&str> {
        self.model
            .frames()
            .iter()
            .filter(|frame| frame.kind == sot_model::model::FrameKind::Body)
            .map(|frame| frame.name.as_str())
            .collect()
    }

    /// The names of every frame (links and fixed joints' frames), in model order.
    pub fn frames(&self) -> Vec<&str> {
        self.model
            .frames()
            .iter()
            .skip(1)
            .map(|frame| frame.name.as_str())
            .collect()
    }

    /// The names of the moving joints (the free flyer excluded), in model order.
    pub fn moving_joints(&self) -> Vec<&str> {
        self.model
            .joints()
            .iter()
            .skip(1)
            .filter(|joint| joint.nv > 0 && joint.nq != 7)
            .map(|joint| joint.name.as_str())
            .collect()
    }
}
