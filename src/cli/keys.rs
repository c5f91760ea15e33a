//! `rwsim keys`: every scenario key, from the key registry.
use super::Outcome;
use rwsim::scenario::keys;

/// Every scenario key: unit, default, allowed range or choices, meaning and the paper's
/// reference.
#[derive(clap::Args)]
pub struct Args {
    /// Print the table as Markdown (this is docs/KEYS.md).
    #[arg(long)]
    markdown: bool,
}

/// Runs `keys`.
pub fn run(a: Args) -> Outcome {
    if a.markdown {
        out!("{}", keys::keys_markdown());
    } else {
        out!("{}", keys::keys_table());
    }
    Ok(())
}
