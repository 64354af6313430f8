//! The boom lift with an ideal (incompressible) luffing cylinder: eq. (9), `ṡ = q_HM1/A_c`, is
//! imposed exactly, so the stroke is a known function of time,
//!
//! ```text
//! s(t) = s(θ₀) + (1/A_c) ∫₀ᵗ q_HM1 dτ,
//! ```
//!
//! and the luffing angle is prescribed: `θ(t)` solves `s(θ) = s(t)`. The coordinate θ leaves
//! the model; the remaining ones are `q = (u, φ)` (SD1, platform tilt), and the kinetic and
//! potential energies depend on `t` explicitly through θ(t) (a rheonomic system). The body
//! positions are those of [`BoomLift::bodies`] at `(θ(t), u, φ)`; the crate's structured path
//! ([`kinematics`]) differentiates them along the motion `(1, q̇)` in `(t, q)`, which gives the
//! terms of θ̇(t) and θ̈(t) exactly.
//!
//! The cylinder force is the reaction of the prescribed coordinate: Lagrange's equation of θ of
//! the full mechanics (without the oil column), evaluated along the motion,
//! `F·s'(θ) = [M q̈ + h + ∂Φ/∂q̇ + ∂U/∂q − Q]_θ`. The compliant model ([`BoomLift`]) tends to this
//! one as the oil column's stiffness grows (`tests/boom_lift_prescribed.rs`).
//!
//! ```
//! use lagrangian::models::boom_lift::{BoomLiftParams, PrescribedBoomLift};
//! let lift = PrescribedBoomLift::new(BoomLiftParams::jlg_660sj())?;
//! // At t = 0 the boom is at its start angle and already turns at ṡ(0)/s'(θ₀).
//! let [th, thd, _] = lift.luffing(0.0);
//! assert!(th.abs() < 1e-12 && thd > 0.0);
//! # Ok::<(), lagrangian::Error>(())
//! ```

use super::params::PrescribedStart;
use super::{BoomLift, BoomLiftParams, BoomLiftSample, DOF, KINETIC};
use crate::kinematics::{self, Kinematics};
use crate::models::drives::Profile;
use crate::{DualScalar, Dynamics, EquationsOfMotion, Error, Lagrangian};
use nalgebra::SVector;
use num_dual::Dual2_64;

/// Number of coordinates of the prescribed model: `q = (u, φ)`.
pub const PRESCRIBED_DOF: usize = 2;

/// The boom lift with the luffing angle prescribed by an incompressible cylinder.
#[derive(Debug, Clone)]
pub struct PrescribedBoomLift {
    /// The full machine without the oil column: the bodies, gravity, SD1 and levelling.
    mech: BoomLift,
    /// The full machine with its oil column: its static state is the start.
    column: BoomLift,
    flow: Profile,
    /// ∫ flow dt up to t = 0 \[m³\].
    volume_at_zero: f64,
    /// s(θ₀) \[m\].
    s0: f64,
}

impl PrescribedBoomLift {
    /// Builds the model: the static state at `scenario.boom_angle_start` is that of
    /// [`BoomLift::new`] (SD1 and levelling do not depend on the oil column).
    ///
    /// # Errors
    /// As [`BoomLift::new`].
    pub fn new(params: BoomLiftParams) -> Result<Self, Error> {
        let column = BoomLift::new(params)?;
        let flow = Profile::new(&column.params().flow_points())?;
        let volume_at_zero = flow.integral(0.0);
        let s0 = column.static_state().cylinder_length;
        Ok(Self {
            mech: column.without_oil_column(),
            column,
            flow,
            volume_at_zero,
            s0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &BoomLiftParams {
        self.column.params()
    }

    /// The compliant model of the same machine (static state, reactions at rest, modes).
    pub fn column_model(&self) -> &BoomLift {
        &self.column
    }

    /// The prescribed stroke `s(t) = s(θ₀) + (1/A_c)∫₀ᵗ q_HM1 dτ` \[m\], generic over the scalar.
    pub fn stroke<D: DualScalar>(&self, t: D) -> D {
        (self.flow.integral_dual(t) - self.volume_at_zero) / self.params().cylinder.area + self.s0
    }

    /// The luffing angle θ(t) with `s(θ) = s(t)`, generic over the scalar: Newton in `f64` to
    /// convergence, then three Newton steps in `D`, each of which doubles the number of exact
    /// derivatives (so up to the seventh order in `t` is exact).
    pub fn angle<D: DualScalar>(&self, t: D) -> D {
        let target = self.stroke(t);
        let target_re = target.re();
        let mut th = self.params().scenario.boom_angle_start;
        for _ in 0..50 {
            let (s, ds) = self.mech.cylinder_length(th);
            let step = (s - target_re) / ds;
            th -= step;
            if step.abs() < 1e-15 * (1.0 + th.abs()) {
                break;
            }
        }
        let mut thd = D::from(th);
        for _ in 0..3 {
            let (s, ds) = self.mech.cylinder_length(thd);
            thd -= (s - target) / ds;
        }
        thd
    }

    /// `[θ, θ̇, θ̈]` at time `t` (exact, from a second-order dual number in `t`; its `v2` is the
    /// second derivative).
    pub fn luffing(&self, t: f64) -> [f64; 3] {
        let th = self.angle(Dual2_64::new(t, 1.0, 0.0));
        [th.re, th.v1, th.v2]
    }

    /// The full coordinates `(θ(t), u, φ)` for the reduced `q = (u, φ)`.
    fn full_q<D: DualScalar>(&self, t: D, q: &SVector<D, PRESCRIBED_DOF>) -> SVector<D, DOF> {
        SVector::from([self.angle(t), q[0], q[1]])
    }

    /// The initial state `(q, q̇)`: SD1 and platform at their static values at θ₀, and the
    /// velocities of [`PrescribedStart`] (`scenario.start`).
    pub fn initial_state(&self) -> (SVector<f64, PRESCRIBED_DOF>, SVector<f64, PRESCRIBED_DOF>) {
        let st = self.column.static_state();
        let q = SVector::from([st.q[1], st.q[2]]);
        let mut qd = SVector::zeros();
        if self.params().scenario.start == PrescribedStart::SprungMassAtRest {
            // The sprung bodies' absolute velocity along SD1's direction is zero: u̇ cancels the
            // part of it that the boom's rotation gives at the tip pin R2.
            let [th, thd, _] = self.luffing(0.0);
            let q3 = SVector::from([th, q[0], q[1]]);
            let tip = self.mech.tip_pin(&SVector::from([
                num_dual::Dual64::new(th, 1.0),
                num_dual::Dual64::from_re(q[0]),
                num_dual::Dual64::from_re(q[1]),
            ]));
            let dir = self.mech.sd1_direction(q3[0]);
            let v_tip_along = (tip[0].eps * dir[0] + tip[1].eps * dir[1]) * thd;
            qd[0] = -v_tip_along;
        }
        (q, qd)
    }

    /// Every output at one state of the reduced model, as [`BoomLift::sample_at`] of the full
    /// coordinates, with the cylinder force from θ's equation (the reaction of the prescribed
    /// coordinate).
    ///
    /// # Errors
    /// As [`Dynamics::accelerations`].
    pub fn sample(
        &self,
        t: f64,
        q: &SVector<f64, PRESCRIBED_DOF>,
        qd: &SVector<f64, PRESCRIBED_DOF>,
    ) -> Result<BoomLiftSample, Error> {
        let qdd = Dynamics::accelerations(self, t, q, qd)?;
        let [th, thd, thdd] = self.luffing(t);
        let q3 = SVector::from([th, q[0], q[1]]);
        let qd3 = SVector::from([thd, qd[0], qd[1]]);
        let qdd3 = SVector::from([thdd, qdd[0], qdd[1]]);
        let force = self.cylinder_force(t, &q3, &qd3, &qdd3);
        Ok(self
            .column
            .sample_with_cylinder_force(t, &q3, &qd3, &qdd3, force))
    }

    /// The cylinder force pushing the pins apart \[N\] at a full state with its accelerations:
    /// θ's residual of the full mechanics without the oil column, divided by `s'(θ)`.
    pub fn cylinder_force(
        &self,
        t: f64,
        q: &SVector<f64, DOF>,
        qd: &SVector<f64, DOF>,
        qdd: &SVector<f64, DOF>,
    ) -> f64 {
        let eq = self.mech.equations_of_motion(t, q, qd);
        let lhs = eq.mass_matrix * qdd
            + eq.velocity_terms
            + eq.dissipation_forces
            + eq.potential_gradient
            - eq.generalized_forces;
        let (_, ds) = self.mech.cylinder_length(q[0]);
        lhs[0] / ds
    }
}

impl Kinematics<PRESCRIBED_DOF, KINETIC> for PrescribedBoomLift {
    fn weights(&self) -> SVector<f64, KINETIC> {
        self.mech.weights()
    }

    fn coordinates<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, PRESCRIBED_DOF>,
    ) -> SVector<D, KINETIC> {
        self.mech.coordinates(t, &self.full_q(t, q))
    }

    fn potential_energy_from_coordinates<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, PRESCRIBED_DOF>,
        y: &SVector<D, KINETIC>,
    ) -> Option<D> {
        self.mech
            .potential_energy_from_coordinates(t, &self.full_q(t, q), y)
    }
}

impl Lagrangian<PRESCRIBED_DOF> for PrescribedBoomLift {
    /// `T(t, q, q̇)` of the ten bodies at `(θ(t), u, φ)`.
    fn kinetic_energy<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, PRESCRIBED_DOF>,
        qd: &SVector<D, PRESCRIBED_DOF>,
    ) -> D {
        kinematics::kinetic_energy(self, t, q, qd)
    }

    /// Gravity (through θ(t), rheonomic), SD1 and levelling.
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, PRESCRIBED_DOF>) -> D {
        self.mech.potential_energy(t, &self.full_q(t, q))
    }

    /// `½ d u̇² + ½ c_φ φ̇²`.
    fn dissipation<D: DualScalar>(
        &self,
        _t: D,
        _q: &SVector<D, PRESCRIBED_DOF>,
        qd: &SVector<D, PRESCRIBED_DOF>,
    ) -> D {
        let p = self.params();
        (qd[0] * qd[0] * p.telescope.damping + qd[1] * qd[1] * p.levelling.damping) * 0.5
    }

    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, PRESCRIBED_DOF>,
        qd: &SVector<S, PRESCRIBED_DOF>,
    ) -> EquationsOfMotion<PRESCRIBED_DOF, S> {
        kinematics::equations_of_motion(self, t, q, qd)
    }
}
