//! Runs one pile-press function of `benches/pile_press.rs` a given number of times, at the
//! bench's state, so that its cost can be counted in instructions, which do not depend on the
//! load of the machine: the shipped model's `accelerations` in the scenario's three phases
//! (t = 1, 25, 35 s) and its `generalized_forces` alone (group `pile_press_forces`), the
//! hand-derived closed form with `nalgebra::Cholesky` and with the crate's solve (the 1×
//! references), `accelerations` of the paper's energies on either path
//! (`pile_press_accelerations`), and the linearisation and state Jacobians (`pile_press_jacobian`):
//!
//! ```text
//! cargo build --release --example jacobian_cost
//! for f in $(target/release/examples/jacobian_cost --help | sed -n 's/.*possible values: \(.*\)\]/\1/p' | tr -d ,); do
//!   for n in 0 1000; do
//!     valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.$f.$n \
//!       target/release/examples/jacobian_cost $f $n
//!   done
//! done
//! ```
//!
//! The instructions per call are the difference of the two totals (`Collected` in valgrind's
//! summary, or `callgrind_annotate /tmp/cg.$f.$n | head`) divided by 1000: the run with
//! `n = 0` counts the start-up, the model's construction and the reference check.
//! `docs/performance.md` reports the figures.
//!
//! Usage: `jacobian_cost <function> <count>`; `jacobian_cost --help` lists the functions.

#[path = "../tests/support/pile_press_closed_form.rs"]
mod closed_form;
#[path = "support/cost.rs"]
mod cost;
#[path = "../tests/support/pile_press_energies.rs"]
mod energies;

use cost::{repeat, unknown_function};
use energies::{PaperEnergies, PaperKinematics};
use lagrangian::linear;
use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use lagrangian::{Dynamics, Error, Lagrangian};
use nalgebra::{vector, SVector};
use std::hint::black_box;
use std::process::ExitCode;

const FUNCTIONS: [&str; 14] = [
    "accelerations_shipped",
    "accelerations_shipped_t25",
    "accelerations_shipped_t35",
    "generalized_forces_t1",
    "generalized_forces_t25",
    "generalized_forces_t35",
    "closed_form_nalgebra_cholesky",
    "closed_form_crate_solve",
    "accelerations_kinematics_energies",
    "accelerations_generic_energies",
    "linearize_shipped",
    "state_jacobian_shipped",
    "state_jacobian_kinematics_energies",
    "state_jacobian_generic_energies",
];

/// The command line, as `--help` shows it.
#[derive(clap::Parser, Debug)]
#[command(
    name = "jacobian_cost",
    version,
    about = "Calls one function of the pile press's Jacobian benches a number of times, for \
             counting instructions (docs/performance.md)."
)]
struct Cli {
    /// The function to call
    #[arg(value_parser = FUNCTIONS)]
    function: String,
    /// How many calls (0: the start-up alone, to subtract)
    count: u64,
}

fn main() -> ExitCode {
    let cli = <Cli as clap::Parser>::parse();
    match run(&cli.function, cli.count) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("jacobian_cost: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(name: &str, count: u64) -> Result<(), Error> {
    // The state of the bench (`benches/pile_press.rs`).
    let q: SVector<f64, 6> = vector![12.0, 0.02, 0.04, -0.03, 40.0, 0.08];
    let qd: SVector<f64, 6> = vector![50.0, 0.09, 0.1, -0.05, 51.0, 0.1];
    let p = closed_form::Params::zyj860b();
    let generic = PaperEnergies(p);
    let structured = PaperKinematics(p);
    let shipped = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    // The same check as the bench: both energy paths give the closed form's accelerations.
    let reference =
        closed_form::accelerations(&p, &q, &qd, &SVector::zeros()).ok_or_else(|| {
            Error::invalid_option(
                "q",
                q[2],
                "a state where the closed form's M is positive definite",
            )
        })?;
    for got in [
        generic.accelerations(0.0, &q, &qd)?,
        structured.accelerations(0.0, &q, &qd)?,
    ] {
        if (got - reference).amax() > 1e-9 * reference.amax() {
            return Err(Error::invalid_option(
                "accelerations",
                (got - reference).amax(),
                "agreement with the closed form",
            ));
        }
    }
    // The function is chosen once, outside the loop: each arm is its own monomorphised loop,
    // so that no string comparison or dynamic call is counted with the calls.
    let (q, qd) = (&q, &qd);
    let sink = match name {
        "accelerations_shipped" => repeat(count, q, qd, |q, qd| {
            Ok(shipped.accelerations(1.0, q, qd)?[0])
        }),
        "accelerations_shipped_t25" => repeat(count, q, qd, |q, qd| {
            Ok(shipped.accelerations(25.0, q, qd)?[0])
        }),
        "accelerations_shipped_t35" => repeat(count, q, qd, |q, qd| {
            Ok(shipped.accelerations(35.0, q, qd)?[0])
        }),
        "generalized_forces_t1" => repeat(count, q, qd, |q, qd| {
            Ok(shipped.generalized_forces(black_box(1.0), q, qd)[0])
        }),
        "generalized_forces_t25" => repeat(count, q, qd, |q, qd| {
            Ok(shipped.generalized_forces(black_box(25.0), q, qd)[4])
        }),
        "generalized_forces_t35" => repeat(count, q, qd, |q, qd| {
            Ok(shipped.generalized_forces(black_box(35.0), q, qd)[4])
        }),
        "closed_form_nalgebra_cholesky" => repeat(count, q, qd, |q, qd| {
            Ok(closed_form::accelerations(&p, q, qd, &SVector::zeros()).map_or(f64::NAN, |a| a[0]))
        }),
        "closed_form_crate_solve" => repeat(count, q, qd, |q, qd| {
            Ok(closed_form::accelerations_crate_solve(&p, q, qd)?[0])
        }),
        "accelerations_kinematics_energies" => repeat(count, q, qd, |q, qd| {
            Ok(structured.accelerations(0.0, q, qd)?[0])
        }),
        "accelerations_generic_energies" => repeat(count, q, qd, |q, qd| {
            Ok(generic.accelerations(0.0, q, qd)?[0])
        }),
        "linearize_shipped" => repeat(count, q, qd, |q, qd| {
            Ok(linear::linearize(&shipped, 1.0, q, qd)?.stiffness[(0, 0)])
        }),
        "state_jacobian_shipped" => repeat(count, q, qd, |q, qd| {
            Ok(linear::state_jacobian(&shipped, 1.0, q, qd)?.wrt_q[(0, 0)])
        }),
        "state_jacobian_kinematics_energies" => repeat(count, q, qd, |q, qd| {
            Ok(linear::state_jacobian(&structured, 0.0, q, qd)?.wrt_q[(0, 0)])
        }),
        "state_jacobian_generic_energies" => repeat(count, q, qd, |q, qd| {
            Ok(linear::state_jacobian(&generic, 0.0, q, qd)?.wrt_q[(0, 0)])
        }),
        _ => Err(unknown_function(&FUNCTIONS)),
    }?;
    black_box(sink);
    Ok(())
}
