//! The interface between a hybrid mechanical system and the time-domain driver.
//!
//! A hybrid system is smooth within a combination of contact modes and has one unilateral
//! contact per [`ContactDef`]. Each contact i has a gap g_i >= 0 and a force lambda_i >= 0 with
//! g_i lambda_i = 0. The driver only ever sees:
//! - the mode-dependent right-hand side and its Jacobian,
//! - per contact, lambda_i (valid in contact; its fall through 0 is a lift-off) and g_i (valid
//!   separated; its fall through 0 is a re-contact),
//! - for a rigid contact, the two bodies (mass, velocity index) for the impact law and the LCP;
//! - `close`, which makes the state consistent with a contact that has just closed.
//!
//! The ear with the FMT implements this in [`crate::system`]; tests implement it for systems
//! with closed-form solutions (a bouncing mass).
use nalgebra::SMatrix;

/// The most contacts a system can have.
pub const MAX_CONTACTS: usize = 2;

/// Contact mode of one unilateral contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Closed: lambda >= 0 (from the constraint or the compliant law), gap 0.
    Contact,
    /// Open: lambda = 0, gap >= 0.
    Separated,
}

impl Mode {
    /// "contact" or "separated".
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Contact => "contact",
            Self::Separated => "separated",
        }
    }
}

/// The modes of all contacts (entries past the system's contact count are unused).
pub type Modes = [Mode; MAX_CONTACTS];

/// How a contact transmits force.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    /// A constraint g = 0 in contact; closing is an impact (Newton's law), then the LCP decides.
    Rigid,
    /// A massless spring-damper with its own compression state; closing is smooth.
    Compliant,
}

/// One body of a contact pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Mass \[kg\].
    pub mass_kg: f64,
    /// Index of its velocity in the state vector.
    pub velocity: usize,
}

/// A unilateral contact between body `a` (pushed forward by lambda) and body `b` (pushed back;
/// `None` for fixed ground), gap g = y_a - y_b in the rigid case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactDef {
    /// Name in events and recordings.
    pub name: &'static str,
    /// Rigid or compliant.
    pub law: Law,
    /// The body pushed in +y.
    pub a: Body,
    /// The body pushed in -y, or fixed ground.
    pub b: Option<Body>,
}

impl ContactDef {
    /// Relative velocity v_a - v_b \[m/s\] (the gap rate of a rigid contact).
    pub fn relative_velocity(&self, x: &[f64]) -> f64 {
        x[self.a.velocity] - self.b.map_or(0.0, |b| x[b.velocity])
    }

    /// Delassus number W = 1/m_a + 1/m_b \[1/kg\] (1/m_a against ground).
    pub fn delassus_per_kg(&self) -> f64 {
        1.0 / self.a.mass_kg + self.b.map_or(0.0, |b| 1.0 / b.mass_kg)
    }
}

/// A piecewise-smooth system with unilateral contacts, integrated by [`crate::transient`].
pub trait Hybrid<const N: usize> {
    /// The contacts (at most [`MAX_CONTACTS`]).
    fn contacts(&self) -> &[ContactDef];
    /// dx/dt at time t in `modes`.
    fn rhs(&self, modes: &Modes, t: f64, x: &[f64], dx: &mut [f64]);
    /// d(dx/dt)/dx at time t in `modes`.
    fn jacobian(&self, modes: &Modes, t: f64, x: &[f64]) -> SMatrix<f64, N, N>;
    /// Force lambda_i of contact i while it is closed \[N\].
    fn contact_force_n(&self, i: usize, modes: &Modes, t: f64, x: &[f64]) -> f64;
    /// Gap g_i of contact i while it is open \[m\].
    fn gap_m(&self, i: usize, x: &[f64]) -> f64;
    /// Makes x consistent with contact i just closed (rigid: g_i = 0 exactly; compliant: the
    /// compression equals the penetration).
    fn close(&self, i: usize, x: &mut [f64; N]);
    /// Absolute tolerance of each state, from the displacement tolerance \[m\].
    fn atol(&self, atol_m: f64) -> [f64; N];
    /// The external input at t (recorded with each sample) \[N\].
    fn input_n(&self, t: f64) -> f64;
    /// Times at which the input is not smooth; the integrator restarts there.
    fn breakpoints_s(&self) -> Vec<f64> {
        Vec::new()
    }
    /// The shortest period of the input \[s\] if it oscillates (a sine: 1/f; a chirp: 1/f of
    /// its highest frequency); the per-segment method choice predicts an implicit method's step
    /// from it ([`crate::transient::stiffness`]).
    fn input_period_s(&self) -> Option<f64> {
        None
    }
    /// Whether the input is smooth between its breakpoints (analytic: a sine, a chirp, a
    /// step), so a higher-order explicit pair keeps its order there; false for a sampled
    /// input, a cubic spline whose third derivative jumps at every sample.
    fn input_smooth(&self) -> bool {
        true
    }
    /// The states that evolve, ascending. The others keep their initial values (their
    /// derivatives are 0 and they enter no other derivative), so the driver integrates only
    /// these: a state layout with optional slots costs nothing when they are unused.
    fn active_states(&self) -> Vec<usize> {
        (0..N).collect()
    }
    /// Why the state x at t lies outside the model's validity (not finite, or beyond what
    /// the geometry allows), if it does; the driver stops there with an error.
    fn invalid(&self, _t: f64, x: &[f64; N]) -> Option<String> {
        x.iter()
            .any(|v| !v.is_finite())
            .then(|| "the state is not finite".to_string())
    }
}
