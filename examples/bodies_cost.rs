//! Runs `accelerations` of the pile press 20 000 times, as shipped (mass points and rotors) or
//! with the boom and counterweight as rigid bodies (`pile_press::rigid`), so that the two can be
//! counted in instructions, which do not depend on the load of the machine (the criterion group
//! `pile_press_bodies` of `benches/pile_press.rs` times the same calls at the same state):
//!
//! ```text
//! cargo build --release --example bodies_cost
//! for model in none points bodies; do
//!   valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.$model \
//!     target/release/examples/bodies_cost $model
//! done
//! ```
//!
//! The instructions of a model are its total (`Collected`) minus that of `none` (start-up and
//! construction). `docs/performance.md` reports the figures.
//!
//! Usage: `bodies_cost none|points|bodies`.

use lagrangian::models::pile_press::rigid::{BodyInertias, RigidBodyPilePress};
use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use lagrangian::{Dynamics, Error};
use nalgebra::vector;
use std::hint::black_box;
use std::process::ExitCode;

const CALLS: usize = 20_000;

fn run(which: &str) -> Result<Option<f64>, Error> {
    let press = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let p = press.params();
    let bodies =
        RigidBodyPilePress::new(press.clone(), BodyInertias::zyj860b_estimate(p.m2, p.m3))?;
    let q = vector![12.0, 0.02, 0.04, -0.03, 40.0, 0.08];
    let qd = vector![50.0, 0.09, 0.1, -0.05, 51.0, 0.1];
    let mut sum = 0.0;
    match which {
        "none" => {}
        "points" => {
            for _ in 0..CALLS {
                sum += press.accelerations(1.0, black_box(&q), black_box(&qd))?[0];
            }
        }
        "bodies" => {
            for _ in 0..CALLS {
                sum += bodies.accelerations(1.0, black_box(&q), black_box(&qd))?[0];
            }
        }
        _ => return Ok(None),
    }
    Ok(Some(sum))
}

/// The command line, as `--help` shows it.
#[derive(clap::Parser, Debug)]
#[command(
    name = "bodies_cost",
    version,
    about = "20 000 calls of the pile press's accelerations, for counting instructions \
             (docs/performance.md)."
)]
struct Cli {
    /// none: build the models only (the start-up to subtract); points: as shipped; bodies: with
    /// the boom and counterweight as rigid bodies
    #[arg(value_parser = ["none", "points", "bodies"])]
    model: String,
}

fn main() -> ExitCode {
    let which = <Cli as clap::Parser>::parse().model;
    match run(&which) {
        Ok(Some(sum)) => {
            println!("{which}: Σ q̈₁ = {sum:e} over {CALLS} calls");
            ExitCode::SUCCESS
        }
        Ok(None) => {
            eprintln!("usage: bodies_cost none|points|bodies");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
