//! Helpers shared by the simulator's integration tests: loading the test models.
#![allow(dead_code)]

use std::path::PathBuf;

use sot_model::model::{BaseKind, Model};
use sot_sim::{SimOptions, Simulator};

/// Path of a file in the repository, from the runtime crate's directory.
pub fn repo_path(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
}

/// Loads `runtime/sim/tests/models/NAME.urdf`.
pub fn test_model(name: &str, base: BaseKind) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/models")
        .join(format!("{name}.urdf"));
    Model::from_urdf_file(&path, base)
        .expect("test model loads")
        .0
}

/// Loads the project's humanoid with a free-flyer base.
pub fn humanoid() -> Model {
    Model::from_urdf_file(
        repo_path("models/humanoid30/humanoid30.urdf"),
        BaseKind::FreeFlyer,
    )
    .expect("humanoid loads")
    .0
}

/// A simulator of the humanoid with its feet, sensors and IMU, standing at the neutral posture.
pub fn humanoid_sim(options: SimOptions) -> Simulator {
    Simulator::new(humanoid(), options).expect("humanoid simulator builds")
}
