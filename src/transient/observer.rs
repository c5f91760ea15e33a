//! What the driver hands out: samples and events, to [`Observer`]s chosen by the caller (the
//! MCAP recorder, summaries, progress bars, in-memory capture), after argmin's observers.
use crate::system::{Mode, MAX_CONTACTS};

/// One contact at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSample {
    /// Contact name.
    pub name: &'static str,
    /// Mode.
    pub mode: Mode,
    /// Contact force lambda \[N\] (0 when open).
    pub lambda_n: f64,
    /// Gap g \[m\] (0 when closed).
    pub gap_m: f64,
}

/// One recorded instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize> {
    /// Time \[s\].
    pub t_s: f64,
    /// State vector (layout in [`crate::system::state`] for the ear).
    pub x: [f64; N],
    /// External input (the actuator force F_e) \[N\].
    pub input_n: f64,
    /// Per contact (the first `n_contacts` entries are valid).
    pub contacts: [ContactSample; MAX_CONTACTS],
    /// Number of contacts.
    pub n_contacts: usize,
    /// Index k of a fixed-time sample (t = k sample_dt); `None` for a sample at an event.
    pub grid_index: Option<u64>,
}

impl<const N: usize> Sample<N> {
    /// The valid contact entries.
    pub fn contacts(&self) -> &[ContactSample] {
        &self.contacts[..self.n_contacts]
    }
}

/// Kinds of contact events.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// lambda fell through 0: the contact opens.
    LiftOff,
    /// The contact is closed (after an impact, a compliant touch, or at the start).
    Contact,
    /// A rigid gap closed with the bodies approaching (velocities jump).
    Impact,
}

/// A located event.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Event {
    /// Time \[s\].
    pub t_s: f64,
    /// What happened.
    pub kind: EventKind,
    /// Which contact.
    pub contact: &'static str,
    /// Velocities of the contact's bodies a and b before \[m/s\] (0 for ground).
    pub velocities_before_m_per_s: [f64; 2],
    /// Velocities after \[m/s\].
    pub velocities_after_m_per_s: [f64; 2],
}

/// Receives the trajectory.
pub trait Observer<const N: usize> {
    /// A sample at a fixed sampling time or at an event.
    fn sample(&mut self, s: &Sample<N>);
    /// An event.
    fn event(&mut self, e: &Event);
    /// Asked after every step; `false` stops the run with [`TransientError::Interrupted`].
    fn keep_going(&mut self) -> bool {
        true
    }
    /// The state at a breakpoint of the system ([`Hybrid::breakpoints_s`]), where the
    /// integration stops exactly (used for probes); not a recorded sample.
    fn breakpoint(&mut self, _s: &Sample<N>) {}
}

/// Keeps everything in memory (for tests and analyses).
#[derive(Debug, Clone)]
pub struct Capture<const N: usize> {
    /// Samples in time order.
    pub samples: Vec<Sample<N>>,
    /// Events in time order.
    pub events: Vec<Event>,
}

impl<const N: usize> Default for Capture<N> {
    fn default() -> Self {
        Self {
            samples: Vec::new(),
            events: Vec::new(),
        }
    }
}

impl<const N: usize> Observer<N> for Capture<N> {
    fn sample(&mut self, s: &Sample<N>) {
        self.samples.push(*s);
    }
    fn event(&mut self, e: &Event) {
        self.events.push(*e);
    }
}

/// Passes everything to several observers, in order.
pub struct Tee<'a, const N: usize>(pub Vec<&'a mut dyn Observer<N>>);

impl<const N: usize> Observer<N> for Tee<'_, N> {
    fn sample(&mut self, s: &Sample<N>) {
        for o in self.0.iter_mut() {
            o.sample(s);
        }
    }
    fn event(&mut self, e: &Event) {
        for o in self.0.iter_mut() {
            o.event(e);
        }
    }
    fn keep_going(&mut self) -> bool {
        self.0.iter_mut().all(|o| o.keep_going())
    }
    fn breakpoint(&mut self, s: &Sample<N>) {
        for o in self.0.iter_mut() {
            o.breakpoint(s);
        }
    }
}
