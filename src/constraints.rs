//! Holonomic constraints `φ(t, q) = 0` with Lagrange multipliers: closed kinematic loops.
//!
//! A model with `N` coordinates declares `M` constraints ([`HolonomicConstraints`]), written
//! generic over [`DualScalar`] like its energies. The crate derives by forward-mode AD
//!
//! ```text
//! Φ_q = ∂φ/∂q                                  (one first-order pass over q)
//! φ̇   = Φ_q q̇ + φ_t                            (one second-order pass along (ṫ, q̇) = (1, q̇),
//! γ   = −(Φ_q q̇)_q q̇ − 2 Φ_qt q̇ − φ_tt            the same pass: γ = −d²φ/ds² at q̈ = 0)
//! ```
//!
//! and solves Lagrange's equations of the first kind,
//!
//! ```text
//! M q̈ + Φ_qᵀ λ = F,     Φ_q q̈ = γ,      F = Q − h − ∂Φ/∂q̇ − ∂U/∂q,
//! ```
//!
//! by the range-space (Schur complement) form of the augmented system: `M` is factored once,
//! `λ = (Φ_q M⁻¹ Φ_qᵀ)⁻¹ (Φ_q M⁻¹ F − γ)`, `q̈ = M⁻¹ (F − Φ_qᵀ λ)`. The generalised constraint
//! forces are `−Φ_qᵀ λ` ([`ConstrainedAccelerations`]). Why this form, and how the integrators
//! keep `φ = 0` and `φ̇ = 0` without a Baumgarte parameter (projection of every accepted step
//! onto the manifold), is in [`docs/constraints.md`].
//!
//! [`Constrained`] wraps such a model as an ordinary [`Lagrangian`] whose generalised forces
//! include the constraint forces: every integrator, [`LagrangianProblem`] (events, restarts,
//! integrals, output times), the energy and power balances and the exact Jacobian of
//! [`Rodas4`](crate::integrate::Rodas4) then work on it unchanged.
//!
//! ```
//! use lagrangian::constraints::{accelerations, Constrained, HolonomicConstraints};
//! use lagrangian::{DualScalar, Lagrangian};
//! use nalgebra::{vector, SVector};
//!
//! /// A point mass on a massless rod of length l, in Cartesian coordinates (x, y), y up.
//! struct Pendulum { m: f64, l: f64, g: f64 }
//! impl Lagrangian<2> for Pendulum {
//!     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>, v: &SVector<D, 2>) -> D {
//!         (v[0] * v[0] + v[1] * v[1]) * (0.5 * self.m)
//!     }
//!     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
//!         q[1] * (self.m * self.g)
//!     }
//! }
//! impl HolonomicConstraints<2, 1> for Pendulum {
//!     fn constraints<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> SVector<D, 1> {
//!         vector![(q[0] * q[0] + q[1] * q[1] - self.l * self.l) * 0.5]
//!     }
//! }
//!
//! let p = Pendulum { m: 2.0, l: 1.5, g: 9.81 };
//! let th: f64 = 0.4; // angle from the downward vertical, at rest
//! let (q, v) = (vector![1.5 * th.sin(), -1.5 * th.cos()], vector![0.0, 0.0]);
//! let a = accelerations(&p, 0.0, &q, &v)?;
//! // The rod tension at rest is m g cos θ; λ·(x, y)/l is the force on the mass, −T along the rod.
//! let tension = a.lambda[0] * 1.5;
//! assert!((tension - 2.0 * 9.81 * th.cos()).abs() < 1e-12);
//! # let _: Constrained<'_, Pendulum, 1> = Constrained::new(&p);
//! # Ok::<(), lagrangian::Error>(())
//! ```
//!
//! [`docs/constraints.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/constraints.md
//! [`LagrangianProblem`]: crate::integrate::LagrangianProblem

use crate::error::Short;
use crate::integrate::{Failure, LagrangianProblem, Solution, Solver};
use crate::{DualScalar, EquationsOfMotion, Error, Lagrangian};
use nalgebra::{Const, SMatrix, SVector, U1};
use num_dual::{Dual2, DualVec};

/// A mechanical system with `N` coordinates and `M` holonomic constraints `φ(t, q) = 0`.
///
/// The constraints are written once, generic over the scalar like the energies, and must be
/// twice continuously differentiable in `(t, q)`. Scleronomic constraints simply ignore `t`;
/// rheonomic ones (a prescribed rotation, a driven crank) use it, and the crate derives `φ_t`,
/// `Φ_qt` and `φ_tt` as it derives `Φ_q`.
///
/// Write each constraint in units of length (or scale it so), and give the size of the loop in
/// [`constraint_scale`](Self::constraint_scale): the projection and the consistent initial
/// state hold `|φ| ≤ 1e-13 · scale`, and the drift figures of [`docs/constraints.md`] are
/// relative to it.
///
/// [`docs/constraints.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/constraints.md
pub trait HolonomicConstraints<const N: usize, const M: usize>: Lagrangian<N> {
    /// The constraint functions `φ(t, q)`, zero on the admissible configurations.
    fn constraints<D: DualScalar>(&self, t: D, q: &SVector<D, N>) -> SVector<D, M>;

    /// A characteristic size of the constraint values (m for a loop closure: the length of the
    /// loop's longest link). Default 1.
    fn constraint_scale(&self) -> f64 {
        1.0
    }
}

/// The constraint terms at one state, derived by AD from [`HolonomicConstraints::constraints`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstraintTerms<const N: usize, const M: usize, S = f64> {
    /// `φ(t, q)`.
    pub value: SVector<S, M>,
    /// `Φ_q = ∂φ/∂q` (M × N).
    pub jacobian: SMatrix<S, M, N>,
    /// `φ̇ = Φ_q q̇ + φ_t`: the velocity constraint's residual.
    pub rate: SVector<S, M>,
    /// `γ = −(Φ_q q̇)_q q̇ − 2 Φ_qt q̇ − φ_tt`: the right-hand side of `Φ_q q̈ = γ`.
    pub gamma: SVector<S, M>,
}

/// `φ`, `Φ_q`, `φ̇` and `γ` at `(t, q, q̇)`: one first-order pass over `q` and one second-order
/// pass along the motion `(ṫ, q̇) = (1, q̇)`, whose first derivative is `φ̇` and whose second is
/// `q̇ᵀ φ_qq q̇ + 2 Φ_qt q̇ + φ_tt = −γ`.
pub fn constraint_terms<C, S, const N: usize, const M: usize>(
    model: &C,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> ConstraintTerms<N, M, S>
where
    C: HolonomicConstraints<N, M> + ?Sized,
    S: DualScalar,
{
    type G<S, const N: usize> = DualVec<S, Const<N>>;
    let qs = SVector::<G<S, N>, N>::from_fn(|i, _| G::<S, N>::from_re(q[i]).derivative(i));
    let phi = model.constraints(G::<S, N>::from_re(t), &qs);
    let mut jacobian = SMatrix::<S, M, N>::zeros();
    for k in 0..M {
        let row = phi[k].eps.unwrap_generic(Const::<N>, U1);
        for i in 0..N {
            jacobian[(k, i)] = row[i];
        }
    }
    let value = phi.map(|p| p.re);
    let qa = SVector::<Dual2<S>, N>::from_fn(|i, _| Dual2::new(q[i], qd[i], S::zero()));
    let along = model.constraints(Dual2::new(t, S::one(), S::zero()), &qa);
    ConstraintTerms {
        value,
        jacobian,
        rate: along.map(|p| p.v1),
        gamma: along.map(|p| -p.v2),
    }
}

/// A pivot of `Φ_q M⁻¹ Φ_qᵀ` at most this fraction of its diagonal entry means that
/// constraint's gradient lies (to within an angle of about 1e-6 rad in the metric `M⁻¹`) in the
/// span of the gradients before it: the constraints are redundant or the linkage is at a dead
/// point, and the multipliers are not determined.
pub const SINGULAR_PIVOT: f64 = 1e-12;

/// `LDLᵀ` of a symmetric matrix (lower triangle read, no pivoting), generic over the scalar.
/// `Err((j, ratio))` at the first pivot `D[j] ≤ tol · max(A[j, j], floor)` (or not finite),
/// with `ratio = D[j] / max(A[j, j], floor)`. The floor catches a gradient that vanishes
/// altogether (a dead point of a single constraint), where the pivot equals its diagonal.
fn ldl<S: DualScalar, const K: usize>(
    a: &SMatrix<S, K, K>,
    tol: f64,
    floor: f64,
) -> Result<(SMatrix<S, K, K>, SVector<S, K>), (usize, f64)> {
    let mut l = *a;
    let mut d = SVector::<S, K>::zeros();
    for j in 0..K {
        let pivot = l[(j, j)];
        let diag = a[(j, j)].re().abs().max(floor);
        let p = pivot.re();
        if !(p.is_finite() && diag.is_finite() && p > tol * diag && p > 0.0) {
            return Err((j, if diag != 0.0 { p / diag } else { p }));
        }
        d[j] = pivot;
        let inv = pivot.recip();
        for i in j + 1..K {
            let lij = l[(i, j)] * inv;
            for k in j + 1..=i {
                let lkj = l[(k, j)];
                l[(i, k)] -= lij * lkj;
            }
            l[(i, j)] = lij;
        }
    }
    Ok((l, d))
}

/// `A⁻¹ b` from [`ldl`]'s factors.
fn ldl_solve<S: DualScalar, const K: usize>(
    l: &SMatrix<S, K, K>,
    d: &SVector<S, K>,
    b: &SVector<S, K>,
) -> SVector<S, K> {
    let mut x = *b;
    for i in 0..K {
        for k in 0..i {
            let lik = l[(i, k)];
            let xk = x[k];
            x[i] -= lik * xk;
        }
    }
    for i in 0..K {
        x[i] /= d[i];
    }
    for i in (0..K).rev() {
        for k in i + 1..K {
            let lki = l[(k, i)];
            let xk = x[k];
            x[i] -= lki * xk;
        }
    }
    x
}

/// The size of the coordinates against which a constraint gradient is judged: `max(1, |q|∞)`.
fn q_size<const N: usize>(q: &SVector<f64, N>) -> f64 {
    q.amax().max(1.0)
}

/// Why the multipliers could not be found, before it is turned into an [`Error`].
enum Breakdown {
    /// `M` is not positive definite: pivot `j`.
    Mass(usize, f64),
    /// `Φ_q M⁻¹ Φ_qᵀ` is singular at constraint `j`.
    Constraint(usize, f64),
}

/// `(q̈, λ)` of `M q̈ + Φ_qᵀ λ = F`, `Φ_q q̈ = γ`, generic over the scalar.
fn solve_multipliers<S: DualScalar, const N: usize, const M: usize>(
    eom: &EquationsOfMotion<N, S>,
    c: &ConstraintTerms<N, M, S>,
    scale: f64,
    q_size: f64,
) -> Result<(SVector<S, N>, SVector<S, M>), Breakdown> {
    // M is refused only when it is not positive definite (any pivot ≤ 0), as `accelerations`
    // refuses it on an unconstrained model.
    let (lm, dm) = ldl(&eom.mass_matrix, 0.0, 0.0).map_err(|(j, r)| Breakdown::Mass(j, r))?;
    let y = ldl_solve(&lm, &dm, &eom.forcing());
    let jt = c.jacobian.transpose();
    let mut x = SMatrix::<S, N, M>::zeros(); // M⁻¹ Φ_qᵀ
    for k in 0..M {
        let col: SVector<S, N> = jt.column(k).into_owned();
        x.set_column(k, &ldl_solve(&lm, &dm, &col));
    }
    let a = c.jacobian * x;
    // The least diagonal a constraint of size `scale` on coordinates of size `q_size` has:
    // (scale / q_size)² / (the largest mass).
    let heaviest = (0..N).fold(0.0_f64, |m, i| m.max(eom.mass_matrix[(i, i)].re()));
    let floor = (scale / q_size).powi(2) / heaviest;
    let (la, da) = ldl(&a, SINGULAR_PIVOT, floor).map_err(|(j, r)| Breakdown::Constraint(j, r))?;
    let lambda = ldl_solve(&la, &da, &(c.jacobian * y - c.gamma));
    let qdd = y - x * lambda;
    Ok((qdd, lambda))
}

fn breakdown_error(b: Breakdown, t: f64) -> Error {
    match b {
        Breakdown::Mass(coordinate, pivot) => Error::MassMatrixNotPositiveDefinite {
            t,
            coordinate,
            pivot,
        },
        Breakdown::Constraint(constraint, ratio) => Error::SingularConstraints {
            t,
            constraint,
            reason: format!(
                "its gradient is (to a pivot ratio of {}, below {SINGULAR_PIVOT:e}) a combination \
                 of the gradients of constraints 0..{constraint} in the metric M⁻¹: the \
                 constraints are redundant, or the linkage is at a dead point where Φ_q loses \
                 rank. Remove a redundant constraint, or keep the motion away from the dead point",
                Short(ratio)
            ),
        },
    }
}

/// The solution of Lagrange's equations of the first kind at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstrainedAccelerations<const N: usize, const M: usize> {
    /// `q̈`.
    pub qdd: SVector<f64, N>,
    /// The multipliers `λ` of `M q̈ + Φ_qᵀ λ = F` (their unit is force per unit of the
    /// constraint's value: N/m for a constraint in metres squared, N for one in metres).
    pub lambda: SVector<f64, M>,
    /// The generalised constraint forces `−Φ_qᵀ λ`, which act on the coordinates alongside `Q`.
    pub constraint_forces: SVector<f64, N>,
    /// The constraint terms at the state.
    pub terms: ConstraintTerms<N, M>,
    /// The power of the constraint forces, `−λᵀ Φ_q q̇ = λᵀ φ_t` on the manifold (W): zero for
    /// scleronomic constraints, the power a prescribed motion feeds in for rheonomic ones.
    pub constraint_power: f64,
}

/// `q̈`, the multipliers `λ` and the constraint forces `−Φ_qᵀ λ` at `(t, q, q̇)`.
///
/// # Errors
/// [`Error::NonFinite`] for a non-finite input or term, [`Error::MassMatrixNotPositiveDefinite`]
/// as for an unconstrained model, [`Error::SingularConstraints`] when `Φ_q M⁻¹ Φ_qᵀ` is singular
/// (redundant constraints, a dead point), naming the first dependent constraint and `t`.
pub fn accelerations<C, const N: usize, const M: usize>(
    model: &C,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<ConstrainedAccelerations<N, M>, Error>
where
    C: HolonomicConstraints<N, M> + ?Sized,
{
    let eom = model.equations_of_motion(t, q, qd);
    // The unconstrained checks first: non-finite terms, a mass matrix that is not SPD.
    eom.accelerations(t)?;
    let terms = constraint_terms(model, t, q, qd);
    let finite = terms
        .value
        .iter()
        .chain(terms.jacobian.iter())
        .chain(terms.rate.iter())
        .chain(terms.gamma.iter())
        .all(|x| x.is_finite());
    if !finite {
        return Err(Error::NonFinite {
            t,
            quantity: "constraint terms φ, Φ_q, φ̇ or γ".into(),
        });
    }
    let (qdd, lambda) = solve_multipliers(&eom, &terms, model.constraint_scale(), q_size(q))
        .map_err(|b| breakdown_error(b, t))?;
    let constraint_forces = -(terms.jacobian.transpose() * lambda);
    Ok(ConstrainedAccelerations {
        qdd,
        lambda,
        constraint_forces,
        terms,
        constraint_power: constraint_forces.dot(qd),
    })
}

/// A constrained model as an ordinary [`Lagrangian`]: its energies and dissipation are the
/// model's, its generalised forces are the model's `Q` plus the constraint forces `−Φ_qᵀ λ`
/// (with `λ` solved at each state), and
/// [`project_state`](Lagrangian::project_state) puts each accepted step back on the manifold.
///
/// Hand it to any [`Solver`]: `simulate`, `solve_lagrangian`,
/// [`Rodas4`](crate::integrate::Rodas4) with its exact Jacobian (the constraint forces are
/// differentiated with the rest). Start from a consistent state ([`consistent_state`]).
///
/// Where the multipliers are not determined (a dead point, redundant constraints) its
/// constraint forces are NaN, so an integrator refuses the state as it refuses any non-finite
/// term; [`accelerations`] at the failure's state names the constraint.
///
/// `M` is the number of constraints; it is inferred from the model's one
/// [`HolonomicConstraints`] implementation where that is unambiguous.
#[derive(Debug, Clone, Copy)]
pub struct Constrained<'a, C: ?Sized, const M: usize> {
    model: &'a C,
}

impl<'a, C: ?Sized, const M: usize> Constrained<'a, C, M> {
    /// Wraps a model.
    pub fn new(model: &'a C) -> Self {
        Constrained { model }
    }

    /// The wrapped model.
    pub fn model(&self) -> &'a C {
        self.model
    }
}

/// The constraint forces `−Φ_qᵀ λ` at a state, generic over the scalar; NaN where the
/// multipliers are not determined.
fn constraint_forces_of<C, S, const N: usize, const M: usize>(
    model: &C,
    eom: &EquationsOfMotion<N, S>,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> SVector<S, N>
where
    C: HolonomicConstraints<N, M> + ?Sized,
    S: DualScalar,
{
    let terms = constraint_terms(model, t, q, qd);
    let size = q.iter().fold(1.0_f64, |m, x| m.max(x.re().abs()));
    match solve_multipliers(eom, &terms, model.constraint_scale(), size) {
        Ok((_, lambda)) => -(terms.jacobian.transpose() * lambda),
        Err(_) => SVector::from_element(S::from(f64::NAN)),
    }
}

impl<C, const N: usize, const M: usize> Lagrangian<N> for Constrained<'_, C, M>
where
    C: HolonomicConstraints<N, M> + ?Sized,
{
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, N>, qd: &SVector<D, N>) -> D {
        self.model.kinetic_energy(t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, N>) -> D {
        self.model.potential_energy(t, q)
    }
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, N>, qd: &SVector<D, N>) -> D {
        self.model.dissipation(t, q, qd)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, N>,
        qd: &SVector<D, N>,
    ) -> SVector<D, N> {
        let eom = self.model.equations_of_motion(t, q, qd);
        eom.generalized_forces + constraint_forces_of(self.model, &eom, t, q, qd)
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
    ) -> EquationsOfMotion<N, S> {
        let mut eom = self.model.equations_of_motion(t, q, qd);
        let forces = constraint_forces_of(self.model, &eom, t, q, qd);
        eom.generalized_forces += forces;
        eom
    }
    fn project_state(
        &self,
        t: f64,
        q: &mut SVector<f64, N>,
        qd: &mut SVector<f64, N>,
    ) -> Result<bool, Error> {
        let (qp, qdp) = project(self.model, t, q, qd)?;
        let moved = qp != *q || qdp != *qd;
        (*q, *qd) = (qp, qdp);
        Ok(moved)
    }
}

/// The largest Newton iterations [`project`] and [`consistent_state`] take.
pub const MAX_NEWTON_ITERATIONS: usize = 25;

/// The position tolerance of the projections, relative to
/// [`HolonomicConstraints::constraint_scale`].
pub const POSITION_TOLERANCE: f64 = 1e-13;

/// `(q, q̇)` projected onto the constraint manifold: `q` by Gauss–Newton on `φ(t, q) = 0` with
/// the least-norm correction `Δq = −Φ_qᵀ (Φ_q Φ_qᵀ)⁻¹ φ`, then `q̇` by the least-norm correction
/// that makes `Φ_q q̇ + φ_t = 0` at the new `q`. After an accepted step the state is within the
/// integrator's local error of the manifold, and one or two iterations reach rounding.
///
/// # Errors
/// [`Error::SingularConstraints`] if `Φ_q Φ_qᵀ` is singular (naming the constraint),
/// [`Error::NotConverged`] if `|φ|` does not fall below `1e-13 · constraint_scale` in
/// [`MAX_NEWTON_ITERATIONS`] iterations, [`Error::NonFinite`] for a non-finite constraint value.
pub fn project<C, const N: usize, const M: usize>(
    model: &C,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<(SVector<f64, N>, SVector<f64, N>), Error>
where
    C: HolonomicConstraints<N, M> + ?Sized,
{
    let tol = POSITION_TOLERANCE * model.constraint_scale();
    let mut q = *q;
    let mut residual = f64::NAN;
    for _ in 0..MAX_NEWTON_ITERATIONS {
        let c = constraint_terms(model, t, &q, qd);
        residual = c.value.amax();
        if !residual.is_finite() {
            return Err(Error::NonFinite {
                t,
                quantity: "constraint value φ(t, q) in the projection".into(),
            });
        }
        if residual <= tol {
            // Velocity: the least-norm q̇ correction at the projected q.
            let (l, d) = gram(&c.jacobian, t, tol / POSITION_TOLERANCE / q_size(&q))?;
            let mu = ldl_solve(&l, &d, &c.rate);
            let qd = *qd - c.jacobian.transpose() * mu;
            return Ok((q, qd));
        }
        let (l, d) = gram(&c.jacobian, t, tol / POSITION_TOLERANCE / q_size(&q))?;
        q -= c.jacobian.transpose() * ldl_solve(&l, &d, &c.value);
    }
    Err(Error::NotConverged {
        what: format!("projection onto the constraints at t = {}", Short(t)),
        iterations: MAX_NEWTON_ITERATIONS,
        residual,
        last: q.iter().copied().collect(),
        reason: format!(
            "|φ| did not fall below {tol:e}: the state is too far from the constraint manifold \
             for Gauss–Newton (start from consistent_state, or take smaller steps)"
        ),
    })
}

/// `Φ_q Φ_qᵀ` factored, or the singular-constraint error.
/// `gradient` is the least gradient size a constraint has (scale / size of q).
fn gram<const N: usize, const M: usize>(
    jacobian: &SMatrix<f64, M, N>,
    t: f64,
    gradient: f64,
) -> Result<(SMatrix<f64, M, M>, SVector<f64, M>), Error> {
    let floor = gradient * gradient;
    ldl(&(jacobian * jacobian.transpose()), SINGULAR_PIVOT, floor).map_err(|(j, r)| {
        Error::SingularConstraints {
            t,
            constraint: j,
            reason: format!(
                "its gradient is (to a pivot ratio of {}, below {SINGULAR_PIVOT:e}) a combination \
                 of the gradients of constraints 0..{j}: Φ_q loses rank (redundant \
                 constraints, or a dead point)",
                Short(r)
            ),
        }
    })
}

/// A consistent initial state from a user's guess: the coordinates named in `independent`
/// (exactly `N − M` of them) keep their guessed positions and velocities, and the others are
/// solved from `φ(t, q) = 0` by Newton's method and from `Φ_q q̇ + φ_t = 0`.
///
/// ```
/// # use lagrangian::constraints::{consistent_state, HolonomicConstraints};
/// # use lagrangian::{DualScalar, Lagrangian};
/// # use nalgebra::{vector, SVector};
/// # struct Pendulum;
/// # impl Lagrangian<2> for Pendulum {
/// #     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>, v: &SVector<D, 2>) -> D {
/// #         (v[0] * v[0] + v[1] * v[1]) * 0.5
/// #     }
/// #     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D { q[1] * 9.81 }
/// # }
/// # impl HolonomicConstraints<2, 1> for Pendulum {
/// #     fn constraints<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> SVector<D, 1> {
/// #         vector![(q[0] * q[0] + q[1] * q[1] - 1.0) * 0.5]
/// #     }
/// # }
/// // x = 0.6 kept, y solved on the lower branch from the guess −0.9: y = −0.8.
/// let (q, v) = consistent_state(&Pendulum, 0.0, &vector![0.6, -0.9], &vector![1.6, 0.0], &[0])?;
/// assert!((q[1] + 0.8).abs() < 1e-14);
/// assert!((v[1] - 1.2).abs() < 1e-14); // x ẋ + y ẏ = 0
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidOption`] (named `independent`) unless it names `N − M` distinct coordinates
/// below `N`; [`Error::SingularConstraints`] if the named coordinates do not determine the
/// others there (`∂φ/∂q_dependent` singular); [`Error::NotConverged`] if Newton does not reach
/// `|φ| ≤ 1e-13 · constraint_scale`.
pub fn consistent_state<C, const N: usize, const M: usize>(
    model: &C,
    t: f64,
    q_guess: &SVector<f64, N>,
    qd_guess: &SVector<f64, N>,
    independent: &[usize],
) -> Result<(SVector<f64, N>, SVector<f64, N>), Error>
where
    C: HolonomicConstraints<N, M> + ?Sized,
{
    let mut is_independent = [false; N];
    for &i in independent {
        if i >= N || is_independent[i] {
            return Err(Error::invalid_option(
                "independent",
                i as f64,
                format!("distinct coordinate indices below N = {N}"),
            ));
        }
        is_independent[i] = true;
    }
    if independent.len() + M != N {
        return Err(Error::invalid_option(
            "independent",
            independent.len() as f64,
            format!(
                "N − M = {} independent coordinates",
                N as isize - M as isize
            ),
        ));
    }
    let mut dependent = [0usize; M];
    for (slot, i) in dependent
        .iter_mut()
        .zip((0..N).filter(|i| !is_independent[*i]))
    {
        *slot = i;
    }
    let square =
        |c: &ConstraintTerms<N, M>, c_q: &SVector<f64, N>| -> Result<SMatrix<f64, M, M>, Error> {
            let a = SMatrix::<f64, M, M>::from_fn(|k, j| c.jacobian[(k, dependent[j])]);
            match lu_pivots(&a, model.constraint_scale() / q_size(c_q)) {
                Some(k) => Err(Error::SingularConstraints {
                    t,
                    constraint: k,
                    reason: format!(
                        "the coordinates named independent ({independent:?}) do not determine the \
                     others ({dependent:?}) here: ∂φ/∂q_dependent is singular; name other \
                     independent coordinates"
                    ),
                }),
                None => Ok(a),
            }
        };
    let tol = POSITION_TOLERANCE * model.constraint_scale();
    let mut q = *q_guess;
    let mut qd = *qd_guess;
    let mut residual = f64::NAN;
    for _ in 0..MAX_NEWTON_ITERATIONS {
        let c = constraint_terms(model, t, &q, &qd);
        residual = c.value.amax();
        if !residual.is_finite() {
            return Err(Error::NonFinite {
                t,
                quantity: "constraint value φ(t, q) in the consistent initial state".into(),
            });
        }
        let lu = square(&c, &q)?;
        if residual <= tol {
            // φ̇ is linear in q̇: one solve for the dependent velocities.
            let dv = gauss_solve(&lu, &c.rate);
            for (j, &i) in dependent.iter().enumerate() {
                qd[i] -= dv[j];
            }
            return Ok((q, qd));
        }
        let dq = gauss_solve(&lu, &c.value);
        for (j, &i) in dependent.iter().enumerate() {
            q[i] -= dq[j];
        }
    }
    Err(Error::NotConverged {
        what: format!("consistent initial state at t = {}", Short(t)),
        iterations: MAX_NEWTON_ITERATIONS,
        residual,
        last: q.iter().copied().collect(),
        reason: format!(
            "|φ| did not fall below {tol:e}: the guess is too far from an admissible \
             configuration, or the linkage cannot be assembled there"
        ),
    })
}

/// Gaussian elimination with partial pivoting: the first elimination step (row of `a`) whose
/// pivot is below `1e-13 · max|a|`, or `None` if `a` is regular.
fn lu_pivots<const K: usize>(a: &SMatrix<f64, K, K>, floor: f64) -> Option<usize> {
    let mut m = *a;
    let scale = a.amax().max(floor);
    for j in 0..K {
        let p = (j..K).max_by(|&x, &y| m[(x, j)].abs().total_cmp(&m[(y, j)].abs()))?;
        let pivot = m[(p, j)].abs();
        // NaN counts as singular.
        if pivot.is_nan() || pivot <= 1e-13 * scale {
            return Some(j);
        }
        m.swap_rows(p, j);
        for i in j + 1..K {
            let f = m[(i, j)] / m[(j, j)];
            for k in j..K {
                m[(i, k)] -= f * m[(j, k)];
            }
        }
    }
    None
}

/// `a⁻¹ b` by Gaussian elimination with partial pivoting (`a` checked by [`lu_pivots`]).
fn gauss_solve<const K: usize>(a: &SMatrix<f64, K, K>, b: &SVector<f64, K>) -> SVector<f64, K> {
    let (mut m, mut x) = (*a, *b);
    for j in 0..K {
        let p = (j..K)
            .max_by(|&r, &s| m[(r, j)].abs().total_cmp(&m[(s, j)].abs()))
            .unwrap_or(j);
        m.swap_rows(p, j);
        x.swap_rows(p, j);
        for i in j + 1..K {
            let f = m[(i, j)] / m[(j, j)];
            for k in j..K {
                m[(i, k)] -= f * m[(j, k)];
            }
            x[i] -= f * x[j];
        }
    }
    for j in (0..K).rev() {
        for k in j + 1..K {
            x[j] -= m[(j, k)] * x[k];
        }
        x[j] /= m[(j, j)];
    }
    x
}

/// Simulates a constrained model over a [`LagrangianProblem`] with any [`Solver`]: the run of
/// [`Solver::simulate`] on [`Constrained`] (every accepted step and every reset state projected
/// onto the manifold), and then every stored sample — output times and event states, which
/// come from a step's interpolant — projected too, so that each one satisfies `φ = 0` and
/// `φ̇ = 0` to the projection's tolerance. Start from a [`consistent_state`].
///
/// # Errors
/// A [`Failure`] with the trajectory up to it, as [`Solver::simulate`]; where the run failed on
/// undetermined multipliers (non-finite constraint forces), the error is the
/// [`Error::SingularConstraints`] of the last state reached, naming the constraint and `t`.
///
/// [`LagrangianProblem`]: crate::integrate::LagrangianProblem
pub fn simulate<S, C, const N: usize, const M: usize>(
    solver: &S,
    model: &C,
    problem: &LagrangianProblem<'_, N>,
) -> Result<Solution<N, 2>, Failure<N, 2>>
where
    S: Solver + ?Sized,
    C: HolonomicConstraints<N, M> + ?Sized,
{
    let wrapped = Constrained::<C, M>::new(model);
    match solver.simulate(&wrapped, problem) {
        Ok(mut sol) => match project_samples(model, &mut sol) {
            Ok(()) => Ok(sol),
            Err(error) => Err(Failure {
                error,
                partial: Box::new(sol),
            }),
        },
        Err(mut failure) => {
            if let Error::NonFinite { .. } = failure.error {
                if let (Some(t), Some(x)) = (failure.t_reached(), failure.partial.final_state()) {
                    let q: SVector<f64, N> = x.column(0).into_owned();
                    let qd: SVector<f64, N> = x.column(1).into_owned();
                    if let Err(e @ Error::SingularConstraints { .. }) =
                        accelerations(model, t, &q, &qd)
                    {
                        failure.error = e;
                    }
                }
            }
            Err(failure)
        }
    }
}

/// Projects every sample and event state of a solution onto the manifold, in place.
fn project_samples<C, const N: usize, const M: usize>(
    model: &C,
    sol: &mut Solution<N, 2>,
) -> Result<(), Error>
where
    C: HolonomicConstraints<N, M> + ?Sized,
{
    let one = |t: f64, x: &mut SMatrix<f64, N, 2>| -> Result<(), Error> {
        let q: SVector<f64, N> = x.column(0).into_owned();
        let qd: SVector<f64, N> = x.column(1).into_owned();
        let (q, qd) = project(model, t, &q, &qd)?;
        x.set_column(0, &q);
        x.set_column(1, &qd);
        Ok(())
    };
    for (t, x) in sol.t.iter().zip(sol.x.iter_mut()) {
        one(*t, x)?;
    }
    for hit in &mut sol.events {
        one(hit.t, &mut hit.x)?;
    }
    Ok(())
}

/// A static equilibrium of a constrained model: `∂U/∂q − Q(t, q, 0) + Φ_qᵀ λ = 0`, `φ(t, q) = 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedEquilibrium<const N: usize, const M: usize> {
    /// The equilibrium configuration.
    pub q: SVector<f64, N>,
    /// The multipliers there: the constraint forces that hold the loads, `−Φ_qᵀ λ`.
    pub lambda: SVector<f64, M>,
    /// Newton iterations taken.
    pub iterations: usize,
}

/// The residual of the static equations and its Jacobian in `(q, λ)` at `q̇ = 0`, by one
/// first-order dual pass over `q` through the model's equations of motion and constraints.
fn static_system<C, const N: usize, const M: usize>(
    model: &C,
    t: f64,
    q: &SVector<f64, N>,
    lambda: &SVector<f64, M>,
) -> (nalgebra::DVector<f64>, nalgebra::DMatrix<f64>)
where
    C: HolonomicConstraints<N, M> + ?Sized,
{
    type G<const N: usize> = DualVec<f64, Const<N>>;
    let qs = SVector::<G<N>, N>::from_fn(|i, _| G::<N>::from_re(q[i]).derivative(i));
    let zero = SVector::<G<N>, N>::zeros();
    let tt = G::<N>::from_re(t);
    let eom = model.equations_of_motion(tt, &qs, &zero);
    let terms = constraint_terms(model, tt, &qs, &zero);
    let lam = lambda.map(G::<N>::from_re);
    let force = eom.potential_gradient - eom.generalized_forces + terms.jacobian.transpose() * lam;
    let mut r = nalgebra::DVector::zeros(N + M);
    let mut j = nalgebra::DMatrix::zeros(N + M, N + M);
    for i in 0..N {
        r[i] = force[i].re;
        let row = force[i].eps.unwrap_generic(Const::<N>, U1);
        for k in 0..N {
            j[(i, k)] = row[k];
        }
        for c in 0..M {
            j[(i, N + c)] = terms.jacobian[(c, i)].re;
            j[(N + c, i)] = terms.jacobian[(c, i)].re;
        }
    }
    for c in 0..M {
        r[N + c] = terms.value[c].re;
    }
    (r, j)
}

/// The static equilibrium nearest `q_guess` by Newton's method on `(q, λ)`, with the
/// multipliers that hold it.
///
/// # Errors
/// Those of [`project`] for the guess; [`Error::NotConverged`] if the residual (forces in N or
/// N·m, constraint values) does not
/// fall below `1e-10` of its scale in 50 iterations, or the Jacobian is singular (a dead point,
/// redundant constraints, or a neutral equilibrium).
pub fn static_equilibrium<C, const N: usize, const M: usize>(
    model: &C,
    t: f64,
    q_guess: &SVector<f64, N>,
) -> Result<ConstrainedEquilibrium<N, M>, Error>
where
    C: HolonomicConstraints<N, M> + ?Sized,
{
    // Start on the manifold, with the least-squares multipliers of the loads there (at λ = 0 the
    // Jacobian is singular whenever the loads alone give no stiffness, as gravity on a point).
    let (mut q, _) = project(model, t, q_guess, &SVector::zeros())?;
    let zero = SVector::<f64, M>::zeros();
    let (r0, _) = static_system(model, t, &q, &zero);
    let loads = SVector::<f64, N>::from_fn(|i, _| r0[i]);
    let jac = constraint_terms(model, t, &q, &SVector::zeros()).jacobian;
    let (l, d) = gram(&jac, t, model.constraint_scale() / q_size(&q))?;
    let mut lambda = -ldl_solve(&l, &d, &(jac * loads));
    let force_scale = r0.rows(0, N).amax().max(1e-300);
    let mut residual = f64::NAN;
    for it in 0..50 {
        let (r, j) = static_system(model, t, &q, &lambda);
        let rf = r.rows(0, N).amax() / force_scale;
        let rc = r.rows(N, M).amax() / model.constraint_scale();
        residual = rf.max(rc);
        if !residual.is_finite() {
            break;
        }
        if rf <= 1e-12 && rc <= POSITION_TOLERANCE {
            return Ok(ConstrainedEquilibrium {
                q,
                lambda,
                iterations: it,
            });
        }
        let Some(step) = j.lu().solve(&r) else {
            break;
        };
        for i in 0..N {
            q[i] -= step[i];
        }
        for c in 0..M {
            lambda[c] -= step[N + c];
        }
    }
    Err(Error::NotConverged {
        what: format!("constrained static equilibrium at t = {}", Short(t)),
        iterations: 50,
        residual,
        last: q.iter().copied().collect(),
        reason: "Newton on (q, λ) stalled: start nearer an equilibrium, or check that the \
                 constraints are independent there"
            .into(),
    })
}

/// The undamped modes of a constrained model about a static equilibrium, in independent
/// coordinates: `Z` an orthonormal basis of the null space of `Φ_q` (the admissible
/// displacements), the reduced mass `Zᵀ M Z` and stiffness `Zᵀ (K + Σ λₖ ∂²φₖ/∂q²) Z`, with
/// `K = ∂(∂U/∂q − Q)/∂q` at `q̇ = 0`. The term in `λ` is the constraint forces' geometric
/// stiffness (a hanging pendulum in Cartesian coordinates owes all its stiffness to it).
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedModes<const N: usize> {
    /// Natural angular frequencies `ω` (rad/s), ascending; a negative value is `−√|ω²|`, an
    /// unstable direction.
    pub omega: Vec<f64>,
    /// The mode shapes in the model's coordinates `q` (`Z y`), one per frequency, each scaled
    /// to unit modal mass.
    pub shapes: Vec<SVector<f64, N>>,
    /// The null-space basis `Z` (its `N − M` columns).
    pub basis: Vec<SVector<f64, N>>,
}

/// The undamped modes about a static equilibrium ([`static_equilibrium`]).
///
/// # Errors
/// [`Error::SingularConstraints`] if `Φ_q` has not full rank `M` there,
/// [`Error::MassMatrixNotPositiveDefinite`] if the reduced mass matrix is not positive definite.
pub fn undamped_modes<C, const N: usize, const M: usize>(
    model: &C,
    t: f64,
    eq: &ConstrainedEquilibrium<N, M>,
) -> Result<ConstrainedModes<N>, Error>
where
    C: HolonomicConstraints<N, M> + ?Sized,
{
    use nalgebra::DMatrix;
    let (_, j) = static_system(model, t, &eq.q, &eq.lambda);
    let k = j.view((0, 0), (N, N)).into_owned();
    let k = (&k + k.transpose()) * 0.5;
    let terms = constraint_terms(model, t, &eq.q, &SVector::zeros());
    let phi_q = DMatrix::from_fn(M, N, |r, c| terms.jacobian[(r, c)]);
    // Null space: the eigenvectors of Φ_qᵀ Φ_q with the N − M smallest eigenvalues.
    let eig = (phi_q.transpose() * &phi_q).symmetric_eigen();
    let mut order: Vec<usize> = (0..N).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let largest = eig.eigenvalues.amax().max(f64::MIN_POSITIVE);
    if N > M {
        let kept = eig.eigenvalues[order[N - M]];
        if kept <= SINGULAR_PIVOT * largest && M > 0 {
            return Err(Error::SingularConstraints {
                t,
                constraint: M - 1,
                reason: "Φ_q has rank below M at the equilibrium: the null space is not \
                         N − M dimensional"
                    .into(),
            });
        }
    }
    let dof = N - M;
    let z = DMatrix::from_fn(N, dof, |r, c| eig.eigenvectors[(r, order[c])]);
    let mass = model.mass_matrix_at(t, &eq.q);
    let mr = z.transpose() * mass * &z;
    let kr = z.transpose() * k * &z;
    let chol = nalgebra::Cholesky::new(mr.clone()).ok_or(Error::MassMatrixNotPositiveDefinite {
        t,
        coordinate: 0,
        pivot: mr[(0, 0)],
    })?;
    let l = chol.l();
    let linv = l
        .clone()
        .try_inverse()
        .ok_or(Error::MassMatrixNotPositiveDefinite {
            t,
            coordinate: 0,
            pivot: 0.0,
        })?;
    let a = &linv * kr * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let e = a.symmetric_eigen();
    let mut idx: Vec<usize> = (0..dof).collect();
    idx.sort_by(|&x, &y| e.eigenvalues[x].total_cmp(&e.eigenvalues[y]));
    let mut omega = Vec::with_capacity(dof);
    let mut shapes = Vec::with_capacity(dof);
    for &i in &idx {
        let w2 = e.eigenvalues[i];
        omega.push(w2.signum() * w2.abs().sqrt());
        let y = linv.transpose() * e.eigenvectors.column(i);
        let x = &z * y;
        shapes.push(SVector::<f64, N>::from_fn(|r, _| x[r]));
    }
    let basis = (0..dof)
        .map(|c| SVector::<f64, N>::from_fn(|r, _| z[(r, c)]))
        .collect();
    Ok(ConstrainedModes {
        omega,
        shapes,
        basis,
    })
}

/// The mass matrix at rest, as a dynamic matrix (for the modal analysis).
trait MassAt<const N: usize> {
    fn mass_matrix_at(&self, t: f64, q: &SVector<f64, N>) -> nalgebra::DMatrix<f64>;
}

impl<L: Lagrangian<N> + ?Sized, const N: usize> MassAt<N> for L {
    fn mass_matrix_at(&self, t: f64, q: &SVector<f64, N>) -> nalgebra::DMatrix<f64> {
        let m = crate::Dynamics::mass_matrix(self, t, q, &SVector::zeros());
        nalgebra::DMatrix::from_fn(N, N, |r, c| m[(r, c)])
    }
}
