//! Distortion reported by `rwsim run` against a second method: the harmonics fitted by linear
//! least squares ([1, cos k w t, sin k w t], k = 1..10) to the recorded y_s over the reported
//! window, read back from the recording.

use crate::common;
use common::rwsim;
use nalgebra::{DMatrix, DVector};
use std::path::Path;

fn fitted_thd_percent(t: &[f64], y: &[f64], f: f64) -> (f64, Vec<f64>) {
    let w = 2.0 * std::f64::consts::PI * f;
    let cols = 21;
    let a = DMatrix::from_fn(t.len(), cols, |i, j| match j {
        0 => 1.0,
        j if j % 2 == 1 => ((j as f64 + 1.0) / 2.0 * w * t[i]).cos(),
        j => (j as f64 / 2.0 * w * t[i]).sin(),
    });
    let b = DVector::from_column_slice(y);
    let x = a.svd(true, true).solve(&b, 1e-14).unwrap();
    let amp: Vec<f64> = (1..=10)
        .map(|k| (x[2 * k - 1].powi(2) + x[2 * k].powi(2)).sqrt())
        .collect();
    let thd = 100.0 * amp[1..].iter().map(|a| a * a).sum::<f64>().sqrt() / amp[0];
    (thd, amp)
}

#[test]
fn reported_thd_matches_a_least_squares_fit_of_the_recording() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("distortion");
    std::fs::create_dir_all(&dir).unwrap();
    for fraction in ["0.5", "1.1"] {
        let out = dir.join(format!("d{fraction}.mcap"));
        // 64 samples per period: the recording holds every sample the analysis used.
        let (stdout, err, code) = rwsim(&[
            "run",
            "--set",
            &format!("excitation.amplitude_fraction_of_fe_ad={fraction}"),
            "--set",
            "transient.samples_per_period=64",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(0), "{err}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let c = &v["cases"][0];
        let [a, b] = [0, 1].map(|i| c["distortion_window_s"][i].as_f64().unwrap());
        let bytes = std::fs::read(&out).unwrap();
        let (mut t, mut y) = (Vec::new(), Vec::new());
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            if m.channel.topic != "/state" {
                continue;
            }
            let s = common::decoded(&m);
            let ts = s["t_s"].as_f64().unwrap();
            // Grid samples only: t a whole multiple of 1/64 ms.
            let k = ts * 64e3;
            if ts >= a && ts <= b && (k - k.round()).abs() < 1e-6 {
                t.push(ts);
                y.push(s["u_cf_m"].as_f64().unwrap() / rwsim::reference::table2::I_H);
            }
        }
        assert_eq!(t.len(), 36 * 64, "window samples");
        let (thd, amp) = fitted_thd_percent(&t, &y, 1000.0);
        let reported = c["thd_percent"].as_f64().unwrap();
        assert!(
            (reported / thd - 1.0).abs() < 1e-6,
            "{fraction} F_e,ad: THD {reported} % reported, {thd} % fitted"
        );
        let h2 = c["harmonics_db"][0].as_f64().unwrap();
        assert!((h2 - 20.0 * (amp[1] / amp[0]).log10()).abs() < 1e-6);
        assert_eq!(c["periodicity"], "T");
    }
}
