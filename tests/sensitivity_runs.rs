//! Item 2 of issue 26: sensitivities of whole runs ([`lagrangian::sensitivity::run`]) against
//! closed forms — a pendulum's period `T = 4√(l/g)·K(sin(θ₀/2))` at a large amplitude (the
//! complete elliptic integral by the arithmetic–geometric mean) and `dT/dl = T/(2l)`,
//! `dT/dg = −T/(2g)`; the drop time `t* = √(2h/g)` of a falling mass and `dt*/dh = 1/√(2gh)` —
//! and against central differences of whole runs of both machines' *own* models (rebuilt with
//! `with_parameter_values`, integrated as plain [`SecondOrder`] runs): the final state and the
//! maximum of an output over a window. Run with `--nocapture` for the figures.

use lagrangian::integrate::{
    Direction, Dopri5, Event, Options, Problem, SecondOrder, Solution, Solver,
};
use lagrangian::sensitivity::run::{
    event_time_sensitivity, window_maximum, window_mean, Output, Sensitivities,
};
use lagrangian::sensitivity::{Parametric, Subset};
use lagrangian::{DualScalar, Error, Lagrangian};
use nalgebra::{vector, SMatrix, SVector};

type Res = Result<(), Box<dyn std::error::Error>>;

/// θ̈ = −(g/l) sin θ, p = (l, g).
struct Pendulum;
impl Parametric<1, 2> for Pendulum {
    fn parameter_names(&self) -> [&'static str; 2] {
        ["l [m]", "g [m/s²]"]
    }
    fn parameters(&self) -> SVector<f64, 2> {
        vector![1.5, 9.81]
    }
    fn kinetic_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, 2>,
        _t: D,
        _q: &SVector<D, 1>,
        qd: &SVector<D, 1>,
    ) -> D {
        qd[0] * qd[0] * p[0] * p[0] * 0.5
    }
    fn potential_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, 2>,
        _t: D,
        q: &SVector<D, 1>,
    ) -> D {
        -q[0].cos() * p[1] * p[0]
    }
}

/// The first coordinate as an output (an event function `g = q₀`).
struct Coordinate0;
impl<const N: usize, const P: usize> Output<N, P> for Coordinate0 {
    fn value<D: DualScalar>(
        &self,
        _p: &SVector<D, P>,
        _t: D,
        q: &SVector<D, N>,
        _qd: &SVector<D, N>,
    ) -> D {
        q[0]
    }
}

/// K(k) = π / (2·AGM(1, √(1 − k²))).
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0_f64, (1.0 - k * k).sqrt());
    for _ in 0..40 {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    std::f64::consts::PI / (2.0 * a)
}

fn tight() -> Options {
    Options::default()
        .rtol(1e-12)
        .atol(1e-14)
        .max_steps(10_000_000)
}

#[test]
fn pendulum_period_and_its_derivatives_match_the_elliptic_closed_form() -> Res {
    let (l, g, th0) = (1.5_f64, 9.81_f64, 2.0_f64);
    let sys = Sensitivities::<_, 1, 2, 6>::new(&Pendulum)?;
    let x0 = sys.state(&vector![th0], &vector![0.0]);
    // θ = 0 falling at T/4, rising at 3T/4.
    let problem = Problem::new(0.0, x0, 10.0)?
        .with_event(
            Event::new(|_t, x: &SMatrix<f64, 1, 6>| x[(0, 0)]).direction(Direction::Falling),
        )
        .with_event(
            Event::new(|_t, x: &SMatrix<f64, 1, 6>| x[(0, 0)])
                .direction(Direction::Rising)
                .terminal(true),
        );
    let sol = Dopri5::new(tight())?.solve(&sys, &problem)?;
    let (fall, rise) = (&sol.events[0], &sol.events[1]);
    let period = 2.0 * (rise.t - fall.t);
    let exact = 4.0 * (l / g).sqrt() * elliptic_k((th0 / 2.0).sin());
    let d = (event_time_sensitivity(&sys, &Coordinate0, rise.t, &rise.x)?
        - event_time_sensitivity(&sys, &Coordinate0, fall.t, &fall.x)?)
        * 2.0;
    let errs = [
        (period - exact).abs() / exact,
        (d[0] - exact / (2.0 * l)).abs() / (exact / (2.0 * l)),
        (d[1] + exact / (2.0 * g)).abs() / (exact / (2.0 * g)),
    ];
    println!(
        "pendulum θ₀ = {th0}: T = {period:.12} s (closed form {exact:.12}, small-angle {:.6}); \
         relative errors T {:.1e}, dT/dl {:.1e}, dT/dg {:.1e}",
        2.0 * std::f64::consts::PI * (l / g).sqrt(),
        errs[0],
        errs[1],
        errs[2]
    );
    assert!(
        errs[0] < 1e-10 && errs[1] < 1e-8 && errs[2] < 1e-8,
        "{errs:?}"
    );
    Ok(())
}

/// A falling mass, p = (h, g): h enters only through the initial condition q(0) = h.
struct Falling;
impl Parametric<1, 2> for Falling {
    fn parameter_names(&self) -> [&'static str; 2] {
        ["h drop height [m]", "g [m/s²]"]
    }
    fn parameters(&self) -> SVector<f64, 2> {
        vector![20.0, 9.81]
    }
    fn kinetic_energy_with<D: DualScalar>(
        &self,
        _p: &SVector<D, 2>,
        _t: D,
        _q: &SVector<D, 1>,
        qd: &SVector<D, 1>,
    ) -> D {
        qd[0] * qd[0] * 0.5
    }
    fn potential_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, 2>,
        _t: D,
        q: &SVector<D, 1>,
    ) -> D {
        q[0] * p[1]
    }
}

#[test]
fn drop_time_derivatives_by_the_implicit_function_theorem() -> Res {
    let (h, g) = (20.0_f64, 9.81_f64);
    let sys = Sensitivities::<_, 1, 2, 6>::new(&Falling)?;
    // ∂q(0)/∂h = 1.
    let x0 = sys.state_with(
        &vector![h],
        &vector![0.0],
        &SMatrix::from([[1.0], [0.0]]),
        &SMatrix::zeros(),
    );
    let problem = Problem::new(0.0, x0, 10.0)?.with_event(
        Event::new(|_t, x: &SMatrix<f64, 1, 6>| x[(0, 0)])
            .direction(Direction::Falling)
            .terminal(true),
    );
    let sol = Dopri5::new(tight())?.solve(&sys, &problem)?;
    let hit = &sol.events[0];
    let d = event_time_sensitivity(&sys, &Coordinate0, hit.t, &hit.x)?;
    let t_star = (2.0 * h / g).sqrt();
    let errs = [
        (hit.t - t_star).abs() / t_star,
        (d[0] - 1.0 / (2.0 * g * h).sqrt()).abs() * (2.0 * g * h).sqrt(),
        (d[1] + t_star / (2.0 * g)).abs() / (t_star / (2.0 * g)),
    ];
    println!(
        "falling mass: relative errors t* {:.1e}, dt*/dh {:.1e}, dt*/dg {:.1e}",
        errs[0], errs[1], errs[2]
    );
    assert!(errs.iter().all(|e| *e < 1e-10), "{errs:?}");
    Ok(())
}

/// The maximum of `y(t)` over `[a, b]` of a plain run's dense output, by a grid search and a
/// golden-section refinement on `y` itself (no derivative, independent of `window_maximum`).
fn plain_window_max<const N: usize>(
    sol: &Solution<N, 2>,
    y: &dyn Fn(f64, &SMatrix<f64, N, 2>) -> f64,
    (a, b): (f64, f64),
    grid: usize,
) -> Result<f64, Error> {
    let f = |t: f64| -> Result<f64, Error> { Ok(y(t, &sol.dense(t)?)) };
    let h = (b - a) / grid as f64;
    let (mut best_i, mut best) = (0, f(a)?);
    for i in 1..=grid {
        let v = f(a + h * i as f64)?;
        if v > best {
            (best_i, best) = (i, v);
        }
    }
    let (mut lo, mut hi) = (
        (a + h * (best_i as f64 - 1.0)).max(a),
        (a + h * (best_i as f64 + 1.0)).min(b),
    );
    let r = 0.5 * (5.0_f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (m1, m2) = (hi - r * (hi - lo), lo + r * (hi - lo));
        if f(m1)? < f(m2)? {
            lo = m1;
        } else {
            hi = m2;
        }
    }
    Ok(best.max(f(0.5 * (lo + hi))?))
}

/// A whole-run check: the sensitivity run against fourth-order central differences (step
/// `rel_step·|pₖ|`)
/// of plain runs of `rebuild(p)`, for the final state and a window maximum of `y`.
#[allow(clippy::too_many_arguments)]
fn whole_run_check<M, L, Y, const N: usize, const P: usize, const Q: usize, const C: usize>(
    what: &str,
    subset: &Subset<'_, M, P, Q>,
    rebuild: &dyn Fn(&SVector<f64, P>) -> Result<L, Error>,
    output: &Y,
    plain_output: &dyn Fn(&L, f64, &SMatrix<f64, N, 2>) -> f64,
    x0: (SVector<f64, N>, SVector<f64, N>),
    stops: &[f64],
    (t_end, window, rel_step): (f64, (f64, f64), f64),
) -> Result<(f64, f64), Box<dyn std::error::Error>>
where
    M: Parametric<N, P>,
    L: Lagrangian<N>,
    Y: Output<N, Q>,
{
    let sys = Sensitivities::<_, N, Q, C>::new(subset)?;
    let problem = Problem::new(0.0, sys.state(&x0.0, &x0.1), t_end)?
        .with_stop_times(stops)?
        .dense_output(true);
    let sol = Dopri5::new(tight())?.solve(&sys, &problem)?;
    let end = sys.split(&sol.final_state().ok_or("empty run")?);
    let max = window_maximum(&sys, output, &sol, window, 400)?;
    let p0 = subset.parameters();
    let names = subset.parameter_names();
    let (mut worst_state, mut worst_max) = (0.0_f64, 0.0_f64);
    for k in 0..Q {
        let h = rel_step * p0[k].abs();
        let mut runs = Vec::new();
        for s in [-2.0, -1.0, 1.0, 2.0] {
            let mut p = p0;
            p[k] += s * h;
            let model = rebuild(&subset.full_values(&p))?;
            let plain = Problem::new(0.0, SecondOrder::<L, N>::state(&x0.0, &x0.1), t_end)?
                .with_stop_times(stops)?
                .dense_output(true);
            let sol = Dopri5::new(tight())?.solve(&SecondOrder::new(&model), &plain)?;
            let xf = sol.final_state().ok_or("empty run")?;
            let ym = plain_window_max(&sol, &|t, x| plain_output(&model, t, x), window, 400)?;
            runs.push((xf, ym));
        }
        // Fourth-order central difference: the rope mode's phase makes the state's second-order
        // truncation error visible (5.8e-6 for S₁ at h = 1e-4·S₁).
        let fd_state = (runs[0].0 - runs[3].0 + (runs[2].0 - runs[1].0) * 8.0) / (12.0 * h);
        let fd_max = (runs[0].1 - runs[3].1 + (runs[2].1 - runs[1].1) * 8.0) / (12.0 * h);
        let ad_state = SMatrix::<f64, N, 2>::from_columns(&[
            end.dq_dp.column(k).into_owned(),
            end.dqd_dp.column(k).into_owned(),
        ]);
        let e_state = (ad_state - fd_state).amax() / ad_state.amax();
        let e_max = (max.sensitivity[k] - fd_max).abs() / max.sensitivity[k].abs();
        println!(
            "{what}: {}: final state {e_state:.1e}, window max {e_max:.1e} (d max/dp = {:.6e}, fd {:.6e})",
            names[k], max.sensitivity[k], fd_max
        );
        worst_state = worst_state.max(e_state);
        worst_max = worst_max.max(e_max);
    }
    println!(
        "{what}: max y = {:.9e} at t = {:.4} s (end of window: {}, runner-up {:?}); {} steps",
        max.value, max.t, max.at_end, max.runner_up, sol.stats.accepted
    );
    Ok((worst_state, worst_max))
}

/// The pile press's hook load `c·S₁·Δl + c²·K·(Rq̇₁ − q̇₂)`, `Δl = c(Rq₁ − q₂) + m₄g/(cS₁)`,
/// with p = (m₄, S₁, K, θ₁) of [`Subset`] `[2, 6, 8, 3]`.
struct HookLoad {
    c: f64,
    r: f64,
    g: f64,
}
impl Output<6, 4> for HookLoad {
    fn value<D: DualScalar>(
        &self,
        p: &SVector<D, 4>,
        _t: D,
        q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> D {
        let (m4, s1, k) = (p[0], p[1], p[2]);
        let dl = (q[0] * self.r - q[1]) * self.c + m4 * self.g / (s1 * self.c);
        dl * s1 * self.c + (qd[0] * self.r - qd[1]) * k * (self.c * self.c)
    }
}

#[test]
fn pile_press_run_sensitivities_match_central_differences_of_whole_runs() -> Res {
    use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let four = Subset::<_, 10, 4>::new(&m, [2, 6, 8, 3])?;
    let out = HookLoad {
        c: m.params().hook_factor(),
        r: m.params().r,
        g: m.params().g,
    };
    // The output is the model's own hook load.
    let (q, qd) = (
        vector![0.01, 0.002, 0.0, 0.0, 0.0, 0.0],
        vector![0.3, 0.01, 0.0, 0.0, 0.0, 0.0],
    );
    let own = m.hook_load(&q, &qd);
    let ours = out.value(&four.parameters(), 0.0, &q, &qd);
    assert!((own - ours).abs() <= 1e-12 * own.abs(), "{own} vs {ours}");
    let t_end = 2.0;
    let stops: Vec<f64> = m.stop_times().into_iter().filter(|t| *t < t_end).collect();
    let (e_state, e_max) = whole_run_check::<_, _, _, 6, 10, 4, 10>(
        "pile press",
        &four,
        &|p| m.with_parameter_values(p),
        &out,
        &|model: &PilePress, _t, x| {
            model.hook_load(&x.column(0).into_owned(), &x.column(1).into_owned())
        },
        m.static_equilibrium(),
        &stops,
        // 1e-3: at 1e-4 the differences' own noise (the runs' rtol 1e-12 on a motor angle of
        // ~50 rad, over a step of 1e-4·S₁) was 6.8e-6 of ∂x/∂S₁; Rodas4 and Dopri5 agree on
        // it to 9e-9 (`rodas4_sensitivities_match_the_closed_form_and_dopri5`).
        (t_end, (0.0, t_end), 1e-3),
    )?;
    assert!(e_state < 1e-6 && e_max < 1e-6, "{e_state:e} {e_max:e}");
    Ok(())
}

/// The boom lift's SD1 deflection u = q₂.
struct Deflection;
impl Output<3, 4> for Deflection {
    fn value<D: DualScalar>(
        &self,
        _p: &SVector<D, 4>,
        _t: D,
        q: &SVector<D, 3>,
        _qd: &SVector<D, 3>,
    ) -> D {
        q[1]
    }
}

#[test]
fn boom_lift_run_sensitivities_match_central_differences_of_whole_runs() -> Res {
    use lagrangian::models::boom_lift::{BoomLift, BoomLiftParams};
    let m = BoomLift::new(BoomLiftParams::jlg_660sj())?;
    // SD1 k, SD1 d, k_h, load mass.
    let four = Subset::<_, 10, 4>::new(&m, [0, 1, 5, 7])?;
    let t_end = m.params().scenario.t_end;
    let (e_state, e_max) = whole_run_check::<_, _, _, 3, 10, 4, 10>(
        "boom lift",
        &four,
        &|p| m.with_parameter_values(p),
        &Deflection,
        &|_: &BoomLift, _t, x| x[(1, 0)],
        (m.static_state().q, SVector::zeros()),
        &m.stop_times(),
        (t_end, (0.0, t_end), 1e-4),
    )?;
    assert!(e_state < 1e-6 && e_max < 1e-6, "{e_state:e} {e_max:e}");
    Ok(())
}

#[test]
fn window_mean_of_a_linear_oscillation_matches_its_closed_form() -> Res {
    // x = cos(√k t) for ẍ = −k x: mean over [0, b] = sin(√k b)/(√k b); d/dk by hand.
    struct Spring;
    impl Parametric<1, 1> for Spring {
        fn parameter_names(&self) -> [&'static str; 1] {
            ["k [N/m]"]
        }
        fn parameters(&self) -> SVector<f64, 1> {
            vector![4.0]
        }
        fn kinetic_energy_with<D: DualScalar>(
            &self,
            _p: &SVector<D, 1>,
            _t: D,
            _q: &SVector<D, 1>,
            qd: &SVector<D, 1>,
        ) -> D {
            qd[0] * qd[0] * 0.5
        }
        fn potential_energy_with<D: DualScalar>(
            &self,
            p: &SVector<D, 1>,
            _t: D,
            q: &SVector<D, 1>,
        ) -> D {
            q[0] * q[0] * p[0] * 0.5
        }
    }
    let sys = Sensitivities::<_, 1, 1, 4>::new(&Spring)?;
    let b = 2.5;
    let problem = Problem::new(0.0, sys.state(&vector![1.0], &vector![0.0]), b)?.dense_output(true);
    let sol = Dopri5::new(tight())?.solve(&sys, &problem)?;
    let (mean, d) = window_mean(&sys, &Coordinate0, &sol, (0.0, b), 400)?;
    let w = 2.0_f64; // √k
    let exact = (w * b).sin() / (w * b);
    // d/dk = (d/dω)(sin ωb / ωb) · 1/(2ω)
    let dexact = ((w * b).cos() * b * (w * b) - (w * b).sin() * b) / (w * b).powi(2) / (2.0 * w);
    let errs = [
        (mean - exact).abs() / exact.abs(),
        (d[0] - dexact).abs() / dexact.abs(),
    ];
    println!(
        "window mean: relative errors {:.1e}, d/dk {:.1e}",
        errs[0], errs[1]
    );
    assert!(errs[0] < 1e-9 && errs[1] < 1e-8, "{errs:?}");
    Ok(())
}

#[test]
fn bad_windows_are_refused_by_name() -> Res {
    let sys = Sensitivities::<_, 1, 2, 6>::new(&Pendulum)?;
    let problem =
        Problem::new(0.0, sys.state(&vector![0.1], &vector![0.0]), 1.0)?.dense_output(true);
    let sol = Dopri5::new(Options::default())?.solve(&sys, &problem)?;
    let e = window_maximum(&sys, &Coordinate0, &sol, (0.5, 0.2), 10).unwrap_err();
    assert!(e.to_string().contains("window end"), "{e}");
    let e = window_mean(&sys, &Coordinate0, &sol, (f64::NAN, 0.2), 10).unwrap_err();
    assert!(e.to_string().contains("window start"), "{e}");
    Ok(())
}

#[test]
fn rodas4_sensitivities_match_the_closed_form_and_dopri5() -> Res {
    use lagrangian::integrate::Rodas4;
    use lagrangian::sensitivity::run::solve_rodas4;
    // The drop: ẍ = −g is integrated exactly by both; dq(t)/dg = −t²/2, dq/dh = 1.
    let sys = Sensitivities::<_, 1, 2, 6>::new(&Falling)?;
    let x0 = sys.state_with(
        &vector![20.0],
        &vector![0.0],
        &SMatrix::from([[1.0], [0.0]]),
        &SMatrix::zeros(),
    );
    let sol = solve_rodas4(
        &Rodas4::new(Rodas4::default_options().rtol(1e-10).atol(1e-12))?,
        &sys,
        &Problem::new(0.0, x0, 1.5)?,
    )?;
    let s = sys.split(&sol.final_state().ok_or("empty")?);
    assert!(
        (s.dq_dp[(0, 0)] - 1.0).abs() < 1e-12 && (s.dq_dp[(0, 1)] + 1.5 * 1.5 / 2.0).abs() < 1e-10,
        "{}",
        s.dq_dp
    );

    // The pile press's start (rope and sway modes, drives), against the Dopri5 sensitivities.
    use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let four = Subset::<_, 10, 4>::new(&m, [2, 6, 8, 3])?;
    let sys = Sensitivities::<_, 6, 4, 10>::new(&four)?;
    let (q0, qd0) = m.static_equilibrium();
    let t_end = 2.0;
    let stops: Vec<f64> = m.stop_times().into_iter().filter(|t| *t < t_end).collect();
    let problem = Problem::new(0.0, sys.state(&q0, &qd0), t_end)?.with_stop_times(&stops)?;
    let explicit = Dopri5::new(tight())?.solve(&sys, &problem)?;
    let stiff = solve_rodas4(
        &Rodas4::new(
            Rodas4::default_options()
                .rtol(1e-10)
                .atol(1e-12)
                .max_steps(10_000_000),
        )?,
        &sys,
        &problem,
    )?;
    let (a, b) = (
        explicit.final_state().ok_or("empty")?,
        stiff.final_state().ok_or("empty")?,
    );
    let (sa, sb) = (sys.split(&a), sys.split(&b));
    let mut worst = 0.0_f64;
    for k in 0..4 {
        let da = sa.dq_dp.column(k).amax().max(sa.dqd_dp.column(k).amax());
        let e = (sa.dq_dp.column(k) - sb.dq_dp.column(k))
            .amax()
            .max((sa.dqd_dp.column(k) - sb.dqd_dp.column(k)).amax())
            / da;
        println!(
            "rodas4 vs dopri5, pile press, {}: {e:.1e}",
            four.parameter_names()[k]
        );
        worst = worst.max(e);
    }
    println!(
        "rodas4: {} steps, dopri5: {} steps",
        stiff.stats.accepted, explicit.stats.accepted
    );
    assert!(worst < 1e-6, "{worst:e}");
    Ok(())
}
