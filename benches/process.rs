//! The whole-process rows of issue 11's table: the `rwsim` binary as a user runs it, start to
//! exit, output discarded (recordings to a temporary folder). Medians on this 2-core machine
//! are quoted in docs/PERFORMANCE.md.

use criterion::{criterion_group, criterion_main, Criterion};
use std::process::{Command, Stdio};
use std::time::Duration;

fn rwsim(args: &[&str]) {
    let s = Command::new(env!("CARGO_BIN_EXE_rwsim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("rwsim runs");
    assert!(s.success(), "rwsim {args:?}");
}

fn process(c: &mut Criterion) {
    let out = std::env::temp_dir().join("rwsim-bench-process");
    std::fs::create_dir_all(&out).unwrap();
    let rec = out.join("default.mcap");
    let rec = rec.to_str().unwrap();
    let mut g = c.benchmark_group("process");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    g.bench_function("rwsim run (default, with its recording)", |b| {
        b.iter(|| rwsim(&["run", "--out", rec]))
    });
    g.bench_function("rwsim run (default x10 duration)", |b| {
        b.iter(|| rwsim(&["run", "--set", "excitation.periods=1170", "--out", rec]))
    });
    g.bench_function("rwsim creep scenarios/creep.toml", |b| {
        b.iter(|| rwsim(&["creep", "scenarios/creep.toml"]))
    });
    g.bench_function("rwsim freq scenarios/preload.toml", |b| {
        b.iter(|| rwsim(&["freq", "scenarios/preload.toml"]))
    });
    g.finish();
    let mut g = c.benchmark_group("process-sweep");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("rwsim liftoff scenarios/preload.toml", |b| {
        b.iter(|| rwsim(&["liftoff", "scenarios/preload.toml"]))
    });
    g.finish();
}

criterion_group!(benches, process);
criterion_main!(benches);
