//! Natural modes of a [`Linearization`]: the undamped generalised symmetric eigenproblem
//! `K φ = ω² M φ` and the damped quadratic eigenproblem `(λ²M + λC + K) φ = 0`.
//!
//! Both take the matrices of a [`Linearization`] as they are (built by hand or by the crate's
//! linearisation of a model) and work on the heap (`DMatrix`): the first-order state matrix is
//! `2N × 2N`, which const generics cannot name, and modes are not computed in a hot path.
//!
//! # Thresholds
//!
//! Rounding leaves the eigenvalue of a rigid-body (free) coordinate at a small number of either
//! sign, so it is recognised by a threshold relative to the largest eigenvalue, `tolerance`
//! ([`RIGID_BODY_TOLERANCE`] = 1e-10 unless given):
//!
//! - undamped: `|ω²| ≤ tolerance · max|ω²|` is a rigid-body mode, `ω² < −tolerance · max|ω²|` an
//!   unstable one (the expansion point is not a minimum of the potential, e.g. an inverted
//!   pendulum), anything else elastic;
//! - damped: `|λ| ≤ √tolerance · max|λ|` is a rigid-body root (the same frequency ratio as the
//!   undamped test, `ω ≤ 1e-5 ω_max`; the double root of a free coordinate is a defective pair
//!   that rounding splits by `√ε`, about 1e-8 of the largest root, so the test must be looser than
//!   on `ω²`), then `Re λ > tolerance · max|λ|` is unstable (growing), a root with `Im λ > 0`
//!   underdamped, a real root overdamped.

use super::Linearization;
use crate::{spd, Error};
use nalgebra::{Complex, DMatrix, DVector, SMatrix, SVector, Schur, SymmetricEigen};

/// The default relative threshold that separates rigid-body modes from elastic ones: an
/// undamped mode is rigid-body if `|ω²| ≤ 1e-10 · max|ω²|` (its frequency is below `1e-5` of the
/// highest), a damped root if `|λ| ≤ 1e-5 · max|λ|`.
///
/// Rounding of an exactly singular `K` leaves eigenvalues near `ε · max|ω²| ≈ 2e-16 · max|ω²|`
/// (the free–free chain of `tests/modes.rs`: `−1.1e-16 · max|ω²|`); the threshold sits six orders
/// above that. An elastic mode slower than `1e-5` of the fastest one (a long pendulum beside a
/// very stiff hydraulic column) would be taken for rigid-body: pass a smaller tolerance to
/// [`Linearization::undamped_modes_with`] and [`Linearization::damped_modes_with`] then.
pub const RIGID_BODY_TOLERANCE: f64 = 1e-10;

/// What to try when an eigenvalue iteration runs out of sweeps.
const EIGEN_ADVICE: &str =
    "check the matrices for extreme scaling (entries many orders of magnitude apart)";

/// What an undamped mode is, by the sign and size of its eigenvalue `ω²` (see the
/// [module documentation](self) for the thresholds).
///
/// ```
/// use lagrangian::linear::{Linearization, ModeKind, RIGID_BODY_TOLERANCE};
/// use nalgebra::{matrix, SMatrix, SVector};
/// // Three uncoupled unit masses: on a spring k = 4 (ω = 2), free (k = 0), and on a negative
/// // spring k = −1 (an inverted pendulum's m g l, ω² = −1, growth rate 1/s).
/// let lin = Linearization::<3> {
///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
///     mass: SMatrix::identity(), damping: SMatrix::zeros(),
///     stiffness: matrix![4.0, 0.0, 0.0; 0.0, 0.0, 0.0; 0.0, 0.0, -1.0],
/// };
/// let modes = lin.undamped_modes()?;
/// assert_eq!(modes.tolerance, RIGID_BODY_TOLERANCE);
/// let kinds: Vec<ModeKind> = modes.modes.iter().map(|m| m.kind).collect();
/// assert_eq!(kinds, [ModeKind::Unstable, ModeKind::RigidBody, ModeKind::Elastic]);
/// assert!(modes.is_unstable() && modes.rigid_body_count() == 1);
/// assert!((modes.modes[0].growth_rate() - 1.0).abs() < 1e-15);
/// assert!((modes.modes[2].omega - 2.0).abs() < 1e-15);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModeKind {
    /// `ω² > tolerance · max|ω²|`: an oscillation at `ω = √ω²`.
    Elastic,
    /// `|ω²| ≤ tolerance · max|ω²|`: a free motion (a coordinate without restoring force), or a
    /// rigid-body mode whose computed `ω²` is rounding of either sign.
    RigidBody,
    /// `ω² < −tolerance · max|ω²|`: the potential decreases along the shape; a small
    /// displacement grows like `exp(√(−ω²) t)`.
    Unstable,
}

/// One mode of the undamped problem `K_s φ = ω² M φ`, `K_s = (K + Kᵀ)/2`.
///
/// ```
/// use lagrangian::linear::{Linearization, ModeKind};
/// use nalgebra::{matrix, SVector};
/// use std::f64::consts::{FRAC_1_SQRT_2, PI};
/// // Two unit masses, unit springs to the walls and between them, Rayleigh damping C = βK:
/// // in phase at ω² = 1, in opposition at ω² = 3, modal damping ζ = βω/2.
/// let beta = 0.02;
/// let k = matrix![2.0, -1.0; -1.0, 2.0];
/// let lin = Linearization::<2> {
///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
///     mass: matrix![1.0, 0.0; 0.0, 1.0], damping: k * beta, stiffness: k,
/// };
/// let modes = lin.undamped_modes()?;
/// let (first, second) = (&modes.modes[0], &modes.modes[1]);
/// assert_eq!(first.kind, ModeKind::Elastic);
/// assert!((first.omega_squared - 1.0).abs() < 1e-14 && (first.omega - 1.0).abs() < 1e-14);
/// assert!((second.omega - 3f64.sqrt()).abs() < 1e-14);
/// assert!((second.frequency_hz - 3f64.sqrt() / (2.0 * PI)).abs() < 1e-14);
/// // Mass-normalised shapes (1, 1)/√2 and ±(1, −1)/√2, each coordinate half the energy.
/// assert!((first.shape[0] - FRAC_1_SQRT_2).abs() < 1e-14);
/// assert!((first.shape[1] - FRAC_1_SQRT_2).abs() < 1e-14);
/// assert!((second.shape[0] + second.shape[1]).abs() < 1e-14);
/// assert!((second.energy_fraction[0] - 0.5).abs() < 1e-14);
/// assert!(second.shape[second.dominant_coordinate] > 0.0);
/// assert!((first.modal_damping_ratio - beta / 2.0).abs() < 1e-14);
/// assert!((second.modal_damping_ratio - beta * 3f64.sqrt() / 2.0).abs() < 1e-14);
/// assert!(first.residual < 1e-14 && second.residual < 1e-14);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UndampedMode<const N: usize> {
    /// The eigenvalue `ω²` (rad²/s²), signed as computed: slightly negative for some rigid-body
    /// modes, clearly negative for unstable ones.
    pub omega_squared: f64,
    /// Natural frequency `ω = √ω²` (rad/s) of an elastic mode; 0 for rigid-body and unstable
    /// modes (see [`UndampedMode::growth_rate`]).
    pub omega: f64,
    /// `ω / 2π` (Hz).
    pub frequency_hz: f64,
    /// Elastic, rigid-body or unstable.
    pub kind: ModeKind,
    /// The shape `φ`, mass-normalised (`φᵀMφ = 1`) with its dominant component positive.
    pub shape: SVector<f64, N>,
    /// Share of each coordinate in the mode's kinetic energy, counting each coordinate's own
    /// inertia only: `φᵢ² Mᵢᵢ / Σⱼ φⱼ² Mⱼⱼ` (non-negative, sums to 1, independent of the units of
    /// the coordinates; the coupling terms of `M` are left out because they have no sign).
    pub energy_fraction: SVector<f64, N>,
    /// The coordinate with the largest [`energy_fraction`](Self::energy_fraction), i.e. the
    /// largest `|φᵢ| √Mᵢᵢ`.
    pub dominant_coordinate: usize,
    /// Modal damping ratio `ζ = φᵀ C_s φ / (2ω)`, `C_s = (C + Cᵀ)/2`, of an elastic mode (the
    /// diagonal of the modal damping matrix, exact only if the modes do not couple through `C`;
    /// [`Linearization::damped_modes`] gives the exact one); 0 for the other kinds.
    pub modal_damping_ratio: f64,
    /// Relative residual `‖K_s φ − ω² M φ‖ / ((‖K_s‖ + |ω²| ‖M‖) ‖φ‖)` (Frobenius matrix norms).
    pub residual: f64,
}

impl<const N: usize> UndampedMode<N> {
    /// The growth rate `√(−ω²)` (1/s) of an unstable mode, 0 for the other kinds.
    ///
    /// ```
    /// use lagrangian::linear::Linearization;
    /// use nalgebra::{Matrix1, SMatrix, SVector};
    /// // An inverted pendulum, m l² θ̈ − m g l θ = 0: ω² = −g/l.
    /// let lin = Linearization::<1> {
    ///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
    ///     mass: Matrix1::new(1.0), damping: SMatrix::zeros(), stiffness: Matrix1::new(-9.81),
    /// };
    /// let mode = lin.undamped_modes()?.modes[0];
    /// assert!((mode.growth_rate() - 9.81_f64.sqrt()).abs() < 1e-14);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    pub fn growth_rate(&self) -> f64 {
        if self.kind == ModeKind::Unstable {
            (-self.omega_squared).sqrt()
        } else {
            0.0
        }
    }
}

/// The undamped modes of a [`Linearization`], from [`Linearization::undamped_modes`].
///
/// ```
/// use lagrangian::linear::{Linearization, ModeKind};
/// use nalgebra::{matrix, SVector};
/// // A pendulum (K₁₁ > 0) beside an inverted one (K₂₂ < 0), uncoupled.
/// let lin = Linearization::<2> {
///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
///     mass: matrix![1.0, 0.0; 0.0, 1.0], damping: matrix![0.0, 0.0; 0.0, 0.0],
///     stiffness: matrix![4.0, 0.0; 0.0, -1.0],
/// };
/// let modes = lin.undamped_modes()?;
/// assert!(modes.is_unstable() && modes.rigid_body_count() == 0);
/// assert_eq!(modes.modes[0].kind, ModeKind::Unstable);            // sorted by signed ω²
/// assert_eq!(modes.modes[1].dominant_coordinate, 0);
/// assert!((modes.max_abs_omega_squared - 4.0).abs() < 1e-15);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct UndampedModes<const N: usize> {
    /// All `N` modes, by ascending signed `ω²` (unstable first, then rigid-body, then elastic by
    /// frequency).
    pub modes: Vec<UndampedMode<N>>,
    /// The relative threshold that was applied (see [`RIGID_BODY_TOLERANCE`]).
    pub tolerance: f64,
    /// `max|ω²|` over the modes, the scale of the threshold.
    pub max_abs_omega_squared: f64,
}

impl<const N: usize> UndampedModes<N> {
    /// The elastic modes, by ascending frequency.
    ///
    /// ```
    /// use lagrangian::linear::Linearization;
    /// use nalgebra::{matrix, SMatrix, SVector};
    /// // Two unit masses joined by a unit spring, free in space: one rigid, one at ω² = 2.
    /// let lin = Linearization::<2> {
    ///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
    ///     mass: SMatrix::identity(), damping: SMatrix::zeros(),
    ///     stiffness: matrix![1.0, -1.0; -1.0, 1.0],
    /// };
    /// let modes = lin.undamped_modes()?;
    /// assert_eq!(modes.rigid_body_count(), 1);
    /// assert!((modes.elastic().next().unwrap().omega - 2f64.sqrt()).abs() < 1e-14);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    pub fn elastic(&self) -> impl Iterator<Item = &UndampedMode<N>> {
        self.modes.iter().filter(|m| m.kind == ModeKind::Elastic)
    }

    /// How many rigid-body modes there are.
    pub fn rigid_body_count(&self) -> usize {
        self.modes
            .iter()
            .filter(|m| m.kind == ModeKind::RigidBody)
            .count()
    }

    /// Whether some mode is [`ModeKind::Unstable`].
    pub fn is_unstable(&self) -> bool {
        self.modes.iter().any(|m| m.kind == ModeKind::Unstable)
    }
}

/// What a root `λ` of the damped problem is (see the [module documentation](self) for the
/// thresholds).
///
/// ```
/// use lagrangian::linear::{DampedModeKind, Linearization};
/// use nalgebra::{matrix, SMatrix, SVector};
/// // Three uncoupled unit masses: c = 0.2, k = 1 (λ = −0.1 ± i√0.99, underdamped); c = 6, k = 8
/// // (λ² + 6λ + 8 = 0: λ = −2 and −4, overdamped); and a free one (λ = 0 twice).
/// let lin = Linearization::<3> {
///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
///     mass: SMatrix::identity(),
///     damping: matrix![0.2, 0.0, 0.0; 0.0, 6.0, 0.0; 0.0, 0.0, 0.0],
///     stiffness: matrix![1.0, 0.0, 0.0; 0.0, 8.0, 0.0; 0.0, 0.0, 0.0],
/// };
/// let modes = lin.damped_modes()?;
/// let kinds: Vec<DampedModeKind> = modes.modes.iter().map(|m| m.kind).collect();
/// use DampedModeKind::*;
/// assert_eq!(kinds, [RigidBody, RigidBody, Underdamped, Overdamped, Overdamped]);
/// assert_eq!(modes.rigid_body_count(), 2);
/// assert!(!modes.is_unstable());
/// assert!((modes.modes[3].eigenvalue.re + 2.0).abs() < 1e-13);    // time constant 1/2 s
/// assert!((modes.modes[4].natural_frequency - 4.0).abs() < 1e-13);
///
/// // A negative stiffness (an inverted pendulum, λ² = 1): one root grows, λ = +1.
/// let inverted = Linearization::<1> {
///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
///     mass: matrix![1.0], damping: matrix![0.0], stiffness: matrix![-1.0],
/// };
/// let modes = inverted.damped_modes()?;
/// assert!(modes.is_unstable() && modes.rigid_body_count() == 0);
/// let growing = modes.modes.iter().find(|m| m.kind == Unstable).unwrap();
/// assert!((growing.eigenvalue.re - 1.0).abs() < 1e-14 && growing.damping_ratio == -1.0);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DampedModeKind {
    /// A decaying or neutral oscillation: a conjugate pair `λ, λ̄`, reported once with `Im λ > 0`.
    Underdamped,
    /// A real root `λ < 0`: a motion that decays without oscillating (time constant `1/|λ|`).
    Overdamped,
    /// `|λ| ≤ √tolerance · max|λ|`: a free motion; each of its roots (two for a free coordinate,
    /// one if something damps it to ground) is reported.
    RigidBody,
    /// `Re λ > tolerance · max|λ|`: the motion grows (divergence if `λ` is real, flutter if not).
    Unstable,
}

/// One root of the damped problem `(λ²M + λC + K) φ = 0` and its shape.
///
/// ```
/// use lagrangian::linear::{DampedModeKind, Linearization};
/// use nalgebra::{matrix, Complex, SVector};
/// use std::f64::consts::PI;
/// // Two unit masses, unit springs to the walls and between them, Rayleigh damping C = βK: the
/// // undamped shapes (1, 1) and (1, −1) at ω = 1 and √3, with ζ = βω/2 and
/// // λ = −ζω + iω√(1 − ζ²).
/// let beta = 0.02;
/// let k = matrix![2.0, -1.0; -1.0, 2.0];
/// let lin = Linearization::<2> {
///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
///     mass: matrix![1.0, 0.0; 0.0, 1.0], damping: k * beta, stiffness: k,
/// };
/// let modes = lin.damped_modes()?;
/// for (mode, (omega, sign)) in modes.modes.iter().zip([(1.0, 1.0), (3f64.sqrt(), -1.0)]) {
///     let zeta = beta * omega / 2.0;
///     let wd = omega * (1.0 - zeta * zeta).sqrt();
///     assert_eq!(mode.kind, DampedModeKind::Underdamped);
///     assert!((mode.eigenvalue - Complex::new(-zeta * omega, wd)).norm() < 1e-13);
///     assert!((mode.natural_frequency - omega).abs() < 1e-13);
///     assert!((mode.natural_frequency_hz - omega / (2.0 * PI)).abs() < 1e-13);
///     assert!((mode.damping_ratio - zeta).abs() < 1e-13);
///     assert!((mode.damped_frequency - wd).abs() < 1e-13);
///     assert!((mode.damped_frequency_hz - wd / (2.0 * PI)).abs() < 1e-13);
///     // The dominant component is exactly 1; the other moves in phase or in opposition.
///     let d = mode.dominant_coordinate;
///     assert_eq!(mode.shape[d], Complex::new(1.0, 0.0));
///     assert!((mode.shape[1 - d] - Complex::new(sign, 0.0)).norm() < 1e-12);
///     assert!(mode.backward_error < 1e-14);
/// }
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedMode<const N: usize> {
    /// The eigenvalue `λ` (1/s); of a conjugate pair, the member with `Im λ > 0`.
    pub eigenvalue: Complex<f64>,
    /// `|λ|` (rad/s): the undamped natural frequency of an underdamped pair, the decay (or growth)
    /// rate of a real root.
    pub natural_frequency: f64,
    /// `|λ| / 2π` (Hz).
    pub natural_frequency_hz: f64,
    /// `ζ = −Re λ / |λ|`: the damping ratio of an underdamped pair (negative if it grows); 1 for a
    /// decaying real root, −1 for a growing one (a real root is not paired with another, as which
    /// two real roots belong together is not defined for `N > 1`); 0 for rigid-body roots, whose
    /// `λ` is rounding.
    pub damping_ratio: f64,
    /// `Im λ ≥ 0` (rad/s), the frequency at which the free motion oscillates.
    pub damped_frequency: f64,
    /// `Im λ / 2π` (Hz).
    pub damped_frequency_hz: f64,
    /// Underdamped, overdamped, rigid-body or unstable.
    pub kind: DampedModeKind,
    /// The shape `φ` (the coordinate part of the state-space eigenvector `[φ; λφ]`), scaled so
    /// that its dominant component is exactly `1 + 0i`: the others' moduli and arguments are the
    /// amplitudes and phases relative to it.
    pub shape: SVector<Complex<f64>, N>,
    /// The coordinate with the largest `|φᵢ| √Mᵢᵢ`.
    pub dominant_coordinate: usize,
    /// Normwise backward error of the pair `(λ, φ)` (Tisseur 2000):
    /// `‖P(λ)φ‖ / ((|λ|²‖M‖ + |λ|‖C‖ + ‖K‖) ‖φ‖)`, `P(λ) = λ²M + λC + K`, Frobenius norms.
    pub backward_error: f64,
}

/// The damped modes of a [`Linearization`], from [`Linearization::damped_modes`].
///
/// ```
/// use lagrangian::linear::{DampedModeKind, Linearization};
/// use nalgebra::{matrix, SVector};
/// // Two unit masses joined by a spring and a dashpot, free in space: the free translation is a
/// // double root λ = 0; the relative motion obeys λ² + 2cλ + 2k = 0.
/// let lin = Linearization::<2> {
///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
///     mass: matrix![1.0, 0.0; 0.0, 1.0],
///     damping: matrix![0.1, -0.1; -0.1, 0.1],
///     stiffness: matrix![8.0, -8.0; -8.0, 8.0],
/// };
/// let modes = lin.damped_modes()?;
/// assert_eq!(modes.rigid_body_count(), 2);
/// assert!(!modes.is_unstable());
/// let pair = modes.underdamped().next().unwrap();
/// assert_eq!(pair.kind, DampedModeKind::Underdamped);
/// assert!((pair.natural_frequency - 4.0).abs() < 1e-13);          // √(2k)
/// assert!((pair.damping_ratio - 0.2 / 8.0).abs() < 1e-13);        // 2c / (2·4)
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DampedModes<const N: usize> {
    /// All `2N` eigenvalues of the state matrix, by ascending `|λ|`, then `Im λ`.
    pub eigenvalues: Vec<Complex<f64>>,
    /// One entry per underdamped conjugate pair and per real or rigid-body root, by ascending
    /// [`natural_frequency`](DampedMode::natural_frequency); `2·(underdamped) + (others) = 2N`.
    pub modes: Vec<DampedMode<N>>,
    /// The relative threshold that was applied (see [`RIGID_BODY_TOLERANCE`]).
    pub tolerance: f64,
    /// `max|λ|` over the eigenvalues, the scale of the thresholds.
    pub max_abs_eigenvalue: f64,
}

impl<const N: usize> DampedModes<N> {
    /// The underdamped (oscillating, decaying) modes, by ascending natural frequency.
    ///
    /// ```
    /// use lagrangian::linear::Linearization;
    /// use nalgebra::{Matrix1, SMatrix, SVector};
    /// // m ẍ + c ẋ + k x = 0 with m = 1, k = 4, c = 0.4: ω = 2, ζ = c / (2√(km)) = 0.1.
    /// let lin = Linearization::<1> {
    ///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
    ///     mass: Matrix1::new(1.0), damping: Matrix1::new(0.4), stiffness: Matrix1::new(4.0),
    /// };
    /// let modes = lin.damped_modes()?;
    /// let mode = modes.underdamped().next().unwrap();
    /// assert!((mode.natural_frequency - 2.0).abs() < 1e-14);
    /// assert!((mode.damping_ratio - 0.1).abs() < 1e-14);
    /// assert!((mode.damped_frequency - 2.0 * 0.99f64.sqrt()).abs() < 1e-14);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    pub fn underdamped(&self) -> impl Iterator<Item = &DampedMode<N>> {
        self.modes
            .iter()
            .filter(|m| m.kind == DampedModeKind::Underdamped)
    }

    /// How many rigid-body roots there are (two per free coordinate, one if it is damped to
    /// ground).
    pub fn rigid_body_count(&self) -> usize {
        self.modes
            .iter()
            .filter(|m| m.kind == DampedModeKind::RigidBody)
            .count()
    }

    /// Whether some root grows ([`DampedModeKind::Unstable`]).
    pub fn is_unstable(&self) -> bool {
        self.modes
            .iter()
            .any(|m| m.kind == DampedModeKind::Unstable)
    }
}

impl<const N: usize> Linearization<N> {
    /// The undamped modes with the default threshold [`RIGID_BODY_TOLERANCE`]; see
    /// [`undamped_modes_with`](Self::undamped_modes_with).
    ///
    /// ```
    /// use lagrangian::linear::{Linearization, ModeKind};
    /// use nalgebra::{Matrix1, SMatrix, SVector};
    /// // The simple pendulum m l² θ̈ + m g l θ = 0 (m = 2 kg, l = 0.5 m): ω = √(g/l).
    /// let (m, l, g) = (2.0, 0.5, 9.81);
    /// let lin = Linearization::<1> {
    ///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
    ///     mass: Matrix1::new(m * l * l), damping: SMatrix::zeros(),
    ///     stiffness: Matrix1::new(m * g * l),
    /// };
    /// let mode = lin.undamped_modes()?.modes[0];
    /// assert_eq!(mode.kind, ModeKind::Elastic);
    /// assert!((mode.omega - (g / l).sqrt()).abs() < 1e-14);
    /// assert!((mode.shape[0] * mode.shape[0] * m * l * l - 1.0).abs() < 1e-14); // φᵀMφ = 1
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// As [`undamped_modes_with`](Self::undamped_modes_with).
    pub fn undamped_modes(&self) -> Result<UndampedModes<N>, Error> {
        self.undamped_modes_with(RIGID_BODY_TOLERANCE)
    }

    /// The undamped modes: `K_s φ = ω² M φ` with the symmetric part `K_s = (K + Kᵀ)/2` of the
    /// stiffness (the antisymmetric, circulatory part does no work over a cycle and has no place in
    /// a symmetric problem; [`damped_modes`](Self::damped_modes) keeps it) and the symmetric part
    /// of `M`.
    ///
    /// Solved as the symmetric eigenproblem of `L⁻¹ K_s L⁻ᵀ` with `M = LLᵀ` (Cholesky), so the
    /// shapes `φ = L⁻ᵀ y` of orthonormal `y` are mass-normalised, `φᵀMφ = 1`, and
    /// `M`-orthogonal. Rigid-body and unstable modes are recognised by `tolerance` relative to
    /// `max|ω²|` (see the [module documentation](crate::linear::modes)).
    ///
    /// ```
    /// use lagrangian::linear::Linearization;
    /// use nalgebra::{matrix, SMatrix, SVector};
    /// // Two unit masses, springs k = 1 to the walls and between them: ω² = 1 and 3.
    /// let lin = Linearization::<2> {
    ///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
    ///     mass: SMatrix::identity(), damping: SMatrix::zeros(),
    ///     stiffness: matrix![2.0, -1.0; -1.0, 2.0],
    /// };
    /// let modes = lin.undamped_modes_with(1e-12)?;
    /// assert!((modes.modes[0].omega_squared - 1.0).abs() < 1e-14);
    /// assert!((modes.modes[1].omega_squared - 3.0).abs() < 1e-14);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidOption`] if `tolerance` is not in `[0, 1)`; [`Error::NonFinite`] if `M` or
    /// `K` holds NaN or an infinity; [`Error::MassMatrixNotPositiveDefinite`] (with the
    /// linearisation's `t`) if Cholesky fails on `M`; [`Error::NotConverged`] if the symmetric
    /// QR iteration does not converge; [`Error::OutOfRange`] if an `ω²` or a shape leaves
    /// f64's range (`K/M` beyond 1.8e308, or a non-zero `ω²` below 2.2e-308), or if an entry
    /// of `M` or `K` is more than ~1e307 below the largest of its matrix. `M` and `K` are
    /// scaled by powers of 2 to a largest entry of about 1 before the eigenproblem, so that any
    /// finite scale works; the range within one matrix is what that scaling cannot keep.
    pub fn undamped_modes_with(&self, tolerance: f64) -> Result<UndampedModes<N>, Error> {
        check_tolerance(tolerance)?;
        check_finite(self.t, &self.mass, "mass matrix M")?;
        check_finite(self.t, &self.stiffness, "stiffness matrix K")?;
        if N == 0 {
            return Ok(UndampedModes {
                modes: Vec::new(),
                tolerance,
                max_abs_omega_squared: 0.0,
            });
        }
        let m_orig = symmetric_part(&self.mass);
        let k_orig = symmetric_part(&self.stiffness);
        let c = symmetric_part(&self.damping);
        // Solved for M·2^−em and K·2^−ek (exact), whose largest entries are about 1: near
        // f64::MAX the QR iteration's squares overflow (K = diag(f64::MAX, 1) gave NaN
        // frequencies). Then ω² = ω'²·2^(ek − em) and φ = φ'·2^(−em/2) (em even).
        let (em, ek) = (
            binary_exponent(m_orig.amax()) & !1,
            binary_exponent(k_orig.amax()),
        );
        let m = m_orig * pow2(-em);
        let k = k_orig * pow2(-ek);
        let phi_scale = pow2(-em / 2);
        // An entry that the scaling pushed below f64's normal range has lost digits (or is 0):
        // its modes would come out wrong without a word (K = diag(1.2e-61, 1e255) gave ω off
        // by 1.8e-8), so such a range is refused.
        check_scaled_range(&m_orig, &m, "mass matrix M")?;
        check_scaled_range(&k_orig, &k, "stiffness matrix K")?;
        let not_pd = || spd::not_positive_definite(self.t, &m_orig);
        let l = m.cholesky().ok_or_else(not_pd)?.l();
        // L⁻¹ K_s L⁻ᵀ by two triangular solves instead of an explicit inverse.
        let x = l.solve_lower_triangular(&k).ok_or_else(not_pd)?;
        let s = l
            .solve_lower_triangular(&x.transpose())
            .ok_or_else(not_pd)?;
        check_finite(
            self.t,
            &s,
            "L⁻¹KL⁻ᵀ (K and M scaled to 1: their dynamic range exceeds f64's range)",
        )?;
        // nalgebra's symmetric QR scales by the largest entry: an entry more than ~1e-292 below
        // it would lose digits there (M = diag(1e155, 1), K = diag(1, 1e162) gave the lower ω
        // off by 1.2e-7), so such a spread of ω² is refused.
        let top = s.amax();
        if let Some(v) = s
            .iter()
            .find(|v| **v != 0.0 && v.abs() < top * f64::MIN_POSITIVE / f64::EPSILON)
        {
            return Err(Error::OutOfRange {
                quantity: "an entry of L⁻¹KL⁻ᵀ (the spread of the undamped ω²)".into(),
                value: *v,
                valid: format!(
                    "entries within a dynamic range of ~1e292 of the largest ({top:e}): the \
                     eigenvalue iteration, scaled to it, would resolve this one only in part"
                ),
            });
        }
        let s = DMatrix::from_iterator(N, N, symmetric_part(&s).iter().copied());
        let eig = SymmetricEigen::try_new(s, f64::EPSILON, 1000 * N.max(1)).ok_or_else(|| {
            Error::NotConverged {
                what: "symmetric QR iteration of L⁻¹ K L⁻ᵀ".into(),
                iterations: 1000 * N.max(1),
                residual: f64::NAN,
                last: Vec::new(),
                reason: EIGEN_ADVICE.into(),
            }
        })?;
        let max_abs_scaled = eig.eigenvalues.amax();
        let max_abs = ldexp(max_abs_scaled, ek - em);
        if !max_abs.is_finite() {
            return Err(Error::OutOfRange {
                quantity: "largest |ω²| of the undamped modes".into(),
                value: max_abs,
                valid: format!(
                    "a value within f64's range (< {:e}): K / M reaches {:e} · 2^{}",
                    f64::MAX,
                    max_abs_scaled,
                    ek - em
                ),
            });
        }
        let threshold = tolerance * max_abs_scaled;
        let (k_norm, m_norm) = (k.norm(), m.norm());
        let mut modes = Vec::with_capacity(N);
        for i in 0..N {
            let w2s = eig.eigenvalues[i];
            let w2 = ldexp(w2s, ek - em);
            let y = SVector::<f64, N>::from_iterator(eig.eigenvectors.column(i).iter().copied());
            let phis = l.tr_solve_lower_triangular(&y).ok_or_else(not_pd)?;
            let kind = if w2s.abs() <= threshold {
                ModeKind::RigidBody
            } else if w2s < 0.0 {
                ModeKind::Unstable
            } else {
                ModeKind::Elastic
            };
            let (energy_fraction, dominant) = energy_fractions(&m, &phis);
            let mut phi = phis * phi_scale;
            if phi[dominant] < 0.0 {
                phi = -phi;
            }
            let omega = if kind == ModeKind::Elastic {
                w2.sqrt()
            } else {
                0.0
            };
            let modal_damping_ratio = if kind == ModeKind::Elastic {
                phi.dot(&(c * phi)) / (2.0 * omega)
            } else {
                0.0
            };
            // Relative, so the same in the scaled problem.
            let residual =
                (k * phis - m * phis * w2s).norm() / ((k_norm + w2s.abs() * m_norm) * phis.norm());
            // ω² below f64's normal range has lost digits as surely as one above it overflows.
            let underflowed = w2s != 0.0 && w2.abs() < f64::MIN_POSITIVE;
            if underflowed
                || !(w2.is_finite() && omega.is_finite() && phi.iter().all(|v| v.is_finite()))
            {
                return Err(Error::OutOfRange {
                    quantity: format!("undamped mode {i} (ω² or its mass-normalised shape)"),
                    value: w2,
                    valid: format!(
                        "a mode within f64's range: M's and K's largest entries are 2^{em} and \
                         2^{ek}, too far apart"
                    ),
                });
            }
            modes.push(UndampedMode {
                omega_squared: w2,
                omega,
                frequency_hz: omega / (2.0 * std::f64::consts::PI),
                kind,
                shape: phi,
                energy_fraction,
                dominant_coordinate: dominant,
                modal_damping_ratio,
                residual,
            });
        }
        modes.sort_by(|a, b| a.omega_squared.total_cmp(&b.omega_squared));
        Ok(UndampedModes {
            modes,
            tolerance,
            max_abs_omega_squared: max_abs,
        })
    }

    /// The first-order state matrix `A = [[0, I], [−M⁻¹K, −M⁻¹C]]` (`2N × 2N`) of
    /// `d/dt [δq; δq̇] = A [δq; δq̇]`, with `M⁻¹` applied by Cholesky of the symmetric part of `M`.
    ///
    /// ```
    /// use lagrangian::linear::Linearization;
    /// use nalgebra::{Matrix1, SMatrix, SVector};
    /// let lin = Linearization::<1> {
    ///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
    ///     mass: Matrix1::new(2.0), damping: Matrix1::new(1.0), stiffness: Matrix1::new(8.0),
    /// };
    /// let a = lin.state_matrix()?;
    /// // M⁻¹ by Cholesky (√2): equal to rounding.
    /// assert!((a - nalgebra::dmatrix![0.0, 1.0; -4.0, -0.5]).amax() < 1e-15);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::NonFinite`] if `M`, `C` or `K` holds NaN or an infinity;
    /// [`Error::MassMatrixNotPositiveDefinite`] if Cholesky fails on `M`; [`Error::OutOfRange`]
    /// if an entry of `M⁻¹K` or `M⁻¹C` overflows (their scales beyond f64's range of 1.8e308).
    pub fn state_matrix(&self) -> Result<DMatrix<f64>, Error> {
        check_finite(self.t, &self.mass, "mass matrix M")?;
        check_finite(self.t, &self.damping, "damping matrix C")?;
        check_finite(self.t, &self.stiffness, "stiffness matrix K")?;
        let m = symmetric_part(&self.mass);
        let chol = m
            .cholesky()
            .ok_or_else(|| spd::not_positive_definite(self.t, &m))?;
        let mk = chol.solve(&self.stiffness);
        let mc = chol.solve(&self.damping);
        for (product, name) in [(&mk, "M⁻¹K"), (&mc, "M⁻¹C")] {
            if let Some(v) = product.iter().find(|v| !v.is_finite()) {
                return Err(Error::OutOfRange {
                    quantity: format!("an entry of {name} in the state matrix"),
                    value: *v,
                    valid: format!(
                        "entries within f64's range (< {:e}): M's smallest scale against K's or \
                         C's largest overflows (M ≈ {:e}, K ≈ {:e}, C ≈ {:e} at most)",
                        f64::MAX,
                        m.amax(),
                        self.stiffness.amax(),
                        self.damping.amax()
                    ),
                });
            }
        }
        // The other end of the range: a column of K or C that is not zero but whose M⁻¹-image
        // underflowed (to a subnormal, or to 0) has lost the root it carries (M = diag(1,
        // 1e236), K = diag(1e-63, 1e-88) gave every root as 0 inside `Ok`).
        for (product, original, name) in
            [(&mk, &self.stiffness, "M⁻¹K"), (&mc, &self.damping, "M⁻¹C")]
        {
            for j in 0..N {
                let column = product.column(j);
                let subnormal = column
                    .iter()
                    .any(|v| *v != 0.0 && v.abs() < f64::MIN_POSITIVE);
                let vanished = original.column(j).amax() > 0.0 && column.amax() == 0.0;
                if subnormal || vanished {
                    return Err(Error::OutOfRange {
                        quantity: format!("column {j} of {name} in the state matrix"),
                        value: column.amax(),
                        valid: format!(
                            "entries within f64's normal range (> {:e}): M's largest scale \
                             against K's or C's smallest underflows (M ≈ {:e} at most)",
                            f64::MIN_POSITIVE,
                            m.amax()
                        ),
                    });
                }
            }
        }
        let mut a = DMatrix::zeros(2 * N, 2 * N);
        for i in 0..N {
            a[(i, N + i)] = 1.0;
            for j in 0..N {
                a[(N + i, j)] = -mk[(i, j)];
                a[(N + i, N + j)] = -mc[(i, j)];
            }
        }
        Ok(a)
    }

    /// The damped modes with the default threshold [`RIGID_BODY_TOLERANCE`]; see
    /// [`damped_modes_with`](Self::damped_modes_with).
    ///
    /// ```
    /// use lagrangian::linear::{DampedModeKind, Linearization};
    /// use nalgebra::{Matrix1, SMatrix, SVector};
    /// // m ẍ + c ẋ + k x = 0 with ζ = 2: two real roots ω(−ζ ± √(ζ² − 1)).
    /// let (m, k) = (1.0, 9.0);
    /// let lin = Linearization::<1> {
    ///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
    ///     mass: Matrix1::new(m), damping: Matrix1::new(2.0 * 2.0 * 3.0), stiffness: Matrix1::new(k),
    /// };
    /// let modes = lin.damped_modes()?;
    /// assert!(modes.modes.iter().all(|r| r.kind == DampedModeKind::Overdamped));
    /// let slow = 3.0 * (2.0 - 3f64.sqrt());
    /// assert!((modes.modes[0].eigenvalue.re + slow).abs() < 1e-13);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// As [`damped_modes_with`](Self::damped_modes_with).
    pub fn damped_modes(&self) -> Result<DampedModes<N>, Error> {
        self.damped_modes_with(RIGID_BODY_TOLERANCE)
    }

    /// The damped modes: the roots of `det(λ²M + λC + K) = 0` as the eigenvalues of the state
    /// matrix [`state_matrix`](Self::state_matrix) (balanced, then the real Schur form by
    /// nalgebra's double-shift QR, whose `1 × 1` and `2 × 2` diagonal blocks give the real roots
    /// and the conjugate pairs), with `C` and `K` as they are (not symmetrised).
    ///
    /// Each shape is the null vector of `P(λ) = λ²M + λC + K` by inverse iteration in complex
    /// arithmetic (from two fixed starting vectors, the one with the smaller backward error kept),
    /// orthogonalised against the shapes already found for an equal eigenvalue so that a repeated
    /// semisimple root gets independent shapes (the two roots of a free coordinate share one
    /// shape: their pair is defective). Roots are classified by `tolerance` relative to `max|λ|`
    /// (see the [module documentation](crate::linear::modes)).
    ///
    /// ```
    /// use lagrangian::linear::Linearization;
    /// use nalgebra::{Matrix1, SMatrix, SVector};
    /// // Without damping, λ = ±iω: the damped problem gives the undamped frequency, ζ = 0.
    /// let lin = Linearization::<1> {
    ///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
    ///     mass: Matrix1::new(1.0), damping: SMatrix::zeros(), stiffness: Matrix1::new(25.0),
    /// };
    /// let mode = lin.damped_modes_with(1e-12)?.modes[0];
    /// assert!((mode.damped_frequency - 5.0).abs() < 1e-14 && mode.damping_ratio.abs() < 1e-15);
    /// assert!(mode.backward_error < 1e-15);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidOption`] if `tolerance` is not in `[0, 1)`; as
    /// [`state_matrix`](Self::state_matrix); [`Error::NotConverged`] if the QR iteration does
    /// not converge.
    pub fn damped_modes_with(&self, tolerance: f64) -> Result<DampedModes<N>, Error> {
        check_tolerance(tolerance)?;
        let a = self.state_matrix()?;
        let eigenvalues = state_eigenvalues(a, self.t)?;
        let max_abs = eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max);
        let rigid = tolerance.sqrt() * max_abs;
        let growing = tolerance * max_abs;
        let m = symmetric_part(&self.mass);
        let (c, k) = (self.damping, self.stiffness);
        let (mn, cn, kn) = (m.norm(), c.norm(), k.norm());
        let mut modes: Vec<DampedMode<N>> = Vec::with_capacity(2 * N);
        let mut found: Vec<(Complex<f64>, SVector<Complex<f64>, N>)> = Vec::new();
        for &lambda in &eigenvalues {
            let abs = lambda.norm();
            let kind = if abs <= rigid {
                DampedModeKind::RigidBody
            } else if lambda.im < 0.0 {
                continue; // reported with its conjugate
            } else if lambda.re > growing {
                DampedModeKind::Unstable
            } else if lambda.im > 0.0 {
                DampedModeKind::Underdamped
            } else {
                DampedModeKind::Overdamped
            };
            // Shapes already found for (numerically) the same eigenvalue: a repeated root.
            let same: Vec<SVector<Complex<f64>, N>> = found
                .iter()
                .filter(|(l, _)| (l - lambda).norm() <= 1e-8 * max_abs.max(f64::MIN_POSITIVE))
                .map(|(_, v)| *v)
                .collect();
            let p = quadratic(&m, &c, &k, lambda);
            let scale = abs * abs * mn + abs * cn + kn;
            let mut phi = null_vector(&p, &same, scale);
            found.push((lambda, phi));
            let dominant = (0..N)
                .max_by(|&i, &j| {
                    let wi = phi[i].norm() * m[(i, i)].sqrt();
                    let wj = phi[j].norm() * m[(j, j)].sqrt();
                    wi.total_cmp(&wj)
                })
                .unwrap_or(0);
            let pivot = phi[dominant];
            if pivot.norm() > 0.0 {
                phi /= pivot;
                phi[dominant] = Complex::new(1.0, 0.0);
            }
            let backward_error = (p * phi).norm() / (scale * phi.norm());
            let damping_ratio = if kind == DampedModeKind::RigidBody || abs == 0.0 {
                0.0
            } else {
                -lambda.re / abs
            };
            let damped_frequency = lambda.im.abs();
            modes.push(DampedMode {
                eigenvalue: if lambda.im < 0.0 {
                    lambda.conj()
                } else {
                    lambda
                },
                natural_frequency: abs,
                natural_frequency_hz: abs / (2.0 * std::f64::consts::PI),
                damping_ratio,
                damped_frequency,
                damped_frequency_hz: damped_frequency / (2.0 * std::f64::consts::PI),
                kind,
                shape: phi,
                dominant_coordinate: dominant,
                backward_error,
            });
        }
        modes.sort_by(|a, b| {
            a.natural_frequency
                .total_cmp(&b.natural_frequency)
                .then(a.eigenvalue.im.total_cmp(&b.eigenvalue.im))
        });
        Ok(DampedModes {
            eigenvalues,
            modes,
            tolerance,
            max_abs_eigenvalue: max_abs,
        })
    }
}

/// The binary exponent `e` with `2^e ≤ x < 2^(e+1)` (0 for 0 or a non-finite `x`), clamped so
/// that `2^−e` is a normal number.
fn binary_exponent(x: f64) -> i32 {
    if x > 0.0 && x.is_finite() {
        (x.log2().floor() as i32).clamp(-1020, 1020)
    } else {
        0
    }
}

/// Refuses a matrix whose non-zero entries, scaled by a power of 2 to a largest entry of about
/// 1, fall below f64's normal range (a dynamic range within the matrix beyond ~1e307): those
/// entries would have lost precision, or vanished.
fn check_scaled_range<const N: usize>(
    original: &SMatrix<f64, N, N>,
    scaled: &SMatrix<f64, N, N>,
    name: &str,
) -> Result<(), Error> {
    for (o, s) in original.iter().zip(scaled.iter()) {
        if *o != 0.0 && s.abs() < f64::MIN_POSITIVE {
            return Err(Error::OutOfRange {
                quantity: format!("an entry of the {name}"),
                value: *o,
                valid: format!(
                    "entries within a dynamic range of ~1e307 of the matrix's largest ({:e}): \
                     scaled to it, this one leaves f64's normal range and would lose precision",
                    original.amax()
                ),
            });
        }
    }
    Ok(())
}

/// `2^e` for `|e| ≤ 1020` (exact).
fn pow2(e: i32) -> f64 {
    2f64.powi(e)
}

/// `x·2^e` for `|e| ≤ 2040`, by two exact factors (one `2^e` would overflow first).
fn ldexp(x: f64, e: i32) -> f64 {
    let half = e / 2;
    x * pow2(half) * pow2(e - half)
}

/// `(A + Aᵀ)/2`.
fn symmetric_part<const N: usize>(a: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    (a + a.transpose()) * 0.5
}

fn check_tolerance(tolerance: f64) -> Result<(), Error> {
    if (0.0..1.0).contains(&tolerance) {
        Ok(())
    } else {
        Err(Error::invalid_option(
            "tolerance",
            tolerance,
            "a relative threshold in [0, 1), e.g. 1e-10",
        ))
    }
}

fn check_finite<const N: usize>(t: f64, a: &SMatrix<f64, N, N>, name: &str) -> Result<(), Error> {
    if a.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite {
            t,
            quantity: name.into(),
        })
    }
}

/// `φᵢ² Mᵢᵢ / Σ φⱼ² Mⱼⱼ` and the index of the largest.
fn energy_fractions<const N: usize>(
    m: &SMatrix<f64, N, N>,
    phi: &SVector<f64, N>,
) -> (SVector<f64, N>, usize) {
    let mut e = SVector::<f64, N>::from_fn(|i, _| phi[i] * phi[i] * m[(i, i)]);
    let sum = e.sum();
    if sum > 0.0 {
        e /= sum;
    }
    (e, e.imax())
}

/// `P(λ) = λ²M + λC + K`.
fn quadratic<const N: usize>(
    m: &SMatrix<f64, N, N>,
    c: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, N, N>,
    lambda: Complex<f64>,
) -> SMatrix<Complex<f64>, N, N> {
    SMatrix::from_fn(|i, j| lambda * lambda * m[(i, j)] + lambda * c[(i, j)] + k[(i, j)])
}

/// The eigenvalues of a real square matrix from its real Schur form, after Parlett–Reinsch
/// balancing (a diagonal similarity, so the eigenvalues are unchanged), sorted by `|λ|`, `Im λ`.
///
/// The `2 × 2` diagonal blocks are solved here, for either sign of their discriminant: nalgebra's
/// `complex_eigenvalues` assumes that every block its QR iteration leaves has complex roots
/// (dimforge/nalgebra#655 was a close real pair where that failed and gave NaN; 0.35 gets that
/// matrix right, but nothing here depends on it).
fn state_eigenvalues(mut a: DMatrix<f64>, t: f64) -> Result<Vec<Complex<f64>>, Error> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    balance(&mut a);
    // nalgebra counts one sweep per deflation attempt; LAPACK allows 30 per eigenvalue.
    let budget = 30 * n.max(10);
    let schur = Schur::try_new(a, f64::EPSILON, budget).ok_or_else(|| Error::NotConverged {
        what: "QR iteration of the state matrix (real Schur form)".into(),
        iterations: budget,
        residual: f64::NAN,
        last: Vec::new(),
        reason: EIGEN_ADVICE.into(),
    })?;
    let (_, tq) = schur.unpack();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && tq[(i + 1, i)] != 0.0 {
            let (a, b, c, d) = (
                tq[(i, i)],
                tq[(i, i + 1)],
                tq[(i + 1, i)],
                tq[(i + 1, i + 1)],
            );
            let half_trace = 0.5 * (a + d);
            let p = 0.5 * (a - d);
            let disc = p * p + b * c;
            if disc >= 0.0 {
                // Real pair; the larger root in magnitude without cancellation, the other
                // from the determinant.
                let r = disc.sqrt();
                let big = if half_trace >= 0.0 {
                    half_trace + r
                } else {
                    half_trace - r
                };
                let det = a * d - b * c;
                let small = if big != 0.0 { det / big } else { 0.0 };
                out.push(Complex::new(big, 0.0));
                out.push(Complex::new(small, 0.0));
            } else {
                let r = (-disc).sqrt();
                out.push(Complex::new(half_trace, r));
                out.push(Complex::new(half_trace, -r));
            }
            i += 2;
        } else {
            out.push(Complex::new(tq[(i, i)], 0.0));
            i += 1;
        }
    }
    if let Some(bad) = out.iter().find(|l| !(l.re.is_finite() && l.im.is_finite())) {
        return Err(Error::NonFinite {
            t,
            quantity: format!("eigenvalue {bad} of the state matrix"),
        });
    }
    out.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(x.im.total_cmp(&y.im)));
    Ok(out)
}

/// The most sweeps of [`balance`]; LAPACK's `dgebal` needs a handful on ordinary matrices.
const MAX_BALANCE_SWEEPS: usize = 100;

/// Parlett–Reinsch balancing (EISPACK's `balanc`, LAPACK's `dgebal` without its permutations):
/// the diagonal similarity `D⁻¹AD` by powers of 2 that brings each index's off-diagonal row
/// and column norms within a factor 2 of each other, so that the QR iteration does not see the
/// artificial range of units (N and N·m, a mass of 1e-200 beside one of 1). Powers of 2 are
/// exact, so the eigenvalues are unchanged.
///
/// Used instead of nalgebra's `balance_parlett_reinsch`, which (0.35) squares the row and
/// column norms: once an entry exceeds ~1.3e154 (a state matrix of `M = diag(1e-200, 1)`) the
/// squares are infinite and its loop never ends. This one sums absolute values (no squares),
/// stops after [`MAX_BALANCE_SWEEPS`] sweeps (an unbalanced matrix only costs accuracy), never
/// scales by more than 2^±300 per sweep, and skips a scaling that would overflow or underflow
/// an entry.
fn balance(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    const CAP: f64 = 2.037_035_976_334_486e90; // 2^300
    for _ in 0..MAX_BALANCE_SWEEPS {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0_f64, 0.0_f64);
            for j in (0..n).filter(|&j| j != i) {
                c += a[(j, i)].abs();
                r += a[(i, j)].abs();
            }
            if !(c > 0.0 && r > 0.0 && c.is_finite() && r.is_finite()) {
                continue;
            }
            let s = c + r;
            // f = 2^k with c·f ≈ r/f; cf tracks c·f².
            let (mut f, mut cf) = (1.0_f64, c);
            while cf < 0.5 * r && f < CAP {
                f *= 2.0;
                cf *= 4.0;
            }
            while cf >= 2.0 * r && f > 1.0 / CAP {
                f *= 0.5;
                cf *= 0.25;
            }
            if (cf + r) / f >= 0.95 * s {
                continue;
            }
            let representable = (0..n).filter(|&j| j != i).all(|j| {
                let (row, col) = (a[(i, j)] / f, a[(j, i)] * f);
                let ok = |old: f64, new: f64| new.is_finite() && (old == 0.0 || new != 0.0);
                ok(a[(i, j)], row) && ok(a[(j, i)], col)
            });
            if !representable {
                continue;
            }
            converged = false;
            for j in 0..n {
                a[(i, j)] /= f;
                a[(j, i)] *= f;
            }
        }
        if converged {
            return;
        }
    }
}

/// A null vector of the (nearly) singular `p` by inverse iteration, orthogonal to `deflate`
/// (shapes already found for the same eigenvalue) when that still leaves a null vector; from two
/// starting vectors, the one with the smaller residual is returned. `scale` is the norm that
/// makes the residual relative.
fn null_vector<const N: usize>(
    p: &SMatrix<Complex<f64>, N, N>,
    deflate: &[SVector<Complex<f64>, N>],
    scale: f64,
) -> SVector<Complex<f64>, N> {
    // A singular P(λ) (exact zero pivot, e.g. K of a free coordinate at λ = 0) cannot be
    // solved; a shift at rounding level of its norm leaves the null vector where it is.
    // (Dynamic size: nalgebra's LU of a fixed size needs a dimension it can name as a type.)
    let pd = DMatrix::from_iterator(N, N, p.iter().copied());
    let lu = {
        let lu = pd.clone().lu();
        if lu.is_invertible() {
            lu
        } else {
            let shift = Complex::new(f64::EPSILON * scale.max(f64::MIN_POSITIVE), 0.0);
            (pd + DMatrix::<Complex<f64>>::identity(N, N) * shift).lu()
        }
    };
    let residual = |x: &SVector<Complex<f64>, N>| (p * x).norm() / x.norm();
    let project = |x: &mut SVector<Complex<f64>, N>, basis: &[SVector<Complex<f64>, N>]| {
        for v in basis {
            let vn = v.norm_squared();
            if vn > 0.0 {
                let coef = v.dotc(x) / vn;
                *x -= v * coef;
            }
        }
    };
    let iterate = |mut x: SVector<Complex<f64>, N>, basis: &[SVector<Complex<f64>, N>]| {
        project(&mut x, basis);
        for _ in 0..4 {
            let nx = x.norm();
            if !(nx > 0.0 && nx.is_finite()) {
                break;
            }
            x /= Complex::new(nx, 0.0);
            match lu.solve(&DVector::from_iterator(N, x.iter().copied())) {
                Some(y) if y.iter().all(|z| z.re.is_finite() && z.im.is_finite()) => {
                    let mut y = SVector::<Complex<f64>, N>::from_iterator(y.iter().copied());
                    project(&mut y, basis);
                    x = y;
                }
                _ => break,
            }
        }
        let nx = x.norm();
        if nx > 0.0 && nx.is_finite() {
            x / Complex::new(nx, 0.0)
        } else {
            x
        }
    };
    // Two fixed, unstructured starting vectors: a symmetric system can make one of them exactly
    // orthogonal to the shape sought.
    let start = |s: f64| {
        SVector::<Complex<f64>, N>::from_fn(|i, _| {
            let x = i as f64;
            Complex::new((1.3 * x + s).cos() + 1.5, (2.1 * x + 0.3 * s).sin())
        })
    };
    let best = |a: SVector<Complex<f64>, N>, b: SVector<Complex<f64>, N>| {
        let (ra, rb) = (residual(&a), residual(&b));
        if rb.is_finite() && (ra.is_nan() || rb < ra) {
            b
        } else {
            a
        }
    };
    let free = best(iterate(start(0.7), &[]), iterate(start(2.9), &[]));
    if deflate.is_empty() {
        return free;
    }
    // A repeated root: prefer a shape independent of those already found, if one exists with a
    // residual as small (a semisimple root); otherwise (a defective pair) the free one.
    let independent = best(iterate(start(0.7), deflate), iterate(start(2.9), deflate));
    let (rf, ri) = (residual(&free), residual(&independent));
    if ri.is_finite() && ri <= 100.0 * rf.max(f64::EPSILON * scale) {
        independent
    } else {
        free
    }
}
