//! Bad URDFs give a clear error naming the element and its line, never a panic; suspicious ones
//! give warnings; published descriptions with sensors, transmissions, gazebo tags and
//! `package://` meshes load.

#![allow(non_snake_case)]

use sot_model::model::{
    BaseKind, JointKind, LoadOptions, Model, ModelError, ModelWarning, Shape, Strictness,
};

fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"r\">\n{body}\n</robot>\n")
}

const MASSIVE: &str = r#"<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;

fn link(name: &str) -> String {
    format!("<link name=\"{name}\">{MASSIVE}</link>")
}

fn revolute(name: &str, parent: &str, child: &str) -> String {
    format!(
        "<joint name=\"{name}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{child}\"/>\
         <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/></joint>"
    )
}

fn error_of(xml: &str) -> ModelError {
    match Model::from_urdf_str(xml, BaseKind::Fixed) {
        Ok(_) => panic!("the URDF loaded:\n{xml}"),
        Err(e) => e,
    }
}

#[test]
fn malformed_xml_names_the_line() {
    let e = error_of("<robot name=\"r\">\n<link name=\"a\">\n</robot>");
    assert!(
        matches!(e, ModelError::Xml { ref at, .. } if at.line == Some(3)),
        "{e}"
    );
}

#[test]
fn missing_child_link_names_the_joint_and_line() {
    let xml = robot(&format!("{}\n{}", link("a"), revolute("j", "a", "ghost")));
    let e = error_of(&xml);
    assert_eq!(
        e.to_string(),
        "joint `j` names child link `ghost`, which does not exist at line 4"
    );
}

#[test]
fn several_roots_are_listed() {
    let e = error_of(&robot(&format!("{}\n{}", link("a"), link("b"))));
    assert_eq!(e.to_string(), "the URDF has several root links: `a`, `b`");
}

#[test]
fn a_cycle_is_reported() {
    let xml = robot(&format!(
        "{}\n{}\n{}\n{}\n{}",
        link("root"),
        link("a"),
        link("b"),
        revolute("ab", "a", "b"),
        revolute("ba", "b", "a")
    ));
    assert!(matches!(error_of(&xml), ModelError::Cycle { .. }));
}

#[test]
fn a_link_with_two_parents_is_reported() {
    let xml = robot(&format!(
        "{}\n{}\n{}\n{}\n{}",
        link("a"),
        link("b"),
        link("c"),
        revolute("ac", "a", "c"),
        revolute("bc", "b", "c")
    ));
    let e = error_of(&xml);
    assert_eq!(
        e.to_string(),
        "link `c` is the child of both `ac` and `bc` at line 7"
    );
}

#[test]
fn negative_mass_names_the_link() {
    let xml = robot(
        r#"<link name="a"><inertial><mass value="-2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
    );
    assert_eq!(
        error_of(&xml).to_string(),
        "link `a` has negative mass -2 at line 3"
    );
}

#[test]
fn non_finite_values_are_rejected() {
    let xml = robot(
        r#"<link name="a"><inertial><mass value="NaN"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
    );
    assert_eq!(
        error_of(&xml).to_string(),
        "link `a` has a non-finite mass at line 3"
    );
    let xml = robot(&format!(
        "{}\n{}\n<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"inf 0 0\"/></joint>",
        link("a"),
        link("b")
    ));
    assert_eq!(
        error_of(&xml).to_string(),
        "joint `j` has a non-finite origin at line 5"
    );
}

#[test]
fn impossible_inertias_are_rejected() {
    // `b` is moved by `j` and alone in its body, so the dynamics would see its inertia as is.
    let moved = |inertia: &str| {
        robot(&format!(
            "{}\n<link name=\"b\"><inertial><mass value=\"1\"/><inertia {inertia}/></inertial></link>\n{}",
            link("a"),
            revolute("j", "a", "b")
        ))
    };
    let e = error_of(&moved(
        r#"ixx="-1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1""#,
    ));
    assert!(
        e.to_string().contains("is not positive semi-definite"),
        "{e}"
    );
    let e = error_of(&moved(r#"ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3""#));
    assert!(
        e.to_string().contains("breaks the triangle inequality"),
        "{e}"
    );
}

/// A token inertia like the `base` links of Go1, B1, HyQ and ANYmal B (principal moments
/// 3e-6, 0, 0: the triangle inequality fails) on a link welded to a real body.
const TOKEN: &str = r#"<inertial><mass value="0.001"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="3e-6"/></inertial>"#;

#[test]
fn an_impossible_link_welded_into_a_real_body_loads_with_a_warning() {
    let xml = robot(&format!(
        "<link name=\"base\">{TOKEN}</link>\n{}\n<joint name=\"weld\" type=\"fixed\"><parent link=\"base\"/><child link=\"trunk\"/></joint>\n{}\n{}",
        link("trunk"),
        link("leg"),
        revolute("hip", "trunk", "leg")
    ));
    let (model, warnings) =
        Model::from_urdf_str(&xml, BaseKind::FreeFlyer).expect("loads strictly");
    assert_eq!(model.nv(), 7);
    assert!(
        warnings.iter().any(|w| matches!(
            w,
            ModelWarning::LumpedInertia { link, body: Some(body), .. } if link == "base" && body == "trunk"
        )),
        "{warnings:?}"
    );
    // The same token link moved by a joint of its own is an error: the dynamics would see it.
    let alone = robot(&format!(
        "{}\n<link name=\"camera\">{TOKEN}</link>\n{}",
        link("trunk"),
        revolute("pan", "trunk", "camera")
    ));
    assert!(matches!(
        error_of(&alone),
        ModelError::InvalidInertia { .. }
    ));
    // Welded to another impossible link, the lumped body is impossible too.
    let both = robot(&format!(
        "{}\n<link name=\"head\">{TOKEN}</link>\n<link name=\"camera\">{TOKEN}</link>\n{}\n<joint name=\"weld\" type=\"fixed\"><parent link=\"head\"/><child link=\"camera\"/></joint>",
        link("trunk"),
        revolute("pan", "trunk", "head")
    ));
    assert!(matches!(error_of(&both), ModelError::InvalidInertia { .. }));
}

#[test]
fn an_impossible_link_fixed_to_the_world_loads_with_a_warning() {
    let xml = robot(&format!(
        "<link name=\"world\">{TOKEN}</link>\n{}\n{}",
        link("arm"),
        revolute("shoulder", "world", "arm")
    ));
    let (_, warnings) = Model::from_urdf_str(&xml, BaseKind::Fixed).expect("loads strictly");
    let message = warnings
        .iter()
        .find(|w| matches!(w, ModelWarning::LumpedInertia { body: None, .. }))
        .map(|w| w.to_string())
        .expect("a lumped-inertia warning");
    assert!(
        message.contains("fixed to the world, so it never enters the dynamics"),
        "{message}"
    );
}

#[test]
fn a_massless_moving_subtree_is_an_error_but_a_massless_link_in_a_chain_is_not() {
    let xml = robot(&format!(
        "{}\n<link name=\"b\"/>\n{}",
        link("a"),
        revolute("j", "a", "b")
    ));
    let e = error_of(&xml);
    assert_eq!(
        e.to_string(),
        "joint `j` moves a subtree with no inertia about its axis, which makes the mass matrix singular at line 5"
    );
    // A spherical joint built from three revolute joints with massless links between them.
    let xml = robot(&format!(
        "{}\n<link name=\"m1\"/>\n<link name=\"m2\"/>\n{}\n{}\n{}\n{}",
        link("a"),
        link("b"),
        revolute("x", "a", "m1"),
        revolute("y", "m1", "m2"),
        revolute("z", "m2", "b")
    ));
    let (model, warnings) = Model::from_urdf_str(&xml, BaseKind::Fixed).expect("loads");
    assert_eq!(model.nv(), 3);
    let massless: Vec<_> = warnings
        .iter()
        .filter(|w| matches!(w, ModelWarning::MasslessLink { .. }))
        .collect();
    assert_eq!(massless.len(), 2);
}

#[test]
fn a_missing_limit_is_a_warning_and_absent_inertial_is_not_zero_mass_error() {
    let xml = robot(&format!(
        "{}\n{}\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 1 0\"/></joint>",
        link("a"),
        link("b")
    ));
    let (model, warnings) = Model::from_urdf_str(&xml, BaseKind::Fixed).expect("loads");
    assert_eq!(
        warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        vec!["joint `j` has no `<limit>`, so its position, velocity and effort are unbounded at line 5"]
    );
    assert!(model.upper_position_limit()[0].is_infinite());
}

#[test]
fn a_zero_range_is_a_warning() {
    let xml = robot(&format!(
        "{}\n{}\n<joint name=\"j\" type=\"prismatic\"><parent link=\"a\"/><child link=\"b\"/><limit velocity=\"1\" effort=\"1\"/></joint>",
        link("a"),
        link("b")
    ));
    let (_, warnings) = Model::from_urdf_str(&xml, BaseKind::Fixed).expect("loads");
    assert!(matches!(
        warnings.as_slice(),
        [ModelWarning::ZeroRange { .. }]
    ));
}

#[test]
fn unsupported_and_degenerate_joints_are_errors() {
    let xml = robot(&format!(
        "{}\n{}\n<joint name=\"p\" type=\"planar\"><parent link=\"a\"/><child link=\"b\"/></joint>",
        link("a"),
        link("b")
    ));
    assert_eq!(
        error_of(&xml).to_string(),
        "joint `p` has unsupported type `planar` at line 5"
    );
    let xml = robot(&format!(
        "{}\n{}\n<joint name=\"z\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 0\"/></joint>",
        link("a"),
        link("b")
    ));
    assert_eq!(
        error_of(&xml).to_string(),
        "joint `z` has a zero axis at line 5"
    );
}

#[test]
fn duplicate_names_are_errors() {
    let e = error_of(&robot(&format!("{}\n{}", link("a"), link("a"))));
    assert_eq!(e.to_string(), "link `a` is defined twice at line 4");
}

#[test]
fn errors_from_files_name_the_file() {
    let dir = std::env::temp_dir().join(format!("sot-urdf-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.urdf");
    std::fs::write(&path, robot(&format!("{}\n{}", link("a"), link("b")))).unwrap();
    let e = Model::from_urdf_file(&path, BaseKind::Fixed).unwrap_err();
    assert!(
        e.to_string().ends_with(&format!(" in {}", path.display())),
        "{e}"
    );
    let e = Model::from_urdf_file(dir.join("missing.urdf"), BaseKind::Fixed).unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_floating_root_joint_is_recognised_as_the_free_flyer() {
    let xml = robot(&format!(
        "<link name=\"world\"/>\n{}\n{}\n<joint name=\"float\" type=\"floating\"><parent link=\"world\"/><child link=\"body\"/></joint>\n{}",
        link("body"),
        link("arm"),
        revolute("j", "body", "arm")
    ));
    for base in [BaseKind::Fixed, BaseKind::FreeFlyer] {
        let (model, _) = Model::from_urdf_str(&xml, base).expect("loads");
        assert_eq!((model.nq(), model.nv()), (8, 7));
        assert_eq!(model.joints()[1].kind, JointKind::FreeFlyer);
        assert_eq!(model.joints()[1].name, "float");
    }
}

#[test]
fn published_descriptions_with_extra_tags_and_mimic_joints_load() {
    let xml = robot(&format!(
        "{}\n{}\n{}\n<link name=\"sensor\"/>\n{}\n\
         <joint name=\"f\" type=\"mimic_is_not_a_type\"/>",
        link("a"),
        link("b"),
        link("c"),
        revolute("j1", "a", "b"),
    ));
    // An unknown joint type is a clear error from the reader, not a panic.
    assert!(matches!(error_of(&xml), ModelError::Invalid { .. }));
    let xml = robot(&format!(
        "{}\n{}\n{}\n{}\n\
         <joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/><axis xyz=\"0 0 1\"/>\
         <limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/><mimic joint=\"j1\" multiplier=\"-2\"/></joint>\n\
         <transmission name=\"t\"><type>transmission_interface/SimpleTransmission</type></transmission>\n\
         <gazebo reference=\"a\"><sensor name=\"imu\" type=\"imu\"/></gazebo>",
        r#"<link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial><visual><geometry><mesh filename="package://robot_description/meshes/a.dae" scale="0.001 0.001 0.001"/></geometry></visual><collision><origin xyz="0 0 0.1"/><geometry><capsule radius="0.05" length="0.2"/></geometry></collision></link>"#,
        link("b"),
        link("c"),
        revolute("j1", "a", "b"),
    ));
    let (model, warnings) = Model::from_urdf_str(&xml, BaseKind::FreeFlyer).expect("loads");
    assert_eq!((model.nq(), model.nv()), (9, 8));
    let mimic = model.joints()[3]
        .mimic
        .as_ref()
        .expect("the mimic coupling is kept");
    assert_eq!(
        (mimic.mimicked.as_str(), mimic.multiplier, mimic.offset),
        ("j1", -2.0, 0.0)
    );
    assert!(matches!(
        warnings.as_slice(),
        [ModelWarning::MimicIndependent { .. }]
    ));
    assert!(
        matches!(model.visuals()[0].shape, Shape::Mesh { ref uri, .. } if uri.starts_with("package://"))
    );
    assert!(
        matches!(model.collisions()[0].shape, Shape::Capsule { radius, length } if radius == 0.05 && length == 0.2)
    );
    assert_eq!(model.collisions()[0].placement.translation.z, 0.1);
}

#[test]
fn fixed_joints_are_merged_with_lumped_inertia_and_kept_as_frames() {
    let xml = robot(&format!(
        "{}\n{}\n{}\n{}\n<joint name=\"weld\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/><origin xyz=\"1 0 0\"/></joint>",
        link("a"),
        link("b"),
        link("c"),
        revolute("j", "a", "b"),
    ));
    let (model, _) = Model::from_urdf_str(&xml, BaseKind::Fixed).expect("loads");
    assert_eq!(model.njoints(), 2);
    let body = &model.joints()[1].inertia;
    assert_eq!(body.mass, 2.0);
    assert!((body.com.x - 0.5).abs() < 1e-15);
    // Each 0.1 kg m^2 plus the parallel-axis term 2 x 1 kg x (0.5 m)^2 about y and z.
    assert!((body.inertia_com[(2, 2)] - 0.7).abs() < 1e-12);
    let c = model.frame(model.frame_id("c").unwrap());
    assert_eq!((c.joint.0, c.placement.translation.x), (1, 1.0));
    assert!(model.frame_id("weld").is_some());
    assert_eq!(model.total_mass(), 2.0);
}

#[test]
fn lenient_loading_turns_impossible_inertias_and_massless_subtrees_into_warnings() {
    let xml = robot(&format!(
        "{}\n<link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"3\"/></inertial></link>\n<link name=\"b\"/>\n{}\n{}",
        link("root"),
        revolute("i", "root", "a"),
        revolute("j", "a", "b")
    ));
    assert!(matches!(error_of(&xml), ModelError::InvalidInertia { .. }));
    let options = LoadOptions {
        base: BaseKind::Fixed,
        strictness: Strictness::Lenient,
    };
    let (model, warnings) = Model::from_urdf_str_with(&xml, &options).expect("loads leniently");
    assert_eq!(model.nv(), 2);
    let messages: Vec<String> = warnings.iter().map(|w| w.to_string()).collect();
    assert!(
        messages.iter().any(|m| m
            .starts_with("accepted in lenient mode: link `a` has a physically impossible inertia")),
        "{messages:?}"
    );
    assert!(messages
        .iter()
        .any(|m| m.contains("joint `j` moves a subtree with no inertia")));
}

#[test]
fn mangled_urdfs_give_errors_or_models_never_panics() {
    use sot_model::dynamics::{self, Data, StateSampler};
    let original = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/planar2/planar2.urdf"
    ))
    .unwrap();
    let mut s = StateSampler::new(42);
    let replacements = ["", "-", "0", "nan", "<", "\"", "/>", "1e308", "link", " "];
    let (mut loaded, mut rejected) = (0, 0);
    for _ in 0..300 {
        let mut text = original.clone();
        for _ in 0..3 {
            let at = (s.uniform() * text.len() as f64) as usize;
            let len = (s.uniform() * 8.0) as usize;
            let end = (at + len).min(text.len());
            let with = replacements[(s.uniform() * replacements.len() as f64) as usize];
            if text.is_char_boundary(at) && text.is_char_boundary(end) {
                text.replace_range(at..end, with);
            }
        }
        match Model::from_urdf_str(&text, BaseKind::FreeFlyer) {
            Ok((model, _)) => {
                loaded += 1;
                let mut data = Data::new(&model);
                let q = s.configuration(&model);
                let v = s.vector(model.nv(), 1.0);
                dynamics::aba(&model, &mut data, &q, &v, &v);
                dynamics::crba(&model, &mut data, &q);
            }
            Err(e) => {
                rejected += 1;
                assert!(!e.to_string().is_empty());
            }
        }
    }
    assert!(
        loaded > 0 && rejected > 0,
        "loaded {loaded}, rejected {rejected}"
    );
}

#[test]
fn deeply_nested_xml_is_refused_without_overflowing_the_stack() {
    let depth = 100_000;
    let body = format!(
        "{}<link name=\"b\">{}{}</link>",
        link("a"),
        "<x>".repeat(depth),
        "</x>".repeat(depth)
    );
    let e = error_of(&robot(&body));
    assert!(
        matches!(e, ModelError::TooDeep { ref at, depth: 256 } if at.line == Some(3)),
        "{e}"
    );
}

#[test]
fn a_texture_without_a_filename_and_materials_never_stop_a_load() {
    let body = format!(
        "<material name=\"m\"><texture/></material>\n\
         <link name=\"a\">{MASSIVE}<visual><geometry><sphere radius=\"0.1\"/></geometry>\
         <material name=\"skin\"><color rgba=\"1 1 1 1\"/><texture/></material></visual></link>\n\
         <gazebo><unknown/></gazebo>"
    );
    let (model, _) = Model::from_urdf_str(&robot(&body), BaseKind::Fixed).expect("it loads");
    assert_eq!(model.visuals().len(), 1);
}

#[test]
fn a_reader_error_names_the_element_and_its_line() {
    // urdf-rs needs `<mass value>`: its error names the link and the line of `b`.
    let body = format!(
        "{}\n<link name=\"b\"><inertial><mass/></inertial></link>\n{}",
        link("a"),
        revolute("j", "a", "b")
    );
    let e = error_of(&robot(&body));
    let text = e.to_string();
    assert!(
        matches!(e, ModelError::Invalid { ref at, .. } if at.line == Some(4)),
        "{text}"
    );
    assert!(text.contains("`<link name=\"b\">`"), "{text}");
}

#[test]
fn a_lower_limit_above_the_upper_is_refused_naming_the_joint() {
    let body = format!(
        "{}{}\n<joint name=\"knee\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\
         <axis xyz=\"0 1 0\"/><limit lower=\"2\" upper=\"-1\" velocity=\"1\" effort=\"1\"/></joint>",
        link("a"),
        link("b")
    );
    let e = error_of(&robot(&body));
    assert!(
        matches!(e, ModelError::InvertedLimit { ref joint, ref at, .. } if joint == "knee" && at.line == Some(4)),
        "{e}"
    );
}

#[test]
fn a_zero_range_is_no_position_limit() {
    let body = format!(
        "{}{}\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\
         <axis xyz=\"0 1 0\"/><limit lower=\"0\" upper=\"0\" velocity=\"2\" effort=\"3\"/></joint>",
        link("a"),
        link("b")
    );
    let (model, warnings) = Model::from_urdf_str(&robot(&body), BaseKind::Fixed).expect("loads");
    assert!(matches!(warnings[..], [ModelWarning::ZeroRange { .. }]));
    assert_eq!(model.lower_position_limit()[0], f64::NEG_INFINITY);
    assert_eq!(model.upper_position_limit()[0], f64::INFINITY);
    assert_eq!(
        (model.velocity_limit()[0], model.effort_limit()[0]),
        (2.0, 3.0)
    );
}
