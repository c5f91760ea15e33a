//! The vocabulary of the scenario's rules: a [`RuleViolation`] (a key, its value, what is
//! allowed) and the [`Checker`] that collects them, shared by the rules of the cases
//! ([`super::validate`]), of the studies ([`super::study_rules`]) and of the layers.

/// A rule broken by a value, before it is located in the file ([`super::Violation`] adds
/// where it came from).
#[derive(Debug, Clone, PartialEq)]
pub struct RuleViolation {
    /// Dotted key, a list's element as `key[i]` (e.g. `population.vary[0].sd`).
    pub key: String,
    /// The offending value as text (`(missing)`, `(set)` where there is none to show).
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl RuleViolation {
    /// The violation of `key` by `value`.
    pub fn new(
        key: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            key: key.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// The violation with where its value came from.
    pub fn located(self, origin: super::Origin) -> super::Violation {
        super::Violation {
            origin,
            key: self.key,
            value: self.value,
            allowed: self.allowed,
        }
    }
}

/// Violations found so far.
pub(super) struct Checker(pub(super) Vec<RuleViolation>);

impl Checker {
    pub(super) fn push(
        &mut self,
        key: &str,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) {
        self.0.push(RuleViolation::new(key, value, allowed));
    }
    /// A list that must be non-empty and strictly increasing (from 0 if `from_zero`); the
    /// range of each value is the registry's.
    pub(super) fn increasing(&mut self, key: &str, xs: &[f64], unit: &str, from_zero: bool) {
        let ok =
            !xs.is_empty() && (!from_zero || xs[0] == 0.0) && xs.windows(2).all(|w| w[1] > w[0]);
        if !ok {
            let start = if from_zero { " starting at 0" } else { "" };
            self.push(
                key,
                format!("{xs:?}"),
                format!("a non-empty, strictly increasing list{start} ({unit})"),
            );
        }
    }
}
