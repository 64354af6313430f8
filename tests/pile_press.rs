//! Tests of the ZYJ860B pile-press model against independent physics: the static equilibrium,
//! the paper's expanded kinetic energy (eq. (14), corrected), Lagrange's identities, energy
//! conservation of the conservative variant, the footstep formulas and the calibrated scenario.

use lagrangian::models::pile_press::{
    fit_footsteps_to_table1, footstep_forces, footstep_forces_dynamic, HookStiffness, PilePress,
    PilePressParams, Scenario, TABLE1_PAPER,
};
use lagrangian::{Dynamics, Error, Lagrangian};
use nalgebra::{vector, SVector};
#[path = "support/held_pile.rs"]
mod held_pile;
use held_pile::HeldPilePress;

fn model() -> PilePress {
    PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).expect("defaults are valid")
}

#[test]
fn static_equilibrium_is_exact() {
    let m = model();
    let p = m.params();
    let (q, qd) = m.static_equilibrium();
    // Rope-fall force m4·g/a = 4800·9.81/6 = 7848 N (eq. (20) with R·q1 = q2).
    let f = m.rope_fall_force(&q);
    assert!((f - 7848.0).abs() / 7848.0 < 1e-9, "rope fall force {f}");
    assert!((p.static_rope_fall_force() - 7848.0).abs() < 1e-9);
    // Holding torque ∂U/∂q1 = m4·g·R, and the drive delivers it at rest at t = 0.
    let grad = m.potential_gradient(0.0, &q);
    let hold = p.m4 * p.g * p.r;
    assert!((grad[0] - hold).abs() < 1e-9 * hold);
    assert!(grad.rows(1, 5).amax() < 1e-9, "∂U/∂q2..6 = {grad}");
    let qf = m.generalized_forces(0.0, &q, &qd);
    assert!(
        (qf[0] - hold).abs() < 1e-9 * hold,
        "Q1 = {} vs {hold}",
        qf[0]
    );
    let qdd = m.accelerations(0.0, &q, &qd).unwrap();
    assert!(qdd.amax() < 1e-9, "accelerations at rest: {qdd}");
    // The same equilibrium anywhere along the rope (R·q1 = q2) and at any slewing angle.
    let q = vector![100.0, 100.0 * p.r, 0.0, 0.0, 0.7 * p.i2, 0.7];
    assert!(m.potential_gradient(0.0, &q).rows(1, 5).amax() < 1e-7);
}

#[test]
fn hook_stiffness_readings_keep_the_statics_and_set_the_rope_mode() {
    // Both readings of eqs. (17)–(20) (issue 19 item 7): the hook stiffness c²S₁ and damping
    // c²K with c = a as printed and c = 1 with S₁, K the hook's. Checked against the hand
    // linearisation of the hoist (drum θ₁ through R, pile m₄ on the rope) and its closed-form
    // rope mode √(c²S₁(R²/θ₁ + 1/m₄)), and the same static state in both.
    for (reading, c) in [
        (HookStiffness::Printed, 6.0),
        (HookStiffness::S1AtHook, 1.0),
    ] {
        let p = PilePressParams {
            hook_stiffness: reading,
            ..PilePressParams::zyj860b()
        };
        let m = PilePress::new(p.clone(), Scenario::paper()).unwrap();
        let (q, qd) = m.static_equilibrium();
        let f = m.rope_fall_force(&q);
        assert!(
            (f - p.m4 * p.g / p.falls).abs() < 1e-9 * f,
            "{reading:?}: {f}"
        );
        assert!(m.accelerations(0.0, &q, &qd).unwrap().amax() < 1e-9);
        let lin = m.linearization().unwrap();
        let c2 = c * c;
        for ((i, j), k) in [
            ((0, 0), c2 * p.s1 * p.r * p.r),
            ((0, 1), -c2 * p.s1 * p.r),
            ((1, 1), c2 * p.s1),
        ] {
            let got = lin.stiffness[(i, j)];
            assert!(
                (got - k).abs() < 1e-9 * k.abs(),
                "{reading:?} K[{i},{j}] {got} vs {k}"
            );
        }
        assert!((lin.damping[(1, 1)] - c2 * p.k).abs() < 1e-9 * c2 * p.k);
        let rope = (c2 * p.s1 * (p.r * p.r / p.theta1 + 1.0 / p.m4)).sqrt();
        let undamped = lin.undamped_modes().unwrap();
        assert!(
            undamped
                .modes
                .iter()
                .any(|mode| (mode.omega - rope).abs() < 1e-9 * rope),
            "{reading:?}: rope mode {rope} rad/s"
        );
        // The damped rope force at a slack-rate state: (c·S₁Δl + c²K(Rq̇₁ − q̇₂))/a.
        let qd = nalgebra::vector![1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let damped = m.rope_fall_force_damped(&q, &qd);
        let expected = f + c2 * p.k * p.r / p.falls;
        assert!(
            (damped - expected).abs() < 1e-9 * expected,
            "{damped} vs {expected}"
        );
    }
}

/// Eq. (14) as it should read: the paper's f₀ replaced by the rope length f = f_Q − q₂ (the paper
/// prints (f₀ − q₂), i.e. subtracts q₂ twice) and the bracket of the q̇₆² term closed.
fn v4_squared_eq14(p: &PilePressParams, q: &SVector<f64, 6>, qd: &SVector<f64, 6>) -> f64 {
    let f = p.f_q - q[1];
    let (s3, c3, s4, c4) = (q[2].sin(), q[2].cos(), q[3].sin(), q[3].cos());
    let l = p.l;
    qd[1] * qd[1]
        + f * f * c4 * c4 * qd[2] * qd[2]
        + f * f * qd[3] * qd[3]
        + (l * l + f * f * (s3 * s3 * c4 * c4 + s4 * s4) + 2.0 * l * f * s3 * c4) * qd[5] * qd[5]
        - 2.0 * l * s4 * qd[1] * qd[5]
        - 2.0 * f * f * c3 * s4 * c4 * qd[2] * qd[5]
        + 2.0 * f * (l * c4 + f * s3) * qd[3] * qd[5]
}

#[test]
fn kinetic_energy_matches_corrected_eq14_and_eq15() {
    let m = model();
    let p = m.params();
    for k in 0..20 {
        let x = k as f64;
        let q = vector![
            0.3 * x,
            0.2 * (x * 0.7).sin(),
            0.3 * (x * 1.3).sin(),
            0.25 * (x * 0.9).cos(),
            2.0 * x,
            0.1 * x
        ];
        let qd = vector![
            50.0 * (x * 0.4).cos(),
            0.1 * (x * 1.1).sin(),
            0.2 * (x * 2.1).cos(),
            -0.3 * (x * 0.3).sin(),
            40.0,
            0.08 * (x * 0.6).cos()
        ];
        let t = m.kinetic_energy(0.0, &q, &qd);
        let expected = 0.5 * p.theta1 * qd[0] * qd[0]
            + 0.5 * p.m2 * p.l2 * p.l2 * qd[5] * qd[5] // eq. (12)
            + 0.5 * p.m3 * p.l3 * p.l3 * qd[5] * qd[5] // eq. (13)
            + 0.5 * p.m4 * v4_squared_eq14(p, &q, &qd)
            + 0.5 * p.theta5 * qd[4] * qd[4]
            + 0.5 * p.theta21 * qd[5] * qd[5];
        assert!(
            (t - expected).abs() < 1e-11 * expected.abs().max(1.0),
            "T {t} vs eq. (15) {expected}"
        );
    }
}

#[test]
fn structured_path_agrees_with_generic_ad_and_power_balance() {
    let m = model();
    let q = vector![3.0_f64, 0.05, 0.04, -0.03, 25.0, 0.05];
    let qd = vector![52.0, 0.09, 0.01, -0.02, 51.0, 0.1];
    for t in [0.0, 0.5, 10.0, 20.1, 30.05] {
        let eom = m.equations_of_motion(t, &q, &qd);
        let generic = lagrangian::derive_equations_of_motion(&m, t, &q, &qd);
        let scale = generic.mass_matrix.amax();
        assert!((eom.mass_matrix - generic.mass_matrix).amax() < 1e-9 * scale);
        let hs = generic.velocity_terms.amax().max(1.0);
        assert!((eom.velocity_terms - generic.velocity_terms).amax() < 1e-8 * hs);
        let pb = m.power_balance(t, &q, &qd).unwrap();
        assert!(pb.relative_residual().abs() < 1e-10, "t = {t}: {pb:?}");
    }
}

#[test]
fn conservative_variant_has_no_forces_and_balances_energy() {
    let m = PilePress::conservative(PilePressParams::zyj860b()).unwrap();
    let q = vector![3.0, 0.05, 0.04, -0.03, 25.0, 0.05];
    let qd = vector![52.0, 0.09, 0.01, -0.02, 51.0, 0.1];
    assert_eq!(
        m.generalized_forces(1.0, &q, &qd),
        SVector::<f64, 6>::zeros()
    );
    assert_eq!(m.dissipation(1.0, &q, &qd), 0.0);
    let pb = m.power_balance(1.0, &q, &qd).unwrap();
    assert!(
        pb.energy_rate.abs() < 1e-9 * pb.scale,
        "dE/dt = {}",
        pb.energy_rate
    );
}

#[test]
fn footstep_forces_sum_to_g_and_fit_table1() {
    let p = PilePressParams::zyj860b();
    let g = p.g_m + (p.m2 + p.m3 + p.m4) * p.g;
    for k in 0..=36 {
        let q6 = (k as f64 * 5.0).to_radians();
        for fc in [0.0, 47088.0, 56000.0] {
            let r = footstep_forces(&p, q6, fc).unwrap().r;
            assert!((r.iter().sum::<f64>() - g).abs() < 1e-9 * g);
        }
        // With the pile at rest the d'Alembert variant is the quasi-static one with F_c = m4·g.
        let a = footstep_forces_dynamic(&p, q6, [0.0, 0.0, 0.0]).unwrap().r;
        let b = footstep_forces(&p, q6, p.m4 * p.g).unwrap().r;
        for j in 0..4 {
            assert!((a[j] - b[j]).abs() < 1e-9 * b[j]);
        }
    }
    // The defaults are the least-squares fit, and it reproduces every Table 1 value within 2 %.
    let fit = fit_footsteps_to_table1(&p).unwrap();
    assert!((fit.g_m - p.g_m).abs() < 1e-6 * p.g_m);
    assert!((fit.l_h - p.l_h).abs() < 1e-5);
    assert!((fit.spacing_x - p.footstep_spacing_x).abs() < 1e-5);
    assert!((fit.spacing_y - p.footstep_spacing_y).abs() < 1e-5);
    assert!(fit.max_relative_residual < 0.02, "{fit:?}");
    for (j, row) in TABLE1_PAPER.iter().enumerate() {
        for (s, &(a, b)) in row.iter().enumerate() {
            for (deg, paper) in [(60.0 * s as f64, a), (60.0 * (s + 1) as f64, b)] {
                let r = footstep_forces(&p, f64::to_radians(deg), p.m4 * p.g)
                    .unwrap()
                    .r[j];
                assert!(
                    (r - paper).abs() / paper < 0.02,
                    "R{} at {deg}°: {r} vs {paper}",
                    j + 1
                );
            }
        }
    }
}

#[test]
fn bad_parameters_are_named() {
    let mut p = PilePressParams::zyj860b();
    p.m4 = -1.0;
    match PilePress::new(p, Scenario::paper()) {
        Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "m4"),
        other => panic!("expected InvalidParameter m4, got {other:?}"),
    }
    let mut p = PilePressParams::zyj860b();
    p.k = f64::NAN;
    assert!(
        matches!(PilePress::new(p, Scenario::paper()), Err(Error::InvalidParameter { name, .. }) if name == "k")
    );
    let mut p = PilePressParams::zyj860b();
    p.hoist_relief_torque = 50.0; // below the holding torque m4·g·R ≈ 82.9 N·m
    assert!(
        matches!(PilePress::new(p, Scenario::paper()), Err(Error::InvalidParameter { name, .. }) if name == "hoist_relief_torque")
    );
    let mut s = Scenario::paper();
    s.hoist_stop = 0.01;
    assert!(
        matches!(PilePress::new(PilePressParams::zyj860b(), s), Err(Error::InvalidParameter { name, .. }) if name == "hoist_stop")
    );
}

#[test]
fn conservative_variant_conserves_energy_along_a_run() {
    use lagrangian::integrate::{Dopri5, Options, Problem, SecondOrder, Solver};
    // Held by a constant holding torque (tests/support/held_pile.rs): the bare conservative
    // variant has nothing to hold the drum, and its pile falls ~100 m in these 10 s.
    let m = HeldPilePress::new(PilePressParams::zyj860b());
    let p = m.params().clone();
    // Sway, slewing, a stretched rope and a twisted slewing drive: every coupling is active.
    let q0 = vector![0.0, 0.001, 0.05, -0.04, 0.02 * p.i2 + 0.5, 0.02];
    let qd0 = vector![20.0, 0.0, 0.02, 0.03, 50.0, 0.1];
    let e0 = m.energy(0.0, &q0, &qd0);
    let problem =
        Problem::new(0.0, SecondOrder::<HeldPilePress, 6>::state(&q0, &qd0), 10.0).unwrap();
    let solver = Dopri5::new(Options::default().rtol(1e-11).atol(1e-11).max_step(0.005)).unwrap();
    let sol = solver.solve(&SecondOrder::new(&m), &problem).unwrap();
    // Measured against the energy of the motion, max(T + |U − U_eq|) over the run with U_eq the
    // potential at the static equilibrium, as the property suite measures it
    // (tests/models_properties.rs): the constant part of U (the pile's weight at its height)
    // does not dilute it.
    let (q_eq, qd_eq) = m.static_equilibrium();
    let u_eq = m.energy(0.0, &q_eq, &qd_eq).potential;
    let (mut drift, mut scale) = (0.0_f64, 0.0_f64);
    for i in 0..sol.t.len() {
        let e = m.energy(sol.t[i], &sol.q(i), &sol.qd(i));
        drift = drift.max((e.total - e0.total).abs());
        scale = scale.max(e.kinetic + (e.potential - u_eq).abs());
    }
    let rel = drift / scale;
    eprintln!(
        "conservative run, 10 s: max |E − E0| = {drift:.3e} J = {rel:.3e} of the motion's \
         energy {scale:.1} J (T0 = {:.1} J, {} steps)",
        e0.kinetic, sol.stats.accepted
    );
    // The suite's bound for the pile press (1e-8 of the motion's energy), here at rtol 1e-11.
    assert!(
        rel < 1e-8,
        "energy drift {drift} J = {rel:e} of the motion's energy {scale} J"
    );
}

/// The calibrated scenario, run once (≈ 0.4 s in release): the rows the drive constants were
/// **fitted** to (docs/models/pile-press.md, "Inventory"), as regression tests of the
/// calibrations, each with its achieved margin beside the asserted one. The held-out rows are
/// in tests/pile_press_held_out.rs; the independent checks are the static, energy and
/// closed-form tests.
#[test]
fn calibrated_scenario_reproduces_the_paper() {
    let m = model();
    let run = m.simulate().unwrap();
    let s = run.summary(&m).unwrap();
    // Table 2, start of lifting, k = 1.19: fitted (the hoist relief torque by bisection on it,
    // 163.8 N·m rounded to 164). Asserted ±0.0005, achieved +0.0002 (1.1902).
    assert!(
        (s.k_dyn_start - 1.19).abs() <= 5e-4,
        "k_start = {}",
        s.k_dyn_start
    );
    // F_max = k·F_mean of the same window: fitted with k. Asserted ±0.05 %, achieved +0.005 %
    // (9355.28 N against 9354.8 N).
    assert!((s.rope_force_max_start_n - 9354.8).abs() / 9354.8 < 5e-4);
    // Δ = F_max − F_mean, start: fitted with k. Asserted ±1.0 %, achieved −0.79 % (1494.9 N
    // against 1506.8 N; the window mean is 12 N above m₄g/a).
    assert!(
        (s.rope_force_excess_start_n - 1506.8).abs() / 1506.8 < 0.01,
        "{}",
        s.rope_force_excess_start_n
    );
    // The slewing drive's droop, relief torque and lever ramp (grid search) and its set-point:
    // fitted to the motor's mean 51 rad/s (asserted ±0.1 %, achieved −0.05 %), its peak
    // 57.3 rad/s (asserted ±0.01 %, achieved +0.002 %) and the peak's time 0.4 s (asserted
    // ±5 ms, achieved −2 ms).
    assert!((s.slew_motor_speed_mean_rad_s - 51.0).abs() / 51.0 < 1e-3);
    assert!((s.slew_motor_speed_max_rad_s - 57.3).abs() / 57.3 < 1e-4);
    assert!((s.slew_motor_speed_max_t_s - 0.4).abs() < 0.005);
    // The hoist motor's steady speed is the scenario's set-point 52.6 rad/s (an input), less
    // the droop's speed error at the holding torque: asserted ±0.05 %, achieved −0.03 %.
    assert!((s.hoist_motor_speed_steady_rad_s - 52.6).abs() / 52.6 < 5e-4);
    // Table 1 for every footstep, sector, entry and exit: the 4-parameter least-squares fit of
    // G_m, L_h and the spacings to these 24 values. Asserted 2.0 %, achieved 1.86 % along the
    // simulated run (the slew stops at 175°, short of the last sector's 180°).
    assert_eq!(s.table1.len(), 12);
    for r in &s.table1 {
        for d in r.deviation_percent {
            assert!(d.abs() < 2.0, "{r:?}");
        }
    }
    // Quasi-static footstep forces sum to G at every sample; the dynamic ones to G − m4·g + V.
    let p = m.params();
    let g = p.g_m + (p.m2 + p.m3 + p.m4) * p.g;
    for smp in &run.samples {
        let sum: f64 = smp.footsteps.iter().sum();
        assert!((sum - g).abs() < 1e-9 * g);
        let v = p.m4 * (p.g + smp.pile_acceleration[2]);
        let sum_dyn: f64 = smp.footsteps_dynamic.iter().sum();
        assert!((sum_dyn - (g - p.m4 * p.g + v)).abs() < 1e-9 * g);
    }
    // The hook load (elastic part) balances the pile's weight and inertia along the rope at rest
    // after the run: the pile hangs still again (the sway's pendulum tension remains).
    let last = run.samples.last().unwrap();
    assert!((last.rope_fall_force - 7848.0).abs() < 20.0);
}

#[test]
fn slew_brake_coefficient_depends_on_the_sway_phase() {
    // k after the slewing brake depends on the phase of the sway across the boom at the brake
    // instant (docs/models/pile-press.md): braking 1.5 s earlier, when |q4| is near its
    // amplitude instead of near zero, raises k well above its value at the paper's 30 s.
    let k_at = |t_brake: f64| {
        let mut sc = Scenario::paper();
        sc.slew_stop = t_brake;
        sc.t_end = t_brake + 10.0;
        let m = PilePress::new(PilePressParams::zyj860b(), sc).unwrap();
        let run = m.simulate().unwrap();
        let q4 = run.at(t_brake, |s| s.q[3]);
        (run.rope_coefficients(&m).unwrap()[1].k, q4)
    };
    let (k_early, q4_early) = k_at(28.5);
    let (k_paper, q4_paper) = k_at(30.0);
    eprintln!("brake at 28.5 s: k = {k_early:.4}, q4 = {q4_early:+.4}; at 30 s: k = {k_paper:.4}, q4 = {q4_paper:+.4}");
    assert!(q4_early.abs() > 3.0 * q4_paper.abs());
    assert!(k_early > k_paper + 0.015, "{k_early} vs {k_paper}");
}

/// The calibration of the drive constants, rerunnable:
/// `cargo test --release --test suite pile_press:: -- --ignored --nocapture`.
/// Prints the scans that chose the defaults (see docs/models/pile-press.md, "Calibration").
#[test]
#[ignore = "calibration scan (about 15 s in release); run on demand"]
fn calibration_scans() {
    use lagrangian::analysis::window_stats;
    let run = |p: PilePressParams, sc: Scenario| {
        let m = PilePress::new(p, sc).unwrap();
        let r = m.simulate().unwrap();
        (m, r)
    };
    // 1. Slewing drive: droop, relief torque and lever ramp against the 57.3 rad/s peak at
    //    0.4 s and the 51 rad/s phase mean.
    let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
    for c in [8.0, 9.0, 10.0, 11.0, 12.0] {
        for mr in [150.0, 200.0, 300.0, 1000.0] {
            for ramp in [0.06, 0.08, 0.10, 0.12, 0.14] {
                let mut p = PilePressParams::zyj860b();
                p.slew_droop = c;
                p.slew_relief_torque = mr;
                let mut sc = Scenario::paper();
                sc.slew_ramp = ramp;
                sc.t_end = 30.0;
                sc.slew_stop = 29.9;
                let (_, r) = run(p, sc);
                let s = window_stats(&r.t(), &r.column(|s| s.qd[4]), 0.0, 29.9).unwrap();
                let obj = (s.max - 57.3).powi(2)
                    + (10.0 * (s.t_max - 0.4)).powi(2)
                    + (s.mean - 51.0).powi(2);
                if obj < best.0 {
                    best = (obj, c, mr, ramp);
                }
            }
        }
    }
    eprintln!("slewing drive: best (objective, droop, relief, ramp) = {best:?}");
    // 2. Hoist relief torque by bisection on k_start = 1.19.
    let (mut lo, mut hi) = (100.0, 250.0);
    for _ in 0..20 {
        let mid = 0.5 * (lo + hi);
        let mut p = PilePressParams::zyj860b();
        p.hoist_relief_torque = mid;
        let mut sc = Scenario::paper();
        sc.t_end = 10.0;
        sc.slew_stop = 9.9;
        let (m, r) = run(p, sc);
        let k = r.rope_coefficients(&m).unwrap()[0].k;
        if k < 1.19 {
            lo = mid
        } else {
            hi = mid
        }
    }
    eprintln!(
        "hoist relief torque for k_start = 1.19: {:.2} N·m",
        0.5 * (lo + hi)
    );
    // 3a. Slewing brake regularisation: k after the brake at 30 s converges as ω_s → 0.
    for ws in [5.0, 2.0, 1.0, 0.5, 0.2] {
        let mut p = PilePressParams::zyj860b();
        p.slew_brake_slip_speed = ws;
        let (m, r) = run(p, Scenario::paper());
        eprintln!(
            "slew brake slip speed {ws} rad/s: k_brake = {:.4}",
            r.rope_coefficients(&m).unwrap()[1].k
        );
    }
    // 3. Slewing brake torque: k after the brake at 30 s.
    // (Above 800 N·m at ω_s = 0.5 rad/s the brake is too stiff for the explicit integrator.)
    for mb in [50.0, 100.0, 200.0, 400.0, 800.0] {
        let mut p = PilePressParams::zyj860b();
        p.slew_brake_torque = mb;
        let (m, r) = run(p, Scenario::paper());
        eprintln!(
            "slew brake {mb} N·m: k_brake = {:.4}",
            r.rope_coefficients(&m).unwrap()[1].k
        );
    }
    // 4. The brake instant: k after the brake against the sway q4 at that instant.
    for i in 0..=12 {
        let ts = 28.0 + 0.5 * i as f64;
        let mut sc = Scenario::paper();
        sc.slew_stop = ts;
        sc.t_end = ts + 10.0;
        let (m, r) = run(PilePressParams::zyj860b(), sc);
        let k = r.rope_coefficients(&m).unwrap()[1];
        eprintln!(
            "brake at {ts:4.1} s: q4 = {:+.4} rad, k_brake = {:.4} (F_max {:.1} N)",
            r.at(ts, |s| s.q[3]),
            k.k,
            k.max
        );
    }
}

#[path = "support/pile_press_closed_form.rs"]
mod closed_form;

/// The model against the independent hand derivation of the benchmarks (M = m₄EᵀE + diag, h =
/// m₄Eᵀγ, written from the same eqs. (2)–(10), (17), (19) without this crate's AD).
#[test]
fn model_matches_the_hand_derived_equations() {
    let m = model();
    let hand_p = closed_form::Params::zyj860b();
    for k in 0..50 {
        let x = k as f64;
        let q = vector![
            30.0 * (0.37 * x).sin(),
            2.0 * (0.21 * x).cos(),
            0.5 * (0.73 * x).sin(),
            0.4 * (1.1 * x).cos(),
            40.0 * (0.5 * x).sin(),
            3.0 * (0.13 * x).sin()
        ];
        let qd = vector![
            55.0 * (0.3 * x).cos(),
            0.3 * (0.9 * x).sin(),
            0.4 * (1.7 * x).cos(),
            -0.5 * (0.6 * x).sin(),
            50.0 * (0.8 * x).cos(),
            0.2 * (0.4 * x).sin()
        ];
        let ours = m.equations_of_motion(0.0, &q, &qd);
        let hand = closed_form::terms(&hand_p, &q, &qd);
        let close = |a: &[f64], b: &[f64], tol: f64, what: &str| {
            let scale = b.iter().fold(1.0_f64, |s, v| s.max(v.abs()));
            for (x, y) in a.iter().zip(b) {
                assert!(
                    (x - y).abs() <= tol * scale,
                    "{what}: {x} vs {y} at state {k}"
                );
            }
        };
        close(
            ours.mass_matrix.as_slice(),
            hand.mass_matrix.as_slice(),
            1e-12,
            "M",
        );
        close(
            ours.velocity_terms.as_slice(),
            hand.velocity_terms.as_slice(),
            1e-10,
            "h",
        );
        close(
            ours.dissipation_forces.as_slice(),
            hand.dissipation_forces.as_slice(),
            1e-12,
            "∂Φ/∂q̇",
        );
        close(
            ours.potential_gradient.as_slice(),
            hand.potential_gradient.as_slice(),
            1e-10,
            "∂U/∂q",
        );
    }
}

#[test]
fn sway_plane_turns_against_the_boom_at_the_slewing_rate() {
    // The paper's "q3 max at 15 s, q4 max at 27 s" (issue 19 item 5): the undamped swing keeps its
    // plane in space while the boom turns at Ω, so in the boom's frame a swing started across the
    // boom (q4, by the slewing start) has its in-plane part ∝ |sin Ωt| and its cross part
    // ∝ |cos Ωt|. Within 0.3 of a quarter turn Q = π/(2Ω) of an instant where one part is at its
    // maximum, the other is at most sin(0.3·π/2) = 0.454 of its own maximum; q3 besides swings
    // about the centrifugal offset Ω²L/g (0.006 rad), which the slewing start sets up as a step,
    // so by up to twice that.
    let m = model();
    let run = m.simulate().unwrap();
    let s = run.summary(&m).unwrap();
    let p = m.params();
    // Q from the slewing motor's mean speed through the gear (q̇6 = q̇5/i2), independently of the
    // summary's mean q̇6.
    let q = std::f64::consts::FRAC_PI_2 * p.i2 / s.slew_motor_speed_mean_rad_s;
    assert!(
        (s.sway_precession_quarter_s - q).abs() < 0.005 * q,
        "{} vs {q}",
        s.sway_precession_quarter_s
    );
    let absmax = |i: usize, a: f64, b: f64| {
        run.samples
            .iter()
            .filter(|x| x.t >= a && x.t <= b)
            .map(|x| x.q[i].abs())
            .fold(0.0, f64::max)
    };
    let q3_early = absmax(2, 0.0, 0.3 * q);
    let q3_quarter = absmax(2, 0.7 * q, 1.3 * q);
    let q4_early = absmax(3, 0.0, 0.3 * q);
    let q4_quarter = absmax(3, 0.7 * q, 1.3 * q);
    let q4_half = absmax(3, 1.7 * q, m.scenario().slew_stop);
    eprintln!(
        "Q = {q:.2} s; |q3| max {q3_early:.4} (0–0.3Q), {q3_quarter:.4} (0.7–1.3Q); |q4| max \
         {q4_early:.4} (0–0.3Q), {q4_quarter:.4} (0.7–1.3Q), {q4_half:.4} (1.7Q–stop)"
    );
    let part = (0.3 * std::f64::consts::FRAC_PI_2).sin();
    let omega = std::f64::consts::FRAC_PI_2 / q;
    let offset = omega * omega * p.l / p.g;
    assert!(q3_early < part * q3_quarter + 2.0 * offset);
    assert!(q4_quarter < part * q4_early);
    // After two quarter turns the swing lies across the boom again.
    assert!(q4_half > 1.5 * q4_quarter);
    // The summary's window maxima, recomputed on windows of this test's own (from the slewing
    // motor's mean through the gear, not the summary's mean q̇₆ or its `sway_windows_s`): the
    // maxima lie inside both versions of the windows (12.0 s in 7.7–23.1 s, 28.1 s in
    // 23.1–30 s), so they agree to rounding.
    let stop = m.scenario().slew_stop;
    let (q3w, q4w) = (absmax(2, 0.5 * q, 1.5 * q), absmax(3, 1.5 * q, stop));
    assert!((s.sway_q3_window_max_rad - q3w).abs() < 1e-12, "{q3w}");
    assert!((s.sway_q4_window_max_rad - q4w).abs() < 1e-12, "{q4w}");
}

#[test]
fn slew_brake_excess_saturates_in_the_brake_torque_below_the_paper() {
    // docs/models/pile-press.md, "The slewing brake": the default 400 N·m is in the range where
    // Δ after the brake hardly grows with the torque (doubling it adds < 10 %), and no torque
    // brings Δ at 30 s to the paper's 258 N (the gap is the sway's phase, not the brake).
    let delta = |mb: f64| {
        let p = PilePressParams {
            slew_brake_torque: mb,
            ..PilePressParams::zyj860b()
        };
        let mut sc = Scenario::paper();
        sc.t_end = 40.0;
        let m = PilePress::new(p, sc).unwrap();
        m.simulate().unwrap().rope_coefficients(&m).unwrap()[1].excess
    };
    let (d400, d800) = (delta(400.0), delta(800.0));
    eprintln!("Δ after the slewing brake: {d400:.1} N at 400 N·m, {d800:.1} N at 800 N·m");
    assert!(d800 >= d400 && d800 < 1.1 * d400, "{d400} {d800}");
    assert!(d800 < 0.6 * 258.0, "{d800}");
}
