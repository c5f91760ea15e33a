//! `rwsim reconstruct`: rigid-body motion from measured point displacements.
use super::{Failure, Outcome};
use rwsim::measure::{rigid_body, MeasureError, Table};
use std::io::Write;
use std::path::PathBuf;

/// Rigid-body motion u = [x, y, z, alpha, beta, gamma] of the housing from measured 3-D point
/// displacements (Eq. 16-19), least squares per sample, with its residual.
#[derive(clap::Args)]
pub struct Args {
    /// Body-fixed positions: columns point, x_m, y_m, z_m (at least 3 points, not on a line).
    #[arg(long, value_name = "POINTS.csv")]
    geometry: PathBuf,
    /// Displacements: t_s (or freq_hz with _re/_im parts), then <point>_ux_m, _uy_m, _uz_m.
    motion: PathBuf,
    /// Print the samples as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let usage = |e: MeasureError| Failure::Usage(e.to_string());
    let gname = a.geometry.display().to_string();
    let gtext = super::read_input_text(&a.geometry)?;
    let points = rigid_body::read_points(&gname, &gtext).map_err(usage)?;
    let table = Table::read(&a.motion).map_err(usage)?;
    let samples = rigid_body::reconstruct(&points, &gname, &table).map_err(usage)?;
    if a.json {
        // Streamed one sample at a time: a long record takes no more memory than its rows.
        let mut w = std::io::BufWriter::new(std::io::stdout().lock());
        let write = |w: &mut std::io::BufWriter<std::io::StdoutLock>| -> std::io::Result<()> {
            w.write_all(b"{\"samples\":[")?;
            for (i, s) in samples.iter().enumerate() {
                if i > 0 {
                    w.write_all(b",")?;
                }
                serde_json::to_writer(&mut *w, s)?;
            }
            w.write_all(b"]}\n")?;
            w.flush()
        };
        return write(&mut w).map_err(|e| Failure::Other(anyhow::anyhow!("cannot print: {e}")));
    }
    outln!(
        "{:>14} {:>13} {:>13} {:>13} {:>13} {:>13} {:>13} {:>12}",
        "t/s | f/Hz",
        "x_h/m",
        "y_h/m",
        "z_h/m",
        "alpha/rad",
        "beta/rad",
        "gamma/rad",
        "residual/m"
    );
    for s in &samples {
        let x = s.t_s.or(s.freq_hz).unwrap_or(f64::NAN);
        let u = s.u.or(s.u_re).unwrap_or([f64::NAN; 6]);
        out!("{x:>14.6e}");
        for v in u {
            out!(" {v:>13.5e}");
        }
        outln!(
            " {:>12.3e}{}",
            s.residual_m,
            if s.u_re.is_some() {
                "  (real parts)"
            } else {
                ""
            }
        );
    }
    Ok(())
}
