//! The key registry: every scenario key declared once, with its type, SI unit, allowed range
//! or choices, one-line meaning and the paper's reference ([`table::KEYS`]).
//!
//! What reads it:
//! - validation ([`check_ranges`]): every number is checked against its key's range, and the
//!   error quotes the range and the unit; only the rules that tie several keys together stay
//!   in [`super::validate`];
//! - `rwsim keys` ([`keys_table`], [`keys_markdown`], which is `docs/KEYS.md`) and
//!   `rwsim defaults` ([`defaults_toml`]);
//! - the tests, which check that the registry and the serde types name the same keys.
//!
//! Defaults are not repeated here: they are the `Default` impls of [`super::types`] (which cite
//! [`crate::reference`]), read by serializing `Scenario::default()`.
pub mod table;

use super::types::Scenario;
pub use table::KEYS;

/// What a key holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A real number.
    Real,
    /// A whole number.
    Count,
    /// A list of real numbers (the range applies to each).
    RealList,
    /// `[low, high]` (the range applies to each).
    Pair,
    /// One of these words.
    Choice(&'static [&'static str]),
    /// Free text.
    Text,
    /// A list of tables (its fields are keys of their own, `path[].field`).
    Tables,
}

impl Kind {
    /// The type as shown in `rwsim keys`.
    pub fn name(self) -> String {
        match self {
            Self::Real => "number".into(),
            Self::Count => "integer".into(),
            Self::RealList => "list of numbers".into(),
            Self::Pair => "[low, high]".into(),
            Self::Choice(c) => c
                .iter()
                .map(|w| format!("\"{w}\""))
                .collect::<Vec<_>>()
                .join(" | "),
            Self::Text => "text".into(),
            Self::Tables => "list of tables".into(),
        }
    }
}

/// One end of a range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// No bound (but finite).
    None,
    /// The end itself is allowed.
    Closed(f64),
    /// The end itself is not allowed.
    Open(f64),
}

/// The values a number may take: always finite, within the bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: Bound,
    /// Upper end.
    pub hi: Bound,
}

impl Range {
    /// Any finite number.
    pub const FINITE: Self = Self {
        lo: Bound::None,
        hi: Bound::None,
    };
    /// > 0.
    pub const POSITIVE: Self = Self::above(0.0);
    /// >= 0.
    pub const NON_NEGATIVE: Self = Self {
        lo: Bound::Closed(0.0),
        hi: Bound::None,
    };

    /// > lo.
    pub const fn above(lo: f64) -> Self {
        Self {
            lo: Bound::Open(lo),
            hi: Bound::None,
        }
    }
    /// (lo, hi).
    pub const fn open(lo: f64, hi: f64) -> Self {
        Self {
            lo: Bound::Open(lo),
            hi: Bound::Open(hi),
        }
    }
    /// \[lo, hi\].
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self {
            lo: Bound::Closed(lo),
            hi: Bound::Closed(hi),
        }
    }

    /// Whether `x` lies in the range (NaN and infinities never do).
    pub fn contains(&self, x: f64) -> bool {
        let lo = match self.lo {
            Bound::None => true,
            Bound::Closed(a) => x >= a,
            Bound::Open(a) => x > a,
        };
        let hi = match self.hi {
            Bound::None => true,
            Bound::Closed(b) => x <= b,
            Bound::Open(b) => x < b,
        };
        x.is_finite() && lo && hi
    }

    /// The range in words: "> 0", ">= 0", "in (0, 1)", "from 1 to 5" (whole numbers).
    pub fn describe(&self, whole: bool) -> String {
        let n = |x: f64| format!("{x}");
        match (self.lo, self.hi) {
            (Bound::None, Bound::None) => String::new(),
            (Bound::Open(a), Bound::None) => format!("> {}", n(a)),
            (Bound::Closed(a), Bound::None) => format!(">= {}", n(a)),
            (Bound::None, Bound::Open(b)) => format!("< {}", n(b)),
            (Bound::None, Bound::Closed(b)) => format!("<= {}", n(b)),
            (Bound::Closed(a), Bound::Closed(b)) if whole => format!("from {} to {}", n(a), n(b)),
            (lo, hi) => {
                let (l, a) = match lo {
                    Bound::Open(a) => ('(', a),
                    Bound::Closed(a) => ('[', a),
                    Bound::None => unreachable!("handled above"),
                };
                let (h, b) = match hi {
                    Bound::Open(b) => (')', b),
                    Bound::Closed(b) => (']', b),
                    Bound::None => unreachable!("handled above"),
                };
                format!("in {l}{}, {}{h}", n(a), n(b))
            }
        }
    }
}

/// When a key's range is checked (a key another key switches off is not checked).
#[derive(Clone, Copy)]
pub struct Applies {
    /// The condition.
    pub test: fn(&Scenario) -> bool,
    /// It in words, e.g. `contact = "layer"`.
    pub text: &'static str,
}

/// One scenario key.
#[derive(Clone, Copy)]
pub struct Key {
    /// Dotted path, e.g. `ear.m_mi_kg`; `path[].field` for a field of a list of tables.
    pub path: &'static str,
    /// What it holds.
    pub kind: Kind,
    /// SI unit ("-" for none, "" for words).
    pub unit: &'static str,
    /// Allowed values of numbers.
    pub range: Range,
    /// One line: what it is.
    pub meaning: &'static str,
    /// The paper's table, equation or section, if any.
    pub paper: &'static str,
    /// Why the range is what it is, quoted in errors (may be empty).
    pub why: &'static str,
    /// Checked only when this holds (always when `None`).
    pub applies: Option<Applies>,
    /// For a key without a default: what its absence means.
    pub absent: Option<&'static str>,
}

impl Key {
    /// A key of `kind` with `unit`, allowed `range`, and `meaning`.
    pub const fn new(
        path: &'static str,
        kind: Kind,
        unit: &'static str,
        range: Range,
        meaning: &'static str,
    ) -> Self {
        Self {
            path,
            kind,
            unit,
            range,
            meaning,
            paper: "",
            why: "",
            applies: None,
            absent: None,
        }
    }
    /// With the paper's reference.
    pub const fn paper(self, paper: &'static str) -> Self {
        Self { paper, ..self }
    }
    /// With the reason for its range.
    pub const fn why(self, why: &'static str) -> Self {
        Self { why, ..self }
    }
    /// Checked only when `test` holds (`text` says when).
    pub const fn when(self, test: fn(&Scenario) -> bool, text: &'static str) -> Self {
        Self {
            applies: Some(Applies { test, text }),
            ..self
        }
    }
    /// Without a default; `absent` says what leaving it out means.
    pub const fn optional(self, absent: &'static str) -> Self {
        Self {
            absent: Some(absent),
            ..self
        }
    }

    /// The section (`ear`) and the name within it (`m_mi_kg`); the section is empty for
    /// top-level keys.
    pub fn split(&self) -> (&'static str, &'static str) {
        match self.path.split_once('.') {
            Some((s, n)) => (s, n),
            None => ("", self.path),
        }
    }

    /// What is allowed, as errors quote it: "a finite number > 0 (N/m)".
    pub fn allowed(&self) -> String {
        let whole = self.kind == Kind::Count;
        let what = if whole {
            "an integer"
        } else {
            "a finite number"
        };
        let range = self.range.describe(whole);
        let each = matches!(self.kind, Kind::RealList | Kind::Pair);
        let mut s = match (each, range.is_empty()) {
            (false, true) => what.to_string(),
            (false, false) => format!("{what} {range}"),
            (true, true) => format!("each value {what}"),
            (true, false) => format!("each value {what} {range}"),
        };
        if !self.unit.is_empty() && self.unit != "-" {
            s.push_str(&format!(" ({})", self.unit));
        }
        if !self.why.is_empty() {
            s.push_str(&format!(": {}", self.why));
        }
        s
    }
}

/// The key at `path`.
pub fn find(path: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.path == path)
}

/// A scenario as a TOML value (absent optional keys are left out; floats keep NaN and inf).
fn values_of(s: &Scenario) -> toml::Value {
    toml::Value::try_from(s).expect("a scenario serializes")
}

/// A value at a dotted path of a serialized scenario (`None` where it is absent).
fn lookup<'v>(root: &'v toml::Value, path: &str) -> Option<&'v toml::Value> {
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

/// The numbers a key holds in `value`, with the value's text (a list's text is the list's).
fn numbers(value: &toml::Value) -> Vec<(f64, String)> {
    match value {
        toml::Value::Array(items) => items
            .iter()
            .map(|v| (number(v), toml_text(value)))
            .collect(),
        v => vec![(number(v), toml_text(v))],
    }
}

/// Checks every number of `s` against its key's range; each violation is
/// (key, value as text, what is allowed).
pub fn check_ranges(s: &Scenario) -> Vec<(String, String, String)> {
    let root = values_of(s);
    let mut out = Vec::new();
    for key in KEYS.iter() {
        if matches!(key.kind, Kind::Choice(_) | Kind::Text | Kind::Tables) {
            continue;
        }
        if key.applies.is_some_and(|a| !(a.test)(s)) {
            continue;
        }
        // (key text, values): a field of each table of a list is `list[i].field`.
        let mut values: Vec<(String, Vec<(f64, String)>)> = Vec::new();
        match key.path.split_once("[].") {
            Some((list, field)) => {
                if let Some(toml::Value::Array(items)) = lookup(&root, list) {
                    for (i, item) in items.iter().enumerate() {
                        if let Some(v) = item.get(field) {
                            values.push((format!("{list}[{i}].{field}"), numbers(v)));
                        }
                    }
                }
            }
            None => {
                if let Some(v) = lookup(&root, key.path) {
                    values.push((key.path.to_string(), numbers(v)));
                }
            }
        }
        let bad = |x: f64| !key.range.contains(x) || (key.kind == Kind::Count && x.fract() != 0.0);
        // One violation per key text: its first value out of range.
        for (k, vs) in values {
            if let Some((_, text)) = vs.into_iter().find(|(x, _)| bad(*x)) {
                out.push((k, text, key.allowed()));
            }
        }
    }
    out
}

/// A value as TOML text, numbers in their shortest form (`1.8e-5`, `300.0`).
fn toml_text(v: &toml::Value) -> String {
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

/// The default of a key as text ("none" without one).
pub fn default_text(key: &Key) -> String {
    let root = values_of(&Scenario::default());
    match lookup(&root, key.path) {
        Some(v) => toml_text(v),
        None if key.path.contains("[].") => "(per table)".into(),
        None => "none".into(),
    }
}

/// The allowed values in words, for the tables.
fn allowed_text(key: &Key) -> String {
    let base = match key.kind {
        Kind::Choice(c) => c
            .iter()
            .map(|w| format!("\"{w}\""))
            .collect::<Vec<_>>()
            .join(", "),
        Kind::Text => "any text".into(),
        Kind::Tables => "see its fields".into(),
        _ => {
            let r = key.range.describe(key.kind == Kind::Count);
            if r.is_empty() {
                "finite".into()
            } else {
                r
            }
        }
    };
    match key.applies {
        Some(a) => format!("{base} (checked when {})", a.text),
        None => base,
    }
}

/// `rwsim keys`: one row per key (key, unit, default, allowed, meaning), aligned.
pub fn keys_table() -> String {
    let rows: Vec<[String; 5]> = KEYS
        .iter()
        .map(|k| {
            [
                k.path.to_string(),
                k.unit.to_string(),
                default_text(k),
                allowed_text(k),
                meaning_text(k),
            ]
        })
        .collect();
    let head = ["key", "unit", "default", "allowed", "meaning"].map(String::from);
    let mut width = [0usize; 4];
    for r in std::iter::once(&head).chain(&rows) {
        for (w, c) in width.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count().min(40));
        }
    }
    let mut s = String::new();
    for r in std::iter::once(&head).chain(&rows) {
        for (c, w) in r.iter().zip(width) {
            s.push_str(&format!("{c:<w$}  "));
        }
        s.push_str(&r[4]);
        s.push('\n');
    }
    s
}

/// The meaning with the paper reference and, for optional keys, what absence means.
fn meaning_text(k: &Key) -> String {
    let mut m = k.meaning.to_string();
    if !k.paper.is_empty() {
        m.push_str(&format!(" ({})", k.paper));
    }
    if let Some(a) = k.absent {
        m.push_str(&format!("; absent: {a}"));
    }
    m
}

/// A key in one comment line: meaning (paper) \[unit\]; allowed values.
fn comment(k: &Key) -> String {
    let paper = if k.paper.is_empty() {
        String::new()
    } else {
        format!(" ({})", k.paper)
    };
    let unit = match k.unit {
        "" | "-" => String::new(),
        u => format!(" [{u}]"),
    };
    format!("{}{paper}{unit}; {}", k.meaning, allowed_text(k))
}

/// `docs/KEYS.md`: the reference of every key as a Markdown table.
pub fn keys_markdown() -> String {
    let mut s = String::from(
        "# Scenario keys\n\n\
         Generated by `rwsim keys --markdown` from the key registry (`src/scenario/keys/`); a \
         test fails when this file and the registry differ. Units are SI. A key without a \
         default is optional; leave it out unless you need it. `rwsim defaults` prints the \
         same keys as a loadable scenario.\n\n\
         | key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n",
    );
    let esc = |t: &str| t.replace('|', "\\|");
    for k in KEYS.iter() {
        s.push_str(&format!(
            "| `{}` | {} | {} | `{}` | {} | {} |\n",
            k.path,
            esc(&k.kind.name()),
            esc(k.unit),
            esc(&default_text(k)),
            esc(&allowed_text(k)),
            esc(&meaning_text(k)),
        ));
    }
    s
}

/// `rwsim defaults`: `s` (the defaults with any `--set`) as a loadable TOML scenario, every
/// key with its meaning, unit and allowed values in a comment; keys without a value are shown
/// commented out.
pub fn defaults_toml(s: &Scenario) -> String {
    let root = values_of(s);
    let mut out = String::from(
        "# The complete default scenario: the reference calibration of Heckeler & Eiber 2017.\n\
         # Every key with its unit and allowed values; `rwsim keys` prints them as a table.\n",
    );
    let mut section = "";
    for k in KEYS.iter() {
        if k.path.contains("[].") {
            continue;
        }
        let (sec, name) = k.split();
        if sec != section {
            out.push_str(&format!("\n[{sec}]\n"));
            section = sec;
        }
        out.push_str(&format!("# {}\n", comment(k)));
        if k.kind == Kind::Tables {
            let fields = format!("{}[].", k.path);
            for f in KEYS.iter().filter(|f| f.path.starts_with(&fields)) {
                let name = &f.path[fields.len()..];
                out.push_str(&format!("#   field {name}: {}\n", comment(f)));
            }
        }
        match (lookup(&root, k.path), k.absent) {
            (Some(v), _) => out.push_str(&format!("{name} = {}\n", toml_text(v))),
            (None, Some(absent)) => out.push_str(&format!("# {name} = (not set: {absent})\n")),
            (None, None) => out.push_str(&format!("# {name} = (not set)\n")),
        }
    }
    out
}

#[cfg(test)]
mod tests;
