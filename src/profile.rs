//! Piecewise-linear command profiles `y(t)`: the operator's set points (a motor speed ramped
//! up, a flow ramped down) that the machine models follow and that [`crate::shaping`] shapes.
//!
//! This is the profile's home, `lagrangian::profile::Profile`; `models::drives::Profile` is a
//! re-export of it, kept so that code written against that path compiles unchanged. It lives in
//! the core, below both the models and the shaping, so that no core module depends on
//! `models` (docs/design.md, "The import graph").

use crate::error::Short;
use crate::{DualScalar, Error};

/// A piecewise-linear set-point profile `y(t)`: linear between breakpoints `(tᵢ, yᵢ)`, constant
/// before the first and after the last. Operator commands (a motor speed ramped up, a flow ramped
/// down) are such profiles; their breakpoints are where the right-hand side has a kink, so they
/// are the natural stop times of the integrator.
///
/// ```
/// use lagrangian::profile::Profile;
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
    /// use lagrangian::profile::Profile;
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
