//! Values of a scenario by key path, and the range check of every number against its key.
use super::{Kind, KEYS};
use crate::scenario::types::Scenario;

/// A scenario as a TOML value (absent optional keys are left out; floats keep NaN and inf).
pub(super) fn values_of(s: &Scenario) -> toml::Value {
    toml::Value::try_from(s).expect("a scenario serializes")
}

/// A value at a dotted path of a serialized scenario (`None` where it is absent).
pub(super) fn lookup<'v>(root: &'v toml::Value, path: &str) -> Option<&'v toml::Value> {
    path.split('.').try_fold(root, |v, part| v.get(part))
}

/// A number of a TOML value (NaN for anything else).
fn number(v: &toml::Value) -> f64 {
    match v {
        toml::Value::Float(x) => *x,
        toml::Value::Integer(i) => *i as f64,
        _ => f64::NAN,
    }
}

/// The numbers a key holds in `value` (a list's elements, or the one number).
fn numbers(value: &toml::Value) -> Vec<f64> {
    match value {
        toml::Value::Array(items) => items.iter().map(number).collect(),
        v => vec![number(v)],
    }
}

/// Checks every number of `s` against its key's range.
pub fn check_ranges(s: &Scenario) -> Vec<crate::scenario::validate::RuleViolation> {
    let root = values_of(s);
    let mut out = Vec::new();
    for key in KEYS.iter() {
        if matches!(
            key.kind,
            Kind::Choice(_) | Kind::Bool | Kind::Text | Kind::Tables
        ) {
            continue;
        }
        if key.applies.is_some_and(|a| !(a.test)(s)) {
            continue;
        }
        // (key text, values): a field of each table of a list is `list[i].field`.
        let mut values: Vec<(String, &toml::Value)> = Vec::new();
        match key.path.split_once("[].") {
            Some((list, field)) => {
                if let Some(toml::Value::Array(items)) = lookup(&root, list) {
                    for (i, item) in items.iter().enumerate() {
                        if let Some(v) = item.get(field) {
                            values.push((format!("{list}[{i}].{field}"), v));
                        }
                    }
                }
            }
            None => {
                if let Some(v) = lookup(&root, key.path) {
                    values.push((key.path.to_string(), v));
                }
            }
        }
        let bad = |x: f64| !key.range.contains(x) || (key.kind == Kind::Count && x.fract() != 0.0);
        // One violation per key text: its first value out of range, shown as the key's whole
        // value (a list as the list), formatted only then (a list of F numbers costs O(F)).
        for (k, v) in values {
            if numbers(v).into_iter().any(bad) {
                out.push(crate::scenario::validate::RuleViolation::new(
                    k,
                    toml_text(v),
                    key.allowed(),
                ));
            }
        }
    }
    out
}

/// A value as TOML text, numbers in their shortest form (`1.8e-5`, `300.0`).
pub(super) fn toml_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) if x.is_nan() => "nan".into(),
        toml::Value::Float(x) => format!("{x:?}"),
        toml::Value::Array(items) => {
            let inner: Vec<String> = items.iter().map(toml_text).collect();
            format!("[{}]", inner.join(", "))
        }
        toml::Value::Table(t) => {
            let inner: Vec<String> = t
                .iter()
                .map(|(k, x)| format!("{k} = {}", toml_text(x)))
                .collect();
            format!("{{ {} }}", inner.join(", "))
        }
        other => other.to_string(),
    }
}
