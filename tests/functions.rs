//! `lagrangian::functions` against closed forms: `atan2`'s value, gradient and Hessian at random
//! points, on the lines `x = 0` and `y = 0` exactly (where num-dual's own `atan2` gives NaN
//! derivatives), and through both derivation paths of a model whose coordinate is an `atan2`.

use lagrangian::functions::atan2;
use lagrangian::kinematics::{self, Kinematics};
use lagrangian::num_dual::{hessian, Dual2Vec64};
use lagrangian::{derive_equations_of_motion, DualScalar, Dynamics, EquationsOfMotion, Lagrangian};
use nalgebra::{vector, SVector};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

/// Value, gradient (∂/∂x, ∂/∂y) and Hessian of `atan2(y, x)` by num-dual's `hessian`.
fn ad(x: f64, y: f64) -> (f64, [f64; 2], [[f64; 2]; 2]) {
    let (v, g, h) = hessian(
        |p: SVector<Dual2Vec64<nalgebra::Const<2>>, 2>| atan2(p[1], p[0]),
        &vector![x, y],
    );
    (
        v,
        [g[0], g[1]],
        [[h[(0, 0)], h[(0, 1)]], [h[(1, 0)], h[(1, 1)]]],
    )
}

/// The textbook derivatives: ∂θ/∂x = −y/r², ∂θ/∂y = x/r², ∂²θ/∂x² = 2xy/r⁴ = −∂²θ/∂y²,
/// ∂²θ/∂x∂y = (y² − x²)/r⁴.
fn exact(x: f64, y: f64) -> ([f64; 2], [[f64; 2]; 2]) {
    let r2 = x * x + y * y;
    let r4 = r2 * r2;
    let xy = 2.0 * x * y / r4;
    let mixed = (y * y - x * x) / r4;
    ([-y / r2, x / r2], [[xy, mixed], [mixed, -xy]])
}

/// Largest error relative to the scale of each order (1/r for the gradient, 1/r² for the
/// Hessian), and whether the value is `f64::atan2`'s.
fn check(x: f64, y: f64) -> Result<(), TestCaseError> {
    let (v, g, h) = ad(x, y);
    // `==`: the same number, where a zero may come out as +0 for the −0 of `f64::atan2`.
    prop_assert!(
        v == y.atan2(x),
        "value {} vs {} at ({}, {})",
        v,
        y.atan2(x),
        x,
        y
    );
    let (ge, he) = exact(x, y);
    let r2 = x * x + y * y;
    for i in 0..2 {
        prop_assert!(
            (g[i] - ge[i]).abs() * r2.sqrt() < 1e-14,
            "gradient {:?} vs {:?} at ({}, {})",
            g,
            ge,
            x,
            y
        );
        for j in 0..2 {
            prop_assert!(
                (h[i][j] - he[i][j]).abs() * r2 < 1e-13,
                "Hessian {:?} vs {:?} at ({}, {})",
                h,
                he,
                x,
                y
            );
        }
    }
    Ok(())
}

fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![-1e3..1e3_f64, -1.0..1.0_f64, -1e-6..1e-6_f64]
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/functions.txt",
        ))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn atan2_matches_the_closed_form(x in coordinate(), y in coordinate()) {
        prop_assume!(x != 0.0 || y != 0.0);
        check(x, y)?;
    }

    #[test]
    fn atan2_is_exact_on_the_axes(r in coordinate()) {
        prop_assume!(r != 0.0);
        for (x, y) in [(0.0, r), (r, 0.0), (-0.0, r), (r, -0.0)] {
            check(x, y)?;
        }
    }
}

#[test]
fn atan2_at_the_origin_has_no_derivative() {
    let (v, g, _) = ad(0.0, 0.0);
    assert_eq!(v, 0.0);
    assert!(g.iter().all(|d| d.is_nan()));
}

/// A rotor of inertia `i` turned through the angle φ(q) = atan2(1, q) of a point sliding along
/// the line y = 1: T = ½ i φ′(q)² q̇², so M = i φ′², h = i φ′ φ″ q̇², with φ′ = −1/(1 + q²) and
/// φ″ = 2q/(1 + q²)². At q = 0 the point is straight above the axis (x = 0 exactly).
struct SlidingRotor {
    inertia: f64,
}

impl Kinematics<1, 1> for SlidingRotor {
    fn weights(&self) -> SVector<f64, 1> {
        vector![self.inertia]
    }
    fn coordinates<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> SVector<D, 1> {
        vector![atan2(D::one(), q[0])]
    }
}

impl Lagrangian<1> for SlidingRotor {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D {
        kinematics::kinetic_energy(self, t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>) -> D {
        D::zero()
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, 1>,
        qd: &SVector<S, 1>,
    ) -> EquationsOfMotion<1, S> {
        kinematics::equations_of_motion(self, t, q, qd)
    }
}

#[test]
fn both_paths_are_exact_through_the_vertical() {
    let model = SlidingRotor { inertia: 2.5 };
    for q in [0.0, -0.0, 0.3, -1.7] {
        let qd = 0.8;
        let d1 = -1.0 / (1.0 + q * q);
        let d2 = 2.0 * q / ((1.0 + q * q) * (1.0 + q * q));
        let (m, h) = (model.inertia * d1 * d1, model.inertia * d1 * d2 * qd * qd);
        for (path, eom) in [
            (
                "kinematics",
                model.equations_of_motion(0.0, &vector![q], &vector![qd]),
            ),
            (
                "generic",
                derive_equations_of_motion(&model, 0.0, &vector![q], &vector![qd]),
            ),
        ] {
            let (mass, velocity) = (eom.mass_matrix[(0, 0)], eom.velocity_terms[0]);
            assert!(
                (mass - m).abs() < 1e-14 * m,
                "{path}: M = {mass}, expected {m} at q = {q}"
            );
            assert!(
                (velocity - h).abs() < 1e-14 * m * qd * qd,
                "{path}: h = {velocity}, expected {h} at q = {q}"
            );
        }
        let qdd = model.accelerations(0.0, &vector![q], &vector![qd]).unwrap();
        assert!(
            (qdd[0] + h / m).abs() < 1e-13 * qd * qd,
            "q̈ = {} at q = {q}",
            qdd[0]
        );
    }
}

// ---------------------------------------------------------------------------------------------
// tanh: num-dual's is sinh/cosh, NaN for a dual beyond |x| ≈ 710.
// ---------------------------------------------------------------------------------------------

/// `f64` values bit for bit those of `f64::tanh`, across the switch at |x| = 20 and far beyond.
#[test]
fn tanh_value_is_f64_tanh() {
    let mut x = -1e4;
    while x <= 1e4 {
        for v in [x, 20.0, -20.0, 20.0_f64.next_up(), (-20.0_f64).next_down()] {
            assert_eq!(
                lagrangian::functions::tanh(v).to_bits(),
                v.tanh().to_bits(),
                "x = {v}"
            );
        }
        x += 0.37;
    }
    // The plain-float shortcut beyond |x| = 20 (the sign) at the ends of the range.
    for v in [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        -f64::MAX,
        19.1,
        710.0,
    ] {
        assert_eq!(
            lagrangian::functions::tanh(v).to_bits(),
            v.tanh().to_bits(),
            "x = {v}"
        );
    }
    assert!(lagrangian::functions::tanh(f64::NAN).is_nan());
}

/// First and second derivatives against the closed forms `1 − t²` and `−2t(1 − t²)`, finite
/// for every argument (num-dual's own are NaN beyond ~710, which the test also shows).
#[test]
fn tanh_derivatives_are_exact_everywhere() {
    use lagrangian::num_dual::{second_derivative, DualNum};
    let mut worst = 0.0f64;
    for x in [
        -1e6, -800.0, -30.0, -20.5, -20.0, -3.0, -0.1, 0.0, 0.2, 5.0, 19.9, 20.1, 700.0, 1e300,
    ] {
        let (v, d1, d2): (f64, f64, f64) = second_derivative(lagrangian::functions::tanh, x);
        let t = x.tanh();
        let (e1, e2) = (1.0 - t * t, -2.0 * t * (1.0 - t * t));
        // The dual value is num-dual's sinh/cosh below 20: within an ulp or two of f64::tanh.
        let close = (v - t).abs() <= 2.0 * f64::EPSILON * t.abs();
        assert!(
            close && d1.is_finite() && d2.is_finite(),
            "x = {x}: {v} {d1} {d2}"
        );
        // Near the switch 1 − t² ≈ 1.7e-17: absolute agreement at rounding of 1.
        worst = worst.max((d1 - e1).abs()).max((d2 - e2).abs());
    }
    eprintln!("[figure] functions::tanh derivatives vs closed forms: worst {worst:.1e}");
    assert!(worst < 2e-15); // ~10 ulp of 1
    let (_, d1, _) = second_derivative(|x: lagrangian::num_dual::Dual2_64| x.tanh(), 800.0);
    assert!(d1.is_nan(), "num-dual's tanh is finite now: {d1}");
}

/// The regression that found it: the pile press with the slewing brake regularised at
/// 0.01 rad/s (the stiff variant of issue 13) had a NaN damping matrix once the brake engaged
/// on a turning motor (|ω/ε| > 710), and Rodas4 stopped at t = 0.019 s.
#[test]
fn the_stiff_brake_has_a_finite_jacobian() {
    use lagrangian::linear::state_jacobian;
    use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
    let mut p = PilePressParams::zyj860b();
    p.slew_brake_slip_speed = 0.01;
    let press = PilePress::new(p, Scenario::paper()).unwrap();
    let (q, _) = press.static_equilibrium();
    let qd = SVector::<f64, 6>::from([0.5, 0.0, 0.01, -0.02, 20.0, 0.2]);
    for t in [0.0, 0.02, 1.0, 20.0, 40.0] {
        let j = state_jacobian(&press, t, &q, &qd).expect("a finite Jacobian");
        assert!(
            j.wrt_q.iter().chain(j.wrt_qd.iter()).all(|x| x.is_finite()),
            "t = {t}"
        );
    }
}
