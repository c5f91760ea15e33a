//! Benches of the studies (issue 14; targets on 2 cores, medians):
//! - a population of 10 000 samples in the frequency domain (statics and 200 frequencies
//!   each, two varied keys): 5 s or less;
//! - 1 000 samples with the time-domain onset at 1 kHz: 60 s or less;
//! - a 3-key calibration on 200 frequencies (`scenarios/calibrate.toml`): 2 s or less.

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;

const POPULATION: &str = "configuration = \"implanted\"\npreload_n = 5e-3\n\
[frequencies]\npoints = 200\n\
[population]\nsensitivities = false\nfrequencies_hz = [1000]\n\
[[population.vary]]\nkey = \"preload_n\"\ndistribution = \"lognormal\"\nmedian = 5e-3\ngsd = 2.0\nlow = 1e-3\nhigh = 50e-3\n\
[[population.vary]]\nkey = \"annular_ligament.stiffness_n_per_m\"\ndistribution = \"lognormal\"\nmedian = 1000\ngsd = 1.6\n";

fn studies(c: &mut Criterion) {
    let mut g = c.benchmark_group("studies");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    let fd =
        rwsim::scenario::load_str("pop.toml", POPULATION, &["population.samples=10000".into()])
            .unwrap();
    g.bench_function(
        "population 10000 samples, frequency domain, 200 frequencies",
        |b| {
            b.iter(|| {
                let r = rwsim::population::run(&fd, rwsim::interrupt::Interrupt::NEVER).unwrap();
                assert_eq!(r.failed, 0);
                std::hint::black_box(r)
            })
        },
    );
    let data_path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/g_act_measured.csv");
    let text = std::fs::read_to_string(&data_path).unwrap();
    // 200 frequencies: the sample's 120 points resampled on a finer grid by the model itself
    // would need the binary; the sample's points twice over (shifted by 0.1 %) give 240.
    let mut lines: Vec<(f64, f64)> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("f_hz"))
        .map(|l| {
            let (f, m) = l.split_once(',').unwrap();
            (f.parse().unwrap(), m.parse().unwrap())
        })
        .collect();
    let shifted: Vec<(f64, f64)> = lines.iter().map(|(f, m)| (f * 1.001, *m)).collect();
    lines.extend(shifted);
    lines.sort_by(|a, b| a.0.total_cmp(&b.0));
    lines.truncate(200);
    let csv: String = std::iter::once("f_hz,magnitude\n".to_string())
        .chain(lines.iter().map(|(f, m)| format!("{f:e},{m:e}\n")))
        .collect();
    let data = rwsim::calibrate::Data::parse("bench.csv", &csv).unwrap();
    let cal = rwsim::scenario::load_file(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/calibrate.toml"),
        &[],
    )
    .unwrap();
    g.bench_function("calibrate 3 keys, 200 frequencies", |b| {
        b.iter(|| std::hint::black_box(rwsim::calibrate::run(&cal, &data).unwrap()))
    });
    g.finish();
    let mut g = c.benchmark_group("studies-time-domain");
    g.sample_size(10).measurement_time(Duration::from_secs(180));
    let td = rwsim::scenario::load_str(
        "pop.toml",
        POPULATION,
        &[
            "population.samples=1000".into(),
            "population.time_domain=true".into(),
        ],
    )
    .unwrap();
    g.bench_function("population 1000 samples, time-domain onset at 1 kHz", |b| {
        b.iter(|| {
            std::hint::black_box(
                rwsim::population::run(&td, rwsim::interrupt::Interrupt::NEVER).unwrap(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, studies);
criterion_main!(benches);
