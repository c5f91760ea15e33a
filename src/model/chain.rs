//! The simplified human ear (Section 4, Table 2): malleus-incus complex, stapes, cochlear fluid,
//! coupled by the hydraulic transmission y_cf = i_h y_s (Eq. 12-13).

use super::annular_ligament::LigamentLaw;
use super::rwm::RwmLaw;
use crate::reference::table2;
use serde::{Deserialize, Serialize};

/// The chain's lumped masses, springs and dampers and the hydraulic ratio (Table 2): read
/// from a scenario's `[ear]` table as they are, checked by the key registry
/// ([`crate::scenario::keys`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Chain {
    /// Malleus-incus mass m_mi \[kg\].
    pub m_mi_kg: f64,
    /// Stapes mass m_s \[kg\].
    pub m_s_kg: f64,
    /// Cochlear fluid mass m_cf \[kg\].
    pub m_cf_kg: f64,
    /// Tympanic membrane stiffness c_tm (mi - ground) \[N/m\].
    pub c_tm_n_per_m: f64,
    /// Tympanic membrane damping d_tm \[N s/m\].
    pub d_tm_ns_per_m: f64,
    /// Incudo-stapedial joint stiffness c_is (mi - stapes) \[N/m\].
    pub c_is_n_per_m: f64,
    /// Incudo-stapedial joint damping d_is \[N s/m\].
    pub d_is_ns_per_m: f64,
    /// Hydraulic transmission ratio i_h = A_ow / A_rw \[-\], > 1.
    pub i_h: f64,
}

impl Default for Chain {
    /// Table 2.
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

/// Parameters of the ear.
#[derive(Debug, Clone, PartialEq)]
pub struct Ear {
    /// The chain's lumped elements.
    pub chain: Chain,
    /// Annular ligament law (stapes - ground).
    pub ligament: LigamentLaw,
    /// Annular ligament damping d_ar \[N s/m\].
    pub d_ar_ns_per_m: f64,
    /// Linear RWM stiffness of the forward model c_rw \[N/m\] (Table 2).
    pub c_rw_forward_n_per_m: f64,
    /// The nonlinear visco-elastic RWM of the implanted model.
    pub rwm: RwmLaw,
}

impl Ear {
    /// Static series stiffness of tympanic membrane and incudo-stapedial joint seen from the
    /// stapes, k_ser = c_tm c_is / (c_tm + c_is) \[N/m\] (the malleus-incus complex is massless
    /// statically, so y_mi = c_is y_s / (c_tm + c_is)).
    pub fn series_stiffness_n_per_m(&self) -> f64 {
        self.chain.c_tm_n_per_m * self.chain.c_is_n_per_m
            / (self.chain.c_tm_n_per_m + self.chain.c_is_n_per_m)
    }

    /// Static malleus-incus displacement for a stapes displacement y_s \[m\].
    pub fn static_mi_displacement_m(&self, y_s_m: f64) -> f64 {
        self.chain.c_is_n_per_m * y_s_m / (self.chain.c_tm_n_per_m + self.chain.c_is_n_per_m)
    }

    /// Mass of fluid plus stapes on the fluid coordinate: M_cf = m_cf + m_s / i_h^2 \[kg\].
    pub fn fluid_coordinate_mass_kg(&self) -> f64 {
        self.chain.m_cf_kg + self.chain.m_s_kg / (self.chain.i_h * self.chain.i_h)
    }
}
