//! Protobuf messages to and from the JSON objects the `json` encoding records, through their
//! descriptors (prost-reflect's dynamic messages), so that both encodings read back as the same
//! values under the same names.
//!
//! - Each field is its JSON key by its proto name; a proto3 field that was not sent reads as
//!   its default (0, "", false, []), as the protobuf decoders in Foxglove and Python read it.
//! - `google.protobuf.Timestamp` and `Duration` are `{"sec", "nsec"}` objects, the form of
//!   Foxglove's JSON schemas (`seconds` and `nanos` in protobuf).
//! - An enum is its number; `bytes` a list of byte values; maps are not used.

use prost::Message;
use prost_reflect::{
    DynamicMessage, FieldDescriptor, Kind, MessageDescriptor, ReflectMessage, Value,
};
use serde_json::Value as Json;

/// Whether `m` is a well-known time type carried as `{"sec", "nsec"}`.
fn is_time(m: &MessageDescriptor) -> bool {
    matches!(
        m.full_name(),
        "google.protobuf.Timestamp" | "google.protobuf.Duration"
    )
}

/// The JSON object of the protobuf message `data` of type `desc`.
pub fn to_json(desc: &MessageDescriptor, data: &[u8]) -> Result<Json, String> {
    let m = DynamicMessage::decode(desc.clone(), data)
        .map_err(|e| format!("not a valid {} message: {e}", desc.full_name()))?;
    Ok(message_json(&m))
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

/// The protobuf encoding of the JSON object `v` as a `desc`: every key must be a field of
/// `desc` and every value of the field's type (an error names the key's path).
pub fn from_json(desc: &MessageDescriptor, v: &Json) -> Result<Vec<u8>, String> {
    Ok(message(desc, v, desc.name())?.encode_to_vec())
}

fn message(desc: &MessageDescriptor, v: &Json, path: &str) -> Result<DynamicMessage, String> {
    let Json::Object(o) = v else {
        return Err(format!(
            "{path}: an object expected for {}",
            desc.full_name()
        ));
    };
    let mut m = DynamicMessage::new(desc.clone());
    for (k, x) in o {
        let name = match (is_time(desc), k.as_str()) {
            (true, "sec") => "seconds",
            (true, "nsec") => "nanos",
            (_, k) => k,
        };
        let path = format!("{path}.{k}");
        let f = desc
            .get_field_by_name(name)
            .ok_or_else(|| format!("{path}: not a field of {}", desc.full_name()))?;
        let value = if f.is_list() {
            let Json::Array(items) = x else {
                return Err(format!("{path}: a list expected"));
            };
            let items: Result<Vec<Value>, String> = items
                .iter()
                .enumerate()
                .map(|(i, x)| single(&f, x, &format!("{path}[{i}]")))
                .collect();
            Value::List(items?)
        } else {
            single(&f, x, &path)?
        };
        m.try_set_field(&f, value)
            .map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(m)
}

/// One value of field `f` (an element of it, for a list).
fn single(f: &FieldDescriptor, x: &Json, path: &str) -> Result<Value, String> {
    let bad = || format!("{path}: {x} is not a {:?}", f.kind());
    let int = || x.as_i64().ok_or_else(bad);
    let uint = || x.as_u64().ok_or_else(bad);
    Ok(match f.kind() {
        Kind::Double => Value::F64(x.as_f64().ok_or_else(bad)?),
        Kind::Float => Value::F32(x.as_f64().ok_or_else(bad)? as f32),
        Kind::Int32 | Kind::Sint32 | Kind::Sfixed32 => {
            Value::I32(i32::try_from(int()?).map_err(|_| bad())?)
        }
        Kind::Int64 | Kind::Sint64 | Kind::Sfixed64 => Value::I64(int()?),
        Kind::Uint32 | Kind::Fixed32 => Value::U32(u32::try_from(uint()?).map_err(|_| bad())?),
        Kind::Uint64 | Kind::Fixed64 => Value::U64(uint()?),
        Kind::Bool => Value::Bool(x.as_bool().ok_or_else(bad)?),
        Kind::String => Value::String(x.as_str().ok_or_else(bad)?.to_string()),
        Kind::Enum(_) => Value::EnumNumber(i32::try_from(int()?).map_err(|_| bad())?),
        Kind::Message(m) => Value::Message(message(&m, x, path)?),
        Kind::Bytes => return Err(format!("{path}: bytes fields are not written from JSON")),
    })
}
