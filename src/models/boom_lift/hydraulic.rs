//! The boom lift's stiff variant: the luffing cylinder's oil pressure as a state, at the oil's
//! own bulk modulus, with an ideal (pressure-limiting) relief valve.
//!
//! [`BoomLift`] models the oil column as a spring between the pin distance `s(θ)` and the
//! commanded length `s_cmd(t)`: exact for a closed, linear column, but it cannot let oil out. A
//! relief valve does: above its cracking pressure it returns the excess flow to tank, and the
//! oil that leaves is history the spring does not have. Here the pressure `p` of the piston
//! chamber is the seventh state, `x = (θ, u, φ, θ̇, u̇, φ̇, p)`, with the continuity equation of
//! the chamber (volume `V`, bulk modulus `β`, piston area `A_c`):
//!
//! ```text
//! (V/β)·ṗ = q_HM1(t) − A_c·ṡ − q_relief(p),     ṡ = s'(θ)·θ̇,
//! q_relief(p) = q_rated·(p − p_crack)/Δp_override  for p > p_crack, else 0,
//! ```
//!
//! and the mechanics are those of [`BoomLift`] without the oil column, driven by the generalised
//! force `p·A_c·s'(θ)` on θ. With the valve closed this is the oil-column model with `k_h =
//! β·A_c²/V` and no column damping, exactly: `d(p·A_c)/dt = k_h·(ṡ_cmd − ṡ)` (checked in
//! `tests/boom_lift_hydraulic.rs`).
//!
//! The valve is what makes it stiff: while it is open the pressure relaxes at the rate
//! `β·q_rated/(V·Δp_override)` (1.05·10⁶ s⁻¹ with the defaults), some 27 000 times the
//! fastest mechanical mode (39 rad/s), which an explicit method must resolve to stay stable and an L-stable one
//! steps over. The Jacobian is exact: the mechanical rows from the crate's AD Jacobian
//! ([`linear::state_jacobian`]), the pressure row and column by hand from the equations above.
//!
//! ```
//! use lagrangian::integrate::{Options, Rodas4, Solver};
//! use lagrangian::models::boom_lift::hydraulic::{HydraulicBoomLift, ReliefValve};
//! use lagrangian::models::boom_lift::BoomLiftParams;
//!
//! let lift = HydraulicBoomLift::new(BoomLiftParams::jlg_660sj(), ReliefValve::default())?;
//! let x0 = lift.initial_state();
//! // At rest the chamber pressure carries the boom: no acceleration, no pressure change.
//! use lagrangian::integrate::OdeSystem;
//! let f = lift.rhs(0.0, &x0)?;
//! assert!(f.iter().take(6).all(|v| v.abs() < 1e-9));
//! # Ok::<(), lagrangian::Error>(())
//! ```

use super::{BoomLift, BoomLiftParams, BoomLiftSample, DOF, KINETIC};
use crate::integrate::{OdeJacobian, OdeSystem};
use crate::kinematics::{self, Kinematics};
use crate::linear;
use crate::{DualScalar, Dynamics, EquationsOfMotion, Error, Lagrangian};
use nalgebra::{SMatrix, SVector};
use num_dual::Dual64;

/// Number of states: `(θ, u, φ, θ̇, u̇, φ̇, p)`.
pub const STATES: usize = 2 * DOF + 1;
/// Index of the chamber pressure in the state.
pub const PRESSURE: usize = 2 * DOF;

/// The bulk modulus of mineral hydraulic oil without air or hose compliance \[Pa\] (1.4 GPa,
/// the value the stiff-solver issue names; handbooks give 1.4–1.8 GPa for petroleum oils,
/// e.g. Merritt, *Hydraulic Control Systems*, 1967, ch. 2). The default model's 1.0 GPa is an
/// effective value of oil and hoses.
pub const OIL_BULK_MODULUS: f64 = 1.4e9;

/// The base-pin height of the machine the stiff benchmark was measured on (calibrated for the
/// axial reading of SD1 before issue 19) \[m\].
const STIFF_BENCHMARK_BASE_PIN_Y: f64 = 1.10;

/// An ideal relief valve on the piston chamber of the luffing cylinder: closed below its cracking
/// pressure, above it passing `q_rated` for every `Δp_override` of excess pressure (a straight
/// pressure–flow characteristic, the usual idealisation; "ideal" is the limit of a small
/// override).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReliefValve {
    /// Cracking pressure \[Pa\].
    pub cracking_pressure: f64,
    /// Excess pressure at which the valve passes `rated_flow` \[Pa\].
    pub override_pressure: f64,
    /// Flow at `cracking_pressure + override_pressure` [m³/s].
    pub rated_flow: f64,
}

impl Default for ReliefValve {
    /// Cracking at 80 bar, 1 mbar override at the pump's full flow of 9·10⁻⁴ m³/s (the
    /// scenario's flow, so that the valve can take all of it).
    ///
    /// The paper gives no valve. 80 bar is 1.3 times the 62 bar that holds the boom at rest
    /// with 454 kg in the basket (a usual margin of a relief setting over the working pressure)
    /// and below the 96 bar that starting the flow as a step into the stiff column reaches
    /// without a valve, so the valve clips the start. The 1 mbar override is the regularisation
    /// of an *ideal* valve, as the slip speed is that of an ideal brake: the run's `θ(15 s)` is
    /// within 6·10⁻⁸ (relative) of a 0.1-mbar valve's, at 10 mbar within 6·10⁻⁷, at 100 mbar
    /// 6·10⁻⁶ (`benches/stiff.rs`, [docs/integrators.md](https://github.com/lagrangian-rs/lagrangian/blob/main/docs/integrators.md)). A real valve's override of a bar or
    /// more makes the pressure relax at ≤ 10³ s⁻¹, and the problem is then not stiff.
    fn default() -> Self {
        Self {
            cracking_pressure: 80e5,
            override_pressure: 100.0,
            rated_flow: 9e-4,
        }
    }
}

impl ReliefValve {
    /// The flow through the valve at pressure `p` [m³/s] and its derivative `dq/dp`.
    pub fn flow(&self, p: f64) -> (f64, f64) {
        if p > self.cracking_pressure {
            let g = self.rated_flow / self.override_pressure;
            (g * (p - self.cracking_pressure), g)
        } else {
            (0.0, 0.0)
        }
    }

    fn validate(&self) -> Result<(), Error> {
        let positive = |name: &str, v: f64, unit: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid_parameter(
                    name,
                    v,
                    format!("a finite value > 0 {unit}"),
                ))
            }
        };
        positive("relief.cracking_pressure", self.cracking_pressure, "Pa")?;
        positive("relief.override_pressure", self.override_pressure, "Pa")?;
        positive("relief.rated_flow", self.rated_flow, "m³/s")
    }
}

/// The boom lift with the chamber pressure as a state and a relief valve: an [`OdeSystem`] of
/// [`STATES`] states with its exact Jacobian ([`OdeJacobian`]), for [`Rodas4`](crate::integrate::Rodas4).
#[derive(Debug, Clone)]
pub struct HydraulicBoomLift {
    /// The oil-column model this one equals with the valve closed: no column damping.
    column: BoomLift,
    /// The mechanics: `column` without the oil column.
    mechanics: BoomLift,
    relief: ReliefValve,
    /// `β/V` \[Pa/m³\].
    stiffness_per_volume: f64,
    area: f64,
}

/// The mechanics at a given oil force on the piston: a [`Lagrangian`] whose only extra
/// generalised force is `F·s'(θ)` on θ, so that the crate's Jacobian applies to it.
struct Pressurised<'a> {
    lift: &'a BoomLift,
    force: f64,
}

impl Kinematics<DOF, KINETIC> for Pressurised<'_> {
    fn weights(&self) -> SVector<f64, KINETIC> {
        self.lift.weights()
    }
    fn coordinates<D: DualScalar>(&self, t: D, q: &SVector<D, DOF>) -> SVector<D, KINETIC> {
        self.lift.coordinates(t, q)
    }
    fn potential_energy_from_coordinates<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, DOF>,
        y: &SVector<D, KINETIC>,
    ) -> Option<D> {
        self.lift.potential_energy_from_coordinates(t, q, y)
    }
}

impl Lagrangian<DOF> for Pressurised<'_> {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, DOF>, qd: &SVector<D, DOF>) -> D {
        self.lift.kinetic_energy(t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, DOF>) -> D {
        self.lift.potential_energy(t, q)
    }
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, DOF>, qd: &SVector<D, DOF>) -> D {
        self.lift.dissipation(t, q, qd)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, DOF>,
        qd: &SVector<D, DOF>,
    ) -> SVector<D, DOF> {
        let (_, ds) = self.lift.cylinder_length(q[0]);
        let mut f = self.lift.generalized_forces(t, q, qd);
        f[0] += ds * self.force;
        f
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, DOF>,
        qd: &SVector<S, DOF>,
    ) -> EquationsOfMotion<DOF, S> {
        kinematics::equations_of_motion(self, t, q, qd)
    }
}

impl HydraulicBoomLift {
    /// The machine of `params` with its cylinder's bulk modulus and oil volume, the pressure as a
    /// state and `relief` on the chamber. The static state is that of [`BoomLift::new`]; the
    /// column damping `cylinder.damping` is not used (the valve and the mechanical dampers are
    /// the only losses).
    ///
    /// # Errors
    /// As [`BoomLift::new`], and [`Error::InvalidParameter`] for a relief valve value that is
    /// not finite and positive, or a cracking pressure at or below the pressure at rest (the
    /// valve would be open from the start).
    pub fn new(mut params: BoomLiftParams, relief: ReliefValve) -> Result<Self, Error> {
        relief.validate()?;
        params.cylinder.damping = 0.0;
        let c = &params.cylinder;
        let (stiffness_per_volume, area) = (c.bulk_modulus / c.oil_volume, c.area);
        let lift = BoomLift::new(params)?;
        let at_rest = lift.static_state().cylinder_force / area;
        if relief.cracking_pressure <= at_rest {
            return Err(Error::invalid_parameter(
                "relief.cracking_pressure",
                relief.cracking_pressure,
                format!("a pressure above the {at_rest:.4e} Pa that holds the boom at rest"),
            ));
        }
        Ok(Self {
            mechanics: lift.without_oil_column(),
            column: lift,
            relief,
            stiffness_per_volume,
            area,
        })
    }

    /// The stiff variant: [`BoomLiftParams::jlg_660sj`] with the oil at
    /// [`OIL_BULK_MODULUS`], the default [`ReliefValve`], and SD1 read as axial on the
    /// telescope and tip ([`Sd1Axis::Axial`](super::Sd1Axis)) and the cylinder's base pin at
    /// the 1.10 m calibrated for that reading: the machine this benchmark was built and measured
    /// on (docs/integrators.md). With the default lifting reading the basket
    /// on SD1 softens the start: the flow step then peaks at 84.5 bar instead of 96 bar, the
    /// valve is open for a shorter time and the problem is less stiff.
    ///
    /// # Errors
    /// As [`new`](Self::new) (not for these values).
    pub fn jlg_660sj_stiff() -> Result<Self, Error> {
        let mut p = BoomLiftParams::jlg_660sj();
        p.cylinder.bulk_modulus = OIL_BULK_MODULUS;
        p.telescope.sd1_axis = super::Sd1Axis::Axial;
        p.telescope.sd1_mass = super::Sd1Mass::TelescopeAndTip;
        p.cylinder.base_pin[1] = STIFF_BENCHMARK_BASE_PIN_Y;
        Self::new(p, ReliefValve::default())
    }

    /// The mechanical model (a [`BoomLift`] without the oil column), for its geometry, flow
    /// profile and stop times.
    pub fn mechanics(&self) -> &BoomLift {
        &self.mechanics
    }

    /// The oil-column model ([`BoomLift`], `k_h = β·A_c²/V`, no column damping) that this one
    /// equals while the valve is closed: its static state, linearisation and modes are this
    /// model's with the valve closed.
    pub fn column_model(&self) -> &BoomLift {
        &self.column
    }

    /// The relief valve.
    pub fn relief(&self) -> &ReliefValve {
        &self.relief
    }

    /// The rate at which the pressure relaxes while the valve is open, `β·q_rated/(V·Δp)` (1/s).
    pub fn relief_rate(&self) -> f64 {
        self.stiffness_per_volume * self.relief.rated_flow / self.relief.override_pressure
    }

    /// The state at rest at t = 0: the static `q`, zero velocities, the static pressure.
    pub fn initial_state(&self) -> SVector<f64, STATES> {
        let st = self.mechanics.static_state();
        let mut x = SVector::<f64, STATES>::zeros();
        x.fixed_rows_mut::<DOF>(0).copy_from(&st.q);
        x[PRESSURE] = st.cylinder_force / self.area;
        x
    }

    fn split(x: &SVector<f64, STATES>) -> (SVector<f64, DOF>, SVector<f64, DOF>, f64) {
        (
            x.fixed_rows::<DOF>(0).into_owned(),
            x.fixed_rows::<DOF>(DOF).into_owned(),
            x[PRESSURE],
        )
    }

    fn pressurised(&self, p: f64) -> Pressurised<'_> {
        Pressurised {
            lift: &self.mechanics,
            force: p * self.area,
        }
    }

    /// `ṗ` and, for the Jacobian, `s'(θ)`, `s''(θ)` and `dq_relief/dp`.
    fn pressure_rate(
        &self,
        t: f64,
        q: &SVector<f64, DOF>,
        qd: &SVector<f64, DOF>,
        p: f64,
    ) -> PressureRate {
        let (_, ds) = self.mechanics.cylinder_length(Dual64::new(q[0], 1.0));
        let (q_relief, dq_relief) = self.relief.flow(p);
        let pump = self.mechanics.flow().value_dual(Dual64::new(t, 1.0));
        PressureRate {
            rate: self.stiffness_per_volume * (pump.re - self.area * ds.re * qd[0] - q_relief),
            ds: ds.re,
            dds: ds.eps,
            dq_relief,
            dpump: pump.eps,
        }
    }

    /// Every output of [`BoomLift::sample`] at a state, with the cylinder force `p·A_c`.
    ///
    /// # Errors
    /// As [`Dynamics::accelerations`].
    pub fn sample(&self, t: f64, x: &SVector<f64, STATES>) -> Result<BoomLiftSample, Error> {
        let (q, qd, p) = Self::split(x);
        let qdd = self.pressurised(p).accelerations(t, &q, &qd)?;
        Ok(self
            .mechanics
            .sample_with_cylinder_force(t, &q, &qd, &qdd, p * self.area))
    }
}

struct PressureRate {
    rate: f64,
    ds: f64,
    dds: f64,
    dq_relief: f64,
    dpump: f64,
}

impl OdeSystem<STATES> for HydraulicBoomLift {
    fn rhs(&self, t: f64, x: &SVector<f64, STATES>) -> Result<SVector<f64, STATES>, Error> {
        let (q, qd, p) = Self::split(x);
        let qdd = self.pressurised(p).accelerations(t, &q, &qd)?;
        let mut f = SVector::<f64, STATES>::zeros();
        f.fixed_rows_mut::<DOF>(0).copy_from(&qd);
        f.fixed_rows_mut::<DOF>(DOF).copy_from(&qdd);
        f[PRESSURE] = self.pressure_rate(t, &q, &qd, p).rate;
        Ok(f)
    }
}

impl OdeJacobian<STATES> for HydraulicBoomLift {
    fn jacobian(
        &self,
        t: f64,
        x: &SVector<f64, STATES>,
    ) -> Result<SMatrix<f64, STATES, STATES>, Error> {
        let (q, qd, p) = Self::split(x);
        // One dual pass over (q, q̇) gives M, C = −∂(forcing)/∂q̇ and K = −∂(forcing)/∂q; the
        // mechanics are autonomous, so no pass over t (state_jacobian's third) is needed. q̈ is
        // linear in the force on θ: ∂q̈/∂p = M⁻¹·(A_c·s'(θ), 0, 0), from the same factorisation.
        let lin = linear::linearize(&self.pressurised(p), t, &q, &qd)?;
        let pr = self.pressure_rate(t, &q, &qd, p);
        let chol = lin
            .mass
            .cholesky()
            .ok_or_else(|| crate::spd::not_positive_definite(t, &lin.mass))?;
        let mut j = SMatrix::<f64, STATES, STATES>::zeros();
        j.fixed_view_mut::<DOF, DOF>(0, DOF).fill_with_identity();
        j.fixed_view_mut::<DOF, DOF>(DOF, 0)
            .copy_from(&-chol.solve(&lin.stiffness));
        j.fixed_view_mut::<DOF, DOF>(DOF, DOF)
            .copy_from(&-chol.solve(&lin.damping));
        let column = chol.solve(&SVector::<f64, DOF>::from([self.area * pr.ds, 0.0, 0.0]));
        j.fixed_view_mut::<DOF, 1>(DOF, PRESSURE).copy_from(&column);
        if let Some(i) = j.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                t,
                quantity: format!(
                    "∂f/∂x ({}, {}) of the hydraulic boom lift",
                    i % STATES,
                    i / STATES
                ),
            });
        }
        let k = self.stiffness_per_volume;
        j[(PRESSURE, 0)] = -k * self.area * pr.dds * qd[0];
        j[(PRESSURE, DOF)] = -k * self.area * pr.ds;
        j[(PRESSURE, PRESSURE)] = -k * pr.dq_relief;
        Ok(j)
    }

    /// Only the pump's flow depends on t: without its oil column the mechanics are autonomous
    /// (the command enters through `ṗ` alone).
    fn time_derivative(
        &self,
        t: f64,
        x: &SVector<f64, STATES>,
    ) -> Result<SVector<f64, STATES>, Error> {
        let (q, qd, p) = Self::split(x);
        let mut d = SVector::zeros();
        d[PRESSURE] = self.stiffness_per_volume * self.pressure_rate(t, &q, &qd, p).dpump;
        Ok(d)
    }
}
