//! The physical laws and bodies: one file per law or body.
//!
//! A law never knows about a solver. [`Model`] gathers the validated parameters of one case.
pub mod actuator;
pub mod annular_ligament;
pub mod chain;
pub mod kelvin;
pub mod layer;
pub mod niche_wall;
pub mod rwm;
pub mod rwm_creep;
pub mod suspension;

pub use actuator::Actuator;
pub use annular_ligament::LigamentLaw;
pub use chain::{Chain, Ear};
pub use layer::Contact;
pub use niche_wall::NicheWall;
pub use rwm::RwmLaw;
pub use rwm_creep::RwmCreep;
pub use suspension::Suspension;

/// Which model of the paper a case uses (docs/MODEL.md, "Configurations").
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Configuration {
    /// Forward stimulation by sound at the ear drum (Fig. 5a).
    Forward,
    /// The actuator alone on its suspension (Fig. 9a).
    Actuator,
    /// The actuator pressed onto the RWM (Fig. 10).
    Implanted,
}

impl Configuration {
    /// The name used in scenario files and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Forward => "forward",
            Self::Actuator => "actuator",
            Self::Implanted => "implanted",
        }
    }
}

/// Validated parameters of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Configuration.
    pub configuration: Configuration,
    /// The ear.
    pub ear: Ear,
    /// The actuator.
    pub actuator: Actuator,
    /// Its suspension.
    pub suspension: Suspension,
    /// Contact between housing and RWM.
    pub contact: Contact,
    /// Optional stop behind the housing (time domain only).
    pub niche_wall: Option<NicheWall>,
    /// Long-term branches and rest shift of the RWM (time domain only).
    pub rwm_creep: RwmCreep,
    /// Static preload F_p \[N\] (implanted only).
    pub preload_n: Option<f64>,
    /// Sound-pressure level of the forward excitation \[dB SPL\].
    pub forward_level_db: f64,
    /// Effective tympanic-membrane area A_tm \[m^2\].
    pub tm_area_m2: f64,
}
