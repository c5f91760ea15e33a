//! Errors of scenario input. Each names the file, the key and what is allowed, and where known
//! the line and column.

use std::fmt;

/// Where a bad value came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Origin {
    /// File name (or `<built-in>`).
    pub file: String,
    /// Line and column (1-based), if known.
    pub line_col: Option<(usize, usize)>,
    /// The case it belongs to, if any.
    pub case: Option<String>,
    /// The `--set` argument that supplied it, if any.
    pub set_arg: Option<String>,
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((l, c)) = self.line_col {
            write!(f, ":{l}:{c}")?;
        }
        if let Some(case) = &self.case {
            write!(f, " (case \"{case}\")")?;
        }
        if let Some(arg) = &self.set_arg {
            write!(f, " (from --set {arg})")?;
        }
        Ok(())
    }
}

/// One value that breaks a rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Dotted key, e.g. `ear.m_mi_kg`.
    pub key: String,
    /// The offending value as written.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
    /// Where it came from.
    pub origin: Origin,
}

/// Everything that can be wrong with scenario input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// File name.
        file: String,
        /// The system's reason.
        message: String,
    },
    /// TOML syntax, an unknown key or a wrong type.
    #[error("{origin}: {key_text}{message}", key_text = key.as_ref().map(|k| format!("key `{k}`: ")).unwrap_or_default())]
    Parse {
        /// Where.
        origin: Box<Origin>,
        /// The dotted key, when known.
        key: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// A malformed `--set` argument.
    #[error("--set {arg}: {message}")]
    SetArgument {
        /// The argument.
        arg: String,
        /// What is wrong.
        message: String,
    },
    /// A typed setting (`set=` of the Python bindings) whose key is not a key or whose value is
    /// not of the key's kind.
    #[error("set `{}`: {message}", key.escape_debug())]
    SetValue {
        /// The key as given.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// Values that parse but are not physical.
    #[error("{}", format_violations(.0))]
    Invalid(Vec<Violation>),
    /// A model that cannot be built or solved from otherwise valid values.
    #[error("{origin}: {message}")]
    Model {
        /// Where.
        origin: Box<Origin>,
        /// What failed.
        message: String,
    },
    /// Stopped by its interruption flag (Ctrl-C in the Python bindings) before it ended.
    #[error("interrupted")]
    Interrupted,
}

impl crate::failure::Classify for ScenarioError {
    /// Bad input, but for an interrupted load.
    fn kind(&self) -> crate::failure::FailureKind {
        match self {
            Self::Interrupted => crate::failure::FailureKind::Interrupted,
            _ => crate::failure::FailureKind::Input,
        }
    }
}

fn format_violations(v: &[Violation]) -> String {
    let mut s = String::new();
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.push('\n');
        }
        s.push_str(&format!(
            "{}: key `{}` = {}: must be {}",
            x.origin, x.key, x.value, x.allowed
        ));
    }
    s
}
