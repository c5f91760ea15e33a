//! The Floating Mass Transducer as a two-mass oscillator (Section 5.2, Fig. 9a, Table 3).
//!
//! Housing y_h and seismic mass y_sm, coupled by the inner spring-damper
//! F_i = c_i (y_sm - y_h) + d_i (y_sm' - y_h'); the transducer force F_e acts +F_e on the
//! seismic mass and -F_e on the housing; F_e = k_UF U for a drive voltage U.

use crate::reference::table3;
use serde::{Deserialize, Serialize};

/// Parameters of the actuator (Table 3): read from a scenario's `[actuator]` table as they
/// are, checked by the key registry ([`crate::scenario::keys`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Actuator {
    /// Housing mass m_h \[kg\].
    pub m_h_kg: f64,
    /// Seismic mass m_sm \[kg\].
    pub m_sm_kg: f64,
    /// Inner stiffness c_i \[N/m\].
    pub c_i_n_per_m: f64,
    /// Inner damping d_i \[N s/m\].
    pub d_i_ns_per_m: f64,
    /// Transducer constant k_UF \[N/V\].
    pub k_uf_n_per_v: f64,
}

impl Default for Actuator {
    /// Table 3.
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

impl Actuator {
    /// Undamped antiresonant-mode frequency of the free actuator (housing against seismic mass):
    /// f2 = sqrt(c_i (1/m_h + 1/m_sm)) / (2 pi) \[Hz\].
    pub fn free_inner_frequency_hz(&self) -> f64 {
        (self.c_i_n_per_m * (1.0 / self.m_h_kg + 1.0 / self.m_sm_kg)).sqrt()
            / (2.0 * std::f64::consts::PI)
    }
}
