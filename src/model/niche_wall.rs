//! The bony niche wall as a stop behind the housing (time domain only).
//!
//! The wall sits at y_w = y_h,eq - clearance. Its penetration is p = y_w - y_h; the contact is a
//! massless Kelvin-Voigt element with its own compression delta >= 0 (docs/MODEL.md, "The time domain", the same
//! law as the compliant layer): in contact delta = p and the force on the housing is
//! lambda_w = c_w delta + d_w delta' (pushing it towards the RWM); separated, lambda_w = 0 and
//! the wall surface recovers, delta' = -(c_w / d_w) delta; the gap is g = delta - p.

/// A compliant stop behind the housing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NicheWall {
    /// Clearance between the housing at equilibrium and the wall \[m\] (> 0).
    pub clearance_m: f64,
    /// Contact stiffness c_w \[N/m\].
    pub c_w_n_per_m: f64,
    /// Contact damping d_w \[N s/m\].
    pub d_w_ns_per_m: f64,
}
