//! `rwsim merge`: joins the JSON lines of `--shard` runs.
use super::{print_json, Failure, Outcome};
use std::path::PathBuf;

/// Merges the JSON lines of `--shard` runs (liftoff, run, creep, population) into one `--json`
/// result.
#[derive(clap::Args)]
pub struct Args {
    /// JSON-lines files of the shards (any order).
    files: Vec<PathBuf>,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let mut texts = Vec::new();
    for file in &a.files {
        let text = super::read_input_text(file)?;
        texts.push((file.display().to_string(), text));
    }
    let lines = texts.iter().flat_map(|(name, text)| {
        text.lines()
            .enumerate()
            .map(move |(n, l)| (format!("{name}:{}", n + 1), l))
    });
    let first = texts
        .iter()
        .flat_map(|(_, t)| t.lines())
        .find(|l| !l.trim().is_empty());
    if first.is_some_and(rwsim::population::is_shard_line) {
        let report = rwsim::population::merge_shard_lines(lines)
            .map_err(|e| Failure::Usage(e.to_string()))?;
        return print_json(&report);
    }
    let merged =
        rwsim::analysis::merge::merge_lines(lines).map_err(|e| Failure::Usage(e.to_string()))?;
    print_json(&merged)
}
