//! # rwsim
//!
//! A simulator of the human middle ear reconstructed with a round-window Floating Mass
//! Transducer (FMT), after Heckeler & Eiber, "Mechanical aspects of the round window
//! stimulation", Procedia IUTAM 24 (2017) 15-29. SI units throughout (m, kg, s, N).
//!
//! ## Data flow
//! ```text
//! scenario (TOML) -> validated Model -> statics (equilibrium under preload)
//!                                    -> linear (G_act, G_F, G_io,rev, L_eq,max, resonances)
//!                                    -> system (nonlinear equations, Jacobian) + contact (LCP, impact)
//!                                       -> transient (diffsol driver) -> observers (record: MCAP)
//!                                    -> analysis (jobs `freq`, `run`, `liftoff`, `creep`, `check`)
//!                                       -> report (table, CSV, SVG/PNG, figures, progress)
//! measurements (CSV) -> measure (Kelvin fit, rigid-body reconstruction) -> report
//! ```
//! One direction only: a law never knows about a solver; the solver never knows about MCAP
//! (recorders are [`transient::Observer`]s); reports never compute physics.
//!
//! ## Where to start reading
//! - [`reference`](mod@reference): the paper's Tables 1-3, the single home of its numbers.
//! - [`model`]: one file per law or body ([`model::rwm`], [`model::annular_ligament`], ...).
//! - [`statics`]: the nonlinear equilibrium under the preload.
//! - [`linear`]: linearization and the transfer functions.
//! - [`scenario`]: the TOML input, its defaults and its validation.
//! - [`analysis::freq`]: the frequency-domain job behind `rwsim freq`.
//! - [`analysis::liftoff`], [`analysis::creep`], [`analysis::distortion`], [`analysis::check`]:
//!   the analyses built on the engine; [`linear::state_space`] linearizes about any state.
//! - [`measure`]: evaluation of indentation records and point motions.
//! - [`population`], [`calibrate`]: studies over many ears, and the model fitted to a
//!   measured one.
//! - [`audio`], [`analysis::audio`]: real sound through the implant (a WAV file as the
//!   excitation, the equivalent drive, distortion per third octave, the lift-off level of a
//!   sound).
//! - [`system`], [`contact`], [`excitation`], [`transient`], [`record`]: the time-domain engine
//!   behind `rwsim run` ([`system::hybrid`] is the interface between a system and the driver).
//!
//! ## Glossary: paper symbol -> code
//! | paper | meaning | code |
//! |---|---|---|
//! | y_mi, y_s, y_cf, y_h, y_sm | displacements of malleus-incus, stapes, fluid, housing, seismic mass | `y_mi_m`, `y_s_m`, `y_cf_m`, `y_h_m`, ... |
//! | i_h | hydraulic ratio A_ow/A_rw (Eq. 12) | [`model::Ear::i_h`] |
//! | c1, c2, d2, tau | Kelvin parameters (Table 1, Eq. 4-7) | [`model::kelvin::Kelvin`], [`model::RwmLaw`] |
//! | s | pressure-load factor of the RWM (12) | [`model::RwmLaw::load_factor`] |
//! | c_rw,t, c_ar,t | tangent stiffnesses at the equilibrium | [`statics::Equilibrium`] |
//! | c_su, d_su, l_c | suspension (Eq. 21) | [`model::Suspension`], [`model::suspension`] |
//! | c_il, d_il | intermediate layer | [`model::Contact::Layer`] |
//! | lambda, g | contact force and gap (Eq. 1-2) | [`transient::ContactSample`] |
//! | s0 | suspension infeed | [`system::TimeModel::infeed_m`] |
//! | F_p | preload | `preload_n` |
//! | G_act, G_F, G_io,rev | transfer functions (Eq. 20, 23, 25) | [`linear::Response`] |
//! | y_s,n | normal stapes motion at 60 dB SPL | [`analysis::freq::normal_stapes_amplitude_m`] |
//! | L_eq, F_e,ad, L_eq,max | Eq. 14, 24, 26 | [`linear::level`] |
#![warn(missing_docs)]
/// The built-in scenario of `rwsim run` without arguments (a copy of `scenarios/liftoff.toml`).
pub const DEFAULT_RUN_SCENARIO: &str = include_str!("../scenarios/liftoff.toml");

/// The scenarios `rwsim check` checks without an argument: (name, text).
pub const CHECK_SCENARIOS: [(&str, &str); 3] = [
    (
        "scenarios/liftoff.toml",
        include_str!("../scenarios/liftoff.toml"),
    ),
    (
        "scenarios/hammering.toml",
        include_str!("../scenarios/hammering.toml"),
    ),
    (
        "scenarios/creep.toml",
        include_str!("../scenarios/creep.toml"),
    ),
];

pub mod analysis;
pub mod audio;
pub mod calibrate;
pub mod contact;
pub mod design;
pub mod excitation;
pub mod failure;
pub mod files;
pub mod interrupt;
pub mod linear;
pub mod math;
pub mod measure;
pub mod model;
pub mod population;
pub mod record;
pub mod reference;
pub mod report;
pub mod scenario;
pub mod statics;
pub mod study;
pub mod system;
pub mod transient;
