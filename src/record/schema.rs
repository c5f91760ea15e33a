//! The channels of a recording and their JSON schemas: `/state` (the integrated states as
//! deviations, and the absolute positions), `/contact` (per contact: mode, lambda, gap),
//! `/excitation` (F_e), `/events`, `/summary`, and `/log` (the events in words for
//! Foxglove's Log panel, Foxglove's own schema). The dense channels (`/state`, `/contact`,
//! `/excitation`) are declared once as flat messages ([`FlatSchema`]), from which both their
//! protobuf descriptor and their JSON schema come; their field numbers are fixed per quantity.
use super::proto::flat::{Field, FlatSchema, Kind};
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
    number(TIME)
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

/// One channel of a recording.
pub struct ChannelDef {
    /// Topic.
    pub topic: &'static str,
    /// Schema name (also the protobuf message's full name).
    pub schema_name: &'static str,
    /// The JSON schema (the `json` encoding).
    pub json_schema: Vec<u8>,
    /// The protobuf message (the `protobuf` encoding of a dense channel); None: JSON in both.
    pub flat: Option<FlatSchema>,
}

/// The channels of a recording of `tm`.
pub struct Channels {
    /// The channels.
    pub defs: Vec<ChannelDef>,
    /// Indices of the states on `/state`.
    pub recorded: Vec<usize>,
}

/// Field number of `t_s` in every flat message.
pub const T_NUMBER: u32 = 1;

/// Field number of state `i` (of [`state::NAMES`]) on `/state`: 2 + i.
pub fn state_number(i: usize) -> u32 {
    2 + i as u32
}

/// Field number of absolute position `j` (of [`ABSOLUTE_NAMES`]) on `/state`: 20 + j.
pub fn absolute_number(j: usize) -> u32 {
    20 + j as u32
}

/// Field number of the `k`-th field (mode, lambda, gap, in_contact) of contact `c` on
/// `/contact`: 2 + 4 c + k.
pub fn contact_number(c: usize, k: usize) -> u32 {
    2 + 4 * c as u32 + k as u32
}

/// Field number of `fe_n` on `/excitation`.
pub const FE_NUMBER: u32 = 2;

/// The values of a contact's mode field.
const MODES: [&str; 2] = ["contact", "separated"];

fn double(name: &str, number: u32, description: String) -> Field {
    Field {
        name: name.to_string(),
        number,
        kind: Kind::Double,
        description,
    }
}

pub(super) const TIME: &str = "simulated time from the start of the run [s] (log_time is this plus the recording's start time)";

/// The JSON schema of a flat message: every field required, a number or (a contact's mode)
/// one of [`MODES`].
fn json_schema(s: &FlatSchema) -> Vec<u8> {
    let props: Vec<(&str, serde_json::Value)> = s
        .fields
        .iter()
        .map(|f| {
            let v = match f.kind {
                Kind::Double => number(&f.description),
                Kind::String => {
                    json!({"type": "string", "enum": MODES, "description": f.description})
                }
            };
            (f.name.as_str(), v)
        })
        .collect();
    schema(&s.description, &props)
}

/// The flat channel `topic` of `s`.
pub(super) fn flat_channel(
    topic: &'static str,
    schema_name: &'static str,
    s: FlatSchema,
) -> ChannelDef {
    ChannelDef {
        topic,
        schema_name,
        json_schema: json_schema(&s),
        flat: Some(s),
    }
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
    let excitation = FlatSchema {
        name: "Excitation",
        description: "the actuator force".into(),
        fields: vec![
            double("t_s", T_NUMBER, TIME.into()),
            double("fe_n", FE_NUMBER, "actuator force F_e [N]".into()),
        ],
    };
    let defs = vec![
        flat_channel("/state", "rwsim.State", state_schema(&recorded)),
        flat_channel(
            "/contact",
            "rwsim.Contact",
            contact_schema(tm, &contact_keys),
        ),
        flat_channel("/excitation", "rwsim.Excitation", excitation),
        ChannelDef {
            topic: "/events",
            schema_name: "rwsim.Event",
            json_schema: event_schema(),
            flat: None,
        },
        ChannelDef {
            topic: "/log",
            schema_name: "foxglove.Log",
            json_schema: super::log::SCHEMA.to_vec(),
            flat: None,
        },
    ];
    Channels { defs, recorded }
}

/// `/state`: time, the `recorded` states, the absolute positions.
fn state_schema(recorded: &[usize]) -> FlatSchema {
    let mut fields = vec![double("t_s", T_NUMBER, TIME.into())];
    fields.extend(recorded.iter().map(|&i| {
        double(
            state::NAMES[i],
            state_number(i),
            STATE_DESCRIPTIONS[i].into(),
        )
    }));
    fields.extend(
        ABSOLUTE_NAMES
            .iter()
            .zip(ABSOLUTE_DESCRIPTIONS)
            .enumerate()
            .map(|(j, (n, d))| double(n, absolute_number(j), d.into())),
    );
    FlatSchema {
        name: "State",
        description:
            "the integrated state (deviations from the preloaded equilibrium) and the absolute positions"
                .into(),
        fields,
    }
}

/// `/contact`: time, and per contact its mode, force, gap and closed flag (named by `keys`).
fn contact_schema(tm: &TimeModel, keys: &[[String; 4]]) -> FlatSchema {
    let mut fields = vec![double("t_s", T_NUMBER, TIME.into())];
    for (c, ([mode, lambda, gap, closed], def)) in keys.iter().zip(tm.contact_defs()).enumerate() {
        let n = def.name;
        fields.push(Field {
            name: mode.clone(),
            number: contact_number(c, 0),
            kind: Kind::String,
            description: format!("mode of the {n} contact: contact (closed) or separated (open)"),
        });
        fields.push(double(
            lambda,
            contact_number(c, 1),
            format!("{n} contact force lambda [N] (0 while separated)"),
        ));
        fields.push(double(
            gap,
            contact_number(c, 2),
            format!("{n} gap [m]: how far apart the surfaces are (0 while in contact)"),
        ));
        fields.push(double(
            closed,
            contact_number(c, 3),
            format!(
                "1 while the {n} contact is closed, 0 while open (for plots and state transitions)"
            ),
        ));
    }
    FlatSchema {
        name: "Contact",
        description: "per contact: mode, force and gap".into(),
        fields,
    }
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
