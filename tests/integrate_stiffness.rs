//! Hairer's stiffness test in `Dopri5` (`Stats::stiffness_detected_at`): it fires on a problem
//! whose step is held at the edge of the stability region, and not on smooth non-stiff ones.

use lagrangian::integrate::{Dopri5, OdeSystem, Options, Problem, Solver};
use lagrangian::nalgebra::{vector, SVector};
use lagrangian::Error;

/// `y′ = −λ (y − cos t)`: after a transient of 1/λ the solution follows cos t smoothly, and an
/// explicit method's step is capped near 3.3/λ by stability alone.
struct StiffRelaxation {
    lambda: f64,
}

impl OdeSystem<1> for StiffRelaxation {
    fn rhs(&self, t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        Ok(vector![-self.lambda * (x[0] - t.cos())])
    }
}

/// The harmonic oscillator `x″ = −x`: `h·|λ| = h`, far inside the stability region.
struct Oscillator;

impl OdeSystem<2> for Oscillator {
    fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
        Ok(vector![x[1], -x[0]])
    }
}

#[test]
fn a_stability_limited_problem_is_reported_stiff() -> Result<(), Error> {
    let lambda = 1e4;
    let sol = Dopri5::new(Options::default().rtol(1e-6).atol(1e-6))?.solve(
        &StiffRelaxation { lambda },
        &Problem::new(0.0, vector![0.0], 5.0)?,
    )?;
    // Stability-limited: the mean step is close to 3.3/λ, far below what accuracy needs.
    let mean_step = 5.0 / sol.stats.accepted as f64;
    assert!(
        (2.0 / lambda..3.6 / lambda).contains(&mean_step),
        "mean step {mean_step:e}"
    );
    let t = sol
        .stats
        .stiffness_detected_at
        .expect("the test must fire on a stability-limited run");
    // The first test is after 1000 accepted steps (t ≈ 0.3 s here), and it then fires at each
    // of the next 14 steps.
    assert!((0.2..0.5).contains(&t), "detected at t = {t}");
    Ok(())
}

#[test]
fn a_smooth_problem_is_not_reported_stiff() -> Result<(), Error> {
    // Well over 1000 accepted steps, so that the test runs many times.
    let sol = Dopri5::new(Options::default().rtol(1e-10).atol(1e-10))?
        .solve(&Oscillator, &Problem::new(0.0, vector![1.0, 0.0], 2000.0)?)?;
    assert!(sol.stats.accepted > 5000, "{} steps", sol.stats.accepted);
    assert_eq!(sol.stats.stiffness_detected_at, None);
    // The same stiff problem with a mild λ is not stiff either: accuracy, not stability,
    // sets the step.
    let sol = Dopri5::new(Options::default().rtol(1e-10).atol(1e-10))?.solve(
        &StiffRelaxation { lambda: 1.0 },
        &Problem::new(0.0, vector![0.0], 2000.0)?,
    )?;
    assert!(sol.stats.accepted > 1000, "{} steps", sol.stats.accepted);
    assert_eq!(sol.stats.stiffness_detected_at, None);
    Ok(())
}
