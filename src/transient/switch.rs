//! The hybrid state and what happens to it at an event: a lift-off opens the contact; a
//! compliant touch closes it; a rigid re-contact is an impact (Newton's law with restitution
//! e, plastic below `zeno_velocity_m_per_s` or within `zeno_flight_s` of the previous impact)
//! followed by the LCP of size 1, lambda = max(0, -a_free / W), which decides whether contact
//! holds.
use super::{Event, EventKind, Settings};
use crate::contact;
use crate::system::{ContactDef, Hybrid, Law, Mode, Modes, MAX_CONTACTS};

/// The state of the hybrid system between segments: time, continuous state, contact modes
/// and the time of each contact's last impact.
#[derive(Debug, Clone, Copy)]
pub(super) struct HybridState<const N: usize> {
    /// Time \[s\].
    pub(super) t: f64,
    /// The full state vector (SI units per [`crate::system::state`]).
    pub(super) x: [f64; N],
    /// The mode of each contact.
    pub(super) modes: Modes,
    /// Time of the last impact per contact \[s\] (-inf before the first).
    pub(super) last_impact_s: [f64; MAX_CONTACTS],
}

/// The events of one switch, in order (at most two: an impact and the contact it closes).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Switched {
    events: [Option<Event>; 2],
}

impl Switched {
    fn push(&mut self, e: Event) {
        let slot = self.events.iter_mut().find(|s| s.is_none());
        *slot.expect("a switch emits at most two events") = Some(e);
    }

    /// The events, in order.
    pub(super) fn events(&self) -> impl Iterator<Item = &Event> {
        self.events.iter().flatten()
    }
}

/// The velocities of contact `def`'s bodies in `x` \[m/s\] (0 for ground).
pub(super) fn velocities(def: &ContactDef, x: &[f64]) -> [f64; 2] {
    [x[def.a.velocity], def.b.map_or(0.0, |b| x[b.velocity])]
}

impl<const N: usize> HybridState<N> {
    /// At t = 0 in `modes` from `x0`, no impact yet.
    pub(super) fn new(x0: [f64; N], modes: Modes) -> Self {
        Self {
            t: 0.0,
            x: x0,
            modes,
            last_impact_s: [f64::NEG_INFINITY; MAX_CONTACTS],
        }
    }

    /// Applies the event of contact `i` at the current time and state, and returns what
    /// happened.
    pub(super) fn switch(&mut self, sys: &dyn Hybrid<N>, s: &Settings, i: usize) -> Switched {
        let def = sys.contacts()[i];
        let t = self.t;
        let before = velocities(&def, &self.x);
        let mut out = Switched::default();
        let event = |kind, before, after| Event {
            t_s: t,
            kind,
            contact: def.name,
            velocities_before_m_per_s: before,
            velocities_after_m_per_s: after,
        };
        match (self.modes[i], def.law) {
            (Mode::Contact, _) => {
                out.push(event(EventKind::LiftOff, before, before));
                self.modes[i] = Mode::Separated;
            }
            (Mode::Separated, Law::Compliant) => {
                sys.close(i, &mut self.x);
                out.push(event(EventKind::Contact, before, before));
                self.modes[i] = Mode::Contact;
            }
            (Mode::Separated, Law::Rigid) => {
                // Approach speed; bodies already separating take no impulse.
                let approach = -def.relative_velocity(&self.x);
                let chatter = t - self.last_impact_s[i] < s.zeno_flight_s;
                self.last_impact_s[i] = t;
                let e = if approach < s.zeno_velocity_m_per_s || chatter {
                    0.0
                } else {
                    s.restitution
                };
                if approach > 0.0 {
                    self.impact(&def, e);
                }
                sys.close(i, &mut self.x);
                let after = velocities(&def, &self.x);
                out.push(event(EventKind::Impact, before, after));
                // The LCP with the contact open: contact holds if the free relative
                // acceleration would open a negative gap.
                let mut dx = [0.0; N];
                sys.rhs(&self.modes, t, &self.x, &mut dx);
                let a_free = dx[def.a.velocity] - def.b.map_or(0.0, |b| dx[b.velocity]);
                let lam = contact::lcp_force_n(a_free, def.delassus_per_kg());
                if e == 0.0 && lam > 0.0 {
                    // Closed, the two bodies move as one (y_a'' = y_b''), so their relative
                    // velocity must be 0. It is after a plastic impact; it is not when the
                    // event came with the bodies already separating, slower than the free
                    // acceleration lets them part for longer than zeno_flight_s (chatter): the
                    // plastic law then takes that relative velocity out too, momentum kept.
                    // Without it the closed contact's gap drifts (measured 1e-9 m in 40 us).
                    self.impact(&def, 0.0);
                    let closed = velocities(&def, &self.x);
                    out.push(event(EventKind::Contact, after, closed));
                    self.modes[i] = Mode::Contact;
                }
            }
        }
        out
    }

    /// Newton's impact law with restitution `e` on contact `def`'s bodies, momentum kept
    /// ([`contact::impact_velocities`]; against ground v_a -> -e v_a). With e = 0 (plastic)
    /// both move at their common velocity.
    fn impact(&mut self, def: &ContactDef, e: f64) {
        let va = self.x[def.a.velocity];
        match def.b {
            Some(b) => {
                let (va2, vb2) =
                    contact::impact_velocities(def.a.mass_kg, va, b.mass_kg, self.x[b.velocity], e);
                self.x[def.a.velocity] = va2;
                self.x[b.velocity] = vb2;
            }
            None => self.x[def.a.velocity] = -e * va,
        }
    }
}
