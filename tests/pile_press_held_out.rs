//! The pile press's **held-out** rows (issue 26 item 4): the paper's values that no calibration
//! used (docs/models/pile-press.md, "Inventory"), as regression tests. Each model value is
//! recomputed here independently of the summary (from the state through the paper's own
//! equations, with its own windows and quadrature) before it is compared with the paper; each
//! assertion states the margin it asserts beside the one the defaults achieve. Where the model
//! misses the paper, the test asserts the miss and the closed form that explains it, so that a
//! change which moves a miss fails here instead of passing unnoticed.

use lagrangian::linear::DampedModeKind;
use lagrangian::models::pile_press::comparison::CurveFigures;
use lagrangian::models::pile_press::{
    footstep_forces, PilePress, PilePressParams, PilePressRun, Scenario, Summary, TABLE4_MEASURED,
};
use std::sync::OnceLock;

/// The paper's scenario on the defaults, run once for every test of this file.
fn run() -> &'static (PilePress, PilePressRun, Summary) {
    static RUN: OnceLock<(PilePress, PilePressRun, Summary)> = OnceLock::new();
    RUN.get_or_init(|| {
        let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).unwrap();
        let run = m.simulate().unwrap();
        let s = run.summary(&m).unwrap();
        (m, run, s)
    })
}

/// The rope-fall force from the state through eq. (20) as printed, `S₁·Δl` with
/// `Δl = m₄g/(aS₁) + a(Rq₁ − q₂)`: not the model's `rope_fall_force`.
fn fall_force(p: &PilePressParams, q: &nalgebra::SVector<f64, 6>) -> f64 {
    p.m4 * p.g / p.falls + p.falls * p.s1 * (p.r * q[0] - q[1])
}

/// Max (with its time) and Simpson mean of `f` over the samples in `[a, b]` (the summary uses
/// the trapezoidal rule; the sampling is uniform).
fn max_and_mean(run: &PilePressRun, a: f64, b: f64, f: impl Fn(usize) -> f64) -> (f64, f64, f64) {
    let idx: Vec<usize> = (0..run.samples.len())
        .filter(|&i| run.samples[i].t >= a - 1e-9 && run.samples[i].t <= b + 1e-9)
        .collect();
    let (mut max, mut t_max) = (f64::NEG_INFINITY, f64::NAN);
    for &i in &idx {
        if f(i) > max {
            (max, t_max) = (f(i), run.samples[i].t);
        }
    }
    // Simpson on an even number of intervals, the odd one left (if any) by the trapezoid.
    let n = idx.len() - 1;
    let h = run.samples[idx[1]].t - run.samples[idx[0]].t;
    let even = n - n % 2;
    let mut integral = 0.0;
    for k in (0..even).step_by(2) {
        integral += h / 3.0 * (f(idx[k]) + 4.0 * f(idx[k + 1]) + f(idx[k + 2]));
    }
    if n % 2 == 1 {
        integral += 0.5 * h * (f(idx[n - 1]) + f(idx[n]));
    }
    let span = run.samples[idx[n]].t - run.samples[idx[0]].t;
    (max, t_max, integral / span)
}

#[test]
fn rope_force_means_and_the_brake_excess() {
    let (m, run, s) = run();
    let p = m.params();
    let sc = m.scenario();
    let f = |i: usize| fall_force(p, &run.samples[i].q);
    // Start window 0–10 s, F_mean (Table 2: 7848 N): held out (the fit set k, not the mean).
    let (max0, _, mean0) = max_and_mean(run, 0.0, 10.0, f);
    assert!(
        (mean0 - s.rope_force_mean_n).abs() < 0.01,
        "{mean0} vs summary"
    );
    assert!((max0 - s.rope_force_max_start_n).abs() < 1e-6 * max0);
    // Asserted ±0.25 %, achieved +0.16 % (7860.4 N: the start transient and the sway's
    // pendulum tension in the window).
    assert!(
        (mean0 - 7848.0).abs() / 7848.0 < 2.5e-3,
        "F_mean start {mean0}"
    );
    // Brake window 30–40 s.
    let (max1, _, mean1) = max_and_mean(run, sc.slew_stop, sc.slew_stop + 10.0, f);
    assert!((mean1 - s.rope_force_mean_slew_brake_n).abs() < 0.01);
    assert!((max1 - s.rope_force_max_slew_brake_n).abs() < 1e-6 * max1);
    // F_mean after the brake (7848 N): asserted ±0.05 %, achieved +0.016 % (7849.25 N).
    assert!(
        (mean1 - 7848.0).abs() / 7848.0 < 5e-4,
        "F_mean brake {mean1}"
    );
    // Δ after the brake (Table 3: 258 N), the row Table 2's k = 1.03 hides: a miss. Asserted a
    // shortfall between 45 % and 55 %, achieved 51.5 % (125.2 N). (k = 1 + Δ/F_mean, so
    // k_brake = 1.03 ± 0.02 would admit any Δ from 101 N to 415 N.)
    let delta = max1 - mean1;
    assert!(
        (delta - s.rope_force_excess_slew_brake_n).abs() < 0.02,
        "{delta}"
    );
    let short = 1.0 - delta / 258.0;
    assert!(
        (0.45..0.55).contains(&short),
        "Δ_brake {delta} N: short by {short}"
    );
    // F_max after the brake (8106 N): asserted −1.3 % to −2.0 %, achieved −1.62 % (7974.5 N).
    let d = (max1 - 8106.0) / 8106.0;
    assert!((-0.020..-0.013).contains(&d), "F_max brake {max1}: {d}");
    // k_brake follows: 1 + Δ/F_mean, achieved 1.0160 against 1.03.
    assert!((s.k_dyn_slew_brake - (1.0 + delta / mean1)).abs() < 1e-6);
    eprintln!(
        "F_mean start {mean0:.2} N, brake {mean1:.2} N; Δ_brake {delta:.2} N (paper 258), \
         F_max brake {max1:.2} N (paper 8106)"
    );
}

#[test]
fn start_time_scale_misses_the_paper_by_the_rope_mode() {
    // The paper: the force rises for ≈ 0.5 s, the start oscillates for ≈ 5 s, the hoist motor
    // settles in ≈ 4 s. On the printed a²S₁, a²K the rope mode decays at σ = −Re λ: its figures
    // are bounded by the lever ramp plus the closed-form times of that mode, far below the
    // paper's. Asserted: each below its bound; achieved well below (docs, "cannot both be met").
    let (m, run, s) = run();
    let sc = m.scenario();
    let rope = m
        .modes()
        .unwrap()
        .modes
        .iter()
        .filter(|d| d.kind == DampedModeKind::Underdamped && d.dominant_coordinate == 1)
        .map(|d| (-d.eigenvalue.re, d.damped_frequency))
        .next()
        .expect("an underdamped rope mode");
    let (sigma, omega_d) = rope;
    let ramp = sc.hoist_ramp;
    // First peak: within the ramp plus half a damped period. Bound 0.082 s, achieved 0.044 s.
    let rise_bound = ramp + std::f64::consts::PI / omega_d;
    assert!(s.rope_force_rise_time_s < rise_bound, "{rise_bound}");
    // The force within Δ/10 of its mean: the ramp plus ln 10/σ. Bound 0.18 s, achieved 0.086 s.
    let ring_bound = ramp + 10f64.ln() / sigma;
    assert!(s.rope_force_ringing_time_s < ring_bound, "{ring_bound}");
    // The motor within 1 % of its steady speed: the ramp plus ln 100/σ. Bound 0.31 s,
    // achieved 0.12 s. Recomputed here with its own steady value (mean q̇₁ over 10–20 s).
    let steady = max_and_mean(run, 10.0, sc.hoist_stop, |i| run.samples[i].qd[0]).2;
    let settle = run
        .samples
        .iter()
        .filter(|x| x.t <= sc.hoist_stop && (x.qd[0] - steady).abs() > 0.01 * steady)
        .map(|x| x.t)
        .fold(0.0, f64::max);
    assert!(
        (settle - s.hoist_motor_settle_time_s).abs() <= 0.004,
        "{settle}"
    );
    let settle_bound = ramp + 100f64.ln() / sigma;
    assert!(settle < settle_bound, "{settle} vs {settle_bound}");
    // So each misses the paper by more than its bound allows: 0.5 s, 5 s, 4 s.
    assert!(rise_bound < 0.5 && ring_bound < 5.0 && settle_bound < 4.0);
    eprintln!(
        "rope mode σ = {sigma:.2}/s, ω_d = {omega_d:.2} rad/s: rise {:.3} s (bound {rise_bound:.3}), \
         ringing {:.3} s (bound {ring_bound:.3}), settle {settle:.3} s (bound {settle_bound:.3})",
        s.rope_force_rise_time_s, s.rope_force_ringing_time_s
    );
}

#[test]
fn pile_speed_and_lift_follow_r_not_the_papers_text() {
    // Fig. 6–7 text: 0.162 m/s steady, 0.279 m/s peak, 3.5 m at 20 s. With the paper's
    // R = 0.00176 m/rad the stiff rope lifts at R·q̇₁: the misses are R's.
    let (m, run, s) = run();
    let p = m.params();
    let sc = m.scenario();
    let steady = max_and_mean(run, 10.0, sc.hoist_stop, |i| run.samples[i].qd[0]).2;
    // Steady speed: R·q̇₁ to 0.1 %; achieved −42.9 % against 0.162 (closed form
    // R·52.6/0.162 − 1 = −42.85 %).
    assert!((s.pile_speed_steady_m_s - p.r * steady).abs() < 1e-3 * p.r * steady);
    let miss = s.pile_speed_steady_m_s / 0.162 - 1.0;
    assert!((miss - (p.r * 52.6 / 0.162 - 1.0)).abs() < 1e-3, "{miss}");
    // Peak speed: no overshoot beyond R·max q̇₁ (+1 %); achieved 0.0929 against 0.279.
    let qd1_max = run.samples.iter().map(|x| x.qd[0]).fold(0.0, f64::max);
    assert!(
        s.pile_speed_max_m_s < 1.01 * p.r * qd1_max,
        "{}",
        s.pile_speed_max_m_s
    );
    // Lift at 20 s: R·q̇₁·(20 s − ramp/2), the lever's ramp a linear start; asserted ±0.5 %,
    // achieved −0.11 % (1.8466 m against 1.8487 m), −47.2 % against the paper's 3.5 m.
    let lift = p.r * steady * (sc.hoist_stop - 0.5 * sc.hoist_ramp);
    assert!((s.pile_lift_at_20s_m - lift).abs() / lift < 5e-3, "{lift}");
}

#[test]
fn sway_rows_within_their_bands() {
    let (m, run, s) = run();
    let p = m.params();
    let sc = m.scenario();
    // A quarter precession π/(2Ω), Ω = mean q̇₅/i₂ (the motor's mean, this test's quadrature):
    // paper 15 s; asserted ±0.5 s, achieved +0.41 s.
    let q5 = max_and_mean(run, sc.slew_start, sc.slew_stop, |i| run.samples[i].qd[4]).2;
    let quarter = std::f64::consts::FRAC_PI_2 * p.i2 / q5;
    assert!((quarter - s.sway_precession_quarter_s).abs() < 0.01 * quarter);
    assert!((quarter - 15.0).abs() < 0.5, "{quarter}");
    let abs_max = |c: usize, a: f64, b: f64| {
        run.samples
            .iter()
            .filter(|x| x.t >= a && x.t <= b)
            .map(|x| (x.q[c].abs(), x.t))
            .fold((0.0, 0.0), |m, v| if v.0 > m.0 { v } else { m })
    };
    // The pendulum's period at the rope length of the time, 2π√(f/g): the times of the window
    // maxima are the paper's within half of it.
    let half_period = |t: f64| {
        let f = p.f_q - run.at(t, |x| x.q[1]);
        std::f64::consts::PI * (f / p.g).sqrt()
    };
    // max |q₃| over [½, 3/2]·π/(2Ω) (paper 0.052 rad at 15 s): asserted ±6 %, achieved +4.46 %
    // (0.0543 rad); its time within half a period of 15 s: achieved −2.98 s of ±3.2 s.
    let (q3, t3) = abs_max(2, 0.5 * quarter, 1.5 * quarter);
    assert!((q3 - 0.052).abs() / 0.052 < 0.06, "{q3}");
    assert!(
        (t3 - 15.0).abs() < half_period(t3),
        "{t3} vs {}",
        half_period(t3)
    );
    // max |q₄| from 3/2·π/(2Ω) to the brake (paper 0.042 rad at 27 s): asserted ±8 %, achieved
    // −5.95 % (0.0395 rad); its time achieved +1.13 s of ±3.2 s.
    let (q4, t4) = abs_max(3, 1.5 * quarter, sc.slew_stop);
    assert!((q4 - 0.042).abs() / 0.042 < 0.08, "{q4}");
    assert!((t4 - 27.0).abs() < half_period(t4), "{t4}");
    // The largest |q₄| of the run (paper 0.042 rad at 27 s): a miss. Ours is the slewing
    // start's kick, 0.0540 rad at 1.8 s: asserted within the first 3 s and above the paper's.
    let (q4_all, t4_all) = abs_max(3, 0.0, sc.t_end);
    assert_eq!((q4_all, t4_all), (s.sway_q4_max_rad, s.sway_q4_max_t_s));
    assert!(t4_all < 3.0 && q4_all > 0.042 * 1.2, "{q4_all} at {t4_all}");
    // Slewing angle at the brake (Table 1 sweeps to 180°): q₅/i₂ less the drive's twist;
    // asserted −1 % to −3 %, achieved −2.65 % (175.2°).
    let angle = (run.at(sc.slew_stop, |x| x.q[4]) / p.i2 + p.alpha).to_degrees();
    assert!((angle - s.slew_angle_at_30s_deg).abs() < 0.5, "{angle}");
    let d = s.slew_angle_at_30s_deg / 180.0 - 1.0;
    assert!((-0.03..-0.01).contains(&d), "{d}");
}

#[test]
fn table4_is_held_out_and_no_worse_than_the_papers_theory() {
    // Table 4 (the measurement) was not used: the footstep constants are fitted to Table 1.
    // Recomputed with eqs. (25)–(29) at the sector angles with the static cable force m₄g.
    let (m, _, s) = run();
    let p = m.params();
    let mut worst: f64 = 0.0;
    for (i, r) in s.table4.iter().enumerate() {
        let meas = TABLE4_MEASURED[i / 3][i % 3];
        let exit = s.table1[i].exit_angle_deg;
        for (deg, measured, computed) in [
            (r.sector_deg[0], meas.0, r.computed_n[0]),
            (exit, meas.1, r.computed_n[1]),
        ] {
            let mine = footstep_forces(p, (deg - p.alpha.to_degrees()).to_radians(), p.m4 * p.g)
                .unwrap()
                .r[r.footstep - 1];
            assert!(
                (mine - computed).abs() < 5e-4 * mine,
                "R{} at {deg}°",
                r.footstep
            );
            worst = worst.max(((mine - measured) / measured).abs());
        }
    }
    // Asserted ≤ 4.5 %, achieved 3.98 %; the paper's own theory (Table 1) is 5.20 % off.
    assert!(worst < 0.045, "{worst}");
    assert!(100.0 * worst < s.table4_theory_max_deviation_percent);
    assert!((100.0 * worst - s.table4_max_deviation_percent).abs() < 0.05);
}

#[test]
fn curves_of_figs_15_and_16() {
    let (m, run, s) = run();
    let p = m.params();
    let sc = m.scenario();
    let c = CurveFigures::from_run(m, run).unwrap();
    // Fig. 16 after the hoist stop: the paper puts the run's maximum at the start, so the
    // stop's is lower. Recomputed from eq. (20); asserted ≥ 5 % below the start's, achieved
    // 9.5 % (8467.7 N against 9355.3 N); its low 6766.7 N.
    let f = |i: usize| fall_force(p, &run.samples[i].q);
    let (stop_max, _, _) = max_and_mean(run, sc.hoist_stop, sc.slew_stop, f);
    let stop_min = (0..run.samples.len())
        .filter(|&i| run.samples[i].t >= sc.hoist_stop && run.samples[i].t <= sc.slew_stop)
        .map(f)
        .fold(f64::INFINITY, f64::min);
    assert!((stop_max - c.hoist_stop_force_max_n).abs() < 1e-6 * stop_max);
    assert!((stop_min - c.hoist_stop_force_min_n).abs() < 1e-6 * stop_min);
    assert!(stop_max < 0.95 * s.rope_force_max_start_n, "{stop_max}");
    let (all_max, t_all, _) = max_and_mean(run, 0.0, sc.t_end, f);
    assert!(t_all < 1.0 && (all_max - c.rope_force_max_n).abs() < 1e-6 * all_max);
    // Fig. 15, the slewing mechanism's speed, with the text's motor figures through i₂: the
    // mean 51/i₂ (fitted through q̇₅'s mean) and the peak 57.3/i₂ at 0.4 s (held out). A miss:
    // the crane overshoots through the drive's torsion; asserted +20 % to +35 %, achieved
    // +27.3 % (0.1458 rad/s at 0.29 s).
    let (q6_max, t6, q6_mean) =
        max_and_mean(run, sc.slew_start, sc.slew_stop, |i| run.samples[i].qd[5]);
    assert!(
        (q6_max - c.slew_rate_max_rad_s).abs() < 1e-12 && (t6 - c.slew_rate_max_t_s).abs() < 1e-12
    );
    assert!((q6_mean - c.slew_rate_mean_rad_s).abs() < 1e-4 * q6_mean);
    let over = q6_max / (57.3 / p.i2) - 1.0;
    assert!((0.20..0.35).contains(&over), "{over}");
    // After the brake ("By the 30th second, slewing ceases"): the crane rings on S₂ at up to
    // 80 % of the slewing rate from 1 s after the brake, and decays: asserted the last second
    // below a quarter of it, achieved 16 %.
    assert!(c.slew_rate_after_brake_max_rad_s > 0.5 * q6_mean);
    assert!(c.slew_rate_last_second_max_rad_s < 0.25 * c.slew_rate_after_brake_max_rad_s);
}
