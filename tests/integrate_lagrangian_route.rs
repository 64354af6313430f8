//! The Lagrangian route (`Solver::simulate` over a `LagrangianProblem`): events over
//! `(t, q, q̇)`, the n-th crossing, actions that restart the run (an impact, a rope going slack
//! and taut again), integrals along the run, backward integration. Every expected value is a
//! closed form or an independent quadrature of one, typed in here, never the library's output.

use lagrangian::integrate::{
    Direction, Dopri5, LagrangianEvent, LagrangianProblem, OdeSystem, Options, Problem, Resume,
    Rk4, Rodas4, Solution, Solver, StopReason,
};
use lagrangian::{DualScalar, Error, Lagrangian};
use nalgebra::{vector, SVector};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicBool, Ordering};

const G: f64 = 9.81;

fn tight() -> Dopri5 {
    Dopri5::new(Options::default().rtol(1e-11).atol(1e-12)).expect("valid options")
}

fn tight_rodas() -> Rodas4 {
    Rodas4::new(Options::default().rtol(1e-9).atol(1e-11)).expect("valid options")
}

// ---------------------------------------------------------------------------------------------
// Models
// ---------------------------------------------------------------------------------------------

/// `q̈ + 2ζω q̇ + ω² q = 0` (unit mass) from `T = q̇²/2`, `U = ω²q²/2`, `Φ = ζω q̇²`.
struct Damped {
    omega: f64,
    zeta: f64,
}

impl Damped {
    /// The closed form from `q(0) = 1`, `q̇(0) = 0` (underdamped): `(q, q̇)` at `t`.
    fn exact(&self, t: f64) -> (f64, f64) {
        let (w, z) = (self.omega, self.zeta);
        let wd = w * (1.0 - z * z).sqrt();
        let e = (-z * w * t).exp();
        let q = e * ((wd * t).cos() + z * w / wd * (wd * t).sin());
        // q̇ = −(ω²/ω_d) e^{−ζωt} sin ω_d t.
        let qd = -w * w / wd * e * (wd * t).sin();
        (q, qd)
    }
}

impl Lagrangian<1> for Damped {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
        v[0] * v[0] * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
        q[0] * q[0] * (0.5 * self.omega * self.omega)
    }
    fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
        v[0] * v[0] * (self.zeta * self.omega)
    }
}

/// A ball of unit mass at height `q` under gravity.
struct Ball;

impl Lagrangian<1> for Ball {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
        v[0] * v[0] * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
        q[0] * G
    }
}

/// A simple pendulum of unit mass and length, angle from the downward vertical.
struct Pendulum;

impl Lagrangian<1> for Pendulum {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
        v[0] * v[0] * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
        -q[0].cos() * G
    }
}

// ---------------------------------------------------------------------------------------------
// Stop after the n-th crossing
// ---------------------------------------------------------------------------------------------

#[test]
fn the_nth_zero_of_a_harmonic_oscillator_ends_the_run_at_its_closed_form_time() -> Result<(), Error>
{
    let spring = Damped {
        omega: 2.0,
        zeta: 0.0,
    };
    for n in [1usize, 4, 7] {
        let p = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 100.0)?
            .with_event(LagrangianEvent::new(|_t, q, _qd| q[0]).terminal_after(n));
        let sol = tight().simulate(&spring, &p)?;
        assert_eq!(sol.stop, StopReason::Event(0));
        assert_eq!(sol.events.len(), n);
        // q = cos 2t: zeros at (2k − 1)π/4.
        for (k, hit) in sol.events.iter().enumerate() {
            let exact = (2.0 * (k as f64 + 1.0) - 1.0) * PI / 4.0;
            assert!(
                (hit.t - exact).abs() < 1e-9,
                "zero {k}: {} vs {exact}",
                hit.t
            );
        }
        let (_, end) = sol.span().expect("integrated");
        assert_eq!(end, sol.events[n - 1].t);
    }
    // A count of 0 is refused, naming the option.
    let p = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 1.0)?
        .with_event(LagrangianEvent::new(|_t, q, _qd| q[0]).terminal_after(0));
    let err = tight().simulate(&spring, &p).expect_err("refused").error;
    assert!(err.to_string().contains("terminal_after"), "{err}");
    Ok(())
}

#[test]
fn events_over_q_and_qd_and_coordinate_accessors() -> Result<(), Error> {
    let spring = Damped {
        omega: 1.0,
        zeta: 0.0,
    };
    let grid: Vec<f64> = (0..=40).map(|i| i as f64 * 0.1).collect();
    // q̇ = −sin t crosses zero falling... it is rising through zero at t = π (−sin goes − → +).
    let p = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 4.0)?
        .with_output_times(&grid)?
        .with_event(LagrangianEvent::new(|_t, _q, qd| qd[0]).direction(Direction::Rising));
    let sol = tight().simulate(&spring, &p)?;
    assert_eq!(sol.events.len(), 1);
    assert!((sol.events[0].t - PI).abs() < 1e-9);
    let qs = sol.q_series(0)?;
    let qds = sol.qd_series(0)?;
    for ((t, q), qd) in sol.t.iter().zip(&qs).zip(&qds) {
        assert!(
            (q - t.cos()).abs() < 1e-9 && (qd + t.sin()).abs() < 1e-9,
            "t = {t}"
        );
    }
    assert!((sol.dense_q(2.345)?[0] - 2.345_f64.cos()).abs() < 1e-9);
    assert!((sol.dense_qd(2.345)?[0] + 2.345_f64.sin()).abs() < 1e-9);
    assert!(sol.q_series(1).is_err());
    assert!(sol.dense_q(4.5).is_err());
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Restarts: a bouncing ball
// ---------------------------------------------------------------------------------------------

/// The bounce times of a ball dropped from `h0` at rest with restitution `e`:
/// `t₁ = √(2h₀/g)`, then flights of `2·eᵏ·v₁/g`.
fn bounce_times(h0: f64, e: f64, n: usize) -> Vec<f64> {
    let t1 = (2.0 * h0 / G).sqrt();
    let v1 = G * t1;
    let mut ts = vec![t1];
    for k in 1..n {
        let prev = ts[k - 1];
        ts.push(prev + 2.0 * e.powi(k as i32) * v1 / G);
    }
    ts
}

#[test]
fn a_bouncing_ball_bounces_at_its_closed_form_times_with_heights_in_ratio_e_squared(
) -> Result<(), Error> {
    let (h0, e) = (1.0, 0.8);
    let exact = bounce_times(h0, e, 6);
    let t_end = 0.5 * (exact[4] + exact[5]); // five bounces
    let floor = LagrangianEvent::new(|_t, q, _qd| q[0])
        .direction(Direction::Falling)
        .on_event(move |_t, _q, qd| {
            qd[0] *= -e;
            Resume::Continue
        });
    // The apex: q̇ falls through zero (recorded only).
    let apex = LagrangianEvent::new(|_t, _q, qd| qd[0]).direction(Direction::Falling);
    let p = LagrangianProblem::new(0.0, vector![h0], vector![0.0], t_end)?
        .with_event(floor)
        .with_event(apex);
    let sol = tight().simulate(&Ball, &p)?;
    assert_eq!(sol.stop, StopReason::Finished);
    assert_eq!(sol.restarts.len(), 5, "{:#?}", sol.restarts);
    let v1 = (2.0 * G * h0).sqrt();
    for (k, r) in sol.restarts.iter().enumerate() {
        assert_eq!(r.index, 0);
        assert!(
            (r.t - exact[k]).abs() < 1e-9,
            "bounce {k}: {} vs {}",
            r.t,
            exact[k]
        );
        // Impact speed v₁·eᵏ, reversed and scaled by e.
        let v_in = v1 * e.powi(k as i32);
        assert!((r.before[(0, 1)] + v_in).abs() < 1e-8, "bounce {k}");
        assert!((r.after[(0, 1)] - e * v_in).abs() < 1e-8, "bounce {k}");
        assert!(r.before[(0, 0)].abs() < 1e-9);
        // Both states at the bounce time are in the solution, before then after.
        let i = sol
            .t
            .iter()
            .position(|&t| t == r.t)
            .expect("restart time sampled");
        assert_eq!(
            (sol.t[i + 1], sol.x[i], sol.x[i + 1]),
            (r.t, r.before, r.after)
        );
    }
    // Apex heights h₀·e²ᵏ, k = 0..5 (the drop at t0 counts: q̇ leaves zero falling there).
    let apexes: Vec<_> = sol.events.iter().filter(|h| h.index == 1).collect();
    assert_eq!(apexes.len(), 6);
    assert_eq!(apexes[0].t, 0.0);
    for (k, a) in apexes.iter().enumerate() {
        let h = h0 * e.powi(2 * k as i32);
        assert!(
            (a.x[(0, 0)] - h).abs() < 1e-9,
            "apex {k}: {} vs {h}",
            a.x[(0, 0)]
        );
    }
    // Between bounces the dense output is the parabola of the flight.
    let (t2, t3) = (exact[1], exact[2]);
    let tm = 0.3 * t2 + 0.7 * t3;
    let v2 = v1 * e * e;
    let parabola = v2 * (tm - t2) - 0.5 * G * (tm - t2).powi(2);
    assert!((sol.dense_q(tm)?[0] - parabola).abs() < 1e-9);
    Ok(())
}

#[test]
fn a_ball_that_bounces_ever_faster_is_stopped_by_max_restarts_with_its_trajectory(
) -> Result<(), Error> {
    // e = 0.5: the bounces converge to t∞ = 3·√(2/g) ≈ 1.35 s.
    let p = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 2.0)?
        .with_event(
            LagrangianEvent::new(|_t, q, _qd| q[0])
                .direction(Direction::Falling)
                .on_event(|_t, _q, qd| {
                    qd[0] *= -0.5;
                    Resume::Continue
                }),
        )
        .max_restarts(20);
    let f = tight().simulate(&Ball, &p).expect_err("Zeno");
    assert!(f.error.to_string().contains("max_restarts"), "{}", f.error);
    assert_eq!(f.partial.restarts.len(), 20);
    assert_eq!(f.partial.stop, StopReason::Failed);
    let exact = bounce_times(1.0, 0.5, 21);
    assert!((f.partial.restarts[19].t - exact[19]).abs() < 1e-9);
    // The 21st crossing was located, its action not applied.
    assert!((f.t_reached().unwrap_or(0.0) - exact[20]).abs() < 1e-9);

    // An action may end the run: stop when the rebound is below 1 m/s.
    let p = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 2.0)?.with_event(
        LagrangianEvent::new(|_t, q, _qd| q[0])
            .direction(Direction::Falling)
            .on_event(|_t, _q, qd| {
                qd[0] *= -0.5;
                if qd[0] < 1.0 {
                    Resume::Stop
                } else {
                    Resume::Continue
                }
            }),
    );
    let sol = tight().simulate(&Ball, &p)?;
    // Rebounds 0.5ᵏ·√(2g) = 2.21, 1.11, 0.55 m/s: the third bounce stops.
    assert_eq!((sol.stop, sol.restarts.len()), (StopReason::Event(0), 3));
    let last = sol.restarts[2];
    assert_eq!(sol.final_state(), Some(last.after));
    assert_eq!(sol.span().map(|s| s.1), Some(last.t));
    Ok(())
}

#[test]
fn an_action_that_makes_the_state_non_finite_fails_with_the_trajectory_so_far() -> Result<(), Error>
{
    let p = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 2.0)?.with_event(
        LagrangianEvent::new(|_t, q, _qd| q[0])
            .direction(Direction::Falling)
            .on_event(|_t, _q, qd| {
                qd[0] = f64::NAN;
                Resume::Continue
            }),
    );
    let f = tight().simulate(&Ball, &p).expect_err("NaN state");
    assert!(matches!(f.error, Error::NonFinite { .. }), "{}", f.error);
    assert!(
        f.error.to_string().contains("action of event 0"),
        "{}",
        f.error
    );
    let t1 = (2.0 / G).sqrt();
    assert!((f.t_reached().unwrap_or(0.0) - t1).abs() < 1e-9);
    assert!(f.partial.len() > 2);
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Restarts: a rope going slack and taut again
// ---------------------------------------------------------------------------------------------

/// A unit mass on a rope of length `L` whirled in a vertical plane, in polar coordinates
/// `q = (r, θ)` (θ from the downward vertical). While the rope is taut its tension is the
/// generalised force `Q_r = −m(r θ̇² + g cos θ)` that holds `r̈ = 0`; while slack the mass flies
/// free. The mode is switched by the event actions (an atomic, so that the events stay `Sync`).
struct Rope {
    length: f64,
    taut: AtomicBool,
}

impl Rope {
    fn taut(&self) -> bool {
        self.taut.load(Ordering::Relaxed)
    }
}

impl Lagrangian<2> for Rope {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, v: &SVector<D, 2>) -> D {
        (v[0] * v[0] + q[0] * q[0] * v[1] * v[1]) * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
        -q[0] * q[1].cos() * G
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        _t: D,
        q: &SVector<D, 2>,
        v: &SVector<D, 2>,
    ) -> SVector<D, 2> {
        if self.taut() {
            vector![-(q[0] * v[1] * v[1] + q[1].cos() * G), D::zero()]
        } else {
            SVector::zeros()
        }
    }
}

#[test]
fn a_rope_goes_slack_where_its_tension_vanishes_and_the_mass_flies_a_parabola_until_it_is_taut(
) -> Result<(), Error> {
    let l = 1.0;
    // v₀² = 3.5·g·L at the bottom: between 2gL (the mass would swing back) and 5gL (the rope
    // would stay taut over the top). Tension m(v²/L + g cos θ) with v² = v₀² − 2gL(1 − cos θ)
    // vanishes at cos θ_s = (2gL − v₀²)/(3gL) = −1/2: θ_s = 120°, v_s² = −gL cos θ_s.
    let v0 = (3.5 * G * l).sqrt();
    let theta_s = 2.0 * PI / 3.0;
    let thetadot = |th: f64| ((v0 * v0 - 2.0 * G * l * (1.0 - th.cos())) / (l * l)).sqrt();
    // t_s = ∫₀^θs dθ/θ̇ (θ̇ > 0 on the way, a smooth integrand): composite Simpson.
    let n = 20_000;
    let hq = theta_s / n as f64;
    let t_s = (0..=n)
        .map(|i| {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w / thetadot(i as f64 * hq)
        })
        .sum::<f64>()
        * hq
        / 3.0;
    // The flight: p(τ) = p_s + v_s τ + g⃗ τ²/2, until |p| = L again (first root after τ = 0,
    // where |p|² − L² has a triple zero and goes negative: the parabola curves inside).
    let w_s = thetadot(theta_s);
    let (ps, vs) = (
        [l * theta_s.sin(), -l * theta_s.cos()],
        [l * w_s * theta_s.cos(), l * w_s * theta_s.sin()],
    );
    let p_at = |tau: f64| {
        [
            ps[0] + vs[0] * tau,
            ps[1] + vs[1] * tau - 0.5 * G * tau * tau,
        ]
    };
    let gap = |tau: f64| {
        let p = p_at(tau);
        p[0] * p[0] + p[1] * p[1] - l * l
    };
    let mut a = 1e-3;
    assert!(gap(a) < 0.0);
    let mut b = a;
    while gap(b) < 0.0 {
        b += 1e-3;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if gap(m) < 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    let tau_f = 0.5 * (a + b);
    let t_taut = t_s + tau_f;
    // The jerk removes the radial velocity: energy lost ½(v·p̂)².
    let pf = p_at(tau_f);
    let vf = [vs[0], vs[1] - G * tau_f];
    let radial = (vf[0] * pf[0] + vf[1] * pf[1]) / l;
    let energy = |q: &SVector<f64, 2>, v: &SVector<f64, 2>| {
        0.5 * (v[0] * v[0] + q[0] * q[0] * v[1] * v[1]) - G * q[0] * q[1].cos()
    };

    let rope = Rope {
        length: l,
        taut: AtomicBool::new(true),
    };
    let r = &rope;
    let slack = LagrangianEvent::new(move |_t, q, v| {
        if r.taut() {
            q[0] * v[1] * v[1] + q[1].cos() * G // tension / m
        } else {
            1.0
        }
    })
    .direction(Direction::Falling)
    .on_event(move |_t, _q, _v| {
        r.taut.store(false, Ordering::Relaxed);
        Resume::Continue
    });
    let taut = LagrangianEvent::new(move |_t, q, _v| if r.taut() { -1.0 } else { q[0] - r.length })
        .direction(Direction::Rising)
        .on_event(move |_t, q, v| {
            r.taut.store(true, Ordering::Relaxed);
            q[0] = r.length;
            v[0] = 0.0; // an inextensible rope: a plastic jerk
            Resume::Continue
        });
    let t_end = t_taut + 0.05;
    let p = LagrangianProblem::new(0.0, vector![l, 0.0], vector![0.0, v0 / l], t_end)?
        .with_event(slack)
        .with_event(taut);
    let sol = tight().simulate(&rope, &p)?;
    // The slack action changes no state, only the rope's mode: no restart, the crossing is in
    // the events; the jerk is the one restart.
    assert_eq!(sol.restarts.len(), 1, "{:?}", sol.restarts);
    let rt = sol.restarts[0];
    let rs = sol
        .events
        .iter()
        .find(|e| e.index == 0)
        .expect("the slack crossing");
    assert_eq!(rt.index, 1);
    assert!((rs.t - t_s).abs() < 1e-8, "slack at {} vs {t_s}", rs.t);
    assert!((rs.x[(1, 0)] - theta_s).abs() < 1e-8);
    assert!((rs.x[(1, 1)] - w_s).abs() < 1e-8);
    assert!((rt.t - t_taut).abs() < 1e-8, "taut at {} vs {t_taut}", rt.t);
    // Mid-flight the mass is on the parabola (polar coordinates back to Cartesian).
    let tm = t_s + 0.5 * tau_f;
    let qm = sol.dense_q(tm)?;
    let pm = p_at(tm - t_s);
    assert!((qm[0] * qm[1].sin() - pm[0]).abs() < 1e-8);
    assert!((-qm[0] * qm[1].cos() - pm[1]).abs() < 1e-8);
    // Energy conserved in flight and lost at the jerk by the radial kinetic energy.
    let e0 = 0.5 * v0 * v0 - G * l;
    let col = |x: &nalgebra::SMatrix<f64, 2, 2>| -> (SVector<f64, 2>, SVector<f64, 2>) {
        (x.column(0).into_owned(), x.column(1).into_owned())
    };
    let (qb, vb) = col(&rt.before);
    let (qa, va) = col(&rt.after);
    assert!((energy(&qb, &vb) - e0).abs() < 1e-8);
    assert!((energy(&qb, &vb) - energy(&qa, &va) - 0.5 * radial * radial).abs() < 1e-8);
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Integrals along the run
// ---------------------------------------------------------------------------------------------

/// A driven, nonlinearly damped pendulum on a cart (2 DOF, configuration-dependent mass
/// matrix): cart `x` (mass `M`) on a spring `k`, bob (mass `m`, length `l`) at angle `θ`;
/// `Φ = c ẋ²/2 + d θ̇⁴/4`, a force `F cos Ωt` on the cart.
struct DrivenCart;
const CART: (f64, f64, f64, f64, f64, f64, f64, f64) = (2.0, 0.5, 0.8, 3.0, 0.4, 0.2, 1.5, 2.5);

impl Lagrangian<2> for DrivenCart {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, v: &SVector<D, 2>) -> D {
        let (mc, m, l, ..) = CART;
        // Bob velocity (ẋ + l θ̇ cos θ, l θ̇ sin θ).
        let bx = v[0] + v[1] * q[1].cos() * l;
        let by = v[1] * q[1].sin() * l;
        v[0] * v[0] * (0.5 * mc) + (bx * bx + by * by) * (0.5 * m)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
        let (_, m, l, k, ..) = CART;
        q[0] * q[0] * (0.5 * k) - q[1].cos() * (m * G * l)
    }
    fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>, v: &SVector<D, 2>) -> D {
        let (.., c, d, _, _) = CART;
        v[0] * v[0] * (0.5 * c) + v[1] * v[1] * v[1] * v[1] * (0.25 * d)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        _q: &SVector<D, 2>,
        _v: &SVector<D, 2>,
    ) -> SVector<D, 2> {
        let (.., f, w) = CART;
        vector![(t * w).cos() * f, D::zero()]
    }
}

/// `T + U` of [`DrivenCart`], typed in from its energies.
fn cart_energy(q: &SVector<f64, 2>, v: &SVector<f64, 2>) -> f64 {
    let (mc, m, l, k, ..) = CART;
    let bx = v[0] + l * v[1] * q[1].cos();
    let by = l * v[1] * q[1].sin();
    0.5 * mc * v[0] * v[0] + 0.5 * m * (bx * bx + by * by) + 0.5 * k * q[0] * q[0]
        - m * G * l * q[1].cos()
}

#[test]
fn the_work_of_the_drive_minus_the_dissipated_energy_is_the_energy_gained() -> Result<(), Error> {
    let (.., c, d, f, w) = CART;
    // Power of the drive Q·q̇ and dissipated power q̇ᵀ∂Φ/∂q̇ = c ẋ² + d θ̇⁴, by hand.
    let integrand = move |t: f64, _q: &SVector<f64, 2>, v: &SVector<f64, 2>| {
        vector![f * (w * t).cos() * v[0], c * v[0] * v[0] + d * v[1].powi(4)]
    };
    let (q0, v0) = (vector![0.3, 1.0], vector![0.0, -0.5]);
    let e0 = cart_energy(&q0, &v0);
    let grid: Vec<f64> = (0..=50).map(|i| i as f64 * 0.2).collect();
    let check = |sol: &Solution<2, 2>, tol: f64, who: &str| {
        assert_eq!(sol.len(), grid.len());
        let (mut worst, mut dissipated) = (0.0_f64, 0.0);
        for i in 0..sol.len() {
            let ints = sol.integrals(i).expect("integrals at every sample");
            let balance = cart_energy(&sol.q(i), &sol.qd(i)) - e0 - (ints[0] - ints[1]);
            worst = worst.max(balance.abs());
            dissipated = ints[1];
        }
        assert!(worst < tol, "{who}: power balance off by {worst:e}");
        // Not a trivial balance: the drive and the damping both did work of order 1 J.
        assert!(dissipated > 0.5, "{who}: dissipated {dissipated}");
        assert_eq!(
            sol.final_integrals(),
            sol.integrals(sol.len() - 1).unwrap_or(&[])
        );
    };
    let p = || -> Result<_, Error> {
        Ok(LagrangianProblem::new(0.0, q0, v0, 10.0)?
            .with_output_times(&grid)?
            .dense_output(false)
            .with_integrals(integrand))
    };
    check(&tight().simulate(&DrivenCart, &p()?)?, 1e-8, "Dopri5");
    check(&tight_rodas().simulate(&DrivenCart, &p()?)?, 1e-6, "Rodas4");
    check(&Rk4::new(2e-3)?.simulate(&DrivenCart, &p()?)?, 1e-8, "Rk4");
    // Backward: the same balance, with the integrals taken from t0 = 10 down to t.
    let sol = tight().simulate(&DrivenCart, &p()?)?;
    let (q1, v1) = (sol.q(sol.len() - 1), sol.qd(sol.len() - 1));
    let back = LagrangianProblem::new(10.0, q1, v1, 0.0)?.with_integrals(integrand);
    let sb = tight().simulate(&DrivenCart, &back)?;
    let ib = sb.final_integrals();
    let e_back = cart_energy(&sb.q(sb.len() - 1), &sb.qd(sb.len() - 1));
    let e1 = cart_energy(&q1, &v1);
    assert!((e_back - e1 - (ib[0] - ib[1])).abs() < 1e-7);
    // And the backward integrals undo the forward ones.
    let fwd = sol.final_integrals();
    assert!((ib[0] + fwd[0]).abs() < 1e-7 && (ib[1] + fwd[1]).abs() < 1e-7);
    Ok(())
}

#[test]
fn the_dissipated_energy_of_a_damped_oscillator_across_restarts() -> Result<(), Error> {
    // A damped oscillator whose velocity is reversed each time q crosses −0.2 downward (a
    // perfectly elastic wall at q = −0.2): the dissipated energy ∫ 2ζω q̇² dt is E(0) − E(t)
    // across the restarts, since the wall does no work.
    let m = Damped {
        omega: 3.0,
        zeta: 0.05,
    };
    let energy = |q: f64, v: f64| 0.5 * v * v + 0.5 * 9.0 * q * q;
    let p = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 6.0)?
        .with_event(
            LagrangianEvent::new(|_t, q, _v| q[0] + 0.2)
                .direction(Direction::Falling)
                .on_event(|_t, _q, v| {
                    v[0] = -v[0];
                    Resume::Continue
                }),
        )
        .with_integrals(|_t, _q, v| vector![2.0 * 0.05 * 3.0 * v[0] * v[0]]);
    let sol = tight().simulate(&m, &p)?;
    assert!(sol.restarts.len() >= 4, "{} restarts", sol.restarts.len());
    for i in 0..sol.len() {
        let lost = energy(1.0, 0.0) - energy(sol.q(i)[0], sol.qd(i)[0]);
        let ints = sol.integrals(i).expect("integrals");
        assert!(
            (lost - ints[0]).abs() < 1e-8,
            "t = {}: {lost} vs {}",
            sol.t[i],
            ints[0]
        );
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Backward integration
// ---------------------------------------------------------------------------------------------

#[test]
fn backward_runs_follow_the_damped_oscillators_closed_form_with_every_method() -> Result<(), Error>
{
    let m = Damped {
        omega: 2.0,
        zeta: 0.1,
    };
    let grid: Vec<f64> = (0..=30).map(|i| -0.1 * i as f64).collect();
    let p =
        LagrangianProblem::new(0.0, vector![1.0], vector![0.0], -3.0)?.with_output_times(&grid)?;
    assert!(p.is_backward());
    let runs: [(&str, Solution<1, 2>, f64); 3] = [
        ("Dopri5", tight().simulate(&m, &p)?, 1e-9),
        ("Rodas4", tight_rodas().simulate(&m, &p)?, 1e-6),
        ("Rk4", Rk4::new(1e-3)?.simulate(&m, &p)?, 1e-9),
    ];
    for (who, sol, tol) in &runs {
        assert!(sol.is_backward());
        assert_eq!(sol.t, grid, "{who}: the output times in the run's order");
        for i in 0..sol.len() {
            let (q, qd) = m.exact(sol.t[i]);
            // Backward, the damping amplifies: q(−3) ~ e^{0.6}.
            let scale = q.abs().max(qd.abs()).max(1.0);
            assert!(
                (sol.q(i)[0] - q).abs() < tol * scale,
                "{who}: q at t = {}",
                sol.t[i]
            );
            assert!(
                (sol.qd(i)[0] - qd).abs() < tol * scale,
                "{who}: q̇ at t = {}",
                sol.t[i]
            );
        }
        assert_eq!(sol.span(), Some((0.0, -3.0)));
        let (q, _) = m.exact(-1.234);
        assert!(
            (sol.dense_q(-1.234)?[0] - q).abs() < 10.0 * tol,
            "{who}: dense"
        );
        assert!(sol.dense_q(0.5).is_err() && sol.dense_q(-3.5).is_err());
    }
    Ok(())
}

#[test]
fn forward_then_backward_recovers_the_initial_state() -> Result<(), Error> {
    let (q0, v0) = (vector![2.5], vector![0.3]); // a large swing: nonlinear
    type Run<'r> = &'r dyn Fn(&LagrangianProblem<'_, 1>) -> Result<Solution<1, 2>, Error>;
    let methods: [(&str, Run<'_>, f64); 3] = [
        ("Dopri5", &|p| Ok(tight().simulate(&Pendulum, p)?), 1e-8),
        (
            "Rodas4",
            &|p| Ok(tight_rodas().simulate(&Pendulum, p)?),
            1e-5,
        ),
        (
            "Rk4",
            &|p| Ok(Rk4::new(1e-3)?.simulate(&Pendulum, p)?),
            1e-8,
        ),
    ];
    for (who, run, tol) in methods {
        let fwd: Solution<1, 2> = run(&LagrangianProblem::new(0.0, q0, v0, 5.0)?)?;
        let x1 = fwd.final_state().expect("reached");
        let back: Solution<1, 2> = run(&LagrangianProblem::new(
            5.0,
            x1.column(0).into_owned(),
            x1.column(1).into_owned(),
            0.0,
        )?)?;
        let x0 = back.final_state().expect("reached");
        assert!(
            (x0[(0, 0)] - q0[0]).abs() < tol && (x0[(0, 1)] - v0[0]).abs() < tol,
            "{who}: {x0:?}"
        );
        // The backward steps are the run's own, in decreasing t.
        assert!(back.t.windows(2).all(|w| w[1] < w[0]), "{who}");
    }
    Ok(())
}

#[test]
fn an_elastic_ball_run_backward_bounces_at_the_same_times_and_returns_to_its_drop(
) -> Result<(), Error> {
    // With e = 1 a bounce is its own time reversal: backward, q falls through 0 along the run
    // (the ball rose there in forward time) and the action reverses q̇ again.
    let floor = || {
        LagrangianEvent::new(|_t, q, _qd| q[0])
            .direction(Direction::Falling)
            .on_event(|_t, _q, qd| {
                qd[0] = -qd[0];
                Resume::Continue
            })
    };
    let fwd = tight().simulate(
        &Ball,
        &LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 2.0)?.with_event(floor()),
    )?;
    let x1 = fwd.final_state().expect("reached");
    let back = tight().simulate(
        &Ball,
        &LagrangianProblem::new(
            2.0,
            x1.column(0).into_owned(),
            x1.column(1).into_owned(),
            0.0,
        )?
        .with_event(floor())
        .with_integrals(|_t, _q, qd| vector![-G * qd[0]]),
    )?;
    // Bounces at t₁(2k + 1), t₁ = √(2/g): 0.45, 1.35 in [0, 2].
    let t1 = (2.0 / G).sqrt();
    let tf: Vec<f64> = fwd.restarts.iter().map(|r| r.t).collect();
    let tb: Vec<f64> = back.restarts.iter().map(|r| r.t).collect();
    assert_eq!(tf.len(), 2);
    assert!(
        (tf[0] - t1).abs() < 1e-9 && (tf[1] - 3.0 * t1).abs() < 1e-9,
        "{tf:?}"
    );
    assert_eq!(tb.len(), 2);
    assert!(
        (tb[0] - 3.0 * t1).abs() < 1e-9 && (tb[1] - t1).abs() < 1e-9,
        "{tb:?}"
    );
    let x0 = back.final_state().expect("reached");
    assert!(
        (x0[(0, 0)] - 1.0).abs() < 1e-9 && x0[(0, 1)].abs() < 1e-8,
        "{x0:?}"
    );
    // The work of gravity taken from t = 2 back to 0: ∫₂⁰ −g q̇ dt = g·(q(2) − q(0)).
    let work = back.final_integrals()[0];
    assert!((work - G * (x1[(0, 0)] - 1.0)).abs() < 1e-8, "{work}");
    // Both runs' dense outputs agree between the bounces.
    assert!((back.dense_q(1.0)?[0] - fwd.dense_q(1.0)?[0]).abs() < 1e-9);
    Ok(())
}

#[test]
fn backward_events_and_stop_times_are_met_in_the_runs_order() -> Result<(), Error> {
    let spring = Damped {
        omega: 1.0,
        zeta: 0.0,
    };
    // From t = 0 backward, q = cos t first falls through zero at t = −π/2 (along the run).
    let p = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], -10.0)?
        .with_stop_times(&[-1.0, -0.5, 3.0])?
        .with_event(
            LagrangianEvent::new(|_t, q, _qd| q[0])
                .direction(Direction::Falling)
                .terminal(true),
        );
    let sol = tight().simulate(&spring, &p)?;
    assert_eq!(sol.stop, StopReason::Event(0));
    assert!(
        (sol.events[0].t + PI / 2.0).abs() < 1e-9,
        "{}",
        sol.events[0].t
    );
    // The run landed on both stop times.
    assert!(sol.t.contains(&-0.5) && sol.t.contains(&-1.0));

    // The same through a first-order Problem and each solver.
    struct Osc;
    impl OdeSystem<2> for Osc {
        fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
            Ok(vector![x[1], -x[0]])
        }
    }
    let p = Problem::new(1.0, vector![1.0_f64.cos(), -1.0_f64.sin()], -4.0)?
        .with_output_times(&[0.0, -3.0, -1.0])?
        .with_event(lagrangian::integrate::Event::new(
            |_t, x: &SVector<f64, 2>| x[0],
        ));
    assert_eq!(p.output_times(), Some(&[0.0, -1.0, -3.0][..]));
    for (who, sol) in [
        ("Dopri5", tight().solve(&Osc, &p)?),
        ("Rk4", Rk4::new(1e-3)?.solve(&Osc, &p)?),
        ("Rodas4", tight_rodas().solve(&Osc, &p)?),
    ] {
        assert_eq!(sol.t, vec![0.0, -1.0, -3.0], "{who}");
        for (t, x) in sol.t.iter().zip(&sol.x) {
            assert!((x[0] - t.cos()).abs() < 1e-6, "{who} at {t}");
        }
        // cos t = 0 at −π/2 (then −3π/2 lies beyond −4? −4.71 < −4: only one).
        let ts: Vec<f64> = sol.events.iter().map(|e| e.t).collect();
        assert_eq!(ts.len(), 1, "{who}: {ts:?}");
        assert!((ts[0] + PI / 2.0).abs() < 1e-6, "{who}: {ts:?}");
    }
    Ok(())
}

#[test]
fn a_backward_failure_is_timed_in_t() -> Result<(), Error> {
    // q̈ = 1.5 q² from q = 1, q̇ = −1: q = 4/(2 + t)², which blows up at t = −2 going
    // backward. The run to −10 must fail before −2, timed in t (not in the run's s = −t).
    struct Blow;
    impl OdeSystem<2> for Blow {
        fn rhs(&self, _t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
            Ok(vector![x[1], 1.5 * x[0] * x[0]])
        }
    }
    let p = Problem::new(0.0, vector![1.0, -1.0], -10.0)?;
    let f = Dopri5::default()
        .solve(&Blow, &p)
        .expect_err("blows up at t = −2");
    let t = f.error.time().expect("timed");
    assert!((t + 2.0).abs() < 1e-3, "{}", f.error);
    assert_eq!(f.t_reached(), Some(t));
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// serde
// ---------------------------------------------------------------------------------------------

#[cfg(feature = "io")]
#[test]
fn a_solution_with_restarts_and_integrals_round_trips_through_json(
) -> Result<(), Box<dyn std::error::Error>> {
    let p = LagrangianProblem::new(0.0, vector![1.0], vector![0.0], 1.2)?
        .with_event(
            LagrangianEvent::new(|_t, q, _qd| q[0])
                .direction(Direction::Falling)
                .on_event(|_t, _q, qd| {
                    qd[0] *= -0.7;
                    Resume::Continue
                }),
        )
        .with_integrals(|_t, _q, qd| vector![qd[0] * qd[0], qd[0]]);
    let sol = tight().simulate(&Ball, &p)?;
    assert!(!sol.restarts.is_empty());
    let json = serde_json::to_string(&sol)?;
    let back: Solution<1, 2> = serde_json::from_str(&json)?;
    assert_eq!(
        (&back.t, &back.x, &back.events),
        (&sol.t, &sol.x, &sol.events)
    );
    assert_eq!(
        (&back.restarts, back.stats, back.stop),
        (&sol.restarts, sol.stats, sol.stop)
    );
    assert_eq!(back.final_integrals(), sol.final_integrals());
    assert_eq!(back.integrals(3), sol.integrals(3));
    assert_eq!(back.dense_q(0.77)?, sol.dense_q(0.77)?);
    let o = Options::default().rtol(1e-7).max_steps(1234);
    let o2: Options = serde_json::from_str(&serde_json::to_string(&o)?)?;
    assert_eq!(o, o2);
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// The pile press: the energy balance along the paper's scenario
// ---------------------------------------------------------------------------------------------

#[cfg(feature = "models")]
#[test]
fn the_pile_press_energy_changes_by_the_integrated_work_of_its_drives_and_dampers(
) -> Result<(), Error> {
    use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
    use lagrangian::Dynamics;
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let (q0, qd0) = m.static_equilibrium();
    let t_end = 12.0; // through the hoist and slewing starts and stops (switched drives)
    let grid: Vec<f64> = (0..=120).map(|i| 0.1 * i as f64).collect();
    // The three power terms of h's balance, each integrated along the run.
    let power = |t: f64, q: &SVector<f64, 6>, qd: &SVector<f64, 6>| match m.power_balance(t, q, qd)
    {
        Ok(pb) => vector![
            pb.generalized_force_power,
            pb.dissipated_power,
            pb.explicit_time_power
        ],
        Err(_) => vector![f64::NAN, f64::NAN, f64::NAN],
    };
    let p = LagrangianProblem::new(0.0, q0, qd0, t_end)?
        .with_stop_times(&m.stop_times())?
        .with_output_times(&grid)?
        .dense_output(false)
        .with_integrals(power);
    let sol = Dopri5::new(Options::default().rtol(1e-10).atol(1e-10))?.simulate(&m, &p)?;
    let h0 = m.energy(0.0, &q0, &qd0).jacobi;
    let (mut worst, mut scale) = (0.0_f64, 0.0_f64);
    for i in 0..sol.len() {
        let h = m.energy(sol.t[i], &sol.q(i), &sol.qd(i)).jacobi;
        let w = sol.integrals(i).expect("integrals");
        worst = worst.max((h - h0 - (w[0] - w[1] - w[2])).abs());
        scale = scale.max(w[0].abs()).max(w[1].abs()).max(w[2].abs());
    }
    println!("pile press: energy balance off by {worst:.2e} J of work {scale:.3e} J");
    // The terms reach 5.5e4 J; the balance was measured at 6.3e-7 J (1.1e-11 of it, at
    // rtol = 1e-10), bounded here at 1e-9 of it.
    assert!(scale > 1e4, "work {scale}");
    assert!(
        worst < 1e-9 * scale,
        "balance off by {worst:e} J of {scale:e} J"
    );
    Ok(())
}
