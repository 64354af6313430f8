//! The pile press's drive and brake values as a parameter vector ([`Parametric`]): what
//! [`Parametric for PilePress`](super::PARAMETER_NAMES) holds, the values the paper does not
//! give and that were calibrated by hand (docs/models/pile-press.md, "Values the paper does not
//! give"): the hoist relief torque, the slewing motor's droop and relief torque, and the
//! slewing brake's torque and slip speed.
//!
//! Eq. (23)'s `Q₁` and `Q₅` with these values from `p`. A motor's no-load speed `ω_ref(t)`
//! *follows* a varied droop or relief torque as [`PilePress::new`] builds it: its levels are
//! `ω_ref = ω + (M_r/c)·artanh(M/M_r)` for the holding torque at rest and the commanded speed
//! (the hoist), or the bearing friction at the commanded speed (the slew), so the pile starts
//! in equilibrium and the commanded speeds are met at every `p`. Since the lever profile is
//! linear in its levels, `ω_ref(t; p) = Σ levelₖ(p)·uₖ(t)` with `uₖ` the profile with one level
//! 1 and the others 0.
//!
//! [`DriveParameters::with_drive_values`] is the model rebuilt by [`PilePress::new`] with the
//! values replaced: the independent route the central differences check against.

use super::PilePress;
use crate::functions;
use crate::models::drives::Profile;
use crate::sensitivity::Parametric;
use crate::{DualScalar, Error, Lagrangian};
use nalgebra::{vector, SVector};

/// Number of drive parameters: [`DRIVE_PARAMETER_NAMES`].
pub const DRIVE_PARAMETERS: usize = 5;

/// The drive parameters of [`DriveParameters`], in the order of `p`, with units; the names are
/// the parameter file's keys.
pub const DRIVE_PARAMETER_NAMES: [&str; DRIVE_PARAMETERS] = [
    "hoist_relief_torque [N·m]",
    "slew_droop [N·m·s/rad]",
    "slew_relief_torque [N·m]",
    "slew_brake_torque [N·m]",
    "slew_brake_slip_speed [rad/s]",
];

/// The pile press with its drive and brake values as `p` ([`DRIVE_PARAMETER_NAMES`]): eq. (23)'s
/// `Q₁` and `Q₅` with these values, the motors' no-load speeds following a varied droop or
/// relief torque as [`PilePress::new`] builds them (the pile starts in equilibrium and the
/// commanded speeds are met at every `p`); T, U, Φ, the hoist brake and the bearing friction
/// are the model's own. For the identification of the values the paper does not give
/// (docs/sensitivities.md, `examples/calibrate.rs`).
#[derive(Debug, Clone)]
pub struct DriveParameters<'a> {
    model: &'a PilePress,
    hoist_hold: Profile,
    hoist_run: Profile,
    slew_run: Profile,
}

impl<'a> DriveParameters<'a> {
    /// The drive parameters of `model`.
    ///
    /// # Errors
    /// As [`Profile::new`] for the model's own lever breakpoints (which [`PilePress::new`] has
    /// accepted).
    pub fn new(model: &'a PilePress) -> Result<Self, Error> {
        let s = &model.scenario;
        let hoist = |a: f64, b: f64| {
            Profile::new(&[
                (s.hoist_start, a),
                (s.hoist_start + s.hoist_ramp, b),
                (s.hoist_stop, b),
                (s.hoist_stop + s.hoist_stop_ramp, a),
            ])
        };
        Ok(Self {
            model,
            hoist_hold: hoist(1.0, 0.0)?,
            hoist_run: hoist(0.0, 1.0)?,
            slew_run: Profile::new(&[
                (s.slew_start, 0.0),
                (s.slew_start + s.slew_ramp, 1.0),
                (s.slew_stop, 1.0),
                (s.slew_stop + s.slew_stop_ramp, 0.0),
            ])?,
        })
    }

    /// The model.
    pub fn model(&self) -> &'a PilePress {
        self.model
    }

    /// The model rebuilt by [`PilePress::new`] with the drive values `p` (order of
    /// [`DRIVE_PARAMETER_NAMES`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the value [`PilePress::new`] refuses.
    pub fn with_drive_values(
        &self,
        p: &SVector<f64, DRIVE_PARAMETERS>,
    ) -> Result<PilePress, Error> {
        let mut params = self.model.p.clone();
        [
            params.hoist_relief_torque,
            params.slew_droop,
            params.slew_relief_torque,
            params.slew_brake_torque,
            params.slew_brake_slip_speed,
        ] = [p[0], p[1], p[2], p[3], p[4]];
        let mut m = PilePress::new(params, self.model.scenario.clone())?;
        m.conservative = self.model.conservative;
        Ok(m)
    }
}

/// `M_r·tanh(c·(ω_ref − ω)/M_r)`, [`HydraulicMotor::torque`](crate::models::drives::HydraulicMotor::torque)
/// with `c` and `M_r` of the scalar.
fn motor_torque<D: DualScalar>(droop: D, relief: D, omega_ref: D, omega: D) -> D {
    functions::tanh((omega_ref - omega) * droop / relief) * relief
}

/// The no-load speed at which a motor delivers `load` at `speed`: `ω + (M_r/c)·artanh(M/M_r)`.
fn level<D: DualScalar>(droop: D, relief: D, speed: f64, load: f64) -> D {
    (relief / droop) * (relief.recip() * load).atanh() + speed
}

impl Parametric<6, DRIVE_PARAMETERS> for DriveParameters<'_> {
    fn parameter_names(&self) -> [&'static str; DRIVE_PARAMETERS] {
        DRIVE_PARAMETER_NAMES
    }

    fn parameters(&self) -> SVector<f64, DRIVE_PARAMETERS> {
        let p = &self.model.p;
        vector![
            p.hoist_relief_torque,
            p.slew_droop,
            p.slew_relief_torque,
            p.slew_brake_torque,
            p.slew_brake_slip_speed
        ]
    }

    fn kinetic_energy_with<D: DualScalar>(
        &self,
        _p: &SVector<D, DRIVE_PARAMETERS>,
        t: D,
        q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> D {
        self.model.kinetic_energy(t, q, qd)
    }

    fn potential_energy_with<D: DualScalar>(
        &self,
        _p: &SVector<D, DRIVE_PARAMETERS>,
        t: D,
        q: &SVector<D, 6>,
    ) -> D {
        self.model.potential_energy(t, q)
    }

    fn dissipation_with<D: DualScalar>(
        &self,
        _p: &SVector<D, DRIVE_PARAMETERS>,
        t: D,
        q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> D {
        self.model.dissipation(t, q, qd)
    }

    /// Eq. (23): `Q₁`, `Q₅` with the drive values of `p`; the hoist brake and the bearing
    /// friction the model's own.
    fn generalized_forces_with<D: DualScalar>(
        &self,
        p: &SVector<D, DRIVE_PARAMETERS>,
        t: D,
        q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> SVector<D, 6> {
        let m = self.model;
        if m.conservative {
            return SVector::zeros();
        }
        let own = m.generalized_forces(t, q, qd);
        let (hoist_relief, slew_droop, slew_relief, brake, slip) = (p[0], p[1], p[2], p[3], p[4]);
        let hoist_droop = D::from(m.p.hoist_droop);
        let holding = m.p.holding_torque();
        let hoist_ref = level(hoist_droop, hoist_relief, 0.0, holding)
            * self.hoist_hold.value_dual(t)
            + level(hoist_droop, hoist_relief, m.scenario.hoist_speed, holding)
                * self.hoist_run.value_dual(t);
        let slew_load = m.p.slewing_friction_torque() / m.p.i2;
        let slew_ref = level(slew_droop, slew_relief, m.scenario.slew_speed, slew_load)
            * self.slew_run.value_dual(t);
        let b = &m.slew_brake;
        let slew_brake = if t.re() < b.engage_time() {
            D::zero()
        } else {
            -crate::models::drives::smooth_switch(t, b.engage_time(), b.engage_ramp())
                * brake
                * functions::tanh(qd[4] / slip)
        };
        let mut f = own;
        f[0] = motor_torque(hoist_droop, hoist_relief, hoist_ref, qd[0])
            + m.hoist_brake.torque(t, qd[0]);
        f[4] = motor_torque(slew_droop, slew_relief, slew_ref, qd[4]) + slew_brake;
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::pile_press::{PilePressParams, Scenario};
    use crate::sensitivity::AtParameters;
    use crate::Dynamics;

    #[test]
    fn drive_terms_are_the_models_own_at_its_values() {
        let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).unwrap();
        let d = DriveParameters::new(&m).unwrap();
        let at = AtParameters::new(&d, d.parameters()).unwrap();
        let q = vector![0.3, 0.02, 0.05, -0.03, 0.2, 0.01];
        let qd = vector![40.0, 0.05, -0.1, 0.2, 45.0, 0.09];
        // Before the start, in the ramps, the steady lift and slew, the stops and the brake.
        for t in [0.0, 0.03, 0.07, 1.3, 20.1, 30.05, 30.3, 35.0] {
            let a = m.accelerations(t, &q, &qd).unwrap();
            let b = at.accelerations(t, &q, &qd).unwrap();
            assert!(
                (a - b).amax() <= 1e-11 * a.amax().max(1.0),
                "t = {t}: {a} vs {b}"
            );
        }
    }
}
