//! Benches of the analyses of issue 5 (targets on 2 cores):
//! - `liftoff scenarios/preload.toml` at 20 frequencies (6 preloads, 120 onsets by bisection
//!   plus the distortion runs): 5 s or less;
//! - `creep` of 1 h simulated with 12 probes (scenarios/creep.toml, both suspensions): 2 s or
//!   less.

use criterion::{criterion_group, criterion_main, Criterion};
use rwsim::analysis::{creep, liftoff, watch::RunOptions};
use std::time::Duration;

fn scenario(name: &str, sets: &[&str]) -> rwsim::scenario::ScenarioSet {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    rwsim::scenario::load_file(&path, &sets).unwrap()
}

fn analyses(c: &mut Criterion) {
    let mut g = c.benchmark_group("analyses");
    g.sample_size(10).measurement_time(Duration::from_secs(40));
    let preload = scenario("preload.toml", &[]);
    let freqs: Vec<f64> = (0..20)
        .map(|i| 200.0 * (4000.0f64 / 200.0).powf(i as f64 / 19.0))
        .collect();
    g.bench_function("liftoff preload.toml, 20 frequencies", |b| {
        b.iter(|| {
            let pts = liftoff::run(&preload, &freqs, None, rwsim::interrupt::Interrupt::NEVER);
            assert!(pts.iter().all(|p| p.is_ok()));
            std::hint::black_box(pts)
        })
    });
    let hold = scenario("creep.toml", &["excitation.duration_s=3600"]);
    g.bench_function("creep 1 h, 12 probes, 2 cases", |b| {
        b.iter(|| {
            let r = creep::run(&hold, None, true, RunOptions::default());
            assert!(r
                .iter()
                .all(|c| c.as_ref().is_ok_and(|c| c.probes.len() == 13)));
            std::hint::black_box(r)
        })
    });
    g.finish();
}

criterion_group!(benches, analyses);
criterion_main!(benches);
