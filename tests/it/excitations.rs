//! Step and chirp excitations through the engine, against closed forms and the frequency domain.

use rwsim::analysis::prepare::{excitation_of, simulate_ear, transient_settings};
use rwsim::linear::LinearModel;
use rwsim::scenario::load_str;
use rwsim::statics::equilibrium;
use rwsim::system::{state, TimeModel};
use rwsim::transient::{Capture, EventKind};

fn run(text: &str, amplitude_n: f64) -> (TimeModel, Capture<{ state::N }>) {
    let set = load_str("excitation-test.toml", text, &[]).unwrap();
    let case = &set.cases[0];
    let m = &case.validated.model;
    let eq = equilibrium(m, m.preload_n.unwrap()).unwrap();
    let tm = TimeModel::new(m, &eq);
    let x = &case.scenario.excitation;
    let mut cap = Capture::default();
    simulate_ear(
        &tm,
        &excitation_of(x, amplitude_n),
        &transient_settings(&case.scenario.transient, x),
        &mut cap,
    )
    .unwrap();
    (tm, cap)
}

#[test]
fn a_force_step_settles_where_only_the_seismic_mass_moves() {
    // F_e acts +F on the seismic mass and -F on the housing: no net force on the FMT, so
    // statically the housing stays put and the inner spring carries F: u_sm - u_h = F / c_i.
    let f = 1e-5;
    let (tm, cap) = run(
        r#"
        [excitation]
        kind = "step"
        step_time_s = 0.01
        duration_s = 1.0
        [transient]
        sample_rate_hz = 20000
        "#,
        f,
    );
    assert!(!cap.events.iter().any(|e| e.kind == EventKind::LiftOff));
    let before: Vec<_> = cap.samples.iter().filter(|s| s.t_s < 0.01).collect();
    // At rest within the integration's tolerance: the default atol on displacements is
    // 1e-15 m, and the per-segment method takes the explicit core for the 10 ms before the
    // step, whose error control allows local errors of that order, accumulated over its steps
    // (measured 2.5e-15 m with Verner's pair, 9.6e-16 m with Tsitouras'; ESDIRK 3(4) 1e-18 m).
    let atol = rwsim::scenario::types::TransientSpec::default().atol_m;
    assert!(before
        .iter()
        .all(|s| s.x[state::SM].abs() < 5.0 * atol && s.input_n == 0.0));
    // The mean over the last 0.5 s (the lightly damped inner mode averages out).
    let tail: Vec<_> = cap.samples.iter().filter(|s| s.t_s >= 0.5).collect();
    let n = tail.len() as f64;
    let rel = tail
        .iter()
        .map(|s| s.x[state::SM] - s.x[state::H])
        .sum::<f64>()
        / n;
    let uh = tail.iter().map(|s| s.x[state::H]).sum::<f64>() / n;
    let expected = f / tm.model.actuator.c_i_n_per_m;
    assert!(
        (rel / expected - 1.0).abs() < 2e-3,
        "u_sm - u_h = {rel:e} vs F/c_i = {expected:e}"
    );
    assert!(uh.abs() < 1e-3 * expected, "the housing moved by {uh:e}");
}

#[test]
fn a_chirp_peaks_where_the_frequency_response_does() {
    // 1 mN preload, a slow chirp 200 Hz -> 1000 Hz at a small amplitude: the housing's largest
    // excursion comes when the instantaneous frequency crosses the first resonance of G_act.
    let text = r#"
        [excitation]
        kind = "chirp"
        frequency_hz = 200
        chirp_end_hz = 1000
        duration_s = 1.0
        ramp_periods = 5
        [transient]
        samples_per_period = 40
        "#;
    let set = load_str("c", text, &[]).unwrap();
    let m = &set.cases[0].validated.model;
    let eq = equilibrium(m, 1e-3).unwrap();
    let lin = LinearModel::implanted(m, &eq);
    // The resonance from the frequency domain: the maximum of |G_act| on a fine grid.
    let f_res = (200..1000)
        .map(|f| f as f64)
        .max_by(|a, b| {
            let ga = lin.respond(*a).unwrap().y_h.unwrap().norm();
            let gb = lin.respond(*b).unwrap().y_h.unwrap().norm();
            ga.total_cmp(&gb)
        })
        .unwrap();
    let (_, cap) = run(text, 1e-5);
    assert!(!cap.events.iter().any(|e| e.kind == EventKind::LiftOff));
    let peak = cap
        .samples
        .iter()
        .filter(|s| s.t_s > 0.05)
        .max_by(|a, b| a.x[state::H].abs().total_cmp(&b.x[state::H].abs()))
        .unwrap();
    let f_at_peak = 200.0 + 800.0 * peak.t_s;
    assert!(
        (f_at_peak / f_res - 1.0).abs() < 0.05,
        "largest excursion at {f_at_peak} Hz, resonance of |G_act| at {f_res} Hz"
    );
}
