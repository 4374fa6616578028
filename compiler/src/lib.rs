//! The sot compiler core: name resolution and checks over a parsed piece. It does no IO.
