//! A case's layers merged as TOML tables: the file's top level, the case's keys over it, the
//! `--set` arguments over both; a later layer's length or amplitude key replaces its partners,
//! and keys that contradict each other in one layer are found.

use super::rule::RuleViolation;
use super::set_value::Override;
use super::source::Source;
use super::ScenarioError;
use toml::{Table, Value};

/// The layers of a case merged: the file's top level, the case's keys over it, the `--set`
/// arguments over both (a later layer's length or amplitude key replacing its partners).
pub(super) fn layered(
    src: &Source,
    base: &Table,
    case_table: &Table,
    label: &str,
    overrides: &[Override],
) -> Result<Table, ScenarioError> {
    let mut merged = base.clone();
    if let Some(x) = case_table.get("excitation").and_then(Value::as_table) {
        for k in x.keys() {
            supersede_partner(&mut merged, k);
        }
    }
    merge(&mut merged, case_table);
    for o in overrides {
        if let [table, k] = o.key.as_slice() {
            if table == "excitation" {
                supersede_partner(&mut merged, k);
            }
        }
        set_key(&mut merged, &o.key, o.value.clone()).map_err(|m| ScenarioError::SetArgument {
            arg: o.arg.clone(),
            message: format!("{m} (in case \"{label}\" of {})", src.file),
        })?;
    }
    Ok(merged)
}

/// The amplitude keys of an excitation: at most one is given; a later layer's replaces an
/// earlier layer's.
const AMPLITUDE_KEYS: [&str; 4] = [
    "amplitude_n",
    "amplitude_v",
    "amplitude_l_eq_db",
    "amplitude_fraction_of_fe_ad",
];

/// A sine's length is `excitation.periods` or `excitation.duration_s`, and an excitation's
/// amplitude one of [`AMPLITUDE_KEYS`]. A later layer (a case over the file's top level, a
/// `--set` over both) that gives one of them replaces the others given earlier, so that
/// `--set excitation.duration_s=1` works on a scenario that states its periods, and
/// `--set excitation.amplitude_n=2e-3` on one that states its amplitude as a fraction of
/// F_e,ad.
fn supersede_partner(merged: &mut Table, key: &str) {
    if AMPLITUDE_KEYS.contains(&key) {
        if let Some(Value::Table(x)) = merged.get_mut("excitation") {
            for other in AMPLITUDE_KEYS.iter().filter(|k| **k != key) {
                x.remove(*other);
            }
        }
        return;
    }
    let partner = match key {
        "periods" => "duration_s",
        "duration_s" => "periods",
        _ => return,
    };
    if let Some(Value::Table(x)) = merged.get_mut("excitation") {
        if x.get("kind")
            .and_then(Value::as_str)
            .is_none_or(|k| k == "sine")
        {
            x.remove(partner);
        }
    }
}

/// Keys given together that contradict each other, which only the written table shows (after
/// deserializing, a default is indistinguishable from a given value): a sine with both
/// `excitation.periods` and `excitation.duration_s` in the same layer, where the duration would
/// silently win.
pub(super) fn contradictory_keys(merged: &Table) -> Vec<RuleViolation> {
    let Some(x) = merged.get("excitation").and_then(Value::as_table) else {
        return Vec::new();
    };
    let sine = x
        .get("kind")
        .and_then(Value::as_str)
        .is_none_or(|k| k == "sine");
    if sine && x.contains_key("periods") && x.contains_key("duration_s") {
        vec![RuleViolation::new(
            "excitation.duration_s",
            "given together with excitation.periods",
            "one of the two for a sine: periods (the run lasts (ramp_periods + periods) / frequency_hz) or duration_s (the whole run, ramp included)",
        )]
    } else {
        Vec::new()
    }
}

/// Deep merge: tables merge key by key, anything else is replaced.
fn merge(base: &mut Table, over: &Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(Value::Table(b)), Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

fn set_key(t: &mut Table, key: &[String], value: Value) -> Result<(), String> {
    let (last, parents) = key.split_last().expect("non-empty key");
    let mut cur = t;
    for (i, p) in parents.iter().enumerate() {
        let entry = cur
            .entry(p.clone())
            .or_insert_with(|| Value::Table(Table::new()));
        cur = match entry {
            Value::Table(t) => t,
            _ => return Err(format!("`{}` is a value, not a table", key[..=i].join("."))),
        };
    }
    cur.insert(last.clone(), value);
    Ok(())
}
