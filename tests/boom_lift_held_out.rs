//! The boom lift's paper rows (issue 26 item 4), on the default model (ideal cylinder, SD1
//! lifting on the basket end, sprung masses at rest at t = 0). The **held-out** rows (used in
//! no calibration and not in the choice of SD1's reading and start; docs/models/boom-lift.md,
//! "Inventory") are recomputed here independently of the model's reactions: the support
//! wrench of the whole machine from the bodies' positions alone, `Σ mᵢ (r̈ᵢ − g⃗)` and its moment
//! with `r̈ᵢ`, `α̈ᵢ` by central differences of the sampled positions (not the model's
//! second-order AD pass), the quasi-static figures from the centre of mass. Each assertion
//! states its asserted margin beside the achieved one; where the model misses the paper, it
//! asserts the recomputed value and the size of the miss.

use lagrangian::kinematics::Kinematics;
use lagrangian::models::boom_lift::scenario::{self, RunOptions, ScenarioRun};
use lagrangian::models::boom_lift::{body, BoomLift, BoomLiftParams, PrescribedBoomLift, BODIES};
use std::sync::OnceLock;

fn run() -> &'static (BoomLift, ScenarioRun) {
    static RUN: OnceLock<(BoomLift, ScenarioRun)> = OnceLock::new();
    RUN.get_or_init(|| {
        let p = BoomLiftParams::jlg_660sj();
        let lift = PrescribedBoomLift::new(p.clone()).unwrap();
        let r = scenario::run_prescribed(&lift, &RunOptions::default()).unwrap();
        (BoomLift::new(p).unwrap(), r)
    })
}

/// Per interior sample: time, the total support force `(F_x, F_y)` and its moment about the
/// front contact (the "front clamp" wrench), from central differences of the bodies' poses. At
/// the flow's breakpoints (the stop times 12 s and 14 s) the prescribed θ̈ jumps and the model
/// samples its right-hand limit, which a central difference would average with the left one:
/// there the second-order forward difference `(2x₀ − 5x₁ + 4x₂ − x₃)/h²` is used.
fn support_wrench_by_differences(l: &BoomLift, r: &ScenarioRun) -> Vec<(f64, f64, f64, f64)> {
    let kinks = l.stop_times();
    let p = l.params();
    let w = l.weights();
    let g = p.gravity;
    let xf = p.supports.front_wheel_x;
    let poses: Vec<_> = r.samples.iter().map(|s| l.bodies(&s.q)).collect();
    (1..r.samples.len() - 1)
        .map(|k| {
            let h = r.samples[k + 1].t - r.samples[k].t;
            assert!((r.samples[k].t - r.samples[k - 1].t - h).abs() < 1e-9);
            let (mut fx, mut fy, mut tz) = (0.0, 0.0, 0.0);
            let at_kink = kinks.iter().any(|&tk| (r.samples[k].t - tk).abs() < 1e-9);
            for b in 0..BODIES {
                let c = &poses[k][b];
                let d2 = |f: &dyn Fn(usize) -> f64| {
                    if at_kink {
                        (2.0 * f(k) - 5.0 * f(k + 1) + 4.0 * f(k + 2) - f(k + 3)) / (h * h)
                    } else {
                        (f(k + 1) - 2.0 * f(k) + f(k - 1)) / (h * h)
                    }
                };
                let xdd = d2(&|j| poses[j][b].x);
                let ydd = d2(&|j| poses[j][b].y);
                let add = d2(&|j| poses[j][b].angle);
                let (m, i) = (w[3 * b], w[3 * b + 2]);
                let (bx, by) = (m * xdd, m * (ydd + g));
                fx += bx;
                fy += by;
                tz += (c.x - xf) * by - c.y * bx + i * add;
            }
            (r.samples[k].t, fx, fy, tz)
        })
        .collect()
}

fn max_by(v: &[(f64, f64, f64, f64)], f: impl Fn(&(f64, f64, f64, f64)) -> f64) -> f64 {
    v.iter().map(f).fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn support_reactions_recomputed_against_the_paper() {
    let (l, r) = run();
    let s = &r.summary;
    let p = l.params();
    let w = l.total_weight();
    let fd = support_wrench_by_differences(l, r);
    // ΣF_y max (Fig. 5's 1.32·10⁵ N read as the frame carrying the whole machine): held out.
    // Recomputed to 0.1 %; against the paper asserted ±3 %, achieved −2.35 % (128 896 N).
    let fy_max = max_by(&fd, |x| x.2);
    assert!(
        (fy_max - s.front_clamp_fy_max).abs() < 1e-3 * fy_max,
        "{fy_max}"
    );
    assert!((fy_max - 1.32e5).abs() / 1.32e5 < 0.03, "{fy_max}");
    // Front + rear peaks (Figs. 5, 7) over W: 1.72 in the paper, a miss no model can close
    // (ΣF_y = W + Σmÿ whatever the split, §7 (a)); ours 1.013: asserted below 1.05.
    assert!(fy_max / w < 1.05 && (1.32e5 + 8.7e4) / w > 1.7);
    // F_x max (text on Fig. 5, ≤ 450 N): held out, a miss. Recomputed to 3 %; ours 233.7 N,
    // −48 %: asserted between 150 N and 450 N (the paper's "up to").
    let fx_max = fd.iter().map(|x| x.1.abs()).fold(0.0, f64::max);
    assert!(
        (fx_max - s.front_clamp_fx_max).abs() < 0.03 * fx_max,
        "{fx_max}"
    );
    assert!((150.0..450.0).contains(&fx_max), "{fx_max}");
    // Front T_z max (Fig. 6, 77 000 N·m): held out, a miss of +84 % (141 704 N·m). Recomputed
    // to 0.5 %; the miss asserted between +70 % and +100 %.
    let tz_max = fd.iter().map(|x| x.3.abs()).fold(0.0, f64::max);
    assert!(
        (tz_max - s.front_clamp_tz_max).abs() < 5e-3 * tz_max,
        "{tz_max}"
    );
    assert!(
        (0.70..1.00).contains(&(tz_max / 77_000.0 - 1.0)),
        "{tz_max}"
    );
    // Front T_z mean over 4–12 s (55 000 N·m): held out, +141 %. Quasi-static W·|x_cg − x_f|
    // from the bodies' centre of mass, asserted to 0.5 % of the model's mean (the plateau's
    // dynamics are small); the centre of mass the paper's figure implies, 55 000/W behind the
    // front axle, against ours.
    let masses: Vec<f64> = (0..BODIES).map(|b| l.weights()[3 * b]).collect();
    let m_total: f64 = masses.iter().sum();
    let x_cg = |q| {
        let poses = l.bodies(q);
        (0..BODIES).map(|b| masses[b] * poses[b].x).sum::<f64>() / m_total
    };
    let xf = p.supports.front_wheel_x;
    let plateau: Vec<f64> = r
        .samples
        .iter()
        .filter(|x| x.t >= 4.0 && x.t <= 12.0)
        .map(|x| w * (xf - x_cg(&x.q)))
        .collect();
    let qs_mean = plateau.iter().sum::<f64>() / plateau.len() as f64;
    assert!(
        (qs_mean - s.front_clamp_tz_mean).abs() < 5e-3 * qs_mean,
        "{qs_mean}"
    );
    assert!(
        (1.3..1.6).contains(&(qs_mean / 55_000.0 - 1.0)),
        "{qs_mean}"
    );
    eprintln!(
        "centre of mass behind the front axle over 4–12 s: ours {:.3} m, the paper's T_z/W {:.3} m",
        qs_mean / w,
        55_000.0 / w
    );
    // ΔT after the stop (text on Fig. 6, ≈ 5000 N·m): held out, a miss of −70 %. Half the
    // peak-to-peak moment over 12–15 s, recomputed to 2 %; the miss asserted −60 % to −80 %,
    // achieved −69.8 % (1 509 N·m).
    let stop: Vec<f64> = fd.iter().filter(|x| x.0 >= 12.0).map(|x| x.3).collect();
    let amp = 0.5
        * (stop.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - stop.iter().cloned().fold(f64::INFINITY, f64::min));
    assert!(
        (amp - s.front_clamp_tz_stop_amplitude).abs() < 0.02 * amp,
        "{amp}"
    );
    assert!((-0.80..-0.60).contains(&(amp / 5000.0 - 1.0)), "{amp}");
    // Rear F_y max (Fig. 7, 87 000 N): held out, −34.6 % (56 909 N). Two point supports:
    // F_y,rear = T_front/(x_r − x_f); recomputed to 0.5 %; the miss asserted −30 % to −40 %.
    let xr = p.supports.rear_wheel_x;
    let rear_max = max_by(&fd, |x| x.3 / (xr - xf));
    assert!(
        (rear_max - s.rear_fy_max).abs() < 5e-3 * rear_max,
        "{rear_max}"
    );
    assert!(
        (-0.40..-0.30).contains(&(rear_max / 87_000.0 - 1.0)),
        "{rear_max}"
    );
}

#[test]
fn shapes_the_paper_describes_hold() {
    // Figs. 9–11, 21 and after-stop figures: the paper's words, asserted on the model (held out;
    // these figures had no part in the choice of SD1's reading).
    let (l, r) = run();
    let s = &r.summary;
    // Fig. 21: a_y "close to 0" over 4–12 s against the start's oscillation: asserted below 5 %
    // of the start's peak, achieved 1.8 % (0.031 against 1.749 m/s²); "drop significantly at
    // the end": the stop's peak below half the start's, achieved 12 %.
    assert!(s.platform_ay_plateau_peak < 0.05 * s.platform_ay_start_peak);
    assert!(s.platform_ay_stop_peak < 0.5 * s.platform_ay_start_peak);
    // Recomputed: the platform's a_y by central differences of its sampled velocity.
    let ay_fd = (1..r.samples.len() - 1)
        .filter(|&k| r.samples[k].t <= 3.0)
        .map(|k| {
            let (a, b) = (&r.samples[k - 1], &r.samples[k + 1]);
            ((b.platform_velocity[1] - a.platform_velocity[1]) / (b.t - a.t)).abs()
        })
        .fold(0.0, f64::max);
    assert!(
        (ay_fd - s.platform_ay_start_peak).abs() < 0.03 * ay_fd,
        "{ay_fd}"
    );
    // Figs. 9–10, the body: with the chassis fixed, the turntable joint carries ΣF less the
    // chassis' weight, so its oscillation is the wheels' (the paper: "similar to those of
    // wheels"), larger at the start than after the stop.
    assert!((s.body_fy_start_amplitude - s.total_fy_start_amplitude).abs() < 1e-6);
    assert!(s.body_fy_stop_amplitude < s.body_fy_start_amplitude);
    // Fig. 11, the body's "inclined curve … due to change of distance of Load Q": the
    // quasi-static moment about the bearing, g·Σ mᵢ (xᵢ − x_b) over the bodies above the
    // chassis, changes between 4 s and 12 s by the model's change to 1 %.
    let p = l.params();
    let xb = p.supports.slew_bearing[0];
    let wts = l.weights();
    let moment = |q| {
        let poses = l.bodies(q);
        (0..BODIES)
            .filter(|&b| b != body::CHASSIS)
            .map(|b| wts[3 * b] * p.gravity * (poses[b].x - xb))
            .sum::<f64>()
    };
    let mean_in = |a: f64, b: f64| {
        let v: Vec<f64> = r
            .samples
            .iter()
            .filter(|x| x.t >= a && x.t <= b)
            .map(|x| moment(&x.q))
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let change = mean_in(11.5, 12.0) - mean_in(3.5, 4.5);
    let ours = s.body_tz_12s - s.body_tz_4s;
    assert!(
        (change - ours).abs() < 0.01 * change.abs(),
        "{change} vs {ours}"
    );
    // Fig. 12: the boom's axial force "is increasing until t = 12 s": achieved +6 537 N.
    assert!(s.boom_axial_force_12s > s.boom_axial_force_4s);
    // Fig. 17: the piston follows the ramp, 50·q_HM1 = 0.045 m/s (an input).
    assert!((s.piston_velocity_plateau - 0.045).abs() < 1e-9);
}
