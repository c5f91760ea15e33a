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
mod check;
mod render;
pub mod table;

use super::types::Scenario;
pub use check::check_ranges;
#[cfg(test)]
use check::{lookup, values_of};
pub use render::{default_text, defaults_toml, keys_markdown, keys_table};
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
    /// `true` or `false`.
    Bool,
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
            Self::Choice(c) => quoted(c, " | "),
            Self::Bool => "true | false".into(),
            Self::Text => "text".into(),
            Self::Tables => "list of tables".into(),
        }
    }
}

/// Words in quotes, joined by `sep`: `"rigid", "layer"`.
pub(super) fn quoted(words: &[&str], sep: &str) -> String {
    words
        .iter()
        .map(|w| format!("\"{w}\""))
        .collect::<Vec<_>>()
        .join(sep)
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
    /// (lo, hi\].
    pub const fn left_open(lo: f64, hi: f64) -> Self {
        Self {
            lo: Bound::Open(lo),
            hi: Bound::Closed(hi),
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
        // Plain in [1e-3, 1e6), else in exponent form: 1e-20, 1e8.
        let n = |x: f64| {
            if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
                format!("{x}")
            } else {
                format!("{x:e}")
            }
        };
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

#[cfg(test)]
mod tests;

/// Why a key cannot be varied or fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScalarKeyError {
    /// No such key.
    #[error("`{0}` is not a scenario key (`rwsim keys` lists them)")]
    Unknown(String),
    /// A key of another type (an integer, a choice, a list).
    #[error(
        "`{path}` is of type {kind}; only keys that take one real number can vary (`rwsim keys`)"
    )]
    NotReal {
        /// The key.
        path: String,
        /// Its type's name.
        kind: String,
    },
}

/// Whether `path` names a key that takes one real number (the keys a population can vary and a
/// calibration can fit); the error says what the key is instead.
pub fn require_real_scalar(path: &str) -> Result<&'static Key, ScalarKeyError> {
    match find(path) {
        None => Err(ScalarKeyError::Unknown(path.to_string())),
        Some(k) if k.kind == Kind::Real && !path.contains("[]") => Ok(k),
        Some(k) => Err(ScalarKeyError::NotReal {
            path: path.to_string(),
            kind: k.kind.name(),
        }),
    }
}
