//! The scenario with an input-shaped flow command (issue 17, item 3).

use super::{BoomLift, BoomLiftParams, BoomLiftSample};
use crate::error::Short;
use crate::linear::DampedModeKind;
use crate::models::drives::Profile;
use crate::shaping::Shaper;
use crate::shaping::ShaperKind;
use crate::Error;

/// Width of the ramp that stands for each step of a shaped step \[s\]: centred on the impulse's
/// time, it keeps the commanded volume (the stroke) exact, and it changes the residual of a mode
/// at ω by the factor `sinc(ω·δ/2)`, 1 − 3·10⁻⁵ at 6 Hz.
pub const STEP_RAMP: f64 = 1e-3;

impl BoomLiftParams {
    /// The flow points with the start and the stop shaped: the paper's flow opens as a step at
    /// the first point `(t₀, q₀)` (the valve is closed in the static state the run starts
    /// from) and is piecewise linear after it. The step is convolved with `start` — a staircase
    /// `Σ Aᵢ q₀ H(t − t₀ − tᵢ)`, each riser after the first a ramp of [`STEP_RAMP`] centred on
    /// its time (narrower for an impulse closer than half of it to the first; overlapping where
    /// impulses are closer than it) — and the rest of the profile, `P(t) − q₀`, with `stop` ([`Shaper::apply`]).
    /// The total volume, hence the cylinder's stroke, is that of the unshaped flow.
    ///
    /// ```
    /// use lagrangian::models::boom_lift::BoomLiftParams;
    /// use lagrangian::shaping::Shaper;
    /// let p = BoomLiftParams::jlg_660sj(); // 0.9 l/s from 0 s, ramped to 0 over 12–14 s
    /// let zv = Shaper::zv(std::f64::consts::PI, 0.0)?; // impulses ½ at 0 s and 1 s
    /// let flow = p.shaped_flow(&zv, &zv)?;
    /// assert_eq!(flow[0], [0.0, 4.5e-4]);             // half the flow at once
    /// let last = flow[flow.len() - 1];
    /// assert_eq!(last, [15.0, 0.0]);                   // the stop ends a second later
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// Those of [`Profile::new`] (the flow points, the staircase) and [`Shaper::apply`].
    pub fn shaped_flow(&self, start: &Shaper, stop: &Shaper) -> Result<Vec<[f64; 2]>, Error> {
        let flow = Profile::new(&self.flow_points())?;
        let (t0, q0) = flow.points()[0];
        let imp = start.impulses();
        // The staircase: the first impulse a step at t₀, each later one a ramp centred on its
        // time, of width δ = STEP_RAMP or less where the impulse lies closer than δ/2 to the
        // first one (so that no ramp starts before t₀); centred ramps keep each impulse's
        // volume, hence the stroke, exact. Ramps may overlap: the shapers of modes a few per
        // cent apart (the boom lift's 5.55 and 6.07 Hz), convolved, put impulses a fraction of
        // δ apart, and the sum of the ramps is still piecewise linear, with a breakpoint at
        // each ramp's ends.
        let ramps: Vec<(f64, f64, f64)> = imp[1..]
            .iter()
            .map(|i| {
                let width = STEP_RAMP.min(2.0 * (i.time - imp[0].time));
                let centre = t0 + i.time;
                (centre - 0.5 * width, centre + 0.5 * width, i.amplitude * q0)
            })
            .collect();
        let level = |t: f64| {
            ramps
                .iter()
                .fold(imp[0].amplitude * q0, |sum, &(a, b, dq)| {
                    sum + dq * ((t - a) / (b - a)).clamp(0.0, 1.0)
                })
        };
        let mut knots: Vec<f64> = std::iter::once(t0)
            .chain(ramps.iter().flat_map(|&(a, b, _)| [a, b]))
            .collect();
        knots.sort_by(f64::total_cmp);
        knots.dedup();
        let stairs: Vec<(f64, f64)> = knots.iter().map(|&t| (t, level(t))).collect();
        let stairs = Profile::new(&stairs)?;
        let rest: Vec<(f64, f64)> = flow.points().iter().map(|&(t, y)| (t, y - q0)).collect();
        let rest = stop.apply(&Profile::new(&rest)?)?;
        let mut times: Vec<f64> = stairs.breakpoints().chain(rest.breakpoints()).collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        Ok(times
            .iter()
            .map(|&t| [t, stairs.value(t) + rest.value(t)])
            .collect())
    }
}

impl BoomLift {
    /// The same machine with its flow command shaped ([`BoomLiftParams::shaped_flow`]) and the
    /// run extended to `t_end` \[s\] (a shaped stop ends the stop shaper's duration later).
    ///
    /// # Errors
    /// As [`BoomLiftParams::shaped_flow`] and [`BoomLift::new`].
    pub fn with_shaped_flow(
        &self,
        start: &Shaper,
        stop: &Shaper,
        t_end: f64,
    ) -> Result<Self, Error> {
        let mut p = self.params().clone();
        p.scenario.flow = p.shaped_flow(start, stop)?;
        p.scenario.t_end = t_end;
        Self::new(p)
    }
}

impl BoomLift {
    /// The shaper of family `kind` for every underdamped mode about the static state
    /// ([`static_linearization`](Self::static_linearization), damped modes), convolved
    /// ([`Shaper::convolve`]): the basket's vertical acceleration and the wheel forces carry
    /// all three modes (the telescope on SD1 near 0.9 Hz, the luffing near 3–4 Hz and the
    /// platform tilt near 6 Hz), and shaping the lowest alone leaves about half of the
    /// oscillation (measured in `docs/shaping.md`).
    ///
    /// # Errors
    /// As [`static_linearization`](Self::static_linearization) and the shapers' constructors.
    pub fn mode_shapers(&self, kind: ShaperKind) -> Result<Shaper, Error> {
        let modes = self.static_linearization()?.damped_modes()?;
        modes
            .modes
            .iter()
            .filter(|m| m.kind == DampedModeKind::Underdamped)
            .try_fold(Shaper::identity(), |s, m| {
                Ok(s.convolve(&Shaper::of_kind(
                    kind,
                    m.natural_frequency,
                    m.damping_ratio,
                )?))
            })
    }
}

/// The residual oscillation of an output over the samples in `[from, to]`: the largest
/// deviation of `output` from its least-squares straight line over the window (the slow drift of
/// a wheel force as the boom rises is not oscillation).
///
/// # Errors
/// [`Error::InvalidOption`] naming `to` if the window holds fewer than three samples.
pub fn residual_oscillation(
    samples: &[BoomLiftSample],
    from: f64,
    to: f64,
    output: impl Fn(&BoomLiftSample) -> f64,
) -> Result<f64, Error> {
    let w: Vec<(f64, f64)> = samples
        .iter()
        .filter(|s| s.t >= from && s.t <= to)
        .map(|s| (s.t, output(s)))
        .collect();
    if w.len() < 3 {
        return Err(Error::invalid_option(
            "to",
            to,
            format!("a window [{}, to] s that holds three samples", Short(from)),
        ));
    }
    let n = w.len() as f64;
    let (mt, my) = (
        w.iter().map(|p| p.0).sum::<f64>() / n,
        w.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = w.iter().map(|p| (p.0 - mt) * (p.0 - mt)).sum();
    let slope = w.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum::<f64>() / sxx;
    Ok(w.iter()
        .map(|p| (p.1 - my - slope * (p.0 - mt)).abs())
        .fold(0.0, f64::max))
}
