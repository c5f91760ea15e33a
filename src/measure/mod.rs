//! Evaluation of measurements (the paper's Sections 3 and 5.1): Kelvin fits of indentation
//! records and rigid-body motion from measured point displacements; measured temporal bones.
pub mod kelvin_fit;
pub mod rigid_body;
pub mod table;
pub mod temporal_bones;

pub use table::{MeasureError, Table};
