//! The crate's one error type.
//!
//! Every fallible public function of `lagrangian` returns `Result<_, Error>`. Each variant carries
//! what a user needs to act: the offending name and value and what would be valid, or the time at
//! which a computation failed and why.

use std::fmt;

/// Everything that can go wrong in `lagrangian`.
///
/// The messages (via [`Display`](fmt::Display)) name the bad value and what would be valid, or the
/// time `t` at which a run stopped and why.
///
/// ```
/// use lagrangian::Error;
/// let e = Error::InvalidParameter {
///     name: "m4".into(),
///     value: -1.0,
///     expected: "a finite mass > 0 kg".into(),
/// };
/// assert_eq!(e.to_string(), "invalid parameter `m4` = -1: expected a finite mass > 0 kg");
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A model parameter is out of its physical range (NaN, infinite, zero or negative where that
    /// makes no sense).
    InvalidParameter {
        /// The parameter's name as the model's documentation spells it.
        name: String,
        /// The refused value.
        value: f64,
        /// What would be valid, e.g. "a finite mass > 0 kg".
        expected: String,
    },
    /// An integrator option or other setting makes no sense (rtol ≤ 0, h ≤ 0, t_end before t0, …).
    InvalidOption {
        /// The option's name.
        name: String,
        /// The refused value.
        value: f64,
        /// What would be valid.
        expected: String,
    },
    /// The mass matrix `M = ∂²T/∂q̇²` is not symmetric positive definite at time `t` (Cholesky
    /// failed): the kinetic energy is degenerate there (a singular configuration, a zero mass or
    /// inertia, or a coordinate singularity).
    ///
    /// `coordinate` and `pivot` say where: `M = L D Lᵀ` (unit lower `L`, no pivoting) needs every
    /// pivot `D[j]` > 0, and `D[j]` is the effective mass (or inertia) of coordinate `q[j]` with
    /// the coordinates before it free to move and those after it held.
    MassMatrixNotPositiveDefinite {
        /// Time at which the factorisation failed; from an integrator, the last time the
        /// solution reached (the failing trial stage lies within the step after it).
        t: f64,
        /// The index in `q` of the first coordinate whose pivot is ≤ 0 or NaN. If every pivot
        /// was positive but the solve still failed (it overflowed: `M` is singular to working
        /// precision), the coordinate whose pivot is smallest relative to its diagonal entry.
        coordinate: usize,
        /// That pivot `D[coordinate]` (from the failing trial stage's `M`, for an integrator).
        pivot: f64,
    },
    /// A value that must be finite is NaN or infinite.
    NonFinite {
        /// Time at which the value appeared; from an integrator, the last time the solution
        /// reached (the quantity then names the trial stage's own time).
        t: f64,
        /// Which quantity (e.g. "initial state", "accelerations", "state after step").
        quantity: String,
    },
    /// The adaptive step size fell below what floating point can resolve at `t`.
    StepSizeUnderflow {
        /// Time reached.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// The integrator took `max_steps` steps without reaching the end of the span.
    TooManySteps {
        /// Time reached.
        t: f64,
        /// The limit that was hit.
        max_steps: usize,
    },
    /// A request outside what the object can answer, e.g. dense output at a time outside the
    /// integrated span.
    OutOfRange {
        /// What was asked for (e.g. "dense output time").
        quantity: String,
        /// The refused value.
        value: f64,
        /// The valid range, in words.
        valid: String,
    },
    /// A parameter file (feature `io`: the models' TOML files; feature `parallel`: a study's
    /// file, its shard setting and the shard results it merges) could not be read or used: the
    /// file is missing or unreadable, its syntax is wrong, a key is unknown or a value has the
    /// wrong type. A value of the right type but out of its physical range is an
    /// [`InvalidParameter`](Error::InvalidParameter) instead.
    ParameterFile {
        /// Where: the file's path (or the name the caller gave its text), and the key if one
        /// is to blame.
        location: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// A parameter study's setting or its results could not be used (feature `parallel`): a
    /// shard setting (`--shard K/N`, or an array job's environment variables), a results file
    /// read back for a merge, a merge of shards that are not of one study, a study's column
    /// names. The study's own TOML file is a [`ParameterFile`](Error::ParameterFile).
    Study {
        /// Where: the setting (e.g. `--shard`, `environment variable SLURM_ARRAY_TASK_ID`,
        /// `merge`) or the results file and line.
        location: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// Writing a result file (a figure of feature `plot`, a CSV table of feature `io`) failed.
    OutputFile {
        /// The file (or the writer's name) involved.
        path: String,
        /// The operating system's or the encoder's message.
        message: String,
    },
    /// A figure was asked for with nothing drawable in its data (feature `plot`): every point
    /// has a NaN or infinite coordinate, or none is in the plot's domain (a Bode plot's
    /// positive frequencies). Nothing was written.
    NothingToPlot {
        /// The figure's title.
        figure: String,
        /// What the data held and what each point needs.
        reason: String,
    },
    /// An iterative computation stopped without meeting its tolerance: Newton's method for a
    /// static equilibrium (the last iterate is kept so that the caller can inspect or restart
    /// from it), or the QR iteration of an eigenvalue problem.
    NotConverged {
        /// What was being solved (e.g. "static equilibrium at t = 0").
        what: String,
        /// Iterations taken.
        iterations: usize,
        /// The largest residual component at the last iterate (in the equations' units, N or
        /// N·m); NaN for an eigenvalue iteration, which has none to report.
        residual: f64,
        /// The last iterate (empty for an eigenvalue iteration).
        last: Vec<f64>,
        /// Why it stopped, and what to try.
        reason: String,
    },
    /// Holonomic constraints whose Jacobian `Φ_q` has lost rank: redundant constraints, or a
    /// linkage at a dead point ([`constraints`](crate::constraints)).
    SingularConstraints {
        /// Time of the state.
        t: f64,
        /// The first constraint (index into `φ`) that depends on those before it.
        constraint: usize,
        /// Why, and what to do.
        reason: String,
    },
    /// A least-squares identification (`lagrangian::identification`, feature `identify`) whose
    /// targets cannot determine the unknowns: fewer targets than unknowns, or a combination of
    /// the unknowns that moves no target (a singular value of the scaled sensitivity matrix below
    /// the fit's threshold).
    IllPosedFit {
        /// The undetermined combination, as weights on the unknowns in units of their scales
        /// (e.g. `+0.7071·a − 0.7071·b`).
        combination: String,
        /// Its singular value over the largest (0 when the targets are fewer than the
        /// unknowns).
        singular_value_ratio: f64,
        /// Why, and what to do (more targets, or hold one of the combination's unknowns).
        reason: String,
    },
}

impl Error {
    /// The simulated time at which the error happened, if it happened during a computation along
    /// a trajectory.
    ///
    /// ```
    /// use lagrangian::Error;
    /// let e = Error::MassMatrixNotPositiveDefinite { t: 2.5, coordinate: 1, pivot: -0.5 };
    /// assert_eq!(e.time(), Some(2.5));
    /// ```
    pub fn time(&self) -> Option<f64> {
        match self {
            Error::MassMatrixNotPositiveDefinite { t, .. }
            | Error::NonFinite { t, .. }
            | Error::StepSizeUnderflow { t, .. }
            | Error::TooManySteps { t, .. }
            | Error::SingularConstraints { t, .. } => Some(*t),
            _ => None,
        }
    }

    /// The same error, re-timed to `t_reached` (the last time an integration reached with an
    /// accepted state), for an error raised in a trial stage of a step that was never accepted.
    /// A [`NonFinite`](Error::NonFinite) error also records the trial stage's own time
    /// `t_stage` in its quantity, so that nothing is lost; variants without a time are returned
    /// unchanged.
    pub(crate) fn in_trial_stage(self, t_reached: f64, t_stage: f64) -> Self {
        match self {
            Error::NonFinite { quantity, .. } => Error::NonFinite {
                t: t_reached,
                quantity: format!(
                    "{quantity} (in a trial stage at t = {t_stage}, beyond the last accepted \
                     step)"
                ),
            },
            Error::MassMatrixNotPositiveDefinite {
                coordinate, pivot, ..
            } => Error::MassMatrixNotPositiveDefinite {
                t: t_reached,
                coordinate,
                pivot,
            },
            Error::StepSizeUnderflow { h, .. } => Error::StepSizeUnderflow { t: t_reached, h },
            Error::TooManySteps { max_steps, .. } => Error::TooManySteps {
                t: t_reached,
                max_steps,
            },
            other => other,
        }
    }

    /// Shorthand for [`Error::InvalidParameter`].
    pub fn invalid_parameter(
        name: impl Into<String>,
        value: f64,
        expected: impl Into<String>,
    ) -> Self {
        Error::InvalidParameter {
            name: name.into(),
            value,
            expected: expected.into(),
        }
    }

    /// Shorthand for [`Error::InvalidOption`].
    pub fn invalid_option(
        name: impl Into<String>,
        value: f64,
        expected: impl Into<String>,
    ) -> Self {
        Error::InvalidOption {
            name: name.into(),
            value,
            expected: expected.into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidParameter {
                name,
                value,
                expected,
            } => write!(
                f,
                "invalid parameter `{name}` = {}: expected {expected}",
                Short(*value)
            ),
            Error::InvalidOption {
                name,
                value,
                expected,
            } => write!(
                f,
                "invalid option `{name}` = {}: expected {expected}",
                Short(*value)
            ),
            Error::MassMatrixNotPositiveDefinite {
                t,
                coordinate,
                pivot,
            } => {
                if *pivot > 0.0 {
                    write!(
                        f,
                        "mass matrix ∂²T/∂q̇² is singular to working precision at t = {}: the \
                         solve overflowed, with the smallest pivot (relative to M's diagonal) at \
                         coordinate q[{coordinate}], {}",
                        Short(*t),
                        Short(*pivot)
                    )?;
                } else {
                    write!(
                        f,
                        "mass matrix ∂²T/∂q̇² is not positive definite at t = {}: the pivot of \
                         coordinate q[{coordinate}] (its effective mass, the coordinates before \
                         it free, those after it held) is {}, expected > 0",
                        Short(*t),
                        Short(*pivot)
                    )?;
                }
                write!(
                    f,
                    "; the kinetic energy is degenerate there (check for zero masses or \
                     inertias, or a singular configuration)"
                )
            }
            Error::NonFinite { t, quantity } => {
                write!(
                    f,
                    "{quantity} is not finite (NaN or infinite) at t = {}",
                    Short(*t)
                )
            }
            Error::StepSizeUnderflow { t, h } => write!(
                f,
                "step size {h:e} underflowed at t = {}: the problem is stiff or singular there; \
                 loosen rtol/atol or check the model near this time",
                Short(*t)
            ),
            Error::TooManySteps { t, max_steps } => write!(
                f,
                "reached max_steps = {max_steps} at t = {} before the end of the span; \
                 raise max_steps or loosen the tolerances",
                Short(*t)
            ),
            Error::OutOfRange {
                quantity,
                value,
                valid,
            } => write!(
                f,
                "{quantity} = {} is out of range: valid is {valid}",
                Short(*value)
            ),
            Error::ParameterFile { location, message } => {
                write!(f, "parameter file {location}: {message}")
            }
            Error::Study { location, message } => {
                write!(f, "study {location}: {message}")
            }
            Error::OutputFile { path, message } => {
                write!(f, "cannot write {path}: {message}")
            }
            Error::NothingToPlot { figure, reason } => {
                write!(f, "nothing to plot in the figure `{figure}`: {reason}")
            }
            Error::NotConverged {
                what,
                iterations,
                residual,
                last,
                reason,
            } => {
                write!(f, "{what} did not converge after {iterations} iterations")?;
                if !last.is_empty() {
                    write!(f, " (largest residual {residual:e}, last iterate {last:?})")?;
                }
                write!(f, ": {reason}")
            }
            Error::SingularConstraints {
                t,
                constraint,
                reason,
            } => write!(
                f,
                "singular constraint Jacobian Φ_q at t = {}, constraint {constraint}: {reason}",
                Short(*t)
            ),
            Error::IllPosedFit {
                combination,
                singular_value_ratio,
                reason,
            } => write!(
                f,
                "ill-posed fit: the targets do not determine the combination {combination} \
                 (singular value ratio {}): {reason}",
                Short(*singular_value_ratio)
            ),
        }
    }
}

impl std::error::Error for Error {}

/// A model run that failed: why, and everything computed up to there (the outputs at the
/// output times the integration reached; empty if the run was refused before it started).
///
/// `?` converts it into a [`lagrangian::Error`](crate::Error), dropping the partial result,
/// so code that only wants the error keeps working unchanged.
///
/// Its home is the crate root, `lagrangian::SimulationFailure` (the studies take one, and the
/// core uses nothing of the models); `models::SimulationFailure` is a re-export of it.
pub struct SimulationFailure<T> {
    /// Why the run stopped; [`Error::time`] gives the time for integration errors (the time
    /// the solution reached).
    pub error: Error,
    /// What was computed before the failure (boxed, so that `Result<T, SimulationFailure<T>>`
    /// stays small).
    pub partial: Box<T>,
}

impl<T> SimulationFailure<T> {
    #[cfg_attr(not(feature = "models"), allow(dead_code))]
    pub(crate) fn new(error: Error, partial: T) -> Self {
        SimulationFailure {
            error,
            partial: Box::new(partial),
        }
    }
}

impl<T> fmt::Display for SimulationFailure<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.error.fmt(f)
    }
}

impl<T> fmt::Debug for SimulationFailure<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SimulationFailure")
            .field("error", &self.error)
            .finish_non_exhaustive()
    }
}

impl<T> std::error::Error for SimulationFailure<T> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.error)
    }
}

impl<T> From<SimulationFailure<T>> for Error {
    fn from(f: SimulationFailure<T>) -> Self {
        f.error
    }
}

/// A number in the short form the messages use: the shortest decimal that reads back as the
/// same `f64` when `1e-4 ≤ |x| < 1e6` (or `x = 0`), else scientific notation (`1e308`, not 309
/// digits; `2.5e-7`). `NaN`, `inf` and `-inf` as Rust prints them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Short(pub(crate) f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let a = x.abs();
        if !x.is_finite() || x == 0.0 || (1e-4..1e6).contains(&a) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// A number as the crate's result files write it (the solution CSV of `output`, the studies'
/// CSV): the shortest decimal that reads back as the same `f64` (Rust's `{}`, or `{:e}` for
/// magnitudes outside `[1e-4, 1e15)`, so that `1e-300` is not 300 digits), with `.0` after a
/// whole number so that a reader guessing types (pandas, DuckDB, Polars) takes the column as
/// floating point. `NaN`, `inf`, `-inf` as Rust prints them (pandas and NumPy read all three).
#[cfg_attr(not(any(feature = "io", feature = "parallel")), allow(dead_code))]
pub(crate) fn round_trip(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() {
        format!("{v}")
    } else if v == 0.0 || (1e-4..1e15).contains(&a) {
        let s = format!("{v}");
        if s.contains('.') {
            s
        } else {
            s + ".0"
        }
    } else {
        format!("{v:e}")
    }
}

/// The factor of largest magnitude among `factors`: the one to name when a product of valid
/// parameters overflows (in practice one value is absurdly large, the one a user mistyped).
#[cfg_attr(not(feature = "models"), allow(dead_code))]
pub(crate) fn largest<'a>(factors: &[(&'a str, f64)]) -> (&'a str, f64) {
    factors
        .iter()
        .copied()
        .fold(("", 0.0), |a, b| if b.1.abs() > a.1.abs() { b } else { a })
}

/// Checks that `value` is finite and strictly positive; the common case of model parameters.
pub(crate) fn require_positive(name: &str, value: f64, unit: &str) -> Result<f64, Error> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid_parameter(
            name,
            value,
            format!("a finite value > 0 {unit}"),
        ))
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn require_non_negative(name: &str, value: f64, unit: &str) -> Result<f64, Error> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid_parameter(
            name,
            value,
            format!("a finite value ≥ 0 {unit}"),
        ))
    }
}

/// Checks that `value` is finite (any sign).
pub(crate) fn require_finite(name: &str, value: f64, unit: &str) -> Result<f64, Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::invalid_parameter(
            name,
            value,
            format!("a finite value {unit}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_are_short() {
        for (x, text) in [
            (1e308, "1e308"),
            (-2.5e-7, "-2.5e-7"),
            (45.0, "45"),
            (1e6, "1e6"),
            (999_999.5, "999999.5"),
            (1e-4, "0.0001"),
            (0.1 + 0.2, "0.30000000000000004"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(Short(x).to_string(), text);
        }
        let e = Error::invalid_parameter("m4", 1e308, "a finite mass");
        assert_eq!(
            e.to_string(),
            "invalid parameter `m4` = 1e308: expected a finite mass"
        );
    }
}
