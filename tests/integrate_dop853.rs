//! `Dop853` (Hairer's DOP853): the step counts of Hairer's driver `dr_dop853.f`, the orders of
//! the method (8) and of its dense output (7) against closed forms, events, output times and a
//! failure that keeps the trajectory, as for `Dopri5`.

use lagrangian::integrate::{
    Direction, Dop853, Event, OdeSystem, Options, Problem, Solver, StopReason,
};
use lagrangian::nalgebra::{vector, SVector};
use lagrangian::Error;

/// Van der Pol in Hairer's scaling: y1' = y2, y2' = ((1 − y1²)·y2 − y1)/ε.
struct VanDerPol {
    eps: f64,
}
impl OdeSystem<2> for VanDerPol {
    fn rhs(&self, _t: f64, y: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
        Ok(vector![
            y[1],
            ((1.0 - y[0] * y[0]) * y[1] - y[0]) / self.eps
        ])
    }
}

/// Hairer's driver `dr_dop853.f` (distributed with `dop853.f`) integrates van der Pol with
/// ε = 1e-3 from y(0) = (2, 0) to t = 2 at `rtol = atol = 1e-9`, with dop853.f's defaults
/// (HINIT, step ratio in [0.333, 6], β = 0), dense output (`IOUT = 3`) at t = 0.1, 0.2, …, and
/// prints `fcn= 17552 step= 1468 accpt= 1345 rejct= 122` and y(2) = (0.1763234540E+01,
/// −0.8356886819E+00). Those figures are not on Hairer's page: they are the golden values of a
/// public test suite that compiles Hairer's drivers with gfortran (-O0, no FMA contraction) and
/// checks its C translations against them (the `hairer_drivers` test of a C file whose header
/// reads "Hairer's example drivers (fortran/dr_dopri5.f, dr_dop853.f), built with gfortran").
/// The same suite's dr_dopri5 figures (fcn 1442, step 240, accpt 216, rejct 22) are the ones
/// `integrate_orbits::arenstorf_reproduces_hairers_dr_dop5_output` reproduces.
///
/// The counts differ by definition in two places, both accounted for exactly: dop853.f does not
/// count a rejection before the first accepted step (here 1468 − 1345 − 122 = 1 of them; we
/// count all), and with `IOUT = 3` it spends 3 evaluations on the dense output of each step
/// that passes an output time (19 of them: 0.1 … 1.9), which this run, asking for no
/// interpolant, does not make.
#[test]
fn van_der_pol_reproduces_hairers_dr_dop853_counts() -> Result<(), Error> {
    let sys = VanDerPol { eps: 1e-3 };
    let problem = Problem::new(0.0, vector![2.0, 0.0], 2.0)?;
    let solver = Dop853::new(Dop853::default_options().rtol(1e-9).atol(1e-9))?;
    let sol = solver.solve(&sys, &problem)?;
    let s = sol.stats;
    let y = sol.final_state().unwrap();
    println!(
        "dr_dop853: fcn {} (+57 dense = {}), steps {}, accepted {}, rejected {} (dop853.f counts \
         {}), y(2) = ({:.10e}, {:.10e})",
        s.rhs_evals,
        s.rhs_evals + 57,
        s.accepted + s.rejected,
        s.accepted,
        s.rejected,
        s.rejected - 1,
        y[0],
        y[1]
    );
    assert_eq!(s.accepted, 1345);
    assert_eq!(s.accepted + s.rejected, 1468);
    assert_eq!(s.rejected, 122 + 1);
    assert_eq!(s.rhs_evals + 3 * 19, 17552);
    // Printed as 0.dddddddddd·10^e: half a unit of the last digit.
    assert!((y[0] - 0.1763234540E+01).abs() <= 0.5e-9, "{}", y[0]);
    assert!((y[1] - -0.8356886819E+00).abs() <= 0.5e-10, "{}", y[1]);
    Ok(())
}

/// y' = y·cos t, y(0) = 1: y = exp(sin t).
struct ExpSin;
impl OdeSystem<1> for ExpSin {
    fn rhs(&self, t: f64, y: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        Ok(y * t.cos())
    }
}

fn exact(t: f64) -> f64 {
    t.sin().exp()
}

/// The slope of log(error) against log(step) between consecutive halvings.
fn slopes(errs: &[f64]) -> Vec<f64> {
    errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// The 8th order of the method: fixed steps h = 2/n over [0, 2], the end-point error against
/// the closed form falls by 2⁸ per halving of h.
#[test]
fn the_method_has_order_eight() -> Result<(), Error> {
    let problem = Problem::new(0.0, vector![1.0], 2.0)?;
    let errs: Vec<f64> = [4usize, 8, 16, 32]
        .iter()
        .map(|&n| {
            let sol = Dop853::new(Options::default().fixed_step(2.0 / n as f64))?
                .solve(&ExpSin, &problem)?;
            Ok((sol.final_state().unwrap()[0] - exact(2.0)).abs())
        })
        .collect::<Result<_, Error>>()?;
    let p = slopes(&errs);
    println!("DOP853 fixed-step end errors {errs:?}, slopes {p:.2?}");
    // Above rounding (errors > 1e-14) the slope is the order; allow the asymptotic drift.
    for (e, s) in errs.iter().skip(1).zip(&p) {
        if *e > 1e-14 {
            assert!((7.5..=8.8).contains(s), "slope {s} (errors {errs:?})");
        }
    }
    assert!(p.iter().any(|s| (7.5..=8.8).contains(s)));
    Ok(())
}

/// The 7th-order dense output: one step of size h from the exact initial value, the interpolant
/// at t = h/3 and 2h/3 against the closed form; its error (local, O(h⁸)) falls by 2⁸ per
/// halving of h. The step's end point is 8th order (local error O(h⁹)).
#[test]
fn the_dense_output_has_order_seven() -> Result<(), Error> {
    let mut errs = vec![];
    for h in [0.8, 0.4, 0.2, 0.1] {
        let problem = Problem::new(0.0, vector![1.0], h)?.dense_output(true);
        let sol = Dop853::new(Options::default().fixed_step(h))?.solve(&ExpSin, &problem)?;
        assert_eq!(sol.stats.accepted, 1);
        // 11 trial stages + FSAL + 3 dense-output stages + f(t0).
        assert_eq!(sol.stats.rhs_evals, 16);
        let e = [h / 3.0, 2.0 * h / 3.0]
            .iter()
            .map(|&t| Ok((sol.dense(t)?[0] - exact(t)).abs()))
            .collect::<Result<Vec<f64>, Error>>()?
            .into_iter()
            .fold(0.0, f64::max);
        errs.push(e);
    }
    let p = slopes(&errs);
    println!("DOP853 dense output errors inside one step {errs:?}, slopes {p:.2?}");
    for s in &p {
        assert!((7.5..=8.8).contains(s), "slope {s} (errors {errs:?})");
    }
    Ok(())
}

/// x'' = −ω²x as a first-order system.
struct Oscillator {
    omega: f64,
}
impl OdeSystem<2> for Oscillator {
    fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
        Ok(vector![x[1], -self.omega * self.omega * x[0]])
    }
}

/// Output times are emitted by the 7th-order interpolant at the requested times, as with
/// `Dopri5`, and match cos(ωt).
#[test]
fn output_times_follow_the_closed_form() -> Result<(), Error> {
    let sys = Oscillator { omega: 2.0 };
    let grid: Vec<f64> = (0..=40).map(|i| i as f64 * 0.25).collect();
    let problem = Problem::new(0.0, vector![1.0, 0.0], 10.0)?.with_output_times(&grid)?;
    let sol =
        Dop853::new(Dop853::default_options().rtol(1e-11).atol(1e-11))?.solve(&sys, &problem)?;
    assert_eq!(sol.t, grid);
    let worst = sol
        .t
        .iter()
        .zip(&sol.x)
        .map(|(t, x)| (x[0] - (2.0 * t).cos()).abs())
        .fold(0.0, f64::max);
    println!(
        "oscillator output times: worst error {worst:.2e}, {} steps for {} outputs",
        sol.stats.accepted,
        grid.len()
    );
    assert!(worst < 1e-9, "{worst:e}");
    Ok(())
}

/// A terminal event located on the dense output: the first downward zero of cos(ωt) at
/// π/(2ω).
#[test]
fn a_terminal_event_is_located_on_the_dense_output() -> Result<(), Error> {
    let sys = Oscillator { omega: 2.0 };
    let problem = Problem::new(0.0, vector![1.0, 0.0], 10.0)?.with_event(
        Event::new(|_t, x: &SVector<f64, 2>| x[0])
            .direction(Direction::Falling)
            .terminal(true),
    );
    let sol =
        Dop853::new(Dop853::default_options().rtol(1e-12).atol(1e-12))?.solve(&sys, &problem)?;
    assert_eq!(sol.stop, StopReason::Event(0));
    let t_ev = sol.events[0].t;
    let expected = std::f64::consts::FRAC_PI_4;
    println!("event at {t_ev}, error {:.2e}", (t_ev - expected).abs());
    assert!((t_ev - expected).abs() < 1e-11, "{t_ev}");
    assert_eq!(sol.t.last().copied(), Some(t_ev));
    Ok(())
}

/// The right-hand side refuses t > 1 (a domain boundary): the run shrinks its steps towards
/// it, then fails with the right-hand side's error, keeping the exact solution computed up to
/// there.
struct Bounded;
impl OdeSystem<1> for Bounded {
    fn rhs(&self, t: f64, y: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        if t > 1.0 {
            return Err(Error::invalid_option("t", t, "t ≤ 1 (test domain)"));
        }
        Ok(y * t.cos())
    }
}

#[test]
fn a_failure_keeps_the_partial_trajectory() {
    let problem = Problem::new(0.0, vector![1.0], 2.0).unwrap();
    let fail = Dop853::new(Dop853::default_options().rtol(1e-10).atol(1e-10))
        .unwrap()
        .solve(&Bounded, &problem)
        .unwrap_err();
    println!("{}\n{:?}", fail.error, fail.partial.stats);
    let p = &fail.partial;
    assert_eq!(p.stop, StopReason::Failed);
    assert!(p.stats.stage_failures > 0);
    let reached = p.t.last().copied().unwrap();
    assert!(reached <= 1.0 && reached > 0.99, "reached {reached}");
    assert_eq!(fail.t_reached(), Some(reached));
    for (t, x) in p.t.iter().zip(&p.x) {
        assert!((x[0] - exact(*t)).abs() < 1e-9, "t = {t}");
    }
}

/// The pile press's 45-s paper scenario (ZYJ860B, every phase switch a stop time, no step
/// limit, no output times: the end state only), Dopri5 against Dop853 at matched accuracy.
/// For each Dopri5 tolerance τ ∈ {1e-9, 1e-12} its end-state error E against a tight reference
/// (Dop853 at 1e-14, checked against Dopri5 at 1e-14) is measured, then Dop853 is run at
/// tolerances τ·10^(k/4), k = −8 … 8, and the cheapest run with an error ≤ E is kept.
/// Evaluations, not time. Opt-in (a few seconds at the test profile's opt-level 2):
/// `cargo test --test suite integrate_dop853::pile_press -- --ignored --nocapture`.
#[cfg(feature = "models")]
#[test]
#[ignore = "a comparison of a few seconds; run with --ignored"]
fn pile_press_evaluations_at_matched_accuracy() -> Result<(), Error> {
    use lagrangian::integrate::{Dopri5, SecondOrder, Solution};
    use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
    use lagrangian::nalgebra::SMatrix;

    let press = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let (q0, qd0) = press.static_equilibrium();
    let t_end = press.scenario().t_end;
    let problem = Problem::new(0.0, SecondOrder::<PilePress, 6>::state(&q0, &qd0), t_end)?
        .with_stop_times(&press.stop_times())?;
    let system = SecondOrder::new(&press);
    let opts = |tol: f64| Options::default().rtol(tol).atol(tol).max_steps(10_000_000);
    let dopri = |tol: f64| -> Result<Solution<6, 2>, Error> {
        Ok(Dopri5::new(opts(tol))?.solve(&system, &problem)?)
    };
    let dop = |tol: f64| -> Result<Solution<6, 2>, Error> {
        let o = Dop853::default_options()
            .rtol(tol)
            .atol(tol)
            .max_steps(10_000_000);
        Ok(Dop853::new(o)?.solve(&system, &problem)?)
    };
    let end = |s: &Solution<6, 2>| s.final_state().unwrap();
    let reference = end(&dop(1e-14)?);
    // Mixed error, as the tolerances weigh it: |Δ| / max(|x_ref|, 1), worst component.
    let error = |x: &SMatrix<f64, 6, 2>| {
        x.iter()
            .zip(reference.iter())
            .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
            .fold(0.0, f64::max)
    };
    let check = dopri(1e-14)?;
    let ref_spread = error(&end(&check));
    println!("reference: Dop853 1e-14 against Dopri5 1e-14 differ by {ref_spread:.2e}");
    // 1e-9 only: at 1e-12 the reference itself is not good enough (Dop853 and Dopri5 at 1e-14
    // differ by 5.5e-12, more than Dopri5's own error of 4.5e-13 at 1e-12, which the check
    // below refuses); a 1e-12 comparison needs a better reference (extrapolation, or a run in
    // higher precision).
    for tau in [1e-9] {
        let d = dopri(tau)?;
        let e_d = error(&end(&d));
        assert!(
            ref_spread < 0.1 * e_d,
            "reference spread {ref_spread:e} against Dopri5's error {e_d:e} at {tau:e}"
        );
        let mut best: Option<(f64, f64, usize, usize)> = None;
        for k in -8..=8 {
            let tol = tau * 10f64.powf(f64::from(k) / 4.0);
            if tol < 2.3e-15 {
                continue;
            }
            let s = dop(tol)?;
            let e = error(&end(&s));
            if e <= e_d && best.is_none_or(|b| s.stats.rhs_evals < b.2) {
                best = Some((tol, e, s.stats.rhs_evals, s.stats.accepted));
            }
        }
        let same = dop(tau)?;
        println!(
            "[figure] pile press 45 s, Dopri5 tol {tau:e}: error {e_d:.2e}, {} evaluations \
             ({} accepted, {} rejected); Dop853 at the same tol: error {:.2e}, {} evaluations; \
             Dop853 cheapest with error ≤ Dopri5's: {best:?} (tol, error, evaluations, accepted)",
            d.stats.rhs_evals,
            d.stats.accepted,
            d.stats.rejected,
            error(&end(&same)),
            same.stats.rhs_evals,
        );
        assert!(
            best.is_some(),
            "no Dop853 run reached Dopri5's error {e_d:e}"
        );
    }
    Ok(())
}
