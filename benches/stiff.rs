//! Explicit against implicit on both machines (issue 13, item 4): the pile press's 45-s scenario
//! on its defaults and its stiff variant (`PilePressParams::zyj860b_stiff`, the slewing brake
//! regularised at 0.01 rad/s), and the boom lift's 15-s scenario on the machine of issue 13
//! (`issue13_lift`: SD1 axial, the former column damping; the defaults have moved since) and its
//! stiff variant (`HydraulicBoomLift::jlg_660sj_stiff`, the chamber pressure as a state at the oil's
//! bulk modulus with an ideal relief valve), each with Dopri5 and with Rodas4 (exact Jacobian;
//! `N × N` factorisations on the Lagrangian path, 7 × 7 on the hydraulic one) at tolerances
//! that reach about the same accuracy. Before them, the boom lift's relief-valve override swept
//! from 1 bar to 0.1 mbar: how the stiffness, and the two methods' costs, follow it.
//!
//! Accuracy: the largest `|Δq|/(1 + |q|)` over the output samples (every 10 ms) against a
//! reference run (Dopri5 at rtol = atol = 1e-12 on the default model, 1e-9 on the stiff one,
//! whose 1e-12 run takes millions of steps more for nothing: the 1e-9 run is 50× more accurate
//! than the runs timed). The table of steps, evaluations, Jacobians and errors is printed before
//! criterion times each run. No maximum step: the tolerance alone sets the step.
//!
//! The boom lift's reference runs are Dopri5 at 1e-11 (default) and Rodas4 at 1e-11 (stiff: an
//! explicit reference would take millions of steps held by stability alone), and its runs have
//! no maximum step either (the scenario's default 10 ms cap is for the plotted outputs).
//!
//! Run: `cargo bench -p lagrangian-benches --bench stiff` (about 8 minutes: the explicit run of
//! the stiff pile press takes ~20 s per iteration).

use criterion::{criterion_group, criterion_main, Criterion};
use lagrangian::integrate::{Dopri5, Options, Rodas4, Solver, Stats};
use lagrangian::models::boom_lift::hydraulic::{HydraulicBoomLift, ReliefValve, OIL_BULK_MODULUS};
use lagrangian::models::boom_lift::scenario::{self as boom, Method, RunOptions, ScenarioRun};
use lagrangian::models::boom_lift::{BoomLift, BoomLiftParams, Sd1Axis, Sd1Mass};
use lagrangian::models::pile_press::{PilePress, PilePressParams, PilePressRun, Scenario};
use nalgebra::SVector;
use std::time::Duration;

fn dopri(tol: f64) -> Dopri5 {
    Dopri5::new(Options::default().rtol(tol).atol(tol).max_steps(10_000_000)).expect("options")
}

fn rodas(tol: f64) -> Rodas4 {
    Rodas4::new(
        Rodas4::default_options()
            .rtol(tol)
            .atol(tol)
            .max_steps(10_000_000),
    )
    .expect("options")
}

/// The largest `|Δq|/(1 + |q|)` between two runs' samples of `q`.
fn max_error<const N: usize>(reference: &[SVector<f64, N>], run: &[SVector<f64, N>]) -> f64 {
    assert_eq!(reference.len(), run.len());
    let mut worst = 0.0f64;
    for (a, b) in reference.iter().zip(run) {
        for i in 0..N {
            worst = worst.max((a[i] - b[i]).abs() / (1.0 + a[i].abs()));
        }
    }
    worst
}

fn print_stats(name: &str, s: &Stats, error: f64) {
    println!(
        "{name}: {} accepted, {} rejected, {} evaluations, {} Jacobians, {} LU; error {error:.1e}; \
         stiffness detected at {:?}",
        s.accepted,
        s.rejected,
        s.rhs_evals,
        s.jacobian_evals,
        s.factorizations,
        s.stiffness_detected_at
    );
}

fn pile_q(run: &PilePressRun) -> Vec<SVector<f64, 6>> {
    run.samples.iter().map(|s| s.q).collect()
}

fn report<S: Solver>(name: &str, press: &PilePress, reference: &PilePressRun, solver: &S) {
    let run = press.simulate_with(solver).expect("scenario runs");
    print_stats(
        name,
        &run.stats,
        max_error(&pile_q(reference), &pile_q(&run)),
    );
}

fn stiff(c: &mut Criterion) {
    let cases = [
        (
            "pile_press_default",
            PilePressParams::zyj860b(),
            1e-12,
            1e-7,
            1e-8,
        ),
        (
            "pile_press_stiff",
            PilePressParams::zyj860b_stiff(),
            1e-9,
            1e-7,
            1e-8,
        ),
    ];
    for (name, params, ref_tol, dopri_tol, rodas_tol) in cases {
        let press = PilePress::new(params, Scenario::paper()).expect("valid model");
        let reference = press.simulate_with(&dopri(ref_tol)).expect("reference");
        println!(
            "{name}: reference Dopri5 rtol {ref_tol:e}: {} steps, {} evaluations",
            reference.stats.accepted, reference.stats.rhs_evals
        );
        let (d, r) = (dopri(dopri_tol), rodas(rodas_tol));
        report(
            &format!("{name} dopri5 {dopri_tol:e}"),
            &press,
            &reference,
            &d,
        );
        report(
            &format!("{name} rodas4 {rodas_tol:e}"),
            &press,
            &reference,
            &r,
        );
        let mut group = c.benchmark_group(name);
        group.sample_size(10);
        group.warm_up_time(Duration::from_millis(1));
        group.measurement_time(Duration::from_secs(3));
        group.bench_function("dopri5", |b| b.iter(|| press.simulate_with(&d).unwrap()));
        group.bench_function("rodas4", |b| b.iter(|| press.simulate_with(&r).unwrap()));
        group.finish();
    }
}

/// The boom lift's scenario on either variant with either method, no maximum step.
enum Lift {
    Column(Box<BoomLift>),
    Hydraulic(Box<HydraulicBoomLift>),
}

impl Lift {
    fn run(&self, method: Method, tol: f64) -> ScenarioRun {
        let opts = RunOptions {
            rtol: tol,
            atol: tol,
            max_step: 15.0,
            method,
            ..RunOptions::default()
        };
        match self {
            Lift::Column(l) => boom::run(l, &opts),
            Lift::Hydraulic(h) => boom::run_hydraulic(h, &opts),
        }
        .expect("scenario runs")
    }
}

fn lift_q(run: &ScenarioRun) -> Vec<SVector<f64, 3>> {
    run.samples.iter().map(|s| s.q).collect()
}

fn lift_report(name: &str, reference: &ScenarioRun, run: &ScenarioRun) {
    print_stats(
        name,
        &run.stats,
        max_error(&lift_q(reference), &lift_q(run)),
    );
}

/// The boom lift that docs/integrators.md's figures were measured on (issue 13), kept so that
/// they stay reproducible after the defaults moved (issue 19, docs/models/boom-lift.md): SD1
/// axial on the telescope and tip, the base pin at the 1.10 m calibrated for that reading, and
/// the oil column's former damping of 1e5 N·s/m (the stiff variant has no column damping).
/// `HydraulicBoomLift::jlg_660sj_stiff` is the same machine with the oil at its own modulus.
fn issue13_lift() -> BoomLiftParams {
    let mut p = BoomLiftParams::jlg_660sj();
    p.telescope.sd1_axis = Sd1Axis::Axial;
    p.telescope.sd1_mass = Sd1Mass::TelescopeAndTip;
    p.cylinder.base_pin[1] = 1.10;
    p.cylinder.damping = 1.0e5;
    p
}

fn hydraulic(override_pressure: f64) -> HydraulicBoomLift {
    let mut p = issue13_lift();
    p.cylinder.bulk_modulus = OIL_BULK_MODULUS;
    let relief = ReliefValve {
        override_pressure,
        ..ReliefValve::default()
    };
    HydraulicBoomLift::new(p, relief).expect("valid model")
}

/// The relief valve's override from 1 bar to 0.1 mbar: the relaxation rate, each method's cost
/// at rtol 1e-7 / 1e-8, and how far `θ(15 s)` of a tight run moves from the 0.1-mbar one.
fn override_sweep() {
    let ideal = Lift::Hydraulic(Box::new(hydraulic(10.0))).run(Method::Rodas4, 1e-11);
    let theta = |r: &ScenarioRun| r.samples.last().expect("samples").q[0];
    for dp in [1e5, 1e4, 1e3, 1e2] {
        let lift = Lift::Hydraulic(Box::new(hydraulic(dp)));
        let rate = match &lift {
            Lift::Hydraulic(h) => h.relief_rate(),
            Lift::Column(_) => unreachable!(),
        };
        let tight = lift.run(Method::Rodas4, 1e-11);
        let (d, r) = (
            lift.run(Method::Dopri5, 1e-7),
            lift.run(Method::Rodas4, 1e-8),
        );
        println!(
            "override {dp:.0e} Pa: relaxation {rate:.2e} 1/s; θ(15 s) − ideal {:+.1e} rel; \
             Dopri5 1e-7 {} evaluations ({} steps), Rodas4 1e-8 {} evaluations ({} steps, {} \
             Jacobians)",
            (theta(&tight) - theta(&ideal)) / theta(&ideal),
            d.stats.rhs_evals,
            d.stats.accepted + d.stats.rejected,
            r.stats.rhs_evals,
            r.stats.accepted + r.stats.rejected,
            r.stats.jacobian_evals
        );
    }
}

fn boom_lift(c: &mut Criterion) {
    override_sweep();
    let cases = [
        (
            "boom_lift_default",
            Lift::Column(Box::new(
                BoomLift::new(issue13_lift()).expect("valid model"),
            )),
            Method::Dopri5,
        ),
        (
            "boom_lift_stiff",
            Lift::Hydraulic(Box::new(
                HydraulicBoomLift::jlg_660sj_stiff().expect("valid model"),
            )),
            Method::Rodas4,
        ),
    ];
    for (name, lift, reference_method) in cases {
        let reference = lift.run(reference_method, 1e-11);
        println!(
            "{name}: reference {reference_method:?} rtol 1e-11: {} steps, {} evaluations",
            reference.stats.accepted, reference.stats.rhs_evals
        );
        let (dopri_tol, rodas_tol) = (1e-7, 1e-8);
        lift_report(
            &format!("{name} dopri5 {dopri_tol:e}"),
            &reference,
            &lift.run(Method::Dopri5, dopri_tol),
        );
        lift_report(
            &format!("{name} rodas4 {rodas_tol:e}"),
            &reference,
            &lift.run(Method::Rodas4, rodas_tol),
        );
        let mut group = c.benchmark_group(name);
        group.sample_size(10);
        group.warm_up_time(Duration::from_millis(1));
        group.measurement_time(Duration::from_secs(3));
        group.bench_function("dopri5", |b| b.iter(|| lift.run(Method::Dopri5, dopri_tol)));
        group.bench_function("rodas4", |b| b.iter(|| lift.run(Method::Rodas4, rodas_tol)));
        group.finish();
    }
}

criterion_group!(benches, stiff, boom_lift);
criterion_main!(benches);
