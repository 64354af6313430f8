//! The arbitrary-`f64` strategy shared by `tests/hostile_inputs.rs` and
//! `tests/models_properties.rs`.

use proptest::prelude::*;

/// Any f64 at all, with the special values drawn often: NaN, ±∞, ±0, the extremes, subnormals,
/// and ordinary magnitudes.
pub fn hostile_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => any::<f64>(),
        2 => prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            f64::EPSILON,
            1.0,
            -1.0,
        ]),
        2 => -10.0..10.0_f64,
    ]
}
