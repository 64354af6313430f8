//! Runs one of the eight timed cases of `benches/stiff.rs` once — the pile press or the boom
//! lift on its defaults or its stiff variant, with Dopri5 or Rodas4 at the bench's tolerances —
//! so that its cost can be counted in instructions, which do not depend on the load of the
//! machine:
//!
//! ```text
//! cargo build --release --example stiff_cost
//! for case in default stiff lift-default lift-stiff; do for solver in none dopri5 rodas4; do
//!   valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.$case.$solver \
//!     target/release/examples/stiff_cost $case $solver
//! done; done
//! ```
//!
//! The instructions of a run are the difference of its total (`Collected` in valgrind's
//! summary) and that of `none` (start-up and the model's construction). `docs/integrators.md`
//! reports the figures.
//!
//! Usage: `stiff_cost default|stiff|lift-default|lift-stiff none|dopri5|rodas4`.

use lagrangian::integrate::{Dopri5, Options, Rodas4, Stats};
use lagrangian::models::boom_lift::hydraulic::HydraulicBoomLift;
use lagrangian::models::boom_lift::scenario::{self, Method, RunOptions};
use lagrangian::models::boom_lift::{BoomLift, BoomLiftParams, Sd1Axis, Sd1Mass};
use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use lagrangian::Error;
use std::process::ExitCode;

const USAGE: &str = "usage: stiff_cost default|stiff|lift-default|lift-stiff none|dopri5|rodas4";

/// The bench's tolerances: Dopri5 at 1e-7, Rodas4 at 1e-8 (about the same accuracy).
const DOPRI_TOL: f64 = 1e-7;
const RODAS_TOL: f64 = 1e-8;

fn pile_press(params: PilePressParams, solver: &str) -> Option<Result<Stats, Error>> {
    let press = match PilePress::new(params, Scenario::paper()) {
        Ok(p) => p,
        Err(e) => return Some(Err(e)),
    };
    let run = match solver {
        "none" => return Some(Ok(Stats::default())),
        "dopri5" => press.simulate_with(
            &Dopri5::new(
                Options::default()
                    .rtol(DOPRI_TOL)
                    .atol(DOPRI_TOL)
                    .max_steps(10_000_000),
            )
            .expect("valid options"),
        ),
        "rodas4" => press.simulate_with(
            &Rodas4::new(
                Rodas4::default_options()
                    .rtol(RODAS_TOL)
                    .atol(RODAS_TOL)
                    .max_steps(10_000_000),
            )
            .expect("valid options"),
        ),
        _ => return None,
    };
    Some(run.map(|r| r.stats).map_err(|f| f.error))
}

fn boom_lift(stiff: bool, solver: &str) -> Option<Result<Stats, Error>> {
    let (method, tol) = match solver {
        "none" | "dopri5" => (Method::Dopri5, DOPRI_TOL),
        "rodas4" => (Method::Rodas4, RODAS_TOL),
        _ => return None,
    };
    let opts = RunOptions {
        rtol: tol,
        atol: tol,
        max_step: 15.0,
        method,
        ..RunOptions::default()
    };
    let run = if stiff {
        let lift = match HydraulicBoomLift::jlg_660sj_stiff() {
            Ok(l) => l,
            Err(e) => return Some(Err(e)),
        };
        if solver == "none" {
            return Some(Ok(Stats::default()));
        }
        scenario::run_hydraulic(&lift, &opts)
    } else {
        // The machine of benches/stiff.rs's `issue13_lift`, on which docs/integrators.md's
        // figures were measured: SD1 axial on the telescope and tip, the base pin at 1.10 m, the
        // former column damping (the defaults have moved since, issue 19).
        let mut p = BoomLiftParams::jlg_660sj();
        p.telescope.sd1_axis = Sd1Axis::Axial;
        p.telescope.sd1_mass = Sd1Mass::TelescopeAndTip;
        p.cylinder.base_pin[1] = 1.10;
        p.cylinder.damping = 1.0e5;
        let lift = match BoomLift::new(p) {
            Ok(l) => l,
            Err(e) => return Some(Err(e)),
        };
        if solver == "none" {
            return Some(Ok(Stats::default()));
        }
        scenario::run(&lift, &opts)
    };
    Some(run.map(|r| r.stats).map_err(|f| f.error))
}

/// The command line, as `--help` shows it.
#[derive(clap::Parser, Debug)]
#[command(
    name = "stiff_cost",
    version,
    about = "One run of a case with a solver, for counting its instructions (docs/integrators.md)."
)]
struct Cli {
    /// The machine and its variant
    #[arg(value_parser = ["default", "stiff", "lift-default", "lift-stiff"])]
    case: String,
    /// The integrator (none: build the model and stop, the start-up to subtract)
    #[arg(value_parser = ["none", "dopri5", "rodas4"])]
    solver: String,
}

fn main() -> ExitCode {
    let cli = <Cli as clap::Parser>::parse();
    let solver = cli.solver.as_str();
    let outcome = match cli.case.as_str() {
        "default" => pile_press(PilePressParams::zyj860b(), solver),
        "stiff" => pile_press(PilePressParams::zyj860b_stiff(), solver),
        "lift-default" => boom_lift(false, solver),
        "lift-stiff" => boom_lift(true, solver),
        _ => None,
    };
    match outcome {
        None => {
            eprintln!("{USAGE}");
            ExitCode::from(2)
        }
        Some(Ok(stats)) => {
            println!("{stats:?}");
            ExitCode::SUCCESS
        }
        Some(Err(e)) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
