//! Layout of the time-domain state vector.
//!
//! Displacements are stored as deviations from the preloaded equilibrium (u = y - y_eq), so the
//! small vibrations are resolved by the absolute tolerances independently of the static offsets.
//! The RWM's Maxwell branch q and the compressions of the compliant contacts are stored as is.

/// Malleus-incus deviation u_mi \[m\].
pub const MI: usize = 0;
/// Malleus-incus velocity \[m/s\].
pub const V_MI: usize = 1;
/// Fluid deviation u_cf \[m\].
pub const CF: usize = 2;
/// Fluid velocity \[m/s\].
pub const V_CF: usize = 3;
/// Housing deviation u_h \[m\].
pub const H: usize = 4;
/// Housing velocity \[m/s\].
pub const V_H: usize = 5;
/// Seismic-mass deviation u_sm \[m\].
pub const SM: usize = 6;
/// Seismic-mass velocity \[m/s\].
pub const V_SM: usize = 7;
/// RWM Maxwell-branch force q \[N\] (unscaled by s).
pub const Q: usize = 8;
/// Compression delta of the compliant RWM layer \[m\] (absolute; 0 for rigid contact).
pub const D_RW: usize = 9;
/// Compression delta_w of the niche-wall stop \[m\] (absolute; 0 without a stop).
pub const D_W: usize = 10;
/// Long-term RWM Maxwell branches q_1, q_2 \[N\] (unscaled by s; 0 when not used).
pub const QL: [usize; 2] = [11, 12];
/// Number of states.
pub const N: usize = 13;

/// Names of the states, for recordings.
pub const NAMES: [&str; N] = [
    "u_mi_m",
    "v_mi_m_per_s",
    "u_cf_m",
    "v_cf_m_per_s",
    "u_h_m",
    "v_h_m_per_s",
    "u_sm_m",
    "v_sm_m_per_s",
    "q_rwm_n",
    "delta_rwm_m",
    "delta_wall_m",
    "q_long1_n",
    "q_long2_n",
];
