//! The default transient run of issue 3 (the built-in `scenarios/liftoff.toml`: 1 mN, rigid
//! contact, 1 kHz at 1.1 F_e,ad, 30 ramp + 90 periods, lift-off and re-contact in every period
//! after onset). Target (issue 3): 20 ms or less.
//! - `simulate`: the integration alone, observed by an in-memory capture;
//! - `run_case`: the whole job as `rwsim run` does it, MCAP recording included (protobuf, the
//!   default, and JSON; and with `recording.scene = true`, the viewer's `/scene`, `/tf` and
//!   `/display`).
//! - `rhs`: one evaluation of the right-hand side of the 13-state model in contact, with and
//!   without the excitation (docs/PERFORMANCE.md states its floor).

use criterion::{criterion_group, criterion_main, Criterion};
use rwsim::analysis::prepare::{simulate_ear, transient_settings};
use rwsim::analysis::run::run_case;
use rwsim::excitation::{Excitation, RampedSine};
use rwsim::linear::{level, LinearModel};
use rwsim::scenario::types::Method;
use rwsim::system::{Driven, Hybrid, TimeModel};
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
        Method::Vern65,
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
    // One right-hand side at the stage times of a steady-state step (the excitation's phasor
    // then serves each stage from its reference, as in a run), in contact, at a state off the
    // equilibrium so that every law has work to do.
    let sys = Driven::new(&tm, &exc, &[]);
    let modes = tm.initial_modes();
    let mut x = tm.initial;
    for (k, v) in x.iter_mut().enumerate() {
        *v += 1e-9 * (k as f64 + 1.0);
    }
    let t0 = 0.1;
    let h = 1.0 / (75.0 * spec.frequency_hz);
    let nodes = [0.0, 0.161, 0.327, 0.9, 0.9800255409045097, 1.0, 1.0];
    let mut dx = [0.0; rwsim::system::state::N];
    group.bench_function("rhs, 7 stages of one step", |b| {
        b.iter(|| {
            for c in nodes {
                sys.rhs(&modes, t0 + c * h, std::hint::black_box(&x), &mut dx);
            }
            std::hint::black_box(dx[1])
        })
    });
    group.bench_function("rhs without the excitation, 7 stages", |b| {
        b.iter(|| {
            for c in nodes {
                tm.rhs(&modes, t0 + c * h, std::hint::black_box(&x), 1e-4, &mut dx);
            }
            std::hint::black_box(dx[1])
        })
    });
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
