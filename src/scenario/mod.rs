//! Scenario files (TOML): serde types whose defaults are the reference calibration, the case
//! list and `--set` overrides, and validation into [`crate::model::Model`] with errors that name
//! file, line, key and what is allowed.
pub mod error;
pub mod keys;
mod layers;
pub mod load;
pub mod locate;
mod rule;
pub mod set_value;
mod sound;
mod source;
pub mod study_rules;
mod suggest;
pub mod types;
pub mod validate;

pub use error::{Origin, ScenarioError, Violation};
pub use load::{load_file, load_str, load_str_interruptible, load_str_with, Case, ScenarioSet};
pub use set_value::{parse_override, set_argument, Override};
pub use types::Scenario;
pub use validate::{validate, Validated};
