//! `rwsim reconstruct` (Eq. 16-19): synthetic point motions of a rigid body, made by rotating
//! the points exactly (Rodrigues' formula, not the linearized Eq. 16), are reconstructed; noise
//! enters at the size least squares predicts; too few or collinear points are refused.

use crate::common;
use common::rwsim;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("reconstruct");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Nine points on a cylinder-like housing (radius 0.9 mm, length 2.3 mm), as in Fig. 7.
fn housing_points() -> Vec<(String, [f64; 3])> {
    (0..9)
        .map(|i| {
            let a = i as f64 * 2.0 * std::f64::consts::PI / 9.0;
            let y = -1.15e-3 + 2.3e-3 * (i % 3) as f64 / 2.0;
            (format!("p{i}"), [0.9e-3 * a.cos(), y, 0.9e-3 * a.sin()])
        })
        .collect()
}

/// The exact displacement of r under translation t and rotation vector w (Rodrigues).
fn moved(r: [f64; 3], t: [f64; 3], w: [f64; 3]) -> [f64; 3] {
    let th = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    if th == 0.0 {
        return t;
    }
    let k = [w[0] / th, w[1] / th, w[2] / th];
    let (c, s) = (th.cos(), th.sin());
    let kxr = [
        k[1] * r[2] - k[2] * r[1],
        k[2] * r[0] - k[0] * r[2],
        k[0] * r[1] - k[1] * r[0],
    ];
    let kdr = k[0] * r[0] + k[1] * r[1] + k[2] * r[2];
    let mut out = [0.0; 3];
    for i in 0..3 {
        let rot = r[i] * c + kxr[i] * s + k[i] * kdr * (1.0 - c);
        out[i] = rot - r[i] + t[i];
    }
    out
}

fn files(
    points: &[(String, [f64; 3])],
    rows: &[(f64, [f64; 3], [f64; 3])],
    noise: f64,
) -> (PathBuf, PathBuf) {
    // A fresh pair of names per call: the tests run in parallel, and two of them writing one
    // file would truncate it under the other's reader.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    let d = dir();
    let g = d.join(format!("points-{}-{noise}-{call}.csv", points.len()));
    let mut gt = String::from("point,x_m,y_m,z_m\n");
    for (n, r) in points {
        let _ = writeln!(gt, "{n},{:e},{:e},{:e}", r[0], r[1], r[2]);
    }
    std::fs::write(&g, gt).unwrap();
    let m = d.join(format!("motion-{}-{noise}-{call}.csv", points.len()));
    let mut header = vec!["t_s".to_string()];
    for (n, _) in points {
        for c in ["x", "y", "z"] {
            header.push(format!("{n}_u{c}_m"));
        }
    }
    let mut mt = header.join(",") + "\n";
    let mut seed = 12345u64;
    let mut gauss = || {
        let mut u = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64).max(1e-300)
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    };
    for (t, tr, w) in rows {
        let mut line = format!("{t:e}");
        for (_, r) in points {
            for v in moved(*r, *tr, *w) {
                let _ = write!(line, ",{:e}", v + noise * gauss());
            }
        }
        mt += &(line + "\n");
    }
    std::fs::write(&m, mt).unwrap();
    (g, m)
}

fn motions() -> Vec<(f64, [f64; 3], [f64; 3])> {
    (0..20)
        .map(|i| {
            let s = (i as f64 * 0.7).sin();
            (
                i as f64 * 1e-4,
                [2e-9 * s, 1e-8 * s, -3e-9 * s],
                [1e-6 * s, -2e-6 * s, 5e-7 * s],
            )
        })
        .collect()
}

fn run(g: &Path, m: &Path) -> (serde_json::Value, String, Option<i32>) {
    let (out, err, code) = rwsim(&[
        "reconstruct",
        "--geometry",
        g.to_str().unwrap(),
        m.to_str().unwrap(),
        "--json",
    ]);
    (serde_json::from_str(&out).unwrap_or_default(), err, code)
}

#[test]
fn synthetic_rigid_motions_are_recovered() {
    let (g, m) = files(&housing_points(), &motions(), 0.0);
    let (v, err, code) = run(&g, &m);
    assert_eq!(code, Some(0), "{err}");
    let samples = v["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 20);
    for (s, (t, tr, w)) in samples.iter().zip(motions()) {
        assert!((s["t_s"].as_f64().unwrap() - t).abs() <= 1e-15 * t);
        let u: Vec<f64> = s["u"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let expected = [tr[0], tr[1], tr[2], w[0], w[1], w[2]];
        // The linearized rotation (Eq. 16) is exact to second order in the angles (~1e-12).
        for k in 0..6 {
            let scale = if k < 3 { 1e-8 } else { 2e-6 };
            assert!(
                (u[k] - expected[k]).abs() < 1e-5 * scale,
                "t = {t}, u[{k}] = {} vs {}",
                u[k],
                expected[k]
            );
        }
        // What remains is the rotation's second-order term, |w|^2 |r| / 2 < 3e-15 m.
        assert!(s["residual_m"].as_f64().unwrap() < 3e-15, "{s}");
    }
}

#[test]
fn measurement_noise_enters_as_least_squares_predicts() {
    // With noise sigma on each of the 27 equations, the residual's RMS is sigma sqrt((27-6)/27).
    let sigma = 1e-10;
    let (g, m) = files(&housing_points(), &motions(), sigma);
    let (v, err, code) = run(&g, &m);
    assert_eq!(code, Some(0), "{err}");
    let res: Vec<f64> = v["samples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["residual_m"].as_f64().unwrap())
        .collect();
    let mean_sq = res.iter().map(|r| r * r).sum::<f64>() / res.len() as f64;
    let expected = sigma * sigma * 21.0 / 27.0;
    assert!(
        (mean_sq / expected - 1.0).abs() < 0.3,
        "{mean_sq:e} vs {expected:e}"
    );
    // The translation along y (1e-8 m) is still found to well within 1 %.
    for (s, (_, tr, _)) in v["samples"].as_array().unwrap().iter().zip(motions()) {
        let y = s["u"][1].as_f64().unwrap();
        assert!((y - tr[1]).abs() < 0.01 * 1e-8 + 1e-12, "{y} vs {}", tr[1]);
    }
}

#[test]
fn complex_amplitudes_are_reconstructed_part_by_part() {
    let points = housing_points();
    let d = dir();
    let g = d.join("points-complex.csv");
    let mut gt = String::from("point,x_m,y_m,z_m\n");
    for (n, r) in &points {
        let _ = writeln!(gt, "{n},{:e},{:e},{:e}", r[0], r[1], r[2]);
    }
    std::fs::write(&g, gt).unwrap();
    let (re, im) = (
        ([1e-9, 4e-9, 0.0], [1e-6, 0.0, -1e-6]),
        ([0.0, -2e-9, 1e-9], [0.0, 3e-7, 0.0]),
    );
    let mut header = vec!["freq_hz".to_string()];
    let mut line = "1000".to_string();
    for (n, r) in &points {
        let (a, b) = (moved(*r, re.0, re.1), moved(*r, im.0, im.1));
        for (k, c) in ["x", "y", "z"].iter().enumerate() {
            header.push(format!("{n}_u{c}_m_re"));
            header.push(format!("{n}_u{c}_m_im"));
            let _ = write!(line, ",{:e},{:e}", a[k], b[k]);
        }
    }
    let m = d.join("motion-complex.csv");
    std::fs::write(&m, header.join(",") + "\n" + &line + "\n").unwrap();
    let (v, err, code) = run(&g, &m);
    assert_eq!(code, Some(0), "{err}");
    let s = &v["samples"][0];
    assert_eq!(s["freq_hz"], 1000.0);
    assert!((s["u_re"][1].as_f64().unwrap() - 4e-9).abs() < 1e-13);
    assert!((s["u_im"][4].as_f64().unwrap() - 3e-7).abs() < 1e-11);
}

#[test]
fn too_few_or_collinear_points_are_refused() {
    let two: Vec<_> = housing_points().into_iter().take(2).collect();
    let (g, m) = files(&two, &motions(), 0.0);
    let (_, err, code) = run(&g, &m);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("at least 3"), "{err}");
    let line: Vec<_> = (0..4)
        .map(|i| (format!("q{i}"), [0.0, i as f64 * 1e-3, 0.0]))
        .collect();
    let (g, m) = files(&line, &motions(), 0.0);
    let (_, err, code) = run(&g, &m);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("rank deficiency") && err.contains("5 of the 6"),
        "{err}"
    );
}

/// Values no implant takes (a displacement of 1e308 m, which gave a row of -inf and NaN) are
/// refused, naming the file and the row; nothing non-finite is printed.
#[test]
fn absurd_displacements_and_positions_are_refused_with_the_row() {
    let (g, m) = files(&housing_points(), &motions(), 0.0);
    let text = std::fs::read_to_string(&m).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut cells: Vec<String> = lines[3].split(',').map(str::to_string).collect();
    cells[4] = "1e308".into();
    lines[3] = cells.join(",");
    let bad = dir().join("motion-absurd.csv");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let (v, err, code) = run(&g, &bad);
    assert_eq!(code, Some(2), "{err}");
    assert!(v.is_null(), "nothing printed");
    assert!(
        err.contains("motion-absurd.csv") && err.contains("data row 3") && err.contains("1e308"),
        "{err}"
    );
    let far = dir().join("points-far.csv");
    std::fs::write(
        &far,
        "point,x_m,y_m,z_m\na,0,0,0\nb,1e300,0,0\nc,0,1e-3,0\n",
    )
    .unwrap();
    let (_, err, code) = run(&far, &m);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("points-far.csv") && err.contains("line 3"),
        "{err}"
    );
}
