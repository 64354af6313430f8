//! Machine models, each a plain implementation of [`Lagrangian`](crate::Lagrangian), and the
//! drive, brake and friction characteristics they share.
//!
//! The two machines of the papers, [`pile_press`] and [`boom_lift`], are behind the default
//! feature `models`; [`drives`] is always there (the command shaping of [`crate::shaping`] and
//! a user's own models build on it).

#[cfg(feature = "models")]
#[cfg_attr(docsrs, doc(cfg(feature = "models")))]
pub mod boom_lift;
pub mod drives;
#[cfg(feature = "models")]
#[cfg_attr(docsrs, doc(cfg(feature = "models")))]
pub mod pile_press;

use crate::Error;
use std::fmt;

/// A model run that failed: why, and everything computed up to there (the outputs at the
/// output times the integration reached; empty if the run was refused before it started).
///
/// `?` converts it into a [`lagrangian::Error`](crate::Error), dropping the partial result,
/// so code that only wants the error keeps working unchanged.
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

/// What a paper's value is to a model, in the comparison tables of both machines
/// (`pile_press::comparison`, `boom_lift::scenario::comparison`): every row says whether the
/// paper's value went into the model, was the target of a calibration, or is a prediction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Basis {
    /// The paper's value is a model input, or follows exactly from the inputs (the static
    /// equilibrium, a set-point).
    Input,
    /// A calibration targeted this value (or a value it determines exactly, as `F_max` and `k`
    /// of one window): its agreement is by construction, not a reproduction.
    Fitted,
    /// Used in no fit: the row is a prediction of the model.
    HeldOut,
}

impl Basis {
    /// The label of the comparison tables' `basis` column.
    pub fn label(self) -> &'static str {
        match self {
            Basis::Input => "input",
            Basis::Fitted => "fitted to this row",
            Basis::HeldOut => "held out",
        }
    }
}
