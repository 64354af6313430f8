//! The JLG 660SJ boom lift (seed 001): defaults, static equilibrium, reactions, the structured
//! derivation against the generic one, power balance, Newton–Euler consistency, energy
//! conservation and the paper's lifting scenario.

use lagrangian::models::boom_lift::{body, BoomLift, BoomLiftParams, Sd1Axis, Sd1Mass, BODIES};
use lagrangian::{derive_equations_of_motion, Dynamics, Error, Lagrangian};
use nalgebra::{vector, SVector};
use num_dual::Dual64;

fn lift() -> BoomLift {
    BoomLift::new(BoomLiftParams::jlg_660sj()).expect("the default parameters are valid")
}

fn masses(p: &BoomLiftParams) -> [f64; BODIES] {
    [
        p.chassis.mass,
        p.turntable.mass,
        p.counterweight.mass,
        p.cylinder.barrel_mass,
        p.cylinder.rod_mass,
        p.boom.mass,
        p.telescope.mass,
        p.jib_head.mass,
        p.cabin.mass,
        p.load.mass,
    ]
}

#[test]
fn defaults_carry_the_papers_data() {
    let p = BoomLiftParams::jlg_660sj();
    assert_eq!(p.machine_mass(), 12519.0); // the paper's total mass (= 27 600 lb)
    assert_eq!(p.load.mass, 454.0); // restricted platform capacity
    assert_eq!(p.cylinder.area, 0.02);
    assert_eq!(p.telescope.stiffness, 60e3);
    assert_eq!(p.telescope.damping, 2e3);
    // No oil-column damping: the value calibrated to the start of a flow step had no source.
    assert_eq!(p.cylinder.damping, 0.0);
    assert_eq!(
        p.scenario.flow,
        vec![[0.0, 9e-4], [12.0, 9e-4], [14.0, 0.0]]
    );
    assert_eq!(p.scenario.t_end, 15.0);
    let m = masses(&p);
    assert!((m.iter().sum::<f64>() - 12973.0).abs() < 1e-9);
    // k_h = β A²/V
    assert!((p.oil_column_stiffness() - 1.0e9 * 4e-4 / 0.012).abs() < 1e-6);
    assert_eq!(lift().stop_times(), vec![12.0, 14.0]);
}

#[test]
fn commanded_stroke_is_the_closed_form_integral_of_the_flow() {
    let l = lift();
    let s0 = l.static_state().commanded_length;
    // 0.045 m/s for 12 s, then the mean 0.0225 m/s for 2 s, then nothing (paper eq. (9)).
    for (t, ds) in [
        (0.0, 0.0),
        (6.0, 0.27),
        (12.0, 0.54),
        (13.0, 0.54 + 0.045 * 0.75),
        (14.0, 0.585),
        (15.0, 0.585),
    ] {
        let s: f64 = l.commanded_length(t);
        assert!((s - s0 - ds).abs() < 1e-14, "t = {t}: {} vs {ds}", s - s0);
    }
    // d/dt by AD equals q_HM1/A_c, also inside the ramp.
    for t in [3.0, 12.5, 13.0, 13.9, 14.5] {
        let d = l.commanded_length(Dual64::new(t, 1.0)).eps;
        let expected = l.flow().value(t) / 0.02;
        assert!((d - expected).abs() < 1e-14, "t = {t}: {d} vs {expected}");
        assert!((l.commanded_velocity(t) - expected).abs() < 1e-15);
    }
}

/// Σ mᵢ g ∂yᵢ/∂qⱼ by central finite differences of the body positions: independent of the AD
/// gradient that Newton drove to zero.
fn gravity_gradient_fd(l: &BoomLift, q: &SVector<f64, 3>) -> SVector<f64, 3> {
    let p = l.params();
    let m = masses(p);
    let h = 1e-6;
    SVector::from_fn(|j, _| {
        let (mut qp, mut qm) = (*q, *q);
        qp[j] += h;
        qm[j] -= h;
        let (bp, bm) = (l.bodies(&qp), l.bodies(&qm));
        (0..BODIES)
            .map(|b| m[b] * p.gravity * (bp[b].y - bm[b].y) / (2.0 * h))
            .sum()
    })
}

#[test]
fn static_equilibrium_is_exact() {
    let readings = [
        (Sd1Axis::Lifting, Sd1Mass::Tip),
        (Sd1Axis::Axial, Sd1Mass::TelescopeAndTip),
        (Sd1Axis::Lifting, Sd1Mass::TelescopeAndTip),
    ];
    for (theta0, (axis, on)) in [0.0, 0.3, -0.05]
        .into_iter()
        .flat_map(|t| readings.map(|r| (t, r)))
    {
        let mut p = BoomLiftParams::jlg_660sj();
        p.scenario.boom_angle_start = theta0;
        p.telescope.sd1_axis = axis;
        p.telescope.sd1_mass = on;
        let l = BoomLift::new(p.clone()).unwrap();
        let st = *l.static_state();
        assert_eq!(st.q[0], theta0);
        let grad = l.potential_gradient(0.0, &st.q);
        // Scale: the boom's gravity moment, about 2·10⁵ N·m. The floor is the rounding of the
        // oil term k_h·(s − s_cmd)·s' with s ≈ 1.85 m: ε·k_h·s ≈ 1.4·10⁻⁸ N, a few ulps of it.
        let (s_geo, _) = l.cylinder_length(theta0);
        let floor = 4.0 * f64::EPSILON * l.oil_column_stiffness() * s_geo;
        assert!(
            grad.norm() < floor,
            "θ0 = {theta0}: ∂U/∂q = {grad}, floor {floor:e}"
        );
        // Against the forces written out independently: oil force × ds/dθ, SD1 force, levelling.
        let gg = gravity_gradient_fd(&l, &st.q);
        let (s, ds) = l.cylinder_length(theta0);
        let f_oil = l.oil_column_stiffness() * (st.commanded_length - s);
        assert!((f_oil - st.cylinder_force).abs() < 1e-9 * f_oil);
        assert!(
            (gg[0] - f_oil * ds).abs() < 1e-6 * gg[0].abs(),
            "{} vs {}",
            gg[0],
            f_oil * ds
        );
        // SD1: k u = −m g sin θ along the boom, −m g cos θ normal to it (closed form), with m
        // the mass it carries.
        let tip = p.jib_head.mass + p.cabin.mass + p.load.mass;
        let carried = match on {
            Sd1Mass::Tip => tip,
            Sd1Mass::TelescopeAndTip => tip + p.telescope.mass,
        };
        let along = match axis {
            Sd1Axis::Axial => theta0.sin(),
            Sd1Axis::Lifting => theta0.cos(),
        };
        let u_closed = -carried * p.gravity * along / p.telescope.stiffness;
        assert!(
            (st.q[1] - u_closed).abs() < 1e-12,
            "{} vs {u_closed}",
            st.q[1]
        );
        assert!((gg[1] + p.telescope.stiffness * st.q[1]).abs() < 1e-6 * carried * p.gravity);
        // Platform: k_φ φ + g Σ m (o_x cos φ − o_y sin φ) = 0.
        let phi = st.q[2];
        let moment: f64 = [&p.cabin, &p.load]
            .iter()
            .map(|c| c.mass * p.gravity * (c.offset[0] * phi.cos() - c.offset[1] * phi.sin()))
            .sum();
        assert!((p.levelling.stiffness * phi + moment).abs() < 1e-9 * moment.abs());
        // The state is at rest: with the flow switched off, no acceleration.
        let l0 = BoomLift::new(BoomLiftParams {
            scenario: lagrangian::models::boom_lift::Scenario {
                flow: vec![[0.0, 0.0]],
                ..p.scenario.clone()
            },
            ..p.clone()
        })
        .unwrap();
        let qdd = l0.accelerations(0.0, &st.q, &SVector::zeros()).unwrap();
        assert!(qdd.norm() < 1e-10, "θ0 = {theta0}: q̈ = {qdd}");
    }
}

#[test]
fn static_reactions_carry_exactly_the_weight() {
    let l = lift();
    let p = l.params();
    let st = l.static_state();
    let z = SVector::zeros();
    let s = l.sample_at(0.0, &st.q, &z, &z);
    let w = l.total_weight();
    assert!((w - 12973.0 * 9.81).abs() < 1e-8);
    assert!((s.front_wheels.fy + s.rear_wheels.fy - w).abs() < 1e-10 * w);
    assert_eq!(s.front_wheels.fx, 0.0);
    // Lever rule from the centre of mass of the bodies (written out here).
    let m = masses(p);
    let b = l.bodies(&st.q);
    let x_cg = (0..BODIES).map(|i| m[i] * b[i].x).sum::<f64>() / m.iter().sum::<f64>();
    let (xf, xr) = (p.supports.front_wheel_x, p.supports.rear_wheel_x);
    let rear = w * (xf - x_cg) / (xf - xr);
    assert!((s.rear_wheels.fy - rear).abs() < 1e-9 * w);
    assert!(
        s.front_wheels.fy > s.rear_wheels.fy,
        "front wheels carry more"
    );
    // The front clamp carries the whole weight and the moment of it about the front contact.
    assert!((s.front_clamp.fy - w).abs() < 1e-10 * w);
    assert!((s.front_clamp.tz - w * (x_cg - xf)).abs() < 1e-9 * w);
    // Turntable joint: everything but the chassis.
    let above = w - p.chassis.mass * p.gravity;
    assert!((s.turntable_joint.fy - above).abs() < 1e-10 * w);
    // Boom root: boom, telescope, jib, cabin, load.
    let boom_set = [
        body::BOOM,
        body::TELESCOPE,
        body::JIB,
        body::CABIN,
        body::LOAD,
    ];
    let wb: f64 = boom_set.iter().map(|&i| m[i] * p.gravity).sum();
    let mb: f64 = boom_set
        .iter()
        .map(|&i| m[i] * p.gravity * (b[i].x - p.boom.pivot[0]))
        .sum();
    assert!((s.boom_root.fy - wb).abs() < 1e-10 * w);
    assert!((s.boom_root.tz - mb).abs() < 1e-9 * mb);
}

fn states() -> Vec<(f64, SVector<f64, 3>, SVector<f64, 3>)> {
    vec![
        (0.0, vector![0.0, 0.0, -0.014], vector![0.0, 0.0, 0.0]),
        (3.7, vector![0.12, -0.03, 0.02], vector![0.03, -0.1, 0.2]),
        (12.6, vector![0.45, 0.1, -0.05], vector![-0.02, 0.3, -0.4]),
        (13.3, vector![1.1, -0.4, 0.3], vector![0.2, 0.05, 1.0]),
    ]
}

#[test]
fn structured_derivation_matches_the_generic_one() {
    let l = lift();
    for (t, q, qd) in states() {
        let fast = l.equations_of_motion(t, &q, &qd);
        let slow = derive_equations_of_motion(&l, t, &q, &qd);
        let m = slow.mass_matrix.norm();
        assert!((fast.mass_matrix - slow.mass_matrix).norm() < 1e-11 * m);
        let h = slow.velocity_terms.norm().max(1.0);
        assert!((fast.velocity_terms - slow.velocity_terms).norm() < 1e-9 * h);
        // ∂U/∂q: from the Jacobian pass over the positions (gravity through the bodies'
        // heights) against a separate pass over potential_energy.
        let u = slow.potential_gradient.norm();
        assert!((fast.potential_gradient - slow.potential_gradient).norm() < 1e-11 * u);
        // (∂Φ/∂q̇ comes from the same first-order pass on both paths: nothing to compare; the
        // power balance below checks it.)
    }
}

#[test]
fn power_balance_and_newton_euler_hold_at_any_state() {
    let l = lift();
    for (t, q, qd) in states() {
        let pb = l.power_balance(t, &q, &qd).unwrap();
        assert!(pb.relative_residual().abs() < 1e-10, "t = {t}: {pb:?}");
        // The accelerations of Lagrange's equations satisfy Newton–Euler on the boom (about R1),
        // the telescope (along the axis) and the platform (about R2).
        let s = l.sample(t, &q, &qd).unwrap();
        for r in s.newton_euler_residual {
            assert!(r.abs() < 1e-10, "t = {t}: {:?}", s.newton_euler_residual);
        }
        // Total vertical support force = weight + Σ m a_y, whatever the split.
        let w = l.total_weight();
        let sum = s.front_wheels.fy + s.rear_wheels.fy;
        assert!((sum - w - s.inertial_force[1]).abs() < 1e-9 * w);
        assert!((s.front_wheels.fx + s.rear_wheels.fx - s.inertial_force[0]).abs() < 1e-9 * w);
    }
}

#[test]
fn d_alembert_accelerations_match_finite_differences_of_velocities() {
    // The platform's acceleration (second-order dual along (q̇, q̈)) against a central
    // difference of its velocity (first-order pass) along q(t) ≈ q + q̇ τ + ½ q̈ τ².
    let l = lift();
    let (t, q, qd) = (3.7, vector![0.12, -0.03, 0.02], vector![0.03, -0.1, 0.2]);
    let s = l.sample(t, &q, &qd).unwrap();
    let h = 1e-5;
    let at = |tau: f64| {
        let qt = q + qd * tau + s.qdd * (0.5 * tau * tau);
        let qdt = qd + s.qdd * tau;
        l.sample_at(t, &qt, &qdt, &s.qdd).platform_velocity
    };
    let (p, m) = (at(h), at(-h));
    for k in 0..2 {
        let fd = (p[k] - m[k]) / (2.0 * h);
        assert!(
            (fd - s.platform_acceleration[k]).abs() < 1e-6 * (1.0 + fd.abs()),
            "{k}: {fd} vs {}",
            s.platform_acceleration[k]
        );
    }
}

#[test]
fn bad_parameters_are_refused_by_name() {
    type Change = Box<dyn Fn(&mut BoomLiftParams)>;
    let cases: Vec<(Change, &str)> = vec![
        (Box::new(|p| p.boom.mass = -1.0), "boom.mass"),
        (Box::new(|p| p.cylinder.area = 0.0), "cylinder.area"),
        (
            Box::new(|p| p.telescope.stiffness = f64::NAN),
            "telescope.stiffness",
        ),
        (
            Box::new(|p| p.supports.rear_wheel_x = 2.0),
            "supports.rear_wheel_x",
        ),
        (Box::new(|p| p.scenario.flow = vec![]), "profile"),
        (
            Box::new(|p| p.scenario.flow = vec![[0.0, 1e-3], [0.0, 0.0]]),
            "scenario.flow point 1 time",
        ),
        (
            Box::new(|p| p.scenario.boom_angle_start = 2.0),
            "scenario.boom_angle_start",
        ),
        (
            Box::new(|p| p.levelling.damping = -3.0),
            "levelling.damping",
        ),
        (
            Box::new(|p| p.cabin.offset[0] = f64::INFINITY),
            "cabin.offset[0]",
        ),
    ];
    for (change, name) in cases {
        let mut p = BoomLiftParams::jlg_660sj();
        change(&mut p);
        match BoomLift::new(p) {
            Err(Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: expected InvalidParameter, got {other:?}"),
        }
    }
}

#[test]
fn conservative_variant_conserves_energy() {
    use lagrangian::integrate::{Dopri5, Options, Solver};
    let l = BoomLift::new(BoomLiftParams::jlg_660sj().conservative()).unwrap();
    let q0 = l.static_state().q + vector![0.004, 0.03, 0.05];
    let qd0 = vector![0.02, -0.05, 0.1];
    let solver = Dopri5::new(Options::default().rtol(1e-11).atol(1e-12).max_step(0.01)).unwrap();
    let sol = solver.solve_lagrangian(&l, 0.0, &q0, &qd0, 5.0).unwrap();
    let e0 = l.energy(0.0, &q0, &qd0);
    // The oscillation energy: the kinetic energy it starts with plus the elastic energy of the
    // perturbation (the total T + U includes the large, constant gravity and preload terms).
    let scale = e0.total - l.potential_energy(0.0, &l.static_state().q);
    assert!(scale > 100.0, "scale {scale}");
    let mut drift: f64 = 0.0;
    let mut kinetic_max: f64 = 0.0;
    for i in 0..sol.t.len() {
        let e = l.energy(sol.t[i], &sol.q(i), &sol.qd(i));
        drift = drift.max((e.total - e0.total).abs());
        kinetic_max = kinetic_max.max(e.kinetic);
        // Scleronomic with T quadratic in q̇: Jacobi's h equals T + U.
        assert!((e.jacobi - e.total).abs() < 1e-9 * e.total.abs());
    }
    assert!(kinetic_max > 0.5 * scale, "the motion exchanges energy");
    eprintln!("energy drift {drift:e} J of {scale} J");
    assert!(drift < 1e-8 * scale, "drift {drift:e} J of {scale} J");
}

/// Σ mᵢ v_yᵢ over all bodies, from the same body positions (first-order pass).
fn momentum_y(l: &BoomLift, q: &SVector<f64, 3>, qd: &SVector<f64, 3>) -> f64 {
    use lagrangian::kinematics::{coordinate_motion, Kinematics};
    let mo = coordinate_motion(l, 0.0, q, qd, &SVector::zeros());
    let w = l.weights();
    (0..BODIES)
        .map(|b| w[3 * b + 1] * mo.velocity[3 * b + 1])
        .sum()
}

#[test]
fn lifting_scenario_reproduces_the_papers_shape() {
    use lagrangian::models::boom_lift::scenario::{run, RunOptions};
    let l = lift(); // the compliant column (BoomLift), from a flow step
    let r = run(&l, &RunOptions::default()).unwrap();
    let s = r.summary;
    assert_eq!(r.samples.len(), 1501);
    // Plateau at the paper's 0.25 m/s (the base-pin height is calibrated to it).
    assert!(
        (s.platform_vy_plateau - 0.25).abs() < 0.0025,
        "{}",
        s.platform_vy_plateau
    );
    // The compliant column (this test's model) started by the flow's step: oscillations
    // largest at the start, small ones after the stop.
    assert!(s.start_oscillation > 10.0 * s.stop_oscillation);
    assert!(
        s.stop_oscillation > 1e-4,
        "the stop excites the boom: {}",
        s.stop_oscillation
    );
    // The stroke is the closed-form ∫q dt / A_c = 0.585 m, less the change of the oil
    // column's compression (the cylinder force changes by some 10 kN, k_h = 3.3·10⁷ N/m).
    assert!(
        (s.cylinder_stroke - 0.585).abs() < 1e-3,
        "{}",
        s.cylinder_stroke
    );
    // Static reactions sum exactly to the weight; the front wheels carry more.
    assert!((s.reaction_sum_static - s.total_weight).abs() < 1e-9 * s.total_weight);
    assert!(s.front_fy_static > s.rear_fy_static && s.front_fy_max > s.rear_fy_max);
    // At every sample: ΣF_y = W + Σ m a_y, and Newton–Euler holds for each coordinate.
    let w = l.total_weight();
    for x in &r.samples {
        let sum = x.front_wheels.fy + x.rear_wheels.fy;
        assert!(
            (sum - w - x.inertial_force[1]).abs() < 1e-9 * w,
            "t = {}",
            x.t
        );
        for res in x.newton_euler_residual {
            assert!(
                res.abs() < 1e-9,
                "t = {}: {:?}",
                x.t,
                x.newton_euler_residual
            );
        }
    }
    assert!(s.reaction_balance_residual_max < 1e-12 && s.newton_euler_residual_max < 1e-9);
    // And Σ m a_y itself against the rate of the total momentum along the computed motion.
    let (q0, qd0) = (l.static_state().q, SVector::zeros());
    use lagrangian::integrate::{Dopri5, Options, Problem, SecondOrder, Solver};
    let d = 1e-3;
    let times = [0.05, 0.1, 0.2, 2.0, 12.05, 14.2];
    let grid: Vec<f64> = times.iter().flat_map(|&t| [t - d, t, t + d]).collect();
    let problem = Problem::new(0.0, SecondOrder::<BoomLift, 3>::state(&q0, &qd0), 15.0)
        .unwrap()
        .with_stop_times(&l.stop_times())
        .unwrap()
        .with_output_times(&grid)
        .unwrap();
    let sol = Dopri5::new(Options::default().rtol(1e-11).atol(1e-12).max_step(0.005))
        .unwrap()
        .solve(&SecondOrder::new(&l), &problem)
        .unwrap();
    let mut largest: f64 = 0.0;
    for k in 0..times.len() {
        let (a, b, c) = (3 * k, 3 * k + 1, 3 * k + 2);
        let rate = (momentum_y(&l, &sol.q(c), &sol.qd(c)) - momentum_y(&l, &sol.q(a), &sol.qd(a)))
            / (2.0 * d);
        let x = l.sample(sol.t[b], &sol.q(b), &sol.qd(b)).unwrap();
        largest = largest.max(x.inertial_force[1].abs());
        eprintln!(
            "t = {:.3}: Σ m a_y = {:.3} N, dP_y/dt = {:.3} N",
            sol.t[b], x.inertial_force[1], rate
        );
        assert!(
            (rate - x.inertial_force[1]).abs() < 3.0, // measured ≤ 2.3 N (≤ 1.3 N with SD1 axial)
            "t = {}: dP/dt = {rate} N, Σ m a_y = {} N",
            sol.t[b],
            x.inertial_force[1]
        );
    }
    assert!(
        largest > 5e3,
        "the check sees real inertial forces: {largest}"
    );
}

#[cfg(feature = "io")]
#[test]
fn parameters_round_trip_through_toml_and_bad_files_are_named() {
    let p = BoomLiftParams::jlg_660sj();
    let text = p.to_toml().unwrap();
    assert_eq!(BoomLiftParams::from_toml(&text, "x.toml").unwrap(), p);
    let unknown = text.replace("gravity =", "gravityy =");
    match BoomLiftParams::from_toml(&unknown, "x.toml") {
        Err(Error::ParameterFile { location, message }) => {
            assert_eq!(location, "x.toml");
            assert!(message.contains("gravityy"), "{message}");
        }
        other => panic!("expected ParameterFile, got {other:?}"),
    }
    let negative = text.replace("area = 0.02", "area = -0.02");
    assert!(negative != text);
    match BoomLiftParams::from_toml(&negative, "x.toml") {
        Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "cylinder.area"),
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

/// The example as CI runs it: `cargo test` builds the examples before it runs the tests, so the
/// binary sits next to this test's directory.
#[cfg(all(feature = "io", feature = "plot"))]
#[test]
fn example_runs_and_writes_its_outputs() {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().and_then(|d| d.parent()).unwrap();
    let bin = dir
        .join("examples")
        .join(format!("boom_lift{}", std::env::consts::EXE_SUFFIX));
    assert!(
        bin.exists(),
        "{} not built: run the whole `cargo test`, which builds the examples",
        bin.display()
    );
    let out = std::env::temp_dir().join(format!("boom_lift_test_{}", std::process::id()));
    let status = std::process::Command::new(&bin)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "platform_vy_plateau_m_s",
        "oscillation_decay_time_s",
        "reaction_sum_static_N",
        "total_weight_N",
        "front_Fy_max_N",
        "rear_Fy_max_N",
        "front_Tz_max_Nm",
        "front_Tz_mean_Nm",
    ] {
        assert!(json[key].is_number(), "summary.json lacks {key}");
    }
    // The run's metadata: this crate's version, the solver and its tolerances, the parameters.
    let meta = &json["metadata"];
    assert_eq!(meta["crate_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(meta["solver"]["rtol"], 1e-9);
    assert!(meta["parameters"]["load"]["mass"].is_number(), "{meta}");
    let csv = std::fs::read_to_string(out.join("boom_lift.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1502);
    // The header names every column with its unit, the coordinates by what they are, and has
    // as many cells as every row.
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(
        header[..4],
        [
            "t [s]",
            "q1_theta_boom_luffing [rad]",
            "q2_u_telescope [m]",
            "q3_phi_platform_tilt [rad]"
        ]
    );
    assert!(header.iter().all(|h| h.ends_with(']')), "{header:?}");
    assert!(csv
        .lines()
        .skip(1)
        .all(|l| l.split(',').count() == header.len()));
    assert!(out.join("fig20_platform_vy.svg").exists());
    // --write-params then --params reproduces the defaults.
    let file = out.join("p.toml");
    assert!(std::process::Command::new(&bin)
        .arg("--write-params")
        .arg(&file)
        .status()
        .unwrap()
        .success());
    let text = std::fs::read_to_string(&file).unwrap();
    assert_eq!(
        BoomLiftParams::from_toml(&text, "p.toml").unwrap(),
        BoomLiftParams::jlg_660sj()
    );
    let bad = std::process::Command::new(&bin)
        .arg("--params")
        .arg(out.join("missing.toml"))
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("missing.toml"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn telescope_mode_matches_its_closed_form() {
    // SD1 read as axial: at θ = 0 its mode barely couples to luffing, f ≈ √(k/m)/2π and
    // ζ ≈ d/(2√(k m)) with m the mass carried on T2 (telescope, jib head, cabin, load).
    let mut p = BoomLiftParams::jlg_660sj();
    p.telescope.sd1_axis = Sd1Axis::Axial;
    p.telescope.sd1_mass = Sd1Mass::TelescopeAndTip;
    let l = BoomLift::new(p).unwrap();
    let p = l.params();
    let m = p.telescope.mass + p.jib_head.mass + p.cabin.mass + p.load.mass;
    let (k, d) = (p.telescope.stiffness, p.telescope.damping);
    let modes = l.modes().unwrap();
    let f = (k / m).sqrt() / (2.0 * std::f64::consts::PI);
    let zeta = d / (2.0 * (k * m).sqrt());
    assert!(
        (modes.frequency_hz[0] - f).abs() < 0.01 * f,
        "{:?} vs {f}",
        modes
    );
    assert!((modes.damping_ratio[0] - zeta).abs() < 0.01 * zeta);
    // The stiffness matrix is the Hessian of U: compare with differences of the AD gradient.
    let q = l.static_state().q;
    let kk = l.stiffness_matrix(0.0, &q);
    for j in 0..3 {
        let h = 1e-6;
        let (mut qp, mut qm) = (q, q);
        qp[j] += h;
        qm[j] -= h;
        let col = (l.potential_gradient(0.0, &qp) - l.potential_gradient(0.0, &qm)) / (2.0 * h);
        assert!((col - kk.column(j)).norm() < 1e-5 * kk.norm(), "column {j}");
    }
}

#[test]
fn rk4_and_dormand_prince_agree_on_the_scenario() {
    use lagrangian::integrate::{Dopri5, Options, Problem, Rk4, SecondOrder, Solver};
    let l = lift();
    let (q0, qd0) = (l.static_state().q, SVector::zeros());
    let grid: Vec<f64> = (0..=30).map(|i| i as f64 * 0.5).collect();
    let problem = Problem::new(0.0, SecondOrder::<BoomLift, 3>::state(&q0, &qd0), 15.0)
        .unwrap()
        .with_stop_times(&l.stop_times())
        .unwrap()
        .with_output_times(&grid)
        .unwrap();
    let a = Dopri5::new(Options::default().rtol(1e-10).atol(1e-11).max_step(0.01))
        .unwrap()
        .solve(&SecondOrder::new(&l), &problem)
        .unwrap();
    let b = Rk4::new(1e-3)
        .unwrap()
        .solve(&SecondOrder::new(&l), &problem)
        .unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..grid.len() {
        // Platform speed from both; RK4's error at h = 1 ms on the 5.8 Hz mode is ~(ωh)⁴/120.
        let va = l
            .sample(a.t[i], &a.q(i), &a.qd(i))
            .unwrap()
            .platform_velocity[1];
        let vb = l
            .sample(b.t[i], &b.q(i), &b.qd(i))
            .unwrap()
            .platform_velocity[1];
        worst = worst.max((va - vb).abs());
    }
    eprintln!("RK4 (1 ms) vs Dopri5: largest difference of v_y {worst:e} m/s");
    assert!(worst < 1e-7, "largest difference of v_y {worst:e} m/s");
}

#[test]
fn nan_time_gives_nan_not_a_panic() {
    let l = lift();
    assert!(l.commanded_length(f64::NAN).is_nan());
    assert!(l.commanded_velocity(f64::NAN).is_nan());
    let q = l.static_state().q;
    assert!(l.sample(f64::NAN, &q, &SVector::zeros()).is_err());
}
