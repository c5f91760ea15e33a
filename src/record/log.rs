//! The `/log` channel: every event in words as a `foxglove.Log` message (Foxglove's official
//! JSON schema, `foxglove/Log.json`), so that Foxglove's Log panel lists lift-offs, impacts,
//! contacts, interruptions and errors. `/events` keeps the same events for programs.

use crate::transient::{Event, EventKind};
/// Log levels of `foxglove.LogLevel`.
pub const INFO: u8 = 2;
/// A warning (an interruption).
pub const WARNING: u8 = 3;
/// An error (the run stopped).
pub const ERROR: u8 = 4;

/// The official schema of `foxglove.Log`.
pub const SCHEMA: &[u8] = include_bytes!("foxglove/Log.json");

/// A `foxglove.Log` message (its fields in the order serde_json writes an object's keys:
/// sorted, as earlier versions wrote it from a `json!` map).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Log<'a> {
    /// The source file (none).
    file: &'static str,
    /// `foxglove.LogLevel`.
    level: u8,
    /// The source line (none).
    line: u32,
    /// The text.
    message: std::borrow::Cow<'a, str>,
    /// Who logs it (the contact of an event, or the program).
    name: &'a str,
    /// When.
    timestamp: Stamp,
}

/// A `foxglove.Log` timestamp: whole seconds and nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
struct Stamp {
    nsec: u64,
    sec: u64,
}

/// A `foxglove.Log` message stamped `log_time_ns` (its sec and nsec).
pub fn message<'a>(
    log_time_ns: u64,
    level: u8,
    name: &'a str,
    text: impl Into<std::borrow::Cow<'a, str>>,
) -> Log<'a> {
    let ns = log_time_ns;
    Log {
        file: "",
        level,
        line: 0,
        message: text.into(),
        name,
        timestamp: Stamp {
            nsec: ns % 1_000_000_000,
            sec: ns / 1_000_000_000,
        },
    }
}

/// An event in words: what happened, where, when, and the velocities of the contact's bodies,
/// stamped `log_time_ns`.
pub fn event_message(e: &Event, log_time_ns: u64) -> Log<'_> {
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
        format!(
            "{what} at {} at t = {:.9} s; {velocities}",
            e.contact, e.t_s
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// The message's JSON is the object Foxglove's schema names, with the keys in the order a
    /// `json!` map writes them.
    #[test]
    fn a_log_message_is_the_json_object_of_its_fields() {
        let ns = 12_345_678_901u64;
        let got =
            serde_json::to_string(&message(ns, WARNING, "rwsim", "a \"quoted\" text")).unwrap();
        let want = json!({
            "timestamp": {"sec": 12, "nsec": 345_678_901},
            "level": 3,
            "message": "a \"quoted\" text",
            "name": "rwsim",
            "file": "",
            "line": 0,
        });
        assert_eq!(got, serde_json::to_string(&want).unwrap());
    }
}
