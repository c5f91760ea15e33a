//! The `/summary` message, written once at the end of a recording. Its shape depends on how
//! the run ended and on the job, so each shape has its own schema name: `rwsim.RunSummary`
//! (the result of `rwsim run`, [`crate::analysis::run::RunCase`]), `rwsim.CreepSummary`
//! (`rwsim creep`, [`crate::analysis::creep::CreepCase`]), `rwsim.InterruptedSummary` and
//! `rwsim.FailedSummary`. The schemas are generated from the result types, with their doc
//! comments as `description`s (units in brackets) and every field that is always present in
//! `required`; an absent value is left out, never written as null.
//!
//! The schemas are plain JSON Schema (draft 7) without `$ref`, null types or formats, which is
//! what Foxglove's schema parser takes, so that its raw-message and plot panels list every
//! field.

use schemars::JsonSchema;
use serde::Serialize;

/// A summary message with its schema.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Schema name (`rwsim.RunSummary`, ...).
    pub schema_name: &'static str,
    /// JSON schema.
    pub schema: Vec<u8>,
    /// The message, JSON text (the result's fields in their declared order).
    pub json: Vec<u8>,
}

/// The summary of a run stopped by the user.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct Interrupted {
    /// Always true: the run was interrupted (Ctrl-C, SIGTERM) before its end.
    pub interrupted: bool,
    /// Simulated time reached \[s\].
    pub t_s: f64,
}

/// The summary of a run that failed.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct Failed {
    /// Why the run stopped (the solver's or the model's message).
    pub error: String,
    /// Simulated time of the failure \[s\].
    pub t_s: f64,
}

impl Summary {
    /// The summary `value` under `schema_name`, with the schema of `T`.
    pub fn of<T: Serialize + JsonSchema>(schema_name: &'static str, value: &T) -> Self {
        Self {
            schema_name,
            schema: schema_for::<T>(),
            // Straight to text: a run's thousands of events as a `Value` (a map per event) were
            // 2-3 % of a long run's CPU, after the integration.
            json: serde_json::to_vec(value).expect("summary encodes"),
        }
    }

    /// `rwsim.InterruptedSummary` at `t_s` \[s\].
    pub fn interrupted(t_s: f64) -> Self {
        let v = Interrupted {
            interrupted: true,
            t_s,
        };
        Self::of("rwsim.InterruptedSummary", &v)
    }

    /// `rwsim.FailedSummary` at `t_s` \[s\].
    pub fn failed(t_s: f64, message: &str) -> Self {
        let v = Failed {
            error: message.to_string(),
            t_s,
        };
        Self::of("rwsim.FailedSummary", &v)
    }
}

/// The JSON schema of `T` as it is serialized: inlined, without null types, formats, titles or
/// the meta-schema, doc comments as descriptions.
pub fn schema_for<T: JsonSchema>() -> Vec<u8> {
    let g = schemars::generate::SchemaSettings::draft07()
        .with(|s| {
            s.inline_subschemas = true;
            s.meta_schema = None;
        })
        .for_serialize()
        .into_generator();
    let mut v = g.into_root_schema_for::<T>().to_value();
    plain(&mut v);
    serde_json::to_vec(&v).expect("schema encodes")
}

/// Makes a generated schema plain (see the module's doc).
fn plain(v: &mut serde_json::Value) {
    use serde_json::Value;
    match v {
        Value::Object(m) => {
            m.remove("title");
            m.remove("format");
            m.remove("$schema");
            // Option<T> becomes T | null; absent values are left out instead.
            if let Some(Value::Array(ts)) = m.get_mut("type") {
                ts.retain(|t| t != "null");
                if ts.len() == 1 {
                    let t = ts[0].clone();
                    m.insert("type".into(), t);
                }
            }
            for key in ["anyOf", "oneOf"] {
                if let Some(Value::Array(alts)) = m.get_mut(key) {
                    alts.retain(|a| a.get("type").and_then(Value::as_str) != Some("null"));
                    if alts.len() == 1 {
                        let Some(Value::Object(only)) = alts.pop() else {
                            unreachable!("a subschema is an object")
                        };
                        m.remove(key);
                        for (k, x) in only {
                            m.entry(k).or_insert(x);
                        }
                    }
                }
            }
            // A unit-variant enum comes as oneOf consts: an enum of strings is plainer, with
            // the variants' meanings appended to the description.
            if let Some(Value::Array(alts)) = m.get("oneOf") {
                let consts: Option<Vec<(Value, String)>> = alts
                    .iter()
                    .map(|a| {
                        let c = a.get("const")?.clone();
                        let d = a.get("description").and_then(Value::as_str).unwrap_or("");
                        Some((c, d.to_string()))
                    })
                    .collect();
                if let Some(consts) = consts {
                    let meanings: Vec<String> = consts
                        .iter()
                        .map(|(c, d)| format!("{}: {d}", c.as_str().unwrap_or_default()))
                        .collect();
                    m.remove("oneOf");
                    m.insert("type".into(), Value::from("string"));
                    m.insert(
                        "enum".into(),
                        Value::Array(consts.into_iter().map(|(c, _)| c).collect()),
                    );
                    let d = m.get("description").and_then(Value::as_str).unwrap_or("");
                    let d = format!("{d} ({})", meanings.join("; ")).trim().to_string();
                    m.insert("description".into(), Value::from(d));
                }
            }
            // Doc comments escape brackets for rustdoc: "[s]" is meant.
            if let Some(Value::String(d)) = m.get_mut("description") {
                // ... and link items as [`X`]: `X` is meant.
                *d = d
                    .replace("\\[", "[")
                    .replace("\\]", "]")
                    .replace("[`", "`")
                    .replace("`]", "`");
            }
            for x in m.values_mut() {
                plain(x);
            }
        }
        Value::Array(xs) => xs.iter_mut().for_each(plain),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every property of every object has a type and a description, required lists only
    /// properties, and nothing is null, referenced or formatted.
    pub(crate) fn assert_plain(name: &str, v: &serde_json::Value) {
        let s = v.to_string();
        for bad in ["\"$ref\"", "\"null\"", "\"format\"", "\\\\["] {
            assert!(!s.contains(bad), "{name}: {bad} in {s}");
        }
        if let Some(props) = v.get("properties").and_then(|p| p.as_object()) {
            for (k, p) in props {
                assert!(p.get("description").is_some(), "{name}.{k}: no description");
                assert!(
                    p.get("type").is_some() || p.get("enum").is_some(),
                    "{name}.{k}: no type"
                );
                assert_plain(&format!("{name}.{k}"), p);
            }
            for r in v["required"].as_array().expect("required") {
                assert!(props.contains_key(r.as_str().unwrap()), "{name}: {r}");
            }
        }
        if let Some(items) = v.get("items") {
            assert_plain(&format!("{name}[]"), items);
        }
    }

    #[test]
    fn the_job_summaries_have_plain_schemas_with_units() {
        use crate::analysis::{creep::CreepCase, run::RunCase};
        for (name, schema) in [
            ("rwsim.RunSummary", schema_for::<RunCase>()),
            ("rwsim.CreepSummary", schema_for::<CreepCase>()),
        ] {
            let v: serde_json::Value = serde_json::from_slice(&schema).unwrap();
            assert_plain(name, &v);
            // Fields always present are required; optional ones are not.
            let req = v["required"].as_array().unwrap();
            assert!(req.iter().any(|r| r == "label"), "{name}");
            assert!(!req
                .iter()
                .any(|r| r == "recording" && name.contains("Creep")));
        }
        let v: serde_json::Value = serde_json::from_slice(&schema_for::<RunCase>()).unwrap();
        let p = &v["properties"];
        assert!(!v["required"]
            .as_array()
            .unwrap()
            .iter()
            .any(|r| r == "thd_percent"));
        assert_eq!(p["distortion_window_s"]["minItems"], 2);
        assert!(p["t_end_s"]["description"]
            .as_str()
            .unwrap()
            .contains("[s]"));
        assert_eq!(
            p["events"]["items"]["properties"]["kind"]["enum"][0],
            "lift_off"
        );
    }

    #[test]
    fn the_short_summaries_have_plain_schemas_and_validate_their_shape() {
        for s in [Summary::interrupted(0.5), Summary::failed(0.25, "x")] {
            let v: serde_json::Value = serde_json::from_slice(&s.schema).unwrap();
            assert_plain(s.schema_name, &v);
            let req: Vec<&str> = v["required"]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| r.as_str().unwrap())
                .collect();
            let value: serde_json::Value = serde_json::from_slice(&s.json).unwrap();
            let keys: Vec<&str> = value
                .as_object()
                .unwrap()
                .keys()
                .map(|k| k.as_str())
                .collect();
            assert_eq!(req.len(), keys.len(), "{}", s.schema_name);
            assert!(keys.iter().all(|k| req.contains(k)));
        }
    }
}
