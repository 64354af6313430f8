//! Derivatives with respect to a model's parameters: of the equations of motion (`∂q̈/∂p`,
//! exactly, by the same forward-mode AD that gives the state Jacobian) and of whole runs (the
//! forward variational equations, [`run`]).
//!
//! A model exposes a chosen set of its parameters as a vector `p ∈ ℝᴾ` by implementing
//! [`Parametric`]: its energies and forces written once more with `p` as an argument of the
//! same scalar type `D` as the state. The crate then seeds `p` like a coordinate. Every
//! derivative here comes from one primitive, [`acceleration_tangents`]: the directional
//! derivatives of `q̈(t, q, q̇; p)` along `K` directions in `(t, q, q̇, p)` at once, from one
//! evaluation of the equations of motion with a `K`-component dual number and one Cholesky
//! factorisation of `M`:
//!
//! ```text
//! M q̈ = F   ⇒   M δq̈ = δF − (δM) q̈₀      (δ: a derivative along one seed direction)
//! ```
//!
//! - `∂q̈/∂p`: `K = P` directions `eₖ` in `p` ([`parameter_jacobian`]);
//! - `∂q̈/∂q`, `∂q̈/∂q̇` and `∂q̈/∂p` in one pass: `K = 2N + P` ([`jacobians`]; the constant is
//!   checked when the function is instantiated, since stable Rust cannot compute it);
//! - the right-hand side of the variational equations `Ṡ = (∂f/∂x) S + ∂f/∂p`: `K = P`
//!   directions `(S_q,k, S_q̇,k, eₖ)`, one per parameter ([`run::Sensitivities`]).
//!
//! See `docs/sensitivities.md` for the method and the checks.

pub mod run;
mod stiff;

use crate::dynamics::EquationsOfMotion;
use crate::kinetic_jet::KineticJet;
use crate::{DualScalar, Error, Lagrangian};
use nalgebra::{Const, SMatrix, SVector, U1};
use num_dual::{Derivative, DualVec};

/// A model whose energies and forces take a parameter vector `p` (P entries) as well as the
/// state, all of one scalar type, so that `p` can be seeded for AD like a coordinate.
///
/// The functions mirror [`Lagrangian`]'s; with `p` = [`parameters`](Self::parameters) they must
/// be the model's own (the machine models test this at random states). A parameter that a
/// model derives other values from at construction (a static equilibrium, a drive's holding
/// torque) is, in this trait, varied with those derived values held: say which in the
/// implementation's documentation.
///
/// ```
/// use lagrangian::sensitivity::{parameter_jacobian, Parametric};
/// use lagrangian::DualScalar;
/// use nalgebra::{vector, SVector};
///
/// /// A pendulum, p = (l, g): θ̈ = −(g/l) sin θ.
/// struct Pendulum { l: f64, g: f64 }
/// impl Parametric<1, 2> for Pendulum {
///     fn parameter_names(&self) -> [&'static str; 2] { ["l [m]", "g [m/s²]"] }
///     fn parameters(&self) -> SVector<f64, 2> { vector![self.l, self.g] }
///     fn kinetic_energy_with<D: DualScalar>(&self, p: &SVector<D, 2>, _t: D,
///         _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
///         qd[0] * qd[0] * p[0] * p[0] * 0.5
///     }
///     fn potential_energy_with<D: DualScalar>(&self, p: &SVector<D, 2>, _t: D,
///         q: &SVector<D, 1>) -> D {
///         -q[0].cos() * p[1] * p[0]
///     }
/// }
/// let (l, g, th) = (1.5, 9.81, 0.4_f64);
/// let j = parameter_jacobian(&Pendulum { l, g }, 0.0, &vector![th], &vector![0.0])?;
/// assert!((j.wrt_p[(0, 0)] - g / (l * l) * th.sin()).abs() < 1e-14); // ∂θ̈/∂l
/// assert!((j.wrt_p[(0, 1)] + th.sin() / l).abs() < 1e-15);           // ∂θ̈/∂g
/// # Ok::<(), lagrangian::Error>(())
/// ```
pub trait Parametric<const N: usize, const P: usize> {
    /// The parameters' names with their units, in the order of `p`.
    fn parameter_names(&self) -> [&'static str; P];

    /// The model's own values of the parameters, `p₀`.
    fn parameters(&self) -> SVector<f64, P>;

    /// `T(t, q, q̇; p)` (J).
    fn kinetic_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, P>,
        t: D,
        q: &SVector<D, N>,
        qd: &SVector<D, N>,
    ) -> D;

    /// `U(t, q; p)` (J).
    fn potential_energy_with<D: DualScalar>(&self, p: &SVector<D, P>, t: D, q: &SVector<D, N>)
        -> D;

    /// `Φ(t, q, q̇; p)` (W). Default: zero.
    fn dissipation_with<D: DualScalar>(
        &self,
        p: &SVector<D, P>,
        t: D,
        q: &SVector<D, N>,
        qd: &SVector<D, N>,
    ) -> D {
        let _ = (p, t, q, qd);
        D::zero()
    }

    /// `Q(t, q, q̇; p)`. Default: zero.
    fn generalized_forces_with<D: DualScalar>(
        &self,
        p: &SVector<D, P>,
        t: D,
        q: &SVector<D, N>,
        qd: &SVector<D, N>,
    ) -> SVector<D, N> {
        let _ = (p, t, q, qd);
        SVector::zeros()
    }
}

/// A [`Parametric`] model at given parameter values, as a plain [`Lagrangian`]: what the
/// integrators run for a perturbed `p` (central differences, identification) without
/// rebuilding the model.
#[derive(Debug, Clone, Copy)]
pub struct AtParameters<'a, M: ?Sized, const P: usize> {
    model: &'a M,
    p: SVector<f64, P>,
}

impl<'a, M: ?Sized, const P: usize> AtParameters<'a, M, P> {
    /// `model` with its parameters set to `p`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first non-finite entry of `p`.
    pub fn new<const N: usize>(model: &'a M, p: SVector<f64, P>) -> Result<Self, Error>
    where
        M: Parametric<N, P>,
    {
        check_parameters(model, &p)?;
        Ok(Self { model, p })
    }

    /// The parameter values.
    pub fn parameters(&self) -> &SVector<f64, P> {
        &self.p
    }
}

/// Refuses a non-finite parameter vector, naming the entry.
pub(crate) fn check_parameters<M: Parametric<N, P> + ?Sized, const N: usize, const P: usize>(
    model: &M,
    p: &SVector<f64, P>,
) -> Result<(), Error> {
    match p.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::InvalidParameter {
            name: model.parameter_names()[i].to_string(),
            value: p[i],
            expected: "a finite number".into(),
        }),
    }
}

impl<M: Parametric<N, P> + ?Sized, const N: usize, const P: usize> Lagrangian<N>
    for AtParameters<'_, M, P>
{
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, N>, qd: &SVector<D, N>) -> D {
        self.model
            .kinetic_energy_with(&self.p.map(D::from), t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, N>) -> D {
        self.model.potential_energy_with(&self.p.map(D::from), t, q)
    }
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, N>, qd: &SVector<D, N>) -> D {
        self.model.dissipation_with(&self.p.map(D::from), t, q, qd)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, N>,
        qd: &SVector<D, N>,
    ) -> SVector<D, N> {
        self.model
            .generalized_forces_with(&self.p.map(D::from), t, q, qd)
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
    ) -> EquationsOfMotion<N, S> {
        parametric_equations_of_motion(self.model, &self.p.map(S::from), t, q, qd)
    }
}

type GradOf<S, const N: usize> = DualVec<S, Const<N>>;
type KJet<S, const N: usize> = KineticJet<S, Const<N>>;

/// Every term of Lagrange's equations of a [`Parametric`] model, with `p` of the state's scalar
/// `S`: the generic derivation of [`derive_equations_of_motion`](crate::derive_equations_of_motion)
/// (one [`KineticJet`] pass of `T`, first-order passes of `U` over `q` and of `Φ` over `q̇`),
/// with `p` entering every pass as a constant of that pass whose inner scalar `S` carries its
/// derivatives. With `S = f64` these are the terms at `p`; with `S` a dual number seeded on
/// `p`, `q` or `q̇` (or a mix), their derivatives too.
///
/// [`KineticJet`]: https://github.com/lagrangian-rs/lagrangian/blob/main/src/kinetic_jet.rs
pub fn parametric_equations_of_motion<
    M: Parametric<N, P> + ?Sized,
    S: DualScalar,
    const N: usize,
    const P: usize,
>(
    model: &M,
    p: &SVector<S, P>,
    t: S,
    q: &SVector<S, N>,
    qd: &SVector<S, N>,
) -> EquationsOfMotion<N, S> {
    // T: KineticJet pass (the jet's own parts over q, q̇ and along the motion).
    let qs = SVector::<KJet<S, N>, N>::from_fn(|i, _| KJet::coordinate(q[i], i, qd[i]));
    let qds = SVector::<KJet<S, N>, N>::from_fn(|i, _| KJet::velocity(qd[i], i));
    let pk = p.map(KJet::<S, N>::from_re);
    let tk = model.kinetic_energy_with(&pk, KJet::time(t), &qs, &qds);
    let mass_matrix = tk.hessian();
    let convective = tk.parts.gs();
    let wrt_q = tk.parts.dq;

    // U over q.
    let qg = SVector::<GradOf<S, N>, N>::from_fn(|i, _| GradOf::from_re(q[i]).derivative(i));
    let pg = p.map(GradOf::<S, N>::from_re);
    let u = model.potential_energy_with(&pg, GradOf::from_re(t), &qg);

    // Φ over q̇.
    let qc = q.map(GradOf::<S, N>::from_re);
    let qdg = SVector::<GradOf<S, N>, N>::from_fn(|i, _| GradOf::from_re(qd[i]).derivative(i));
    let phi = model.dissipation_with(&pg, GradOf::from_re(t), &qc, &qdg);

    EquationsOfMotion {
        mass_matrix,
        velocity_terms: convective - wrt_q,
        dissipation_forces: phi.eps.unwrap_generic(Const::<N>, U1),
        potential_gradient: u.eps.unwrap_generic(Const::<N>, U1),
        generalized_forces: model.generalized_forces_with(p, t, q, qd),
        kinetic_energy: tk.re,
        potential_energy: u.re,
        dissipation: phi.re,
    }
}

/// The directions along which [`acceleration_tangents`] differentiates: column `k` of each
/// matrix is the `k`-th direction's component in `t`, `q`, `q̇` and `p`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seeds<const N: usize, const P: usize, const K: usize> {
    /// `δt` of each direction.
    pub t: SMatrix<f64, 1, K>,
    /// `δq`.
    pub q: SMatrix<f64, N, K>,
    /// `δq̇`.
    pub qd: SMatrix<f64, N, K>,
    /// `δp`.
    pub p: SMatrix<f64, P, K>,
}

impl<const N: usize, const P: usize, const K: usize> Seeds<N, P, K> {
    /// No direction at all (every derivative zero); set the blocks you need.
    pub fn zeros() -> Self {
        Self {
            t: SMatrix::zeros(),
            q: SMatrix::zeros(),
            qd: SMatrix::zeros(),
            p: SMatrix::zeros(),
        }
    }
}

/// A value with derivative part `row` (a constant if `row` is zero).
#[inline]
fn seeded<const K: usize>(x: f64, row: SVector<f64, K>) -> DualVec<f64, Const<K>> {
    if row.iter().all(|v| *v == 0.0) {
        DualVec::from_re(x)
    } else {
        DualVec::new(x, Derivative::some(row))
    }
}

/// `q̈` at `(t, q, q̇; p)` and its derivatives along the `K` directions of `seeds` (column `k`
/// of the second value is `δₖq̈`): one evaluation of the equations of motion with a
/// `K`-component dual number, `M δq̈ = δF − (δM) q̈₀`, one Cholesky factorisation of `M`.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-finite `p`; [`Error::NonFinite`] for a non-finite
/// state, term or derivative; [`Error::MassMatrixNotPositiveDefinite`] as
/// [`Dynamics::accelerations`](crate::Dynamics::accelerations).
#[allow(clippy::type_complexity)]
pub fn acceleration_tangents<
    M: Parametric<N, P> + ?Sized,
    const N: usize,
    const P: usize,
    const K: usize,
>(
    model: &M,
    p: &SVector<f64, P>,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    seeds: &Seeds<N, P, K>,
) -> Result<(SVector<f64, N>, SMatrix<f64, N, K>), Error> {
    check_parameters(model, p)?;
    if !(t.is_finite() && q.iter().chain(qd.iter()).all(|x| x.is_finite())) {
        return Err(Error::NonFinite {
            t,
            quantity: "state (t, q, q̇) of the parameter derivative".into(),
        });
    }
    let ts = seeded(t, seeds.t.transpose());
    let qs = SVector::<DualVec<f64, Const<K>>, N>::from_fn(|i, _| {
        seeded(q[i], seeds.q.row(i).transpose())
    });
    let qds = SVector::<DualVec<f64, Const<K>>, N>::from_fn(|i, _| {
        seeded(qd[i], seeds.qd.row(i).transpose())
    });
    let ps = SVector::<DualVec<f64, Const<K>>, P>::from_fn(|i, _| {
        seeded(p[i], seeds.p.row(i).transpose())
    });
    let eom = parametric_equations_of_motion(model, &ps, ts, &qs, &qds);
    let real = EquationsOfMotion {
        mass_matrix: eom.mass_matrix.map(|x| x.re),
        velocity_terms: eom.velocity_terms.map(|x| x.re),
        dissipation_forces: eom.dissipation_forces.map(|x| x.re),
        potential_gradient: eom.potential_gradient.map(|x| x.re),
        generalized_forces: eom.generalized_forces.map(|x| x.re),
        kinetic_energy: eom.kinetic_energy.re,
        potential_energy: eom.potential_energy.re,
        dissipation: eom.dissipation.re,
    };
    let qdd = real.accelerations(t)?;
    let forcing = eom.forcing();
    let mut rhs = SMatrix::<f64, N, K>::zeros();
    for i in 0..N {
        let mut row = forcing[i].eps.unwrap_generic(Const::<K>, U1);
        for j in 0..N {
            if let Some(dm) = &eom.mass_matrix[(i, j)].eps.0 {
                row -= dm * qdd[j];
            }
        }
        rhs.set_row(i, &row.transpose());
    }
    let chol = real
        .mass_matrix
        .cholesky()
        .ok_or_else(|| crate::spd::not_positive_definite(t, &real.mass_matrix))?;
    let d = chol.solve(&rhs);
    match d.iter().position(|x| !x.is_finite()) {
        None => Ok((qdd, d)),
        Some(k) => Err(Error::NonFinite {
            t,
            quantity: format!("derivative of q̈[{}] along seed direction {}", k % N, k / N),
        }),
    }
}

/// `q̈` and `∂q̈/∂p` at one state, from [`parameter_jacobian`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterJacobian<const N: usize, const P: usize> {
    /// `q̈` at the state.
    pub qdd: SVector<f64, N>,
    /// `∂q̈/∂p`: entry `(i, k)` is `∂q̈ᵢ/∂pₖ`.
    pub wrt_p: SMatrix<f64, N, P>,
}

/// `∂q̈/∂p` at `(t, q, q̇)` and the model's own parameters, exactly: one pass with a
/// `P`-component dual number seeded on `p` ([`acceleration_tangents`]).
///
/// # Errors
/// As [`acceleration_tangents`].
pub fn parameter_jacobian<M: Parametric<N, P> + ?Sized, const N: usize, const P: usize>(
    model: &M,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<ParameterJacobian<N, P>, Error> {
    let mut seeds = Seeds::<N, P, P>::zeros();
    seeds.p = SMatrix::identity();
    let (qdd, wrt_p) = acceleration_tangents(model, &model.parameters(), t, q, qd, &seeds)?;
    Ok(ParameterJacobian { qdd, wrt_p })
}

/// `q̈`, `∂q̈/∂q`, `∂q̈/∂q̇` and `∂q̈/∂p` at one state, from [`jacobians`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jacobians<const N: usize, const P: usize> {
    /// `q̈` at the state.
    pub qdd: SVector<f64, N>,
    /// `∂q̈/∂q`.
    pub wrt_q: SMatrix<f64, N, N>,
    /// `∂q̈/∂q̇`.
    pub wrt_qd: SMatrix<f64, N, N>,
    /// `∂q̈/∂p`.
    pub wrt_p: SMatrix<f64, N, P>,
}

/// The state Jacobian and `∂q̈/∂p` in one pass, with a dual number of `K = 2N + P` components
/// (seeded on `q`, then `q̇`, then `p`), at the model's own parameters.
///
/// `K` must be `2N + P`: stable Rust cannot compute it from `N` and `P`, so the caller names it
/// and the compiler checks it where the function is instantiated (a wrong `K` does not build).
///
/// ```
/// use lagrangian::sensitivity::{jacobians, Parametric};
/// use lagrangian::DualScalar;
/// use nalgebra::{vector, SVector};
/// /// m ẍ + c ẋ + k x = 0, p = (c,).
/// struct Damped { m: f64, k: f64, c: f64 }
/// impl Parametric<1, 1> for Damped {
///     fn parameter_names(&self) -> [&'static str; 1] { ["c [N·s/m]"] }
///     fn parameters(&self) -> SVector<f64, 1> { vector![self.c] }
///     fn kinetic_energy_with<D: DualScalar>(&self, _p: &SVector<D, 1>, _t: D,
///         _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D { qd[0] * qd[0] * (0.5 * self.m) }
///     fn potential_energy_with<D: DualScalar>(&self, _p: &SVector<D, 1>, _t: D,
///         q: &SVector<D, 1>) -> D { q[0] * q[0] * (0.5 * self.k) }
///     fn dissipation_with<D: DualScalar>(&self, p: &SVector<D, 1>, _t: D,
///         _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D { qd[0] * qd[0] * p[0] * 0.5 }
/// }
/// let s = Damped { m: 2.0, k: 8.0, c: 0.5 };
/// let j = jacobians::<_, 1, 1, 3>(&s, 0.0, &vector![0.1], &vector![0.3])?;
/// assert!((j.wrt_q[(0, 0)] + 4.0).abs() < 1e-15);        // −k/m
/// assert!((j.wrt_qd[(0, 0)] + 0.25).abs() < 1e-15);      // −c/m
/// assert!((j.wrt_p[(0, 0)] + 0.3 / 2.0).abs() < 1e-15);  // ∂ẍ/∂c = −ẋ/m
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// As [`acceleration_tangents`].
pub fn jacobians<M: Parametric<N, P> + ?Sized, const N: usize, const P: usize, const K: usize>(
    model: &M,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<Jacobians<N, P>, Error> {
    const { assert!(K == 2 * N + P, "jacobians: K must be 2N + P") };
    let mut seeds = Seeds::<N, P, K>::zeros();
    for i in 0..N {
        seeds.q[(i, i)] = 1.0;
        seeds.qd[(i, N + i)] = 1.0;
    }
    for k in 0..P {
        seeds.p[(k, 2 * N + k)] = 1.0;
    }
    let (qdd, d) = acceleration_tangents(model, &model.parameters(), t, q, qd, &seeds)?;
    Ok(Jacobians {
        qdd,
        wrt_q: d.fixed_columns::<N>(0).into_owned(),
        wrt_qd: d.fixed_columns::<N>(N).into_owned(),
        wrt_p: d.fixed_columns::<P>(2 * N).into_owned(),
    })
}

/// `Q` of a model's `P` parameters, the others held at the model's values: a smaller `p` for
/// the sensitivities of a run (each parameter adds two columns to its state).
///
/// The example runs the pile press, so it needs the feature `models` (on by default).
#[cfg_attr(feature = "models", doc = "```")]
#[cfg_attr(not(feature = "models"), doc = "```ignore")]
/// use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
/// use lagrangian::sensitivity::{Parametric, Subset};
/// let press = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
/// let four = Subset::<_, 10, 4>::new(&press, [2, 6, 7, 8])?; // m4, S1, S2, K
/// assert_eq!(four.parameter_names()[1], "s1 rope-fall stiffness [N/m]");
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Subset<'a, M: ?Sized, const P: usize, const Q: usize> {
    model: &'a M,
    indices: [usize; Q],
    values: SVector<f64, P>,
}

impl<'a, M: ?Sized, const P: usize, const Q: usize> Subset<'a, M, P, Q> {
    /// The parameters `indices` (into the model's `p`, each once) of `model`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an index `≥ P` or one given twice.
    pub fn new<const N: usize>(model: &'a M, indices: [usize; Q]) -> Result<Self, Error>
    where
        M: Parametric<N, P>,
    {
        for (j, &i) in indices.iter().enumerate() {
            if i >= P || indices[..j].contains(&i) {
                return Err(Error::InvalidParameter {
                    name: format!("subset index {j}"),
                    value: i as f64,
                    expected: format!("an index below {P} of the model's parameters, each once"),
                });
            }
        }
        Ok(Self {
            model,
            indices,
            values: model.parameters(),
        })
    }

    /// The model's whole parameter vector with the subset's entries set to `p`.
    pub fn full_values(&self, p: &SVector<f64, Q>) -> SVector<f64, P> {
        self.full(p)
    }

    fn full<D: DualScalar>(&self, p: &SVector<D, Q>) -> SVector<D, P> {
        let mut f = self.values.map(D::from);
        for (j, &i) in self.indices.iter().enumerate() {
            f[i] = p[j];
        }
        f
    }
}

impl<M: Parametric<N, P> + ?Sized, const N: usize, const P: usize, const Q: usize> Parametric<N, Q>
    for Subset<'_, M, P, Q>
{
    fn parameter_names(&self) -> [&'static str; Q] {
        let all = self.model.parameter_names();
        self.indices.map(|i| all[i])
    }
    fn parameters(&self) -> SVector<f64, Q> {
        SVector::from_fn(|j, _| self.values[self.indices[j]])
    }
    fn kinetic_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, Q>,
        t: D,
        q: &SVector<D, N>,
        qd: &SVector<D, N>,
    ) -> D {
        self.model.kinetic_energy_with(&self.full(p), t, q, qd)
    }
    fn potential_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, Q>,
        t: D,
        q: &SVector<D, N>,
    ) -> D {
        self.model.potential_energy_with(&self.full(p), t, q)
    }
    fn dissipation_with<D: DualScalar>(
        &self,
        p: &SVector<D, Q>,
        t: D,
        q: &SVector<D, N>,
        qd: &SVector<D, N>,
    ) -> D {
        self.model.dissipation_with(&self.full(p), t, q, qd)
    }
    fn generalized_forces_with<D: DualScalar>(
        &self,
        p: &SVector<D, Q>,
        t: D,
        q: &SVector<D, N>,
        qd: &SVector<D, N>,
    ) -> SVector<D, N> {
        self.model.generalized_forces_with(&self.full(p), t, q, qd)
    }
}
