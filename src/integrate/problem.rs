//! The problem to integrate: span, initial state, stop times, output times, events.

use crate::error::Short;
use crate::Error;
use nalgebra::SMatrix;
use std::fmt;

/// An event function `g(t, x)`; `Send + Sync` so that a [`Problem`] can be shared by threads
/// (e.g. one problem solved with several methods at once).
pub(crate) type EventFn<'a, const R: usize, const C: usize> =
    dyn Fn(f64, &SMatrix<f64, R, C>) -> f64 + Send + Sync + 'a;

/// The most interior sign checks per step an event may ask for ([`Event::interior_checks`]).
pub const MAX_INTERIOR_CHECKS: usize = 64;

/// Which sign changes of an event function count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub enum Direction {
    /// From negative to zero or positive.
    Rising,
    /// From positive to zero or negative.
    Falling,
    /// Either (the default).
    #[default]
    Both,
}

/// An event: a function `g(t, x)` whose sign changes the integrator locates.
///
/// After each accepted step the integrator evaluates `g` at the step's end; if its sign changed
/// in the chosen [`Direction`], the crossing time is found by root finding on the step's dense
/// output (Brent's method, bracketed to within `1e-13 + 4·ε·|t|`: below 1e-12 for
/// `|t| < 1000`). A
/// *terminal* event ends the run there ([`StopReason::Event`](super::StopReason::Event)); a
/// recorded one only appears in [`Solution::events`](super::Solution::events).
///
/// By default only sign changes between step ends are seen: a function that crosses zero
/// twice within one step goes unnoticed. Two ways to make it hold: bound the step with
/// [`Options::max_step`](super::Options::max_step) below the shortest interval between
/// crossings you need, or ask for [`interior_checks`](Self::interior_checks): `g` is then also
/// evaluated at that many evenly spaced interior points of every step on the dense output, and
/// every sign change between consecutive points is located (two crossings closer together than
/// `h/(n+1)` can still cancel).
///
/// A crossing is reported once, at the step where `g` reaches zero or leaves its sign. A zero of
/// `g` at `t0` itself is reported at `t0` if `g` leaves zero in the event's direction (the rule
/// `g_old ≤ 0 ≤ g_new` of SciPy's `solve_ivp`, which counts it); a `g` that stays exactly zero
/// is never reported.
///
/// The closure must be `Send + Sync` (no `Cell`/`Rc` captures), so that a [`Problem`] can be
/// shared across threads.
///
/// ```
/// use lagrangian::integrate::{Direction, Event};
/// use nalgebra::SVector;
/// let ground = Event::new(|_t, x: &SVector<f64, 2>| x[0])
///     .direction(Direction::Falling)
///     .terminal(true);
/// # let _ = ground;
/// ```
pub struct Event<'a, const R: usize, const C: usize> {
    pub(crate) g: Box<EventFn<'a, R, C>>,
    pub(crate) direction: Direction,
    pub(crate) terminal: bool,
    /// The crossing (counted from 1) at which a terminal event ends the run.
    pub(crate) after: usize,
    pub(crate) interior: usize,
    /// How the run takes `g` at its start (set by the Lagrangian route for the event whose
    /// action restarted the run; [`Rearm::AsComputed`] otherwise).
    pub(crate) rearm: Rearm,
}

/// How an event takes its sign at the start of a run that restarts at one of its crossings.
///
/// The located crossing is within the location tolerance of the true one, so `g` of the
/// restarted state has either sign at rounding level, and says nothing about the side the
/// motion is on: the Lagrangian route tells the run what the action did instead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Rearm {
    /// `g(t0)` as computed (in a restarted run, crossings within the quiet window of `t0` are
    /// the one that caused the restart).
    AsComputed,
    /// The state is on the surface, come from the side of sign `side` and sent back towards
    /// it, or left at rest on it, by the action (an impact, a plastic stop). Leaving the
    /// surface to that side is no crossing; arriving on the other side after the quiet window
    /// is one, in the direction of the crossing that restarted the run (located on the dense
    /// output if `g` was back on `side` in between, else at the surface: a Zeno point).
    OnSurface(f64),
    /// The motion went on through the surface from the side of sign `side` (the action left
    /// the state unchanged, or kept it moving through): `g` is on the other side.
    Passed(f64),
}

impl<'a, const R: usize, const C: usize> Event<'a, R, C> {
    /// An event on the zeros of `g`, in both directions and not terminal.
    pub fn new<F: Fn(f64, &SMatrix<f64, R, C>) -> f64 + Send + Sync + 'a>(g: F) -> Self {
        Event {
            g: Box::new(g),
            direction: Direction::Both,
            terminal: false,
            after: 1,
            interior: 0,
            rearm: Rearm::AsComputed,
        }
    }

    /// Also checks the sign of `g` at `n` evenly spaced interior points of every accepted step
    /// (on the dense output; default 0, at most [`MAX_INTERIOR_CHECKS`], larger values are
    /// capped), so that crossings at least `h/(n+1)` apart inside one step are all found. Costs
    /// `n` evaluations of `g` and of the interpolant per step, no right-hand sides.
    pub fn interior_checks(mut self, n: usize) -> Self {
        self.interior = n.min(MAX_INTERIOR_CHECKS);
        self
    }

    /// Which sign changes count (default [`Direction::Both`]).
    pub fn direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }

    /// Whether the run ends at the event (default `false`: only recorded). `terminal(true)`
    /// ends it at the first crossing, as [`terminal_after(1)`](Self::terminal_after).
    pub fn terminal(mut self, terminal: bool) -> Self {
        self.terminal = terminal;
        self.after = 1;
        self
    }

    /// Ends the run at the `n`-th crossing (in the event's [`Direction`], counted from 1 along
    /// the run), as SciPy's `terminal=n`; the crossings before it are recorded only. A count of
    /// 0 is refused when the run starts ([`Error::InvalidOption`] named `terminal_after`).
    ///
    /// ```
    /// use lagrangian::integrate::{Dopri5, Event, Options, Problem, Solver, StopReason};
    /// use lagrangian::Error;
    /// use nalgebra::{vector, SVector};
    /// # struct Osc;
    /// # impl lagrangian::integrate::OdeSystem<2> for Osc {
    /// #     fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
    /// #         Ok(vector![x[1], -x[0]])
    /// #     }
    /// # }
    /// // x = cos t: the third zero is at t = 5π/2.
    /// let p = Problem::new(0.0, vector![1.0, 0.0], 100.0)?
    ///     .with_event(Event::new(|_t, x: &SVector<f64, 2>| x[0]).terminal_after(3));
    /// let sol = Dopri5::new(Options::default().rtol(1e-10).atol(1e-12))?.solve(&Osc, &p)?;
    /// assert_eq!((sol.stop, sol.events.len()), (StopReason::Event(0), 3));
    /// assert!((sol.events[2].t - 2.5 * std::f64::consts::PI).abs() < 1e-8);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    pub fn terminal_after(mut self, n: usize) -> Self {
        self.terminal = true;
        self.after = n;
        self
    }
}

impl<const R: usize, const C: usize> fmt::Debug for Event<'_, R, C> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Event")
            .field("direction", &self.direction)
            .field("terminal", &self.terminal)
            .field("terminal_after", &self.after)
            .field("interior_checks", &self.interior)
            .finish_non_exhaustive()
    }
}

/// The shortest span `Problem::new` accepts, in units of `ε·max(|t0|, |t_end|)`.
const MIN_SPAN_ULPS: f64 = 1000.0;

/// What to integrate: the span from `t0` to `t_end`, the initial state, and optionally stop
/// times, output times and events.
///
/// `t_end < t0` integrates backward in time (every [`Solver`](super::Solver) does it, by
/// integrating `s = −t` forward): stop times and output times are then kept in the order the
/// run meets them (decreasing), and an event's [`Direction`] is the sign change along the run
/// (a [`Rising`](Direction::Rising) event fires where `g` goes from negative to positive as `t`
/// decreases).
///
/// ```
/// use lagrangian::integrate::{Event, Problem};
/// use nalgebra::{vector, SVector};
/// let grid: Vec<f64> = (0..=100).map(|i| i as f64 * 0.4).collect();
/// let p = Problem::new(0.0, vector![0.0, 1.0], 40.0)?
///     .with_stop_times(&[30.0, 20.0, 55.0])? // sorted; 55 lies outside and is ignored
///     .with_output_times(&grid)?
///     .record_steps(true)
///     .with_event(Event::new(|_t, x: &SVector<f64, 2>| x[0] - 1.0));
/// assert_eq!(p.stop_times(), &[20.0, 30.0]);
/// assert!(Problem::new(0.0, vector![0.0, 1.0], f64::NAN).is_err());
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug)]
pub struct Problem<'a, const R: usize, const C: usize> {
    pub(crate) t0: f64,
    pub(crate) x0: SMatrix<f64, R, C>,
    pub(crate) t_end: f64,
    pub(crate) stop_times: Vec<f64>,
    pub(crate) output_times: Option<Vec<f64>>,
    pub(crate) record_steps: bool,
    pub(crate) dense_output: bool,
    pub(crate) events: Vec<Event<'a, R, C>>,
    /// A run that restarts at an event: crossings within the event-location tolerance of `t0`
    /// are the one that caused the restart (the located root is within that tolerance of the
    /// true one, so `g` of the restarted state may have either sign) and are not reported.
    pub(crate) quiet_start: bool,
}

impl<'a, const R: usize, const C: usize> Problem<'a, R, C> {
    /// Integrate from `(t0, x0)` to `t_end`; backward in time if `t_end < t0`.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] if `t0` or `t_end` is not finite or `t_end = t0`, or the span is
    /// shorter than `1000·ε·max(|t0|, |t_end|)` (e.g. `[1e15, 1e15 + 0.5]`: doubles there are
    /// 0.125 apart, too coarse for any step of an adaptive method); [`Error::NonFinite`] if `x0`
    /// has a NaN or infinite entry.
    pub fn new(t0: f64, x0: SMatrix<f64, R, C>, t_end: f64) -> Result<Self, Error> {
        if !t0.is_finite() {
            return Err(Error::invalid_option("t0", t0, "a finite start time"));
        }
        if !t_end.is_finite() || t_end == t0 {
            return Err(Error::invalid_option(
                "t_end",
                t_end,
                format!(
                    "a finite end time ≠ t0 = {} (> t0 forward, < t0 backward)",
                    Short(t0)
                ),
            ));
        }
        // A span of a few ulp of t cannot hold steps: an adaptive step must exceed 10·ε·|t| to
        // advance t (dopri5.f's underflow test), so ask for room for 100 of them.
        let t_max = t0.abs().max(t_end.abs());
        let min_span = MIN_SPAN_ULPS * f64::EPSILON * t_max;
        if (t_end - t0).abs() < min_span {
            return Err(Error::invalid_option(
                "t_end",
                t_end,
                format!(
                    "an end time at least {} s from t0: at |t| = {} neighbouring doubles are {} s apart, \
                     too coarse for steps within the span (shift the time origin, e.g. to t0 = 0)",
                    Short(min_span),
                    Short(t_max),
                    Short(t_max.next_up() - t_max)
                ),
            ));
        }
        if !x0.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFinite {
                t: t0,
                quantity: "initial state x0".into(),
            });
        }
        Ok(Problem {
            t0,
            x0,
            t_end,
            stop_times: Vec::new(),
            output_times: None,
            record_steps: false,
            dense_output: false,
            events: Vec::new(),
            quiet_start: false,
        })
    }

    /// The run of the Lagrangian route that restarts at `(t0, x0)` after an event action: as
    /// [`new`](Self::new) without its shortest-span rule (the user's span passed it; what is
    /// left of it after a restart may be shorter). `t_end ≠ t0` and finite values are the
    /// caller's to ensure.
    pub(crate) fn restarted(t0: f64, x0: SMatrix<f64, R, C>, t_end: f64) -> Self {
        Problem {
            t0,
            x0,
            t_end,
            stop_times: Vec::new(),
            output_times: None,
            record_steps: false,
            dense_output: false,
            events: Vec::new(),
            quiet_start: true,
        }
    }

    /// Times at which the right-hand side is discontinuous (a motor switched off, a brake
    /// applied). The integrator lands exactly on each, never evaluates the right-hand side at
    /// a stop time itself (the step that ends there sees the left limit, the next step starts
    /// from the right limit: evaluations are at the adjacent floating-point numbers), and
    /// restarts with a fresh first stage and a fresh initial step.
    ///
    /// Times outside the open interval between `t0` and `t_end` are ignored; the rest are
    /// sorted in the order the run meets them (decreasing for a backward run) and duplicates
    /// merged. Replaces earlier stop times.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] if a time is NaN or infinite.
    pub fn with_stop_times(mut self, times: &[f64]) -> Result<Self, Error> {
        if let Some(&bad) = times.iter().find(|t| !t.is_finite()) {
            return Err(Error::invalid_option(
                "stop_times",
                bad,
                "finite times (those outside (t0, t_end) are ignored)",
            ));
        }
        let (lo, hi) = self.bounds();
        let mut s: Vec<f64> = times
            .iter()
            .copied()
            .filter(|&t| t > lo && t < hi)
            .collect();
        s.sort_by(f64::total_cmp);
        s.dedup();
        if self.is_backward() {
            s.reverse();
        }
        self.stop_times = s;
        Ok(self)
    }

    /// Times at which the solution is wanted. If given, [`Solution::t`](super::Solution::t) and
    /// [`Solution::x`](super::Solution::x) hold exactly these times (sorted), with the states
    /// interpolated by the dense output, instead of the accepted steps; see also
    /// [`record_steps`](Self::record_steps). Sorted in the order the run meets them
    /// (decreasing for a backward run). Replaces earlier output times.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] if a time is not finite or lies outside the span.
    pub fn with_output_times(mut self, times: &[f64]) -> Result<Self, Error> {
        let (lo, hi) = self.bounds();
        if let Some(&bad) = times
            .iter()
            .find(|&&t| !(t.is_finite() && t >= lo && t <= hi))
        {
            return Err(Error::invalid_option(
                "output_times",
                bad,
                format!(
                    "finite times within the span [{}, {}] (t0 = {}, t_end = {})",
                    Short(lo),
                    Short(hi),
                    Short(self.t0),
                    Short(self.t_end)
                ),
            ));
        }
        let mut s = times.to_vec();
        s.sort_by(f64::total_cmp);
        if self.is_backward() {
            s.reverse();
        }
        self.output_times = Some(s);
        Ok(self)
    }

    /// With output times set, also keep the accepted steps, in
    /// [`Solution::steps_t`](super::Solution::steps_t) / [`steps_x`](super::Solution::steps_x).
    /// Without output times the accepted steps are in `t`/`x` anyway.
    pub fn record_steps(mut self, on: bool) -> Self {
        self.record_steps = on;
        self
    }

    /// Keep every step's interpolant, so that [`Solution::dense`](super::Solution::dense)
    /// answers at any time of the run. Off by default, as SciPy's `solve_ivp(dense_output=False)`:
    /// output times and events use each step's interpolant while the step is taken and need no
    /// store, and a run without them builds none at all; the store costs about five states per
    /// step.
    pub fn dense_output(mut self, on: bool) -> Self {
        self.dense_output = on;
        self
    }

    /// Adds an event (its index in [`EventHit::index`](super::EventHit::index) and
    /// [`StopReason::Event`](super::StopReason::Event) is the order of addition, from 0).
    pub fn with_event(mut self, event: Event<'a, R, C>) -> Self {
        self.events.push(event);
        self
    }

    /// Start time.
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// End time.
    pub fn t_end(&self) -> f64 {
        self.t_end
    }

    /// Whether the run goes backward in time (`t_end < t0`).
    pub fn is_backward(&self) -> bool {
        self.t_end < self.t0
    }

    /// `(min, max)` of `t0` and `t_end`.
    fn bounds(&self) -> (f64, f64) {
        (self.t0.min(self.t_end), self.t0.max(self.t_end))
    }

    /// The same problem in the time `s = −t`, which runs forward: the span, stop times and
    /// output times negated (their order is kept: it is the run's order), the event functions
    /// read at `t = −s`. The solvers integrate a backward problem as this one, with the
    /// right-hand side `−f(−s, x)`.
    pub(crate) fn time_reversed(&self) -> Problem<'_, R, C> {
        let neg = |v: &[f64]| v.iter().map(|t| -t).collect::<Vec<f64>>();
        Problem {
            t0: -self.t0,
            x0: self.x0,
            t_end: -self.t_end,
            stop_times: neg(&self.stop_times),
            output_times: self.output_times.as_deref().map(neg),
            record_steps: self.record_steps,
            dense_output: self.dense_output,
            events: self
                .events
                .iter()
                .map(|ev| Event {
                    g: Box::new(move |s: f64, x: &SMatrix<f64, R, C>| (ev.g)(-s, x)),
                    direction: ev.direction,
                    terminal: ev.terminal,
                    after: ev.after,
                    interior: ev.interior,
                    rearm: ev.rearm,
                })
                .collect(),
            quiet_start: self.quiet_start,
        }
    }

    /// Initial state.
    pub fn x0(&self) -> &SMatrix<f64, R, C> {
        &self.x0
    }

    /// The stop times in effect (inside the span, in the run's order).
    pub fn stop_times(&self) -> &[f64] {
        &self.stop_times
    }

    /// The output times, if any (in the run's order).
    pub fn output_times(&self) -> Option<&[f64]> {
        self.output_times.as_deref()
    }
}
