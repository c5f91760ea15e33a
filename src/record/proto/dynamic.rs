//! Protobuf messages read back as the JSON objects the `json` encoding records, through the
//! recording's own descriptors (prost-reflect's dynamic messages), so that both encodings read
//! back as the same values under the same names.
//!
//! - Each field is its JSON key by its proto name; a proto3 field that was not sent reads as
//!   its default (0, "", false, []), as the protobuf decoders in Foxglove and Python read it.
//! - `google.protobuf.Timestamp` and `Duration` are `{"sec", "nsec"}` objects, the form of
//!   Foxglove's JSON schemas (`seconds` and `nanos` in protobuf).
//! - An enum is its number; `bytes` a list of byte values; maps are not used.

use prost_reflect::{DynamicMessage, MessageDescriptor, ReflectMessage, Value};
use serde_json::Value as Json;

/// Whether `m` is a well-known time type carried as `{"sec", "nsec"}`.
fn is_time(m: &MessageDescriptor) -> bool {
    matches!(
        m.full_name(),
        "google.protobuf.Timestamp" | "google.protobuf.Duration"
    )
}

/// The JSON object of the protobuf message `data` of type `desc`.
pub fn to_json(desc: &MessageDescriptor, data: &[u8]) -> Result<Json, prost::DecodeError> {
    Ok(message_json(&DynamicMessage::decode(desc.clone(), data)?))
}

fn message_json(m: &DynamicMessage) -> Json {
    let d = m.descriptor();
    if is_time(&d) {
        let field = |n: &str| {
            d.get_field_by_name(n)
                .map_or(Json::Null, |f| value_json(&m.get_field(&f)))
        };
        return serde_json::json!({"sec": field("seconds"), "nsec": field("nanos")});
    }
    let o = d
        .fields()
        .map(|f| (f.name().to_string(), value_json(&m.get_field(&f))))
        .collect();
    Json::Object(o)
}

fn value_json(v: &Value) -> Json {
    match v {
        Value::Bool(b) => Json::Bool(*b),
        Value::I32(x) | Value::EnumNumber(x) => Json::from(*x),
        Value::I64(x) => Json::from(*x),
        Value::U32(x) => Json::from(*x),
        Value::U64(x) => Json::from(*x),
        Value::F32(x) => Json::from(f64::from(*x)),
        Value::F64(x) => Json::from(*x),
        Value::String(s) => Json::String(s.clone()),
        Value::Bytes(b) => Json::Array(b.iter().map(|x| Json::from(*x)).collect()),
        Value::Message(m) => message_json(m),
        Value::List(l) => Json::Array(l.iter().map(value_json).collect()),
        Value::Map(_) => Json::Null,
    }
}
