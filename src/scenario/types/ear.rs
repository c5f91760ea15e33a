//! The model's sections: ear (Table 2), RWM (Table 1), annular ligament, actuator and
//! suspension (Table 3), intermediate layer, forward excitation, niche wall.
use crate::reference::{table1, table2, table3};
use serde::{Deserialize, Serialize};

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
