//! Contact between housing and RWM (Section 6.4): rigid, or through a visco-elastic
//! intermediate layer, lambda = c_il delta + d_il delta' with the compression delta = y_h - y_cf.

/// How the housing meets the membrane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Contact {
    /// Rigid contact: y_h = y_cf while in contact.
    Rigid,
    /// An intermediate layer of stiffness and damping.
    Layer {
        /// Layer stiffness c_il \[N/m\].
        c_il_n_per_m: f64,
        /// Layer damping d_il \[N s/m\].
        d_il_ns_per_m: f64,
    },
}
