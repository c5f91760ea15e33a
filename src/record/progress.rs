//! A progress bar (indicatif) as an observer of a trajectory: simulated time against the end
//! time. It stays hidden for the first second of wall time, so short runs print nothing, and
//! indicatif draws nothing when stderr is not a terminal.

use crate::transient::{Event, Observer, Sample};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::{Duration, Instant};

/// Wall time before the bar appears.
pub const SHOW_AFTER: Duration = Duration::from_secs(1);

/// Shows the simulated time of one run.
pub struct Progress {
    bar: ProgressBar,
    multi: Option<MultiProgress>,
    start: Instant,
    shown: bool,
    t_end_s: f64,
    /// Samples seen, and the bar's position last drawn (in 1/1000 of the run).
    seen: u64,
    position: u64,
}

impl Progress {
    /// A bar for a run to `t_end_s` labelled `label`, drawn in `multi` (several runs at once)
    /// or alone on stderr.
    pub fn new(label: &str, t_end_s: f64, multi: Option<&MultiProgress>) -> Self {
        let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{prefix} [{bar:30}] {percent:>3}% {msg} (eta {eta})")
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix(label.to_string());
        Self {
            bar,
            multi: multi.cloned(),
            start: Instant::now(),
            shown: false,
            t_end_s,
            seen: 0,
            position: u64::MAX,
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl<const N: usize> Observer<N> for Progress {
    /// At most one update per thousandth of the run (a long audio run has millions of samples;
    /// formatting each one's message cost 8 % of the run).
    fn sample(&mut self, s: &Sample<N>) {
        self.seen += 1;
        if !self.shown && self.seen.is_multiple_of(64) && self.start.elapsed() >= SHOW_AFTER {
            self.shown = true;
            self.bar = match &self.multi {
                Some(m) => m.add(self.bar.clone()),
                None => {
                    self.bar.set_draw_target(ProgressDrawTarget::stderr());
                    self.bar.clone()
                }
            };
        }
        if self.shown {
            let frac = (s.t_s / self.t_end_s).clamp(0.0, 1.0);
            let position = (frac * 1000.0) as u64;
            if position != self.position {
                self.position = position;
                self.bar.set_position(position);
                self.bar.set_message(format!("t = {:.4} s", s.t_s));
            }
        }
    }
    fn event(&mut self, _e: &Event) {}
}
