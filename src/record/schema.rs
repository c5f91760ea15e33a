//! The channels of a recording and their JSON schemas: `/state` (the integrated states as
//! deviations, and the absolute positions), `/contact` (per contact: mode, lambda, gap),
//! `/excitation` (F_e), `/events`, `/summary`, and `/log` (the events in words for
//! Foxglove's Log panel, Foxglove's own schema).
use crate::system::{state, TimeModel};
use serde_json::json;

/// Absolute positions on `/state`, beside the state vector's deviations \[m\].
pub const ABSOLUTE_NAMES: [&str; 5] = ["y_mi_m", "y_s_m", "y_cf_m", "y_h_m", "y_sm_m"];

/// Meaning and unit of each state on `/state` (the order of [`state::NAMES`]).
pub const STATE_DESCRIPTIONS: [&str; state::N] = [
    "malleus-incus displacement from the preloaded equilibrium [m]",
    "malleus-incus velocity [m/s]",
    "RWM (cochlear fluid) displacement from the equilibrium [m]",
    "RWM (cochlear fluid) velocity [m/s]",
    "FMT housing displacement from the equilibrium [m]",
    "FMT housing velocity [m/s]",
    "seismic-mass displacement from the equilibrium [m]",
    "seismic-mass velocity [m/s]",
    "force of the RWM's Maxwell branch [N]",
    "compression of the compliant RWM layer [m] (absolute)",
    "compression of the niche-wall stop [m] (absolute)",
    "force of the first long-term RWM branch [N]",
    "force of the second long-term RWM branch [N]",
];

/// Meaning of the absolute positions on `/state` (the order of [`ABSOLUTE_NAMES`]).
const ABSOLUTE_DESCRIPTIONS: [&str; 5] = [
    "absolute malleus-incus position y_mi (equilibrium + deviation) [m]",
    "absolute stapes position y_s [m] (from the fluid: y_cf / i_h)",
    "absolute RWM (cochlear fluid) position y_cf [m]",
    "absolute FMT housing position y_h [m]",
    "absolute seismic-mass position y_sm [m]",
];

fn typed(t: &str, description: &str) -> serde_json::Value {
    json!({"type": t, "description": description})
}

fn number(description: &str) -> serde_json::Value {
    typed("number", description)
}

fn time() -> serde_json::Value {
    number("simulated time from the start of the run [s] (log_time is this plus the recording's start time)")
}

/// An object schema whose properties are all required but those in `optional`.
fn schema_with(
    description: &str,
    props: &[(&str, serde_json::Value)],
    optional: &[&str],
) -> Vec<u8> {
    let p: serde_json::Map<String, serde_json::Value> = props
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    let required: Vec<&str> = props
        .iter()
        .map(|(k, _)| *k)
        .filter(|k| !optional.contains(k))
        .collect();
    serde_json::to_vec(&json!({
        "type": "object",
        "description": description,
        "properties": p,
        "required": required,
    }))
    .expect("schema encodes")
}

/// An object schema whose properties are all required.
fn schema(description: &str, props: &[(&str, serde_json::Value)]) -> Vec<u8> {
    schema_with(description, props, &[])
}

/// The velocities of an event's two bodies.
fn velocity_pair(when: &str) -> serde_json::Value {
    json!({
        "type": "array",
        "items": {"type": "number"},
        "minItems": 2,
        "maxItems": 2,
        "description": format!(
            "velocities [m/s] {when} the event of the contact's two bodies [a, b], a pushed in +y: rwm = [RWM fluid, FMT housing], niche_wall = [FMT housing, ground (0)]; absent for error and interrupted"
        ),
    })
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
    // Only the states this model integrates (unused optional slots stay out).
    let recorded = tm.active_states();
    let contact_keys: Vec<[String; 4]> = tm
        .contact_defs()
        .iter()
        .map(|c| ["mode", "lambda_n", "gap_m", "in_contact"].map(|k| format!("{}_{k}", c.name)))
        .collect();
    let defs = vec![
        (
            "/state",
            "rwsim.State",
            schema("the integrated state (deviations from the preloaded equilibrium) and the absolute positions", &state_properties(&recorded)),
        ),
        (
            "/contact",
            "rwsim.Contact",
            schema(
                "per contact: mode, force and gap",
                &contact_properties(tm, &contact_keys),
            ),
        ),
        (
            "/excitation",
            "rwsim.Excitation",
            schema(
                "the actuator force",
                &[("t_s", time()), ("fe_n", number("actuator force F_e [N]"))],
            ),
        ),
        ("/events", "rwsim.Event", event_schema()),
        ("/log", "foxglove.Log", super::log::SCHEMA.to_vec()),
    ];
    Channels {
        defs,
        contact_keys,
        recorded,
    }
}

/// The fields of `/state`: time, the `recorded` states, the absolute positions.
fn state_properties(recorded: &[usize]) -> Vec<(&'static str, serde_json::Value)> {
    let mut props: Vec<(&str, serde_json::Value)> = vec![("t_s", time())];
    props.extend(
        recorded
            .iter()
            .map(|&i| (state::NAMES[i], number(STATE_DESCRIPTIONS[i]))),
    );
    props.extend(
        ABSOLUTE_NAMES
            .iter()
            .zip(ABSOLUTE_DESCRIPTIONS)
            .map(|(n, d)| (*n, number(d))),
    );
    props
}

/// The fields of `/contact`: time, and per contact its mode, force, gap and closed flag
/// (named by `keys`).
fn contact_properties<'a>(
    tm: &TimeModel,
    keys: &'a [[String; 4]],
) -> Vec<(&'a str, serde_json::Value)> {
    let mut props: Vec<(&str, serde_json::Value)> = vec![("t_s", time())];
    for ([mode, lambda, gap, closed], c) in keys.iter().zip(tm.contact_defs()) {
        let n = c.name;
        props.push((
            mode,
            json!({"type": "string", "enum": ["contact", "separated"], "description": format!("mode of the {n} contact: contact (closed) or separated (open)")}),
        ));
        props.push((
            lambda,
            number(&format!("{n} contact force lambda [N] (0 while separated)")),
        ));
        props.push((
            gap,
            number(&format!(
                "{n} gap [m]: how far apart the surfaces are (0 while in contact)"
            )),
        ));
        props.push((
            closed,
            number(&format!(
                "1 while the {n} contact is closed, 0 while open (for plots and state transitions)"
            )),
        ));
    }
    props
}

/// The schema of `/events`.
fn event_schema() -> Vec<u8> {
    schema_with(
        "a contact event, located in time (lift-off, contact, impact; error and interrupted end a run early)",
        &[
            ("t_s", time()),
            (
                "kind",
                json!({"type": "string", "enum": ["lift_off", "contact", "impact", "error", "interrupted", "recovered"], "description": "what happened: lift_off (the contact force fell through 0), contact (the contact closed), impact (a rigid gap closed with the bodies approaching), error (the run failed: see message), interrupted (stopped by the user), recovered (rwsim recover rebuilt a damaged recording up to here: see message)"}),
            ),
            (
                "contact",
                typed("string", "the contact (rwm, niche_wall), empty for error and interrupted"),
            ),
            ("velocities_before_m_per_s", velocity_pair("before")),
            ("velocities_after_m_per_s", velocity_pair("after")),
            ("message", typed("string", "what happened, in words (error and interrupted only)")),
        ],
        &["velocities_before_m_per_s", "velocities_after_m_per_s", "message"],
    )
}
