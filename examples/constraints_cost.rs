//! Runs the constrained `q̈` of the Cartesian double pendulum (4 coordinates, 2 constraints) and
//! of the four-bar (3 link angles, 2 loop constraints), and `q̈` of the same systems in their
//! minimal coordinates, a given number of times, so that they can be counted in instructions
//! (issue 27, item 6), which do not depend on the load of the machine:
//!
//! ```text
//! cargo build --release --example constraints_cost
//! for f in double_constrained double_minimal four_bar_constrained four_bar_minimal; do
//!   for n in 0 1000; do
//!     valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.$f.$n \
//!       target/release/examples/constraints_cost $f $n 2>&1 | grep Collected
//!   done
//! done
//! ```
//!
//! The instructions per call are `(total(n = 1000) − total(n = 0)) / 1000`. The models are
//! `tests/support/loops.rs`'s; the four-bar's minimal form takes θ3 and θ4 from Freudenstein's
//! closed-form position through a nested dual. `docs/constraints.md` reports the figures.
//!
//! Usage: `constraints_cost <function> <count>`.

#[path = "support/cost.rs"]
mod cost;
#[path = "../tests/support/loops.rs"]
mod loops;

use cost::{repeat, unknown_function};
use lagrangian::constraints::accelerations;
use lagrangian::Dynamics;
use loops::{CartesianDoublePendulum, DoublePendulum, FourBar, MinimalFourBar};
use nalgebra::vector;
use std::process::ExitCode;

const FUNCTIONS: [&str; 4] = [
    "double_constrained",
    "double_minimal",
    "four_bar_constrained",
    "four_bar_minimal",
];

/// The command line, as `--help` shows it.
#[derive(clap::Parser, Debug)]
#[command(
    name = "constraints_cost",
    version,
    about = "Calls the constrained or the minimal-form accelerations a number of times, for \
             counting instructions (docs/constraints.md)."
)]
struct Cli {
    /// The function to call
    #[arg(value_parser = FUNCTIONS)]
    function: String,
    /// How many calls (0: the start-up alone, to subtract)
    count: u64,
}

fn run(cli: &Cli) -> Result<f64, lagrangian::Error> {
    let (m1, m2, l1, l2, g) = (1.0, 0.7, 1.2, 0.9, 9.81);
    let (th, w) = ([0.9_f64, -0.4_f64], [0.3, 1.1]);
    let (s1, c1) = th[0].sin_cos();
    let (s2, c2) = th[1].sin_cos();
    let qc = vector![l1 * s1, -l1 * c1, l1 * s1 + l2 * s2, -l1 * c1 - l2 * c2];
    let vc = vector![
        l1 * c1 * w[0],
        l1 * s1 * w[0],
        l1 * c1 * w[0] + l2 * c2 * w[1],
        l1 * s1 * w[0] + l2 * s2 * w[1]
    ];
    let minimal_fb = MinimalFourBar(FourBar::grashof());
    let (qf, vf) = minimal_fb.lift(0.3, 6.0);
    match cli.function.as_str() {
        "double_constrained" => {
            let p = CartesianDoublePendulum { m1, m2, l1, l2, g };
            repeat(cli.count, &qc, &vc, |q, v| {
                Ok(accelerations(&p, 0.0, q, v)?.qdd[0])
            })
        }
        "double_minimal" => {
            let p = DoublePendulum { m1, m2, l1, l2, g };
            let (q, v) = (vector![th[0], th[1]], vector![w[0], w[1]]);
            repeat(cli.count, &q, &v, |q, v| Ok(p.accelerations(0.0, q, v)?[0]))
        }
        "four_bar_constrained" => {
            let fb = FourBar::grashof();
            repeat(cli.count, &qf, &vf, |q, v| {
                Ok(accelerations(&fb, 0.0, q, v)?.qdd[0])
            })
        }
        "four_bar_minimal" => repeat(cli.count, &vector![0.3], &vector![6.0], |q, v| {
            Ok(minimal_fb.accelerations(0.0, q, v)?[0])
        }),
        _ => Err(unknown_function(&FUNCTIONS)),
    }
}

fn main() -> ExitCode {
    let cli = <Cli as clap::Parser>::parse();
    match run(&cli) {
        Ok(sink) => {
            println!("{sink}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("constraints_cost: {e}");
            ExitCode::FAILURE
        }
    }
}
