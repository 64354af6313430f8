//! The classical fixed-step Runge–Kutta method of order 4.

use super::backward::{self, Reversed};
use super::driver::{check_fixed_step, eval_finite, fixed_grid_next, Run};
use super::problem::Problem;
use super::solution::{Failure, Segment, Solution, StopReason};
use super::{OdeSystem, Solver};
use crate::Error;

/// The classical 4th-order Runge–Kutta method with a fixed step `h`.
///
/// Steps lie on the grid `t0 + k·h`; the step before a stop time or `t_end` is shortened to land
/// on it exactly (a grid point within 1e-9·h of it is merged, so there are no sliver steps), and
/// after a stop time the grid restarts from there. Dense output, output times and events use the
/// cubic Hermite interpolant through both ends of each step and their derivatives (error
/// `O(h⁴)`, the order of the method). Cost: 4 right-hand-side evaluations per step (the
/// derivative at a step's end, needed for the interpolant, is the next step's first stage),
/// plus one at `t0` and one more at each stop time.
///
/// A failed stage (a non-finite stage state or derivative, or an error from the right-hand side)
/// ends the run: with a fixed step there is no smaller step to retry with. The error is timed at
/// the last accepted step (the time the solution reached), a
/// [`NonFinite`](Error::NonFinite) one names the stage's own time in its quantity.
///
/// ```
/// use lagrangian::integrate::{OdeSystem, Problem, Rk4, Solver};
/// use nalgebra::{vector, SVector};
/// use lagrangian::Error;
///
/// struct Decay;
/// impl OdeSystem<1> for Decay {
///     fn rhs(&self, _t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
///         Ok(-x)
///     }
/// }
/// let sol = Rk4::new(0.01)?.solve(&Decay, &Problem::new(0.0, vector![1.0], 1.0)?)?;
/// assert_eq!(sol.stats.accepted, 100);
/// assert_eq!(*sol.t.last().unwrap_or(&0.0), 1.0); // landed exactly on t_end
/// assert!((sol.x[100][0] - (-1.0_f64).exp()).abs() < 1e-9);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    h: f64,
    max_steps: usize,
}

impl Rk4 {
    /// The method with step `h`, allowing at most 10 000 000 steps per run (see
    /// [`max_steps`](Self::max_steps)).
    ///
    /// # Errors
    /// [`Error::InvalidOption`] unless `h` is finite and > 0.
    pub fn new(h: f64) -> Result<Self, Error> {
        if h.is_finite() && h > 0.0 {
            Ok(Rk4 {
                h,
                max_steps: 10_000_000,
            })
        } else {
            Err(Error::invalid_option("h", h, "a finite step size > 0"))
        }
    }

    /// The largest number of steps a run may take. A run that would need more is refused
    /// before it starts (every step is stored, so an unbounded run would exhaust memory).
    pub fn max_steps(mut self, max_steps: usize) -> Self {
        self.max_steps = max_steps;
        self
    }

    /// The step size.
    pub fn step(&self) -> f64 {
        self.h
    }

    fn integrate<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        &self,
        sys: &S,
        problem: &Problem<'_, R, C>,
        run: &mut Run<'_, '_, R, C>,
    ) -> Result<StopReason, Error> {
        let stops = &problem.stop_times;
        let mut t = problem.t0;
        let mut x = problem.x0;
        for k in 0..=stops.len() {
            let (target, at_stop) = match stops.get(k) {
                Some(&s) => (s, true),
                None => (problem.t_end, false),
            };
            let t_first = if k == 0 { t } else { t.next_up() };
            let mut k1 = eval_finite(sys, run.stats(), t_first, &x)?;
            let start = t;
            let mut i = 0usize;
            while t < target {
                let (t_new, last) = fixed_grid_next(start, i, self.h, target);
                let h = t_new - t;
                // The stage at c = 1 sees the left limit when the step ends on a stop time.
                let t_c1 = if last && at_stop {
                    target.next_down()
                } else {
                    t_new
                };
                let tm = t + 0.5 * h;
                let st = run.stats();
                // A failed stage ends the run (a fixed step cannot shrink), timed at the last
                // accepted step: the stage's own time is beyond what the solution reached.
                let trial = |e: Error, ts: f64| e.in_trial_stage(t, ts);
                let k2 =
                    eval_finite(sys, st, tm, &(x + k1 * (0.5 * h))).map_err(|e| trial(e, tm))?;
                let k3 =
                    eval_finite(sys, st, tm, &(x + k2 * (0.5 * h))).map_err(|e| trial(e, tm))?;
                let k4 = eval_finite(sys, st, t_c1, &(x + k3 * h)).map_err(|e| trial(e, t_c1))?;
                let mut y1 = x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
                sys.project(t_new, &mut y1)?;
                let f1 = eval_finite(sys, st, t_c1, &y1).map_err(|e| trial(e, t_c1))?;
                st.accepted += 1;
                let seg = || Segment::hermite(t, h, &x, &y1, &k1, &f1);
                if let Some(ev) = run.accept(seg, t_new, &y1)? {
                    return Ok(StopReason::Event(ev));
                }
                t = t_new;
                x = y1;
                k1 = f1;
                i += 1;
            }
        }
        Ok(StopReason::Finished)
    }
}

impl Solver for Rk4 {
    fn solve<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        &self,
        system: &S,
        problem: &Problem<'_, R, C>,
    ) -> Result<Solution<R, C>, Failure<R, C>> {
        if problem.is_backward() {
            return backward::solve(problem, |p| self.solve_forward(&Reversed(system), p));
        }
        self.solve_forward(system, problem)
    }
}

impl Rk4 {
    /// [`Solver::solve`] for a forward problem.
    fn solve_forward<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        &self,
        system: &S,
        problem: &Problem<'_, R, C>,
    ) -> Result<Solution<R, C>, Failure<R, C>> {
        check_fixed_step("h", self.h, self.max_steps, problem).map_err(Failure::empty)?;
        let mut run = Run::new(problem)?;
        match self.integrate(system, problem, &mut run) {
            Ok(stop) => Ok(run.finish(stop)),
            Err(e) => Err(run.fail(e)),
        }
    }
}
