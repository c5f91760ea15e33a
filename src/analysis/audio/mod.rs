//! Audio runs: the force a sound makes (`drive`), what a run of it reports
//! ([`report`]: lift-offs, flight, distortion against the linear reference, the stapes
//! velocity as a WAV), and the level at which it first lifts the housing off ([`level`]).

pub mod drive;
pub mod level;
pub mod report;

pub(crate) use drive::drive;
pub use drive::{linear_reference, Drive};
pub use report::{AudioReport, AudioWatch};
