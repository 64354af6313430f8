//! Drives, set-point profiles, brakes and friction shared by the machine models.
//!
//! Everything here enters the equations of motion through
//! [`Lagrangian::generalized_forces`](crate::Lagrangian::generalized_forces) (or, for prescribed
//! strokes, through a rheonomic potential), is evaluated in `f64`, and is continuous in time
//! between the breakpoints that a scenario declares as stop times of the integrator.

use crate::error::Short;
use crate::functions;
use crate::{DualScalar, Error};

/// A piecewise-linear set-point profile `y(t)`: linear between breakpoints `(tᵢ, yᵢ)`, constant
/// before the first and after the last. Operator commands (a motor speed ramped up, a flow ramped
/// down) are such profiles; their breakpoints are where the right-hand side has a kink, so they
/// are the natural stop times of the integrator.
///
/// ```
/// use lagrangian::models::drives::Profile;
/// // 0.0009 m³/s until 12 s, ramped to zero at 14 s (the boom-lift scenario).
/// let flow = Profile::new(&[(0.0, 9e-4), (12.0, 9e-4), (14.0, 0.0)])?;
/// assert_eq!(flow.value(5.0), 9e-4);
/// assert!((flow.value(13.0) - 4.5e-4).abs() < 1e-18);
/// assert_eq!(flow.value(20.0), 0.0);
/// assert_eq!(flow.breakpoints().collect::<Vec<_>>(), vec![0.0, 12.0, 14.0]);
/// assert!((flow.slope(12.0) + 4.5e-4).abs() < 1e-18); // the right derivative at a kink
/// assert!(flow.slope(f64::NAN).is_nan());
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    points: Vec<(f64, f64)>,
    /// `∫ y dt` from the first breakpoint to each breakpoint.
    cumulative: Vec<f64>,
}

impl Profile {
    /// A profile through `points`, which must be non-empty, finite, with strictly increasing
    /// times, and finite slopes and integral between them (so that [`slope`](Self::slope) is
    /// finite at every time but NaN, and [`integral`](Self::integral) over the points' span).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad point.
    pub fn new(points: &[(f64, f64)]) -> Result<Self, Error> {
        if points.is_empty() {
            return Err(Error::invalid_parameter(
                "profile",
                f64::NAN,
                "at least one (time, value) point",
            ));
        }
        for (i, &(t, y)) in points.iter().enumerate() {
            if !t.is_finite() {
                return Err(Error::invalid_parameter(
                    format!("profile point {i} time"),
                    t,
                    "a finite time in s",
                ));
            }
            if !y.is_finite() {
                return Err(Error::invalid_parameter(
                    format!("profile point {i} value"),
                    y,
                    "a finite value",
                ));
            }
            if i > 0 && t <= points[i - 1].0 {
                return Err(Error::invalid_parameter(
                    format!("profile point {i} time"),
                    t,
                    format!("a time > {} s (times must increase)", points[i - 1].0),
                ));
            }
        }
        let mut cumulative = Vec::with_capacity(points.len());
        let mut area = 0.0;
        cumulative.push(area);
        for (i, w) in points.windows(2).enumerate() {
            // Finite points can still give an infinite slope (a jump over a tiny interval) or
            // area: refused here, so that `slope` and `integral` are finite everywhere.
            let slope = (w[1].1 - w[0].1) / (w[1].0 - w[0].0);
            area += (0.5 * w[0].1 + 0.5 * w[1].1) * (w[1].0 - w[0].0);
            if !(slope.is_finite() && area.is_finite()) {
                return Err(Error::invalid_parameter(
                    format!("profile point {} value", i + 1),
                    w[1].1,
                    format!(
                        "a value for which the slope from point {i} ({}, {}) and the integral \
                         ∫y dt up to here are finite",
                        Short(w[0].0),
                        Short(w[0].1)
                    ),
                ));
            }
            cumulative.push(area);
        }
        Ok(Self {
            points: points.to_vec(),
            cumulative,
        })
    }

    /// A constant profile.
    pub fn constant(value: f64) -> Result<Self, Error> {
        Self::new(&[(0.0, value)])
    }

    /// The value at `t` (no allocation; binary search over the breakpoints). A NaN time gives
    /// NaN.
    pub fn value(&self, t: f64) -> f64 {
        self.value_dual(t)
    }

    /// [`value`](Self::value) for any scalar: with a dual `t` the derivative part carries the
    /// slope, so a rheonomic model commanded by a profile stays exact.
    #[inline]
    pub fn value_dual<D: DualScalar>(&self, t: D) -> D {
        match self.segment(t.re()) {
            Segment::Nan => t,
            Segment::Before => D::from(self.points[0].1),
            Segment::After => D::from(self.points[self.points.len() - 1].1),
            Segment::Inside(k) => {
                // y0·(1 − s) + y1·s stays between y0 and y1 even when they differ by many orders
                // of magnitude, where y0 + slope·(t − t0) would not.
                let ((t0, y0), (t1, y1)) = (self.points[k], self.points[k + 1]);
                let s = (t - t0) / (t1 - t0);
                s * y1 - (s - 1.0) * y0
            }
        }
    }

    /// `∫ y dt` from the first breakpoint to `t` (negative before it), in closed form — the
    /// integral of a piecewise-linear profile is piecewise quadratic — for any scalar, so that
    /// a stroke commanded by a flow profile has an exact time derivative.
    ///
    /// ```
    /// use lagrangian::models::drives::Profile;
    /// let flow = Profile::new(&[(0.0, 2.0), (1.0, 2.0), (3.0, 0.0)])?;
    /// assert_eq!(flow.integral(1.0), 2.0);
    /// assert_eq!(flow.integral(3.0), 4.0);   // 2 + ½·2·2
    /// assert_eq!(flow.integral(5.0), 4.0);   // zero after the last point
    /// assert_eq!(flow.integral(-1.0), -2.0); // the first value extends backwards
    /// // With a dual time the derivative of the integral is the profile itself.
    /// use lagrangian::num_dual::Dual64;
    /// let d = flow.integral_dual(Dual64::new(2.0, 1.0));
    /// assert_eq!(d.eps, flow.value(2.0));
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    pub fn integral(&self, t: f64) -> f64 {
        self.integral_dual(t)
    }

    /// [`integral`](Self::integral) for any scalar (f64 or a dual number).
    pub fn integral_dual<D: DualScalar>(&self, t: D) -> D {
        let p = &self.points;
        match self.segment(t.re()) {
            Segment::Nan => t,
            Segment::Before => (t - p[0].0) * p[0].1,
            Segment::After => {
                let last = p.len() - 1;
                (t - p[last].0) * p[last].1 + self.cumulative[last]
            }
            Segment::Inside(k) => {
                let ((tk, yk), slope) = self.piece(k);
                let tau = t - tk;
                tau * tau * (0.5 * slope) + tau * yk + self.cumulative[k]
            }
        }
    }

    #[inline]
    fn segment(&self, t: f64) -> Segment {
        let p = &self.points;
        if t.is_nan() {
            Segment::Nan
        } else if t <= p[0].0 {
            Segment::Before
        } else if t >= p[p.len() - 1].0 {
            Segment::After
        } else {
            Segment::Inside(p.partition_point(|&(ti, _)| ti <= t) - 1)
        }
    }

    /// Start point and slope of the linear piece `k` (between points `k` and `k + 1`).
    fn piece(&self, k: usize) -> ((f64, f64), f64) {
        let (t0, y0) = self.points[k];
        let (t1, y1) = self.points[k + 1];
        ((t0, y0), (y1 - y0) / (t1 - t0))
    }

    /// The slope `dy/dt` at `t` (the right derivative at a breakpoint; zero before the first and
    /// after the last point; NaN for a NaN time).
    pub fn slope(&self, t: f64) -> f64 {
        let p = &self.points;
        if t.is_nan() {
            t
        } else if t < p[0].0 || t >= p[p.len() - 1].0 {
            0.0
        } else {
            self.piece(p.partition_point(|&(ti, _)| ti <= t) - 1).1
        }
    }

    /// The breakpoint times, where the profile's slope jumps.
    pub fn breakpoints(&self) -> impl Iterator<Item = f64> + '_ {
        self.points.iter().map(|&(t, _)| t)
    }

    /// The `(time, value)` points.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }
}

/// Where a time falls relative to a profile's breakpoints.
enum Segment {
    Nan,
    Before,
    After,
    Inside(usize),
}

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
