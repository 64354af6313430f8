//! The case of the comparison with SymPy + SciPy (`benches/scipy/pile_press_case.json`, read by
//! `benches/scipy_compare.rs` and by the script `benches/scipy/pile_press.py`), on the Rust side
//! only: the file holds the paper's parameters, the run starts at rest in static equilibrium,
//! its forcing reaches the equations of motion as the hand-derived closed form says, and the run
//! keeps the work–energy balance and the slewing momentum law.

#[path = "support/pile_press_closed_form.rs"]
mod closed_form;
#[path = "support/pile_press_energies.rs"]
mod energies;
#[path = "support/pile_press_scipy_case.rs"]
mod scipy_case;
#[path = "support/work_energy.rs"]
mod work_energy;

use lagrangian::integrate::{Dopri5, Options, Problem, SecondOrder, Solver};
use lagrangian::Dynamics;
use nalgebra::{SMatrix, SVector};
use scipy_case::Case;

fn case() -> Case {
    Case::load(env!("CARGO_MANIFEST_DIR"))
}

fn dopri(tol: f64) -> Dopri5 {
    Dopri5::new(Options::default().rtol(tol).atol(tol).max_steps(10_000_000))
        .expect("valid options")
}

fn split(x: &SMatrix<f64, 6, 2>) -> (SVector<f64, 6>, SVector<f64, 6>) {
    (x.column(0).into_owned(), x.column(1).into_owned())
}

/// The file's parameters are the paper's (as `closed_form::Params::zyj860b` types them), its
/// profiles give the stop times the script segments at, and a broken file is refused.
#[test]
fn case_file_has_the_papers_parameters_and_the_breakpoints() {
    let c = case();
    assert_eq!(
        format!("{:?}", c.params),
        format!("{:?}", closed_form::Params::zyj860b())
    );
    assert_eq!((c.t_end, c.rtol, c.atol), (45.0, 1e-6, 1e-6));
    let stops = c.stop_times();
    assert_eq!(stops.len(), 14, "{stops:?}");
    assert!(stops.windows(2).all(|w| w[0] < w[1]));
    assert!(stops.iter().all(|&t| t > 0.0 && t < c.t_end));
    // Hoisting, braking the hoist, slewing, braking the slew: the torques net to zero impulse
    // over the run (each acceleration has its braking twin).
    assert!(c.hoist.integral(c.t_end).abs() < 1e-12);
    assert!(c.slew.integral(c.t_end).abs() < 1e-12);
    assert!(c.hoist.integral(10.0) > 3.0 && c.slew.integral(10.0) > 50.0);
    for bad in [
        "{}",
        r#"{"params": {}}"#,
        "not json",
        &std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(scipy_case::CASE_FILE),
        )
        .unwrap()
        .replace("[1.0, 3.47]", "[0.05, 3.47]"),
    ] {
        assert!(Case::parse(bad).is_err(), "{bad:.40}");
    }
}

/// At t = 0 the holding torque m₄·g·r keeps the pile at rest: q̈ = 0 by the closed form and by
/// the AD model; without it the pile would fall.
#[test]
fn run_starts_at_rest_in_static_equilibrium() {
    let c = case();
    let model = c.model();
    let p = c.params;
    let (q, qd) = split(&c.x0);
    assert_eq!((q.amax(), qd.amax()), (0.0, 0.0));
    let q_ad = model.accelerations(0.0, &q, &qd).unwrap();
    let q_cf = closed_form::accelerations(&p, &q, &qd, &model.forces(0.0)).unwrap();
    assert!(q_ad.amax() < 1e-9 && q_cf.amax() < 1e-9, "{q_ad} {q_cf}");
    let falling = closed_form::accelerations(&p, &q, &qd, &SVector::zeros()).unwrap();
    assert!(falling[0] < -1e3, "{falling}");
}

/// Along the run, at every segment end, the AD model with its profile torques gives the
/// accelerations of the hand-derived closed form with Q(t) = (m₄gr + hoist(t), 0, 0, 0, slew(t), 0).
#[test]
fn forcing_enters_as_the_closed_form_says() {
    let c = case();
    let model = c.model();
    let (xs, stats) = c.run(&model, &dopri(c.rtol));
    assert_eq!(xs.len(), c.sample_times().len());
    assert!(stats.accepted > 100);
    for (&t, x) in c.sample_times().iter().zip(&xs) {
        let (q, qd) = split(x);
        let q_ad = model.accelerations(t, &q, &qd).unwrap();
        let q_cf = closed_form::accelerations(&c.params, &q, &qd, &model.forces(t)).unwrap();
        assert!(
            (q_ad - q_cf).amax() <= 1e-10 * q_cf.amax().max(1.0),
            "t = {t}: {q_ad} against {q_cf}"
        );
    }
    // The run moves: the slewing angle is ~3 rad by the end (≈ 51 rad/s / i₂ for 30 s).
    let end = xs[xs.len() - 1];
    assert!(end[(5, 0)] > 2.5 && end[(5, 0)] < 3.5, "{end}");
}

/// The energy balance of the run (Dopri5 at 1e-10, every step's dense output integrated by
/// Gauss–Legendre) and the slewing momentum law: U depends on q₅ and q₆ through q₅ − i₂q₆ only and
/// T not on q₆, so d/dt(i₂ p₅ + p₆) = i₂ Q₅ with p = M q̇, i.e. i₂ p₅ + p₆ = i₂ ∫Q₅ dt, checked at
/// every recorded step.
#[test]
fn run_keeps_the_work_energy_balance_and_the_slewing_momentum_law() {
    let c = case();
    let model = c.model();
    let problem = Problem::new(0.0, c.x0, c.t_end)
        .and_then(|p| p.with_stop_times(&c.stop_times()))
        .unwrap()
        .dense_output(true);
    let sol = dopri(1e-10)
        .solve(&SecondOrder::new(&model), &problem)
        .unwrap();
    let (res, work, dissipated, scale) =
        work_energy::work_energy_balance(&model, &sol, 0.0).unwrap();
    assert!(
        work.abs() > 1e3 && dissipated > 0.0,
        "{work} J, {dissipated} J"
    );
    assert!(res.abs() < 1e-8, "residual {res:e} of {scale:e} J");
    let p = c.params;
    let mut worst: f64 = 0.0;
    for (k, &t) in sol.t.iter().enumerate() {
        let (q, qd) = split(&sol.x[k]);
        let momentum = closed_form::terms(&p, &q, &qd).mass_matrix * qd;
        let lhs = p.i2 * momentum[4] + momentum[5];
        let rhs = p.i2 * c.slew.integral(t);
        worst = worst.max((lhs - rhs).abs() / (p.i2 * c.slew.integral(2.2)));
    }
    assert!(
        worst < 1e-7,
        "slewing momentum law: relative residual {worst:e}"
    );
}
