//! The trait users implement: a mechanical system described by its energies.

use crate::EquationsOfMotion;
use nalgebra::SVector;
use num_dual::DualNum;

/// The scalar bound of every energy function: a real number or any `num-dual` dual number over
/// `f64`. Write the energies once, generic over `D`; the crate evaluates them with the dual type
/// that yields the derivatives it needs.
///
/// Constants enter as `D::from(x)` or on the right of an operator (`x_dual * 0.5`); `f64 * D` does
/// not compile.
pub trait DualScalar: DualNum<Primitive = f64> + Copy {}
impl<D: DualNum<Primitive = f64> + Copy> DualScalar for D {}

/// A mechanical system with `N` generalised coordinates `q`, described by its energies.
///
/// Lagrange's equations of the second kind with Rayleigh dissipation (eq. (1) of the pile-press
/// paper),
///
/// ```text
/// d/dt(∂T/∂q̇ᵢ) − ∂T/∂qᵢ + ∂Φ/∂q̇ᵢ + ∂U/∂qᵢ = Qᵢ,   i = 1 … N,
/// ```
///
/// are derived from these functions exactly, by forward-mode automatic differentiation, by the
/// blanket implementation of [`Dynamics`](crate::Dynamics). Time `t` is an argument of every
/// energy so that rheonomic systems (prescribed motions, commanded strokes, moving supports) are
/// exact: the term `∂²T/∂q̇∂t` comes out of the same derivative as the convective terms.
///
/// The energies must be smooth (twice continuously differentiable in `q̇` and once in `q` and `t`
/// for T; once in `q` for U; once in `q̇` for Φ). Non-smooth or tabulated effects (friction,
/// motor characteristics, switched brakes) belong in [`generalized_forces`](Self::generalized_forces).
///
/// # Example: a simple pendulum
///
/// ```
/// use lagrangian::{DualScalar, Dynamics, Lagrangian};
/// use nalgebra::{vector, SVector};
///
/// struct Pendulum { m: f64, l: f64, g: f64 }
///
/// impl Lagrangian<1> for Pendulum {
///     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
///         qd[0] * qd[0] * (0.5 * self.m * self.l * self.l)
///     }
///     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
///         -q[0].cos() * (self.m * self.g * self.l)
///     }
/// }
///
/// let p = Pendulum { m: 2.0, l: 1.5, g: 9.81 };
/// let qdd = p.accelerations(0.0, &vector![0.3], &vector![0.0])?;
/// assert!((qdd[0] + 9.81 / 1.5 * 0.3_f64.sin()).abs() < 1e-12);
/// # Ok::<(), lagrangian::Error>(())
/// ```
pub trait Lagrangian<const N: usize> {
    /// Kinetic energy `T(t, q, q̇)` (J). Must be positive definite in `q̇` where the model is
    /// valid: its Hessian in `q̇` is the mass matrix.
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, N>, qd: &SVector<D, N>) -> D;

    /// Potential energy `U(t, q)` (J): gravity, springs, prescribed-stroke actuators.
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, N>) -> D;

    /// Rayleigh dissipation function `Φ(t, q, q̇)` (W), whose `q̇`-gradient is the vector of
    /// dissipative forces. Default: zero (a conservative system).
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, N>, qd: &SVector<D, N>) -> D {
        let _ = (t, q, qd);
        D::zero()
    }

    /// Non-conservative generalised forces `Q(t, q, q̇)` that are not derived from Φ: drive
    /// torques, brakes, friction, external loads. Default: zero.
    ///
    /// Written once, generic over the scalar like the energies, so that the Jacobian of the
    /// equations of motion ([`linear`](crate::linear)) includes `∂Q/∂q` and `∂Q/∂q̇` exactly.
    /// Called with `D = f64` (every right-hand side of a simulation) it compiles to the same code
    /// as a plain `f64` function, so a simulation pays nothing for this.
    ///
    /// `Q` may be non-smooth: branch on the real part (`x.re()`), and use `abs`, `signum`,
    /// `min`, `max`, or tables. Where `Q` is smooth its derivatives are exact; at a kink or a
    /// jump the derivative is the one of the branch the real parts select (one-sided), and
    /// a jump itself contributes nothing (see [`docs/analysis.md`]). Integrators need stop times
    /// at such points, not derivatives.
    ///
    /// [`docs/analysis.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/analysis.md
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, N>,
        qd: &SVector<D, N>,
    ) -> SVector<D, N> {
        let _ = (t, q, qd);
        SVector::zeros()
    }

    /// Every term of Lagrange's equations at one state: `M`, the velocity terms, `∂Φ/∂q̇`,
    /// `∂U/∂q` and `Q`, and the values of `T`, `U` and `Φ` there (checked for finiteness).
    /// [`Dynamics::accelerations`](crate::Dynamics::accelerations), the integrators and the
    /// linearisation ([`linear`](crate::linear)) call this.
    ///
    /// It is generic over the scalar `S` of the state: `S = f64` for a right-hand side, a
    /// first-order dual number over `q` or `q̇` for the Jacobian of the equations of motion
    /// (every term then carries its own derivatives).
    ///
    /// The default derives them from the energies above by the generic AD path
    /// ([`derive_equations_of_motion`](crate::derive_equations_of_motion)). Override it only to
    /// supply a cheaper derivation that is just as exact — for a kinetic energy that is a sum
    /// over mass points and rotors, [`kinematics::equations_of_motion`](crate::kinematics::equations_of_motion)
    /// — and test the override against the default.
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
    ) -> EquationsOfMotion<N, S> {
        crate::derive_equations_of_motion(self, t, q, qd)
    }

    /// Moves a state that an integrator has just accepted back onto the model's invariant
    /// manifold, in place, and says whether it changed anything. The integrators call it after
    /// every accepted step. The default does nothing (and costs nothing): only a model with
    /// holonomic constraints ([`constraints::Constrained`](crate::constraints::Constrained))
    /// overrides it, to project `(q, q̇)` onto `φ = 0`, `Φ_q q̇ + φ_t = 0`.
    ///
    /// # Errors
    /// Whatever keeps the state from being projected (a singular constraint Jacobian); the run
    /// then ends with it.
    fn project_state(
        &self,
        t: f64,
        q: &mut SVector<f64, N>,
        qd: &mut SVector<f64, N>,
    ) -> Result<bool, crate::Error> {
        let _ = (t, q, qd);
        Ok(false)
    }
}
