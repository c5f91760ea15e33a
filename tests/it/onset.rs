//! The onset that `rwsim liftoff` finds as the root of the held trial's smallest contact force
//! is the engine's own lift-off threshold: a unilateral trial (the driver's lift-off event)
//! stays on just below the reported bracket and lifts off just above it.

use rwsim::scenario::load_str;
use rwsim::system::{state::N, Driven, TimeModel};
use rwsim::transient::{simulate, Event, EventKind, Observer, Sample};

struct Lifts(bool);

impl Observer<N> for Lifts {
    fn sample(&mut self, _s: &Sample<N>) {}
    fn event(&mut self, e: &Event) {
        self.0 |= e.kind == EventKind::LiftOff && e.contact == "rwm";
    }
    fn keep_going(&mut self) -> bool {
        !self.0
    }
}

/// Whether a unilateral trial of `text`'s case at `freq_hz` and `amplitude_n` lifts off, with
/// the lift-off trials' duration and tolerances.
fn lifts(text: &str, freq_hz: f64, amplitude_n: f64) -> bool {
    let body = format!(
        "{text}\n[excitation]\nkind = \"sine\"\nfrequency_hz = {freq_hz}\namplitude_n = {amplitude_n:e}\nperiods = 20\n\
         [transient]\nrtol = 1e-6\natol_m = 1e-13\n"
    );
    let set = load_str("onset.toml", &body, &[]).unwrap();
    let case = &set.cases[0];
    let p = rwsim::analysis::prepare::prepare(case).unwrap();
    let settings = rwsim::analysis::prepare::transient_settings(
        &case.scenario.transient,
        &case.scenario.excitation,
    );
    let sys = Driven::new(&p.tm, &p.excitation, &[]);
    let tm: &TimeModel = &p.tm;
    let mut o = Lifts(false);
    // The observer stops the run at the lift-off (the driver reports it as interrupted).
    match simulate(&sys, tm.initial, tm.initial_modes(), &settings, &mut o) {
        Ok(_) | Err(rwsim::transient::TransientError::Interrupted { .. }) => o.0,
        Err(e) => panic!("{text}: {e}"),
    }
}

#[test]
fn the_unilateral_trial_lifts_off_just_above_the_onset_and_not_just_below() {
    let cases = [
        ("preload_n = 1e-3", 500.0),
        ("preload_n = 1e-3", 1000.0),
        ("preload_n = 1e-3", 2500.0),
        ("preload_n = 10e-3", 1000.0),
        ("preload_n = 2e-3\ncontact = \"layer\"", 1000.0),
    ];
    for (text, f) in cases {
        let set = load_str("onset.toml", text, &[]).unwrap();
        let case = &set.cases[0];
        let p = rwsim::analysis::liftoff::onset(case, 0, f).unwrap();
        let tol = case.scenario.analysis.liftoff_tolerance;
        // The bracket (lo, hi) has hi - lo <= tol hi around its midpoint, the onset.
        assert!(
            !lifts(text, f, p.onset_n * (1.0 - tol)),
            "{text} at {f} Hz: lifts below {:e} N",
            p.onset_n
        );
        assert!(
            lifts(text, f, p.onset_n * (1.0 + tol)),
            "{text} at {f} Hz: stays on above {:e} N",
            p.onset_n
        );
        assert!(p.trials <= 8, "{text} at {f} Hz: {} runs", p.trials);
    }
}

/// The THD of y_s \[%\] that `rwsim run` measures (its own distortion window, the last 36
/// whole periods; the transient tolerances; from the start) for `text`'s case driven at
/// `freq_hz` and `amplitude_n` for the ramp and `periods` periods.
fn run_thd_percent(text: &str, freq_hz: f64, amplitude_n: f64, periods: f64) -> f64 {
    let body = format!(
        "{text}\n[excitation]\nkind = \"sine\"\nfrequency_hz = {freq_hz}\namplitude_n = {amplitude_n:e}\nperiods = {periods}\n"
    );
    let set = load_str("thd.toml", &body, &[]).unwrap();
    let dir = crate::common::fresh_dir("onset", &format!("thd-{freq_hz}-{amplitude_n:e}"));
    let r = rwsim::analysis::run::run_case(&set, &set.cases[0], &dir.join("t.mcap")).unwrap();
    r.thd_percent.expect("a measured window")
}

/// liftoff's distortion figures continue the held trials at the bracket's ends with the
/// contact unilateral, over the 36 whole periods after the trial; a run from the start (`rwsim
/// run`: another sampling, other tolerances, the same window) at the bracket's ends, 0.05 %
/// below and above the onset, measures the same THD.
#[test]
fn the_distortion_at_the_onset_agrees_with_runs_from_the_start() {
    for (text, f) in [("preload_n = 1e-3", 1000.0), ("preload_n = 10e-3", 2500.0)] {
        let set = load_str("onset.toml", text, &[]).unwrap();
        let case = &set.cases[0];
        let p = rwsim::analysis::liftoff::onset(case, 0, f).unwrap();
        let a = &case.scenario.analysis;
        let ramp = case.scenario.excitation.ramp_periods;
        // The trial's ramp and liftoff_periods, then the window's 36 whole periods.
        let periods = (ramp + a.liftoff_periods).ceil() + 36.5 - ramp;
        let half = 0.5 * a.liftoff_tolerance;
        let below = run_thd_percent(text, f, p.onset_n * (1.0 - half), periods);
        let above = run_thd_percent(text, f, p.onset_n * (1.0 + half), periods);
        let (b, h) = (p.thd_below_percent.unwrap(), p.thd_above_percent.unwrap());
        assert!(
            (b - below).abs() <= 2e-3 * below,
            "{text} at {f} Hz: below {b} % against {below} %"
        );
        assert!(
            (h - above).abs() <= 2e-3 * above,
            "{text} at {f} Hz: above {h} % against {above} %"
        );
        // No distortion run from the start: the held trials were continued.
        assert!(p.trials <= 6, "{text} at {f} Hz: {} runs", p.trials);
    }
}
