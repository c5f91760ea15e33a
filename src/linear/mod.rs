//! Linearization at the preloaded equilibrium and the frequency-domain quantities:
//! G_act (Eq. 20), G_F (Eq. 23), G_io,rev (Eq. 25), y_s,n and L_eq (Eq. 14), F_e,ad (Eq. 24),
//! L_eq,max (Eq. 26), resonances and shoulders.
pub mod configurations;
pub mod dense;
pub mod discrete;
pub mod level;
pub mod peaks;
pub mod state_space;
pub mod system;

pub use configurations::{LinearModel, Response};
pub use system::SecondOrderSystem;
