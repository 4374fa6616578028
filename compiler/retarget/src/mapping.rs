//! The mapping of capture joints onto robot frames (`docs/retarget.md`): a TOML file of targets,
//! each a robot frame with the capture joint it follows (by name, or by its role in the common
//! namings), its position and orientation weights and a local offset; built-in for the models
//! of `models/`. Names are checked against the robot and the capture, with "did you mean".

use std::ops::Range;

/// The keys a `[[target]]` of a mapping file may hold.
const TARGET_KEYS: [&str; 8] = [
    "frame",
    "joint",
    "role",
    "marker",
    "markers",
    "position",
    "orientation",
    "offset",
];

use nalgebra::Vector3;
use sot_model::model::{FrameId, Model};
use toml_edit::{Document, Item, Value};

use crate::capture::Capture;
use crate::error::RetargetError;
use crate::naming::{find_role, Role, ROLE_NAMES};

/// The built-in mappings: the robot's name (the URDF's `<robot name>`) and the mapping's text.
pub const BUILT_IN: &[(&str, &str)] = &[("humanoid30", include_str!("mappings/humanoid30.toml"))];

/// The built-in mappings of a marker take in the Plug-in Gait marker set (Vicon's full body),
/// by robot: used for a marker capture without `--map`.
pub const BUILT_IN_MARKERS: &[(&str, &str)] = &[(
    "humanoid30",
    include_str!("mappings/humanoid30_plug_in_gait.toml"),
)];

/// How a target names its capture joint, as written.
#[derive(Clone, Debug, PartialEq)]
pub enum JointName {
    /// A joint of the capture, by its name.
    Joint(String),
    /// A role in the common namings (`left_knee`).
    Role(String),
    /// Markers of a marker capture (`marker = "LKNE"`, or `markers = ["LASI", "RASI", "SACR"]`
    /// for a position at their centroid and an orientation from the first three).
    Markers(Vec<String>),
}

/// One target as written in the mapping file.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetSpec {
    /// The robot frame (a link or a joint of the URDF).
    pub frame: String,
    /// The capture joint it follows.
    pub joint: JointName,
    /// The weight of the position error (per metre).
    pub position_weight: f64,
    /// The weight of the orientation error (per radian).
    pub orientation_weight: f64,
    /// `p_JT_J`: the target point in the capture joint's frame, metres, robot axes.
    pub offset: Vector3<f64>,
    /// The 1-based line of the target.
    pub line: usize,
}

/// A mapping file, as written.
#[derive(Clone, Debug, PartialEq)]
pub struct MappingSpec {
    /// The file (`built-in:<robot>` for a built-in mapping).
    pub file: String,
    /// The robot's left and right sole frames (for contacts).
    pub feet: [String; 2],
    /// The soles' length and width (m).
    pub foot_size: [f64; 2],
    /// The targets, in file order.
    pub targets: Vec<TargetSpec>,
}

/// A target resolved against the robot and the capture.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// The robot frame.
    pub frame: FrameId,
    /// The robot frame's name.
    pub frame_name: String,
    /// The capture joint.
    pub joint: usize,
    /// The weight of the position error.
    pub position_weight: f64,
    /// The weight of the orientation error.
    pub orientation_weight: f64,
    /// `p_JT_J`: the target point in the capture joint's frame.
    pub offset: Vector3<f64>,
    /// `p_FP_F`: the point of the robot frame, in its axes, that follows the target (zero: the
    /// frame's origin). A single marker on the skin is such a point: it turns with the robot's
    /// segment, where an offset on the capture's side could not turn with a single marker.
    pub point: Vector3<f64>,
}

/// A mapping resolved against the robot and the capture.
#[derive(Clone, Debug, PartialEq)]
pub struct Mapping {
    /// The file it came from.
    pub file: String,
    /// The left and right sole frames.
    pub feet: [FrameId; 2],
    /// The soles' length and width (m).
    pub foot_size: [f64; 2],
    /// The capture joints of the left and right ankles (the targets of the feet's chains).
    pub ankles: [usize; 2],
    /// The targets.
    pub targets: Vec<Target>,
}

fn line_of(text: &str, span: Option<Range<usize>>) -> usize {
    span.map_or(0, |span| {
        text[..span.start.min(text.len())].matches('\n').count() + 1
    })
}

impl MappingSpec {
    /// The built-in mapping of a robot, by the URDF's robot name.
    pub fn built_in(robot: &str) -> Result<MappingSpec, RetargetError> {
        Self::built_in_from(BUILT_IN, robot, "mapping", " file", "")
    }

    /// The built-in mapping of a Plug-in Gait marker take onto a robot, by the URDF's robot name.
    pub fn built_in_markers(robot: &str) -> Result<MappingSpec, RetargetError> {
        Self::built_in_from(
            BUILT_IN_MARKERS,
            robot,
            "marker mapping",
            " of the markers",
            "-plug-in-gait",
        )
    }

    /// The mapping of `robot` in `table`; the error names the `kind` of mapping and the robots
    /// that have one. `suffix` follows the robot in the mapping's file name.
    fn built_in_from(
        table: &[(&str, &str)],
        robot: &str,
        kind: &str,
        of_what: &str,
        suffix: &str,
    ) -> Result<MappingSpec, RetargetError> {
        let Some((name, text)) = table.iter().find(|(name, _)| *name == robot) else {
            let names: Vec<&str> = table.iter().map(|(name, _)| *name).collect();
            return Err(RetargetError::Mapping {
                file: "built-in".to_string(),
                line: 0,
                reason: format!("no built-in {kind} for the robot `{robot}`"),
                help: format!(
                    "write a mapping{of_what} and pass it with `--map` (`docs/retarget.md`); built-in {kind}s exist for `{}`",
                    names.join("`, `")
                ),
            });
        };
        MappingSpec::parse(text, &format!("built-in:{name}{suffix}"))
    }

    /// Reads a mapping file's text; errors name `file` and the line.
    pub fn parse(text: &str, file: &str) -> Result<MappingSpec, RetargetError> {
        let error = |line: usize, reason: String, help: &str| RetargetError::Mapping {
            file: file.to_string(),
            line,
            reason,
            help: help.to_string(),
        };
        let document = Document::parse(text).map_err(|e| {
            error(
                line_of(text, e.span()),
                format!("it is not valid TOML: {}", e.message().trim()),
                "write `[[target]]` tables of `frame = \"...\"`, `joint = \"...\"` (`docs/retarget.md`)",
            )
        })?;
        let top = document.as_table();
        for (key, item) in top.iter() {
            if !["robot", "feet", "target"].contains(&key) {
                return Err(error(
                    line_of(
                        text,
                        item.span().or_else(|| top.key(key).and_then(|k| k.span())),
                    ),
                    format!("unknown key `{key}`"),
                    "a mapping holds `robot`, `[feet]` and `[[target]]` tables",
                ));
            }
        }
        let string = |item: &Item, key: &str, line: usize| -> Result<String, RetargetError> {
            match item.get(key).and_then(Item::as_str) {
                Some(s) => Ok(s.to_string()),
                None => Err(error(
                    line,
                    format!("`{key}` is missing or not a string"),
                    &format!("write `{key} = \"...\"`"),
                )),
            }
        };
        let feet_item = top.get("feet").ok_or_else(|| {
            error(
                0,
                "the mapping has no `[feet]` table".to_string(),
                "write `[feet]` with `left = \"l_sole\"` and `right = \"r_sole\"`, the robot's sole frames",
            )
        })?;
        let feet_line = line_of(text, top.key("feet").and_then(|k| k.span()));
        let feet = [
            string(feet_item, "left", feet_line)?,
            string(feet_item, "right", feet_line)?,
        ];
        let foot_size =
            match feet_item.get("size") {
                None => {
                    return Err(error(
                        feet_line,
                        "`[feet]` has no `size`".to_string(),
                        "write `size = [0.23, 0.13]`, the soles' length and width in metres",
                    ))
                }
                Some(item) => {
                    let numbers: Option<Vec<f64>> = item
                        .as_array()
                        .and_then(|a| a.iter().map(number).collect::<Option<Vec<f64>>>());
                    match numbers.as_deref() {
                        Some([l, w]) if *l > 0.0 && *w > 0.0 => [*l, *w],
                        _ => return Err(error(
                            line_of(text, item.span()).max(feet_line),
                            "`size` is not two positive lengths".to_string(),
                            "write `size = [0.23, 0.13]`, the soles' length and width in metres",
                        )),
                    }
                }
            };
        let Some(tables) = top.get("target").and_then(Item::as_array_of_tables) else {
            return Err(error(
                0,
                "the mapping has no `[[target]]`".to_string(),
                "write one `[[target]]` per robot frame that follows a capture joint",
            ));
        };
        let mut targets = Vec::new();
        for table in tables.iter() {
            let line = line_of(text, table.span());
            for (key, item) in table.iter() {
                if !TARGET_KEYS.contains(&key) {
                    let place = item
                        .span()
                        .or_else(|| table.key(key).and_then(|k| k.span()));
                    let mut help = "a target holds `frame`, `joint`, `role`, `marker` or `markers`, `position`, `orientation` and `offset`".to_string();
                    if let Some(near) = sot_suggest::did_you_mean(key, TARGET_KEYS) {
                        help = format!("did you mean `{near}`?");
                    }
                    return Err(error(
                        line_of(text, place).max(line),
                        format!("unknown key `{key}` in a target"),
                        &help,
                    ));
                }
            }
            let item = Item::Table(table.clone());
            let frame = string(&item, "frame", line)?;
            let given: Vec<&str> = ["joint", "role", "marker", "markers"]
                .into_iter()
                .filter(|k| table.contains_key(k))
                .collect();
            let joint = match given.as_slice() {
                ["joint"] => JointName::Joint(string(&item, "joint", line)?),
                ["role"] => JointName::Role(string(&item, "role", line)?),
                ["marker"] => JointName::Markers(vec![string(&item, "marker", line)?]),
                ["markers"] => {
                    let value = table.get("markers").and_then(Item::as_value);
                    let place = line_of(text, value.and_then(Value::span)).max(line);
                    let names: Option<Vec<String>> = value.and_then(Value::as_array).map(|a| {
                        a.iter()
                            .map(|v| v.as_str().map(str::to_string))
                            .collect::<Option<Vec<String>>>()
                    }).unwrap_or(None);
                    match names {
                        Some(names) if !names.is_empty() => JointName::Markers(names),
                        _ => return Err(error(
                            place,
                            "`markers` is not a list of marker names".to_string(),
                            "write `markers = [\"LASI\", \"RASI\", \"SACR\"]`",
                        )),
                    }
                }
                _ => return Err(error(
                    line,
                    format!("the target of `{frame}` needs one of `joint`, `role`, `marker` and `markers`"),
                    "write `joint = \"LeftForeArm\"` (a capture joint), `role = \"left_elbow\"`, or `marker = \"LELB\"` for a marker capture",
                )),
            };
            let weight = |key: &str| -> Result<f64, RetargetError> {
                let Some(value) = table.get(key) else {
                    return Ok(0.0);
                };
                let place = line_of(text, value.span()).max(line);
                match value.as_value().and_then(number) {
                    Some(w) if w >= 0.0 && w.is_finite() => Ok(w),
                    _ => Err(error(
                        place,
                        format!("`{key}` is not a weight"),
                        &format!("write `{key} = 1.0`, a number not below 0"),
                    )),
                }
            };
            let position_weight = weight("position")?;
            let orientation_weight = weight("orientation")?;
            if position_weight == 0.0 && orientation_weight == 0.0 {
                return Err(error(
                    line,
                    format!("the target of `{frame}` has no weight"),
                    "give it `position = 1.0`, `orientation = 1.0` or both",
                ));
            }
            let offset = match table.get("offset") {
                None => Vector3::zeros(),
                Some(value) => {
                    let place = line_of(text, value.span()).max(line);
                    let numbers: Option<Vec<f64>> = value
                        .as_array()
                        .map(|a| a.iter().map(number).collect::<Option<Vec<f64>>>())
                        .unwrap_or(None);
                    match numbers.as_deref() {
                        Some([x, y, z]) => Vector3::new(*x, *y, *z),
                        _ => {
                            return Err(error(
                                place,
                                "`offset` is not three numbers".to_string(),
                                "write `offset = [0.0, 0.0, 0.05]`, metres in the capture joint's frame",
                            ))
                        }
                    }
                }
            };
            targets.push(TargetSpec {
                frame,
                joint,
                position_weight,
                orientation_weight,
                offset,
                line,
            });
        }
        Ok(MappingSpec {
            file: file.to_string(),
            feet,
            foot_size,
            targets,
        })
    }

    /// Resolves the names against the robot and the capture, with "did you mean".
    pub fn resolve(&self, model: &Model, capture: &Capture) -> Result<Mapping, RetargetError> {
        let error = |line: usize, reason: String, help: String| RetargetError::Mapping {
            file: self.file.clone(),
            line,
            reason,
            help,
        };
        let frame_names = || model.frames().iter().map(|f| f.name.as_str());
        let frame = |name: &str, line: usize| -> Result<FrameId, RetargetError> {
            model.frame_id(name).ok_or_else(|| {
                let help = match sot_suggest::did_you_mean(name, frame_names()) {
                    Some(near) => format!("did you mean `{near}`?"),
                    None => format!("name a link or joint of the robot `{}`", model.name()),
                };
                error(line, format!("the robot has no frame `{name}`"), help)
            })
        };
        let mut targets = Vec::new();
        for spec in &self.targets {
            let frame_id = frame(&spec.frame, spec.line)?;
            let joint = match &spec.joint {
                JointName::Markers(_) => return Err(error(
                    spec.line,
                    format!(
                        "the target of `{}` names markers, but the capture is a skeleton",
                        spec.frame
                    ),
                    "name a capture joint with `joint = \"...\"` or a role with `role = \"...\"`"
                        .to_string(),
                )),
                JointName::Joint(name) => capture.joint(name).ok_or_else(|| {
                    let help = match sot_suggest::did_you_mean(
                        name,
                        capture.names.iter().map(String::as_str),
                    ) {
                        Some(near) => format!("did you mean `{near}`?"),
                        None => "name a `JOINT` of the capture's hierarchy".to_string(),
                    };
                    error(
                        spec.line,
                        format!("the capture has no joint `{name}`"),
                        help,
                    )
                })?,
                JointName::Role(name) => {
                    let Some(role) = Role::parse(name) else {
                        let help = match sot_suggest::did_you_mean(name, ROLE_NAMES.iter().copied())
                        {
                            Some(near) => format!("did you mean `{near}`?"),
                            None => format!("roles are `{}`", ROLE_NAMES.join("`, `")),
                        };
                        return Err(error(spec.line, format!("unknown role `{name}`"), help));
                    };
                    find_role(&capture.names, role).ok_or_else(|| {
                        error(
                            spec.line,
                            format!("the capture names no joint for the role `{name}`"),
                            format!(
                                "write a mapping with `joint = \"...\"` for `{}`; the capture's joints are `{}`",
                                spec.frame,
                                capture.names.join("`, `")
                            ),
                        )
                    })?
                }
            };
            targets.push(Target {
                frame: frame_id,
                frame_name: spec.frame.clone(),
                joint,
                position_weight: spec.position_weight,
                orientation_weight: spec.orientation_weight,
                offset: spec.offset,
                point: Vector3::zeros(),
            });
        }
        let feet = [frame(&self.feet[0], 0)?, frame(&self.feet[1], 0)?];
        let ankles = ankles(model, &self.file, feet, &targets)?;
        Ok(Mapping {
            file: self.file.clone(),
            feet,
            foot_size: self.foot_size,
            ankles,
            targets,
        })
    }
}

/// The capture joints of the ankles (left, right): the position targets nearest each sole
/// along the robot's tree.
pub(crate) fn ankles(
    model: &Model,
    file: &str,
    feet: [FrameId; 2],
    targets: &[Target],
) -> Result<[usize; 2], RetargetError> {
    let ankle = |sole: FrameId| -> Result<usize, RetargetError> {
        let mut joint = model.frames()[sole.0].joint;
        loop {
            if let Some(t) = targets
                .iter()
                .find(|t| t.position_weight > 0.0 && model.frames()[t.frame.0].joint == joint)
            {
                return Ok(t.joint);
            }
            if joint.0 == 0 {
                break;
            }
            joint = model.joints()[joint.0].parent;
        }
        Err(RetargetError::Mapping {
            file: file.to_string(),
            line: 0,
            reason: format!(
                "no position target moves with the sole `{}`",
                model.frames()[sole.0].name
            ),
            help: "add a `[[target]]` for the ankle or the foot, with a `position` weight"
                .to_string(),
        })
    };
    Ok([ankle(feet[0])?, ankle(feet[1])?])
}

fn number(value: &Value) -> Option<f64> {
    value
        .as_float()
        .or_else(|| value.as_integer().map(|i| i as f64))
}
