//! Analytic benchmarks of the hybrid driver (issue 3, 8c): a mass over a rigid floor, whose
//! events follow in closed form.
//!
//! - Bouncing: dropped from h with restitution e, the mass hits the floor at
//!   t_1 = sqrt(2 h / g) with v_1 = sqrt(2 g h), then at t_(k+1) = t_k + 2 e^k v_1 / g with
//!   approach velocity e^k v_1; the impacts accumulate at t_inf = t_1 + 2 e v_1 / (g (1 - e)),
//!   where the driver must end in contact (Zeno), not stall.
//! - Lift-off: resting on the floor and pulled up by F sin(w t), it leaves the floor when
//!   F sin(w t) = m g, at t = asin(m g / F) / w.
//!
//! The driver, the impact law and the LCP are the ones the ear uses; only the system differs.

use nalgebra::SMatrix;
use rwsim::system::{Body, ContactDef, Hybrid, Law, Mode, Modes};
use rwsim::transient::{simulate, Capture, EventKind, Method, Settings};

const G: f64 = 9.81;

/// A point mass over the floor y = 0: state (y, v), gap g = y.
struct Ball {
    mass_kg: f64,
    /// Upward pull amplitude \[N\] and angular frequency \[rad/s\].
    pull: (f64, f64),
    contact: [ContactDef; 1],
}

impl Ball {
    fn new(mass_kg: f64, pull: (f64, f64)) -> Self {
        Self {
            mass_kg,
            pull,
            contact: [ContactDef {
                name: "floor",
                law: Law::Rigid,
                a: Body {
                    mass_kg,
                    velocity: 1,
                },
                b: None,
            }],
        }
    }
    fn free_acceleration(&self, t: f64) -> f64 {
        self.pull.0 * (self.pull.1 * t).sin() / self.mass_kg - G
    }
}

impl Hybrid<2> for Ball {
    fn contacts(&self) -> &[ContactDef] {
        &self.contact
    }
    fn rhs(&self, modes: &Modes, t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = match modes[0] {
            Mode::Contact => 0.0,
            Mode::Separated => self.free_acceleration(t),
        };
    }
    fn jacobian(&self, _modes: &Modes, _t: f64, _x: &[f64]) -> SMatrix<f64, 2, 2> {
        SMatrix::<f64, 2, 2>::new(0.0, 1.0, 0.0, 0.0)
    }
    fn contact_force_n(&self, _i: usize, _modes: &Modes, t: f64, _x: &[f64]) -> f64 {
        -self.mass_kg * self.free_acceleration(t)
    }
    fn gap_m(&self, _i: usize, x: &[f64]) -> f64 {
        x[0]
    }
    fn close(&self, _i: usize, x: &mut [f64; 2]) {
        x[0] = 0.0;
    }
    fn atol(&self, atol_m: f64) -> [f64; 2] {
        [atol_m, atol_m]
    }
    fn input_n(&self, t: f64) -> f64 {
        self.pull.0 * (self.pull.1 * t).sin()
    }
}

fn settings(method: Method, t_end_s: f64, restitution: f64) -> Settings {
    Settings {
        method,
        t_end_s,
        sample_dt_s: 1e-3,
        rtol: 1e-10,
        atol_m: 1e-12,
        restitution,
        zeno_velocity_m_per_s: 1e-6,
        zeno_flight_s: 1e-9,
        max_step_s: None,
        sparse: rwsim::transient::Sparse::NONE,
        work: rwsim::transient::WorkLimits::NONE,
    }
}

#[test]
fn a_bouncing_mass_hits_at_the_closed_form_times_and_comes_to_rest() {
    let h = 0.2;
    let v1 = (2.0 * G * h).sqrt();
    let t1 = (2.0 * h / G).sqrt();
    for method in [Method::Bdf, Method::Esdirk34] {
        for e in [0.5, 0.8] {
            let t_inf = t1 + 2.0 * e * v1 / (G * (1.0 - e));
            let ball = Ball::new(1e-3, (0.0, 0.0));
            let mut cap = Capture::default();
            let s = settings(method, t_inf + 0.5, e);
            simulate(&ball, [h, 0.0], [Mode::Separated; 2], &s, &mut cap).unwrap();
            let impacts: Vec<_> = cap
                .events
                .iter()
                .filter(|x| x.kind == EventKind::Impact)
                .collect();
            // Bounces until the approach falls below the Zeno velocity, e^k v1 < v_z; bounces
            // lower than the displacement tolerance may merge, so at least those with an apex
            // (e^k v1)^2 / 2g above 1000 atol must appear.
            let zeno = ((s.zeno_velocity_m_per_s / v1).ln() / e.ln()).ceil() as usize + 1;
            let resolved = (0..zeno)
                .filter(|&k| (e.powi(k as i32) * v1).powi(2) / (2.0 * G) > 1e3 * s.atol_m)
                .count();
            assert!(
                impacts.len() >= resolved && impacts.len() <= zeno + 1,
                "{method:?} e = {e}: {} impacts, closed form {resolved}..{zeno}",
                impacts.len()
            );
            let mut t_k = t1;
            for (k, imp) in impacts.iter().enumerate().take(12) {
                let v_k = e.powi(k as i32) * v1;
                assert!(
                    (imp.t_s / t_k - 1.0).abs() < 1e-6,
                    "{method:?} e = {e}, impact {k}: t {} vs {t_k}",
                    imp.t_s
                );
                let [before, _] = imp.velocities_before_m_per_s;
                let [after, _] = imp.velocities_after_m_per_s;
                assert!(
                    (before / -v_k - 1.0).abs() < 1e-6,
                    "impact {k}: {before} vs {}",
                    -v_k
                );
                assert!(
                    (after / (e * v_k) - 1.0).abs() < 1e-6,
                    "impact {k}: {after}"
                );
                t_k += 2.0 * e * v_k / G;
            }
            // Accumulation ends in contact between the first bounce too low to resolve (closed
            // form t_r) and t_inf.
            let last = cap.events.last().unwrap();
            assert_eq!(last.kind, EventKind::Contact, "{method:?} e = {e}");
            let t_r = t1
                + (0..resolved)
                    .map(|j| 2.0 * e.powi(j as i32 + 1) * v1 / G)
                    .sum::<f64>();
            assert!(
                last.t_s >= t_r * (1.0 - 1e-6) && last.t_s <= t_inf * (1.0 + 1e-9),
                "{method:?} e = {e}: contact at {} outside [{t_r}, {t_inf}]",
                last.t_s
            );
            let end = cap.samples.last().unwrap();
            assert!(end.x[0].abs() < 1e-15 && end.x[1].abs() < 1e-12, "{end:?}");
            assert_eq!(end.contacts[0].mode, Mode::Contact);
            assert!((end.contacts[0].lambda_n - 1e-3 * G).abs() < 1e-12);
        }
    }
}

#[test]
fn a_pulled_mass_lifts_off_when_the_pull_exceeds_its_weight() {
    let m = 1e-3;
    let (f, w) = (3.0 * m * G, 2.0 * std::f64::consts::PI * 50.0);
    let t_lo = (m * G / f).asin() / w;
    for method in [Method::Bdf, Method::Esdirk34, Method::TrBdf2] {
        let ball = Ball::new(m, (f, w));
        let mut cap = Capture::default();
        simulate(
            &ball,
            [0.0, 0.0],
            [Mode::Contact, Mode::Separated],
            &settings(method, 0.015, 0.0),
            &mut cap,
        )
        .unwrap();
        let lift = cap
            .events
            .iter()
            .find(|e| e.kind == EventKind::LiftOff)
            .expect("a lift-off");
        assert!(
            (lift.t_s - t_lo).abs() < 1e-9,
            "{method:?}: lift-off at {} vs {t_lo}",
            lift.t_s
        );
        // Complementarity at every sample.
        for s in &cap.samples {
            let c = s.contacts[0];
            assert!(c.lambda_n >= -1e-12 && c.gap_m >= -1e-12, "{s:?}");
            assert!(c.lambda_n * c.gap_m == 0.0);
        }
    }
}
