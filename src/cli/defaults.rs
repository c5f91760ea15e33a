//! `rwsim defaults`: the default scenario as TOML, from the key registry.
use super::Outcome;
use rwsim::scenario::{self, keys};

/// Print the complete default scenario (the reference calibration) as TOML, every key with
/// its meaning, unit and allowed values in a comment (keys without a default commented out).
#[derive(clap::Args)]
pub struct DefaultsArgs {
    #[command(flatten)]
    set: super::Overrides,
}

/// Runs `defaults`.
pub fn defaults(a: DefaultsArgs) -> Outcome {
    let set = scenario::load_str("<defaults>", "", &a.set.set)?;
    out!("{}", keys::defaults_toml(&set.cases[0].scenario));
    Ok(())
}
