//! Modes and frequency response of hand-built linearisations (`lagrangian::linear`) against
//! textbook closed forms derived below, each in its test's doc comment.
//!
//! The matrices `M`, `C`, `K` are written down from the systems' energies by hand (the crate's own
//! linearisation of a model is tested elsewhere); every expected value is a closed form, an
//! identity (Vieta's formulas, orthonormality) or an independent computation in this file, never
//! the library's output. Every mode's shape is also checked against its eigen-equation.

use lagrangian::linear::{
    log_space, DampedModeKind, DampedModes, Linearization, ModeKind, UndampedModes,
};
use lagrangian::Error;
use nalgebra::{matrix, Complex, Matrix1, SMatrix, SVector};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use std::f64::consts::PI;

type C64 = Complex<f64>;

/// A backward error of `16 ε ≈ 3.6e-15`: what a backward-stable eigensolver leaves on the small,
/// well-scaled systems here (a few roundings per entry of an `N`-term product, `N ≤ 3`).
const ROUNDING: f64 = 16.0 * f64::EPSILON;

/// A linearisation about the origin at rest, `t = 0.25 s` (so errors can be seen to carry it).
fn lin<const N: usize>(
    mass: SMatrix<f64, N, N>,
    damping: SMatrix<f64, N, N>,
    stiffness: SMatrix<f64, N, N>,
) -> Linearization<N> {
    Linearization {
        t: 0.25,
        q: SVector::zeros(),
        qd: SVector::zeros(),
        qdd: SVector::zeros(),
        mass,
        damping,
        stiffness,
    }
}

/// `‖K_s φ − ω² M φ‖ / ((‖K_s‖ + |ω²|‖M‖)‖φ‖)` computed here, and `ΦᵀMΦ = I` for all shapes:
/// every undamped mode satisfies its eigen-equation and the shapes are mass-orthonormal.
fn assert_undamped_residuals<const N: usize>(l: &Linearization<N>, modes: &UndampedModes<N>) {
    let k = (l.stiffness + l.stiffness.transpose()) * 0.5;
    let m = l.mass;
    assert_eq!(modes.modes.len(), N);
    for (i, a) in modes.modes.iter().enumerate() {
        let r = (k * a.shape - m * a.shape * a.omega_squared).norm()
            / ((k.norm() + a.omega_squared.abs() * m.norm()) * a.shape.norm());
        assert!(r < 1e-14, "mode {i}: residual {r:e}");
        assert!((a.residual - r).abs() < 1e-15);
        for (j, b) in modes.modes.iter().enumerate() {
            let g = a.shape.dot(&(m * b.shape));
            let expected = if i == j { 1.0 } else { 0.0 };
            assert!((g - expected).abs() < 1e-13, "φ{i}ᵀMφ{j} = {g}");
        }
    }
}

/// `‖P(λ)φ‖ / ((|λ|²‖M‖ + |λ|‖C‖ + ‖K‖)‖φ‖)`, `P(λ) = λ²M + λC + K`, computed here, below
/// `bound` for every damped mode; and the count `2·(underdamped pairs) + (other roots) = 2N`.
/// [`ROUNDING`] is the bound of a backward-stable computation on a well-scaled small system.
fn assert_damped_residuals<const N: usize>(
    l: &Linearization<N>,
    modes: &DampedModes<N>,
    bound: f64,
) {
    let (m, c, k) = (l.mass, l.damping, l.stiffness);
    for (i, d) in modes.modes.iter().enumerate() {
        let lam = d.eigenvalue;
        let p = SMatrix::<C64, N, N>::from_fn(|r, s| {
            lam * lam * m[(r, s)] + lam * c[(r, s)] + k[(r, s)]
        });
        let scale = lam.norm_sqr() * m.norm() + lam.norm() * c.norm() + k.norm();
        let r = (p * d.shape).norm() / (scale * d.shape.norm());
        assert!(r < bound, "mode {i} (λ = {lam}): residual {r:e}");
        // Both are rounding-level numbers: equal up to their own rounding.
        assert!((d.backward_error - r).abs() <= 0.1 * r + 2.0 * f64::EPSILON);
        assert_eq!(d.shape[d.dominant_coordinate], C64::new(1.0, 0.0));
    }
    let pairs = modes.underdamped().count()
        + modes
            .modes
            .iter()
            .filter(|d| d.kind == DampedModeKind::Unstable && d.eigenvalue.im > 0.0)
            .count();
    assert_eq!(2 * pairs + (modes.modes.len() - pairs), 2 * N);
    assert_eq!(modes.eigenvalues.len(), 2 * N);
}

/// The simple pendulum, `T = ½ m l² θ̇²`, `U = −m g l cos θ`: about `θ = 0`, `M = m l²`,
/// `K = ∂²U/∂θ² = m g l`, so `ω = √(g/l)` and the mass-normalised shape is `1/(l√m)`.
#[test]
fn simple_pendulum_frequency_is_sqrt_g_over_l() {
    let g = 9.81;
    for (m, l) in [(1.0, 1.0), (2.5, 0.3), (1200.0, 14.0)] {
        let p = lin(
            Matrix1::new(m * l * l),
            SMatrix::zeros(),
            Matrix1::new(m * g * l),
        );
        let modes = p.undamped_modes().unwrap();
        let mode = modes.modes[0];
        let omega = (g / l).sqrt();
        assert_eq!(mode.kind, ModeKind::Elastic);
        println!(
            "pendulum l = {l}: ω/√(g/l) − 1 = {:.1e}",
            mode.omega / omega - 1.0
        );
        assert!((mode.omega / omega - 1.0).abs() < 1e-15, "{}", mode.omega);
        assert!((mode.frequency_hz - omega / (2.0 * PI)).abs() < 1e-15);
        assert!((mode.shape[0] - 1.0 / (l * m.sqrt())).abs() < 1e-15 / (l * m.sqrt()));
        assert_eq!(mode.dominant_coordinate, 0);
        assert_eq!(mode.energy_fraction[0], 1.0);
        assert_undamped_residuals(&p, &modes);
        // Undamped, the quadratic problem gives λ = ±iω.
        let damped = p.damped_modes().unwrap();
        assert_eq!(damped.modes.len(), 1);
        let d = damped.modes[0];
        assert_eq!(d.kind, DampedModeKind::Underdamped);
        assert!((d.damped_frequency / omega - 1.0).abs() < 1e-15);
        assert!(d.damping_ratio.abs() < 1e-15);
        assert_damped_residuals(&p, &damped, ROUNDING);
    }
}

/// The double pendulum of equal point masses `m` on equal massless rods `l`, about the hanging
/// equilibrium: `T = ½ m l² (2θ̇₁² + 2θ̇₁θ̇₂ cos(θ₁−θ₂) + θ̇₂²)`, `U = −m g l (2 cos θ₁ + cos θ₂)`,
/// so `M = m l² [[2, 1], [1, 1]]`, `K = m g l diag(2, 1)`. With `μ = ω² l/g`,
/// `det(K − ω²M) ∝ (2 − 2μ)(1 − μ) − μ² = μ² − 4μ + 2 = 0`: `μ = 2 ∓ √2`. The second row
/// `−μ φ₁ + (1 − μ) φ₂ = 0` gives `φ₂/φ₁ = μ/(1 − μ) = +√2` (in phase, the slow mode) and `−√2`
/// (the fast mode), mass-normalised by `φ₁² m l² (2 + 2r + r²) = 1`.
#[test]
fn double_pendulum_frequencies_are_2_minus_and_plus_sqrt2() {
    let (m, l, g) = (3.0, 0.8, 9.81);
    let p = lin(
        matrix![2.0, 1.0; 1.0, 1.0] * (m * l * l),
        SMatrix::zeros(),
        matrix![2.0, 0.0; 0.0, 1.0] * (m * g * l),
    );
    let modes = p.undamped_modes().unwrap();
    let s2 = 2f64.sqrt();
    for (mode, (mu, r)) in modes.modes.iter().zip([(2.0 - s2, s2), (2.0 + s2, -s2)]) {
        assert_eq!(mode.kind, ModeKind::Elastic);
        let w2 = mu * g / l;
        println!(
            "double pendulum μ = {mu:.6}: ω²/(μg/l) − 1 = {:.1e}",
            mode.omega_squared / w2 - 1.0
        );
        assert!((mode.omega_squared / w2 - 1.0).abs() < 1e-14, "{mode:?}");
        assert!((mode.omega / w2.sqrt() - 1.0).abs() < 1e-14);
        let phi1 = 1.0 / (l * (m * (2.0 + 2.0 * r + r * r)).sqrt());
        // |φ₁|√M₁₁ = |φ₂|√M₂₂ here (a tie for the dominant coordinate, which rounding breaks
        // either way), so the shape is compared up to its overall sign.
        let sign = mode.shape[0].signum();
        assert!((mode.shape[0] * sign - phi1).abs() < 1e-14 * phi1);
        assert!((mode.shape[1] * sign - r * phi1).abs() < 1e-14 * phi1);
    }
    // Kinetic-energy fractions φᵢ²Mᵢᵢ/Σ: (2φ₁², r²φ₁²)/(2 + r²)φ₁² = (½, ½) for r² = 2.
    for mode in &modes.modes {
        assert!((mode.energy_fraction[0] - 0.5).abs() < 1e-14);
    }
    assert_undamped_residuals(&p, &modes);
}

/// Two masses in a chain, `k₁, c₁` from the wall to `m₁`, `k₂, c₂` from `m₁` to `m₂`:
/// `M = diag(m₁, m₂)`, `K = [[k₁+k₂, −k₂], [−k₂, k₂]]`, `C` likewise with `c`. Expanding
/// `det(λ²M + λC + K) = (m₁λ² + (c₁+c₂)λ + k₁+k₂)(m₂λ² + c₂λ + k₂) − (c₂λ + k₂)²` gives
/// `a₄λ⁴ + a₃λ³ + a₂λ² + a₁λ + a₀` with `a₄ = m₁m₂`, `a₃ = m₁c₂ + m₂(c₁+c₂)`,
/// `a₂ = m₁k₂ + m₂(k₁+k₂) + c₁c₂`, `a₁ = c₁k₂ + c₂k₁`, `a₀ = k₁k₂`.
///
/// The damping is not proportional, so the modes are complex. Checked: every root makes the
/// polynomial vanish to rounding, the roots satisfy Vieta's formulas `Σλ = −a₃/a₄`,
/// `Σ_{i<j} λᵢλⱼ = a₂/a₄`, `Πλ = a₀/a₄`, and `ζ = −Re λ/|λ|`.
#[test]
fn damped_two_mass_chain_roots_solve_the_characteristic_quartic() {
    let (m1, m2, k1, k2, c1, c2) = (2.0, 0.5, 300.0, 120.0, 1.5, 0.8);
    let p = lin(
        matrix![m1, 0.0; 0.0, m2],
        matrix![c1 + c2, -c2; -c2, c2],
        matrix![k1 + k2, -k2; -k2, k2],
    );
    let a = [
        k1 * k2,
        c1 * k2 + c2 * k1,
        m1 * k2 + m2 * (k1 + k2) + c1 * c2,
        m1 * c2 + m2 * (c1 + c2),
        m1 * m2,
    ];
    let modes = p.damped_modes().unwrap();
    assert_eq!(modes.underdamped().count(), 2);
    let roots = &modes.eigenvalues;
    let mut worst = 0.0f64;
    for &lam in roots {
        let (mut value, mut size) = (C64::new(0.0, 0.0), 0.0);
        for (i, &ai) in a.iter().enumerate() {
            value += lam.powi(i as i32) * ai;
            size += ai.abs() * lam.norm().powi(i as i32);
        }
        assert!(value.norm() / size < 1e-15, "p({lam}) = {value}");
        worst = worst.max(value.norm() / size);
    }
    let sum: C64 = roots.iter().sum();
    let product: C64 = roots.iter().product();
    let mut pairs = C64::new(0.0, 0.0);
    for i in 0..4 {
        for j in i + 1..4 {
            pairs += roots[i] * roots[j];
        }
    }
    println!(
        "quartic: worst |p(λ)|/Σ|aᵢ||λ|ⁱ = {worst:.1e}; Vieta relative errors {:.1e}, {:.1e}, {:.1e}",
        (sum - C64::new(-a[3] / a[4], 0.0)).norm() / (a[3] / a[4]),
        (pairs - C64::new(a[2] / a[4], 0.0)).norm() / (a[2] / a[4]),
        (product - C64::new(a[0] / a[4], 0.0)).norm() / (a[0] / a[4])
    );
    assert!((sum - C64::new(-a[3] / a[4], 0.0)).norm() < 1e-13 * a[3] / a[4]);
    assert!((pairs - C64::new(a[2] / a[4], 0.0)).norm() < 1e-13 * a[2] / a[4]);
    assert!((product - C64::new(a[0] / a[4], 0.0)).norm() < 1e-13 * a[0] / a[4]);
    for d in &modes.modes {
        let lam = d.eigenvalue;
        assert!(lam.im > 0.0 && lam.re < 0.0);
        assert_eq!(d.damping_ratio, -lam.re / lam.norm());
        assert!((d.natural_frequency - lam.norm()).abs() < 1e-15 * lam.norm());
        assert!((d.damped_frequency - lam.im).abs() < 1e-15 * lam.norm());
        assert!(d.damping_ratio > 0.0 && d.damping_ratio < 0.1);
    }
    assert_damped_residuals(&p, &modes, ROUNDING);
}

/// Rayleigh (proportional) damping `C = αM + βK` keeps the undamped shapes, and each mode obeys
/// `λ² + (α + βω²)λ + ω² = 0`: `ζ = α/(2ω) + βω/2`, `λ = −ζω ± iω√(1 − ζ²)`. On the chain above
/// with `ω` from its closed form `ω² = (b ∓ √(b² − 4m₁m₂k₁k₂))/(2m₁m₂)`,
/// `b = m₁k₂ + m₂(k₁ + k₂)` (the quartic with `c = 0`, a quadratic in `ω²`).
#[test]
fn proportional_damping_gives_rayleigh_damping_ratios() {
    let (m1, m2, k1, k2) = (2.0, 0.5, 300.0, 120.0);
    let (alpha, beta) = (0.4, 2e-3);
    let m = matrix![m1, 0.0; 0.0, m2];
    let k = matrix![k1 + k2, -k2; -k2, k2];
    let p = lin(m, m * alpha + k * beta, k);
    let b = m1 * k2 + m2 * (k1 + k2);
    let disc = (b * b - 4.0 * m1 * m2 * k1 * k2).sqrt();
    let omegas = [
        ((b - disc) / (2.0 * m1 * m2)).sqrt(),
        ((b + disc) / (2.0 * m1 * m2)).sqrt(),
    ];
    let undamped = p.undamped_modes().unwrap();
    let damped = p.damped_modes().unwrap();
    for (i, &w) in omegas.iter().enumerate() {
        let zeta = alpha / (2.0 * w) + beta * w / 2.0;
        let u = &undamped.modes[i];
        assert!((u.omega / w - 1.0).abs() < 1e-14);
        // Proportional damping: the modal damping ratio is exact.
        assert!(
            (u.modal_damping_ratio - zeta).abs() < 1e-14,
            "{} {zeta}",
            u.modal_damping_ratio
        );
        let d = &damped.modes[i];
        println!(
            "Rayleigh mode {i}: ζ = {zeta:.6}, damped ζ error {:.1e}, modal ζ error {:.1e}",
            d.damping_ratio - zeta,
            u.modal_damping_ratio - zeta
        );
        assert!((d.natural_frequency / w - 1.0).abs() < 1e-14);
        assert!(
            (d.damping_ratio - zeta).abs() < 1e-14,
            "{} {zeta}",
            d.damping_ratio
        );
        assert!((d.damped_frequency / (w * (1.0 - zeta * zeta).sqrt()) - 1.0).abs() < 1e-14);
        // The damped shape is the real undamped one, up to the normalisation.
        let ratio = u.shape[1 - d.dominant_coordinate] / u.shape[d.dominant_coordinate];
        let z = d.shape[1 - d.dominant_coordinate];
        assert!(
            (z - C64::new(ratio, 0.0)).norm() < 1e-13 * ratio.abs().max(1.0),
            "{z} {ratio}"
        );
    }
    assert_undamped_residuals(&p, &undamped);
    assert_damped_residuals(&p, &damped, ROUNDING);
}

/// A free–free chain of three masses joined by springs `k₁` (1–2) and `k₂` (2–3), no wall:
/// `det(K − sM) = −s [m₁m₂m₃ s² − (k₁m₃(m₁+m₂) + k₂m₁(m₂+m₃)) s + k₁k₂(m₁+m₂+m₃)]`. One
/// rigid-body mode `s = 0` with shape `(1, 1, 1)/√(m₁+m₂+m₃)` (mass-normalised), and two elastic
/// ones from the quadratic. Damped by dashpots `c` beside each spring (`C = (c/k) K` per spring),
/// the rigid coordinate gives a double root `λ = 0` (`P(λ)·1 = λ² M·1`): two rigid-body roots.
#[test]
fn free_free_chain_has_one_rigid_body_mode() {
    let (m1, m2, m3, k1, k2) = (
        2000.0 / 3.0,
        500.0 * PI,
        1000.0,
        1.7e5 / 7.0,
        4.0e5 * 2f64.sqrt(),
    );
    let lap = |a: f64, b: f64| matrix![a, -a, 0.0; -a, a + b, -b; 0.0, -b, b];
    let p = lin(
        SMatrix::<f64, 3, 3>::from_diagonal(&SVector::from([m1, m2, m3])),
        lap(30.0, 80.0),
        lap(k1, k2),
    );
    let modes = p.undamped_modes().unwrap();
    assert_eq!(modes.rigid_body_count(), 1);
    assert!(!modes.is_unstable());
    let rigid = modes.modes[0];
    assert_eq!(rigid.kind, ModeKind::RigidBody);
    assert_eq!(rigid.omega, 0.0);
    println!(
        "rigid-body ω² = {:.3e} = {:.2e} max|ω²|",
        rigid.omega_squared,
        rigid.omega_squared / modes.max_abs_omega_squared
    );
    assert!(rigid.omega_squared.abs() <= 1e-10 * modes.max_abs_omega_squared);
    let total = m1 + m2 + m3;
    for i in 0..3 {
        assert!((rigid.shape[i] - 1.0 / total.sqrt()).abs() < 1e-13 / total.sqrt());
    }
    let a = m1 * m2 * m3;
    let b = k1 * m3 * (m1 + m2) + k2 * m1 * (m2 + m3);
    let c = k1 * k2 * total;
    let disc = (b * b - 4.0 * a * c).sqrt();
    let expected = [(b - disc) / (2.0 * a), (b + disc) / (2.0 * a)];
    let elastic: Vec<_> = modes.elastic().collect();
    assert_eq!(elastic.len(), 2);
    for (mode, s) in elastic.iter().zip(expected) {
        assert!(
            (mode.omega_squared / s - 1.0).abs() < 1e-13,
            "{} {s}",
            mode.omega_squared
        );
    }
    assert_undamped_residuals(&p, &modes);

    let damped = p.damped_modes().unwrap();
    assert_eq!(damped.rigid_body_count(), 2);
    assert_eq!(damped.underdamped().count(), 2);
    for d in damped
        .modes
        .iter()
        .filter(|d| d.kind == DampedModeKind::RigidBody)
    {
        println!(
            "rigid-body root λ = {:.3e}, |λ|/max|λ| = {:.2e}, backward error {:.2e}",
            d.eigenvalue,
            d.natural_frequency / damped.max_abs_eigenvalue,
            d.backward_error
        );
        assert!(d.natural_frequency <= 1e-5 * damped.max_abs_eigenvalue);
        assert_eq!(d.damping_ratio, 0.0);
        // The shape of the double root is the rigid translation.
        for i in 0..3 {
            assert!(
                (d.shape[i] - C64::new(1.0, 0.0)).norm() < 1e-7,
                "{}",
                d.shape
            );
        }
    }
    // The defective double root is split by rounding of order √ε·|λ|max, so its residual is
    // only as small as that; the elastic roots are exact to rounding.
    assert_damped_residuals(&p, &damped, 1e-14);
}

/// The inverted pendulum, `U = +m g l cos θ` about `θ = 0`: `K = −m g l`, so `ω² = −g/l`
/// (unstable, growth rate `√(g/l)`), and the damped problem `m l² λ² + c λ − m g l = 0` has the
/// real roots `(−c ± √(c² + 4 m² l³ g))/(2 m l²)`, one of them positive (divergence).
#[test]
fn inverted_pendulum_is_unstable() {
    let (m, l, g, c) = (2.0, 0.5, 9.81, 0.3);
    let p = lin(
        Matrix1::new(m * l * l),
        Matrix1::new(c),
        Matrix1::new(-m * g * l),
    );
    let modes = p.undamped_modes().unwrap();
    assert!(modes.is_unstable());
    assert_eq!(modes.modes[0].kind, ModeKind::Unstable);
    assert!((modes.modes[0].omega_squared / (-g / l) - 1.0).abs() < 1e-15);
    assert!((modes.modes[0].growth_rate() / (g / l).sqrt() - 1.0).abs() < 1e-15);
    let damped = p.damped_modes().unwrap();
    assert!(damped.is_unstable());
    let disc = (c * c + 4.0 * m * m * l * l * l * g).sqrt();
    let (slow, fast) = (
        (-c + disc) / (2.0 * m * l * l),
        (-c - disc) / (2.0 * m * l * l),
    );
    let kinds: Vec<_> = damped
        .modes
        .iter()
        .map(|d| (d.kind, d.eigenvalue.re))
        .collect();
    assert_eq!(kinds.len(), 2);
    for (kind, re) in kinds {
        match kind {
            DampedModeKind::Unstable => assert!((re / slow - 1.0).abs() < 1e-14),
            DampedModeKind::Overdamped => assert!((re / fast - 1.0).abs() < 1e-14),
            other => panic!("unexpected {other:?}"),
        }
    }
    assert_damped_residuals(&p, &damped, ROUNDING);
}

/// Three identical, uncoupled damped oscillators (`M = I`, `C = 0.2 I`, `K = 16 I`): the pair
/// `λ = −ζω ± iω√(1−ζ²)`, `ω = 4`, `ζ = 0.2/(2·4)`, is a triple, semisimple root, and the three
/// modes reported for it must have independent shapes (any basis of the space):
/// `|det[φ₁ φ₂ φ₃]|` is measured against `Π‖φᵢ‖` (1 for an orthogonal basis). Every vector is a
/// null vector of `P(λ) = p(λ) I` here, so only the orthogonalisation against the shapes already
/// found can give three (from two fixed starting vectors, at most two would differ).
#[test]
fn repeated_roots_get_independent_shapes() {
    let p = lin(
        SMatrix::<f64, 3, 3>::identity(),
        SMatrix::identity() * 0.2,
        SMatrix::identity() * 16.0,
    );
    let damped = p.damped_modes().unwrap();
    assert_eq!(damped.modes.len(), 3);
    let shapes = SMatrix::<C64, 3, 3>::from_columns(&[
        damped.modes[0].shape,
        damped.modes[1].shape,
        damped.modes[2].shape,
    ]);
    let volume =
        shapes.determinant().norm() / damped.modes.iter().map(|d| d.shape.norm()).product::<f64>();
    println!("triple root: |det[φ₁ φ₂ φ₃]| / Π‖φᵢ‖ = {volume:.3}");
    assert!(volume > 0.1, "{shapes}");
    for d in &damped.modes {
        assert!((d.natural_frequency - 4.0).abs() < 1e-14);
        assert!((d.damping_ratio - 0.2 / (2.0 * 4.0)).abs() < 1e-14);
    }
    assert_damped_residuals(&p, &damped, ROUNDING);
}

/// The receptance of one mass on a spring and dashpot, `m ẍ + c ẋ + k x = F e^{iωt}`:
/// `x = F/(k − ω²m + iωc)`, checked over a log grid through the resonance.
#[test]
fn single_dof_receptance_is_the_closed_form() {
    let (m, c, k) = (3.0, 2.4, 1200.0);
    let p = lin(Matrix1::new(m), Matrix1::new(c), Matrix1::new(k));
    let w = log_space(0.1, 1000.0, 301).unwrap();
    let h = p.frequency_response(0, &[0], &w).unwrap();
    let mag = h.magnitude(0).unwrap();
    let phase = h.phase(0).unwrap();
    let mut worst = 0.0f64;
    for (i, &w) in w.iter().enumerate() {
        let exact = C64::new(1.0, 0.0) / C64::new(k - w * w * m, w * c);
        let got = h.channel(0).unwrap()[i];
        worst = worst.max((got - exact).norm() / exact.norm());
        assert!((mag[i] - exact.norm()).abs() <= 1e-14 * exact.norm());
        // The phase lags from 0 towards −π, through −π/2 at ω_n; unwrapped it never jumps.
        assert!(
            (phase[i] - exact.arg()).abs() < 1e-13,
            "{} {}",
            phase[i],
            exact.arg()
        );
    }
    println!("SDOF receptance: worst relative error {worst:.1e} over 301 frequencies");
    assert!(worst < 1e-15, "{worst:e}");
    // One peak, at the SDOF maximum of |H|, ω_n √(1 − 2ζ²).
    let fine = log_space(15.0, 25.0, 20001).unwrap();
    let peaks = p
        .frequency_response(0, &[0], &fine)
        .unwrap()
        .peaks(0)
        .unwrap();
    assert_eq!(peaks.len(), 1);
    let (wn, zeta) = ((k / m).sqrt(), c / (2.0 * (k * m).sqrt()));
    let expected = wn * (1.0 - 2.0 * zeta * zeta).sqrt();
    assert!(
        (peaks[0].omega / expected - 1.0).abs() < 1e-8,
        "{} {expected}",
        peaks[0].omega
    );
}

/// The two-mass chain above, forced on mass 1: Cramer's rule on `(K − ω²M + iωC) x = e₁` gives
/// `H₁₁ = (k₂ − ω²m₂ + iωc₂)/Δ`, `H₂₁ = (k₂ + iωc₂)/Δ`, `Δ = det(K − ω²M + iωC)`, the quartic of
/// the chain at `λ = iω`. Checked on a grid; then the maxima of `|H₁₁|`, located on a fine grid,
/// against the maxima of the closed form (golden-section search here) and against the damped
/// natural frequencies `ω_d = Im λ` of the modes.
///
/// Near a mode, `H ≈ R/(σ + i(ω − ω_d)) + B` with `σ = ζω`, residue `R` and a background `B` from
/// the other roots; `d|H|²/dω = 0` gives `ω_peak − ω_d ≈ σ² Im(R B̄)/|R|²`: the peak lies inside
/// the mode's half-power band (`|ω_peak/ω_d − 1| < ζ`) and converges to `ω_d` *quadratically* in
/// the damping. Both are checked, the latter by scaling `C` by 1/10 (the relative shift must
/// fall by about 100, and certainly by more than the 10 of a first-order error).
#[test]
fn two_dof_receptance_peaks_sit_at_the_damped_resonances() {
    let (m1, m2, k1, k2) = (2.0, 0.5, 300.0, 120.0);
    let mut shifts = Vec::new();
    for scale in [1.0, 0.1] {
        let (c1, c2) = (1.5 * scale, 0.8 * scale);
        let p = lin(
            matrix![m1, 0.0; 0.0, m2],
            matrix![c1 + c2, -c2; -c2, c2],
            matrix![k1 + k2, -k2; -k2, k2],
        );
        let delta = |w: f64| {
            let s = C64::new(0.0, w);
            (s * s * m1 + s * (c1 + c2) + k1 + k2) * (s * s * m2 + s * c2 + k2)
                - (s * c2 + k2).powi(2)
        };
        let h11 = |w: f64| C64::new(k2 - w * w * m2, w * c2) / delta(w);
        let h21 = |w: f64| C64::new(k2, w * c2) / delta(w);
        let grid = log_space(1.0, 100.0, 401).unwrap();
        let h = p.frequency_response(0, &[0, 1], &grid).unwrap();
        let mut worst = 0.0f64;
        for (i, &w) in grid.iter().enumerate() {
            let (a, b) = (h.channel(0).unwrap()[i], h.channel(1).unwrap()[i]);
            worst = worst
                .max((a - h11(w)).norm() / h11(w).norm())
                .max((b - h21(w)).norm() / h21(w).norm());
            assert!((a - h11(w)).norm() < 1e-13 * h11(w).norm(), "ω = {w}");
            assert!((b - h21(w)).norm() < 1e-13 * h21(w).norm(), "ω = {w}");
        }
        println!("C × {scale}: H₁₁, H₂₁ worst relative error {worst:.1e} over 401 frequencies");
        let modes = p.damped_modes().unwrap();
        let fine = log_space(5.0, 40.0, 200_001).unwrap();
        let peaks = p
            .frequency_response(0, &[0], &fine)
            .unwrap()
            .peaks(0)
            .unwrap();
        assert_eq!(peaks.len(), 2, "{peaks:?}");
        let mut these = Vec::new();
        for (peak, mode) in peaks.iter().zip(modes.underdamped()) {
            // The exact maximum of the closed form, by golden-section search on ±1 % around it.
            let (mut a, mut b) = (peak.omega * 0.99, peak.omega * 1.01);
            let gr = (5f64.sqrt() - 1.0) / 2.0;
            for _ in 0..200 {
                let (x1, x2) = (b - gr * (b - a), a + gr * (b - a));
                if h11(x1).norm() > h11(x2).norm() {
                    b = x2;
                } else {
                    a = x1;
                }
            }
            let exact = 0.5 * (a + b);
            // Grid spacing 1e-5 relative, refined by the parabola.
            assert!(
                (peak.omega / exact - 1.0).abs() < 1e-8,
                "{} {exact}",
                peak.omega
            );
            let (wd, zeta) = (mode.damped_frequency, mode.damping_ratio);
            let shift = peak.omega / wd - 1.0;
            println!(
                "C × {scale}: mode ω_d = {wd:.6} rad/s, ζ = {zeta:.5}: peak at {:.6} rad/s \
                 (closed-form maximum {exact:.6}, error {:.1e}), relative shift {shift:.3e}",
                peak.omega,
                peak.omega / exact - 1.0
            );
            assert!(shift.abs() < zeta, "{shift:e} {zeta}");
            these.push(shift);
        }
        shifts.push(these);
    }
    for (mode, (light, heavy)) in shifts[1].iter().zip(&shifts[0]).enumerate() {
        let ratio = light / heavy;
        println!("mode {mode}: shift ratio at C/10 = {ratio:.4}");
        assert!(ratio.abs() < 0.02, "mode {mode}: {ratio}");
    }
}

#[test]
fn refuses_bad_input_with_errors_that_name_it() {
    let good = lin(
        SMatrix::<f64, 2, 2>::identity(),
        SMatrix::zeros(),
        matrix![4.0, 0.0; 0.0, 9.0],
    );
    let mut bad_mass = good;
    bad_mass.mass[(1, 1)] = -1.0;
    assert_eq!(
        bad_mass.undamped_modes().unwrap_err(),
        Error::MassMatrixNotPositiveDefinite {
            t: 0.25,
            coordinate: 1,
            pivot: -1.0
        }
    );
    assert_eq!(
        bad_mass.damped_modes().unwrap_err(),
        Error::MassMatrixNotPositiveDefinite {
            t: 0.25,
            coordinate: 1,
            pivot: -1.0
        }
    );
    let mut nan = good;
    nan.stiffness[(0, 1)] = f64::NAN;
    for e in [
        nan.undamped_modes().unwrap_err(),
        nan.damped_modes().unwrap_err(),
        nan.receptance(1.0, 0).unwrap_err(),
    ] {
        assert!(
            matches!(&e, Error::NonFinite { t, quantity } if *t == 0.25 && quantity.contains('K')),
            "{e}"
        );
    }
    for tol in [-1e-3, 1.0, f64::NAN] {
        assert!(matches!(
            good.undamped_modes_with(tol).unwrap_err(),
            Error::InvalidOption { .. }
        ));
        assert!(matches!(
            good.damped_modes_with(tol).unwrap_err(),
            Error::InvalidOption { .. }
        ));
    }
    let e = good.receptance(1.0, 2).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid option `input` = 2: expected a coordinate index in 0..2"
    );
    assert!(matches!(
        good.receptance(-1.0, 0),
        Err(Error::InvalidOption { .. })
    ));
    // Exactly at the undamped resonance ω = 2 the dynamic stiffness is singular.
    let e = good.receptance(2.0, 0).unwrap_err();
    assert!(
        matches!(e, Error::OutOfRange { value, .. } if value == 2.0),
        "{e}"
    );
    let w = [1.0, 2.0, 1.5];
    assert!(matches!(
        good.frequency_response(0, &[0], &w),
        Err(Error::InvalidOption { value, .. }) if value == 1.5
    ));
    assert!(good.frequency_response(0, &[], &[1.0]).is_err());
    assert!(good.frequency_response(0, &[5], &[1.0]).is_err());
    let h = good.frequency_response(0, &[1], &[1.0, 2.5]).unwrap();
    assert!(matches!(h.magnitude(0), Err(Error::InvalidOption { .. })));
    // A system without coordinates has no modes (and does not panic).
    let empty = lin(
        SMatrix::<f64, 0, 0>::zeros(),
        SMatrix::zeros(),
        SMatrix::zeros(),
    );
    assert!(empty.undamped_modes().unwrap().modes.is_empty());
    assert!(empty.damped_modes().unwrap().modes.is_empty());
    assert!(empty.frequency_response(0, &[0], &[1.0]).is_err());
    for (a, b, n) in [
        (0.0, 1.0, 10),
        (1.0, 1.0, 10),
        (1.0, 2.0, 1),
        (f64::NAN, 2.0, 3),
    ] {
        assert!(matches!(
            log_space(a, b, n),
            Err(Error::InvalidOption { .. })
        ));
    }
}

/// A random SPD `M = AᵀA + I` and arbitrary (non-symmetric) `C`, `K` of size 4: whatever the
/// spectrum, every damped mode satisfies `P(λ)φ ≈ 0`, the roots come in the right number, the
/// sum of all roots is `trace(A) = −trace(M⁻¹C)` and their product `det(A) = det(K)/det(M)`
/// (identities of the state matrix), and every undamped mode satisfies its eigen-equation.
fn random_system(a: &[f64], c: &[f64], k: &[f64]) -> Linearization<4> {
    let a = SMatrix::<f64, 4, 4>::from_iterator(a.iter().copied());
    let k = SMatrix::<f64, 4, 4>::from_iterator(k.iter().copied());
    // K = BᵀB + a circulatory (antisymmetric) part, so it is non-symmetric but mostly stable.
    lin(
        a.transpose() * a + SMatrix::identity(),
        SMatrix::<f64, 4, 4>::from_iterator(c.iter().copied()),
        k.transpose() * k + (k - k.transpose()) * 0.3,
    )
}

/// 500 systems of [`random_system`] from a fixed seed: the same checks, and the worst figures
/// printed (`cargo test --test suite modes:: random_systems -- --nocapture`) for docs/analysis.md.
#[test]
fn random_systems_worst_residuals() {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = |lo: f64, hi: f64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        lo + (hi - lo) * (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut undamped_worst, mut damped_worst, mut trace_worst) = (0.0f64, 0.0f64, 0.0f64);
    let mut unstable = 0;
    for _ in 0..500 {
        let a: Vec<f64> = (0..16).map(|_| next(-2.0, 2.0)).collect();
        let c: Vec<f64> = (0..16).map(|_| next(-1.0, 1.0)).collect();
        let k: Vec<f64> = (0..16).map(|_| next(-3.0, 3.0)).collect();
        let p = random_system(&a, &c, &k);
        let undamped = p.undamped_modes().unwrap();
        assert_undamped_residuals(&p, &undamped);
        let damped = p.damped_modes().unwrap();
        assert_damped_residuals(&p, &damped, 1e-13);
        unstable += usize::from(damped.is_unstable());
        undamped_worst = undamped
            .modes
            .iter()
            .map(|m| m.residual)
            .fold(undamped_worst, f64::max);
        damped_worst = damped
            .modes
            .iter()
            .map(|m| m.backward_error)
            .fold(damped_worst, f64::max);
        let trace = -(p.mass.try_inverse().unwrap() * p.damping).trace();
        let sum: C64 = damped.eigenvalues.iter().sum();
        trace_worst =
            trace_worst.max((sum - C64::new(trace, 0.0)).norm() / damped.max_abs_eigenvalue);
    }
    println!(
        "500 random 4-DOF systems ({unstable} with a growing root): worst undamped residual \
         {undamped_worst:.2e}, worst damped backward error {damped_worst:.2e}, worst \
         |Σλ − trace A|/max|λ| {trace_worst:.2e}"
    );
}

proptest! {
    // proptest's default number of cases (256, or `PROPTEST_CASES`): each takes well under a
    // millisecond.
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/modes.txt",
        ))),
        ..ProptestConfig::default()
    })]
    #[test]
    fn every_mode_satisfies_its_eigen_equation(
        a in prop::collection::vec(-2.0..2.0f64, 16),
        c in prop::collection::vec(-1.0..1.0f64, 16),
        k in prop::collection::vec(-3.0..3.0f64, 16),
    ) {
        let p = random_system(&a, &c, &k);
        let undamped = p.undamped_modes().unwrap();
        assert_undamped_residuals(&p, &undamped);
        let damped = p.damped_modes().unwrap();
        assert_damped_residuals(&p, &damped, 1e-13);
        let minv = p.mass.try_inverse().unwrap();
        let trace = -(minv * p.damping).trace();
        let det = p.stiffness.determinant() / p.mass.determinant();
        let sum: C64 = damped.eigenvalues.iter().sum();
        let product: C64 = damped.eigenvalues.iter().product();
        let scale = damped.max_abs_eigenvalue;
        prop_assert!((sum - C64::new(trace, 0.0)).norm() < 1e-12 * scale, "{} {}", sum, trace);
        prop_assert!(
            (product - C64::new(det, 0.0)).norm() < 1e-11 * scale.powi(8).max(det.abs()),
            "{} {}", product, det
        );
    }
}
