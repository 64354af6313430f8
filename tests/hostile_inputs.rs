//! Hostile inputs get clear errors, never panics (issue 6, item 4, for the integrator and the
//! core; the machine models' constructors are in `tests/models_properties.rs`).
//!
//! * Every option of the integrators set to NaN, ±∞, 0 and a negative value: refused with an
//!   [`Error::InvalidOption`] that names it, or accepted where the value means something
//!   (`atol = 0`: pure relative control; `max_step = ∞`: no limit) — each such case is listed.
//! * Non-finite or empty spans and initial states: refused.
//! * A model whose mass matrix becomes singular during a run: the run ends with an error that
//!   carries the time, and the trajectory up to there reaches the caller.
//! * Proptests over arbitrary `f64` (NaN, ±∞, subnormals, extremes included) for every public
//!   constructor and for `accelerations`: no panic, and every `Ok` is finite.

use lagrangian::analysis::{dynamic_coefficient, window_stats};
use lagrangian::integrate::{
    second_order_state, uniform_grid, Dopri5, OdeSystem, Options, Problem, Rk4, Rodas4,
    SecondOrder, Solver, StopReason, MAX_GRID_SAMPLES,
};
use lagrangian::kinematics::{self, Kinematics};
use lagrangian::models::drives::Profile;
use lagrangian::nalgebra::{vector, SVector};
use lagrangian::{DualScalar, Dynamics, EquationsOfMotion, Error, Lagrangian};
#[path = "support/hostile.rs"]
mod hostile;
use hostile::hostile_f64;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
#[path = "support/seeds.rs"]
mod seeds;
use proptest::test_runner::TestCaseError;

/// Fixed seed (see `tests/support/seeds.rs`), failures persisted.
fn config() -> ProptestConfig {
    seeds::seeded(
        ProptestConfig {
            failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
                "proptest-regressions/hostile_inputs.txt",
            ))),
            ..ProptestConfig::default()
        },
        "hostile_inputs",
    )
}

/// Asserts that `r` is an `InvalidOption` naming `name`, and that its message names it too.
#[track_caller]
fn assert_refused<T: std::fmt::Debug>(r: Result<T, Error>, name: &str) {
    match r {
        Err(e @ Error::InvalidOption { .. }) => {
            let Error::InvalidOption { name: n, .. } = &e else {
                unreachable!()
            };
            assert_eq!(n, name, "wrong option named: {e}");
            assert!(
                e.to_string().contains(name),
                "message does not name `{name}`: {e}"
            );
        }
        other => panic!("`{name}`: expected InvalidOption, got {other:?}"),
    }
}

const HOSTILE: [f64; 5] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -1e-3];

// ---------------------------------------------------------------------------------------------
// Integrator options.
// ---------------------------------------------------------------------------------------------

#[test]
fn dopri5_refuses_nonsensical_tolerances() {
    let base = Options::default;
    // Issue 28, item 11: rtol up to f64::MAX was accepted; at rtol ≥ 1 an error as large as
    // the state passes the error test.
    for v in HOSTILE
        .iter()
        .copied()
        .chain([1e-16, -1.0, 1.0, 2.0, 1e300, f64::MAX])
    {
        assert_refused(Dopri5::new(base().rtol(v)), "rtol");
        assert_refused(Rodas4::new(base().rtol(v)), "rtol");
        assert_refused(Dopri5::new(base().rtol_per_component(&[1e-8, v])), "rtol");
    }
    for v in [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -1e-3,
        -f64::MIN_POSITIVE,
    ] {
        assert_refused(Dopri5::new(base().atol(v)), "atol");
        assert_refused(Dopri5::new(base().atol_per_component(&[v, 1e-8])), "atol");
    }
    assert_refused(Dopri5::new(base().rtol_per_component(&[])), "rtol");
    assert_refused(Dopri5::new(base().atol_per_component(&[])), "atol");
    // Accepted and documented: atol = 0 is pure relative error control; rtol = 10·ε is the
    // smallest relative tolerance above rounding noise.
    assert!(Dopri5::new(base().atol(0.0)).is_ok());
    assert!(Dopri5::new(base().rtol(10.0 * f64::EPSILON)).is_ok());
    assert!(Dopri5::new(base().rtol(0.999)).is_ok());
    let e = Dopri5::new(base().rtol(f64::MAX)).unwrap_err().to_string();
    assert!(
        e.contains("`rtol` = 1.7976931348623157e308") && e.contains("< 1"),
        "{e}"
    );
}

#[test]
fn dopri5_refuses_nonsensical_step_options() {
    let base = Options::default;
    assert_refused(Dopri5::new(base().max_steps(0)), "max_steps");
    for v in [f64::NAN, f64::NEG_INFINITY, 0.0, -1e-3] {
        assert_refused(Dopri5::new(base().max_step(v)), "max_step");
    }
    // Accepted and documented: max_step = ∞ means "no limit".
    assert!(Dopri5::new(base().max_step(f64::INFINITY)).is_ok());
    for v in HOSTILE {
        assert_refused(Dopri5::new(base().initial_step(v)), "initial_step");
        assert_refused(Dopri5::new(base().fixed_step(v)), "fixed_step");
    }
}

#[test]
fn dopri5_refuses_nonsensical_controller_options() {
    let base = Options::default;
    for v in HOSTILE.iter().copied().chain([1.0, 1.5]) {
        assert_refused(Dopri5::new(base().safety(v)), "safety");
    }
    for v in HOSTILE.iter().copied().chain([1.5]) {
        assert_refused(
            Dopri5::new(base().step_ratio_bounds(v, 10.0)),
            "step_ratio_bounds.min",
        );
    }
    for v in HOSTILE.iter().copied().chain([0.5]) {
        assert_refused(
            Dopri5::new(base().step_ratio_bounds(0.2, v)),
            "step_ratio_bounds.max",
        );
    }
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1e-3, 0.3] {
        assert_refused(Dopri5::new(base().beta(v)), "beta");
    }
    // Accepted and documented: β = 0 is the classical I controller.
    assert!(Dopri5::new(base().beta(0.0)).is_ok());
}

/// A per-component tolerance of the wrong length can only be checked against the problem: the
/// solve is refused with an empty trajectory.
#[test]
fn wrong_length_per_component_tolerance_is_refused_at_solve() -> Result<(), Error> {
    let solver = Dopri5::new(Options::default().rtol_per_component(&[1e-8; 3]))?;
    let problem = Problem::new(0.0, vector![1.0, 0.0], 1.0)?;
    let failure = solver
        .solve(&Oscillator, &problem)
        .expect_err("3 tolerances, 2 components");
    assert_refused::<()>(Err(failure.error.clone()), "rtol_per_component");
    assert!(failure.partial.is_empty() && failure.t_reached().is_none());
    Ok(())
}

/// A fixed-step run that would need more than `max_steps` steps, or a step too small to advance
/// t at all, is refused before it starts, naming the step, with an empty trajectory.
#[test]
fn fixed_step_runs_beyond_their_limits_are_refused() -> Result<(), Error> {
    let problem = Problem::new(0.0, vector![1.0, 0.0], 1.0)?;
    let far = Problem::new(1e6, vector![1.0, 0.0], 1e6 + 1.0)?;
    let runs = [
        (
            "h",
            Rk4::new(0.1)?.max_steps(5).solve(&Oscillator, &problem),
        ),
        ("h", Rk4::new(1e-12)?.solve(&Oscillator, &far)),
        (
            "fixed_step",
            Dopri5::new(Options::default().fixed_step(0.1).max_steps(5))?
                .solve(&Oscillator, &problem),
        ),
    ];
    for (name, r) in runs {
        let failure = r.expect_err("refused");
        assert_refused::<()>(Err(failure.error.clone()), name);
        assert!(failure.partial.is_empty(), "{failure}");
    }
    // Within the limit it runs: 10 steps allowed, 10 needed.
    assert!(Rk4::new(0.1)?
        .max_steps(10)
        .solve(&Oscillator, &problem)
        .is_ok());
    Ok(())
}

#[test]
fn rk4_refuses_nonsensical_steps() {
    for v in HOSTILE.iter().copied().chain([-1.0, -f64::MAX]) {
        assert_refused(Rk4::new(v), "h");
    }
}

// ---------------------------------------------------------------------------------------------
// Problems and initial states.
// ---------------------------------------------------------------------------------------------

/// ẍ = −x.
struct Oscillator;
impl OdeSystem<2> for Oscillator {
    fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
        Ok(vector![x[1], -x[0]])
    }
}

#[test]
fn problem_refuses_bad_spans() {
    let x0 = vector![1.0, 0.0];
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_refused(Problem::new(v, x0, 1.0), "t0");
        assert_refused(Problem::new(0.0, x0, v), "t_end");
    }
    assert_refused(Problem::new(0.0, x0, 0.0), "t_end");
    // t_end < t0 is a backward run (it was refused before backward integration existed).
    assert!(Problem::new(0.0, x0, -1.0).is_ok_and(|p| p.is_backward()));
    // A span too short to be represented: t_end rounds to t0.
    assert_refused(Problem::new(1e17, x0, 1e17 + 1.0), "t_end");
}

#[test]
fn problem_refuses_bad_stop_and_output_times() -> Result<(), Error> {
    let p = || Problem::new(0.0, vector![1.0, 0.0], 10.0);
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_refused(p()?.with_stop_times(&[1.0, v]), "stop_times");
        assert_refused(p()?.with_output_times(&[1.0, v]), "output_times");
    }
    assert_refused(p()?.with_output_times(&[-0.5]), "output_times");
    assert_refused(p()?.with_output_times(&[10.5]), "output_times");
    // Accepted and documented: stop times outside (t0, t_end) are ignored.
    assert_eq!(
        p()?.with_stop_times(&[-1.0, 0.0, 10.0, 11.0])?.stop_times(),
        &[] as &[f64]
    );
    Ok(())
}

#[test]
fn non_finite_initial_state_is_refused() {
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for i in 0..2 {
            let mut x0 = vector![1.0, 0.0];
            x0[i] = v;
            match Problem::new(0.5, x0, 1.0) {
                Err(Error::NonFinite { t, quantity }) => {
                    assert_eq!(t, 0.5);
                    assert!(quantity.contains("initial state"), "{quantity}");
                }
                other => panic!("expected NonFinite, got {other:?}"),
            }
            // The Lagrangian shortcut refuses it too, with an empty trajectory.
            let (q0, qd0) = (vector![x0[0]], vector![x0[1]]);
            for failure in [
                Dopri5::default()
                    .solve_lagrangian(&Spring, 0.5, &q0, &qd0, 1.0)
                    .expect_err("NaN"),
                Rk4::new(0.1)
                    .expect("valid")
                    .solve_lagrangian(&Spring, 0.5, &q0, &qd0, 1.0)
                    .expect_err("NaN"),
            ] {
                assert!(
                    matches!(failure.error, Error::NonFinite { .. }),
                    "{failure}"
                );
                assert!(failure.partial.is_empty() && failure.t_reached().is_none());
            }
        }
    }
}

#[test]
fn accelerations_refuse_non_finite_states() {
    let p = Spring;
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for (t, q, qd) in [(v, 0.1, 0.0), (0.0, v, 0.0), (0.0, 0.1, v)] {
            let e = p
                .accelerations(t, &vector![q], &vector![qd])
                .expect_err("non-finite");
            assert!(matches!(e, Error::NonFinite { .. }), "{e}");
        }
    }
}

/// T = ½q̇², U = ½q².
struct Spring;
impl Lagrangian<1> for Spring {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
        qd[0] * qd[0] * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
        q[0] * q[0] * 0.5
    }
}

// ---------------------------------------------------------------------------------------------
// A mass matrix that becomes singular during a run.
// ---------------------------------------------------------------------------------------------

/// A carriage (mass `m`, position `x`) slides freely at constant speed; it carries a rotor
/// (angle ψ) whose moment of inertia `I₀(1 − x/x_s)` falls linearly to zero at `x = x_s` — a
/// model valid only for `x < x_s` (think of a telescoping section whose mass model was fitted
/// over a range) — and a pendulum (angle θ) to make the trajectory non-trivial. With ψ̇ = 0 the
/// carriage's motion is exactly `x = x₀ + v t`, so the singular time is known in advance.
struct ShrinkingRotor {
    m: f64,
    i0: f64,
    x_s: f64,
}

impl Lagrangian<3> for ShrinkingRotor {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 3>, qd: &SVector<D, 3>) -> D {
        let inertia = (D::one() - q[0] / self.x_s) * self.i0;
        qd[0] * qd[0] * (0.5 * self.m) + inertia * qd[1] * qd[1] * 0.5 + qd[2] * qd[2] * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 3>) -> D {
        (D::one() - q[2].cos()) * 9.81
    }
}

/// Runs into the singularity at t = x_s / v = 1.5 s with both methods.
#[test]
fn singular_mass_matrix_ends_the_run_with_time_and_trajectory() -> Result<(), Error> {
    let model = ShrinkingRotor {
        m: 2.0,
        i0: 0.5,
        x_s: 1.5,
    };
    let (q0, qd0) = (vector![0.0, 0.0, 0.3], vector![1.0, 0.0, 0.0]);
    let t_singular = 1.5;
    let e0 = model.energy(0.0, &q0, &qd0).total;
    let dopri = Dopri5::new(Options::default().rtol(1e-10).atol(1e-10))?;
    let rk4 = Rk4::new(0.01)?;
    let runs = [
        (
            "Dopri5",
            dopri.solve_lagrangian(&model, 0.0, &q0, &qd0, 5.0),
        ),
        ("RK4", rk4.solve_lagrangian(&model, 0.0, &q0, &qd0, 5.0)),
    ];
    for (name, run) in runs {
        let failure = run.expect_err("the rotor inertia vanishes at t = 1.5 s");
        let t_err = failure.error.time().expect("the error carries t");
        let t_reached = failure.t_reached().expect("a partial trajectory");
        eprintln!(
            "[figure] {name}: {} — error at t = {t_err}, trajectory up to t = {t_reached} \
             ({} points)",
            failure.error,
            failure.partial.len()
        );
        assert!(
            matches!(failure.error, Error::MassMatrixNotPositiveDefinite { .. }),
            "{name}: {}",
            failure.error
        );
        assert!(
            failure.error.to_string().contains("t = "),
            "{}",
            failure.error
        );
        // The error carries the time the solution reached (issue 11.1: not a trial stage's time
        // beyond it), which is just before the singular time: Dopri5 shrinks its failed trial
        // steps towards it, RK4 stops at its last full step before it.
        assert_eq!(
            t_err, t_reached,
            "{name}: error at {t_err}, solution at {t_reached}"
        );
        assert!(
            t_reached < t_singular && t_reached > t_singular - 0.02,
            "{name}: {t_reached}"
        );
        // The trajectory up to there is the exact one: x = t, ψ = 0, energy conserved.
        let sol = &failure.partial;
        assert_eq!(sol.stop, StopReason::Failed);
        assert!(sol.len() > 10);
        assert_eq!(sol.t.last().copied(), Some(t_reached));
        for i in 0..sol.len() {
            let (q, qd) = (sol.q(i), sol.qd(i));
            assert!(
                (q[0] - sol.t[i]).abs() < 1e-9,
                "{name}: x({}) = {}",
                sol.t[i],
                q[0]
            );
            assert!(q[1].abs() < 1e-12 && qd[1].abs() < 1e-12);
            let drift = (model.energy(sol.t[i], &q, &qd).total - e0).abs() / e0;
            assert!(drift < 1e-6, "{name}: energy drift {drift:e}");
        }
        // Its dense output is available up to the last accepted step, not beyond.
        assert!(sol.dense(0.5 * t_reached).is_ok());
        assert!(sol.dense(t_reached).is_ok());
        assert!(matches!(
            sol.dense(t_singular),
            Err(Error::OutOfRange { .. })
        ));
        // `?` turns the failure into the plain error.
        let plain: Error = failure.into();
        assert!(plain.time().is_some());
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Profiles and window statistics.
// ---------------------------------------------------------------------------------------------

#[test]
fn profile_refuses_bad_points() {
    let named = |r: Result<Profile, Error>| match r {
        Err(Error::InvalidParameter { name, .. }) => name,
        other => panic!("expected InvalidParameter, got {other:?}"),
    };
    assert_eq!(named(Profile::new(&[])), "profile");
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(
            named(Profile::new(&[(0.0, 1.0), (v, 2.0)])),
            "profile point 1 time"
        );
        assert_eq!(
            named(Profile::new(&[(0.0, 1.0), (1.0, v)])),
            "profile point 1 value"
        );
        assert_eq!(named(Profile::constant(v)), "profile point 0 value");
    }
    assert_eq!(
        named(Profile::new(&[(0.0, 1.0), (0.0, 2.0)])),
        "profile point 1 time"
    );
    assert_eq!(
        named(Profile::new(&[(1.0, 1.0), (0.5, 2.0)])),
        "profile point 1 time"
    );
}

/// `Profile::value` at t = NaN used to index `points[-1]` (the binary search finds no
/// breakpoint ≤ NaN) and panic with an overflow; found by the no-panic proptest below and fixed
/// on main (a NaN time gives NaN).
/// The case `profile_never_panics` found (its seed, once persisted, is now this test): between
/// (−9.78, 1.47e50) and (2.2e-308, 1.59) `y₀ + (y₁ − y₀)·s` gave 0 at t = 0 instead of ≈ 1.59.
#[test]
fn profile_stays_within_its_points_next_to_a_huge_value() {
    let p = Profile::new(&[
        (-9.783_009_694_317_103, 1.474_397_204_772_169_5e50),
        (2.225_073_858_507_201_4e-308, 1.592_891_442_986_014_6),
    ])
    .unwrap();
    // 1 − s = 2.2e-308/9.78 = 2.3e-309: the exact value is y₁ + (y₀ − y₁)·2.3e-309, which is y₁
    // to within 3.4e-259.
    let y = p.value(0.0);
    let y1 = 1.592_891_442_986_014_6;
    assert!(
        (y - y1).abs() <= 4.0 * f64::EPSILON * y1,
        "value {y}, expected {y1}"
    );
}

#[test]
fn profile_value_at_nan_time_is_nan() {
    let p = Profile::new(&[(0.0, 0.0), (1.0, 1.0)]).expect("valid");
    assert!(p.value(f64::NAN).is_nan());
    assert!(p.integral(f64::NAN).is_nan());
}

/// Regression: `Profile::slope` at t = NaN indexed `points[-1]` and panicked.
#[test]
fn profile_at_nan_time_does_not_panic() {
    let p = Profile::new(&[(0.0, 0.0), (1.0, 1.0)]).expect("valid");
    assert!(p.slope(f64::NAN).is_nan());
}

#[test]
fn window_stats_refuse_bad_windows() {
    let t = [0.0, 1.0, 2.0, 3.0];
    let y = [1.0, 2.0, 3.0, 4.0];
    assert_refused(window_stats(&t, &y[..3], 0.0, 3.0), "y.len()");
    for (a, b) in [
        (0.0, f64::NAN),
        (f64::NAN, 1.0),
        (0.0, f64::INFINITY),
        (2.0, 1.0),
        (1.0, 1.0),
    ] {
        assert_refused(window_stats(&t, &y, a, b), "window end");
    }
    assert_refused(window_stats(&t, &y, 0.2, 0.8), "window");
    // Two samples, both at the same time: no span to average over.
    assert_refused(window_stats(&[1.0, 1.0], &[2.0, 3.0], 0.0, 2.0), "window");
    assert_refused(dynamic_coefficient(&t, &[0.0; 4], 0.0, 3.0), "mean force");
    // A NaN or infinite sample inside the window is named; outside it, it does not matter.
    for bad in [f64::NAN, f64::INFINITY] {
        let y = [1.0, bad, 3.0, 4.0];
        match window_stats(&t, &y, 0.0, 3.0) {
            Err(e @ Error::OutOfRange { .. }) => assert!(e.to_string().contains("y[1]"), "{e}"),
            other => panic!("expected OutOfRange naming y[1], got {other:?}"),
        }
        assert!(window_stats(&t, &y, 2.0, 3.0).is_ok());
    }
}

// ---------------------------------------------------------------------------------------------
// No panic on arbitrary f64.
// ---------------------------------------------------------------------------------------------

/// A value in a sensible range three times out of four, else any hostile value: every option
/// is then valid in about one draw in ten, so that accepted solvers run too.
fn maybe(valid: std::ops::Range<f64>) -> impl Strategy<Value = f64> {
    prop_oneof![3 => valid, 1 => hostile_f64()]
}

/// A double pendulum with arbitrary parameters: nothing about them is checked, so
/// `accelerations` must cope with anything.
#[derive(Debug)]
struct AnyDoublePendulum {
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
    g: f64,
    c: f64,
    f: f64,
}

impl Lagrangian<2> for AnyDoublePendulum {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        let v1sq = qd[0] * qd[0] * (self.l1 * self.l1);
        let v2sq = v1sq
            + qd[1] * qd[1] * (self.l2 * self.l2)
            + qd[0] * qd[1] * (q[0] - q[1]).cos() * (2.0 * self.l1 * self.l2);
        v1sq * (0.5 * self.m1) + v2sq * (0.5 * self.m2)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
        -(q[0].cos() * ((self.m1 + self.m2) * self.l1) + q[1].cos() * (self.m2 * self.l2)) * self.g
    }
    fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        (qd[0] * qd[0] + qd[1] * qd[1]) * (0.5 * self.c)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        _q: &SVector<D, 2>,
        _qd: &SVector<D, 2>,
    ) -> SVector<D, 2> {
        vector![t.sin() * self.f, D::zero()]
    }
}

fn any_double_pendulum() -> impl Strategy<Value = AnyDoublePendulum> {
    prop::array::uniform7(hostile_f64()).prop_map(|[m1, m2, l1, l2, g, c, f]| AnyDoublePendulum {
        m1,
        m2,
        l1,
        l2,
        g,
        c,
        f,
    })
}

/// A pendulum on a driven pivot through `lagrangian::kinematics`, with arbitrary parameters.
#[derive(Debug)]
struct AnyPivot {
    m: f64,
    l: f64,
    a: f64,
    w: f64,
}

impl Kinematics<1, 2> for AnyPivot {
    fn weights(&self) -> SVector<f64, 2> {
        vector![self.m, self.m]
    }
    fn coordinates<D: DualScalar>(&self, t: D, q: &SVector<D, 1>) -> SVector<D, 2> {
        vector![
            (t * self.w).sin() * self.a + q[0].sin() * self.l,
            -q[0].cos() * self.l
        ]
    }
}

impl Lagrangian<1> for AnyPivot {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
        kinematics::kinetic_energy(self, t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 1>) -> D {
        self.coordinates(t, q)[1] * (self.m * 9.81)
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

proptest! {
    #![proptest_config(config())]

    /// The kinematics path (`M = JᵀWJ`) on arbitrary parameters and states.
    #[test]
    fn kinematics_accelerations_never_panic(
        v in prop::array::uniform4(hostile_f64()),
        t in hostile_f64(),
        q in hostile_f64(),
        qd in hostile_f64(),
        qdd in hostile_f64(),
    ) {
        let p = AnyPivot { m: v[0], l: v[1], a: v[2], w: v[3] };
        let (q, qd) = (vector![q], vector![qd]);
        match p.accelerations(t, &q, &qd) {
            Ok(a) => prop_assert!(a.iter().all(|x| x.is_finite()), "Ok but not finite: {}", a),
            Err(e) => prop_assert!(e.time().is_some(), "no time in {}", e),
        }
        let _ = p.power_balance(t, &q, &qd);
        let _ = kinematics::coordinate_motion(&p, t, &q, &qd, &vector![qdd]);
    }

    /// `accelerations`, `power_balance`, `energy`, `mass_matrix` on arbitrary parameters and
    /// states: no panic; an `Ok` is finite; an `Err` of the state kind carries the time.
    #[test]
    fn accelerations_never_panic(
        p in any_double_pendulum(),
        t in hostile_f64(),
        q in prop::array::uniform2(hostile_f64()),
        qd in prop::array::uniform2(hostile_f64()),
    ) {
        let (q, qd) = (SVector::from(q), SVector::from(qd));
        match p.accelerations(t, &q, &qd) {
            Ok(a) => prop_assert!(a.iter().all(|x| x.is_finite()), "Ok but not finite: {}", a),
            Err(e) => {
                prop_assert!(e.time().is_some(), "no time in {}", e);
                prop_assert!(!e.to_string().is_empty());
            }
        }
        let _ = p.power_balance(t, &q, &qd);
        let _ = p.energy(t, &q, &qd);
        let _ = p.mass_matrix(t, &q, &qd);
    }

    /// `Problem::new` and its builders on arbitrary times and states.
    #[test]
    fn problem_never_panics(
        t0 in hostile_f64(),
        t_end in hostile_f64(),
        x0 in prop::array::uniform2(hostile_f64()),
        stops in prop::collection::vec(hostile_f64(), 0..6),
        outs in prop::collection::vec(hostile_f64(), 0..6),
    ) {
        if let Ok(p) = Problem::new(t0, SVector::from(x0), t_end) {
            // t_end < t0 is a backward run.
            prop_assert!(t0.is_finite() && t_end != t0 && x0.iter().all(|v| v.is_finite()));
            let (lo, hi) = (t0.min(t_end), t0.max(t_end));
            if let Ok(p) = p.with_stop_times(&stops) {
                prop_assert!(p.stop_times().iter().all(|&s| s > lo && s < hi));
                let _ = p.with_output_times(&outs);
            }
        }
    }

    /// `Rk4::new` with any step and any step limit; an accepted one runs a short problem (the
    /// limit capped at 10⁵ steps, beyond which the run is refused up front).
    #[test]
    fn rk4_never_panics(
        h in hostile_f64(),
        max_steps in prop_oneof![Just(usize::MAX), 0usize..200_000],
        x0 in prop::array::uniform2(hostile_f64()),
    ) {
        if let Ok(rk4) = Rk4::new(h) {
            prop_assert!(h.is_finite() && h > 0.0);
            let rk4 = rk4.max_steps(max_steps.min(100_000));
            if let Ok(problem) = Problem::new(0.0, SVector::from(x0), 1.0) {
                match rk4.solve(&Oscillator, &problem) {
                    Ok(sol) => prop_assert!(sol.stats.accepted <= 100_000 + 1),
                    Err(f) => prop_assert!(!f.to_string().is_empty()),
                }
            }
        }
    }

    /// `uniform_grid` with arbitrary ends and steps: an accepted grid starts at t0, ends at
    /// t_end, increases, and has at most `MAX_GRID_SAMPLES` samples — except for the two edge
    /// defects of `uniform_grid_keeps_its_contract_at_the_edges` (one sample too many at the
    /// limit; no t0 when the sample count underflows to 0), which this property tolerates
    /// until they are fixed.
    #[test]
    fn uniform_grid_never_panics(t0 in hostile_f64(), t_end in hostile_f64(), step in hostile_f64()) {
        if let Ok(g) = uniform_grid(t0, t_end, step) {
            prop_assert!(g.len() <= MAX_GRID_SAMPLES + 1);
            if (t_end - t0) / step > 0.0 {
                prop_assert!(g.len() >= 2);
                prop_assert_eq!(g.first().copied(), Some(t0));
            }
            prop_assert_eq!(g.last().copied(), Some(t_end));
            prop_assert!(g.windows(2).all(|w| w[1] > w[0]), "not increasing");
        }
    }

    /// `Profile::new`, `constant`, `value`, `integral`, `slope` with arbitrary points and times.
    #[test]
    fn profile_never_panics(
        pts in prop::collection::vec((hostile_f64(), hostile_f64()), 0..6),
        t in hostile_f64(),
        c in hostile_f64(),
    ) {
        if let Ok(p) = Profile::new(&pts) {
            let y = p.value(t);
            let _ = p.integral(t);
            let s = p.slope(t);
            let lo = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let hi = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            // Piecewise-linear: the value stays within the range of the points, up to rounding
            // of the largest |y| (regression: `y₀ + (y₁ − y₀)·s` gave 0 instead of 1.59 between
            // 1.5e50 and 1.59; `profile_stays_within_its_points_next_to_a_huge_value`).
            if y.is_finite() {
                let slack = 4.0 * f64::EPSILON * lo.abs().max(hi.abs());
                prop_assert!(y >= lo - slack && y <= hi + slack, "value {} outside [{}, {}]", y, lo, hi);
            }
            let _ = s;
        }
        if let Ok(p) = Profile::constant(c) {
            if t.is_nan() {
                prop_assert!(p.value(t).is_nan());
            } else {
                prop_assert_eq!(p.value(t), c);
            }
        }
    }

    /// `window_stats` and `dynamic_coefficient` with arbitrary samples and windows.
    #[test]
    fn window_stats_never_panic(
        t in prop::collection::vec(hostile_f64(), 0..8),
        y in prop::collection::vec(hostile_f64(), 0..8),
        t0 in hostile_f64(),
        t1 in hostile_f64(),
    ) {
        if let Ok(s) = window_stats(&t, &y, t0, t1) {
            // Accepted windows hold only finite samples: extremes finite, mean never NaN.
            prop_assert!(s.max.is_finite() && s.min.is_finite() && !s.mean.is_nan(), "{:?}", s);
        }
        let _ = dynamic_coefficient(&t, &y, t0, t1);
    }

    /// A solution's dense output and the `SecondOrder` right-hand side at arbitrary inputs.
    #[test]
    fn dense_output_and_rhs_never_panic(t in hostile_f64(), x in prop::array::uniform2(hostile_f64())) {
        let sol = Rk4::new(0.1)
            .expect("valid")
            .solve_lagrangian(&Spring, 0.0, &vector![1.0], &vector![0.0], 1.0)
            .expect("a clean run");
        match sol.dense(t) {
            Ok(x) => prop_assert!((0.0..=1.0).contains(&t) && x.iter().all(|v| v.is_finite())),
            Err(e) => prop_assert!(matches!(e, Error::OutOfRange { .. }), "{}", e),
        }
        let state = second_order_state(&vector![x[0]], &vector![x[1]]);
        let _ = SecondOrder::new(&Spring).rhs(t, &state);
    }
}

/// The eight floating-point options of a Dopri5 run, a step limit, an initial state and a span.
type OptionsDraw = ([f64; 8], usize, [f64; 2], f64);

fn options_draw() -> impl Strategy<Value = OptionsDraw> {
    (
        (
            maybe(1e-12..1e-2_f64),
            maybe(0.0..1e-2_f64),
            maybe(1e-3..10.0_f64),
            maybe(1e-4..1.0_f64),
            maybe(0.5..0.99_f64),
            maybe(0.05..1.0_f64),
            maybe(1.0..20.0_f64),
            maybe(0.0..0.2_f64),
        )
            .prop_map(|(a, b, c, d, e, f, g, h)| [a, b, c, d, e, f, g, h]),
        0usize..2000,
        prop::array::uniform2(maybe(-10.0..10.0_f64)),
        1e-6..10.0_f64,
    )
}

/// What one case of [`dopri5_options_never_panic`] reached: an adaptive run, a fixed-step run
/// (each accepted by `Dopri5::new` and `Problem::new`, and solved), and how many finished.
#[derive(Debug, Default, Clone, Copy)]
struct Reached {
    adaptive: usize,
    fixed: usize,
    finished: usize,
}

/// One case: `Options` with every field arbitrary, through `Dopri5::new`; a solver that is
/// accepted then runs (at most 2000 steps) without panicking, and a finished run reaches `t_end`.
fn dopri5_options_case((v, max_steps, x0, t_end): OptionsDraw) -> Result<Reached, TestCaseError> {
    let mut reached = Reached::default();
    let adaptive = Options::default()
        .rtol(v[0])
        .atol(v[1])
        .max_step(v[2])
        .initial_step(v[3])
        .safety(v[4])
        .step_ratio_bounds(v[5], v[6])
        .beta(v[7])
        .max_steps(max_steps);
    let fixed = Options::default().fixed_step(v[3]);
    for (is_fixed, opts) in [(false, adaptive), (true, fixed)] {
        let Ok(solver) = Dopri5::new(opts) else {
            continue;
        };
        let Ok(problem) = Problem::new(0.0, SVector::from(x0), t_end) else {
            continue;
        };
        // A fixed step that would take more than 10⁵ steps is not run.
        if is_fixed && t_end / v[3] > 1e5 {
            continue;
        }
        if is_fixed {
            reached.fixed += 1;
        } else {
            reached.adaptive += 1;
        }
        match solver.solve(&Oscillator, &problem) {
            Ok(sol) => {
                reached.finished += 1;
                prop_assert_eq!(sol.span().map(|s| s.1), Some(t_end));
            }
            Err(f) => prop_assert!(!f.to_string().is_empty()),
        }
    }
    Ok(reached)
}

/// The arbitrary-options property, which also counts the runs it reaches: a property whose
/// draws were all refused by `Dopri5::new` or `Problem::new` would test only the refusals.
///
/// Each of the eight options is in its valid range with probability ≥ 3/4 and each initial
/// component finite with probability ≥ 3/4, so at least (3/4)¹⁰ ≈ 5.6 % of the cases reach an
/// adaptive run and at least (3/4)³ ≈ 42 % a fixed-step one (both more, since some hostile
/// values are valid too: 23 % and 79 % over 2 003 random cases). The property asserts those lower
/// bounds; with its fixed seed the counts are the same on every run (63 and 208 of 256).
#[test]
fn dopri5_options_never_panic() {
    let cfg = config();
    let cases = cfg.cases as usize;
    let total = std::cell::Cell::new(Reached::default());
    let count = std::cell::Cell::new(0usize);
    let mut runner = proptest::test_runner::TestRunner::new(cfg);
    let result = runner.run(&options_draw(), |draw| {
        let r = dopri5_options_case(draw)?;
        let t = total.get();
        total.set(Reached {
            adaptive: t.adaptive + r.adaptive,
            fixed: t.fixed + r.fixed,
            finished: t.finished + r.finished,
        });
        count.set(count.get() + 1);
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let (t, n) = (total.get(), count.get());
    eprintln!(
        "[figure] arbitrary Dopri5 options: {n} cases, {} reached an adaptive run, {} a \
         fixed-step run, {} runs finished",
        t.adaptive, t.fixed, t.finished
    );
    // Below ~100 cases (a small PROPTEST_CASES) the fractions are too noisy to assert.
    if cases >= 100 {
        let frac = |k: usize| k as f64 / n as f64;
        assert!(
            frac(t.adaptive) > 0.75_f64.powi(10),
            "only {} of {n} cases reached an adaptive run",
            t.adaptive
        );
        assert!(
            frac(t.fixed) > 0.75_f64.powi(3),
            "only {} of {n} cases reached a fixed-step run",
            t.fixed
        );
        assert!(t.finished > 0, "no run finished");
    }
}

/// `uniform_grid` makes up to `MAX_GRID_SAMPLES + 1` samples (0..n, then t_end), one more than
/// documented, and when `(t_end − t0)/step` underflows to 0 it returns `[t_end]` without t0.
/// Found by `uniform_grid_never_panics`; fix in src/integrate/mod.rs: count the samples as
/// `n.ceil() + 1` against the limit and use `n.max(1.0)`.
#[test]
fn uniform_grid_keeps_its_contract_at_the_edges() {
    // 1e7 intervals need 1e7 + 1 samples: one more than the limit, so refused by name.
    match uniform_grid(0.0, 1.0, 1e-7) {
        Ok(g) => assert!(g.len() <= MAX_GRID_SAMPLES, "{} samples", g.len()),
        Err(e) => {
            assert!(matches!(e, Error::InvalidOption { ref name, .. } if name == "output_step"))
        }
    }
    let g = uniform_grid(0.0, 1.0, 2e-7).expect("5e6 intervals");
    assert_eq!(g.len(), 5_000_001);
    assert_eq!((g[0], g[g.len() - 1]), (0.0, 1.0));
    let g = uniform_grid(-1e-308, 0.0, 1e128).expect("one interval");
    assert_eq!(g, vec![-1e-308, 0.0]);
}

// ---------------------------------------------------------------------------------------------
// The pile press's footstep fit (issue 28, item 11).
// ---------------------------------------------------------------------------------------------

/// A negative mass was fitted (m4 = −1e263 gave `Ok` with an infinite residual), and a huge
/// positive one gave `rms_residual = inf`: a mass must be > 0, and every value of an `Ok` fit is
/// finite (the residual of a hopeless fit is large, not infinite).
#[cfg(feature = "models")]
#[test]
fn the_footstep_fit_refuses_negative_masses_and_never_returns_an_infinite_residual() {
    use lagrangian::models::pile_press::{fit_footsteps_to_table1, PilePressParams};
    for (name, v) in [("m4", -1e263), ("m4", -1.0), ("m3", -2e218), ("m2", 0.0)] {
        let mut p = PilePressParams::zyj860b();
        match name {
            "m2" => p.m2 = v,
            "m3" => p.m3 = v,
            _ => p.m4 = v,
        }
        match fit_footsteps_to_table1(&p) {
            Err(Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name, "{name} = {v}"),
            other => panic!("{name} = {v}: {other:?}"),
        }
    }
    for (name, v) in [("m3", 2e218), ("m4", 1e263)] {
        let mut p = PilePressParams::zyj860b();
        if name == "m3" {
            p.m3 = v;
        } else {
            p.m4 = v;
        }
        match fit_footsteps_to_table1(&p) {
            // Accepted only as a fit whose every value is finite, with a positive body weight.
            Ok(fit) => {
                let values = [
                    fit.g_m,
                    fit.l_h,
                    fit.spacing_x,
                    fit.spacing_y,
                    fit.rms_residual,
                ];
                assert!(
                    values.iter().all(|x| x.is_finite()),
                    "{name} = {v}: {fit:?}"
                );
                assert!(fit.g_m > 0.0, "{name} = {v}: {fit:?}");
            }
            // Refused: the mass, or the degenerate fit's spacing (a non-positive one), named.
            Err(Error::InvalidParameter { name: n, .. }) => {
                assert!(n == name || n == "footstep_spacing", "{name} = {v}: {n}")
            }
            Err(e) => panic!("{name} = {v}: {e}"),
        }
    }
    // The paper's parameters still fit (their residuals are checked in tests/pile_press.rs).
    assert!(fit_footsteps_to_table1(&PilePressParams::zyj860b()).is_ok());
}
