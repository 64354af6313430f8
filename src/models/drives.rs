//! Drives, brakes and friction shared by the machine models, and the set-point [`Profile`]
//! (re-exported: its home is [`crate::profile`]).
//!
//! Everything here enters the equations of motion through
//! [`Lagrangian::generalized_forces`](crate::Lagrangian::generalized_forces) (or, for prescribed
//! strokes, through a rheonomic potential), is evaluated in `f64`, and is continuous in time
//! between the breakpoints that a scenario declares as stop times of the integrator.

use crate::error::Short;
use crate::functions;
use crate::shaping::CommandedDrive;
use crate::{DualScalar, Error};

/// The piecewise-linear set-point profile, re-exported from its home [`crate::profile`] (the
/// path code written before it moved there uses).
#[doc(no_inline)]
pub use crate::profile::Profile;

/// A smooth, odd, bounded stand-in for `sign(x)`: `tanh(x / eps)`.
///
/// Coulomb friction and friction brakes switch sign with the sliding speed; integrated as a true
/// `sign` they make the right-hand side discontinuous, and an explicit integrator then chatters
/// around zero speed with ever smaller steps. `tanh(x/eps)` is smooth, equals `sign(x)` to within
/// 1 % for `|x| > 2.65·eps` and to within 0.1 % for `|x| > 3.8·eps`, and turns the
/// stick phase into a stiff viscous law of slope `1/eps` about zero. Pick `eps` well below the
/// speeds of interest but not so small that `torque/(eps·inertia)` makes the system stiff.
///
/// `eps ≤ 0` (or NaN) returns the exact `sign`, with `0` at `x = 0` (and derivative 0: the
/// jump contributes nothing to a Jacobian).
///
/// Generic over the scalar so that `Q` built from it can be differentiated; with `f64` it is
/// the plain function.
///
/// ```
/// use lagrangian::models::drives::regularized_sign;
/// assert!((regularized_sign(3.0, 1.0) - 3.0_f64.tanh()).abs() < 1e-15);
/// assert!((regularized_sign(-0.01_f64, 1e-5) + 1.0).abs() < 1e-12);
/// assert_eq!(regularized_sign(0.0, 1e-3), 0.0);
/// ```
#[inline]
pub fn regularized_sign<D: DualScalar>(x: D, eps: f64) -> D {
    if eps > 0.0 {
        functions::tanh(x / eps)
    } else if x.re() > 0.0 {
        D::one()
    } else if x.re() < 0.0 {
        -D::one()
    } else {
        D::zero()
    }
}

/// A C¹ switch from 0 (for `t ≤ t_on`) to 1 (for `t ≥ t_on + ramp`): the cubic smoothstep
/// `3s² − 2s³`, `s = (t − t_on)/ramp`. With `ramp ≤ 0` it is a step at `t_on`. Used to engage
/// brakes; `t_on` and `t_on + ramp` are the breakpoints to declare as stop times. Generic over
/// the scalar like [`regularized_sign`].
///
/// ```
/// use lagrangian::models::drives::smooth_switch;
/// assert_eq!(smooth_switch(0.9, 1.0, 0.5), 0.0);
/// assert_eq!(smooth_switch(1.25, 1.0, 0.5), 0.5);
/// assert_eq!(smooth_switch(2.0, 1.0, 0.5), 1.0);
/// ```
#[inline]
pub fn smooth_switch<D: DualScalar>(t: D, t_on: f64, ramp: f64) -> D {
    let tr = t.re();
    if tr <= t_on {
        return if ramp <= 0.0 && tr == t_on {
            D::one()
        } else {
            D::zero()
        };
    }
    if ramp <= 0.0 || tr >= t_on + ramp {
        return D::one();
    }
    let s = (t - t_on) / ramp;
    s * s * (-s * 2.0 + 3.0)
}

/// The steady torque–speed characteristic of a hydraulic motor fed by a pump through a
/// leaking circuit, with a relief valve:
///
/// ```text
/// M(t, ω) = M_r · tanh( c·(ω_ref(t) − ω) / M_r )
/// ```
///
/// - `c` \[N·m·s/rad\] is the *droop*: for a motor of displacement `D` \[m³/rad\] with a leakage
///   coefficient `C_l` \[m³/(s·Pa)\], the pressure settles at `p = (Q − D·ω)/C_l`, so
///   `M = D·p = (D²/C_l)·(Q/D − ω)`: `c = D²/C_l` and `ω_ref = Q/D` is the no-load speed the
///   operator sets with the pump flow `Q(t)`.
/// - `M_r` \[N·m\] is the relief-valve torque `D·p_relief`: the pressure and so the torque cannot
///   exceed it. `tanh` makes the limit smooth (no kink for the integrator); for
///   `|c·(ω_ref − ω)| ≪ M_r` the law is the linear droop.
/// - `ω_ref(t)` is a [`Profile`]: the operator's lever, whose breakpoints are stop times.
///
/// The compressibility of the oil (a pressure state) is neglected: the characteristic is the
/// quasi-static one, which is what a model with `Q = M(q̇)` (the pile-press paper's eq. (23))
/// assumes.
///
/// ```
/// use lagrangian::models::drives::{HydraulicMotor, Profile};
/// let m = HydraulicMotor::new(5.0, 200.0, Profile::constant(0.0)?)?;
/// // The no-load speed that makes the motor run at 52.6 rad/s against 82.9 N·m:
/// let w_ref = m.reference_speed(52.6, 82.9)?;
/// let m = HydraulicMotor::new(5.0, 200.0, Profile::constant(w_ref)?)?;
/// assert!((m.torque(1.0_f64, 52.6) - 82.9).abs() < 1e-10);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct HydraulicMotor {
    droop: f64,
    relief_torque: f64,
    speed_ref: Profile,
}

impl HydraulicMotor {
    /// A motor with droop `c > 0` \[N·m·s/rad\], relief torque `M_r > 0` \[N·m\] and no-load speed
    /// profile `ω_ref(t)` \[rad/s\].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `droop` or `relief_torque` if not finite and > 0.
    pub fn new(droop: f64, relief_torque: f64, speed_ref: Profile) -> Result<Self, Error> {
        crate::error::require_positive("droop", droop, "N·m·s/rad")?;
        crate::error::require_positive("relief_torque", relief_torque, "N·m")?;
        Ok(Self {
            droop,
            relief_torque,
            speed_ref,
        })
    }

    /// The torque `M(t, ω)` \[N·m\] on the motor shaft, for any scalar (its derivatives are
    /// `∂M/∂ω = −c·sech²(…)`, the droop that damps the drive, and `∂M/∂t` through `ω_ref`).
    #[inline]
    pub fn torque<D: DualScalar>(&self, t: D, omega: D) -> D {
        let m_r = self.relief_torque;
        functions::tanh((self.speed_ref.value_dual(t) - omega) * self.droop / m_r) * m_r
    }

    /// The no-load speed `ω_ref` at which the motor delivers `load_torque` at `speed`: the
    /// inverse of the characteristic, `ω_ref = ω + (M_r/c)·artanh(M/M_r)`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `load_torque` if `|load_torque| ≥ M_r` (the relief
    /// valve opens: no speed can be held) or it is not finite, `speed` if it is not finite, and
    /// the one that overflows if the result would not be finite.
    pub fn reference_speed(&self, speed: f64, load_torque: f64) -> Result<f64, Error> {
        let m_r = self.relief_torque;
        if !(load_torque.is_finite() && load_torque.abs() < m_r) {
            return Err(Error::invalid_parameter(
                "load_torque",
                load_torque,
                format!("|torque| < the relief torque {m_r} N·m"),
            ));
        }
        if !speed.is_finite() {
            return Err(Error::invalid_parameter(
                "speed",
                speed,
                "a finite speed in rad/s",
            ));
        }
        // Finite inputs can still overflow: M_r/c (a huge relief torque over a tiny droop), or
        // the sum with a huge speed.
        let slip = m_r / self.droop * (load_torque / m_r).atanh();
        let omega_ref = speed + slip;
        if !omega_ref.is_finite() {
            let (name, value) = if slip.is_finite() {
                ("speed", speed)
            } else {
                ("load_torque", load_torque)
            };
            return Err(Error::invalid_parameter(
                name,
                value,
                format!(
                    "a value for which ω_ref = ω + (M_r/c)·artanh(M/M_r) is finite (M_r = {} N·m, \
                     c = {} N·m·s/rad, ω = {} rad/s)",
                    Short(m_r),
                    Short(self.droop),
                    Short(speed)
                ),
            ));
        }
        Ok(omega_ref)
    }

    /// The droop `c` \[N·m·s/rad\].
    pub fn droop(&self) -> f64 {
        self.droop
    }

    /// The relief-valve torque `M_r` \[N·m\].
    pub fn relief_torque(&self) -> f64 {
        self.relief_torque
    }

    /// The no-load speed profile `ω_ref(t)`.
    pub fn speed_ref(&self) -> &Profile {
        &self.speed_ref
    }
}

/// The command that [`Shaper::apply_to_motor`](crate::shaping::Shaper::apply_to_motor) shapes
/// is the no-load reference speed `ω_ref(t)`; the droop and the relief torque stay.
impl CommandedDrive for HydraulicMotor {
    fn command(&self) -> &Profile {
        &self.speed_ref
    }

    fn with_command(&self, command: Profile) -> Result<Self, Error> {
        HydraulicMotor::new(self.droop, self.relief_torque, command)
    }
}

/// A friction brake applied smoothly: `M = −s(t)·M_b·tanh(ω/ω_s)`, with `s(t)` the
/// [`smooth_switch`] from 0 at `engage_time` to 1 after `engage_ramp`, `M_b` the brake's
/// sliding torque and `ω_s` the regularisation speed of [`regularized_sign`].
///
/// A velocity-regularised brake cannot hold a static load by itself: under a load torque
/// `M_L < M_b` it creeps at `ω = ω_s·artanh(M_L/M_b)`. Models therefore hold static loads with
/// the drive (e.g. a hydraulic motor set to its holding pressure) and use the brake to stop.
///
/// ```
/// use lagrangian::models::drives::Brake;
/// let b = Brake::new(300.0, 0.5, 20.0, 0.2)?;
/// assert_eq!(b.torque(19.0, 50.0), 0.0);              // not yet engaged
/// assert!((b.torque(25.0_f64, 50.0) + 300.0).abs() < 1e-9); // full sliding torque, opposing ω
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Brake {
    sliding_torque: f64,
    slip_speed: f64,
    engage_time: f64,
    engage_ramp: f64,
}

impl Brake {
    /// A brake of sliding torque `M_b ≥ 0` \[N·m\], regularisation speed `ω_s > 0` \[rad/s\],
    /// engaging from `engage_time` \[s\] over `engage_ramp ≥ 0` \[s\].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the bad argument.
    pub fn new(
        sliding_torque: f64,
        slip_speed: f64,
        engage_time: f64,
        engage_ramp: f64,
    ) -> Result<Self, Error> {
        crate::error::require_non_negative("sliding_torque", sliding_torque, "N·m")?;
        crate::error::require_positive("slip_speed", slip_speed, "rad/s")?;
        crate::error::require_finite("engage_time", engage_time, "s")?;
        crate::error::require_non_negative("engage_ramp", engage_ramp, "s")?;
        Ok(Self {
            sliding_torque,
            slip_speed,
            engage_time,
            engage_ramp,
        })
    }

    /// The brake torque \[N·m\] at time `t` and shaft speed `omega`, for any scalar.
    #[inline]
    pub fn torque<D: DualScalar>(&self, t: D, omega: D) -> D {
        // Before engagement the switch and its derivatives are zero: skip the sign's `tanh`.
        if t.re() < self.engage_time {
            return D::zero();
        }
        -smooth_switch(t, self.engage_time, self.engage_ramp)
            * self.sliding_torque
            * regularized_sign(omega, self.slip_speed)
    }

    /// The times where the torque's time dependence has a kink: engagement start and end.
    pub fn breakpoints(&self) -> [f64; 2] {
        [self.engage_time, self.engage_time + self.engage_ramp]
    }

    /// The sliding torque `M_b` \[N·m\].
    pub fn sliding_torque(&self) -> f64 {
        self.sliding_torque
    }

    /// The regularisation speed `ω_s` \[rad/s\].
    pub fn slip_speed(&self) -> f64 {
        self.slip_speed
    }

    /// The time the engagement starts \[s\].
    pub fn engage_time(&self) -> f64 {
        self.engage_time
    }

    /// The duration of the engagement ramp \[s\].
    pub fn engage_ramp(&self) -> f64 {
        self.engage_ramp
    }
}

/// Regularised Coulomb friction `M = −M_f·tanh(ω/ω_s)` (the pile-press paper's
/// `M_cq = −(G_d + G_o)·ϖ·sign(q̇₆)`, with `M_f = (G_d + G_o)·ϖ`).
///
/// ```
/// use lagrangian::models::drives::CoulombFriction;
/// let f = CoulombFriction::new(750.0, 1e-3)?;
/// assert!((f.torque(0.1_f64) + 750.0).abs() < 1e-9);
/// assert!((f.torque(-0.1_f64) - 750.0).abs() < 1e-9);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombFriction {
    sliding_torque: f64,
    slip_speed: f64,
}

impl CoulombFriction {
    /// Friction of sliding torque (or force) `M_f ≥ 0` and regularisation speed `ω_s > 0`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the bad argument.
    pub fn new(sliding_torque: f64, slip_speed: f64) -> Result<Self, Error> {
        crate::error::require_non_negative("sliding_torque", sliding_torque, "N·m")?;
        crate::error::require_positive("slip_speed", slip_speed, "rad/s")?;
        Ok(Self {
            sliding_torque,
            slip_speed,
        })
    }

    /// The friction torque (or force) at speed `omega`, for any scalar.
    pub fn torque<D: DualScalar>(&self, omega: D) -> D {
        -regularized_sign(omega, self.slip_speed) * self.sliding_torque
    }

    /// `M_f`.
    pub fn sliding_torque(&self) -> f64 {
        self.sliding_torque
    }

    /// The regularisation speed `ω_s` \[rad/s\].
    pub fn slip_speed(&self) -> f64 {
        self.slip_speed
    }
}
