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

/// Issue 13's speed targets: 10 s of speech-shaped noise at 44.1 kHz (made here by
/// `rwsim::audio::synth`, as samples/sounds/speech-shaped.wav is, but longer and faster),
/// 80 dB SPL, 1 mN preload, recorded at 4 kHz (target <= 2 s); and the lift-off level
/// bisection of the shipped 4 s speech scenario (target <= 20 s for one sound).
fn audio(c: &mut Criterion) {
    let out = std::env::temp_dir().join("rwsim-bench-audio");
    std::fs::create_dir_all(&out).unwrap();
    let fs = 44_100.0;
    let x = rwsim::audio::synth::speech_shaped_noise(fs, 10.0, 0.1, 2024);
    rwsim::audio::wav::write_pcm16(
        &out.join("speech-10s.wav"),
        fs as u32,
        &x,
        "speech",
        "synthetic bench sound",
    )
    .unwrap();
    let scenario = out.join("speech-10s.toml");
    std::fs::write(
        &scenario,
        "preload_n = 1e-3\n[analysis]\nband_hz = [100.0, 8000.0]\n[transient]\nsample_rate_hz = 4000.0\n[excitation]\nkind = \"audio\"\nfile = \"speech-10s.wav\"\nlevel_db_spl = 80.0\nramp_s = 0.02\n",
    )
    .unwrap();
    let rec = out.join("speech.mcap");
    let mut g = c.benchmark_group("process-audio");
    g.sample_size(10).measurement_time(Duration::from_secs(30));
    g.bench_function("rwsim run 10 s speech at 44.1 kHz, 80 dB SPL", |b| {
        b.iter(|| {
            rwsim(&[
                "run",
                scenario.to_str().unwrap(),
                "--out",
                rec.to_str().unwrap(),
            ])
        })
    });
    g.bench_function("rwsim liftoff scenarios/audio-speech.toml", |b| {
        b.iter(|| rwsim(&["liftoff", "scenarios/audio-speech.toml"]))
    });
    g.finish();
}

criterion_group!(benches, process, audio);
criterion_main!(benches);
