//! The Lagrangian route: a [`Lagrangian`] simulated from `(q₀, q̇₀)` with output times, stop
//! times, events written over `(t, q, q̇)`, event actions that change the state and restart the
//! integration, and integrals along the run, without writing the first-order form.
//!
//! It runs on [`Solver::solve_second_order`] (so a [`Rodas4`](super::Rodas4) keeps the model's
//! exact Jacobian): a run with actions is a sequence of ordinary runs, each ended by the event
//! whose action fires and started afresh from the changed state.

use super::driver::quiet_window;
use super::problem::{Direction, Event, Problem, Rearm};
use super::solution::{Failure, Restart, Solution, Stats, StopReason};
use super::{second_order_state, OdeSystem, SecondOrder, Solver};
use crate::error::Short;
use crate::{Error, Lagrangian};
use nalgebra::{SMatrix, SVector};
use std::fmt;

/// An event action: changes `(q, q̇)` at a crossing.
type ActionFn<'a, const N: usize> =
    dyn Fn(Crossing, &mut SVector<f64, N>, &mut SVector<f64, N>) -> Resume + Send + Sync + 'a;

/// The crossing an event action is called at ([`LagrangianEvent::on_event`]): when, which
/// event, and which of its crossings.
///
/// ```
/// use lagrangian::integrate::{LagrangianEvent, Resume};
/// // Kick q̇ at the third zero of q only; the other crossings change nothing (no restart).
/// let kick = LagrangianEvent::new(|_t, q, _qd| q[0]).on_event(|c, _q, qd| {
///     if c.number == 3 {
///         qd[0] += 1.0;
///     }
///     Resume::Continue
/// });
/// # let _: LagrangianEvent<'_, 1> = kick;
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Crossing {
    /// Time of the crossing (the located root).
    pub t: f64,
    /// Index of the event (order of `with_event` calls, from 0).
    pub event: usize,
    /// Which crossing of this event it is, counted from 1 along the run and across restarts
    /// (in the event's [`Direction`]: the count [`LagrangianEvent::terminal_after`] uses).
    pub number: usize,
}

/// An integrand `(t, q, q̇) ↦ out` (`out` has the integrals' length).
type IntegrandFn<'a, const N: usize> =
    dyn Fn(f64, &SVector<f64, N>, &SVector<f64, N>, &mut [f64]) + Send + Sync + 'a;

/// The restarts a run may make by default ([`LagrangianProblem::max_restarts`]).
pub const DEFAULT_MAX_RESTARTS: usize = 100_000;

/// What the run does after an event action ([`LagrangianEvent::on_event`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resume {
    /// Go on from the changed state, with a fresh first step.
    Continue,
    /// End the run here, with the changed state as its last one
    /// ([`StopReason::Event`] of this event).
    Stop,
}

/// An event of a [`LagrangianProblem`]: a function `g(t, q, q̇)` whose sign changes are located
/// (as [`Event`], on the dense output), optionally terminal (at the first or the `n`-th
/// crossing) and optionally with an action that changes the state and restarts the run.
///
/// ```
/// use lagrangian::integrate::{Direction, LagrangianEvent, Resume};
/// // A ball on the floor q[0] = 0 with restitution 0.8.
/// let bounce = LagrangianEvent::new(|_t, q, _qd| q[0])
///     .direction(Direction::Falling)
///     .on_event(|_t, _q, qd| {
///         qd[0] = -0.8 * qd[0];
///         Resume::Continue
///     });
/// # let _: LagrangianEvent<'_, 1> = bounce;
/// ```
pub struct LagrangianEvent<'a, const N: usize> {
    /// `g` read on the `[q | q̇]` state, with the direction, count and interior checks.
    event: Event<'a, N, 2>,
    action: Option<Box<ActionFn<'a, N>>>,
}

impl<'a, const N: usize> LagrangianEvent<'a, N> {
    /// An event on the zeros of `g(t, q, q̇)`, in both directions, recorded only.
    pub fn new<F>(g: F) -> Self
    where
        F: Fn(f64, &SVector<f64, N>, &SVector<f64, N>) -> f64 + Send + Sync + 'a,
    {
        let event = Event::new(move |t, x: &SMatrix<f64, N, 2>| {
            let (q, qd) = columns(x);
            g(t, &q, &qd)
        });
        LagrangianEvent {
            event,
            action: None,
        }
    }

    /// Which sign changes count, along the run (default [`Direction::Both`]); see
    /// [`Event::direction`].
    pub fn direction(mut self, direction: Direction) -> Self {
        self.event = self.event.direction(direction);
        self
    }

    /// Whether the run ends at the first crossing (default `false`).
    pub fn terminal(mut self, terminal: bool) -> Self {
        self.event = self.event.terminal(terminal);
        self
    }

    /// Ends the run at the `n`-th crossing (counted from 1 along the run, across restarts), as
    /// SciPy's `terminal=n`. The crossing that ends the run does not apply the
    /// [action](Self::on_event): the run stops with the state it reached. A count of 0 is
    /// refused when the run starts ([`Error::InvalidOption`] named `terminal_after`).
    pub fn terminal_after(mut self, n: usize) -> Self {
        self.event = self.event.terminal_after(n);
        self
    }

    /// Interior sign checks per step, as [`Event::interior_checks`].
    pub fn interior_checks(mut self, n: usize) -> Self {
        self.event = self.event.interior_checks(n);
        self
    }

    /// An action at each crossing, as DifferentialEquations.jl's `affect!`:
    /// `action(crossing, &mut q, &mut q̇)` is told the [`Crossing`] (its time, the event's
    /// index and the crossing's number), may change `q` and `q̇` (an impact reverses a
    /// velocity, a rope going taut removes the radial one), or switch a mode the model keeps in
    /// an atomic (a rope going slack), and says whether the run goes on ([`Resume`]).
    ///
    /// If the action changed `q` or `q̇`, the run restarts at the crossing from the changed
    /// state with a fresh first step (the old step's derivatives belong to the old state), and
    /// the restart is recorded in [`Solution::restarts`] with the states before and after;
    /// [`Solution::t`] holds the crossing time twice, with both states. An action that leaves
    /// `q` and `q̇` as they were makes no restart: nothing is recorded but the crossing in
    /// [`Solution::events`], no row is duplicated, and the motion goes on through the surface
    /// (the integration still starts a fresh step there, so that a mode switched in an atomic
    /// takes effect at the crossing).
    ///
    /// Crossings of any other event within the location tolerance of a restart
    /// (2·(1e-13 + 4·ε·|t|)) are taken for the one that caused it and are not reported. For the
    /// event itself the run is told what the action did: a state sent back to the side it came
    /// from (an impact) or left on the surface, and found on the other side again after that
    /// window, is a new crossing (located on the dense output if it was back in between); if
    /// it goes through at once, within the window (bounces that accumulate, a ball put at rest
    /// on the floor), the run fails with [`Error::InvalidOption`] named `on_event` (a Zeno
    /// point), its trajectory kept: end it there with [`Resume::Stop`] (e.g. when the rebound
    /// speed is small) or switch the model to a contact mode. A state kept moving through the
    /// surface (a kick along another coordinate) passes it.
    pub fn on_event<F>(mut self, action: F) -> Self
    where
        F: Fn(Crossing, &mut SVector<f64, N>, &mut SVector<f64, N>) -> Resume + Send + Sync + 'a,
    {
        self.action = Some(Box::new(action));
        self
    }
}

impl<const N: usize> fmt::Debug for LagrangianEvent<'_, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LagrangianEvent")
            .field("event", &self.event)
            .field("action", &self.action.is_some())
            .finish()
    }
}

/// What to simulate of a [`Lagrangian`]: the span from `t0` to `t_end` (backward if
/// `t_end < t0`), the initial `(q₀, q̇₀)`, and optionally output times, stop times,
/// [`LagrangianEvent`]s and integrals along the run. Solve it with [`Solver::simulate`].
///
/// Dense output is on by default ([`Solution::dense_q`] answers at any time of the run); turn
/// it off for long runs that only need output times.
///
/// ```
/// use lagrangian::integrate::{Dopri5, LagrangianEvent, LagrangianProblem, Options, Solver, StopReason};
/// use lagrangian::{DualScalar, Lagrangian};
/// use nalgebra::{vector, SVector};
///
/// /// A unit mass on a unit spring: q = cos t.
/// struct Spring;
/// impl Lagrangian<1> for Spring {
///     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
///         v[0] * v[0] * 0.5
///     }
///     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
///         q[0] * q[0] * 0.5
///     }
/// }
///
/// let problem = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 100.0)?
///     // Stop at the second zero of q, at t = 3π/2.
///     .with_event(LagrangianEvent::new(|_t, q, _qd| q[0]).terminal_after(2))
///     // ∫ q̇² dt along the run (twice the time integral of the kinetic energy).
///     .with_integrals(|_t, _q, qd| vector![qd[0] * qd[0]]);
/// let sol = Dopri5::new(Options::default().rtol(1e-10).atol(1e-12))?.simulate(&Spring, &problem)?;
/// let t_stop = 1.5 * std::f64::consts::PI;
/// assert_eq!(sol.stop, StopReason::Event(0));
/// assert!((sol.events[1].t - t_stop).abs() < 1e-8);
/// assert!((sol.dense_q(1.0)?[0] - 1.0_f64.cos()).abs() < 1e-8);
/// // ∫₀ᵗ sin² = t/2 − sin 2t / 4.
/// let exact = t_stop / 2.0 - (2.0 * t_stop).sin() / 4.0;
/// assert!((sol.final_integrals()[0] - exact).abs() < 1e-8);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct LagrangianProblem<'a, const N: usize> {
    /// Span, initial state, stop and output times (validated, in the run's order); no events.
    base: Problem<'a, N, 2>,
    events: Vec<LagrangianEvent<'a, N>>,
    integrand: Option<(usize, Box<IntegrandFn<'a, N>>)>,
    max_restarts: usize,
}

impl<'a, const N: usize> LagrangianProblem<'a, N> {
    /// Simulate from `(q0, qd0)` at `t0` to `t_end` (backward in time if `t_end < t0`).
    ///
    /// # Errors
    /// As [`Problem::new`]: [`Error::InvalidOption`] for a non-finite or empty span,
    /// [`Error::NonFinite`] for a non-finite `q0` or `qd0`.
    pub fn new(
        t0: f64,
        q0: SVector<f64, N>,
        qd0: SVector<f64, N>,
        t_end: f64,
    ) -> Result<Self, Error> {
        Ok(LagrangianProblem {
            base: Problem::new(t0, second_order_state(&q0, &qd0), t_end)?.dense_output(true),
            events: Vec::new(),
            integrand: None,
            max_restarts: DEFAULT_MAX_RESTARTS,
        })
    }

    /// Output times, as [`Problem::with_output_times`].
    ///
    /// # Errors
    /// As [`Problem::with_output_times`].
    pub fn with_output_times(mut self, times: &[f64]) -> Result<Self, Error> {
        self.base = self.base.with_output_times(times)?;
        Ok(self)
    }

    /// Stop times (discontinuities of the model in time), as [`Problem::with_stop_times`].
    ///
    /// # Errors
    /// As [`Problem::with_stop_times`].
    pub fn with_stop_times(mut self, times: &[f64]) -> Result<Self, Error> {
        self.base = self.base.with_stop_times(times)?;
        Ok(self)
    }

    /// With output times, also keep the accepted steps, as [`Problem::record_steps`].
    pub fn record_steps(mut self, on: bool) -> Self {
        self.base = self.base.record_steps(on);
        self
    }

    /// Keep every step's interpolant for [`Solution::dense_q`] / [`Solution::dense`] (default
    /// `true` here, unlike [`Problem::dense_output`]).
    pub fn dense_output(mut self, on: bool) -> Self {
        self.base = self.base.dense_output(on);
        self
    }

    /// Adds an event (its index in [`Solution::events`], [`Solution::restarts`] and
    /// [`StopReason::Event`] is the order of addition, from 0).
    pub fn with_event(mut self, event: LagrangianEvent<'a, N>) -> Self {
        self.events.push(event);
        self
    }

    /// Integrals along the run: `I(t) = ∫_{t0}^{t} f(τ, q, q̇) dτ` for each of the `K`
    /// components of `f`, e.g. the work of each force (`Q·q̇`) or the power dissipated
    /// (`q̇ᵀ·∂Φ/∂q̇`). [`Solution::integrals`] gives them at every entry of `t`,
    /// [`Solution::final_integrals`] at the end of the run; they are continuous across
    /// restarts. Replaces earlier integrals.
    ///
    /// They are not error-controlled: each accepted step's integral is taken by 3-point
    /// Gauss–Legendre quadrature on the step's dense output (Shampine's 4th-order interpolant
    /// for DOPRI5), so their error is that of the interpolant, of the order of the state's own
    /// local error, and the steps are the same with or without them. (An augmented state
    /// `[q, q̇, I]` would put the integrals under the step-size control, but changes the steps
    /// of the mechanical state and needs a state of `2N + K` entries, which Rust's const
    /// generics cannot spell.)
    pub fn with_integrals<const K: usize, F>(mut self, f: F) -> Self
    where
        F: Fn(f64, &SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, K> + Send + Sync + 'a,
    {
        self.integrand = Some((
            K,
            Box::new(move |t, q, qd, out: &mut [f64]| {
                out.copy_from_slice(f(t, q, qd).as_slice());
            }),
        ));
        self
    }

    /// The most restarts (event actions that continue) a run may make, default
    /// [`DEFAULT_MAX_RESTARTS`]: a ball with restitution below 1 bounces infinitely often
    /// before it comes to rest (the bounce times converge), and a run over that instant would
    /// never end. The run then fails with [`Error::InvalidOption`] named `max_restarts`, its
    /// trajectory kept.
    pub fn max_restarts(mut self, n: usize) -> Self {
        self.max_restarts = n;
        self
    }

    /// Start time.
    pub fn t0(&self) -> f64 {
        self.base.t0
    }

    /// End time.
    pub fn t_end(&self) -> f64 {
        self.base.t_end
    }

    /// Whether the run goes backward in time (`t_end < t0`).
    pub fn is_backward(&self) -> bool {
        self.base.is_backward()
    }

    /// The sub-run from `(t, x)` to `t_end`: the stop and output times still ahead (all of them
    /// for the first run), the events with the counts left, and how the event whose action
    /// restarted the run takes its sign there.
    fn sub_problem(
        &self,
        t: f64,
        x: SMatrix<f64, N, 2>,
        first: bool,
        counts: &[usize],
        dense: bool,
        rearm: Option<(usize, Rearm)>,
    ) -> Problem<'_, N, 2> {
        let b = &self.base;
        let dir = if b.is_backward() { -1.0 } else { 1.0 };
        let ahead = |s: f64| dir * (s - t) > 0.0;
        let mut p = Problem::restarted(t, x, b.t_end);
        p.stop_times = b.stop_times.iter().copied().filter(|&s| ahead(s)).collect();
        p.output_times = b
            .output_times
            .as_ref()
            .map(|o| o.iter().copied().filter(|&s| first || ahead(s)).collect());
        p.record_steps = b.record_steps;
        p.dense_output = dense;
        p.quiet_start = !first;
        for (j, (ev, &count)) in self.events.iter().zip(counts).enumerate() {
            let e = &ev.event;
            let g = &e.g;
            let (terminal, after) = match (&ev.action, e.terminal) {
                // Every crossing ends the sub-run, to apply the action (or to stop, at the
                // count: see `simulate`).
                (Some(_), _) => (true, 1),
                // 0 stays 0 and is refused by the run; otherwise at least 1 is left, since the
                // run stopped when the count was reached.
                (None, true) => (true, e.after.saturating_sub(count).max(e.after.min(1))),
                (None, false) => (false, 1),
            };
            p.events.push(Event {
                g: Box::new(move |t: f64, x: &SMatrix<f64, N, 2>| g(t, x)),
                direction: e.direction,
                terminal,
                after,
                interior: e.interior,
                rearm: match rearm {
                    Some((i, r)) if i == j => r,
                    _ => Rearm::AsComputed,
                },
            });
        }
        p
    }
}

impl<const N: usize> fmt::Debug for LagrangianProblem<'_, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LagrangianProblem")
            .field("base", &self.base)
            .field("events", &self.events)
            .field("integrals", &self.integrand.as_ref().map(|(k, _)| *k))
            .field("max_restarts", &self.max_restarts)
            .finish()
    }
}

fn columns<const N: usize>(x: &SMatrix<f64, N, 2>) -> (SVector<f64, N>, SVector<f64, N>) {
    (x.column(0).into_owned(), x.column(1).into_owned())
}

/// [`Solver::simulate`].
pub(crate) fn simulate<S: Solver + ?Sized, L: Lagrangian<N> + ?Sized, const N: usize>(
    solver: &S,
    model: &L,
    lp: &LagrangianProblem<'_, N>,
) -> Result<Solution<N, 2>, Failure<N, 2>> {
    if let Some(i) = lp
        .events
        .iter()
        .position(|e| e.event.terminal && e.event.after == 0)
    {
        return Err(Failure::empty(Error::invalid_option(
            "terminal_after",
            0.0,
            format!("a crossing count ≥ 1 for event {i} (1 stops at the first crossing)"),
        )));
    }
    let system = SecondOrder::new(model);
    let wants_dense = lp.base.dense_output;
    let has_outputs = lp.base.output_times.is_some();
    let k = lp.integrand.as_ref().map_or(0, |(k, _)| *k);
    let t_end = lp.base.t_end;
    let mut counts = vec![0usize; lp.events.len()];
    let (mut t, mut x) = (lp.base.t0, lp.base.x0);
    let mut total: Option<Solution<N, 2>> = None;
    // How the event whose action fired takes its sign in the next sub-run.
    let mut rearm: Option<(usize, Rearm)> = None;
    // The last action's event and time, for a Zeno point (the same event again at once).
    let mut last_action: Option<(usize, f64)> = None;
    // Whether the next sub-run goes on without a restart (its first row is the last one).
    let mut continuation = false;
    loop {
        let first = total.is_none();
        if let Some(mut sol) = total.take_if(|_| t == t_end) {
            // An action at t_end itself: nothing is left to integrate; the state after the
            // action ends the run.
            if !has_outputs && !continuation {
                let at_restart = sol.final_integrals.clone();
                sol.t.push(t);
                sol.x.push(x);
                sol.integrals.extend_from_slice(&at_restart);
            }
            sol.span = sol.span.map(|(a, b, _)| (a, b, x));
            sol.stop = StopReason::Finished;
            return Ok(sol);
        }
        let sub = lp.sub_problem(t, x, first, &counts, wants_dense || k > 0, rearm);
        // What is left of the span after a restart may be shorter than `Problem::new` allows
        // (1000 ulp of t): the methods land a step on the end however short it is.
        let run = solver.solve_second_order(&system, &sub);
        let (mut sol, error) = match run {
            Ok(sol) => (sol, None),
            Err(f) => (*f.partial, Some(f.error)),
        };
        if continuation {
            drop_first_row(&mut sol);
        }
        let offset = total
            .as_ref()
            .map_or_else(|| vec![0.0; k], |s| s.final_integrals.clone());
        let integrated = match &lp.integrand {
            Some((k, f)) => integrate_along(&mut sol, *k, f, &offset),
            None => Ok(()),
        };
        if !wants_dense {
            sol.segments = Vec::new();
            sol.dense_output = false;
        }
        for hit in &sol.events {
            if let Some(c) = counts.get_mut(hit.index) {
                *c += 1;
            }
        }
        let (stop, side) = (sol.stop, sol.terminal_side);
        let mut merged = merge(total, sol);
        if let Some(e) = integrated.err().or(error) {
            return Err(fail(merged, e));
        }
        let StopReason::Event(i) = stop else {
            return Ok(merged);
        };
        let Some(ev) = lp.events.get(i) else {
            return Ok(merged);
        };
        let Some(action) = ev.action.as_ref() else {
            return Ok(merged);
        };
        let number = counts.get(i).copied().unwrap_or(0);
        if ev.event.terminal && number >= ev.event.after {
            return Ok(merged);
        }
        // The restart.
        let Some((_, s_r, before)) = merged.span else {
            return Ok(merged);
        };
        let t_r = merged.run_time(s_r);
        if let Some((j, t_prev)) = last_action {
            if j == i && (t_r - t_prev).abs() <= quiet_window(t_prev) {
                let error = Error::invalid_option(
                    "on_event",
                    t_r,
                    format!(
                        "an action that takes the state off the surface of event {i}: a Zeno \
                         point at t = {}, where the state went through the surface again \
                         within {} s of the action ({} restarts): bounces accumulate, or the \
                         state was put on the surface moving into it (at rest on a floor). End \
                         the run there from the action (Resume::Stop, e.g. when the rebound \
                         speed is small), or switch the model to a contact mode",
                        Short(t_r),
                        Short(quiet_window(t_prev)),
                        merged.restarts.len()
                    ),
                );
                return Err(fail(merged, error));
            }
        }
        if merged.restarts.len() >= lp.max_restarts {
            let error = Error::invalid_option(
                "max_restarts",
                lp.max_restarts as f64,
                format!(
                    "a larger limit, or a shorter span: event {i} fired its action {} times \
                     up to t = {} (are the crossings converging, as a bouncing ball's do?)",
                    lp.max_restarts,
                    Short(t_r)
                ),
            );
            return Err(fail(merged, error));
        }
        let (mut q, mut qd) = columns(&before);
        let crossing = Crossing {
            t: t_r,
            event: i,
            number,
        };
        let resume = action(crossing, &mut q, &mut qd);
        // A constrained model puts the reset state back on its constraint manifold.
        if let Err(error) = model.project_state(t_r, &mut q, &mut qd) {
            return Err(fail(merged, error));
        }
        let after = second_order_state(&q, &qd);
        if !after.iter().all(|v| v.is_finite()) {
            let error = Error::NonFinite {
                t: t_r,
                quantity: format!("state (q, q̇) set by the action of event {i}"),
            };
            return Err(fail(merged, error));
        }
        last_action = Some((i, t_r));
        let at_restart = merged.final_integrals.clone();
        if after == before {
            // Nothing changed: no restart, no duplicated row; the motion goes on through.
            if resume == Resume::Stop {
                if has_outputs {
                    merged.t.push(t_r);
                    merged.x.push(after);
                    merged.integrals.extend_from_slice(&at_restart);
                }
                merged.stop = StopReason::Event(i);
                return Ok(merged);
            }
            rearm = (side != 0.0).then_some((i, Rearm::Passed(side)));
            continuation = true;
            (t, x) = (t_r, after);
            total = Some(merged);
            continue;
        }
        merged.restarts.push(Restart {
            index: i,
            t: t_r,
            before,
            after,
        });
        // Both states at the crossing: without output times the run's own points hold
        // `before` (the event point) and the restarted run's first point is `after`.
        if has_outputs {
            merged.t.push(t_r);
            merged.x.push(before);
            merged.integrals.extend_from_slice(&at_restart);
        }
        if has_outputs || resume == Resume::Stop {
            merged.t.push(t_r);
            merged.x.push(after);
            merged.integrals.extend_from_slice(&at_restart);
        }
        if resume == Resume::Stop {
            merged.span = Some((merged.span.map_or(s_r, |s| s.0), s_r, after));
            merged.stop = StopReason::Event(i);
            return Ok(merged);
        }
        let dir = if lp.is_backward() { -1.0 } else { 1.0 };
        rearm = Some((
            i,
            classify(&system, &ev.event.g, t_r, &before, &after, side, dir),
        ));
        continuation = false;
        (t, x) = (t_r, after);
        total = Some(merged);
    }
}

/// How the event whose action changed the state at `(t, before → after)` takes its sign in
/// the restarted run; `side` is the sign of `g` before the crossing (0 if unknown), `dir` the
/// direction of the run in time (−1 backward: rates along the run are then −dg/dt).
///
/// On the surface (`g(after)` within the location noise of `g(before)`, or exactly 0), the
/// rate `ġ = dg/dt` along the motion decides: kept going through (`ġ` of the sign away from
/// `side`, not negligible against the approach rate) the state passed the surface; otherwise
/// (sent back, or at rest on it) it is on the surface. Off the surface, `g` is taken as it is.
fn classify<L: Lagrangian<N> + ?Sized, const N: usize>(
    system: &SecondOrder<'_, L, N>,
    g: &super::problem::EventFn<'_, N, 2>,
    t: f64,
    before: &SMatrix<f64, N, 2>,
    after: &SMatrix<f64, N, 2>,
    side: f64,
    dir: f64,
) -> Rearm {
    if side == 0.0 {
        return Rearm::AsComputed;
    }
    let rate = |x: &SMatrix<f64, N, 2>| -> Option<f64> {
        let xdot = system.rhs(t, x).ok()?;
        let (xs, vs) = (x.amax(), xdot.amax());
        if !(vs > 0.0 && vs.is_finite()) {
            return Some(0.0);
        }
        // A central difference along the tangent x ± δ·ẋ: exact for a g linear in x, and
        // free of the motion's curvature (no second-order term of the trajectory).
        let d = 1e-7 * (xs / vs).max(1e-3);
        let up = g(t + d, &(x + xdot * d));
        let down = g(t - d, &(x - xdot * d));
        let r = dir * (up - down) / (2.0 * d);
        r.is_finite().then_some(r)
    };
    let (Some(rb), Some(ra)) = (rate(before), rate(after)) else {
        return Rearm::AsComputed;
    };
    let (gb, ga) = (g(t, before), g(t, after));
    let noise = gb.abs() + rb.abs() * quiet_window(t);
    if !ga.is_finite() || (ga != 0.0 && ga.abs() > 2.0 * noise) {
        Rearm::AsComputed
    } else if ra * side < -1e-6 * rb.abs() {
        Rearm::Passed(side)
    } else {
        Rearm::OnSurface(side)
    }
}

/// Drops the first row of a sub-run that goes on without a restart: it repeats the last row of
/// the run before (its integrals too, which `integrate_along` has not built yet).
fn drop_first_row<const N: usize>(sol: &mut Solution<N, 2>) {
    let t0 = sol.span.map(|(a, _, _)| sol.run_time(a));
    if sol.t.first().copied() == t0 && !sol.t.is_empty() {
        sol.t.remove(0);
        sol.x.remove(0);
    }
    if sol.steps_t.first().copied() == t0 && !sol.steps_t.is_empty() {
        sol.steps_t.remove(0);
        sol.steps_x.remove(0);
    }
}

fn fail<const N: usize>(mut sol: Solution<N, 2>, error: Error) -> Failure<N, 2> {
    sol.stop = StopReason::Failed;
    Failure {
        error,
        partial: Box::new(sol),
    }
}

/// The runs one after the other: `next` starts where `acc` ended.
fn merge<const N: usize>(acc: Option<Solution<N, 2>>, mut next: Solution<N, 2>) -> Solution<N, 2> {
    let Some(mut acc) = acc else {
        return next;
    };
    acc.t.append(&mut next.t);
    acc.x.append(&mut next.x);
    acc.steps_t.append(&mut next.steps_t);
    acc.steps_x.append(&mut next.steps_x);
    acc.events.append(&mut next.events);
    acc.segments.append(&mut next.segments);
    acc.integrals.append(&mut next.integrals);
    if !next.final_integrals.is_empty() {
        acc.final_integrals = next.final_integrals;
    }
    acc.stats = add_stats(&acc.stats, &next.stats);
    acc.stop = next.stop;
    acc.span = match (acc.span, next.span) {
        (Some((a, _, _)), Some((_, b, xb))) => Some((a, b, xb)),
        (s, None) | (None, s) => s,
    };
    acc
}

fn add_stats(a: &Stats, b: &Stats) -> Stats {
    Stats {
        rhs_evals: a.rhs_evals + b.rhs_evals,
        accepted: a.accepted + b.accepted,
        rejected: a.rejected + b.rejected,
        stage_failures: a.stage_failures + b.stage_failures,
        stiffness_detected_at: a.stiffness_detected_at.or(b.stiffness_detected_at),
        jacobian_evals: a.jacobian_evals + b.jacobian_evals,
        factorizations: a.factorizations + b.factorizations,
        linear_solves: a.linear_solves + b.linear_solves,
    }
}

/// 3-point Gauss–Legendre nodes on [−1, 1] and weights (exact for degree ≤ 5).
const GAUSS: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

/// The integrals of `f` at every entry of `sol.t` and at the end, from `offset` at the start,
/// by quadrature on the dense output (see [`LagrangianProblem::with_integrals`]).
///
/// A non-finite integrand value, or a running sum that overflows, is an error timed at the
/// start of the step where it happened: the solution is cut there (rows, steps, events and
/// dense output), so that every row kept has its finite integrals.
fn integrate_along<const N: usize>(
    sol: &mut Solution<N, 2>,
    k: usize,
    f: &IntegrandFn<'_, N>,
    offset: &[f64],
) -> Result<(), Error> {
    let Some((_, s_end, _)) = sol.span else {
        return Ok(());
    };
    // In the run's time s (−t backward): dt = σ·ds, and f is read at t = σ·s.
    let sigma = if sol.reversed { -1.0 } else { 1.0 };
    let mut acc = offset.to_vec();
    let mut out = Vec::with_capacity(sol.t.len() * k);
    let mut part = vec![0.0; k];
    let mut buf = vec![0.0; k];
    let mut quad = |seg: &super::solution::Segment<N, 2>,
                    a: f64,
                    b: f64,
                    into: &mut [f64]|
     -> Result<(), Error> {
        into.iter_mut().for_each(|v| *v = 0.0);
        if b <= a {
            return Ok(());
        }
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        for (node, w) in GAUSS {
            let s = mid + half * node;
            let (q, qd) = columns(&seg.eval(s));
            f(sigma * s, &q, &qd, &mut buf);
            if let Some(j) = buf.iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFinite {
                    t: sigma * a,
                    quantity: format!(
                        "integrand component {j} (LagrangianProblem::with_integrals) at t = {}",
                        Short(sigma * s)
                    ),
                });
            }
            for (v, b) in into.iter_mut().zip(&buf) {
                *v += sigma * half * w * b;
            }
        }
        Ok(())
    };
    // The running sum plus a step's (or a part step's) integral, checked before it is kept:
    // each value may be finite while their sum overflows.
    let overflow = |acc: &[f64], add: &[f64], a: f64| -> Result<(), Error> {
        match acc.iter().zip(add).position(|(x, y)| !(x + y).is_finite()) {
            Some(j) => Err(Error::NonFinite {
                t: sigma * a,
                quantity: format!(
                    "integral component {j} (LagrangianProblem::with_integrals): its running sum \
                     overflows past ±{:e} in the step from t = {}",
                    f64::MAX,
                    Short(sigma * a)
                ),
            }),
            None => Ok(()),
        }
    };
    let mut j = 0;
    let n = sol.t.len();
    let mut result = Ok(());
    let mut cut = None;
    // Allocated once for the run, not per step (tests/integrate_alloc.rs counts).
    let mut whole = vec![0.0; k];
    'steps: for (m, seg) in sol.segments.iter().enumerate() {
        let a = seg.t0;
        let b = (seg.t0 + seg.h).min(s_end);
        let step = quad(seg, a, b, &mut whole).and_then(|()| overflow(&acc, &whole, a));
        if let Err(e) = step {
            (result, cut) = (Err(e), Some((m, a)));
            break;
        }
        let rows = out.len();
        let mut jj = j;
        while jj < n && sigma * sol.t[jj] <= b {
            let row = quad(seg, a, (sigma * sol.t[jj]).max(a), &mut part)
                .and_then(|()| overflow(&acc, &part, a));
            match row {
                Ok(()) => out.extend(acc.iter().zip(&part).map(|(x, y)| x + y)),
                Err(e) => {
                    out.truncate(rows);
                    (result, cut) = (Err(e), Some((m, a)));
                    break 'steps;
                }
            }
            jj += 1;
        }
        j = jj;
        acc.iter_mut().zip(&whole).for_each(|(x, y)| *x += y);
    }
    if let Some((m, a)) = cut {
        // Keep what lies up to the start of the failing step, where the integrals are finite.
        let x_a = sol.segments[m].c[0];
        let keep = |times: &[f64]| times.iter().take_while(|&&t| sigma * t <= a).count();
        let rows = out.len() / k.max(1);
        sol.t.truncate(rows);
        sol.x.truncate(rows);
        let steps = keep(&sol.steps_t);
        sol.steps_t.truncate(steps);
        sol.steps_x.truncate(steps);
        let events = sol.events.iter().take_while(|e| sigma * e.t <= a).count();
        sol.events.truncate(events);
        sol.segments.truncate(m);
        sol.span = sol.span.map(|(s0, _, _)| (s0, a, x_a));
        sol.stop = StopReason::Failed;
    } else {
        while j < n {
            out.extend_from_slice(&acc);
            j += 1;
        }
    }
    sol.integrals = out;
    sol.final_integrals = acc;
    result
}
