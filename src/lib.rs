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
//! # Constants in the energies: `f64` on the right
//!
//! The energies are generic over the dual type `D`, and Rust lets no crate define `f64 * D`
//! (the `Mul` impl would be for a foreign type over a type parameter), so `0.5 * m * v * v`
//! with `v: D` does not compile:
//!
//! ```compile_fail,E0277
//! use lagrangian::DualScalar;
//! fn kinetic<D: DualScalar>(m: f64, v: D) -> D {
//!     0.5 * m * v * v // error[E0277]: cannot multiply `f64` by `D`
//! }
//! ```
//!
//! Gather the constants in one `f64` and put it on the right of the dual value, or make a dual
//! constant with `D::from`; both are exact:
//!
//! ```
//! use lagrangian::DualScalar;
//! fn kinetic<D: DualScalar>(m: f64, v: D) -> D {
//!     v * v * (0.5 * m) // or D::from(0.5 * m) * v * v
//! }
//! assert_eq!(kinetic(2.0, 3.0_f64), 9.0);
//! ```
//!
//! # I want to … → use …
//!
//! The front doors are the [`Lagrangian`] trait, [`Dynamics`] and, to run a model in time,
//! [`Solver::simulate`](integrate::Solver::simulate) over a
//! [`LagrangianProblem`](integrate::LagrangianProblem) (or
//! [`solve_lagrangian`](integrate::Solver::solve_lagrangian) for a plain run with no events).
//! [`Solver::solve`](integrate::Solver::solve) with a [`Problem`](integrate::Problem) and its
//! [`Event`](integrate::Event)s is the lower-level first-order route (any `ẋ = f(t, x)`, which
//! the Lagrangian route runs on: hence the `2` of `Solution<N, 2>`, whose state is the `N × 2`
//! matrix `[q | q̇]`, read with [`q`](integrate::Solution::q) and
//! [`qd`](integrate::Solution::qd)).
//!
//! | I want to … | use |
//! |---|---|
//! | describe a machine by its energies `T`, `U`, `Φ` and forces `Q` | [`Lagrangian`] |
//! | … by its rigid bodies' poses (centres of mass, orientations, inertias) | [`bodies`] |
//! | … by mass-point and rotor positions | [`kinematics`] |
//! | get `M`, the velocity terms, `q̈`, the energy and the power balance at a state | [`Dynamics`] |
//! | run it in time, with output times, events (and actions that change the state) and integrals | [`integrate`]: [`Solver::simulate`](integrate::Solver::simulate) with [`Dopri5`](integrate::Dopri5), [`Rodas4`](integrate::Rodas4) (stiff) or [`Rk4`](integrate::Rk4) |
//! | keep the energy books of a run: the work of `Q`, the dissipation, the work of prescribed motions, the jumps at restarts, and the residual of the balance | [`energy::energy_balance`] |
//! | integrate any first-order ODE `ẋ = f(t, x)` | [`integrate`]: [`OdeSystem`](integrate::OdeSystem), [`Solver::solve`](integrate::Solver::solve) (lower-level) |
//! | the static equilibrium, the linearisation (M, C, K), modes, receptances | [`linear`] |
//! | peaks, means, dynamic coefficients of sampled results | [`analysis`] |
//! | a piecewise-linear set-point profile (a lever ramped up, a flow ramped down) | [`profile`] |
//! | shape a command to cancel a mode's vibration (ZV, ZVD, EI) | [`shaping`] |
//! | derivatives with respect to parameters, of the equations and of whole runs | [`sensitivity`] |
//! | fit unknown parameters to measured or reported values, with intervals and held-out checks | `identification` (feature `identify`) |
//! | functions with exact derivatives where num-dual's are NaN | [`functions`] |
//! | the papers' machines, and drive, brake and friction laws | [`models`] (the machines: feature `models`) |
//! | write a CSV of a solution, with named columns and units; run metadata | `output` (feature `io`) |
//! | draw SVG line charts | `plot` (feature `plot`) |
//! | run a parameter study on all cores, shard it over a cluster | `study` (feature `parallel`) |
//! | know what went wrong | [`Error`], the one error type |
//!
//! # Features
//!
//! Every feature-gated item is marked with its feature in these docs (on docs.rs, built with
//! all features).
//!
//! | feature | default | what it adds |
//! |---|---|---|
//! | `models` | on | `models::pile_press` (ZYJ860B) and `models::boom_lift` (JLG 660SJ); `models::drives` is always there |
//! | `plot` | on | `plot`: SVG figures (plotters) |
//! | `io` | on | `output`, the models' TOML parameter files, JSON summaries, serde derives; with `parallel`: `study::spec` and with `models` too `study::machines`; with `plot`: `study::figure` |
//! | `parallel` | on | `study`: parameter studies on rayon, with a progress bar (indicatif), CSV results |
//! | `parquet` | off | `study::output::write_parquet` (the parquet crate, no arrow) |
//!
//! [`docs/dynamics.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/dynamics.md
//! [`examples/`]: https://github.com/lagrangian-rs/lagrangian/tree/main/examples

#![warn(missing_docs)]
#![warn(missing_debug_implementations)]
// docs.rs (nightly rustdoc, `--cfg docsrs`): mark each feature-gated item with its feature.
#![cfg_attr(docsrs, feature(doc_cfg))]

// The README's usage example is compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

pub mod analysis;
pub mod bodies;
pub mod constraints;
mod dynamics;
pub mod energy;
mod error;
pub mod functions;
#[cfg(feature = "identify")]
#[cfg_attr(docsrs, doc(cfg(feature = "identify")))]
pub mod identification;
pub mod integrate;
mod jet;
pub mod kinematics;
mod kinetic_jet;
mod lagrangian;
pub mod linear;
pub mod models;
#[cfg(feature = "io")]
#[cfg_attr(docsrs, doc(cfg(feature = "io")))]
pub mod output;
#[cfg(feature = "plot")]
#[cfg_attr(docsrs, doc(cfg(feature = "plot")))]
pub mod plot;
pub mod profile;
pub mod sensitivity;
pub mod shaping;
mod spd;
#[cfg(feature = "parallel")]
#[cfg_attr(docsrs, doc(cfg(feature = "parallel")))]
pub mod study;

pub use dynamics::{
    derive_equations_of_motion, derive_equations_of_motion_num_dual, Dynamics, Energy,
    EquationsOfMotion, PowerBalance,
};
pub use error::{Error, SimulationFailure};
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
