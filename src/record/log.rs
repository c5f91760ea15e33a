//! The `/log` channel: every event in words as a `foxglove.Log` message (Foxglove's official
//! JSON schema, `foxglove/Log.json`), so that Foxglove's Log panel lists lift-offs, impacts,
//! contacts, interruptions and errors. `/events` keeps the same events for programs.

use crate::transient::{Event, EventKind};
use serde_json::json;

/// Log levels of `foxglove.LogLevel`.
pub const INFO: u8 = 2;
/// A warning (an interruption).
pub const WARNING: u8 = 3;
/// An error (the run stopped).
pub const ERROR: u8 = 4;

/// The official schema of `foxglove.Log`.
pub const SCHEMA: &[u8] = include_bytes!("foxglove/Log.json");

/// A `foxglove.Log` message at simulated time `t_s` \[s\] (sec and nsec of log time).
pub fn message(t_s: f64, level: u8, name: &str, text: &str) -> serde_json::Value {
    let ns = (t_s.max(0.0) * 1e9).round() as u64;
    json!({
        "timestamp": {"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000},
        "level": level,
        "message": text,
        "name": name,
        "file": "",
        "line": 0,
    })
}

/// An event in words: what happened, where, when, and the velocities of the contact's bodies.
pub fn event_message(e: &Event) -> serde_json::Value {
    let what = match e.kind {
        EventKind::LiftOff => "lift-off",
        EventKind::Contact => "contact",
        EventKind::Impact => "impact",
    };
    let [a, b] = e.velocities_before_m_per_s;
    let [a2, b2] = e.velocities_after_m_per_s;
    let velocities = if e.kind == EventKind::Impact {
        format!("velocities {a:.4e}, {b:.4e} m/s before, {a2:.4e}, {b2:.4e} m/s after")
    } else {
        format!("velocities {a:.4e}, {b:.4e} m/s")
    };
    message(
        e.t_s,
        INFO,
        e.contact,
        &format!(
            "{what} at {} at t = {:.9} s; {velocities}",
            e.contact, e.t_s
        ),
    )
}
