//! `rwsim recover`: a complete, indexed recording of what a damaged one holds.
use super::{print_json, Failure, Outcome};
use std::path::PathBuf;

/// Writes a complete, indexed recording of everything a truncated or damaged recording holds
/// (a killed run), readable by every MCAP reader, with an event `recovered` that says where
/// the original was cut.
#[derive(clap::Args)]
pub struct Args {
    /// The truncated or damaged recording.
    input: PathBuf,
    /// The complete recording to write.
    output: PathBuf,
    /// Print what was recovered as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `recover`.
pub fn run(a: Args) -> Outcome {
    super::check_outputs(&[(&a.output, rwsim::files::Kind::Mcap)], &[&a.input])?;
    let name = a.input.display().to_string();
    let r = rwsim::record::recover::recover(&a.input, &a.output).map_err(|e| {
        if e.file == name {
            Failure::Usage(e.to_string())
        } else {
            Failure::Other(anyhow::anyhow!(e.to_string()))
        }
    })?;
    if a.json {
        return print_json(&r);
    }
    for d in &r.dropped {
        outln!("dropped (CRC failed): {}", super::escaped(d));
    }
    match &r.cut {
        None => outln!(
            "{}: complete already; its {} messages copied to {}",
            r.input, r.messages, r.output
        ),
        Some(cut) => out!(
            "{}",
            super::escaped(&format!(
                "{}: {cut}\nrecovered {} messages up to t = {:.9} s into {} (complete and indexed; its last event, \"recovered\", says where the original was cut)\n",
                r.input, r.messages, r.last_t_s, r.output
            ))
        ),
    }
    Ok(())
}
