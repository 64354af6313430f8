//! The 45 s pile-press run of `tests/support/pile_press_scipy_case.json` — the shipped scenario,
//! `PilePress::new(PilePressParams::zyj860b(), Scenario::paper())` from its static equilibrium with
//! its stop times, which the file writes out for the script — with Dopri5 at the case's tolerances: the Rust side of the comparison with the SymPy + SciPy script
//! `benches/scipy/pile_press.py`, which integrates the same file's problem with `solve_ivp`.
//! Prints the steps, the evaluations, the end state and the error against Dopri5 at 1e-12, then
//! times the run. The ratio against the script comes from `bash benches/scipy/run.sh` (CPU
//! times on both sides); see docs/performance.md, "Against SymPy + SciPy".
//!
//! Run: `cargo bench -p lagrangian-benches --bench scipy_compare`.

#[path = "../tests/support/pile_press_closed_form.rs"]
mod closed_form;
#[path = "../tests/support/pile_press_energies.rs"]
mod energies;
#[path = "../tests/support/pile_press_scipy_case.rs"]
mod scipy_case;

use criterion::{criterion_group, criterion_main, Criterion};
use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use scipy_case::{dopri, Case};
use std::hint::black_box;
use std::time::Duration;

fn scipy_compare(c: &mut Criterion) {
    let case = Case::load(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).expect("the case file");
    let model = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).expect("defaults");
    if let Err(e) = case.check_shipped(&model) {
        panic!("{e}");
    }
    let (reference, _) = case
        .run(&model, &dopri(1e-12, 1e-12))
        .expect("the reference run");
    let solver = dopri(case.rtol, case.atol);
    let (run, stats) = case.run(&model, &solver).expect("the run");
    let worst = case.worst_error(&run, &reference);
    println!(
        "scipy case, Dopri5 rtol = {} atol = {}: {} steps, {} evaluations, worst position error \
         at the sample times {worst:.2e} m; end state [q | q̇] {:?}",
        case.rtol,
        case.atol,
        stats.accepted,
        stats.rhs_evals,
        run[run.len() - 1].iter().collect::<Vec<_>>()
    );
    let mut g = c.benchmark_group("scipy_compare");
    g.sample_size(20);
    g.measurement_time(Duration::from_secs(5));
    g.bench_function("pile_press_45s_dopri5", |b| {
        b.iter(|| case.run(&model, black_box(&solver)))
    });
    g.finish();
}

criterion_group!(benches, scipy_compare);
criterion_main!(benches);
