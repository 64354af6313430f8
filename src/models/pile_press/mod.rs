//! The ZYJ860B hydraulic static-pile-pressing machine lifting and slewing a pile: the 6-DOF
//! spatial model of Nguyen, Nguyen & Nguyen (seed 000), as a plain [`Lagrangian<6>`].
//!
//! Coordinates (the paper's, section 2.2.1):
//!
//! | | | unit |
//! |---|---|---|
//! | `q₁` | hoist-motor angle | rad |
//! | `q₂` | pile lift along the rope (upward); rope length `f = f_Q − q₂` (eq. (21)) | m |
//! | `q₃` | pile sway in the boom's vertical plane `X₁O₁Z₁` | rad |
//! | `q₄` | pile sway perpendicular to it | rad |
//! | `q₅` | slewing-motor angle | rad |
//! | `q₆` | crane slewing angle | rad |
//!
//! Energies, cited by the paper's equation numbers:
//!
//! - positions of the boom (m₂), counterweight (m₃) and pile (m₄) points, eqs. (2)–(10), with
//!   `f₀` of eqs. (8)–(10) read as the rope length `f_Q − q₂` of eq. (21) — [`Kinematics`];
//! - kinetic energy eq. (15), `T = ½θ₁q̇₁² + ½Σm·V² + ½θ₅q̇₅² + ½θ₂₁q̇₆²`, with the speeds
//!   *derived* from those positions by a nested dual number (eq. (11)); the expanded
//!   eqs. (14)/(16) are not typed in (they carry misprints, see [`docs/models/pile-press.md`]) but
//!   are checked against in the tests;
//! - dissipation eq. (17), `Φ = ½a²K(Rq̇₁ − q̇₂)²`;
//! - potential eqs. (18)–(22), `U = ½S₁Δl² + ½S₂Δφ² + m₄gZ₄`, `Δl = m₄g/(aS₁) + a(Rq₁ − q₂)`,
//!   `Δφ = q₅ − i₂q₆`;
//! - generalised forces eq. (23): `Q₁` = hoist motor + hoist brake, `Q₅` = slewing motor +
//!   slewing brake (the paper's `M(q̇)`, here [`HydraulicMotor`] and [`Brake`]),
//!   `Q₆ = M_cq` (regularised [`CoulombFriction`]), `Q₂ = Q₃ = Q₄ = 0`.
//!
//! ```
//! use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
//! use lagrangian::Dynamics;
//! let model = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
//! let (q, qd) = model.static_equilibrium();
//! assert!((model.rope_fall_force(&q) - 7848.0).abs() < 1e-8);
//! let qdd = model.accelerations(0.0, &q, &qd)?;
//! assert!(qdd.amax() < 1e-9);
//! # Ok::<(), lagrangian::Error>(())
//! ```
//!
//! [`docs/models/pile-press.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/models/pile-press.md

pub mod comparison;
#[cfg(feature = "io")]
#[cfg_attr(docsrs, doc(cfg(feature = "io")))]
pub mod config;
mod drive_parameters;
mod footsteps;
mod parameters;
mod params;
pub mod rigid;
mod run;
mod scenario;
mod shaped;

pub use drive_parameters::{DriveParameters, DRIVE_PARAMETERS, DRIVE_PARAMETER_NAMES};
pub use footsteps::{
    fit_footsteps_to_table1, footstep_forces, footstep_forces_dynamic, FootstepFit, FootstepLoads,
    SectorRange, TABLE1_PAPER, TABLE4_MEASURED,
};
pub use parameters::{PARAMETERS, PARAMETER_NAMES};
pub use params::{HookStiffness, PilePressParams, STIFF_SLIP_SPEED};
pub use run::{
    AutoSolver, PilePressRun, Sample, Summary, Table1Row, Table4Row, DOPRI5_SETTINGS,
    RODAS4_SETTINGS,
};
pub use scenario::{Scenario, BYTES_PER_SAMPLE, MAX_OUTPUT_SAMPLES};
pub use shaped::CommandShapers;

use crate::kinematics::{self, Kinematics};
use crate::linear::{self, DampedModes, Linearization};
use crate::models::drives::{Brake, CoulombFriction, HydraulicMotor};
use crate::{DualScalar, EquationsOfMotion, Error, Lagrangian};
use nalgebra::{vector, SVector};

/// The coordinates' names, for tables and plots.
pub const COORDINATE_NAMES: [&str; 6] = [
    "q1 hoist motor",
    "q2 pile lift",
    "q3 sway in the boom plane",
    "q4 sway across the boom plane",
    "q5 slewing motor",
    "q6 slew",
];

/// The coordinates as CSV column names with their units ([`crate::output`]), in the order of
/// [`COORDINATE_NAMES`]: `q3_sway_boom_plane [rad]` and so on.
#[cfg(feature = "io")]
#[cfg_attr(docsrs, doc(cfg(feature = "io")))]
pub const CSV_COORDINATES: [crate::output::Coordinate; 6] = [
    crate::output::Coordinate::new("hoist_motor", "rad"),
    crate::output::Coordinate::new("pile_lift", "m"),
    crate::output::Coordinate::new("sway_boom_plane", "rad"),
    crate::output::Coordinate::new("sway_across_boom_plane", "rad"),
    crate::output::Coordinate::new("slewing_motor", "rad"),
    crate::output::Coordinate::new("slew", "rad"),
];

/// Number of kinetic coordinates: 3 Cartesian components for each of m₂, m₃, m₄ and the three
/// rotor angles q₁ (θ₁), q₅ (θ₅), q₆ (θ₂₁).
pub const KINETIC_COORDINATES: usize = 12;

/// The pile-press crane: parameters, drives and brakes of one scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct PilePress {
    p: PilePressParams,
    scenario: Scenario,
    hoist: HydraulicMotor,
    slew: HydraulicMotor,
    hoist_brake: Brake,
    slew_brake: Brake,
    friction: CoulombFriction,
    conservative: bool,
}

impl PilePress {
    /// The model with drives, brakes, rope damping and bearing friction, for `scenario`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad parameter or scenario field.
    pub fn new(params: PilePressParams, scenario: Scenario) -> Result<Self, Error> {
        params.validate()?;
        scenario.validate()?;
        Ok(Self {
            hoist: scenario.hoist_motor(&params)?,
            slew: scenario.slew_motor(&params)?,
            hoist_brake: scenario.hoist_brake(&params)?,
            slew_brake: scenario.slew_brake(&params)?,
            friction: CoulombFriction::new(
                params.slewing_friction_torque(),
                params.friction_slip_speed,
            )?,
            p: params,
            scenario,
            conservative: false,
        })
    }

    /// The conservative variant: no drives, brakes, rope damping (K) or friction — only T and U.
    /// Its energy `T + U` is a constant of the motion.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn conservative(params: PilePressParams) -> Result<Self, Error> {
        let mut m = Self::new(params, Scenario::paper())?;
        m.conservative = true;
        Ok(m)
    }

    /// Whether this is the [`conservative`](Self::conservative) variant.
    pub fn is_conservative(&self) -> bool {
        self.conservative
    }

    /// The parameters.
    pub fn params(&self) -> &PilePressParams {
        &self.p
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The hoist motor (its `ω_ref(t)` is built from the scenario).
    pub fn hoist_motor(&self) -> &HydraulicMotor {
        &self.hoist
    }

    /// The slewing motor.
    pub fn slew_motor(&self) -> &HydraulicMotor {
        &self.slew
    }

    /// The hoist brake (engaging at the scenario's `hoist_stop`).
    pub fn hoist_brake(&self) -> &Brake {
        &self.hoist_brake
    }

    /// The slewing brake (engaging at the scenario's `slew_stop`).
    pub fn slew_brake(&self) -> &Brake {
        &self.slew_brake
    }

    /// The slewing bearing's friction `Q₆`.
    pub fn friction(&self) -> &CoulombFriction {
        &self.friction
    }

    /// The static equilibrium with the pile hanging still at `q₂ = 0`: `R·q₁ = q₂ = 0`, no
    /// sway, no twist `q₅ = i₂q₆ = 0`, at rest.
    pub fn static_equilibrium(&self) -> (SVector<f64, 6>, SVector<f64, 6>) {
        (SVector::zeros(), SVector::zeros())
    }

    /// The equations of motion linearised about the static state at the start of the scenario
    /// ([`static_equilibrium`](Self::static_equilibrium), `t = 0`): `M`, `C`, `K` by
    /// [`linear::linearize`]. `C` holds the rope damping `K` of eq. (17), the droop of both
    /// hydraulic motors and the slope of the regularised bearing friction at rest; `K` the rope,
    /// the slewing drive's torsion and the pendulum stiffness `m₄g/f` of the sway.
    ///
    /// # Errors
    /// As [`linear::linearize`].
    pub fn linearization(&self) -> Result<Linearization<6>, Error> {
        let (q, qd) = self.static_equilibrium();
        linear::linearize(self, 0.0, &q, &qd)
    }

    /// The damped small-oscillation modes about the static state ([`linearization`](Self::linearization)):
    /// the hoist-rope mode, the two sway modes near `√(g/f)`, the slewing drive's torsional mode,
    /// and the free hoist and slew (rigid-body or, with the motors' droop and the bearing
    /// friction, overdamped roots).
    ///
    /// # Errors
    /// As [`linear::linearize`] and [`Linearization::damped_modes`].
    pub fn modes(&self) -> Result<DampedModes<6>, Error> {
        self.linearization()?.damped_modes()
    }

    /// The potential energy, eqs. (18)–(22), for a given pile height `z4` = Z₄ (eq. (10)):
    /// rope falls, slewing drive twist and the pile's weight.
    fn potential_at_height<D: DualScalar>(&self, q: &SVector<D, 6>, z4: D) -> D {
        let p = &self.p;
        let dl = self.rope_stretch(q);
        let dphi = q[4] - q[5] * p.i2;
        dl * dl * (0.5 * p.s1) + dphi * dphi * (0.5 * p.s2) + z4 * (p.m4 * p.g)
    }

    /// Height of the pile Z₄ = H − f·cos q₃·cos q₄ (eq. (10)) \[m\].
    pub fn pile_height<D: DualScalar>(&self, q: &SVector<D, 6>) -> D {
        -self.rope_length(q) * q[2].cos() * q[3].cos() + self.p.h
    }

    /// The rope length `f = f_Q − q₂` \[m\] (eq. (21)).
    pub fn rope_length<D: DualScalar>(&self, q: &SVector<D, 6>) -> D {
        -q[1] + self.p.f_q
    }

    /// The stretch of one rope fall `Δl = m₄g/(aS₁) + a(Rq₁ − q₂)` \[m\] (eq. (20)); with
    /// [`HookStiffness::S1AtHook`] the hook's stretch `m₄g/S₁ + (Rq₁ − q₂)`.
    pub fn rope_stretch<D: DualScalar>(&self, q: &SVector<D, 6>) -> D {
        let p = &self.p;
        let c = p.hook_factor();
        (q[0] * p.r - q[1]) * c + p.m4 * p.g / (c * p.s1)
    }

    /// The force in one rope fall, elastic part `S₁·Δl` \[N\] (as printed; with
    /// [`HookStiffness::S1AtHook`] the hook's force `S₁·Δl` shared by the `a` falls).
    pub fn rope_fall_force(&self, q: &SVector<f64, 6>) -> f64 {
        // c/a is exactly 1 as printed: the printed reading's numbers are unchanged bit for bit.
        let p = &self.p;
        p.s1 * self.rope_stretch(q) * (p.hook_factor() / p.falls)
    }

    /// The force in one rope fall with its damping term, `S₁·Δl + K·Δl̇`,
    /// `Δl̇ = a(Rq̇₁ − q̇₂)` \[N\] (eqs. (17), (20); K is zero in the conservative variant).
    /// In general `(c·S₁Δl + c²K(Rq̇₁ − q̇₂))/a` with `c` = [`PilePressParams::hook_factor`].
    pub fn rope_fall_force_damped(&self, q: &SVector<f64, 6>, qd: &SVector<f64, 6>) -> f64 {
        let p = &self.p;
        let c = p.hook_factor();
        self.rope_fall_force(q) + self.damping() * (c * c / p.falls) * (p.r * qd[0] - qd[1])
    }

    /// The hook load: the force of all `a` falls on the pile, `a·(S₁Δl + KΔl̇)` \[N\].
    pub fn hook_load(&self, q: &SVector<f64, 6>, qd: &SVector<f64, 6>) -> f64 {
        self.p.falls * self.rope_fall_force_damped(q, qd)
    }

    fn damping(&self) -> f64 {
        if self.conservative {
            0.0
        } else {
            self.p.k
        }
    }

    /// The hoist-motor torque `M(t, q̇₁)` \[N·m\] (0 in the conservative variant).
    pub fn hoist_torque(&self, t: f64, qd: &SVector<f64, 6>) -> f64 {
        if self.conservative {
            0.0
        } else {
            self.hoist.torque(t, qd[0])
        }
    }

    /// The slewing-motor torque `M(t, q̇₅)` \[N·m\].
    pub fn slew_torque(&self, t: f64, qd: &SVector<f64, 6>) -> f64 {
        if self.conservative {
            0.0
        } else {
            self.slew.torque(t, qd[4])
        }
    }

    /// The times where the right-hand side has a kink or jump: the profiles' breakpoints and the
    /// brakes' engagement limits inside `(0, t_end)`, sorted.
    pub fn stop_times(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self
            .hoist
            .speed_ref()
            .breakpoints()
            .chain(self.slew.speed_ref().breakpoints())
            .chain(self.hoist_brake.breakpoints())
            .chain(self.slew_brake.breakpoints())
            .filter(|&t| t > 0.0 && t < self.scenario.t_end)
            .collect();
        v.sort_by(f64::total_cmp);
        v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        v
    }
}

impl Kinematics<6, KINETIC_COORDINATES> for PilePress {
    fn weights(&self) -> SVector<f64, KINETIC_COORDINATES> {
        let p = &self.p;
        SVector::from([
            p.m2, p.m2, p.m2, p.m3, p.m3, p.m3, p.m4, p.m4, p.m4, p.theta1, p.theta5, p.theta21,
        ])
    }

    /// Eqs. (2)–(10) and the rotor angles q₁, q₅, q₆.
    fn coordinates<D: DualScalar>(&self, _t: D, q: &SVector<D, 6>) -> SVector<D, 12> {
        let p = &self.p;
        let psi = q[5] + p.alpha;
        let (s, c) = psi.sin_cos();
        let f = self.rope_length(q);
        let ((s3, c3), (s4, c4)) = (q[2].sin_cos(), q[3].sin_cos());
        // Radial (along the boom) and tangential offsets of the pile in the boom's frame.
        let radial = f * s3 * c4 + p.l;
        let tangential = f * s4;
        let x0 = D::from(p.x0);
        SVector::from([
            x0 + c * p.l2,                    // (2)
            s * p.l2,                         // (3)
            D::from(p.h2),                    // (4)
            x0 - c * p.l3,                    // (5)
            -s * p.l3,                        // (6)
            D::from(p.h3),                    // (7)
            x0 + radial * c - tangential * s, // (8)
            radial * s + tangential * c,      // (9)
            -f * c3 * c4 + p.h,               // (10), = pile_height(q)
            q[0],
            q[4],
            q[5],
        ])
    }

    /// Eqs. (18)–(22) with the pile height Z₄ of eq. (10) taken from `y`, so that the
    /// kinematics path gets `∂U/∂q` from its Jacobian pass.
    fn potential_energy_from_coordinates<D: DualScalar>(
        &self,
        _t: D,
        q: &SVector<D, 6>,
        y: &SVector<D, 12>,
    ) -> Option<D> {
        Some(self.potential_at_height(q, y[8]))
    }
}

impl Lagrangian<6> for PilePress {
    /// Eq. (15) with the speeds of eqs. (2)–(10) (see [`kinematics::kinetic_energy`]).
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        kinematics::kinetic_energy(self, t, q, qd)
    }

    /// Eqs. (18)–(22).
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 6>) -> D {
        self.potential_at_height(q, self.pile_height(q))
    }

    /// Eq. (17).
    fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        let p = &self.p;
        let v = qd[0] * p.r - qd[1];
        let c = p.hook_factor();
        v * v * (0.5 * c * c * self.damping())
    }

    /// Eq. (23).
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        _q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> SVector<D, 6> {
        if self.conservative {
            return SVector::zeros();
        }
        let zero = D::zero();
        vector![
            self.hoist.torque(t, qd[0]) + self.hoist_brake.torque(t, qd[0]),
            zero,
            zero,
            zero,
            self.slew.torque(t, qd[4]) + self.slew_brake.torque(t, qd[4]),
            self.friction.torque(qd[5])
        ]
    }

    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, 6>,
        qd: &SVector<S, 6>,
    ) -> EquationsOfMotion<6, S> {
        kinematics::equations_of_motion(self, t, q, qd)
    }
}
