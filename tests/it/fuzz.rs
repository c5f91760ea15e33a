//! A seeded mutation test of the scenario loader and of `freq` and `run`: the shipped
//! scenarios with numbers replaced by extremes (0, negative, 1e308, 5e-324, NaN, inf), wrong
//! types, deleted and duplicated lines, unknown keys, unicode and truncation. Every case must
//! end within a bounded time, and either succeed with finite output, or refuse the input
//! (exit 2) naming the file, or (a run only) stop where the model does not hold (exit 1 with
//! an error event); it must never panic.
//!
//! `RWSIM_FUZZ_CASES=5000 cargo test --release --test it fuzz::` runs more cases (default 240);
//! `RWSIM_FUZZ_SEED` picks another seed.

use crate::common;
use common::Rng;
use std::path::{Path, PathBuf};
use std::time::Duration;

const EXTREMES: [&str; 14] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "5e-324",
    "nan",
    "inf",
    "-inf",
    "1e6",
    "1e-12",
    "\"text\"",
    "true",
    "[1, 2]",
    "{ a = 1 }",
];

/// One mutation of `text`.
fn mutate(text: &str, rng: &mut Rng) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    if out.is_empty() {
        out.push(String::new());
    }
    let i = rng.below(out.len());
    match rng.below(8) {
        // A value replaced by an extreme (where the line assigns one).
        0..=2 => {
            if let Some((k, _)) = out[i].split_once('=') {
                out[i] = format!("{k}= {}", EXTREMES[rng.below(EXTREMES.len())]);
            } else {
                out.insert(
                    i,
                    format!("preload_n = {}", EXTREMES[rng.below(EXTREMES.len())]),
                );
            }
        }
        3 => {
            out.remove(i);
        }
        4 => {
            let l = out[i].clone();
            out.insert(i, l);
        }
        5 => out.insert(i, "zzz_unknown = 1".into()),
        6 => out.insert(i, "ünïcödé = \"☃\"".into()),
        _ => {
            let all = out.join("\n");
            let mut cut = rng.below(all.len().max(1));
            while !all.is_char_boundary(cut) {
                cut -= 1;
            }
            return all[..cut].to_string();
        }
    }
    out.join("\n")
}

/// A short sine run (5 periods at 1 kHz, 10 samples a period) recorded in `dir`.
fn short_recording(dir: &Path, compression: &str) -> PathBuf {
    let scenario = dir.join("short.toml");
    std::fs::write(
        &scenario,
        "preload_n = 1e-3\n[excitation]\nfrequency_hz = 1000.0\namplitude_n = 0.0013\n\
         ramp_periods = 5\nperiods = 5\n[transient]\nsamples_per_period = 10\n",
    )
    .unwrap();
    let rec = dir.join(match compression {
        "zstd" => "short.mcap".to_string(),
        c => format!("short-{c}.mcap"),
    });
    let compression = format!("recording.compression={compression}");
    let args = [
        "run",
        scenario.to_str().unwrap(),
        "--set",
        &compression,
        "--out",
        rec.to_str().unwrap(),
    ];
    let (_, err, code) = run_bounded(&args, Duration::from_secs(60));
    assert_eq!(code, Some(0), "{err}");
    rec
}

/// rwsim run from the package's folder with a time limit: (stdout, stderr, exit code).
fn run_bounded(args: &[&str], limit: Duration) -> (String, String, Option<i32>) {
    common::rwsim_in(Path::new(env!("CARGO_MANIFEST_DIR")), &[], args, limit)
}

fn non_finite(text: &str) -> bool {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .any(|w| matches!(w, "NaN" | "nan" | "inf" | "null"))
}

#[test]
fn mutated_scenarios_are_run_or_refused_never_a_panic() {
    let cases: usize = env_or("RWSIM_FUZZ_CASES", 240);
    let seed: u64 = env_or("RWSIM_FUZZ_SEED", 0x00f0_0d5e_ed00_0001);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut sources: Vec<(String, String)> = std::fs::read_dir(root.join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    sources.sort();
    let dir: PathBuf = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = Rng(seed);
    let mut tally = [0usize; 3];
    for k in 0..cases {
        let (name, text) = &sources[rng.below(sources.len())];
        let mut mutated = mutate(text, &mut rng);
        if rng.below(3) == 0 {
            mutated = mutate(&mutated, &mut rng);
        }
        let file = dir.join(format!("case{k}-{name}"));
        std::fs::write(&file, &mutated).unwrap();
        let f = file.to_str().unwrap();
        let out = dir.join(format!("case{k}.mcap"));
        // A run is short whatever the mutation asks: the limits cap its work.
        let run_args = [
            "run",
            f,
            "--set",
            "limits.max_steps=400000",
            "--set",
            "limits.max_samples=50000",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ];
        let freq_args = ["freq", f, "--json"];
        let args: &[&str] = if k % 3 == 0 { &run_args } else { &freq_args };
        let (stdout, stderr, code) = run_bounded(args, Duration::from_secs(60));
        let what = format!("case {k} ({name}, seed {seed}): {args:?}\n--- scenario\n{mutated}\n--- stderr\n{stderr}");
        assert!(!stderr.contains("panicked"), "a panic: {what}");
        match code {
            Some(0) => {
                assert!(!non_finite(&stdout), "non-finite output: {what}\n{stdout}");
                tally[0] += 1;
            }
            Some(2) => {
                assert!(stdout.is_empty(), "a result despite bad input: {what}");
                assert!(
                    stderr.contains(&format!("case{k}-{name}")) || stderr.contains("--set"),
                    "the file is not named: {what}"
                );
                tally[1] += 1;
            }
            // A run where the model leaves its validity, or a configuration without a time
            // domain: said, and recorded.
            Some(1) if args[0] == "run" => {
                assert!(
                    [
                        "does not hold",
                        "integrator failed",
                        "quick preload set-up",
                        "singular"
                    ]
                    .iter()
                    .any(|m| stderr.contains(m)),
                    "an unexpected failure: {what}"
                );
                tally[2] += 1;
            }
            other => panic!("exit {other:?}: {what}"),
        }
    }
    // The mutations reach both outcomes: a run or its refusal each in more than 1 case in 20
    // (the seed 20261225 ran 297 of 3 000 and refused 2 697).
    assert!(tally[0] > cases / 20 && tally[1] > cases / 20, "{tally:?}");
}

/// Files someone else made: a recording, zstd or uncompressed (bit flips, overwritten and cut
/// bytes, a damaged length) through `inspect`, `verify` and `recover`; a WAV (its header's fields and its data
/// overwritten, cut) under an audio scenario through `freq`; a CSV (cells replaced by
/// extremes, cut, bytes that are not UTF-8) through `fit-kelvin` and `calibrate --data`.
/// Each ends within its time, with exit 0 and finite output, or a refusal (exit 2) naming the
/// file, or (verify only) exit 1 for a rerun that differs; never a panic or an abort.
#[test]
fn mutated_recordings_wavs_and_csvs_are_read_or_refused_never_a_panic() {
    let cases: usize = std::env::var("RWSIM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .map_or(90, |n: usize| n / 2);
    let seed: u64 = env_or("RWSIM_FUZZ_SEED", 0x00f0_0d5e_ed00_0002);
    let dir: PathBuf = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-files");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("sounds")).unwrap();
    // The originals: a short recording in zstd chunks and one uncompressed, a tone, the
    // shipped CSV samples.
    let recording = std::fs::read(short_recording(&dir, "zstd")).unwrap();
    let uncompressed = std::fs::read(short_recording(&dir, "none")).unwrap();
    let tone: Vec<f64> = (0..3200)
        .map(|k| 0.5 * (2.0 * std::f64::consts::PI * 1000.0 * k as f64 / 16000.0).sin())
        .collect();
    let wav_path = dir.join("tone.wav");
    rwsim::audio::wav::write_pcm16(&wav_path, 16_000, &tone, "tone", "fuzz").unwrap();
    let wav = std::fs::read(&wav_path).unwrap();
    let audio = dir.join("audio.toml");
    std::fs::write(
        &audio,
        "preload_n = 1e-3\n[analysis]\nband_hz = [200.0, 4000.0]\n[excitation]\nkind = \"audio\"\n\
         file = \"sounds/tone.wav\"\nlevel_db_spl = 80.0\nramp_s = 0.01\n",
    )
    .unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let indentation = std::fs::read(root.join("samples/indentation.csv")).unwrap();
    let g_act = std::fs::read(root.join("samples/g_act_measured.csv")).unwrap();
    let mut rng = Rng(seed);
    let mut tally = [0usize; 2];
    for k in 0..cases {
        let (kind, original): (&str, &[u8]) = match k % 4 {
            0 => ("recording", &recording),
            1 => ("recording", &uncompressed),
            2 => ("wav", &wav),
            _ => (
                "csv",
                if rng.below(2) == 0 {
                    &indentation
                } else {
                    &g_act
                },
            ),
        };
        let bytes = mutate_bytes(original, kind, &mut rng);
        let (file, args): (PathBuf, Vec<String>) = match kind {
            "recording" => {
                let f = dir.join(format!("case{k}.mcap"));
                let out = dir.join(format!("case{k}-out.mcap"));
                let job = ["inspect", "verify", "recover"][rng.below(3)];
                let mut a = vec![job.to_string(), f.display().to_string()];
                if job == "recover" {
                    a.push(out.display().to_string());
                }
                (f, a)
            }
            "wav" => {
                let f = dir.join("sounds/tone.wav");
                (f, vec!["freq".into(), audio.display().to_string()])
            }
            _ => {
                let f = dir.join(format!("case{k}.csv"));
                let a = if std::ptr::eq(original, &indentation[..]) {
                    vec!["fit-kelvin".into(), f.display().to_string()]
                } else {
                    vec![
                        "calibrate".into(),
                        "scenarios/calibrate.toml".into(),
                        "--data".into(),
                        f.display().to_string(),
                        "--set".into(),
                        "calibrate.starts=1".into(),
                    ]
                };
                (f, a)
            }
        };
        std::fs::write(&file, &bytes).unwrap();
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (stdout, stderr, code) = run_bounded(&a, Duration::from_secs(60));
        let what = format!("case {k} ({kind}, seed {seed}): {a:?}\n--- stderr\n{stderr}");
        assert!(!stderr.contains("panicked"), "a panic: {what}");
        match code {
            Some(0) => {
                assert!(!non_finite(&stdout), "non-finite output: {what}\n{stdout}");
                tally[0] += 1;
            }
            Some(2) => {
                let name = file.file_name().unwrap().to_string_lossy().into_owned();
                assert!(
                    stderr.contains(&name) || stderr.contains("excitation.file"),
                    "the file is not named: {what}"
                );
                tally[1] += 1;
            }
            // verify: a damaged but readable recording whose rerun differs; calibrate: a fit
            // that fails on mutated data; both say so.
            Some(1) if a[0] == "verify" || a[0] == "calibrate" || a[0] == "fit-kelvin" => {
                assert!(stderr.contains("error"), "{what}");
            }
            other => panic!("exit {other:?}: {what}"),
        }
    }
    assert!(tally[0] > 0 && tally[1] > 0, "{tally:?}");
}

/// One mutation of a file's bytes: bits flipped, a run overwritten, a cut, a length field
/// made huge, or (text) a cell replaced by an extreme or a byte that is not UTF-8.
fn mutate_bytes(original: &[u8], kind: &str, rng: &mut Rng) -> Vec<u8> {
    let mut b = original.to_vec();
    let n = b.len().max(1);
    match rng.below(6) {
        0 => {
            for _ in 0..1 + rng.below(4) {
                let i = rng.below(n);
                b[i] ^= 1 << rng.below(8);
            }
        }
        1 => {
            let i = rng.below(n);
            for x in b.iter_mut().skip(i).take(1 + rng.below(16)) {
                *x = rng.below(256) as u8;
            }
        }
        2 => b.truncate(rng.below(n)),
        3 if kind == "csv" => {
            let text = String::from_utf8_lossy(&b).into_owned();
            let mut cells: Vec<String> = text.split(',').map(String::from).collect();
            let i = rng.below(cells.len());
            cells[i] = EXTREMES[rng.below(EXTREMES.len())].to_string();
            b = cells.join(",").into_bytes();
        }
        3 | 4 => {
            // A length field: the WAV header's sizes (bytes 4 and 40), or an MCAP record's.
            let at = match kind {
                "wav" => [4usize, 40][rng.below(2)],
                _ => 8 + 1 + rng.below(n.saturating_sub(17).max(1)),
            };
            if at + 4 <= b.len() {
                b[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
            }
        }
        _ => {
            let i = rng.below(n);
            b.insert(i.min(b.len()), 0xff);
        }
    }
    b
}

/// Protobuf messages and descriptor sets from someone else: a short recording rewritten
/// through the mcap crate (valid CRCs and indices, so that the damage reaches the decoders)
/// with one `/state` or `/contact` message mutated, or the `/state` descriptor set mutated
/// (bits flipped, a run overwritten, a cut, a length made huge, a byte inserted), then read by
/// `diff --samples`, `verify --samples`, `inspect` and `recover`. Each case ends within its
/// bound, exit 0, 1 (the samples or the rerun differ, said on stderr) or 2 (refused naming the
/// file), with finite output; never a panic or an abort. `RWSIM_FUZZ_CASES` cases per surface
/// (default 40), `RWSIM_FUZZ_SEED` another seed; the seed is printed.
#[test]
fn mutated_protobuf_messages_and_descriptor_sets_are_decoded_or_refused_never_a_panic() {
    let cases: usize = env_or("RWSIM_FUZZ_CASES", 40);
    let seed: u64 = env_or("RWSIM_FUZZ_SEED", 0x00f0_0d5e_ed00_0003);
    eprintln!("protobuf fuzz: {cases} cases per surface, RWSIM_FUZZ_SEED={seed}");
    let dir: PathBuf = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-protobuf");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let rec = short_recording(&dir, "zstd");
    let mut rng = common::Rng(seed);
    let mut tally = [0usize; 3];
    for k in 0..2 * cases {
        let surface = if k % 2 == 0 { "message" } else { "descriptor" };
        let x = dir.join(format!("case{k}.mcap"));
        let (topic, pick) = (["/state", "/contact"][rng.below(2)], rng.below(100));
        let mut seen = 0usize;
        let mut msg_rng = common::Rng(rng.below(usize::MAX) as u64);
        let mut fds_rng = common::Rng(rng.below(usize::MAX) as u64);
        common::rewrite_data(
            &rec,
            &x,
            |t, data| {
                if surface == "descriptor" && t == "/state" {
                    mutate_bytes(data, "descriptor", &mut fds_rng)
                } else {
                    data.to_vec()
                }
            },
            |t, data| {
                let hit = surface == "message" && t == topic && {
                    seen += 1;
                    seen == 1 + pick
                };
                if hit {
                    mutate_bytes(data, "message", &mut msg_rng)
                } else {
                    data.to_vec()
                }
            },
        );
        let (xs, rs) = (x.to_str().unwrap(), rec.to_str().unwrap());
        let out = dir.join(format!("case{k}-out.mcap"));
        let args: Vec<&str> = match rng.below(4) {
            0 => vec!["diff", rs, xs, "--samples"],
            1 => vec!["verify", xs, "--samples"],
            2 => vec!["inspect", xs],
            _ => vec!["recover", xs, out.to_str().unwrap()],
        };
        let (stdout, stderr, code) = run_bounded(&args, Duration::from_secs(60));
        let what = format!("case {k} ({surface}, seed {seed}): {args:?}\n--- stderr\n{stderr}");
        assert!(!stderr.contains("panicked"), "a panic: {what}");
        assert!(!non_finite(&stdout), "non-finite output: {what}\n{stdout}");
        match code {
            Some(0) => tally[0] += 1,
            Some(1) if matches!(args[0], "diff" | "verify") => {
                assert!(
                    stderr.contains("differ") || stderr.contains("error"),
                    "{what}"
                );
                tally[1] += 1;
            }
            Some(2) => {
                assert!(
                    stderr.contains(&format!("case{k}.mcap")),
                    "the file is not named: {what}"
                );
                tally[2] += 1;
            }
            other => panic!("exit {other:?}: {what}"),
        }
    }
    eprintln!("protobuf fuzz: {tally:?} ended with exit 0, 1 and 2");
}

/// The environment variable `name` as a `T`, else `default`.
fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}
