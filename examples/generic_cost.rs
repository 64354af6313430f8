//! Runs `accelerations` of the generic AD path a given number of times, by the default route
//! (`derive_equations_of_motion`, one `KineticJet` pass over T) or by num-dual's three passes
//! (`derive_equations_of_motion_num_dual`, the route before it), so that the two can be counted
//! in instructions, which do not depend on the load of the machine (issue 18, item 3):
//!
//! ```text
//! cargo build --release --example generic_cost
//! for f in closed_form velocities_new velocities_old positions_new positions_old \
//!          chain2_new chain2_old chain4_new chain4_old chain8_new chain8_old \
//!          chain16_new chain16_old chain32_new chain32_old; do
//!   for n in 0 1000; do
//!     valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.$f.$n \
//!       target/release/examples/generic_cost $f $n 2>&1 | grep Collected
//!   done
//! done
//! ```
//!
//! The instructions per call are `(total(n = 1000) − total(n = 0)) / 1000`, as in
//! `examples/jacobian_cost.rs`. `velocities` is the pile press with T typed from the speeds by
//! hand (`PaperVelocities`), `positions` with T differentiating the positions with a nested dual
//! (`PaperEnergies`), `closed_form` the hand-derived equations solved with `nalgebra::Cholesky`
//! (the 1× reference of `benches/pile_press.rs`), `chainN` the N-pendulum chain of
//! `benches/accelerations.rs` with its T written out; above 16 coordinates the default route is
//! num-dual's, so `chain32_new` and `chain32_old` run the same passes. `docs/performance.md`
//! reports the figures.
//!
//! Usage: `generic_cost <function> <count>`; `generic_cost --help` lists the functions.

#[path = "../tests/support/pile_press_closed_form.rs"]
mod closed_form;
#[path = "support/cost.rs"]
mod cost;
#[path = "../tests/support/pile_press_energies.rs"]
mod energies;

use cost::{repeat, unknown_function};
use energies::{PaperEnergies, PaperVelocities};
use lagrangian::{derive_equations_of_motion_num_dual, DualScalar, Dynamics, Error, Lagrangian};
use nalgebra::{vector, SVector};
use std::hint::black_box;
use std::process::ExitCode;

const FUNCTIONS: [&str; 15] = [
    "closed_form",
    "velocities_new",
    "velocities_old",
    "positions_new",
    "positions_old",
    "chain2_new",
    "chain2_old",
    "chain4_new",
    "chain4_old",
    "chain8_new",
    "chain8_old",
    "chain16_new",
    "chain16_old",
    "chain32_new",
    "chain32_old",
];

/// The command line, as `--help` shows it.
#[derive(clap::Parser, Debug)]
#[command(
    name = "generic_cost",
    version,
    about = "Calls `accelerations` of the generic path by the new or the old route a number of \
             times, for counting instructions (docs/performance.md)."
)]
struct Cli {
    /// The function to call
    #[arg(value_parser = FUNCTIONS)]
    function: String,
    /// How many calls (0: the start-up alone, to subtract)
    count: u64,
}

/// The planar chain of `benches/accelerations.rs` (unit masses, links of 0.5 m), T written out.
struct Chain<const N: usize>;

impl<const N: usize> Lagrangian<N> for Chain<N> {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, N>, qd: &SVector<D, N>) -> D {
        let (mut vx, mut vy, mut t2) = (D::zero(), D::zero(), D::zero());
        for i in 0..N {
            vx += qd[i] * q[i].cos() * 0.5;
            vy += qd[i] * q[i].sin() * 0.5;
            t2 += vx * vx + vy * vy;
        }
        t2 * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, N>) -> D {
        let (mut z, mut u) = (D::zero(), D::zero());
        for i in 0..N {
            z -= q[i].cos() * 0.5;
            u += z * 9.81;
        }
        u
    }
}

/// `accelerations` by the old route: num-dual's passes, then the same solve.
fn old<L: Lagrangian<N>, const N: usize>(
    model: &L,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<SVector<f64, N>, Error> {
    derive_equations_of_motion_num_dual(model, 0.0, q, qd).accelerations(0.0)
}

/// Calls `accelerations` of the `N`-chain `count` times by either route, after checking that
/// the two agree.
fn chain<const N: usize>(new: bool, count: u64) -> Result<f64, Error> {
    let q = SVector::<f64, N>::from_fn(|i, _| 0.3 * ((i as f64) * 0.7).sin());
    let qd = SVector::<f64, N>::from_fn(|i, _| 0.5 * ((i as f64) * 1.3).cos());
    let (a, b) = (
        Chain::<N>.accelerations(0.0, &q, &qd)?,
        old(&Chain::<N>, &q, &qd)?,
    );
    check(&a, &b)?;
    if new {
        repeat(count, &q, &qd, |q, qd| {
            Ok(Chain::<N>.accelerations(0.0, q, qd)?[0])
        })
    } else {
        repeat(count, &q, &qd, |q, qd| Ok(old(&Chain::<N>, q, qd)?[0]))
    }
}

fn check<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> Result<(), Error> {
    if (a - b).amax() > 1e-9 * b.amax() {
        return Err(Error::invalid_option(
            "accelerations",
            (a - b).amax(),
            "agreement of the two routes",
        ));
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = <Cli as clap::Parser>::parse();
    match run(&cli.function, cli.count) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("generic_cost: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(name: &str, count: u64) -> Result<(), Error> {
    let sink = match name {
        "chain2_new" | "chain2_old" => chain::<2>(name.ends_with("new"), count)?,
        "chain4_new" | "chain4_old" => chain::<4>(name.ends_with("new"), count)?,
        "chain8_new" | "chain8_old" => chain::<8>(name.ends_with("new"), count)?,
        "chain16_new" | "chain16_old" => chain::<16>(name.ends_with("new"), count)?,
        "chain32_new" | "chain32_old" => chain::<32>(name.ends_with("new"), count)?,
        // `pile_press` refuses a name it has no arm for.
        _ => pile_press(name, count)?,
    };
    black_box(sink);
    Ok(())
}

fn pile_press(name: &str, count: u64) -> Result<f64, Error> {
    // The state of the bench (`benches/pile_press.rs`).
    let q: SVector<f64, 6> = vector![12.0, 0.02, 0.04, -0.03, 40.0, 0.08];
    let qd: SVector<f64, 6> = vector![50.0, 0.09, 0.1, -0.05, 51.0, 0.1];
    let zero = SVector::<f64, 6>::zeros();
    let p = closed_form::Params::zyj860b();
    let (typed, positions) = (PaperVelocities(p), PaperEnergies(p));
    // The bench's check: every route gives the closed form's accelerations.
    let reference = closed_form::accelerations(&p, &q, &qd, &zero).ok_or_else(|| {
        Error::invalid_option(
            "q",
            q[2],
            "a state where the closed form's M is positive definite",
        )
    })?;
    for got in [
        typed.accelerations(0.0, &q, &qd)?,
        old(&typed, &q, &qd)?,
        positions.accelerations(0.0, &q, &qd)?,
        old(&positions, &q, &qd)?,
    ] {
        check(&got, &reference)?;
    }
    // The function is chosen once, outside the loop (`support/cost.rs`).
    match name {
        "closed_form" => repeat(count, &q, &qd, |q, qd| {
            Ok(closed_form::accelerations(&p, q, qd, &zero).map_or(0.0, |a| a[0]))
        }),
        "velocities_new" => repeat(count, &q, &qd, |q, qd| {
            Ok(typed.accelerations(0.0, q, qd)?[0])
        }),
        "velocities_old" => repeat(count, &q, &qd, |q, qd| Ok(old(&typed, q, qd)?[0])),
        "positions_new" => repeat(count, &q, &qd, |q, qd| {
            Ok(positions.accelerations(0.0, q, qd)?[0])
        }),
        "positions_old" => repeat(count, &q, &qd, |q, qd| Ok(old(&positions, q, qd)?[0])),
        _ => Err(unknown_function(&FUNCTIONS)),
    }
}
