//! The raw-XML index kept with the model (`Model::urdf_index`): built once from the parse the
//! model is loaded from, it gives each link's and joint's line, the byte range of its `name`
//! value, and which limits a joint writes. The compiler and the language server use this one.

use sot_model::model::{BaseKind, Model, WrittenLimits};

#[test]
fn the_index_points_at_each_name_and_tells_absent_limits_from_zero() {
    let xml = r#"<?xml version="1.0"?>
<robot name="r">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0" effort="10" velocity="1"/>
  </joint>
</robot>
"#;
    let (model, _) = Model::from_urdf_str(xml, BaseKind::Fixed).expect("loads");
    let index = model.urdf_index();
    assert_eq!(index.link_lines["base"], 3);
    assert_eq!(index.link_lines["arm"], 4);
    let (line, written) = index.joints["shoulder"];
    assert_eq!(line, 5);
    assert_eq!(
        written,
        WrittenLimits {
            position: true,
            velocity: true,
            effort: true
        }
    );
    for (name, &(start, end)) in index.link_names.iter().chain(&index.joint_names) {
        assert_eq!(&xml[start..end], name, "the range of `{name}`");
    }
    // The humanoid's index agrees with its text too.
    let text = std::fs::read_to_string(sot_testkit::repo_path("models/humanoid30/humanoid30.urdf"))
        .expect("the humanoid's URDF");
    let humanoid = sot_testkit::humanoid();
    let (start, end) = humanoid.urdf_index().link_names["l_sole"];
    assert_eq!(&text[start..end], "l_sole");
    // Every URDF joint, fixed ones included, is indexed.
    assert_eq!(
        humanoid.urdf_index().joint_names.len(),
        text.matches("<joint name=").count()
    );
}
