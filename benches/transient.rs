//! The default transient case of issue 3: 1 mN, rigid contact, 1 kHz at 1.1 F_e,ad,
//! 30 ramp periods + 90 periods, lift-off and re-contact in every period after onset.
//! Target (issue 3): 20 ms or less.

use criterion::{criterion_group, criterion_main, Criterion};
use rwsim::linear::LinearModel;
use rwsim::scenario::{validate, Scenario};
use rwsim::system::TimeModel;
use rwsim::transient::{excitation::RampedSine, simulate, Capture, Settings};

fn default_run(c: &mut Criterion) {
    let m = validate(&Scenario::default()).unwrap().model;
    let eq = rwsim::statics::equilibrium(&m, 1e-3).unwrap();
    let tm = TimeModel::new(&m, &eq);
    let f = 1000.0;
    let fe_ad = 1e-3
        / LinearModel::implanted(&m, &eq)
            .respond(f)
            .unwrap()
            .f_dyn
            .unwrap()
            .norm();
    let exc = RampedSine {
        amplitude_n: 1.1 * fe_ad,
        frequency_hz: f,
        ramp_periods: 30.0,
    };
    let settings = Settings {
        t_end_s: 120.0 / f,
        sample_dt_s: 1.0 / (20.0 * f),
        rtol: 1e-8,
        atol_m: 1e-15,
        restitution: 0.0,
        zeno_velocity_m_per_s: 1e-7,
    };
    let mut cap = Capture::default();
    let stats = simulate(&tm, &exc, &settings, &mut cap).unwrap();
    eprintln!(
        "default run: {} steps, {} segments, {} events",
        stats.steps,
        stats.segments,
        cap.events.len()
    );
    c.bench_function(
        "transient default (1 mN, 1 kHz, 1.1 F_e,ad, 120 periods)",
        |b| {
            b.iter(|| {
                let mut cap = Capture::default();
                std::hint::black_box(simulate(&tm, &exc, &settings, &mut cap).unwrap())
            })
        },
    );
}

criterion_group!(benches, default_run);
criterion_main!(benches);
