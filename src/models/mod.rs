//! Machine models, each a plain implementation of [`Lagrangian`](crate::Lagrangian), and the
//! drive, brake and friction characteristics they share.
//!
//! The two machines of the papers, `pile_press` and `boom_lift`, are behind the default
//! feature `models`; [`drives`] is always there (a user's own models build on it).
//!
//! The models sit on top of the core: they use [`crate::profile`], [`crate::shaping`],
//! [`crate::integrate`] and the rest, and no module outside `models` uses them
//! (docs/design.md, "The import graph"; `tests/source_tree.rs` checks it).

#[cfg(feature = "models")]
#[cfg_attr(docsrs, doc(cfg(feature = "models")))]
pub mod boom_lift;
pub mod drives;
#[cfg(feature = "models")]
#[cfg_attr(docsrs, doc(cfg(feature = "models")))]
pub mod pile_press;

/// A model run that failed, re-exported from its home [`crate::SimulationFailure`] (the
/// core's, so that the studies can take one without depending on the models).
#[doc(no_inline)]
pub use crate::error::SimulationFailure;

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
