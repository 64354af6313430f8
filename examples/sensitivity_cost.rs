//! One run of the pile press's first 2 s, plain or with P = 4 forward sensitivities
//! (`m4, S1, K, θ1`), so that the cost of the sensitivities can be counted in instructions
//! (which do not depend on the machine's load):
//!
//! ```text
//! cargo build --release --example sensitivity_cost
//! for case in none plain generic sens4 sens4-rodas4 plain-rodas4; do
//!   valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.sens.$case \
//!     target/release/examples/sensitivity_cost $case
//! done
//! ```
//!
//! A run's instructions are its total (`Collected`) less that of `none` (start-up and the
//! model's construction). `plain` is the model's own right-hand side (its structured
//! `kinematics` route), `generic` the same equations by the parametric energies on the generic
//! route (`AtParameters`, what the sensitivity runs differentiate), `sens4` the run with the
//! sensitivities in its state and error control (Dopri5 at rtol = atol = 1e-8 for all three);
//! `plain-rodas4` and `sens4-rodas4` the same with Rodas4. Each prints its step and right-hand
//! side counts, so that a ratio per evaluation can be formed as well. `docs/sensitivities.md`
//! reports the figures.

use lagrangian::integrate::{Dopri5, Options, Problem, Rodas4, SecondOrder, Solver, Stats};
use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use lagrangian::sensitivity::run::{solve_rodas4, Sensitivities};
use lagrangian::sensitivity::{AtParameters, Parametric, Subset};
use lagrangian::Error;
use std::process::ExitCode;

const T_END: f64 = 2.0;
const TOL: f64 = 1e-8;

fn run(case: &str) -> Result<Option<Stats>, Error> {
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let (q0, qd0) = m.static_equilibrium();
    let stops: Vec<f64> = m.stop_times().into_iter().filter(|t| *t < T_END).collect();
    let dopri = Dopri5::new(Options::default().rtol(TOL).atol(TOL).max_steps(10_000_000))?;
    let rodas = Rodas4::new(
        Rodas4::default_options()
            .rtol(TOL)
            .atol(TOL)
            .max_steps(10_000_000),
    )?;
    let plain_problem = || {
        Problem::new(0.0, SecondOrder::<PilePress, 6>::state(&q0, &qd0), T_END)
            .and_then(|p| p.with_stop_times(&stops))
    };
    let four = Subset::<_, 10, 4>::new(&m, [2, 6, 8, 3])?;
    let sys = Sensitivities::<_, 6, 4, 10>::new(&four)?;
    let sens_problem =
        || Problem::new(0.0, sys.state(&q0, &qd0), T_END).and_then(|p| p.with_stop_times(&stops));
    let stats = match case {
        "none" => return Ok(Some(Stats::default())),
        "plain" => {
            dopri
                .solve_second_order(&SecondOrder::new(&m), &plain_problem()?)
                .map_err(|f| f.error)?
                .stats
        }
        "generic" => {
            let at = AtParameters::new(&m, m.parameters())?;
            dopri
                .solve(&SecondOrder::new(&at), &plain_problem()?)
                .map_err(|f| f.error)?
                .stats
        }
        "sens4" => {
            dopri
                .solve(&sys, &sens_problem()?)
                .map_err(|f| f.error)?
                .stats
        }
        "plain-rodas4" => {
            rodas
                .solve_second_order(&SecondOrder::new(&m), &plain_problem()?)
                .map_err(|f| f.error)?
                .stats
        }
        "sens4-rodas4" => {
            solve_rodas4(&rodas, &sys, &sens_problem()?)
                .map_err(|f| f.error)?
                .stats
        }
        _ => return Ok(None),
    };
    Ok(Some(stats))
}

fn main() -> ExitCode {
    let case = std::env::args().nth(1).unwrap_or_default();
    match run(&case) {
        Ok(Some(s)) => {
            println!(
                "{case}: {} accepted steps, {} rejected, {} right-hand sides",
                s.accepted, s.rejected, s.rhs_evals
            );
            ExitCode::SUCCESS
        }
        Ok(None) => {
            eprintln!("usage: sensitivity_cost none|plain|generic|sens4|plain-rodas4|sens4-rodas4");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
