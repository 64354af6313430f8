//! Sensitivities of whole runs: the forward variational equations integrated with the state,
//! and the derivatives of outputs derived from a run (a value at a time, an event time, a
//! window maximum, a window mean).
//!
//! For `ẋ = f(t, x; p)` with `x = [q | q̇]`, the sensitivities `S = ∂x/∂p` obey
//!
//! ```text
//! Ṡ = (∂f/∂x) S + ∂f/∂p,   S(t₀) = ∂x₀/∂p,
//! ```
//!
//! whose second-order form is `d/dt ∂q/∂p = ∂q̇/∂p`, `d/dt ∂q̇/∂p = δq̈` with `δq̈` the derivative
//! of `q̈` along `(δq, δq̇, δp) = (∂q/∂pₖ, ∂q̇/∂pₖ, eₖ)` — for all `P` parameters in one
//! evaluation with a `P`-component dual number ([`acceleration_tangents`]). [`Sensitivities`]
//! is that system as one [`OdeSystem`] whose state is an `N × C` matrix, `C = 2(1 + P)`:
//! any integrator runs it, and the error control covers the sensitivities as it covers the
//! state.

pub use super::stiff::solve_rodas4;
use super::{acceleration_tangents, check_parameters, Parametric, Seeds};
use crate::integrate::{OdeSystem, Solution};
use crate::{DualScalar, Error};
use nalgebra::{Const, SMatrix, SVector, U1};
use num_dual::{Derivative, Dual64, DualVec};

/// A [`Parametric`] model with its forward sensitivities, as a first-order system on the
/// `N × C` state `[q | q̇ | ∂q/∂p₁ … ∂q/∂p_P | ∂q̇/∂p₁ … ∂q̇/∂p_P]`.
///
/// `C` must be `2(1 + P)`. Stable Rust cannot compute a const generic from others, so `C` is a
/// parameter of its own, checked where the type's constructor is instantiated (a wrong `C`
/// does not compile): this keeps the state a fixed-size matrix (no allocation in a step), and
/// every integrator, its error control, events, stop times and dense output apply unchanged.
///
/// ```
/// use lagrangian::integrate::{Dopri5, Options, Problem, Solver};
/// use lagrangian::sensitivity::{run::Sensitivities, Parametric};
/// use lagrangian::DualScalar;
/// use nalgebra::{vector, SVector};
/// /// ẍ = −k x (unit mass), p = (k,): x = cos(√k t), ∂x/∂k = −t sin(√k t)/(2√k).
/// struct Spring { k: f64 }
/// impl Parametric<1, 1> for Spring {
///     fn parameter_names(&self) -> [&'static str; 1] { ["k [N/m]"] }
///     fn parameters(&self) -> SVector<f64, 1> { vector![self.k] }
///     fn kinetic_energy_with<D: DualScalar>(&self, _p: &SVector<D, 1>, _t: D,
///         _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D { qd[0] * qd[0] * 0.5 }
///     fn potential_energy_with<D: DualScalar>(&self, p: &SVector<D, 1>, _t: D,
///         q: &SVector<D, 1>) -> D { q[0] * q[0] * p[0] * 0.5 }
/// }
/// let sys = Sensitivities::<_, 1, 1, 4>::new(&Spring { k: 4.0 })?;
/// let x0 = sys.state(&vector![1.0], &vector![0.0]);
/// let sol = Dopri5::new(Options::default().rtol(1e-11).atol(1e-13))?
///     .solve(&sys, &Problem::new(0.0, x0, 3.0)?)?;
/// let s = sys.split(&sol.final_state().unwrap());
/// assert!((s.dq_dp[(0, 0)] + 3.0 * 6.0_f64.sin() / 4.0).abs() < 1e-8);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Sensitivities<'a, M: ?Sized, const N: usize, const P: usize, const C: usize> {
    model: &'a M,
    p: SVector<f64, P>,
}

/// The parts of a state of [`Sensitivities`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensitivityState<const N: usize, const P: usize> {
    /// `q`.
    pub q: SVector<f64, N>,
    /// `q̇`.
    pub qd: SVector<f64, N>,
    /// `∂q/∂p`: entry `(i, k)` is `∂qᵢ/∂pₖ`.
    pub dq_dp: SMatrix<f64, N, P>,
    /// `∂q̇/∂p`.
    pub dqd_dp: SMatrix<f64, N, P>,
}

impl<'a, M, const N: usize, const P: usize, const C: usize> Sensitivities<'a, M, N, P, C>
where
    M: Parametric<N, P> + ?Sized,
{
    /// The sensitivities of `model` at its own parameters.
    ///
    /// # Errors
    /// As [`with_parameters`](Self::with_parameters).
    pub fn new(model: &'a M) -> Result<Self, Error> {
        Self::with_parameters(model, model.parameters())
    }

    /// The sensitivities of `model` at parameters `p`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first non-finite entry of `p`.
    pub fn with_parameters(model: &'a M, p: SVector<f64, P>) -> Result<Self, Error> {
        const { assert!(C == 2 * (1 + P), "Sensitivities: C must be 2(1 + P)") };
        check_parameters(model, &p)?;
        Ok(Self { model, p })
    }

    /// The parameters.
    pub fn parameters(&self) -> &SVector<f64, P> {
        &self.p
    }

    /// The model.
    pub fn model(&self) -> &'a M {
        self.model
    }

    /// The initial state with `∂x₀/∂p = 0` (initial conditions that do not depend on `p`).
    pub fn state(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, C> {
        self.state_with(q, qd, &SMatrix::zeros(), &SMatrix::zeros())
    }

    /// The initial state with given `∂q₀/∂p` and `∂q̇₀/∂p`.
    pub fn state_with(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        dq_dp: &SMatrix<f64, N, P>,
        dqd_dp: &SMatrix<f64, N, P>,
    ) -> SMatrix<f64, N, C> {
        let mut x = SMatrix::<f64, N, C>::zeros();
        x.set_column(0, q);
        x.set_column(1, qd);
        x.fixed_columns_mut::<P>(2).copy_from(dq_dp);
        x.fixed_columns_mut::<P>(2 + P).copy_from(dqd_dp);
        x
    }

    /// The parts of a state.
    pub fn split(&self, x: &SMatrix<f64, N, C>) -> SensitivityState<N, P> {
        SensitivityState {
            q: x.column(0).into_owned(),
            qd: x.column(1).into_owned(),
            dq_dp: x.fixed_columns::<P>(2).into_owned(),
            dqd_dp: x.fixed_columns::<P>(2 + P).into_owned(),
        }
    }

    /// `q̈` of the state part of `x`.
    ///
    /// # Errors
    /// As [`acceleration_tangents`].
    pub fn accelerations(&self, t: f64, x: &SMatrix<f64, N, C>) -> Result<SVector<f64, N>, Error> {
        let s = Seeds::<N, P, 0>::zeros();
        let q = x.column(0).into_owned();
        let qd = x.column(1).into_owned();
        Ok(acceleration_tangents(self.model, &self.p, t, &q, &qd, &s)?.0)
    }
}

impl<M, const N: usize, const P: usize, const C: usize> OdeSystem<N, C>
    for Sensitivities<'_, M, N, P, C>
where
    M: Parametric<N, P> + ?Sized,
{
    fn rhs(&self, t: f64, x: &SMatrix<f64, N, C>) -> Result<SMatrix<f64, N, C>, Error> {
        let seeds = Seeds::<N, P, P> {
            t: SMatrix::zeros(),
            q: x.fixed_columns::<P>(2).into_owned(),
            qd: x.fixed_columns::<P>(2 + P).into_owned(),
            p: SMatrix::identity(),
        };
        let q = x.column(0).into_owned();
        let qd = x.column(1).into_owned();
        let (qdd, d) = acceleration_tangents(self.model, &self.p, t, &q, &qd, &seeds)?;
        let mut f = SMatrix::<f64, N, C>::zeros();
        f.set_column(0, &qd);
        f.set_column(1, &qdd);
        f.fixed_columns_mut::<P>(2)
            .copy_from(&x.fixed_columns::<P>(2 + P));
        f.fixed_columns_mut::<P>(2 + P).copy_from(&d);
        Ok(f)
    }
}

/// A scalar output `y(t, q, q̇; p)` of a run (a force, a position, an event function), written
/// once generic over the scalar so that its derivatives come by AD.
pub trait Output<const N: usize, const P: usize> {
    /// `y` at one state.
    fn value<D: DualScalar>(
        &self,
        p: &SVector<D, P>,
        t: D,
        q: &SVector<D, N>,
        qd: &SVector<D, N>,
    ) -> D;
}

/// An output's value and its total derivative `dy/dp = ∂y/∂x · ∂x/∂p + ∂y/∂p` at one state of
/// a sensitivity run (one pass with a `P`-component dual number).
pub fn output_sensitivity<Y, M, const N: usize, const P: usize, const C: usize>(
    system: &Sensitivities<'_, M, N, P, C>,
    output: &Y,
    t: f64,
    x: &SMatrix<f64, N, C>,
) -> (f64, SVector<f64, P>)
where
    Y: Output<N, P> + ?Sized,
    M: Parametric<N, P> + ?Sized,
{
    type V<const P: usize> = DualVec<f64, Const<P>>;
    let s = system.split(x);
    let q = SVector::<V<P>, N>::from_fn(|i, _| {
        V::new(s.q[i], Derivative::some(s.dq_dp.row(i).transpose()))
    });
    let qd = SVector::<V<P>, N>::from_fn(|i, _| {
        V::new(s.qd[i], Derivative::some(s.dqd_dp.row(i).transpose()))
    });
    let p = SVector::<V<P>, P>::from_fn(|k, _| V::from_re(system.p[k]).derivative(k));
    let y = output.value(&p, V::from_re(t), &q, &qd);
    (y.re, y.eps.unwrap_generic(Const::<P>, U1))
}

/// `dy/dt` along the motion at one state: `∂y/∂t + ∂y/∂q · q̇ + ∂y/∂q̇ · q̈`.
///
/// # Errors
/// As [`acceleration_tangents`].
pub fn output_rate<Y, M, const N: usize, const P: usize, const C: usize>(
    system: &Sensitivities<'_, M, N, P, C>,
    output: &Y,
    t: f64,
    x: &SMatrix<f64, N, C>,
) -> Result<f64, Error>
where
    Y: Output<N, P> + ?Sized,
    M: Parametric<N, P> + ?Sized,
{
    let qdd = system.accelerations(t, x)?;
    let q = SVector::<Dual64, N>::from_fn(|i, _| Dual64::new(x[(i, 0)], x[(i, 1)]));
    let qd = SVector::<Dual64, N>::from_fn(|i, _| Dual64::new(x[(i, 1)], qdd[i]));
    let p = system.p.map(Dual64::from_re);
    Ok(output.value(&p, Dual64::new(t, 1.0), &q, &qd).eps)
}

/// The derivative of an event time `t*` (a zero of `g(t, x; p)`) by the implicit-function
/// theorem: `dt*/dp = −(∂g/∂x · ∂x/∂p + ∂g/∂p) / ġ`, `ġ` the rate of `g` along the motion at the
/// crossing (`x` the state of a sensitivity run at `t*`, e.g. an [`EventHit`](crate::integrate::EventHit)'s).
///
/// # Errors
/// [`Error::NonFinite`] if `ġ` is zero or too small against `g`'s derivatives for the crossing
/// time to be a differentiable function of `p` (a tangential crossing: `t*(p)` has a kink or
/// jumps there), and the errors of [`output_rate`].
pub fn event_time_sensitivity<G, M, const N: usize, const P: usize, const C: usize>(
    system: &Sensitivities<'_, M, N, P, C>,
    g: &G,
    t: f64,
    x: &SMatrix<f64, N, C>,
) -> Result<SVector<f64, P>, Error>
where
    G: Output<N, P> + ?Sized,
    M: Parametric<N, P> + ?Sized,
{
    let (_, dg_dp) = output_sensitivity(system, g, t, x);
    let rate = output_rate(system, g, t, x)?;
    let d = -dg_dp / rate;
    if rate == 0.0 || !d.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite {
            t,
            quantity: format!(
                "event time derivative: the event function's rate ġ = {rate:e} at the crossing \
                 (a tangential crossing; t* is not differentiable in p there)"
            ),
        });
    }
    Ok(d)
}

/// The largest value of an output over a window, where it is reached, and its derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowMaximum<const P: usize> {
    /// Where the maximum is reached.
    pub t: f64,
    /// `max y`.
    pub value: f64,
    /// `d(max y)/dp`: at an interior maximum `ẏ = 0`, so the move of its time does not enter
    /// (`dy/dp` at fixed `t`); at a window end the same formula holds for a fixed end.
    pub sensitivity: SVector<f64, P>,
    /// Whether the maximum is at an end of the window.
    pub at_end: bool,
    /// The next largest local maximum (or end value) in the window, if any: where it comes
    /// close to [`value`](Self::value), `max y` as a function of `p` has a kink (the two
    /// maxima swap), and its derivative is one-sided.
    pub runner_up: Option<f64>,
}

/// The maximum of `output` over `[a, b]` of a sensitivity run with dense output: `ẏ`
/// ([`output_rate`]) on a grid of `grid` intervals brackets every interior maximum, which is then
/// located by bisection on `ẏ` to 1e-13·(1 + |t|) (60 halvings at most); the derivative is
/// [`output_sensitivity`] there.
///
/// # Errors
/// [`Error::InvalidOption`] for an empty or non-finite window or `grid = 0`; the dense output's
/// errors outside the run's span; those of [`output_rate`].
pub fn window_maximum<Y, M, const N: usize, const P: usize, const C: usize>(
    system: &Sensitivities<'_, M, N, P, C>,
    output: &Y,
    solution: &Solution<N, C>,
    (a, b): (f64, f64),
    grid: usize,
) -> Result<WindowMaximum<P>, Error>
where
    Y: Output<N, P> + ?Sized,
    M: Parametric<N, P> + ?Sized,
{
    check_window(a, b, grid)?;
    let value_at = |t: f64| -> Result<f64, Error> {
        Ok(output_sensitivity(system, output, t, &solution.dense(t)?).0)
    };
    let rate_at =
        |t: f64| -> Result<f64, Error> { output_rate(system, output, t, &solution.dense(t)?) };
    // The best candidate (t, y, at an end) and the runner-up's value: both ends, then every
    // interior sign change + → − of ẏ.
    let (ya, yb) = (value_at(a)?, value_at(b)?);
    let mut best = if ya >= yb {
        (a, ya, true)
    } else {
        (b, yb, true)
    };
    let mut runner_up = Some(ya.min(yb));
    let h = (b - a) / grid as f64;
    let mut t0 = a;
    let mut r0 = rate_at(a)?;
    for i in 1..=grid {
        let t1 = if i == grid { b } else { a + h * i as f64 };
        let r1 = rate_at(t1)?;
        if r0 > 0.0 && r1 <= 0.0 {
            let (mut lo, mut hi) = (t0, t1);
            for _ in 0..60 {
                if hi - lo <= 1e-13 * (1.0 + lo.abs()) {
                    break;
                }
                let mid = 0.5 * (lo + hi);
                if rate_at(mid)? > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let tm = 0.5 * (lo + hi);
            let ym = value_at(tm)?;
            if ym > best.1 {
                runner_up = Some(best.1);
                best = (tm, ym, false);
            } else if runner_up.is_none_or(|r| ym > r) {
                runner_up = Some(ym);
            }
        }
        t0 = t1;
        r0 = r1;
    }
    let (t, value, at_end) = best;
    let x = solution.dense(t)?;
    let (_, sensitivity) = output_sensitivity(system, output, t, &x);
    Ok(WindowMaximum {
        t,
        value,
        sensitivity,
        at_end,
        runner_up,
    })
}

fn check_window(a: f64, b: f64, grid: usize) -> Result<(), Error> {
    if !a.is_finite() {
        return Err(Error::InvalidOption {
            name: "window start".into(),
            value: a,
            expected: "a finite time inside the run's span".into(),
        });
    }
    if !(b.is_finite() && b > a) {
        return Err(Error::InvalidOption {
            name: "window end".into(),
            value: b,
            expected: format!("a finite time after the window start {a}, inside the run's span"),
        });
    }
    if grid == 0 {
        return Err(Error::InvalidOption {
            name: "grid intervals".into(),
            value: 0.0,
            expected: "at least 1".into(),
        });
    }
    Ok(())
}

/// The mean of an output over `[a, b]` by composite Simpson's rule on `2·half_intervals`
/// intervals of the dense output, and its derivative: the same rule applied to `dy/dp`, which
/// is exactly the derivative of the discrete mean (the nodes do not depend on `p`).
///
/// # Errors
/// As [`window_maximum`].
pub fn window_mean<Y, M, const N: usize, const P: usize, const C: usize>(
    system: &Sensitivities<'_, M, N, P, C>,
    output: &Y,
    solution: &Solution<N, C>,
    (a, b): (f64, f64),
    half_intervals: usize,
) -> Result<(f64, SVector<f64, P>), Error>
where
    Y: Output<N, P> + ?Sized,
    M: Parametric<N, P> + ?Sized,
{
    check_window(a, b, half_intervals)?;
    let n = 2 * half_intervals;
    let h = (b - a) / n as f64;
    let (mut sum, mut dsum) = (0.0, SVector::<f64, P>::zeros());
    for i in 0..=n {
        let t = if i == n { b } else { a + h * i as f64 };
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let (y, dy) = output_sensitivity(system, output, t, &solution.dense(t)?);
        sum += w * y;
        dsum += dy * w;
    }
    let scale = h / 3.0 / (b - a);
    Ok((sum * scale, dsum * scale))
}
