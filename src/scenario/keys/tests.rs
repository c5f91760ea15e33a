use super::*;
use crate::scenario::load_str;

/// Dotted paths of the leaves of a serialized scenario (tables are sections, everything
/// else, lists included, is a leaf).
fn leaves(v: &toml::Value, prefix: &str, out: &mut Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaves(x, &p, out);
            }
        }
        _ => out.push(prefix.to_string()),
    }
}

/// A value inside `range` (for a key without a default).
fn example(k: &Key) -> String {
    let x = match (k.range.lo, k.range.hi) {
        (Bound::Open(a) | Bound::Closed(a), Bound::Open(b) | Bound::Closed(b)) => (a + b) / 2.0,
        (Bound::Open(a) | Bound::Closed(a), Bound::None) => a + 1.0,
        _ => 1.0,
    };
    match k.kind {
        Kind::RealList => format!("[{x:?}, {:?}]", x + 1.0),
        Kind::Count => format!("{}", x.ceil() as i64),
        Kind::Bool => "true".into(),
        Kind::Text => "\"x\"".into(),
        Kind::Choice(words) => format!("\"{}\"", words[0]),
        _ => format!("{x:?}"),
    }
}

#[test]
fn every_serde_key_is_in_the_registry_and_every_registry_key_has_a_default_or_is_optional() {
    let mut paths = Vec::new();
    leaves(&values_of(&Scenario::default()), "", &mut paths);
    for p in &paths {
        let k =
            find(p).unwrap_or_else(|| panic!("`{p}` is a scenario key missing from the registry"));
        assert!(
            k.absent.is_none(),
            "`{p}` has a default, so it is not optional"
        );
    }
    for k in KEYS.iter().filter(|k| !k.path.contains("[].")) {
        assert!(
            paths.iter().any(|p| p == k.path) || k.absent.is_some(),
            "`{}` has no default and is not marked optional",
            k.path
        );
    }
}

/// A scenario with one table in the list of `list` (`section.name`): every field of the
/// registry with its example, `field` with `value` where given.
fn list_table(list: &str, field: Option<(&str, &str)>) -> String {
    let (sec, name) = list.split_once('.').expect("in a section");
    let siblings: Vec<String> = KEYS
        .iter()
        .filter_map(|o| o.path.strip_prefix(&format!("{list}[].")).map(|f| (f, o)))
        .map(|(f, o)| match field {
            Some((name, value)) if name == f => format!("{f} = {value}"),
            _ => format!("{f} = {}", example(o)),
        })
        .collect();
    format!("[{sec}]\n{name} = [{{ {} }}]\n", siblings.join(", "))
}

#[test]
fn every_optional_key_and_table_field_exists_in_the_serde_types() {
    for k in KEYS.iter() {
        let text = match k.path.split_once("[].") {
            Some((list, field)) => {
                let text = list_table(list, None);
                assert!(text.contains(&format!("{field} = ")));
                text
            }
            None if k.absent.is_some() => {
                let (sec, name) = k.split();
                format!("[{sec}]\n{name} = {}\n", example(k))
            }
            None => continue,
        };
        let parsed: Result<Scenario, _> = toml::from_str(&text);
        assert!(
            parsed.is_ok(),
            "`{}`: {text} does not deserialize: {parsed:?}",
            k.path
        );
    }
}

#[test]
fn every_choice_deserializes_and_the_default_is_one_of_them() {
    let root = values_of(&Scenario::default());
    for k in KEYS.iter() {
        let Kind::Choice(words) = k.kind else {
            continue;
        };
        // A field of a list's tables: every word in a table, and a word that is none.
        if let Some((list, field)) = k.path.split_once("[].") {
            for w in words.iter().chain(&["no-such-choice"]) {
                let text = list_table(list, Some((field, &format!("\"{w}\""))));
                let parsed = toml::from_str::<Scenario>(&text);
                assert_eq!(parsed.is_ok(), *w != "no-such-choice", "{}: {text}", k.path);
            }
            continue;
        }
        let default = lookup(&root, k.path)
            .and_then(|v| v.as_str())
            .expect("a word");
        assert!(words.contains(&default), "{}: default {default}", k.path);
        let (sec, name) = k.split();
        for w in words {
            let text = if sec.is_empty() {
                format!("{name} = \"{w}\"\n")
            } else {
                format!("[{sec}]\n{name} = \"{w}\"\n")
            };
            let parsed: Result<Scenario, _> = toml::from_str(&text);
            assert!(parsed.is_ok(), "{}: \"{w}\" is not accepted", k.path);
        }
        let bad = if sec.is_empty() {
            format!("{name} = \"no-such-choice\"\n")
        } else {
            format!("[{sec}]\n{name} = \"no-such-choice\"\n")
        };
        assert!(toml::from_str::<Scenario>(&bad).is_err(), "{}", k.path);
    }
}

#[test]
fn ranges_hold_their_ends_as_written() {
    assert!(Range::POSITIVE.contains(1e-300) && !Range::POSITIVE.contains(0.0));
    assert!(Range::NON_NEGATIVE.contains(0.0) && !Range::NON_NEGATIVE.contains(-1e-300));
    let open = Range::open(0.0, 1.0);
    assert!(!open.contains(0.0) && !open.contains(1.0) && open.contains(0.5));
    let closed = Range::closed(0.0, 1.0);
    assert!(closed.contains(0.0) && closed.contains(1.0) && !closed.contains(1.0 + 1e-12));
    for r in [Range::FINITE, Range::POSITIVE, open, closed] {
        assert!(!r.contains(f64::NAN) && !r.contains(f64::INFINITY));
    }
    assert_eq!(Range::POSITIVE.describe(false), "> 0");
    assert_eq!(Range::NON_NEGATIVE.describe(false), ">= 0");
    assert_eq!(open.describe(false), "in (0, 1)");
    assert_eq!(closed.describe(false), "in [0, 1]");
    assert_eq!(Range::closed(1.0, 5.0).describe(true), "from 1 to 5");
}

#[test]
fn the_defaults_are_inside_their_own_ranges() {
    assert_eq!(check_ranges(&Scenario::default()), Vec::new());
}

#[test]
fn a_value_outside_its_range_is_refused_with_the_range_and_unit_quoted() {
    let k = find("actuator.c_i_n_per_m").unwrap();
    let mut s = Scenario::default();
    s.actuator.c_i_n_per_m = 0.0;
    let v = check_ranges(&s);
    assert_eq!(v.len(), 1);
    assert_eq!(v[0].key, "actuator.c_i_n_per_m");
    assert_eq!(v[0].allowed, "a finite number in [1e-6, 1e10] (N/m)");
    assert_eq!(v[0].allowed, k.allowed());
    // A list element, and a field of a list of tables, are named by their own path.
    s.actuator.c_i_n_per_m = 400.0;
    s.rwm.long_term_branches = vec![crate::scenario::types::LongTermBranchSpec {
        fraction: 1.5,
        tau_s: f64::INFINITY,
    }];
    let keys: Vec<String> = check_ranges(&s).into_iter().map(|v| v.key).collect();
    assert_eq!(
        keys,
        [
            "rwm.long_term_branches[0].fraction",
            "rwm.long_term_branches[0].tau_s"
        ]
    );
}

#[test]
fn a_key_switched_off_by_another_is_not_checked() {
    let mut s = Scenario::default();
    s.layer.stiffness_n_per_m = -1.0; // rigid contact: the layer is not used
    assert!(check_ranges(&s).is_empty());
    s.contact = crate::scenario::types::ContactKind::Layer;
    assert_eq!(check_ranges(&s)[0].key, "layer.stiffness_n_per_m");
}

#[test]
fn defaults_print_every_key_and_load_back_to_the_reference() {
    let text = defaults_toml(&Scenario::default());
    let set = load_str("<defaults>", &text, &[]).expect("loads back");
    assert_eq!(set.cases[0].scenario, Scenario::default());
    for k in KEYS.iter().filter(|k| !k.path.contains("[].")) {
        let (_, name) = k.split();
        assert!(
            text.lines()
                .any(|l| l.starts_with(&format!("{name} = "))
                    || l.starts_with(&format!("# {name} = "))),
            "`{}` missing from defaults",
            k.path
        );
    }
}
