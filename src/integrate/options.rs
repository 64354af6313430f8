//! Options of the adaptive integrator.

use crate::Error;
use nalgebra::SMatrix;

/// A tolerance: one value for every component, or one per component.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub(crate) enum Tolerance {
    Scalar(f64),
    PerComponent(Vec<f64>),
}

/// `(e/sk)²`, with a zero scale (`atol = 0` at a zero state) giving 0 for a zero error and ∞
/// for any other.
#[inline]
fn scaled_square(e: f64, sk: f64) -> f64 {
    let r = if sk > 0.0 {
        e / sk
    } else if e == 0.0 {
        0.0
    } else {
        f64::INFINITY
    };
    r * r
}

impl Tolerance {
    /// The tolerance of component `i` (in nalgebra's column-major order). The length was
    /// checked against the state size before the run, so the fallback is never taken.
    #[inline]
    pub(crate) fn get(&self, i: usize) -> f64 {
        match self {
            Tolerance::Scalar(v) => *v,
            Tolerance::PerComponent(v) => v.get(i).copied().unwrap_or(f64::NAN),
        }
    }

    fn values(&self) -> &[f64] {
        match self {
            Tolerance::Scalar(v) => std::slice::from_ref(v),
            Tolerance::PerComponent(v) => v,
        }
    }

    pub(crate) fn check_len(&self, name: &str, n: usize) -> Result<(), Error> {
        match self {
            Tolerance::Scalar(_) => Ok(()),
            Tolerance::PerComponent(v) if v.len() == n => Ok(()),
            Tolerance::PerComponent(v) => Err(Error::invalid_option(
                name,
                v.len() as f64,
                format!(
                    "one value per state component: {n} (the R×C entries of the state in \
                     column-major order)"
                ),
            )),
        }
    }
}

/// Options of [`Dopri5`](super::Dopri5): tolerances, limits and the step-size controller.
///
/// The defaults are those of Hairer's `dopri5.f`: `rtol = atol = 1e-6`, at most 100 000 steps,
/// no step-size limit beyond the span, the initial step from the HINIT algorithm, and the PI
/// controller with safety factor 0.9, step ratio `h_new/h ∈ [0.2, 10]` and `β = 0.04`.
///
/// The setters do not fail; [`Dopri5::new`](super::Dopri5::new) validates and refuses values
/// that make no sense with an [`Error::InvalidOption`] naming the option.
///
/// ```
/// use lagrangian::integrate::{Dopri5, Options};
/// let ok = Dopri5::new(Options::default().rtol(1e-9).atol(1e-12).max_step(0.01));
/// assert!(ok.is_ok());
/// let bad = Dopri5::new(Options::default().rtol(0.0));
/// assert!(bad.unwrap_err().to_string().contains("rtol"));
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct Options {
    pub(crate) rtol: Tolerance,
    pub(crate) atol: Tolerance,
    pub(crate) max_steps: usize,
    /// JSON has no infinity: the default (no limit) is written as `null`.
    #[cfg_attr(feature = "io", serde(with = "infinite_as_null"))]
    pub(crate) max_step: f64,
    pub(crate) initial_step: Option<f64>,
    pub(crate) fixed_step: Option<f64>,
    pub(crate) safety: f64,
    pub(crate) fac1: f64,
    pub(crate) fac2: f64,
    pub(crate) beta: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rtol: Tolerance::Scalar(1e-6),
            atol: Tolerance::Scalar(1e-6),
            max_steps: 100_000,
            max_step: f64::INFINITY,
            initial_step: None,
            fixed_step: None,
            safety: 0.9,
            fac1: 0.2,
            fac2: 10.0,
            beta: 0.04,
        }
    }
}

/// Below this relative tolerance the local error estimate is rounding noise.
pub(crate) const MIN_RTOL: f64 = 10.0 * f64::EPSILON;

/// The relative tolerance must stay below this: at `rtol ≥ 1` the error test accepts a local
/// error as large as the state itself, so the step size is limited by `max_step` and the step
/// ratio bounds alone and the result carries no accuracy at all.
pub(crate) const MAX_RTOL: f64 = 1.0;

impl Options {
    /// Relative tolerance, the same for every component (default 1e-6). Must be ≥ 10·ε ≈
    /// 2.2e-15 (below, the error estimate is rounding noise) and < 1 (at 1 an error as large as
    /// the state passes the test).
    pub fn rtol(mut self, rtol: f64) -> Self {
        self.rtol = Tolerance::Scalar(rtol);
        self
    }

    /// Absolute tolerance, the same for every component (default 1e-6). Must be finite and
    /// ≥ 0; a component whose `atol` is 0 must not pass through zero. It has the state's units,
    /// so no upper bound is imposed: a large one only makes the relative test, or `max_step`,
    /// the one that limits the step.
    pub fn atol(mut self, atol: f64) -> Self {
        self.atol = Tolerance::Scalar(atol);
        self
    }

    /// One relative tolerance per state component, in nalgebra's column-major order (for
    /// [`SecondOrder`](super::SecondOrder): the `N` coordinates first, then the `N` velocities).
    /// The length is checked against the state size when a problem is solved.
    pub fn rtol_per_component(mut self, rtol: &[f64]) -> Self {
        self.rtol = Tolerance::PerComponent(rtol.to_vec());
        self
    }

    /// One absolute tolerance per state component, ordered as in
    /// [`rtol_per_component`](Self::rtol_per_component).
    pub fn atol_per_component(mut self, atol: &[f64]) -> Self {
        self.atol = Tolerance::PerComponent(atol.to_vec());
        self
    }

    /// The largest number of attempted steps (accepted and rejected) before the run ends with
    /// [`Error::TooManySteps`] (default 100 000, as `NMAX` of `dopri5.f`). Must be ≥ 1.
    pub fn max_steps(mut self, max_steps: usize) -> Self {
        self.max_steps = max_steps;
        self
    }

    /// The largest step size (default: unlimited, i.e. the span). Must be > 0; `f64::INFINITY`
    /// means no limit. Keep it below the shortest feature an event must not miss.
    pub fn max_step(mut self, max_step: f64) -> Self {
        self.max_step = max_step;
        self
    }

    /// The first step size, instead of the automatic choice (the HINIT algorithm of
    /// `dopri5.f`). Must be finite and > 0. Used at `t0` only; after each stop time the step is
    /// chosen by HINIT again.
    pub fn initial_step(mut self, h0: f64) -> Self {
        self.initial_step = Some(h0);
        self
    }

    /// Runs the Dormand–Prince formula with the constant step `h` and no error control (every
    /// step accepted, like MATLAB's `ode5`), for convergence studies and comparisons with
    /// fixed-step codes. Steps are shortened to land on stop times and `t_end`, as with
    /// [`Rk4`](super::Rk4); tolerances, `max_step` and the controller are then unused. Must be
    /// finite and > 0.
    pub fn fixed_step(mut self, h: f64) -> Self {
        self.fixed_step = Some(h);
        self
    }

    /// Safety factor of the step-size controller (default 0.9, `SAFE` of `dopri5.f`). Must be in
    /// (0, 1).
    pub fn safety(mut self, safety: f64) -> Self {
        self.safety = safety;
        self
    }

    /// Bounds of the step ratio `h_new / h` (default `[0.2, 10]`, `1/FAC1` and `1/FAC2` of
    /// `dopri5.f` inverted). Must satisfy `0 < min ≤ 1 ≤ max`, finite.
    pub fn step_ratio_bounds(mut self, min: f64, max: f64) -> Self {
        self.fac1 = min;
        self.fac2 = max;
        self
    }

    /// The PI controller's `β` (default 0.04, `BETA` of `dopri5.f`; 0 gives the classical
    /// I controller). Must be in [0, 0.2].
    pub fn beta(mut self, beta: f64) -> Self {
        self.beta = beta;
        self
    }

    /// Checks every option; called by [`Dopri5::new`](super::Dopri5::new).
    /// The error norm of the adaptive methods (dopri5.f, rodas.f): the weighted RMS of `e` with
    /// scales `skᵢ = atolᵢ + rtolᵢ·max(|xᵢ|, |yᵢ|)` (`x` the step's start, `y` its end); a
    /// component with `skᵢ = 0` counts 0 if `eᵢ = 0`, else ∞. NaN is returned as ∞, so that the
    /// step is rejected and shrunk.
    pub(crate) fn error_norm<const R: usize, const C: usize>(
        &self,
        e: &SMatrix<f64, R, C>,
        x: &SMatrix<f64, R, C>,
        y: &SMatrix<f64, R, C>,
    ) -> f64 {
        // Over plain slices (nalgebra's matrix iterators handle strides element by element),
        // with the tolerances' kind matched once, not per component: this norm runs at every
        // trial step. The sum is taken in the same order either way, so the result is the same
        // to the last bit.
        let (e, x, y) = (e.as_slice(), x.as_slice(), y.as_slice());
        let sum = match (&self.atol, &self.rtol) {
            (Tolerance::Scalar(a), Tolerance::Scalar(r)) => {
                let (a, r) = (*a, *r);
                (0..e.len()).fold(0.0, |sum, i| {
                    sum + scaled_square(e[i], a + r * x[i].abs().max(y[i].abs()))
                })
            }
            (atol, rtol) => (0..e.len()).fold(0.0, |sum, i| {
                sum + scaled_square(e[i], atol.get(i) + rtol.get(i) * x[i].abs().max(y[i].abs()))
            }),
        };
        let err = (sum / (R * C).max(1) as f64).sqrt();
        if err.is_nan() {
            f64::INFINITY
        } else {
            err
        }
    }

    pub(crate) fn validate(&self) -> Result<(), Error> {
        for &r in self.rtol.values() {
            if !(r.is_finite() && (MIN_RTOL..MAX_RTOL).contains(&r)) {
                return Err(Error::invalid_option(
                    "rtol",
                    r,
                    "a relative tolerance ≥ 2.2e-15 (10·machine epsilon) and < 1 (at 1, an \
                     error as large as the state passes the error test)",
                ));
            }
        }
        if self.rtol.values().is_empty() {
            return Err(Error::invalid_option("rtol", 0.0, "at least one value"));
        }
        for &a in self.atol.values() {
            if !(a.is_finite() && a >= 0.0) {
                return Err(Error::invalid_option(
                    "atol",
                    a,
                    "a finite absolute tolerance ≥ 0",
                ));
            }
        }
        if self.atol.values().is_empty() {
            return Err(Error::invalid_option("atol", 0.0, "at least one value"));
        }
        if self.max_steps == 0 {
            return Err(Error::invalid_option("max_steps", 0.0, "at least 1"));
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return Err(Error::invalid_option(
                "max_step",
                self.max_step,
                "a step size > 0 (f64::INFINITY for no limit)",
            ));
        }
        if let Some(h) = self.initial_step {
            if !(h.is_finite() && h > 0.0) {
                return Err(Error::invalid_option(
                    "initial_step",
                    h,
                    "a finite step size > 0",
                ));
            }
        }
        if let Some(h) = self.fixed_step {
            if !(h.is_finite() && h > 0.0) {
                return Err(Error::invalid_option(
                    "fixed_step",
                    h,
                    "a finite step size > 0",
                ));
            }
        }
        if !(self.safety > 0.0 && self.safety < 1.0) {
            return Err(Error::invalid_option(
                "safety",
                self.safety,
                "a factor in (0, 1)",
            ));
        }
        if !(self.fac1 > 0.0 && self.fac1 <= 1.0) {
            return Err(Error::invalid_option(
                "step_ratio_bounds.min",
                self.fac1,
                "a ratio in (0, 1]",
            ));
        }
        if !(self.fac2 >= 1.0 && self.fac2.is_finite()) {
            return Err(Error::invalid_option(
                "step_ratio_bounds.max",
                self.fac2,
                "a finite ratio ≥ 1",
            ));
        }
        if !(0.0..=0.2).contains(&self.beta) {
            return Err(Error::invalid_option(
                "beta",
                self.beta,
                "a value in [0, 0.2]",
            ));
        }
        Ok(())
    }
}

/// `f64::INFINITY` as `null` (JSON has no infinity), any other value as itself.
#[cfg(feature = "io")]
mod infinite_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub(super) fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        (if v.is_infinite() { None } else { Some(*v) }).serialize(s)
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}
