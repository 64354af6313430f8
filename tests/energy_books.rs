//! The energy books (`lagrangian::energy`) against closed forms (a driven damped oscillator in
//! steady state, the same forcing written as a time-dependent potential, a kick of known ΔE),
//! a conservative system (every book zero, h constant), a solution of another model (the
//! residual shows it), and the two machines over their paper scenarios.

use lagrangian::energy::{energy_balance, EnergyBooks};
use lagrangian::integrate::{
    Dopri5, LagrangianEvent, LagrangianProblem, Options, Problem, Resume, Rodas4, SecondOrder,
    Solver,
};
use lagrangian::{DualScalar, Lagrangian};
use nalgebra::{vector, SVector};
use std::f64::consts::PI;

/// m ẍ + c ẋ + k x = F₀ sin ωt, the force as `Q` (`in_potential = false`) or as the potential
/// `−F₀ sin(ωt)·x` (`true`: the same motion, the forcing then an explicit time dependence of U).
struct Driven {
    m: f64,
    c: f64,
    k: f64,
    f0: f64,
    w: f64,
    in_potential: bool,
}

impl Lagrangian<1> for Driven {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
        v[0] * v[0] * (0.5 * self.m)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 1>) -> D {
        let spring = q[0] * q[0] * (0.5 * self.k);
        if self.in_potential {
            spring - (t * self.w).sin() * q[0] * self.f0
        } else {
            spring
        }
    }
    fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
        v[0] * v[0] * (0.5 * self.c)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        _q: &SVector<D, 1>,
        _v: &SVector<D, 1>,
    ) -> SVector<D, 1> {
        if self.in_potential {
            SVector::zeros()
        } else {
            SVector::from([(t * self.w).sin() * self.f0])
        }
    }
}

impl Driven {
    fn new(in_potential: bool) -> Self {
        Driven {
            m: 1.0,
            c: 0.3,
            k: 4.0,
            f0: 2.0,
            w: 1.5,
            in_potential,
        }
    }

    /// The steady state `x = A sin(ωt − δ)`: amplitude and phase lag.
    fn steady(&self) -> (f64, f64) {
        let (re, im) = (self.k - self.m * self.w * self.w, self.c * self.w);
        (self.f0 / re.hypot(im), im.atan2(re))
    }

    /// Closed forms along the steady state from t = 0:
    /// W_Q = ∫ F₀ sin ωt · Aω cos(ωt − δ) dt, W_Φ = ∫ c A²ω² cos²(ωt − δ) dt,
    /// W_t = ∫ ∂U/∂t dt = −∫ F₀ω cos ωt · A sin(ωt − δ) dt (for the potential form).
    fn closed_forms(&self, t: f64) -> [f64; 3] {
        let (a, d, w) = (self.steady().0, self.steady().1, self.w);
        let wq =
            self.f0 * a * w * (t * d.sin() / 2.0 - ((2.0 * w * t - d).cos() - d.cos()) / (4.0 * w));
        let wphi = self.c
            * a
            * a
            * w
            * w
            * (t / 2.0 + ((2.0 * (w * t - d)).sin() + (2.0 * d).sin()) / (4.0 * w));
        let wt = -self.f0
            * a
            * w
            * (-((2.0 * w * t - d).cos() - d.cos()) / (4.0 * w) - t * d.sin() / 2.0);
        [wq, wphi, wt]
    }

    fn start(&self) -> (SVector<f64, 1>, SVector<f64, 1>) {
        let (a, d) = self.steady();
        (vector![-a * d.sin()], vector![a * self.w * d.cos()])
    }
}

fn dopri(tol: f64) -> Dopri5 {
    Dopri5::new(Options::default().rtol(tol).atol(tol)).expect("valid options")
}

fn books_of<L: Lagrangian<N>, S: Solver, const N: usize>(
    model: &L,
    solver: &S,
    problem: &LagrangianProblem<'_, N>,
) -> EnergyBooks {
    let sol = solver.simulate(model, problem).expect("the run succeeds");
    energy_balance(model, &sol).expect("books of a dense solution")
}

#[test]
fn driven_damped_oscillator_books_match_the_closed_forms() {
    let model = Driven::new(false);
    let (q0, qd0) = model.start();
    let grid: Vec<f64> = (0..=200).map(|i| i as f64 * 0.1).collect();
    let problem = LagrangianProblem::new(0.0, q0, qd0, 20.0)
        .unwrap()
        .with_output_times(&grid)
        .unwrap();
    let tol = 1e-10;
    let books = books_of(&model, &dopri(tol), &problem);
    assert_eq!(books.len(), grid.len());
    let mut worst = 0.0_f64;
    for i in 0..books.len() {
        let [wq, wphi, _] = model.closed_forms(books.t[i]);
        worst = worst
            .max((books.work_of_forces[i] - wq).abs())
            .max((books.dissipated[i] - wphi).abs());
        assert_eq!(books.explicit_time_work[i], 0.0);
        assert_eq!(books.jumps[i], 0.0);
    }
    println!(
        "driven oscillator (Q), Dopri5 tol 1e-10: max |books − closed form| = {worst:.3e} J, \
         max |residual| = {:.3e} J, scale {:.4} J",
        books.max_residual(),
        books.scale
    );
    // The scale is the energy that flows: W_Φ(20 s) ≈ 9 J here.
    assert!(books.scale > 5.0, "scale {}", books.scale);
    assert!(
        worst < 1e-9 * books.scale,
        "books vs closed form: {worst:e}"
    );
    assert!(
        books.max_residual() < 1e-9 * books.scale,
        "residual {:e}",
        books.max_residual()
    );
    // Over whole periods of the steady state the energy returns: W_Q = W_Φ (one period 2π/ω).
    let period = 2.0 * PI / model.w;
    let [wq, wphi, _] = model.closed_forms(period);
    assert!((wq - wphi).abs() < 1e-12 * wq.abs());
}

#[test]
fn the_same_forcing_in_the_potential_is_booked_as_explicit_time_work() {
    let model = Driven::new(true);
    let (q0, qd0) = model.start();
    let problem = LagrangianProblem::new(0.0, q0, qd0, 20.0).unwrap();
    let books = books_of(&model, &dopri(1e-10), &problem);
    let mut worst = 0.0_f64;
    for i in 0..books.len() {
        let [_, wphi, wt] = model.closed_forms(books.t[i]);
        assert_eq!(books.work_of_forces[i], 0.0);
        worst = worst
            .max((books.dissipated[i] - wphi).abs())
            .max((books.explicit_time_work[i] - wt).abs());
    }
    println!(
        "driven oscillator (U(t)), Dopri5 tol 1e-10: max |books − closed form| = {worst:.3e} J, \
         max |residual| = {:.3e} J, scale {:.4} J",
        books.max_residual(),
        books.scale
    );
    assert!(
        worst < 1e-9 * books.scale,
        "books vs closed form: {worst:e}"
    );
    assert!(
        books.max_residual() < 1e-9 * books.scale,
        "residual {:e}",
        books.max_residual()
    );
}

/// A planar double pendulum: conservative and scleronomic.
struct DoublePendulum;

impl Lagrangian<2> for DoublePendulum {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        let v1sq = qd[0] * qd[0];
        let v2sq = v1sq + qd[1] * qd[1] + qd[0] * qd[1] * (q[0] - q[1]).cos() * 2.0;
        v1sq * 0.5 + v2sq * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
        -(q[0].cos() * 2.0 + q[1].cos()) * 9.81
    }
}

#[test]
fn a_conservative_system_has_empty_books_and_constant_energy() {
    let problem = LagrangianProblem::new(0.0, vector![1.2, -0.4], vector![0.0, 2.0], 10.0).unwrap();
    let tol = 1e-10;
    let books = books_of(&DoublePendulum, &dopri(tol), &problem);
    for i in 0..books.len() {
        assert_eq!(books.work_of_forces[i], 0.0);
        assert_eq!(books.dissipated[i], 0.0);
        assert_eq!(books.explicit_time_work[i], 0.0);
    }
    assert!(books.restart_jumps.is_empty());
    // The residual is then h(t) − h(0) alone: energy conservation of the run.
    assert!(
        books.relative_residual() < 100.0 * tol,
        "{:e}",
        books.relative_residual()
    );
    let drift = books
        .energy
        .iter()
        .fold(0.0_f64, |m, h| m.max((h - books.initial_energy).abs()));
    assert_eq!(drift, books.max_residual());
}

#[test]
fn a_kick_at_the_third_crossing_is_booked_with_its_closed_form_jump() {
    // q = cos t (unit mass, unit spring): the third zero is at 5π/2 with q̇ = −1; the kick
    // q̇ += 0.5 takes h from ½ to ½·0.25, ΔE = −0.375 J.
    let model = Driven {
        c: 0.0,
        f0: 0.0,
        k: 1.0,
        ..Driven::new(false)
    };
    let problem = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 12.0)
        .unwrap()
        .with_event(
            LagrangianEvent::new(|_t, q, _qd| q[0]).on_event(|c, _q, qd| {
                if c.number == 3 {
                    qd[0] += 0.5;
                }
                Resume::Continue
            }),
        );
    let sol = dopri(1e-11).simulate(&model, &problem).unwrap();
    let books = energy_balance(&model, &sol).unwrap();
    assert_eq!(books.restart_jumps.len(), 1);
    let jump = books.restart_jumps[0];
    assert!((jump.t - 2.5 * PI).abs() < 1e-9, "t = {}", jump.t);
    assert!((jump.jump() + 0.375).abs() < 1e-9, "ΔE = {}", jump.jump());
    // The books carry the jump from the restart on, and the balance holds on both sides.
    let at = books
        .t
        .iter()
        .position(|&t| t == jump.t)
        .expect("the restart's row");
    assert_eq!(books.jumps[at], 0.0); // the state before the action
    assert_eq!(books.jumps[at + 1], jump.jump()); // and after it
    assert_eq!(books.jumps[books.len() - 1], jump.jump());
    assert!(
        books.max_residual() < 1e-9,
        "residual {:e}",
        books.max_residual()
    );
    // Without the jump booked the balance would be off by it.
    let last = books.len() - 1;
    let unbooked = books.energy[last] - books.initial_energy;
    assert!((unbooked - jump.jump()).abs() < 1e-9);
}

#[test]
fn backward_runs_and_rodas4_keep_the_balance() {
    let model = Driven::new(false);
    let (q0, qd0) = model.start();
    let back = LagrangianProblem::new(10.0, q0, qd0, 0.0).unwrap();
    let books = books_of(&model, &dopri(1e-10), &back);
    assert!(
        books.max_residual() < 1e-9 * books.scale,
        "backward: {:e}",
        books.max_residual()
    );
    // Backward in time the damper feeds energy in: W_Φ is negative.
    assert!(books.dissipated[books.len() - 1] < 0.0);

    let forward = LagrangianProblem::new(0.0, q0, qd0, 20.0).unwrap();
    let rodas = Rodas4::new(Options::default().rtol(1e-8).atol(1e-8)).unwrap();
    let books = books_of(&model, &rodas, &forward);
    let last = books.len() - 1;
    let [wq, wphi, _] = model.closed_forms(books.t[last]);
    println!(
        "driven oscillator (Q), Rodas4 tol 1e-8: |W_Q − closed form| = {:.3e} J, |W_Φ − closed \
         form| = {:.3e} J, max |residual| = {:.3e} J, scale {:.4} J",
        (books.work_of_forces[last] - wq).abs(),
        (books.dissipated[last] - wphi).abs(),
        books.max_residual(),
        books.scale
    );
    assert!((books.work_of_forces[last] - wq).abs() < 1e-7 * books.scale);
    assert!((books.dissipated[last] - wphi).abs() < 1e-7 * books.scale);
    assert!(
        books.relative_residual() < 1e-7,
        "Rodas4: {:e}",
        books.relative_residual()
    );
}

#[test]
fn the_books_of_another_models_solution_do_not_balance() {
    let model = Driven::new(false);
    let (q0, qd0) = model.start();
    let problem = LagrangianProblem::new(0.0, q0, qd0, 20.0).unwrap();
    let sol = dopri(1e-10).simulate(&model, &problem).unwrap();
    let stiffer = Driven {
        k: 4.4,
        ..Driven::new(false)
    };
    let books = energy_balance(&stiffer, &sol).unwrap();
    assert!(
        books.relative_residual() > 1e-3,
        "{:e}",
        books.relative_residual()
    );
}

#[test]
fn a_solution_without_dense_output_is_refused_by_name() {
    let model = Driven::new(false);
    let x0 = SecondOrder::<Driven, 1>::state(&vector![0.0], &vector![1.0]);
    let problem = Problem::new(0.0, x0, 1.0).unwrap();
    let sol = dopri(1e-8)
        .solve_second_order(&SecondOrder::new(&model), &problem)
        .unwrap();
    let err = energy_balance(&model, &sol).unwrap_err();
    assert!(err.to_string().contains("dense_output"), "{err}");
}

/// The machines over their paper scenarios, with their own solver settings (Dormand–Prince,
/// rtol = atol = 1e-9, steps ≤ 10 ms, every phase switch a stop time), from their own initial
/// states: the books and the balance, printed (`--nocapture`) for docs/energy.md.
#[cfg(feature = "models")]
mod machines {
    use super::*;
    use lagrangian::models::boom_lift::{BoomLift, BoomLiftParams, PrescribedBoomLift};
    use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario, DOPRI5_SETTINGS};

    /// rtol = atol of the machines' default runs.
    const TOL: f64 = 1e-9;

    fn run<L: Lagrangian<N>, const N: usize>(
        name: &str,
        model: &L,
        q0: SVector<f64, N>,
        qd0: SVector<f64, N>,
        t_end: f64,
        stop_times: &[f64],
    ) -> EnergyBooks {
        let problem = LagrangianProblem::new(0.0, q0, qd0, t_end)
            .and_then(|p| p.with_stop_times(stop_times))
            .unwrap();
        let solver = Dopri5::new(Options::default().rtol(TOL).atol(TOL).max_step(0.01)).unwrap();
        let sol = solver.simulate(model, &problem).expect("the scenario runs");
        let books = energy_balance(model, &sol).unwrap();
        let last = books.len() - 1;
        println!(
            "{name}: {} steps, h(t0) = {:.6e} J, h(end) − h(t0) = {:.6e} J, W_Q = {:.6e} J, \
             W_Φ = {:.6e} J, W_t = {:.6e} J, jumps {}, scale {:.4e} J, max |residual| = {:.3e} J \
             ({:.3e} of the scale)",
            sol.stats.accepted,
            books.initial_energy,
            books.energy[last] - books.initial_energy,
            books.work_of_forces[last],
            books.dissipated[last],
            books.explicit_time_work[last],
            books.restart_jumps.len(),
            books.scale,
            books.max_residual(),
            books.relative_residual()
        );
        books
    }

    /// The dissipated energy never decreases (Φ ≥ 0 at every quadrature node shows as a
    /// monotone W_Φ).
    fn monotone(v: &[f64]) -> bool {
        v.windows(2).all(|w| w[1] >= w[0])
    }

    #[test]
    fn pile_press_scenario_balances() {
        let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).unwrap();
        assert_eq!(DOPRI5_SETTINGS, (TOL, TOL, 0.01));
        let (q0, qd0) = m.static_equilibrium();
        let books = run(
            "pile press",
            &m,
            q0,
            qd0,
            m.scenario().t_end,
            &m.stop_times(),
        );
        let last = books.len() - 1;
        // Rope damping (eq. (17)) only takes energy out; T and U have no explicit time.
        assert!(books.dissipated[last] > 0.0 && monotone(&books.dissipated));
        assert_eq!(books.explicit_time_work[last], 0.0);
        assert!(books.restart_jumps.is_empty());
        assert!(
            books.relative_residual() < TOL,
            "{:e}",
            books.relative_residual()
        );
        // Q acts on q₁ (hoist motor + brake), q₅ (slewing motor + brake), q₆ (bearing friction).
        let w = &books.work_by_coordinate;
        println!("pile press, work by coordinate [J]: {w:.6?}");
        let sum: f64 = w.iter().sum();
        assert!((sum - books.work_of_forces[last]).abs() < 1e-9 * books.scale);
        assert_eq!((w[1], w[2], w[3]), (0.0, 0.0, 0.0));
        assert!(w[5] <= 0.0, "friction takes energy out: {}", w[5]);

        // The brakes' work apart, by the integrator's own quadrature of the brake torques
        // (`with_integrals`, an independent code path): each brake only takes energy out, and
        // drives plus brakes plus friction make the books' W_Q.
        let problem = LagrangianProblem::new(0.0, q0, qd0, m.scenario().t_end)
            .and_then(|p| p.with_stop_times(&m.stop_times()))
            .unwrap()
            .with_integrals(|t, _q, qd| {
                vector![
                    m.hoist_brake().torque(t, qd[0]) * qd[0],
                    m.slew_brake().torque(t, qd[4]) * qd[4],
                    m.hoist_torque(t, qd) * qd[0] + m.slew_torque(t, qd) * qd[4],
                ]
            });
        let solver = Dopri5::new(Options::default().rtol(TOL).atol(TOL).max_step(0.01)).unwrap();
        let sol = solver.simulate(&m, &problem).unwrap();
        let [hoist_brake, slew_brake, motors] = [0, 1, 2].map(|k| sol.final_integrals()[k]);
        println!(
            "pile press: hoist brake {hoist_brake:.6e} J, slewing brake {slew_brake:.6e} J, \
             motors {motors:.6e} J, friction {:.6e} J",
            w[5]
        );
        assert!(hoist_brake < 0.0 && slew_brake < 0.0);
        let total = hoist_brake + slew_brake + motors + w[5];
        assert!((total - books.work_of_forces[last]).abs() < 1e-6 * books.scale);
    }

    #[test]
    fn the_conservative_pile_press_has_empty_books() {
        let m = PilePress::conservative(PilePressParams::zyj860b()).unwrap();
        let (q0, _) = m.static_equilibrium();
        // Out of equilibrium: the pile swinging 0.05 m off the vertical.
        let q0 = q0 + vector![0.0, 0.0, 0.05, 0.0, 0.0, 0.0];
        let books = run(
            "pile press (conservative)",
            &m,
            q0,
            SVector::zeros(),
            3.0,
            &[],
        );
        for i in 0..books.len() {
            assert_eq!(books.work_of_forces[i], 0.0);
            assert_eq!(books.dissipated[i], 0.0);
            assert_eq!(books.explicit_time_work[i], 0.0);
        }
        assert!(books.scale > 0.0);
        assert!(
            books.relative_residual() < TOL,
            "{:e}",
            books.relative_residual()
        );
    }

    #[test]
    fn boom_lift_scenarios_balance() {
        let lift = BoomLift::new(BoomLiftParams::jlg_660sj()).unwrap();
        let t_end = lift.params().scenario.t_end;
        let q0 = lift.static_state().q;
        let books = run(
            "boom lift (compliant)",
            &lift,
            q0,
            SVector::zeros(),
            t_end,
            &lift.stop_times(),
        );
        let last = books.len() - 1;
        assert!(books.dissipated[last] > 0.0 && monotone(&books.dissipated));
        assert!(
            books.relative_residual() < TOL,
            "{:e}",
            books.relative_residual()
        );

        let prescribed = PrescribedBoomLift::new(BoomLiftParams::jlg_660sj()).unwrap();
        let (q0, qd0) = prescribed.initial_state();
        let stops = prescribed.column_model().stop_times();
        let books = run(
            "boom lift (prescribed luffing)",
            &prescribed,
            q0,
            qd0,
            t_end,
            &stops,
        );
        let last = books.len() - 1;
        assert!(books.dissipated[last] > 0.0 && monotone(&books.dissipated));
        // The luffing angle θ(t) is prescribed inside T and U: its work is booked.
        assert!(books.explicit_time_work[last].abs() > 0.0);
        assert!(
            books.relative_residual() < TOL,
            "{:e}",
            books.relative_residual()
        );
    }
}
