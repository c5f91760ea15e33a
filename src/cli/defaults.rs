//! `rwsim defaults` and `rwsim keys`: the scenario keys, from the key registry.
use super::Outcome;
use rwsim::scenario::{self, keys};

/// Print the complete default scenario (the reference calibration) as TOML, every key with
/// its meaning, unit and allowed values in a comment (keys without a default commented out).
#[derive(clap::Args)]
pub struct DefaultsArgs {
    #[command(flatten)]
    set: super::Overrides,
}

/// Every scenario key: unit, default, allowed range or choices, meaning and the paper's
/// reference.
#[derive(clap::Args)]
pub struct KeysArgs {
    /// Print the table as Markdown (this is docs/KEYS.md).
    #[arg(long)]
    markdown: bool,
}

/// Runs `defaults`.
pub fn defaults(a: DefaultsArgs) -> Outcome {
    let set = scenario::load_str("<defaults>", "", &a.set.set)?;
    print!("{}", keys::defaults_toml(&set.cases[0].scenario));
    Ok(())
}

/// Runs `keys`.
pub fn keys(a: KeysArgs) -> Outcome {
    if a.markdown {
        print!("{}", keys::keys_markdown());
    } else {
        print!("{}", keys::keys_table());
    }
    Ok(())
}
