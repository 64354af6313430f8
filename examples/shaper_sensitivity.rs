//! The sensitivity curves of `docs/shaping.md`: the residual vibration V (in % of the unshaped)
//! that the ZV, ZVD and EI (5 %) shapers leave against the frequency ratio ω/ω_design from 0 to
//! 2, undamped and at ζ = 0.1, and their durations and insensitivity bands.
//!
//! ```text
//! cargo run --example shaper_sensitivity -- [DIR]
//! ```
//!
//! Prints the table; with the `plot` feature (on by default) also writes
//! `DIR/sensitivity.svg` and `DIR/sensitivity_damped.svg` (default `DIR` = `target/shaping`).

use lagrangian::shaping::{Shaper, DEFAULT_VIBRATION_TOLERANCE};

/// The command line, as `--help` shows it.
#[derive(clap::Parser, Debug)]
#[command(
    name = "shaper_sensitivity",
    version,
    about = "The residual vibration of the ZV, ZVD and EI shapers against the frequency ratio\n\
             (docs/shaping.md): prints the table and writes DIR/sensitivity*.svg."
)]
struct Cli {
    /// Output folder for the figures
    #[arg(value_name = "DIR", default_value = "target/shaping")]
    dir: String,
}

// The library's errors, and this example's own: creating its output folder.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let omega = 1.0; // the curves depend on ω/ω_design only
    let ratios: Vec<f64> = (0..=400).map(|i| i as f64 * 0.005).collect();
    let dir = <Cli as clap::Parser>::parse().dir;
    println!("shaper  ζ     duration [T_d]  V ≤ 5 % for ω/ω_design in   width");
    for (zeta, file) in [
        (0.0_f64, "sensitivity.svg"),
        (0.1, "sensitivity_damped.svg"),
    ] {
        let damped_period = 2.0 * std::f64::consts::PI / (omega * (1.0 - zeta * zeta).sqrt());
        let shapers = [
            ("ZV", Shaper::zv(omega, zeta)?),
            ("ZVD", Shaper::zvd(omega, zeta)?),
            (
                "EI 5 %",
                Shaper::ei(omega, zeta, DEFAULT_VIBRATION_TOLERANCE)?,
            ),
        ];
        let mut curves = Vec::new();
        for (name, s) in &shapers {
            let (lo, hi) = s.insensitivity(omega, zeta, 0.05)?;
            println!(
                "{name:7} {zeta:4}  {:6.4}          [{lo:.4}, {hi:.4}]            {:.4}",
                s.duration() / damped_period,
                hi - lo
            );
            let curve = s
                .sensitivity_curve(omega, zeta, &ratios)?
                .into_iter()
                .map(|(r, v)| (r, 100.0 * v))
                .collect::<Vec<_>>();
            curves.push((*name, curve));
        }
        #[cfg(feature = "plot")]
        {
            std::fs::create_dir_all(&dir)
                .map_err(|e| format!("{dir}: cannot create the output folder ({e})"))?;
            let path = std::path::Path::new(&dir).join(file);
            lagrangian::plot::line_chart(
                &path,
                &format!("Residual vibration of input shapers, ζ = {zeta}"),
                "ω / ω_design [-]",
                "V [% of unshaped]",
                &curves,
            )?;
            println!("wrote {}", path.display());
        }
        #[cfg(not(feature = "plot"))]
        let _ = (&dir, file, curves);
    }
    Ok(())
}
