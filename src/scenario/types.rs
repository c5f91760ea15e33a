//! Serde types of a scenario file. Every field defaults to the reference calibration
//! (SPEC sections 1-4, [`crate::reference`]), so a scenario states only what differs.
//! Field names carry their SI unit.

use crate::model::Configuration;
use crate::reference::{table1, table2, table3};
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
    pub ear: EarSpec,
    /// Round-window membrane (Table 1, Section 3).
    pub rwm: RwmSpec,
    /// Annular ligament (SPEC section 3).
    pub annular_ligament: LigamentSpec,
    /// Actuator (Table 3).
    pub actuator: ActuatorSpec,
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
            ear: EarSpec::default(),
            rwm: RwmSpec::default(),
            annular_ligament: LigamentSpec::default(),
            actuator: ActuatorSpec::default(),
            suspension: SuspensionSpec::default(),
            layer: LayerSpec::default(),
            forward: ForwardSpec::default(),
            excitation: ExcitationSpec::default(),
            transient: TransientSpec::default(),
            niche_wall: NicheWallSpec::default(),
            creep: CreepSpec::default(),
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
    /// `rwsim liftoff`: periods simulated after the ramp in each bisection trial.
    pub liftoff_periods: f64,
    /// `rwsim liftoff`: relative width at which the onset bisection stops.
    pub liftoff_tolerance: f64,
    /// `rwsim liftoff`: relative tolerance of the bisection trials (the distortion runs use
    /// `transient.rtol`); 1e-6 resolves the contact force far below the 0.1 % of the onset.
    pub liftoff_rtol: f64,
    /// `rwsim liftoff`: displacement tolerance of the bisection trials \[m\] (1e-13 m leaves an
    /// error of the contact force of about 1e-10 N).
    pub liftoff_atol_m: f64,
}

impl Default for Analysis {
    fn default() -> Self {
        Self {
            band_hz: [100.0, 4000.0],
            liftoff_periods: 20.0,
            liftoff_tolerance: 1e-3,
            liftoff_rtol: 1e-6,
            liftoff_atol_m: 1e-13,
        }
    }
}

/// Ear parameters (Table 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EarSpec {
    /// Malleus-incus mass \[kg\].
    pub m_mi_kg: f64,
    /// Stapes mass \[kg\].
    pub m_s_kg: f64,
    /// Cochlear-fluid mass \[kg\].
    pub m_cf_kg: f64,
    /// Tympanic membrane stiffness \[N/m\].
    pub c_tm_n_per_m: f64,
    /// Tympanic membrane damping \[N s/m\].
    pub d_tm_ns_per_m: f64,
    /// Incudo-stapedial joint stiffness \[N/m\].
    pub c_is_n_per_m: f64,
    /// Incudo-stapedial joint damping \[N s/m\].
    pub d_is_ns_per_m: f64,
    /// Hydraulic ratio A_ow / A_rw \[-\] (> 1).
    pub i_h: f64,
}

impl Default for EarSpec {
    fn default() -> Self {
        Self {
            m_mi_kg: table2::M_MI_KG,
            m_s_kg: table2::M_S_KG,
            m_cf_kg: table2::M_CF_KG,
            c_tm_n_per_m: table2::C_TM_N_PER_M,
            d_tm_ns_per_m: table2::D_TM_NS_PER_M,
            c_is_n_per_m: table2::C_IS_N_PER_M,
            d_is_ns_per_m: table2::D_IS_NS_PER_M,
            i_h: table2::I_H,
        }
    }
}

/// RWM parameters (Table 1, Section 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RwmSpec {
    /// Kelvin c1 per load step \[N/m\].
    pub c1_n_per_m: Vec<f64>,
    /// Kelvin c2 per load step \[N/m\].
    pub c2_n_per_m: Vec<f64>,
    /// Kelvin d2 per load step \[N s/m\].
    pub d2_ns_per_m: Vec<f64>,
    /// Displacement increment per step \[m\]: step k sits at k times this (unless `step_y_m`).
    pub step_displacement_m: f64,
    /// Explicit displacements of the steps \[m\] (replaces `step_displacement_m` when set).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step_y_m: Option<Vec<f64>>,
    /// Degree of the least-squares polynomials (Fig. 4: 3).
    pub fit_degree: usize,
    /// Pressure-load factor s on the volume coordinate \[-\].
    pub load_factor: f64,
    /// Viscous damping d_rw on top of the Kelvin element \[N s/m\].
    pub damping_ns_per_m: f64,
    /// Linear RWM stiffness of the forward model \[N/m\] (Table 2).
    pub forward_stiffness_n_per_m: f64,
    /// Long-term Maxwell branches for creep beyond Table 1's seconds (time domain), at most 2:
    /// `[{fraction = 0.2, tau_s = 600}]`, each carrying that fraction of c1.
    pub long_term_branches: Vec<LongTermBranchSpec>,
    /// Slow shift of the RWM's rest position \[m\] (time domain; a pressure change), positive
    /// into the cochlea (away from the housing); 0: none.
    pub rest_shift_m: f64,
    /// Start of the rest shift \[s\].
    pub rest_shift_start_s: f64,
    /// Duration of the rest shift's sin^2 ramp \[s\].
    pub rest_shift_duration_s: f64,
}

/// A long-term Maxwell branch of the RWM.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LongTermBranchSpec {
    /// Fraction of c1 it carries \[-\], in (0, 1).
    pub fraction: f64,
    /// Time constant \[s\].
    pub tau_s: f64,
}

impl Default for RwmSpec {
    fn default() -> Self {
        Self {
            c1_n_per_m: table1::C1_N_PER_M.to_vec(),
            c2_n_per_m: table1::C2_N_PER_M.to_vec(),
            d2_ns_per_m: table1::D2_NS_PER_M.to_vec(),
            step_displacement_m: table1::STEP_DISPLACEMENT_M,
            step_y_m: None,
            fit_degree: 3,
            load_factor: table1::LOAD_FACTOR,
            damping_ns_per_m: table2::D_RW_NS_PER_M,
            forward_stiffness_n_per_m: table2::C_RW_N_PER_M,
            long_term_branches: Vec::new(),
            rest_shift_m: 0.0,
            rest_shift_start_s: 0.0,
            rest_shift_duration_s: 1.0,
        }
    }
}

/// Ligament laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LigamentKind {
    /// k = c (1 + (y/y0)^2) (reference).
    Quadratic,
    /// k = c (1 + (|y|/y0)^exponent).
    Power,
    /// k = c exp(|y|/y0).
    Exponential,
    /// k piecewise linear through `table_y_m`, `table_k_n_per_m`.
    Tabulated,
    /// k = c.
    Linear,
}

/// Annular-ligament parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LigamentSpec {
    /// Law of the tangent stiffness.
    pub law: LigamentKind,
    /// Small-signal stiffness c_ar \[N/m\] (all laws but tabulated).
    pub stiffness_n_per_m: f64,
    /// Nonlinearity scale y0 \[m\] (quadratic, power, exponential).
    pub y0_m: f64,
    /// Exponent of the power law \[-\].
    pub exponent: f64,
    /// Displacements of the tabulated law \[m\], from 0, increasing.
    pub table_y_m: Vec<f64>,
    /// Tangent stiffnesses of the tabulated law \[N/m\].
    pub table_k_n_per_m: Vec<f64>,
    /// Damping d_ar \[N s/m\].
    pub damping_ns_per_m: f64,
}

impl Default for LigamentSpec {
    fn default() -> Self {
        Self {
            law: LigamentKind::Quadratic,
            stiffness_n_per_m: table2::C_AR_N_PER_M,
            y0_m: table2::AR_Y0_M,
            exponent: 2.0,
            table_y_m: Vec::new(),
            table_k_n_per_m: Vec::new(),
            damping_ns_per_m: table2::D_AR_NS_PER_M,
        }
    }
}

/// Actuator parameters (Table 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorSpec {
    /// Housing mass \[kg\].
    pub m_h_kg: f64,
    /// Seismic mass \[kg\].
    pub m_sm_kg: f64,
    /// Inner stiffness \[N/m\].
    pub c_i_n_per_m: f64,
    /// Inner damping \[N s/m\].
    pub d_i_ns_per_m: f64,
    /// Transducer constant \[N/V\].
    pub k_uf_n_per_v: f64,
}

impl Default for ActuatorSpec {
    fn default() -> Self {
        Self {
            m_h_kg: table3::M_H_KG,
            m_sm_kg: table3::M_SM_KG,
            c_i_n_per_m: table3::C_I_N_PER_M,
            d_i_ns_per_m: table3::D_I_NS_PER_M,
            k_uf_n_per_v: table3::K_UF_N_PER_V,
        }
    }
}

/// Suspension parameters. The stiffness is `stiffness_n_per_m` if given, else Eq. 21 from
/// `cable_length_m`, else the configuration's reference: 0.01 N/m (l_c = 50 mm) for the
/// actuator alone, 10 N/m (l_c = 5 mm) implanted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SuspensionSpec {
    /// Stiffness c_su \[N/m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_n_per_m: Option<f64>,
    /// Cable length l_c \[m\] (c_su = 0.01 N/m (0.05 m / l_c)^3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cable_length_m: Option<f64>,
    /// Damping d_su \[N s/m\].
    pub damping_ns_per_m: f64,
}

impl Default for SuspensionSpec {
    fn default() -> Self {
        Self {
            stiffness_n_per_m: None,
            cable_length_m: None,
            damping_ns_per_m: table3::D_SU_NS_PER_M,
        }
    }
}

/// Intermediate layer (Section 6.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LayerSpec {
    /// Stiffness c_il \[N/m\] (Section 6.4: 100).
    pub stiffness_n_per_m: f64,
    /// Damping d_il \[N s/m\] (Fig. 13 spans 0.001-0.1; default 0.01).
    pub damping_ns_per_m: f64,
}

impl Default for LayerSpec {
    fn default() -> Self {
        Self {
            stiffness_n_per_m: 100.0,
            damping_ns_per_m: 0.01,
        }
    }
}

/// Forward excitation by sound at the ear drum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ForwardSpec {
    /// Sound-pressure level \[dB SPL\].
    pub level_db: f64,
    /// Effective tympanic-membrane area A_tm \[m^2\].
    pub tm_area_m2: f64,
}

impl Default for ForwardSpec {
    fn default() -> Self {
        Self {
            level_db: table2::NORMAL_LEVEL_DB,
            tm_area_m2: table2::A_TM_M2,
        }
    }
}

/// Waveform of the actuator force F_e(t).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExcitationKind {
    /// F_e = A w(t) sin(2 pi f t), w a sin^2 ramp over `ramp_periods`.
    Sine,
    /// Linear chirp from `frequency_hz` to `chirp_end_hz` over `duration_s`, with the ramp.
    Chirp,
    /// F_e = A for t >= `step_time_s`, else 0.
    Step,
    /// No excitation (F_e = 0): a hold, e.g. for creep.
    None,
}

/// Actuator excitation. The amplitude A is given by exactly one of `amplitude_n`,
/// `amplitude_v` (times k_UF), `amplitude_l_eq_db` (the force giving that equivalent level at
/// `frequency_hz`) or `amplitude_fraction_of_fe_ad` (times F_e,ad at `frequency_hz`); with none
/// given, 1.1 F_e,ad.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExcitationSpec {
    /// Waveform: "sine" (default), "chirp", "step" or "none".
    pub kind: ExcitationKind,
    /// Frequency f \[Hz\] (sine; chirp start; F_e,ad and L_eq of the amplitude refer to it).
    pub frequency_hz: f64,
    /// Chirp end frequency \[Hz\].
    pub chirp_end_hz: f64,
    /// Ramp length \[periods of `frequency_hz`\] (sine and chirp).
    pub ramp_periods: f64,
    /// Periods simulated after the ramp (sine: duration = (ramp_periods + periods) / f).
    pub periods: f64,
    /// Simulated duration \[s\]: required for chirp, step and none; for a sine it overrides
    /// the periods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Time of the force step \[s\].
    pub step_time_s: f64,
    /// Amplitude \[N\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude_n: Option<f64>,
    /// Amplitude \[V\] (force = k_UF times this).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude_v: Option<f64>,
    /// Amplitude as an equivalent level at f \[dB SPL\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude_l_eq_db: Option<f64>,
    /// Amplitude as a fraction of F_e,ad at f \[-\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude_fraction_of_fe_ad: Option<f64>,
}

impl Default for ExcitationSpec {
    fn default() -> Self {
        Self {
            kind: ExcitationKind::Sine,
            frequency_hz: 1000.0,
            chirp_end_hz: 4000.0,
            ramp_periods: 30.0,
            periods: 90.0,
            duration_s: None,
            step_time_s: 0.0,
            amplitude_n: None,
            amplitude_v: None,
            amplitude_l_eq_db: None,
            amplitude_fraction_of_fe_ad: None,
        }
    }
}

pub use crate::system::PreloadSetup;
pub use crate::transient::Method;

/// The integration method a scenario asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodSpec {
    /// Chosen by benchmark: BDF for oscillating excitations (sine, chirp: the default run takes
    /// a quarter of ESDIRK's time), ESDIRK 3(4) for step and none (a quasi-static hold takes
    /// about 200 times fewer steps: L-stable, no order limit from lightly damped modes).
    Auto,
    /// BDF.
    Bdf,
    /// ESDIRK 3(4).
    Esdirk34,
    /// TR-BDF2.
    TrBdf2,
}

/// Integrator and contact settings of a time-domain run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TransientSpec {
    /// Integration method: "auto" (default: bdf for sine and chirp, esdirk34 for step and
    /// none), "bdf", "esdirk34" or "tr_bdf2".
    pub method: MethodSpec,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance of displacements \[m\] (velocities: times 2 pi 10 kHz; RWM branch: times 1000 N/m).
    pub atol_m: f64,
    /// Newton restitution coefficient e of the housing on the RWM (rigid contact), in \[0, 1\].
    pub restitution: f64,
    /// Impacts slower than this are plastic, ending impact accumulation \[m/s\].
    pub zeno_velocity_m_per_s: f64,
    /// Impacts sooner than this after the previous one are plastic, ending chatter \[s\].
    pub zeno_flight_s: f64,
    /// Samples per period of the excitation (of its highest frequency for a chirp).
    pub samples_per_period: f64,
    /// Sampling rate \[Hz\]; overrides `samples_per_period` (long holds want a low rate).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_rate_hz: Option<f64>,
    /// Preload set-up: "relaxed" (default) or "quick" (then the infeed is held and it creeps).
    pub preload_setup: PreloadSetup,
}

impl Default for TransientSpec {
    fn default() -> Self {
        Self {
            method: MethodSpec::Auto,
            rtol: 1e-8,
            atol_m: 1e-15,
            restitution: 0.0,
            zeno_velocity_m_per_s: 1e-7,
            zeno_flight_s: 1e-8,
            samples_per_period: 20.0,
            sample_rate_hz: None,
            preload_setup: PreloadSetup::Relaxed,
        }
    }
}

/// A stop behind the housing: the bony niche wall at `clearance_m` behind the housing's
/// equilibrium position, a compliant contact (stiffness, damping) that pushes the housing back
/// towards the RWM. Absent unless `clearance_m` is given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NicheWallSpec {
    /// Clearance between the housing at equilibrium and the wall \[m\]; no stop when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearance_m: Option<f64>,
    /// Contact stiffness \[N/m\].
    pub stiffness_n_per_m: f64,
    /// Contact damping \[N s/m\].
    pub damping_ns_per_m: f64,
}

impl Default for NicheWallSpec {
    fn default() -> Self {
        Self {
            clearance_m: None,
            stiffness_n_per_m: 1e4,
            damping_ns_per_m: 0.05,
        }
    }
}

/// Probes of a long hold (`rwsim creep`): when to look, and at which frequencies to evaluate
/// the linearization about the current state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CreepSpec {
    /// Number of probes spread logarithmically from duration/1000 to the duration (plus one at
    /// t = 0), unless `probe_times_s` is given.
    pub probes: usize,
    /// Explicit probe times \[s\], increasing, within the duration.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub probe_times_s: Option<Vec<f64>>,
    /// Frequencies \[Hz\] of F_e,ad and L_eq,max at each probe.
    pub frequencies_hz: Vec<f64>,
    /// If given, a sine burst at the first frequency with this fraction of the F_e,ad at t = 0
    /// is run from each probe's state, to detect lift-off directly.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub burst_fraction_of_initial_fe_ad: Option<f64>,
    /// Periods of the burst after its ramp (the ramp is `excitation.ramp_periods`).
    pub burst_periods: f64,
}

impl Default for CreepSpec {
    fn default() -> Self {
        Self {
            probes: 12,
            probe_times_s: None,
            frequencies_hz: vec![500.0, 1000.0, 2000.0],
            burst_fraction_of_initial_fe_ad: None,
            burst_periods: 20.0,
        }
    }
}
