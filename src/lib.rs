//! # lagrangian
//!
//! Exact equations of motion of a mechanical system from its energies alone, and one integrator
//! to run them.
//!
//! You write the kinetic energy `T(t, q, q̇)`, the potential energy `U(t, q)`, the Rayleigh
//! dissipation function `Φ(t, q, q̇)` and the non-conservative generalised forces `Q(t, q, q̇)` of
//! your machine as ordinary Rust, generic over the scalar type ([`Lagrangian`]). The crate
//! evaluates them with forward-mode dual numbers (`num-dual`) and derives Lagrange's equations
//!
//! ```text
//! d/dt(∂T/∂q̇) − ∂T/∂q + ∂Φ/∂q̇ + ∂U/∂q = Q
//! ```
//!
//! exactly — the mass matrix, the Coriolis/centrifugal/gyroscopic and rheonomic terms, the
//! dissipation forces, the potential gradient — with no finite differences and no hand algebra
//! ([`Dynamics`]).
//!
//! ```
//! use lagrangian::{DualScalar, Dynamics, Lagrangian};
//! use nalgebra::{vector, SVector};
//!
//! /// A planar double pendulum of two point masses on massless rods.
//! struct DoublePendulum { m1: f64, m2: f64, l1: f64, l2: f64, g: f64 }
//!
//! impl Lagrangian<2> for DoublePendulum {
//!     fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
//!         let v1sq = qd[0] * qd[0] * (self.l1 * self.l1);
//!         let v2sq = v1sq
//!             + qd[1] * qd[1] * (self.l2 * self.l2)
//!             + qd[0] * qd[1] * (q[0] - q[1]).cos() * (2.0 * self.l1 * self.l2);
//!         v1sq * (0.5 * self.m1) + v2sq * (0.5 * self.m2)
//!     }
//!     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
//!         -(q[0].cos() * ((self.m1 + self.m2) * self.l1) + q[1].cos() * (self.m2 * self.l2)) * self.g
//!     }
//! }
//!
//! let p = DoublePendulum { m1: 1.0, m2: 1.0, l1: 1.0, l2: 1.0, g: 9.81 };
//! let (q, qd) = (vector![0.5, -0.2], vector![0.1, 0.3]);
//! let qdd = p.accelerations(0.0, &q, &qd)?;
//! let m = p.mass_matrix(0.0, &q, &qd);
//! assert!((m[(0, 1)] - (0.7_f64).cos()).abs() < 1e-15); // m2·l1·l2·cos(q1 − q2)
//! assert!(p.power_balance(0.0, &q, &qd)?.relative_residual().abs() < 1e-12);
//! # let _ = qdd;
//! # Ok::<(), lagrangian::Error>(())
//! ```
//!
//! Closed kinematic loops: holonomic constraints `φ(t, q) = 0` with Lagrange multipliers, and
//! drift-free integration on the constraint manifold ([`constraints`]).
//!
//! See [`docs/dynamics.md`] in the repository for the derivation, and its [`examples/`] folder.
//!
//! [`docs/dynamics.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/dynamics.md
//! [`examples/`]: https://github.com/lagrangian-rs/lagrangian/tree/main/examples

#![warn(missing_docs)]
#![warn(missing_debug_implementations)]

// The README's usage example is compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

pub mod analysis;
pub mod bodies;
pub mod constraints;
mod dynamics;
mod error;
pub mod functions;
pub mod integrate;
mod jet;
pub mod kinematics;
mod kinetic_jet;
mod lagrangian;
pub mod linear;
pub mod models;
#[cfg(feature = "io")]
pub mod output;
#[cfg(feature = "plot")]
pub mod plot;
pub mod sensitivity;
pub mod shaping;
mod spd;
#[cfg(feature = "parallel")]
pub mod study;

pub use dynamics::{
    derive_equations_of_motion, derive_equations_of_motion_num_dual, Dynamics, Energy,
    EquationsOfMotion, PowerBalance,
};
pub use error::Error;
pub use lagrangian::{DualScalar, Lagrangian};

/// Re-exported so that users name the same `nalgebra` and `num-dual` the crate was built with.
///
/// The types and traits work through the re-export (`lagrangian::nalgebra::SVector`), but
/// nalgebra's constructor macros (`vector!`, `matrix!`, …) expand to paths that start with
/// `nalgebra::` and so fail in a crate that does not itself depend on nalgebra (E0433). Add
/// `nalgebra = "0.35"` to your own `[dependencies]`, the same minor version as this crate's, so
/// that cargo resolves both to one `0.35.x` and your `SVector` is the crate's `SVector` (with a
/// different minor version they would be two distinct types), and write `use nalgebra::…`, as
/// every example here does.
pub use nalgebra;
pub use num_dual;
