//! The boom lift with an ideal cylinder (prescribed stroke, issue 19 item 1), SD1's two readings
//! (item 2), the joint forces in the boom frame (item 3) and the generated comparison tables of
//! docs/models/boom-lift.md (item 8).

use lagrangian::integrate::{Dopri5, Options, Problem, SecondOrder, Solver};
use lagrangian::models::boom_lift::scenario::{self, RunOptions};
use lagrangian::models::boom_lift::{
    BoomLift, BoomLiftParams, PrescribedBoomLift, PrescribedStart, Sd1Axis, Sd1Mass,
};
use lagrangian::{Dynamics, Lagrangian};
use nalgebra::SVector;

fn defaults() -> BoomLiftParams {
    BoomLiftParams::jlg_660sj()
}

#[test]
fn prescribed_angle_follows_eq_9_with_exact_derivatives() {
    let l = PrescribedBoomLift::new(defaults()).unwrap();
    let a = l.params().cylinder.area;
    for t in [0.0, 3.0, 11.9, 12.7, 13.5, 14.5] {
        let [th, thd, thdd] = l.luffing(t);
        let (s, ds) = l.column_model().cylinder_length(th);
        // s(θ(t)) is the stroke of eq. (9), closed form: 0.045 m/s to 12 s, ramped down to 14 s.
        let stroke = if t <= 12.0 {
            0.045 * t
        } else if t <= 14.0 {
            let tau = t - 12.0;
            0.54 + 0.045 * tau - 0.5 * 0.0225 * tau * tau
        } else {
            0.585
        };
        assert!(
            (s - l.static_state_length() - stroke).abs() < 1e-12,
            "t = {t}"
        );
        // θ̇ = ṡ/s'(θ) with ṡ = q/A_c.
        let sdot = l_flow(&l, t) / a;
        assert!(
            (thd - sdot / ds).abs() < 1e-12 * thd.abs().max(1e-3),
            "t = {t}"
        );
        // θ̈ against central differences of θ̇ (away from the flow's kinks).
        let h = 1e-5;
        let fd = (l.luffing(t + h)[1] - l.luffing(t - h)[1]) / (2.0 * h);
        assert!((thdd - fd).abs() < 1e-7, "t = {t}: {thdd} vs {fd}");
    }
}

/// The flow at t from the parameters' breakpoints (piecewise linear, written out).
fn l_flow(l: &PrescribedBoomLift, t: f64) -> f64 {
    let f = &l.params().scenario.flow;
    if t <= f[0][0] {
        return f[0][1];
    }
    for w in f.windows(2) {
        if t <= w[1][0] {
            return w[0][1] + (w[1][1] - w[0][1]) * (t - w[0][0]) / (w[1][0] - w[0][0]);
        }
    }
    f[f.len() - 1][1]
}

trait StaticLength {
    fn static_state_length(&self) -> f64;
}
impl StaticLength for PrescribedBoomLift {
    fn static_state_length(&self) -> f64 {
        self.column_model().static_state().cylinder_length
    }
}

#[test]
fn cylinder_force_at_rest_is_the_static_oil_force() {
    // With the valve closed the prescribed model holds the boom at θ₀; the reaction of the
    // prescribed coordinate (from θ's Lagrange equation) must be the oil force that the
    // compliant model's static solution (∂U/∂q = 0 with the oil column) needs.
    for reading in [
        (Sd1Axis::Lifting, Sd1Mass::Tip),
        (Sd1Axis::Axial, Sd1Mass::TelescopeAndTip),
    ] {
        let mut p = defaults();
        p.telescope.sd1_axis = reading.0;
        p.telescope.sd1_mass = reading.1;
        p.scenario.flow = vec![[0.0, 0.0]];
        p.scenario.boom_angle_start = 0.2;
        let l = PrescribedBoomLift::new(p).unwrap();
        let (q, qd) = l.initial_state();
        assert!(l.accelerations(0.0, &q, &qd).unwrap().norm() < 1e-10);
        let x = l.sample(0.0, &q, &qd).unwrap();
        let f = l.column_model().static_state().cylinder_force;
        assert!(
            (x.cylinder.force - f).abs() < 1e-9 * f,
            "{reading:?}: {} vs {f}",
            x.cylinder.force
        );
        assert!(x.newton_euler_residual.iter().all(|r| r.abs() < 1e-12));
    }
}

/// Integrates a model from `(q0, qd0)` to `t1` with tight tolerances.
fn state_at<L: Lagrangian<N>, const N: usize>(
    l: &L,
    q0: SVector<f64, N>,
    qd0: SVector<f64, N>,
    stops: &[f64],
    t1: f64,
) -> (SVector<f64, N>, SVector<f64, N>) {
    let problem = Problem::new(0.0, SecondOrder::<L, N>::state(&q0, &qd0), t1)
        .unwrap()
        .with_stop_times(stops)
        .unwrap();
    let sol = Dopri5::new(
        Options::default()
            .rtol(1e-11)
            .atol(1e-12)
            .max_steps(2_000_000),
    )
    .unwrap()
    .solve(&SecondOrder::new(l), &problem)
    .unwrap();
    let n = sol.t.len() - 1;
    (sol.q(n), sol.qd(n))
}

#[test]
fn stiff_oil_column_converges_to_the_ideal_cylinder() {
    // The flow ramped in over 0.5 s, so that both models start at rest consistently; the
    // compliant column with k_h × 10² and × 10⁴ and a column damping c_h = 10⁻³ s · k_h (so
    // that its own transient has died by t = 2 s). Its θ, u, φ and cylinder force must approach
    // the ideal cylinder's as 1/k_h.
    let mut p = defaults();
    p.scenario.flow = scenario::ramped_in(&p.scenario.flow, 0.5);
    p.scenario.start = PrescribedStart::SprungMassAtRest;
    let ideal = PrescribedBoomLift::new(p.clone()).unwrap();
    let t1 = 2.0;
    let (q0, qd0) = ideal.initial_state();
    assert_eq!(
        qd0,
        SVector::<f64, 2>::zeros(),
        "zero flow at t = 0: nothing moves"
    );
    let (qi, qdi) = state_at(&ideal, q0, qd0, &[0.5], t1);
    let xi = ideal.sample(t1, &qi, &qdi).unwrap();
    let mut errors = Vec::new();
    for factor in [1e2, 1e4] {
        let mut pc = p.clone();
        pc.cylinder.bulk_modulus *= factor;
        pc.cylinder.damping = 1e-3 * pc.oil_column_stiffness();
        let c = BoomLift::new(pc).unwrap();
        let st = c.static_state();
        let (qc, qdc) = state_at(&c, st.q, SVector::zeros(), &[0.5], t1);
        let xc = c.sample(t1, &qc, &qdc).unwrap();
        let e = [
            (xc.q[0] - xi.q[0]).abs() / xi.q[0].abs(),
            (xc.q[1] - xi.q[1]).abs() / xi.q[1].abs(),
            (xc.platform_velocity[1] - xi.platform_velocity[1]).abs()
                / xi.platform_velocity[1].abs(),
            (xc.cylinder.force - xi.cylinder.force).abs() / xi.cylinder.force,
        ];
        eprintln!("k_h × {factor:e}: relative differences (θ, u, v_y, F) = {e:?}");
        errors.push(e);
    }
    for k in 0..4 {
        assert!(errors[1][k] < 1e-4, "{errors:?}");
        // 1/k_h: a hundredfold stiffer column, (about) a hundredfold smaller difference.
        assert!(errors[0][k] > 30.0 * errors[1][k], "{errors:?}");
    }
}

#[test]
fn lifting_sd1_mode_is_the_basket_on_its_spring() {
    // With the platform held stiffly level, the bodies on SD1 (jib head, cabin, load) translate
    // normal to the boom on k: f = √(k/m)/2π, ζ = d/(2√(km)), the boom held by the ideal
    // cylinder (valve closed).
    let mut p = defaults();
    p.scenario.flow = vec![[0.0, 0.0]];
    p.levelling.stiffness = 1e10;
    let l = PrescribedBoomLift::new(p.clone()).unwrap();
    let (q0, _) = l.initial_state();
    let lin = lagrangian::linear::linearize(&l, 0.0, &q0, &SVector::zeros()).unwrap();
    let modes = lin.undamped_modes().unwrap();
    let m = p.jib_head.mass + p.cabin.mass + p.load.mass;
    let (k, d) = (p.telescope.stiffness, p.telescope.damping);
    let f = (k / m).sqrt() / (2.0 * std::f64::consts::PI);
    let zeta = d / (2.0 * (k * m).sqrt());
    let sd1 = &modes.modes[0];
    assert!(
        (sd1.frequency_hz - f).abs() < 1e-4 * f,
        "{} vs {f}",
        sd1.frequency_hz
    );
    assert!((sd1.modal_damping_ratio - zeta).abs() < 1e-3 * zeta);
}

#[test]
fn ideal_cylinder_scenario_balances_and_starts_consistently() {
    let p = defaults();
    let l = PrescribedBoomLift::new(p.clone()).unwrap();
    let r = scenario::run_prescribed(&l, &RunOptions::default()).unwrap();
    let s = &r.summary;
    // eq. (9) is imposed: the stroke is 50·∫y dt = 0.585 m.
    assert!(
        (s.cylinder_stroke - 0.585).abs() < 1e-9,
        "{}",
        s.cylinder_stroke
    );
    let w = l.column_model().total_weight();
    for x in &r.samples {
        assert!((x.front_clamp.fy - w - x.inertial_force[1]).abs() < 1e-9 * w);
        assert!(
            x.newton_euler_residual.iter().all(|v| v.abs() < 1e-9),
            "t = {}: {:?}",
            x.t,
            x.newton_euler_residual
        );
        // The boom frame is a rotation of the global one.
        let g = x.boom_root;
        let b = x.boom_root_local;
        assert!(
            ((g.fx * g.fx + g.fy * g.fy).sqrt() - (b.fx * b.fx + b.fy * b.fy).sqrt()).abs() < 1e-6
        );
        let th = x.q[0];
        assert!((b.fx - (g.fx * th.cos() + g.fy * th.sin())).abs() < 1e-9 * g.fy.abs());
    }
    // At t = 0 the boom turns at the commanded speed; the basket is at rest (its velocity has
    // no component along SD1) and the platform does not turn.
    let x0 = &r.samples[0];
    let [_, thd0, _] = l.luffing(0.0);
    assert!((x0.boom_angular_velocity - thd0).abs() < 1e-15 && thd0 > 0.0);
    assert!(
        x0.platform_velocity[1].abs() < 1e-3 * 0.25,
        "{:?}",
        x0.platform_velocity
    );
    // The boom's axial force grows as θ turns the weights into the boom axis (Fig. 12:
    // "F_x increasing until t = 12 s"): along e, the weight's component is W_boom·sin θ.
    assert!(s.boom_axial_force_12s > s.boom_axial_force_4s + 1e3);
    // … while the global F_x stays small (Σ m ẍ).
    assert!(s.boom_global_fx_12s.abs() < 100.0 && s.boom_global_fx_4s.abs() < 100.0);
}

#[test]
fn axial_sd1_cannot_give_the_papers_start_with_an_ideal_cylinder() {
    // The evidence for the default reading, as a property rather than a number: with SD1 axial
    // the lifting motion at θ ≈ 0 is perpendicular to it and the ideal cylinder leaves no other
    // compliance, so the start hardly moves the support forces; the lifting reading does.
    let run = |axis, on| {
        let mut p = defaults();
        p.telescope.sd1_axis = axis;
        p.telescope.sd1_mass = on;
        scenario::run_configured(&p, &RunOptions::default())
            .map_err(|f| f.error)
            .unwrap()
            .summary
    };
    let axial = run(Sd1Axis::Axial, Sd1Mass::TelescopeAndTip);
    let lifting = run(Sd1Axis::Lifting, Sd1Mass::Tip);
    assert!(axial.total_fy_start_amplitude < 0.01 * lifting.total_fy_start_amplitude);
    // The lifting reading's start: the basket (m = 954 kg) starts at rest under a boom tip
    // already at v ≈ 0.25 m/s, so SD1 swings with a velocity amplitude v, and Σ m ÿ with
    // amplitude ≈ m·ω·v (ω = √(k/m)), less the damping's decay over the first half period.
    let p = defaults();
    let m = p.jib_head.mass + p.cabin.mass + p.load.mass;
    let omega = (p.telescope.stiffness / m).sqrt();
    let undamped = m * omega * 0.25;
    let zeta = p.telescope.damping / (2.0 * (p.telescope.stiffness * m).sqrt());
    let damped = undamped * (-zeta * std::f64::consts::PI / 2.0).exp();
    eprintln!(
        "ΔF start: {} N; SDOF bound {undamped} N, with the first quarter period's decay {damped} N",
        lifting.total_fy_start_amplitude
    );
    assert!(lifting.total_fy_start_amplitude < undamped);
    assert!(lifting.total_fy_start_amplitude > 0.6 * damped);
}

/// The block of docs/models/boom-lift.md between the markers.
fn doc_block() -> String {
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/models/boom-lift.md"
    ))
    .unwrap();
    let begin =
        "<!-- BEGIN GENERATED by `cargo run --release --example boom_lift` (comparison.md) -->\n";
    let end = "<!-- END GENERATED -->";
    let i = doc.find(begin).expect("begin marker") + begin.len();
    let j = doc[i..].find(end).expect("end marker") + i;
    doc[i..j].to_string()
}

#[test]
fn docs_comparison_tables_are_what_the_example_prints() {
    let p = defaults();
    let opts = RunOptions::default();
    let run = scenario::run_configured(&p, &opts)
        .map_err(|f| f.error)
        .unwrap();
    let generated = scenario::comparison_document(&p, &run.summary, &opts).unwrap();
    let doc = doc_block();
    assert_eq!(
        doc.trim_end(),
        generated.trim_end(),
        "docs/models/boom-lift.md §7 is stale: rerun `cargo run --release --example boom_lift` \
         and paste target/boom_lift/comparison.md between the markers"
    );
    // Every row carries its paper value, ours, a difference and a reason.
    for line in generated
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| quantity"))
    {
        assert!(line.matches('|').count() >= 6, "{line}");
    }
}
