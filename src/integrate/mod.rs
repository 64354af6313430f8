//! Time integration: fixed-step RK4, adaptive Dormand–Prince 5(4) and the L-stable Rosenbrock
//! method Rodas4 (for stiff machines, with the exact Jacobian on the Lagrangian route), with
//! dense output, stop times and events, shared by every model and by any first-order ODE.
//!
//! The front door for a [`Lagrangian`] is [`Solver::simulate`] over a [`LagrangianProblem`]
//! (or [`Solver::solve_lagrangian`] for a plain run); [`Solver::solve`] over a [`Problem`] is the
//! lower-level first-order route it runs on.
//!
//! The pieces:
//!
//! * [`OdeSystem`]: a first-order system `ẋ = f(t, x)` whose state is a fixed-size nalgebra
//!   matrix (`SVector` is `SMatrix<_, R, 1>`), with a fallible right-hand side.
//! * [`SecondOrder`]: any [`Lagrangian`] as a first-order system, state `[q | q̇]` (an `N × 2`
//!   matrix), right-hand side `[q̇ | q̈]` with `q̈` from [`Dynamics::accelerations`].
//! * [`Problem`]: the span (backward in time if `t_end < t0`), the initial state, stop times
//!   (where the right-hand side is discontinuous), output times and [`Event`]s.
//! * [`LagrangianProblem`] for [`Solver::simulate`]: the same for a [`Lagrangian`] from
//!   `(q₀, q̇₀)`, with [`LagrangianEvent`]s over `(t, q, q̇)` whose actions may change the state
//!   and restart the run ([`Solution::restarts`]), and integrals along the run.
//! * [`Rk4`] (fixed step), [`Dopri5`] (adaptive, Hairer's DOPRI5) and [`Rodas4`] (stiff,
//!   Hairer–Wanner's RODAS), all [`Solver`]s.
//! * [`Dop853`]: Hairer's DOP853, the explicit 8(5,3) pair with 7th-order dense output, for
//!   tight tolerances (a [`Solver`] on the same driver and [`Options`]).
//! * [`Solution`]: times and states, the dense interpolant, events, [`Stats`] and the
//!   [`StopReason`]; a failed run returns a [`Failure`] that keeps the trajectory computed so far.
//!
//! # Example: a harmonic oscillator as a first-order system
//!
//! ```
//! use lagrangian::integrate::{Dopri5, OdeSystem, Options, Problem, Solver};
//! use nalgebra::{vector, SVector};
//! use lagrangian::Error;
//!
//! /// ẍ = −ω²x as (x, v)' = (v, −ω²x).
//! struct Oscillator { omega: f64 }
//! impl OdeSystem<2> for Oscillator {
//!     fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
//!         Ok(vector![x[1], -self.omega * self.omega * x[0]])
//!     }
//! }
//!
//! let sys = Oscillator { omega: 2.0 };
//! let grid: Vec<f64> = (0..=10).map(|i| i as f64 * 0.5).collect();
//! let problem = Problem::new(0.0, vector![1.0, 0.0], 5.0)?
//!     .with_output_times(&grid)?
//!     .dense_output(true); // keep every step's interpolant, for sol.dense below
//! let solver = Dopri5::new(Options::default().rtol(1e-10).atol(1e-12))?;
//! let sol = solver.solve(&sys, &problem)?;
//! for (t, x) in sol.t.iter().zip(&sol.x) {
//!     assert!((x[0] - (2.0 * t).cos()).abs() < 1e-8);
//! }
//! // The dense output answers at any time in the span.
//! assert!((sol.dense(1.234)?[0] - (2.0 * 1.234_f64).cos()).abs() < 1e-8);
//! # Ok::<(), lagrangian::Error>(())
//! ```
//!
//! # Example: a Lagrangian, integrated directly from (q₀, q̇₀)
//!
//! ```
//! use lagrangian::integrate::{Dopri5, Event, Direction, LagrangianEvent, LagrangianProblem, Options, Problem, SecondOrder, Solver, StopReason};
//! use nalgebra::{vector, SMatrix, SVector};
//! use lagrangian::{DualScalar, Lagrangian};
//!
//! /// A simple pendulum, q = angle from the downward vertical.
//! struct Pendulum { l: f64, g: f64 }
//! impl Lagrangian<1> for Pendulum {
//!     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
//!         qd[0] * qd[0] * (0.5 * self.l * self.l)
//!     }
//!     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
//!         -q[0].cos() * (self.g * self.l)
//!     }
//! }
//!
//! let p = Pendulum { l: 1.0, g: 9.81 };
//! let solver = Dopri5::new(Options::default().rtol(1e-10).atol(1e-10))?;
//!
//! // The shortcut: no first-order form to write.
//! let sol = solver.solve_lagrangian(&p, 0.0, &vector![0.01], &vector![0.0], 2.0)?;
//! let omega = (9.81_f64).sqrt(); // small-angle frequency
//! let last = sol.t.len() - 1;
//! assert!((sol.q(last)[0] - 0.01 * (omega * 2.0).cos()).abs() < 1e-6);
//!
//! // With events over (t, q, q̇): the first downward zero crossing of q ends the run.
//! let problem = LagrangianProblem::new(0.0, vector![0.01], vector![0.0], 10.0)?.with_event(
//!     LagrangianEvent::new(|_t, q, _qd| q[0]).direction(Direction::Falling).terminal(true),
//! );
//! let sol = solver.simulate(&p, &problem)?;
//! assert!((sol.events[0].t - std::f64::consts::FRAC_PI_2 / omega).abs() < 1e-4);
//!
//! // The same as a first-order Problem over the raw N × 2 state [q | q̇].
//! let system = SecondOrder::new(&p);
//! let x0 = SecondOrder::<Pendulum, 1>::state(&vector![0.01], &vector![0.0]);
//! let problem = Problem::new(0.0, x0, 10.0)?.with_event(
//!     Event::new(|_t, x: &SMatrix<f64, 1, 2>| x[(0, 0)])
//!         .direction(Direction::Falling)
//!         .terminal(true),
//! );
//! let sol = solver.solve(&system, &problem)?;
//! assert_eq!(sol.stop, StopReason::Event(0));
//! // A quarter of the small-angle period (the amplitude correction is ~ 6e-6 relative).
//! assert!((sol.events[0].t - std::f64::consts::FRAC_PI_2 / omega).abs() < 1e-4);
//! # Ok::<(), lagrangian::Error>(())
//! ```
//!
//! See [`docs/integrators.md`] for the methods, the step-size controller, dense output, events and
//! how to choose tolerances.
//!
//! [`docs/integrators.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/integrators.md

mod backward;
mod dop853;
mod dopri5;
mod driver;
mod lagrangian_problem;
mod options;
mod problem;
mod rk4;
mod rodas;
mod solution;

pub use dop853::Dop853;
pub use dopri5::Dopri5;
pub use lagrangian_problem::{
    Crossing, LagrangianEvent, LagrangianProblem, Resume, DEFAULT_MAX_RESTARTS,
};
pub use options::Options;
pub use problem::{Direction, Event, Problem, MAX_INTERIOR_CHECKS};
pub use rk4::Rk4;
pub use rodas::{FiniteDifferenceJacobian, OdeJacobian, Rodas4};
// The hooks of the forward sensitivities (`crate::sensitivity::run`) into Rodas4.
pub(crate) use rodas::{Derivatives, SecondOrderJacobian, StepJacobian};
pub use solution::{EventHit, Failure, Restart, Solution, Stats, StopReason};
// Each step's interpolant, for the energy books' quadrature along a run (`crate::energy`).
pub(crate) use solution::Segment;

use crate::error::Short;
use crate::{Dynamics, Error, Lagrangian};
use nalgebra::{SMatrix, SVector};

/// The most samples [`uniform_grid`] makes (80 MB of times; each sample of a solution holds a
/// state besides).
pub const MAX_GRID_SAMPLES: usize = 10_000_000;

/// Output times `t0, t0 + step, …, t_end` (the last one exactly `t_end`), for
/// [`Problem::with_output_times`].
///
/// ```
/// use lagrangian::integrate::uniform_grid;
/// assert_eq!(uniform_grid(0.0, 1.0, 0.25)?, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
/// assert_eq!(uniform_grid(0.0, 1.0, 0.3)?, vec![0.0, 0.3, 0.6, 0.8999999999999999, 1.0]);
/// assert!(uniform_grid(0.0, 1.0, 1e-300).is_err()); // would not fit in memory
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidOption`] (named `output_step`) unless `step` is finite and > 0 and the grid
/// has at most [`MAX_GRID_SAMPLES`] samples; `t0`, `t_end` must be finite with `t_end > t0`.
pub fn uniform_grid(t0: f64, t_end: f64, step: f64) -> Result<Vec<f64>, Error> {
    if !(t0.is_finite() && t_end.is_finite() && t_end > t0) {
        return Err(Error::invalid_option(
            "t_end",
            t_end,
            format!("a finite end time > t0 = {}", Short(t0)),
        ));
    }
    // Samples: t0 + i·step for i = 0, 1, … while below t_end, then t_end itself.
    let intervals = ((t_end - t0) / step).ceil();
    if !(step.is_finite() && step > 0.0 && intervals < MAX_GRID_SAMPLES as f64) {
        return Err(Error::invalid_option(
            "output_step",
            step,
            format!(
                "a finite sample spacing > {:e} s (at most {MAX_GRID_SAMPLES} samples over \
                 [{}, {}])",
                (t_end - t0) / (MAX_GRID_SAMPLES - 1) as f64,
                Short(t0),
                Short(t_end)
            ),
        ));
    }
    let mut grid = Vec::with_capacity(intervals as usize + 1);
    grid.push(t0);
    grid.extend(
        (1..intervals as usize)
            .map(|i| t0 + i as f64 * step)
            .take_while(|&t| t < t_end),
    );
    grid.push(t_end);
    Ok(grid)
}

/// A first-order system `ẋ = f(t, x)` with a state of fixed size `R × C` (a column vector
/// `SVector<f64, R>` when `C = 1`, the default).
///
/// The right-hand side is fallible so that a model can report that it cannot be evaluated
/// (a singular mass matrix, a state outside its domain). In a trial stage of [`Dopri5`] that
/// only means the step was too large: the step is rejected and retried smaller, a bounded
/// number of times (like a non-finite value; see [`docs/integrators.md`]). An error that ends the
/// run is returned in a [`Failure`] with the trajectory computed so far, timed at the last
/// accepted step.
///
/// Implement it with fixed-size nalgebra types only: the integrators then never allocate in a
/// step.
///
/// [`docs/integrators.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/integrators.md
pub trait OdeSystem<const R: usize, const C: usize = 1> {
    /// The time derivative of the state at `(t, x)`.
    ///
    /// # Errors
    /// Whatever the model cannot evaluate; returned unchanged in [`Failure::error`].
    fn rhs(&self, t: f64, x: &SMatrix<f64, R, C>) -> Result<SMatrix<f64, R, C>, Error>;

    /// Moves a state just accepted by an integrator back onto an invariant manifold of the
    /// system, in place, and says whether it changed it (a method with a first-same-as-last
    /// stage then evaluates the right-hand side again). Called after every accepted step,
    /// before the step is recorded. The default does nothing; [`SecondOrder`] forwards to
    /// [`Lagrangian::project_state`], which a constrained model overrides.
    ///
    /// # Errors
    /// Whatever keeps the state from being projected; the run ends with it.
    fn project(&self, t: f64, x: &mut SMatrix<f64, R, C>) -> Result<bool, Error> {
        let _ = (t, x);
        Ok(false)
    }
}

impl<T: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize> OdeSystem<R, C> for &T {
    fn rhs(&self, t: f64, x: &SMatrix<f64, R, C>) -> Result<SMatrix<f64, R, C>, Error> {
        (**self).rhs(t, x)
    }
    fn project(&self, t: f64, x: &mut SMatrix<f64, R, C>) -> Result<bool, Error> {
        (**self).project(t, x)
    }
}

/// Any [`Lagrangian`] with `N` coordinates as a first-order system.
///
/// The state is an `N × 2` matrix: column 0 holds `q`, column 1 holds `q̇`. The right-hand side is
/// `[q̇ | q̈]` with `q̈ = M⁻¹(Q − h − ∂Φ/∂q̇ − ∂U/∂q)` from [`Dynamics::accelerations`]. Its errors
/// (a mass matrix that is not positive definite, a non-finite term) in a trial stage of
/// [`Dopri5`] reject the step, exactly as a non-finite value from an [`OdeSystem`] would; one
/// that ends the run carries the time the solution reached.
///
/// Per-component tolerances ([`Options::rtol_per_component`]) take the state in nalgebra's
/// column-major order: the `N` entries of `q` first, then the `N` entries of `q̇`.
pub struct SecondOrder<'a, L: ?Sized, const N: usize> {
    model: &'a L,
}

impl<'a, L: Lagrangian<N> + ?Sized, const N: usize> SecondOrder<'a, L, N> {
    /// Wraps a model.
    pub fn new(model: &'a L) -> Self {
        SecondOrder { model }
    }

    /// The state matrix `[q | q̇]` (column 0 = `q`, column 1 = `q̇`). Same as
    /// [`second_order_state`], which needs no type annotation.
    pub fn state(q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, 2> {
        second_order_state(q, qd)
    }

    /// The wrapped model.
    pub fn model(&self) -> &'a L {
        self.model
    }
}

impl<L: ?Sized, const N: usize> Clone for SecondOrder<'_, L, N> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<L: ?Sized, const N: usize> Copy for SecondOrder<'_, L, N> {}

/// Names the model's type and `N`, without asking the model to be `Debug`.
impl<L: ?Sized, const N: usize> std::fmt::Debug for SecondOrder<'_, L, N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SecondOrder")
            .field("model", &std::any::type_name::<L>())
            .field("N", &N)
            .finish()
    }
}

/// The state matrix `[q | q̇]` of [`SecondOrder`] (column 0 = `q`, column 1 = `q̇`).
///
/// ```
/// use lagrangian::integrate::second_order_state;
/// use nalgebra::vector;
/// let x = second_order_state(&vector![1.0, 2.0], &vector![3.0, 4.0]);
/// assert_eq!((x[(1, 0)], x[(0, 1)]), (2.0, 3.0));
/// ```
pub fn second_order_state<const N: usize>(
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> SMatrix<f64, N, 2> {
    let mut x = SMatrix::<f64, N, 2>::zeros();
    x.set_column(0, q);
    x.set_column(1, qd);
    x
}

impl<L: Lagrangian<N> + ?Sized, const N: usize> OdeSystem<N, 2> for SecondOrder<'_, L, N> {
    fn rhs(&self, t: f64, x: &SMatrix<f64, N, 2>) -> Result<SMatrix<f64, N, 2>, Error> {
        let q: SVector<f64, N> = x.fixed_columns::<1>(0).into_owned();
        let qd: SVector<f64, N> = x.fixed_columns::<1>(1).into_owned();
        let qdd = self.model.accelerations(t, &q, &qd)?;
        Ok(second_order_state(&qd, &qdd))
    }
    fn project(&self, t: f64, x: &mut SMatrix<f64, N, 2>) -> Result<bool, Error> {
        let mut q: SVector<f64, N> = x.fixed_columns::<1>(0).into_owned();
        let mut qd: SVector<f64, N> = x.fixed_columns::<1>(1).into_owned();
        let moved = self.model.project_state(t, &mut q, &mut qd)?;
        if moved {
            *x = second_order_state(&q, &qd);
        }
        Ok(moved)
    }
}

/// An integration method: [`Rk4`], [`Dopri5`] or [`Rodas4`].
///
/// Both run the same driver (stop times, output times, events, failures), so a model behaves the
/// same under either; only the stepping differs.
pub trait Solver {
    /// Integrates `system` over `problem`. Lower-level: the first-order route, for any
    /// `ẋ = f(t, x)`; a [`Lagrangian`] runs through [`simulate`](Self::simulate) (front door).
    ///
    /// # Errors
    /// A [`Failure`]: the [`Error`] (with the time at which the run stopped and why) and the
    /// partial [`Solution`] up to that point. Option errors that only show with the problem's
    /// size (a per-component tolerance of the wrong length) are reported here too, with an
    /// empty trajectory.
    fn solve<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        &self,
        system: &S,
        problem: &Problem<'_, R, C>,
    ) -> Result<Solution<R, C>, Failure<R, C>>;

    /// Integrates a [`Lagrangian`] as the second-order system [`SecondOrder`] over `problem`.
    /// Lower-level: what [`simulate`](Self::simulate) (front door) runs on. The default is [`solve`](Self::solve); an implicit method overrides it to use the
    /// model's exact Jacobian ([`Rodas4`]). The models' `simulate_with` call this, so that
    /// any solver runs them the best way it can.
    ///
    /// # Errors
    /// As [`solve`](Self::solve).
    fn solve_second_order<L: Lagrangian<N> + ?Sized, const N: usize>(
        &self,
        system: &SecondOrder<'_, L, N>,
        problem: &Problem<'_, N, 2>,
    ) -> Result<Solution<N, 2>, Failure<N, 2>> {
        self.solve(system, problem)
    }

    /// Simulates a [`Lagrangian`] over a [`LagrangianProblem`] (the front door): output times, stop times,
    /// events over `(t, q, q̇)` (terminal at the `n`-th crossing, or with an action that changes
    /// the state and restarts the run), integrals along the run, forward or backward in time.
    /// Runs on [`solve_second_order`](Self::solve_second_order), so [`Rodas4`] keeps the
    /// model's exact Jacobian.
    ///
    /// ```
    /// use lagrangian::integrate::{Direction, Dopri5, LagrangianEvent, LagrangianProblem, Options, Resume, Solver};
    /// use lagrangian::{DualScalar, Lagrangian};
    /// use nalgebra::{vector, SVector};
    ///
    /// /// A ball of unit mass at height q under gravity.
    /// struct Ball;
    /// impl Lagrangian<1> for Ball {
    ///     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
    ///         v[0] * v[0] * 0.5
    ///     }
    ///     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
    ///         q[0] * 9.81
    ///     }
    /// }
    /// let e = 0.5; // restitution
    /// let floor = LagrangianEvent::new(|_t, q, _qd| q[0])
    ///     .direction(Direction::Falling)
    ///     .on_event(move |_t, _q, qd| {
    ///         qd[0] *= -e;
    ///         Resume::Continue
    ///     });
    /// let problem = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 1.0)?.with_event(floor);
    /// let sol = Dopri5::new(Options::default().rtol(1e-10).atol(1e-12))?.simulate(&Ball, &problem)?;
    /// // Dropped from 1 m: the first impact at √(2/g), the second one 2·e·√(2/g) later.
    /// let t1 = (2.0 / 9.81_f64).sqrt();
    /// assert!((sol.restarts[0].t - t1).abs() < 1e-9);
    /// assert!((sol.restarts[1].t - (t1 + 2.0 * e * t1)).abs() < 1e-9);
    /// assert!((sol.restarts[0].after[(0, 1)] - e * 9.81 * t1).abs() < 1e-8);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// A [`Failure`] with the trajectory up to it (restarts and integrals included): the
    /// errors of [`solve`](Self::solve), a non-finite state set by an action or a non-finite
    /// integrand ([`Error::NonFinite`]), more restarts than
    /// [`LagrangianProblem::max_restarts`] or a `terminal_after(0)` ([`Error::InvalidOption`]).
    fn simulate<L: Lagrangian<N> + ?Sized, const N: usize>(
        &self,
        model: &L,
        problem: &LagrangianProblem<'_, N>,
    ) -> Result<Solution<N, 2>, Failure<N, 2>> {
        lagrangian_problem::simulate(self, model, problem)
    }

    /// Integrates a [`Lagrangian`] from `(q0, q̇0)` at `t0` to `t_end` (a shortcut of the front
    /// door [`simulate`](Self::simulate)), with no stop times,
    /// output times or events (use [`simulate`](Self::simulate) for those). It returns
    /// everything: every accepted step and the dense output between them (as
    /// DifferentialEquations.jl does when no output times are given).
    ///
    /// # Errors
    /// As [`solve`](Self::solve); an invalid span or a non-finite initial state is a
    /// [`Failure`] with an empty trajectory.
    fn solve_lagrangian<L: Lagrangian<N> + ?Sized, const N: usize>(
        &self,
        model: &L,
        t0: f64,
        q0: &SVector<f64, N>,
        qd0: &SVector<f64, N>,
        t_end: f64,
    ) -> Result<Solution<N, 2>, Failure<N, 2>> {
        let problem = Problem::new(t0, second_order_state(q0, qd0), t_end)
            .map_err(Failure::empty)?
            .dense_output(true);
        self.solve_second_order(&SecondOrder::new(model), &problem)
    }
}
