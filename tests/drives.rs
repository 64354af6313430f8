//! The drive, brake and friction laws of `models::drives` and the pile press's generalised
//! forces, against hand formulas at chosen points (issue 20, item 2).
//!
//! The expected values are not computed by the crate: each literal was evaluated from the law
//! its documentation states, in 30-digit arithmetic (Python's `mpmath`, the script in each
//! test's comment), so that a wrong factor, sign, argument or switching time in the code — or
//! the same error in a function and its inverse — fails here.

// The literals keep the digits mpmath printed; f64 rounds them, which is the point.
#![allow(clippy::excessive_precision)]

use lagrangian::models::drives::{
    regularized_sign, smooth_switch, Brake, CoulombFriction, HydraulicMotor, Profile,
};
use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use lagrangian::nalgebra::{vector, SVector};
use lagrangian::num_dual::{Dual64, DualNum};
use lagrangian::{Error, Lagrangian};
#[path = "support/eq23.rs"]
mod eq23;

/// `|a − b| ≤ tol·max(1, |b|)`.
#[track_caller]
fn close(a: f64, b: f64, tol: f64) {
    assert!(
        (a - b).abs() <= tol * b.abs().max(1.0),
        "{a:e} vs {b:e} (difference {:e})",
        a - b
    );
}

#[track_caller]
fn refused<T: std::fmt::Debug>(r: Result<T, Error>, name: &str) -> String {
    match r {
        Err(e @ Error::InvalidParameter { .. }) => {
            let Error::InvalidParameter { name: n, .. } = &e else {
                unreachable!()
            };
            assert_eq!(n, name, "{e}");
            e.to_string()
        }
        other => panic!("`{name}`: expected InvalidParameter, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Hydraulic motor: M = M_r·tanh(c·(ω_ref(t) − ω)/M_r).
// ---------------------------------------------------------------------------------------------

fn ramp_motor() -> HydraulicMotor {
    // c = 5 N·m·s/rad, M_r = 200 N·m, ω_ref ramped from 0 to 50 rad/s over 2 s.
    HydraulicMotor::new(
        5.0,
        200.0,
        Profile::new(&[(0.0, 0.0), (2.0, 50.0)]).unwrap(),
    )
    .unwrap()
}

#[test]
fn hydraulic_motor_torque_matches_the_law() {
    let m = ramp_motor();
    // t = 1: ω_ref = 25; ω = 20: 200·tanh(5·5/200) = 200·tanh(0.125).
    close(m.torque(1.0, 20.0), 24.870_600_354_319_241_6, 1e-15);
    // ω = 125 above ω_ref = 25 (overrunning load): 200·tanh(−2.5).
    close(m.torque(1.0, 125.0), -197.322_859_630_286_057_8, 1e-15);
    // Before the first point ω_ref = 0, after the last 50: the same offsets give the same torque.
    close(m.torque(-3.0, -5.0), m.torque(1.0, 20.0), 1e-15);
    close(m.torque(7.0, 45.0), m.torque(1.0, 20.0), 1e-15);
    // At ω = ω_ref: no torque; the droop c is the slope there (linear regime).
    assert_eq!(m.torque(1.0, 25.0), 0.0);
    let slope = (m.torque(1.0, 25.0 - 1e-4) - m.torque(1.0, 25.0 + 1e-4)) / 2e-4;
    close(slope, 5.0, 1e-9);
    assert_eq!((m.droop(), m.relief_torque()), (5.0, 200.0));
}

/// The relief valve: `|M| ≤ M_r` at every speed, approached (not crossed) far from ω_ref, and
/// the torque always pushes the speed towards ω_ref.
#[test]
fn hydraulic_motor_respects_the_relief_limit() {
    let m = ramp_motor();
    let m_r = m.relief_torque();
    for t in [-1.0, 0.0, 0.5, 1.0, 2.0, 10.0] {
        let w_ref = m.speed_ref().value(t);
        for k in -40..=40 {
            let w = w_ref + f64::from(k).powi(3) * 0.05; // up to ±3200 rad/s from ω_ref
            let torque = m.torque(t, w);
            assert!(
                torque.abs() <= m_r,
                "|M| = {} > M_r at t = {t}, ω = {w}",
                torque.abs()
            );
            assert!(
                torque * (w_ref - w) >= 0.0,
                "torque {torque} away from ω_ref"
            );
        }
        close(m.torque(t, w_ref - 1e6), m_r, 1e-15);
        close(m.torque(t, w_ref + 1e6), -m_r, 1e-15);
    }
}

/// `ω_ref = ω + (M_r/c)·artanh(M/M_r)`, checked against its own literal, not through `torque`.
#[test]
fn reference_speed_matches_the_inverse_law_and_refuses_the_relief_limit() {
    let m = HydraulicMotor::new(5.0, 200.0, Profile::constant(0.0).unwrap()).unwrap();
    // 52.6 + 40·artanh(82.9/200)
    close(
        m.reference_speed(52.6, 82.9).unwrap(),
        70.241_304_154_076_996_9,
        1e-15,
    );
    // No load: the no-load speed is the speed.
    assert_eq!(m.reference_speed(3.0, 0.0).unwrap(), 3.0);
    // A braking load (negative torque) needs a no-load speed below the speed.
    close(
        m.reference_speed(52.6, -82.9).unwrap(),
        52.6 - (70.241_304_154_076_996_9 - 52.6),
        1e-14,
    );
    // At and beyond the relief torque no speed can be held: refused, naming the load and the
    // limit.
    for load in [200.0, -200.0, 250.0, -1e9, f64::INFINITY, f64::NAN] {
        let msg = refused(m.reference_speed(10.0, load), "load_torque");
        assert!(msg.contains("200"), "the limit is not in: {msg}");
    }
}

#[test]
fn hydraulic_motor_refuses_bad_constants() {
    let p = || Profile::constant(1.0).unwrap();
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        refused(HydraulicMotor::new(bad, 100.0, p()), "droop");
        refused(HydraulicMotor::new(5.0, bad, p()), "relief_torque");
    }
}

// ---------------------------------------------------------------------------------------------
// Brake: M = −s(t)·M_b·tanh(ω/ω_s), s the smoothstep 3σ² − 2σ³ over the ramp.
// ---------------------------------------------------------------------------------------------

#[test]
fn smooth_switch_is_the_cubic_smoothstep() {
    // Times and ramp exact in binary, so that σ = (t − t_on)/ramp is exact: σ = 1/4 gives
    // 3/16 − 2/64 = 0.15625, σ = 3/4 gives 27/16 − 54/64 = 0.84375.
    assert_eq!(smooth_switch(20.0625, 20.0, 0.25), 0.156_25);
    assert_eq!(smooth_switch(20.125, 20.0, 0.25), 0.5);
    assert_eq!(smooth_switch(20.1875, 20.0, 0.25), 0.843_75);
    assert_eq!(smooth_switch(20.0, 20.0, 0.25), 0.0);
    assert_eq!(smooth_switch(19.0, 20.0, 0.25), 0.0);
    assert_eq!(smooth_switch(20.25, 20.0, 0.25), 1.0);
    assert_eq!(smooth_switch(25.0, 20.0, 0.25), 1.0);
    // C¹: the slope 6σ(1 − σ)/ramp vanishes at both ends and is 1.5/ramp in the middle.
    let d =
        |t: f64| (smooth_switch(t + 1e-7, 20.0, 0.25) - smooth_switch(t - 1e-7, 20.0, 0.25)) / 2e-7;
    assert!(d(20.0).abs() < 1e-5 && d(20.25).abs() < 1e-5);
    close(d(20.125), 1.5 / 0.25, 1e-6);
    // No ramp: a step at t_on, on at t_on itself.
    assert_eq!(smooth_switch(1.0, 1.0, 0.0), 1.0);
    assert_eq!(smooth_switch(0.999, 1.0, 0.0), 0.0);
}

#[test]
fn brake_torque_matches_the_law() {
    // Engaging from 20 s over 0.25 s (exact in binary, as in the smoothstep test).
    let b = Brake::new(300.0, 0.5, 20.0, 0.25).unwrap();
    // −0.15625·300·tanh(0.25/0.5)
    close(b.torque(20.0625, 0.25), -21.661_741_746_562_957_4, 1e-15);
    // −0.84375·300·tanh(−2/0.5): opposes a negative speed.
    close(b.torque(20.1875, -2.0), 252.955_228_996_451_345_5, 1e-15);
    // Not engaged before t_on; full sliding torque after the ramp at sliding speeds.
    assert_eq!(b.torque(19.99, 50.0), 0.0);
    close(b.torque(21.0, 50.0), -300.0, 1e-15);
    assert_eq!(b.torque(21.0, 0.0), 0.0);
    assert_eq!(b.breakpoints(), [20.0, 20.25]);
    // A brake only dissipates: M·ω ≤ 0 everywhere.
    for t in [19.0, 20.03, 20.1, 20.24, 30.0] {
        for w in [-100.0, -1.0, -1e-3, 0.0, 1e-3, 0.3, 7.0] {
            assert!(b.torque(t, w) * w <= 0.0);
        }
    }
    // Before engagement the brake skips its law: the value and the derivatives it returns are
    // those of the law written out (a zero switch with zero derivatives), for a dual time and
    // speed as the Jacobian passes them.
    let law = |t: Dual64, w: Dual64| -smooth_switch(t, 20.0, 0.25) * 300.0 * (w / 0.5).tanh();
    for (t, w) in [(19.99, 50.0), (0.0, -3.0), (19.999_999, 1e-3), (-5.0, 0.0)] {
        let (t, w) = (Dual64::new(t, 1.0), Dual64::new(w, 1.0));
        let (got, want) = (b.torque(t, w), law(t, w));
        assert_eq!((got.re, got.eps), (want.re, want.eps), "t = {t}, ω = {w}");
    }
    // At the engagement instant and after it the law is evaluated.
    for (t, w) in [(20.0, 1.0), (20.1, -0.2), (25.0, 0.3)] {
        let (t, w) = (Dual64::new(t, 1.0), Dual64::new(w, 1.0));
        let (got, want) = (b.torque(t, w), law(t, w));
        close(got.re, want.re, 1e-15);
        close(got.eps, want.eps, 1e-13);
    }
    refused(Brake::new(-1.0, 0.5, 0.0, 0.1), "sliding_torque");
    refused(Brake::new(1.0, 0.0, 0.0, 0.1), "slip_speed");
    refused(Brake::new(1.0, 0.5, f64::NAN, 0.1), "engage_time");
    refused(Brake::new(1.0, 0.5, 0.0, -0.1), "engage_ramp");
}

// ---------------------------------------------------------------------------------------------
// Coulomb friction: M = −M_f·tanh(ω/ω_s); regularised sign.
// ---------------------------------------------------------------------------------------------

#[test]
fn coulomb_friction_matches_the_law() {
    let f = CoulombFriction::new(750.0, 1e-3).unwrap();
    close(f.torque(1e-3), -571.195_616_966_823_666_1, 1e-15);
    close(f.torque(-0.5e-3), 346.587_867_945_007_318_9, 1e-15);
    assert_eq!(f.torque(0.0), 0.0);
    close(f.torque(0.1), -750.0, 1e-15);
    assert_eq!(f.sliding_torque(), 750.0);
    refused(CoulombFriction::new(-750.0, 1e-3), "sliding_torque");
    refused(CoulombFriction::new(750.0, 0.0), "slip_speed");
    // The exact sign for eps ≤ 0.
    assert_eq!(regularized_sign(-3.0, 0.0), -1.0);
    assert_eq!(regularized_sign(2e-300, -1.0), 1.0);
    assert_eq!(regularized_sign(0.0, 0.0), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Profile: piecewise linear, its closed-form integral and slope.
// ---------------------------------------------------------------------------------------------

#[test]
fn profile_value_integral_and_slope_match_hand_values() {
    // The boom lift's flow: 9e-4 m³/s to 12 s, ramped to 0 at 14 s.
    let p = Profile::new(&[(0.0, 9e-4), (12.0, 9e-4), (14.0, 0.0)]).unwrap();
    close(p.value(13.0), 4.5e-4, 1e-15);
    close(p.value(13.5), 2.25e-4, 1e-15);
    assert_eq!(p.value(-1.0), 9e-4);
    assert_eq!(p.value(20.0), 0.0);
    // ∫₀¹³ = 12·9e-4 + (9e-4·1 − ½·4.5e-4·1²) = 0.011475; ∫₀¹⁴ = 0.0117; flat after.
    close(p.integral(13.0), 0.011_475, 1e-15);
    close(p.integral(14.0), 0.0117, 1e-15);
    close(p.integral(20.0), 0.0117, 1e-15);
    close(p.integral(6.0), 0.0054, 1e-15);
    close(p.integral(-2.0), -0.0018, 1e-15);
    // Slopes: 0 on the plateau, −4.5e-4 on the ramp (the right derivative at 12 s), 0 at and
    // after the last point and before the first.
    assert_eq!(p.slope(5.0), 0.0);
    close(p.slope(12.0), -4.5e-4, 1e-15);
    close(p.slope(13.9), -4.5e-4, 1e-15);
    assert_eq!(p.slope(14.0), 0.0);
    assert_eq!(p.slope(-1.0), 0.0);
    // The dual value carries the slope; the dual integral the value.
    let d = p.value_dual(Dual64::new(13.0, 1.0));
    close(d.eps, -4.5e-4, 1e-15);
    let i = p.integral_dual(Dual64::new(13.0, 1.0));
    close(i.eps, 4.5e-4, 1e-15);
    // A lowering ramp between negative values.
    let q = Profile::new(&[(1.0, -2.0), (3.0, -6.0)]).unwrap();
    close(q.value(2.5), -5.0, 1e-15);
    close(q.integral(3.0), -8.0, 1e-15); // ½(−2 − 6)·2
    close(q.slope(2.0), -2.0, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// The pile press's generalised forces, eq. (23).
// ---------------------------------------------------------------------------------------------

/// Q of the paper's scenario at four chosen instants against the hand values of
/// `tests/support/eq23.rs` (the formulas are stated there).
#[test]
fn pile_press_generalized_forces_match_eq23() {
    let p = PilePressParams::zyj860b();
    assert!((p.holding_torque() - 82.874_88).abs() < 1e-12);
    assert!((p.slewing_friction_torque() - 375.477_75).abs() < 1e-11);
    let m = PilePress::new(p, Scenario::paper()).unwrap();
    let worst = eq23::mismatch(&|t, q, qd| m.generalized_forces(t, q, qd));
    assert!(worst < 1e-12, "eq. (23) mismatch {worst:e}");
    // The model's hoist-torque accessor is the motor part of Q₁ (Q₁ less the brake).
    for (t, qd, [q1, _, _]) in eq23::CASES {
        let qd = SVector::<f64, 6>::from(qd);
        let brake1 = -smooth_switch(t, 20.0, 0.2) * 200.0 * (qd[0] / 5.0).tanh();
        close(m.hoist_torque(t, &qd), q1 - brake1, 1e-12);
    }
    // The conservative variant has none of them.
    let c = PilePress::conservative(PilePressParams::zyj860b()).unwrap();
    let qd = vector![52.6, 0.4, 0.1, 0.1, 50.0, 0.1];
    assert_eq!(
        c.generalized_forces(10.0, &eq23::Q, &qd),
        SVector::<f64, 6>::zeros()
    );
}
