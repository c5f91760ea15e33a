//! The studies over many ears: `[population]` (`rwsim population`), `[calibrate]`
//! (`rwsim calibrate`) and `[design]` (`rwsim design`).

use serde::{Deserialize, Serialize};

/// How a population's points are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SamplerKind {
    /// Scrambled Sobol sequence (low discrepancy).
    Sobol,
    /// Latin hypercube.
    Lhs,
    /// Independent uniforms.
    Random,
}

/// A population study: samples of the scenario with keys drawn from distributions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PopulationSpec {
    /// Number of samples N (with sensitivities, N (d + 2) ears are evaluated) \[-\].
    pub samples: u64,
    /// Seed of the sampler and the bootstrap.
    pub seed: u64,
    /// How the points are drawn.
    pub sampler: SamplerKind,
    /// Frequencies at which L_eq,max and F_e,ad are reported \[Hz\].
    pub frequencies_hz: Vec<f64>,
    /// Level below which L_eq,max counts as a risk of lift-off \[dB SPL\].
    pub threshold_db: f64,
    /// Also the nonlinear onset ratio at `frequencies_hz` (the time-domain onset search; slow).
    pub time_domain: bool,
    /// First-order and total Sobol indices of every varied key (Saltelli design).
    pub sensitivities: bool,
    /// Bootstrap resamples for the indices' confidence intervals \[-\].
    pub bootstrap: u64,
    /// The keys that vary and their distributions.
    pub vary: Vec<VarySpec>,
    /// Rank correlations between varied keys.
    pub correlations: Vec<CorrelationSpec>,
}

impl Default for PopulationSpec {
    fn default() -> Self {
        Self {
            samples: 256,
            seed: 1,
            sampler: SamplerKind::Sobol,
            frequencies_hz: vec![500.0, 1000.0, 2000.0, 4000.0],
            threshold_db: 110.0,
            time_domain: false,
            sensitivities: true,
            bootstrap: 200,
            vary: Vec::new(),
            correlations: Vec::new(),
        }
    }
}

/// The kind of a varied key's distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DistributionKind {
    /// Normal (mean, sd).
    Normal,
    /// Log-normal (median, gsd).
    Lognormal,
    /// Uniform (low, high).
    Uniform,
    /// Triangular (low, mode, high).
    Triangular,
}

impl DistributionKind {
    /// Its name in a scenario.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Normal => "normal",
            Self::Lognormal => "lognormal",
            Self::Uniform => "uniform",
            Self::Triangular => "triangular",
        }
    }
}

/// One varied key: `distribution` is "normal" (mean, sd), "lognormal" (median, gsd),
/// "uniform" (low, high) or "triangular" (low, mode, high); `low` and `high` truncate a normal
/// or log-normal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VarySpec {
    /// A scalar scenario key, as for `--set` (e.g. "ear.c_tm_n_per_m").
    pub key: String,
    /// Its distribution's kind.
    pub distribution: DistributionKind,
    /// Mean (normal), in the key's unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean: Option<f64>,
    /// Standard deviation (normal), in the key's unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sd: Option<f64>,
    /// Median (lognormal), in the key's unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub median: Option<f64>,
    /// Geometric standard deviation (lognormal) \[-\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gsd: Option<f64>,
    /// Lower end (uniform, triangular) or truncation (normal, lognormal).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low: Option<f64>,
    /// Upper end (uniform, triangular) or truncation (normal, lognormal).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub high: Option<f64>,
    /// Mode (triangular).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<f64>,
}

/// A rank (Spearman) correlation between two varied keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorrelationSpec {
    /// One key (of `vary`).
    pub a: String,
    /// The other key.
    pub b: String,
    /// Their rank correlation, in (-1, 1).
    pub rank: f64,
}

/// The per-frequency quantity a calibration fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// |y_s|: forward at the scenario's level \[m\]; implanted |G_act G_io,rev| \[m/N\].
    YSAbsM,
    /// |G_act| = |y_h / F_e| \[m/N\].
    GActAbsMPerN,
    /// |G_F| = |F_dyn / F_e| \[-\].
    GFAbs,
    /// |G_io,rev| = |y_s / y_h| \[-\].
    GIoRevAbs,
    /// Forward: the stapes velocity per ear-canal pressure V_s / P_ec \[(m/s)/Pa\], a
    /// temporal-bone measurement's quantity (magnitude, and phase in degrees with
    /// e^(+i omega t) where the data has `phase_deg`).
    StapesVelocityPerPressureMPerSPerPa,
}

impl Quantity {
    /// An axis label with the unit.
    pub fn label(self) -> &'static str {
        match self {
            Self::YSAbsM => "|y_s| [m, or m/N implanted]",
            Self::GActAbsMPerN => "|G_act| [m/N]",
            Self::GFAbs => "|G_F| [-]",
            Self::GIoRevAbs => "|G_io,rev| [-]",
            Self::StapesVelocityPerPressureMPerSPerPa => "|V_s/P_ec| [(m/s)/Pa]",
        }
    }

    /// The field name of `freq --json`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::YSAbsM => "y_s_abs_m",
            Self::GActAbsMPerN => "g_act_abs_m_per_n",
            Self::GFAbs => "g_f_abs",
            Self::GIoRevAbs => "g_io_rev_abs",
            Self::StapesVelocityPerPressureMPerSPerPa => {
                "stapes_velocity_per_pressure_m_per_s_per_pa"
            }
        }
    }
}

/// A calibration: keys fitted to a measured frequency response.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CalibrateSpec {
    /// The quantity the data measures (a `freq --json` field).
    pub quantity: Quantity,
    /// Band of the data that is fitted \[Hz\].
    pub band_hz: [f64; 2],
    /// Weight of a phase residual in rad against a log-magnitude residual (ln) \[-\].
    pub phase_weight: f64,
    /// Starts of the fit: the given start, then points of a Sobol sample of the bounds.
    pub starts: u64,
    /// Seed of the starts.
    pub seed: u64,
    /// The keys fitted, with their bounds.
    pub keys: Vec<CalibrateKey>,
}

impl Default for CalibrateSpec {
    fn default() -> Self {
        Self {
            quantity: Quantity::GActAbsMPerN,
            band_hz: [100.0, 10_000.0],
            phase_weight: 1.0,
            starts: 8,
            seed: 1,
            keys: Vec::new(),
        }
    }
}

/// One fitted key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrateKey {
    /// A scalar scenario key (e.g. "annular_ligament.stiffness_n_per_m").
    pub key: String,
    /// Lower bound, in the key's unit.
    pub low: f64,
    /// Upper bound, in the key's unit.
    pub high: f64,
    /// Start value (default: the geometric mean of positive bounds, else the midpoint).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
}

/// The design study (`rwsim design`): initial preloads searched per suspension stiffness,
/// against a required lift-off level and a bound on the low-frequency output loss.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DesignSpec {
    /// The initial preloads searched, \[low, high\] \[N\] (log-spaced, `points` of them).
    pub preload_n: [f64; 2],
    /// Grid points of the preload search \[-\] (>= 2).
    pub points: usize,
    /// The suspension stiffnesses compared, one design each, increasing \[N/m\].
    pub suspension_stiffness_n_per_m: Vec<f64>,
    /// L_eq,max must stay at or above this over `analysis.band_hz` \[dB SPL\].
    pub target_db: f64,
    /// Share of the ears that must meet the target (with `[population]`) \[-\], in (0, 1].
    pub coverage: f64,
    /// Also after the RWM's creep under the suspension's held infeed (the relaxed equilibrium).
    pub long_term: bool,
    /// Frequency of the output-loss requirement \[Hz\].
    pub low_freq_hz: f64,
    /// The largest loss of |y_s/F_e| at `low_freq_hz` against the lowest preload searched with
    /// the most compliant suspension compared \[dB\].
    pub max_output_loss_db: f64,
    /// How the surgeon puts the preload on: quickly against the RWM's relaxation (then the
    /// infeed is held and the preload creeps), or relaxed.
    pub implantation: crate::system::PreloadSetup,
}

impl Default for DesignSpec {
    fn default() -> Self {
        Self {
            preload_n: [1e-3, 20e-3],
            points: 40,
            suspension_stiffness_n_per_m: vec![10.0, 1000.0],
            target_db: 115.0,
            coverage: 0.95,
            long_term: true,
            low_freq_hz: 500.0,
            max_output_loss_db: 6.0,
            implantation: crate::system::PreloadSetup::Quick,
        }
    }
}
