//! The property runner shared by `tests/properties.rs` and `tests/models_properties.rs`. Each
//! property draws from its own fixed seed (`tests/support/seeds.rs`, which the including file
//! declares as `mod seeds`), so that a run is the same every time unless a soak asks otherwise.

use proptest::strategy::Strategy;
use proptest::test_runner::{Config as ProptestConfig, TestCaseError, TestRunner};
use std::cell::Cell;

/// Runs `test` over `strategy` from the fixed seed of `name`; each passing case returns a figure
/// (a drift, a residual), and the worst one is printed and returned. A failing case panics with
/// proptest's shrunk input.
pub fn run<S: Strategy>(
    name: &str,
    figure: &str,
    config: ProptestConfig,
    strategy: S,
    test: impl Fn(S::Value) -> Result<f64, TestCaseError>,
) -> f64 {
    let worst = Cell::new(0.0_f64);
    let passed = Cell::new(0u32);
    let rejected = Cell::new(0u32);
    let mut runner = TestRunner::new(super::seeds::seeded(config, name));
    let result = runner.run(&strategy, |v| {
        let x = test(v).inspect_err(|e| {
            if matches!(e, TestCaseError::Reject(_)) {
                rejected.set(rejected.get() + 1);
            }
        })?;
        worst.set(worst.get().max(x));
        passed.set(passed.get() + 1);
        Ok(())
    });
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    eprintln!(
        "[figure] {name}: worst {figure} = {:.3e} over {} cases ({} draws rejected as \
         inadmissible)",
        worst.get(),
        passed.get(),
        rejected.get()
    );
    worst.get()
}
