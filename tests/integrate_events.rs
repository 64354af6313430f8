//! Events located against analytic crossing times, and stop times landed exactly.

use lagrangian::integrate::{
    Direction, Dopri5, Event, OdeSystem, Options, Problem, Rk4, SecondOrder, Solver, StopReason,
};
use lagrangian::nalgebra::{vector, SVector};
use lagrangian::{DualScalar, Error, Lagrangian};
use std::cell::RefCell;
use std::f64::consts::PI;

/// A ball thrown upwards: (y, v)' = (v, −g). The solution is quadratic in t, which both
/// methods and both interpolants reproduce exactly, so the located event times can be compared
/// with the analytic ones at the root-finder's own accuracy.
struct Ball {
    g: f64,
}

impl OdeSystem<2> for Ball {
    fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
        Ok(vector![x[1], -self.g])
    }
}

fn ball_problem<'a>(h0: f64) -> Result<Problem<'a, 2, 1>, Error> {
    Ok(Problem::new(0.0, vector![0.0, 10.0], 5.0)?
        // 0: passing height h0 on the way up (recorded only).
        .with_event(
            Event::new(move |_t, x: &SVector<f64, 2>| x[0] - h0).direction(Direction::Rising),
        )
        // 1: passing height h0 on the way down: ends the run.
        .with_event(
            Event::new(move |_t, x: &SVector<f64, 2>| x[0] - h0)
                .direction(Direction::Falling)
                .terminal(true),
        ))
}

fn check_ball<S: Solver>(solver: &S) -> Result<(), Error> {
    let (g, v0, h0): (f64, f64, f64) = (9.81, 10.0, 3.0);
    let disc = (v0 * v0 - 2.0 * g * h0).sqrt();
    let (t_up, t_down) = ((v0 - disc) / g, (v0 + disc) / g);
    let sol = solver.solve(&Ball { g }, &ball_problem(h0)?)?;
    assert_eq!(sol.stop, StopReason::Event(1));
    assert_eq!(sol.events.len(), 2);
    let (up, down) = (&sol.events[0], &sol.events[1]);
    assert_eq!((up.index, down.index), (0, 1));
    println!(
        "event time errors: rising {:.2e}, falling {:.2e}",
        up.t - t_up,
        down.t - t_down
    );
    assert!((up.t - t_up).abs() < 1e-12, "{} vs {t_up}", up.t);
    assert!((down.t - t_down).abs() < 1e-12, "{} vs {t_down}", down.t);
    assert!((up.x[0] - h0).abs() < 1e-12 && (up.x[1] - disc).abs() < 1e-11);
    assert!((down.x[1] + disc).abs() < 1e-11);
    // The run ends at the terminal event: last point, span end and final state are the event.
    assert_eq!(*sol.t.last().unwrap(), down.t);
    assert_eq!(sol.span(), Some((0.0, down.t)));
    assert_eq!(sol.final_state(), Some(down.x));
    assert!(sol.dense(down.t + 1e-9).is_err());
    assert!(sol.dense(down.t).is_ok());
    Ok(())
}

#[test]
fn ball_crossings_located_to_1e_12_dopri5() -> Result<(), Error> {
    // The error estimate of a quadratic solution is zero, so without a step limit the steps grow
    // tenfold until one spans both crossings and neither is seen (g has the same sign at both
    // ends): `max_step` is how a user bounds the interval an event can hide in.
    let unbounded = Dopri5::new(Options::default().rtol(1e-6).atol(1e-6))?
        .solve(&Ball { g: 9.81 }, &ball_problem(3.0)?)?;
    assert_eq!(unbounded.stop, StopReason::Finished);
    check_ball(&Dopri5::new(
        Options::default().rtol(1e-6).atol(1e-6).max_step(0.1),
    )?)
}

#[test]
fn ball_crossings_located_to_1e_12_rk4() -> Result<(), Error> {
    check_ball(&Rk4::new(0.1)?)
}

struct Oscillator;
impl OdeSystem<2> for Oscillator {
    fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
        Ok(vector![x[1], -x[0]])
    }
}

#[test]
fn directions_select_the_right_crossings_of_cos_t() -> Result<(), Error> {
    // x = cos t crosses zero at (k + ½)π: falling for even k, rising for odd k.
    let t_end = 10.0 * PI + 0.1;
    let problem = Problem::new(0.0, vector![1.0, 0.0], t_end)?
        .with_event(Event::new(|_t, x: &SVector<f64, 2>| x[0]))
        .with_event(Event::new(|_t, x: &SVector<f64, 2>| x[0]).direction(Direction::Rising))
        .with_event(Event::new(|_t, x: &SVector<f64, 2>| x[0]).direction(Direction::Falling));
    let solver = Dopri5::new(Options::default().rtol(1e-12).atol(1e-12))?;
    let sol = solver.solve(&Oscillator, &problem)?;
    assert_eq!(sol.stop, StopReason::Finished);
    let of = |i: usize| -> Vec<f64> {
        sol.events
            .iter()
            .filter(|e| e.index == i)
            .map(|e| e.t)
            .collect()
    };
    let (both, rising, falling) = (of(0), of(1), of(2));
    assert_eq!((both.len(), rising.len(), falling.len()), (10, 5, 5));
    let mut worst: f64 = 0.0;
    for (k, t) in both.iter().enumerate() {
        worst = worst.max((t - (k as f64 + 0.5) * PI).abs());
    }
    for (k, t) in rising.iter().enumerate() {
        worst = worst.max((t - (2.0 * k as f64 + 1.5) * PI).abs());
    }
    for (k, t) in falling.iter().enumerate() {
        worst = worst.max((t - (2.0 * k as f64 + 0.5) * PI).abs());
    }
    println!("cos t zero crossings, rtol 1e-12: worst time error {worst:.2e}");
    // Limited by the integration error (≈ 1e-11 over 5 periods at this tolerance), not by the
    // root finder.
    assert!(worst < 1e-10, "{worst:e}");
    // Events are stored in time order.
    assert!(sol.events.windows(2).all(|w| w[0].t <= w[1].t));
    Ok(())
}

#[test]
fn zero_at_t0_counts_when_g_leaves_it_and_touching_zero_counts_once() -> Result<(), Error> {
    // x = sin t starts at a zero that it leaves rising: an event at t0 (SciPy's rule, see
    // docs/integrators.md), then its zeros at π, 2π.
    let problem = Problem::new(0.0, vector![0.0, 1.0], 7.0)?
        .with_event(Event::new(|_t, x: &SVector<f64, 2>| x[0]));
    let sol = Rk4::new(0.01)?.solve(&Oscillator, &problem)?;
    let times: Vec<f64> = sol.events.iter().map(|e| e.t).collect();
    assert_eq!(times.len(), 3, "{times:?}");
    assert_eq!(times[0], 0.0);
    assert!((times[1] - PI).abs() < 1e-9 && (times[2] - 2.0 * PI).abs() < 1e-9);
    // Falling only: the rise from zero at t0 does not count.
    let problem = Problem::new(0.0, vector![0.0, 1.0], 7.0)?.with_event(
        Event::new(|_t, x: &SVector<f64, 2>| x[0])
            .direction(lagrangian::integrate::Direction::Falling),
    );
    let sol = Rk4::new(0.01)?.solve(&Oscillator, &problem)?;
    assert_eq!(sol.events.len(), 1);
    assert!((sol.events[0].t - PI).abs() < 1e-9);

    // An event function that is exactly zero at a step end (g = t − 0.5 on a grid of 0.25) is
    // reported at that step end, once.
    let problem = Problem::new(0.0, vector![0.0, 1.0], 1.0)?
        .with_event(Event::new(|t, _x: &SVector<f64, 2>| t - 0.5));
    let sol = Rk4::new(0.25)?.solve(&Oscillator, &problem)?;
    assert_eq!(sol.events.len(), 1);
    assert_eq!(sol.events[0].t, 0.5);
    Ok(())
}

#[test]
fn output_times_stop_at_a_terminal_event() -> Result<(), Error> {
    let grid: Vec<f64> = (0..=50).map(|i| i as f64 * 0.1).collect();
    let problem = ball_problem(3.0)?
        .with_output_times(&grid)?
        .record_steps(true);
    let sol = Dopri5::new(Options::default().max_step(0.2))?.solve(&Ball { g: 9.81 }, &problem)?;
    let t_ev = sol.events[1].t;
    assert!(sol.t.iter().all(|&t| t <= t_ev));
    assert_eq!(sol.t.len(), grid.iter().filter(|&&t| t <= t_ev).count());
    assert_eq!(*sol.steps_t.last().unwrap(), t_ev);
    assert_eq!(sol.steps_t.len(), sol.steps_x.len());
    Ok(())
}

/// A block of mass m pushed by a motor force F0 until t = 20, coasting until t = 30, then braked
/// by −F0 until t = 40: a Lagrangian whose generalised force is discontinuous in t.
struct Block {
    m: f64,
    f0: f64,
    /// `true`: the switches use `t < t_s`; `false`: `t <= t_s`. The integrator never evaluates
    /// the force at a stop time, so both must give the same trajectory.
    strict: bool,
}

impl Lagrangian<1> for Block {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
        qd[0] * qd[0] * (0.5 * self.m)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>) -> D {
        D::from(0.0)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        _q: &SVector<D, 1>,
        _qd: &SVector<D, 1>,
    ) -> SVector<D, 1> {
        let t = t.re();
        let before = |ts: f64| if self.strict { t < ts } else { t <= ts };
        if before(20.0) {
            vector![D::from(self.f0)]
        } else if before(30.0) {
            vector![D::zero()]
        } else {
            vector![D::from(-self.f0)]
        }
    }
}

/// Exact position and velocity of the block (piecewise uniformly accelerated motion).
fn block_exact(m: f64, f0: f64, t: f64) -> (f64, f64) {
    let a = f0 / m;
    let (x20, v20) = (0.5 * a * 400.0, a * 20.0);
    let x30 = x20 + v20 * 10.0;
    if t <= 20.0 {
        (0.5 * a * t * t, a * t)
    } else if t <= 30.0 {
        (x20 + v20 * (t - 20.0), v20)
    } else {
        let s = t - 30.0;
        (x30 + v20 * s - 0.5 * a * s * s, v20 - a * s)
    }
}

#[test]
fn stop_times_are_landed_exactly_and_the_discontinuous_force_is_exact() -> Result<(), Error> {
    for strict in [true, false] {
        let block = Block {
            m: 2.0,
            f0: 3.0,
            strict,
        };
        let x0 = SecondOrder::<Block, 1>::state(&vector![0.0], &vector![0.0]);
        let problem = Problem::new(0.0, x0, 40.0)?.with_stop_times(&[30.0, 20.0])?;
        let system = SecondOrder::new(&block);
        let dopri = Dopri5::new(Options::default().rtol(1e-8).atol(1e-8))?;
        let rk4 = Rk4::new(0.3)?;
        for name in ["dopri5", "rk4"] {
            let sol = if name == "dopri5" {
                dopri.solve(&system, &problem)?
            } else {
                rk4.solve(&system, &problem)?
            };
            for ts in [20.0, 30.0, 40.0] {
                assert!(
                    sol.t.contains(&ts),
                    "{name}: stop time {ts} not landed exactly"
                );
            }
            let mut worst: f64 = 0.0;
            for i in 0..sol.len() {
                let (xe, ve) = block_exact(2.0, 3.0, sol.t[i]);
                worst = worst
                    .max((sol.q(i)[0] - xe).abs())
                    .max((sol.qd(i)[0] - ve).abs());
            }
            println!(
                "{name} (strict = {strict}): worst error {worst:.2e}, {:?}",
                sol.stats
            );
            // Piecewise quadratic motion is reproduced exactly by both methods when no step
            // straddles a switch: only rounding remains (positions reach 1e3).
            assert!(worst < 1e-10, "{name}: {worst:e}");
        }
    }
    Ok(())
}

#[test]
fn without_stop_times_the_switches_cost_accuracy_and_steps() -> Result<(), Error> {
    // The same block without stop times: the controller has to find each switch by rejecting
    // steps, and the step straddling it is only accurate to the tolerance.
    let block = Block {
        m: 2.0,
        f0: 3.0,
        strict: true,
    };
    let x0 = SecondOrder::<Block, 1>::state(&vector![0.0], &vector![0.0]);
    let solver = Dopri5::new(Options::default().rtol(1e-8).atol(1e-8))?;
    let mut results = vec![];
    for stops in [&[20.0, 30.0][..], &[]] {
        let problem = Problem::new(0.0, x0, 40.0)?.with_stop_times(stops)?;
        let sol = solver.solve(&SecondOrder::new(&block), &problem)?;
        let (xe, ve) = block_exact(2.0, 3.0, 40.0);
        let x = sol.final_state().unwrap();
        let err = (x[(0, 0)] - xe).abs().max((x[(0, 1)] - ve).abs());
        println!("stop times {stops:?}: end error {err:.2e}, {:?}", sol.stats);
        results.push((err, sol.stats.rhs_evals));
    }
    let ((e_with, n_with), (e_without, n_without)) = (results[0], results[1]);
    assert!(
        e_without > 100.0 * e_with.max(1e-14),
        "{e_without:e} vs {e_with:e}"
    );
    assert!(n_without > n_with, "{n_without} vs {n_with}");
    Ok(())
}

/// Records every time at which the right-hand side is evaluated.
struct Recorder<'a> {
    times: &'a RefCell<Vec<f64>>,
}

impl OdeSystem<1> for Recorder<'_> {
    fn rhs(&self, t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        self.times.borrow_mut().push(t);
        Ok(vector![if t < 1.0 { -x[0] } else { 2.0 * x[0] }])
    }
}

#[test]
fn no_evaluation_at_or_across_a_stop_time_and_a_fresh_start_after_it() -> Result<(), Error> {
    let times = RefCell::new(Vec::new());
    let problem = Problem::new(0.0, vector![1.0], 2.0)?.with_stop_times(&[1.0, 5.0, -1.0])?;
    assert_eq!(problem.stop_times(), &[1.0]);
    let sol = Dopri5::new(Options::default().rtol(1e-9).atol(1e-12))?
        .solve(&Recorder { times: &times }, &problem)?;
    let ts = times.borrow();
    assert!(!ts.contains(&1.0), "evaluated at the stop time itself");
    let first_after = ts.iter().position(|&t| t > 1.0).unwrap();
    assert!(ts[..first_after].iter().all(|&t| t < 1.0));
    assert!(ts[first_after..].iter().all(|&t| t > 1.0));
    // The restart: a fresh first stage and a fresh HINIT probe in each segment, then 6
    // evaluations per attempted step (no FSAL reuse across the stop time).
    let s = sol.stats;
    assert_eq!(s.rhs_evals, 2 * 2 + 6 * (s.accepted + s.rejected));
    // x = e^{−t} to t = 1, then e^{−1}·e^{2(t−1)}.
    let exact = (-1.0f64).exp() * 2.0f64.exp();
    let end = sol.final_state().unwrap()[0];
    assert!((end - exact).abs() < 1e-8 * exact, "{end} vs {exact}");
    drop(ts);

    // RK4: 4 per step, one fresh first stage per segment.
    times.borrow_mut().clear();
    let sol = Rk4::new(0.1)?.solve(&Recorder { times: &times }, &problem)?;
    assert_eq!(sol.stats.rhs_evals, 4 * sol.stats.accepted + 2);
    assert_eq!(sol.stats.accepted, 20);
    assert!(!times.borrow().contains(&1.0));
    Ok(())
}

#[test]
fn stop_times_with_output_times_keep_both_records() -> Result<(), Error> {
    let grid = [0.0, 0.5, 1.0, 1.5, 2.0];
    let problem = Problem::new(0.0, vector![1.0], 2.0)?
        .with_stop_times(&[1.25])?
        .with_output_times(&grid)?
        .record_steps(true);
    let times = RefCell::new(Vec::new());
    let sol = Rk4::new(0.1)?.solve(&Recorder { times: &times }, &problem)?;
    assert_eq!(sol.t, grid);
    assert!(sol.steps_t.contains(&1.25));
    assert_eq!(sol.steps_t[0], 0.0);
    assert_eq!(*sol.steps_t.last().unwrap(), 2.0);
    // Output at a step end is the step's state itself.
    let i = sol.steps_t.iter().position(|&t| t == 1.0).unwrap();
    assert_eq!(sol.x[2], sol.steps_x[i]);
    Ok(())
}

#[test]
fn stop_times_one_ulp_apart_are_landed_without_underflow() -> Result<(), Error> {
    let t1 = 1.0f64;
    let t2 = t1.next_up();
    let t3 = t2.next_up();
    let problem = Problem::new(0.0, vector![1.0], 2.0)?.with_stop_times(&[t1, t2, t3])?;
    let times = RefCell::new(Vec::new());
    for sol in [
        Dopri5::default().solve(&Recorder { times: &times }, &problem)?,
        Rk4::new(0.1)?.solve(&Recorder { times: &times }, &problem)?,
    ] {
        for t in [t1, t2, t3, 2.0] {
            assert!(sol.t.contains(&t), "{t} not landed");
        }
    }
    Ok(())
}

/// Problems and events can be shared by threads (issue 15, item 5): their closures are
/// `Send + Sync`, so a study can hand one problem to many workers. A compile-time check.
#[test]
fn problems_and_events_are_send_and_sync() {
    fn shared<T: Send + Sync>() {}
    shared::<lagrangian::integrate::Problem<'static, 2, 1>>();
    shared::<lagrangian::integrate::Event<'static, 2, 1>>();
    shared::<lagrangian::integrate::LagrangianProblem<'static, 2>>();
    shared::<lagrangian::integrate::LagrangianEvent<'static, 2>>();
    shared::<lagrangian::integrate::Solution<2, 2>>();
}
