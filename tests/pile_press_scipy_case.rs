//! The case of the comparison with SymPy + SciPy (`tests/support/pile_press_scipy_case.json`,
//! read by `benches/scipy_compare.rs`, `benches/scipy/rust_time.rs` and the script
//! `benches/scipy/pile_press.py`), on the Rust side only: the file's numbers are those of the
//! shipped model `PilePress::new(PilePressParams::zyj860b(), Scenario::paper())` (parameters,
//! drive laws, stop times, start state), and the twin of the script's equations (the paper's
//! energies with the drive laws typed in from the file) gives the shipped model's energies and
//! accelerations at random states in every phase of the run.

#[path = "support/pile_press_closed_form.rs"]
mod closed_form;
#[path = "support/pile_press_energies.rs"]
mod energies;
#[path = "support/pile_press_scipy_case.rs"]
mod scipy_case;

use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use lagrangian::{Dynamics, Lagrangian};
use nalgebra::{SMatrix, SVector};
use scipy_case::Case;
use serde_json::{json, Value};

fn case() -> Case {
    Case::load(env!("CARGO_MANIFEST_DIR")).expect("the case file")
}

fn press() -> PilePress {
    PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).unwrap()
}

fn case_json() -> Value {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(scipy_case::CASE_FILE);
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn split(x: &SMatrix<f64, 6, 2>) -> (SVector<f64, 6>, SVector<f64, 6>) {
    (x.column(0).into_owned(), x.column(1).into_owned())
}

/// The file's entries as the shipped model computes them, through its public getters (no value
/// typed in here): what the file must hold, printed on a mismatch so that it can be regenerated.
fn shipped_entries(m: &PilePress) -> Value {
    let p = m.params();
    let motor = |d: &lagrangian::models::drives::HydraulicMotor| {
        json!({
            "droop": d.droop(),
            "relief_torque": d.relief_torque(),
            "speed_ref": d.speed_ref().points().iter().map(|&(t, w)| [t, w]).collect::<Vec<_>>(),
        })
    };
    let brake = |b: &lagrangian::models::drives::Brake| {
        json!({
            "sliding_torque": b.sliding_torque(),
            "slip_speed": b.slip_speed(),
            "engage_time": b.engage_time(),
            "engage_ramp": b.engage_ramp(),
        })
    };
    let (q0, qd0) = m.static_equilibrium();
    json!({
        "params": {
            "theta1": p.theta1, "theta5": p.theta5, "theta21": p.theta21, "i2": p.i2, "g": p.g,
            // The paper's a in Δl = a(Rq₁ − q₂) + m₄g/(aS₁) and Φ = ½a²K(…)²: the shipped
            // model's hook factor (the number of falls as printed).
            "a": p.hook_factor(), "r": p.r, "m2": p.m2, "m3": p.m3, "m4": p.m4, "s1": p.s1,
            "s2": p.s2, "k": p.k, "f_q": p.f_q, "l": p.l, "l2": p.l2, "l3": p.l3,
        },
        "t_end": m.scenario().t_end,
        "q0": q0.iter().collect::<Vec<_>>(),
        "qd0": qd0.iter().collect::<Vec<_>>(),
        "hoist_motor": motor(m.hoist_motor()),
        "slew_motor": motor(m.slew_motor()),
        "hoist_brake": brake(m.hoist_brake()),
        "slew_brake": brake(m.slew_brake()),
        "friction": {
            "sliding_torque": m.friction().sliding_torque(),
            "slip_speed": m.friction().slip_speed(),
        },
    })
}

/// Every entry of the file but `about`, `rtol` and `atol` is the shipped model's, bit for bit;
/// the stop times are the shipped model's; the shipped parameters' constants the energies do not
/// see are the ones the paper's energies drop; a broken file is refused.
#[test]
fn case_file_is_the_shipped_scenario() {
    let m = press();
    let file = case_json();
    let want = shipped_entries(&m);
    for (key, value) in want.as_object().unwrap() {
        assert_eq!(
            file.get(key),
            Some(value),
            "{key} differs from the shipped model's; it should read\n\"{key}\": {value}"
        );
    }
    let keys: Vec<&String> = file.as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), want.as_object().unwrap().len() + 3, "{keys:?}");
    let c = case();
    assert_eq!((c.rtol, c.atol), (1e-6, 1e-6));
    assert_eq!(c.stop_times(), m.stop_times());
    assert_eq!(c.stop_times().len(), 6, "{:?}", c.stop_times());
    // The guard of the bench and of `scipy_rust_time`: accepts this file, refuses another end.
    assert_eq!(c.check_shipped(&m), Ok(()));
    let mut stale = case();
    stale.t_end = 40.0;
    assert!(stale.check_shipped(&m).is_err());
    // The twin uses the paper's parameters (the closed form's), and the shipped model's default
    // reading of the hook stiffness; α, X₀, H, H₂, H₃ only shift U or rotate the plane.
    assert_eq!(
        format!("{:?}", c.params),
        format!("{:?}", closed_form::Params::zyj860b())
    );
    let p = m.params();
    assert_eq!((p.alpha, p.x0), (0.0, 0.0));
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(scipy_case::CASE_FILE),
    )
    .unwrap();
    for bad in [
        "{}".to_string(),
        r#"{"params": {}}"#.to_string(),
        "not json".to_string(),
        text.replace("\"engage_ramp\": 0.2", "\"engage_ramp\": 0.0"),
        text.replace("\"droop\"", "\"drop\""),
    ] {
        assert!(Case::parse(&bad).is_err(), "{bad:.40}");
    }
}

/// Deterministic pseudo-random numbers in [-1, 1) (SplitMix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// A state of the kind the run visits: the hoist turning at up to ±60 rad/s, the pile lifted by
/// up to ±0.1 m with the rope's stretch near its static one, sways up to ±0.2 rad, the slewing
/// motor at up to ±60 rad/s with its twist up to ±2 rad, the crane at up to ±0.15 rad/s; some
/// speeds near zero, where the brakes' and the friction's tanh are steep.
fn random_state(rng: &mut Rng, slow: bool) -> (SVector<f64, 6>, SVector<f64, 6>) {
    let r = 0.00176;
    let q2 = 0.1 * rng.next();
    let q6 = 3.0 * rng.next();
    let q = SVector::from([
        (q2 + 1e-4 * rng.next()) / r,
        q2,
        0.2 * rng.next(),
        0.2 * rng.next(),
        500.0 * q6 + 2.0 * rng.next(),
        q6,
    ]);
    let s = if slow { 1e-3 } else { 1.0 };
    let qd = SVector::from([
        60.0 * s * rng.next(),
        0.1 * s * rng.next(),
        0.3 * rng.next(),
        0.3 * rng.next(),
        60.0 * s * rng.next(),
        0.15 * s * rng.next(),
    ]);
    (q, qd)
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

/// The paper's energies typed in for the script (T, Φ, and U up to the constant the shipped
/// model's heights H, H₂, H₃ add) are the shipped model's at random states.
#[test]
fn twins_energies_are_the_shipped_models() {
    let m = press();
    let twin = case().model();
    let mut rng = Rng(18);
    let zero = SVector::<f64, 6>::zeros();
    let shift = m.potential_energy(0.0, &zero) - twin.potential_energy(0.0, &zero);
    for k in 0..200 {
        let (q, qd) = random_state(&mut rng, k % 4 == 0);
        let (t_s, t_t) = (
            m.kinetic_energy(0.0, &q, &qd),
            twin.kinetic_energy(0.0, &q, &qd),
        );
        assert!(rel(t_s, t_t, t_s.abs()) < 1e-13, "T {t_s} {t_t}");
        let (u_s, u_t) = (m.potential_energy(0.0, &q), twin.potential_energy(0.0, &q));
        // U's scale: the pile's weight times the rope length, ~5.6e5 J.
        assert!(rel(u_s - shift, u_t, 5.6e5) < 1e-13, "U {u_s} {u_t}");
        let (p_s, p_t) = (m.dissipation(0.0, &q, &qd), twin.dissipation(0.0, &q, &qd));
        assert!(
            rel(p_s, p_t, p_s.abs().max(1e-300)) < 1e-13,
            "Φ {p_s} {p_t}"
        );
    }
}

/// The twin's accelerations (the script's equations and drive laws, from the file) are the
/// shipped model's, to 1e-10 of their size, at random states at random times in every phase:
/// both ramps up, hoisting and slewing, hoist brake engaging, slewing alone, slew brake
/// engaging, both braked; and at t exactly on each stop time.
#[test]
fn twins_accelerations_are_the_shipped_models_in_every_phase() {
    let m = press();
    let c = case();
    let twin = c.model();
    let mut ends = c.stop_times();
    ends.push(c.t_end);
    let mut rng = Rng(4);
    let mut t0 = 0.0;
    let mut worst: f64 = 0.0;
    for &t1 in &ends {
        for k in 0..40 {
            let t = if k == 0 {
                t0
            } else {
                t0 + (t1 - t0) * 0.5 * (1.0 + rng.next())
            };
            let (q, qd) = random_state(&mut rng, k % 4 == 1);
            let a_s = m.accelerations(t, &q, &qd).unwrap();
            let a_t = twin.accelerations(t, &q, &qd).unwrap();
            let e = (a_s - a_t).amax() / a_s.amax();
            worst = worst.max(e);
            assert!(e < 1e-10, "t = {t}: {a_s} against {a_t}");
            // The drive laws reach the equations as the hand-derived closed form says.
            let a_c = closed_form::accelerations(&c.params, &q, &qd, &twin.forces(t, &qd)).unwrap();
            assert!((a_c - a_t).amax() < 1e-10 * a_t.amax(), "t = {t}");
        }
        t0 = t1;
    }
    println!("worst relative difference of the accelerations: {worst:e}");
}

/// The run starts in the shipped model's static equilibrium: at rest, q̈ = 0 by the shipped model,
/// the twin and the closed form.
#[test]
fn run_starts_in_static_equilibrium() {
    let c = case();
    let m = press();
    let (q, qd) = split(&c.x0);
    let twin = c.model();
    for a in [
        m.accelerations(0.0, &q, &qd).unwrap(),
        twin.accelerations(0.0, &q, &qd).unwrap(),
        closed_form::accelerations(&c.params, &q, &qd, &twin.forces(0.0, &qd)).unwrap(),
    ] {
        assert!(a.amax() < 1e-9, "{a}");
    }
}

/// A run of the shipped model and one of the twin, Dopri5 at 1e-9, agree at every sample time to
/// 1e-10 m, far below what the comparison's 1e-6 runs reach (2e-8 m): the two equations are the same.
#[test]
fn twin_and_shipped_model_run_alike() {
    let c = case();
    let m = press();
    let solver = scipy_case::dopri(1e-9, 1e-9);
    let (xs, stats) = c.run(&m, &solver).expect("the shipped model's run");
    let (ys, _) = c.run(&c.model(), &solver).expect("the twin's run");
    assert_eq!(xs.len(), c.sample_times().len());
    assert!(stats.accepted > 10_000, "{stats:?}");
    let worst = c.worst_error(&xs, &ys);
    println!("shipped model against the twin at 1e-9: {worst:e} m");
    assert!(worst < 1e-10, "{worst:e} m");
    // The shipped scenario's closed-loop drives hold their speeds: the pile lifted by about
    // R·52.6 rad/s·20 s = 1.85 m and held, the crane slewed by about 51.2/i₂ rad/s·30 s = 3.07 rad
    // and braked (the open-loop torques of the earlier case let the pile run back down).
    let end = xs[xs.len() - 1];
    assert!(end[(1, 0)] > 1.7 && end[(1, 0)] < 2.0, "{end}");
    assert!(end[(5, 0)] > 2.8 && end[(5, 0)] < 3.3, "{end}");
    assert!(end.column(1).amax() < 1.0, "not at rest: {end}");
}

/// The entries the file must hold, from the shipped model:
/// `cargo test --test suite pile_press_scipy_case::print_shipped_entries -- --ignored --nocapture`.
#[test]
#[ignore = "prints the case file's entries for regenerating it"]
fn print_shipped_entries() {
    println!(
        "{}",
        serde_json::to_string_pretty(&shipped_entries(&press())).unwrap()
    );
}
