//! Property tests of energy conservation, power balance and structure for generic test systems
//! (issue 6, items 1–3 and 5).
//!
//! The systems, each written once generic over the scalar and offering a conservative variant
//! (drives, brakes and dissipation off) and a damped, driven one:
//!
//! * [`DoublePendulum`]: planar, two point masses; `T` written by hand (generic AD path).
//! * [`SphericalPendulum`]: `q = (θ, φ)`; `T` by hand; invariant under rotation about the
//!   vertical.
//! * [`DrivenPivot`]: a pendulum whose pivot moves on a prescribed path (rheonomic `T` *and*
//!   `U`), built with `lagrangian::kinematics`. Its conservative variant has the pivot in
//!   uniform motion: Jacobi's energy `h = q̇·p − T + U`, not `T + U`, is then conserved.
//! * [`SlewingCrane`]: a slewing superstructure (rotor) with a jib-tip mass and a load hanging
//!   on a rope with two swing angles, `q = (φ, θ₁, θ₂)`, built with `lagrangian::kinematics` —
//!   the structure of the pile-press crane. Invariant under a constant shift of the slewing
//!   angle.
//!
//! Every property runs through a [`TestRunner`] so that the worst figure over all cases is
//! printed at the end (`cargo test --test suite properties:: -- --nocapture`); `docs/testing.md` quotes
//! those figures. Failing seeds are persisted in `proptest-regressions/properties.txt`.

#[path = "support/figure_runner.rs"]
mod figure_runner;
#[path = "support/seeds.rs"]
mod seeds;
use figure_runner::run;
#[path = "support/work_energy.rs"]
mod work_energy;
use lagrangian::integrate::{
    second_order_state, Dopri5, Options, Problem, Rk4, SecondOrder, Solution, Solver, StopReason,
};
use lagrangian::kinematics::{self, Kinematics};
use lagrangian::models::drives::Profile;
use lagrangian::nalgebra::{vector, SVector};
use lagrangian::num_dual::{Dual64, DualNum, HyperDual64};
use lagrangian::{DualScalar, Dynamics, EquationsOfMotion, Lagrangian};
use proptest::prelude::*;
use proptest::test_runner::{FileFailurePersistence, TestCaseError};
use work_energy::{col, work_energy_balance, GAUSS5};

// ---------------------------------------------------------------------------------------------
// Test harness: a proptest runner that reports the worst figure seen.
// ---------------------------------------------------------------------------------------------

/// Cheap pointwise properties: proptest's default number of cases (256, or `PROPTEST_CASES`).
fn pointwise() -> ProptestConfig {
    with_persistence(ProptestConfig::default())
}

/// Whole-trajectory properties (a 20 s run at rtol 1e-10 per case): as many cases as the
/// pointwise ones — a run of these small systems takes a few milliseconds, so the default 256
/// cost about a second per property. Kept as its own function so that the count can be cut
/// in one place if a costlier system is added.
fn trajectories() -> ProptestConfig {
    pointwise()
}

fn with_persistence(config: ProptestConfig) -> ProptestConfig {
    ProptestConfig {
        // Some properties reject inadmissible draws (`prop_assume!`); allow as many rejects as
        // four times the cases, so that a long soak is not cut short by the default of 1024.
        max_global_rejects: config.cases.saturating_mul(4).max(1024),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/properties.txt",
        ))),
        source_file: Some(file!()),
        ..config
    }
}

// ---------------------------------------------------------------------------------------------
// The test systems.
// ---------------------------------------------------------------------------------------------

/// Standard gravity [m/s²].
const G: f64 = 9.81;

/// A planar double pendulum: point masses `m1`, `m2` on massless rods `l1`, `l2`, angles from the
/// downward vertical. `U ≥ 0` (zero hanging at rest), so `T + U` is a natural energy scale.
///
/// Non-conservative parts (off in [`DoublePendulum::conservative`]): viscous joint damping
/// `Φ = ½c₁q̇₁² + ½c₂(q̇₂ − q̇₁)²`, a drive torque on joint 1 from a [`Profile`], and a smoothed
/// Coulomb brake on joint 2, `τ = −b(t)·tanh((q̇₂ − q̇₁)/v_b)`, with the brake level `b(t)` a
/// [`Profile`] too.
#[derive(Debug, Clone)]
struct DoublePendulum {
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
    c1: f64,
    c2: f64,
    drive: Option<Profile>,
    brake: Option<Profile>,
    v_brake: f64,
}

impl DoublePendulum {
    fn conservative(m1: f64, m2: f64, l1: f64, l2: f64) -> Self {
        DoublePendulum {
            m1,
            m2,
            l1,
            l2,
            c1: 0.0,
            c2: 0.0,
            drive: None,
            brake: None,
            v_brake: 0.1,
        }
    }
}

impl Lagrangian<2> for DoublePendulum {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        let v1sq = qd[0] * qd[0] * (self.l1 * self.l1);
        let v2sq = v1sq
            + qd[1] * qd[1] * (self.l2 * self.l2)
            + qd[0] * qd[1] * (q[0] - q[1]).cos() * (2.0 * self.l1 * self.l2);
        v1sq * (0.5 * self.m1) + v2sq * (0.5 * self.m2)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
        let one = D::one();
        ((one - q[0].cos()) * ((self.m1 + self.m2) * self.l1)
            + (one - q[1].cos()) * (self.m2 * self.l2))
            * G
    }
    fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        let rel = qd[1] - qd[0];
        qd[0] * qd[0] * (0.5 * self.c1) + rel * rel * (0.5 * self.c2)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        _q: &SVector<D, 2>,
        qd: &SVector<D, 2>,
    ) -> SVector<D, 2> {
        let drive = self.drive.as_ref().map_or(D::zero(), |p| p.value_dual(t));
        let brake = self.brake.as_ref().map_or(D::zero(), |p| {
            p.value_dual(t) * ((qd[1] - qd[0]) / self.v_brake).tanh()
        });
        // The brake torque acts between the links: +τ on link 1, −τ on link 2.
        vector![drive + brake, -brake]
    }
}

/// A spherical pendulum, `q = (θ, φ)`: polar angle from the downward vertical and azimuth.
/// `T = ½ml²(θ̇² + sin²θ φ̇²)` (singular at θ = 0, admissible for θ ∈ (0, π)),
/// `U = mgl(1 − cos θ)`. Damped variant: air drag on the bob, `Φ = ½c|v|²`, and a torque about
/// the vertical from a [`Profile`].
#[derive(Debug, Clone)]
struct SphericalPendulum {
    m: f64,
    l: f64,
    c: f64,
    torque: Option<Profile>,
}

impl Lagrangian<2> for SphericalPendulum {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        let s = q[0].sin();
        (qd[0] * qd[0] + s * s * qd[1] * qd[1]) * (0.5 * self.m * self.l * self.l)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
        (D::one() - q[0].cos()) * (self.m * G * self.l)
    }
    fn dissipation<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        let s = q[0].sin();
        (qd[0] * qd[0] + s * s * qd[1] * qd[1]) * (0.5 * self.c * self.l * self.l)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        _q: &SVector<D, 2>,
        _qd: &SVector<D, 2>,
    ) -> SVector<D, 2> {
        vector![
            D::zero(),
            self.torque.as_ref().map_or(D::zero(), |p| p.value_dual(t))
        ]
    }
}

/// A pendulum (mass `m`, length `l`) whose pivot follows `x_p = v₀t + a sin ωt`,
/// `y_p = b sin ωt`: rheonomic kinetic *and* potential energy (`U = m g y_bob`, and the pivot
/// height moves). Built with [`kinematics`]. Damped variant: joint damping `Φ = ½cθ̇²` and a
/// smoothed Coulomb brake `Q = −β tanh(θ̇/v_b)`.
///
/// With `a = b = 0` the pivot moves uniformly and `∂L/∂t = 0`: Jacobi's energy
/// `h = ½ml²θ̇² − ½mv₀² + U` is conserved although `T + U` is not.
#[derive(Debug, Clone)]
struct DrivenPivot {
    m: f64,
    l: f64,
    v0: f64,
    a: f64,
    b: f64,
    w: f64,
    c: f64,
    brake: f64,
}

impl DrivenPivot {
    fn pivot<D: DualScalar>(&self, t: D) -> (D, D) {
        let s = (t * self.w).sin();
        (t * self.v0 + s * self.a, s * self.b)
    }
}

impl Kinematics<1, 2> for DrivenPivot {
    fn weights(&self) -> SVector<f64, 2> {
        vector![self.m, self.m]
    }
    fn coordinates<D: DualScalar>(&self, t: D, q: &SVector<D, 1>) -> SVector<D, 2> {
        let (xp, yp) = self.pivot(t);
        vector![xp + q[0].sin() * self.l, yp - q[0].cos() * self.l]
    }
}

impl Lagrangian<1> for DrivenPivot {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
        kinematics::kinetic_energy(self, t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 1>) -> D {
        // Zero with the pivot at its mean height and the bob hanging.
        (self.coordinates(t, q)[1] + self.l) * (self.m * G)
    }
    fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
        qd[0] * qd[0] * (0.5 * self.c)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        _t: D,
        _q: &SVector<D, 1>,
        qd: &SVector<D, 1>,
    ) -> SVector<D, 1> {
        vector![-(qd[0] / 0.05).tanh() * self.brake]
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, 1>,
        qd: &SVector<S, 1>,
    ) -> EquationsOfMotion<1, S> {
        kinematics::equations_of_motion(self, t, q, qd)
    }
}

/// A slewing crane: superstructure (moment of inertia `j` about the vertical, slewing angle φ),
/// jib-tip mass `m_tip` at radius `r` and height `h`, load `m_load` on a rope of length `l` with
/// swing angles θ₁ (in the jib plane) and θ₂ (across it). `q = (φ, θ₁, θ₂)`; 7 kinetic
/// coordinates (the rotor angle and two mass points). `U` does not depend on φ.
///
/// Damped, driven variant: `Φ = ½c_φφ̇² + ½c_s(θ̇₁² + θ̇₂²)`, a slewing torque from a
/// [`Profile`] and a smoothed slewing brake `−b(t)·tanh(φ̇/0.02)`.
#[derive(Debug, Clone)]
struct SlewingCrane {
    j: f64,
    m_tip: f64,
    r: f64,
    h: f64,
    m_load: f64,
    l: f64,
    c_slew: f64,
    c_swing: f64,
    drive: Option<Profile>,
    brake: Option<Profile>,
}

impl SlewingCrane {
    fn conservative(j: f64, m_load: f64, l: f64) -> Self {
        SlewingCrane {
            j,
            m_tip: 800.0,
            r: 6.0,
            h: 9.0,
            m_load,
            l,
            c_slew: 0.0,
            c_swing: 0.0,
            drive: None,
            brake: None,
        }
    }
}

impl Kinematics<3, 7> for SlewingCrane {
    fn weights(&self) -> SVector<f64, 7> {
        let (mt, ml) = (self.m_tip, self.m_load);
        SVector::<f64, 7>::from([self.j, mt, mt, mt, ml, ml, ml])
    }
    fn coordinates<D: DualScalar>(&self, _t: D, q: &SVector<D, 3>) -> SVector<D, 7> {
        let (s, c) = (q[0].sin(), q[0].cos());
        let (s1, c1) = (q[1].sin(), q[1].cos());
        let (s2, c2) = (q[2].sin(), q[2].cos());
        let tip = [c * self.r, s * self.r, D::from(self.h)];
        // Rope direction: radial sin θ₁, tangential cos θ₁ sin θ₂, down cos θ₁ cos θ₂.
        let (rad, tan) = (s1 * self.l, c1 * s2 * self.l);
        let load = [
            tip[0] + c * rad - s * tan,
            tip[1] + s * rad + c * tan,
            tip[2] - c1 * c2 * self.l,
        ];
        SVector::<D, 7>::from([q[0], tip[0], tip[1], tip[2], load[0], load[1], load[2]])
    }
}

impl Lagrangian<3> for SlewingCrane {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 3>, qd: &SVector<D, 3>) -> D {
        kinematics::kinetic_energy(self, t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 3>) -> D {
        (D::one() - q[1].cos() * q[2].cos()) * (self.m_load * G * self.l)
    }
    fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 3>, qd: &SVector<D, 3>) -> D {
        qd[0] * qd[0] * (0.5 * self.c_slew) + (qd[1] * qd[1] + qd[2] * qd[2]) * (0.5 * self.c_swing)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        _q: &SVector<D, 3>,
        qd: &SVector<D, 3>,
    ) -> SVector<D, 3> {
        let drive = self.drive.as_ref().map_or(D::zero(), |p| p.value_dual(t));
        let brake = self
            .brake
            .as_ref()
            .map_or(D::zero(), |p| p.value_dual(t) * (qd[0] / 0.02).tanh());
        vector![drive - brake, D::zero(), D::zero()]
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, 3>,
        qd: &SVector<S, 3>,
    ) -> EquationsOfMotion<3, S> {
        kinematics::equations_of_motion(self, t, q, qd)
    }
}

// ---------------------------------------------------------------------------------------------
// Random admissible states and parameters.
// ---------------------------------------------------------------------------------------------

/// Rods of 1–2.5 m: linearised periods from about 1.2 s up, the time scale of the machines'
/// load swing. (The energy drift of an error-controlled run grows with the number of
/// oscillations in the span; with 0.5 m rods, ~35 fast-mode periods in 20 s, it reached 2.5e-8.)
fn double_pendulum_params() -> impl Strategy<Value = DoublePendulum> {
    (0.5..3.0_f64, 0.5..3.0_f64, 1.0..2.5_f64, 1.0..2.5_f64)
        .prop_map(|(m1, m2, l1, l2)| DoublePendulum::conservative(m1, m2, l1, l2))
}

/// Angles anywhere on the circle (a double pendulum has no singular configuration), rates up
/// to a few rad/s.
fn double_pendulum_state() -> impl Strategy<Value = (SVector<f64, 2>, SVector<f64, 2>)> {
    (-3.0..3.0_f64, -3.0..3.0_f64, -3.0..3.0_f64, -3.0..3.0_f64)
        .prop_map(|(a, b, c, d)| (vector![a, b], vector![c, d]))
}

/// θ away from the poles, a non-zero azimuthal rate: the angular momentum about the vertical
/// then keeps the trajectory away from θ = 0, where the coordinates are singular.
fn spherical_state() -> impl Strategy<Value = (SVector<f64, 2>, SVector<f64, 2>)> {
    (
        0.6..2.5_f64,
        -3.0..3.0_f64,
        -1.0..1.0_f64,
        2.0..4.0_f64,
        any::<bool>(),
    )
        .prop_map(|(th, ph, thd, phd, neg)| {
            (vector![th, ph], vector![thd, if neg { -phd } else { phd }])
        })
}

fn crane_params() -> impl Strategy<Value = SlewingCrane> {
    (2e4..2e5_f64, 200.0..3000.0_f64, 3.0..12.0_f64)
        .prop_map(|(j, m, l)| SlewingCrane::conservative(j, m, l))
}

/// Swing angles below 70° (the rope stays below the jib), any slewing angle, slewing rates up
/// to 0.5 rad/s and swing rates up to 0.6 rad/s.
fn crane_state() -> impl Strategy<Value = (SVector<f64, 3>, SVector<f64, 3>)> {
    (
        (-3.0..3.0_f64, -1.2..1.2_f64, -1.2..1.2_f64),
        (-0.5..0.5_f64, -0.6..0.6_f64, -0.6..0.6_f64),
    )
        .prop_map(|((a, b, c), (d, e, f))| (vector![a, b, c], vector![d, e, f]))
}

fn pivot_params() -> impl Strategy<Value = DrivenPivot> {
    (
        0.5..3.0_f64,
        0.8..2.0_f64,
        -1.0..1.0_f64,
        0.0..0.2_f64,
        0.0..0.2_f64,
        1.0..6.0_f64,
    )
        .prop_map(|(m, l, v0, a, b, w)| DrivenPivot {
            m,
            l,
            v0,
            a,
            b,
            w,
            c: 0.0,
            brake: 0.0,
        })
}

/// A drive-and-brake scenario on `[0, 20]` s: torque ramped up, held, ramped down; brake
/// applied after. Returns the profiles and their breakpoints (the stop times).
fn scenario(torque: f64, brake: f64) -> (Profile, Profile, Vec<f64>) {
    let drive = Profile::new(&[
        (0.0, 0.0),
        (1.0, torque),
        (6.0, torque),
        (8.0, -0.5 * torque),
        (10.0, 0.0),
    ])
    .expect("finite increasing points");
    let brake =
        Profile::new(&[(0.0, 0.0), (11.0, 0.0), (11.5, brake)]).expect("finite increasing points");
    let stops: Vec<f64> = drive.breakpoints().chain(brake.breakpoints()).collect();
    (drive, brake, stops)
}

// ---------------------------------------------------------------------------------------------
// Measurements.
// ---------------------------------------------------------------------------------------------

/// The run's largest deviation of Jacobi's energy `h` from its initial value over the accepted
/// steps, divided by the energy scale `max (|T| + |U|)` over the steps.
fn relative_energy_drift<L: Lagrangian<N>, const N: usize>(model: &L, sol: &Solution<N, 2>) -> f64 {
    let e0 = model.energy(sol.t[0], &sol.q(0), &sol.qd(0)).jacobi;
    let (mut drift, mut scale) = (0.0_f64, 0.0_f64);
    for (i, &t) in sol.t.iter().enumerate() {
        let e = model.energy(t, &sol.q(i), &sol.qd(i));
        drift = drift.max((e.jacobi - e0).abs());
        scale = scale.max(e.kinetic.abs() + e.potential.abs());
    }
    drift / scale
}

/// `T + U` at a state, against a floor: with atol = 1e-10 the error control is relative only
/// for components of order 1, so a state of tiny amplitude sees a looser *relative* tolerance
/// (a double pendulum swinging 0.08 rad drifted 2e-8). The conservation properties take states
/// whose energy is at least a tenth of the natural scale (`m g l`, a swing of ≈ 0.45 rad).
fn energetic<L: Lagrangian<N>, const N: usize>(
    model: &L,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    floor: f64,
) -> bool {
    let e = model.energy(0.0, q, qd);
    e.kinetic + e.potential >= floor
}

fn dopri5(tol: f64) -> Dopri5 {
    Dopri5::new(Options::default().rtol(tol).atol(tol)).expect("valid options")
}

/// Drift of a conservative run with Dopri5 at rtol = atol = 1e-10 over 20 s.
fn dopri5_drift<L: Lagrangian<N>, const N: usize>(
    model: &L,
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
) -> Result<f64, TestCaseError> {
    let sol = dopri5(1e-10)
        .solve_lagrangian(model, 0.0, q0, qd0, 20.0)
        .map_err(|f| TestCaseError::fail(format!("run failed: {f}")))?;
    prop_assert_eq!(sol.stop, StopReason::Finished);
    let d = relative_energy_drift(model, &sol);
    prop_assert!(d < 1e-8, "relative energy drift {:e} ≥ 1e-8", d);
    Ok(d)
}

/// Least-squares slope of log(drift) against log(h) for RK4 with the steps `hs` over `t_end`.
///
/// The drift of each run is the RMS of `h(t) − h(0)` over the times `t = j·hs[0]`, which lie
/// on every run's grid when each step divides `hs[0]`, divided by the energy scale: the same
/// samples for every step size, so that the fit sees the error, not where it was sampled.
fn rk4_drift_order<L: Lagrangian<N>, const N: usize>(
    model: &L,
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
    t_end: f64,
    hs: &[f64],
) -> Result<(f64, Vec<f64>), TestCaseError> {
    let mut drifts = Vec::with_capacity(hs.len());
    for &h in hs {
        let sol = Rk4::new(h)
            .expect("valid step")
            .solve_lagrangian(model, 0.0, q0, qd0, t_end)
            .map_err(|f| TestCaseError::fail(format!("RK4 run (h = {h}) failed: {f}")))?;
        let stride = (hs[0] / h).round() as usize;
        let e0 = model.energy(0.0, q0, qd0).jacobi;
        let (mut sum, mut n, mut scale) = (0.0, 0.0, 0.0_f64);
        for i in (0..sol.len()).step_by(stride.max(1)) {
            let e = model.energy(sol.t[i], &sol.q(i), &sol.qd(i));
            sum += (e.jacobi - e0).powi(2);
            n += 1.0;
            scale = scale.max(e.kinetic.abs() + e.potential.abs());
        }
        drifts.push((sum / n).sqrt() / scale);
    }
    let xs: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let ys: Vec<f64> = drifts.iter().map(|d| d.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    Ok((sxy / sxx, drifts))
}

/// The energy scale of a run for its work–energy balance: `max(|T| + |U|)` over its steps.
fn run_energy_scale<L: Lagrangian<N>, const N: usize>(model: &L, sol: &Solution<N, 2>) -> f64 {
    (0..sol.len())
        .map(|i| {
            let e = model.energy(sol.t[i], &sol.q(i), &sol.qd(i));
            e.kinetic.abs() + e.potential.abs()
        })
        .fold(0.0_f64, f64::max)
}

/// `dh/dt` along the motion computed independently of the crate's power balance: Jacobi's
/// energy written out by the caller (`jacobi`), differentiated with a `Dual64` along
/// `(t, q, q̇) + s(1, q̇, q̈)`, and the right-hand side from the caller's own `Q·q̇` and `2Φ`
/// (Φ is quadratic in q̇ in every test system) and `∂L/∂t` from a `Dual64` in `t` alone.
/// Returns the residual divided by the crate's rounding scale.
fn independent_power_residual<L: Lagrangian<N>, const N: usize>(
    model: &L,
    jacobi: impl Fn(Dual64, &SVector<Dual64, N>, &SVector<Dual64, N>) -> Dual64,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<f64, TestCaseError> {
    let qdd = model
        .accelerations(t, q, qd)
        .map_err(|e| TestCaseError::fail(format!("accelerations: {e}")))?;
    let ts = Dual64::new(t, 1.0);
    let qs = SVector::<Dual64, N>::from_fn(|i, _| Dual64::new(q[i], qd[i]));
    let qds = SVector::<Dual64, N>::from_fn(|i, _| Dual64::new(qd[i], qdd[i]));
    let dh_dt = jacobi(ts, &qs, &qds).eps;
    let q_c = q.map(Dual64::from);
    let qd_c = qd.map(Dual64::from);
    let dl_dt = model.kinetic_energy(ts, &q_c, &qd_c).eps - model.potential_energy(ts, &q_c).eps;
    let rhs =
        model.generalized_forces(t, q, qd).dot(qd) - 2.0 * model.dissipation(t, q, qd) - dl_dt;
    let scale = model
        .power_balance_with(t, q, qd, &qdd)
        .scale
        .max(f64::MIN_POSITIVE);
    Ok(((dh_dt - rhs) / scale).abs())
}

/// `uᵀ M v` from the kinetic energy alone: the mixed second derivative of
/// `T(t, q, q̇ + εu + δv)`, by a hyper-dual number, to compare with the crate's mass matrix.
fn bilinear_mass<L: Lagrangian<N>, const N: usize>(
    model: &L,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    u: &SVector<f64, N>,
    v: &SVector<f64, N>,
) -> f64 {
    let qs = q.map(HyperDual64::from);
    let qds = SVector::<HyperDual64, N>::from_fn(|i, _| HyperDual64::new(qd[i], u[i], v[i], 0.0));
    model
        .kinetic_energy(HyperDual64::from(t), &qs, &qds)
        .eps1eps2
}

/// Symmetric positive definite, and equal to the hyper-dual `uᵀMv` both ways round. Returns
/// the relative mismatch.
fn check_mass_matrix<L: Lagrangian<N>, const N: usize>(
    model: &L,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    u: &SVector<f64, N>,
    v: &SVector<f64, N>,
) -> Result<f64, TestCaseError> {
    let m = model.equations_of_motion(t, q, qd).mass_matrix;
    let asym = (m - m.transpose()).amax();
    prop_assert!(asym <= 1e-14 * m.amax(), "asymmetric M: {}", m);
    // Cholesky succeeds only for a positive definite matrix; then λ_min ≥ 1/‖M⁻¹‖_F and
    // λ_max ≤ ‖M‖_F bound the conditioning from the safe side.
    let Some(chol) = m.cholesky() else {
        return Err(TestCaseError::fail(format!("M not positive definite: {m}")));
    };
    let (lo, hi) = (1.0 / chol.inverse().norm(), m.norm());
    prop_assert!(
        lo > 1e-9 * hi,
        "M nearly singular: λ_min ≥ {:e}, λ_max ≤ {:e}",
        lo,
        hi
    );
    let scale = m.norm() * u.norm() * v.norm();
    let e1 = (u.dot(&(m * v)) - bilinear_mass(model, t, q, qd, u, v)).abs() / scale;
    let e2 = (v.dot(&(m * u)) - bilinear_mass(model, t, q, qd, u, v)).abs() / scale;
    prop_assert!(e1.max(e2) < 1e-12, "uᵀMv mismatch {:e}, {:e}", e1, e2);
    Ok(e1.max(e2))
}

fn unit_vectors<const N: usize>() -> impl Strategy<Value = (SVector<f64, N>, SVector<f64, N>)> {
    (
        proptest::collection::vec(-1.0..1.0_f64, N),
        proptest::collection::vec(-1.0..1.0_f64, N),
    )
        .prop_map(|(a, b)| {
            let u = SVector::<f64, N>::from_fn(|i, _| a[i] + if i == 0 { 1.5 } else { 0.0 });
            let v = SVector::<f64, N>::from_fn(|i, _| b[i] + if i == N - 1 { 1.5 } else { 0.0 });
            (u, v)
        })
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = a
        .iter()
        .chain(b)
        .fold(0.0_f64, |m, x| m.max(x.abs()))
        .max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

// ---------------------------------------------------------------------------------------------
// 1. Conservative variants: energy drift.
// ---------------------------------------------------------------------------------------------

#[test]
fn dopri5_conserves_energy_double_pendulum() {
    run(
        "Dopri5 1e-10, 20 s, double pendulum",
        "relative drift",
        trajectories(),
        (double_pendulum_params(), double_pendulum_state()),
        |(p, (q, qd))| {
            prop_assume!(energetic(&p, &q, &qd, 0.1 * (p.m1 + p.m2) * G * p.l1));
            dopri5_drift(&p, &q, &qd)
        },
    );
}

#[test]
fn dopri5_conserves_energy_spherical_pendulum() {
    run(
        "Dopri5 1e-10, 20 s, spherical pendulum",
        "relative drift",
        trajectories(),
        (0.5..3.0_f64, 0.5..2.0_f64, spherical_state()),
        |(m, l, (q, qd))| {
            let p = SphericalPendulum {
                m,
                l,
                c: 0.0,
                torque: None,
            };
            dopri5_drift(&p, &q, &qd)
        },
    );
}

#[test]
fn dopri5_conserves_jacobi_energy_uniformly_moving_pivot() {
    run(
        "Dopri5 1e-10, 20 s, pendulum on a uniformly moving pivot (Jacobi energy)",
        "relative drift",
        trajectories(),
        (pivot_params(), -3.0..3.0_f64, -4.0..4.0_f64),
        |(mut p, th, thd)| {
            p.a = 0.0;
            p.b = 0.0;
            let (q, qd) = (vector![th], vector![thd]);
            // The swing energy (T + U less the pivot's ½ m v₀²).
            let floor = 0.1 * p.m * G * p.l + 0.5 * p.m * p.v0 * p.v0;
            prop_assume!(energetic(&p, &q, &qd, floor));
            dopri5_drift(&p, &q, &qd)
        },
    );
}

#[test]
fn dopri5_conserves_energy_slewing_crane() {
    run(
        "Dopri5 1e-10, 20 s, slewing crane",
        "relative drift",
        trajectories(),
        (crane_params(), crane_state()),
        |(p, (q, qd))| {
            prop_assume!(energetic(&p, &q, &qd, 0.1 * p.m_load * G * p.l));
            dopri5_drift(&p, &q, &qd)
        },
    );
}

/// Span of the RK4 order runs [s]. Short, because RK4's energy error along these oscillations
/// is a bounded O(h⁴) oscillation plus a secular O(h⁵·t) part: over long spans the secular part
/// dominates the coarse steps and the fit reads "4.5" in the pre-asymptotic range.
const RK4_SPAN: f64 = 1.0;
/// The window for the drift of the coarsest step: the finest (≈ 1/4096 of it) then stays above
/// rounding (~1e-15) while the coarsest is in the asymptotic range.
const RK4_DRIFT_WINDOW: (f64, f64) = (1e-10, 1e-8);
/// The largest coarse step tried [s].
const RK4_H_MAX: f64 = 0.02;

/// The RK4 drift order from four runs with h₀, h₀/2, h₀/4, h₀/8 over [`RK4_SPAN`].
///
/// h₀ is calibrated per case, starting from 0.01 s and halving or doubling (up to
/// [`RK4_H_MAX`]), until the coarsest drift lies in [`RK4_DRIFT_WINDOW`]. A state whose drift
/// stays below the window even at the largest step (a nearly linear, slow motion) is rejected:
/// its drift is too close to rounding to measure an order; so is one that reaches only the
/// lowest decade of the window at the largest step (see below). The fitted order must be 4 ± 0.3,
/// and every halving must cut the drift by more than 8.
fn check_rk4_order<L: Lagrangian<N>, const N: usize>(
    model: &L,
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
) -> Result<f64, TestCaseError> {
    let (lo, hi) = RK4_DRIFT_WINDOW;
    let mut h0 = 0.01;
    let mut d0 = f64::NAN;
    for _ in 0..12 {
        d0 = rk4_drift_order(model, q0, qd0, RK4_SPAN, &[h0, h0])?.1[0];
        if d0 > hi {
            h0 *= 0.5;
        } else if d0 < lo && h0 < RK4_H_MAX {
            h0 *= 2.0;
        } else {
            break;
        }
    }
    prop_assume!(d0 >= lo, "drift too small to measure an order");
    // Slow motions: even the largest step leaves the drift within a decade of the window's
    // floor. Their fitted order still carries the fifth-order part (local slopes 4.8 → 4.3
    // over the halvings, e.g. a double pendulum at 3e-10, seed in
    // proptest-regressions/properties.txt) and reaches 4 only near rounding.
    prop_assume!(
        h0 < RK4_H_MAX || d0 >= 10.0 * lo,
        "too slow for the step range"
    );
    let hs: Vec<f64> = (0..4).map(|k| h0 / f64::powi(2.0, k)).collect();
    let (slope, drifts) = rk4_drift_order(model, q0, qd0, RK4_SPAN, &hs)?;
    prop_assert!(
        (slope - 4.0).abs() < 0.3,
        "RK4 drift order {} (h = {:?}, drifts {:?})",
        slope,
        hs,
        drifts
    );
    for w in drifts.windows(2) {
        prop_assert!(
            w[1] < w[0] / 8.0,
            "drift did not fall by 8 on halving h: {:?}",
            drifts
        );
    }
    Ok((slope - 4.0).abs())
}

/// Large-amplitude states of the moving-pivot pendulum (|θ| ≥ 1.5 rad): the RK4 energy error of
/// a *linear* oscillator is O(h⁶) per step (|R(iωh)|² = 1 − (ωh)⁶/72 + …), so its drift falls at
/// fifth order; a small-amplitude pendulum is close to that limit and crosses over to fourth
/// order only at drifts near rounding.
fn pivot_large_amplitude() -> impl Strategy<Value = (f64, f64)> {
    (1.5..3.0_f64, any::<bool>(), -4.0..4.0_f64)
        .prop_map(|(a, neg, thd)| (if neg { -a } else { a }, thd))
}

#[test]
fn rk4_energy_drift_is_fourth_order_double_pendulum() {
    run(
        "RK4 drift order, double pendulum",
        "|order − 4|",
        trajectories(),
        (double_pendulum_params(), double_pendulum_state()),
        |(p, (q, qd))| {
            // Large amplitudes (see `pivot_large_amplitude`): T + U ≥ 0.3·(m₁ + m₂)·g·l₁.
            prop_assume!(energetic(&p, &q, &qd, 0.3 * (p.m1 + p.m2) * G * p.l1));
            check_rk4_order(&p, &q, &qd)
        },
    );
}

#[test]
fn rk4_energy_drift_is_fourth_order_spherical_pendulum() {
    run(
        "RK4 drift order, spherical pendulum",
        "|order − 4|",
        trajectories(),
        (0.5..3.0_f64, 0.5..2.0_f64, spherical_state()),
        |(m, l, (q, qd))| {
            let p = SphericalPendulum {
                m,
                l,
                c: 0.0,
                torque: None,
            };
            check_rk4_order(&p, &q, &qd)
        },
    );
}

#[test]
fn rk4_energy_drift_is_fourth_order_moving_pivot() {
    run(
        "RK4 drift order, uniformly moving pivot",
        "|order − 4|",
        trajectories(),
        (pivot_params(), pivot_large_amplitude()),
        |(mut p, (th, thd))| {
            p.a = 0.0;
            p.b = 0.0;
            check_rk4_order(&p, &vector![th], &vector![thd])
        },
    );
}

#[test]
fn rk4_energy_drift_is_fourth_order_slewing_crane() {
    run(
        "RK4 drift order, slewing crane",
        "|order − 4|",
        trajectories(),
        (crane_params(), crane_state(), 0.6..1.2_f64, any::<bool>()),
        |(p, (mut q, qd), swing, neg)| {
            // A large in-plane swing (see `pivot_large_amplitude`): |θ₁| ≥ 0.6 rad.
            q[1] = if neg { -swing } else { swing };
            check_rk4_order(&p, &q, &qd)
        },
    );
}

// ---------------------------------------------------------------------------------------------
// 2. Power balance of the damped, driven variants.
// ---------------------------------------------------------------------------------------------

fn damped_double_pendulum() -> impl Strategy<Value = DoublePendulum> {
    (
        double_pendulum_params(),
        0.0..2.0_f64,
        0.0..2.0_f64,
        -20.0..20.0_f64,
        0.0..5.0_f64,
    )
        .prop_map(|(mut p, c1, c2, torque, brake)| {
            let (drive, brake, _) = scenario(torque, brake);
            p.c1 = c1;
            p.c2 = c2;
            p.drive = Some(drive);
            p.brake = Some(brake);
            p
        })
}

fn damped_spherical() -> impl Strategy<Value = SphericalPendulum> {
    (0.5..3.0_f64, 0.5..2.0_f64, 0.0..1.0_f64, -5.0..5.0_f64).prop_map(|(m, l, c, torque)| {
        let (drive, _, _) = scenario(torque, 0.0);
        SphericalPendulum {
            m,
            l,
            c,
            torque: Some(drive),
        }
    })
}

fn damped_pivot() -> impl Strategy<Value = DrivenPivot> {
    (pivot_params(), 0.0..1.0_f64, 0.0..2.0_f64).prop_map(|(mut p, c, brake)| {
        p.c = c;
        p.brake = brake;
        p
    })
}

/// Slewing torque and brake in proportion to the superstructure's inertia (angular
/// accelerations up to 0.05 rad/s², slewing rates of a few tenths of rad/s as on the machines;
/// a torque that slews the jib at 10 rad/s throws the load out to the horizontal, where the
/// swing angles are singular).
fn damped_crane() -> impl Strategy<Value = SlewingCrane> {
    (
        crane_params(),
        0.0..0.2_f64,
        0.0..2e3_f64,
        -0.05..0.05_f64,
        0.0..0.1_f64,
    )
        .prop_map(|(mut p, cs, cw, alpha, beta)| {
            let (drive, brake, _) = scenario(alpha * p.j, beta * p.j);
            p.c_slew = cs * p.j;
            p.c_swing = cw;
            p.drive = Some(drive);
            p.brake = Some(brake);
            p
        })
}

/// Jacobi's energy of a scleronomic system (T homogeneous quadratic in q̇): `T + U`.
fn scleronomic_jacobi<L: Lagrangian<N>, const N: usize>(
    model: &L,
) -> impl Fn(Dual64, &SVector<Dual64, N>, &SVector<Dual64, N>) -> Dual64 + '_ {
    move |t, q, qd| model.kinetic_energy(t, q, qd) + model.potential_energy(t, q)
}

/// Jacobi's energy of the moving-pivot pendulum written out: `T₂ − T₀ + U` with
/// `T₂ = ½ml²θ̇²` and `T₀ = ½m|v_p|²`.
fn pivot_jacobi(
    p: &DrivenPivot,
) -> impl Fn(Dual64, &SVector<Dual64, 1>, &SVector<Dual64, 1>) -> Dual64 + '_ {
    move |t, q, qd| {
        let c = (t * p.w).cos() * p.w;
        let (vx, vy) = (c * p.a + p.v0, c * p.b);
        qd[0] * qd[0] * (0.5 * p.m * p.l * p.l) - (vx * vx + vy * vy) * (0.5 * p.m)
            + p.potential_energy(t, q)
    }
}

/// Both checks at one state: the crate's `power_balance` (its own dual pass for `dh/dt`) and
/// the independent one above. Returns the worse relative residual.
fn check_power_balance<L: Lagrangian<N>, const N: usize>(
    model: &L,
    jacobi: impl Fn(Dual64, &SVector<Dual64, N>, &SVector<Dual64, N>) -> Dual64,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<f64, TestCaseError> {
    let pb = model
        .power_balance(t, q, qd)
        .map_err(|e| TestCaseError::fail(format!("power balance: {e}")))?;
    let crate_res = pb.relative_residual().abs();
    let indep = independent_power_residual(model, jacobi, t, q, qd)?;
    prop_assert!(
        crate_res < 1e-9,
        "crate power-balance residual {:e}",
        crate_res
    );
    prop_assert!(
        indep < 1e-9,
        "independent power-balance residual {:e}",
        indep
    );
    Ok(crate_res.max(indep))
}

#[test]
fn power_balance_double_pendulum() {
    run(
        "power balance, damped driven double pendulum",
        "relative residual",
        pointwise(),
        (
            damped_double_pendulum(),
            double_pendulum_state(),
            0.0..20.0_f64,
        ),
        |(p, (q, qd), t)| check_power_balance(&p, scleronomic_jacobi(&p), t, &q, &qd),
    );
}

#[test]
fn power_balance_spherical_pendulum() {
    run(
        "power balance, damped driven spherical pendulum",
        "relative residual",
        pointwise(),
        (damped_spherical(), spherical_state(), 0.0..20.0_f64),
        |(p, (q, qd), t)| check_power_balance(&p, scleronomic_jacobi(&p), t, &q, &qd),
    );
}

#[test]
fn power_balance_driven_pivot() {
    run(
        "power balance, damped pendulum on a driven pivot (rheonomic T and U)",
        "relative residual",
        pointwise(),
        (damped_pivot(), -3.0..3.0_f64, -4.0..4.0_f64, 0.0..20.0_f64),
        |(p, th, thd, t)| check_power_balance(&p, pivot_jacobi(&p), t, &vector![th], &vector![thd]),
    );
}

#[test]
fn power_balance_slewing_crane() {
    run(
        "power balance, damped driven slewing crane",
        "relative residual",
        pointwise(),
        (damped_crane(), crane_state(), 0.0..20.0_f64),
        |(p, (q, qd), t)| check_power_balance(&p, scleronomic_jacobi(&p), t, &q, &qd),
    );
}

/// A whole scenario run (drive ramped up, held, reversed, off; brake applied at 11 s) with
/// Dopri5 at rtol = atol = `tol`, the profile breakpoints as stop times: the work of the drives
/// and brakes minus the dissipated energy must equal the change of Jacobi's energy.
fn check_work_energy<L: Lagrangian<N>, const N: usize>(
    model: &L,
    q0: &SVector<f64, N>,
    qd0: &SVector<f64, N>,
    stops: &[f64],
    tol: f64,
    bound: f64,
) -> Result<f64, TestCaseError> {
    let problem = Problem::new(0.0, second_order_state(q0, qd0), 20.0)
        .and_then(|p| p.with_stop_times(stops))
        .map_err(|e| TestCaseError::fail(format!("problem: {e}")))?
        .dense_output(true);
    let sol = dopri5(tol)
        .solve(&SecondOrder::new(model), &problem)
        .map_err(|f| TestCaseError::fail(format!("run failed: {f}")))?;
    prop_assert_eq!(sol.stop, StopReason::Finished);
    let (res, drive, dissipated, _) =
        work_energy_balance(model, &sol, run_energy_scale(model, &sol))?;
    prop_assert!(dissipated >= 0.0, "negative dissipation {}", dissipated);
    prop_assert!(
        res.abs() < bound,
        "work–energy residual {:e} (drive and brake work {:e} J, dissipated {:e} J)",
        res,
        drive,
        dissipated
    );
    Ok(res.abs())
}

#[test]
fn work_energy_balance_double_pendulum() {
    run(
        "work-energy balance over a 20 s scenario, double pendulum, Dopri5 1e-10",
        "relative residual",
        trajectories(),
        (damped_double_pendulum(), double_pendulum_state()),
        |(p, (q, qd))| {
            let stops = scenario(0.0, 0.0).2;
            check_work_energy(&p, &q, &qd, &stops, 1e-10, WORK_BOUND)
        },
    );
}

#[test]
fn work_energy_balance_spherical_pendulum() {
    run(
        "work-energy balance over a 20 s scenario, spherical pendulum, Dopri5 1e-10",
        "relative residual",
        trajectories(),
        (damped_spherical(), spherical_state()),
        |(p, (q, qd))| {
            let stops = scenario(0.0, 0.0).2;
            check_work_energy(&p, &q, &qd, &stops, 1e-10, WORK_BOUND)
        },
    );
}

#[test]
fn work_energy_balance_driven_pivot() {
    run(
        "work-energy balance over 20 s, driven pivot, Dopri5 1e-10",
        "relative residual",
        trajectories(),
        (damped_pivot(), -3.0..3.0_f64, -4.0..4.0_f64),
        |(p, th, thd)| check_work_energy(&p, &vector![th], &vector![thd], &[], 1e-10, WORK_BOUND),
    );
}

#[test]
fn work_energy_balance_slewing_crane() {
    run(
        "work-energy balance over a 20 s scenario, slewing crane, Dopri5 1e-10",
        "relative residual",
        trajectories(),
        (damped_crane(), crane_state()),
        |(p, (q, qd))| {
            let stops = scenario(0.0, 0.0).2;
            check_work_energy(&p, &q, &qd, &stops, 1e-10, WORK_BOUND)
        },
    );
}

/// Bound on the relative work–energy residual of a run at rtol = atol = 1e-10.
const WORK_BOUND: f64 = 1e-8;

/// The work–energy residual follows the accuracy of the run (it falls as the tolerance is
/// tightened), and the check is sensitive: the same balance with the brake's work left out
/// misses by orders of magnitude more.
#[test]
fn work_energy_residual_follows_the_tolerance() -> Result<(), Box<dyn std::error::Error>> {
    let (drive, brake, stops) = scenario(8.0, 3.0);
    let mut p = DoublePendulum::conservative(1.5, 1.0, 1.2, 0.8);
    p.c1 = 0.3;
    p.c2 = 0.2;
    p.drive = Some(drive);
    p.brake = Some(brake);
    let (q0, qd0) = (vector![0.8, -0.4], vector![0.0, 1.0]);
    let problem = Problem::new(0.0, second_order_state(&q0, &qd0), 20.0)?
        .with_stop_times(&stops)?
        .dense_output(true);
    let mut residuals = Vec::new();
    for tol in [1e-6, 1e-8, 1e-10] {
        let sol = dopri5(tol).solve(&SecondOrder::new(&p), &problem)?;
        let (res, drive_work, dissipated, scale) =
            work_energy_balance(&p, &sol, run_energy_scale(&p, &sol))
                .map_err(|e| format!("work_energy_balance: {e}"))?;
        eprintln!(
            "[figure] work-energy, double pendulum scenario, tol {tol:e}: residual {res:.3e} \
             (drive+brake work {drive_work:.4} J, dissipated {dissipated:.4} J, {} steps)",
            sol.stats.accepted
        );
        residuals.push(res.abs());
        if tol == 1e-10 {
            // Without the brake: Q·q̇ of the drive alone.
            let brake_work: f64 = {
                let mut w = 0.0;
                for s in sol.t.windows(2) {
                    let (mid, half) = (0.5 * (s[0] + s[1]), 0.5 * (s[1] - s[0]));
                    for &(xi, wi) in &GAUSS5 {
                        let t = mid + half * xi;
                        let x = sol.dense(t)?;
                        let qd = col(&x, 1);
                        let b = p.brake.as_ref().map_or(0.0, |b| b.value(t))
                            * ((qd[1] - qd[0]) / p.v_brake).tanh();
                        w += wi * half * (b * qd[0] - b * qd[1]);
                    }
                }
                w
            };
            // Leaving out the brake or the damping would miss the balance by these amounts:
            // each is at least 10⁶ times the residual in joules.
            let miss = res.abs() * scale;
            eprintln!("[figure] brake work {brake_work:.3e} J, dissipated {dissipated:.3e} J, residual {miss:.1e} J");
            assert!(
                brake_work < 0.0 && -brake_work > 1e6 * miss,
                "brake work {brake_work}"
            );
            assert!(dissipated > 1e6 * miss, "dissipated {dissipated}");
        }
    }
    assert!(
        residuals[2] < residuals[1] && residuals[1] < residuals[0],
        "{residuals:?}"
    );
    assert!(residuals[2] < 1e-8, "{residuals:?}");
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// 3. Structure: symmetric positive definite mass matrices, invariances.
// ---------------------------------------------------------------------------------------------

#[test]
fn mass_matrix_spd_double_pendulum() {
    run(
        "mass matrix SPD and = ∂²T/∂q̇² (hyper-dual), double pendulum",
        "relative mismatch",
        pointwise(),
        (
            double_pendulum_params(),
            double_pendulum_state(),
            unit_vectors::<2>(),
        ),
        |(p, (q, qd), (u, v))| check_mass_matrix(&p, 0.0, &q, &qd, &u, &v),
    );
}

#[test]
fn mass_matrix_spd_spherical_pendulum() {
    run(
        "mass matrix SPD and = ∂²T/∂q̇² (hyper-dual), spherical pendulum",
        "relative mismatch",
        pointwise(),
        (damped_spherical(), spherical_state(), unit_vectors::<2>()),
        |(p, (q, qd), (u, v))| check_mass_matrix(&p, 0.0, &q, &qd, &u, &v),
    );
}

#[test]
fn mass_matrix_spd_driven_pivot() {
    run(
        "mass matrix SPD and = ∂²T/∂q̇² (hyper-dual), driven pivot (kinematics path)",
        "relative mismatch",
        pointwise(),
        (
            damped_pivot(),
            -3.0..3.0_f64,
            -4.0..4.0_f64,
            0.0..20.0_f64,
            unit_vectors::<1>(),
        ),
        |(p, th, thd, t, (u, v))| check_mass_matrix(&p, t, &vector![th], &vector![thd], &u, &v),
    );
}

#[test]
fn mass_matrix_spd_slewing_crane() {
    run(
        "mass matrix SPD and = ∂²T/∂q̇² (hyper-dual), slewing crane (kinematics path)",
        "relative mismatch",
        pointwise(),
        (damped_crane(), crane_state(), unit_vectors::<3>()),
        |(p, (q, qd), (u, v))| check_mass_matrix(&p, 0.0, &q, &qd, &u, &v),
    );
}

/// Relative difference of two acceleration vectors against the size of the forcing terms
/// (`M⁻¹` of the largest force), so that rounding in a large Coriolis term does not fail a
/// near-zero acceleration.
fn accel_diff<L: Lagrangian<N>, const N: usize>(
    model: &L,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    a: &SVector<f64, N>,
    b: &SVector<f64, N>,
) -> f64 {
    let eom = model.equations_of_motion(t, q, qd);
    let force = [
        eom.velocity_terms.amax(),
        eom.dissipation_forces.amax(),
        eom.potential_gradient.amax(),
        eom.generalized_forces.amax(),
    ]
    .iter()
    .fold(0.0_f64, |m, x| m.max(*x));
    let inv = eom
        .mass_matrix
        .cholesky()
        .map_or(f64::INFINITY, |c| c.inverse().amax());
    (a - b).amax() / (force * inv).max(f64::MIN_POSITIVE)
}

fn accelerations<L: Lagrangian<N>, const N: usize>(
    model: &L,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<SVector<f64, N>, TestCaseError> {
    model
        .accelerations(t, q, qd)
        .map_err(|e| TestCaseError::fail(format!("accelerations: {e}")))
}

/// The crane with the drives off is invariant under a constant shift of the slewing angle:
/// `q̈(φ + c, θ₁, θ₂; q̇) = q̈(φ, θ₁, θ₂; q̇)` and the energies are unchanged. Through the
/// kinematics the shift is anything but trivial: it rotates every position by `c`.
#[test]
fn slewing_crane_invariant_under_slew_shift() {
    run(
        "slewing crane, drives off: invariance under φ → φ + c",
        "relative difference",
        pointwise(),
        (
            crane_params(),
            crane_state(),
            -10.0..10.0_f64,
            0.0..20.0_f64,
            0.0..0.2_f64,
        ),
        |(mut p, (q, qd), c, t, damping)| {
            // Damping is allowed (it does not depend on φ either); the drive and brake are off.
            p.c_slew = damping * p.j;
            p.c_swing = damping * 1e4;
            let shifted = q + vector![c, 0.0, 0.0];
            let (a, b) = (
                accelerations(&p, t, &q, &qd)?,
                accelerations(&p, t, &shifted, &qd)?,
            );
            let d = accel_diff(&p, t, &q, &qd, &a, &b);
            prop_assert!(
                d < 1e-12,
                "q̈ changed by {:e} under the slew shift: {} vs {}",
                d,
                a,
                b
            );
            let (e, f) = (p.energy(t, &q, &qd), p.energy(t, &shifted, &qd));
            let de = max_rel(&[e.kinetic, e.potential], &[f.kinetic, f.potential]);
            prop_assert!(de < 1e-12, "energy changed by {:e}", de);
            Ok(d.max(de))
        },
    );
}

/// The same along whole runs: the trajectory from a shifted initial slewing angle is the
/// shifted trajectory (to the accuracy of the runs).
#[test]
fn slewing_crane_trajectory_invariant_under_slew_shift() {
    run(
        "slewing crane, drives off: 20 s trajectories under φ₀ → φ₀ + c",
        "max state difference",
        trajectories(),
        (crane_params(), crane_state(), -10.0..10.0_f64),
        |(p, (q, qd), c)| {
            let solver = Dopri5::new(Options::default().rtol(1e-10).atol(1e-10)).expect("valid");
            let grid: Vec<f64> = (0..=40).map(|i| i as f64 * 0.5).collect();
            let solve = |q0: SVector<f64, 3>| {
                Problem::new(0.0, second_order_state(&q0, &qd), 20.0)
                    .and_then(|pr| pr.with_output_times(&grid))
                    .map_err(|e| TestCaseError::fail(e.to_string()))
                    .and_then(|pr| {
                        solver
                            .solve(&SecondOrder::new(&p), &pr)
                            .map_err(|f| TestCaseError::fail(f.to_string()))
                    })
            };
            let (a, b) = (solve(q)?, solve(q + vector![c, 0.0, 0.0])?);
            let mut worst = 0.0_f64;
            for (xa, xb) in a.x.iter().zip(&b.x) {
                let mut d = xb - xa;
                d[(0, 0)] -= c;
                worst = worst.max(d.amax());
            }
            // Tolerance 1e-10 on states of order 1–10 over 20 s: global errors of ~1e-8.
            prop_assert!(worst < 1e-6, "trajectories differ by {:e}", worst);
            Ok(worst)
        },
    );
}

/// A double pendulum is reversible and mirror-symmetric: `q̈(q, −q̇) = q̈(q, q̇)` (the velocity
/// terms are quadratic in q̇) and `q̈(−q, −q̇) = −q̈(q, q̇)`; being autonomous, `q̈` does not
/// depend on `t`.
#[test]
fn double_pendulum_reversal_mirror_and_time_shift() {
    run(
        "double pendulum: time reversal, mirror, time shift",
        "relative difference",
        pointwise(),
        (
            double_pendulum_params(),
            double_pendulum_state(),
            -1e3..1e3_f64,
        ),
        |(p, (q, qd), t)| {
            let a = accelerations(&p, 0.0, &q, &qd)?;
            let rev = accelerations(&p, 0.0, &q, &-qd)?;
            let mir = accelerations(&p, 0.0, &-q, &-qd)?;
            let later = accelerations(&p, t, &q, &qd)?;
            let d = [
                accel_diff(&p, 0.0, &q, &qd, &a, &rev),
                accel_diff(&p, 0.0, &q, &qd, &a, &-mir),
                accel_diff(&p, 0.0, &q, &qd, &a, &later),
            ]
            .iter()
            .fold(0.0_f64, |m, x| m.max(*x));
            prop_assert!(d < 1e-12, "symmetry broken by {:e}", d);
            Ok(d)
        },
    );
}

/// Galilean invariance: a pendulum whose pivot moves uniformly (`x_p = v₀t`) swings exactly as
/// one on a fixed pivot, although its `T` has the extra terms `m v₀ l cos θ θ̇ + ½ m v₀²` and
/// depends on `t` through the positions.
#[test]
fn pendulum_galilean_invariance() {
    run(
        "pendulum on a uniformly moving pivot = fixed pivot",
        "relative difference",
        pointwise(),
        (pivot_params(), -3.0..3.0_f64, -4.0..4.0_f64, 0.0..20.0_f64),
        |(mut p, th, thd, t)| {
            p.a = 0.0;
            p.b = 0.0;
            let (q, qd) = (vector![th], vector![thd]);
            let moving = accelerations(&p, t, &q, &qd)?;
            let fixed = accelerations(
                &DrivenPivot {
                    v0: 0.0,
                    ..p.clone()
                },
                t,
                &q,
                &qd,
            )?;
            let d = accel_diff(&p, t, &q, &qd, &moving, &fixed);
            prop_assert!(d < 1e-12, "q̈ depends on v₀ by {:e}", d);
            Ok(d)
        },
    );
}

/// The spherical pendulum's `T` and `U` do not contain φ, so rotation about the vertical is a
/// shift of φ; its conserved quantity is the angular momentum `p_φ = ml² sin²θ φ̇`. Along a
/// conservative 20 s run it must stay constant to the accuracy of the run.
#[test]
fn spherical_pendulum_conserves_vertical_angular_momentum() {
    run(
        "spherical pendulum: p_φ conserved over 20 s (Dopri5 1e-10)",
        "relative drift of p_φ",
        trajectories(),
        (0.5..3.0_f64, 0.5..2.0_f64, spherical_state()),
        |(m, l, (q, qd))| {
            let p = SphericalPendulum {
                m,
                l,
                c: 0.0,
                torque: None,
            };
            let sol = dopri5(1e-10)
                .solve_lagrangian(&p, 0.0, &q, &qd, 20.0)
                .map_err(|f| TestCaseError::fail(f.to_string()))?;
            let p0 = p.momenta(0.0, &q, &qd)[1];
            let worst = (0..sol.len())
                .map(|i| (p.momenta(sol.t[i], &sol.q(i), &sol.qd(i))[1] - p0).abs() / p0.abs())
                .fold(0.0_f64, f64::max);
            prop_assert!(worst < 1e-8, "p_φ drifted by {:e}", worst);
            Ok(worst)
        },
    );
}
