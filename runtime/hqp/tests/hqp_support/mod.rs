//! Shared by the HQP tests and benchmark: the clarabel cascade reference, seeded generators
//! and stored problems.

#![allow(dead_code)]

pub mod cascade;
pub mod fixture;
pub mod random;
