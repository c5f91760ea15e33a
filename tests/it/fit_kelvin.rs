//! `rwsim fit-kelvin` against synthetic step-and-hold records made from Table 1 (20 um steps at
//! about 50 um/s, held 30 s, sampled at 100 Hz, with measurement noise): the fit must give the
//! table back within 3 %. Bad records get clear errors.

use crate::common;
use common::rwsim;
use rwsim::reference::table1;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A small deterministic normal generator (xorshift64* and Box-Muller).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// How a synthetic record is made.
#[derive(Clone, Copy)]
struct Synth {
    /// Steps of Table 1 (1 to 6).
    steps: usize,
    /// Hold after each ramp \[s\].
    hold_s: f64,
    /// Sample rate \[Hz\].
    rate_hz: f64,
    /// Force noise, standard deviation \[N\].
    noise_n: f64,
    /// Displacement noise \[m\].
    noise_m: f64,
    /// Displacement drift of the rig \[m/s\].
    drift_m_per_s: f64,
    /// Displacement outliers (spikes of 5 um) spread over the record.
    outliers: usize,
    /// Without the Maxwell branch (c2 = 0: a purely elastic membrane).
    elastic: bool,
}

const TABLE1_PROTOCOL: Synth = Synth {
    steps: 6,
    hold_s: 30.0,
    rate_hz: 100.0,
    noise_n: 0.0,
    noise_m: 0.0,
    drift_m_per_s: 0.0,
    outliers: 0,
    elastic: false,
};

/// The record of the protocol with the given noise.
fn synthetic_record(noise_n: f64, noise_m: f64) -> String {
    synthetic(Synth {
        noise_n,
        noise_m,
        ..TABLE1_PROTOCOL
    })
}

/// A record of steps of Table 1: each step's Kelvin element acts on its own increment,
/// F = sum_k [c1_k dy_k(t) + q_k], q_k' = c2_k dy_k' - q_k / tau_k, integrated by RK4 at
/// 0.1 ms (finer than and independent of the fit's exact sample-to-sample update).
fn synthetic(o: Synth) -> String {
    let (dy, speed, hold, dt, rate) = (20e-6, 50e-6, o.hold_s, 1e-4, o.rate_hz);
    let (noise_n, noise_m) = (o.noise_n, o.noise_m);
    let ramp = dy / speed;
    let period = ramp + hold;
    let t_end = 1.0 + o.steps as f64 * period;
    let steps: Vec<(f64, f64, f64)> = (0..6)
        .map(|k| {
            let c2 = table1::C2_N_PER_M[k];
            let c2 = if o.elastic { 0.0 } else { c2 };
            (
                table1::C1_N_PER_M[k],
                c2,
                table1::D2_NS_PER_M[k] / table1::C2_N_PER_M[k],
            )
        })
        .collect();
    let n_samples = (t_end * rate) as usize;
    let outlier_every = n_samples / (o.outliers + 1);
    let mut sample_index = 0usize;
    // Increment of step k at time t and its rate.
    let inc = |k: usize, t: f64| -> (f64, f64) {
        let t0 = 1.0 + k as f64 * period;
        if t <= t0 {
            (0.0, 0.0)
        } else if t < t0 + ramp {
            (speed * (t - t0), speed)
        } else {
            (dy, 0.0)
        }
    };
    let mut q = [0.0f64; 6];
    let mut out = String::from("t_s,y_m,f_n\n");
    let mut noise = Noise(0x9E37_79B9_7F4A_7C15);
    let mut t = 0.0;
    let mut next_sample = 0.0;
    let n = (t_end / dt).round() as usize;
    for _ in 0..=n {
        if t >= next_sample - 1e-12 {
            let mut y = o.drift_m_per_s * t;
            let mut f = 0.0;
            for k in 0..o.steps {
                let (d, _) = inc(k, t);
                y += d;
                f += steps[k].0 * d + q[k];
            }
            sample_index += 1;
            if o.outliers > 0 && sample_index.is_multiple_of(outlier_every) {
                y += 5e-6;
            }
            let _ = writeln!(
                out,
                "{t:.6},{:e},{:e}",
                y + noise_m * noise.normal(),
                f + noise_n * noise.normal()
            );
            next_sample += 1.0 / rate;
        }
        for k in 0..o.steps {
            let (_, c2, tau) = steps[k];
            let rhs = |t: f64, q: f64| c2 * inc(k, t).1 - q / tau;
            let k1 = rhs(t, q[k]);
            let k2 = rhs(t + dt / 2.0, q[k] + dt / 2.0 * k1);
            let k3 = rhs(t + dt / 2.0, q[k] + dt / 2.0 * k2);
            let k4 = rhs(t + dt, q[k] + dt * k3);
            q[k] += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        t += dt;
    }
    out
}

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fit_kelvin");
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_synthetic_table_1_record_gives_table_1_back() {
    let path = dir().join("table1.csv");
    // 1 uN of force noise (0.25 % of the first step's force), 2 nm of displacement noise.
    std::fs::write(&path, synthetic_record(1e-6, 2e-9)).unwrap();
    let (stdout, err, code) = rwsim(&["fit-kelvin", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 6);
    for (k, s) in steps.iter().enumerate() {
        let c2 = table1::C2_N_PER_M[k];
        for (key, expected) in [
            ("c1_n_per_m", table1::C1_N_PER_M[k]),
            ("c2_n_per_m", c2),
            ("d2_ns_per_m", table1::D2_NS_PER_M[k]),
            ("tau_s", table1::D2_NS_PER_M[k] / c2),
        ] {
            let got = s[key].as_f64().unwrap();
            assert!(
                (got / expected - 1.0).abs() < 0.03,
                "step {}: {key} = {got}, Table 1 {expected}",
                k + 1
            );
        }
        let y = s["y_m"].as_f64().unwrap();
        assert!(
            (y / (20e-6 * (k + 1) as f64) - 1.0).abs() < 1e-3,
            "step {}: y {y}",
            k + 1
        );
        assert!(s["rms_residual_n"].as_f64().unwrap() < 2e-6);
    }
    for key in ["c1", "c2", "d2"] {
        assert_eq!(v["polynomials"][key].as_array().unwrap().len(), 4, "{key}");
    }
    // The plot of record and fit.
    let svg = dir().join("fit.svg");
    let (_, err, code) = rwsim(&[
        "fit-kelvin",
        path.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("force [mN]") && text.contains("fitted"));
    // The table and the scenario fragment, which rwsim loads.
    let (text, _, code) = rwsim(&["fit-kelvin", path.to_str().unwrap()]);
    assert_eq!(code, Some(0));
    assert!(
        text.contains("c1 [N/m]") && text.contains("[rwm]"),
        "{text}"
    );
    let fragment = &text[text.find("[rwm]").unwrap()..];
    let set = rwsim::scenario::load_str("fragment.toml", fragment, &[]).unwrap();
    let law = &set.cases[0].validated.model.ear.rwm;
    assert!((law.c1_n_per_m(60e-6) / 51.0 - 1.0).abs() < 0.1);
}

#[test]
fn bad_records_are_refused_clearly() {
    let cases = [
        (
            "flat.csv",
            "t_s,y_m,f_n\n".to_string()
                + &(0..200)
                    .map(|i| format!("{},0,0\n", i as f64 * 0.01))
                    .collect::<String>(),
            "no steps",
        ),
        (
            "nan.csv",
            "t_s,y_m,f_n\n0,0,0\n0.01,NaN,0\n".to_string(),
            "finite",
        ),
        (
            "order.csv",
            "t_s,y_m,f_n\n".to_string()
                + &(0..50)
                    .map(|i| format!("{},0,0\n", if i == 20 { 0.1 } else { i as f64 * 0.01 }))
                    .collect::<String>(),
            "time does not increase",
        ),
        (
            "columns.csv",
            "t,y,f\n0,0,0\n".to_string(),
            "no column `t_s`",
        ),
    ];
    let long = "x".repeat(1_000_000);
    let cases: Vec<(&str, String, &str)> = cases
        .into_iter()
        .chain([(
            "long_field.csv",
            format!("t_s,y_m,f_n\n0,0,{long}\n"),
            "is not a number",
        )])
        .collect();
    for (name, text, fragment) in cases {
        let path = dir().join(name);
        std::fs::write(&path, text).unwrap();
        let (stdout, err, code) = rwsim(&["fit-kelvin", path.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(stdout.is_empty());
        assert!(
            err.contains(fragment) && err.contains(name),
            "{name}: {err}"
        );
        assert!(!err.contains("panicked"));
        assert!(err.len() < 1000, "{name}: a {} byte message", err.len());
    }
    // A byte-order mark before the header is no part of the first column's name.
    let (v, err, code) = fit_of(
        "bom.csv",
        &format!("\u{feff}{}", synthetic_record(1e-6, 2e-9)),
    );
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["steps"].as_array().unwrap().len(), 6);
}

/// The fitted steps of a record through the binary: (JSON, stderr, exit code).
fn fit_of(name: &str, text: &str) -> (serde_json::Value, String, Option<i32>) {
    let path = dir().join(name);
    std::fs::write(&path, text).unwrap();
    let (stdout, err, code) = rwsim(&["fit-kelvin", path.to_str().unwrap(), "--json"]);
    (serde_json::from_str(&stdout).unwrap_or_default(), err, code)
}

/// Noise of 1 % of the step (0.2 um of displacement, 14 uN of force: 1 % of the first step's
/// peak force), a drift of the rig of 1 nm/s and a few displacement spikes, at 10 Hz, 100 Hz
/// and 10 kHz: every step is found, and c1, c2 and tau come back within 4 standard errors
/// and 12 % of Table 1. At 10 Hz a ramp of 0.4 s is four samples, and its corners fall between
/// them: the fit's piecewise-linear displacement moves the onset of the relaxation by up to
/// half a sample, dt / (2 tau) = 10 % of the branch; there the bound is 25 %.
#[test]
fn noisy_drifting_records_at_10_hz_to_10_khz_give_table_1_back() {
    let cases = [
        (10.0, 6, 30.0, 0.25),
        (100.0, 6, 30.0, 0.12),
        (500.0, 6, 30.0, 0.12),
        (1e4, 2, 8.0, 0.12),
    ];
    for (rate, steps, hold, tol) in cases {
        let o = Synth {
            steps,
            hold_s: hold,
            rate_hz: rate,
            noise_n: 14e-6,
            noise_m: 0.2e-6,
            drift_m_per_s: 1e-9,
            outliers: 3,
            elastic: false,
        };
        let (v, err, code) = fit_of(&format!("noisy-{rate}.csv"), &synthetic(o));
        assert_eq!(code, Some(0), "{rate} Hz: {err}");
        let got = v["steps"].as_array().unwrap();
        assert_eq!(got.len(), steps, "{rate} Hz: {v}");
        for (k, s) in got.iter().enumerate() {
            let c2 = table1::C2_N_PER_M[k];
            for (key, se, want, tol) in [
                (
                    "c1_n_per_m",
                    "c1_std_error_n_per_m",
                    table1::C1_N_PER_M[k],
                    tol,
                ),
                ("c2_n_per_m", "c2_std_error_n_per_m", c2, tol),
                ("tau_s", "tau_std_error_s", table1::D2_NS_PER_M[k] / c2, tol),
            ] {
                let (x, e) = (s[key].as_f64().unwrap(), s[se].as_f64().unwrap());
                assert!(
                    e > 0.0 && e.is_finite(),
                    "{rate} Hz step {k}: {key} error {e}"
                );
                assert!(
                    (x / want - 1.0).abs() < tol || (x - want).abs() < 4.0 * e,
                    "{rate} Hz step {}: {key} = {x} +- {e}, Table 1 {want}",
                    k + 1
                );
            }
        }
    }
}

/// A purely elastic step (c2 = 0) says that tau and d2 are undetermined instead of printing a
/// number; no scenario fragment is made from it.
#[test]
fn a_purely_elastic_step_leaves_tau_undetermined_and_says_so() {
    let o = Synth {
        steps: 1,
        hold_s: 10.0,
        noise_n: 1e-6,
        noise_m: 2e-9,
        elastic: true,
        ..TABLE1_PROTOCOL
    };
    let (v, err, code) = fit_of("elastic.csv", &synthetic(o));
    assert_eq!(code, Some(0), "{err}");
    let s = &v["steps"][0];
    assert!(
        (s["c1_n_per_m"].as_f64().unwrap() / 21.0 - 1.0).abs() < 0.02,
        "{s}"
    );
    assert!(
        s.get("tau_s").is_none() && s.get("d2_ns_per_m").is_none(),
        "{s}"
    );
    let w = v["warnings"].as_array().unwrap();
    assert!(
        w[0].as_str().unwrap().contains("no relaxation resolved"),
        "{w:?}"
    );
    let path = dir().join("elastic.csv");
    let (text, _, _) = rwsim(&["fit-kelvin", path.to_str().unwrap()]);
    assert!(
        text.contains("no scenario fragment") && !text.contains("[rwm]"),
        "{text}"
    );
}

/// A record whose force falls as the membrane is indented gives a negative stiffness: refused
/// (exit 2), never a fragment.
#[test]
fn a_non_physical_fit_is_refused() {
    let text = synthetic(Synth {
        steps: 2,
        hold_s: 5.0,
        noise_n: 1e-6,
        ..TABLE1_PROTOCOL
    });
    let flipped: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                return format!("{l}\n");
            }
            let c: Vec<&str> = l.split(',').collect();
            let f: f64 = c[2].parse().unwrap();
            format!("{},{},{:e}\n", c[0], c[1], -f)
        })
        .collect();
    let (v, err, code) = fit_of("negative.csv", &flipped);
    assert_eq!(code, Some(2), "{err}");
    assert!(v.is_null());
    assert!(
        err.contains("not physical") && err.contains("negative.csv"),
        "{err}"
    );
}
