//! Dormand–Prince 8(5,3) as in Hairer's `dop853.f` (Hairer, Nørsett & Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed., Springer 1993, section II.10 and appendix; dense output
//! section II.6).

// The coefficients are written with the digits `dop853.f` publishes them with (DP86CO); the
// literal is rounded to the nearest double either way.
#![allow(clippy::excessive_precision)]

use super::backward::{self, Reversed};
use super::dopri5::{
    Dopri5, StageFailure, MAX_STAGE_FAILURES, STAGE_FAILURE_SHRINK, STIFFNESS_CHECK_EVERY,
    STIFF_STEPS, UROUND,
};
use super::driver::{all_finite, check_for_problem, eval, eval_finite, fixed_grid_next, Run};
use super::options::Options;
use super::problem::Problem;
use super::solution::{Failure, Segment, Solution, Stats, StopReason};
use super::{OdeSystem, Solver};
use crate::Error;
use nalgebra::SMatrix;

// The tableau of dop853.f (DP86CO): nodes, the 8th-order weights B, the 3rd-order weights BHH
// (against B), the 5th-order error weights ER, and the stages.
const C2: f64 = 0.526001519587677318785587544488e-01;
const C3: f64 = 0.789002279381515978178381316732e-01;
const C4: f64 = 0.118350341907227396726757197510e+00;
const C5: f64 = 0.281649658092772603273242802490e+00;
const C6: f64 = 0.333333333333333333333333333333e+00;
const C7: f64 = 0.25e+00;
const C8: f64 = 0.307692307692307692307692307692e+00;
const C9: f64 = 0.651282051282051282051282051282e+00;
const C10: f64 = 0.6e+00;
const C11: f64 = 0.857142857142857142857142857142e+00;
const C14: f64 = 0.1e+00;
const C15: f64 = 0.2e+00;
const C16: f64 = 0.777777777777777777777777777778e+00;
const B1: f64 = 5.42937341165687622380535766363e-2;
const B6: f64 = 4.45031289275240888144113950566e0;
const B7: f64 = 1.89151789931450038304281599044e0;
const B8: f64 = -5.8012039600105847814672114227e0;
const B9: f64 = 3.1116436695781989440891606237e-1;
const B10: f64 = -1.52160949662516078556178806805e-1;
const B11: f64 = 2.01365400804030348374776537501e-1;
const B12: f64 = 4.47106157277725905176885569043e-2;
const BHH1: f64 = 0.244094488188976377952755905512e+00;
const BHH2: f64 = 0.733846688281611857341361741547e+00;
const BHH3: f64 = 0.220588235294117647058823529412e-01;
const ER1: f64 = 0.1312004499419488073250102996e-01;
const ER6: f64 = -0.1225156446376204440720569753e+01;
const ER7: f64 = -0.4957589496572501915214079952e+00;
const ER8: f64 = 0.1664377182454986536961530415e+01;
const ER9: f64 = -0.3503288487499736816886487290e+00;
const ER10: f64 = 0.3341791187130174790297318841e+00;
const ER11: f64 = 0.8192320648511571246570742613e-01;
const ER12: f64 = -0.2235530786388629525884427845e-01;
const A21: f64 = 5.26001519587677318785587544488e-2;
const A31: f64 = 1.97250569845378994544595329183e-2;
const A32: f64 = 5.91751709536136983633785987549e-2;
const A41: f64 = 2.95875854768068491816892993775e-2;
const A43: f64 = 8.87627564304205475450678981324e-2;
const A51: f64 = 2.41365134159266685502369798665e-1;
const A53: f64 = -8.84549479328286085344864962717e-1;
const A54: f64 = 9.24834003261792003115737966543e-1;
const A61: f64 = 3.7037037037037037037037037037e-2;
const A64: f64 = 1.70828608729473871279604482173e-1;
const A65: f64 = 1.25467687566822425016691814123e-1;
const A71: f64 = 3.7109375e-2;
const A74: f64 = 1.70252211019544039314978060272e-1;
const A75: f64 = 6.02165389804559606850219397283e-2;
const A76: f64 = -1.7578125e-2;
const A81: f64 = 3.70920001185047927108779319836e-2;
const A84: f64 = 1.70383925712239993810214054705e-1;
const A85: f64 = 1.07262030446373284651809199168e-1;
const A86: f64 = -1.53194377486244017527936158236e-2;
const A87: f64 = 8.27378916381402288758473766002e-3;
const A91: f64 = 6.24110958716075717114429577812e-1;
const A94: f64 = -3.36089262944694129406857109825e0;
const A95: f64 = -8.68219346841726006818189891453e-1;
const A96: f64 = 2.75920996994467083049415600797e1;
const A97: f64 = 2.01540675504778934086186788979e1;
const A98: f64 = -4.34898841810699588477366255144e1;
const A101: f64 = 4.77662536438264365890433908527e-1;
const A104: f64 = -2.48811461997166764192642586468e0;
const A105: f64 = -5.90290826836842996371446475743e-1;
const A106: f64 = 2.12300514481811942347288949897e1;
const A107: f64 = 1.52792336328824235832596922938e1;
const A108: f64 = -3.32882109689848629194453265587e1;
const A109: f64 = -2.03312017085086261358222928593e-2;
const A111: f64 = -9.3714243008598732571704021658e-1;
const A114: f64 = 5.18637242884406370830023853209e0;
const A115: f64 = 1.09143734899672957818500254654e0;
const A116: f64 = -8.14978701074692612513997267357e0;
const A117: f64 = -1.85200656599969598641566180701e1;
const A118: f64 = 2.27394870993505042818970056734e1;
const A119: f64 = 2.49360555267965238987089396762e0;
const A1110: f64 = -3.0467644718982195003823669022e0;
const A121: f64 = 2.27331014751653820792359768449e0;
const A124: f64 = -1.05344954667372501984066689879e1;
const A125: f64 = -2.00087205822486249909675718444e0;
const A126: f64 = -1.79589318631187989172765950534e1;
const A127: f64 = 2.79488845294199600508499808837e1;
const A128: f64 = -2.85899827713502369474065508674e0;
const A129: f64 = -8.87285693353062954433549289258e0;
const A1210: f64 = 1.23605671757943030647266201528e1;
const A1211: f64 = 6.43392746015763530355970484046e-1;
const A141: f64 = 5.61675022830479523392909219681e-2;
const A147: f64 = 2.53500210216624811088794765333e-1;
const A148: f64 = -2.46239037470802489917441475441e-1;
const A149: f64 = -1.24191423263816360469010140626e-1;
const A1410: f64 = 1.5329179827876569731206322685e-1;
const A1411: f64 = 8.20105229563468988491666602057e-3;
const A1412: f64 = 7.56789766054569976138603589584e-3;
const A1413: f64 = -8.298e-3;
const A151: f64 = 3.18346481635021405060768473261e-2;
const A156: f64 = 2.83009096723667755288322961402e-2;
const A157: f64 = 5.35419883074385676223797384372e-2;
const A158: f64 = -5.49237485713909884646569340306e-2;
const A1511: f64 = -1.08347328697249322858509316994e-4;
const A1512: f64 = 3.82571090835658412954920192323e-4;
const A1513: f64 = -3.40465008687404560802977114492e-4;
const A1514: f64 = 1.41312443674632500278074618366e-1;
const A161: f64 = -4.28896301583791923408573538692e-1;
const A166: f64 = -4.69762141536116384314449447206e0;
const A167: f64 = 7.68342119606259904184240953878e0;
const A168: f64 = 4.06898981839711007970213554331e0;
const A169: f64 = 3.56727187455281109270669543021e-1;
const A1613: f64 = -1.39902416515901462129418009734e-3;
const A1614: f64 = 2.9475147891527723389556272149e0;
const A1615: f64 = -9.15095847217987001081870187138e0;

/// The dense-output weights of `dop853.f` (`D41` … `D716`): row `j` gives `c(4+j)` of the
/// interpolant as `h·Σ dᵢ·kᵢ` over the stages 1, 6, 7, 8, 9, 10, 11, 12, 13 (the FSAL stage
/// at `t + h`), 14, 15, 16.
const D: [[f64; 12]; 4] = [
    [
        -0.84289382761090128651353491142e+01,
        0.56671495351937776962531783590e+00,
        -0.30689499459498916912797304727e+01,
        0.23846676565120698287728149680e+01,
        0.21170345824450282767155149946e+01,
        -0.87139158377797299206789907490e+00,
        0.22404374302607882758541771650e+01,
        0.63157877876946881815570249290e+00,
        -0.88990336451333310820698117400e-01,
        0.18148505520854727256656404962e+02,
        -0.91946323924783554000451984436e+01,
        -0.44360363875948939664310572000e+01,
    ],
    [
        0.10427508642579134603413151009e+02,
        0.24228349177525818288430175319e+03,
        0.16520045171727028198505394887e+03,
        -0.37454675472269020279518312152e+03,
        -0.22113666853125306036270938578e+02,
        0.77334326684722638389603898808e+01,
        -0.30674084731089398182061213626e+02,
        -0.93321305264302278729567221706e+01,
        0.15697238121770843886131091075e+02,
        -0.31139403219565177677282850411e+02,
        -0.93529243588444783865713862664e+01,
        0.35816841486394083752465898540e+02,
    ],
    [
        0.19985053242002433820987653617e+02,
        -0.38703730874935176555105901742e+03,
        -0.18917813819516756882830838328e+03,
        0.52780815920542364900561016686e+03,
        -0.11573902539959630126141871134e+02,
        0.68812326946963000169666922661e+01,
        -0.10006050966910838403183860980e+01,
        0.77771377980534432092869265740e+00,
        -0.27782057523535084065932004339e+01,
        -0.60196695231264120758267380846e+02,
        0.84320405506677161018159903784e+02,
        0.11992291136182789328035130030e+02,
    ],
    [
        -0.25693933462703749003312586129e+02,
        -0.15418974869023643374053993627e+03,
        -0.23152937917604549567536039109e+03,
        0.35763911791061412378285349910e+03,
        0.93405324183624310003907691704e+02,
        -0.37458323136451633156875139351e+02,
        0.10409964950896230045147246184e+03,
        0.29840293426660503123344363579e+02,
        -0.43533456590011143754432175058e+02,
        0.96324553959188282948394950600e+02,
        -0.39177261675615439165231486172e+02,
        -0.14972683625798562581422125276e+03,
    ],
];

/// `h·|λ|` above which dop853.f's stiffness test fires (the edge of the stability domain of
/// the 8th-order method along the negative real axis is near −6.1).
const STIFFNESS_THRESHOLD: f64 = 6.1;

/// One right-hand-side evaluation of a trial stage, or why it failed.
fn stage<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
    sys: &S,
    st: &mut Stats,
    t: f64,
    y: SMatrix<f64, R, C>,
) -> Result<SMatrix<f64, R, C>, StageFailure> {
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
    Ok(k)
}

/// Stages 1–12 of a trial step (`k[0]` is the first stage, `k[11]` the 12th, at `t + h`).
struct Stages<const R: usize, const C: usize> {
    k: [SMatrix<f64, R, C>; 12],
    /// The 8th-order solution at `t + h`.
    y1: SMatrix<f64, R, C>,
    /// The argument of stage 12 (also at `t + h`), for the stiffness test.
    y12: SMatrix<f64, R, C>,
}

/// The adaptive Dormand–Prince 8(5,3) method of Hairer's DOP853.
///
/// * Twelve stages per trial step, plus the first stage of the next step at `t + h` on
///   acceptance (FSAL): 11 right-hand-side evaluations per trial step and 1 per accepted step;
///   the 8th-order solution propagated.
/// * Error estimate of dop853.f combining the 5th-order estimate `err₅` and the 3rd-order one
///   `err₃`: `err = |h|·‖err₅‖² / sqrt(‖err₅‖² + 0.01·‖err₃‖²)` with the weighted RMS norm of
///   [`Dopri5`] (`skᵢ = atolᵢ + rtolᵢ·max(|xᵢ|, |x̃ᵢ|)`); a step is accepted when `err ≤ 1`.
///   It behaves like an 8th-order estimate where `err₃` dominates and stays robust (5th order)
///   where it does not.
/// * Initial step by HINIT with order 8.
/// * The controller of [`Dopri5`] with exponent `1/8 − 0.2β`. dop853.f's defaults differ from
///   dopri5.f's (step ratio in `[0.333, 6]`, `β = 0`): [`Dop853::default`] and
///   [`Dop853::default_options`] use them; [`Options::default`] is dopri5.f's.
/// * A failed trial stage (a non-finite stage state or derivative, or an error from the
///   right-hand side, including the FSAL stage and the three dense-output stages) rejects the
///   step as in [`Dopri5`]: `h ← 0.2·h`, at most 15 times between two accepted steps.
/// * Stiffness detection of dop853.f (`h·|λ| > 6.1` from the last two stages, every 1000
///   accepted steps, then at every step while it fires; 15 firings report
///   [`Stats::stiffness_detected_at`](super::Stats::stiffness_detected_at)).
/// * The 7th-order dense output of dop853.f (`CONTD8`), which needs three more evaluations per
///   step: made only when the problem asks for an interpolant (events, output times or dense
///   output).
///
/// Stop times, output times and events are handled by the driver shared with [`Dopri5`].
///
/// ```
/// use lagrangian::integrate::{Dop853, OdeSystem, Problem, Solver};
/// use nalgebra::{vector, SVector};
/// use lagrangian::Error;
///
/// struct Decay;
/// impl OdeSystem<1> for Decay {
///     fn rhs(&self, _t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
///         Ok(-x)
///     }
/// }
/// let solver = Dop853::new(Dop853::default_options().rtol(1e-12).atol(1e-14))?;
/// let sol = solver.solve(&Decay, &Problem::new(0.0, vector![1.0], 3.0)?)?;
/// let x_end = sol.x.last().map(|x| x[0]).unwrap_or(f64::NAN);
/// assert!((x_end - (-3.0_f64).exp()).abs() < 1e-12);
/// // 11 evaluations per trial step, 1 more per accepted one, 2 to start (f(t0) and HINIT).
/// let s = sol.stats;
/// assert_eq!(s.rhs_evals, 11 * (s.accepted + s.rejected) + s.accepted + 2);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Dop853 {
    opts: Options,
}

impl Default for Dop853 {
    /// Hairer's defaults of dop853.f ([`Dop853::default_options`]).
    fn default() -> Self {
        Dop853 {
            opts: Self::default_options(),
        }
    }
}

impl Dop853 {
    /// The method with these options.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] naming the first option that makes no sense (see [`Options`]).
    pub fn new(options: Options) -> Result<Self, Error> {
        options.validate()?;
        Ok(Dop853 { opts: options })
    }

    /// The defaults of dop853.f: [`Options::default`] (dopri5.f's) with the step ratio
    /// `h_new/h` in `[0.333, 6]` and `β = 0` (no PI stabilisation).
    ///
    /// ```
    /// use lagrangian::integrate::{Dop853, Options};
    /// assert_eq!(
    ///     Dop853::default_options(),
    ///     Options::default().step_ratio_bounds(0.333, 6.0).beta(0.0)
    /// );
    /// ```
    pub fn default_options() -> Options {
        Options::default().step_ratio_bounds(0.333, 6.0).beta(0.0)
    }

    /// The options in use.
    pub fn options(&self) -> &Options {
        &self.opts
    }

    fn integrate<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        &self,
        sys: &S,
        problem: &Problem<'_, R, C>,
        run: &mut Run<'_, '_, R, C>,
    ) -> Result<StopReason, Error> {
        let o = &self.opts;
        let expo1 = 0.125 - o.beta * 0.2;
        let (facc1, facc2) = (1.0 / o.fac1, 1.0 / o.fac2);
        let hmax = o.max_step.min(problem.t_end - problem.t0);
        let stops = &problem.stop_times;
        // The driver asks for an interpolant exactly then; the three extra stages are made
        // only for it.
        let wants_interpolant =
            !problem.events.is_empty() || problem.output_times.is_some() || problem.dense_output;
        let mut t = problem.t0;
        let mut x = problem.x0;
        let mut nstep = 0usize;
        let (mut stiff_in_a_row, mut not_stiff_in_a_row) = (0usize, 0usize);

        for k in 0..=stops.len() {
            let (target, at_stop) = match stops.get(k) {
                Some(&s) => (s, true),
                None => (problem.t_end, false),
            };
            let t_first = if k == 0 { t } else { t.next_up() };
            let mut k1 = eval_finite(sys, run.stats(), t_first, &x)?;
            let mut h = match (k, o.initial_step, o.fixed_step) {
                (_, _, Some(hf)) => hf,
                (0, Some(h0), None) => h0.min(hmax),
                _ => Dopri5::hinit(o, 8, sys, run, t, &x, &k1, hmax, target - t)?,
            };
            if o.fixed_step.is_none() {
                h = h.max(2.0 * t.abs() * UROUND / 0.1).min(hmax);
            }
            let mut facold: f64 = 1e-4;
            let mut reject = false;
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
                let t_c1 = if last && at_stop {
                    target.next_down()
                } else {
                    t_new
                };

                // Stages 2–12, then (for a step the error test accepts) the FSAL stage and the
                // dense-output stages: a failure of any of them rejects the step.
                let mut trial = || -> Result<_, StageFailure> {
                    let s = Self::stages(sys, run.stats(), t, &x, &k1, h_try, t_c1)?;
                    let err = if o.fixed_step.is_some() {
                        0.0
                    } else {
                        Self::error(o, &s, &x, h_try)
                    };
                    if err > 1.0 {
                        return Ok((s, err, None));
                    }
                    let k13 = stage(sys, run.stats(), t_c1, s.y1)?;
                    let dense = if wants_interpolant {
                        Some(Self::dense_stages(
                            sys,
                            run.stats(),
                            t,
                            &x,
                            &s.k,
                            &k13,
                            h_try,
                        )?)
                    } else {
                        None
                    };
                    Ok((s, err, Some((k13, dense))))
                };
                let (s, err, fsal) = match trial() {
                    Ok(r) => r,
                    Err(f) => {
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
                let fac11 = err.powf(expo1);
                let Some((k13, dense)) = fsal else {
                    // Rejected by the error test.
                    h = h_try / facc1.min(fac11 / o.safety);
                    reject = true;
                    run.stats().rejected += 1;
                    continue;
                };
                failure = None;
                failures = 0;
                let hnew = if o.fixed_step.is_some() {
                    h
                } else {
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
                // Stiffness test of dop853.f: k13 − k12 against y1 − y12, both at t + h.
                if run.stats().accepted.is_multiple_of(STIFFNESS_CHECK_EVERY) || stiff_in_a_row > 0
                {
                    let den = (s.y1 - s.y12).norm_squared();
                    let h_lambda = if den > 0.0 {
                        h_try * ((k13 - s.k[11]).norm_squared() / den).sqrt()
                    } else {
                        0.0
                    };
                    if h_lambda > STIFFNESS_THRESHOLD {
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
                let y1 = s.y1;
                let seg = || match dense {
                    Some(hi) => Self::segment(t, h_try, &x, &s, &k13, &hi),
                    // Not reached: the driver asks for an interpolant only when
                    // `wants_interpolant`; the cubic Hermite one is a safe answer anyway.
                    None => Segment::hermite(t, h_try, &x, &y1, &k1, &k13),
                };
                if let Some(i) = run.accept(seg, t_new, &y1)? {
                    return Ok(StopReason::Event(i));
                }
                t = t_new;
                x = y1;
                k1 = k13; // FSAL
                kfix += 1;
                h = hnew;
            }
        }
        Ok(StopReason::Finished)
    }

    /// dop853.f's error: `|h|·‖err₅‖² / sqrt(‖err₅‖² + 0.01·‖err₃‖²)` (∞ if not a number).
    fn error<const R: usize, const C: usize>(
        o: &Options,
        s: &Stages<R, C>,
        x: &SMatrix<f64, R, C>,
        h: f64,
    ) -> f64 {
        let k = &s.k;
        let bsum = (s.y1 - x) / h;
        let e3 = bsum - k[0] * BHH1 - k[8] * BHH2 - k[11] * BHH3;
        let e5 = k[0] * ER1
            + k[5] * ER6
            + k[6] * ER7
            + k[7] * ER8
            + k[8] * ER9
            + k[9] * ER10
            + k[10] * ER11
            + k[11] * ER12;
        let n5 = o.error_norm(&e5, x, &s.y1);
        let n3 = o.error_norm(&e3, x, &s.y1);
        let (n5, n3) = (n5 * n5, n3 * n3);
        let deno = n5 + 0.01 * n3;
        let deno = if deno > 0.0 { deno } else { 1.0 };
        let err = h.abs() * n5 / deno.sqrt();
        if err.is_nan() {
            f64::INFINITY
        } else {
            err
        }
    }

    /// Stages 2–12 of one step from `(t, x)` with first stage `k1`, or why one of them failed.
    #[allow(clippy::too_many_arguments)]
    fn stages<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        sys: &S,
        st: &mut Stats,
        t: f64,
        x: &SMatrix<f64, R, C>,
        k1: &SMatrix<f64, R, C>,
        h: f64,
        t_c1: f64,
    ) -> Result<Stages<R, C>, StageFailure> {
        let k1 = *k1;
        let k2 = stage(sys, st, t + C2 * h, x + k1 * (A21 * h))?;
        let k3 = stage(sys, st, t + C3 * h, x + (k1 * A31 + k2 * A32) * h)?;
        let k4 = stage(sys, st, t + C4 * h, x + (k1 * A41 + k3 * A43) * h)?;
        let k5 = stage(
            sys,
            st,
            t + C5 * h,
            x + (k1 * A51 + k3 * A53 + k4 * A54) * h,
        )?;
        let k6 = stage(
            sys,
            st,
            t + C6 * h,
            x + (k1 * A61 + k4 * A64 + k5 * A65) * h,
        )?;
        let k7 = stage(
            sys,
            st,
            t + C7 * h,
            x + (k1 * A71 + k4 * A74 + k5 * A75 + k6 * A76) * h,
        )?;
        let k8 = stage(
            sys,
            st,
            t + C8 * h,
            x + (k1 * A81 + k4 * A84 + k5 * A85 + k6 * A86 + k7 * A87) * h,
        )?;
        let k9 = stage(
            sys,
            st,
            t + C9 * h,
            x + (k1 * A91 + k4 * A94 + k5 * A95 + k6 * A96 + k7 * A97 + k8 * A98) * h,
        )?;
        let k10 = stage(
            sys,
            st,
            t + C10 * h,
            x + (k1 * A101 + k4 * A104 + k5 * A105 + k6 * A106 + k7 * A107 + k8 * A108 + k9 * A109)
                * h,
        )?;
        let k11 = stage(
            sys,
            st,
            t + C11 * h,
            x + (k1 * A111
                + k4 * A114
                + k5 * A115
                + k6 * A116
                + k7 * A117
                + k8 * A118
                + k9 * A119
                + k10 * A1110)
                * h,
        )?;
        let y12 = x
            + (k1 * A121
                + k4 * A124
                + k5 * A125
                + k6 * A126
                + k7 * A127
                + k8 * A128
                + k9 * A129
                + k10 * A1210
                + k11 * A1211)
                * h;
        let k12 = stage(sys, st, t_c1, y12)?;
        let bsum =
            k1 * B1 + k6 * B6 + k7 * B7 + k8 * B8 + k9 * B9 + k10 * B10 + k11 * B11 + k12 * B12;
        Ok(Stages {
            k: [k1, k2, k3, k4, k5, k6, k7, k8, k9, k10, k11, k12],
            y1: x + bsum * h,
            y12,
        })
    }

    /// Stages 14–16 of dop853.f, for the dense output (`k13` is the FSAL stage at `t + h`).
    fn dense_stages<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        sys: &S,
        st: &mut Stats,
        t: f64,
        x: &SMatrix<f64, R, C>,
        k: &[SMatrix<f64, R, C>; 12],
        k13: &SMatrix<f64, R, C>,
        h: f64,
    ) -> Result<[SMatrix<f64, R, C>; 3], StageFailure> {
        let [k1, _, _, _, _, k6, k7, k8, k9, k10, k11, k12] = k;
        let k14 = stage(
            sys,
            st,
            t + C14 * h,
            x + (k1 * A141
                + k7 * A147
                + k8 * A148
                + k9 * A149
                + k10 * A1410
                + k11 * A1411
                + k12 * A1412
                + k13 * A1413)
                * h,
        )?;
        let k15 = stage(
            sys,
            st,
            t + C15 * h,
            x + (k1 * A151
                + k6 * A156
                + k7 * A157
                + k8 * A158
                + k11 * A1511
                + k12 * A1512
                + k13 * A1513
                + k14 * A1514)
                * h,
        )?;
        let k16 = stage(
            sys,
            st,
            t + C16 * h,
            x + (k1 * A161
                + k6 * A166
                + k7 * A167
                + k8 * A168
                + k9 * A169
                + k13 * A1613
                + k14 * A1614
                + k15 * A1615)
                * h,
        )?;
        Ok([k14, k15, k16])
    }

    /// The `CONTD8` interpolant of an accepted step.
    fn segment<const R: usize, const C: usize>(
        t: f64,
        h: f64,
        x: &SMatrix<f64, R, C>,
        s: &Stages<R, C>,
        k13: &SMatrix<f64, R, C>,
        hi: &[SMatrix<f64, R, C>; 3],
    ) -> Segment<R, C> {
        let k = &s.k;
        let ks = [
            &k[0], &k[5], &k[6], &k[7], &k[8], &k[9], &k[10], &k[11], k13, &hi[0], &hi[1], &hi[2],
        ];
        let d = |row: &[f64; 12]| {
            ks.iter()
                .zip(row)
                .fold(SMatrix::<f64, R, C>::zeros(), |acc, (ki, di)| {
                    acc + *ki * *di
                })
                * h
        };
        let ydiff = s.y1 - x;
        let bspl = k[0] * h - ydiff;
        Segment {
            t0: t,
            h,
            c: [*x, ydiff, bspl, ydiff - k13 * h - bspl, d(&D[0])],
            hi: Some([d(&D[1]), d(&D[2]), d(&D[3])]),
        }
    }
}

impl Solver for Dop853 {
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

impl Dop853 {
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
