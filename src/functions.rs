//! Elementary functions for energies, written so that their derivatives are exact where
//! num-dual's own are not.
//!
//! num-dual 0.15 computes `y.atan2(x)` as `atan(y / x)` with the value corrected afterwards, so
//! every derivative is NaN where `x = 0` exactly (a link standing vertical, a cylinder passing
//! through the plumb line), although `atan2` is smooth there. [`atan2`] is exact at every point
//! other than the origin, for every [`DualScalar`] the crate evaluates energies with.
//!
//! num-dual 0.15 computes `x.tanh()` as `sinh(x)/cosh(x)`, which is `∞/∞ = NaN` for a dual
//! with `|x| ≳ 710`, although `tanh` is ±1 there with derivatives ~0: a regularised sign or a
//! saturating valve law far beyond its regularisation gave a NaN Jacobian. [`tanh`] is exact
//! everywhere.
//!
//! num-dual's other non-exact points (`powf` and `sqrt` at 0, `%`), and what to write instead,
//! are listed in [`docs/dynamics.md`], "Writing energies".
//!
//! [`docs/dynamics.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/dynamics.md

use crate::DualScalar;

/// The angle of the point `(x, y)`, `atan2(y, x)` ∈ (−π, π], with exact derivatives of every
/// order wherever `(x, y) ≠ (0, 0)`, including on the line `x = 0`.
///
/// Written as a rotation: with `(x₀, y₀)` the real parts and `θ₀ = atan2(y₀, x₀)`,
/// `atan2(y, x) = θ₀ + atan((x₀y − y₀x) / (x₀x + y₀y))` holds exactly near `(x₀, y₀)` (it is the
/// angle of the point turned back by `θ₀`), and the argument of `atan` is 0 there, with a
/// denominator `x₀² + y₀²` that vanishes only at the origin (or when it underflows, for
/// `|(x₀, y₀)|` below about 1e-154). The value is `θ₀` exactly (a −0 may come out as +0).
///
/// At the origin the angle has no derivative: the value is `atan2(0, 0)` (±0 or ±π, as for
/// `f64`) and the derivatives are NaN, so that [`Dynamics`](crate::Dynamics) reports them.
///
/// ```
/// use lagrangian::functions::atan2;
/// use lagrangian::num_dual::{Dual64, DualNum};
/// // The angle of (x, 1) as x moves through 0: dθ/dx = −y/(x² + y²) = −1.
/// let x = Dual64::from(0.0).derivative();
/// let theta = atan2(Dual64::from(1.0), x);
/// assert_eq!(theta.re, std::f64::consts::FRAC_PI_2);
/// assert!((theta.eps + 1.0).abs() < 1e-15);
/// // num-dual's own atan2 divides by x (this line fails, as a canary, once num-dual fixes it):
/// assert!(Dual64::from(1.0).atan2(x).eps.is_nan());
/// ```
pub fn atan2<D: DualScalar>(y: D, x: D) -> D {
    let (x0, y0) = (x.re(), y.re());
    if x0 == 0.0 && y0 == 0.0 {
        return y.atan2(x);
    }
    let theta0 = y0.atan2(x0);
    // Scaled by the larger component, so that the products neither overflow (|x| ~ 1e308 gave
    // ∞ − ∞ = NaN) nor underflow (subnormal x, y gave 0/0); found by `tests/fuzz.rs`.
    let r = x0.abs().max(y0.abs());
    let (xs, ys) = (x0 / r, y0 / r);
    let turned = (y * xs - x * ys) / (x * xs + y * ys);
    // Its value is 0 exactly in exact arithmetic (y₀x₀ − x₀y₀); the scaling leaves a rounding
    // residue of an ulp, which would move the value off `f64::atan2`'s. Removing it keeps
    // every derivative part.
    let turned = turned - D::from(turned.re());
    turned.atan() + theta0
}

/// `tanh(x)` with exact derivatives of every order for every argument.
///
/// num-dual's `tanh` of a dual number is `sinh/cosh`, which overflows to `∞/∞ = NaN` once
/// `|x| ≳ 710`: a drive law `M_r·tanh(c·Δω/M_r)` or a brake `tanh(ω/ε)` with a small `ε` far from
/// its slip speed would have a NaN Jacobian. Here, for `|x| > 20`, `tanh(x) = sign(x)·(1 − e)/(1
/// + e)` with `e = exp(−2|x|)`, in which nothing overflows (`e` and its derivatives underflow
/// to 0); below that, num-dual's own (there is nothing to overflow). For `f64` the value is
/// `f64::tanh`'s (beyond 20 both are ±1 exactly).
///
/// ```
/// use lagrangian::functions::tanh;
/// use lagrangian::num_dual::{Dual64, DualNum};
/// let far = Dual64::from(800.0).derivative();
/// assert_eq!(tanh(far).re, 1.0);
/// assert_eq!(tanh(far).eps, 0.0); // 1 − tanh² = 4·e^(−1600): 0 in f64
/// assert!(far.tanh().eps.is_nan()); // num-dual's own (a canary for when it is fixed)
/// let near = Dual64::from(0.3).derivative();
/// assert!((tanh(near).eps - (1.0 - 0.3_f64.tanh().powi(2))).abs() < 1e-15);
/// ```
#[inline]
pub fn tanh<D: DualScalar>(x: D) -> D {
    let r = x.re();
    if r.abs() <= 20.0 {
        x.tanh()
    } else if D::NDERIV == 0 {
        // A plain float (no derivative part): beyond |x| = 19.1, tanh(x) rounds to ±1 exactly
        // (1 − tanh x ≈ 2e^(−2|x|) < 2⁻⁵⁴), so the sign is the value, without the `exp` a dual
        // needs for its derivatives. A regularised sign far from its slip speed (a brake, the
        // slewing bearing's friction) is evaluated on every right-hand side.
        D::from(r.signum())
    } else {
        let sign = r.signum();
        let e = (x * (-2.0 * sign)).exp();
        (-e + 1.0) / (e + 1.0) * sign
    }
}
