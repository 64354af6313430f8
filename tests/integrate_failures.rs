//! Every failure mode ends the run with an error that says when and why, keeps the trajectory
//! up to there, and never panics; options that make no sense are refused.

use lagrangian::integrate::{
    Dopri5, Event, OdeSystem, Options, Problem, Rk4, SecondOrder, Solver, StopReason,
};
use lagrangian::nalgebra::{vector, SVector};
use lagrangian::{DualScalar, Error, Lagrangian};
use proptest::prelude::*;

/// x' = x², x(0) = 1: x = 1/(1 − t) blows up at t = 1.
struct Blowup;
impl OdeSystem<1> for Blowup {
    fn rhs(&self, _t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        Ok(vector![x[0] * x[0]])
    }
}

#[test]
fn blow_up_ends_with_step_size_underflow_and_keeps_the_trajectory() {
    let problem = Problem::new(0.0, vector![1.0], 2.0)
        .unwrap()
        .dense_output(true);
    let solver = Dopri5::new(Options::default().rtol(1e-8).atol(1e-8)).unwrap();
    let fail = solver.solve(&Blowup, &problem).unwrap_err();
    println!("{fail}\n{:?}", fail.partial.stats);
    let Error::StepSizeUnderflow { t, h } = fail.error else {
        panic!("expected StepSizeUnderflow, got {:?}", fail.error);
    };
    // Underflow as dopri5.f defines it: 0.1·h ≤ 2.3e-16·|t|. The numerical blow-up time
    // differs from the exact one by far less than the tolerance.
    assert!(
        (t - 1.0).abs() < 1e-6 && 0.1 * h <= 2.3e-16 * t,
        "t = {t}, h = {h}"
    );
    assert_eq!(fail.partial.stop, StopReason::Failed);
    assert_eq!(fail.t_reached(), Some(t));
    assert!(fail.to_string().contains("t = "));
    // The partial trajectory is the true solution up to where the run stopped.
    let p = &fail.partial;
    assert!(p.len() > 10 && *p.t.last().unwrap() == t);
    for (t, x) in p.t.iter().zip(&p.x).filter(|(t, _)| **t < 0.99) {
        let exact = 1.0 / (1.0 - t);
        assert!(
            (x[0] - exact).abs() < 1e-6 * exact,
            "t = {t}: {} vs {exact}",
            x[0]
        );
    }
    assert!(p.dense(0.5).is_ok());
}

#[test]
fn too_many_steps_reports_where_it_stopped() {
    struct Osc;
    impl OdeSystem<2> for Osc {
        fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
            Ok(vector![x[1], -x[0]])
        }
    }
    let problem = Problem::new(0.0, vector![1.0, 0.0], 100.0).unwrap();
    let solver = Dopri5::new(Options::default().max_steps(10)).unwrap();
    let fail = solver.solve(&Osc, &problem).unwrap_err();
    let Error::TooManySteps { t, max_steps } = fail.error else {
        panic!("expected TooManySteps, got {:?}", fail.error);
    };
    assert_eq!(max_steps, 10);
    let s = fail.partial.stats;
    assert_eq!(s.accepted + s.rejected, 10);
    assert_eq!(fail.partial.len(), s.accepted + 1);
    assert_eq!(fail.t_reached(), Some(t));
    assert!(t > 0.0 && t < 100.0);
    // `?` into the crate's error.
    let as_error: Error = fail.into();
    assert!(as_error.to_string().contains("max_steps = 10"));
}

/// A right-hand side that turns NaN after t = 0.5 (e.g. the square root of a negative
/// quantity in a model).
struct NanAfter;
impl OdeSystem<1> for NanAfter {
    fn rhs(&self, t: f64, _x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        Ok(vector![(0.5 - t).sqrt()])
    }
}

#[test]
fn non_finite_right_hand_side_is_a_non_finite_error_at_its_time() {
    let problem = Problem::new(0.0, vector![0.0], 1.0).unwrap();
    // DOPRI5 retries smaller steps (a too-large step may overflow) and gets as close to 0.5 as
    // floating point allows before giving up.
    let fail = Dopri5::default().solve(&NanAfter, &problem).unwrap_err();
    let Error::NonFinite { t, ref quantity } = fail.error else {
        panic!("expected NonFinite, got {:?}", fail.error);
    };
    println!("dopri5: {fail}");
    assert!((t - 0.5).abs() < 1e-9 && t <= 0.5, "t = {t}, {quantity}");
    // x = (2/3)(0.5^{3/2} − (0.5 − t)^{3/2}) up to there: the trajectory kept is accurate
    // although x' has a square-root singularity at the end.
    let p = &fail.partial;
    for (t, x) in p.t.iter().zip(&p.x) {
        let exact = 2.0 / 3.0 * (0.5f64.powf(1.5) - (0.5 - t).powf(1.5));
        assert!((x[0] - exact).abs() < 1e-5, "t = {t}");
    }
    // RK4 has no smaller step to try: it stops at the first non-finite stage (the step from
    // 0.48, whose midpoint stages at 0.495 are fine and whose last at 0.51 is not), timed at
    // the last accepted step; the stage's own time is in the message.
    let fail = Rk4::new(0.03)
        .unwrap()
        .solve(&NanAfter, &problem)
        .unwrap_err();
    let Error::NonFinite { t, ref quantity } = fail.error else {
        panic!("expected NonFinite, got {:?}", fail.error);
    };
    println!("rk4: {fail}");
    assert!((t - 0.48).abs() < 1e-12, "t = {t}");
    assert_eq!(fail.t_reached(), Some(t));
    assert!(quantity.contains("trial stage at t = 0.51"), "{quantity}");
}

/// Two unit masses with a time-growing kinetic coupling: T = ½(q̇1² + q̇2²) + t·q̇1·q̇2, so
/// M = [[1, t], [t, 1]] loses positive definiteness at t = 1 (eigenvalue 1 − t along (1, −1)).
/// Started along (1, 1), the motion stays on the other eigenvector, where the conserved momentum
/// (1 + t)·v gives the smooth exact solution q1 = q2 = v0·ln(1 + t): nothing in the trajectory
/// announces the failure, only the mass matrix.
struct Coupled;
impl Lagrangian<2> for Coupled {
    fn kinetic_energy<D: DualScalar>(&self, t: D, _q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        (qd[0] * qd[0] + qd[1] * qd[1]) * 0.5 + t * qd[0] * qd[1]
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>) -> D {
        D::from(0.0)
    }
}

#[test]
fn a_singular_mass_matrix_ends_the_run_with_its_time() {
    let solver = Dopri5::new(Options::default().rtol(1e-9).atol(1e-9)).unwrap();
    let fail = solver
        .solve_lagrangian(&Coupled, 0.0, &vector![0.0, 0.0], &vector![1.0, 1.0], 2.0)
        .unwrap_err();
    println!("{fail}");
    let Error::MassMatrixNotPositiveDefinite {
        t,
        coordinate,
        pivot,
    } = fail.error
    else {
        panic!(
            "expected MassMatrixNotPositiveDefinite, got {:?}",
            fail.error
        );
    };
    // Trial stages beyond t = 1 fail and are retried with smaller steps: the solution gets
    // to within rounding of t = 1, and the error is timed there (not at a trial stage).
    let reached = fail.t_reached().unwrap();
    assert!(
        t == reached && reached < 1.0 && reached > 1.0 - 1e-9,
        "t = {t}, reached {reached}"
    );
    // M = [[1, t], [t, 1]] at the failing trial stage (t > 1): the pivot of q[1] is 1 − t² < 0.
    assert!(
        coordinate == 1 && pivot < 0.0,
        "q[{coordinate}], pivot {pivot}"
    );
    let p = &fail.partial;
    for i in 0..p.len() {
        let exact = (1.0 + p.t[i]).ln();
        assert!((p.q(i)[0] - exact).abs() < 1e-8, "t = {}", p.t[i]);
        assert!((p.q(i)[1] - exact).abs() < 1e-8, "t = {}", p.t[i]);
    }

    // No kinetic energy at all: refused at the very first evaluation, t0 kept.
    struct NoMass;
    impl Lagrangian<1> for NoMass {
        fn kinetic_energy<D: DualScalar>(
            &self,
            _t: D,
            _q: &SVector<D, 1>,
            _qd: &SVector<D, 1>,
        ) -> D {
            D::from(0.0)
        }
        fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
            q[0]
        }
    }
    let x0 = SecondOrder::<NoMass, 1>::state(&vector![0.0], &vector![0.0]);
    let fail = Rk4::new(0.1)
        .unwrap()
        .solve(
            &SecondOrder::new(&NoMass),
            &Problem::new(0.5, x0, 1.0).unwrap(),
        )
        .unwrap_err();
    assert_eq!(
        fail.error,
        Error::MassMatrixNotPositiveDefinite {
            t: 0.5,
            coordinate: 0,
            pivot: 0.0
        }
    );
    assert_eq!(fail.partial.t, vec![0.5]);
    assert_eq!(fail.t_reached(), Some(0.5));
}

#[test]
fn an_error_from_the_right_hand_side_is_returned_unchanged() {
    struct Refuses;
    impl OdeSystem<1> for Refuses {
        fn rhs(&self, t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
            if x[0] > 2.0 {
                Err(Error::OutOfRange {
                    quantity: "stroke".into(),
                    value: x[0],
                    valid: format!("[0, 2] m (t = {t})"),
                })
            } else {
                Ok(vector![1.0])
            }
        }
    }
    let problem = Problem::new(0.0, vector![0.0], 5.0).unwrap();
    for fail in [
        Dopri5::default().solve(&Refuses, &problem).unwrap_err(),
        Rk4::new(0.1)
            .unwrap()
            .solve(&Refuses, &problem)
            .unwrap_err(),
    ] {
        assert!(
            matches!(fail.error, Error::OutOfRange { ref quantity, .. } if quantity == "stroke")
        );
        let last = fail.partial.final_state().unwrap()[0];
        assert!(last <= 2.0 + 1e-12);
        assert!(std::error::Error::source(&fail).is_some());
    }
}

#[test]
fn a_non_finite_event_function_is_an_error() {
    struct Line;
    impl OdeSystem<1> for Line {
        fn rhs(&self, _t: f64, _x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
            Ok(vector![-1.0])
        }
    }
    let problem = Problem::new(0.0, vector![1.0], 3.0)
        .unwrap()
        .with_event(Event::new(|_t, x: &SVector<f64, 1>| x[0].sqrt() - 0.5));
    let fail = Rk4::new(0.1).unwrap().solve(&Line, &problem).unwrap_err();
    let Error::NonFinite { t, quantity } = fail.error else {
        panic!("expected NonFinite");
    };
    assert_eq!(quantity, "event function 0");
    assert!(t > 1.0 && t < 1.11);
    // The recorded crossing of √x = 0.5 (x = 0.25 at t = 0.75) survives in the partial result.
    assert_eq!(fail.partial.events.len(), 1);
    assert!((fail.partial.events[0].t - 0.75).abs() < 1e-12);
}

fn option_error(o: Options) -> String {
    match Dopri5::new(o) {
        Ok(_) => String::from("accepted"),
        Err(e) => {
            assert!(matches!(e, Error::InvalidOption { .. }), "{e:?}");
            e.to_string()
        }
    }
}

#[test]
fn options_that_make_no_sense_are_refused_with_their_name() {
    let d = Options::default;
    let cases = [
        (d().rtol(0.0), "rtol"),
        (d().rtol(-1e-6), "rtol"),
        (d().rtol(f64::NAN), "rtol"),
        (d().rtol(1e-20), "rtol"),
        (d().rtol(f64::INFINITY), "rtol"),
        (d().rtol_per_component(&[1e-6, 0.0]), "rtol"),
        (d().rtol_per_component(&[]), "rtol"),
        (d().atol(-1.0), "atol"),
        (d().atol(f64::NAN), "atol"),
        (d().atol_per_component(&[1e-6, -1.0]), "atol"),
        (d().max_steps(0), "max_steps"),
        (d().max_step(0.0), "max_step"),
        (d().max_step(-1.0), "max_step"),
        (d().max_step(f64::NAN), "max_step"),
        (d().initial_step(0.0), "initial_step"),
        (d().initial_step(f64::INFINITY), "initial_step"),
        (d().fixed_step(-0.1), "fixed_step"),
        (d().fixed_step(f64::NAN), "fixed_step"),
        (d().safety(0.0), "safety"),
        (d().safety(1.0), "safety"),
        (d().step_ratio_bounds(0.0, 10.0), "step_ratio_bounds.min"),
        (d().step_ratio_bounds(0.2, 0.5), "step_ratio_bounds.max"),
        (
            d().step_ratio_bounds(0.2, f64::INFINITY),
            "step_ratio_bounds.max",
        ),
        (d().beta(-0.01), "beta"),
        (d().beta(0.3), "beta"),
    ];
    for (o, name) in cases {
        let msg = option_error(o);
        assert!(msg.contains(&format!("`{name}`")), "{name}: {msg}");
    }
    assert_eq!(
        option_error(d().atol(0.0).max_step(f64::INFINITY)),
        "accepted"
    );

    for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let e = Rk4::new(h).unwrap_err();
        assert!(e.to_string().contains("`h`"), "{e}");
    }

    // A fixed step too small to advance t is refused when the span is known.
    let p = Problem::new(1e6, vector![1.0], 1e6 + 1.0).unwrap();
    let fail = Rk4::new(1e-12).unwrap().solve(&Blowup, &p).unwrap_err();
    assert!(fail.error.to_string().contains("`h`") && fail.partial.is_empty());
    let fail = Dopri5::new(d().fixed_step(1e-12))
        .unwrap()
        .solve(&Blowup, &p)
        .unwrap_err();
    assert!(fail.error.to_string().contains("`fixed_step`"));

    // Per-component tolerances of the wrong length: refused at solve time, nothing integrated.
    let solver = Dopri5::new(d().atol_per_component(&[1e-6; 3])).unwrap();
    let fail = solver
        .solve(&Blowup, &Problem::new(0.0, vector![1.0], 0.5).unwrap())
        .unwrap_err();
    assert!(
        fail.error.to_string().contains("atol_per_component"),
        "{}",
        fail.error
    );
    assert!(fail.partial.is_empty() && fail.t_reached().is_none());
    assert!(fail.partial.dense(0.1).is_err());
}

#[test]
fn problems_that_make_no_sense_are_refused() {
    let x0 = vector![1.0];
    let bad_span = [
        (f64::NAN, 1.0, "t0"),
        (f64::INFINITY, 1.0, "t0"),
        (0.0, f64::NAN, "t_end"),
        (0.0, f64::INFINITY, "t_end"),
        (0.0, 0.0, "t_end"),
        // (1.0, 0.0) is a backward run now (tests/integrate_lagrangian_route.rs).
        (1.0, 1.0, "t_end"),
    ];
    for (t0, t1, name) in bad_span {
        let e = Problem::new(t0, x0, t1).unwrap_err();
        assert!(e.to_string().contains(&format!("`{name}`")), "{e}");
    }
    assert!(matches!(
        Problem::new(0.0, vector![f64::NAN], 1.0).unwrap_err(),
        Error::NonFinite { .. }
    ));
    let p = || Problem::<1, 1>::new(0.0, x0, 1.0).unwrap();
    assert!(p().with_stop_times(&[0.5, f64::NAN]).is_err());
    assert!(p().with_output_times(&[0.5, 1.5]).is_err());
    assert!(p().with_output_times(&[-0.1]).is_err());
    assert!(p().with_output_times(&[f64::INFINITY]).is_err());
    assert_eq!(
        p().with_output_times(&[1.0, 0.0, 0.5])
            .unwrap()
            .output_times(),
        Some(&[0.0, 0.5, 1.0][..])
    );
    // The Lagrangian shortcut refuses the same things, as a Failure with nothing integrated.
    let fail = Dopri5::default()
        .solve_lagrangian(
            &Coupled,
            0.0,
            &vector![0.0, 0.0],
            &vector![f64::NAN, 0.0],
            0.5,
        )
        .unwrap_err();
    assert!(matches!(fail.error, Error::NonFinite { .. }) && fail.partial.is_empty());

    // Dense output outside the span.
    let sol = Rk4::new(0.1)
        .unwrap()
        .solve(&Blowup, &Problem::new(0.0, x0, 0.5).unwrap())
        .unwrap();
    for t in [-0.1, 0.6, f64::NAN] {
        assert!(matches!(sol.dense(t), Err(Error::OutOfRange { .. })));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]
    /// Any combination of numbers, sensible or not, gives Ok or Err, never a panic.
    #[test]
    fn no_input_panics(
        t0 in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), -10.0..10.0f64],
        span in prop_oneof![Just(f64::NAN), Just(-1.0), Just(0.0), 1e-12..5.0f64],
        x0 in prop_oneof![Just(f64::NAN), Just(1e300), -2.0..2.0f64],
        rtol in prop_oneof![Just(0.0), Just(f64::NAN), 1e-16..1.0f64],
        h in prop_oneof![Just(0.0), Just(f64::NAN), Just(1e-12), 1e-4..10.0f64],
        stop in prop_oneof![Just(f64::NAN), -10.0..20.0f64],
    ) {
        let problem = Problem::new(t0, vector![x0], t0 + span)
            .and_then(|p| p.with_stop_times(&[stop]))
            .map(|p| p.with_event(Event::new(|_t, x: &SVector<f64, 1>| x[0] - 1.5)));
        if let Ok(problem) = problem {
            if let Ok(s) = Dopri5::new(Options::default().rtol(rtol).atol(rtol).max_steps(2000)) {
                let _ = s.solve(&Blowup, &problem);
            }
            // A step too fine for max_steps is refused before the run, not run out of memory.
            if let Ok(s) = Rk4::new(h) {
                let _ = s.max_steps(100_000).solve(&Blowup, &problem);
            }
        }
    }
}

#[test]
fn fixed_steps_beyond_max_steps_are_refused_up_front() {
    let problem = Problem::new(0.0, vector![0.0], 10.0).unwrap();
    let err = Rk4::new(1e-12)
        .unwrap()
        .solve(&Blowup, &problem)
        .unwrap_err();
    assert!(err.partial.is_empty());
    match &err.error {
        Error::InvalidOption {
            name,
            value,
            expected,
        } => {
            assert_eq!(name, "h");
            assert_eq!(*value, 1e-12);
            assert!(expected.contains("max_steps = 10000000"), "{expected}");
        }
        other => panic!("expected InvalidOption, got {other:?}"),
    }
    // Dopri5's fixed-step mode uses its own max_steps.
    let solver = Dopri5::new(Options::default().fixed_step(1e-3).max_steps(100)).unwrap();
    let err = solver.solve(&Blowup, &problem).unwrap_err();
    assert!(matches!(&err.error, Error::InvalidOption { name, .. } if name == "fixed_step"));
}
