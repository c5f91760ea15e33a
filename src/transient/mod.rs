//! The time-domain driver: integrates a [`Hybrid`] system with an implicit diffsol method (BDF,
//! ESDIRK 3(4), TR-BDF2), the explicit Tsitouras 5(4) or Verner 6(5) on the stack ([`rk`]), or
//! per segment the explicit one where the segment is not stiff and an implicit one where it is
//! ([`stiffness`]), one integration segment per combination of
//! contact modes, and switches modes at located events.
//!
//! Per contact i the root function is lambda_i(t) while closed (a lift-off is lambda_i falling
//! through 0) and the gap g_i(t) while open (a re-contact is g_i falling through 0).
//! - Rigid re-contact: the impact law ([`crate::contact::impact_velocities`], restitution e)
//!   sets the velocities, then the LCP ([`crate::contact::lcp_force_n`]) decides whether
//!   contact holds. An impact slower than `zeno_velocity_m_per_s`, or sooner than
//!   `zeno_flight_s` after the previous one, is plastic, so accumulating impacts (Zeno) and
//!   chatter end in contact.
//! - Compliant re-contact: the compression takes the penetration; the force starts at 0.
//!
//! Events are located on each accepted step's interpolant ([`locate`]), which also finds the
//! grazes a step passes over. Samples are interpolated at fixed times. The driver knows nothing
//! of files: it hands samples and events to an [`Observer`], which can also stop the run
//! ([`Observer::keep_going`]).
//!
//! Where things are: the segment loop in [`driver`], the integrators behind one trait in
//! [`stepper`], the explicit core in [`rk`], event location in [`locate`], the hybrid state and
//! what happens to it at an event (impact law, LCP) in [`switch`], the observer types in
//! [`observer`], the per-segment method choice in [`stiffness`] and [`method`].
mod driver;
pub mod locate;
mod method;
mod observer;
pub mod rk;
mod settings;
mod stepper;
pub mod stiffness;
mod switch;

pub use driver::{simulate, simulate_from};
pub use locate::EVENT_TIME_TOL_S;
pub use method::{Choice, Explicit, Implicit, Method, Segment, VERN6_MAX_RTOL};
pub use observer::{Capture, ContactSample, Event, EventKind, Observer, Sample, Tee};
pub use settings::{Settings, Sparse, Stats, TransientError, WorkLimits};
