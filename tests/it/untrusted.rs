//! Recordings, WAVs, CSVs and shard lines from someone else are input too, and no output ever
//! destroys an input. Each test makes the hostile file itself: a recording whose attached
//! scenario reads outside its folder or raises its own limits, a flipped bit, escape sequences
//! in the metadata, a WAV that claims 1 GiB, cut and huge shard lines; and every output path a
//! user can get wrong (an input, a link, a file of another kind, two outputs on one path).

use crate::common;
use common::{rwsim, rwsim_in};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn dir(name: &str) -> PathBuf {
    common::fresh_dir("untrusted", name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(s(path)).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

/// A short sine run (0.1 s at 1 kHz, 1 mN, rigid contact) recorded to `out`.
const SHORT: &str = "preload_n = 1e-3\n[excitation]\nfrequency_hz = 1000.0\namplitude_n = 0.0013\n\
ramp_periods = 10\nperiods = 10\n[transient]\nsamples_per_period = 10\n";

fn record(d: &Path, name: &str, text: &str) -> PathBuf {
    let scenario = d.join(format!("{name}.toml"));
    std::fs::write(&scenario, text).unwrap();
    let out = d.join(format!("{name}.mcap"));
    let (_, err, code) = rwsim(&["run", s(&scenario), "--out", s(&out)]);
    assert_eq!(code, Some(0), "{err}");
    out
}

/// A 0.1 s, 1 kHz tone as a 16-bit WAV at 16 kHz.
fn tone_wav(path: &Path) {
    let fs = 16_000u32;
    let x: Vec<f64> = (0..1600)
        .map(|k| 0.5 * (2.0 * std::f64::consts::PI * 1000.0 * k as f64 / fs as f64).sin())
        .collect();
    rwsim::audio::wav::write_pcm16(path, fs, &x, "tone", "test").unwrap();
}

const AUDIO: &str = "preload_n = 1e-3\n[analysis]\nband_hz = [200.0, 4000.0]\n[excitation]\n\
kind = \"audio\"\nfile = \"sounds/tone.wav\"\nlevel_db_spl = 80.0\nramp_s = 0.01\n";

/// Copies the recording `src` to `dst` with its attachments edited by `attachments` (name ->
/// bytes) and its metadata by `meta`: a valid, complete recording that someone could send.
fn forge(
    src: &Path,
    dst: &Path,
    attachments: impl FnOnce(&mut BTreeMap<String, Vec<u8>>),
    meta: impl FnOnce(&mut BTreeMap<String, String>),
) {
    let edits = common::Edits {
        schema: common::same,
        message: common::same,
        attachments,
        metadata: meta,
    };
    common::rewrite_bytes(src, dst, edits);
}

/// A recording of [`SHORT`] in `d`, copied to `name` with its attached scenario edited.
fn forged_scenario(d: &Path, name: &str, edit: impl FnOnce(String) -> String) -> PathBuf {
    let rec = record(d, "short", SHORT);
    let forged = d.join(name);
    forge(&rec, &forged, |a| edit_scenario(a, edit), |_| {});
    forged
}

fn edit_scenario(att: &mut BTreeMap<String, Vec<u8>>, edit: impl FnOnce(String) -> String) {
    let text = String::from_utf8(att["scenario.toml"].clone()).unwrap();
    att.insert("scenario.toml".into(), edit(text).into_bytes());
}

#[test]
fn an_audio_recording_carries_its_sound_and_verifies_from_any_folder() {
    let d = dir("carries");
    std::fs::create_dir_all(d.join("sounds")).unwrap();
    tone_wav(&d.join("sounds/tone.wav"));
    let rec = record(&d, "audio", AUDIO);
    let i = rwsim::record::inspect::inspect("audio", &std::fs::read(&rec).unwrap()).unwrap();
    let carried = &i.sounds["sounds/tone.wav"];
    assert_eq!(**carried, std::fs::read(d.join("sounds/tone.wav")).unwrap());
    assert_eq!(
        i.metadata["sound_sha256"],
        rwsim::audio::sha256_hex(carried)
    );
    // A recovered copy carries the sound too (recover copied only the scenario before).
    let copy = d.join("copy.mcap");
    let (_, err, code) = rwsim(&["recover", s(&rec), s(&copy)]);
    assert_eq!(code, Some(0), "{err}");
    let c = rwsim::record::inspect::inspect("copy", &std::fs::read(&copy).unwrap()).unwrap();
    assert_eq!(c.sounds["sounds/tone.wav"], i.sounds["sounds/tone.wav"]);
    // The sound is gone from the disk and the recording is verified elsewhere.
    std::fs::remove_dir_all(d.join("sounds")).unwrap();
    let elsewhere = dir("carries-elsewhere");
    std::fs::copy(&rec, elsewhere.join("audio.mcap")).unwrap();
    let (out, err, code) = rwsim_in(
        &elsewhere,
        &[],
        &["verify", "--samples", "audio.mcap"],
        Duration::from_secs(120),
    );
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(out.contains("MATCHES"), "{out}");
    // A carried sound that is not the one its hash names is refused.
    let bad = d.join("swapped.mcap");
    forge(
        &rec,
        &bad,
        |a| {
            let w = a.get_mut("sound/sounds/tone.wav").unwrap();
            let n = w.len();
            w[n - 2] ^= 1;
        },
        |_| {},
    );
    let (_, err, code) = rwsim(&["verify", s(&bad)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("SHA-256"), "{err}");
}

#[test]
fn a_recording_that_names_a_file_outside_it_is_refused_without_opening_it() {
    let d = dir("outside");
    std::fs::create_dir_all(d.join("sounds")).unwrap();
    tone_wav(&d.join("sounds/tone.wav"));
    let rec = record(&d, "audio", AUDIO);
    // A FIFO that would hang any reader that opened it, named absolute and by `..`.
    let fifo = d.join("fifo.wav");
    mkfifo(&fifo);
    let abs = s(&fifo).to_string();
    for (name, path) in [("absolute", abs.as_str()), ("dotdot", "../fifo.wav")] {
        let forged = d.join(format!("{name}.mcap"));
        forge(
            &rec,
            &forged,
            |a| {
                edit_scenario(a, |t| t.replace("sounds/tone.wav", path));
                a.remove("sound/sounds/tone.wav");
            },
            |m| {
                m.remove("sound_file");
                m.remove("sound_sha256");
            },
        );
        let (out, err, code) = rwsim_in(
            &d.join("sounds"),
            &[],
            &["verify", s(&forged)],
            Duration::from_secs(60),
        );
        assert_eq!(code, Some(2), "{name}: {out}{err}");
        assert!(err.contains("excitation.file"), "{name}: {err}");
        assert!(
            err.contains("is absolute") || err.contains("leaves its folder"),
            "{name}: {err}"
        );
        assert!(err.contains("is not attached"), "{name}: {err}");
    }
    // The same through --set in the metadata.
    let forged = d.join("set.mcap");
    forge(
        &rec,
        &forged,
        |_| {},
        |m| {
            m.insert(
                "set_args".into(),
                serde_json::to_string(&[format!("excitation.file=\"{abs}\"")]).unwrap(),
            );
        },
    );
    let (_, err, code) = rwsim_in(&d, &[], &["verify", s(&forged)], Duration::from_secs(60));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("excitation.file") && err.contains("absolute"),
        "{err}"
    );
}

#[test]
fn a_recording_cannot_raise_the_limits_of_its_rerun() {
    let d = dir("limits");
    let forged = forged_scenario(&d, "huge.mcap", |t| {
        t.replace("\nperiods = 10\n", "\nperiods = 1000000\n")
            + "[limits]\nmax_steps = 1000000000000\nmax_samples = 1000000000000\n"
    });
    let t0 = Instant::now();
    let (out, err, code) = rwsim_in(&d, &[], &["verify", s(&forged)], Duration::from_secs(60));
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(
        err.contains("this machine's limits") && err.contains("--max-s"),
        "{err}"
    );
    assert!(err.contains("would"), "the estimate is given: {err}");
    assert!(t0.elapsed() < Duration::from_secs(30));
    // Raised on verify's own command line, the estimate is still refused above it.
    let (_, err, code) = rwsim(&[
        "verify",
        "--max-samples",
        "1000000000000",
        "--max-steps",
        "1000",
        s(&forged),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("limits.max_steps` = 1000"), "{err}");
}

#[test]
fn verify_reruns_in_a_private_folder_and_leaves_nothing_behind() {
    let d = dir("scratch");
    let rec = record(&d, "short", SHORT);
    let tmp = d.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    // Planted: a folder of the old fixed name and a link, both must stay as they are.
    let planted = tmp.join(format!("rwsim-verify-{}", std::process::id()));
    std::fs::create_dir_all(&planted).unwrap();
    std::fs::write(planted.join("mine.txt"), "keep").unwrap();
    let target = d.join("target");
    std::fs::create_dir_all(&target).unwrap();
    std::os::unix::fs::symlink(&target, tmp.join("rwsim-verify-link")).unwrap();
    let (out, err, code) = rwsim_in(
        &d,
        &[("TMPDIR", s(&tmp))],
        &["verify", s(&rec)],
        Duration::from_secs(60),
    );
    assert_eq!(code, Some(0), "{out}{err}");
    assert_eq!(
        std::fs::read_to_string(planted.join("mine.txt")).unwrap(),
        "keep"
    );
    assert_eq!(std::fs::read_dir(&target).unwrap().count(), 0);
    let left: Vec<_> = std::fs::read_dir(&tmp)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 2, "only the planted entries remain: {left:?}");
}

/// Flips one bit in the middle of the first chunk's compressed records.
fn flip_in_first_chunk(bytes: &mut [u8]) -> usize {
    let mut pos = 8;
    while bytes[pos] != 0x06 {
        pos += 9 + u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
    }
    let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
    let at = pos + 9 + len / 2;
    bytes[at] ^= 0x08;
    pos
}

#[test]
fn a_flipped_bit_is_found_by_its_crc_and_the_chunk_is_skipped() {
    let d = dir("crc");
    let rec = record(&d, "short", SHORT);
    let mut b = std::fs::read(&rec).unwrap();
    let chunk = flip_in_first_chunk(&mut b);
    let flipped = d.join("flipped.mcap");
    std::fs::write(&flipped, &b).unwrap();
    let (out, err, code) = rwsim(&["inspect", "--json", s(&flipped)]);
    assert_eq!(code, Some(0), "{err}");
    let i: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(i["complete"], false, "{i}");
    let failures = i["crc_failures"].as_array().unwrap();
    assert_eq!(failures.len(), 1, "{i}");
    assert!(
        failures[0]
            .as_str()
            .unwrap()
            .contains(&format!("chunk at byte {chunk}")),
        "{i}"
    );
    // Not a reference, and not "matching".
    let (out, err, code) = rwsim(&["verify", "--samples", s(&flipped)]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(!out.contains("MATCHES"));
    assert!(err.contains("CRC"), "{err}");
    // recover keeps what passed and says what it dropped.
    let fixed = d.join("fixed.mcap");
    let (out, err, code) = rwsim(&["recover", "--json", s(&flipped), s(&fixed)]);
    assert_eq!(code, Some(0), "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(r["dropped"].as_array().unwrap().len(), 1, "{r}");
    let whole = rwsim::record::inspect::inspect("whole", &std::fs::read(&rec).unwrap()).unwrap();
    let kept = rwsim::record::inspect::inspect("fixed", &std::fs::read(&fixed).unwrap()).unwrap();
    assert!(kept.complete && kept.crc_failures.is_empty());
    // The dropped chunk's messages are missing; the recovered event and its log line added.
    assert!(kept.message_count + 2 <= whole.message_count + 2);
    assert!(
        kept.message_count < whole.message_count,
        "a chunk was dropped"
    );
    // A bit flipped in the metadata record (outside the chunks): the data section's CRC.
    let mut b = std::fs::read(&rec).unwrap();
    let at = b
        .windows(12)
        .position(|w| w == b"rwsim_versio")
        .expect("metadata");
    b[at + 2] ^= 0x01;
    let meta = d.join("meta.mcap");
    std::fs::write(&meta, &b).unwrap();
    let i = rwsim::record::inspect::inspect("meta", &b).unwrap();
    assert!(!i.complete);
    assert!(
        i.crc_failures.iter().any(|f| f.contains("data section")),
        "{:?}",
        i.crc_failures
    );
    let _ = meta;
}

#[test]
fn escape_sequences_from_a_recording_never_reach_the_terminal() {
    let d = dir("escapes");
    let rec = record(&d, "short", SHORT);
    let forged = d.join("escapes.mcap");
    forge(
        &rec,
        &forged,
        |_| {},
        |m| {
            m.insert("git_revision".into(), "9\x1b[31mred\x1b]0;title\x07".into());
        },
    );
    for args in [
        vec!["inspect", s(&forged)],
        vec!["verify", s(&forged)],
        vec!["diff", s(&rec), s(&forged)],
    ] {
        let (out, err, _) = rwsim(&args);
        for text in [&out, &err] {
            assert!(
                !text.contains('\x1b') && !text.contains('\x07'),
                "{args:?}: {text:?}"
            );
        }
    }
    let (out, _, _) = rwsim(&["verify", s(&forged)]);
    assert!(out.contains("9\\u{1b}[31mred"), "{out}");
    // A scenario is a file too: a label or a text with an escape sequence is refused, so no
    // table ever prints one.
    for text in [
        "label = \"red\\u001b[31m\"\n",
        "[[cases]]\nlabel = \"ok\"\n[[cases]]\nlabel = \"x\\u0007\"\n",
        "description = \"a\\u009bb\"\n",
    ] {
        let sc = d.join("esc.toml");
        std::fs::write(&sc, text).unwrap();
        let (out, err, code) = rwsim(&["freq", s(&sc)]);
        assert_eq!(code, Some(2), "{text}: {out}{err}");
        assert!(
            err.contains("control character") && err.contains("esc.toml"),
            "{err}"
        );
        assert!(!err.contains('\x1b') && !err.contains('\x07'), "{err:?}");
    }
}

/// The recording's bytes whole: a complete recording of the old or the new run.
fn whole_recording(path: &Path) -> Option<u64> {
    let b = std::fs::read(path).ok()?;
    let i = rwsim::record::inspect::inspect("r", &b).ok()?;
    i.complete.then_some(i.message_count)
}

#[test]
fn bless_is_atomic_under_kill_and_takes_the_recording_lock() {
    let d = dir("bless");
    let rec = record(&d, "short", SHORT);
    let old = d.join("old.mcap");
    // A reference that differs (its impacts removed), so that bless rewrites it.
    common::rewrite_recording(
        &rec,
        &old,
        |topic, v| !(topic == "/events" && v["kind"] == "impact"),
        |_| {},
    );
    let old_count = whole_recording(&old).unwrap();
    let new_count = whole_recording(&rec).unwrap();
    assert_ne!(old_count, new_count);
    // SIGKILL at times spread over a bless: the reference is always one of the two, whole.
    let pristine = std::fs::read(&old).unwrap();
    let (mut saw_old, mut saw_new) = (false, false);
    for k in 0..12u64 {
        let r = d.join("r.mcap");
        std::fs::write(&r, &pristine).unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_rwsim"))
            .env("TMPDIR", &d)
            .args(["verify", "--bless", s(&r)])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(20 + 15 * k));
        let _ = child.kill();
        child.wait().unwrap();
        match whole_recording(&r) {
            Some(n) if n == old_count => saw_old = true,
            Some(n) if n == new_count => saw_new = true,
            other => panic!("trial {k}: the reference is neither old nor new: {other:?}"),
        }
        // Nothing half-written is left beside it.
        let names: Vec<String> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with(".r.mcap"))
            .collect();
        for n in names {
            let _ = std::fs::remove_file(d.join(n));
        }
    }
    assert!(saw_old || saw_new);
    // While another process holds the recording's lock (as `rwsim run --out` does), bless
    // is refused and the file is untouched.
    let r = d.join("locked.mcap");
    std::fs::write(&r, &pristine).unwrap();
    let held = std::fs::OpenOptions::new().read(true).open(&r).unwrap();
    held.lock().unwrap();
    let (out, err, code) = rwsim(&["verify", "--bless", s(&r)]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(err.contains("another process is writing"), "{err}");
    assert_eq!(std::fs::read(&r).unwrap(), pristine);
    drop(held);
    // Through a link: refused, and the link's target untouched.
    let link = d.join("link.mcap");
    std::os::unix::fs::symlink(&r, &link).unwrap();
    let (_, err, code) = rwsim(&["verify", "--bless", s(&link)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("symbolic link"), "{err}");
    assert_eq!(std::fs::read(&r).unwrap(), pristine);
}

#[test]
fn every_output_is_guarded_against_inputs_links_other_kinds_and_each_other() {
    let d = dir("guard");
    std::fs::create_dir_all(d.join("sounds")).unwrap();
    tone_wav(&d.join("sounds/tone.wav"));
    let scenario = d.join("audio.toml");
    std::fs::write(&scenario, AUDIO).unwrap();
    let wav = d.join("sounds/tone.wav");
    let wav_before = std::fs::read(&wav).unwrap();
    let notes = d.join("notes.txt");
    std::fs::write(&notes, "my notes").unwrap();
    let png_target = d.join("precious.png");
    std::fs::write(&png_target, "not a png, my file").unwrap();
    std::os::unix::fs::symlink(&png_target, d.join("p.png")).unwrap();
    std::os::unix::fs::symlink(&notes, d.join("o.wav.json")).unwrap();
    let out = d.join("o.mcap");
    let (o, w) = (s(&out), s(&d).to_string());
    let run_wav = |wav_out: &str| -> Vec<String> {
        ["run", s(&scenario), "--out", o, "--wav-out", wav_out]
            .map(String::from)
            .to_vec()
    };
    let args = |a: &[&str]| -> Vec<String> { a.iter().map(|x| x.to_string()).collect() };
    let (liftoff, population) = (
        common::scenario_path("liftoff.toml"),
        common::scenario_path("population.toml"),
    );
    let (p_svg, o_wav) = (format!("{w}/p.svg"), format!("{w}/o.wav"));
    let cases: Vec<(Vec<String>, &str)> = vec![
        // --wav-out over the scenario, over the input WAV, over the recording.
        (run_wav(s(&scenario)), "input of this command"),
        (run_wav(s(&wav)), "input of this command"),
        (run_wav(o), "two outputs"),
        // Its .json beside it through a link.
        (run_wav(&o_wav), "symbolic link"),
        // recover over a text file.
        (args(&["recover", o, s(&notes)]), "not an MCAP recording"),
        // The PNG beside a plot through a link: freq draws no PNG, population does.
        (args(&["freq", s(&liftoff), "--plot", &p_svg]), ""),
        (
            args(&[
                "population",
                s(&population),
                "--set",
                "population.samples=2",
                "--set",
                "population.sensitivities=false",
                "--plot",
                &p_svg,
            ]),
            "symbolic link",
        ),
        // A CSV over a text file that is not a CSV.
        (
            args(&["freq", s(&liftoff), "--csv", s(&notes)]),
            "not a CSV file",
        ),
    ];
    // The recording must exist first for recover.
    let (_, err, code) = rwsim(&["run", "--out", o]);
    assert_eq!(code, Some(0), "{err}");
    for (args, says) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (stdout, err, code) = rwsim(&args);
        if says.is_empty() {
            // freq draws only the SVG: the link beside it is no output of freq.
            assert_eq!(code, Some(0), "{args:?}: {err}");
            continue;
        }
        assert_eq!(code, Some(2), "{args:?}: {stdout}{err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    assert_eq!(std::fs::read(&wav).unwrap(), wav_before);
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "my notes");
    assert_eq!(
        std::fs::read_to_string(&png_target).unwrap(),
        "not a png, my file"
    );
    assert_eq!(std::fs::read_to_string(&scenario).unwrap(), AUDIO);
    assert!(whole_recording(&out).is_some(), "the recording is intact");
}

#[test]
fn a_wav_that_claims_a_gigabyte_is_refused_under_a_small_address_space() {
    let d = dir("gigawav");
    std::fs::create_dir_all(d.join("sounds")).unwrap();
    let path = d.join("sounds/tone.wav");
    tone_wav(&path);
    let mut b = std::fs::read(&path).unwrap();
    let at = b.windows(4).position(|w| w == b"data").unwrap();
    b[at + 4..at + 8].copy_from_slice(&(1u32 << 30).to_le_bytes());
    std::fs::write(&path, &b).unwrap();
    let scenario = d.join("audio.toml");
    std::fs::write(&scenario, AUDIO).unwrap();
    let (_, err, code) = rwsim_within(3 << 30, &["freq", s(&scenario)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("excitation.file") && err.contains("claims"),
        "{err}"
    );
}

/// Sets the limit `resource` (RLIMIT_AS, RLIMIT_FSIZE) of the process `cmd` starts to `bytes`,
/// with SIGXFSZ ignored (a write past RLIMIT_FSIZE fails with EFBIG instead of killing it).
fn limited(cmd: &mut Command, resource: libc::__rlimit_resource_t, bytes: u64) {
    use std::os::unix::process::CommandExt;
    // SAFETY: between fork and exec only async-signal-safe calls (signal, setrlimit).
    unsafe {
        cmd.pre_exec(move || {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let l = libc::rlimit {
                rlim_cur: bytes,
                rlim_max: bytes,
            };
            if libc::setrlimit(resource, &l) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
}

/// rwsim run with `args` under an address-space limit of `bytes` (RLIMIT_AS): an allocation
/// past it fails, and an unhandled one aborts the process (exit 134).
fn rwsim_within(bytes: u64, args: &[&str]) -> (String, String, Option<i32>) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rwsim"));
    cmd.args(args).stdout(Stdio::piped()).stderr(Stdio::piped());
    limited(&mut cmd, libc::RLIMIT_AS, bytes);
    let out = cmd.output().unwrap();
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.code(),
    )
}

/// The readers stream: inspect, diff --samples, verify --samples and recover of 35 MB
/// recordings (8 000 periods of the default run) run within a 224 MiB address space, where
/// reading the files whole (6-8 times their size for inspect, 40 for --samples) aborted.
#[test]
fn the_readers_of_large_recordings_hold_a_chunk_not_the_file() {
    let d = dir("large");
    let (a, b) = (d.join("a.mcap"), d.join("b.mcap"));
    for (out, rtol) in [(&a, "1e-8"), (&b, "1e-9")] {
        let rtol = format!("transient.rtol={rtol}");
        let args = [
            "run",
            "--set",
            "excitation.periods=8000",
            "--set",
            &rtol,
            "--out",
            s(out),
        ];
        let (_, err, code) = rwsim(&args);
        assert_eq!(code, Some(0), "{err}");
    }
    let size = std::fs::metadata(&a).unwrap().len();
    assert!(size > 30_000_000, "a large recording: {size} bytes");
    let limit = 224 << 20;
    let (out, err, code) = rwsim_within(limit, &["inspect", "--json", s(&a)]);
    assert_eq!(code, Some(0), "{err}");
    let i: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(i["complete"], true);
    assert!(i["events"].as_array().unwrap().len() > 20_000);
    let (out, err, code) = rwsim_within(limit, &["diff", "--samples", "--json", s(&a), s(&b)]);
    // The tolerances differ: the samples may differ past --samples' bound (exit 1), never
    // an abort.
    assert!(matches!(code, Some(0 | 1)), "{code:?} {err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let samples = v["comparison"]["samples"].as_array().unwrap();
    // The two runs sample the same grid (and each its own event times): the grid's samples
    // pair, and agree to --samples' bound.
    let agrees = |f: &serde_json::Value| f["field"] == "y_s_m" && f["ok"] == true;
    assert!(samples.iter().any(agrees), "{samples:?}");
    let kept = d.join("kept");
    let (_, err, code) = rwsim_within(limit, &["verify", "--samples", "--keep", s(&kept), s(&a)]);
    assert_eq!(code, Some(0), "{err}");
    let r = d.join("r.mcap");
    let (_, err, code) = rwsim_within(limit, &["recover", s(&a), s(&r)]);
    assert_eq!(code, Some(0), "{err}");
    let (out, _, _) = rwsim(&["inspect", "--json", s(&r)]);
    let ri: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(ri["message_count"], i["message_count"]);
}

/// A population shard line of `scenarios/population.toml` at 4 samples, without sensitivities.
fn shard_line(d: &Path) -> (PathBuf, serde_json::Value) {
    let (out, err, code) = rwsim(&[
        "population",
        "scenarios/population.toml",
        "--set",
        "population.samples=4",
        "--set",
        "population.sensitivities=false",
        "--shard",
        "1/1",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let p = d.join("shard.jsonl");
    std::fs::write(&p, &out).unwrap();
    (p, serde_json::from_str(out.trim()).unwrap())
}

#[test]
fn merge_refuses_damaged_shard_lines_naming_the_file_and_line() {
    let d = dir("merge");
    let (good, line) = shard_line(&d);
    let (_, err, code) = rwsim(&["merge", s(&good)]);
    assert_eq!(code, Some(0), "{err}");
    let variants: Vec<(&str, serde_json::Value, &str)> = vec![
        (
            "short",
            {
                let mut l = line.clone();
                l["ears"][0]["results"].as_array_mut().unwrap().pop();
                l
            },
            "results where the population has",
        ),
        (
            "huge",
            {
                let mut l = line.clone();
                l["ears"][1]["results"][0] = serde_json::json!(1e308);
                l
            },
            "not a finite result",
        ),
        (
            "beyond",
            {
                let mut l = line.clone();
                l["ears"][2]["index"] = serde_json::json!(1_000_000);
                l
            },
            "beyond the population",
        ),
        (
            "curve",
            {
                let mut l = line.clone();
                l["ears"][0]["curve"].as_array_mut().unwrap().truncate(3);
                l
            },
            "curve of 3 values",
        ),
    ];
    for (name, l, says) in variants {
        let p = d.join(format!("{name}.jsonl"));
        std::fs::write(&p, serde_json::to_string(&l).unwrap() + "\n").unwrap();
        let (_, err, code) = rwsim(&["merge", s(&p)]);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(
            err.contains(&format!("{}:1", s(&p))) && err.contains(says),
            "{name}: {err}"
        );
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    // A lift-off shard claiming 1e18 points ends at once, naming the first missing ones.
    let (lifted, err, code) = rwsim(&[
        "liftoff",
        "scenarios/liftoff.toml",
        "--freqs",
        "1000",
        "--shard",
        "1/1",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let mut l: serde_json::Value = serde_json::from_str(lifted.trim()).unwrap();
    l["total"] = serde_json::json!(1_000_000_000_000_000_000u64);
    let p = d.join("total.jsonl");
    std::fs::write(&p, l.to_string() + "\n").unwrap();
    let (_, err, code) = rwsim_in(&d, &[], &["merge", s(&p)], Duration::from_secs(20));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("are missing (indices 1, 2, 3"), "{err}");
    // A FIFO and a missing file are refused at once, with exit 2.
    let fifo = d.join("fifo.jsonl");
    mkfifo(&fifo);
    for p in [fifo, d.join("missing.jsonl")] {
        let (_, err, code) = rwsim_in(&d, &[], &["merge", s(&p)], Duration::from_secs(20));
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains(s(&p)), "{err}");
    }
    let (_, err, code) = rwsim(&["inspect", s(&d.join("missing.mcap"))]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("does not exist"), "{err}");
}

#[test]
fn fifos_as_inputs_are_refused_and_nothing_hangs() {
    let d = dir("fifos");
    let fifo = d.join("in.fifo");
    mkfifo(&fifo);
    for args in [
        vec!["freq", s(&fifo)],
        vec!["calibrate", "scenarios/calibrate.toml", "--data", s(&fifo)],
        vec!["inspect", s(&fifo)],
        vec!["verify", s(&fifo)],
        vec!["fit-kelvin", s(&fifo)],
    ] {
        let (_, err, code) = rwsim_in(
            Path::new(env!("CARGO_MANIFEST_DIR")),
            &[],
            &args,
            Duration::from_secs(20),
        );
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains("FIFO"), "{args:?}: {err}");
    }
}

#[test]
fn results_that_would_not_be_finite_are_refused_or_left_out_with_a_reason() {
    let d = dir("finite");
    // A magnitude of 1e-320 would give an infinite residual: refused with the line.
    let data = d.join("g.csv");
    std::fs::write(&data, "f_hz,magnitude\n500,1e-6\n1000,1e-320\n2000,1e-7\n").unwrap();
    let (_, err, code) = rwsim(&["calibrate", "scenarios/calibrate.toml", "--data", s(&data)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("line 3") && err.contains("magnitude"), "{err}");
    // A layer so stiff that the housing flies off the membrane for the whole window: the
    // contact force has no fundamental, and no THD of it is reported (never null).
    let out = d.join("stiff.mcap");
    let (stdout, err, code) = rwsim(&[
        "run",
        "scenarios/layer.toml",
        "--set",
        "layer.stiffness_n_per_m=4294967296",
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        !stdout.contains("null") && !stdout.contains("NaN"),
        "{stdout}"
    );
}

#[test]
fn calibrate_check_and_verify_exit_130_and_143_on_signals() {
    let d = dir("signals");
    // Long enough that its rerun is still going when the signal comes 300 ms in (3 000
    // periods once were; on a faster machine the rerun ended first).
    let rec = record(
        &d,
        "long",
        &SHORT.replace("\nperiods = 10\n", "\nperiods = 12000\n"),
    );
    let tmp = d.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (
            vec![
                "calibrate",
                "scenarios/calibrate.toml",
                "--data",
                "samples/g_act_measured.csv",
                "--set",
                "calibrate.starts=1000",
            ],
            libc::SIGINT,
            "130",
        ),
        (
            vec![
                "check",
                "scenarios/liftoff.toml",
                "--set",
                "excitation.periods=30000",
            ],
            libc::SIGTERM,
            "143",
        ),
        (vec!["verify", s(&rec)], libc::SIGINT, "130"),
    ];
    for (args, sig, code) in cases {
        let mut child = Command::new(env!("CARGO_BIN_EXE_rwsim"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env("TMPDIR", &tmp)
            .args(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(300));
        // SAFETY: a valid pid of our own child and a valid signal number.
        unsafe {
            libc::kill(child.id() as i32, sig);
        }
        let t0 = Instant::now();
        while child.try_wait().unwrap().is_none() {
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "{args:?} did not stop"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
        let status = child.wait().unwrap();
        assert_eq!(
            status.code().map(|c| c.to_string()).as_deref(),
            Some(code),
            "{args:?}: {status:?}"
        );
    }
    // verify's private folder is gone after its interruption.
    assert_eq!(std::fs::read_dir(&tmp).unwrap().count(), 0);
}

/// Runs the real binary in the crate root with `stdout` as its standard output and, where
/// given, a file-size limit of `fsize` bytes (RLIMIT_FSIZE with SIGXFSZ ignored: a write past
/// it fails with EFBIG, as one on a full disk fails with ENOSPC): (stderr, exit code).
fn rwsim_to(args: &[String], stdout: Stdio, fsize: Option<u64>) -> (String, Option<i32>) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rwsim"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .stdout(stdout)
        .stderr(Stdio::piped());
    if let Some(limit) = fsize {
        limited(&mut c, libc::RLIMIT_FSIZE, limit);
    }
    let out = c.output().expect("rwsim runs");
    (
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.code(),
    )
}

fn strings(a: &[&str]) -> Vec<String> {
    a.iter().map(|x| x.to_string()).collect()
}

/// Quick arguments for every subcommand, each of which succeeds and prints a report; `d`
/// receives what they need and write (a recording, shard lines, figures).
fn every_subcommand(d: &Path) -> Vec<Vec<String>> {
    let x = d.join("x.mcap");
    let (_, err, code) = rwsim(&["run", "--set", "excitation.periods=5", "--out", s(&x)]);
    assert_eq!(code, Some(0), "{err}");
    let (lines, err, code) = rwsim(&[
        "liftoff",
        "scenarios/liftoff.toml",
        "--freqs",
        "1000",
        "--shard",
        "1/1",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let shard = d.join("shard.jsonl");
    std::fs::write(&shard, lines).unwrap();
    let w = s(d);
    [
        vec!["freq", "scenarios/preload.toml"],
        vec![
            "run",
            "--set",
            "excitation.periods=5",
            "--out",
            &format!("{w}/y.mcap"),
        ],
        vec!["liftoff", "scenarios/liftoff.toml", "--freqs", "1000"],
        vec!["creep", "scenarios/creep.toml"],
        vec!["check", "scenarios/preload.toml"],
        vec!["merge", s(&shard)],
        vec!["fit-kelvin", "samples/indentation.csv"],
        vec![
            "reconstruct",
            "--geometry",
            "samples/points.csv",
            "samples/motion.csv",
        ],
        vec!["figures", "--out", &format!("{w}/figures")],
        vec!["inspect", s(&x)],
        vec!["recover", s(&x), &format!("{w}/recovered.mcap")],
        vec!["defaults"],
        vec!["keys"],
        vec![
            "population",
            "scenarios/population.toml",
            "--set",
            "population.samples=2",
            "--set",
            "population.sensitivities=false",
        ],
        vec![
            "calibrate",
            "scenarios/calibrate.toml",
            "--data",
            "samples/g_act_measured.csv",
            "--set",
            "calibrate.starts=1",
        ],
        vec![
            "design",
            "scenarios/design.toml",
            "--set",
            "population.samples=2",
            "--set",
            "design.points=4",
        ],
        vec!["verify", "recordings/ref_liftoff.mcap"],
        vec!["diff", s(&x), s(&x)],
        vec!["--help"],
        vec!["--version"],
    ]
    .iter()
    .map(|a| strings(a))
    .collect()
}

#[test]
fn a_report_that_cannot_reach_stdout_is_exit_1_and_a_closed_pipe_ends_quietly() {
    let d = dir("stdout");
    for args in every_subcommand(&d) {
        // A full device: exit 1, one line naming standard output, never a panic.
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let (err, code) = rwsim_to(&args, Stdio::from(full), None);
        assert_eq!(code, Some(1), "{args:?} > /dev/full: {err}");
        assert!(
            err.contains("cannot write to standard output: No space left on device"),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        // A pipe whose reader is gone before anything is written: the command ends as it
        // would have (exit 0), quietly, whatever it printed and whenever.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let (err, code) = rwsim_to(&args, Stdio::from(writer), None);
        assert_eq!(code, Some(0), "{args:?} | (closed): {err}");
        for says in ["panicked", "standard output", "Broken pipe"] {
            assert!(!err.contains(says), "{args:?} | (closed): {err}");
        }
    }
}

/// Whether `d` holds a temporary file left by an atomic write.
fn leftovers(d: &Path) -> Vec<String> {
    std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".rwsim-") && n.ends_with(".tmp"))
        .collect()
}

#[test]
fn a_write_error_on_any_output_is_exit_1_naming_the_file_and_the_old_file_stays() {
    let d = dir("write-errors");
    let x = d.join("x.mcap");
    let (_, err, code) = rwsim(&["run", "--set", "excitation.periods=5", "--out", s(&x)]);
    assert_eq!(code, Some(0), "{err}");
    let bad = d.join("bad.mcap");
    std::fs::write(&bad, "not a recording").unwrap();
    let w = s(&d).to_string();
    let csv = format!("{w}/o.csv");
    let svg = format!("{w}/o.svg");
    let population = [
        "population",
        "scenarios/population.toml",
        "--set",
        "population.samples=2",
        "--set",
        "population.sensitivities=false",
    ];
    let design = [
        "design",
        "scenarios/design.toml",
        "--set",
        "population.samples=2",
        "--set",
        "design.points=4",
    ];
    let calibrate = [
        "calibrate",
        "scenarios/calibrate.toml",
        "--data",
        "samples/g_act_measured.csv",
        "--set",
        "calibrate.starts=1",
    ];
    let with = |a: &[&str], b: &[&str]| -> Vec<String> {
        strings(a).into_iter().chain(strings(b)).collect()
    };
    // (arguments, the output that fails, its old content): every file output of every
    // subcommand, each old file of the kind that the output may replace.
    let old_svg: &[u8] = b"<svg>old</svg>";
    let old_csv: &[u8] = b"f_hz,old\n1,2\n";
    let cases: Vec<(Vec<String>, String, &[u8])> = vec![
        (
            with(&["freq", "scenarios/preload.toml", "--csv"], &[&csv]),
            csv.clone(),
            old_csv,
        ),
        (
            with(&["freq", "scenarios/preload.toml", "--plot"], &[&svg]),
            svg.clone(),
            old_svg,
        ),
        (
            with(
                &[
                    "liftoff",
                    "scenarios/liftoff.toml",
                    "--freqs",
                    "1000",
                    "--csv",
                ],
                &[&csv],
            ),
            csv.clone(),
            old_csv,
        ),
        (
            with(
                &[
                    "liftoff",
                    "scenarios/liftoff.toml",
                    "--freqs",
                    "1000",
                    "--plot",
                ],
                &[&svg],
            ),
            svg.clone(),
            old_svg,
        ),
        (with(&population, &["--csv", &csv]), csv.clone(), old_csv),
        (
            with(&population, &["--jsonl", &format!("{w}/o.jsonl")]),
            format!("{w}/o.jsonl"),
            b"{\"old\": 1}\n",
        ),
        (with(&population, &["--plot", &svg]), svg.clone(), old_svg),
        (with(&design, &["--csv", &csv]), csv.clone(), old_csv),
        (with(&design, &["--plot", &svg]), svg.clone(), old_svg),
        (with(&calibrate, &["--plot", &svg]), svg.clone(), old_svg),
        (
            strings(&["fit-kelvin", "samples/indentation.csv", "--plot", &svg]),
            svg.clone(),
            old_svg,
        ),
        // A reference that cannot be used: the JUnit report is the only file written.
        (
            strings(&["verify", s(&bad), "--junit", &format!("{w}/j.xml")]),
            format!("{w}/j.xml"),
            b"<?xml old?>",
        ),
        (
            strings(&["recover", s(&x), &format!("{w}/r.mcap")]),
            format!("{w}/r.mcap"),
            b"\x89MCAP0\r\nold",
        ),
        (
            strings(&["figures", "--out", &format!("{w}/figures")]),
            format!("{w}/figures/fig5b.svg"),
            old_svg,
        ),
    ];
    std::fs::create_dir_all(d.join("figures")).unwrap();
    for (args, output, old) in &cases {
        std::fs::write(output, old).unwrap();
        let (err, code) = rwsim_to(args, Stdio::null(), Some(64));
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(err.contains("File too large"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        let named = Path::new(output).file_name().unwrap().to_str().unwrap();
        assert!(
            err.contains(named),
            "{args:?}: the error does not name {named}: {err}"
        );
        assert_eq!(
            &std::fs::read(output).unwrap(),
            old,
            "{args:?}: {output} was changed"
        );
        let folder = Path::new(output).parent().unwrap();
        assert!(
            leftovers(folder).is_empty(),
            "{args:?}: {:?}",
            leftovers(folder)
        );
    }
    // A recording is written in place as the run goes (so that an interrupted run keeps what
    // it simulated): a write error is exit 1 naming it.
    for args in [
        strings(&[
            "run",
            "--set",
            "excitation.periods=5",
            "--out",
            &format!("{w}/y.mcap"),
        ]),
        strings(&[
            "creep",
            "scenarios/creep.toml",
            "--out",
            &format!("{w}/y.mcap"),
        ]),
    ] {
        let (err, code) = rwsim_to(&args, Stdio::null(), Some(64));
        assert_eq!(code, Some(1), "{args:?}: {err}");
        // (creep's two cases each get their label appended: y-<label>.mcap.)
        assert!(
            err.contains("/y") && err.contains(".mcap: ") && err.contains("File too large"),
            "{args:?}: {err}"
        );
    }
    // --wav-out: the limit lets the recording through and stops the larger WAV.
    // A 2 s tone (16-bit, attached to the recording), written back as a float WAV.
    std::fs::create_dir_all(d.join("sounds")).unwrap();
    let tone: Vec<f64> = (0..32_000)
        .map(|k| 0.5 * (2.0 * std::f64::consts::PI * 1000.0 * k as f64 / 16_000.0).sin())
        .collect();
    rwsim::audio::wav::write_pcm16(&d.join("sounds/tone.wav"), 16_000, &tone, "tone", "test")
        .unwrap();
    let scenario = d.join("audio.toml");
    std::fs::write(&scenario, AUDIO).unwrap();
    let (rec, wav) = (format!("{w}/a.mcap"), format!("{w}/a.wav"));
    // Recorded at 100 Hz, so that the recording is smaller than the WAV at the sound's rate.
    let args = strings(&[
        "run",
        s(&scenario),
        "--set",
        "transient.sample_rate_hz=100",
        "--out",
        &rec,
        "--wav-out",
        &wav,
    ]);
    let (err, code) = rwsim_to(&args, Stdio::null(), None);
    assert_eq!(code, Some(0), "{err}");
    let (rec_len, wav_len) = (
        std::fs::metadata(&rec).unwrap().len(),
        std::fs::metadata(&wav).unwrap().len(),
    );
    assert!(
        wav_len > rec_len,
        "the test needs a WAV larger than the recording"
    );
    let old_wav = std::fs::read(&wav).unwrap();
    let (err, code) = rwsim_to(&args, Stdio::null(), Some(rec_len));
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("a.wav") && err.contains("File too large"),
        "{err}"
    );
    assert_eq!(std::fs::read(&wav).unwrap(), old_wav);
    assert!(leftovers(&d).is_empty(), "{:?}", leftovers(&d));
}

#[test]
fn an_output_folder_that_cannot_be_written_is_exit_1_for_every_output() {
    for args in [
        vec![
            "run",
            "--set",
            "excitation.periods=5",
            "--out",
            "/proc/self/x.mcap",
        ],
        vec![
            "creep",
            "scenarios/creep.toml",
            "--out",
            "/proc/self/x.mcap",
        ],
        vec![
            "freq",
            "scenarios/preload.toml",
            "--csv",
            "/proc/self/x.csv",
        ],
        vec!["figures", "--out", "/proc/self/figures"],
    ] {
        let (_, err, code) = rwsim(&args);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(err.contains("/proc/self/"), "{args:?}: {err}");
    }
}

#[test]
fn verify_keep_never_writes_a_rerun_over_a_reference() {
    let d = dir("keep");
    let reference = std::fs::read(common::scenario_path("../recordings/ref_liftoff.mcap")).unwrap();
    // verify k/a.mcap k/0-a.mcap --keep k: the rerun of a.mcap would be k/0-a.mcap.
    let k = d.join("k");
    std::fs::create_dir_all(&k).unwrap();
    for n in ["a.mcap", "0-a.mcap"] {
        std::fs::write(k.join(n), &reference).unwrap();
    }
    let (out, err, code) = rwsim(&[
        "verify",
        s(&k.join("a.mcap")),
        s(&k.join("0-a.mcap")),
        "--keep",
        s(&k),
    ]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(err.contains("--keep") && err.contains("0-a.mcap"), "{err}");
    // verify refs/ --keep refs/ with 1-b.mcap beside b.mcap: b's rerun would be 1-b.mcap.
    let refs = d.join("refs");
    std::fs::create_dir_all(&refs).unwrap();
    for n in ["1-b.mcap", "b.mcap"] {
        std::fs::write(refs.join(n), &reference).unwrap();
    }
    let (out, err, code) = rwsim(&["verify", s(&refs), "--keep", s(&refs)]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(err.contains("1-b.mcap"), "{err}");
    for f in [
        k.join("a.mcap"),
        k.join("0-a.mcap"),
        refs.join("1-b.mcap"),
        refs.join("b.mcap"),
    ] {
        assert_eq!(
            std::fs::read(&f).unwrap(),
            reference,
            "{} was changed",
            f.display()
        );
    }
    // A folder of its own keeps the reruns.
    let kept = d.join("kept");
    let (out, err, code) = rwsim(&["verify", s(&refs), "--keep", s(&kept)]);
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(kept.join("0-1-b.mcap").is_file() && kept.join("1-b.mcap").is_file());
}

#[test]
fn figures_go_through_the_output_guard() {
    let d = dir("figures");
    let csv = d.join("fig11.png");
    std::fs::write(&csv, "f_hz,mine\n1,2\n").unwrap();
    let toml = d.join("creep.svg");
    std::fs::write(&toml, "preload_n = 1e-3\n").unwrap();
    let (out, err, code) = rwsim(&["figures", "--out", s(&d)]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(
        err.contains("fig11.png") && err.contains("not a PNG image"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "f_hz,mine\n1,2\n");
    assert_eq!(
        std::fs::read_to_string(&toml).unwrap(),
        "preload_n = 1e-3\n"
    );
    assert!(
        !d.join("fig5b.svg").exists(),
        "nothing is written before the check"
    );
    std::fs::remove_file(&csv).unwrap();
    let (_, err, code) = rwsim(&["figures", "--out", s(&d)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("creep.svg") && err.contains("not an SVG"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&toml).unwrap(),
        "preload_n = 1e-3\n"
    );
}

#[test]
fn a_design_whose_scenario_conflicts_with_its_suspensions_is_bad_input() {
    let (out, err, code) = rwsim(&[
        "design",
        "scenarios/design.toml",
        "--set",
        "suspension.cable_length_m=0.01",
    ]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(out.is_empty(), "{out}");
    assert!(
        err.contains("suspension.cable_length_m") && err.contains("must be absent"),
        "{err}"
    );
}

/// The shard lines of `rwsim liftoff scenarios/liftoff.toml` with `args`.
fn liftoff_lines(args: &[&str]) -> Vec<serde_json::Value> {
    let (out, err, code) = rwsim(&[&["liftoff", "scenarios/liftoff.toml"][..], args].concat());
    assert_eq!(code, Some(0), "{err}");
    out.lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn merge_holds_lift_off_run_and_creep_shards_to_one_job_with_typed_entries() {
    let d = dir("merge-jobs");
    let sweep = |freqs: &str, shard: &str| liftoff_lines(&["--freqs", freqs, "--shard", shard]);
    let write = |name: &str, lines: &[serde_json::Value]| -> PathBuf {
        let p = d.join(name);
        let text: String = lines.iter().map(|l| l.to_string() + "\n").collect();
        std::fs::write(&p, text).unwrap();
        p
    };
    let merge = |files: &[&Path]| -> (String, String, Option<i32>) {
        let args: Vec<&str> = std::iter::once("merge")
            .chain(files.iter().map(|p| s(p)))
            .collect();
        rwsim(&args)
    };
    let first = write("a1.jsonl", &sweep("500,1000", "1/2"));
    let second = write("a2.jsonl", &sweep("500,1000", "2/2"));
    let (out, err, code) = merge(&[&first, &second]);
    assert_eq!(code, Some(0), "{err}");
    let whole = liftoff_lines(&["--freqs", "500,1000", "--json"]);
    assert_eq!(
        serde_json::from_str::<serde_json::Value>(&out).unwrap(),
        whole[0]
    );
    // The same shard given twice merges; a shard of another sweep, other --set arguments or
    // another subcommand is refused, naming its line.
    let (_, err, code) = merge(&[&first, &second, &first]);
    assert_eq!(code, Some(0), "{err}");
    let other_sweep = write("b.jsonl", &sweep("500,2000", "2/2"));
    let other_set = write(
        "c.jsonl",
        &liftoff_lines(&[
            "--freqs",
            "500,1000",
            "--shard",
            "2/2",
            "--set",
            "preload_n=2e-3",
        ]),
    );
    let (creep, err, code) = rwsim(&["creep", "scenarios/creep.toml", "--shard", "2/2"]);
    assert_eq!(code, Some(0), "{err}");
    let creep_file = d.join("creep.jsonl");
    std::fs::write(&creep_file, creep).unwrap();
    for other in [&other_sweep, &other_set, &creep_file] {
        let (out, err, code) = merge(&[&first, other]);
        assert_eq!(code, Some(2), "{}: {out}{err}", other.display());
        assert!(
            err.contains(&format!("{}:1: a shard of another job", s(other))),
            "{err}"
        );
    }
    // Two different copies of one shard, a field of the wrong type, a missing field, an index
    // far beyond the total: refused naming file:line and the field.
    let line = sweep("500,1000", "2/2").remove(0);
    let mut edits: Vec<(&str, serde_json::Value, &str)> = Vec::new();
    let mut moved = line.clone();
    let x = moved["points"][0]["l_eq_max_db"].as_f64().unwrap();
    moved["points"][0]["l_eq_max_db"] = serde_json::json!(x + 1e-9);
    edits.push(("moved", moved, "entry 1 differs from the one in"));
    let mut text = line.clone();
    text["points"][0]["l_eq_max_db"] = serde_json::json!("x");
    edits.push((
        "text",
        text,
        "points[0]: l_eq_max_db: invalid type: string \"x\"",
    ));
    let mut missing = line.clone();
    missing["points"][0]
        .as_object_mut()
        .unwrap()
        .remove("fe_ad_n");
    edits.push(("missing", missing, "missing field `fe_ad_n`"));
    let mut far = line.clone();
    far["points"][0]["index"] = serde_json::json!(1_000_000_000_000_000_000u64);
    edits.push((
        "far",
        far,
        "index 1000000000000000000 in a job of 2 entries",
    ));
    for (name, l, says) in edits {
        let p = write(&format!("{name}.jsonl"), &[l]);
        let (out, err, code) = merge(&[&second, &p]);
        assert_eq!(code, Some(2), "{name}: {out}{err}");
        assert!(
            err.contains(&format!("{}:1: ", s(&p))) && err.contains(says),
            "{name}: {err}"
        );
    }
}

#[test]
fn the_limits_bound_the_real_work_not_only_the_estimate() {
    let d = dir("real-limits");
    // A recording whose attached ear is stiff (c_tm = c_is = 1e10 N/m): its estimate passes
    // the limits, and the rerun takes about 600 times the estimated steps.
    let forged = forged_scenario(&d, "stiff.mcap", |t| {
        t + "[ear]\nc_tm_n_per_m = 1e10\nc_is_n_per_m = 1e10\n"
    });
    let t0 = Instant::now();
    let (out, err, code) = rwsim_in(
        &d,
        &[],
        &["verify", s(&forged), "--max-steps", "200000"],
        Duration::from_secs(60),
    );
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(
        err.contains("reached key `limits.max_steps` = 200000"),
        "{err}"
    );
    assert!(t0.elapsed() < Duration::from_secs(20), "{:?}", t0.elapsed());
    // A run stops at the step that passes its limit, its recording finished up to there
    // with an error event that names the key.
    let stiff = d.join("run-stiff.mcap");
    let stiff_run = |limit: &str, out: &Path| {
        let args = [
            "--set",
            "ear.c_tm_n_per_m=1e10",
            "--set",
            "ear.c_is_n_per_m=1e10",
        ];
        rwsim(&[&["run"][..], &args, &["--set", limit, "--out", s(out)]].concat())
    };
    let (out, err, code) = stiff_run("limits.max_steps=100000", &stiff);
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(
        err.contains("limits.max_steps") && err.contains("run-stiff.mcap"),
        "{err}"
    );
    assert!(whole_recording(&stiff).is_some(), "a complete recording");
    let (inspected, _, code) = rwsim(&["inspect", s(&stiff)]);
    assert_eq!(code, Some(0));
    assert!(
        inspected.contains("error                    1"),
        "{inspected}"
    );
    // Recorded samples: a run whose estimate is within max_samples but whose events (each
    // recorded) are not stops too; and /scene frames are refused by their count.
    let (out, err, code) = stiff_run("limits.max_samples=3000", &d.join("samples.mcap"));
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(
        err.contains("reached key `limits.max_samples` = 3000"),
        "{err}"
    );
    let (out, err, code) = rwsim(&[
        "run",
        "--set",
        "recording.scene=true",
        "--set",
        "recording.scene_rate_hz=1e7",
        "--set",
        "transient.sample_rate_hz=1e7",
        "--out",
        s(&d.join("scene.mcap")),
    ]);
    assert_eq!(code, Some(2), "{out}{err}");
    assert!(err.contains("limits.max_scene_frames` = 100000"), "{err}");
}

/// Copies the recording `src` to `dst` with the schema of `topic` replaced by the descriptor
/// set `fds` (its name kept), every message as it was.
fn with_schema(src: &Path, dst: &Path, topic: &str, fds: &[u8]) {
    common::rewrite_data(
        src,
        dst,
        |t, data| {
            if t == topic {
                fds.to_vec()
            } else {
                data.to_vec()
            }
        },
        |_, data| data.to_vec(),
    );
}

/// A field of a test message: (name, number, message type or None for a double).
type TestField = (String, i32, Option<String>);

/// A test message: (name, fields).
type TestMessage = (String, Vec<TestField>);

/// A descriptor set of package `rwsim` with `messages`.
fn descriptor_set(messages: &[TestMessage]) -> Vec<u8> {
    use prost::Message;
    use prost_types::field_descriptor_proto::{Label, Type};
    let message_type = messages
        .iter()
        .map(|(name, fields)| prost_types::DescriptorProto {
            name: Some(name.clone()),
            field: fields
                .iter()
                .map(|(f, n, ty)| prost_types::FieldDescriptorProto {
                    name: Some(f.clone()),
                    number: Some(*n),
                    label: Some(Label::Optional as i32),
                    r#type: Some(if ty.is_some() {
                        Type::Message
                    } else {
                        Type::Double
                    } as i32),
                    type_name: ty.as_ref().map(|t| format!(".rwsim.{t}")),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        })
        .collect();
    prost_types::FileDescriptorSet {
        file: vec![prost_types::FileDescriptorProto {
            name: Some("hostile.proto".into()),
            package: Some("rwsim".into()),
            syntax: Some("proto3".into()),
            message_type,
            ..Default::default()
        }],
    }
    .encode_to_vec()
}

/// `depth` levels of two-field messages, each field the next level, under `State`.
fn nested(depth: usize) -> Vec<TestMessage> {
    (0..=depth)
        .map(|k| {
            let name = if k == 0 {
                "State".to_string()
            } else {
                format!("L{k}")
            };
            let fields = if k == depth {
                vec![("t_s".to_string(), 1, None)]
            } else {
                let next = format!("L{}", k + 1);
                vec![
                    ("a".into(), 1, Some(next.clone())),
                    ("b".into(), 2, Some(next)),
                ]
            };
            (name, fields)
        })
        .collect()
}

#[test]
fn hostile_protobuf_schemas_are_refused_naming_the_channel_and_the_bound() {
    let d = dir("schemas");
    let rec = record(&d, "short", SHORT);
    let field = |f: &str, n: i32, t: Option<&str>| (f.to_string(), n, t.map(String::from));
    let own = vec![(
        "State".to_string(),
        vec![field("t_s", 1, None), field("me", 2, Some("State"))],
    )];
    let mutual = vec![
        ("State".to_string(), vec![field("other", 1, Some("Other"))]),
        ("Other".to_string(), vec![field("back", 1, Some("State"))]),
    ];
    // About 4 MB of harmless messages (the bound is 1 MiB).
    let huge: Vec<_> = (0..200_000)
        .map(|k| (format!("M{k}"), vec![field("x", 1, None)]))
        .chain([("State".to_string(), vec![field("t_s", 1, None)])])
        .collect();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "self",
            descriptor_set(&own),
            "contains itself (rwsim.State -> rwsim.State)",
        ),
        (
            "mutual",
            descriptor_set(&mutual),
            "contains itself (rwsim.State -> rwsim.Other -> rwsim.State)",
        ),
        (
            "deep14",
            descriptor_set(&nested(14)),
            "expands to more than 10000 fields",
        ),
        (
            "deep40",
            descriptor_set(&nested(40)),
            "expands to more than 10000 fields",
        ),
        ("huge", descriptor_set(&huge), "at most 1048576 are read"),
    ];
    let tmp = d.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let env = [("TMPDIR", s(&tmp))];
    for (name, fds, says) in &cases {
        let x = d.join(format!("{name}.mcap"));
        with_schema(&rec, &x, "/state", fds);
        for args in [
            vec!["diff", s(&rec), s(&x), "--samples"],
            vec!["verify", s(&x), "--samples"],
        ] {
            let t0 = Instant::now();
            let (out, err, code) = rwsim_in(&d, &env, &args, Duration::from_secs(60));
            assert_eq!(code, Some(2), "{name} {args:?}: {out}{err}");
            assert!(
                err.contains("channel /state") && err.contains(says),
                "{name} {args:?}: {err}"
            );
            assert!(
                t0.elapsed() < Duration::from_secs(10),
                "{name}: {:?}",
                t0.elapsed()
            );
        }
        // The recording itself is read as before where no sample is decoded.
        let (_, err, code) = rwsim(&["inspect", s(&x)]);
        assert_eq!(code, Some(0), "{name}: {err}");
    }
    assert_eq!(
        std::fs::read_dir(&tmp).unwrap().count(),
        0,
        "no temporary folder is left"
    );
}

#[test]
fn a_sample_that_is_not_a_finite_number_is_a_deviation_never_skipped() {
    let d = dir("not-finite");
    let rec = record(&d, "short", SHORT);
    let x = d.join("hostile.mcap");
    let mut n = 0;
    common::rewrite_data(
        &rec,
        &x,
        |_, data| data.to_vec(),
        |topic, data| {
            let mut b = data.to_vec();
            if topic == "/state" {
                n += 1;
                // The second field (tag 0x11: field 2, fixed64) of the 50th sample: +inf.
                if n == 50 {
                    let at = b.iter().position(|&t| t == 0x11).expect("field 2");
                    b[at + 1..at + 9].copy_from_slice(&f64::INFINITY.to_le_bytes());
                }
            }
            b
        },
    );
    let (out, err, code) = rwsim(&["diff", s(&rec), s(&x), "--samples"]);
    assert_eq!(code, Some(1), "{out}{err}");
    assert!(out.contains("1 samples not a finite number"), "{out}");
    assert!(!out.contains("inf") && !out.contains("NaN"), "{out}");
}

#[test]
fn an_interrupted_recording_is_refused_as_a_reference_saying_where_it_stopped() {
    let d = dir("interrupted-reference");
    let rec = d.join("long.mcap");
    // Once the recording has its first chunks, Ctrl-C.
    let child = common::long_run_until(&rec, 200_000);
    // SAFETY: the child's pid, a valid signal.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130));
    let t0 = Instant::now();
    let (stdout, err, code) = rwsim(&["verify", s(&rec)]);
    assert_eq!(code, Some(2), "{stdout}{err}");
    assert!(
        err.contains("long.mcap")
            && err.contains("its run was interrupted")
            && err.contains("at t = "),
        "{err}"
    );
    assert!(stdout.is_empty(), "no verdict: {stdout}");
    assert!(
        t0.elapsed() < Duration::from_secs(5),
        "refused without a rerun"
    );
}

#[test]
fn a_sound_is_attached_under_sound_with_no_parent_folder_and_older_names_still_verify() {
    let d = dir("attachment-names");
    let rec = d.join("speech.mcap");
    let (_, err, code) = rwsim(&["run", "scenarios/audio-speech.toml", "--out", s(&rec)]);
    assert_eq!(code, Some(0), "{err}");
    let bytes = std::fs::read(&rec).unwrap();
    let (c, _) = rwsim::record::read::contents(&bytes, |_| false);
    let sounds: Vec<&String> = c
        .attachments
        .keys()
        .filter(|n| *n != "scenario.toml")
        .collect();
    // The scenario names "../samples/sounds/speech-shaped.wav".
    assert_eq!(sounds, ["sound/%2E%2E/samples/sounds/speech-shaped.wav"]);
    for n in c.attachments.keys() {
        assert!(!n.split('/').any(|p| p == ".." || p.is_empty()), "{n}");
    }
    let (out, err, code) = rwsim(&["verify", s(&rec)]);
    assert_eq!(code, Some(0), "{out}{err}");
    // A recording made before the encoding carries the plain name: it verifies the same.
    let old = d.join("old-name.mcap");
    forge(
        &rec,
        &old,
        |a| {
            let data = a
                .remove("sound/%2E%2E/samples/sounds/speech-shaped.wav")
                .unwrap();
            a.insert("sound/../samples/sounds/speech-shaped.wav".into(), data);
        },
        |_| {},
    );
    let (out, err, code) = rwsim(&["verify", s(&old)]);
    assert_eq!(code, Some(0), "{out}{err}");
}
