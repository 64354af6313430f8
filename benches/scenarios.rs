//! Whole scenarios: the 45 s pile-press run and the 15 s boom-lift run with Dopri5 at
//! rtol = atol = 1e-6 and 1e-9, and with RK4 at the largest step (of 10 ms · 2⁻ᵏ) that reaches
//! the same accuracy. Accuracy is measured against a reference run at rtol = atol = 1e-12, as a
//! position error in metres at the end of the run: of the pile (lift, the two sways times the
//! rope length, the slewing angle times the boom radius) and of the boom tip pin.
//!
//! The runs here take no maximum step (the models' own `simulate` uses 10 ms so that every output
//! sample is resolved): the tolerance alone sets the step.
//!
//! Run: `cargo bench -p lagrangian-benches --bench scenarios`. The table of steps, evaluations and errors is printed
//! before criterion times each run.

use criterion::{criterion_group, criterion_main, Criterion};
use lagrangian::integrate::{Dopri5, Options, Problem, Rk4, SecondOrder, Solver, Stats};
use lagrangian::models::boom_lift::{BoomLift, BoomLiftParams};
use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use lagrangian::Lagrangian;
use nalgebra::{SMatrix, SVector};
use std::time::Duration;

/// A scenario reduced to what the integrator needs.
struct Case<'m, L: Lagrangian<N>, const N: usize> {
    name: &'static str,
    model: &'m L,
    x0: SMatrix<f64, N, 2>,
    t_end: f64,
    stops: Vec<f64>,
    /// Position error (m) between two end states.
    error: fn(&L, &SMatrix<f64, N, 2>, &SMatrix<f64, N, 2>) -> f64,
}

impl<L: Lagrangian<N>, const N: usize> Case<'_, L, N> {
    fn run<S: Solver>(&self, solver: &S) -> (SMatrix<f64, N, 2>, Stats) {
        let problem = Problem::new(0.0, self.x0, self.t_end)
            .and_then(|p| p.with_stop_times(&self.stops))
            .and_then(|p| p.with_output_times(&[self.t_end]))
            .expect("valid problem");
        let sol = solver
            .solve(&SecondOrder::new(self.model), &problem)
            .expect("scenario runs");
        (sol.x[sol.x.len() - 1], sol.stats)
    }
}

fn dopri(tol: f64) -> Dopri5 {
    Dopri5::new(Options::default().rtol(tol).atol(tol).max_steps(10_000_000))
        .expect("valid options")
}

fn pile_error(m: &PilePress, a: &SMatrix<f64, 6, 2>, b: &SMatrix<f64, 6, 2>) -> f64 {
    let p = m.params();
    let f = p.f_q - b[(1, 0)];
    [
        (a[(1, 0)] - b[(1, 0)]).abs(),
        f * (a[(2, 0)] - b[(2, 0)]).abs(),
        f * (a[(3, 0)] - b[(3, 0)]).abs(),
        p.l * (a[(5, 0)] - b[(5, 0)]).abs(),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

fn boom_error(m: &BoomLift, a: &SMatrix<f64, 3, 2>, b: &SMatrix<f64, 3, 2>) -> f64 {
    let qa: SVector<f64, 3> = a.column(0).into();
    let qb: SVector<f64, 3> = b.column(0).into();
    let (pa, pb) = (m.tip_pin(&qa), m.tip_pin(&qb));
    (pa[0] - pb[0]).hypot(pa[1] - pb[1])
}

fn bench_case<L: Lagrangian<N>, const N: usize>(c: &mut Criterion, case: &Case<'_, L, N>) {
    let (reference, ref_stats) = case.run(&dopri(1e-12));
    println!(
        "{}: reference Dopri5 rtol 1e-12: {} steps, {} evaluations",
        case.name, ref_stats.accepted, ref_stats.rhs_evals
    );
    let mut group = c.benchmark_group(case.name);
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(5));
    for tol in [1e-6, 1e-9] {
        let solver = dopri(tol);
        let (end, stats) = case.run(&solver);
        let target = (case.error)(case.model, &end, &reference);
        println!(
            "{}: Dopri5 rtol {tol:e}: {} steps ({} rejected), {} evaluations, error {target:.2e} m",
            case.name, stats.accepted, stats.rejected, stats.rhs_evals
        );
        group.bench_function(format!("dopri5_{tol:e}"), |b| b.iter(|| case.run(&solver)));

        // The largest RK4 step of the form 10 ms · 2⁻ᵏ that is as accurate.
        let mut chosen = None;
        for k in 0..12 {
            let h = 0.01 / f64::from(1u32 << k);
            let rk4 = Rk4::new(h).expect("valid step");
            let (end, stats) = case.run(&rk4);
            let err = (case.error)(case.model, &end, &reference);
            if err.is_finite() && err <= target {
                println!(
                    "{}: RK4 h = {h:.3e} s: {} steps, {} evaluations, error {err:.2e} m",
                    case.name, stats.accepted, stats.rhs_evals
                );
                chosen = Some(rk4);
                break;
            }
        }
        match chosen {
            Some(rk4) => {
                group.bench_function(format!("rk4_for_{tol:e}"), |b| b.iter(|| case.run(&rk4)));
            }
            None => println!(
                "{}: no RK4 step down to 10 ms/2^11 reaches {target:.2e} m",
                case.name
            ),
        }
    }
    group.finish();
}

fn scenarios(c: &mut Criterion) {
    let pile = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).expect("defaults");
    let (q0, qd0) = pile.static_equilibrium();
    bench_case(
        c,
        &Case {
            name: "pile_press_45s",
            model: &pile,
            x0: SecondOrder::<PilePress, 6>::state(&q0, &qd0),
            t_end: pile.scenario().t_end,
            stops: pile.stop_times(),
            error: pile_error,
        },
    );

    let boom = BoomLift::new(BoomLiftParams::jlg_660sj()).expect("defaults");
    let q0 = boom.static_state().q;
    bench_case(
        c,
        &Case {
            name: "boom_lift_15s",
            model: &boom,
            x0: SecondOrder::<BoomLift, 3>::state(&q0, &SVector::zeros()),
            t_end: boom.params().scenario.t_end,
            stops: boom.stop_times(),
            error: boom_error,
        },
    );
}

criterion_group!(benches, scenarios);
criterion_main!(benches);
