//! The default transient run of issue 3 (the built-in `scenarios/liftoff.toml`: 1 mN, rigid
//! contact, 1 kHz at 1.1 F_e,ad, 30 ramp + 90 periods, lift-off and re-contact in every period
//! after onset). Target (issue 3): 20 ms or less.
//! - `simulate`: the integration alone, observed by an in-memory capture;
//! - `run_case`: the whole job as `rwsim run` does it, MCAP recording included (protobuf, the
//!   default, and JSON; and with `recording.scene = true`, the viewer's `/scene`, `/tf` and
//!   `/display`).

use criterion::{criterion_group, criterion_main, Criterion};
use rwsim::analysis::prepare::{simulate_ear, transient_settings};
use rwsim::analysis::run::run_case;
use rwsim::excitation::{Excitation, RampedSine};
use rwsim::linear::{level, LinearModel};
use rwsim::scenario::types::Method;
use rwsim::system::TimeModel;
use rwsim::transient::Capture;

fn default_run(c: &mut Criterion) {
    let set = rwsim::scenario::load_str("liftoff.toml", rwsim::DEFAULT_RUN_SCENARIO, &[]).unwrap();
    let case = &set.cases[0];
    let m = &case.validated.model;
    let fp = m.preload_n.unwrap();
    let eq = rwsim::statics::equilibrium(m, fp).unwrap();
    let tm = TimeModel::new(m, &eq);
    let spec = &case.scenario.excitation;
    let g_f = LinearModel::implanted(m, &eq)
        .respond(spec.frequency_hz)
        .unwrap()
        .f_dyn
        .unwrap()
        .norm();
    let exc = Excitation::Sine(RampedSine {
        amplitude_n: spec.amplitude_fraction_of_fe_ad.unwrap() * level::admissible_force_n(fp, g_f),
        frequency_hz: spec.frequency_hz,
        ramp_periods: spec.ramp_periods,
    });
    let mut group = c.benchmark_group("transient default (liftoff.toml)");
    for method in [
        Method::Bdf,
        Method::Esdirk34,
        Method::TrBdf2,
        Method::Tsit45,
        Method::AutoBdf,
    ] {
        let settings = rwsim::transient::Settings {
            method,
            ..transient_settings(&case.scenario.transient, spec)
        };
        let mut cap = Capture::default();
        let stats = simulate_ear(&tm, &exc, &settings, &mut cap).unwrap();
        let lifts = cap
            .events
            .iter()
            .filter(|e| e.kind == rwsim::transient::EventKind::LiftOff)
            .count();
        eprintln!(
            "default run, {}: {} steps, {} segments, {} events, {lifts} lift-offs",
            method.as_str(),
            stats.steps,
            stats.segments,
            cap.events.len()
        );
        group.bench_function(format!("simulate {}", method.as_str()), |b| {
            b.iter(|| {
                let mut cap = Capture::default();
                std::hint::black_box(simulate_ear(&tm, &exc, &settings, &mut cap).unwrap())
            })
        });
    }
    let out = std::env::temp_dir().join("rwsim-bench-default.mcap");
    group.bench_function("run_case with MCAP", |b| {
        b.iter(|| std::hint::black_box(run_case(&set, case, &out).unwrap()))
    });
    // The same job recorded in the JSON encoding (recording.encoding = "json"), and with the
    // viewer's channels (a /scene frame at each of the 2593 samples).
    for (name, set) in [
        (
            "run_case with MCAP, JSON encoding",
            "recording.encoding=json",
        ),
        ("run_case with MCAP and scene", "recording.scene=true"),
    ] {
        let variant =
            rwsim::scenario::load_str("liftoff.toml", rwsim::DEFAULT_RUN_SCENARIO, &[set.into()])
                .unwrap();
        let out = std::env::temp_dir().join(format!("rwsim-bench-{}.mcap", set.replace('=', "-")));
        group.bench_function(name, |b| {
            b.iter(|| std::hint::black_box(run_case(&variant, &variant.cases[0], &out).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, default_run);
criterion_main!(benches);
