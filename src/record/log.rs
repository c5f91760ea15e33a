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

/// A `foxglove.Log` message stamped `log_time_ns` (its sec and nsec).
pub fn message(log_time_ns: u64, level: u8, name: &str, text: &str) -> serde_json::Value {
    let ns = log_time_ns;
    json!({
        "timestamp": {"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000},
        "level": level,
        "message": text,
        "name": name,
        "file": "",
        "line": 0,
    })
}

/// An event in words: what happened, where, when, and the velocities of the contact's bodies,
/// stamped `log_time_ns`.
pub fn event_message(e: &Event, log_time_ns: u64) -> serde_json::Value {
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
        log_time_ns,
        INFO,
        e.contact,
        &format!(
            "{what} at {} at t = {:.9} s; {velocities}",
            e.contact, e.t_s
        ),
    )
}
