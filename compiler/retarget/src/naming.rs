//! The common namings of capture skeletons (CMU, Mixamo, `_L`/`_R`, `Left`/`Right`): which
//! capture joint plays each role of a human body, so that the common case needs no mapping.

/// A side of the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The left side.
    Left,
    /// The right side.
    Right,
}

/// A role of a joint in a human body, named by a built-in mapping (`role = "left_knee"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The root of the body.
    Pelvis,
    /// The upper chest.
    Chest,
    /// The head.
    Head,
    /// The hip joint (top of the thigh).
    Hip(Side),
    /// The knee.
    Knee(Side),
    /// The ankle (the foot joint).
    Ankle(Side),
    /// The shoulder joint (top of the upper arm).
    Shoulder(Side),
    /// The elbow.
    Elbow(Side),
    /// The wrist (the hand joint).
    Wrist(Side),
}

/// Every role's name as a mapping writes it, in a stable order.
pub const ROLE_NAMES: &[&str] = &[
    "pelvis",
    "chest",
    "head",
    "left_hip",
    "right_hip",
    "left_knee",
    "right_knee",
    "left_ankle",
    "right_ankle",
    "left_shoulder",
    "right_shoulder",
    "left_elbow",
    "right_elbow",
    "left_wrist",
    "right_wrist",
];

impl Role {
    /// Reads a role's name (`left_knee`).
    pub fn parse(name: &str) -> Option<Role> {
        let sided = |rest: &str, side| match rest {
            "hip" => Some(Role::Hip(side)),
            "knee" => Some(Role::Knee(side)),
            "ankle" => Some(Role::Ankle(side)),
            "shoulder" => Some(Role::Shoulder(side)),
            "elbow" => Some(Role::Elbow(side)),
            "wrist" => Some(Role::Wrist(side)),
            _ => None,
        };
        match name {
            "pelvis" => Some(Role::Pelvis),
            "chest" => Some(Role::Chest),
            "head" => Some(Role::Head),
            _ => {
                if let Some(rest) = name.strip_prefix("left_") {
                    sided(rest, Side::Left)
                } else {
                    sided(name.strip_prefix("right_")?, Side::Right)
                }
            }
        }
    }

    /// The base names of the role in the common namings, most specific first (lowercase).
    fn bases(self) -> &'static [&'static str] {
        match self {
            Role::Pelvis => &["hips", "pelvis", "hip", "root"],
            Role::Chest => &["spine2", "spine1", "upperchest", "chest", "spine"],
            Role::Head => &["head"],
            Role::Hip(_) => &["upleg", "upperleg", "thigh", "femur", "hip"],
            Role::Knee(_) => &["leg", "lowerleg", "shin", "calf", "knee", "tibia"],
            Role::Ankle(_) => &["foot", "ankle"],
            Role::Shoulder(_) => &["arm", "upperarm", "humerus", "shoulder"],
            Role::Elbow(_) => &["forearm", "lowerarm", "elbow"],
            Role::Wrist(_) => &["hand", "wrist"],
        }
    }

    fn side(self) -> Option<Side> {
        match self {
            Role::Hip(s)
            | Role::Knee(s)
            | Role::Ankle(s)
            | Role::Shoulder(s)
            | Role::Elbow(s)
            | Role::Wrist(s) => Some(s),
            _ => None,
        }
    }
}

/// A capture name as the namings compare it: lowercase, without a namespace (`mixamorig:`).
fn normalised(name: &str) -> String {
    let name = name.rsplit(':').next().unwrap_or(name);
    name.to_ascii_lowercase()
}

/// The spellings of a sided base name: `LeftUpLeg`, `UpLeg_L`, `L_UpLeg`, `UpLeg.L`,
/// `LUpLeg`, in lowercase.
fn sided_spellings(base: &str, side: Side) -> [String; 6] {
    let (word, letter) = match side {
        Side::Left => ("left", "l"),
        Side::Right => ("right", "r"),
    };
    [
        format!("{word}{base}"),
        format!("{word}_{base}"),
        format!("{base}_{letter}"),
        format!("{letter}_{base}"),
        format!("{base}.{letter}"),
        format!("{letter}{base}"),
    ]
}

/// The capture joint that plays `role`, if the skeleton follows one of the common namings.
pub fn find_role(names: &[String], role: Role) -> Option<usize> {
    let normal: Vec<String> = names.iter().map(|n| normalised(n)).collect();
    for base in role.bases() {
        let found = match role.side() {
            None => normal.iter().position(|n| n == base),
            Some(side) => {
                let spellings = sided_spellings(base, side);
                spellings
                    .iter()
                    .find_map(|s| normal.iter().position(|n| n == s))
            }
        };
        if found.is_some() {
            return found;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_common_namings_find_their_joints() {
        let cmu = names(&[
            "Hips",
            "LHipJoint",
            "LeftUpLeg",
            "LeftLeg",
            "LeftFoot",
            "Spine1",
        ]);
        assert_eq!(find_role(&cmu, Role::Hip(Side::Left)), Some(2));
        assert_eq!(find_role(&cmu, Role::Knee(Side::Left)), Some(3));
        assert_eq!(find_role(&cmu, Role::Chest), Some(5));
        let mixamo = names(&[
            "mixamorig:Hips",
            "mixamorig:RightForeArm",
            "mixamorig:RightArm",
        ]);
        assert_eq!(find_role(&mixamo, Role::Pelvis), Some(0));
        assert_eq!(find_role(&mixamo, Role::Shoulder(Side::Right)), Some(2));
        assert_eq!(find_role(&mixamo, Role::Elbow(Side::Right)), Some(1));
        let suffixed = names(&["pelvis", "thigh_l", "calf_r", "Hand_L"]);
        assert_eq!(find_role(&suffixed, Role::Hip(Side::Left)), Some(1));
        assert_eq!(find_role(&suffixed, Role::Knee(Side::Right)), Some(2));
        assert_eq!(find_role(&suffixed, Role::Wrist(Side::Left)), Some(3));
        assert_eq!(find_role(&suffixed, Role::Wrist(Side::Right)), None);
    }

    #[test]
    fn every_role_name_reads_back() {
        for name in ROLE_NAMES {
            assert!(Role::parse(name).is_some(), "{name}");
        }
        assert_eq!(Role::parse("left_toe"), None);
    }
}
