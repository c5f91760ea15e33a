//! `rwsim fit-kelvin` against synthetic step-and-hold records made from Table 1 (20 um steps at
//! about 50 um/s, held 30 s, sampled at 100 Hz, with measurement noise): the fit must give the
//! table back within 3 %. Bad records get clear errors.

mod common;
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

/// The record of six steps of Table 1: each step's Kelvin element acts on its own increment,
/// F = sum_k [c1_k dy_k(t) + q_k], q_k' = c2_k dy_k' - q_k / tau_k, integrated by RK4 at
/// 0.1 ms (finer than and independent of the fit's exact sample-to-sample update).
fn synthetic_record(noise_n: f64, noise_m: f64) -> String {
    let (dy, speed, hold, dt, rate) = (20e-6, 50e-6, 30.0, 1e-4, 100.0);
    let ramp = dy / speed;
    let period = ramp + hold;
    let t_end = 1.0 + 6.0 * period;
    let steps: Vec<(f64, f64, f64)> = (0..6)
        .map(|k| {
            let c2 = table1::C2_N_PER_M[k];
            (table1::C1_N_PER_M[k], c2, table1::D2_NS_PER_M[k] / c2)
        })
        .collect();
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
            let mut y = 0.0;
            let mut f = 0.0;
            for k in 0..6 {
                let (d, _) = inc(k, t);
                y += d;
                f += steps[k].0 * d + q[k];
            }
            let _ = writeln!(
                out,
                "{t:.4},{:e},{:e}",
                y + noise_m * noise.normal(),
                f + noise_n * noise.normal()
            );
            next_sample += 1.0 / rate;
        }
        for k in 0..6 {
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
    }
}
