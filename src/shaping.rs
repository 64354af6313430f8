//! Input shapers: zero-vibration (ZV), zero-vibration-and-derivative (ZVD) and extra-insensitive
//! (EI) impulse sequences for one mode of given natural frequency `ω` and damping ratio `ζ`,
//! applied to the set-point profiles the models use, with their residual-vibration sensitivity.
//!
//! A shaper is a short train of impulses `Σ Aᵢ δ(t − tᵢ)` with `t₁ = 0`, `tᵢ` increasing and
//! `Σ Aᵢ = 1`. Convolving a command `u(t)` with it gives the shaped command
//! `u_s(t) = Σ Aᵢ u(t − tᵢ)`: it reaches the same final value, later by the shaper's
//! [`duration`](Shaper::duration), and leaves (almost) no vibration in the mode it was designed
//! for. How much it leaves in a mode of another frequency is the residual vibration
//! `V(ω, ζ)` of Singer & Seering (1990):
//!
//! ```text
//! V(ω, ζ) = e^{−ζωtₙ} · sqrt( (Σ Aᵢ e^{ζωtᵢ} cos ω_d tᵢ)² + (Σ Aᵢ e^{ζωtᵢ} sin ω_d tᵢ)² ),
//! ω_d = ω sqrt(1 − ζ²)
//! ```
//!
//! ([`Shaper::residual_vibration`]): the amplitude of the free vibration after the last impulse
//! `tₙ`, relative to that of one unit impulse at `tₙ`. Because convolution commutes, it is also
//! the ratio for any command, not only an impulse or a step: a linear mode driven by `u_s` rings
//! after both commands have ended with `e^{ζωtₙ}·V(ω, ζ)` times the amplitude it has at the
//! same time when driven by `u` (the factor `e^{ζωtₙ}` because the unshaped command started the
//! decay `tₙ` earlier; it is 1 for an undamped mode).
//!
//! * **ZV** (Singer & Seering 1990): two impulses half a damped period apart,
//!   `A = [1, K]/(1 + K)`, `t = [0, T_d/2]`, `K = exp(−ζπ/sqrt(1 − ζ²))`, `T_d = 2π/ω_d`:
//!   `V = 0` at the design frequency.
//! * **ZVD** (ibid.): `A = [1, 2K, K²]/(1 + K)²`, `t = [0, T_d/2, T_d]`: `V = 0` and
//!   `∂V/∂ω = 0` at the design frequency, so a frequency error of `δ` leaves `V = O(δ²)`.
//! * **EI** (Singhose, Seering & Singer 1994; Singhose, Derezinski & Singer 1996): three
//!   impulses that leave `V = V_tol` (a tolerance, 5 % by default) at the design frequency, with
//!   `∂V/∂ω = 0` there, and `V = 0` at one frequency below and one above it; the band of
//!   `V ≤ V_tol` is then much wider than ZVD's for about the same duration. For `ζ = 0` it is
//!   `A = [(1 + V_tol)/4, (1 − V_tol)/2, (1 + V_tol)/4]`, `t = [0, T/2, T]`; for `ζ > 0` it is
//!   solved from those conditions by Newton's method (see [`Shaper::ei`]).
//!
//! [`Shaper::apply`] shapes a piecewise-linear [`Profile`] exactly (the result is again
//! piecewise linear), [`Shaper::apply_to_motor`] the command of a drive (a [`CommandedDrive`],
//! such as the models' hydraulic motor, whose command is its reference speed), and
//! [`Shaper::shape_fn`] any command given as a function. See [docs/shaping.md](https://github.com/lagrangian-rs/lagrangian/blob/main/docs/shaping.md) for the theory,
//! the sources and the measured figures.
//!
//! ```
//! use lagrangian::profile::Profile;
//! use lagrangian::shaping::Shaper;
//! // A mode at 2 rad/s with 2 % damping; a set point ramped from 0 to 1 between 1 s and 1.5 s.
//! let zvd = Shaper::zvd(2.0, 0.02)?;
//! let command = Profile::new(&[(1.0, 0.0), (1.5, 1.0)])?;
//! let shaped = zvd.apply(&command)?;
//! assert_eq!(shaped.value(0.0), 0.0);
//! assert!((shaped.value(1.5 + zvd.duration()) - 1.0).abs() < 1e-15);
//! // No residual vibration at the design mode.
//! assert!(zvd.residual_vibration(2.0, 0.02)? < 1e-15);
//! // Undamped, ZVD leaves V = cos²(πr/2) at r = ω/ω_design: 2.4 % at 10 % below the design.
//! let undamped = Shaper::zvd(2.0, 0.0)?;
//! let expected = (0.45 * std::f64::consts::PI).cos().powi(2);
//! assert!((undamped.residual_vibration(1.8, 0.0)? - expected).abs() < 1e-15);
//! # Ok::<(), lagrangian::Error>(())
//! ```

use crate::error::Short;
use crate::profile::Profile;
use crate::{DualScalar, Error};
use nalgebra::SVector;
use num_dual::jacobian;
use std::f64::consts::PI;

/// The vibration tolerance of [`Shaper::ei`] that the literature uses: 5 % of the unshaped
/// residual vibration.
pub const DEFAULT_VIBRATION_TOLERANCE: f64 = 0.05;

/// A drive commanded by a piecewise-linear [`Profile`], whose command
/// [`Shaper::apply_to_motor`] can replace by the shaped one.
///
/// Shaping needs no more of a drive than this, so the core names no model type: the models'
/// [`HydraulicMotor`](crate::models::drives::HydraulicMotor) implements it (its command is the
/// no-load reference speed), and so can a user's own drive.
///
/// ```
/// use lagrangian::profile::Profile;
/// use lagrangian::shaping::{CommandedDrive, Shaper};
/// /// A valve whose opening follows a set point, with a fixed gain.
/// struct Valve { gain: f64, opening: Profile }
/// impl CommandedDrive for Valve {
///     fn command(&self) -> &Profile { &self.opening }
///     fn with_command(&self, opening: Profile) -> Result<Self, lagrangian::Error> {
///         Ok(Valve { gain: self.gain, opening })
///     }
/// }
/// let valve = Valve { gain: 2.0, opening: Profile::new(&[(0.0, 0.0), (0.1, 1.0)])? };
/// let shaped = Shaper::zvd(2.0, 0.05)?.apply_to_motor(&valve)?;
/// assert_eq!(shaped.gain, 2.0);
/// assert!((shaped.opening.value(10.0) - 1.0).abs() < 1e-15);
/// # Ok::<(), lagrangian::Error>(())
/// ```
pub trait CommandedDrive: Sized {
    /// The drive's command `u(t)`.
    fn command(&self) -> &Profile;

    /// The same drive with `command` in place of its own.
    ///
    /// # Errors
    /// Whatever the drive's constructor refuses (for the models' hydraulic motor, nothing: its
    /// droop and relief torque were checked when it was built).
    fn with_command(&self, command: Profile) -> Result<Self, Error>;
}

/// One impulse of a [`Shaper`]: `amplitude · δ(t − time)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impulse {
    /// When, in s after the first impulse (≥ 0).
    pub time: f64,
    /// Its amplitude (all of a shaper's amplitudes sum to 1).
    pub amplitude: f64,
}

/// Which family a [`Shaper`] belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ShaperKind {
    /// One unit impulse at `t = 0`: the command unchanged.
    Identity,
    /// Zero vibration (two impulses).
    Zv,
    /// Zero vibration and zero derivative (three impulses).
    Zvd,
    /// Extra insensitive (three impulses) for a vibration tolerance `V_tol`.
    Ei {
        /// The residual vibration left at the design frequency, `0 < V_tol < 1`.
        vibration_tolerance: f64,
    },
}

/// An input shaper: impulses at times `0 = t₁ < t₂ < …` with amplitudes summing to 1, designed
/// for one mode (see the [module documentation](self)).
///
/// ```
/// use lagrangian::shaping::{Shaper, ShaperKind};
/// let zv = Shaper::zv(std::f64::consts::PI, 0.0)?; // a mode of period 2 s
/// assert_eq!(zv.kind(), ShaperKind::Zv);
/// assert_eq!(zv.impulses().len(), 2);
/// assert!((zv.duration() - 1.0).abs() < 1e-15); // half a period
/// assert_eq!(zv.impulses()[0].amplitude, 0.5);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Shaper {
    kind: ShaperKind,
    design: Option<(f64, f64)>,
    impulses: Vec<Impulse>,
}

/// The design mode's derived quantities: the damped period and `K`.
struct Mode {
    damped_period: f64,
    k: f64,
}

fn check_damping(name: &str, zeta: f64) -> Result<(), Error> {
    if (0.0..1.0).contains(&zeta) {
        Ok(())
    } else {
        Err(Error::invalid_parameter(
            name,
            zeta,
            "a damping ratio ζ with 0 ≤ ζ < 1 (an underdamped mode)",
        ))
    }
}

fn check_frequency(name: &str, omega: f64) -> Result<(), Error> {
    crate::error::require_positive(name, omega, "rad/s")?;
    Ok(())
}

fn check_tolerance(name: &str, v: f64) -> Result<(), Error> {
    if v > 0.0 && v < 1.0 {
        Ok(())
    } else {
        Err(Error::invalid_parameter(
            name,
            v,
            "a vibration tolerance V with 0 < V < 1 (a fraction of the unshaped vibration, \
             e.g. 0.05 for 5 %)",
        ))
    }
}

impl Mode {
    fn new(natural_frequency: f64, damping_ratio: f64) -> Result<Self, Error> {
        check_frequency("natural_frequency", natural_frequency)?;
        check_damping("damping_ratio", damping_ratio)?;
        let root = (1.0 - damping_ratio * damping_ratio).sqrt();
        let damped_period = 2.0 * PI / (natural_frequency * root);
        if !damped_period.is_finite() {
            return Err(Error::invalid_parameter(
                "natural_frequency",
                natural_frequency,
                format!(
                    "a natural frequency in rad/s whose damped period 2π/(ω·sqrt(1 − ζ²)) is \
                     finite (ζ = {})",
                    Short(damping_ratio)
                ),
            ));
        }
        Ok(Self {
            damped_period,
            k: (-damping_ratio * PI / root).exp(),
        })
    }
}

impl Shaper {
    /// The identity: one unit impulse at `t = 0`, which leaves a command unchanged
    /// (`V(ω, ζ) = 1` at every frequency). The baseline against which shapers are compared.
    pub fn identity() -> Self {
        Self {
            kind: ShaperKind::Identity,
            design: None,
            impulses: vec![Impulse {
                time: 0.0,
                amplitude: 1.0,
            }],
        }
    }

    /// The zero-vibration shaper (Singer & Seering 1990) for a mode of natural frequency
    /// `natural_frequency` \[rad/s\] and damping ratio `damping_ratio`:
    /// `A = [1, K]/(1 + K)` at `t = [0, T_d/2]`, with `K = exp(−ζπ/sqrt(1 − ζ²))` and the damped
    /// period `T_d = 2π/(ω sqrt(1 − ζ²))`. It leaves `V = 0` at the design mode.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `natural_frequency` unless it is finite and > 0 (with
    /// a finite damped period), or `damping_ratio` unless `0 ≤ ζ < 1`.
    pub fn zv(natural_frequency: f64, damping_ratio: f64) -> Result<Self, Error> {
        let m = Mode::new(natural_frequency, damping_ratio)?;
        let d = 1.0 + m.k;
        Ok(Self::designed(
            ShaperKind::Zv,
            (natural_frequency, damping_ratio),
            &[(0.0, 1.0 / d), (0.5 * m.damped_period, m.k / d)],
        ))
    }

    /// The zero-vibration-and-derivative shaper (Singer & Seering 1990):
    /// `A = [1, 2K, K²]/(1 + K)²` at `t = [0, T_d/2, T_d]` (notation of [`zv`](Self::zv)). It
    /// leaves `V = 0` and `∂V/∂ω = 0` at the design mode.
    ///
    /// # Errors
    /// As [`zv`](Self::zv).
    pub fn zvd(natural_frequency: f64, damping_ratio: f64) -> Result<Self, Error> {
        let m = Mode::new(natural_frequency, damping_ratio)?;
        let d = (1.0 + m.k) * (1.0 + m.k);
        let t = m.damped_period;
        Ok(Self::designed(
            ShaperKind::Zvd,
            (natural_frequency, damping_ratio),
            &[(0.0, 1.0 / d), (0.5 * t, 2.0 * m.k / d), (t, m.k * m.k / d)],
        ))
    }

    /// The extra-insensitive shaper (Singhose, Seering & Singer 1994; Singhose, Derezinski &
    /// Singer 1996) for vibration tolerance `vibration_tolerance` (`V_tol`; the literature's
    /// default is [`DEFAULT_VIBRATION_TOLERANCE`], 5 %).
    ///
    /// Three positive impulses `A₁, A₂, A₃` at `0 < t₂ < t₃` satisfying, with `ω_m` the design
    /// frequency and `ζ` held at the design damping ratio:
    ///
    /// 1. `Σ Aᵢ = 1`;
    /// 2. `V(ω_m) = V_tol`;
    /// 3. `∂V/∂ω (ω_m) = 0` (the hump of the sensitivity curve is centred on `ω_m`);
    /// 4. `V(ω_lo) = 0` and `V(ω_hi) = 0` at two frequencies `ω_lo < ω_m < ω_hi` (both the
    ///    cosine and the sine sum vanish there: four equations, two more unknowns).
    ///
    /// For `ζ = 0` the solution is the closed form `A = [(1 + V)/4, (1 − V)/2, (1 + V)/4]`,
    /// `t = [0, T/2, T]`. For `ζ > 0` the six equations in `A₁, A₃, t₂, t₃, ω_lo, ω_hi` are
    /// solved by Newton's method with their exact Jacobian (forward-mode dual numbers),
    /// continued from the undamped solution in steps of at most 0.02 in `ζ` (halved where
    /// Newton's method fails). Singhose's published surface fit of damped EI shapers fixes
    /// `t₃ = T_d` instead of centring the hump on `ω_m`; ours has `t₃` slightly shorter (0.996
    /// `T_d` at `ζ = 0.1`, 5 %) and otherwise agrees with the fit — amplitudes and `t₂/t₃` — to
    /// the fit's accuracy (`tests/shaping.rs`; figures in [docs/shaping.md](https://github.com/lagrangian-rs/lagrangian/blob/main/docs/shaping.md)).
    ///
    /// ```
    /// use lagrangian::shaping::{Shaper, DEFAULT_VIBRATION_TOLERANCE};
    /// let ei = Shaper::ei(1.0, 0.0, DEFAULT_VIBRATION_TOLERANCE)?;
    /// let a: Vec<f64> = ei.impulses().iter().map(|i| i.amplitude).collect();
    /// assert!((a[0] - 0.2625).abs() < 1e-15 && (a[1] - 0.475).abs() < 1e-15);
    /// assert!((ei.residual_vibration(1.0, 0.0)? - 0.05).abs() < 1e-15);
    /// // With damping the same conditions hold.
    /// let ei = Shaper::ei(1.0, 0.1, 0.05)?;
    /// assert!((ei.residual_vibration(1.0, 0.1)? - 0.05).abs() < 1e-12);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// As [`zv`](Self::zv), and [`Error::InvalidParameter`] naming `vibration_tolerance` unless
    /// `0 < V_tol < 1`; [`Error::NotConverged`] where the continuation from `ζ = 0` cannot
    /// reach `ζ` within the family (positive amplitudes, increasing times, a zero either side):
    /// it reaches `ζ = 0.4` for every `0.01 ≤ V_tol ≤ 0.2` (tested); the family ends near
    /// `ζ = 0.69` at `V_tol = 5 %`, `0.46` at 20 %, `0.14` at 50 %.
    pub fn ei(
        natural_frequency: f64,
        damping_ratio: f64,
        vibration_tolerance: f64,
    ) -> Result<Self, Error> {
        let m = Mode::new(natural_frequency, damping_ratio)?;
        check_tolerance("vibration_tolerance", vibration_tolerance)?;
        let v = vibration_tolerance;
        let impulses = if damping_ratio == 0.0 {
            let (outer, t) = (0.25 * (1.0 + v), m.damped_period);
            [(0.0, outer), (0.5 * t, 0.5 * (1.0 - v)), (t, outer)]
        } else {
            // x holds A₁, A₃ and the times in units of 1/ω.
            let x = ei_solve(damping_ratio, v)?;
            [
                (0.0, x[0]),
                (x[2] / natural_frequency, 1.0 - x[0] - x[1]),
                (x[3] / natural_frequency, x[1]),
            ]
        };
        Ok(Self::designed(
            ShaperKind::Ei {
                vibration_tolerance,
            },
            (natural_frequency, damping_ratio),
            &impulses,
        ))
    }

    /// The shaper of family `kind` for a mode of natural frequency `natural_frequency`
    /// \[rad/s\] and damping ratio `damping_ratio`: [`identity`](Self::identity) (whatever the
    /// mode), [`zv`](Self::zv), [`zvd`](Self::zvd) or [`ei`](Self::ei) with the kind's
    /// tolerance.
    ///
    /// ```
    /// use lagrangian::shaping::{Shaper, ShaperKind};
    /// assert_eq!(Shaper::of_kind(ShaperKind::Zvd, 2.0, 0.1)?, Shaper::zvd(2.0, 0.1)?);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// Those of the family's constructor.
    pub fn of_kind(
        kind: ShaperKind,
        natural_frequency: f64,
        damping_ratio: f64,
    ) -> Result<Self, Error> {
        match kind {
            ShaperKind::Identity => Ok(Self::identity()),
            ShaperKind::Zv => Self::zv(natural_frequency, damping_ratio),
            ShaperKind::Zvd => Self::zvd(natural_frequency, damping_ratio),
            ShaperKind::Ei {
                vibration_tolerance,
            } => Self::ei(natural_frequency, damping_ratio, vibration_tolerance),
        }
    }

    /// A shaper of `kind` for the mode `design` from `(time, amplitude)` pairs.
    fn designed(kind: ShaperKind, design: (f64, f64), impulses: &[(f64, f64)]) -> Self {
        Self {
            kind,
            design: Some(design),
            impulses: impulses
                .iter()
                .map(|&(time, amplitude)| Impulse { time, amplitude })
                .collect(),
        }
    }

    /// The convolution of two shapers: impulses `Aᵢ Bⱼ` at `tᵢ + sⱼ` (equal times merged), whose
    /// residual vibration is the product of the two at every mode,
    /// `V_{a∗b}(ω, ζ) = V_a(ω, ζ) · V_b(ω, ζ)` (the sums of the residual factorise, and the
    /// last impulse is at `t_a + t_b`), and whose duration is the sum of theirs. It cancels the
    /// modes of both (e.g. two modes of a machine) or, with itself, deepens one notch.
    ///
    /// ```
    /// use lagrangian::shaping::Shaper;
    /// let (a, b) = (Shaper::zv(1.0, 0.0)?, Shaper::zvd(3.0, 0.05)?);
    /// let ab = a.convolve(&b);
    /// assert_eq!(ab.impulses().len(), 6);
    /// assert!((ab.duration() - (a.duration() + b.duration())).abs() < 1e-15);
    /// let v = |s: &Shaper| s.residual_vibration(2.0, 0.02).unwrap();
    /// assert!((v(&ab) - v(&a) * v(&b)).abs() < 1e-15);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// Its [`kind`](Self::kind) is that of `self` and its [`design`](Self::design) that of
    /// `self` (or of `other` if `self` is the identity).
    pub fn convolve(&self, other: &Shaper) -> Shaper {
        let mut impulses: Vec<Impulse> = self
            .impulses
            .iter()
            .flat_map(|a| {
                other.impulses.iter().map(move |b| Impulse {
                    time: a.time + b.time,
                    amplitude: a.amplitude * b.amplitude,
                })
            })
            .collect();
        impulses.sort_by(|x, y| x.time.total_cmp(&y.time));
        let scale = self.duration() + other.duration();
        let merge = 8.0 * f64::EPSILON * scale;
        impulses.dedup_by(|later, kept| {
            let same = later.time - kept.time <= merge;
            if same {
                kept.amplitude += later.amplitude;
            }
            same
        });
        let (kind, design) = match self.kind {
            ShaperKind::Identity => (other.kind, other.design),
            kind => (kind, self.design),
        };
        Shaper {
            kind,
            design,
            impulses,
        }
    }

    /// Which family the shaper belongs to.
    pub fn kind(&self) -> ShaperKind {
        self.kind
    }

    /// The mode it was designed for, `(natural frequency [rad/s], damping ratio)`; `None` for
    /// the [`identity`](Self::identity).
    pub fn design(&self) -> Option<(f64, f64)> {
        self.design
    }

    /// The impulses, in increasing time, the first at `t = 0`.
    pub fn impulses(&self) -> &[Impulse] {
        &self.impulses
    }

    /// The time of the last impulse \[s\]: how much later a shaped command ends than the
    /// command itself (ZV: half a damped period; ZVD and EI: about one).
    pub fn duration(&self) -> f64 {
        self.impulses[self.impulses.len() - 1].time
    }

    /// The residual vibration `V(ω, ζ)` that the shaper leaves in a mode of natural frequency
    /// `omega` \[rad/s\] and damping ratio `zeta`, as a fraction of what one unit impulse at the
    /// last impulse time leaves (Singer & Seering 1990; formula in the
    /// [module documentation](self)). 1 for the identity; 0 for ZV and ZVD at their design
    /// mode, `V_tol` for EI.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `omega` unless it is finite and ≥ 0, or `zeta` unless
    /// `0 ≤ ζ < 1`.
    pub fn residual_vibration(&self, omega: f64, zeta: f64) -> Result<f64, Error> {
        crate::error::require_non_negative("omega", omega, "rad/s")?;
        check_damping("zeta", zeta)?;
        Ok(self.residual_unchecked(omega, zeta))
    }

    /// `V(ω, ζ)` for checked arguments. The decay factor is folded into each term,
    /// `e^{ζω(tᵢ − tₙ)} ≤ 1`, so that nothing overflows at high frequencies.
    fn residual_unchecked(&self, omega: f64, zeta: f64) -> f64 {
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let tn = self.duration();
        let (mut c, mut s) = (0.0, 0.0);
        for i in &self.impulses {
            let w = i.amplitude * (zeta * omega * (i.time - tn)).exp();
            let (sin, cos) = (wd * i.time).sin_cos();
            c += w * cos;
            s += w * sin;
        }
        c.hypot(s)
    }

    /// The sensitivity curve as the literature plots it: `(r, V(r·ω_design, ζ))` for each
    /// frequency ratio `r = ω/ω_design` in `ratios`, at the damping ratio `zeta`.
    ///
    /// ```
    /// use lagrangian::shaping::Shaper;
    /// let zv = Shaper::zv(3.0, 0.0)?;
    /// let curve = zv.sensitivity_curve(3.0, 0.0, &[0.0, 0.5, 1.0])?;
    /// // Undamped ZV: V = |cos(πr/2)|.
    /// for (r, v) in curve {
    ///     assert!((v - (std::f64::consts::FRAC_PI_2 * r).cos().abs()).abs() < 1e-15);
    /// }
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `design_frequency` unless it is finite and > 0, `zeta`
    /// unless `0 ≤ ζ < 1`, or the first ratio that is not finite and ≥ 0 (or whose frequency
    /// overflows).
    pub fn sensitivity_curve(
        &self,
        design_frequency: f64,
        zeta: f64,
        ratios: &[f64],
    ) -> Result<Vec<(f64, f64)>, Error> {
        check_frequency("design_frequency", design_frequency)?;
        check_damping("zeta", zeta)?;
        ratios
            .iter()
            .enumerate()
            .map(|(i, &r)| {
                let omega = r * design_frequency;
                if r >= 0.0 && omega.is_finite() {
                    Ok((r, self.residual_unchecked(omega, zeta)))
                } else {
                    Err(Error::invalid_parameter(
                        format!("ratios[{i}]"),
                        r,
                        format!(
                            "a finite frequency ratio ≥ 0 (times the design frequency {} rad/s)",
                            Short(design_frequency)
                        ),
                    ))
                }
            })
            .collect()
    }

    /// The band of frequency ratios `(r_lo, r_hi)` around the design frequency
    /// (`r_lo ≤ 1 ≤ r_hi`) in which the residual vibration stays at or below `v_tol`, at the
    /// damping ratio `zeta`: the connected part of `{r : V(r·ω_design, ζ) ≤ v_tol}` that holds
    /// `r = 1`. Its width `r_hi − r_lo` is the shaper's *insensitivity* (undamped, at 5 %:
    /// ZV 0.064, ZVD 0.29, EI 0.40).
    ///
    /// The edges are found by stepping outward from `r = 1` in steps of 0.001 to the first
    /// ratio where `V > v_tol`, then bisecting to rounding.
    ///
    /// ```
    /// use lagrangian::shaping::Shaper;
    /// let (lo, hi) = Shaper::zvd(1.0, 0.0)?.insensitivity(1.0, 0.0, 0.05)?;
    /// // Undamped ZVD: V = cos²(πr/2), so the edges are 1 ± (2/π)·asin(sqrt(0.05)).
    /// let half = 2.0 / std::f64::consts::PI * 0.05_f64.sqrt().asin();
    /// assert!((lo - (1.0 - half)).abs() < 1e-12 && (hi - (1.0 + half)).abs() < 1e-12);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `design_frequency`, `zeta` or `v_tol` if out of range
    /// (`v_tol` must satisfy `0 < v_tol < 1`), or naming `v_tol` if the shaper leaves more than
    /// `v_tol` at the design frequency itself (no band), or if the residual stays below
    /// `v_tol` up to 10 times the design frequency (the band is not bounded there).
    pub fn insensitivity(
        &self,
        design_frequency: f64,
        zeta: f64,
        v_tol: f64,
    ) -> Result<(f64, f64), Error> {
        check_frequency("design_frequency", design_frequency)?;
        check_damping("zeta", zeta)?;
        check_tolerance("v_tol", v_tol)?;
        let v = |r: f64| self.residual_unchecked(r * design_frequency, zeta);
        let at_design = v(1.0);
        // The EI shaper leaves exactly its tolerance at the design frequency: allow rounding.
        if at_design > v_tol * (1.0 + 1e-9) {
            return Err(Error::invalid_parameter(
                "v_tol",
                v_tol,
                format!(
                    "a tolerance ≥ the residual vibration {} that the shaper leaves at the \
                     design frequency",
                    Short(at_design)
                ),
            ));
        }
        const STEP: f64 = 1e-3;
        const R_MAX: f64 = 10.0;
        // The first step on either side where V exceeds v_tol, then bisection of V − v_tol.
        let edge = |direction: f64| -> Option<f64> {
            let mut inside = 1.0;
            for k in 1.. {
                let r = (1.0 + direction * k as f64 * STEP).max(0.0);
                if r > R_MAX {
                    return None;
                }
                if v(r) > v_tol {
                    let mut outside = r;
                    for _ in 0..200 {
                        let mid = 0.5 * (inside + outside);
                        if mid == inside || mid == outside {
                            break;
                        }
                        if v(mid) > v_tol {
                            outside = mid;
                        } else {
                            inside = mid;
                        }
                    }
                    return Some(0.5 * (inside + outside));
                }
                inside = r;
            }
            None
        };
        // Below: V(0) = Σ Aᵢ = 1 > v_tol, so an edge exists.
        let lo = edge(-1.0).unwrap_or(0.0);
        let hi = edge(1.0).ok_or_else(|| {
            Error::invalid_parameter(
                "v_tol",
                v_tol,
                format!(
                    "a tolerance that the residual vibration exceeds somewhere between the \
                     design frequency and {R_MAX} times it"
                ),
            )
        })?;
        Ok((lo, hi))
    }

    /// The shaped profile `Σ Aᵢ P(t − tᵢ)`, exactly: the convolution of a piecewise-linear
    /// profile with impulses is piecewise linear, with breakpoints at every `tₖ + tᵢ` (those
    /// within rounding of each other merged) and, since a [`Profile`] is constant before its
    /// first point and after its last, the same constant extensions (the shaped profile starts
    /// at the first point's time and ends [`duration`](Self::duration) after the last).
    ///
    /// ```
    /// use lagrangian::profile::Profile;
    /// use lagrangian::shaping::Shaper;
    /// let zv = Shaper::zv(std::f64::consts::PI, 0.0)?; // impulses ½ at 0 s and 1 s
    /// let step = Profile::new(&[(0.0, 0.0), (0.5, 2.0)])?;
    /// let shaped = zv.apply(&step)?;
    /// assert_eq!(shaped.breakpoints().collect::<Vec<_>>(), vec![0.0, 0.5, 1.0, 1.5]);
    /// assert_eq!(shaped.value(0.75), 1.0);  // half the command has arrived
    /// assert_eq!(shaped.value(1.25), 1.5);  // ½·2 + ½·1
    /// assert_eq!(shaped.value(9.0), 2.0);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the profile's last point if its time overflows when
    /// delayed by the shaper's duration (a profile ending within that of `f64::MAX`).
    pub fn apply(&self, profile: &Profile) -> Result<Profile, Error> {
        let points = profile.points();
        let last = points[points.len() - 1].0;
        if !(last + self.duration()).is_finite() {
            return Err(Error::invalid_parameter(
                format!("profile point {} time", points.len() - 1),
                last,
                format!(
                    "a time that stays finite when delayed by the shaper's duration {} s",
                    Short(self.duration())
                ),
            ));
        }
        // Every breakpoint tₖ + tᵢ with the (k, i) it comes from.
        let mut times: Vec<(f64, usize, usize)> = self
            .impulses
            .iter()
            .enumerate()
            .flat_map(|(i, imp)| {
                points
                    .iter()
                    .enumerate()
                    .map(move |(k, p)| (p.0 + imp.time, k, i))
            })
            .collect();
        times.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Sums that are equal in exact arithmetic can differ by an ulp: a cluster of
        // breakpoints within 8ε·scale of its first is one breakpoint, so that no segment of
        // rounding length carries a spurious slope. But a cluster can also be a steep step of
        // the profile (breakpoints 1e-15 apart): its first member gives the value coming in and
        // its last the value going out, and both are kept when they differ (the second an ulp
        // later if the times rounded equal), so that the shaped profile still reaches the
        // original's final value.
        let scale = times.iter().fold(self.duration(), |m, t| m.max(t.0.abs()));
        let merge = 8.0 * f64::EPSILON * scale;
        // At tₖ + tᵢ the term of impulse i is the profile's own point k, taken as it is rather
        // than through the rounded difference (tₖ + tᵢ) − tᵢ: the shaped profile then starts at
        // y₀ and ends at y_last to rounding of Σ Aᵢ, however steep the profile.
        let value_at = |t: f64, k: usize, i: usize| -> f64 {
            self.impulses
                .iter()
                .enumerate()
                .map(|(j, imp)| {
                    let y = if j == i {
                        points[k].1
                    } else {
                        profile.value(t - imp.time)
                    };
                    imp.amplitude * y
                })
                .sum()
        };
        let y_scale = points.iter().fold(0.0_f64, |m, p| m.max(p.1.abs()));
        let mut shaped: Vec<(f64, f64)> = Vec::with_capacity(times.len());
        let mut start = 0;
        while start < times.len() {
            let t_first = times[start].0;
            let end = start
                + times[start..]
                    .iter()
                    .take_while(|c| c.0 - t_first <= merge)
                    .count();
            let (_, k0, i0) = times[start];
            let (t_last, k1, i1) = times[end - 1];
            let y_in = value_at(t_first, k0, i0);
            shaped.push((t_first, y_in));
            if end - start > 1 {
                let y_out = value_at(t_last, k1, i1);
                if (y_out - y_in).abs() > 8.0 * f64::EPSILON * y_scale {
                    let t_out = if t_last > t_first {
                        t_last
                    } else {
                        t_first.next_up()
                    };
                    shaped.push((t_out, y_out));
                }
            }
            start = end;
        }
        Profile::new(&shaped)
    }

    /// A drive like `drive` whose command is the shaped one, [`apply`](Self::apply) of its
    /// [`command`](CommandedDrive::command): for the models' hydraulic motor
    /// ([`models::drives::HydraulicMotor`](crate::models::drives::HydraulicMotor)) the same droop
    /// and relief torque with the shaped no-load reference speed `ω_ref(t)`.
    ///
    /// ```
    /// use lagrangian::models::drives::HydraulicMotor;
    /// use lagrangian::profile::Profile;
    /// use lagrangian::shaping::{CommandedDrive, Shaper};
    /// let motor = HydraulicMotor::new(5.0, 200.0, Profile::new(&[(0.0, 0.0), (1.0, 50.0)])?)?;
    /// let zv = Shaper::zv(std::f64::consts::PI, 0.0)?; // impulses ½ at 0 s and 1 s
    /// let shaped = zv.apply_to_motor(&motor)?;
    /// assert_eq!(shaped.speed_ref().value(1.0), 25.0); // half the ramp has arrived
    /// assert_eq!(shaped.command(), &zv.apply(motor.command())?);
    /// assert_eq!((shaped.droop(), shaped.relief_torque()), (5.0, 200.0));
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// Those of [`apply`](Self::apply) and of the drive's
    /// [`with_command`](CommandedDrive::with_command).
    pub fn apply_to_motor<M: CommandedDrive>(&self, drive: &M) -> Result<M, Error> {
        drive.with_command(self.apply(drive.command())?)
    }

    /// Any command `u(t)` shaped: the function `t ↦ Σ Aᵢ u(t − tᵢ)`, which evaluates `u` once
    /// per impulse and allocates nothing.
    ///
    /// ```
    /// use lagrangian::shaping::Shaper;
    /// let zv = Shaper::zv(std::f64::consts::PI, 0.0)?; // impulses ½ at 0 s and 1 s
    /// let shaped = zv.shape_fn(|t: f64| t * t);
    /// assert_eq!(shaped(3.0), 0.5 * 9.0 + 0.5 * 4.0);
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    pub fn shape_fn<'a, F: Fn(f64) -> f64 + 'a>(&'a self, u: F) -> impl Fn(f64) -> f64 + 'a {
        move |t| self.value_of(&u, t)
    }

    fn value_of(&self, u: impl Fn(f64) -> f64, t: f64) -> f64 {
        self.impulses
            .iter()
            .map(|i| i.amplitude * u(t - i.time))
            .sum()
    }
}

/// The EI conditions 2–4 of [`Shaper::ei`] (condition 1 is built in: `A₂ = 1 − A₁ − A₃`) in the
/// unknowns `x = [A₁, A₃, ω_m t₂, ω_m t₃, ω_lo/ω_m, ω_hi/ω_m]`, for any scalar (dual numbers
/// give the exact Jacobian).
fn ei_conditions<D: DualScalar>(x: SVector<D, 6>, zeta: f64, v_tol: f64) -> SVector<D, 6> {
    let root = (1.0 - zeta * zeta).sqrt();
    let a = [x[0], -x[0] - x[1] + 1.0, x[1]];
    let tau = [D::zero(), x[2], x[3]];
    // The cosine and sine sums C(r), S(r) at the frequency ratio r, and their r-derivatives.
    let sums = |r: D| {
        let (mut c, mut s, mut dc, mut ds) = (D::zero(), D::zero(), D::zero(), D::zero());
        for (&ai, &ti) in a.iter().zip(&tau) {
            let e = (r * ti * zeta).exp() * ai;
            let (sin, cos) = (r * ti * root).sin_cos();
            c += e * cos;
            s += e * sin;
            dc += e * ti * (cos * zeta - sin * root);
            ds += e * ti * (sin * zeta + cos * root);
        }
        (c, s, dc, ds)
    };
    let (c1, s1, dc1, ds1) = sums(D::one());
    let (clo, slo, _, _) = sums(x[4]);
    let (chi, shi, _, _) = sums(x[5]);
    let sq = c1 * c1 + s1 * s1;
    SVector::from([
        // V(ω_m) = V_tol.
        (-x[3] * zeta).exp() * sq.sqrt() - v_tol,
        // ∂(V²)/∂ω = 0 at ω_m, divided by 2e^{−2ζω_m t₃}.
        -x[3] * zeta * sq + c1 * dc1 + s1 * ds1,
        clo,
        slo,
        chi,
        shi,
    ])
}

/// Newton's method on the EI conditions at damping `zeta` from `x`: the converged root, or
/// `None` (a singular Jacobian, a non-finite iterate, no convergence in 30 iterations), with the
/// iterations taken and the last largest residual.
fn ei_newton(
    mut x: SVector<f64, 6>,
    zeta: f64,
    v_tol: f64,
) -> (Option<SVector<f64, 6>>, usize, f64) {
    let mut residual = f64::NAN;
    for iteration in 1..=30 {
        let (f, jac) = jacobian(|y| ei_conditions(y, zeta, v_tol), &x);
        residual = f.amax();
        let Some(dx) = jac.lu().solve(&(-f)) else {
            return (None, iteration, residual);
        };
        x += dx;
        if !x.iter().all(|xi| xi.is_finite()) {
            return (None, iteration, residual);
        }
        if dx.amax() <= 1e-14 * x.amax() {
            return (Some(x), iteration, residual);
        }
    }
    (None, 30, residual)
}

/// Whether `x` is an EI shaper: positive amplitudes, increasing times, a zero either side of
/// the design frequency.
fn ei_valid(x: &SVector<f64, 6>) -> bool {
    x[0] > 0.0
        && 1.0 - x[0] - x[1] > 0.0
        && x[1] > 0.0
        && 0.0 < x[2]
        && x[2] < x[3]
        && 0.0 < x[4]
        && x[4] < 1.0
        && x[5] > 1.0
}

/// Solves the damped EI conditions by Newton's method, continued in ζ from the undamped closed
/// form in steps of at most 0.02, halved where Newton's method fails or leaves the family.
fn ei_solve(zeta: f64, v_tol: f64) -> Result<SVector<f64, 6>, Error> {
    let half_width = ((1.0 - v_tol) / (1.0 + v_tol)).acos() / PI;
    let mut x = SVector::from([
        0.25 * (1.0 + v_tol),
        0.25 * (1.0 + v_tol),
        PI,
        2.0 * PI,
        1.0 - half_width,
        1.0 + half_width,
    ]);
    const MAX_STEP: f64 = 0.02;
    const MIN_STEP: f64 = 1e-5;
    let (mut reached, mut step) = (0.0, MAX_STEP);
    let mut iterations = 0;
    while reached < zeta {
        let z = (reached + step).min(zeta);
        let (root, taken, residual) = ei_newton(x, z, v_tol);
        iterations += taken;
        match root.filter(ei_valid) {
            Some(root) => {
                x = root;
                reached = z;
                step = (2.0 * step).min(MAX_STEP);
            }
            None if step > MIN_STEP => step *= 0.5,
            None => {
                return Err(Error::NotConverged {
                    what: format!(
                        "EI shaper for ζ = {} and V_tol = {}",
                        Short(zeta),
                        Short(v_tol)
                    ),
                    iterations,
                    residual,
                    last: x.iter().copied().collect(),
                    reason: format!(
                        "continued from ζ = 0, the family of EI shapers (positive amplitudes, \
                         increasing times, a zero either side of the design frequency) ends \
                         near ζ = {}: use ZVD, or a smaller V_tol",
                        Short(reached)
                    ),
                });
            }
        }
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The EI solution for small ζ tends to the undamped closed form (a check of the
    /// continuation's start and of the conditions' consistency at ζ → 0).
    #[test]
    fn shaping_ei_tends_to_the_undamped_closed_form() -> Result<(), Error> {
        let x = ei_solve(1e-6, 0.05)?;
        let half = ((0.95_f64 / 1.05).acos()) / PI;
        let expected = [0.2625, 0.2625, PI, 2.0 * PI, 1.0 - half, 1.0 + half];
        for (xi, ei) in x.iter().zip(expected) {
            assert!((xi - ei).abs() < 1e-5, "{x:?}");
        }
        Ok(())
    }
}
