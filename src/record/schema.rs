//! The channels of a recording and their JSON schemas: `/state` (the integrated states as
//! deviations, and the absolute positions), `/contact` (per contact: mode, lambda, gap),
//! `/excitation` (F_e), `/events`, `/summary`, and `/log` (the events in words for
//! Foxglove's Log panel, Foxglove's own schema).
use crate::system::{state, TimeModel};
use serde_json::json;

/// Absolute positions on `/state`, beside the state vector's deviations \[m\].
pub const ABSOLUTE_NAMES: [&str; 5] = ["y_mi_m", "y_s_m", "y_cf_m", "y_h_m", "y_sm_m"];

fn number() -> serde_json::Value {
    json!({"type": "number"})
}

fn schema(props: &[(&str, serde_json::Value)]) -> Vec<u8> {
    let p: serde_json::Map<String, serde_json::Value> = props
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    serde_json::to_vec(&json!({"type": "object", "properties": p})).expect("schema encodes")
}

/// The channels of a recording of `tm`.
pub struct Channels {
    /// (topic, schema name, JSON schema) per channel.
    pub defs: Vec<(&'static str, &'static str, Vec<u8>)>,
    /// `/contact` field names per contact: (mode, lambda, gap, in_contact).
    pub contact_keys: Vec<[String; 4]>,
    /// Indices of the states on `/state` (only those the model integrates).
    pub recorded: Vec<usize>,
}

/// The channels of a recording of `tm`.
pub fn channels(tm: &TimeModel) -> Channels {
    let mut state_props: Vec<(&str, serde_json::Value)> = vec![("t_s", number())];
    // Only the states this model integrates (unused optional slots stay out).
    let recorded = tm.active_states();
    state_props.extend(recorded.iter().map(|&i| (state::NAMES[i], number())));
    state_props.extend(ABSOLUTE_NAMES.map(|n| (n, number())));
    let contact_keys: Vec<[String; 4]> = tm
        .contact_defs()
        .iter()
        .map(|c| ["mode", "lambda_n", "gap_m", "in_contact"].map(|k| format!("{}_{k}", c.name)))
        .collect();
    let mut contact_props: Vec<(&str, serde_json::Value)> = vec![("t_s", number())];
    for [mode, lambda, gap, closed] in &contact_keys {
        contact_props.push((mode, json!({"type": "string"})));
        contact_props.push((lambda, number()));
        contact_props.push((gap, number()));
        contact_props.push((closed, number()));
    }
    let defs = vec![
        ("/state", "rwsim.State", schema(&state_props)),
        ("/contact", "rwsim.Contact", schema(&contact_props)),
        (
            "/excitation",
            "rwsim.Excitation",
            schema(&[("t_s", number()), ("fe_n", number())]),
        ),
        (
            "/events",
            "rwsim.Event",
            schema(&[
                ("t_s", number()),
                ("kind", json!({"type": "string"})),
                ("contact", json!({"type": "string"})),
                (
                    "velocities_before_m_per_s",
                    json!({"type": "array", "items": number()}),
                ),
                (
                    "velocities_after_m_per_s",
                    json!({"type": "array", "items": number()}),
                ),
                ("message", json!({"type": "string"})),
            ]),
        ),
        ("/summary", "rwsim.Summary", schema(&[])),
        ("/log", "foxglove.Log", super::log::SCHEMA.to_vec()),
    ];
    Channels {
        defs,
        contact_keys,
        recorded,
    }
}
