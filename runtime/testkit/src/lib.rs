//! Test support shared by the sot crates: a counting global allocator for the tests that prove
//! code does not allocate, and the paths of the repository's files.

pub mod alloc;

use std::path::PathBuf;

use sot_model::model::{BaseKind, Model};

/// The path of a file given relative to the repository's root.
pub fn repo_path(relative: &str) -> PathBuf {
    // This crate sits at `runtime/testkit`, two folders below the root.
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
}

/// The humanoid model of `models/humanoid30` with a free-flyer base.
pub fn humanoid() -> Model {
    load("models/humanoid30/humanoid30.urdf", BaseKind::FreeFlyer)
}

/// Loads a model of the repository, panicking with the error if it does not load.
pub fn load(relative: &str, base: BaseKind) -> Model {
    match Model::from_urdf_file(repo_path(relative), base) {
        Ok((model, _)) => model,
        Err(e) => panic!("{relative}: {e}"),
    }
}
