//! Dormand–Prince 5(4) as in Hairer's `dopri5.f` (Hairer, Nørsett & Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed., Springer 1993, section II.5 and appendix).

use super::backward::{self, Reversed};
use super::driver::{all_finite, check_for_problem, eval, eval_finite, fixed_grid_next, Run};
use super::options::Options;
use super::problem::Problem;
use super::solution::{Failure, Segment, Solution, StopReason};
use super::{OdeSystem, Solver};
use crate::Error;
use nalgebra::SMatrix;

// The Dormand–Prince tableau (dopri5.f, DOPCOR).
const C2: f64 = 0.2;
const C3: f64 = 0.3;
const C4: f64 = 0.8;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 0.2;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate: 5th-order minus 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Shampine's (1986) dense output, as in dopri5.f.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The rounding unit of dopri5.f (`WORK(1)` default): a step with `0.1·|h| ≤ |t|·UROUND` cannot
/// advance `t` and is a step-size underflow.
pub(crate) const UROUND: f64 = 2.3e-16;

/// dopri5.f's `NSTIFF` default: the stiffness test runs every this many accepted steps (and at
/// every step while it fires).
pub(crate) const STIFFNESS_CHECK_EVERY: usize = 1000;
/// Firings in a row (without six non-stiff steps between) after which the problem is stiff.
pub(crate) const STIFF_STEPS: usize = 15;

/// The factor by which [`Dopri5`] shrinks the step after a trial stage failed (a non-finite
/// stage state or derivative, or an error from the right-hand side): the step was too large for
/// the solution's domain or overflowed, and the error estimate says nothing about how much too
/// large. Hairer's RADAU5 halves the step on a singular iteration matrix; this is the default
/// smallest step ratio `fac1` of dopri5.f, so that one failure shrinks at least as much as the
/// worst error-based rejection.
pub(crate) const STAGE_FAILURE_SHRINK: f64 = 0.2;

/// Trial steps with a failed stage allowed between two accepted steps; the next failure ends
/// the run with the failure's error (timed at the last accepted step). `0.2¹⁵ ≈ 3e-11`: the
/// step has then shrunk by ten orders of magnitude below the first failed one without finding
/// a step that stays in the domain (RADAU5 allows 5 singular matrices in a row, halving each
/// time).
pub(crate) const MAX_STAGE_FAILURES: usize = 15;

/// `sqrt(Σ vᵢ²)` without overflow or underflow of the squares: scaled by the largest `|vᵢ|`.
fn scaled_norm(v: impl Iterator<Item = f64> + Clone) -> f64 {
    let m = v.clone().fold(0.0_f64, |m, x| m.max(x.abs()));
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    m * v.map(|x| (x / m) * (x / m)).sum::<f64>().sqrt()
}

/// Why the stages of a trial step could not be completed.
pub(crate) enum StageFailure {
    /// A stage's state was not finite.
    State { t: f64 },
    /// The right-hand side returned a non-finite value.
    Rhs { t: f64 },
    /// The right-hand side returned an error.
    Err { t: f64, error: Error },
}

impl StageFailure {
    /// The error that ends a run at this failure, timed at `t_reached` (the last accepted
    /// step), after `tries` failed trial steps, the last of size `h`.
    #[cold]
    pub(crate) fn into_error(self, t_reached: f64, h: f64, tries: usize) -> Error {
        let (what, t_stage) = match self {
            StageFailure::Err { t, error } => return error.in_trial_stage(t_reached, t),
            StageFailure::State { t } => ("state", t),
            StageFailure::Rhs { t } => ("right-hand side f(t, x)", t),
        };
        Error::NonFinite {
            t: t_reached,
            quantity: format!(
                "{what} of a trial stage at t = {t_stage} (step {h:e}; {tries} trial step(s) \
                 since the last accepted one failed: the solution blows up or leaves the \
                 domain of the right-hand side there)"
            ),
        }
    }
}

/// The stages of one step that the caller needs.
struct Stages<const R: usize, const C: usize> {
    /// The 5th-order solution at `t + h`.
    y1: SMatrix<f64, R, C>,
    /// `f(t + h, y1)`, the next step's first stage (FSAL).
    k7: SMatrix<f64, R, C>,
    /// Stages 3–6, for the dense output.
    ks: [SMatrix<f64, R, C>; 4],
    /// `h` times the difference of the 5th- and 4th-order solutions.
    err: SMatrix<f64, R, C>,
    /// The argument of stage 6 (also at `t + h`), for the stiffness test.
    y6: SMatrix<f64, R, C>,
}

/// The adaptive Dormand–Prince 5(4) method of Hairer's DOPRI5.
///
/// * Seven stages, first-same-as-last (6 right-hand-side evaluations per accepted step), the
///   5th-order solution propagated (local extrapolation), the embedded 4th-order one used for
///   the error estimate.
/// * Error norm `‖e‖ = sqrt(mean((eᵢ / skᵢ)²))`, `skᵢ = atolᵢ + rtolᵢ·max(|xᵢ|, |x̃ᵢ|)`; a step is
///   accepted when `‖e‖ ≤ 1`.
/// * Initial step by HINIT (an explicit Euler probe that estimates the second derivative).
/// * PI step-size controller (Gustafsson): `h_new = h / clamp(‖e‖^(1/5 − 0.75β) / ‖e_old‖^β / safe,
///   1/fac2, 1/fac1)`, defaults `safe = 0.9`, `fac1 = 0.2`, `fac2 = 10`, `β = 0.04`; after a
///   rejection the step may not grow.
/// * A failed trial stage (a non-finite stage state or derivative, or an error from the
///   right-hand side) rejects the step: `h ← 0.2·h`, at most 15 times between two accepted
///   steps; the error that then ends the run is timed at the last accepted step.
/// * Shampine's 4th-order dense output (`CONTD5`).
///
/// Stop times, output times and events are handled by the driver shared with [`Rk4`](super::Rk4)
/// (see [`Problem`]). Not implemented from dopri5.f: the stiffness detection (`NSTIFF`).
///
/// ```
/// use lagrangian::integrate::{Dopri5, OdeSystem, Options, Problem, Solver};
/// use nalgebra::{vector, SVector};
/// use lagrangian::Error;
///
/// struct Decay;
/// impl OdeSystem<1> for Decay {
///     fn rhs(&self, _t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
///         Ok(-x)
///     }
/// }
/// let sol = Dopri5::new(Options::default().rtol(1e-10).atol(1e-12))?
///     .solve(&Decay, &Problem::new(0.0, vector![1.0], 3.0)?)?;
/// let x_end = sol.x.last().map(|x| x[0]).unwrap_or(f64::NAN);
/// assert!((x_end - (-3.0_f64).exp()).abs() < 1e-10);
/// assert_eq!(sol.stats.rhs_evals, 6 * (sol.stats.accepted + sol.stats.rejected) + 2);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Dopri5 {
    opts: Options,
}

impl Default for Dopri5 {
    /// Hairer's defaults (`rtol = atol = 1e-6`).
    fn default() -> Self {
        Dopri5 {
            opts: Options::default(),
        }
    }
}

impl Dopri5 {
    /// The method with these options.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] naming the first option that makes no sense (see [`Options`]).
    pub fn new(options: Options) -> Result<Self, Error> {
        options.validate()?;
        Ok(Dopri5 { opts: options })
    }

    /// The options in use.
    pub fn options(&self) -> &Options {
        &self.opts
    }

    /// HINIT of dopri5.f (and of dop853.f with `order` 8): the initial step from `‖x‖`, `‖f‖`
    /// and a second-derivative estimate by one explicit Euler probe. `limit` keeps the probe
    /// before the next stop time.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn hinit<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        o: &Options,
        order: i32,
        sys: &S,
        run: &mut Run<'_, '_, R, C>,
        t: f64,
        x: &SMatrix<f64, R, C>,
        f0: &SMatrix<f64, R, C>,
        hmax: f64,
        limit: f64,
    ) -> Result<f64, Error> {
        let sk = |i: usize, xi: f64| o.atol.get(i) + o.rtol.get(i) * xi.abs();
        // Weighted norms scaled by their largest term: a state of 1e150 with a zero velocity
        // component squares to infinity otherwise (and then h = 0, an underflow at once).
        let dnf = scaled_norm(x.iter().zip(f0.iter()).enumerate().map(|(i, (xi, fi))| {
            let s = sk(i, *xi);
            if s > 0.0 {
                fi / s
            } else {
                0.0
            }
        }));
        let dny = scaled_norm(x.iter().enumerate().map(|(i, xi)| {
            let s = sk(i, *xi);
            if s > 0.0 {
                xi / s
            } else {
                0.0
            }
        }));
        // dopri5.f's fallback of 1e-6 also when a ratio fᵢ/skᵢ itself overflows (f ~ 1e300
        // against a scale of atol alone): the controller grows the step from there.
        let mut h = if dnf <= 1e-5 || dny <= 1e-5 || !dnf.is_finite() {
            1e-6
        } else {
            (dny / dnf) * 0.01
        };
        h = h.min(hmax).min(limit);
        let x1 = x + f0 * h;
        // Probe at t + h, but never at the stop time itself (see Problem::with_stop_times).
        let t1 = if t + h >= t + limit {
            (t + limit).next_down()
        } else {
            t + h
        };
        // A probe that fails (non-finite or an error) is a trial stage like any other: it only
        // says that h is too large.
        let f1 = if all_finite(&x1) {
            eval(sys, run.stats(), t1, &x1).unwrap_or(SMatrix::from_element(f64::NAN))
        } else {
            SMatrix::from_element(f64::NAN)
        };
        if !all_finite(&f1) {
            // The probe left the domain: start small and let the controller grow the step.
            return Ok((h * 1e-3).max(f64::MIN_POSITIVE));
        }
        let der2 = scaled_norm(x.iter().zip(f0.iter()).zip(f1.iter()).enumerate().map(
            |(i, ((xi, a), b))| {
                let s = sk(i, *xi);
                if s > 0.0 {
                    (b - a) / s
                } else {
                    0.0
                }
            },
        )) / h;
        let der12 = der2.max(dnf);
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / f64::from(order))
        };
        let h_new = (100.0 * h).min(h1).min(hmax);
        // A second-derivative estimate that overflows (a span of 1e-300 between stop times
        // divides by such an h) says nothing: keep the probe's step, which is finite and > 0.
        Ok(if h_new > 0.0 { h_new } else { h })
    }

    fn integrate<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        &self,
        sys: &S,
        problem: &Problem<'_, R, C>,
        run: &mut Run<'_, '_, R, C>,
    ) -> Result<StopReason, Error> {
        let o = &self.opts;
        let expo1 = 0.2 - o.beta * 0.75;
        let (facc1, facc2) = (1.0 / o.fac1, 1.0 / o.fac2);
        let hmax = o.max_step.min(problem.t_end - problem.t0);
        let stops = &problem.stop_times;
        let mut t = problem.t0;
        let mut x = problem.x0;
        let mut nstep = 0usize;
        let (mut stiff_in_a_row, mut not_stiff_in_a_row) = (0usize, 0usize);

        for k in 0..=stops.len() {
            let (target, at_stop) = match stops.get(k) {
                Some(&s) => (s, true),
                None => (problem.t_end, false),
            };
            // A fresh first stage, from the right limit after a stop time.
            let t_first = if k == 0 { t } else { t.next_up() };
            let mut k1 = eval_finite(sys, run.stats(), t_first, &x)?;
            let mut h = match (k, o.initial_step, o.fixed_step) {
                (_, _, Some(hf)) => hf,
                (0, Some(h0), None) => h0.min(hmax),
                _ => Self::hinit(o, 5, sys, run, t, &x, &k1, hmax, target - t)?,
            };
            if o.fixed_step.is_none() {
                // Far from t = 0 the estimate can lie below what t resolves (at t = 1e15 a
                // step must exceed 2.3 s): start from twice the underflow limit instead, and
                // let the error control reject it if the solution needs smaller steps.
                h = h.max(2.0 * t.abs() * UROUND / 0.1).min(hmax);
            }
            let mut facold: f64 = 1e-4;
            let mut reject = false;
            // The last failed trial stage and how many trial steps failed since the last
            // accepted step.
            let mut failure: Option<StageFailure> = None;
            let mut failures = 0usize;
            let seg_start = t;
            let mut kfix = 0usize;

            while t < target {
                let (h_try, t_new, last) = if let Some(hf) = o.fixed_step {
                    let (tn, last) = fixed_grid_next(seg_start, kfix, hf, target);
                    (tn - t, tn, last)
                } else {
                    if nstep >= o.max_steps {
                        return Err(Error::TooManySteps {
                            t,
                            max_steps: o.max_steps,
                        });
                    }
                    // As dopri5.f: stretch a step that would leave less than 1 % of h. A step
                    // that lands on the target is exact however short it is.
                    if t + 1.01 * h >= target {
                        (target - t, target, true)
                    } else if h.is_nan() || 0.1 * h <= (t.abs() * UROUND).max(f64::MIN_POSITIVE) {
                        return Err(match failure.take() {
                            Some(f) => f.into_error(t, h, failures),
                            None => Error::StepSizeUnderflow { t, h },
                        });
                    } else {
                        (h, t + h, false)
                    }
                };
                nstep += 1;
                // The stages at c = 1 see the left limit when the step ends on a stop time.
                let t_c1 = if last && at_stop {
                    target.next_down()
                } else {
                    t_new
                };

                let Stages {
                    y1,
                    k7,
                    ks,
                    err: err_vec,
                    y6,
                } = match self.stages(sys, run, t, &x, &k1, h_try, t_c1) {
                    Ok(stages) => stages,
                    Err(f) => {
                        // A failed trial stage: the step was too large (overflow) or left the
                        // domain. A rejected step: shrink and retry, a bounded number of times.
                        // With a fixed step there is nothing smaller to try.
                        failures += 1;
                        if o.fixed_step.is_some() || failures > MAX_STAGE_FAILURES {
                            return Err(f.into_error(t, h_try, failures));
                        }
                        failure = Some(f);
                        let st = run.stats();
                        st.rejected += 1;
                        st.stage_failures += 1;
                        h = h_try * STAGE_FAILURE_SHRINK;
                        reject = true;
                        continue;
                    }
                };
                let err = if o.fixed_step.is_some() {
                    0.0
                } else {
                    o.error_norm(&err_vec, &x, &y1)
                };
                let fac11 = err.powf(expo1);
                if err <= 1.0 {
                    // Accepted.
                    failure = None;
                    failures = 0;
                    let hnew = if o.fixed_step.is_some() {
                        h
                    } else {
                        // PI controller (Lund stabilisation), dopri5.f.
                        let fac = (fac11 / facold.powf(o.beta) / o.safety).clamp(facc2, facc1);
                        facold = err.max(1e-4);
                        let mut hnew = (h_try / fac).min(hmax);
                        if reject {
                            hnew = hnew.min(h_try);
                        }
                        hnew
                    };
                    reject = false;
                    run.stats().accepted += 1;
                    let [k3, k4, k5, k6] = ks;
                    // Stiffness test of dopri5.f: k7 − k6 against y1 − y6, both at t + h.
                    if run.stats().accepted.is_multiple_of(STIFFNESS_CHECK_EVERY)
                        || stiff_in_a_row > 0
                    {
                        let den = (y1 - y6).norm_squared();
                        let h_lambda = if den > 0.0 {
                            h_try * ((k7 - k6).norm_squared() / den).sqrt()
                        } else {
                            0.0
                        };
                        if h_lambda > 3.25 {
                            not_stiff_in_a_row = 0;
                            stiff_in_a_row += 1;
                            if stiff_in_a_row == STIFF_STEPS
                                && run.stats().stiffness_detected_at.is_none()
                            {
                                run.stats().stiffness_detected_at = Some(t);
                            }
                        } else {
                            not_stiff_in_a_row += 1;
                            if not_stiff_in_a_row == 6 {
                                stiff_in_a_row = 0;
                            }
                        }
                    }
                    // A constrained model moves the accepted state back onto its manifold;
                    // the first stage of the next step (FSAL) is then evaluated there.
                    let (mut y1, mut k7) = (y1, k7);
                    if sys.project(t_new, &mut y1)? {
                        k7 = super::driver::eval_finite(sys, run.stats(), t_c1, &y1)?;
                    }
                    // dopri5.f's CONTRO coefficients, built only if the run needs them.
                    let seg = || {
                        let ydiff = y1 - x;
                        let bspl = k1 * h_try - ydiff;
                        Segment {
                            t0: t,
                            h: h_try,
                            c: [
                                x,
                                ydiff,
                                bspl,
                                ydiff - k7 * h_try - bspl,
                                (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k7 * D7) * h_try,
                            ],
                            hi: None,
                        }
                    };
                    if let Some(i) = run.accept(seg, t_new, &y1)? {
                        return Ok(StopReason::Event(i));
                    }
                    t = t_new;
                    x = y1;
                    k1 = k7; // FSAL
                    kfix += 1;
                    // With `last`, h_try may have been a stretched or shortened step; the
                    // controller's proposal is based on it, as in dopri5.f.
                    h = hnew;
                } else {
                    // Rejected.
                    h = h_try / facc1.min(fac11 / o.safety);
                    reject = true;
                    run.stats().rejected += 1;
                }
            }
        }
        Ok(StopReason::Finished)
    }

    /// Stages 2–7 of one step from `(t, x)` with first stage `k1`, or why one of them failed
    /// (a non-finite stage state or derivative, or an error from the right-hand side).
    #[allow(clippy::too_many_arguments)]
    fn stages<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        &self,
        sys: &S,
        run: &mut Run<'_, '_, R, C>,
        t: f64,
        x: &SMatrix<f64, R, C>,
        k1: &SMatrix<f64, R, C>,
        h: f64,
        t_c1: f64,
    ) -> Result<Stages<R, C>, StageFailure> {
        let st = run.stats();
        macro_rules! stage {
            ($tt:expr, $y:expr) => {{
                let (t, y) = ($tt, $y);
                if !all_finite(&y) {
                    return Err(StageFailure::State { t });
                }
                let k = match eval(sys, st, t, &y) {
                    Ok(k) => k,
                    Err(error) => return Err(StageFailure::Err { t, error }),
                };
                if !all_finite(&k) {
                    return Err(StageFailure::Rhs { t });
                }
                k
            }};
        }
        let k2 = stage!(t + C2 * h, x + k1 * (A21 * h));
        let k3 = stage!(t + C3 * h, x + (k1 * A31 + k2 * A32) * h);
        let k4 = stage!(t + C4 * h, x + (k1 * A41 + k2 * A42 + k3 * A43) * h);
        let k5 = stage!(
            t + C5 * h,
            x + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h
        );
        let y6 = x + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h;
        let k6 = stage!(t_c1, y6);
        let y1 = x + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * h;
        let k7 = stage!(t_c1, y1);
        let e = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
        Ok(Stages {
            y1,
            k7,
            ks: [k3, k4, k5, k6],
            err: e,
            y6,
        })
    }
}

impl Solver for Dopri5 {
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

impl Dopri5 {
    /// [`Solver::solve`] for a forward problem.
    fn solve_forward<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        &self,
        system: &S,
        problem: &Problem<'_, R, C>,
    ) -> Result<Solution<R, C>, Failure<R, C>> {
        check_for_problem(&self.opts, problem).map_err(Failure::empty)?;
        let mut run = Run::new(problem)?;
        match self.integrate(system, problem, &mut run) {
            Ok(stop) => Ok(run.finish(stop)),
            Err(e) => Err(run.fail(e)),
        }
    }
}
