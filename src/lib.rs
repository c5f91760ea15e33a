//! placeholder
pub mod analysis;
pub mod linear;
pub mod math;
pub mod model;
pub mod reference;
pub mod report;
pub mod scenario;
pub mod statics;
