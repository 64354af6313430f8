//! The input shapers on the machine models (issue 17, items 2 and 3): the shaped commands are the
//! convolutions `Shaper::apply` gives, they move the machines as far as the unshaped ones, and
//! they leave less residual vibration than the paper's commands.

use lagrangian::models::boom_lift::{residual_oscillation, scenario, BoomLift, BoomLiftParams};
use lagrangian::models::pile_press::{CommandShapers, PilePress, PilePressParams, Scenario};
use lagrangian::shaping::{Shaper, ShaperKind};
use lagrangian::Error;

#[test]
fn convolution_sums_to_one_and_multiplies_the_residuals() -> Result<(), Error> {
    let a = Shaper::zvd(0.9, 0.03)?;
    let b = Shaper::ei(26.6, 0.05, 0.05)?;
    let c = Shaper::zv(38.0, 0.14)?;
    let abc = a.convolve(&b).convolve(&c);
    let sum: f64 = abc.impulses().iter().map(|i| i.amplitude).sum();
    assert!((sum - 1.0).abs() < 4.0 * f64::EPSILON, "Σ A = {sum}");
    assert_eq!(abc.impulses().len(), 3 * 3 * 2);
    assert!(abc.impulses().windows(2).all(|w| w[0].time < w[1].time));
    let d = a.duration() + b.duration() + c.duration();
    assert!((abc.duration() - d).abs() < 1e-14 * d);
    let mut worst: f64 = 0.0;
    for k in 0..=400 {
        let w = 0.1 * k as f64;
        for zeta in [0.0, 0.05, 0.2] {
            let product = a.residual_vibration(w, zeta)?
                * b.residual_vibration(w, zeta)?
                * c.residual_vibration(w, zeta)?;
            worst = worst.max((abc.residual_vibration(w, zeta)? - product).abs());
        }
    }
    println!("largest |V_abc − V_a·V_b·V_c| = {worst:.1e}");
    assert!(worst < 1e-14);
    // A shaper with itself: equal times merged (ZV∗ZV undamped is ZVD).
    let zv = Shaper::zv(2.0, 0.0)?;
    let twice = zv.convolve(&zv);
    let zvd = Shaper::zvd(2.0, 0.0)?;
    assert_eq!(twice.impulses().len(), 3);
    for (x, y) in twice.impulses().iter().zip(zvd.impulses()) {
        assert!((x.time - y.time).abs() < 1e-15 && (x.amplitude - y.amplitude).abs() < 1e-15);
    }
    Ok(())
}

fn scenario() -> Scenario {
    let mut sc = Scenario::paper();
    sc.output_step = 0.01;
    sc.t_end = 58.0;
    sc
}

#[test]
fn pile_press_shaped_commands_are_the_convolutions() -> Result<(), Error> {
    let p = PilePressParams::zyj860b();
    let plain = PilePress::new(p.clone(), scenario())?;
    let zvd = Shaper::zvd(0.9, 0.03)?;
    let shapers = CommandShapers {
        hoist: Shaper::zv(98.7, 0.18)?,
        slew_start: zvd.clone(),
        slew_stop: zvd.clone(),
    };
    let shaped = PilePress::with_shaped_commands(p, scenario(), &shapers)?;
    // With the same shaper for start and stop the slew reference is the convolution of the whole.
    let slew = zvd.apply(plain.slew_motor().speed_ref())?;
    let hoist = shapers.hoist.apply_to_motor(plain.hoist_motor())?;
    let scale = slew.points().iter().fold(0.0_f64, |m, p| m.max(p.1.abs()));
    for k in 0..=5800 {
        let t = 0.01 * k as f64;
        let d = shaped.slew_motor().speed_ref().value(t) - slew.value(t);
        assert!(d.abs() <= 1e-13 * scale, "slew at {t} s: {d}");
        let d = shaped.hoist_motor().speed_ref().value(t) - hoist.speed_ref().value(t);
        assert!(d.abs() <= 1e-13 * scale, "hoist at {t} s: {d}");
    }
    assert_eq!(shaped.hoist_motor().droop(), plain.hoist_motor().droop());
    // The brakes move with the last ramp of each shaped stop.
    assert_eq!(shaped.slew_brake_engage_time(), 30.0 + zvd.duration());
    assert_eq!(
        shaped.hoist_brake_engage_time(),
        20.0 + shapers.hoist.duration()
    );
    // Same commanded travel: the integrals of the references agree (Σ Aᵢ = 1).
    let (a, b) = (
        shaped.slew_motor().speed_ref().integral(58.0),
        plain.slew_motor().speed_ref().integral(58.0),
    );
    assert!((a - b).abs() < 1e-12 * b, "{a} vs {b}");
    // A shaped stop that does not end before t_end is refused, naming t_end.
    let mut short = scenario();
    short.t_end = 33.0;
    let e = PilePress::with_shaped_commands(PilePressParams::zyj860b(), short, &shapers)
        .expect_err("the shaped stop ends after t_end");
    assert!(e.to_string().contains("t_end"), "{e}");
    Ok(())
}

#[test]
fn pile_press_shaped_slewing_leaves_less_sway() -> Result<(), Error> {
    let p = PilePressParams::zyj860b();
    let plain = PilePress::new(p.clone(), scenario())?;
    let run0 = plain.simulate()?;
    let rope = p.f_q - run0.at(30.0, |s| s.q[1]);
    let residual = |m: &PilePress, r: &lagrangian::models::pile_press::PilePressRun| {
        r.residual_sway(m.slew_stop_end(), m.slew_stop_end() + 8.0)
    };
    let r0 = residual(&plain, &run0)?;
    let s0 = run0.summary(&plain)?;
    let mut ratios = Vec::new();
    for passes in [1, 2] {
        let shapers = CommandShapers::design(&plain, ShaperKind::Zvd, rope, passes)?;
        let m = PilePress::with_shaped_commands(p.clone(), scenario(), &shapers)?;
        let run = m.simulate()?;
        let s = run.summary(&m)?;
        let ratio = residual(&m, &run)? / r0;
        ratios.push(ratio);
        println!(
            "ZVD × {passes}: residual sway {:.3e} rad against {r0:.3e} ({:.1} % lower), k_start \
             {:.4} / {:.4}, k_brake {:.4} / {:.4}, final slew {:.3}° / {:.3}°",
            ratio * r0,
            (1.0 - ratio) * 100.0,
            s.k_dyn_start,
            s0.k_dyn_start,
            s.k_dyn_slew_brake,
            s0.k_dyn_slew_brake,
            s.slew_angle_final_deg,
            s0.slew_angle_final_deg,
        );
        // The shaped reference travels as far as the paper's (the stop moved by the difference
        // of the shapers' centroids), and the shaped slew follows it: the crane turns by
        // ∫ω_ref/i₂ less the motor's slip (0.3 % measured).
        let travel = m.slew_motor().speed_ref().integral(58.0) / p.i2;
        let paper = plain.slew_motor().speed_ref().integral(58.0) / p.i2;
        assert!(
            (travel - paper).abs() < 1e-12 * paper,
            "{travel} vs {paper}"
        );
        let turned = run.samples.last().map_or(f64::NAN, |x| x.q[5]);
        let lift = |r: &lagrangian::models::pile_press::PilePressRun| {
            r.samples.last().map_or(f64::NAN, |x| x.q[1])
        };
        println!(
            "  turned {turned:.5} rad (unshaped {:.5}), the reference's travel {travel:.5} rad; \
             lift {:.5} m (unshaped {:.5})",
            run0.samples.last().map_or(f64::NAN, |x| x.q[5]),
            lift(&run),
            lift(&run0)
        );
        assert!((turned - travel).abs() < 0.005 * travel);
        assert!((lift(&run) - lift(&run0)).abs() < 0.005 * lift(&run0));
        assert!(s.k_dyn_start < s0.k_dyn_start);
        assert!(s.k_dyn_slew_brake <= 1.01, "goal k_brake ≤ 1.01");
    }
    // One pass: below the unshaped, but the 90 % goal is missed (87 % measured).
    assert!(ratios[0] < 0.2, "{ratios:?}");
    // Two passes reach the goal.
    assert!(ratios[1] <= 0.1, "{ratios:?}");
    Ok(())
}

#[test]
fn boom_lift_shaped_flow_leaves_less_oscillation() -> Result<(), Error> {
    for mass in [0.0, 454.0] {
        let mut p = BoomLiftParams::jlg_660sj();
        p.load.mass = mass;
        let lift = BoomLift::new(p)?;
        let zvd = lift.mode_shapers(ShaperKind::Zvd)?;
        assert_eq!(zvd.impulses().len(), 27);
        let t_end = 14.0 + zvd.duration() + 3.5;
        let plain = lift.with_shaped_flow(&Shaper::identity(), &Shaper::identity(), t_end)?;
        let shaped = lift.with_shaped_flow(&zvd, &zvd, t_end)?;
        // The unshaped flow is the paper's; the shaped one carries the same volume.
        assert_eq!(plain.flow(), lift.flow());
        let (v0, v1) = (plain.flow().integral(t_end), shaped.flow().integral(t_end));
        assert!((v0 - v1).abs() < 1e-12 * v0, "{v0} vs {v1}");
        let r0 = scenario::run(&plain, &scenario::RunOptions::default())?;
        let r1 = scenario::run(&shaped, &scenario::RunOptions::default())?;
        let dr = r1.summary.platform_rise - r0.summary.platform_rise;
        println!(
            "load {mass} kg: platform rise {:.6} m, shaped − unshaped {dr:.1e} m",
            r0.summary.platform_rise
        );
        assert!(dr.abs() < 1e-4, "{dr}");
        let t = zvd.duration();
        for (what, f) in [
            (
                "a_y",
                (|s: &_| -> f64 {
                    let s: &lagrangian::models::boom_lift::BoomLiftSample = s;
                    s.platform_acceleration[1]
                }) as fn(&_) -> f64,
            ),
            ("F_y", |s| s.front_wheels.fy),
        ] {
            for (phase, u, w) in [("start", 0.0, t), ("stop", 14.0, 14.0 + t)] {
                let a = residual_oscillation(&r0.samples, u, u + 3.0, f)?;
                let b = residual_oscillation(&r1.samples, w, w + 3.0, f)?;
                println!(
                    "  {what} after the {phase}: {b:.3e} against {a:.3e} ({:.2} % lower)",
                    (1.0 - b / a) * 100.0
                );
                assert!(b <= 0.1 * a, "goal ≥ 90 % less");
            }
        }
    }
    Ok(())
}

/// A start shaper with impulses closer than a riser's ramp (`STEP_RAMP`, 1 ms): the convolved
/// shapers of two modes 0.8 % apart put their middle impulses 0.69 ms apart, as the EI shapers
/// of the boom lift's 5.55 and 6.07 Hz modes do. The flow is still the staircase: at every time
/// outside the ramps it is `q₀` times the sum of the impulses before it, it never falls while it
/// opens, and, with the stop shaped by the same shaper, its volume is the unshaped one.
#[test]
fn boom_lift_shaped_flow_takes_impulses_closer_than_a_riser() -> Result<(), Error> {
    use lagrangian::models::boom_lift::STEP_RAMP;
    let w = 2.0 * std::f64::consts::PI * 6.0;
    let start = Shaper::zv(w, 0.0)?.convolve(&Shaper::zv(w * 1.0083, 0.0)?);
    let imp = start.impulses().to_vec();
    assert_eq!(imp.len(), 4);
    let gap = imp[2].time - imp[1].time;
    assert!(gap > 0.0 && gap < STEP_RAMP, "{gap}");
    let p = BoomLiftParams::jlg_660sj();
    let lift = BoomLift::new(p.clone())?;
    // The stop shaped too, so that the flow's volume is the unshaped one's.
    let shaped = lift.with_shaped_flow(&start, &start, 16.0)?;
    let q0 = lift.flow().value(0.0);
    for k in 0..imp.len() {
        // Halfway between impulse k and the next (or 10 ms after the last).
        let t = imp
            .get(k + 1)
            .map_or(imp[k].time + 0.01, |n| 0.5 * (imp[k].time + n.time));
        if k + 1 < imp.len() && imp[k + 1].time - imp[k].time < STEP_RAMP {
            continue; // inside two overlapping ramps
        }
        let want: f64 = imp[..=k].iter().map(|i| i.amplitude).sum::<f64>() * q0;
        let got = shaped.flow().value(t);
        assert!((got - want).abs() < 1e-15, "t = {t}: {got} vs {want}");
    }
    let flow = p.shaped_flow(&start, &start)?;
    let rising: Vec<_> = flow.iter().take_while(|f| f[0] < 1.0).collect();
    assert!(rising.windows(2).all(|w| w[1][1] >= w[0][1] - 1e-18));
    let (v0, v1) = (lift.flow().integral(16.0), shaped.flow().integral(16.0));
    assert!((v0 - v1).abs() < 1e-12 * v0, "{v0} vs {v1}");
    Ok(())
}
