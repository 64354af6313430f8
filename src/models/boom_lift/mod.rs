//! The JLG 660SJ telescopic boom lift of Doci, Bruqi & Qehaja (2016): a hydraulically luffed
//! telescopic boom with a levelled platform, lifted by a flow-controlled cylinder.
//!
//! The paper built its model in MapleSim and printed none of its equations (its eqs. (3)–(10)
//! are "not reproducible" in the source text, except eq. (9), `d/dt HC1_s_rel = 50·y(t)`, the
//! commanded stroke rate `q_HM1/A_c` with `A_c = 0.02 m²`). The equations here are derived from
//! the energies of its components (Fig. 2), see [`docs/models/boom-lift.md`]:
//!
//! * generalised coordinates `q = (θ, u, φ)`: the boom's luffing angle θ about the pivot R1, the
//!   displacement u of the spring–damper SD1 (by default normal to the boom under the basket
//!   end, a lumped boom-bending spring; [`Sd1Axis`], [`Sd1Mass`]), and the platform's absolute
//!   tilt φ about the tip pin R2, held by the levelling system;
//! * the chassis (on its front and rear wheels), the turntable and the counterweight are fixed
//!   to the ground (the paper's fixed frames Fw, Rw), so that the wheel reactions are those of a
//!   rigid body on two supports;
//! * the cylinder HC1 acts between its commanded length `s_cmd(t) = s₀ + ∫ q_HM1 dt / A_c` and the
//!   pin distance `s(θ)` that the boom geometry implies, through the oil-column stiffness
//!   `k_h = β·A_c²/V` and a damping `c_h`: the rheonomic potential `½ k_h (s − s_cmd(t))²` and
//!   the Rayleigh function `½ c_h (ṡ − ṡ_cmd(t))²`: this is [`BoomLift`], the compliant option.
//!   The paper's eq. (9) is an incompressible cylinder, [`PrescribedBoomLift`] (the default of
//!   the scenario, [`scenario::run_configured`]): the stroke is prescribed, θ(t) with it, and
//!   `q = (u, φ)`.
//!
//! The kinetic energy is that of ten rigid bodies whose centres of mass and orientations are
//! written once, generic over the scalar, in [`BoomLift::bodies`]; the same functions give the
//! mass matrix (through [`kinematics`]) and, differentiated twice along the
//! motion, the d'Alembert forces of the support reactions ([`BoomLift::sample`]).
//!
//! ```
//! use lagrangian::models::boom_lift::{BoomLift, BoomLiftParams};
//! use lagrangian::Dynamics;
//!
//! let lift = BoomLift::new(BoomLiftParams::jlg_660sj())?;
//! let eq = lift.static_state();
//! // The static equilibrium is exact: no generalised force is left at rest.
//! let grad = lift.potential_gradient(0.0, &eq.q);
//! assert!(grad.norm() < 1e-6);
//! // The static wheel reactions carry exactly the weight of machine and load.
//! let s = lift.sample_at(0.0, &eq.q, &nalgebra::SVector::zeros(), &nalgebra::SVector::zeros());
//! let w = lift.params().total_mass() * lift.params().gravity;
//! assert!((s.front_wheels.fy + s.rear_wheels.fy - w).abs() < 1e-8 * w);
//! # Ok::<(), lagrangian::Error>(())
//! ```
//!
//! [`docs/models/boom-lift.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/models/boom-lift.md

pub mod hydraulic;
mod parameters;
mod params;
pub mod prescribed;
pub mod scenario;
mod shaped;

pub use parameters::{PARAMETERS, PARAMETER_NAMES};
pub use params::{
    BoomBase, BoomLiftParams, Cylinder, CylinderModel, FixedMass, Levelling, PrescribedStart,
    Scenario, Sd1Axis, Sd1Mass, Supports, Telescope, TipPart,
};
pub use prescribed::PrescribedBoomLift;
pub use shaped::{residual_oscillation, STEP_RAMP};

use crate::functions::atan2;
use crate::kinematics::{self, Kinematics};
use crate::linear::{self, Linearization};
use crate::models::drives::Profile;
use crate::{DualScalar, EquationsOfMotion, Error, Lagrangian};
use nalgebra::{SMatrix, SVector};
use num_dual::{Dual, DualVec};

/// Number of generalised coordinates: `q = (θ, u, φ)`.
pub const DOF: usize = 3;
/// Number of rigid bodies.
pub const BODIES: usize = 10;
/// Number of kinetic coordinates (x, y, orientation of each body).
pub const KINETIC: usize = 3 * BODIES;

/// Index of each body in [`BoomLift::bodies`] and [`BODY_NAMES`].
pub mod body {
    /// Chassis (fixed).
    pub const CHASSIS: usize = 0;
    /// Turntable body (fixed).
    pub const TURNTABLE: usize = 1;
    /// Counterweight (fixed).
    pub const COUNTERWEIGHT: usize = 2;
    /// Cylinder barrel, pinned at A.
    pub const BARREL: usize = 3;
    /// Cylinder rod and piston, pinned at B.
    pub const ROD: usize = 4;
    /// Boom base section.
    pub const BOOM: usize = 5;
    /// Telescoping section.
    pub const TELESCOPE: usize = 6;
    /// Jib and levelling head.
    pub const JIB: usize = 7;
    /// Cabin K.
    pub const CABIN: usize = 8;
    /// Load Q.
    pub const LOAD: usize = 9;
}

/// Names of the bodies, in the order of [`body`].
pub const BODY_NAMES: [&str; BODIES] = [
    "chassis",
    "turntable",
    "counterweight",
    "cylinder barrel",
    "cylinder rod",
    "boom base",
    "telescope",
    "jib head",
    "cabin",
    "load",
];

/// Position of a body's centre of mass and orientation of its frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose<D> {
    /// Centre of mass `x` \[m\].
    pub x: D,
    /// Centre of mass `y` \[m\].
    pub y: D,
    /// Orientation angle \[rad\], counter-clockwise from `+x`.
    pub angle: D,
}

/// A planar force and moment: the wrench exerted **on** the machine part above a joint or
/// support **by** what is below it, referred to a stated point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Horizontal force \[N\], positive towards the front.
    pub fx: f64,
    /// Vertical force \[N\], positive up.
    pub fy: f64,
    /// Moment about the reference point [N·m], counter-clockwise positive (the boom lowering
    /// towards the front is clockwise).
    pub tz: f64,
}

/// State of the luffing cylinder at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderState {
    /// Pin-to-pin length s \[m\].
    pub length: f64,
    /// Commanded length s_cmd(t) \[m\].
    pub commanded_length: f64,
    /// Stroke since the start, s − s(t = 0 equilibrium) \[m\] (paper Fig. 16).
    pub stroke: f64,
    /// Piston velocity ṡ [m/s] (paper Fig. 17).
    pub velocity: f64,
    /// Oil force pushing the pins apart, k_h (s_cmd − s) + c_h (ṡ_cmd − ṡ) \[N\] (paper Fig. 15).
    pub force: f64,
    /// Pressure force / A_c \[Pa\].
    pub pressure: f64,
}

/// Everything the model outputs at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoomLiftSample {
    /// Time \[s\].
    pub t: f64,
    /// Coordinates `(θ, u, φ)` [rad, m, rad].
    pub q: SVector<f64, DOF>,
    /// Velocities.
    pub qd: SVector<f64, DOF>,
    /// Accelerations (from the equations of motion).
    pub qdd: SVector<f64, DOF>,
    /// The luffing cylinder.
    pub cylinder: CylinderState,
    /// Centre of mass of cabin K and load Q `[x, y]` \[m\] (paper Fig. 19).
    pub platform_position: [f64; 2],
    /// Its velocity [m/s] (Fig. 20).
    pub platform_velocity: [f64; 2],
    /// Its acceleration [m/s²] (Fig. 21).
    pub platform_acceleration: [f64; 2],
    /// The platform's vertical velocity the flow would give with a rigid oil column and a rigid
    /// SD1, at the present configuration [m/s]: the reference the oscillations are measured from.
    pub platform_vy_rigid: f64,
    /// Boom angular velocity ω_z = θ̇ [rad/s] (Fig. 14).
    pub boom_angular_velocity: f64,
    /// Ground on the front wheels, referred to the front axle (hub) (Figs. 5, 6).
    pub front_wheels: Wrench,
    /// Ground on the rear wheels, referred to the rear axle (hub) (Figs. 7, 8).
    pub rear_wheels: Wrench,
    /// The whole load on a clamp at the front contact point: what the front wheels would carry
    /// if they alone held the machine (the reading of the paper's front-wheel figures, see
    /// [`docs/models/boom-lift.md`]).
    ///
    /// [`docs/models/boom-lift.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/models/boom-lift.md
    pub front_clamp: Wrench,
    /// Chassis on the turntable, at the slewing-bearing centre (Figs. 9–11).
    pub turntable_joint: Wrench,
    /// Turntable and cylinder together on the boom (base, telescope, jib, platform), referred to
    /// the pivot R1: the boom-root reaction (Figs. 12, 13). Its moment is the cylinder's.
    pub boom_root: Wrench,
    /// The pivot pin R1 alone on the boom `[F_x, F_y]` \[N\].
    pub pivot_pin: [f64; 2],
    /// The cylinder rod on the boom at B `[F_x, F_y]` \[N\] (Fig. 18).
    pub cylinder_pin: [f64; 2],
    /// [`boom_root`](Self::boom_root) resolved in the boom frame: `fx` along the boom axis
    /// (towards the tip), `fy` normal to it, `tz` unchanged (the paper's boom figures 12–13 are
    /// in the joint's frame, as MapleSim reports them).
    pub boom_root_local: Wrench,
    /// [`pivot_pin`](Self::pivot_pin) in the boom frame `[axial, normal]` \[N\].
    pub pivot_pin_local: [f64; 2],
    /// [`cylinder_pin`](Self::cylinder_pin) in the boom frame `[axial, normal]` \[N\].
    pub cylinder_pin_local: [f64; 2],
    /// Σ mᵢ aᵢ over all bodies `[x, y]` \[N\].
    pub inertial_force: [f64; 2],
    /// Newton–Euler residuals of the three coordinates, each divided by its scale: moment about
    /// R1 on the boom, axial force on the telescope, moment about R2 on the platform. Zero to
    /// rounding when the accelerations satisfy the Lagrangian equations.
    pub newton_euler_residual: [f64; DOF],
}

/// Small-oscillation modes about the static state (see [`BoomLift::modes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Modes {
    /// Natural frequencies \[Hz\], ascending.
    pub frequency_hz: [f64; DOF],
    /// Modal damping ratios (diagonal of the modal damping; the modes are weakly coupled by it).
    pub damping_ratio: [f64; DOF],
    /// Mode shapes in `(θ, u, φ)`, one column per mode, `vᵀMv = 1`.
    pub shape: SMatrix<f64, DOF, DOF>,
}

/// The coordinates' names, for tables and plots.
pub const COORDINATE_NAMES: [&str; DOF] = ["θ boom luffing", "u SD1", "φ platform tilt"];

/// The coordinates as CSV column names with their units ([`crate::output`]), in the order of
/// [`COORDINATE_NAMES`]: `q1_theta_boom_luffing [rad]` and so on.
#[cfg(feature = "io")]
#[cfg_attr(docsrs, doc(cfg(feature = "io")))]
pub const CSV_COORDINATES: [crate::output::Coordinate; DOF] = [
    crate::output::Coordinate::new("theta_boom_luffing", "rad"),
    crate::output::Coordinate::new("u_telescope", "m"),
    crate::output::Coordinate::new("phi_platform_tilt", "rad"),
];

/// The static equilibrium at the start of the scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticState {
    /// `q = (θ₀, u₀, φ₀)`.
    pub q: SVector<f64, DOF>,
    /// Commanded cylinder length s₀ that holds the boom at θ₀ \[m\].
    pub commanded_length: f64,
    /// Pin-to-pin cylinder length at θ₀ \[m\].
    pub cylinder_length: f64,
    /// Static cylinder force \[N\].
    pub cylinder_force: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

/// The boom-lift model: a plain [`Lagrangian<3>`] with the JLG 660SJ as its named default.
#[derive(Debug, Clone)]
pub struct BoomLift {
    p: BoomLiftParams,
    flow: Profile,
    /// ∫ flow dt from the first breakpoint to t = 0 \[m³\].
    volume_at_zero: f64,
    k_h: f64,
    weights: SVector<f64, KINETIC>,
    stat: StaticState,
    /// Whether the oil column's potential and damping are part of this Lagrangian; `false` for
    /// the mechanics of [`hydraulic::HydraulicBoomLift`], where the oil pressure is a state.
    oil_column: bool,
}

impl BoomLift {
    /// Builds the model and solves its static equilibrium at `scenario.boom_angle_start`: the
    /// commanded stroke s₀, the telescope's deflection and the platform tilt for which
    /// `∂U/∂q = 0` at t = 0 (Newton's method with an AD Jacobian).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a parameter out of range, or when no equilibrium is found
    /// (naming `scenario.boom_angle_start`).
    pub fn new(params: BoomLiftParams) -> Result<Self, Error> {
        params.validate()?;
        let flow = Profile::new(&params.flow_points())?;
        let volume_at_zero = flow.integral(0.0);
        let mut w = [0.0; KINETIC];
        for (b, (m, i)) in mass_table(&params).iter().enumerate() {
            w[3 * b] = *m;
            w[3 * b + 1] = *m;
            w[3 * b + 2] = *i;
        }
        let k_h = params.oil_column_stiffness();
        let mut lift = Self {
            p: params,
            flow,
            volume_at_zero,
            k_h,
            weights: SVector::from(w),
            stat: StaticState {
                q: SVector::zeros(),
                commanded_length: 0.0,
                cylinder_length: 0.0,
                cylinder_force: 0.0,
                iterations: 0,
            },
            oil_column: true,
        };
        lift.stat = lift.solve_static()?;
        Ok(lift)
    }

    /// The parameters.
    pub fn params(&self) -> &BoomLiftParams {
        &self.p
    }

    /// The flow profile of HM1 [m³/s].
    pub fn flow(&self) -> &Profile {
        &self.flow
    }

    /// The oil-column stiffness k_h = β·A_c²/V [N/m].
    pub fn oil_column_stiffness(&self) -> f64 {
        self.k_h
    }

    /// The static equilibrium the scenario starts from.
    pub fn static_state(&self) -> &StaticState {
        &self.stat
    }

    /// The breakpoints of the flow inside (0, t_end): where the right-hand side has a kink, so
    /// the integrator must stop there (12 s and 14 s in the paper's scenario).
    pub fn stop_times(&self) -> Vec<f64> {
        self.flow
            .breakpoints()
            .filter(|&t| t > 0.0 && t < self.p.scenario.t_end)
            .collect()
    }

    /// The commanded cylinder length `s_cmd(t) = s₀ + (1/A_c)∫₀ᵗ q_HM1 dt` \[m\] (paper eq. (9)).
    pub fn commanded_length<D: DualScalar>(&self, t: D) -> D {
        (self.flow.integral_dual(t) - self.volume_at_zero) / self.p.cylinder.area
            + self.stat.commanded_length
    }

    /// The commanded piston velocity `ṡ_cmd = q_HM1(t)/A_c` (m/s), generic over the scalar.
    pub fn commanded_velocity<D: DualScalar>(&self, t: D) -> D {
        self.flow.value_dual(t) / self.p.cylinder.area
    }

    /// Unit vector of the boom axis and the rod pin B for a luffing angle θ.
    fn boom_frame<D: DualScalar>(&self, theta: D) -> ([D; 2], [D; 2]) {
        let (s, c) = theta.sin_cos();
        ([c, s], [-s, c])
    }

    /// Rod pin B `[x, y]` and its derivative `dB/dθ`.
    fn rod_pin<D: DualScalar>(&self, theta: D) -> ([D; 2], [D; 2]) {
        let (e, n) = self.boom_frame(theta);
        let [ba, bn] = self.p.cylinder.boom_pin;
        let pv = self.p.boom.pivot;
        let b = [e[0] * ba + n[0] * bn + pv[0], e[1] * ba + n[1] * bn + pv[1]];
        // dB/dθ = ba·n − bn·e
        let db = [n[0] * ba - e[0] * bn, n[1] * ba - e[1] * bn];
        (b, db)
    }

    /// The pin-to-pin length s(θ) of the cylinder and ds/dθ.
    pub fn cylinder_length<D: DualScalar>(&self, theta: D) -> (D, D) {
        let (b, db) = self.rod_pin(theta);
        let a = self.p.cylinder.base_pin;
        let d = [b[0] - a[0], b[1] - a[1]];
        let s = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let ds = (d[0] * db[0] + d[1] * db[1]) / s;
        (s, ds)
    }

    /// Centre of mass and orientation of every body (indices in [`body`]) at `q = (θ, u, φ)`:
    /// the one description of the geometry from which T, U and the reactions all follow.
    pub fn bodies<D: DualScalar>(&self, q: &SVector<D, DOF>) -> [Pose<D>; BODIES] {
        let p = &self.p;
        let (theta, u, phi) = (q[0], q[1], q[2]);
        let fixed = |c: [f64; 2]| Pose {
            x: D::from(c[0]),
            y: D::from(c[1]),
            angle: D::zero(),
        };
        let (e, n) = self.boom_frame(theta);
        let pv = p.boom.pivot;
        let on_boom = |along: D, normal: f64| {
            [
                e[0] * along + n[0] * normal + pv[0],
                e[1] * along + n[1] * normal + pv[1],
            ]
        };
        // Cylinder: barrel from A towards B, rod from B towards A.
        let (b, _) = self.rod_pin(theta);
        let a = p.cylinder.base_pin;
        let d = [b[0] - a[0], b[1] - a[1]];
        let s = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let ec = [d[0] / s, d[1] / s];
        // With the default pins the cylinder stands vertical (d[0] = 0) at θ ≈ 1.27 rad, where
        // num-dual's own atan2 has NaN derivatives (see `functions::atan2`).
        let psi = atan2(d[1], d[0]);
        let barrel = Pose {
            x: ec[0] * p.cylinder.barrel_cg + a[0],
            y: ec[1] * p.cylinder.barrel_cg + a[1],
            angle: psi,
        };
        let rod = Pose {
            x: b[0] - ec[0] * p.cylinder.rod_cg,
            y: b[1] - ec[1] * p.cylinder.rod_cg,
            angle: psi,
        };
        let on_boom_d = |along: D, normal: D| {
            [
                e[0] * along + n[0] * normal + pv[0],
                e[1] * along + n[1] * normal + pv[1],
            ]
        };
        let boom_cg = on_boom(D::from(p.boom.cg_along), 0.0);
        let (along, normal) = self.sd1_offset(u);
        let tip_dist = along + p.telescope.tip_at_rest;
        let tele_cg = match p.telescope.sd1_mass {
            Sd1Mass::TelescopeAndTip => on_boom_d(tip_dist - p.telescope.cg_behind_tip, normal),
            Sd1Mass::Tip => on_boom(
                D::from(p.telescope.tip_at_rest - p.telescope.cg_behind_tip),
                0.0,
            ),
        };
        let tip = on_boom_d(tip_dist, normal);
        let jo = p.jib_head.offset;
        let jib = on_boom_d(tip_dist + jo[0], normal + jo[1]);
        // Platform frame: rotated by the absolute tilt φ.
        let (sp, cp) = phi.sin_cos();
        let in_platform = |o: [f64; 2]| {
            [
                tip[0] + cp * o[0] - sp * o[1],
                tip[1] + sp * o[0] + cp * o[1],
            ]
        };
        let cabin = in_platform(p.cabin.offset);
        let load = in_platform(p.load.offset);
        let pose = |r: [D; 2], angle: D| Pose {
            x: r[0],
            y: r[1],
            angle,
        };
        [
            fixed(p.chassis.cg),
            fixed(p.turntable.cg),
            fixed(p.counterweight.cg),
            barrel,
            rod,
            pose(boom_cg, theta),
            pose(tele_cg, theta),
            pose(jib, theta),
            pose(cabin, phi),
            pose(load, phi),
        ]
    }

    /// The tip pin R2 `[x, y]`.
    pub fn tip_pin<D: DualScalar>(&self, q: &SVector<D, DOF>) -> [D; 2] {
        let (e, n) = self.boom_frame(q[0]);
        let (along, normal) = self.sd1_offset(q[1]);
        let l = along + self.p.telescope.tip_at_rest;
        [
            e[0] * l + n[0] * normal + self.p.boom.pivot[0],
            e[1] * l + n[1] * normal + self.p.boom.pivot[1],
        ]
    }

    /// SD1's displacement `u` as `(along, normal to)` the boom axis, by [`Sd1Axis`].
    fn sd1_offset<D: DualScalar>(&self, u: D) -> (D, D) {
        match self.p.telescope.sd1_axis {
            Sd1Axis::Axial => (u, D::zero()),
            Sd1Axis::Lifting => (D::zero(), u),
        }
    }

    /// The unit vector in which SD1 acts, in the plane, at luffing angle θ.
    pub fn sd1_direction(&self, theta: f64) -> [f64; 2] {
        let (e, n) = self.boom_frame(theta);
        match self.p.telescope.sd1_axis {
            Sd1Axis::Axial => e,
            Sd1Axis::Lifting => n,
        }
    }

    /// The bodies that move with SD1's displacement `u` (indices in [`body`]).
    pub fn sd1_bodies(&self) -> &'static [usize] {
        use body::*;
        match self.p.telescope.sd1_mass {
            Sd1Mass::TelescopeAndTip => &[TELESCOPE, JIB, CABIN, LOAD],
            Sd1Mass::Tip => &[JIB, CABIN, LOAD],
        }
    }

    /// Potential energy with the commanded cylinder length given: gravity, SD1, levelling,
    /// oil column.
    fn potential_with_command<D: DualScalar>(&self, q: &SVector<D, DOF>, s_cmd: D) -> D {
        let bodies = self.bodies(q);
        let mut weighted_heights = D::zero();
        for (b, pose) in bodies.iter().enumerate() {
            weighted_heights += pose.y * self.weights[3 * b];
        }
        self.potential_at(q, weighted_heights, s_cmd)
    }

    /// The potential for a given `Σ mᵢ yᵢ` over the bodies (kg·m), which the kinematics path
    /// has already computed with the positions.
    fn potential_at<D: DualScalar>(&self, q: &SVector<D, DOF>, weighted_heights: D, s_cmd: D) -> D {
        let p = &self.p;
        let (s, _) = self.cylinder_length(q[0]);
        let ds = s - s_cmd;
        let springs = weighted_heights * p.gravity
            + q[1] * q[1] * (0.5 * p.telescope.stiffness)
            + q[2] * q[2] * (0.5 * p.levelling.stiffness);
        if self.oil_column {
            springs + ds * ds * (0.5 * self.k_h)
        } else {
            springs
        }
    }

    /// The same machine without the oil column's potential and damping: the mechanics that
    /// [`hydraulic::HydraulicBoomLift`] drives with the oil pressure (its static state, and so
    /// the static cylinder force, stay those of the oil column).
    pub(crate) fn without_oil_column(&self) -> Self {
        let mut m = self.clone();
        m.oil_column = false;
        m
    }

    /// `∂U/∂q` at a given commanded length, for any outer scalar (so that Newton's Jacobian is
    /// AD as well).
    fn gradient_with_command<D: DualScalar>(
        &self,
        q: &SVector<D, DOF>,
        s_cmd: D,
    ) -> SVector<D, DOF> {
        SVector::from_fn(|i, _| {
            let qi = SVector::<Dual<D>, DOF>::from_fn(|j, _| {
                if i == j {
                    Dual::new(q[j], D::one())
                } else {
                    Dual::from_re(q[j])
                }
            });
            self.potential_with_command(&qi, Dual::from_re(s_cmd)).eps
        })
    }

    /// Newton on `∂U/∂q (θ₀, u, φ; s₀) = 0` for the unknowns `(s₀, u, φ)`.
    fn solve_static(&self) -> Result<StaticState, Error> {
        let p = &self.p;
        let th0 = p.scenario.boom_angle_start;
        let (s_geom, _) = self.cylinder_length(th0);
        let mut x = SVector::<f64, 3>::new(s_geom, 0.0, 0.0);
        let residual = |x: SVector<DualVec<f64, nalgebra::Const<3>>, 3>| {
            let q = SVector::from([DualVec::from_re(th0), x[1], x[2]]);
            self.gradient_with_command(&q, x[0])
        };
        let not_found = |why: &str| {
            Error::invalid_parameter(
                "scenario.boom_angle_start",
                th0,
                format!("an angle at which the boom has a static equilibrium ({why})"),
            )
        };
        for it in 1..=50 {
            let (f, jac): (SVector<f64, 3>, SMatrix<f64, 3, 3>) = num_dual::jacobian(residual, &x);
            let step = jac
                .lu()
                .solve(&(-f))
                .ok_or_else(|| not_found("singular Jacobian of ∂U/∂q"))?;
            x += step;
            if !x.iter().all(|v| v.is_finite()) {
                return Err(not_found("Newton diverged"));
            }
            if step[0].abs() < 1e-14 * x[0].abs() && step[1].abs() < 1e-14 && step[2].abs() < 1e-14
            {
                let q = SVector::<f64, 3>::new(th0, x[1], x[2]);
                let (s, _) = self.cylinder_length(th0);
                return Ok(StaticState {
                    q,
                    commanded_length: x[0],
                    cylinder_length: s,
                    cylinder_force: self.k_h * (x[0] - s),
                    iterations: it,
                });
            }
        }
        Err(not_found("Newton did not converge in 50 iterations"))
    }

    /// Every output at one state, with the accelerations from the equations of motion.
    ///
    /// # Errors
    /// As [`Dynamics::accelerations`](crate::Dynamics::accelerations).
    pub fn sample(
        &self,
        t: f64,
        q: &SVector<f64, DOF>,
        qd: &SVector<f64, DOF>,
    ) -> Result<BoomLiftSample, Error> {
        let qdd = crate::Dynamics::accelerations(self, t, q, qd)?;
        Ok(self.sample_at(t, q, qd, &qdd))
    }

    /// Every output at one state with given accelerations `q̈` (e.g. zero for a static check,
    /// or from another model to compare). Positions, velocities and accelerations of all bodies
    /// come from one second-order dual pass over [`bodies`](Self::bodies) along `(q̇, q̈)`.
    pub fn sample_at(
        &self,
        t: f64,
        q: &SVector<f64, DOF>,
        qd: &SVector<f64, DOF>,
        qdd: &SVector<f64, DOF>,
    ) -> BoomLiftSample {
        let (s, ds_dth) = self.cylinder_length(q[0]);
        let force = self.k_h * (self.commanded_length(t) - s)
            + self.p.cylinder.damping * (self.commanded_velocity(t) - ds_dth * qd[0]);
        self.sample_with_cylinder_force(t, q, qd, qdd, force)
    }

    /// [`sample_at`](Self::sample_at) with the oil force on the piston given (the pressure
    /// state's `p·A_c` for [`hydraulic::HydraulicBoomLift`]) instead of the oil column's.
    pub(crate) fn sample_with_cylinder_force(
        &self,
        t: f64,
        q: &SVector<f64, DOF>,
        qd: &SVector<f64, DOF>,
        qdd: &SVector<f64, DOF>,
        force: f64,
    ) -> BoomLiftSample {
        use body::*;
        let p = &self.p;
        let g = p.gravity;
        let mo = kinematics::coordinate_motion(self, t, q, qd, qdd);
        let w = &self.weights;
        let pos = |b: usize| [mo.position[3 * b], mo.position[3 * b + 1]];
        let acc = |b: usize| [mo.acceleration[3 * b], mo.acceleration[3 * b + 1]];
        // m (a − g⃗) of a body: the force the rest must apply to it.
        let need = |b: usize| {
            let a = acc(b);
            [w[3 * b] * a[0], w[3 * b] * (a[1] + g)]
        };
        let cross = |r: [f64; 2], f: [f64; 2]| r[0] * f[1] - r[1] * f[0];
        // Wrench the rest must apply to the set `set`, referred to `at`.
        let wrench = |set: &[usize], at: [f64; 2]| {
            let mut wr = Wrench::default();
            for &b in set {
                let f = need(b);
                let r = pos(b);
                wr.fx += f[0];
                wr.fy += f[1];
                wr.tz += cross([r[0] - at[0], r[1] - at[1]], f)
                    + w[3 * b + 2] * mo.acceleration[3 * b + 2];
            }
            wr
        };
        let all: [usize; BODIES] = core::array::from_fn(|i| i);
        let sup = &p.supports;
        let pf = [sup.front_wheel_x, 0.0];
        let pr = [sup.rear_wheel_x, 0.0];
        let front_clamp = wrench(&all, pf);
        // Two point supports on level ground: the moment about the front contact fixes the
        // rear vertical force; the horizontal force is shared in proportion to the vertical
        // loads (equal use of adhesion), an assumption that does not affect F_y.
        let rear_fy = front_clamp.tz / (pr[0] - pf[0]);
        let front_fy = front_clamp.fy - rear_fy;
        let share = if front_clamp.fy != 0.0 {
            front_fy / front_clamp.fy
        } else {
            0.5
        };
        let front_fx = front_clamp.fx * share;
        let rear_fx = front_clamp.fx - front_fx;
        // Referred to the axle, r_w above the contact: T_z = (contact − hub) × F = r_w·F_x.
        let r_w = sup.wheel_radius;
        let front_wheels = Wrench {
            fx: front_fx,
            fy: front_fy,
            tz: r_w * front_fx,
        };
        let rear_wheels = Wrench {
            fx: rear_fx,
            fy: rear_fy,
            tz: r_w * rear_fx,
        };
        let above_bearing = [
            TURNTABLE,
            COUNTERWEIGHT,
            BARREL,
            ROD,
            BOOM,
            TELESCOPE,
            JIB,
            CABIN,
            LOAD,
        ];
        let turntable_joint = wrench(&above_bearing, sup.slew_bearing);
        let boom_set = [BOOM, TELESCOPE, JIB, CABIN, LOAD];
        let r1 = p.boom.pivot;
        let boom_root = wrench(&boom_set, r1);

        // Cylinder: oil force, and the rod pin force from the free bodies of rod and cylinder.
        let (s, ds_dth) = self.cylinder_length(q[0]);
        let s_dot = ds_dth * qd[0];
        let s_cmd = self.commanded_length(t);
        let v_cmd = self.commanded_velocity(t);
        let (b_pin, _) = self.rod_pin(q[0]);
        let a_pin = p.cylinder.base_pin;
        let ec = [(b_pin[0] - a_pin[0]) / s, (b_pin[1] - a_pin[1]) / s];
        let nc = [-ec[1], ec[0]];
        let rod_need = need(ROD);
        // Axial: m_r (a_r − g⃗)·ê = F_oil + F_boom→rod·ê.
        let axial = rod_need[0] * ec[0] + rod_need[1] * ec[1] - force;
        // Moments of the whole cylinder about A: only the pin force at B has an arm.
        let cyl = wrench(&[BARREL, ROD], a_pin);
        let normal = cyl.tz / s;
        let boom_on_rod = [
            axial * ec[0] + normal * nc[0],
            axial * ec[1] + normal * nc[1],
        ];
        let cylinder_pin = [-boom_on_rod[0], -boom_on_rod[1]];
        let pivot_pin = [
            boom_root.fx - cylinder_pin[0],
            boom_root.fy - cylinder_pin[1],
        ];

        // Newton–Euler checks, one per coordinate.
        // The levelling torque on the platform reacts, through the master–slave levelling
        // cylinders, on the turntable: for the boom it is an external moment at the root.
        let lev = -p.levelling.stiffness * q[2] - p.levelling.damping * qd[2];
        let scale_m = boom_root.tz.abs().max(1.0);
        let r_b = [b_pin[0] - r1[0], b_pin[1] - r1[1]];
        let res_theta = (boom_root.tz - cross(r_b, cylinder_pin) - lev) / scale_m;
        // SD1's bodies are held along SD1's direction by SD1 alone.
        let dir = self.sd1_direction(q[0]);
        let tele = wrench(self.sd1_bodies(), r1);
        let spring = -p.telescope.stiffness * q[1] - p.telescope.damping * qd[1];
        let axial_need = tele.fx * dir[0] + tele.fy * dir[1];
        let res_u = (axial_need - spring) / axial_need.abs().max(spring.abs()).max(1.0);
        let tip = self.tip_pin(q);
        let plat = wrench(&[CABIN, LOAD], tip);
        let res_phi = (plat.tz - lev) / plat.tz.abs().max(lev.abs()).max(1.0);

        // Platform point: centre of mass of cabin and load.
        let (mk, mq) = (w[3 * CABIN], w[3 * LOAD]);
        let mix = |v: &SVector<f64, KINETIC>, k: usize| {
            (v[3 * CABIN + k] * mk + v[3 * LOAD + k] * mq) / (mk + mq)
        };
        let inertial = wrench(&all, [0.0, 0.0]);
        // Rigid oil column and SD1: the boom turns at ṡ_cmd/(ds/dθ) and the platform rises at
        // (∂y_R2/∂θ)·θ̇ = (l + u)·cos θ·θ̇.
        let (along, normal) = self.sd1_offset(q[1]);
        let l_tip = along + p.telescope.tip_at_rest;
        let rigid_vy = (l_tip * q[0].cos() - normal * q[0].sin()) * v_cmd / ds_dth;
        // Joint forces in the boom's own frame (axial along e, normal along n), as MapleSim
        // resolves a joint's reaction in the joint frame.
        let (be, bn) = self.boom_frame(q[0]);
        let local = |f: [f64; 2]| [f[0] * be[0] + f[1] * be[1], f[0] * bn[0] + f[1] * bn[1]];
        let root_local = local([boom_root.fx, boom_root.fy]);
        let boom_root_local = Wrench {
            fx: root_local[0],
            fy: root_local[1],
            tz: boom_root.tz,
        };
        let pivot_pin_local = local(pivot_pin);
        let cylinder_pin_local = local(cylinder_pin);
        let total_weight = self.weights.iter().step_by(3).sum::<f64>() * g;
        BoomLiftSample {
            t,
            q: *q,
            qd: *qd,
            qdd: *qdd,
            cylinder: CylinderState {
                length: s,
                commanded_length: s_cmd,
                stroke: s - self.stat.cylinder_length,
                velocity: s_dot,
                force,
                pressure: force / p.cylinder.area,
            },
            platform_position: [mix(&mo.position, 0), mix(&mo.position, 1)],
            platform_velocity: [mix(&mo.velocity, 0), mix(&mo.velocity, 1)],
            platform_acceleration: [mix(&mo.acceleration, 0), mix(&mo.acceleration, 1)],
            platform_vy_rigid: rigid_vy,
            boom_angular_velocity: qd[0],
            front_wheels,
            rear_wheels,
            front_clamp,
            turntable_joint,
            boom_root,
            pivot_pin,
            cylinder_pin,
            boom_root_local,
            pivot_pin_local,
            cylinder_pin_local,
            inertial_force: [inertial.fx, inertial.fy - total_weight],
            newton_euler_residual: [res_theta, res_u, res_phi],
        }
    }

    /// The equations of motion linearised about `(t, q, q̇)`: `M`, `C`, `K` by the crate's
    /// exact Jacobian ([`linear::linearize`]).
    ///
    /// # Errors
    /// As [`linear::linearize`].
    pub fn linearization(
        &self,
        t: f64,
        q: &SVector<f64, DOF>,
        qd: &SVector<f64, DOF>,
    ) -> Result<Linearization<DOF>, Error> {
        linear::linearize(self, t, q, qd)
    }

    /// The Hessian `∂²U/∂q²` at `(t, q)` (AD). With the valve closed this is the stiffness of
    /// the linearisation at rest ([`modes`](Self::modes); checked to 1e-10 in `tests/linear.rs`).
    pub fn stiffness_matrix(&self, t: f64, q: &SVector<f64, DOF>) -> SMatrix<f64, DOF, DOF> {
        let (_, _, k) = num_dual::hessian(
            |x| self.potential_energy(num_dual::Dual2Vec::from_re(t), &x),
            q,
        );
        k
    }

    /// The Hessian `∂²Φ/∂q̇²` at `(t, q)` (AD; Φ is quadratic in q̇, so it does not depend on
    /// `q̇`): the damping of the linearisation at rest with the valve closed.
    pub fn damping_matrix(&self, t: f64, q: &SVector<f64, DOF>) -> SMatrix<f64, DOF, DOF> {
        let (_, _, c) = num_dual::hessian(
            |x| {
                let qs = q.map(num_dual::Dual2Vec::from_re);
                self.dissipation(num_dual::Dual2Vec::from_re(t), &qs, &x)
            },
            &SVector::zeros(),
        );
        c
    }

    /// The same machine with the valve closed (zero flow): the commanded stroke stays at its
    /// value at `t = 0`, so the static state is an equilibrium at every time. At `t = 0` the
    /// scenario's flow is already on, and a linearisation of the scenario there would include
    /// the oil column's damping force against the commanded speed, which is not a property of
    /// the machine at rest.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn with_valve_closed(&self) -> Result<Self, Error> {
        let mut p = self.p.clone();
        p.scenario.flow = vec![[0.0, 0.0]];
        Self::new(p)
    }

    /// The linearisation about the static state with the valve closed
    /// ([`with_valve_closed`](Self::with_valve_closed), `t = 0`, at rest).
    ///
    /// # Errors
    /// As [`new`](Self::new) and [`linear::linearize`].
    pub fn static_linearization(&self) -> Result<Linearization<DOF>, Error> {
        let held = self.with_valve_closed()?;
        held.linearization(0.0, &held.stat.q, &SVector::zeros())
    }

    /// The small-oscillation modes about the static state, from the exact linearisation
    /// ([`static_linearization`](Self::static_linearization)): natural frequencies \[Hz\] of
    /// `K v = ω² M v`, ascending, with the modal damping ratios `ζ = vᵀCv / (2ω vᵀMv)` and the
    /// mode shapes (M-normalised columns). The damped modes are
    /// [`Linearization::damped_modes`] of the same linearisation.
    ///
    /// # Errors
    /// As [`static_linearization`](Self::static_linearization) and
    /// [`Linearization::undamped_modes`].
    pub fn modes(&self) -> Result<Modes, Error> {
        let lin = self.static_linearization()?;
        let undamped = lin.undamped_modes()?;
        let mut out = Modes {
            frequency_hz: [0.0; DOF],
            damping_ratio: [0.0; DOF],
            shape: SMatrix::zeros(),
        };
        for (n, mode) in undamped.modes.iter().enumerate().take(DOF) {
            out.frequency_hz[n] = mode.frequency_hz;
            out.damping_ratio[n] = mode.modal_damping_ratio;
            out.shape.set_column(n, &mode.shape);
        }
        Ok(out)
    }

    /// Weight of machine and load \[N\].
    pub fn total_weight(&self) -> f64 {
        self.p.total_mass() * self.p.gravity
    }
}

/// `(mass, inertia about the centre of mass)` of each body.
fn mass_table(p: &BoomLiftParams) -> [(f64, f64); BODIES] {
    let slender = |m: f64, l: f64| m * l * l / 12.0;
    [
        (p.chassis.mass, 0.0),
        (p.turntable.mass, 0.0),
        (p.counterweight.mass, 0.0),
        (p.cylinder.barrel_mass, p.cylinder.barrel_inertia),
        (p.cylinder.rod_mass, p.cylinder.rod_inertia),
        (p.boom.mass, slender(p.boom.mass, p.boom.length)),
        (
            p.telescope.mass,
            slender(p.telescope.mass, p.telescope.length),
        ),
        (p.jib_head.mass, p.jib_head.inertia),
        (p.cabin.mass, p.cabin.inertia),
        (p.load.mass, p.load.inertia),
    ]
}

impl Kinematics<DOF, KINETIC> for BoomLift {
    fn weights(&self) -> SVector<f64, KINETIC> {
        self.weights
    }

    fn coordinates<D: DualScalar>(&self, _t: D, q: &SVector<D, DOF>) -> SVector<D, KINETIC> {
        let b = self.bodies(q);
        SVector::from_fn(|k, _| {
            let pose = &b[k / 3];
            match k % 3 {
                0 => pose.x,
                1 => pose.y,
                _ => pose.angle,
            }
        })
    }

    /// Gravity from the bodies' heights in `y`, the springs from `q` and the command.
    fn potential_energy_from_coordinates<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, DOF>,
        y: &SVector<D, KINETIC>,
    ) -> Option<D> {
        let mut weighted_heights = D::zero();
        for b in 0..BODIES {
            weighted_heights += y[3 * b + 1] * self.weights[3 * b];
        }
        Some(self.potential_at(q, weighted_heights, self.commanded_length(t)))
    }
}

impl Lagrangian<DOF> for BoomLift {
    /// `T = Σ ½ mᵢ |ṙᵢ|² + ½ Iᵢ ωᵢ²` over the bodies of [`BoomLift::bodies`].
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, DOF>, qd: &SVector<D, DOF>) -> D {
        kinematics::kinetic_energy(self, t, q, qd)
    }

    /// Gravity, SD1 `½ k u²`, levelling `½ k_φ φ²` and the oil column
    /// `½ k_h (s(θ) − s_cmd(t))²` (rheonomic).
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, DOF>) -> D {
        self.potential_with_command(q, self.commanded_length(t))
    }

    /// `½ d u̇² + ½ c_φ φ̇² + ½ c_h (ṡ − ṡ_cmd(t))²`.
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, DOF>, qd: &SVector<D, DOF>) -> D {
        let p = &self.p;
        let (_, ds) = self.cylinder_length(q[0]);
        let rel = ds * qd[0] - self.commanded_velocity(t);
        let column = if self.oil_column {
            p.cylinder.damping
        } else {
            0.0
        };
        (qd[1] * qd[1] * p.telescope.damping
            + qd[2] * qd[2] * p.levelling.damping
            + rel * rel * column)
            * 0.5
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
