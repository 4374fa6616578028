//! Mesh URIs resolve through package search paths and the URDF's directory when geometry is
//! wanted, and an unresolvable URI never stops a model from loading.

use std::path::PathBuf;

use sot_model::model::{resolve_mesh_uri, BaseKind, Model};

struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn package_relative_and_file_uris_resolve() {
    let root = TempDir(std::env::temp_dir().join(format!("sot-mesh-uris-{}", std::process::id())));
    let meshes = root.0.join("share/robot_description/meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    std::fs::write(meshes.join("hand.stl"), "solid hand").unwrap();
    let urdf_dir = root.0.join("share/robot_description/urdf");
    std::fs::create_dir_all(&urdf_dir).unwrap();
    let search = vec![root.0.join("share")];

    let uri = "package://robot_description/meshes/hand.stl";
    assert_eq!(
        resolve_mesh_uri(uri, &urdf_dir, &search),
        Some(meshes.join("hand.stl"))
    );
    // A search path may also be the package directory itself.
    let package_dir = vec![root.0.join("share/robot_description")];
    assert_eq!(
        resolve_mesh_uri(uri, &urdf_dir, &package_dir),
        Some(meshes.join("hand.stl"))
    );
    assert_eq!(
        resolve_mesh_uri("../meshes/hand.stl", &urdf_dir, &[]),
        Some(urdf_dir.join("../meshes/hand.stl"))
    );
    let absolute = format!("file://{}", meshes.join("hand.stl").display());
    assert_eq!(
        resolve_mesh_uri(&absolute, &urdf_dir, &[]),
        Some(meshes.join("hand.stl"))
    );
    assert_eq!(
        resolve_mesh_uri("package://other/meshes/hand.stl", &urdf_dir, &search),
        None
    );
    assert_eq!(
        resolve_mesh_uri("package://no_slash", &urdf_dir, &search),
        None
    );
}

#[test]
fn unresolvable_meshes_do_not_stop_loading() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/pinocchio/robots/solo12/solo12.urdf"
    );
    let (model, _) = Model::from_urdf_file(path, BaseKind::FreeFlyer).expect("solo12 loads");
    assert_eq!((model.nq(), model.nv()), (19, 18));
    assert!(!model.visuals().is_empty());
}
