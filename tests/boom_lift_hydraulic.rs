//! The boom lift's stiff variant (`HydraulicBoomLift`: the chamber pressure as a state with a
//! relief valve) against the oil-column model it generalises, its exact Jacobian against
//! central differences, the valve's pressure limit, and both integrators on it.

use lagrangian::integrate::{OdeJacobian, OdeSystem};
use lagrangian::models::boom_lift::hydraulic::{
    HydraulicBoomLift, ReliefValve, OIL_BULK_MODULUS, PRESSURE, STATES,
};
use lagrangian::models::boom_lift::scenario::{self, Method, RunOptions};
use lagrangian::models::boom_lift::{BoomLift, BoomLiftParams};
use lagrangian::Error;
use nalgebra::SVector;

/// The stiff variant's machine (`HydraulicBoomLift::jlg_660sj_stiff`: SD1 axial).
fn oil_params() -> BoomLiftParams {
    let mut p = BoomLiftParams::jlg_660sj();
    p.cylinder.bulk_modulus = OIL_BULK_MODULUS;
    p.telescope.sd1_axis = lagrangian::models::boom_lift::Sd1Axis::Axial;
    p.telescope.sd1_mass = lagrangian::models::boom_lift::Sd1Mass::TelescopeAndTip;
    p.cylinder.base_pin[1] = 1.10;
    p
}

/// A valve that never opens in the scenario (its peak is 96 bar).
fn closed_valve() -> ReliefValve {
    ReliefValve {
        cracking_pressure: 1e9,
        ..ReliefValve::default()
    }
}

fn opts(method: Method, tol: f64) -> RunOptions {
    RunOptions {
        rtol: tol,
        atol: tol,
        method,
        ..RunOptions::default()
    }
}

#[test]
fn with_the_valve_closed_it_is_the_oil_column_model_without_column_damping() {
    // (V/β)·ṗ = A(ṡ_cmd − ṡ) integrates to p·A = k_h (s_cmd − s): the two formulations are one
    // model when the column has no damping, so the runs agree to the integration tolerance.
    let mut column = oil_params();
    column.cylinder.damping = 0.0;
    let column = BoomLift::new(column).expect("valid");
    let hydraulic = HydraulicBoomLift::new(oil_params(), closed_valve()).expect("valid");
    let a = scenario::run(&column, &opts(Method::Dopri5, 1e-10)).expect("column runs");
    let b = scenario::run_hydraulic(&hydraulic, &opts(Method::Dopri5, 1e-10)).expect("runs");
    assert_eq!(a.samples.len(), b.samples.len());
    let (mut dq, mut df) = (0.0f64, 0.0f64);
    for (x, y) in a.samples.iter().zip(&b.samples) {
        for i in 0..3 {
            dq = dq.max((x.q[i] - y.q[i]).abs() / (1.0 + x.q[i].abs()));
        }
        df = df.max((x.cylinder.force - y.cylinder.force).abs() / x.cylinder.force.abs());
        // The relief flow is zero, so the pressure force is the column's, at every sample.
        let spring =
            column.oil_column_stiffness() * (y.cylinder.commanded_length - y.cylinder.length);
        assert!(
            (y.cylinder.force - spring).abs() < 1e-5 * spring.abs(),
            "t = {}: p·A = {} N, k_h (s_cmd − s) = {} N",
            y.t,
            y.cylinder.force,
            spring
        );
    }
    println!("column vs pressure state: max |Δq| {dq:.1e}, max relative |ΔF| {df:.1e}");
    assert!(dq < 1e-7, "{dq:e}");
    assert!(df < 1e-5, "{df:e}");
}

/// Central differences of `f` in every state and in t.
fn check_jacobian(lift: &HydraulicBoomLift, t: f64, x: &SVector<f64, STATES>) {
    let j = lift.jacobian(t, x).expect("jacobian");
    let f = |t: f64, x: &SVector<f64, STATES>| lift.rhs(t, x).expect("rhs");
    for c in 0..STATES {
        let h = 1e-6 * (1.0 + x[c].abs());
        let mut xp = *x;
        let mut xm = *x;
        xp[c] += h;
        xm[c] -= h;
        let fd = (f(t, &xp) - f(t, &xm)) / (2.0 * h);
        for r in 0..STATES {
            let scale = fd[r].abs().max(j[(r, c)].abs()).max(1e-3);
            assert!(
                (fd[r] - j[(r, c)]).abs() < 1e-5 * scale,
                "∂f{r}/∂x{c} at t = {t}: exact {:e}, differences {:e}",
                j[(r, c)],
                fd[r]
            );
        }
    }
    let h = 1e-6;
    let ft = (f(t + h, x) - f(t - h, x)) / (2.0 * h);
    let dt = lift.time_derivative(t, x).expect("time derivative");
    let f0 = f(t, x);
    for r in 0..STATES {
        // The difference quotient's rounding: ṗ is of order 1e8 Pa/s, so ~1e-2 at h = 1e-6.
        let noise = 1e-15 * f0[r].abs() / h;
        assert!(
            (ft[r] - dt[r]).abs() < 1e-5 * ft[r].abs().max(1e-3) + 10.0 * noise,
            "∂f{r}/∂t at t = {t}: exact {:e}, differences {:e}",
            dt[r],
            ft[r]
        );
    }
}

#[test]
fn the_jacobian_is_exact_with_the_valve_closed_and_open() {
    let lift = HydraulicBoomLift::jlg_660sj_stiff().expect("valid");
    let x0 = lift.initial_state();
    let crack = lift.relief().cracking_pressure;
    for (k, (dth, dqd, p)) in [
        (0.0, 0.0, x0[PRESSURE]),
        (0.3, 0.02, x0[PRESSURE] * 1.1),
        (-0.2, -0.05, crack + 50.0),
        (0.6, 0.04, crack + 1e4),
    ]
    .into_iter()
    .enumerate()
    {
        let mut x = x0;
        x[0] += dth;
        x[1] += 0.001 * dth;
        x[2] -= 0.01 * dth;
        x[3] = dqd;
        x[4] = -0.1 * dqd;
        x[5] = 0.3 * dqd;
        x[PRESSURE] = p;
        // Inside the lift (ramp 0 … 12 s), and on the flow's ramp down (12 … 14 s), where ∂f/∂t
        // is the flow's slope.
        for t in [1.0 + k as f64, 13.0] {
            check_jacobian(&lift, t, &x);
        }
    }
}

#[test]
fn the_valve_clips_the_start_pressure_and_both_methods_agree() {
    let stiff = HydraulicBoomLift::jlg_660sj_stiff().expect("valid");
    let unlimited = HydraulicBoomLift::new(oil_params(), closed_valve()).expect("valid");
    let peak = |r: &scenario::ScenarioRun| {
        r.samples
            .iter()
            .map(|s| s.cylinder.pressure)
            .fold(0.0, f64::max)
    };
    // benches/stiff.rs's settings: no maximum step, tolerances for the same accuracy.
    let unbounded = |method, tol| RunOptions {
        max_step: 15.0,
        ..opts(method, tol)
    };
    let free = scenario::run_hydraulic(&unlimited, &unbounded(Method::Rodas4, 1e-8)).expect("runs");
    let dopri = scenario::run_hydraulic(&stiff, &unbounded(Method::Dopri5, 1e-7)).expect("runs");
    let rodas = scenario::run_hydraulic(&stiff, &unbounded(Method::Rodas4, 1e-8)).expect("runs");
    let v = stiff.relief();
    // At full flow into a valve the pressure exceeds the setting by at most the override.
    let limit = v.cracking_pressure + v.override_pressure;
    println!(
        "peak pressure: no valve {:.4e} Pa, with the valve {:.6e} Pa (Dopri5) / {:.6e} Pa \
         (Rodas4), limit {limit:.6e} Pa",
        peak(&free),
        peak(&dopri),
        peak(&rodas)
    );
    assert!(peak(&free) > 1.1 * v.cracking_pressure, "{}", peak(&free));
    for r in [&dopri, &rodas] {
        assert!(peak(r) <= limit * (1.0 + 1e-6), "{}", peak(r));
        assert!(peak(r) > v.cracking_pressure, "the valve opened");
    }
    let mut worst = 0.0f64;
    for (a, b) in dopri.samples.iter().zip(&rodas.samples) {
        for i in 0..3 {
            worst = worst.max((a.q[i] - b.q[i]).abs() / (1.0 + a.q[i].abs()));
        }
    }
    println!(
        "Dopri5: {:?}\nRodas4: {:?}\nmax |Δq| between them {worst:.1e}",
        dopri.stats, rodas.stats
    );
    assert!(worst < 1e-5, "{worst:e}");
    // The open valve is what is stiff: Dopri5's test sees it when the valve opens (0.02 s), and
    // Rodas4 needs ten times fewer evaluations (115 182 against 10 860 in docs/integrators.md).
    let opened = dopri
        .stats
        .stiffness_detected_at
        .expect("Dopri5's stiffness test fires");
    assert!(opened < 0.1, "{opened}");
    assert!(rodas.stats.rhs_evals * 10 < dopri.stats.rhs_evals);
}

#[test]
fn bad_valves_are_refused_by_name() {
    let p0 = HydraulicBoomLift::jlg_660sj_stiff()
        .expect("valid")
        .initial_state()[PRESSURE];
    let cases = [
        (
            ReliefValve {
                cracking_pressure: 0.9 * p0,
                ..ReliefValve::default()
            },
            "relief.cracking_pressure",
        ),
        (
            ReliefValve {
                override_pressure: 0.0,
                ..ReliefValve::default()
            },
            "relief.override_pressure",
        ),
        (
            ReliefValve {
                rated_flow: f64::NAN,
                ..ReliefValve::default()
            },
            "relief.rated_flow",
        ),
    ];
    for (valve, name) in cases {
        match HydraulicBoomLift::new(oil_params(), valve) {
            Err(e @ Error::InvalidParameter { .. }) => {
                let msg = e.to_string();
                assert!(msg.contains(name), "{msg}");
            }
            other => panic!("{name}: expected InvalidParameter, got {other:?}"),
        }
    }
}
