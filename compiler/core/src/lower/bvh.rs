//! A reader of BVH motion-capture files (Biovision hierarchy): the joint hierarchy with each
//! joint's channels, then the motion, one line of channel values per frame.
//!
//! ```text
//! HIERARCHY
//! ROOT Hips
//! {
//!     OFFSET 0 0 0
//!     CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
//!     JOINT LeftArm
//!     {
//!         OFFSET 10 0 0
//!         CHANNELS 3 Zrotation Xrotation Yrotation
//!         End Site
//!         {
//!             OFFSET 25 0 0
//!         }
//!     }
//! }
//! MOTION
//! Frames: 2
//! Frame Time: 0.0333333
//! 0 90 0 0 0 0 10 0 0
//! 0 90 0 0 0 0 20 0 0
//! ```
//!
//! Every error names the line and says what the line should hold.

/// One channel of a joint: a translation or a rotation about an axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Translation along the axis (0 = x, 1 = y, 2 = z), in the file's length unit.
    Position(usize),
    /// Rotation about the axis (0 = x, 1 = y, 2 = z), in degrees.
    Rotation(usize),
}

impl Channel {
    fn parse(word: &str) -> Option<Channel> {
        let axis = match word.chars().next()? {
            'X' | 'x' => 0,
            'Y' | 'y' => 1,
            'Z' | 'z' => 2,
            _ => return None,
        };
        match &word[1..] {
            "position" => Some(Channel::Position(axis)),
            "rotation" => Some(Channel::Rotation(axis)),
            _ => None,
        }
    }

    /// The channel's name as BVH writes it, e.g. `Zrotation`.
    pub fn name(self) -> String {
        let (axis, kind) = match self {
            Channel::Position(axis) => (axis, "position"),
            Channel::Rotation(axis) => (axis, "rotation"),
        };
        format!("{}{kind}", ["X", "Y", "Z"][axis])
    }
}

/// A joint of the hierarchy.
#[derive(Clone, Debug)]
pub struct Joint {
    /// The joint's name.
    pub name: String,
    /// Its channels, in file order.
    pub channels: Vec<Channel>,
    /// The index of its first channel in a motion line.
    pub first_channel: usize,
    /// The index of its parent in [`Bvh::joints`] (`None` for the root); parents come first.
    pub parent: Option<usize>,
    /// `OFFSET`: its origin in its parent's frame at rest, in the file's length unit.
    pub offset: [f64; 3],
    /// The `OFFSET` of its `End Site`, if it has one, in its own frame.
    pub end_site: Option<[f64; 3]>,
    /// The 1-based line of its `ROOT` or `JOINT`.
    pub line: usize,
}

/// A parsed BVH file.
#[derive(Clone, Debug)]
pub struct Bvh {
    /// The joints with channels (end sites excluded), in file order.
    pub joints: Vec<Joint>,
    /// Seconds between frames.
    pub frame_time: f64,
    /// The channel values of each frame.
    pub frames: Vec<Vec<f64>>,
}

/// A problem of a BVH file: the 1-based line, what is wrong and what the line should hold.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhError {
    /// The 1-based line (0 when the file ends early).
    pub line: usize,
    /// What is wrong.
    pub reason: String,
    /// What to write instead.
    pub fix: String,
}

fn error(line: usize, reason: impl Into<String>, fix: impl Into<String>) -> BvhError {
    BvhError {
        line,
        reason: reason.into(),
        fix: fix.into(),
    }
}

impl Bvh {
    /// Parses the text of a BVH file.
    pub fn parse(text: &str) -> Result<Bvh, BvhError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(index, line)| (index + 1, line.trim()))
            .filter(|(_, line)| !line.is_empty());
        let last_line = text.lines().count();
        match lines.next() {
            Some((_, "HIERARCHY")) => {}
            Some((line, _)) => {
                return Err(error(
                    line,
                    "the file does not start with `HIERARCHY`",
                    "a BVH file starts with `HIERARCHY`, then `ROOT name`",
                ))
            }
            None => {
                return Err(error(
                    0,
                    "the file is empty",
                    "write a BVH hierarchy and motion",
                ))
            }
        }
        let mut joints: Vec<Joint> = Vec::new();
        // The joint that each open `{` belongs to (`None` for an end site's brace).
        let mut open: Vec<Option<usize>> = Vec::new();
        let mut pending_joint: Option<usize> = None;
        let mut depth = 0usize;
        let mut channel_count = 0usize;
        let mut in_end_site = false;
        let mut seen_root = false;
        let motion_line = loop {
            let Some((line, text)) = lines.next() else {
                return Err(error(
                    last_line,
                    "the file ends before `MOTION`",
                    "close every `{` and write `MOTION`, `Frames: N` and `Frame Time: dt`",
                ));
            };
            let mut words = text.split_whitespace();
            let keyword = words.next().unwrap_or("");
            match keyword {
                "ROOT" | "JOINT" => {
                    if keyword == "ROOT" && (seen_root || depth > 0) {
                        return Err(error(line, "a second `ROOT`", "a BVH file has one `ROOT`"));
                    }
                    if keyword == "JOINT" && depth == 0 {
                        return Err(error(
                            line,
                            "a `JOINT` outside the `ROOT`",
                            "put every `JOINT` inside the braces of the `ROOT`",
                        ));
                    }
                    seen_root = true;
                    let Some(name) = words.next() else {
                        return Err(error(line, format!("`{keyword}` without a name"), format!("write `{keyword} Name`")));
                    };
                    let parent = open.iter().rev().find_map(|joint| *joint);
                    joints.push(Joint {
                        name: name.to_string(),
                        channels: Vec::new(),
                        first_channel: channel_count,
                        parent,
                        offset: [0.0; 3],
                        end_site: None,
                        line,
                    });
                    pending_joint = Some(joints.len() - 1);
                }
                "End" => {
                    in_end_site = true;
                    pending_joint = None;
                }
                "{" => {
                    depth += 1;
                    open.push(if in_end_site { None } else { pending_joint.take() });
                }
                "}" => {
                    if depth == 0 {
                        return Err(error(line, "a `}` without its `{`", "remove the extra `}`"));
                    }
                    depth -= 1;
                    open.pop();
                    in_end_site = false;
                }
                "OFFSET" => {
                    let values: Vec<f64> = words
                        .map(|v| v.parse::<f64>().ok().filter(|v| v.is_finite()))
                        .collect::<Option<_>>()
                        .unwrap_or_default();
                    if values.len() != 3 {
                        return Err(error(line, "`OFFSET` needs three numbers", "write `OFFSET x y z`"));
                    }
                    let offset = [values[0], values[1], values[2]];
                    if in_end_site {
                        if let Some(joint) = open.iter().rev().find_map(|joint| *joint) {
                            joints[joint].end_site = Some(offset);
                        }
                    } else if let Some(joint) = open.last().copied().flatten() {
                        joints[joint].offset = offset;
                    } else {
                        return Err(error(line, "an `OFFSET` outside a joint's braces", "put `OFFSET x y z` right after the `{` of a joint"));
                    }
                }
                "CHANNELS" => {
                    if in_end_site {
                        return Err(error(line, "an `End Site` has no channels", "remove the `CHANNELS` line of the end site"));
                    }
                    let Some(joint) = joints.last_mut() else {
                        return Err(error(line, "`CHANNELS` before any joint", "write `ROOT name` first"));
                    };
                    let count: usize = match words.next().map(str::parse) {
                        Some(Ok(count)) => count,
                        _ => return Err(error(line, "`CHANNELS` needs a count", "write `CHANNELS 3 Zrotation Xrotation Yrotation`")),
                    };
                    let names: Vec<&str> = words.collect();
                    if names.len() != count {
                        return Err(error(
                            line,
                            format!("`CHANNELS {count}` lists {} channels", names.len()),
                            "list as many channel names as the count says",
                        ));
                    }
                    for name in names {
                        let Some(channel) = Channel::parse(name) else {
                            return Err(error(
                                line,
                                format!("unknown channel `{name}`"),
                                "channels are `Xposition`, `Yposition`, `Zposition`, `Xrotation`, `Yrotation` and `Zrotation`",
                            ));
                        };
                        joint.channels.push(channel);
                    }
                    channel_count += count;
                }
                "MOTION" => break line,
                other => {
                    return Err(error(
                        line,
                        format!("unexpected `{other}` in the hierarchy"),
                        "the hierarchy holds `ROOT`, `JOINT`, `End Site`, `OFFSET`, `CHANNELS` and braces",
                    ))
                }
            }
        };
        if depth != 0 {
            return Err(error(
                motion_line,
                "`MOTION` before every `{` of the hierarchy is closed",
                "close the braces of the hierarchy",
            ));
        }
        if !seen_root {
            return Err(error(
                motion_line,
                "the hierarchy has no `ROOT`",
                "write `ROOT name` with its braces",
            ));
        }
        let frame_count = header_number(lines.next(), "Frames:", last_line)?;
        if frame_count.fract() != 0.0 || frame_count < 1.0 {
            return Err(error(
                motion_line + 1,
                format!("`Frames: {frame_count}` is not a positive whole number"),
                "write the number of frames, e.g. `Frames: 120`",
            ));
        }
        let frame_time = header_number(lines.next(), "Frame Time:", last_line)?;
        if frame_time <= 0.0 || !frame_time.is_finite() {
            return Err(error(
                motion_line + 2,
                format!("`Frame Time: {frame_time}` is not a positive duration"),
                "write the seconds between frames, e.g. `Frame Time: 0.0333333`",
            ));
        }
        let mut frames = Vec::with_capacity(frame_count as usize);
        for (line, text) in lines.by_ref() {
            let mut values = Vec::with_capacity(channel_count);
            for word in text.split_whitespace() {
                match word.parse::<f64>() {
                    Ok(value) if value.is_finite() => values.push(value),
                    _ => {
                        return Err(error(
                            line,
                            format!("`{word}` is not a number"),
                            "write one number per channel",
                        ))
                    }
                }
            }
            if values.len() != channel_count {
                return Err(error(
                    line,
                    format!(
                        "a frame of {} values, but the hierarchy has {channel_count} channels",
                        values.len()
                    ),
                    "write one value per channel of the hierarchy, in its order",
                ));
            }
            frames.push(values);
        }
        if frames.len() != frame_count as usize {
            return Err(error(
                last_line,
                format!(
                    "`Frames: {frame_count}` but the file has {} frames",
                    frames.len()
                ),
                "make `Frames:` the number of motion lines",
            ));
        }
        Ok(Bvh {
            joints,
            frame_time,
            frames,
        })
    }

    /// The joint with this name.
    pub fn joint(&self, name: &str) -> Option<&Joint> {
        self.joints.iter().find(|joint| joint.name == name)
    }
}

fn header_number(
    line: Option<(usize, &str)>,
    label: &str,
    last_line: usize,
) -> Result<f64, BvhError> {
    let Some((line, text)) = line else {
        return Err(error(
            last_line,
            format!("the file ends before `{label}`"),
            format!("write `{label}` after `MOTION`"),
        ));
    };
    let number = text
        .strip_prefix(label)
        .and_then(|rest| rest.trim().parse::<f64>().ok());
    number.ok_or_else(|| {
        error(
            line,
            format!("expected `{label} ...`, found `{text}`"),
            format!("write `{label}` and a number"),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_parents_and_end_sites_are_kept() {
        let bvh = Bvh::parse(TWO_FRAMES).expect("a valid file");
        let arm = bvh.joint("LeftArm").expect("LeftArm");
        assert_eq!(arm.parent, Some(0));
        assert_eq!(arm.offset, [10.0, 0.0, 0.0]);
        assert_eq!(arm.end_site, Some([25.0, 0.0, 0.0]));
        assert_eq!(bvh.joints[0].parent, None);
        assert_eq!(arm.line, 6);
    }

    const TWO_FRAMES: &str = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT LeftArm\n  {\n    OFFSET 10 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 25 0 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n0 90 0 0 0 0 10 0 0\n0 90 0 0 0 0 20 0 0\n";

    #[test]
    fn a_small_file_parses_with_its_channels_and_frames() {
        let bvh = Bvh::parse(TWO_FRAMES).expect("a valid file");
        assert_eq!(bvh.joints.len(), 2);
        let arm = bvh.joint("LeftArm").expect("LeftArm");
        assert_eq!(arm.first_channel, 6);
        assert_eq!(
            arm.channels,
            vec![
                Channel::Rotation(2),
                Channel::Rotation(0),
                Channel::Rotation(1)
            ]
        );
        assert_eq!(bvh.frame_time, 0.5);
        assert_eq!(bvh.frames[1][6], 20.0);
    }

    #[test]
    fn errors_name_the_line() {
        let short = TWO_FRAMES.replace("0 90 0 0 0 0 20 0 0", "0 90 0 0 0 0 20 0");
        let e = Bvh::parse(&short).unwrap_err();
        assert_eq!(e.line, 20);
        assert!(e.reason.contains("8 values"), "{e:?}");
        let bad_channel = TWO_FRAMES.replace(
            "Zrotation Xrotation Yrotation\n    End",
            "Zrotation Xrot Yrotation\n    End",
        );
        let e = Bvh::parse(&bad_channel).unwrap_err();
        assert_eq!((e.line, e.reason.as_str()), (9, "unknown channel `Xrot`"));
        let frames = TWO_FRAMES.replace("Frames: 2", "Frames: 3");
        assert!(Bvh::parse(&frames)
            .unwrap_err()
            .reason
            .contains("has 2 frames"));
        assert_eq!(Bvh::parse("ROOT a").unwrap_err().line, 1);
        let open = TWO_FRAMES.replace("  }\n}\nMOTION", "  }\nMOTION");
        assert!(Bvh::parse(&open).unwrap_err().reason.contains("closed"));
    }
}
