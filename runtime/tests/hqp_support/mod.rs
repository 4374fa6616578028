//! Shared by the HQP tests and benchmark: the clarabel cascade reference and seeded generators.

#![allow(dead_code)]

pub mod cascade;
pub mod random;
