//! The integrators the segment loop steps, behind one [`Stepper`] trait: the explicit core on
//! the stack ([`OnStack`], [`super::rk`]) and diffsol's implicit methods ([`implicit`]: BDF,
//! ESDIRK 3(4), TR-BDF2) on the active states of a segment ([`Active`]).
use super::method::Implicit;
use super::rk::{pair::Pair, Erk, ErrorNorm};
use super::TransientError;
use crate::system::{Hybrid, Modes};
use diffsol::{
    NalgebraLU, NalgebraMat, NalgebraVec, OdeBuilder, OdeEquations, OdeSolverMethod,
    OdeSolverStopReason,
};
use nalgebra::{SMatrix, SVector};

/// What the segment loop needs of an integrator: a step towards `stop`, the time and the full
/// state after it, the dense output within it, and a cap on the next step.
pub(super) trait Stepper<const N: usize> {
    /// One accepted step; whether it reached `stop`.
    fn step(&mut self, stop: f64) -> Result<bool, TransientError>;
    /// Time after the last step \[s\].
    fn t(&self) -> f64;
    /// The full state after the last step.
    fn state(&self) -> [f64; N];
    /// The full state at `t` within the last step.
    fn interpolate(&self, t: f64) -> Result<[f64; N], TransientError>;
    /// Limits the next step to `h_max` \[s\] (one-step methods; BDF keeps its own).
    fn cap(&mut self, h_max: f64);
}

fn solver_error(t_s: f64, e: diffsol::DiffsolError) -> TransientError {
    TransientError::Solver { t_s, source: e }
}

/// The integrated (active) states within the full state vector: the inactive ones keep the
/// values of `template`.
#[derive(Debug, Clone)]
pub(super) struct Active<const N: usize> {
    /// The indices of the integrated states.
    pub(super) idx: Vec<usize>,
    /// The full state the inactive ones are taken from.
    pub(super) template: [f64; N],
}

impl<const N: usize> Active<N> {
    fn expand(&self, compact: &[f64]) -> [f64; N] {
        let mut x = self.template;
        for (&i, &v) in self.idx.iter().zip(compact) {
            x[i] = v;
        }
        x
    }
    fn compact(&self, full: &[f64]) -> Vec<f64> {
        self.idx.iter().map(|&i| full[i]).collect()
    }
    fn of(&self, v: &NalgebraVec<f64>) -> [f64; N] {
        self.expand(v.batch_as_slice(0))
    }
}

/// The explicit core on the stack with the pair `P` and the right-hand side it steps.
pub(super) struct OnStack<F, P, const N: usize, const S: usize, const E: usize> {
    rk: Erk<P, N, S, E>,
    f: F,
}

/// The explicit core with the pair `P` for `sys` in `modes` from (t0, x0), with the
/// tolerances `rtol` and `atol` on the states `idx`.
pub(super) fn on_stack<'s, P: Pair<S, E>, const N: usize, const S: usize, const E: usize>(
    sys: &'s dyn Hybrid<N>,
    modes: Modes,
    (t0, x0): (f64, [f64; N]),
    rtol: f64,
    atol: &[f64; N],
    idx: &[usize],
) -> OnStack<impl Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>) + 's, P, N, S, E> {
    let f = move |t: f64, y: &SVector<f64, N>, dy: &mut SVector<f64, N>| {
        sys.rhs(&modes, t, y.as_slice(), dy.as_mut_slice())
    };
    let norm = ErrorNorm::new(rtol, SVector::from(*atol), idx);
    let rk = Erk::new(&f, t0, SVector::from(x0), norm);
    OnStack { rk, f }
}

impl<F, P, const N: usize, const S: usize, const E: usize> Stepper<N> for OnStack<F, P, N, S, E>
where
    F: Fn(f64, &SVector<f64, N>, &mut SVector<f64, N>),
    P: Pair<S, E>,
{
    fn step(&mut self, stop: f64) -> Result<bool, TransientError> {
        self.rk
            .step(&self.f, stop)
            .map_err(|e| TransientError::Explicit {
                t_s: self.rk.state().t,
                source: e,
            })?;
        Ok(self.rk.state().t >= stop)
    }
    fn t(&self) -> f64 {
        self.rk.state().t
    }
    fn state(&self) -> [f64; N] {
        self.rk.state().y.into()
    }
    fn interpolate(&self, t: f64) -> Result<[f64; N], TransientError> {
        Ok(self.rk.interpolate(&self.f, t).into())
    }
    fn cap(&mut self, h_max: f64) {
        self.rk.cap(h_max);
    }
}

/// A Jacobian with the time and the active state (its first n entries) it was built at.
type Built<const N: usize> = (f64, [f64; N], SMatrix<f64, N, N>);

/// The last Jacobian built.
#[derive(Default)]
struct JacobianCache<const N: usize> {
    last: std::cell::Cell<Option<Built<N>>>,
}

impl<const N: usize> JacobianCache<N> {
    /// The Jacobian at (t, x): the cached one if it was built there, else `build()`'s.
    fn at(
        &self,
        t: f64,
        x: &[f64],
        build: impl FnOnce() -> SMatrix<f64, N, N>,
    ) -> SMatrix<f64, N, N> {
        match self.last.get() {
            Some((tc, xc, j)) if tc == t && &xc[..x.len()] == x => j,
            _ => {
                let j = build();
                let mut xc = [0.0; N];
                xc[..x.len()].copy_from_slice(x);
                self.last.set(Some((t, xc, j)));
                j
            }
        }
    }
}

/// The implicit integration of one segment: `sys` in `modes` from `t0` and the state of
/// `active`, with the tolerances `rtol` and `atol`, by `method` up to `stop`, stepped by `run`.
/// Only the active states are integrated; the Jacobian is built once per (t, x) for all of
/// diffsol's products with it.
#[allow(clippy::too_many_arguments)]
pub(super) fn implicit<R, const N: usize>(
    sys: &dyn Hybrid<N>,
    modes: Modes,
    (t0, active): (f64, Active<N>),
    rtol: f64,
    atol: &[f64; N],
    method: Implicit,
    stop: f64,
    run: impl FnOnce(&mut dyn Stepper<N>) -> Result<R, TransientError>,
) -> Result<R, TransientError> {
    let x0 = active.compact(&active.template);
    let (act_f, act_j) = (active.clone(), active.clone());
    let jac = JacobianCache::default();
    let n = active.idx.len();
    let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .t0(t0)
        .rtol(rtol)
        .atol(active.compact(atol))
        .rhs_implicit(
            move |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
                let full = act_f.expand(x);
                let mut d = [0.0; N];
                sys.rhs(&modes, t, &full, &mut d);
                for (yi, &i) in y.iter_mut().zip(&act_f.idx) {
                    *yi = d[i];
                }
            },
            move |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                // diffsol assembles the Jacobian from products with unit (or coloured)
                // vectors at one (t, x): it is built once for them all.
                let j = jac.at(t, x, || sys.jacobian(&modes, t, &act_j.expand(x)));
                let a = &act_j.idx;
                for (yi, &r) in y.iter_mut().zip(a) {
                    *yi = a
                        .iter()
                        .zip(v)
                        .fold(0.0, |acc, (&c, vk)| acc + j[(r, c)] * vk);
                }
            },
        )
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&x0),
            n,
        )
        .build()
        .map_err(|e| solver_error(t0, e))?;
    problem.ode_options.max_number_timesteps = usize::MAX;
    let bdf = method == Implicit::Bdf;
    macro_rules! on {
        ($solver:expr) => {{
            let solver = $solver.map_err(|e| solver_error(t0, e))?;
            run(&mut Diffsol::new(solver, active, bdf, stop, t0)?)
        }};
    }
    match method {
        Implicit::Bdf => on!(problem.bdf::<NalgebraLU<f64>>()),
        Implicit::Esdirk34 => on!(problem.esdirk34::<NalgebraLU<f64>>()),
        Implicit::TrBdf2 => on!(problem.tr_bdf2::<NalgebraLU<f64>>()),
    }
}

/// A diffsol solver of the active states.
struct Diffsol<'a, Eqn, S, const N: usize> {
    solver: S,
    active: Active<N>,
    /// BDF keeps its own step (a cap would restart its order).
    bdf: bool,
    _eqn: std::marker::PhantomData<&'a Eqn>,
}

impl<'a, Eqn, S, const N: usize> Diffsol<'a, Eqn, S, N>
where
    Eqn: OdeEquations<T = f64, V = NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    fn new(
        mut solver: S,
        active: Active<N>,
        bdf: bool,
        stop: f64,
        t0: f64,
    ) -> Result<Self, TransientError> {
        solver
            .set_stop_time(stop)
            .map_err(|e| solver_error(t0, e))?;
        Ok(Self {
            solver,
            active,
            bdf,
            _eqn: std::marker::PhantomData,
        })
    }
}

impl<'a, Eqn, S, const N: usize> Stepper<N> for Diffsol<'a, Eqn, S, N>
where
    Eqn: OdeEquations<T = f64, V = NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    fn step(&mut self, _stop: f64) -> Result<bool, TransientError> {
        let reason = self
            .solver
            .step()
            .map_err(|e| solver_error(self.solver.state().t, e))?;
        Ok(matches!(reason, OdeSolverStopReason::TstopReached))
    }
    fn t(&self) -> f64 {
        self.solver.state().t
    }
    fn state(&self) -> [f64; N] {
        self.active.of(self.solver.state().y)
    }
    fn interpolate(&self, t: f64) -> Result<[f64; N], TransientError> {
        let x = self.solver.interpolate(t).map_err(|e| solver_error(t, e))?;
        Ok(self.active.of(&x))
    }
    fn cap(&mut self, h_max: f64) {
        if !self.bdf && self.solver.state().h > h_max {
            *self.solver.state_mut().h = h_max;
        }
    }
}
