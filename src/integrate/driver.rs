//! The part of a run both methods share: recording accepted steps and output times, locating
//! events on the dense output, and packaging the result or the failure.

use super::options::Options;
use super::problem::{Direction, Problem, Rearm};
use super::solution::{EventHit, Failure, Segment, Solution, Stats, StopReason};
use super::OdeSystem;
use crate::error::Short;
use crate::Error;
use nalgebra::SMatrix;

/// Absolute part of the event-location tolerance in `t`; the relative part is 4 ulp
/// (Brent's `2·ε·|t| + tol/2` with a bracket of twice that).
const EVENT_T_TOL: f64 = 1e-13;

/// Evaluates the right-hand side and counts the evaluation.
#[inline]
pub(crate) fn eval<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
    sys: &S,
    stats: &mut Stats,
    t: f64,
    x: &SMatrix<f64, R, C>,
) -> Result<SMatrix<f64, R, C>, Error> {
    stats.rhs_evals += 1;
    sys.rhs(t, x)
}

#[inline]
pub(crate) fn all_finite<const R: usize, const C: usize>(x: &SMatrix<f64, R, C>) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// Evaluates, and refuses a non-finite result (for the fixed-step methods, where a smaller step
/// is not an option).
pub(crate) fn eval_finite<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
    sys: &S,
    stats: &mut Stats,
    t: f64,
    x: &SMatrix<f64, R, C>,
) -> Result<SMatrix<f64, R, C>, Error> {
    if !all_finite(x) {
        return Err(Error::NonFinite {
            t,
            quantity: "state (a stage of the step; the step size is too large or the solution \
                       blows up)"
                .into(),
        });
    }
    let f = eval(sys, stats, t, x)?;
    if all_finite(&f) {
        Ok(f)
    } else {
        Err(Error::NonFinite {
            t,
            quantity: "right-hand side f(t, x)".into(),
        })
    }
}

/// The time of the next step of a fixed-step method on the grid `start + k·h`, and whether it is
/// the last one before `target` (then it lands exactly on `target`; a grid point within 1e-9·h
/// of `target` is merged with it, so no sliver step is taken).
pub(crate) fn fixed_grid_next(start: f64, k: usize, h: f64, target: f64) -> (f64, bool) {
    let next = start + (k as f64 + 1.0) * h;
    if next >= target - 1e-9 * h {
        (target, true)
    } else {
        (next, false)
    }
}

/// The checks of an adaptive method's options that need the problem: per-component
/// tolerances of the state's length, and a fixed step that the span can take.
pub(crate) fn check_for_problem<const R: usize, const C: usize>(
    opts: &Options,
    problem: &Problem<'_, R, C>,
) -> Result<(), Error> {
    let n = R * C;
    opts.rtol.check_len("rtol_per_component", n)?;
    opts.atol.check_len("atol_per_component", n)?;
    if let Some(h) = opts.fixed_step {
        check_fixed_step("fixed_step", h, opts.max_steps, problem)?;
    }
    Ok(())
}

/// Refuses a fixed step that cannot advance `t` anywhere in the span (`t + h == t`).
pub(crate) fn check_fixed_step<const R: usize, const C: usize>(
    name: &str,
    h: f64,
    max_steps: usize,
    problem: &Problem<'_, R, C>,
) -> Result<(), Error> {
    let resolvable = problem.t0.abs().max(problem.t_end.abs()) * f64::EPSILON;
    if h <= resolvable {
        return Err(Error::invalid_option(
            name,
            h,
            format!(
                "a step > {resolvable:e} (machine epsilon × max(|t0|, |t_end|)): a smaller step \
                 cannot advance t"
            ),
        ));
    }
    // Refused up front: a fixed-step run cannot shorten itself, and every step is stored.
    let span = problem.t_end - problem.t0;
    let steps = (span / h).ceil() + problem.stop_times.len() as f64;
    if steps > max_steps as f64 {
        return Err(Error::invalid_option(
            name,
            h,
            format!(
                "a step ≥ {:e} s: this one needs {steps:e} steps over [{}, {}], more than \
                 max_steps = {max_steps}",
                span / max_steps as f64,
                Short(problem.t0),
                Short(problem.t_end)
            ),
        ));
    }
    Ok(())
}

/// The state of a run shared by both methods: the growing solution and the event bookkeeping.
pub(crate) struct Run<'p, 'a, const R: usize, const C: usize> {
    problem: &'p Problem<'a, R, C>,
    pub(crate) sol: Solution<R, C>,
    next_out: usize,
    /// Event function values at the start of the current step.
    g_prev: Vec<f64>,
    /// Whether each event function has been exactly zero at every step end since `t0`: its
    /// zero at `t0` is reported when it leaves zero in the event's direction.
    zero_since_t0: Vec<bool>,
    /// Each event's [`Rearm`] until its first check beyond the quiet window of a restart.
    rearm: Vec<Rearm>,
    /// Scratch for the events located in one step, with the sign of `g` before each crossing
    /// (capacity = the most crossings a step can hold, so pushing never allocates).
    hits: Vec<(f64, usize, f64)>,
    /// Crossings of each event so far, for [`Event::terminal_after`](super::Event::terminal_after).
    counts: Vec<usize>,
}

impl<'p, 'a, const R: usize, const C: usize> Run<'p, 'a, R, C> {
    /// Starts a run at `(t0, x0)`: records the initial point and evaluates the event functions.
    pub(crate) fn new(problem: &'p Problem<'a, R, C>) -> Result<Self, Failure<R, C>> {
        let (t0, x0) = (problem.t0, problem.x0);
        let mut sol = Solution::empty();
        sol.span = Some((t0, t0, x0));
        sol.dense_output = problem.dense_output;
        let mut run = Run {
            problem,
            sol,
            next_out: 0,
            g_prev: Vec::with_capacity(problem.events.len()),
            zero_since_t0: Vec::with_capacity(problem.events.len()),
            rearm: problem.events.iter().map(|e| e.rearm).collect(),
            // One crossing per checked sub-interval at most, so pushing never reallocates.
            hits: Vec::with_capacity(problem.events.iter().map(|e| e.interior + 1).sum()),
            counts: vec![0; problem.events.len()],
        };
        if let Some((i, _)) = problem
            .events
            .iter()
            .enumerate()
            .find(|(_, e)| e.terminal && e.after == 0)
        {
            return Err(run.fail(Error::invalid_option(
                "terminal_after",
                0.0,
                format!("a crossing count ≥ 1 for event {i} (1 stops at the first crossing)"),
            )));
        }
        run.record_point(t0, &x0, None);
        for (i, ev) in problem.events.iter().enumerate() {
            let g = (ev.g)(t0, &x0);
            if !g.is_finite() {
                return Err(run.fail(event_nonfinite(t0, i)));
            }
            run.g_prev.push(g);
            run.zero_since_t0.push(g == 0.0 && !problem.quiet_start);
        }
        Ok(run)
    }

    /// Stats of the run, for the methods to count in.
    pub(crate) fn stats(&mut self) -> &mut Stats {
        &mut self.sol.stats
    }

    /// Records an accepted step ending at `(t1, x1)`: locates events on it, emits the output
    /// times it covers, stores the interpolant if the problem asks for dense output and records
    /// the step. `interpolant` builds the step's interpolant, called only when events, output
    /// times or dense output need it. Returns `Some(index)` if a terminal event ended the run
    /// inside the step.
    pub(crate) fn accept(
        &mut self,
        interpolant: impl FnOnce() -> Segment<R, C>,
        t1: f64,
        x1: &SMatrix<f64, R, C>,
    ) -> Result<Option<usize>, Error> {
        let p = self.problem;
        if p.events.is_empty() && p.output_times.is_none() && !p.dense_output {
            self.sol.span = Some((p.t0, t1, *x1));
            self.record_point(t1, x1, None);
            return Ok(None);
        }
        let seg = interpolant();
        let events = &self.problem.events;
        self.hits.clear();
        for (i, ev) in events.iter().enumerate() {
            let g1 = (ev.g)(t1, x1);
            if !g1.is_finite() {
                return Err(event_nonfinite(t1, i));
            }
            let g_at = |t: f64| {
                let g = (ev.g)(t, &seg.eval(t));
                if g.is_finite() {
                    Ok(g)
                } else {
                    Err(event_nonfinite(t, i))
                }
            };
            // The step split at `interior` evenly spaced points (none by default); a sign
            // change in the event's direction on a sub-interval is located on it.
            let parts = ev.interior + 1;
            let (mut ta, mut ga) = (seg.t0, self.g_prev[i]);
            for k in 1..=parts {
                let (tb, gb) = if k == parts {
                    (t1, g1)
                } else {
                    let tb = seg.t0 + seg.h * (k as f64 / parts as f64);
                    (tb, g_at(tb)?)
                };
                let rearm = self.rearm[i];
                if rearm != Rearm::AsComputed {
                    if tb - p.t0 <= quiet_window(p.t0) {
                        // Still the crossing that restarted the run.
                        (ta, ga) = (tb, gb);
                        continue;
                    }
                    self.rearm[i] = Rearm::AsComputed;
                    let lo = ta.max(p.t0 + quiet_window(p.t0)).min(tb);
                    // The side `g` must have been on for a crossing to end at tb, and the sign
                    // of g before that crossing.
                    let (from, arrived) = match rearm {
                        // Back from the surface on the far side: the motion went through it.
                        Rearm::OnSurface(side) => (side, gb * side <= 0.0),
                        // Through the surface and back again.
                        Rearm::Passed(side) => (-side, gb * side > 0.0),
                        Rearm::AsComputed => (0.0, false),
                    };
                    let counts = match ev.direction {
                        Direction::Rising => from < 0.0,
                        Direction::Falling => from > 0.0,
                        Direction::Both => true,
                    };
                    if arrived && counts {
                        let tr = match point_on_side(&g_at, lo, tb, from)? {
                            Some((tm, gm)) if gb != 0.0 => {
                                brent(&g_at, tm, tb, gm, gb, EVENT_T_TOL)?
                            }
                            Some(_) => tb,
                            // Never back on `from` in between: for OnSurface the state went
                            // through the surface at once (reported at the surface, where the
                            // run was last taken to be on it); for Passed no crossing back.
                            None if matches!(rearm, Rearm::OnSurface(_)) => ta,
                            None => {
                                (ta, ga) = (tb, gb);
                                continue;
                            }
                        };
                        self.hits.push((tr, i, from));
                    }
                } else if self.zero_since_t0[i] && gb != 0.0 {
                    // g was exactly 0 at t0 and at every check since, up to ta, and leaves zero
                    // here: as SciPy's `g_old ≤ 0 ≤ g_new`, a crossing at ta (the last zero).
                    self.zero_since_t0[i] = false;
                    let counts = match ev.direction {
                        Direction::Rising => gb > 0.0,
                        Direction::Falling => gb < 0.0,
                        Direction::Both => true,
                    };
                    if counts {
                        self.hits.push((ta, i, 0.0));
                    }
                } else if !self.zero_since_t0[i] {
                    let rising = ga < 0.0 && gb >= 0.0;
                    let falling = ga > 0.0 && gb <= 0.0;
                    let hit = match ev.direction {
                        Direction::Rising => rising,
                        Direction::Falling => falling,
                        Direction::Both => rising || falling,
                    };
                    if hit {
                        let tr = if gb == 0.0 {
                            tb
                        } else {
                            brent(&g_at, ta, tb, ga, gb, EVENT_T_TOL)?
                        };
                        if !(p.quiet_start && tr - p.t0 <= quiet_window(p.t0)) {
                            self.hits.push((tr, i, ga.signum()));
                        }
                    }
                }
                (ta, ga) = (tb, gb);
            }
            self.g_prev[i] = g1;
        }

        // Events in time order (index breaks ties); the first terminal one that reaches its
        // count ends the run (the counts of later hits no longer matter then).
        self.hits
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut terminal = None;
        for &(t, i, side) in &self.hits {
            let Some(count) = self.counts.get_mut(i) else {
                continue;
            };
            *count += 1;
            if events
                .get(i)
                .is_some_and(|e| e.terminal && *count >= e.after)
            {
                terminal = Some((t, i));
                self.sol.terminal_side = side;
                break;
            }
        }
        let t_stop = terminal.map_or(t1, |(t, _)| t);
        for &(t, index, _) in &self.hits {
            if t > t_stop {
                break;
            }
            let x = if t == t1 { *x1 } else { seg.eval(t) };
            self.sol.events.push(EventHit { index, t, x });
        }

        if t_stop == seg.t0 {
            // A terminal event at the step's start (a zero at t0 that g leaves): the run ends
            // where it already is, with nothing of this step kept.
            return Ok(terminal.map(|(_, i)| i));
        }
        let x_stop = if t_stop == t1 { *x1 } else { seg.eval(t_stop) };
        if self.problem.dense_output {
            self.sol.segments.push(seg);
        }
        self.sol.span = Some((self.problem.t0, t_stop, x_stop));
        self.record_point(t_stop, &x_stop, Some(&seg));
        Ok(terminal.map(|(_, i)| i))
    }

    /// Records the run's new end point: output times up to `t`, and the step itself.
    fn record_point(&mut self, t: f64, x: &SMatrix<f64, R, C>, seg: Option<&Segment<R, C>>) {
        match &self.problem.output_times {
            None => {
                self.sol.t.push(t);
                self.sol.x.push(*x);
            }
            Some(out) => {
                while let Some(&to) = out.get(self.next_out) {
                    if to > t {
                        break;
                    }
                    let xo = match seg {
                        Some(s) if to != t => s.eval(to),
                        _ => *x,
                    };
                    self.sol.t.push(to);
                    self.sol.x.push(xo);
                    self.next_out += 1;
                }
                if self.problem.record_steps {
                    self.sol.steps_t.push(t);
                    self.sol.steps_x.push(*x);
                }
            }
        }
    }

    /// The solution of a run that ended normally or at a terminal event.
    pub(crate) fn finish(mut self, stop: StopReason) -> Solution<R, C> {
        self.sol.stop = stop;
        self.sol
    }

    /// The failure of a run, with everything computed so far.
    pub(crate) fn fail(mut self, error: Error) -> Failure<R, C> {
        self.sol.stop = StopReason::Failed;
        Failure {
            error,
            partial: Box::new(self.sol),
        }
    }
}

/// How long after the start of a restarted run a crossing is taken for the one that caused the
/// restart: twice the event-location tolerance.
pub(crate) fn quiet_window(t0: f64) -> f64 {
    2.0 * (EVENT_T_TOL + 4.0 * f64::EPSILON * t0.abs())
}

fn event_nonfinite(t: f64, i: usize) -> Error {
    Error::NonFinite {
        t,
        quantity: format!("event function {i}"),
    }
}

/// A point of `[a, b]` where `side·g > 0`, with `g` there: `a` itself, or the maximum of
/// `side·g` by golden-section search (40 evaluations of `g` on the dense output; one hump, as a
/// bounce's parabola, is found, two separate ones may not be). `None` if that maximum is ≤ 0.
fn point_on_side<F: Fn(f64) -> Result<f64, Error>>(
    g: &F,
    a: f64,
    b: f64,
    side: f64,
) -> Result<Option<(f64, f64)>, Error> {
    let ga = g(a)?;
    if side * ga > 0.0 {
        return Ok(Some((a, ga)));
    }
    const INV_PHI: f64 = 0.618_033_988_749_894_9;
    let (mut lo, mut hi) = (a, b);
    let mut x1 = hi - INV_PHI * (hi - lo);
    let mut x2 = lo + INV_PHI * (hi - lo);
    let (mut g1, mut g2) = (g(x1)?, g(x2)?);
    for _ in 0..40 {
        if side * g1 > 0.0 {
            return Ok(Some((x1, g1)));
        }
        if side * g2 > 0.0 {
            return Ok(Some((x2, g2)));
        }
        if side * g1 >= side * g2 {
            hi = x2;
            (x2, g2) = (x1, g1);
            x1 = hi - INV_PHI * (hi - lo);
            g1 = g(x1)?;
        } else {
            lo = x1;
            (x1, g1) = (x2, g2);
            x2 = lo + INV_PHI * (hi - lo);
            g2 = g(x2)?;
        }
    }
    Ok(None)
}

/// Brent's method (`zeroin`) for a root of `f` in `[a, b]`, where `f(a) = fa` and `f(b) = fb`
/// have opposite signs. Returns a point within `2·ε·|t| + tol/2` of a sign change of `f`.
fn brent<F: Fn(f64) -> Result<f64, Error>>(
    f: &F,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    tol: f64,
) -> Result<f64, Error> {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    // Bisection alone would need ~60 iterations for the full double range; this is a bound,
    // not an expected count (Brent converges superlinearly on smooth g).
    for _ in 0..200 {
        if (fb > 0.0 && fc > 0.0) || (fb < 0.0 && fc < 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // Inverse quadratic interpolation, or secant if only two points are distinct.
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b)?;
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_cubic_root_to_tolerance() {
        // Root of t³ − 2 at 2^(1/3).
        let root = 2f64.cbrt();
        let r = brent(&|t| Ok(t * t * t - 2.0), 0.0, 3.0, -2.0, 25.0, 1e-13).unwrap();
        assert!((r - root).abs() < 1e-13, "{r} vs {root}");
    }

    #[test]
    fn fixed_grid_lands_on_target() {
        assert_eq!(fixed_grid_next(0.0, 2, 0.1, 0.3), (0.3, true));
        assert_eq!(fixed_grid_next(0.0, 0, 0.1, 0.3), (0.1, false));
        assert_eq!(fixed_grid_next(0.0, 0, 0.5, 0.3), (0.3, true));
    }
}
