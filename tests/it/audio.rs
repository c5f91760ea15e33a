//! Audio excitation (issue 13): a sound through the implant against independent references:
//! the same sine given as kind = "sine", the normal ear's linear response to the sound (the
//! forward model through an FFT, not the engine), the sine's lift-off limits, and refusals of
//! bad files.

use crate::common;
use common::rwsim;
use rwsim::analysis::distortion::analyse;
use rwsim::analysis::prepare::{prepare, simulate_ear, transient_settings};
use rwsim::audio::{spectrum, wav};
use rwsim::scenario;
use rwsim::system::state::{CF, N};
use rwsim::transient::{Event, EventKind, Observer, Sample, Settings};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("audio");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Collects y_s on the sampling grid and the lift-off times.
#[derive(Default)]
struct Trace {
    t: Vec<f64>,
    ys: Vec<f64>,
    lift_offs: Vec<f64>,
    i_h: f64,
}

impl Observer<N> for Trace {
    fn sample(&mut self, s: &Sample<N>) {
        if s.grid_index.is_some() {
            self.t.push(s.t_s);
            self.ys.push(s.x[CF] / self.i_h);
        }
    }
    fn event(&mut self, e: &Event) {
        if e.kind == EventKind::LiftOff && e.contact == "rwm" {
            self.lift_offs.push(e.t_s);
        }
    }
}

/// Runs case 0 of `text` (a scenario in `dir`) sampled every `dt` to its end with `method`.
fn simulate(text: &str, dt: f64, t_end: f64, method: &str) -> Trace {
    let path = dir().join("case.toml");
    std::fs::write(&path, text).unwrap();
    let set = scenario::load_file(&path, &[format!("transient.method={method}")]).unwrap();
    let case = &set.cases[0];
    let p = prepare(case).unwrap();
    let settings = Settings {
        t_end_s: t_end,
        sample_dt_s: dt,
        ..transient_settings(&case.scenario.transient, &case.scenario.excitation)
    };
    let mut tr = Trace {
        i_h: case.validated.model.ear.chain.i_h,
        ..Default::default()
    };
    simulate_ear(&p.tm, &p.excitation, &settings, &mut tr).unwrap();
    tr
}

#[test]
fn a_wav_of_a_sine_lifts_off_and_distorts_as_the_sine_does() {
    // The default lift-off case: 1 kHz, 30 ramp periods, 90 periods, 1.1 F_e,ad = 1.1800 mN
    // (rwsim run's own report of it). The WAV holds the same waveform A w(t) sin(2 pi f t) at
    // 48 kHz, 32-bit float, scaled by 0.5; drive = "force" restores A at the peak sample.
    let (f, fs, ramp, total) = (1000.0, 48_000.0, 30.0, 120.0);
    let n = (total / f * fs) as usize + 1;
    let w = |t: f64| rwsim::excitation::ramp(t, ramp / f) * (2.0 * PI * f * t).sin();
    let x: Vec<f32> = (0..n).map(|k| (0.5 * w(k as f64 / fs)) as f32).collect();
    let file = dir().join("sine.wav");
    wav::write_float(&file, fs as u32, &[&x], "sine", "synthetic test").unwrap();
    let sine = simulate("preload_n = 1e-3\n", 1.0 / (64.0 * f), total / f, "bdf");
    let amplitude = 1.1 * 1.072_7e-3; // 1.1 F_e,ad, F_e,ad from rwsim run of this case
    let amplitude = sine_amplitude(amplitude);
    let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs() as f64)) * 2.0;
    let text = format!(
        "preload_n = 1e-3\n[excitation]\nkind = \"audio\"\nfile = \"sine.wav\"\ndrive = \"force\"\nramp_s = 0.0\namplitude_n = {}\n",
        amplitude * peak
    );
    for method in ["bdf", "tsit45"] {
        let audio = simulate(&text, 1.0 / (64.0 * f), total / f, method);
        assert_eq!(audio.lift_offs.len(), sine.lift_offs.len(), "{method}");
        // The spline's interpolation error, 5/384 (w h)^4 = 3e-6 of the force at 1 kHz and
        // 48 kHz, moves a lift-off by about that fraction of a period: 1e-9 s; the
        // integrators' tolerances add their own, so 2e-7 s (0.02 % of a period) is asked.
        for (a, b) in audio.lift_offs.iter().zip(&sine.lift_offs) {
            assert!((a - b).abs() < 2e-7, "{method}: {a} vs {b}");
        }
        let window = |tr: &Trace| {
            let k = tr.t.len() - 36 * 64;
            analyse(&tr.t[k..], &tr.ys[k..], f, 64).thd_percent
        };
        let (ta, ts) = (window(&audio), window(&sine));
        assert!((ta / ts - 1.0).abs() < 1e-3, "{method}: THD {ta} vs {ts} %");
        assert!(ts > 0.1, "the case distorts: {ts} %");
    }
}

/// The sine's amplitude, as `prepare` computes it for the default case (1.1 F_e,ad).
fn sine_amplitude(approx: f64) -> f64 {
    let set = scenario::load_str("<t>", "preload_n = 1e-3\n", &[]).unwrap();
    let a = prepare(&set.cases[0]).unwrap().amplitude_n;
    assert!((a / approx - 1.0).abs() < 1e-3);
    a
}

#[test]
fn the_equivalent_drive_moves_the_stapes_as_the_normal_ear() {
    // At 60 dB SPL (no lift-off), the stapes displacement of the implanted ear equals the
    // normal ear's linear response to the same sound: (y_s,n / p)(f) times the sound's
    // spectrum, by FFT, band-passed to analysis.band_hz, within 1 % RMS.
    let fs = 22_050.0;
    let sound = rwsim::audio::synth::speech_shaped_noise(fs, 1.0, 0.1, 11);
    let file = dir().join("speech.wav");
    wav::write_pcm16(&file, fs as u32, &sound, "speech", "synthetic test").unwrap();
    let text = "preload_n = 1e-3\n[analysis]\nband_hz = [100.0, 8000.0]\n[excitation]\nkind = \"audio\"\nfile = \"speech.wav\"\nlevel_db_spl = 60.0\nramp_s = 0.02\n";
    let path = dir().join("speech.toml");
    std::fs::write(&path, text).unwrap();
    let set = scenario::load_file(&path, &[]).unwrap();
    let case = &set.cases[0];
    let s = case.validated.sound.as_ref().unwrap();
    let n = s.samples.len();
    let tr = simulate(text, 1.0 / fs, s.t_end_s(), "tsit45");
    assert_eq!(tr.ys.len(), n);
    assert!(tr.lift_offs.is_empty());
    // The sound pressure as the run takes it (faded, at 60 dB SPL RMS before the fades).
    let gain = rwsim::audio::rms_pressure_pa(60.0) / s.rms;
    let p: Vec<f64> = s.faded().iter().map(|v| v * gain).collect();
    let len = spectrum::fft_len(2 * n);
    let mut ps = spectrum::rfft(&p, len);
    let freqs: Vec<f64> = (0..ps.len()).map(|j| j as f64 * fs / len as f64).collect();
    let h = rwsim::analysis::freq::normal_stapes_per_pa(&freqs);
    for (j, c) in ps.iter_mut().enumerate() {
        let inside = freqs[j] >= 100.0 && freqs[j] <= 8000.0;
        *c = if inside { *c * h[j].unwrap() } else { 0.0 * *c };
    }
    let normal = spectrum::irfft(&ps, len);
    let ys = spectrum::band_pass(&tr.ys, fs, [100.0, 8000.0]);
    // Away from the fades (20 ms) and the filter's edges.
    let k = (0.1 * fs) as usize..n - (0.1 * fs) as usize;
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let (s, c) = v.fold((0.0, 0), |(s, c), x| (s + x * x, c + 1));
        (s / c as f64).sqrt()
    };
    let err = rms(&mut k.clone().map(|i| ys[i] - normal[i]));
    let size = rms(&mut k.clone().map(|i| normal[i]));
    eprintln!(
        "equivalent drive: {:.4} % RMS from the normal ear",
        100.0 * err / size
    );
    assert!(
        err < 0.01 * size,
        "{err} vs {size}: {} %",
        100.0 * err / size
    );
}

#[test]
fn a_tone_lifts_off_at_the_sines_onset_and_the_level_is_monotone() {
    // A 1 kHz tone: its lift-off level equals the sine's onset at 1 kHz (rwsim liftoff: the
    // L_eq of the onset amplitude, within the onset ratio of L_eq,max), within 0.1 dB; below
    // the found bracket it stays on, above it lifts off.
    let fs = 16_000.0;
    let x: Vec<f64> = (0..(0.25 * fs) as usize)
        .map(|k| 0.5 * (2.0 * PI * 1000.0 * k as f64 / fs).sin())
        .collect();
    let file = dir().join("tone.wav");
    wav::write_pcm16(&file, fs as u32, &x, "tone", "synthetic test").unwrap();
    let path = dir().join("tone.toml");
    std::fs::write(
        &path,
        "preload_n = 1e-3\n[excitation]\nkind = \"audio\"\nfile = \"tone.wav\"\nlevel_db_spl = 100.0\nramp_s = 0.03\n",
    )
    .unwrap();
    let p = path.to_str().unwrap();
    let (out, err, code) = rwsim(&["liftoff", p, "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let s = &v["sounds"][0];
    let level = s["level_db_spl"].as_f64().unwrap();
    let [lo, hi] = [0, 1].map(|i| s["bracket_db_spl"][i].as_f64().unwrap());
    let (out, err, code) = rwsim(&[
        "liftoff",
        "scenarios/liftoff.toml",
        "--freqs",
        "1000",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let sine: serde_json::Value = serde_json::from_str(&out).unwrap();
    let pt = &sine["points"][0];
    let onset_db = pt["l_eq_onset_db"].as_f64().unwrap();
    let lmax = pt["l_eq_max_db"].as_f64().unwrap();
    let ratio_db = 20.0 * pt["ratio"].as_f64().unwrap().log10();
    eprintln!("tone: lift-off level {level} dB SPL, sine onset {onset_db}, L_eq,max {lmax}");
    assert!((level - onset_db).abs() < 0.1, "{level} vs {onset_db}");
    assert!(
        (level - lmax).abs() <= ratio_db.abs() + 0.1,
        "{level} vs {lmax} ({ratio_db} dB)"
    );
    for (at, lifts) in [(lo - 0.3, false), (hi + 0.3, true)] {
        let (out, err, code) = rwsim(&[
            "run",
            p,
            "--json",
            "--out",
            dir().join("tone.mcap").to_str().unwrap(),
            "--set",
            &format!("excitation.level_db_spl={at}"),
        ]);
        assert_eq!(code, Some(0), "{err}");
        let r: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(r["cases"][0]["lift_off"], lifts, "at {at} dB SPL");
    }
}

#[test]
fn a_run_reports_flight_and_distortion_and_writes_the_velocity_wav() {
    let wav_out = dir().join("speech-out.wav");
    let (out, err, code) = rwsim(&[
        "run",
        "scenarios/audio-speech.toml",
        "--json",
        "--set",
        "excitation.duration_s=0.5",
        "--set",
        "excitation.level_db_spl=112",
        "--out",
        dir().join("speech.mcap").to_str().unwrap(),
        "--wav-out",
        wav_out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    let a = &r["cases"][0]["audio"];
    assert!(a["lift_off_count"].as_u64().unwrap() > 0, "{a}");
    let (flight, frac) = (
        a["flight_time_s"].as_f64().unwrap(),
        a["flight_fraction"].as_f64().unwrap(),
    );
    assert!(flight > 0.0 && (frac - flight / 0.5).abs() < 1e-9);
    assert!(a["linear_min_contact_force_n"].as_f64().unwrap() < 0.0);
    let d = &a["distortion"];
    assert!(d["dsr_db"].as_f64().unwrap() > -40.0);
    let share = d["share_in_flight"].as_f64().unwrap();
    assert!(share > 0.0 && share <= 1.0);
    assert!(a["longest_step_s"].as_f64().unwrap() <= 1.0 / 22_050.0 * (1.0 + 1e-9));
    assert!(a["filter"]["max_gain_error_db"].as_f64().unwrap() < 0.05);
    // The WAV: two float channels at the sound's rate, scale beside it.
    let w = wav::read_span(&wav_out, Some(1), 0.0, None).unwrap();
    assert_eq!((w.sample_rate_hz, w.channels), (22_050.0, 2));
    assert_eq!(w.samples.len(), 11_025);
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir().join("speech-out.wav.json")).unwrap())
            .unwrap();
    let scale = side["scale_m_per_s_per_full_scale"].as_f64().unwrap();
    let peak = w.samples.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.0 && peak <= 0.9 + 1e-6);
}

#[test]
fn bad_sound_files_are_refused_naming_the_file_and_what_is_wrong() {
    let d = dir();
    let fs = 16_000u32;
    let tone: Vec<f64> = (0..1600).map(|k| (k as f64 * 0.3).sin() * 0.5).collect();
    wav::write_pcm16(&d.join("ok.wav"), fs, &tone, "ok", "t").unwrap();
    wav::write_pcm16(&d.join("slow.wav"), 7000, &tone, "slow", "t").unwrap();
    wav::write_pcm16(&d.join("empty.wav"), fs, &[], "empty", "t").unwrap();
    std::fs::write(d.join("text.wav"), "RIFF? no, just text").unwrap();
    let mut nan: Vec<f32> = tone.iter().map(|v| *v as f32).collect();
    nan[100] = f32::NAN;
    wav::write_float(&d.join("nan.wav"), fs, &[&nan], "nan", "t").unwrap();
    for (file, extra, says) in [
        ("text.wav", "", "not a readable WAV"),
        ("empty.wav", "", "no samples"),
        ("ok.wav", "duration_s = 1.0\n", "ends outside the file"),
        ("nan.wav", "", "not finite"),
        (
            "slow.wav",
            "",
            "sample rate of at least 2 x analysis.band_hz[1] = 8000 Hz",
        ),
        ("missing.wav", "", "does not exist"),
        (
            "ok.wav",
            "channel = 2\n",
            "channel 2 asked for, the file has 1",
        ),
    ] {
        let path = d.join("bad.toml");
        std::fs::write(
            &path,
            format!("[excitation]\nkind = \"audio\"\nfile = \"{file}\"\n{extra}"),
        )
        .unwrap();
        let (_, err, code) = rwsim(&[
            "run",
            path.to_str().unwrap(),
            "--out",
            d.join("bad.mcap").to_str().unwrap(),
        ]);
        assert_eq!(code, Some(2), "{file}: {err}");
        assert!(
            err.contains("bad.toml") && err.contains(says),
            "{file}: {err}"
        );
        assert!(
            err.contains(file) || err.contains("excitation."),
            "{file}: {err}"
        );
    }
}
