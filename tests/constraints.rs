//! Holonomic constraints with Lagrange multipliers (`lagrangian::constraints`) against closed
//! forms and minimal-coordinate forms: the Cartesian pendulum against its angle form (q̈, and
//! λ as the rod tension), the Cartesian double pendulum against the explicit closed-form
//! accelerations of myPhysicsLab and against the minimal form integrated for 10 s, a
//! slider–crank against its closed-form kinematics (λ as the connecting-rod force), a Grashof
//! four-bar against Freudenstein's equation and energy conservation over 100 s, a bead on a
//! rotating hoop (rheonomic) against its closed form and the closed-form power of the hoop's
//! constraint force; the drift of φ and φ̇ over 1000 periods under Rk4, Dopri5 and Rodas4;
//! restarts, output times, singular and redundant constraints.

#[path = "support/loops.rs"]
mod loops;

use lagrangian::constraints::{
    accelerations, consistent_state, constraint_terms, project, simulate, Constrained,
    HolonomicConstraints,
};
use lagrangian::integrate::{
    Direction, Dopri5, LagrangianEvent, LagrangianProblem, Options, Resume, Rk4, Rodas4, Solver,
};
use lagrangian::{Dynamics, Error, Lagrangian};
use loops::*;
use nalgebra::{vector, SMatrix, SVector};

/// A small deterministic generator (64-bit LCG), uniform on [lo, hi).
struct Lcg(u64);
impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn columns<const N: usize>(x: &SMatrix<f64, N, 2>) -> (SVector<f64, N>, SVector<f64, N>) {
    (x.column(0).into_owned(), x.column(1).into_owned())
}

#[test]
fn pendulum_matches_angle_form_and_rod_tension() {
    let p = CartesianPendulum {
        m: 2.0,
        l: 1.5,
        g: 9.81,
    };
    let mut rng = Lcg(1);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let th = rng.uniform(-3.0, 3.0);
        let thd = rng.uniform(-4.0, 4.0);
        let (s, c) = th.sin_cos();
        let q = vector![p.l * s, -p.l * c];
        let v = vector![p.l * c * thd, p.l * s * thd];
        let a = accelerations(&p, 0.0, &q, &v).unwrap();
        // Angle form: θ̈ = −(g/l) sin θ; ẍ = l(cos θ θ̈ − sin θ θ̇²), ÿ = l(sin θ θ̈ + cos θ θ̇²).
        let thdd = -p.g / p.l * th.sin();
        let expect = vector![
            p.l * (c * thdd - s * thd * thd),
            p.l * (s * thdd + c * thd * thd)
        ];
        let scale = p.g + p.l * thd * thd;
        worst = worst.max((a.qdd - expect).amax() / scale);
        // Rod tension T = m (g cos θ + l θ̇²); the force on the mass is −λ (x, y) = −T (x, y)/l.
        let tension = p.m * (p.g * c + p.l * thd * thd);
        worst = worst.max((a.lambda[0] * p.l - tension).abs() / (p.m * scale));
        // Scleronomic: the constraint forces do no work on the manifold.
        assert!(a.constraint_power.abs() <= 1e-12 * p.m * scale * p.l * thd.abs().max(1.0));
    }
    eprintln!("pendulum: worst relative error of q̈ and tension {worst:e}");
    assert!(worst < 1e-13, "{worst:e}");
}

/// θ̈ of the double pendulum in absolute angles, in myPhysicsLab's explicit closed form.
fn double_pendulum_closed_form(p: &DoublePendulum, th: [f64; 2], w: [f64; 2]) -> [f64; 2] {
    let (m1, m2, l1, l2, g) = (p.m1, p.m2, p.l1, p.l2, p.g);
    let d = th[0] - th[1];
    let den = 2.0 * m1 + m2 - m2 * (2.0 * d).cos();
    let a1 = (-g * (2.0 * m1 + m2) * th[0].sin()
        - m2 * g * (th[0] - 2.0 * th[1]).sin()
        - 2.0 * d.sin() * m2 * (w[1] * w[1] * l2 + w[0] * w[0] * l1 * d.cos()))
        / (l1 * den);
    let a2 = 2.0
        * d.sin()
        * (w[0] * w[0] * l1 * (m1 + m2)
            + g * (m1 + m2) * th[0].cos()
            + w[1] * w[1] * l2 * m2 * d.cos())
        / (l2 * den);
    [a1, a2]
}

/// Cartesian state of the double pendulum from its angles and rates.
fn cartesian(
    p: &CartesianDoublePendulum,
    th: [f64; 2],
    w: [f64; 2],
) -> (SVector<f64, 4>, SVector<f64, 4>) {
    let (s1, c1) = th[0].sin_cos();
    let (s2, c2) = th[1].sin_cos();
    let q = vector![
        p.l1 * s1,
        -p.l1 * c1,
        p.l1 * s1 + p.l2 * s2,
        -p.l1 * c1 - p.l2 * c2
    ];
    let v = vector![
        p.l1 * c1 * w[0],
        p.l1 * s1 * w[0],
        p.l1 * c1 * w[0] + p.l2 * c2 * w[1],
        p.l1 * s1 * w[0] + p.l2 * s2 * w[1]
    ];
    (q, v)
}

fn double_pair() -> (CartesianDoublePendulum, DoublePendulum) {
    let (m1, m2, l1, l2, g) = (1.0, 0.7, 1.2, 0.9, 9.81);
    (
        CartesianDoublePendulum { m1, m2, l1, l2, g },
        DoublePendulum { m1, m2, l1, l2, g },
    )
}

#[test]
fn double_pendulum_accelerations_match_closed_form() {
    let (cart, minimal) = double_pair();
    let mut rng = Lcg(2);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let th = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let w = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let (q, v) = cartesian(&cart, th, w);
        let a = accelerations(&cart, 0.0, &q, &v).unwrap();
        let al = double_pendulum_closed_form(&minimal, th, w);
        let (s1, c1) = th[0].sin_cos();
        let (s2, c2) = th[1].sin_cos();
        let x1 = [
            cart.l1 * (c1 * al[0] - s1 * w[0] * w[0]),
            cart.l1 * (s1 * al[0] + c1 * w[0] * w[0]),
        ];
        let expect = vector![
            x1[0],
            x1[1],
            x1[0] + cart.l2 * (c2 * al[1] - s2 * w[1] * w[1]),
            x1[1] + cart.l2 * (s2 * al[1] + c2 * w[1] * w[1])
        ];
        let scale = a.qdd.amax().max(cart.g);
        worst = worst.max((a.qdd - expect).amax() / scale);
    }
    eprintln!("double pendulum: worst relative error of q̈ {worst:e}");
    assert!(worst < 1e-12, "{worst:e}");
}

#[test]
fn double_pendulum_states_after_ten_seconds_match_minimal_form() {
    let (cart, minimal) = double_pair();
    let (th0, w0) = ([0.9, -0.4], [0.3, 1.1]);
    let (q0, v0) = cartesian(&cart, th0, w0);
    let solver = Dopri5::new(Options::default().rtol(1e-13).atol(1e-13)).unwrap();
    let lp = LagrangianProblem::new(0.0, q0, v0, 10.0).unwrap();
    let sol = simulate(&solver, &cart, &lp).unwrap();
    let (q, v) = columns(&sol.final_state().unwrap());
    let reference = solver
        .solve_lagrangian(
            &minimal,
            0.0,
            &vector![th0[0], th0[1]],
            &vector![w0[0], w0[1]],
            10.0,
        )
        .unwrap();
    let (th, w) = columns(&reference.final_state().unwrap());
    let (qe, ve) = cartesian(&cart, [th[0], th[1]], [w[0], w[1]]);
    let dq = (q - qe).amax() / (cart.l1 + cart.l2);
    let dv = (v - ve).amax() / ve.amax();
    eprintln!("double pendulum after 10 s: position error {dq:e} (of l1 + l2), velocity {dv:e}");
    assert!(dq < 1e-9 && dv < 1e-9, "{dq:e} {dv:e}");
}

#[test]
fn slider_crank_kinematics_and_rod_force_match_closed_form() {
    let sc = SliderCrank {
        r: 0.1,
        l: 0.35,
        j: 0.02,
        m: 1.5,
        torque: 3.0,
        force: -40.0,
    };
    let mut rng = Lcg(3);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let th = rng.uniform(-3.1, 3.1);
        let thd = rng.uniform(-50.0, 50.0);
        let (f, f1, f2) = sc.kinematics(th);
        // The consistent state from a rough guess of x, with θ, θ̇ independent.
        let (q, v) =
            consistent_state(&sc, 0.0, &vector![th, f + 0.02], &vector![thd, 0.0], &[0]).unwrap();
        worst = worst.max((q[1] - f).abs() / sc.l);
        worst = worst.max((v[1] - f1 * thd).abs() / (sc.r * thd.abs()).max(1e-3));
        let a = accelerations(&sc, 0.0, &q, &v).unwrap();
        // The reduced equation (J + m f'²) θ̈ + m f' f'' θ̇² = τ + P f'.
        let thdd =
            (sc.torque + sc.force * f1 - sc.m * f1 * f2 * thd * thd) / (sc.j + sc.m * f1 * f1);
        let xdd = f2 * thd * thd + f1 * thdd;
        // The slider: m ẍ = P + F_rod (r cos θ − x)/l, F_rod the rod's tension.
        let rod_force = (sc.m * xdd - sc.force) * sc.l / (sc.r * th.cos() - f);
        let scale_a = xdd.abs().max(thdd.abs() * sc.r).max(1.0);
        worst = worst.max((a.qdd[0] - thdd).abs() * sc.r / scale_a);
        worst = worst.max((a.qdd[1] - xdd).abs() / scale_a);
        worst =
            worst.max((a.lambda[0] * sc.l - rod_force).abs() / rod_force.abs().max(sc.force.abs()));
    }
    eprintln!("slider-crank: worst relative error {worst:e}");
    assert!(worst < 1e-11, "{worst:e}");
}

fn four_bar_start(fb: &FourBar, th2: f64, w2: f64) -> (SVector<f64, 3>, SVector<f64, 3>) {
    consistent_state(
        fb,
        0.0,
        &vector![th2, 0.3, 1.5],
        &vector![w2, 0.0, 0.0],
        &[0],
    )
    .unwrap()
}

#[test]
fn four_bar_satisfies_freudenstein_and_conserves_energy_over_100_s() {
    let fb = FourBar::grashof();
    let (q0, v0) = four_bar_start(&fb, 0.3, 6.0);
    let (th3, th4) = fb.position(0.3);
    assert!(
        (q0[1] - th3).abs() < 1e-13 && (q0[2] - th4).abs() < 1e-13,
        "{q0}"
    );
    let solver = Dopri5::new(Options::default().rtol(1e-12).atol(1e-12)).unwrap();
    let lp = LagrangianProblem::new(0.0, q0, v0, 100.0).unwrap();
    let sol = simulate(&solver, &fb, &lp).unwrap();
    let e0 = fb.energy(0.0, &q0, &v0);
    let scale = e0.kinetic.abs() + e0.potential.abs();
    let (mut de, mut fr, mut turns): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for i in 0..sol.t.len() {
        let (q, v) = columns(&sol.x[i]);
        de = de.max((fb.energy(sol.t[i], &q, &v).total - e0.total).abs() / scale);
        fr = fr.max(fb.freudenstein(q[0], q[2]).abs());
        turns = turns.max((q[0] - q0[0]) / std::f64::consts::TAU);
    }
    eprintln!(
        "four-bar over 100 s ({turns:.0} crank turns, {} steps): energy drift {de:e} of |T| + |U|, Freudenstein residual {fr:e}",
        sol.t.len()
    );
    assert!(turns > 10.0, "the crank should turn: {turns}");
    assert!(de < 1e-9, "{de:e}");
    assert!(fr < 1e-12, "{fr:e}");
}

#[test]
fn hoop_is_rheonomic_with_closed_form_dynamics_and_constraint_power() {
    let hoop = Hoop {
        m: 0.2,
        r: 0.5,
        omega: 6.0,
        g: 9.81,
    };
    let mut rng = Lcg(4);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let t = rng.uniform(0.0, 3.0);
        let th = rng.uniform(-3.0, 3.0);
        let thd = rng.uniform(-5.0, 5.0);
        let (q, v) = hoop.state(t, th, thd);
        let a = accelerations(&hoop, t, &q, &v).unwrap();
        // The component of q̈ along the hoop's tangent e_θ = (cos θ cos Ωt, cos θ sin Ωt,
        // sin θ) is r θ̈ − r Ω² sin θ cos θ (the centripetal part of the rotation), with the
        // closed-form θ̈.
        let (s, c) = th.sin_cos();
        let (sw, cw) = (hoop.omega * t).sin_cos();
        let tangential = c * cw * a.qdd[0] + c * sw * a.qdd[1] + s * a.qdd[2];
        let expect = hoop.r * hoop.theta_dd(th) - hoop.r * hoop.omega.powi(2) * s * c;
        let scale = hoop.g + hoop.r * (thd * thd + hoop.omega.powi(2));
        worst = worst.max((tangential - expect).abs() / scale);
        // The hoop drives the bead: power 2 m r² Ω² sin θ cos θ θ̇ (d/dt of the inertial energy).
        let power = 2.0 * hoop.m * hoop.r.powi(2) * hoop.omega.powi(2) * s * c * thd;
        worst = worst.max((a.constraint_power - power).abs() / (hoop.m * scale * hoop.r * 10.0));
        // The crate's power balance on the wrapped model holds with that power.
        let pb = Constrained::<Hoop, 2>::new(&hoop)
            .power_balance(t, &q, &v)
            .unwrap();
        worst = worst.max(pb.relative_residual().abs());
        worst = worst.max((pb.generalized_force_power - power).abs() / pb.scale);
    }
    eprintln!("hoop: worst relative error {worst:e}");
    assert!(worst < 1e-12, "{worst:e}");
}

#[test]
fn hoop_trajectory_keeps_the_jacobi_integral() {
    let hoop = Hoop {
        m: 0.2,
        r: 0.5,
        omega: 6.0,
        g: 9.81,
    };
    let (q0, v0) = hoop.state(0.0, 0.8, 0.0);
    let jacobi = |th: f64, thd: f64| {
        0.5 * hoop.m * hoop.r.powi(2) * (thd * thd - hoop.omega.powi(2) * th.sin().powi(2))
            - hoop.m * hoop.g * hoop.r * th.cos()
    };
    let solver = Dopri5::new(Options::default().rtol(1e-12).atol(1e-12)).unwrap();
    let grid: Vec<f64> = (0..=200).map(|i| i as f64 * 0.05).collect();
    let lp = LagrangianProblem::new(0.0, q0, v0, 10.0)
        .unwrap()
        .with_output_times(&grid)
        .unwrap();
    let sol = simulate(&solver, &hoop, &lp).unwrap();
    let h0 = jacobi(0.8, 0.0);
    let mut worst: f64 = 0.0;
    for (t, x) in sol.t.iter().zip(&sol.x) {
        let (q, v) = columns(x);
        let th = hoop.theta(*t, &q);
        let (s, c) = th.sin_cos();
        let (sw, cw) = (hoop.omega * t).sin_cos();
        let thd = (c * cw * v[0] + c * sw * v[1] + s * v[2]) / hoop.r;
        worst = worst.max((jacobi(th, thd) - h0).abs() / (hoop.m * hoop.g * hoop.r));
        let terms = constraint_terms(&hoop, *t, &q, &v);
        assert!(terms.value.amax() < 1e-13 * hoop.r * hoop.r && terms.rate.amax() < 1e-12);
    }
    eprintln!("hoop over 10 s: Jacobi integral drift {worst:e} of m g r");
    assert!(worst < 1e-9, "{worst:e}");
}

/// The largest |φ| (relative to the constraint scale) and |φ̇| (relative to scale / period)
/// over the stored samples of a run.
fn drift<C: HolonomicConstraints<N, M>, const N: usize, const M: usize>(
    model: &C,
    sol: &lagrangian::integrate::Solution<N, 2>,
    rate_scale: f64,
) -> (f64, f64) {
    let mut worst = (0.0_f64, 0.0_f64);
    for (t, x) in sol.t.iter().zip(&sol.x) {
        let (q, v) = columns(x);
        let c = constraint_terms(model, *t, &q, &v);
        worst.0 = worst.0.max(c.value.amax() / model.constraint_scale());
        worst.1 = worst.1.max(c.rate.amax() / rate_scale);
    }
    worst
}

/// Runs the pendulum (or, with `four_bar`, the four-bar) for `periods` periods under the three
/// methods, straight through `Solver::simulate` on [`Constrained`] (only the integrators'
/// per-step projection, not the samples' projection of `constraints::simulate`), and returns
/// each method's drift.
fn drift_over(periods: f64) -> Vec<(&'static str, f64, f64, usize)> {
    let p = CartesianPendulum {
        m: 1.0,
        l: 1.0,
        g: 9.81,
    };
    // 60° amplitude: the period is 1.0732 times the small-angle one.
    let th0: f64 = 1.0471975511965976;
    let period = 1.0732 * std::f64::consts::TAU * (p.l / p.g).sqrt();
    let q0 = vector![p.l * th0.sin(), -p.l * th0.cos()];
    let v0 = vector![0.0, 0.0];
    let t_end = periods * period;
    let vmax = (2.0 * p.g * p.l * (1.0 - th0.cos())).sqrt();
    let wrapped = Constrained::<CartesianPendulum, 1>::new(&p);
    let lp = LagrangianProblem::new(0.0, q0, v0, t_end).unwrap();
    let mut out = Vec::new();
    let rk4 = Rk4::new(period / 100.0).unwrap().max_steps(10_000_000);
    let sol = rk4.simulate(&wrapped, &lp).unwrap();
    let (dp, dv) = drift(&p, &sol, p.l * vmax);
    out.push(("Rk4 (h = T/100)", dp, dv, sol.t.len()));
    let dopri = Dopri5::new(
        Options::default()
            .rtol(1e-9)
            .atol(1e-9)
            .max_steps(10_000_000),
    )
    .unwrap();
    let sol = dopri.simulate(&wrapped, &lp).unwrap();
    let (dp, dv) = drift(&p, &sol, p.l * vmax);
    out.push(("Dopri5 (rtol 1e-9)", dp, dv, sol.t.len()));
    let rodas = Rodas4::new(
        Options::default()
            .rtol(1e-7)
            .atol(1e-7)
            .max_steps(10_000_000),
    )
    .unwrap();
    let sol = rodas.simulate(&wrapped, &lp).unwrap();
    let (dp, dv) = drift(&p, &sol, p.l * vmax);
    out.push(("Rodas4 (rtol 1e-7)", dp, dv, sol.t.len()));
    // The period itself, from the last Rodas4 run, is not checked: the drift is.
    out
}

#[test]
fn constraints_hold_over_100_periods_under_every_method() {
    for (name, dp, dv, steps) in drift_over(100.0) {
        eprintln!("100 periods, {name}: |φ| ≤ {dp:e}, |φ̇| ≤ {dv:e} ({steps} samples)");
        assert!(dp <= 1e-10 && dv <= 1e-10, "{name}: {dp:e} {dv:e}");
    }
}

/// The issue's figure: 1000 periods (opt-in: `cargo test --test suite constraints:: -- --ignored`).
#[test]
#[ignore]
fn constraints_hold_over_1000_periods_under_every_method() {
    for (name, dp, dv, steps) in drift_over(1000.0) {
        eprintln!("1000 periods, {name}: |φ| ≤ {dp:e}, |φ̇| ≤ {dv:e} ({steps} samples)");
        assert!(dp <= 1e-10 && dv <= 1e-10, "{name}: {dp:e} {dv:e}");
    }
}

#[test]
fn a_reset_state_is_projected_onto_the_manifold() {
    let p = CartesianPendulum {
        m: 1.0,
        l: 1.0,
        g: 9.81,
    };
    let th0: f64 = 0.5;
    let q0 = vector![th0.sin(), -th0.cos()];
    // At each downward crossing of x = 0 the action kicks the velocity off the manifold
    // (a radial component 0.3 m/s); the restart must put it back.
    let ev = LagrangianEvent::new(|_t, q: &SVector<f64, 2>, _v| q[0])
        .direction(Direction::Falling)
        .on_event(|_t, _q, v| {
            v[1] += 0.3;
            Resume::Continue
        });
    let lp = LagrangianProblem::new(0.0, q0, vector![0.0, 0.0], 5.0)
        .unwrap()
        .with_event(ev);
    let solver = Dopri5::new(Options::default().rtol(1e-10).atol(1e-10)).unwrap();
    let sol = simulate(&solver, &p, &lp).unwrap();
    assert!(sol.restarts.len() >= 2, "{}", sol.restarts.len());
    for r in &sol.restarts {
        let (q, v) = columns(&r.after);
        let c = constraint_terms(&p, r.t, &q, &v);
        assert!(c.value.amax() < 1e-13 && c.rate.amax() < 1e-13, "{:?}", c);
    }
    let (dp, dv) = drift(&p, &sol, 3.0);
    assert!(dp < 1e-13 && dv < 1e-13, "{dp:e} {dv:e}");
}

#[test]
fn output_samples_and_events_lie_on_the_manifold() {
    let fb = FourBar::grashof();
    let (q0, v0) = four_bar_start(&fb, 0.3, 6.0);
    let grid: Vec<f64> = (0..=500).map(|i| i as f64 * 0.01).collect();
    let ev = LagrangianEvent::new(|_t, q: &SVector<f64, 3>, _v| q[0].sin());
    let lp = LagrangianProblem::new(0.0, q0, v0, 5.0)
        .unwrap()
        .with_output_times(&grid)
        .unwrap()
        .with_event(ev);
    let solver = Dopri5::new(Options::default().rtol(1e-8).atol(1e-8)).unwrap();
    let sol = simulate(&solver, &fb, &lp).unwrap();
    assert_eq!(sol.t.len(), grid.len());
    assert!(!sol.events.is_empty());
    let (dp, dv) = drift(&fb, &sol, fb.d);
    for hit in &sol.events {
        let (q, v) = columns(&hit.x);
        let c = constraint_terms(&fb, hit.t, &q, &v);
        assert!(c.value.amax() < 1e-13 * fb.d && c.rate.amax() < 1e-12);
    }
    assert!(dp < 1e-13 && dv < 1e-12, "{dp:e} {dv:e}");
}

#[test]
fn redundant_constraints_are_refused_naming_the_constraint_and_time() {
    let p = RedundantPendulum(CartesianPendulum {
        m: 1.0,
        l: 1.0,
        g: 9.81,
    });
    let err = accelerations(&p, 1.25, &vector![0.6, -0.8], &vector![0.8, 0.6]).unwrap_err();
    match &err {
        Error::SingularConstraints { t, constraint, .. } => {
            assert_eq!((*t, *constraint), (1.25, 1));
        }
        other => panic!("{other}"),
    }
    assert!(
        err.to_string().contains("t = 1.25") && err.to_string().contains("constraint 1"),
        "{err}"
    );
    let err = project(&p, 0.5, &vector![0.6, -0.8], &vector![0.0, 0.0]).unwrap_err();
    assert!(
        matches!(err, Error::SingularConstraints { constraint: 1, .. }),
        "{err}"
    );
}

#[test]
fn a_dead_point_is_refused_by_accelerations_and_consistent_state() {
    // r = l: at θ = π/2 the crank pin is straight above the slider at x = 0 and Φ_q = 0.
    let sc = SliderCrank {
        r: 0.2,
        l: 0.2,
        j: 0.01,
        m: 1.0,
        torque: 0.0,
        force: 0.0,
    };
    let th = std::f64::consts::FRAC_PI_2;
    let err = accelerations(&sc, 0.0, &vector![th, 0.0], &vector![1.0, 0.0]).unwrap_err();
    assert!(
        matches!(err, Error::SingularConstraints { constraint: 0, .. }),
        "{err}"
    );
    // The independent coordinate that cannot determine the other there.
    let err = consistent_state(&sc, 0.0, &vector![th, 0.0], &vector![1.0, 0.0], &[0]).unwrap_err();
    assert!(matches!(err, Error::SingularConstraints { .. }), "{err}");
}

#[test]
fn consistent_state_refuses_a_wrong_list_of_independent_coordinates() {
    let fb = FourBar::grashof();
    let (q, v) = (vector![0.3, 0.3, 1.5], vector![1.0, 0.0, 0.0]);
    for bad in [&[0usize, 1][..], &[3][..], &[][..]] {
        let err = consistent_state(&fb, 0.0, &q, &v, bad).unwrap_err();
        assert!(matches!(err, Error::InvalidOption { .. }), "{err}");
    }
    // With the rocker independent, the crank and coupler are solved for.
    let (th3, th4) = fb.position(0.3);
    let guess = vector![0.35, th3 + 0.05, th4];
    let (qr, _) = consistent_state(&fb, 0.0, &guess, &v, &[2]).unwrap();
    assert_eq!(qr[2], th4);
    assert!((qr[0] - 0.3).abs() < 1e-12, "{qr}");
    assert!(fb.freudenstein(qr[0], qr[2]).abs() < 1e-13);
}

#[test]
fn pendulum_and_double_pendulum_modes_match_the_minimal_form() {
    use lagrangian::constraints::{static_equilibrium, undamped_modes};
    let p = CartesianPendulum {
        m: 2.0,
        l: 1.5,
        g: 9.81,
    };
    let eq = static_equilibrium(&p, 0.0, &vector![0.3, -1.2]).unwrap();
    assert!((eq.q - vector![0.0, -1.5]).amax() < 1e-13, "{}", eq.q);
    // Hanging at rest, the rod carries the weight: λ l = m g.
    assert!((eq.lambda[0] * p.l - p.m * p.g).abs() < 1e-12 * p.m * p.g);
    let modes = undamped_modes(&p, 0.0, &eq).unwrap();
    let w = (p.g / p.l).sqrt();
    assert!((modes.omega[0] - w).abs() < 1e-13 * w, "{:?}", modes.omega);

    // The double pendulum: det(K − ω² M) = 0 with the minimal form's M and K about the
    // hanging state, solved as a quadratic in ω².
    let (cart, _) = double_pair();
    let eq = static_equilibrium(&cart, 0.0, &vector![0.1, -1.1, 0.2, -2.0]).unwrap();
    let modes = undamped_modes(&cart, 0.0, &eq).unwrap();
    let (m1, m2, l1, l2, g) = (cart.m1, cart.m2, cart.l1, cart.l2, cart.g);
    let (ma, mb, mc) = ((m1 + m2) * l1 * l1, m2 * l1 * l2, m2 * l2 * l2);
    let (ka, kc) = ((m1 + m2) * g * l1, m2 * g * l2);
    // (ma mc − mb²) x² − (ka mc + kc ma) x + ka kc = 0, x = ω².
    let (a, b, c) = (ma * mc - mb * mb, -(ka * mc + kc * ma), ka * kc);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let expect = [
        ((-b - disc) / (2.0 * a)).sqrt(),
        ((-b + disc) / (2.0 * a)).sqrt(),
    ];
    let err = (modes.omega[0] - expect[0])
        .abs()
        .max((modes.omega[1] - expect[1]).abs())
        / expect[1];
    eprintln!(
        "double pendulum modes: {:?} against {expect:?}, relative {err:e}",
        modes.omega
    );
    assert!(err < 1e-12, "{err:e}");
    // Each mode shape is an admissible displacement: Φ_q x = 0.
    let terms = constraint_terms(&cart, 0.0, &eq.q, &SVector::zeros());
    for x in &modes.shapes {
        assert!((terms.jacobian * x).amax() < 1e-12 * x.amax());
    }
}

#[test]
fn four_bar_equilibrium_and_mode_match_the_minimal_form() {
    use lagrangian::constraints::{static_equilibrium, undamped_modes};
    let fb = FourBar::grashof();
    // The minimal form: everything a function of the crank angle through Freudenstein's
    // closed-form position; U_r(θ2) and the reduced inertia by central differences.
    let q_of = |th2: f64| {
        let (th3, th4) = fb.position(th2);
        vector![th2, th3, th4]
    };
    let u = |th2: f64| fb.potential_energy(0.0, &q_of(th2));
    // The hanging crank–rocker: start near the bottom of the crank's turn.
    let (q0, _) = four_bar_start(&fb, -1.4, 0.0);
    let eq = static_equilibrium(&fb, 0.0, &q0).unwrap();
    let th = eq.q[0];
    assert!((q_of(th) - eq.q).amax() < 1e-12, "{} {}", eq.q, q_of(th));
    let h = 1e-4;
    let du = (u(th + h) - u(th - h)) / (2.0 * h);
    let ddu = (u(th + h) - 2.0 * u(th) + u(th - h)) / (h * h);
    let scale = fb.g * (fb.m2 + fb.m3 + fb.m4) * fb.r2;
    assert!(du.abs() < 1e-7 * scale, "dU/dθ2 = {du:e}");
    let jq = (q_of(th + h) - q_of(th - h)) / (2.0 * h);
    let inertia = (jq.transpose() * fb.mass_matrix(0.0, &eq.q, &SVector::zeros()) * jq)[0];
    let expect = (ddu / inertia).sqrt();
    let modes = undamped_modes(&fb, 0.0, &eq).unwrap();
    let err = (modes.omega[0] - expect).abs() / expect;
    eprintln!("four-bar about θ2 = {th:.6}: ω = {} against the minimal form's {expect} (central differences), relative {err:e}", modes.omega[0]);
    assert!(err < 1e-6, "{err:e}");
}

#[test]
fn four_bar_crank_acceleration_matches_the_minimal_form() {
    let minimal = MinimalFourBar(FourBar::grashof());
    let fb = FourBar::grashof();
    let mut rng = Lcg(5);
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        let th2 = rng.uniform(-3.1, 3.1);
        let w2 = rng.uniform(-8.0, 8.0);
        let (q, v) = minimal.lift(th2, w2);
        let a = accelerations(&fb, 0.0, &q, &v).unwrap();
        let reduced = minimal
            .accelerations(0.0, &vector![th2], &vector![w2])
            .unwrap();
        worst = worst.max((a.qdd[0] - reduced[0]).abs() / reduced[0].abs().max(1.0));
    }
    eprintln!("four-bar: θ̈2 against the minimal form, worst relative {worst:e}");
    assert!(worst < 1e-10, "{worst:e}");
}
