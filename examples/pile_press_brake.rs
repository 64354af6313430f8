//! What drives the rope force's excess Δ = F_max − F_mean after the slewing brake of the pile
//! press (issue 19 items 4 and 7): a plain sweep of the paper's scenario over the braking
//! instant and the brake torque, the brake law (regularisation speed, engagement ramp), the
//! slewing drive's torsional stiffness S₂, the lift rate (which sets the rope length and so the
//! sway's phase at the brake), and the two readings of the hook stiffness (a²S₁ as printed, S₁).
//! Every table is Markdown, printed as `docs/models/pile-press.md` quotes it.
//!
//! ```text
//! cargo run --release --example pile_press_brake            # all tables, ≈ 130 runs
//! cargo run --release --example pile_press_brake -- --hook  # only the hook-stiffness table
//! ```

use lagrangian::linear::DampedModeKind;
use lagrangian::models::pile_press::comparison::hook_reading_markdown;
use lagrangian::models::pile_press::{HookStiffness, PilePress, PilePressParams, Scenario};
use lagrangian::Error;

/// What one run gives after the slewing brake.
struct Brake {
    delta: f64,
    k: f64,
    t_max: f64,
    q4: f64,
    q4_rate: f64,
}

/// The paper's scenario with the slewing brake at `t_brake` (the run ends 10 s later, the end of
/// the Fig. 21 window), on parameters `p`.
fn brake_run(p: PilePressParams, t_brake: f64) -> Result<Brake, Error> {
    let mut sc = Scenario::paper();
    sc.slew_stop = t_brake;
    sc.t_end = t_brake + 10.0;
    let m = PilePress::new(p, sc)?;
    let run = m.simulate()?;
    let k = run.rope_coefficients(&m)?[1];
    Ok(Brake {
        delta: k.excess,
        k: k.k,
        t_max: k.t_max,
        q4: run.at(t_brake, |s| s.q[3]),
        q4_rate: run.at(t_brake, |s| s.qd[3]),
    })
}

fn with(f: impl FnOnce(&mut PilePressParams)) -> PilePressParams {
    let mut p = PilePressParams::zyj860b();
    f(&mut p);
    p
}

/// Δ against the braking instant (rows) and the brake torque (columns).
fn instant_and_torque() -> Result<(), Error> {
    let instants: Vec<f64> = (0..10).map(|i| 27.0 + 0.5 * i as f64).collect();
    // 0: the motor's own characteristic alone (eq. (23) has no brake term).
    let torques = [
        0.0, 50.0, 100.0, 150.0, 200.0, 300.0, 400.0, 500.0, 600.0, 800.0,
    ];
    println!(
        "### Δ after the slewing brake [N] against the braking instant and the brake torque\n\n\
         Paper: Δ = 258.0 N (theory), 232.4 N (measured), braking at 30 s. q₄ and q̇₄ are the sway \
         across the boom at the braking instant (the default brake, 400 N·m). The brake torque is \
         the brake's alone; the motor's own characteristic, its lever returned, adds up to its \
         relief torque (300 N·m).\n"
    );
    let mut head = String::from("| t_brake [s] | q₄ [rad] | q̇₄ [rad/s] |");
    let mut rule = String::from("|---|---|---|");
    for mb in torques {
        head.push_str(&format!(" {mb:.0} N·m |"));
        rule.push_str("---|");
    }
    println!("{head}\n{rule}");
    for &tb in &instants {
        let mut line = String::new();
        let mut sway = None;
        for mb in torques {
            let b = brake_run(with(|p| p.slew_brake_torque = mb), tb)?;
            if mb == 400.0 {
                sway = Some((b.q4, b.q4_rate));
            }
            line.push_str(&format!(" {:.0} |", b.delta));
        }
        let (q4, q4d) = sway.unwrap_or((f64::NAN, f64::NAN));
        println!("| {tb:.1} | {q4:+.4} | {q4d:+.4} |{line}");
    }
    println!();
    Ok(())
}

/// Δ against the brake law at the paper's 30 s.
fn brake_law() -> Result<(), Error> {
    println!(
        "### Δ against the brake law (braking at 30 s, 400 N·m)\n\n\
         | brake regularisation ω_s [rad/s] | engagement ramp [s] | Δ [N] | k | time of F_max [s] |\n\
         |---|---|---|---|---|"
    );
    for ws in [5.0, 2.0, 1.0, 0.5, 0.2] {
        for ramp in [0.05, 0.2, 0.5, 1.0] {
            let b = brake_run(
                with(|p| {
                    p.slew_brake_slip_speed = ws;
                    p.slew_brake_ramp = ramp;
                }),
                30.0,
            )?;
            println!(
                "| {ws} | {ramp} | {:.1} | {:.4} | {:.2} |",
                b.delta, b.k, b.t_max
            );
        }
    }
    println!();
    Ok(())
}

/// The frequency of the underdamped mode dominated by `coordinate` \[Hz\] (NaN if none).
fn mode_hz(p: &PilePressParams, coordinate: usize) -> Result<f64, Error> {
    let m = PilePress::new(p.clone(), Scenario::paper())?;
    Ok(m.modes()?
        .modes
        .iter()
        .filter(|d| d.kind == DampedModeKind::Underdamped && d.dominant_coordinate == coordinate)
        .map(|d| d.damped_frequency_hz)
        .fold(f64::NAN, f64::max))
}

/// Δ against the slewing drive's torsional stiffness S₂ (the paper's 50 N·m/rad) at 30 s, for
/// both readings of the hook stiffness (the S₁ reading's rope mode, 2.4 Hz, meets the torsional
/// mode at the paper's S₂).
fn torsion() -> Result<(), Error> {
    println!(
        "### Δ against the slewing drive's torsional stiffness (braking at 30 s)\n\n\
         | S₂ [N·m/rad] | torsional mode [Hz] | Δ [N] | k | Δ, hook stiffness S₁ [N] |\n\
         |---|---|---|---|---|"
    );
    for s2 in [12.5, 25.0, 50.0, 100.0, 200.0, 400.0] {
        let p = with(|p| p.s2 = s2);
        let hz = mode_hz(&p, 5)?;
        let b = brake_run(p, 30.0)?;
        let soft = brake_run(
            with(|p| {
                p.s2 = s2;
                p.hook_stiffness = HookStiffness::S1AtHook;
            }),
            30.0,
        )?;
        println!(
            "| {s2} | {hz:.3} | {:.1} | {:.4} | {:.1} |",
            b.delta, b.k, soft.delta
        );
    }
    println!();
    Ok(())
}

/// Δ with the lift rate the paper reports (0.162 m/s, 3.5 m at 20 s) instead of R·52.6 rad/s.
fn lift_rate() -> Result<(), Error> {
    println!(
        "### Δ against the lift rate (braking at 30 s): the rope length sets the sway's phase\n\n\
         | R [m/rad] | pile speed [m/s] | rope at 30 s [m] | q₄ at 30 s [rad] | Δ [N] | k |\n\
         |---|---|---|---|---|---|"
    );
    for r in [0.00176, 0.162 / 52.6] {
        let p = with(|p| p.r = r);
        let m = PilePress::new(p.clone(), Scenario::paper())?;
        let run = m.simulate()?;
        let k = run.rope_coefficients(&m)?[1];
        println!(
            "| {r:.5} | {:.4} | {:.3} | {:+.4} | {:.1} | {:.4} |",
            r * 52.6,
            p.f_q - run.at(30.0, |s| s.q[1]),
            run.at(30.0, |s| s.q[3]),
            k.excess,
            k.k
        );
    }
    println!();
    Ok(())
}

/// The start's time scale and the brake's Δ for both readings of the hook stiffness.
fn hook() -> Result<(), Error> {
    println!("### The two readings of the hook stiffness, on otherwise default parameters\n");
    let mut cols = Vec::new();
    for reading in [HookStiffness::Printed, HookStiffness::S1AtHook] {
        let p = with(|p| p.hook_stiffness = reading);
        let hz = mode_hz(&p, 1)?;
        let m = PilePress::new(p, Scenario::paper())?;
        let s = m.simulate()?.summary(&m)?;
        cols.push((hz, s));
    }
    print!(
        "{}",
        hook_reading_markdown(&cols[0].1, &cols[1].1, [cols[0].0, cols[1].0])
    );
    println!();
    Ok(())
}

fn main() {
    let only_hook = std::env::args().any(|a| a == "--hook");
    let result = if only_hook {
        hook()
    } else {
        println!(
            "## Pile press: what drives the rope force's Δ after the slewing brake\n\n\
             Generated by `cargo run --release --example pile_press_brake` (issue 19 items 4 and \
             7; the paper's scenario, Dopri5, on the defaults except the value varied).\n"
        );
        hook()
            .and_then(|()| instant_and_torque())
            .and_then(|()| brake_law())
            .and_then(|()| torsion())
            .and_then(|()| lift_rate())
    };
    if let Err(e) = result {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
