//! Serde types of a scenario file. Every field defaults to the reference calibration
//! (docs/MODEL.md, [`crate::reference`]), so a scenario states only what differs.
//! Field names carry their SI unit. The ranges, meanings and paper references of the keys are
//! in the key registry ([`super::keys`]). The model's sections are in `ear.rs`, the jobs' in
//! `jobs.rs`.

mod ear;
pub mod jobs;
pub mod study;

pub use ear::{
    ForwardSpec, LayerSpec, LigamentKind, LigamentSpec, LongTermBranchSpec, NicheWallSpec, RwmSpec,
    SuspensionSpec,
};
pub use jobs::{
    AudioDrive, CreepSpec, ExcitationKind, ExcitationSpec, LimitsSpec, Method, MethodSpec,
    PreloadSetup, RecordingCompression, RecordingEncoding, RecordingSpec, TransientSpec,
};
pub use study::{
    CalibrateKey, CalibrateSpec, CorrelationSpec, DesignSpec, DistributionKind, PopulationSpec,
    Quantity, SamplerKind, VarySpec,
};

use crate::model::Configuration;
pub use crate::model::{Actuator, Chain};
use serde::{Deserialize, Serialize};

/// One scenario (one case, after the case's overrides are merged in).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Free text shown in reports.
    pub description: String,
    /// Which model: forward, actuator or implanted.
    pub configuration: Configuration,
    /// Contact between housing and RWM (implanted): rigid or layer.
    pub contact: ContactKind,
    /// Static preload F_p \[N\] (implanted; > 0).
    pub preload_n: f64,
    /// Frequency grid of the frequency-domain analysis.
    pub frequencies: FrequencyGrid,
    /// Analysis options.
    pub analysis: Analysis,
    /// Ear (Table 2).
    pub ear: Chain,
    /// Round-window membrane (Table 1, Section 3).
    pub rwm: RwmSpec,
    /// Annular ligament (docs/MODEL.md, "The annular ligament").
    pub annular_ligament: LigamentSpec,
    /// Actuator (Table 3).
    pub actuator: Actuator,
    /// Suspension (Table 3, Eq. 21).
    pub suspension: SuspensionSpec,
    /// Intermediate layer (Section 6.4), used when `contact = "layer"`.
    pub layer: LayerSpec,
    /// Forward excitation (Section 4.1).
    pub forward: ForwardSpec,
    /// Actuator excitation of a time-domain run (`rwsim run`).
    pub excitation: ExcitationSpec,
    /// Integrator and contact settings of a time-domain run.
    pub transient: TransientSpec,
    /// Optional stop: the housing against the bony niche wall (time domain).
    pub niche_wall: NicheWallSpec,
    /// Probes of `rwsim creep`.
    pub creep: CreepSpec,
    /// Bounds on the work of one run.
    pub limits: LimitsSpec,
    /// Time axis and optional channels of the recordings.
    pub recording: RecordingSpec,
    /// A population study (`rwsim population`).
    pub population: PopulationSpec,
    /// A calibration to measured data (`rwsim calibrate`).
    pub calibrate: CalibrateSpec,
    /// The preload and suspension design study (`rwsim design`).
    pub design: DesignSpec,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            description: String::new(),
            configuration: Configuration::Implanted,
            contact: ContactKind::Rigid,
            preload_n: 1e-3,
            frequencies: FrequencyGrid::default(),
            analysis: Analysis::default(),
            ear: Chain::default(),
            rwm: RwmSpec::default(),
            annular_ligament: LigamentSpec::default(),
            actuator: Actuator::default(),
            suspension: SuspensionSpec::default(),
            layer: LayerSpec::default(),
            forward: ForwardSpec::default(),
            excitation: ExcitationSpec::default(),
            transient: TransientSpec::default(),
            niche_wall: NicheWallSpec::default(),
            creep: CreepSpec::default(),
            limits: LimitsSpec::default(),
            recording: RecordingSpec::default(),
            population: PopulationSpec::default(),
            calibrate: CalibrateSpec::default(),
            design: DesignSpec::default(),
        }
    }
}

/// Contact model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactKind {
    /// Rigid contact (y_h = y_cf while in contact).
    Rigid,
    /// Through the intermediate layer `[layer]`.
    Layer,
}

/// Spacing of a generated grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    /// Logarithmic.
    Log,
    /// Linear.
    Linear,
}

/// Frequency grid: `points` values from `start_hz` to `stop_hz`, or an explicit `list_hz`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrequencyGrid {
    /// First frequency \[Hz\].
    pub start_hz: f64,
    /// Last frequency \[Hz\].
    pub stop_hz: f64,
    /// Number of points (>= 2; 1 gives start_hz alone).
    pub points: usize,
    /// log or linear.
    pub spacing: Spacing,
    /// Explicit frequencies \[Hz\] (strictly increasing); replaces the generated grid when set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub list_hz: Option<Vec<f64>>,
}

impl Default for FrequencyGrid {
    fn default() -> Self {
        Self {
            start_hz: 100.0,
            stop_hz: 10_000.0,
            points: 1000,
            spacing: Spacing::Log,
            list_hz: None,
        }
    }
}

/// Analysis options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Analysis {
    /// Band \[Hz\] over which the minimum of L_eq,max is reported (Section 6.2: 100 Hz - 4 kHz).
    pub band_hz: [f64; 2],
    /// `rwsim liftoff`: periods simulated after the ramp in each onset trial.
    pub liftoff_periods: f64,
    /// `rwsim liftoff`: relative width at which the onset search stops.
    pub liftoff_tolerance: f64,
    /// `rwsim liftoff`: relative tolerance of the onset trials and of their continuations over
    /// the distortion window; 1e-6 resolves the contact force far below the 0.1 % of the onset.
    pub liftoff_rtol: f64,
    /// `rwsim liftoff`: displacement tolerance of the onset trials and their continuations
    /// \[m\] (1e-13 m leaves an error of the contact force of about 1e-10 N).
    pub liftoff_atol_m: f64,
    /// The yardstick y_s,n of the equivalent levels L_eq and L_eq,max (Eq. 14, 26).
    pub l_eq_reference: LEqReference,
}

/// The normal stapes motion an equivalent level is measured against (Eq. 14: y_s,n at
/// 60 dB SPL).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LEqReference {
    /// The reference ear of Table 2 with its calibrated A_tm, whatever a case changes (the
    /// paper's fixed yardstick).
    #[default]
    ReferenceEar,
    /// Each ear's own forward response with its own `forward.tm_area_m2`, as temporal-bone
    /// studies measure each bone against its own acoustic response (ASTM F2504).
    SameEar,
}

impl LEqReference {
    /// Its name in a scenario.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::ReferenceEar => "reference_ear",
            Self::SameEar => "same_ear",
        }
    }
}

impl Default for Analysis {
    fn default() -> Self {
        Self {
            band_hz: [100.0, 4000.0],
            liftoff_periods: 20.0,
            liftoff_tolerance: 1e-3,
            liftoff_rtol: 1e-6,
            liftoff_atol_m: 1e-13,
            l_eq_reference: LEqReference::ReferenceEar,
        }
    }
}
