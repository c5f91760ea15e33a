//! `rwsim figures`: the paper's figures and the time-domain figures.
use super::Outcome;
use std::path::PathBuf;

/// Regenerates the paper's figures (Fig. 4, 5b, 9b, 11, 12a, 13) and the time-domain
/// figures (a lift-off trajectory, a creep curve) from the shipped scenarios, as SVG and PNG.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "recordings/figures")]
    out: PathBuf,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let outputs = rwsim::report::figures::outputs(&a.out);
    let outputs: Vec<_> = outputs.iter().map(|(p, k)| (p.as_path(), *k)).collect();
    super::check_outputs(&outputs, &[])?;
    let files = rwsim::report::figures::write_all(&a.out).map_err(anyhow::Error::from)?;
    for f in files {
        outln!("{}", f.display());
    }
    Ok(())
}
