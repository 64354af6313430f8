//! Identification: a weighted least-squares fit of chosen model parameters (the *unknowns*) to
//! reported or measured values (the *targets*), on exact sensitivities (feature `identify`, a
//! default).
//!
//! The caller supplies an [`Experiment`]: for values `θ` of the unknowns it returns the model's
//! predictions `y(θ)` of the targets and, when asked, their derivatives `∂y/∂θ`, typically from
//! a run of [`sensitivity::run::Sensitivities`](crate::sensitivity::run::Sensitivities) and its
//! output sensitivities. [`identify`] minimises
//!
//! ```text
//! χ²(θ) = Σᵢ ((yᵢ(θ) − ŷᵢ) / σᵢ)²,    lowerⱼ ≤ θⱼ ≤ upperⱼ,
//! ```
//!
//! with the Levenberg–Marquardt method of MINPACK with box constraints (the `rmpfit` crate, a
//! port of Markwardt's MPFIT), the unknowns scaled by their [`Unknown::scale`] (a parameter's
//! unit or size) so that the method sees numbers of order one. It reports:
//!
//! - the fitted values with their standard errors and 95 % intervals, from the covariance of
//!   the linearised fit `Cov θ = (JᵀWJ)⁻¹`, `J = ∂y/∂θ` at the optimum, `W = diag(1/σᵢ²)`: the
//!   targets' uncertainties are taken as known (not rescaled by χ²/dof), so the intervals are
//!   the ones a correct model and correct uncertainties give; compare
//!   [`Identification::chi_square`] with [`Identification::degrees_of_freedom`] to see whether
//!   they are;
//! - the residuals, in the targets' units and in units of their uncertainties;
//! - the singular values and right singular vectors of the scaled sensitivity matrix
//!   `Ĵ = diag(1/σ) J diag(scale)` ([`Identification::combinations`]): which combinations of
//!   the unknowns the targets determine (large singular value: a small standard error
//!   `1/s` in units of the scales) and which they hardly do.
//!
//! A fit whose targets cannot determine the unknowns, fewer targets than unknowns, or a
//! combination with a singular value below [`FitOptions::min_singular_ratio`] of the largest,
//! is refused with [`Error::IllPosedFit`] naming that combination, before the fit (at the
//! initial values) and after it (at the optimum). [`identifiability`] gives the same analysis
//! without fitting, and [`predict`] the predictions of other targets (held-out values) with
//! the uncertainty the fit's covariance gives them.
//!
//! ```
//! use lagrangian::identification::{identify, FitOptions, Prediction, Target, Unknown};
//! use nalgebra::{DMatrix, DVector};
//!
//! // y = a·e^(−λt) at four times; the targets are the exact values for a = 2, λ = 0.5.
//! let times = [0.0_f64, 1.0, 2.0, 3.0];
//! let targets: Vec<Target> = times
//!     .iter()
//!     .map(|&t| Target::new(format!("y({t})"), 2.0 * (-0.5 * t).exp(), 0.01))
//!     .collect::<Result<_, _>>()?;
//! let unknowns = [
//!     Unknown::new("a", 1.0, (0.0, 10.0))?,
//!     Unknown::new("lambda [1/s]", 1.0, (0.0, 5.0))?,
//! ];
//! let mut model = |theta: &[f64], with_jacobian: bool| {
//!     let (a, l) = (theta[0], theta[1]);
//!     let values = DVector::from_iterator(4, times.iter().map(|&t| a * (-l * t).exp()));
//!     let jacobian = with_jacobian.then(|| {
//!         DMatrix::from_fn(4, 2, |i, j| {
//!             let e = (-l * times[i]).exp();
//!             if j == 0 { e } else { -a * times[i] * e }
//!         })
//!     });
//!     Ok(Prediction { values, jacobian })
//! };
//! let fit = identify(&mut model, &unknowns, &targets, &FitOptions::default())?;
//! assert!((fit.unknowns[0].value - 2.0).abs() < 1e-9);
//! assert!((fit.unknowns[1].value - 0.5).abs() < 1e-9);
//! assert!(fit.unknowns[1].standard_error > 0.0);
//! # Ok::<(), lagrangian::Error>(())
//! ```

use crate::error::Short;
use crate::Error;
use nalgebra::{DMatrix, DVector};
use rmpfit::{MPConfig, MPError, MPFitter, MPMaxFev, MPPar, MPResult, MPSide, MPSuccess};
use std::fmt;

/// The standard normal quantile of 0.975: the half-width of a 95 % interval in standard errors.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// A parameter to fit: its name (with its unit), initial value, bounds and scale.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct Unknown {
    /// The name, with its unit (e.g. `"s1 rope-fall stiffness [N/m]"`).
    pub name: String,
    /// Where the fit starts.
    pub initial: f64,
    /// The lower bound (may be `-inf`).
    pub lower: f64,
    /// The upper bound (may be `inf`).
    pub upper: f64,
    /// The parameter's size in its unit: the fit works on `θ/scale`, and the combinations of
    /// [`Identification::combinations`] are in units of the scales.
    pub scale: f64,
}

impl Unknown {
    /// An unknown with bounds `(lower, upper)` and scale `|initial|` (1 where `initial` is 0).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite `initial`, a NaN bound, `lower ≥ upper`, or
    /// `initial` outside the bounds.
    pub fn new(
        name: impl Into<String>,
        initial: f64,
        (lower, upper): (f64, f64),
    ) -> Result<Self, Error> {
        let scale = if initial == 0.0 { 1.0 } else { initial.abs() };
        let u = Self {
            name: name.into(),
            initial,
            lower,
            upper,
            scale,
        };
        u.validate()?;
        Ok(u)
    }

    /// The same unknown with another scale.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a scale that is not finite and > 0.
    pub fn with_scale(mut self, scale: f64) -> Result<Self, Error> {
        self.scale = scale;
        self.validate()?;
        Ok(self)
    }

    fn validate(&self) -> Result<(), Error> {
        let n = &self.name;
        if !self.initial.is_finite() {
            return Err(Error::invalid_parameter(
                format!("{n}: initial value"),
                self.initial,
                "a finite value",
            ));
        }
        if self.lower.is_nan() || self.upper.is_nan() || self.lower >= self.upper {
            return Err(Error::invalid_parameter(
                format!("{n}: lower bound"),
                self.lower,
                format!("a bound below the upper bound {}", Short(self.upper)),
            ));
        }
        if !(self.lower..=self.upper).contains(&self.initial) {
            return Err(Error::invalid_parameter(
                format!("{n}: initial value"),
                self.initial,
                format!(
                    "a value within the bounds [{}, {}]",
                    Short(self.lower),
                    Short(self.upper)
                ),
            ));
        }
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return Err(Error::invalid_parameter(
                format!("{n}: scale"),
                self.scale,
                "a finite scale > 0 in the parameter's unit",
            ));
        }
        Ok(())
    }
}

/// A value to fit to: its name, the reported or measured value and its standard uncertainty
/// (same unit).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct Target {
    /// What it is (e.g. `"k_start (Table 2)"`).
    pub name: String,
    /// The reported or measured value.
    pub value: f64,
    /// Its standard uncertainty (one standard deviation), > 0.
    pub uncertainty: f64,
}

impl Target {
    /// A target.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite value or an uncertainty that is not finite
    /// and > 0.
    pub fn new(name: impl Into<String>, value: f64, uncertainty: f64) -> Result<Self, Error> {
        let t = Self {
            name: name.into(),
            value,
            uncertainty,
        };
        t.validate()?;
        Ok(t)
    }

    fn validate(&self) -> Result<(), Error> {
        if !self.value.is_finite() {
            return Err(Error::invalid_parameter(
                format!("{}: value", self.name),
                self.value,
                "a finite value",
            ));
        }
        if !(self.uncertainty.is_finite() && self.uncertainty > 0.0) {
            return Err(Error::invalid_parameter(
                format!("{}: uncertainty", self.name),
                self.uncertainty,
                "a finite standard uncertainty > 0 in the target's unit",
            ));
        }
        Ok(())
    }
}

/// What an [`Experiment`] returns: the predicted targets and, when asked, their derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// `yᵢ(θ)`, one per target, in the targets' order.
    pub values: DVector<f64>,
    /// `∂yᵢ/∂θⱼ` (targets × unknowns), when the experiment was asked for it.
    pub jacobian: Option<DMatrix<f64>>,
}

/// The model's side of an identification: predictions of the targets at values `θ` of the
/// unknowns (physical units, the unknowns' order), and `∂y/∂θ` when `with_jacobian` is true
/// (the fit asks for it once per iteration, and for values alone at its trial points).
///
/// Any `FnMut(&[f64], bool) -> Result<Prediction, Error>` is an experiment. An error (a run
/// that fails at a trial point, say) ends the fit with that error.
pub trait Experiment {
    /// The predictions at `theta`.
    ///
    /// # Errors
    /// Whatever the model's run returns.
    fn predict(&mut self, theta: &[f64], with_jacobian: bool) -> Result<Prediction, Error>;
}

impl<F> Experiment for F
where
    F: FnMut(&[f64], bool) -> Result<Prediction, Error>,
{
    fn predict(&mut self, theta: &[f64], with_jacobian: bool) -> Result<Prediction, Error> {
        self(theta, with_jacobian)
    }
}

/// Settings of [`identify`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct FitOptions {
    /// The most experiment evaluations (with or without Jacobian) the fit may take.
    pub max_evaluations: usize,
    /// Relative convergence tolerance on χ² and on the scaled unknowns (MINPACK's `ftol` and
    /// `xtol`).
    pub tolerance: f64,
    /// A fit is refused as ill-posed where the smallest singular value of the scaled
    /// sensitivity matrix is below this fraction of the largest: the targets then determine
    /// that combination of the unknowns `1/ratio` times worse than the best one.
    pub min_singular_ratio: f64,
}

impl Default for FitOptions {
    /// 200 evaluations, tolerance 1e-10, singular value ratio 1e-8.
    fn default() -> Self {
        Self {
            max_evaluations: 200,
            tolerance: 1e-10,
            min_singular_ratio: 1e-8,
        }
    }
}

impl FitOptions {
    fn validate(&self) -> Result<(), Error> {
        if self.max_evaluations < 2 {
            return Err(Error::invalid_option(
                "max_evaluations",
                self.max_evaluations as f64,
                "at least 2 evaluations",
            ));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(Error::invalid_option(
                "tolerance",
                self.tolerance,
                "a relative tolerance in (0, 1)",
            ));
        }
        if !(self.min_singular_ratio.is_finite()
            && self.min_singular_ratio >= 0.0
            && self.min_singular_ratio < 1.0)
        {
            return Err(Error::invalid_option(
                "min_singular_ratio",
                self.min_singular_ratio,
                "a ratio in [0, 1)",
            ));
        }
        Ok(())
    }
}

/// A fitted unknown.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct FittedUnknown {
    /// The unknown's name.
    pub name: String,
    /// Where the fit started.
    pub initial: f64,
    /// The fitted value.
    pub value: f64,
    /// Its standard error, `√(Cov θ)ⱼⱼ`.
    pub standard_error: f64,
    /// `value ∓ Z_95·standard_error`: the 95 % interval of the linearised fit (not clipped
    /// to the bounds).
    pub interval_95: (f64, f64),
    /// The fit ended on a bound: the interval then does not describe the fit (the optimum
    /// lies outside the bounds, or on them).
    pub at_bound: bool,
}

/// A target's residual at the optimum.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct Residual {
    /// The target's name.
    pub name: String,
    /// The reported or measured value.
    pub target: f64,
    /// Its uncertainty.
    pub uncertainty: f64,
    /// The model's value at the optimum.
    pub predicted: f64,
    /// `(predicted − target)/uncertainty`.
    pub normalized: f64,
}

/// A combination of the unknowns: a right singular vector of the scaled sensitivity matrix.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct Combination {
    /// The singular value `s` (χ² grows by `s²·δ²` for a step `δ` along the combination, in
    /// units of the scales).
    pub singular_value: f64,
    /// `1/s`: the combination's standard error in units of the scales (infinite for `s = 0`).
    pub standard_error: f64,
    /// The unit vector: each unknown's name and weight (on `θⱼ/scaleⱼ`).
    pub weights: Vec<(String, f64)>,
}

impl fmt::Display for Combination {
    /// The weights of magnitude ≥ 0.01, e.g. `+0.7071·a − 0.7071·b`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        for (name, w) in &self.weights {
            if w.abs() < 0.01 {
                continue;
            }
            let sign = if *w < 0.0 { '−' } else { '+' };
            if !first {
                write!(f, " ")?;
            }
            write!(f, "{sign}{:.4}·({name})", w.abs())?;
            first = false;
        }
        if first {
            write!(f, "(no weight ≥ 0.01)")?;
        }
        Ok(())
    }
}

/// What [`identify`] found.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct Identification {
    /// The fitted unknowns, in their order.
    pub unknowns: Vec<FittedUnknown>,
    /// The residuals, in the targets' order.
    pub residuals: Vec<Residual>,
    /// `χ² = Σ normalized²` at the optimum.
    pub chi_square: f64,
    /// Targets minus unknowns. With correct uncertainties χ² is about this (±√(2·dof)).
    pub degrees_of_freedom: usize,
    /// `Cov θ` (unknowns × unknowns, physical units), row-major as `covariance[i][j]`.
    pub covariance: Vec<Vec<f64>>,
    /// The correlation matrix of the unknowns, row-major.
    pub correlation: Vec<Vec<f64>>,
    /// The combinations of the unknowns the targets determine, best determined first.
    pub combinations: Vec<Combination>,
    /// Experiment evaluations taken (with and without Jacobian, and the final one at the
    /// optimum).
    pub evaluations: usize,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// Why the method stopped (MINPACK's criterion met).
    pub termination: String,
}

impl Identification {
    /// The fitted values, in the unknowns' order.
    pub fn values(&self) -> Vec<f64> {
        self.unknowns.iter().map(|u| u.value).collect()
    }

    /// The smallest singular value over the largest: how much worse the worst-determined
    /// combination is than the best.
    pub fn singular_value_ratio(&self) -> f64 {
        let s: Vec<f64> = self.combinations.iter().map(|c| c.singular_value).collect();
        match (s.first(), s.last()) {
            (Some(&a), Some(&b)) if a > 0.0 => b / a,
            _ => 0.0,
        }
    }
}

/// Checks the inputs of a fit.
fn validate(unknowns: &[Unknown], targets: &[Target]) -> Result<(), Error> {
    if unknowns.is_empty() {
        return Err(Error::invalid_option(
            "unknowns",
            0.0,
            "at least one unknown",
        ));
    }
    if targets.is_empty() {
        return Err(Error::invalid_option("targets", 0.0, "at least one target"));
    }
    for u in unknowns {
        u.validate()?;
    }
    for t in targets {
        t.validate()?;
    }
    Ok(())
}

/// Checks an experiment's answer: one finite value per target, and a finite Jacobian of the
/// right shape when asked for.
fn checked(
    p: Prediction,
    targets: usize,
    unknowns: usize,
    with_jacobian: bool,
    theta: &[f64],
) -> Result<Prediction, Error> {
    if p.values.len() != targets {
        return Err(Error::invalid_option(
            "experiment's predictions",
            p.values.len() as f64,
            format!("one value per target ({targets})"),
        ));
    }
    if let Some(i) = p.values.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFinite {
            t: f64::NAN,
            quantity: format!("the experiment's prediction of target {i} at θ = {theta:?}"),
        });
    }
    if with_jacobian {
        match &p.jacobian {
            None => {
                return Err(Error::invalid_option(
                    "experiment's Jacobian",
                    0.0,
                    "∂y/∂θ when the fit asks for it (with_jacobian = true)",
                ))
            }
            Some(j) if j.shape() != (targets, unknowns) => {
                return Err(Error::invalid_option(
                    "experiment's Jacobian rows",
                    j.nrows() as f64,
                    format!("a {targets} × {unknowns} matrix (targets × unknowns)"),
                ))
            }
            Some(j) if j.iter().any(|v| !v.is_finite()) => {
                return Err(Error::NonFinite {
                    t: f64::NAN,
                    quantity: format!("the experiment's Jacobian at θ = {theta:?}"),
                })
            }
            _ => {}
        }
    }
    Ok(p)
}

/// The scaled sensitivity matrix `Ĵ = diag(1/σ) J diag(scale)`.
fn scaled(jacobian: &DMatrix<f64>, unknowns: &[Unknown], targets: &[Target]) -> DMatrix<f64> {
    DMatrix::from_fn(jacobian.nrows(), jacobian.ncols(), |i, j| {
        jacobian[(i, j)] * unknowns[j].scale / targets[i].uncertainty
    })
}

/// The singular values and right singular vectors of `Ĵ` (all `n` of them, zero ones included
/// where there are fewer targets than unknowns), largest first.
fn combinations(js: &DMatrix<f64>, unknowns: &[Unknown]) -> Vec<Combination> {
    let (m, n) = js.shape();
    // Padded with zero rows to n × n, the SVD has all n right singular vectors.
    let padded = if m < n {
        let mut p = DMatrix::zeros(n, n);
        p.view_mut((0, 0), (m, n)).copy_from(js);
        p
    } else {
        js.clone()
    };
    let svd = padded.svd(false, true);
    let (s, vt) = (svd.singular_values, svd.v_t.expect("v_t was asked for"));
    let mut order: Vec<usize> = (0..s.len()).collect();
    order.sort_by(|&a, &b| s[b].total_cmp(&s[a]));
    order
        .into_iter()
        .map(|k| {
            // A sign convention, so that the same combination reads the same way each time:
            // the largest weight positive.
            let row = vt.row(k);
            let big = row
                .iter()
                .copied()
                .fold(0.0_f64, |a, w| if w.abs() > a.abs() { w } else { a });
            let sign = if big < 0.0 { -1.0 } else { 1.0 };
            Combination {
                singular_value: s[k],
                standard_error: if s[k] > 0.0 {
                    1.0 / s[k]
                } else {
                    f64::INFINITY
                },
                weights: unknowns
                    .iter()
                    .zip(row.iter())
                    .map(|(u, w)| (u.name.clone(), sign * w))
                    .collect(),
            }
        })
        .collect()
}

/// Refuses `Ĵ` that does not determine every combination of the unknowns.
fn refuse_ill_posed(
    combos: &[Combination],
    targets: usize,
    min_ratio: f64,
    where_: &str,
) -> Result<(), Error> {
    let n = combos.len();
    let worst = &combos[n - 1];
    let best = combos[0].singular_value;
    let ratio = if best > 0.0 {
        worst.singular_value / best
    } else {
        0.0
    };
    if targets < n {
        return Err(Error::IllPosedFit {
            combination: worst.to_string(),
            singular_value_ratio: 0.0,
            reason: format!(
                "{targets} targets cannot determine {n} unknowns; give at least {n} targets, or \
                 hold {} of the unknowns",
                n - targets
            ),
        });
    }
    // A NaN ratio (a NaN singular value) is refused too.
    if ratio.is_nan() || ratio <= min_ratio {
        return Err(Error::IllPosedFit {
            combination: worst.to_string(),
            singular_value_ratio: ratio,
            reason: format!(
                "{where_}, this combination moves the targets {} times less than the best \
                 determined one (the threshold is {}); add a target that it moves, or hold one \
                 of its unknowns",
                Short(1.0 / ratio),
                Short(1.0 / min_ratio.max(f64::MIN_POSITIVE))
            ),
        });
    }
    Ok(())
}

/// The singular values and vectors of the scaled sensitivity matrix at the unknowns' initial
/// values: which combinations the targets determine, without fitting (one evaluation with
/// Jacobian). The combinations are refused as ill-posed by [`identify`] where the smallest
/// singular value is below `min_singular_ratio` of the largest; here they are only reported.
///
/// # Errors
/// [`Error::InvalidParameter`] or [`Error::InvalidOption`] for bad unknowns or targets; the
/// experiment's own errors.
pub fn identifiability<E: Experiment + ?Sized>(
    experiment: &mut E,
    unknowns: &[Unknown],
    targets: &[Target],
) -> Result<Vec<Combination>, Error> {
    validate(unknowns, targets)?;
    let theta: Vec<f64> = unknowns.iter().map(|u| u.initial).collect();
    let p = checked(
        experiment.predict(&theta, true)?,
        targets.len(),
        unknowns.len(),
        true,
        &theta,
    )?;
    let j = p.jacobian.expect("checked");
    Ok(combinations(&scaled(&j, unknowns, targets), unknowns))
}

/// The adapter from an [`Experiment`] to `rmpfit`: scaled unknowns `ξ = θ/scale` in, normalised
/// residuals `(y − ŷ)/σ` out; the first error an evaluation returns is kept for the caller.
struct Fitter<'a, E: ?Sized> {
    experiment: &'a mut E,
    unknowns: &'a [Unknown],
    targets: &'a [Target],
    params: Vec<MPPar>,
    config: MPConfig,
    failure: Option<Error>,
    evaluations: usize,
}

impl<E: Experiment + ?Sized> Fitter<'_, E> {
    fn theta(&self, xi: &[f64]) -> Vec<f64> {
        xi.iter()
            .zip(self.unknowns)
            .map(|(x, u)| (x * u.scale).clamp(u.lower, u.upper))
            .collect()
    }

    fn run(&mut self, xi: &[f64], with_jacobian: bool) -> Result<Prediction, Error> {
        self.evaluations += 1;
        let theta = self.theta(xi);
        let p = self.experiment.predict(&theta, with_jacobian)?;
        checked(
            p,
            self.targets.len(),
            self.unknowns.len(),
            with_jacobian,
            &theta,
        )
    }

    fn deviates(&self, p: &Prediction, out: &mut [f64]) {
        for ((d, y), t) in out.iter_mut().zip(p.values.iter()).zip(self.targets) {
            *d = (y - t.value) / t.uncertainty;
        }
    }
}

impl<E: Experiment + ?Sized> MPFitter for Fitter<'_, E> {
    fn eval(&mut self, params: &[f64], deviates: &mut [f64]) -> MPResult<()> {
        match self.run(params, false) {
            Ok(p) => {
                self.deviates(&p, deviates);
                Ok(())
            }
            Err(e) => {
                self.failure.get_or_insert(e);
                Err(MPError::Eval)
            }
        }
    }

    fn number_of_points(&self) -> usize {
        self.targets.len()
    }

    fn config(&self) -> &MPConfig {
        &self.config
    }

    fn parameters(&self) -> &[MPPar] {
        &self.params
    }

    fn jacobian(
        &mut self,
        params: &[f64],
        deviates: &mut [f64],
        derivs: &mut [Option<Vec<f64>>],
    ) -> MPResult<()> {
        match self.run(params, true) {
            Ok(p) => {
                self.deviates(&p, deviates);
                let j = p.jacobian.as_ref().expect("checked");
                for (k, col) in derivs.iter_mut().enumerate() {
                    if let Some(col) = col {
                        for (i, c) in col.iter_mut().enumerate() {
                            *c = j[(i, k)] * self.unknowns[k].scale / self.targets[i].uncertainty;
                        }
                    }
                }
                Ok(())
            }
            Err(e) => {
                self.failure.get_or_insert(e);
                Err(MPError::Eval)
            }
        }
    }
}

/// Fits `unknowns` to `targets` (see the [module documentation](self)).
///
/// The experiment is evaluated with Jacobian at the initial values (refused as ill-posed
/// there), then as the method asks, and once more with Jacobian at the optimum, where the
/// covariance, the combinations and a second ill-posedness check come from.
///
/// # Errors
/// - [`Error::InvalidParameter`] for bad unknowns or targets, [`Error::InvalidOption`] for bad
///   options or a prediction of the wrong shape;
/// - [`Error::IllPosedFit`] naming the combination the targets do not determine;
/// - [`Error::NotConverged`] when the evaluations run out, with the last values;
/// - the experiment's own errors (a run failing at a trial point).
pub fn identify<E: Experiment + ?Sized>(
    experiment: &mut E,
    unknowns: &[Unknown],
    targets: &[Target],
    options: &FitOptions,
) -> Result<Identification, Error> {
    options.validate()?;
    let before = identifiability(experiment, unknowns, targets)?;
    refuse_ill_posed(
        &before,
        targets.len(),
        options.min_singular_ratio,
        "at the initial values",
    )?;
    let params = unknowns
        .iter()
        .map(|u| MPPar {
            limited_low: u.lower.is_finite(),
            limited_up: u.upper.is_finite(),
            limit_low: if u.lower.is_finite() {
                u.lower / u.scale
            } else {
                0.0
            },
            limit_up: if u.upper.is_finite() {
                u.upper / u.scale
            } else {
                0.0
            },
            side: MPSide::User,
            ..MPPar::new()
        })
        .collect();
    let config = MPConfig {
        ftol: options.tolerance,
        xtol: options.tolerance,
        gtol: 1e-14,
        max_iter: options.max_evaluations,
        max_fev: MPMaxFev::Limited(options.max_evaluations),
        ..MPConfig::new()
    };
    let mut fitter = Fitter {
        experiment,
        unknowns,
        targets,
        params,
        config,
        failure: None,
        evaluations: 1,
    };
    let mut xi: Vec<f64> = unknowns.iter().map(|u| u.initial / u.scale).collect();
    let status = match fitter.mpfit(&mut xi) {
        Ok(s) => s,
        Err(e) => {
            if let Some(f) = fitter.failure.take() {
                return Err(f);
            }
            return Err(Error::NotConverged {
                what: "identification (Levenberg–Marquardt)".into(),
                iterations: 0,
                residual: f64::NAN,
                last: fitter.theta(&xi),
                reason: format!("the method refused the problem: {e}"),
            });
        }
    };
    let termination = match status.success {
        MPSuccess::Chi => "χ² converged (relative change below the tolerance)",
        MPSuccess::Par => "the unknowns converged (relative step below the tolerance)",
        MPSuccess::Both => "χ² and the unknowns converged",
        MPSuccess::Dir => "the gradient is orthogonal to the residuals (a stationary point)",
        MPSuccess::Ftol => "χ² cannot decrease further at this tolerance",
        MPSuccess::Xtol => "the unknowns cannot move further at this tolerance",
        MPSuccess::Gtol => "the gradient cannot become more orthogonal at this tolerance",
        MPSuccess::MaxIter | MPSuccess::NotDone => {
            return Err(Error::NotConverged {
                what: "identification (Levenberg–Marquardt)".into(),
                iterations: status.n_iter,
                residual: status.best_norm,
                last: fitter.theta(&xi),
                reason: format!(
                    "{} evaluations did not meet the tolerance {}; raise max_evaluations, or \
                     start nearer (the residual is χ²)",
                    fitter.evaluations,
                    Short(options.tolerance)
                ),
            })
        }
    };
    let evaluations = fitter.evaluations + 1;
    let theta = fitter.theta(&xi);
    let at = checked(
        fitter.experiment.predict(&theta, true)?,
        targets.len(),
        unknowns.len(),
        true,
        &theta,
    )?;
    let j = at.jacobian.as_ref().expect("checked");
    let js = scaled(j, unknowns, targets);
    let combos = combinations(&js, unknowns);
    refuse_ill_posed(
        &combos,
        targets.len(),
        options.min_singular_ratio,
        "at the optimum",
    )?;
    // Cov(θ/scale) = V diag(1/s²) Vᵀ; Cov θ = diag(scale) · that · diag(scale).
    let n = unknowns.len();
    let mut cov = DMatrix::<f64>::zeros(n, n);
    for c in &combos {
        let v = DVector::from_iterator(n, c.weights.iter().map(|(_, w)| *w));
        cov += &v * v.transpose() / (c.singular_value * c.singular_value);
    }
    for i in 0..n {
        for k in 0..n {
            cov[(i, k)] *= unknowns[i].scale * unknowns[k].scale;
        }
    }
    let fitted = unknowns
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let se = cov[(i, i)].sqrt();
            let v = theta[i];
            let tol = 1e-10 * u.scale;
            FittedUnknown {
                name: u.name.clone(),
                initial: u.initial,
                value: v,
                standard_error: se,
                interval_95: (v - Z_95 * se, v + Z_95 * se),
                at_bound: (v - u.lower).abs() <= tol || (u.upper - v).abs() <= tol,
            }
        })
        .collect();
    let residuals: Vec<Residual> = targets
        .iter()
        .zip(at.values.iter())
        .map(|(t, y)| Residual {
            name: t.name.clone(),
            target: t.value,
            uncertainty: t.uncertainty,
            predicted: *y,
            normalized: (y - t.value) / t.uncertainty,
        })
        .collect();
    let chi_square = residuals.iter().map(|r| r.normalized * r.normalized).sum();
    let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| m.row(i).iter().copied().collect())
            .collect()
    };
    let correlation = DMatrix::from_fn(n, n, |i, k| {
        cov[(i, k)] / (cov[(i, i)] * cov[(k, k)]).sqrt()
    });
    Ok(Identification {
        unknowns: fitted,
        residuals,
        chi_square,
        degrees_of_freedom: targets.len() - n,
        covariance: rows(&cov),
        correlation: rows(&correlation),
        combinations: combos,
        evaluations,
        iterations: status.n_iter,
        termination: termination.into(),
    })
}

/// A prediction of a value the fit did not use (a held-out check).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct HeldOutPrediction {
    /// The value's name.
    pub name: String,
    /// The reported or measured value.
    pub reported: f64,
    /// Its uncertainty.
    pub uncertainty: f64,
    /// The model's value at the fitted unknowns.
    pub predicted: f64,
    /// The prediction's standard error from the fit's covariance, `√(g Cov θ gᵀ)`,
    /// `g = ∂y/∂θ`.
    pub predicted_standard_error: f64,
    /// `(predicted − reported) / √(uncertainty² + predicted_standard_error²)`: |z| ≲ 2 is a
    /// prediction within its 95 % band.
    pub z: f64,
}

/// The predictions of `held_out` targets at the fitted unknowns, each with the standard error
/// the fit's covariance gives it (one evaluation of `experiment`, whose predictions are of the
/// held-out targets, with Jacobian).
///
/// # Errors
/// [`Error::InvalidParameter`] for bad targets; [`Error::InvalidOption`] for a prediction of
/// the wrong shape; the experiment's own errors.
pub fn predict<E: Experiment + ?Sized>(
    experiment: &mut E,
    fit: &Identification,
    held_out: &[Target],
) -> Result<Vec<HeldOutPrediction>, Error> {
    for t in held_out {
        t.validate()?;
    }
    let theta = fit.values();
    let n = theta.len();
    let p = checked(
        experiment.predict(&theta, true)?,
        held_out.len(),
        n,
        true,
        &theta,
    )?;
    let j = p.jacobian.as_ref().expect("checked");
    Ok(held_out
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let mut var = 0.0;
            for a in 0..n {
                for b in 0..n {
                    var += j[(i, a)] * fit.covariance[a][b] * j[(i, b)];
                }
            }
            let se = var.max(0.0).sqrt();
            let y = p.values[i];
            HeldOutPrediction {
                name: t.name.clone(),
                reported: t.value,
                uncertainty: t.uncertainty,
                predicted: y,
                predicted_standard_error: se,
                z: (y - t.value) / (t.uncertainty * t.uncertainty + se * se).sqrt(),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y = a + b·x: the covariance of a linear fit with known σ is σ²(XᵀX)⁻¹ exactly.
    #[test]
    fn a_straight_line_fit_has_the_closed_form_covariance() {
        let xs = [0.0, 1.0, 2.0, 3.0, 4.0];
        let ys = [1.1, 2.9, 5.2, 6.8, 9.1];
        let s = 0.2;
        let targets: Vec<Target> = ys
            .iter()
            .enumerate()
            .map(|(i, &y)| Target::new(format!("y{i}"), y, s).unwrap())
            .collect();
        let unknowns = [
            Unknown::new("a", 0.0, (-10.0, 10.0)).unwrap(),
            Unknown::new("b", 1.0, (-10.0, 10.0)).unwrap(),
        ];
        let mut line = |th: &[f64], _: bool| {
            Ok(Prediction {
                values: DVector::from_iterator(5, xs.iter().map(|x| th[0] + th[1] * x)),
                jacobian: Some(DMatrix::from_fn(
                    5,
                    2,
                    |i, j| if j == 0 { 1.0 } else { xs[i] },
                )),
            })
        };
        let fit = identify(&mut line, &unknowns, &targets, &FitOptions::default()).unwrap();
        // Closed form: Sxx = Σ(x − x̄)², b = Σ(x − x̄)(y − ȳ)/Sxx, a = ȳ − b x̄,
        // var b = σ²/Sxx, var a = σ²(1/n + x̄²/Sxx), cov(a, b) = −σ² x̄/Sxx.
        let n = 5.0;
        let xb = xs.iter().sum::<f64>() / n;
        let yb = ys.iter().sum::<f64>() / n;
        let sxx: f64 = xs.iter().map(|x| (x - xb) * (x - xb)).sum();
        let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - xb) * (y - yb)).sum();
        let b = sxy / sxx;
        let a = yb - b * xb;
        let v = fit.values();
        assert!((v[0] - a).abs() < 1e-9 && (v[1] - b).abs() < 1e-9, "{v:?}");
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs();
        assert!(close(fit.covariance[1][1], s * s / sxx));
        assert!(close(
            fit.covariance[0][0],
            s * s * (1.0 / n + xb * xb / sxx)
        ));
        assert!(close(fit.covariance[0][1], -s * s * xb / sxx));
        assert_eq!(fit.degrees_of_freedom, 3);
    }

    /// y = a·b·x determines a·b, not a and b: refused, naming the combination of the two.
    #[test]
    fn a_product_of_two_unknowns_is_refused_naming_their_combination() {
        let xs = [1.0, 2.0, 3.0];
        let targets: Vec<Target> = xs
            .iter()
            .map(|x| Target::new(format!("y({x})"), 6.0 * x, 0.1).unwrap())
            .collect();
        let unknowns = [
            Unknown::new("a", 2.0, (0.1, 10.0)).unwrap(),
            Unknown::new("b", 3.0, (0.1, 10.0)).unwrap(),
        ];
        let mut product = |th: &[f64], _: bool| {
            Ok(Prediction {
                values: DVector::from_iterator(3, xs.iter().map(|x| th[0] * th[1] * x)),
                jacobian: Some(DMatrix::from_fn(3, 2, |i, j| {
                    xs[i] * if j == 0 { th[1] } else { th[0] }
                })),
            })
        };
        let e = identify(&mut product, &unknowns, &targets, &FitOptions::default()).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, Error::IllPosedFit { .. }), "{msg}");
        // With scales 2 and 3, both scaled columns are 6x: the null vector is (1, −1)/√2.
        assert!(msg.contains("+0.7071·(a) −0.7071·(b)"), "{msg}");
        // Fewer targets than unknowns: y(1) alone.
        let mut first = |th: &[f64], _: bool| {
            Ok(Prediction {
                values: DVector::from_element(1, th[0] * th[1]),
                jacobian: Some(DMatrix::from_row_slice(1, 2, &[th[1], th[0]])),
            })
        };
        let e = identify(&mut first, &unknowns, &targets[..1], &FitOptions::default()).unwrap_err();
        assert!(
            e.to_string()
                .contains("1 targets cannot determine 2 unknowns"),
            "{e}"
        );
    }

    #[test]
    fn bad_unknowns_targets_and_predictions_are_refused_by_name() {
        assert!(Unknown::new("k", 5.0, (0.0, 1.0))
            .unwrap_err()
            .to_string()
            .contains("k: initial value"));
        assert!(Unknown::new("k", 0.5, (1.0, 0.0)).is_err());
        assert!(Unknown::new("k", f64::NAN, (0.0, 1.0)).is_err());
        assert!(Unknown::new("k", 0.5, (0.0, 1.0))
            .unwrap()
            .with_scale(0.0)
            .is_err());
        assert!(Target::new("y", 1.0, 0.0)
            .unwrap_err()
            .to_string()
            .contains("y: uncertainty"));
        assert!(Target::new("y", f64::INFINITY, 1.0).is_err());
        let targets = [Target::new("y", 1.0, 0.1).unwrap()];
        let unknowns = [Unknown::new("a", 0.5, (0.0, 1.0)).unwrap()];
        let mut wrong = |_: &[f64], _: bool| {
            Ok(Prediction {
                values: DVector::from_element(2, 1.0),
                jacobian: Some(DMatrix::from_element(2, 1, 1.0)),
            })
        };
        let e = identify(&mut wrong, &unknowns, &targets, &FitOptions::default()).unwrap_err();
        assert!(e.to_string().contains("one value per target (1)"), "{e}");
        let mut failing = |_: &[f64], _: bool| -> Result<Prediction, Error> {
            Err(Error::invalid_parameter("m4", -1.0, "a mass > 0"))
        };
        let e = identify(&mut failing, &unknowns, &targets, &FitOptions::default()).unwrap_err();
        assert!(e.to_string().contains("m4"), "{e}");
    }
}
