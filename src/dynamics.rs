//! Exact equations of motion derived from `T`, `U` and `Φ` by forward-mode automatic
//! differentiation.
//!
//! Lagrange's equations (eq. (1) of the pile-press paper) expand to
//!
//! ```text
//! M(t,q,q̇)·q̈ + h(t,q,q̇) + ∂Φ/∂q̇ + ∂U/∂q = Q
//! M = ∂²T/∂q̇²                                  (mass matrix)
//! h = (∂²T/∂q̇∂q)·q̇ + ∂²T/∂q̇∂t − ∂T/∂q            (Coriolis, centrifugal, gyroscopic, rheonomic)
//! ```
//!
//! The terms come from three evaluations (see [`docs/dynamics.md`] for the derivation):
//!
//! | quantity                                  | number                 | seeds                                        |
//! |-------------------------------------------|------------------------|----------------------------------------------|
//! | `T`, `∂T/∂q`, `M`, `(∂²T/∂q̇∂q)q̇ + ∂²T/∂q̇∂t` | `KineticJet<S, N>`     | `qⱼ`: ∂/∂q = eⱼ, d/ds = q̇ⱼ; `q̇ⱼ`: ∂/∂q̇ = eⱼ; `t`: d/ds = 1 |
//! | `∂U/∂q`                                   | `DualSVec<S, N>`       | `qⱼ` ← eⱼ                                    |
//! | `∂Φ/∂q̇`                                   | `DualSVec<S, N>`       | `q̇ⱼ` ← eⱼ                                    |
//!
//! The convective terms are a Jacobian–vector product: the derivative of the momentum
//! `p = ∂T/∂q̇` along the motion `(ṫ, q̇) = (1, q̇)` at fixed `q̇`, without forming the N×N block
//! `∂²T/∂q̇∂q`. The jet records which of its parts each value can have, so that the Hessian in `q̇`
//! is formed only where two velocity-dependent values are multiplied (`src/kinetic_jet.rs`).
//! Dual numbers propagate derivatives by the chain rule to machine precision, so the result is
//! exact up to floating-point rounding: there is no truncation error to tune. The route before
//! it, num-dual's types alone, is [`derive_equations_of_motion_num_dual`].
//!
//! [`docs/dynamics.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/dynamics.md

use crate::kinetic_jet::KineticJet;
use crate::spd;
use crate::{DualScalar, Error, Lagrangian};
use nalgebra::{Const, SMatrix, SVector, U1};
use num_dual::{Dual, Dual2Vec, Dual64, DualVec};

/// First-order dual over N variables: gradients.
pub(crate) type Grad<const N: usize> = DualVec<f64, Const<N>>;
/// The same over an inner scalar `S` (`f64`, or a dual number when the terms themselves are
/// differentiated).
type GradOf<S, const N: usize> = DualVec<S, Const<N>>;
type HessOf<S, const N: usize> = Dual2Vec<S, Const<N>>;
type GradDirOf<S, const N: usize> = DualVec<Dual<S>, Const<N>>;
/// The number of the generic path's pass over `T` (`src/kinetic_jet.rs`).
type KJet<S, const N: usize> = KineticJet<S, Const<N>>;

/// All terms of Lagrange's equations at one state, from one set of dual passes, and the energies
/// the passes computed on the way.
///
/// `mass_matrix · q̈ = generalized_forces − velocity_terms − dissipation_forces − potential_gradient`.
///
/// `S` is the scalar of the state: `f64` for a right-hand side; a dual number over `q` or `q̇`
/// when the linearisation ([`crate::linear`]) differentiates every term.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "io",
    serde(bound(
        serialize = "S: nalgebra::Scalar + serde::Serialize",
        deserialize = "S: nalgebra::Scalar + serde::Deserialize<'de>"
    ))
)]
pub struct EquationsOfMotion<const N: usize, S = f64> {
    /// `M = ∂²T/∂q̇²`, symmetric.
    pub mass_matrix: SMatrix<S, N, N>,
    /// `h = (∂²T/∂q̇∂q)·q̇ + ∂²T/∂q̇∂t − ∂T/∂q`: Coriolis, centrifugal and gyroscopic terms and, for
    /// rheonomic systems, the explicit time derivative of the momentum.
    pub velocity_terms: SVector<S, N>,
    /// `∂Φ/∂q̇`.
    pub dissipation_forces: SVector<S, N>,
    /// `∂U/∂q`.
    pub potential_gradient: SVector<S, N>,
    /// `Q(t, q, q̇)` as the model returns it.
    pub generalized_forces: SVector<S, N>,
    /// The value of `T` at the state (J). A derivative of a non-finite energy can be finite
    /// (the derivative of a NaN constant is 0), so [`accelerations`](Self::accelerations)
    /// checks the values too.
    pub kinetic_energy: S,
    /// The value of `U` at the state (J).
    pub potential_energy: S,
    /// The value of `Φ` at the state (W).
    pub dissipation: S,
}

impl<const N: usize, S: DualScalar> EquationsOfMotion<N, S> {
    /// The right-hand side `Q − h − ∂Φ/∂q̇ − ∂U/∂q` of `M·q̈ = …`.
    pub fn forcing(&self) -> SVector<S, N> {
        self.generalized_forces
            - self.velocity_terms
            - self.dissipation_forces
            - self.potential_gradient
    }
}

impl<const N: usize> EquationsOfMotion<N> {
    /// Solves `M·q̈ = forcing` by Cholesky factorisation in its `LDLᵀ` form. `t` is only used
    /// to label an error.
    ///
    /// # Errors
    /// [`Error::NonFinite`] if `M`, the forcing, or the value of `T`, `U` or `Φ` is NaN or ∞;
    /// [`Error::MassMatrixNotPositiveDefinite`] if the factorisation meets a pivot ≤ 0 (naming its
    /// coordinate and value).
    pub fn accelerations(&self, t: f64) -> Result<SVector<f64, N>, Error> {
        let rhs = self.forcing();
        // The common case pays no search: one branch-free test of every term, of the energies
        // and of the forcing (a sum of finite terms can overflow), then the solve.
        let finite = all_finite(self.mass_matrix.as_slice())
            & all_finite(self.generalized_forces.as_slice())
            & all_finite(self.velocity_terms.as_slice())
            & all_finite(self.dissipation_forces.as_slice())
            & all_finite(self.potential_gradient.as_slice())
            & all_finite(&[self.kinetic_energy, self.potential_energy, self.dissipation])
            & all_finite(rhs.as_slice());
        if !finite {
            return Err(self.non_finite_term(t));
        }
        // The factorisation can also succeed on a matrix so ill-conditioned that the solve
        // overflows: that is refused the same way.
        spd::solve(&self.mass_matrix, &rhs)
            .filter(|qdd| all_finite(qdd.as_slice()))
            .ok_or_else(|| spd::not_positive_definite(t, &self.mass_matrix))
    }

    /// The error for the first term (or the forcing) that is not finite: the search that
    /// [`accelerations`](Self::accelerations) skips on its common path, run only once the
    /// branch-free test has failed.
    #[cold]
    fn non_finite_term(&self, t: f64) -> Error {
        for (what, value) in [
            ("kinetic energy T", self.kinetic_energy),
            ("potential energy U", self.potential_energy),
            ("dissipation function Φ", self.dissipation),
        ] {
            if !value.is_finite() {
                return Error::NonFinite {
                    t,
                    quantity: format!("{what} = {value}"),
                };
            }
        }
        if let Some(k) = self.mass_matrix.iter().position(|x| !x.is_finite()) {
            return Error::NonFinite {
                t,
                quantity: format!("mass matrix entry ({}, {})", k % N, k / N),
            };
        }
        for (what, v) in [
            ("generalised force Q", &self.generalized_forces),
            ("velocity term h", &self.velocity_terms),
            ("dissipation force ∂Φ/∂q̇", &self.dissipation_forces),
            ("potential gradient ∂U/∂q", &self.potential_gradient),
        ] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Error::NonFinite {
                    t,
                    quantity: format!("{what} [{i}] = {}", v[i]),
                };
            }
        }
        Error::NonFinite {
            t,
            quantity: "forcing Q − h − ∂Φ/∂q̇ − ∂U/∂q (the sum overflows)".into(),
        }
    }
}

/// `true` if every value is finite, without a branch per entry (so that it vectorises).
#[inline]
fn all_finite(values: &[f64]) -> bool {
    !values.iter().fold(false, |bad, x| bad | !x.is_finite())
}

/// The energies at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct Energy {
    /// Kinetic energy `T` (J).
    pub kinetic: f64,
    /// Potential energy `U` (J).
    pub potential: f64,
    /// `T + U` (J): the mechanical energy of a natural (scleronomic) system.
    pub total: f64,
    /// Jacobi's energy function `h = q̇·∂T/∂q̇ − T + U` (J). It equals `T + U` when T is
    /// homogeneous quadratic in q̇; for rheonomic systems it is the quantity that balances.
    pub jacobi: f64,
}

/// The terms of the power balance `dh/dt = Q·q̇ − ∂Φ/∂q̇·q̇ − ∂L/∂t` at one state, with
/// `h` Jacobi's energy function and `L = T − U`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub struct PowerBalance {
    /// `dh/dt` along the motion, from a directional derivative of `h` along `(1, q̇, q̈)` (W).
    pub energy_rate: f64,
    /// `Q·q̇`: power of the non-conservative forces (W).
    pub generalized_force_power: f64,
    /// `∂Φ/∂q̇·q̇` (W) (= 2Φ when Φ is quadratic in q̇).
    pub dissipated_power: f64,
    /// `∂L/∂t = ∂T/∂t − ∂U/∂t` (W): power fed in by prescribed motions.
    pub explicit_time_power: f64,
    /// The scale against which rounding in the residual is measured (W): the largest magnitude
    /// among all the terms summed on either side (including the parts of `dh/dt`: `q̈·p`, `q̇·ṗ`,
    /// `dT/dt`, `dU/dt`) and the largest speed times the largest force of Lagrange's equations
    /// (`M q̈`, `h`, `∂Φ/∂q̇`, `∂U/∂q`, `Q`), which keeps the scale honest at turning points where
    /// every power vanishes.
    pub scale: f64,
}

impl PowerBalance {
    /// `dh/dt − (Q·q̇ − ∂Φ/∂q̇·q̇ − ∂L/∂t)`: zero, to rounding, when the accelerations satisfy the
    /// equations of motion of the energies.
    pub fn residual(&self) -> f64 {
        self.energy_rate
            - (self.generalized_force_power - self.dissipated_power - self.explicit_time_power)
    }

    /// [`residual`](Self::residual) divided by [`scale`](Self::scale) (or by 1 W if every term
    /// vanishes), so that it can be compared with a relative tolerance.
    pub fn relative_residual(&self) -> f64 {
        self.residual() / if self.scale > 0.0 { self.scale } else { 1.0 }
    }
}

/// Derived dynamics of every [`Lagrangian`]: implemented for all of them by a blanket impl.
///
/// ```
/// use lagrangian::{DualScalar, Dynamics, Lagrangian};
/// use nalgebra::{vector, SVector};
///
/// /// A mass on a spring with a viscous damper.
/// struct Oscillator { m: f64, k: f64, c: f64 }
/// impl Lagrangian<1> for Oscillator {
///     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
///         qd[0] * qd[0] * (0.5 * self.m)
///     }
///     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
///         q[0] * q[0] * (0.5 * self.k)
///     }
///     fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
///         qd[0] * qd[0] * (0.5 * self.c)
///     }
/// }
///
/// let s = Oscillator { m: 2.0, k: 50.0, c: 3.0 };
/// let (q, qd) = (vector![0.1], vector![-0.4]);
/// assert_eq!(s.mass_matrix(0.0, &q, &qd)[(0, 0)], 2.0);
/// let qdd = s.accelerations(0.0, &q, &qd)?;
/// assert!((qdd[0] - (-50.0 * 0.1 + 3.0 * 0.4) / 2.0).abs() < 1e-14);
/// let e = s.energy(0.0, &q, &qd);
/// assert!((e.total - (0.5 * 2.0 * 0.16 + 0.5 * 50.0 * 0.01)).abs() < 1e-14);
/// assert!(s.power_balance(0.0, &q, &qd)?.relative_residual().abs() < 1e-14);
/// # Ok::<(), lagrangian::Error>(())
/// ```
pub trait Dynamics<const N: usize> {
    /// The mass matrix `M = ∂²T/∂q̇²` (symmetric).
    fn mass_matrix(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N>;

    /// The generalised momenta `p = ∂T/∂q̇`.
    fn momenta(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N>;

    /// The velocity-dependent terms `h = (∂²T/∂q̇∂q)·q̇ + ∂²T/∂q̇∂t − ∂T/∂q`: Coriolis,
    /// centrifugal and gyroscopic forces, and the rheonomic term `∂²T/∂q̇∂t`.
    fn velocity_terms(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N>;

    /// The dissipative forces `∂Φ/∂q̇`.
    fn dissipation_forces(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, N>;

    /// The potential gradient `∂U/∂q`.
    fn potential_gradient(&self, t: f64, q: &SVector<f64, N>) -> SVector<f64, N>;

    /// The generalised accelerations `q̈ = M⁻¹(Q − h − ∂Φ/∂q̇ − ∂U/∂q)`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] if an input or a derived term is NaN or ∞,
    /// [`Error::MassMatrixNotPositiveDefinite`] if `M` cannot be factorised as `LDLᵀ` with
    /// positive pivots; both carry `t`.
    fn accelerations(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, Error>;

    /// Kinetic, potential, total (`T + U`) and Jacobi (`q̇·∂T/∂q̇ − T + U`) energy.
    fn energy(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> Energy;

    /// The power balance at a state, with `q̈` from [`accelerations`](Self::accelerations).
    ///
    /// `dh/dt` is computed by its own dual pass along `(1, q̇, q̈)`, independent of the one that
    /// builds `M` and `h`, so the residual checks the whole chain.
    ///
    /// # Errors
    /// As [`accelerations`](Self::accelerations).
    fn power_balance(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<PowerBalance, Error>;

    /// The power balance with accelerations supplied by the caller, e.g. from hand-derived
    /// equations of motion or another code: a non-zero residual shows that they do not belong to
    /// these energies.
    fn power_balance_with(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> PowerBalance;
}

/// Lifts an f64 vector to duals with no derivative part.
fn constant<D: DualScalar, const N: usize>(x: &SVector<f64, N>) -> SVector<D, N> {
    x.map(D::from)
}

/// `∂T/∂q̇` and its derivative along the motion direction `(ṫ, q̇, q̈) = (1, q̇, qdd)`.
///
/// Returns `(T, dT/ds, p, dp/ds)`. With `qdd = 0` the last is `(∂²T/∂q̇∂q)q̇ + ∂²T/∂q̇∂t`.
fn momentum_along<L: Lagrangian<N> + ?Sized, S: DualScalar, const N: usize>(
    l: &L,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    qdd: &SVector<S, N>,
) -> (S, S, SVector<S, N>, SVector<S, N>) {
    let td = GradDirOf::<S, N>::from_re(Dual::new(t, S::one()));
    let qs =
        SVector::<GradDirOf<S, N>, N>::from_fn(|i, _| GradDirOf::from_re(Dual::new(q[i], qd[i])));
    let qds = SVector::<GradDirOf<S, N>, N>::from_fn(|i, _| {
        GradDirOf::from_re(Dual::new(qd[i], qdd[i])).derivative(i)
    });
    let tk = l.kinetic_energy(td, &qs, &qds);
    let grad = tk.eps.unwrap_generic(Const::<N>, U1);
    (tk.re.re, tk.re.eps, grad.map(|d| d.re), grad.map(|d| d.eps))
}

/// `M = ∂²T/∂q̇²`, `p = ∂T/∂q̇` and `T` from one second-order pass.
fn mass_matrix_and_momenta<L: Lagrangian<N> + ?Sized, S: DualScalar, const N: usize>(
    l: &L,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> (SMatrix<S, N, N>, SVector<S, N>, S) {
    let qs = q.map(HessOf::<S, N>::from_re);
    let qds = SVector::<HessOf<S, N>, N>::from_fn(|i, _| HessOf::from_re(qd[i]).derivative(i));
    let tk = l.kinetic_energy(HessOf::from_re(t), &qs, &qds);
    let m = tk.v2.unwrap_generic(Const::<N>, Const::<N>);
    let p = tk.v1.unwrap_generic(U1, Const::<N>).transpose();
    // The product rule builds M[i][j] and M[j][i] from the same terms in different orders, so
    // they can differ in the last bit; the solve reads one triangle only.
    ((m + m.transpose()) * S::from(0.5), p, tk.re)
}

/// `∂T/∂q` from one first-order pass over q.
fn kinetic_gradient<L: Lagrangian<N> + ?Sized, S: DualScalar, const N: usize>(
    l: &L,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> SVector<S, N> {
    let tt = GradOf::<S, N>::from_re(t);
    let qs = SVector::<GradOf<S, N>, N>::from_fn(|i, _| GradOf::from_re(q[i]).derivative(i));
    let qds = qd.map(GradOf::<S, N>::from_re);
    l.kinetic_energy(tt, &qs, &qds)
        .eps
        .unwrap_generic(Const::<N>, U1)
}

/// What [`kinetic_terms`] yields, by num-dual's passes: `M` and `T` from the `Dual2SVec` pass,
/// the convective terms from the nested `DualSVec<Dual64>` one, `∂T/∂q` from a `DualSVec` over
/// `q`.
fn kinetic_terms_num_dual<L: Lagrangian<N> + ?Sized, S: DualScalar, const N: usize>(
    l: &L,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> KineticTerms<S, N> {
    let (mass_matrix, _, value) = mass_matrix_and_momenta(l, t, q, qd);
    let (_, _, _, convective) = momentum_along(l, t, q, qd, &SVector::zeros());
    KineticTerms {
        value,
        wrt_q: kinetic_gradient(l, t, q, qd),
        mass_matrix,
        convective,
    }
}

/// The kinetic terms by the default route: the [`KineticJet`] pass up to
/// [`KINETIC_JET_MAX_N`] coordinates, num-dual's passes above.
fn kinetic_terms_default<L: Lagrangian<N> + ?Sized, S: DualScalar, const N: usize>(
    l: &L,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> KineticTerms<S, N> {
    if N > KINETIC_JET_MAX_N {
        kinetic_terms_num_dual(l, t, q, qd)
    } else {
        kinetic_terms(l, t, q, qd)
    }
}

/// Lagrange's equations from the kinetic terms of either route and the gradient passes over
/// `U` and `Φ`.
fn assemble<L: Lagrangian<N> + ?Sized, S: DualScalar, const N: usize>(
    model: &L,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
    kinetic: KineticTerms<S, N>,
) -> EquationsOfMotion<N, S> {
    let (potential_gradient, potential_energy) = potential_gradient_of(model, t, q);
    let (dissipation_forces, dissipation) = dissipation_gradient(model, t, q, qd);
    EquationsOfMotion {
        mass_matrix: kinetic.mass_matrix,
        velocity_terms: kinetic.convective - kinetic.wrt_q,
        dissipation_forces,
        potential_gradient,
        generalized_forces: model.generalized_forces(t, q, qd),
        kinetic_energy: kinetic.value,
        potential_energy,
        dissipation,
    }
}

/// `∂Φ/∂q̇` from one first-order pass over q̇, and the value of `Φ`.
pub(crate) fn dissipation_gradient<L: Lagrangian<N> + ?Sized, S: DualScalar, const N: usize>(
    l: &L,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> (SVector<S, N>, S) {
    let qs = q.map(GradOf::<S, N>::from_re);
    let qds = SVector::<GradOf<S, N>, N>::from_fn(|i, _| GradOf::from_re(qd[i]).derivative(i));
    let phi = l.dissipation(GradOf::from_re(t), &qs, &qds);
    (phi.eps.unwrap_generic(Const::<N>, U1), phi.re)
}

/// `T`, `∂T/∂q`, `M = ∂²T/∂q̇²` and the convective terms `(∂²T/∂q̇∂q)q̇ + ∂²T/∂q̇∂t` from one
/// evaluation of `T` with a [`KineticJet`]: `t` moving at unit rate, `qᵢ` with gradient `eᵢ`
/// moving at `q̇ᵢ`, `q̇ᵢ` with `∂/∂q̇ = eᵢ`.
pub(crate) fn kinetic_terms<L: Lagrangian<N> + ?Sized, S: DualScalar, const N: usize>(
    l: &L,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> KineticTerms<S, N> {
    let qs = SVector::<KJet<S, N>, N>::from_fn(|i, _| KJet::coordinate(q[i], i, qd[i]));
    let qds = SVector::<KJet<S, N>, N>::from_fn(|i, _| KJet::velocity(qd[i], i));
    let tk = l.kinetic_energy(KJet::time(t), &qs, &qds);
    KineticTerms {
        value: tk.re,
        wrt_q: tk.parts.dq,
        mass_matrix: tk.hessian(),
        convective: tk.parts.gs(),
    }
}

/// The largest `N` for which [`derive_equations_of_motion`] takes the [`KineticJet`] pass; above
/// it, num-dual's passes. Every value of either carries storage for an N × N Hessian (8 KiB at
/// N = 32), and the jet's values, which carry more parts, are copied more often: on the N-chain
/// the jet costs 0.46× num-dual's instructions at N = 4 and 0.72× at N = 16, but 1.37× at N = 32
/// (`examples/generic_cost.rs`, `docs/performance.md`). A constant, so the test costs nothing.
const KINETIC_JET_MAX_N: usize = 16;

/// The kinetic terms of Lagrange's equations, by either route: one [`KineticJet`] pass of `T`
/// ([`kinetic_terms`]) or num-dual's three ([`kinetic_terms_num_dual`]).
pub(crate) struct KineticTerms<S: DualScalar, const N: usize> {
    /// `T`.
    pub value: S,
    /// `∂T/∂q`.
    pub wrt_q: SVector<S, N>,
    /// `∂²T/∂q̇²`, symmetric by construction (one triangle is computed).
    pub mass_matrix: SMatrix<S, N, N>,
    /// `(∂²T/∂q̇∂q)q̇ + ∂²T/∂q̇∂t`.
    pub convective: SVector<S, N>,
}

/// Every term of Lagrange's equations of `model` at one state by the generic AD path: `T` once
/// with the crate's [`KineticJet`] (value, `∂/∂q`, `∂/∂q̇`, `∂²/∂q̇²` and the derivative along the
/// motion of `∂/∂q̇`, with a record of which parts can be non-zero, so that the `q̇`-Hessian is
/// formed only where two velocity-dependent values meet), `U` with a first-order `DualSVec`
/// over `q`, `Φ` with one over `q̇` (derivation: [`docs/dynamics.md`]).
/// This is the default of [`Lagrangian::equations_of_motion`]; call it directly to test a faster
/// override against it. It is exact for any smooth `T`, quadratic in `q̇` or not;
/// [`derive_equations_of_motion_num_dual`] computes the same terms with num-dual's types alone,
/// and is what this function runs for more than 16 coordinates, where it measured cheaper.
///
/// Generic over the scalar `S` of the state like [`Lagrangian::equations_of_motion`]: with
/// `S = f64` it gives the terms, with a dual number their derivatives as well.
///
/// ```
/// use lagrangian::{derive_equations_of_motion, DualScalar, Lagrangian};
/// use nalgebra::{vector, SVector};
/// struct Spring;
/// impl Lagrangian<1> for Spring {
///     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
///         qd[0] * qd[0] * 0.5
///     }
///     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
///         q[0] * q[0] * 2.0
///     }
/// }
/// let eom = derive_equations_of_motion(&Spring, 0.0, &vector![0.5], &vector![1.0]);
/// assert_eq!(eom.potential_gradient[0], 2.0); // ∂U/∂q = 4q
/// assert_eq!(eom.forcing()[0], -2.0);
/// assert_eq!(eom.potential_energy, 0.5);
/// ```
///
/// [`docs/dynamics.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/dynamics.md
/// [`KineticJet`]: https://github.com/lagrangian-rs/lagrangian/blob/main/src/kinetic_jet.rs
pub fn derive_equations_of_motion<L: Lagrangian<N> + ?Sized, S: DualScalar, const N: usize>(
    model: &L,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> EquationsOfMotion<N, S> {
    assemble(model, t, q, qd, kinetic_terms_default(model, t, q, qd))
}

/// The same terms as [`derive_equations_of_motion`] from num-dual's types alone, by the route
/// that was the default before the crate's `KineticJet`: `T` with a `Dual2SVec` over `q̇` for
/// `M`, with a nested `DualSVec<Dual64>` for the velocity terms and with a first-order
/// `DualSVec` over `q` for `∂T/∂q` — three passes over `T`, each evaluating its functions of `q`
/// again, the first carrying an N × N Hessian through every operation — and `U` and `Φ` with
/// first-order `DualSVec`s as on the default route. It is slower
/// (`docs/performance.md`) and kept as an independent reference: the tests compare the two
/// routes term by term, and an override of [`Lagrangian::equations_of_motion`] can be checked
/// against both.
///
/// ```
/// use lagrangian::{derive_equations_of_motion, derive_equations_of_motion_num_dual};
/// use lagrangian::{DualScalar, Lagrangian};
/// use nalgebra::{vector, SVector};
/// struct Pendulum;
/// impl Lagrangian<1> for Pendulum {
///     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
///         qd[0] * qd[0] * 0.5
///     }
///     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
///         -q[0].cos() * 9.81
///     }
/// }
/// let (q, qd) = (vector![0.3], vector![1.2]);
/// let a = derive_equations_of_motion(&Pendulum, 0.0, &q, &qd);
/// let b = derive_equations_of_motion_num_dual(&Pendulum, 0.0, &q, &qd);
/// assert!((a.forcing() - b.forcing()).amax() < 1e-15);
/// assert_eq!(a.mass_matrix, b.mass_matrix);
/// ```
pub fn derive_equations_of_motion_num_dual<
    L: Lagrangian<N> + ?Sized,
    S: DualScalar,
    const N: usize,
>(
    model: &L,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> EquationsOfMotion<N, S> {
    assemble(model, t, q, qd, kinetic_terms_num_dual(model, t, q, qd))
}

/// `∂U/∂q` from one first-order pass over q, and the value of `U`.
pub(crate) fn potential_gradient_of<L: Lagrangian<N> + ?Sized, S: DualScalar, const N: usize>(
    l: &L,
    t: S,
    q: &SVector<S, N>,
) -> (SVector<S, N>, S) {
    let qs = SVector::<GradOf<S, N>, N>::from_fn(|i, _| GradOf::from_re(q[i]).derivative(i));
    let u = l.potential_energy(GradOf::from_re(t), &qs);
    (u.eps.unwrap_generic(Const::<N>, U1), u.re)
}

/// `T` and `p = ∂T/∂q̇` from one first-order pass over q̇.
fn kinetic_and_momenta<L: Lagrangian<N> + ?Sized, const N: usize>(
    l: &L,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> (f64, SVector<f64, N>) {
    let qs = constant::<Grad<N>, N>(q);
    let qds = SVector::<Grad<N>, N>::from_fn(|i, _| Grad::from_re(qd[i]).derivative(i));
    let tk = l.kinetic_energy(Grad::from_re(t), &qs, &qds);
    (tk.re, tk.eps.unwrap_generic(nalgebra::Const::<N>, U1))
}

fn check_finite<const N: usize>(
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<(), Error> {
    if !t.is_finite() {
        return Err(Error::NonFinite {
            t,
            quantity: "time".into(),
        });
    }
    if !q.iter().chain(qd.iter()).all(|x| x.is_finite()) {
        return Err(Error::NonFinite {
            t,
            quantity: "state (q, q̇)".into(),
        });
    }
    Ok(())
}

impl<L: Lagrangian<N> + ?Sized, const N: usize> Dynamics<N> for L {
    fn mass_matrix(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        // Above the jet's size only the pass that carries M, not all of num-dual's route.
        if N > KINETIC_JET_MAX_N {
            return mass_matrix_and_momenta(self, t, q, qd).0;
        }
        kinetic_terms(self, t, q, qd).mass_matrix
    }

    fn momenta(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        kinetic_and_momenta(self, t, q, qd).1
    }

    fn velocity_terms(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        // Above the jet's size the two passes that carry h, without the one for M.
        if N > KINETIC_JET_MAX_N {
            let (_, _, _, convective) = momentum_along(self, t, q, qd, &SVector::zeros());
            return convective - kinetic_gradient(self, t, q, qd);
        }
        let kinetic = kinetic_terms(self, t, q, qd);
        kinetic.convective - kinetic.wrt_q
    }

    fn dissipation_forces(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        dissipation_gradient(self, t, q, qd).0
    }

    fn potential_gradient(&self, t: f64, q: &SVector<f64, N>) -> SVector<f64, N> {
        potential_gradient_of(self, t, q).0
    }

    fn accelerations(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, Error> {
        check_finite(t, q, qd)?;
        self.equations_of_motion(t, q, qd).accelerations(t)
    }

    fn energy(&self, t: f64, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> Energy {
        let (kinetic, p) = kinetic_and_momenta(self, t, q, qd);
        let potential = self.potential_energy(t, q);
        Energy {
            kinetic,
            potential,
            total: kinetic + potential,
            jacobi: qd.dot(&p) - kinetic + potential,
        }
    }

    fn power_balance(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<PowerBalance, Error> {
        check_finite(t, q, qd)?;
        let eom = self.equations_of_motion(t, q, qd);
        let qdd = eom.accelerations(t)?;
        Ok(power_balance_of(self, t, q, qd, &qdd, &eom))
    }

    fn power_balance_with(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> PowerBalance {
        power_balance_of(self, t, q, qd, qdd, &self.equations_of_motion(t, q, qd))
    }
}

/// The power balance at a state with accelerations `qdd`; `eom` (the terms of Lagrange's
/// equations at the same state) only sets the scale of the residual.
fn power_balance_of<L: Lagrangian<N> + ?Sized, const N: usize>(
    model: &L,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    qdd: &SVector<f64, N>,
    eom: &EquationsOfMotion<N>,
) -> PowerBalance {
    // dh/dt with h = q̇·p − T + U, every factor differentiated along (1, q̇, q̈).
    let (_, dtk_ds, p, dp_ds) = momentum_along(model, t, q, qd, qdd);
    let q_dir = SVector::<Dual64, N>::from_fn(|i, _| Dual64::new(q[i], qd[i]));
    let du_ds = model.potential_energy(Dual64::new(t, 1.0), &q_dir).eps;
    let parts = [qdd.dot(&p), qd.dot(&dp_ds), -dtk_ds, du_ds];
    let energy_rate = parts.iter().sum();

    // ∂L/∂t at fixed (q, q̇).
    let t_only = Dual64::new(t, 1.0);
    let dtk_dt = model
        .kinetic_energy(t_only, &constant(q), &constant(qd))
        .eps;
    let du_dt = model.potential_energy(t_only, &constant(q)).eps;

    // ∂Φ/∂q̇·q̇ as the derivative of Φ(q̇ + ε q̇) at ε = 0.
    let qd_dir = SVector::<Dual64, N>::from_fn(|i, _| Dual64::new(qd[i], qd[i]));
    let dissipated_power = model
        .dissipation(Dual64::from_re(t), &constant(q), &qd_dir)
        .eps;

    let generalized_force_power = model.generalized_forces(t, q, qd).dot(qd);
    // At a turning point (Kepler's ṙ = 0, a pendulum at rest for an instant) every power in
    // the balance vanishes while the forces do not; rounding in the residual is then set by
    // the forces times the speeds, so that product belongs in the scale too.
    let largest_force = [
        (eom.mass_matrix * qdd).amax(),
        eom.velocity_terms.amax(),
        eom.dissipation_forces.amax(),
        eom.potential_gradient.amax(),
        eom.generalized_forces.amax(),
    ]
    .iter()
    .fold(0.0_f64, |m, x| m.max(*x));
    let scale = parts
        .iter()
        .chain(&[generalized_force_power, dissipated_power, dtk_dt, du_dt])
        .fold(qd.amax() * largest_force, |m, x| m.max(x.abs()));
    PowerBalance {
        energy_rate,
        generalized_force_power,
        dissipated_power,
        explicit_time_power: dtk_dt - du_dt,
        scale,
    }
}
