//! `--set key=value` arguments: read from the command line's text ([`parse_override`]: the key
//! dotted words, the value one TOML value), or formed from a typed value (the Python
//! bindings' `set=`, [`set_argument`]): the key is looked up in the registry
//! ([`super::keys`]) before any text is formed, the value is checked against the key's kind,
//! and the argument is written as `key=<TOML value>`, which [`parse_override`] reads back to
//! the same key and value.
//!
//! So a key is a key: `"preload_n=2e-3#"` or `"preload_n = 5e-3\nx"` is refused by name,
//! never joined into text that parses as something else.

use super::error::ScenarioError;
use super::keys::{self, Kind};
use toml::{Table, Value};

/// A parsed `--set key=value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The argument as given.
    pub arg: String,
    /// Dotted key.
    pub key: Vec<String>,
    /// Value (TOML; bare words are strings).
    pub value: Value,
}

impl Override {
    /// The number `v` for the dotted `key` (a typed parameter: an ear's drawn value, a
    /// calibration's trial), worded in messages as `key=v` with `v` as `{:e}` gives it (which
    /// reads back to the same number).
    pub fn number(key: &str, v: f64) -> Self {
        Self {
            arg: format!("{key}={v:e}"),
            key: key.split('.').map(str::to_string).collect(),
            value: Value::Float(v),
        }
    }
}

/// Parses `key=value`; the value is read as one TOML value (`1e-3`, `true`, `[1, 2]`,
/// `"text"`; a comment or a second line is refused), and a bare word that is not TOML is taken
/// as a string (`contact=layer`).
pub fn parse_override(arg: &str) -> Result<Override, ScenarioError> {
    let err = |m: &str| ScenarioError::SetArgument {
        arg: arg.to_string(),
        message: m.to_string(),
    };
    let (k, v) = arg
        .split_once('=')
        .ok_or_else(|| err("expected key=value, e.g. preload_n=0.005"))?;
    let key: Vec<String> = k.trim().split('.').map(|p| p.trim().to_string()).collect();
    if key
        .iter()
        .any(|p| p.is_empty() || !p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
    {
        return Err(err("the key must be dotted words of letters, digits and _, e.g. suspension.stiffness_n_per_m"));
    }
    if key[0] == "cases" || key[0] == "label" {
        return Err(err(
            "`cases` and `label` cannot be set; --set applies to every case",
        ));
    }
    let v = v.trim();
    // Exactly one TOML value: a comment or a second line would be read as more than the value
    // (`preload_n=2e-3 # ...`, `preload_n=5e-3\nx=1`).
    let value = match v.parse::<Value>() {
        Ok(value) => value,
        Err(_) if !v.is_empty() && !v.contains(['"', '\'', '[', ']', '{', '}', '=', '#', '\n', '\r']) => {
            Value::String(v.to_string())
        }
        Err(_) if toml::from_str::<Table>(&format!("v = {v}")).is_ok() => {
            return Err(err(
                "the value holds more than one TOML value (a comment or a second line); give one value, e.g. preload_n=0.005",
            ))
        }
        Err(e) => {
            return Err(err(&format!(
                "the value is not valid TOML: {}",
                e.message()
            )))
        }
    };
    Ok(Override {
        arg: arg.to_string(),
        key,
        value,
    })
}

/// How deep a value may nest: a list of tables of scalars (`rwm.long_term_branches`).
const MAX_DEPTH: usize = 2;

/// `key=value` for `key` set to `value`, or why not (the error names the key and what it
/// takes):
/// - `key` must be a key of the registry (`rwsim keys`; the nearest is suggested), not a field
///   of a list of tables (`population.vary[].key`: set the whole list) and not `cases` or
///   `label`;
/// - `value` must be of the key's kind: a number for a number, a whole number for a count (a
///   float with a whole value is taken as one), a list of numbers, `[low, high]`, one of the
///   choices, `true`/`false`, text, or a list of tables of numbers, text and booleans.
///
/// The ranges are checked later, by the scenario's validation, with its messages.
///
/// # Example
/// ```
/// use rwsim::scenario::set_argument;
/// assert_eq!(set_argument("preload_n", &toml::Value::Float(2e-3)).unwrap(), "preload_n=0.002");
/// assert!(set_argument("preload_n=2e-3#", &toml::Value::Integer(1)).is_err());
/// ```
pub fn set_argument(key: &str, value: &Value) -> Result<String, ScenarioError> {
    let err = |message: String| ScenarioError::SetValue {
        key: key.to_string(),
        message,
    };
    let Some(k) = keys::find(key).filter(|k| !k.path.contains("[]")) else {
        return Err(err(unknown(key)));
    };
    let value = typed(k.kind, value, 0).map_err(err)?;
    let arg = format!("{key}={value}");
    // What is written must read back as itself: the key and the value, nothing more.
    match parse_override(&arg) {
        Ok(o) if o.key.join(".") == key && o.value == value => Ok(arg),
        _ => Err(err(format!(
            "the value {value} does not read back as itself from `--set` text"
        ))),
    }
}

/// Why `key` is not a key that can be set, with the nearest settable key where one is close.
fn unknown(key: &str) -> String {
    if key.contains("[]") {
        let list = key.split("[]").next().unwrap_or(key);
        return format!(
            "is a field of a list of tables; set the whole list `{list}`, e.g. [{{...}}]"
        );
    }
    if key == "cases" || key == "label" {
        return "`cases` and `label` cannot be set; a setting applies to every case".into();
    }
    let candidates = keys::KEYS
        .iter()
        .map(|k| k.path)
        .filter(|p| !p.contains("[]"));
    match super::suggest::nearest(key, candidates) {
        Some(near) => {
            format!("is not a scenario key (`rwsim keys` lists them); did you mean `{near}`?")
        }
        None => "is not a scenario key (`rwsim keys` lists them)".into(),
    }
}

/// `v` as a value of `kind`, or what the kind takes.
fn typed(kind: Kind, v: &Value, depth: usize) -> Result<Value, String> {
    if depth > MAX_DEPTH {
        return Err("the value nests too deeply".into());
    }
    let found = || format!("found {}", describe(v));
    match kind {
        Kind::Real => number(v).map_err(|_| format!("takes a number, {}", found())),
        Kind::Count => match v {
            Value::Integer(i) if *i >= 0 => Ok(v.clone()),
            Value::Float(f) if f.is_finite() && f.fract() == 0.0 && *f >= 0.0 && *f < 9.2e18 => {
                Ok(Value::Integer(*f as i64))
            }
            _ => Err(format!("takes a whole number >= 0, {}", found())),
        },
        Kind::RealList => match v {
            Value::Array(a) if !a.is_empty() => a
                .iter()
                .map(number)
                .collect::<Result<Vec<_>, _>>()
                .map(Value::Array)
                .map_err(|_| format!("takes a list of numbers, {}", found())),
            _ => Err(format!("takes a list of numbers, {}", found())),
        },
        Kind::Pair => match v {
            Value::Array(a) if a.len() == 2 => a
                .iter()
                .map(number)
                .collect::<Result<Vec<_>, _>>()
                .map(Value::Array)
                .map_err(|_| format!("takes [low, high] (two numbers), {}", found())),
            _ => Err(format!("takes [low, high] (two numbers), {}", found())),
        },
        Kind::Choice(words) => match v {
            Value::String(s) if words.contains(&s.as_str()) => Ok(v.clone()),
            _ => Err(format!(
                "takes one of {}, {}",
                keys::quoted(words, ", "),
                found()
            )),
        },
        Kind::Bool => match v {
            Value::Boolean(_) => Ok(v.clone()),
            _ => Err(format!("takes true or false, {}", found())),
        },
        Kind::Text => match v {
            Value::String(_) => Ok(v.clone()),
            _ => Err(format!("takes text, {}", found())),
        },
        Kind::Tables => match v {
            Value::Array(a) => a
                .iter()
                .map(|t| match t {
                    Value::Table(t) => t
                        .iter()
                        .map(|(name, x)| match x {
                            Value::String(_) | Value::Boolean(_) => Ok((name.clone(), x.clone())),
                            _ => number(x).map(|x| (name.clone(), x)),
                        })
                        .collect::<Result<toml::Table, _>>()
                        .map(Value::Table),
                    _ => Err(()),
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Value::Array)
                .map_err(|_| {
                    format!(
                        "takes a list of tables of numbers, text and booleans, {}",
                        found()
                    )
                }),
            _ => Err(format!("takes a list of tables, {}", found())),
        },
    }
}

/// A finite number as it is.
fn number(v: &Value) -> Result<Value, ()> {
    match v {
        Value::Integer(_) => Ok(v.clone()),
        Value::Float(f) if f.is_finite() => Ok(v.clone()),
        _ => Err(()),
    }
}

/// What `v` is, for an error: its type, and a scalar's value.
fn describe(v: &Value) -> String {
    match v {
        Value::Float(f) if !f.is_finite() => format!("the non-finite number {f}"),
        Value::Array(_) => "a list".into(),
        Value::Table(_) => "a table".into(),
        Value::String(s) => format!("the text {}", Value::String(s.clone())),
        other => format!("{} {other}", other.type_str()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_must_be_a_registry_key_whatever_its_value() {
        for key in [
            "preload_n=2e-3#",
            "preload_n = 5e-3\nx",
            "preload",
            "cases",
            "label",
            "",
        ] {
            let e = set_argument(key, &Value::Integer(1))
                .unwrap_err()
                .to_string();
            assert!(e.contains(&format!("`{}`", key.escape_debug())), "{e}");
        }
        let e = set_argument("preload_nn", &Value::Float(1e-3))
            .unwrap_err()
            .to_string();
        assert!(e.ends_with("did you mean `preload_n`?"), "{e}");
        let e = set_argument("population.vary[].key", &Value::String("x".into()))
            .unwrap_err()
            .to_string();
        assert!(e.contains("set the whole list `population.vary`"), "{e}");
    }

    #[test]
    fn each_kind_takes_its_values_and_reads_back_as_them() {
        let ok = |k: &str, v: Value| set_argument(k, &v).unwrap();
        assert_eq!(ok("preload_n", Value::Float(2e-3)), "preload_n=0.002");
        assert_eq!(
            ok("excitation.duration_s", Value::Integer(1)),
            "excitation.duration_s=1"
        );
        assert_eq!(
            ok("frequencies.points", Value::Float(50.0)),
            "frequencies.points=50"
        );
        assert_eq!(
            ok("contact", Value::String("layer".into())),
            "contact=\"layer\""
        );
        let emoji = ok(
            "description",
            Value::String("an ear \u{1F600} # not a comment".into()),
        );
        let back = parse_override(&emoji).unwrap();
        assert_eq!(
            back.value.as_str(),
            Some("an ear \u{1F600} # not a comment")
        );
        let branches: Value = toml::from_str::<toml::Table>("v = [{fraction = 0.2, tau_s = 600}]")
            .unwrap()
            .remove("v")
            .unwrap();
        ok("rwm.long_term_branches", branches);
        let bad = |k: &str, v: Value| set_argument(k, &v).unwrap_err().to_string();
        assert!(bad("preload_n", Value::String("2e-3".into())).contains("takes a number"));
        assert!(bad("preload_n", Value::Float(f64::NAN)).contains("non-finite"));
        assert!(bad("frequencies.points", Value::Float(2.5)).contains("whole number"));
        assert!(bad("contact", Value::String("glue".into())).contains("\"rigid\", \"layer\""));
        assert!(
            bad("calibrate.band_hz", Value::Array(vec![Value::Integer(1)])).contains("[low, high]")
        );
        let nested = Value::Array(vec![Value::Array(vec![Value::Float(1.0)])]);
        assert!(bad("frequencies.list_hz", nested).contains("list of numbers"));
    }

    #[test]
    fn a_set_value_is_one_value_never_a_comment_or_a_second_line() {
        for arg in [
            "preload_n=2e-3#=1",
            "preload_n=2e-3 # note",
            "preload_n = 5e-3\nx=1",
        ] {
            let e = parse_override(arg).unwrap_err().to_string();
            assert!(e.contains("more than one TOML value"), "{arg}: {e}");
        }
        assert_eq!(
            parse_override("preload_n=2e-3").unwrap().value,
            Value::Float(2e-3)
        );
        assert_eq!(
            parse_override("contact=layer").unwrap().value,
            Value::String("layer".into())
        );
        assert_eq!(
            parse_override("description=\"a # b\"").unwrap().value,
            Value::String("a # b".into())
        );
        assert_eq!(
            parse_override("description=my left ear").unwrap().value,
            Value::String("my left ear".into())
        );
    }
}
