//! The call loop of the instruction-count examples (`jacobian_cost`, `generic_cost`): one
//! function called `count` times at one state, chosen before the loop so that each function is
//! a monomorphised loop of its own and no string comparison or dynamic call is counted with it.

use lagrangian::Error;
use nalgebra::SVector;
use std::hint::black_box;

/// Calls `f` `count` times at `(q, q̇)`, its arguments hidden from the optimiser, and sums a
/// component of its results so that no call can be dropped.
pub fn repeat<const N: usize>(
    count: u64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    f: impl Fn(&SVector<f64, N>, &SVector<f64, N>) -> Result<f64, Error>,
) -> Result<f64, Error> {
    let mut sink = 0.0;
    for _ in 0..count {
        sink += f(black_box(q), black_box(qd))?;
    }
    Ok(sink)
}

/// The error for a function name that clap admitted (it is in `functions`) but that has no arm
/// in the example's dispatch: refused, not silently counted as another function.
pub fn unknown_function(functions: &[&str]) -> Error {
    Error::invalid_option(
        "function",
        f64::NAN,
        format!(
            "one of the functions with an arm in the dispatch: {}",
            functions.join(", ")
        ),
    )
}
