//! The result of a run: times and states, dense output, events, statistics, stop reason.

use crate::error::Short;
use crate::Error;
use nalgebra::{SMatrix, SVector};
use std::fmt;

/// The interpolant of one accepted step on `[t0, t0 + h]`:
/// `x(t0 + θh) = c0 + θ(c1 + (1−θ)(c2 + θ(c3 + (1−θ)c4)))`, the form of `CONTD5` in
/// `dopri5.f`. For DOPRI5 this is Shampine's 4th-order dense output; with `c4 = 0` it is the
/// cubic Hermite interpolant through both ends and their derivatives (used by RK4). With
/// `hi = Some([c5, c6, c7])`, `c4` is replaced by `c4 + θ(c5 + (1−θ)(c6 + θc7))`: the degree-7
/// form of `CONTD8` in `dop853.f` (DOP853's 7th-order dense output).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub(crate) struct Segment<const R: usize, const C: usize> {
    pub(crate) t0: f64,
    pub(crate) h: f64,
    pub(crate) c: [SMatrix<f64, R, C>; 5],
    /// The three highest coefficients of DOP853's degree-7 interpolant (`None` for the others).
    #[cfg_attr(feature = "io", serde(default))]
    pub(crate) hi: Option<[SMatrix<f64, R, C>; 3]>,
}

impl<const R: usize, const C: usize> Segment<R, C> {
    /// Cubic Hermite interpolant from the end values and derivatives.
    pub(crate) fn hermite(
        t0: f64,
        h: f64,
        x0: &SMatrix<f64, R, C>,
        x1: &SMatrix<f64, R, C>,
        f0: &SMatrix<f64, R, C>,
        f1: &SMatrix<f64, R, C>,
    ) -> Self {
        let dx = x1 - x0;
        let bspl = f0 * h - dx;
        Segment {
            t0,
            h,
            c: [*x0, dx, bspl, dx - f1 * h - bspl, SMatrix::zeros()],
            hi: None,
        }
    }

    #[inline]
    pub(crate) fn eval(&self, t: f64) -> SMatrix<f64, R, C> {
        if t == self.t0 {
            return self.c[0];
        }
        let theta = (t - self.t0) / self.h;
        let th1 = 1.0 - theta;
        let [c0, c1, c2, c3, c4] = &self.c;
        match &self.hi {
            None => c0 + (c1 + (c2 + (c3 + c4 * th1) * theta) * th1) * theta,
            Some([c5, c6, c7]) => {
                let inner = c4 + (c5 + (c6 + c7 * theta) * th1) * theta;
                c0 + (c1 + (c2 + (c3 + inner * th1) * theta) * th1) * theta
            }
        }
    }
}

/// Counters of a run, and the stiffness diagnosis of [`Dopri5`](super::Dopri5).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct Stats {
    /// Evaluations of the right-hand side (including those of the initial-step choice and, for
    /// [`Rodas4`](super::Rodas4), those of finite-difference Jacobians).
    pub rhs_evals: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps (all of them, also before the first accepted step, which `dopri5.f` does
    /// not count). Always 0 for fixed-step runs.
    pub rejected: usize,
    /// Of the rejected steps, those rejected because a trial stage failed (its state or
    /// right-hand side was not finite, or the right-hand side returned an error): `Dopri5`
    /// shrinks the step and retries (see [`docs/integrators.md`]). Always 0 for fixed-step runs,
    /// which end at the first failed stage.
    ///
    /// [`docs/integrators.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/integrators.md
    pub stage_failures: usize,
    /// Where `Dopri5` found the problem stiff: the time at which Hairer's stiffness test fired
    /// for the 15th time (the test estimates `h·|λ|` from the last two stages of a step, every
    /// 1000 accepted steps and then at every step while it exceeds 3.25, the edge of the
    /// method's stability region). From about there on the step is limited by stability, not
    /// accuracy, and an explicit method spends steps that a stiff solver would not. `dopri5.f`
    /// stops the run there (`IDID = −4`); this crate carries on and reports it. `None` if the
    /// test never fired 15 times in a row, and always `None` for `Rk4`.
    pub stiffness_detected_at: Option<f64>,
    /// Evaluations of the Jacobian `∂f/∂x` (with `∂f/∂t`) by [`Rodas4`](super::Rodas4): one per
    /// accepted step (`NJAC` of rodas.f). Always 0 for the explicit methods.
    pub jacobian_evals: usize,
    /// LU factorisations of the iteration matrix `I/(h·γ) − ∂f/∂x` by
    /// [`Rodas4`](super::Rodas4): one per attempted step (`NDEC` of rodas.f). 0 for the explicit
    /// methods.
    pub factorizations: usize,
    /// Forward–backward substitutions with those factors by [`Rodas4`](super::Rodas4): six per
    /// step (`NSOL` of rodas.f). 0 for the explicit methods.
    pub linear_solves: usize,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub enum StopReason {
    /// `t_end` was reached.
    Finished,
    /// The terminal event with this index fired.
    Event(usize),
    /// The run failed; see [`Failure::error`].
    Failed,
}

/// A located event.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct EventHit<const R: usize, const C: usize> {
    /// Index of the event in the problem (order of `with_event` calls, from 0).
    pub index: usize,
    /// Time of the sign change.
    pub t: f64,
    /// State there, from the dense output.
    pub x: SMatrix<f64, R, C>,
}

/// The result of a run.
///
/// `t`/`x` hold the output times and their dense-interpolated states if the problem has output
/// times, else every accepted step including `t0` (and, after a terminal event, the event
/// point as the last entry). With output times *and* `record_steps`, the accepted steps are in
/// `steps_t`/`steps_x` as well. The dense interpolant ([`dense`](Self::dense)) answers over the
/// integrated span if the problem asked for it ([`Problem::dense_output`](super::Problem::dense_output)).
#[derive(Debug, Clone)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct Solution<const R: usize, const C: usize> {
    /// Times: the output times, or the accepted steps (see the type's documentation).
    pub t: Vec<f64>,
    /// States at [`t`](Self::t).
    pub x: Vec<SMatrix<f64, R, C>>,
    /// Accepted step times, if output times and `record_steps` are both set; else empty.
    pub steps_t: Vec<f64>,
    /// States at [`steps_t`](Self::steps_t).
    pub steps_x: Vec<SMatrix<f64, R, C>>,
    /// Located events, in time order.
    pub events: Vec<EventHit<R, C>>,
    /// Counters.
    pub stats: Stats,
    /// Why the run ended.
    pub stop: StopReason,
    /// The restarts of the run, in time order: an event action changed the state and the
    /// integration started afresh from there ([`LagrangianEvent::on_event`]). Empty for a
    /// [`Problem`](super::Problem), which has no actions.
    ///
    /// [`LagrangianEvent::on_event`]: super::LagrangianEvent::on_event
    #[cfg_attr(feature = "io", serde(default))]
    pub restarts: Vec<Restart<R, C>>,
    /// Integrals along the run ([`LagrangianProblem::with_integrals`]), `K` values per entry of
    /// `t`, flattened; empty without them.
    ///
    /// [`LagrangianProblem::with_integrals`]: super::LagrangianProblem::with_integrals
    #[cfg_attr(feature = "io", serde(default))]
    pub(crate) integrals: Vec<f64>,
    /// The integrals at the end of the span (length `K`).
    #[cfg_attr(feature = "io", serde(default))]
    pub(crate) final_integrals: Vec<f64>,
    pub(crate) segments: Vec<Segment<R, C>>,
    /// Whether `segments` holds every step (the problem's `dense_output`).
    pub(crate) dense_output: bool,
    /// `(t0, t_reached, x_reached)`, or `None` if nothing was integrated; in the run's own time
    /// (`s = −t` for a backward run, see `reversed`).
    pub(crate) span: Option<(f64, f64, SMatrix<f64, R, C>)>,
    /// Whether the run went backward: `segments` and `span` are then in `s = −t`.
    #[cfg_attr(feature = "io", serde(default))]
    pub(crate) reversed: bool,
    /// The sign of the terminal event's `g` before the crossing that ended the run (0 if none
    /// or unknown), for the Lagrangian route's restart.
    #[cfg_attr(feature = "io", serde(skip))]
    pub(crate) terminal_side: f64,
}

/// A restart: at `t` the action of event `index` changed the state from `before` to `after`,
/// and the integration went on from `(t, after)` with a fresh first step. [`Solution::t`] /
/// [`Solution::x`] hold both states at `t` (first `before`, then `after`), as
/// DifferentialEquations.jl saves a callback's time twice.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct Restart<const R: usize, const C: usize> {
    /// Index of the event whose action fired (order of `with_event` calls, from 0).
    pub index: usize,
    /// Time of the restart (the located crossing).
    pub t: f64,
    /// State at the crossing, before the action.
    pub before: SMatrix<f64, R, C>,
    /// State after the action, from which the run went on.
    pub after: SMatrix<f64, R, C>,
}

impl<const R: usize, const C: usize> Solution<R, C> {
    pub(crate) fn empty() -> Self {
        Solution {
            t: Vec::new(),
            x: Vec::new(),
            steps_t: Vec::new(),
            steps_x: Vec::new(),
            events: Vec::new(),
            stats: Stats::default(),
            stop: StopReason::Failed,
            restarts: Vec::new(),
            integrals: Vec::new(),
            final_integrals: Vec::new(),
            segments: Vec::new(),
            dense_output: false,
            span: None,
            reversed: false,
            terminal_side: 0.0,
        }
    }

    /// The solution of a run in `s = −t` as one in `t`: the times negated (their order, the
    /// run's, is kept), the dense output left in `s` and read through `reversed`.
    pub(crate) fn time_reversed(mut self) -> Self {
        let neg = |v: &mut Vec<f64>| v.iter_mut().for_each(|t| *t = -*t);
        neg(&mut self.t);
        neg(&mut self.steps_t);
        self.events.iter_mut().for_each(|e| e.t = -e.t);
        self.restarts.iter_mut().for_each(|r| r.t = -r.t);
        self.stats.stiffness_detected_at = self.stats.stiffness_detected_at.map(|t| -t);
        self.reversed = !self.reversed;
        self
    }

    /// The run's own time of a time `t` (`−t` for a backward run).
    #[inline]
    pub(crate) fn run_time(&self, t: f64) -> f64 {
        if self.reversed {
            -t
        } else {
            t
        }
    }

    /// The integrated span `(t0, t_reached)`: `t_reached` is `t_end`, the time of a terminal
    /// event, or the last accepted step of a failed run (`t_reached < t0` for a backward run).
    /// `None` if nothing was integrated.
    pub fn span(&self) -> Option<(f64, f64)> {
        self.span
            .map(|(a, b, _)| (self.run_time(a), self.run_time(b)))
    }

    /// Whether the run went backward in time (`t_end < t0`).
    pub fn is_backward(&self) -> bool {
        self.reversed
    }

    /// The state at the end of the integrated span.
    pub fn final_state(&self) -> Option<SMatrix<f64, R, C>> {
        self.span.map(|(_, _, x)| x)
    }

    /// Number of entries in [`t`](Self::t) / [`x`](Self::x).
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether [`t`](Self::t) is empty.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The state at any `t` in the integrated span, from the dense output of the step that
    /// contains it (Shampine's 4th-order interpolant for DOPRI5, cubic Hermite for RK4). At
    /// step ends it returns the computed state itself.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] if `t` is NaN or outside [`span`](Self::span), or if the problem did
    /// not ask for dense output ([`Problem::dense_output`](super::Problem::dense_output); then
    /// only the span's ends answer).
    pub fn dense(&self, t: f64) -> Result<SMatrix<f64, R, C>, Error> {
        let Some((a, b, xb)) = self.span else {
            return Err(Error::OutOfRange {
                quantity: "dense output time".into(),
                value: t,
                valid: "nothing: the run integrated no step".into(),
            });
        };
        let (lo, hi) = {
            let (ta, tb) = (self.run_time(a), self.run_time(b));
            (ta.min(tb), ta.max(tb))
        };
        let s = self.run_time(t);
        if !(s >= a && s <= b) {
            return Err(Error::OutOfRange {
                quantity: "dense output time".into(),
                value: t,
                valid: format!("the integrated span [{}, {}]", Short(lo), Short(hi)),
            });
        }
        if s == b {
            return Ok(xb);
        }
        if !self.dense_output {
            return Err(Error::OutOfRange {
                quantity: "dense output time".into(),
                value: t,
                valid: format!(
                    "the end of the run, t = {} (the problem did not ask for dense output: \
                     build it with Problem::dense_output(true))",
                    Short(self.run_time(b))
                ),
            });
        }
        let t = s;
        // The last segment starting at or before t (segments are contiguous and sorted).
        let i = self.segments.partition_point(|s| s.t0 <= t);
        match i.checked_sub(1).and_then(|i| self.segments.get(i)) {
            Some(seg) => Ok(seg.eval(t)),
            None => Ok(xb),
        }
    }
}

impl<const N: usize> Solution<N, 2> {
    /// Coordinates `q` at entry `i` of [`x`](Self::x) (column 0 of the [`SecondOrder`] state).
    ///
    /// # Panics
    /// If `i ≥ len()`, like slice indexing; use `x.get(i)` to check.
    ///
    /// [`SecondOrder`]: super::SecondOrder
    pub fn q(&self, i: usize) -> SVector<f64, N> {
        self.x[i].fixed_columns::<1>(0).into_owned()
    }

    /// Velocities `q̇` at entry `i` of [`x`](Self::x) (column 1 of the [`SecondOrder`] state).
    ///
    /// # Panics
    /// If `i ≥ len()`, like slice indexing; use `x.get(i)` to check.
    ///
    /// [`SecondOrder`]: super::SecondOrder
    pub fn qd(&self, i: usize) -> SVector<f64, N> {
        self.x[i].fixed_columns::<1>(1).into_owned()
    }

    /// Coordinate `q[i]` at every entry of [`t`](Self::t), e.g. to plot it.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] if `i ≥ N`.
    pub fn q_series(&self, i: usize) -> Result<Vec<f64>, Error> {
        self.column_series(i, 0, "coordinate index of q_series")
    }

    /// Velocity `q̇[i]` at every entry of [`t`](Self::t).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] if `i ≥ N`.
    pub fn qd_series(&self, i: usize) -> Result<Vec<f64>, Error> {
        self.column_series(i, 1, "coordinate index of qd_series")
    }

    fn column_series(&self, i: usize, col: usize, what: &str) -> Result<Vec<f64>, Error> {
        if i >= N {
            return Err(Error::OutOfRange {
                quantity: what.into(),
                value: i as f64,
                valid: format!("0 ≤ i < {N} (the model's coordinates)"),
            });
        }
        Ok(self.x.iter().map(|x| x[(i, col)]).collect())
    }

    /// Coordinates `q(t)` at any `t` of the run, from the dense output (see
    /// [`dense`](Self::dense)). At a restart's time it gives the state after the action.
    ///
    /// # Errors
    /// As [`dense`](Self::dense).
    pub fn dense_q(&self, t: f64) -> Result<SVector<f64, N>, Error> {
        Ok(self.dense(t)?.column(0).into_owned())
    }

    /// Velocities `q̇(t)` at any `t` of the run, from the dense output.
    ///
    /// # Errors
    /// As [`dense`](Self::dense).
    pub fn dense_qd(&self, t: f64) -> Result<SVector<f64, N>, Error> {
        Ok(self.dense(t)?.column(1).into_owned())
    }
}

impl<const R: usize, const C: usize> Solution<R, C> {
    /// The integrals along the run ([`LagrangianProblem::with_integrals`]) at entry `i` of
    /// [`t`](Self::t); `None` if `i ≥ len()` or the run had none.
    ///
    /// [`LagrangianProblem::with_integrals`]: super::LagrangianProblem::with_integrals
    pub fn integrals(&self, i: usize) -> Option<&[f64]> {
        let k = self.final_integrals.len();
        if k == 0 {
            return None;
        }
        self.integrals.get(i * k..(i + 1) * k)
    }

    /// Integral `j` at every entry of [`t`](Self::t).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] if the run has fewer than `j + 1` integrals.
    pub fn integral_series(&self, j: usize) -> Result<Vec<f64>, Error> {
        let k = self.final_integrals.len();
        if j >= k {
            return Err(Error::OutOfRange {
                quantity: "integral index".into(),
                value: j as f64,
                valid: format!("0 ≤ j < {k} (the integrals of the problem)"),
            });
        }
        Ok(self.integrals.iter().skip(j).step_by(k).copied().collect())
    }

    /// The integrals at the end of the run (empty without them).
    pub fn final_integrals(&self) -> &[f64] {
        &self.final_integrals
    }
}

/// A failed run: why and when it stopped, and everything computed up to there.
///
/// `partial` holds the accepted steps (or the output times reached), the events located and
/// the dense output up to the last accepted step, with
/// [`stop`](Solution::stop) = [`StopReason::Failed`].
///
/// `?` converts it into a [`lagrangian::Error`](crate::Error) (dropping the trajectory).
pub struct Failure<const R: usize, const C: usize> {
    /// Why the run stopped; [`Error::time`] gives the time for the integrator's own errors.
    pub error: Error,
    /// The trajectory up to the failure (boxed, so that `Result<Solution, Failure>` stays small
    /// and callers need no `clippy::result_large_err` allowance).
    pub partial: Box<Solution<R, C>>,
}

impl<const R: usize, const C: usize> Failure<R, C> {
    pub(crate) fn empty(error: Error) -> Self {
        Failure {
            error,
            partial: Box::new(Solution::empty()),
        }
    }

    /// The last time the integration reached with an accepted state (`None` if the run never
    /// started).
    pub fn t_reached(&self) -> Option<f64> {
        self.partial.span().map(|(_, b)| b)
    }
}

impl<const R: usize, const C: usize> fmt::Display for Failure<R, C> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.t_reached() {
            Some(t) => write!(
                f,
                "{} (integration stopped; the partial trajectory reaches t = {})",
                self.error,
                Short(t)
            ),
            None => write!(f, "{}", self.error),
        }
    }
}

impl<const R: usize, const C: usize> fmt::Debug for Failure<R, C> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Failure")
            .field("error", &self.error)
            .field("t_reached", &self.t_reached())
            .field("points", &self.partial.t.len())
            .field("stats", &self.partial.stats)
            .finish()
    }
}

impl<const R: usize, const C: usize> std::error::Error for Failure<R, C> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.error)
    }
}

impl<const R: usize, const C: usize> From<Failure<R, C>> for Error {
    fn from(f: Failure<R, C>) -> Self {
        f.error
    }
}
