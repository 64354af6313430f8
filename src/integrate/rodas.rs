//! Rodas4: the L-stable Rosenbrock method of order 4(3) of Hairer & Wanner's `rodas.f`
//! (*Solving Ordinary Differential Equations II*, 2nd ed., Springer 1996, sections IV.7 and VI.3).
//!
//! The coefficients, the error estimate, the step-size controller (with Gustafsson's predictive
//! variant) and the dense output follow `rodas.f` (version of October 28, 1996), `ROCOE` with
//! `METH = 1`, as distributed by Hairer (read from the copy in siconos/siconos,
//! `Numerics/src/hairer/rodas.f`). See [`docs/integrators.md`].
//!
//! [`docs/integrators.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/integrators.md

use super::backward::{self, negate_times};
use super::driver::{all_finite, check_for_problem, fixed_grid_next, Run};
use super::options::Options;
use super::problem::Problem;
use super::solution::{Failure, Segment, Solution, Stats, StopReason};
use super::{OdeSystem, SecondOrder, Solver};
use crate::linear::state_jacobian;
use crate::{Error, Lagrangian};
use nalgebra::{SMatrix, SVector};

// `ROCOE`, METH = 1, of rodas.f: stage times c, the coefficients a (stage arguments), c/h
// (couplings of the stage equations), γ, d (time-derivative terms) and the dense output.
const C2: f64 = 0.386;
const C3: f64 = 0.21;
const C4: f64 = 0.63;
const D1: f64 = 0.25;
const D2: f64 = -0.1043;
const D3: f64 = 0.1035;
const D4: f64 = -0.036_200_000_000_000_23;
const A21: f64 = 1.544;
const A31: f64 = 0.946_678_528_081_582_6;
const A32: f64 = 0.255_701_169_898_328_4;
const A41: f64 = 3.314_825_187_068_521;
const A42: f64 = 2.896_124_015_972_201;
const A43: f64 = 0.998_641_913_997_781_7;
const A51: f64 = 1.221_224_509_226_641;
const A52: f64 = 6.019_134_481_288_629;
const A53: f64 = 12.537_083_329_320_87;
const A54: f64 = -0.687_886_036_105_895;
const C21: f64 = -5.6688;
const C31: f64 = -2.430_093_356_833_875;
const C32: f64 = -0.206_359_915_709_191_5;
const C41: f64 = -0.107_352_905_815_137_5;
const C42: f64 = -9.594_562_251_023_355;
const C43: f64 = -20.470_286_148_096_16;
const C51: f64 = 7.496_443_313_967_647;
const C52: f64 = -10.246_804_314_643_52;
const C53: f64 = -33.999_903_528_199_05;
const C54: f64 = 11.708_908_932_061_6;
const C61: f64 = 8.083_246_795_921_522;
const C62: f64 = -7.981_132_988_064_893;
const C63: f64 = -31.521_594_328_743_71;
const C64: f64 = 16.319_305_431_231_36;
const C65: f64 = -6.058_818_238_834_054;
const GAMMA: f64 = 0.25;
const D21: f64 = 10.126_235_083_445_86;
const D22: f64 = -7.487_995_877_610_167;
const D23: f64 = -34.800_918_615_557_47;
const D24: f64 = -7.992_771_707_568_823;
const D25: f64 = 1.025_137_723_295_662;
const D31: f64 = -0.676_280_339_280_125_3;
const D32: f64 = 6.087_714_651_680_015;
const D33: f64 = 16.430_843_208_924_78;
const D34: f64 = 24.767_225_114_183_86;
const D35: f64 = -6.594_389_125_716_872;

/// The rounding unit of rodas.f (`WORK(1)` default): it scales the finite-difference increments
/// and bounds the step size (`0.1·|h| ≤ |t|·UROUND` is a step-size underflow).
const UROUND: f64 = 1e-16;

/// Consecutive singular iteration matrices after which the run ends (`NSING` of rodas.f).
const MAX_SINGULAR: usize = 5;

/// Consecutive failed trial steps (an error or a non-finite value from the right-hand side in a
/// stage), each halving the step, after which the run ends with that failure: 2⁻³⁰ ≈ 1e-9 of the
/// step that first failed.
const MAX_STAGE_FAILURES: usize = 30;

/// A first-order system `ẋ = f(t, x)` (column-vector state) that also supplies `∂f/∂x`, and
/// `∂f/∂t` when `f` depends on `t`, for [`Rodas4::solve_with_jacobian`].
///
/// A Rosenbrock method builds its stages on the exact Jacobian: with an approximate one it loses
/// its order (it is not a W-method). A wrong `time_derivative` does the same for a
/// non-autonomous `f`: **override it whenever `f` depends on `t`** (the default, zero, is exact
/// only for autonomous systems; `tests/integrate_stiff.rs` measures the order falling from 4 to
/// about 2 without it). Without a Jacobian of your own, wrap the system in
/// [`FiniteDifferenceJacobian`], or call [`Solver::solve`], which does the same.
///
/// ```
/// use lagrangian::integrate::{OdeJacobian, OdeSystem, Problem, Rodas4};
/// use nalgebra::{matrix, vector, SMatrix, SVector};
/// use lagrangian::Error;
///
/// /// x' = −1000 (x − cos t): stiff, and non-autonomous.
/// struct Relax;
/// impl OdeSystem<1> for Relax {
///     fn rhs(&self, t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
///         Ok(vector![-1000.0 * (x[0] - t.cos())])
///     }
/// }
/// impl OdeJacobian<1> for Relax {
///     fn jacobian(&self, _t: f64, _x: &SVector<f64, 1>) -> Result<SMatrix<f64, 1, 1>, Error> {
///         Ok(matrix![-1000.0])
///     }
///     fn time_derivative(&self, t: f64, _x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
///         Ok(vector![-1000.0 * t.sin()])
///     }
/// }
/// let sol = Rodas4::default().solve_with_jacobian(&Relax, &Problem::new(0.0, vector![1.0], 10.0)?)?;
/// // After the transient (e^(−1000 t)) x = (λ² cos t + λ sin t)/(1 + λ²), λ = 1000.
/// let (l, t) = (1000.0_f64, 10.0_f64);
/// let exact = (l * l * t.cos() + l * t.sin()) / (1.0 + l * l);
/// let x_end = sol.final_state().map_or(f64::NAN, |x| x[0]);
/// assert!((x_end - exact).abs() < 1e-5);
/// // 327 steps; an explicit method is held to h < 3.3/1000 s, i.e. > 3000 steps.
/// assert!(sol.stats.accepted < 1000);
/// # Ok::<(), lagrangian::Error>(())
/// ```
pub trait OdeJacobian<const R: usize>: OdeSystem<R> {
    /// `∂f/∂x` at `(t, x)`: entry `(i, j)` is `∂fᵢ/∂xⱼ`.
    ///
    /// # Errors
    /// Whatever the model cannot evaluate; the run ends with it unchanged.
    fn jacobian(&self, t: f64, x: &SVector<f64, R>) -> Result<SMatrix<f64, R, R>, Error>;

    /// `∂f/∂t` at `(t, x)`. The default, zero, is right only for an autonomous system.
    ///
    /// # Errors
    /// Whatever the model cannot evaluate; the run ends with it unchanged.
    fn time_derivative(&self, _t: f64, _x: &SVector<f64, R>) -> Result<SVector<f64, R>, Error> {
        Ok(SVector::zeros())
    }

    /// How many evaluations of [`rhs`](OdeSystem::rhs) one call of
    /// [`jacobian`](Self::jacobian) followed by one of [`time_derivative`](Self::time_derivative)
    /// makes, so that [`Stats::rhs_evals`] counts them: 0 (the default) for analytic derivatives.
    fn rhs_evals_per_jacobian(&self) -> usize {
        0
    }
}

impl<T: OdeJacobian<R> + ?Sized, const R: usize> OdeJacobian<R> for &T {
    fn jacobian(&self, t: f64, x: &SVector<f64, R>) -> Result<SMatrix<f64, R, R>, Error> {
        (**self).jacobian(t, x)
    }
    fn time_derivative(&self, t: f64, x: &SVector<f64, R>) -> Result<SVector<f64, R>, Error> {
        (**self).time_derivative(t, x)
    }
    fn rhs_evals_per_jacobian(&self) -> usize {
        (**self).rhs_evals_per_jacobian()
    }
}

/// A plain [`OdeSystem`] with its Jacobian and time derivative by forward differences, as in
/// Hairer's `rodas.f` (`IJAC = 0`, `IDFX = 0`): column `j` of `∂f/∂x` is
/// `(f(t, x + δⱼeⱼ) − f(t, x))/δⱼ` with `δⱼ = sqrt(1e-16 · max(1e-5, |xⱼ|))`, and
/// `∂f/∂t ≈ (f(t + δ, x) − f(t, x))/δ` with `δ = sqrt(1e-16 · max(1e-5, |t|))`. (Unlike rodas.f,
/// the increment actually used is `(xⱼ + δⱼ) − xⱼ` as rounded, which removes the rounding of the
/// increment from the quotient.)
///
/// The differences are accurate to about 1e-8 relative, which costs a Rosenbrock method nothing
/// visible at tolerances above ~1e-8. Cost per Jacobian: `R + 1` evaluations, plus 2 for the
/// time derivative unless [`autonomous`](Self::autonomous) is set ([`Solver::solve`] of
/// [`Rodas4`] reuses the step's `f(t, x)` and needs `R + 1` in all). Every one of them is
/// counted in [`Stats::rhs_evals`].
///
/// The time difference looks `δ ≈ 1e-8·sqrt(|t|)` ahead: a step that starts closer than that
/// to a discontinuity in `t` sees a wrong `∂f/∂t`. Declare such times as stop times (the step
/// then ends at the discontinuity and the next one starts after it), or supply `∂f/∂t` yourself.
///
/// ```
/// use lagrangian::integrate::{FiniteDifferenceJacobian, OdeJacobian, OdeSystem};
/// use nalgebra::{vector, SVector};
/// use lagrangian::Error;
/// struct Quadratic;
/// impl OdeSystem<2> for Quadratic {
///     fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
///         Ok(vector![x[0] * x[1], -x[0] * x[0]])
///     }
/// }
/// let fd = FiniteDifferenceJacobian::new(Quadratic).autonomous(true);
/// let j = fd.jacobian(0.0, &vector![2.0, 3.0])?;
/// assert!((j[(0, 0)] - 3.0).abs() < 1e-6 && (j[(1, 0)] + 4.0).abs() < 1e-6);
/// assert_eq!(fd.rhs_evals_per_jacobian(), 3);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiniteDifferenceJacobian<S> {
    system: S,
    autonomous: bool,
}

impl<S> FiniteDifferenceJacobian<S> {
    /// Wraps a system; its time derivative is differenced too (see
    /// [`autonomous`](Self::autonomous)).
    pub fn new(system: S) -> Self {
        FiniteDifferenceJacobian {
            system,
            autonomous: false,
        }
    }

    /// Declares `f` independent of `t` (rodas.f's `IFCN = 0`): the time derivative is then zero
    /// and costs nothing.
    pub fn autonomous(mut self, autonomous: bool) -> Self {
        self.autonomous = autonomous;
        self
    }

    /// The wrapped system.
    pub fn system(&self) -> &S {
        &self.system
    }
}

impl<S: OdeSystem<R>, const R: usize> OdeSystem<R> for FiniteDifferenceJacobian<S> {
    fn rhs(&self, t: f64, x: &SVector<f64, R>) -> Result<SVector<f64, R>, Error> {
        self.system.rhs(t, x)
    }
}

impl<S: OdeSystem<R>, const R: usize> OdeJacobian<R> for FiniteDifferenceJacobian<S> {
    fn jacobian(&self, t: f64, x: &SVector<f64, R>) -> Result<SMatrix<f64, R, R>, Error> {
        let f0 = self.system.rhs(t, x)?;
        difference_jacobian(&self.system, t, x, &f0)
    }

    fn time_derivative(&self, t: f64, x: &SVector<f64, R>) -> Result<SVector<f64, R>, Error> {
        if self.autonomous {
            return Ok(SVector::zeros());
        }
        let f0 = self.system.rhs(t, x)?;
        difference_time_derivative(&self.system, t, x, &f0)
    }

    fn rhs_evals_per_jacobian(&self) -> usize {
        R + 1 + if self.autonomous { 0 } else { 2 }
    }
}

/// `∂f/∂x` by forward differences from `f0 = f(t, x)`: `R` evaluations. Written for any `C` so
/// that [`Solver::solve`] can call it; meaningful for `C = 1` only (checked by the caller).
fn difference_jacobian<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
    sys: &S,
    t: f64,
    x: &SMatrix<f64, R, C>,
    f0: &SMatrix<f64, R, C>,
) -> Result<SMatrix<f64, R, R>, Error> {
    let mut jac = SMatrix::<f64, R, R>::zeros();
    let mut xp = *x;
    for j in 0..R {
        let xj = x[(j, 0)];
        let delta = (UROUND * xj.abs().max(1e-5)).sqrt();
        xp[(j, 0)] = xj + delta;
        let step = xp[(j, 0)] - xj;
        let f1 = sys.rhs(t, &xp)?;
        xp[(j, 0)] = xj;
        for i in 0..R {
            jac[(i, j)] = (f1[(i, 0)] - f0[(i, 0)]) / step;
        }
    }
    Ok(jac)
}

/// `∂f/∂t` by a forward difference from `f0 = f(t, x)`: one evaluation.
fn difference_time_derivative<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
    sys: &S,
    t: f64,
    x: &SMatrix<f64, R, C>,
    f0: &SMatrix<f64, R, C>,
) -> Result<SMatrix<f64, R, C>, Error> {
    let delta = (UROUND * t.abs().max(1e-5)).sqrt();
    let t1 = t + delta;
    let f1 = sys.rhs(t1, x)?;
    Ok((f1 - f0) / (t1 - t))
}

/// Where a run gets `∂f/∂x` and `∂f/∂t`: the system's own ([`OdeJacobian`]), differences, or
/// the AD path of a [`Lagrangian`] (its `[q | q̇]` state, with the block structure).
pub(crate) trait Derivatives<const R: usize, const C: usize> {
    /// How `∂f/∂x` is held, and how the stage equations are solved with it.
    type Jacobian: StepJacobian<R, C>;
    fn rhs(&self, t: f64, x: &SMatrix<f64, R, C>) -> Result<SMatrix<f64, R, C>, Error>;
    /// Both derivatives at `(t, x)`, given `f0 = f(t, x)`; counts any extra evaluations.
    fn derivatives(
        &self,
        t: f64,
        x: &SMatrix<f64, R, C>,
        f0: &SMatrix<f64, R, C>,
        stats: &mut Stats,
    ) -> Result<(Self::Jacobian, SMatrix<f64, R, C>), Error>;
    /// [`OdeSystem::project`] of the system.
    fn project(&self, t: f64, x: &mut SMatrix<f64, R, C>) -> Result<bool, Error>;
}

/// A Jacobian `J = ∂f/∂x` as a step uses it: `J·v` (for the initial step), and the
/// factorisation of the iteration matrix `E = I/(h·γ) − J` with its solves.
pub(crate) trait StepJacobian<const R: usize, const C: usize> {
    /// The factored iteration matrix of one step size.
    type Factored;
    fn is_finite(&self) -> bool;
    fn times(&self, v: &SMatrix<f64, R, C>) -> SMatrix<f64, R, C>;
    /// `E = I/(h·γ) − J` factored; `None` if it is singular or not finite.
    fn factor(&self, h: f64) -> Option<Self::Factored>;
    /// `E⁻¹·rhs`.
    fn solve(factored: &Self::Factored, rhs: SMatrix<f64, R, C>) -> SMatrix<f64, R, C>;
    /// `−J`, the Jacobian of `−f` (a backward run's right-hand side in `s = −t`).
    fn negated(self) -> Self;
}

/// A dense `R × R` Jacobian acting on each column of the state (only `C = 1` reaches a run).
impl<const R: usize, const C: usize> StepJacobian<R, C> for SMatrix<f64, R, R> {
    type Factored = StageMatrix<R>;
    fn is_finite(&self) -> bool {
        all_finite(self)
    }
    fn times(&self, v: &SMatrix<f64, R, C>) -> SMatrix<f64, R, C> {
        self * v
    }
    fn factor(&self, h: f64) -> Option<StageMatrix<R>> {
        StageMatrix::factor(self, h)
    }
    fn solve(factored: &StageMatrix<R>, rhs: SMatrix<f64, R, C>) -> SMatrix<f64, R, C> {
        factored.solve(rhs)
    }
    fn negated(self) -> Self {
        -self
    }
}

/// The Jacobian of a second-order system `q̇ = v`, `v̇ = a(t, q, v)` with the state `[q | v]`
/// (column 0 = `q`, column 1 = `v`): `J·[δq | δv] = [δv | J_q·δq + J_v·δv]`. The stage
/// equations `E·[u | w] = [r₁ | r₂]` reduce to one `N × N` system (see [`StageMatrix`]):
/// `(αI − J_v − J_q/α)·w = r₂ + J_q·r₁/α`, `u = (r₁ + w)/α`, with `α = 1/(h·γ)`. (Solving for
/// `u` first, `w = α·u − r₁`, cancels: at small `h` it loses `log₁₀(α)` digits of `w`; the
/// unit test `second_order_reduction_equals_the_dense_solve` saw 5e-11 against 1e-15.)
///
/// With `sign = σ = −1` it is `−J` (a backward run integrates `−f` in `s = −t`):
/// `J = σ·[[0, I], [J_q, J_v]]`, and the same reduction reads
/// `(αI − σJ_v − J_q/α)·w = r₂ + σJ_q·r₁/α`, `u = (r₁ + σw)/α`.
pub(crate) struct SecondOrderJacobian<const N: usize> {
    /// `J_q = ∂a/∂q`.
    pub(crate) wrt_q: SMatrix<f64, N, N>,
    /// `J_v = ∂a/∂v`.
    pub(crate) wrt_v: SMatrix<f64, N, N>,
    /// `σ = ±1`, the sign of the whole Jacobian.
    pub(crate) sign: f64,
}

/// The reduced iteration matrix `αI − J_v − J_q/α` factored, with `α` and `J_q` for the
/// right-hand side and the back substitution.
pub(crate) struct SecondOrderFactored<const N: usize> {
    reduced: StageMatrix<N>,
    alpha: f64,
    wrt_q: SMatrix<f64, N, N>,
    sign: f64,
}

impl<const N: usize> StepJacobian<N, 2> for SecondOrderJacobian<N> {
    type Factored = SecondOrderFactored<N>;
    fn is_finite(&self) -> bool {
        all_finite(&self.wrt_q) && all_finite(&self.wrt_v)
    }
    fn times(&self, v: &SMatrix<f64, N, 2>) -> SMatrix<f64, N, 2> {
        let (dq, dv) = (v.column(0), v.column(1));
        let mut out = SMatrix::<f64, N, 2>::zeros();
        out.set_column(0, &(dv * self.sign));
        out.set_column(1, &((self.wrt_q * dq + self.wrt_v * dv) * self.sign));
        out
    }
    fn factor(&self, h: f64) -> Option<SecondOrderFactored<N>> {
        let alpha = 1.0 / (h * GAMMA);
        let mut a = -self.wrt_v * self.sign - self.wrt_q / alpha;
        for i in 0..N {
            a[(i, i)] += alpha;
        }
        Some(SecondOrderFactored {
            reduced: StageMatrix::factor_matrix(a)?,
            alpha,
            wrt_q: self.wrt_q,
            sign: self.sign,
        })
    }
    fn solve(f: &SecondOrderFactored<N>, rhs: SMatrix<f64, N, 2>) -> SMatrix<f64, N, 2> {
        let (r1, r2) = (rhs.column(0), rhs.column(1));
        let w = f.reduced.solve(r2 + f.wrt_q * r1 * (f.sign / f.alpha));
        let u = (r1 + w * f.sign) / f.alpha;
        let mut out = SMatrix::<f64, N, 2>::zeros();
        out.set_column(0, &u);
        out.set_column(1, &w);
        out
    }
    fn negated(mut self) -> Self {
        self.sign = -self.sign;
        self
    }
}

/// A [`Lagrangian`] as the second-order system of [`SecondOrder`], with the exact `∂q̈/∂q`,
/// `∂q̈/∂q̇` and `∂q̈/∂t` of [`linear::state_jacobian`](crate::linear::state_jacobian).
struct Lagrange<'s, 'm, L: ?Sized, const N: usize>(&'s SecondOrder<'m, L, N>);

impl<L: Lagrangian<N> + ?Sized, const N: usize> Derivatives<N, 2> for Lagrange<'_, '_, L, N> {
    type Jacobian = SecondOrderJacobian<N>;
    fn rhs(&self, t: f64, x: &SMatrix<f64, N, 2>) -> Result<SMatrix<f64, N, 2>, Error> {
        self.0.rhs(t, x)
    }
    fn project(&self, t: f64, x: &mut SMatrix<f64, N, 2>) -> Result<bool, Error> {
        self.0.project(t, x)
    }
    fn derivatives(
        &self,
        t: f64,
        x: &SMatrix<f64, N, 2>,
        _f0: &SMatrix<f64, N, 2>,
        _stats: &mut Stats,
    ) -> Result<(SecondOrderJacobian<N>, SMatrix<f64, N, 2>), Error> {
        let q: SVector<f64, N> = x.column(0).into_owned();
        let v: SVector<f64, N> = x.column(1).into_owned();
        let jac = state_jacobian(self.0.model(), t, &q, &v)?;
        let mut ft = SMatrix::<f64, N, 2>::zeros();
        ft.set_column(1, &jac.wrt_t);
        Ok((
            SecondOrderJacobian {
                wrt_q: jac.wrt_q,
                wrt_v: jac.wrt_qd,
                sign: 1.0,
            },
            ft,
        ))
    }
}

/// The derivatives of `−f(−s, x)`, a backward run in `s = −t`: `−J(−s, x)` and `+∂f/∂t(−s, x)`.
struct ReversedDerivatives<'s, D>(&'s D);

impl<D: Derivatives<R, C>, const R: usize, const C: usize> Derivatives<R, C>
    for ReversedDerivatives<'_, D>
{
    type Jacobian = D::Jacobian;
    fn rhs(&self, s: f64, x: &SMatrix<f64, R, C>) -> Result<SMatrix<f64, R, C>, Error> {
        match self.0.rhs(-s, x) {
            Ok(f) => Ok(-f),
            Err(e) => Err(negate_times(e)),
        }
    }
    fn project(&self, s: f64, x: &mut SMatrix<f64, R, C>) -> Result<bool, Error> {
        self.0.project(-s, x).map_err(negate_times)
    }
    fn derivatives(
        &self,
        s: f64,
        x: &SMatrix<f64, R, C>,
        f0: &SMatrix<f64, R, C>,
        stats: &mut Stats,
    ) -> Result<(D::Jacobian, SMatrix<f64, R, C>), Error> {
        match self.0.derivatives(-s, x, &(-f0), stats) {
            Ok((jac, ft)) => Ok((jac.negated(), ft)),
            Err(e) => Err(negate_times(e)),
        }
    }
}

struct Exact<'s, S: ?Sized>(&'s S);

impl<S: OdeJacobian<R> + ?Sized, const R: usize> Derivatives<R, 1> for Exact<'_, S> {
    type Jacobian = SMatrix<f64, R, R>;
    fn rhs(&self, t: f64, x: &SVector<f64, R>) -> Result<SVector<f64, R>, Error> {
        self.0.rhs(t, x)
    }
    fn project(&self, t: f64, x: &mut SVector<f64, R>) -> Result<bool, Error> {
        self.0.project(t, x)
    }
    fn derivatives(
        &self,
        t: f64,
        x: &SVector<f64, R>,
        _f0: &SVector<f64, R>,
        stats: &mut Stats,
    ) -> Result<(SMatrix<f64, R, R>, SVector<f64, R>), Error> {
        stats.rhs_evals += self.0.rhs_evals_per_jacobian();
        Ok((self.0.jacobian(t, x)?, self.0.time_derivative(t, x)?))
    }
}

struct Differences<'s, S: ?Sized>(&'s S);

impl<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize> Derivatives<R, C>
    for Differences<'_, S>
{
    type Jacobian = SMatrix<f64, R, R>;
    fn rhs(&self, t: f64, x: &SMatrix<f64, R, C>) -> Result<SMatrix<f64, R, C>, Error> {
        self.0.rhs(t, x)
    }
    fn project(&self, t: f64, x: &mut SMatrix<f64, R, C>) -> Result<bool, Error> {
        self.0.project(t, x)
    }
    fn derivatives(
        &self,
        t: f64,
        x: &SMatrix<f64, R, C>,
        f0: &SMatrix<f64, R, C>,
        stats: &mut Stats,
    ) -> Result<(SMatrix<f64, R, R>, SMatrix<f64, R, C>), Error> {
        stats.rhs_evals += R + 1;
        Ok((
            difference_jacobian(self.0, t, x, f0)?,
            difference_time_derivative(self.0, t, x, f0)?,
        ))
    }
}

/// The iteration matrix `E = I/(h·γ) − J` of one step, LU-factored once (partial pivoting,
/// on the stack, no allocation) and used for all six stages, and for every retry of the step only after a new
/// factorisation (the matrix depends on `h`; `J` is kept).
///
/// This is the one place where the linear algebra of the method lives: each stage solves
/// `E·kᵢ = rᵢ` with `rᵢ = f(Yᵢ) + Σⱼ (cᵢⱼ/h)·kⱼ + h·dᵢ·∂f/∂t`.
///
/// **Second-order systems.** For a state `x = [q; v]` (`N` coordinates and `N` velocities) with
/// `q̇ = v`, `v̇ = a(t, q, v)`, the Jacobian has the structure `J = [[0, I], [J_q, J_v]]`
/// (`J_q = ∂a/∂q`, `J_v = ∂a/∂v`, from the AD path) and, with `α = 1/(h·γ)`,
///
/// ```text
/// E = [[ αI,  −I       ],     E·[u; w] = [r₁; r₂]   ⇔   (αI − J_v − J_q/α)·w = r₂ + J_q·r₁/α
///      [ −J_q, αI − J_v ]]                               u = (r₁ + w)/α
/// ```
///
/// so one `N × N` factorisation of `αI − J_v − J_q/α` replaces the `2N × 2N` one (Hairer's
/// `M1 = M2 = N` option of rodas.f does the same); `SecondOrderJacobian` implements it.
pub(crate) struct StageMatrix<const R: usize> {
    /// `L` (unit diagonal, below) and `U` (on and above the diagonal) of `P·E = L·U`.
    lu: SMatrix<f64, R, R>,
    /// Row interchanges: at elimination step `k`, rows `k` and `pivot[k]` were swapped.
    pivot: [usize; R],
}

impl<const R: usize> StageMatrix<R> {
    /// Factors `I/(h·γ) − J` by Gaussian elimination with partial pivoting (`DEC` of Hairer's
    /// decsol.f; nalgebra's `LU` needs a type-level dimension that a const generic `R` is not).
    /// `None` if it is singular or not finite.
    fn factor(jac: &SMatrix<f64, R, R>, h: f64) -> Option<Self> {
        let alpha = 1.0 / (h * GAMMA);
        let mut a = -jac;
        for i in 0..R {
            a[(i, i)] += alpha;
        }
        Self::factor_matrix(a)
    }

    /// Factors `a` itself (for the reduced matrix of a second-order system).
    fn factor_matrix(mut a: SMatrix<f64, R, R>) -> Option<Self> {
        let mut pivot = [0usize; R];
        for k in 0..R {
            let mut p = k;
            for i in k + 1..R {
                if a[(i, k)].abs() > a[(p, k)].abs() {
                    p = i;
                }
            }
            pivot[k] = p;
            let d = a[(p, k)];
            if d == 0.0 || !d.is_finite() {
                return None;
            }
            if p != k {
                a.swap_rows(p, k);
            }
            for i in k + 1..R {
                a[(i, k)] /= d;
            }
            for j in k + 1..R {
                let akj = a[(k, j)];
                if akj != 0.0 {
                    for i in k + 1..R {
                        a[(i, j)] -= a[(i, k)] * akj;
                    }
                }
            }
        }
        Some(StageMatrix { lu: a, pivot })
    }

    /// `E⁻¹·rhs` (column by column for `C > 1`, which only `C = 1` callers reach).
    fn solve<const C: usize>(&self, rhs: SMatrix<f64, R, C>) -> SMatrix<f64, R, C> {
        let mut b = rhs;
        let a = &self.lu;
        for c in 0..C {
            // The interchanges swapped whole rows (L included, as LAPACK's getrf), so they all
            // apply to b first.
            for k in 0..R {
                let p = self.pivot[k];
                if p != k {
                    b.swap((k, c), (p, c));
                }
            }
            for k in 0..R {
                let bk = b[(k, c)];
                for i in k + 1..R {
                    b[(i, c)] -= a[(i, k)] * bk;
                }
            }
            for k in (0..R).rev() {
                b[(k, c)] /= a[(k, k)];
                let bk = b[(k, c)];
                for i in 0..k {
                    b[(i, c)] -= a[(i, k)] * bk;
                }
            }
        }
        b
    }
}

/// One attempted step's result.
enum Attempt<const R: usize, const C: usize> {
    /// The iteration matrix is singular at this `h`.
    Singular,
    /// A stage failed: the right-hand side returned this error, or a non-finite value.
    StageFailed(Error),
    /// All six stages went through.
    Done {
        /// The 4th-order solution at `t + h`.
        y1: SMatrix<f64, R, C>,
        /// The last stage, the difference of the 4th- and 3rd-order solutions.
        err: SMatrix<f64, R, C>,
        /// The two dense-output coefficients of `CONTRO`.
        dense: [SMatrix<f64, R, C>; 2],
    },
}

/// The L-stable Rosenbrock method RODAS of Hairer & Wanner (order 4, embedded order 3, six
/// stages, stiffly accurate), with the exact Jacobian.
///
/// * **Method.** Each step factors `E = I/(hγ) − ∂f/∂x` once (γ = 1/4) and solves six linear
///   systems with it, evaluating `f` five times (plus once at the step's start, with the
///   Jacobian); no Newton iteration. The 4th-order solution is propagated; the last stage is
///   the difference from the embedded 3rd-order one and serves as the error estimate. Both are
///   stiffly accurate (`R(∞) = 0`: L-stable), and the method also fulfils the conditions for
///   index-1 DAEs.
/// * **Error norm** as [`Dopri5`](super::Dopri5): `sqrt(mean((eᵢ/skᵢ)²))`,
///   `skᵢ = atolᵢ + rtolᵢ·max(|xᵢ|, |x̃ᵢ|)`; accepted when ≤ 1.
/// * **Controller** of rodas.f: `h_new = h / clamp(err^(1/4)/safe, 1/max, 1/min)` with the
///   step-ratio bounds `[min, max]` and `safe` from [`Options`]; on acceptance, Gustafsson's
///   predictive controller `fac = (h_acc/h)·(err²/err_acc)^(1/4)/safe` takes over when it asks
///   for a smaller step. After a rejection the next accepted step may not grow. The Jacobian is
///   computed once per accepted point and kept through rejections. [`Options::beta`] is unused.
/// * **Failures in a trial step** (an `Err` or a non-finite value from `f` in a stage, or a
///   singular `E`) halve `h` and retry, up to 30 times in a row (5 for a singular `E`; rodas.f
///   allows 5 per run) before the run ends with that failure. An error of `f` at an accepted state (the
///   start of a step), or of the Jacobian, ends the run at once: a smaller step cannot help.
/// * **Dense output** of order 3 (`CONTRO` of rodas.f). The error estimate does not control
///   it: on very stiff problems whose step values are slaved to a slow solution the steps can
///   grow far beyond what the cubic interpolant resolves ([`docs/integrators.md`] measures it on
///   Prothero–Robinson); bound [`Options::max_step`] where output times or events between steps
///   matter.
/// * **Initial step**: [`Options::initial_step`], else `min(100·h₀, (0.01/max(‖f‖, ‖f′‖))^(1/4),
///   h_max)` with `h₀ = 0.01·‖x‖/‖f‖` and `f′ = J·f + ∂f/∂t` (the HINIT estimate of dopri5.f
///   with the exact second derivative and the method's order; no extra evaluations), at `t0`
///   and after every stop time.
///
/// Stop times, output times and events work as for the other methods (the shared driver).
/// [`Options::fixed_step`] runs every step with the given size and no error control (for
/// convergence studies).
///
/// **Jacobians.** [`solve_with_jacobian`](Self::solve_with_jacobian) uses the system's own
/// ([`OdeJacobian`]); [`Solver::solve`] works on any [`OdeSystem`] with finite differences
/// ([`FiniteDifferenceJacobian`]'s formula, `R + 1` extra evaluations per step). Both need a
/// column-vector state (`C = 1`); [`Solver::solve`] refuses others with
/// [`Error::InvalidOption`]. A [`Lagrangian`] goes through
/// [`Solver::solve_second_order`] or [`Solver::solve_lagrangian`], with the
/// exact Jacobian of its equations of motion and one `N × N` factorisation per step.
///
/// **Counts** ([`Stats`]): `rhs_evals` (every evaluation, finite differences included),
/// `jacobian_evals` (one per accepted step, rodas.f's `NJAC`), `factorizations` (`NDEC`),
/// `linear_solves` (`NSOL`, six per step). rodas.f's `NFCN` leaves out the differencing
/// evaluations; with an analytic Jacobian both agree: `rhs_evals = jacobian_evals + 5·steps`.
///
/// ```
/// use lagrangian::integrate::{Problem, Rodas4, Solver, OdeSystem};
/// use nalgebra::{vector, SVector};
/// use lagrangian::Error;
///
/// /// Robertson's chemical kinetics (stiff, eigenvalues down to −1e4).
/// struct Robertson;
/// impl OdeSystem<3> for Robertson {
///     fn rhs(&self, _t: f64, y: &SVector<f64, 3>) -> Result<SVector<f64, 3>, Error> {
///         let (a, b, c) = (0.04 * y[0], 1e4 * y[1] * y[2], 3e7 * y[1] * y[1]);
///         Ok(vector![-a + b, a - b - c, c])
///     }
/// }
/// let solver = Rodas4::new(Rodas4::default_options().rtol(1e-6).atol(1e-10))?;
/// let sol = solver.solve(&Robertson, &Problem::new(0.0, vector![1.0, 0.0, 0.0], 40.0)?)?;
/// let y = sol.final_state().unwrap_or_default();
/// assert!((y.sum() - 1.0).abs() < 1e-12); // every stage conserves y1 + y2 + y3
/// assert!((y[0] - 0.7158).abs() < 1e-3);  // the value usually quoted for t = 40
/// assert!(sol.stats.accepted < 100);      // Dopri5: ~35 000 steps (tests/integrate_stiff.rs)
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// [`docs/integrators.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/integrators.md
#[derive(Debug, Clone, PartialEq)]
pub struct Rodas4 {
    opts: Options,
}

impl Default for Rodas4 {
    /// rodas.f's defaults: [`Rodas4::default_options`].
    fn default() -> Self {
        Rodas4 {
            opts: Self::default_options(),
        }
    }
}

impl Rodas4 {
    /// The method with these options (see [`Options`]; `beta` is unused). Note that
    /// `Options::default()` allows the step to grow tenfold per step, as dopri5.f;
    /// rodas.f allows sixfold: start from [`default_options`](Self::default_options) to get
    /// rodas.f's controller.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] naming the first option that makes no sense.
    pub fn new(options: Options) -> Result<Self, Error> {
        options.validate()?;
        Ok(Rodas4 { opts: options })
    }

    /// rodas.f's defaults: `rtol = atol = 1e-6`, at most 100 000 steps, step ratio
    /// `h_new/h ∈ [0.2, 6]`, safety factor 0.9.
    pub fn default_options() -> Options {
        Options::default().step_ratio_bounds(0.2, 6.0)
    }

    /// The options in use.
    pub fn options(&self) -> &Options {
        &self.opts
    }

    /// Integrates `system` over `problem` with the system's own Jacobian and time derivative.
    ///
    /// # Errors
    /// A [`Failure`] with the partial trajectory, as [`Solver::solve`].
    pub fn solve_with_jacobian<S: OdeJacobian<R> + ?Sized, const R: usize>(
        &self,
        system: &S,
        problem: &Problem<'_, R, 1>,
    ) -> Result<Solution<R, 1>, Failure<R, 1>> {
        self.run(&Exact(system), problem)
    }

    /// A run on any source of derivatives (also the forward sensitivities' augmented
    /// Jacobian, `crate::sensitivity::run`).
    pub(crate) fn run<D: Derivatives<R, C>, const R: usize, const C: usize>(
        &self,
        derivs: &D,
        problem: &Problem<'_, R, C>,
    ) -> Result<Solution<R, C>, Failure<R, C>> {
        if problem.is_backward() {
            return backward::solve(problem, |p| {
                self.run_forward(&ReversedDerivatives(derivs), p)
            });
        }
        self.run_forward(derivs, problem)
    }

    /// [`run`](Self::run) for a forward problem.
    fn run_forward<D: Derivatives<R, C>, const R: usize, const C: usize>(
        &self,
        derivs: &D,
        problem: &Problem<'_, R, C>,
    ) -> Result<Solution<R, C>, Failure<R, C>> {
        check_for_problem(&self.opts, problem).map_err(Failure::empty)?;
        let mut run = Run::new(problem)?;
        match self.integrate(derivs, problem, &mut run) {
            Ok(stop) => Ok(run.finish(stop)),
            Err(e) => Err(run.fail(e)),
        }
    }

    /// The first step at `(t, x)` from `f`, `J` and `∂f/∂t` (see the type's documentation).
    #[allow(clippy::too_many_arguments)]
    fn initial_step<const R: usize, const C: usize>(
        &self,
        x: &SMatrix<f64, R, C>,
        f0: &SMatrix<f64, R, C>,
        jac: &impl StepJacobian<R, C>,
        ft: &SMatrix<f64, R, C>,
        hmax: f64,
        limit: f64,
    ) -> f64 {
        let o = &self.opts;
        let second = jac.times(f0) + ft;
        let (mut dnf, mut dny, mut d2) = (0.0, 0.0, 0.0);
        for (i, ((xi, fi), si)) in x.iter().zip(f0.iter()).zip(second.iter()).enumerate() {
            let sk = o.atol.get(i) + o.rtol.get(i) * xi.abs();
            if sk > 0.0 {
                dnf += (fi / sk).powi(2);
                dny += (xi / sk).powi(2);
                d2 += (si / sk).powi(2);
            }
        }
        let n = (R * C).max(1) as f64;
        let (dnf, dny, d2) = ((dnf / n).sqrt(), (dny / n).sqrt(), (d2 / n).sqrt());
        let h0 = if dnf <= 1e-5 || dny <= 1e-5 {
            1e-6
        } else {
            0.01 * dny / dnf
        };
        let der = dnf.max(d2);
        let h1 = if der <= 1e-15 || !der.is_finite() {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / der).powf(0.25)
        };
        let h = (100.0 * h0).min(h1).min(hmax).min(limit);
        if h.is_finite() && h > 0.0 {
            h
        } else {
            1e-6_f64.min(limit)
        }
    }

    fn integrate<D: Derivatives<R, C>, const R: usize, const C: usize>(
        &self,
        derivs: &D,
        problem: &Problem<'_, R, C>,
        run: &mut Run<'_, '_, R, C>,
    ) -> Result<StopReason, Error> {
        let o = &self.opts;
        let (fac_small, fac_large) = (1.0 / o.fac1, 1.0 / o.fac2);
        let hmax = o.max_step.min(problem.t_end - problem.t0);
        let stops = &problem.stop_times;
        let mut t = problem.t0;
        let mut x = problem.x0;
        let mut nstep = 0usize;

        for k in 0..=stops.len() {
            let (target, at_stop) = match stops.get(k) {
                Some(&s) => (s, true),
                None => (problem.t_end, false),
            };
            let seg_start = t;
            let mut kfix = 0usize;
            let mut h = match (k, o.initial_step, o.fixed_step) {
                (_, _, Some(hf)) => hf,
                (0, Some(h0), None) => h0.min(hmax),
                _ => f64::NAN, // chosen at the first point, from the derivatives there
            };
            // Gustafsson's predictive controller: the last accepted step and its error.
            let mut history: Option<(f64, f64)> = None;
            let mut reject = false;

            while t < target {
                // A fresh accepted point: f, ∂f/∂x and ∂f/∂t there. A step that starts on a
                // stop time sees its right limit.
                let te = if k > 0 && t == seg_start {
                    t.next_up()
                } else {
                    t
                };
                run.stats().rhs_evals += 1;
                let f0 = derivs.rhs(te, &x)?;
                if !all_finite(&f0) {
                    return Err(Error::NonFinite {
                        t: te,
                        quantity: "right-hand side f(t, x) at an accepted state".into(),
                    });
                }
                let (jac, ft) = derivs.derivatives(te, &x, &f0, run.stats())?;
                run.stats().jacobian_evals += 1;
                if !jac.is_finite() {
                    return Err(Error::NonFinite {
                        t: te,
                        quantity: "Jacobian ∂f/∂x".into(),
                    });
                }
                if !all_finite(&ft) {
                    return Err(Error::NonFinite {
                        t: te,
                        quantity: "time derivative ∂f/∂t".into(),
                    });
                }
                if h.is_nan() {
                    h = self.initial_step(&x, &f0, &jac, &ft, hmax, target - t);
                }
                let (mut singular, mut failures) = (0usize, 0usize);
                let mut pending: Option<Error> = None;

                // Attempts from this point until one is accepted.
                loop {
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
                        // As rodas.f: a step that would leave less than 0.01 % of h is
                        // stretched to the target.
                        let floor = (t.abs() * UROUND).max(f64::MIN_POSITIVE);
                        if t + 1.0001 * h >= target {
                            (target - t, target, true)
                        } else if !h.is_nan() && 0.1 * h <= floor && target - t <= 100.0 * floor {
                            // What is left to the target is itself within ten of the smallest
                            // steps t can resolve (a restart a few ulp before t_end, t = 1e12):
                            // a step straight to it, rather than an underflow (its error test
                            // still judges it).
                            (target - t, target, true)
                        } else if h.is_nan() || 0.1 * h <= floor {
                            return Err(pending.unwrap_or(Error::StepSizeUnderflow { t, h }));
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
                    let attempt =
                        self.attempt(derivs, run.stats(), t, te, &x, &f0, &jac, &ft, h_try, t_c1);
                    match attempt {
                        Attempt::Singular | Attempt::StageFailed(_) if o.fixed_step.is_some() => {
                            return Err(match attempt {
                                Attempt::StageFailed(e) => e,
                                _ => singular_error(t, h_try),
                            });
                        }
                        Attempt::Singular => {
                            singular += 1;
                            run.stats().rejected += 1;
                            if singular >= MAX_SINGULAR {
                                return Err(singular_error(t, h_try));
                            }
                            h = 0.5 * h_try;
                            reject = true;
                        }
                        Attempt::StageFailed(e) => {
                            failures += 1;
                            run.stats().rejected += 1;
                            if failures >= MAX_STAGE_FAILURES {
                                return Err(e);
                            }
                            pending = Some(e);
                            h = 0.5 * h_try;
                            reject = true;
                        }
                        Attempt::Done { y1, err, dense } => {
                            let err = if o.fixed_step.is_some() {
                                0.0
                            } else {
                                o.error_norm(&err, &x, &y1)
                            };
                            let mut fac = (err.powf(0.25) / o.safety).clamp(fac_large, fac_small);
                            let mut hnew = h_try / fac;
                            if err <= 1.0 {
                                if let Some((h_acc, err_acc)) = history {
                                    let gus = (h_acc / h_try) * (err * err / err_acc).powf(0.25)
                                        / o.safety;
                                    fac = fac.max(gus.clamp(fac_large, fac_small));
                                    hnew = h_try / fac;
                                }
                                history = Some((h_try, err.max(1e-2)));
                                hnew = hnew.min(hmax);
                                if reject {
                                    hnew = hnew.min(h_try);
                                }
                                run.stats().accepted += 1;
                                // A constrained model moves the state back onto its manifold.
                                let mut y1 = y1;
                                derivs.project(t_new, &mut y1)?;
                                let [c2, c3] = dense;
                                let seg = || Segment {
                                    t0: t,
                                    h: h_try,
                                    c: [x, y1 - x, c2, c3, SMatrix::zeros()],
                                    hi: None,
                                };
                                if let Some(i) = run.accept(seg, t_new, &y1)? {
                                    return Ok(StopReason::Event(i));
                                }
                                t = t_new;
                                x = y1;
                                kfix += 1;
                                h = if o.fixed_step.is_some() { h_try } else { hnew };
                                reject = false;
                                break;
                            }
                            h = hnew;
                            reject = true;
                            run.stats().rejected += 1;
                        }
                    }
                }
            }
        }
        Ok(StopReason::Finished)
    }

    /// The six stages of one step of size `h` from `(t, x)` (`te`: the time of the first stage,
    /// `t` or its right limit after a stop time; `t_c1`: the time of the stages at `c = 1`).
    #[allow(clippy::too_many_arguments)]
    fn attempt<D: Derivatives<R, C>, const R: usize, const C: usize>(
        &self,
        derivs: &D,
        stats: &mut Stats,
        t: f64,
        te: f64,
        x: &SMatrix<f64, R, C>,
        f0: &SMatrix<f64, R, C>,
        jac: &D::Jacobian,
        ft: &SMatrix<f64, R, C>,
        h: f64,
        t_c1: f64,
    ) -> Attempt<R, C> {
        let Some(e) = jac.factor(h) else {
            return Attempt::Singular;
        };
        stats.factorizations += 1;
        macro_rules! eval {
            ($tt:expr, $y:expr) => {{
                let (tt, y) = ($tt, $y);
                if !all_finite(&y) {
                    return Attempt::StageFailed(Error::NonFinite {
                        t: tt,
                        quantity: "stage state (the step size is too large or the solution \
                                   blows up)"
                            .into(),
                    });
                }
                stats.rhs_evals += 1;
                match derivs.rhs(tt, &y) {
                    Ok(f) if all_finite(&f) => f,
                    Ok(_) => {
                        return Attempt::StageFailed(Error::NonFinite {
                            t: tt,
                            quantity: "right-hand side f(t, x) in a stage".into(),
                        })
                    }
                    Err(err) => return Attempt::StageFailed(err),
                }
            }};
        }
        macro_rules! solve {
            ($r:expr) => {{
                stats.linear_solves += 1;
                D::Jacobian::solve(&e, $r)
            }};
        }
        // Stage times strictly after a stop time the step starts on.
        let at = |c: f64| (t + c * h).max(te);
        let hc = |c: f64| c / h;

        let k1 = solve!(f0 + ft * (h * D1));
        let f = eval!(at(C2), x + k1 * A21);
        let k2 = solve!(f + ft * (h * D2) + k1 * hc(C21));
        let f = eval!(at(C3), x + k1 * A31 + k2 * A32);
        let k3 = solve!(f + ft * (h * D3) + k1 * hc(C31) + k2 * hc(C32));
        let f = eval!(at(C4), x + k1 * A41 + k2 * A42 + k3 * A43);
        let k4 = solve!(f + ft * (h * D4) + k1 * hc(C41) + k2 * hc(C42) + k3 * hc(C43));
        let y5 = x + k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54;
        let f = eval!(t_c1, y5);
        let k5 = solve!(f + k1 * hc(C51) + k2 * hc(C52) + k3 * hc(C53) + k4 * hc(C54));
        // The embedded (3rd-order) solution; the last stage corrects it to 4th order.
        let embedded = y5 + k5;
        let f = eval!(t_c1, embedded);
        let k6 =
            solve!(f + k1 * hc(C61) + k2 * hc(C62) + k3 * hc(C63) + k4 * hc(C64) + k5 * hc(C65));
        let y1 = embedded + k6;
        if !all_finite(&y1) || !all_finite(&k6) {
            return Attempt::StageFailed(Error::NonFinite {
                t: t_c1,
                quantity: "new state (the step size is too large or the solution blows up)".into(),
            });
        }
        let d2 = k1 * D21 + k2 * D22 + k3 * D23 + k4 * D24 + k5 * D25;
        let d3 = k1 * D31 + k2 * D32 + k3 * D33 + k4 * D34 + k5 * D35;
        Attempt::Done {
            y1,
            err: k6,
            dense: [d2, d3],
        }
    }
}

fn singular_error(t: f64, h: f64) -> Error {
    Error::NonFinite {
        t,
        quantity: format!(
            "solution of the stage equations (the iteration matrix I/(h·γ) − ∂f/∂x is singular \
             at {MAX_SINGULAR} step sizes in a row, down to h = {h:e})"
        ),
    }
}

impl Solver for Rodas4 {
    /// Integrates with finite-difference derivatives (the formula of
    /// [`FiniteDifferenceJacobian`], `R + 1` evaluations per step beyond rodas.f's count). Use
    /// [`Rodas4::solve_with_jacobian`] for a system that supplies its own.
    ///
    /// # Errors
    /// As [`Solver::solve`]; a state with `C ≠ 1` columns is refused with
    /// [`Error::InvalidOption`] (an empty trajectory).
    fn solve<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize>(
        &self,
        system: &S,
        problem: &Problem<'_, R, C>,
    ) -> Result<Solution<R, C>, Failure<R, C>> {
        if C != 1 {
            return Err(Failure::empty(Error::invalid_option(
                "state columns",
                C as f64,
                "1: Rodas4::solve integrates column-vector states SVector<f64, R>; for the \
                 [q | q̇] state of a Lagrangian use Solver::solve_second_order or \
                 solve_lagrangian, which use its exact Jacobian",
            )));
        }
        self.run(&Differences(system), problem)
    }

    /// Rodas4: integrates a [`Lagrangian`] as the second-order system [`SecondOrder`] over `problem`
    /// (stop times, output times, events), with the exact Jacobian of its equations of motion
    /// from the AD path ([`linear::state_jacobian`](crate::linear::state_jacobian): `∂q̈/∂q`,
    /// `∂q̈/∂q̇`, `∂q̈/∂t`) and the block structure of `[q̇, q̈]`: each step factors one `N × N`
    /// matrix `αI − ∂q̈/∂q̇ − (∂q̈/∂q)/α` (`α = 1/(h·γ)`), not the `2N × 2N` iteration matrix.
    /// [`Solver::solve_lagrangian`] does the same without stop times or events; the models'
    /// `simulate_with` go through this method, so a `Rodas4` runs them with their exact Jacobian.
    ///
    /// At a kink of a non-smooth drive (a relief valve reached, a brake's ramp) the Jacobian is
    /// the one-sided derivative of the branch the state is on; declare the instants of switched
    /// profiles as stop times, as for the explicit methods.
    ///
    /// ```
    /// use lagrangian::integrate::{second_order_state, Problem, Rodas4, SecondOrder, Solver};
    /// use nalgebra::{vector, SVector};
    /// use lagrangian::{DualScalar, Lagrangian};
    ///
    /// /// A mass on a stiff, heavily damped spring: eigenvalues −1 and −1e6 per second.
    /// struct Stiff;
    /// impl Lagrangian<1> for Stiff {
    ///     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
    ///         v[0] * v[0] * 0.5
    ///     }
    ///     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
    ///         q[0] * q[0] * 0.5e6
    ///     }
    ///     fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
    ///         v[0] * v[0] * (0.5 * 1_000_001.0)
    ///     }
    /// }
    /// let problem = Problem::new(0.0, second_order_state(&vector![1.0], &vector![-1.0]), 10.0)?;
    /// let sol = Rodas4::default().solve_second_order(&SecondOrder::new(&Stiff), &problem)?;
    /// let q = sol.final_state().unwrap_or_default()[(0, 0)];
    /// assert!((q - (-10.0_f64).exp()).abs() < 1e-6); // q = e^(−t) on the slow mode
    /// assert!(sol.stats.accepted < 200); // an explicit method needs h < 3e-6: > 3 million steps
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// A [`Failure`] with the partial trajectory, as [`Solver::solve`]; an error of the model's
    /// derivatives at an accepted state (a mass matrix that is not positive definite, a
    /// non-finite energy) ends the run there.
    fn solve_second_order<L: Lagrangian<N> + ?Sized, const N: usize>(
        &self,
        system: &SecondOrder<'_, L, N>,
        problem: &Problem<'_, N, 2>,
    ) -> Result<Solution<N, 2>, Failure<N, 2>> {
        self.run(&Lagrange(system), problem)
    }

    /// Integrates a [`Lagrangian`] with its exact Jacobian: as
    /// [`solve_second_order`](Solver::solve_second_order) without stop times, output times or events.
    fn solve_lagrangian<L: Lagrangian<N> + ?Sized, const N: usize>(
        &self,
        model: &L,
        t0: f64,
        q0: &SVector<f64, N>,
        qd0: &SVector<f64, N>,
        t_end: f64,
    ) -> Result<Solution<N, 2>, Failure<N, 2>> {
        let problem = Problem::new(t0, super::second_order_state(q0, qd0), t_end)
            .map_err(Failure::empty)?
            .dense_output(true);
        self.solve_second_order(&SecondOrder::new(model), &problem)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A matrix that needs row interchanges (a zero leading entry), against its known inverse
    /// action: `E·solve(b) = b` to rounding.
    #[test]
    fn stage_matrix_solves_with_pivoting() {
        // E = I/(hγ) − J with h = 4 (1/(hγ) = 1): choose J so that E has E[0,0] = 0.
        let e = SMatrix::<f64, 3, 3>::new(0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 4.0, -1.0, 3.0);
        let jac = SMatrix::<f64, 3, 3>::identity() - e;
        let m = StageMatrix::factor(&jac, 4.0).expect("E is regular (det = −11)");
        let b = SVector::<f64, 3>::new(1.0, -2.0, 0.5);
        let x = m.solve(b);
        assert!((e * x - b).abs().max() < 1e-14, "{:?}", e * x - b);
        // Two right-hand sides at once (column by column).
        let bb = SMatrix::<f64, 3, 2>::from_columns(&[b, b * 3.0]);
        let xx = m.solve(bb);
        assert!((e * xx - bb).abs().max() < 1e-13);
    }

    /// The reduced `N × N` solve of a second-order system against the dense `2N × 2N` one:
    /// the same `E·[u | w] = [r₁ | r₂]` with `E = I/(hγ) − [[0, I], [J_q, J_v]]` built and
    /// factored in full (state read column by column: `x = [q; v]`). Also `J·v` both ways.
    #[test]
    fn second_order_reduction_equals_the_dense_solve() {
        const N: usize = 3;
        let wrt_q = SMatrix::<f64, N, N>::new(-4e4, 3.0, 0.5, 2.0, -9e5, 1.0, -0.3, 7.0, -2.5);
        let wrt_v = SMatrix::<f64, N, N>::new(-30.0, 0.2, 0.0, 1.5, -2e3, 0.4, 0.0, -0.6, -0.01);
        let jac = SecondOrderJacobian {
            wrt_q,
            wrt_v,
            sign: 1.0,
        };
        let mut dense = SMatrix::<f64, 6, 6>::zeros();
        for i in 0..N {
            dense[(i, N + i)] = 1.0;
            for j in 0..N {
                dense[(N + i, j)] = wrt_q[(i, j)];
                dense[(N + i, N + j)] = wrt_v[(i, j)];
            }
        }
        let r = SMatrix::<f64, N, 2>::new(1.0, -2.0, 0.5, 3.0, -0.25, 4.0);
        let flat = |m: &SMatrix<f64, N, 2>| SVector::<f64, 6>::from_iterator(m.iter().copied());
        for h in [1e-6, 1e-3, 0.1, 10.0] {
            let factored = jac.factor(h).expect("regular");
            let reduced = <SecondOrderJacobian<N> as StepJacobian<N, 2>>::solve(&factored, r);
            let full = StageMatrix::factor(&dense, h)
                .expect("regular")
                .solve(flat(&r));
            let scale = full.abs().max();
            let diff = (flat(&reduced) - full).abs().max() / scale;
            assert!(diff < 1e-12, "h = {h}: relative difference {diff:e}");
        }
        let times = flat(&jac.times(&r)) - dense * flat(&r);
        assert!(times.abs().max() < 1e-9, "{times:?}");
        // Singular exactly when the dense E is: J_q = α²I, J_v = 0 gives E the null vector
        // [1; α] and the reduced matrix αI − J_q/α = 0.
        let alpha = 1.0 / (0.5 * GAMMA);
        let singular = SecondOrderJacobian::<1> {
            wrt_q: SMatrix::from_element(alpha * alpha),
            wrt_v: SMatrix::zeros(),
            sign: 1.0,
        };
        assert!(singular.factor(0.5).is_none());

        // The negated Jacobian of a backward run against the dense solve with −J.
        let neg = jac.negated();
        for h in [1e-6, 1e-3, 0.1, 10.0] {
            let factored = neg.factor(h).expect("regular");
            let reduced = <SecondOrderJacobian<N> as StepJacobian<N, 2>>::solve(&factored, r);
            let full = StageMatrix::factor(&(-dense), h)
                .expect("regular")
                .solve(flat(&r));
            let diff = (flat(&reduced) - full).abs().max() / full.abs().max();
            assert!(diff < 1e-12, "−J, h = {h}: relative difference {diff:e}");
        }
        let times = flat(&neg.times(&r)) + dense * flat(&r);
        assert!(times.abs().max() < 1e-9, "{times:?}");
    }

    /// An independent check of the transcription: rebuild the method's original coefficients
    /// from rodas.f's transformed ones (Hairer & Wanner II, section IV.7:
    /// `C = diag(1/γ) − Γ⁻¹`, `α = A·Γ`, `bᵀ = mᵀ·Γ`) and verify the Rosenbrock order
    /// conditions (Table IV.7.1) up to order 4 for the solution and order 3 for the embedded
    /// one, the stage times `cᵢ = Σⱼ αᵢⱼ` and the time-derivative weights `dᵢ = Σⱼ γᵢⱼ`.
    #[test]
    fn coefficients_satisfy_the_order_conditions() {
        type M6 = SMatrix<f64, 6, 6>;
        type V6 = SVector<f64, 6>;
        let mut c = M6::zeros();
        let lower = [
            (1, 0, C21),
            (2, 0, C31),
            (2, 1, C32),
            (3, 0, C41),
            (3, 1, C42),
            (3, 2, C43),
            (4, 0, C51),
            (4, 1, C52),
            (4, 2, C53),
            (4, 3, C54),
            (5, 0, C61),
            (5, 1, C62),
            (5, 2, C63),
            (5, 3, C64),
            (5, 4, C65),
        ];
        for (i, j, v) in lower {
            c[(i, j)] = v;
        }
        let gamma_inv = M6::identity() / GAMMA - c;
        let g = gamma_inv.try_inverse().expect("Γ is regular");
        let mut a = M6::zeros();
        let arg = [
            (1, 0, A21),
            (2, 0, A31),
            (2, 1, A32),
            (3, 0, A41),
            (3, 1, A42),
            (3, 2, A43),
            (4, 0, A51),
            (4, 1, A52),
            (4, 2, A53),
            (4, 3, A54),
            // Stage 6 is evaluated at the embedded solution Y₅ + u₅.
            (5, 0, A51),
            (5, 1, A52),
            (5, 2, A53),
            (5, 3, A54),
            (5, 4, 1.0),
        ];
        for (i, j, v) in arg {
            a[(i, j)] = v;
        }
        let alpha = a * g;
        let m = V6::from([A51, A52, A53, A54, 1.0, 1.0]);
        let m_hat = V6::from([A51, A52, A53, A54, 1.0, 0.0]);
        let (b, b_hat) = (g.transpose() * m, g.transpose() * m_hat);
        // β = α + Γ strictly below the diagonal; β′ᵢ = Σⱼ βᵢⱼ.
        let mut beta = alpha + g;
        for i in 0..6 {
            beta[(i, i)] = 0.0;
        }
        let ones = V6::repeat(1.0);
        let (ai, bp) = (alpha * ones, beta * ones);
        let gm = GAMMA;
        let conditions = |w: &V6, order: usize| {
            let mut res = vec![w.sum() - 1.0, w.dot(&bp) - (0.5 - gm)];
            if order >= 3 {
                res.push(w.dot(&ai.component_mul(&ai)) - 1.0 / 3.0);
                res.push(w.dot(&(beta * bp)) - (1.0 / 6.0 - gm + gm * gm));
            }
            if order >= 4 {
                let a2 = ai.component_mul(&ai);
                res.push(w.dot(&a2.component_mul(&ai)) - 0.25);
                res.push(w.dot(&ai.component_mul(&(alpha * bp))) - (1.0 / 8.0 - gm / 3.0));
                res.push(w.dot(&(beta * a2)) - (1.0 / 12.0 - gm / 3.0));
                res.push(
                    w.dot(&(beta * (beta * bp)))
                        - (1.0 / 24.0 - gm / 2.0 + 1.5 * gm * gm - gm * gm * gm),
                );
            }
            res
        };
        for (r, label) in conditions(&b, 4)
            .into_iter()
            .map(|r| (r, "order 4"))
            .chain(conditions(&b_hat, 3).into_iter().map(|r| (r, "embedded")))
        {
            assert!(r.abs() < 1e-13, "{label}: residual {r:e}");
        }
        // The embedded solution is not of order 4 (else the estimate would be empty).
        assert!(conditions(&b_hat, 4).iter().any(|r| r.abs() > 1e-3));
        // Stage times and time-derivative weights.
        let cs = [0.0, C2, C3, C4, 1.0, 1.0];
        let ds = [D1, D2, D3, D4, 0.0, 0.0];
        let gi = g * ones;
        for i in 0..6 {
            assert!(
                (ai[i] - cs[i]).abs() < 1e-13,
                "c{}: {} vs {}",
                i + 1,
                ai[i],
                cs[i]
            );
            if i < 4 {
                assert!(
                    (gi[i] - ds[i]).abs() < 1e-13,
                    "d{}: {} vs {}",
                    i + 1,
                    gi[i],
                    ds[i]
                );
            }
        }
        // Stiff accuracy: both solutions equal the last stage arguments (bᵢ = β₆ᵢ + γ₆ᵢ …),
        // so R(∞) = 0: bᵀ = row 6 of α + Γ, b̂ᵀ = row 6 of α.
        for j in 0..6 {
            assert!((b[j] - (alpha[(5, j)] + g[(5, j)])).abs() < 1e-12, "b{j}");
        }
    }

    #[test]
    fn a_singular_stage_matrix_is_reported() {
        // J = I/(hγ): E = 0.
        let jac = SMatrix::<f64, 2, 2>::identity() * 4.0;
        assert!(StageMatrix::factor(&jac, 1.0).is_none());
        let nan = SMatrix::<f64, 2, 2>::from_element(f64::NAN);
        assert!(StageMatrix::factor(&nan, 1.0).is_none());
    }
}
