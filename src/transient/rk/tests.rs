//! The core's orders, its controller's work and its corner cases, for both pairs.
use super::*;
use nalgebra::Vector2;

/// y1' = y2, y2' = -y1 + cos(2 t).
fn forced(t: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>) {
    dy[0] = y[1];
    dy[1] = -y[0] + (2.0 * t).cos();
}

/// With y(0) = (1, 0): y1 = (4/3) cos t - (1/3) cos 2t, y2 its derivative.
fn exact(t: f64) -> Vector2<f64> {
    Vector2::new(
        4.0 / 3.0 * t.cos() - (2.0 * t).cos() / 3.0,
        -4.0 / 3.0 * t.sin() + 2.0 / 3.0 * (2.0 * t).sin(),
    )
}

/// The Kepler problem q'' = -q / |q|^3 with eccentricity 0.2 from its pericentre
/// (nonlinear, the classic test of an explicit pair's order: its nonlinear order conditions,
/// which the linear oscillator does not all reach), state (q_x, q_y, p_x, p_y).
fn kepler(_t: f64, y: &SVector<f64, 4>, dy: &mut SVector<f64, 4>) {
    let r3 = (y[0] * y[0] + y[1] * y[1]).powf(1.5);
    *dy = SVector::from([y[2], y[3], -y[0] / r3, -y[1] / r3]);
}

/// Its exact solution: the eccentric anomaly from Kepler's equation E - e sin E = t
/// (Newton's method to rounding).
fn kepler_exact(t: f64) -> SVector<f64, 4> {
    let e = 0.2f64;
    let mut ea = t;
    for _ in 0..50 {
        ea -= (ea - e * ea.sin() - t) / (1.0 - e * ea.cos());
    }
    let (s, c) = ea.sin_cos();
    let w = (1.0 - e * e).sqrt();
    let de = 1.0 / (1.0 - e * c);
    SVector::from([c - e, w * s, -s * de, w * c * de])
}

type Problem<const N: usize> = (
    fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
    fn(f64) -> SVector<f64, N>,
    f64,
);

/// Fixed steps h of `problem` over (0, t_end) from its exact state at 0 (every step
/// accepted: the tolerance is huge); the largest error at the steps' ends and the largest
/// error of the dense output at 0.3 and 0.7 of each step.
fn fixed<P: Pair<S, E>, const S: usize, const E: usize, const N: usize>(
    (f, exact, t_end): Problem<N>,
    h: f64,
) -> (f64, f64) {
    let active: Vec<usize> = (0..N).collect();
    let norm = ErrorNorm::new(1e10, SVector::repeat(1e10), &active);
    let mut rk = Erk::<P, N, S, E>::new(&f, 0.0, exact(0.0), norm);
    let (mut ends, mut dense): (f64, f64) = (0.0, 0.0);
    while rk.state().t < t_end - 1e-12 {
        rk.set_step(h);
        rk.step(&f, t_end).unwrap();
        let (t0, t1) = (rk.state().t_prev, rk.state().t);
        ends = ends.max((rk.state().y - exact(t1)).norm());
        for th in [0.3, 0.7] {
            let tm = t0 + th * (t1 - t0);
            dense = dense.max((rk.interpolate(&f, tm) - exact(tm)).norm());
        }
    }
    assert_eq!(rk.stats().rejected, 0);
    (ends, dense)
}

/// The observed orders of the end error and of the dense output's over the steps `hs`, each
/// half the one before.
fn orders<P: Pair<S, E>, const S: usize, const E: usize, const N: usize>(
    problem: Problem<N>,
    hs: &[f64],
) -> Vec<(f64, f64)> {
    let e: Vec<(f64, f64)> = hs
        .iter()
        .map(|&h| fixed::<P, S, E, N>(problem, h))
        .collect();
    e.windows(2)
        .map(|w| ((w[0].0 / w[1].0).log2(), (w[0].1 / w[1].1).log2()))
        .collect()
}

const OSCILLATOR: Problem<2> = (forced, exact, 2.0);
/// One orbit.
const KEPLER: Problem<4> = (kepler, kepler_exact, std::f64::consts::TAU);

#[test]
fn tsitouras_global_error_falls_with_the_fifth_power_of_the_step() {
    let hs = [0.1, 0.05, 0.025];
    let tau = std::f64::consts::TAU;
    let kepler = [tau / 64.0, tau / 128.0, tau / 256.0, tau / 512.0];
    let kepler = orders::<tsit5::Tsit5Pair, 7, 0, 4>(KEPLER, &kepler);
    let oscillator = orders::<tsit5::Tsit5Pair, 7, 0, 2>(OSCILLATOR, &hs);
    for (end, dense) in oscillator.into_iter().chain(kepler) {
        assert!((end - 5.0).abs() < 0.3, "order {end}");
        // The dense output's local error is O(h^5), the global error O(h^5): the
        // mid-step error falls with at least the fourth power.
        assert!(dense > 3.7, "dense order {dense}");
    }
}

#[test]
fn verners_global_error_and_its_dense_output_fall_with_the_sixth_power() {
    // The orbit's error meets a floor of about 1e-11 from h = tau / 128 on (rounding: the
    // pair's weights, up to 208 in size, cancel; it falls only slowly with h below), so the
    // orders are taken above it: 6.5 and 8.2 measured (the error's leading terms partly
    // cancel over the orbit), against 5.0 and 5.1 for Tsitouras' pair at the same steps.
    let tau = std::f64::consts::TAU;
    let hs = [tau / 32.0, tau / 64.0, tau / 128.0];
    for (end, dense) in orders::<vern6::Vern6Pair, 9, 1, 4>(KEPLER, &hs) {
        assert!(end > 5.7, "order {end}");
        // Its interpolant's local error is O(h^6) (order 5), under the global O(h^6).
        assert!(dense > 5.6, "dense order {dense}");
    }
    // And at every step it is the more accurate one.
    for h in hs {
        let (v, t) = (
            fixed::<vern6::Vern6Pair, 9, 1, 4>(KEPLER, h),
            fixed::<tsit5::Tsit5Pair, 7, 0, 4>(KEPLER, h),
        );
        assert!(v.0 < 0.1 * t.0 && v.1 < 0.1 * t.1, "{v:?} vs {t:?}");
    }
    // On the linear oscillator the error of order 6 nearly vanishes: it falls with the
    // seventh power, at least the sixth.
    for (end, dense) in orders::<vern6::Vern6Pair, 9, 1, 2>(OSCILLATOR, &[0.4, 0.2, 0.1]) {
        assert!(end > 5.8 && dense > 5.6, "order {end}, dense {dense}");
    }
}

#[test]
fn the_extra_stages_are_evaluated_once_a_step_and_only_when_interpolated() {
    let mut rk = Vern6::<2>::new(
        &forced,
        0.0,
        Vector2::new(1.0, 0.0),
        ErrorNorm::new(1e10, Vector2::repeat(1e10), &[0, 1]),
    );
    // The start: f0 and the starting step's trial.
    assert_eq!(rk.stats().evaluations, 2);
    rk.set_step(0.1);
    rk.step(&forced, 2.0).unwrap();
    assert_eq!(rk.stats().evaluations, 2 + 8);
    let a = rk.interpolate(&forced, 0.03);
    let b = rk.interpolate(&forced, 0.07);
    assert_eq!(rk.stats().evaluations, 2 + 8 + 1);
    assert_eq!(rk.interpolate(&forced, 0.03), a);
    assert_ne!(a, b);
    // At the step's ends no extra stage is needed.
    rk.set_step(0.1);
    rk.step(&forced, 2.0).unwrap();
    assert_eq!(rk.interpolate(&forced, rk.state().t), rk.state().y);
    assert_eq!(rk.stats().evaluations, 2 + 16 + 1);
    // The next step discards them.
    let t = 0.5 * (rk.state().t_prev + rk.state().t);
    assert!((rk.interpolate(&forced, t) - exact(t)).norm() < 1e-7);
    assert_eq!(rk.stats().evaluations, 2 + 16 + 2);
}

/// y' = -50 (y - cos t), y(0) = 0: a first step of 1 s is far too large; the controller
/// rejects and shrinks it, and the adaptive run meets its tolerance.
fn rejects_and_meets_the_tolerance<P: Pair<S, E>, const S: usize, const E: usize>() {
    let f =
        |t: f64, y: &SVector<f64, 1>, dy: &mut SVector<f64, 1>| dy[0] = -50.0 * (y[0] - t.cos());
    let exact = |t: f64| {
        let k = 50.0f64;
        k * (k * t.cos() + t.sin() - k * (-k * t).exp()) / (k * k + 1.0)
    };
    let mut rk = Erk::<P, 1, S, E>::new(
        &f,
        0.0,
        SVector::from([0.0]),
        ErrorNorm::new(1e-8, SVector::from([1e-10]), &[0]),
    );
    rk.set_step(1.0);
    let mut worst: f64 = 0.0;
    while rk.state().t < 3.0 {
        rk.step(&f, 3.0).unwrap();
        worst = worst.max((rk.state().y[0] - exact(rk.state().t)).abs());
    }
    assert!(rk.stats().rejected >= 1, "{} rejected", rk.stats().rejected);
    assert!(worst < 1e-7, "{worst}");
    assert_eq!(rk.state().t, 3.0);
}

#[test]
fn a_step_too_large_is_rejected_and_the_tolerance_met() {
    rejects_and_meets_the_tolerance::<tsit5::Tsit5Pair, 7, 0>();
    rejects_and_meets_the_tolerance::<vern6::Vern6Pair, 9, 1>();
}

#[test]
fn the_higher_order_pair_takes_fewer_steps_at_a_tight_tolerance() {
    // The forced oscillator over 20 s at rtol 1e-10: both meet the tolerance's scale, and
    // Verner's pair takes fewer steps (its error falls faster with the step).
    fn run<P: Pair<S, E>, const S: usize, const E: usize>() -> (usize, f64, RkStats) {
        let mut rk = Erk::<P, 2, S, E>::new(
            &forced,
            0.0,
            Vector2::new(1.0, 0.0),
            ErrorNorm::new(1e-10, Vector2::repeat(1e-12), &[0, 1]),
        );
        let mut steps = 0;
        while rk.state().t < 20.0 {
            rk.step(&forced, 20.0).unwrap();
            steps += 1;
        }
        let err = (rk.state().y - exact(20.0)).norm();
        (steps, err, rk.stats())
    }
    let (st, et, _) = run::<tsit5::Tsit5Pair, 7, 0>();
    let (sv, ev, nv) = run::<vern6::Vern6Pair, 9, 1>();
    assert!(et < 1e-7 && ev < 1e-7, "{et:e} {ev:e}");
    assert!(sv < st, "{sv} vs {st} steps");
    // Without interpolation, 8 evaluations a trial (and 2 at the start).
    assert_eq!(nv.evaluations, 8 * (sv + nv.rejected) + 2);
}

#[test]
fn a_stop_closer_than_the_times_resolution_is_reached() {
    // Segments between an event and a breakpoint can be a few ulps long.
    let f = |_t: f64, y: &SVector<f64, 1>, dy: &mut SVector<f64, 1>| dy[0] = -y[0];
    for gap in [0.0, 3e-17, 1e-15] {
        let t0 = 0.1;
        let mut rk = Tsit5::new(
            &f,
            t0,
            SVector::from([2.0]),
            ErrorNorm::new(1e-8, SVector::from([1e-12]), &[0]),
        );
        let stop = t0 + gap;
        rk.step(&f, stop).unwrap();
        assert_eq!(rk.state().t, stop.max(t0));
        assert!((rk.state().y[0] - 2.0 * (-(stop - t0)).exp()).abs() < 1e-15);
        assert_eq!(rk.interpolate(&f, stop)[0], rk.state().y[0]);
        // And the next step goes on from there.
        rk.step(&f, 1.0).unwrap();
        assert!(rk.state().t > stop);
    }
}

#[test]
fn an_inactive_state_keeps_its_value() {
    let f = |_t: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>| {
        dy[0] = -y[0];
        dy[1] = 1.0;
    };
    let norm = ErrorNorm::new(1e-10, Vector2::repeat(1e-12), &[0]);
    let mut rk = Tsit5::new(&f, 0.0, Vector2::new(1.0, 7.0), norm);
    let mut rv = Vern6::new(&f, 0.0, Vector2::new(1.0, 7.0), norm);
    while rk.state().t < 1.0 {
        rk.step(&f, 1.0).unwrap();
    }
    while rv.state().t < 1.0 {
        rv.step(&f, 1.0).unwrap();
        let t = 0.5 * (rv.state().t_prev + rv.state().t);
        assert_eq!(rv.interpolate(&f, t)[1], 7.0);
    }
    for y in [rk.state().y, rv.state().y] {
        assert_eq!(y[1], 7.0);
        assert!((y[0] - (-1.0f64).exp()).abs() < 1e-9);
    }
}

/// |R(z)| of one step h = 1 on y' = lambda y, lambda = z = r e^(i phi), as the real system
/// (Re y, Im y) from (1, 0).
fn amplification<P: Pair<S, E>, const S: usize, const E: usize>(r: f64, phi: f64) -> f64 {
    let (a, b) = (r * phi.cos(), r * phi.sin());
    let f = move |_t: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>| {
        *dy = Vector2::new(a * y[0] - b * y[1], b * y[0] + a * y[1]);
    };
    let norm = ErrorNorm::new(1e10, Vector2::repeat(1e10), &[0, 1]);
    let mut rk = Erk::<P, 2, S, E>::new(&f, 0.0, Vector2::new(1.0, 0.0), norm);
    rk.set_step(1.0);
    rk.step(&f, 1.0).unwrap();
    rk.state().y.norm()
}

#[test]
fn verners_stability_region_holds_the_bound_the_method_choice_takes() {
    // The per-segment choice (transient::stiffness) takes an explicit segment where
    // h rho(J) <= 3.3, Tsitouras' real-axis bound (3.5); Verner's region is larger (4.86 on
    // the real axis, 4.59 at 135 degrees, computed from its stability polynomial), so the same
    // choice holds for either pair.
    use std::f64::consts::PI;
    let bound = crate::transient::stiffness::TSIT45_STABILITY;
    for phi in [PI, 0.75 * PI] {
        assert!(amplification::<tsit5::Tsit5Pair, 7, 0>(bound, phi) <= 1.0);
        assert!(amplification::<vern6::Vern6Pair, 9, 1>(bound, phi) <= 1.0);
        assert!(amplification::<vern6::Vern6Pair, 9, 1>(4.5, phi) <= 1.0);
    }
    assert!(amplification::<tsit5::Tsit5Pair, 7, 0>(3.6, PI) > 1.0);
    assert!(amplification::<vern6::Vern6Pair, 9, 1>(4.9, PI) > 1.0);
}

/// The largest error of the dense output at 0.3 and 0.7 of one step of h taken from the
/// exact state at t0 = 1 on the Kepler problem: the local error of the interpolant alone.
fn local_dense_error<P: Pair<S, E>, const S: usize, const E: usize>(h: f64) -> f64 {
    let (f, exact, _) = KEPLER;
    let norm = ErrorNorm::new(1e10, SVector::repeat(1e10), &[0, 1, 2, 3]);
    let t0 = 1.0;
    let mut rk = Erk::<P, 4, S, E>::new(&f, t0, exact(t0), norm);
    rk.set_step(h);
    rk.step(&f, t0 + 1.0).unwrap();
    [0.3, 0.7]
        .iter()
        .map(|th| (rk.interpolate(&f, t0 + th * h) - exact(t0 + th * h)).norm())
        .fold(0.0, f64::max)
}

#[test]
fn the_dense_outputs_local_errors_show_their_orders() {
    // A continuous extension of order p has a local error O(h^(p+1)): Tsitouras' (p = 4)
    // falls at least with h^4.7, Verner's (p = 5, the weights derived for this core) with
    // h^5.7 (measured 6.7 and 6.4 between h = 0.1 and 0.025: its order-6 error, minimized in
    // the derivation, is still small against the order-7 terms there).
    for (p, errs) in [
        (
            4.0,
            [0.1, 0.05, 0.025].map(local_dense_error::<tsit5::Tsit5Pair, 7, 0>),
        ),
        (
            5.0,
            [0.1, 0.05, 0.025].map(local_dense_error::<vern6::Vern6Pair, 9, 1>),
        ),
    ] {
        for w in errs.windows(2) {
            let slope = (w[0] / w[1]).log2();
            assert!(slope > p + 0.7, "order {p}: slope {slope}, {errs:?}");
        }
    }
}
