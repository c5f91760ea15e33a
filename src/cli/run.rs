//! `rwsim run`: the time-domain job with its recording.
use super::{failed, print_results, Failure, JobOutput, Outcome};
use rwsim::analysis::case_error::{CaseError, CaseErrorKind};
use rwsim::analysis::run::{run_cases, RunCase};
use rwsim::analysis::shard::JobKind;
use rwsim::analysis::watch::{case_file, CaseFile, RunOptions};
use rwsim::failure::Classify;
use rwsim::scenario;
use std::path::PathBuf;

/// Time-domain run with unilateral contact, recorded to MCAP. Without SCENARIO: the built-in
/// lift-off case (1 mN, rigid contact, 1 kHz at 1.1 F_e,ad), written to recordings/default.mcap.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML); omit for the built-in default (scenarios/liftoff.toml).
    scenario: Option<PathBuf>,
    #[command(flatten)]
    set: super::Overrides,
    /// Recording file; with several cases each gets the case label appended.
    #[arg(long, value_name = "FILE.mcap")]
    out: Option<PathBuf>,
    /// Audio runs: write the stapes velocity, nonlinear (channel 1) and linearized (channel
    /// 2), as a float WAV at the sound's rate, its scale in FILE.wav.json beside it; with
    /// several cases each gets the case label appended.
    #[arg(long, value_name = "FILE.wav")]
    wav_out: Option<PathBuf>,
    #[command(flatten)]
    output: JobOutput,
}

/// Runs it.
pub fn run(a: Args) -> Outcome {
    let (mut set, default_out) = scenario_of(&a)?;
    super::require_implanted(&set, "run")?;
    let out = a.out.unwrap_or(default_out);
    if let Some(w) = &a.wav_out {
        check_wav_out(&set, w)?;
    }
    let (single, total) = (set.cases.len() == 1, set.cases.len());
    let job = a.output.job(JobKind::Run, &set, &[]);
    if let Some(sh) = a.output.shard {
        set.cases.retain(|c| sh.takes(c.index));
    }
    let paths: Vec<PathBuf> = set
        .cases
        .iter()
        .map(|c| case_file(&out, &c.label, single, CaseFile::Recording))
        .collect();
    check_run_outputs(
        &set,
        a.scenario.as_deref(),
        &paths,
        a.wav_out.as_deref(),
        single,
    )?;
    super::handle_signals();
    let multi = indicatif::MultiProgress::new();
    let options = RunOptions {
        interrupt: super::interrupt(),
        progress: Some(&multi),
        wav_out: a.wav_out.as_deref(),
        single_case: single,
    };
    let text = !a.output.json && a.output.shard.is_none();
    let Sorted {
        results,
        interrupted,
        refused,
        errors,
    } = sorted(run_cases(&set, &paths, options), text);
    if !refused.is_empty() {
        return Err(Failure::Usage(refused.join("; ")));
    }
    print_results(
        ("cases", job.as_ref()),
        (&results, total),
        &[],
        &a.output,
        || {
            for r in &results {
                print_case(r);
                if let Some(c) = set.cases.iter().find(|c| c.index == r.index) {
                    let (t, x) = (&c.scenario.transient, &c.scenario.excitation);
                    if let Some(why) = rwsim::analysis::distortion::no_window_reason(t, x) {
                        outln!("  distortion            {why}");
                    }
                }
            }
        },
    )?;
    if !interrupted.is_empty() {
        errors.iter().for_each(|m| eprintln!("error: {m}"));
        return Err(Failure::Interrupted(interrupted.join("; ")));
    }
    if !errors.is_empty() {
        return Err(failed(&errors));
    }
    Ok(())
}

/// The scenario (the file given, or the built-in default) and its default recording path.
fn scenario_of(a: &Args) -> Result<(scenario::ScenarioSet, PathBuf), Failure> {
    Ok(match &a.scenario {
        Some(path) => {
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
            (
                scenario::load_file(path, &a.set.set)?,
                PathBuf::from("recordings").join(format!("{stem}.mcap")),
            )
        }
        None => (
            scenario::load_str(
                "<built-in scenarios/liftoff.toml>",
                rwsim::DEFAULT_RUN_SCENARIO,
                &a.set.set,
            )?,
            PathBuf::from("recordings/default.mcap"),
        ),
    })
}

/// The cases' outcomes sorted: results, interruptions, refusals (bad input) and failures.
struct Sorted {
    results: Vec<RunCase>,
    interrupted: Vec<String>,
    refused: Vec<String>,
    errors: Vec<String>,
}

/// Sorts the outcomes; with `text`, an interrupted case's partial result is printed.
fn sorted(outcomes: Vec<Result<RunCase, CaseError>>, text: bool) -> Sorted {
    let mut s = Sorted {
        results: Vec::new(),
        interrupted: Vec::new(),
        refused: Vec::new(),
        errors: Vec::new(),
    };
    for r in outcomes {
        match r {
            Ok(r) => s.results.push(r),
            Err(e) if e.is_interrupted() => {
                if let (
                    true,
                    CaseErrorKind::Interrupted {
                        recording: Some(recording),
                        ..
                    },
                ) = (text, &e.kind)
                {
                    // The report says where it stopped and what the recording holds: the
                    // closing line only says why it ended.
                    print_partial(&e.label, std::path::Path::new(recording));
                    s.interrupted.push(format!(
                        "case \"{}\": stopped by the signal (the report above says where)",
                        e.label
                    ));
                    continue;
                }
                s.interrupted.push(e.to_string());
            }
            Err(e) if e.is_input() => s.refused.push(e.to_string()),
            Err(e) => s.errors.push(e.to_string()),
        }
    }
    s
}

/// `--wav-out` needs an audio excitation and a folder that exists (bad input otherwise).
fn check_wav_out(set: &scenario::ScenarioSet, w: &std::path::Path) -> Outcome {
    if let Some(c) = set.cases.iter().find(|c| c.validated.sound.is_none()) {
        return Err(Failure::Usage(format!(
            "--wav-out {}: case \"{}\" of {} has no sound (excitation.kind = \"audio\" writes the stapes velocity as a WAV)",
            w.display(),
            c.label,
            set.file
        )));
    }
    let folder = w.parent().filter(|p| !p.as_os_str().is_empty());
    if folder.is_some_and(|p| !p.is_dir()) {
        return Err(Failure::Usage(format!(
            "--wav-out {}: the folder {} does not exist",
            w.display(),
            folder.expect("some").display()
        )));
    }
    Ok(())
}

/// Every file the run writes (the recordings, the WAVs and their `.json`) through the output
/// guard: none may be the scenario or a sound it reads, a link, a file of another kind, or
/// the path of another output.
fn check_run_outputs(
    set: &scenario::ScenarioSet,
    scenario: Option<&std::path::Path>,
    recordings: &[PathBuf],
    wav_out: Option<&std::path::Path>,
    single: bool,
) -> Outcome {
    use rwsim::files::Kind;
    let mut outputs: Vec<(PathBuf, Kind)> =
        recordings.iter().map(|p| (p.clone(), Kind::Mcap)).collect();
    if let Some(w) = wav_out {
        for c in &set.cases {
            let wav = case_file(w, &c.label, single, CaseFile::Wav);
            let mut json = wav.as_os_str().to_owned();
            json.push(".json");
            outputs.push((wav, Kind::Wav));
            outputs.push((PathBuf::from(json), Kind::Json));
        }
    }
    let sounds: Vec<PathBuf> = set
        .cases
        .iter()
        .filter_map(|c| c.validated.sound.as_ref().map(|s| s.path.clone()))
        .collect();
    let inputs: Vec<&std::path::Path> = scenario
        .into_iter()
        .chain(sounds.iter().map(PathBuf::as_path))
        .collect();
    let outputs: Vec<(&std::path::Path, Kind)> =
        outputs.iter().map(|(p, k)| (p.as_path(), *k)).collect();
    super::check_outputs(&outputs, &inputs)
}

/// What an interrupted case did up to its interruption, as its recording has it: the time
/// reached and its events by kind (lift-offs with the first one's time).
fn print_partial(label: &str, recording: &std::path::Path) {
    let name = recording.display().to_string();
    let Ok(i) = rwsim::record::inspect::inspect_file(recording) else {
        return;
    };
    let t_end = i.t_range_s.map_or(0.0, |[_, b]| b);
    outln!(
        "case \"{}\": INTERRUPTED at {:.3} ms simulated; recording {} (finished, {} messages)",
        super::escaped(label),
        t_end * 1e3,
        super::escaped(&name),
        i.message_count
    );
    let kind = |e: &serde_json::Value| e["kind"].as_str().unwrap_or("").to_string();
    let lift_offs: Vec<f64> = i
        .events
        .iter()
        .filter(|e| kind(e) == "lift_off" && e["contact"] == "rwm")
        .filter_map(|e| e["t_s"].as_f64())
        .collect();
    match lift_offs.first() {
        Some(t) => outln!(
            "  lift-off              yes so far: first at {:.6} ms, {} times",
            t * 1e3,
            lift_offs.len()
        ),
        None => outln!("  lift-off              none so far"),
    }
    let mut kinds: std::collections::BTreeMap<String, usize> = Default::default();
    for e in &i.events {
        *kinds.entry(kind(e)).or_default() += 1;
    }
    let counts: Vec<String> = kinds.iter().map(|(k, n)| format!("{n} {k}")).collect();
    outln!(
        "  events                {}",
        super::escaped(&counts.join(", "))
    );
}

/// The text report of one case.
fn print_case(r: &RunCase) {
    outln!(
        "case \"{}\": {:.1} ms simulated, {} steps, recording {}",
        r.label,
        r.t_end_s * 1e3,
        r.steps,
        r.recording
    );
    match r.excitation.as_str() {
        "none" => outln!("  excitation            none (a hold)"),
        "audio" => {}
        kind => outln!(
            "  excitation            {kind}, {:.4} mN at {} Hz ({:.3} F_e,ad; F_e,ad = {:.4} mN)",
            r.amplitude_n * 1e3,
            r.frequency_hz,
            r.amplitude_n / r.fe_ad_n,
            r.fe_ad_n * 1e3
        ),
    }
    if let Some(a) = &r.audio {
        print_audio(a);
        outln!(
            "  contact force         smallest {:.4} mN; {:.4} mN at the start, {:.4} mN at the end",
            r.min_contact_force_n * 1e3,
            r.contact_force_start_n * 1e3,
            r.contact_force_end_n * 1e3
        );
        return;
    }
    match r.first_lift_off_s {
        Some(t) => outln!(
            "  lift-off              yes: first at {:.6} ms, {} times",
            t * 1e3,
            r.lift_off_count
        ),
        None => outln!("  lift-off              no"),
    }
    outln!(
        "  smallest contact force {:.4} mN (the least while in contact; 0 in flight)",
        r.min_contact_force_n * 1e3
    );
    outln!("  largest gap           {:.3} nm", r.max_gap_m * 1e9);
    if let (Some(thd), Some(p), Some([a, b])) =
        (r.thd_percent, &r.periodicity, r.distortion_window_s)
    {
        let force = match r.thd_contact_force_percent {
            Some(f) => format!("{f:.3} % of the contact force"),
            None => "none of the contact force (it has no fundamental: off the membrane)".into(),
        };
        outln!(
            "  distortion            THD {thd:.3} % of y_s, {force} ({:.1}-{:.1} ms)",
            a * 1e3,
            b * 1e3
        );
        match p.as_str() {
            "T" => outln!("  response              periodic in the excitation period"),
            "none" => outln!(
                "  response              NOT periodic (no repetition within 3 excitation periods)"
            ),
            m => outln!("  response              periodic in {m}, not in T (subharmonics)"),
        }
    }
    if r.wall_contacts > 0 {
        outln!("  niche wall            hit {} times", r.wall_contacts);
    }
    outln!(
        "  contact force         {:.4} mN at the start, {:.4} mN at the end",
        r.contact_force_start_n * 1e3,
        r.contact_force_end_n * 1e3
    );
}

/// The text report of an audio run.
fn print_audio(a: &rwsim::analysis::audio::AudioReport) {
    let level = a
        .level_db_spl
        .map_or(String::new(), |l| format!(" at {l:.1} dB SPL"));
    outln!(
        "  sound                 {} (channel {}, {} Hz), {:.3} s from {:.3} s, fades {:.3} s",
        a.file,
        a.channel,
        a.sample_rate_hz,
        a.duration_s,
        a.start_s,
        a.ramp_s
    );
    outln!(
        "  drive                 {}{level}: peak force {:.4} mN, RMS {:.4} mN",
        a.drive,
        a.peak_force_n * 1e3,
        a.rms_force_n * 1e3
    );
    if let Some(f) = &a.filter {
        outln!(
            "  equivalent filter     {} taps (latency {:.1} ms, left out), {:.0}-{:.0} Hz: within {:.3} dB and {:.2} deg of the model (worst at {:.0} Hz)",
            f.taps,
            f.latency_s * 1e3,
            f.band_hz[0],
            f.band_hz[1],
            f.max_gain_error_db,
            f.max_phase_error_deg,
            f.worst_hz
        );
    }
    match (a.first_lift_off_s, a.worst_lift_off_s) {
        (Some(first), Some(worst)) => {
            outln!(
                "  lift-off              yes: {} times, first at {:.3} ms, worst (largest gap) at {:.3} ms",
                a.lift_off_count,
                first * 1e3,
                worst * 1e3
            );
            outln!(
                "  flight                {:.4} ms in all, {:.3} % of the span; largest gap {:.3} nm",
                a.flight_time_s * 1e3,
                100.0 * a.flight_fraction,
                a.max_gap_m * 1e9
            );
        }
        _ => outln!("  lift-off              no"),
    }
    outln!(
        "  linear model          smallest contact force {:.4} mN{}",
        a.linear_min_contact_force_n * 1e3,
        if a.linear_min_contact_force_n < 0.0 {
            " (below 0: it predicts lift-off)"
        } else {
            ""
        }
    );
    let d = &a.distortion;
    outln!(
        "  distortion            {:.1} dB re the linear response over the band ({:.1} % of it during flight)",
        d.dsr_db,
        100.0 * d.share_in_flight
    );
    let bands: Vec<String> = d
        .bands
        .iter()
        .filter_map(|b| b.dsr_db.map(|x| format!("{}: {x:.1}", b.centre_hz)))
        .collect();
    outln!("  per third octave [dB] {}", bands.join(", "));
    outln!(
        "  integration           longest step {:.2} us (sample interval {:.2} us); recorded at {:.1} Hz",
        a.longest_step_s * 1e6,
        1e6 / a.sample_rate_hz,
        a.recording_rate_hz
    );
    if let Some(w) = &a.wav_out {
        outln!("  stapes velocity WAV   {w} (scale in {w}.json)");
    }
}
