//! Paths to the project's models for the runtime integration tests.

#![allow(dead_code)]

use std::path::PathBuf;

use sot_runtime::model::{BaseKind, Model};

/// The path of a file under the repository root.
pub fn repo_path(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative)
}

/// The humanoid with a free-flyer base.
pub fn humanoid() -> Model {
    load("models/humanoid30/humanoid30.urdf", BaseKind::FreeFlyer)
}

/// Loads a project model, panicking with the error if it does not load.
pub fn load(relative: &str, base: BaseKind) -> Model {
    match Model::from_urdf_file(repo_path(relative), base) {
        Ok((model, _)) => model,
        Err(e) => panic!("{relative}: {e}"),
    }
}
