//! Backward integration (`t_end < t0`): every method integrates `s = −t` forward, with the
//! right-hand side `−f(−s, x)`, and the result is mapped back to `t`.
//!
//! Why a change of variable and not steppers that take negative steps: the three methods, the
//! driver (stop times, output times, event location) and the step-size controllers then keep
//! one code path, already tested forward; the only new code is this mapping, which is exact
//! (a negation of times; the states are the same numbers).

use super::problem::Problem;
use super::solution::{Failure, Solution};
use super::OdeSystem;
use crate::Error;
use nalgebra::SMatrix;

/// `ẋ = f(t, x)` in the time `s = −t`: `dx/ds = −f(−s, x)`.
pub(crate) struct Reversed<'s, S: ?Sized>(pub(crate) &'s S);

impl<S: OdeSystem<R, C> + ?Sized, const R: usize, const C: usize> OdeSystem<R, C>
    for Reversed<'_, S>
{
    #[inline]
    fn rhs(&self, s: f64, x: &SMatrix<f64, R, C>) -> Result<SMatrix<f64, R, C>, Error> {
        match self.0.rhs(-s, x) {
            Ok(f) => Ok(-f),
            // The model's error carries its own time t; inside the run every time is s.
            Err(e) => Err(negate_times(e)),
        }
    }
    fn project(&self, s: f64, x: &mut SMatrix<f64, R, C>) -> Result<bool, Error> {
        self.0.project(-s, x).map_err(negate_times)
    }
}

/// The error with its time (and step) negated: from `t` to `s = −t` or back.
pub(crate) fn negate_times(e: Error) -> Error {
    match e {
        Error::MassMatrixNotPositiveDefinite {
            t,
            coordinate,
            pivot,
        } => Error::MassMatrixNotPositiveDefinite {
            t: -t,
            coordinate,
            pivot,
        },
        Error::NonFinite { t, quantity } => Error::NonFinite { t: -t, quantity },
        Error::StepSizeUnderflow { t, h } => Error::StepSizeUnderflow { t: -t, h: -h },
        Error::TooManySteps { t, max_steps } => Error::TooManySteps { t: -t, max_steps },
        other => other,
    }
}

/// Solves a backward `problem` with `forward`, a forward run of the same method on the
/// time-reversed problem (whose system must be [`Reversed`]), and maps the result back.
pub(crate) fn solve<const R: usize, const C: usize>(
    problem: &Problem<'_, R, C>,
    forward: impl FnOnce(&Problem<'_, R, C>) -> Result<Solution<R, C>, Failure<R, C>>,
) -> Result<Solution<R, C>, Failure<R, C>> {
    let reversed = problem.time_reversed();
    match forward(&reversed) {
        Ok(sol) => Ok(sol.time_reversed()),
        Err(f) => {
            let error = match negate_times(f.error) {
                // The integrator's own messages name the trial stage's time in the run's
                // variable; say so rather than rewrite the text.
                Error::NonFinite { t, quantity } if quantity.contains("t = ") => Error::NonFinite {
                    t,
                    quantity: format!(
                        "{quantity} [backward run: times inside this message are s = −t]"
                    ),
                },
                other => other,
            };
            Err(Failure {
                error,
                partial: Box::new(f.partial.time_reversed()),
            })
        }
    }
}
