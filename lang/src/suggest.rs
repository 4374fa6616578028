//! "Did you mean" suggestions, from the one implementation every phase shares (`sot-suggest`).

pub use sot_suggest::{did_you_mean, edit_distance};
