//! Small numerical helpers shared by the laws: polynomials, interpolation, root bracketing.
pub mod interp;
pub mod phasor;
pub mod poly;
pub mod root;
pub mod spline;
