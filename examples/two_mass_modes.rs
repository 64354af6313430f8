//! The worked example of `docs/analysis.md` (modes and frequency response): a two-mass chain
//! with non-proportional damping, its undamped and damped modes, the receptance from a force on
//! mass 1 and its peaks, and a Bode plot.
//!
//! ```text
//! cargo run --example two_mass_modes -- [DIR]
//! ```
//!
//! Prints the tables; with the `plot` feature (on by default) also writes `DIR/bode.svg`
//! (default `DIR` = `target/two_mass_modes`).

use lagrangian::linear::{log_space, Linearization};
use nalgebra::{matrix, SVector};

// The library's errors, and this example's own: creating its output folder.
/// The command line, as `--help` shows it.
#[derive(clap::Parser, Debug)]
#[command(
    name = "two_mass_modes",
    version,
    about = "A two-mass chain with non-proportional damping (docs/analysis.md): prints its\n\
             modes and receptance peaks and, with the `plot` feature, writes DIR/bode.svg."
)]
struct Cli {
    /// Output folder for the Bode plot
    #[arg(value_name = "DIR", default_value = "target/two_mass_modes")]
    dir: String,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cli = <Cli as clap::Parser>::parse();
    // m₁ = 2 kg on k₁ = 300 N/m, c₁ = 1.5 N·s/m to the wall; m₂ = 0.5 kg on k₂ = 120 N/m,
    // c₂ = 0.8 N·s/m to m₁. Coordinates: the displacements x₁, x₂.
    let (m1, m2, k1, k2, c1, c2) = (2.0, 0.5, 300.0, 120.0, 1.5, 0.8);
    let lin = Linearization::<2> {
        t: 0.0,
        q: SVector::zeros(),
        qd: SVector::zeros(),
        qdd: SVector::zeros(),
        mass: matrix![m1, 0.0; 0.0, m2],
        damping: matrix![c1 + c2, -c2; -c2, c2],
        stiffness: matrix![k1 + k2, -k2; -k2, k2],
    };

    println!("undamped modes (K φ = ω² M φ, φᵀMφ = 1):");
    println!("  ω [rad/s]    f [Hz]   kind      φ (x₁, x₂)            KE fraction  modal ζ");
    for m in &lin.undamped_modes()?.modes {
        println!(
            "  {:9.5}  {:8.5}   {:?}  ({:+.5}, {:+.5})  ({:.3}, {:.3})   {:.5}",
            m.omega,
            m.frequency_hz,
            m.kind,
            m.shape[0],
            m.shape[1],
            m.energy_fraction[0],
            m.energy_fraction[1],
            m.modal_damping_ratio
        );
    }

    let damped = lin.damped_modes()?;
    println!("damped modes ((λ²M + λC + K) φ = 0, dominant component of φ = 1):");
    println!("  λ [1/s]                 |λ| [rad/s]  ζ        ω_d [rad/s]  φ of the other coordinate   backward error");
    for m in &damped.modes {
        let other = m.shape[1 - m.dominant_coordinate];
        println!(
            "  {:+.5} {:+.5}i  {:9.5}    {:.5}  {:9.5}    x{}: {:.4} ∠ {:+7.2}°          {:.1e}",
            m.eigenvalue.re,
            m.eigenvalue.im,
            m.natural_frequency,
            m.damping_ratio,
            m.damped_frequency,
            2 - m.dominant_coordinate,
            other.norm(),
            other.arg().to_degrees(),
            m.backward_error
        );
    }

    let grid = log_space(1.0, 100.0, 20_001)?;
    let h = lin.frequency_response(0, &[0, 1], &grid)?;
    for output in [0, 1] {
        for p in h.peaks(output)? {
            println!(
                "peak of |H_{}1|: ω = {:.5} rad/s ({:.5} Hz), |H| = {:.4e} m/N",
                output + 1,
                p.omega,
                p.frequency_hz,
                p.magnitude
            );
        }
    }

    #[cfg(feature = "plot")]
    {
        let dir = &cli.dir;
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{dir}: cannot create the output folder ({e})"))?;
        let path = std::path::Path::new(&dir).join("bode.svg");
        let markers: Vec<f64> = damped
            .underdamped()
            .map(|m| m.damped_frequency_hz)
            .collect();
        lagrangian::plot::bode_plot(
            &path,
            "Two-mass chain: receptance from a force on x₁",
            &h,
            &["H₁₁ = x₁/F₁", "H₂₁ = x₂/F₁"],
            &markers,
        )?;
        println!("wrote {}", path.display());
    }
    #[cfg(not(feature = "plot"))]
    let _ = cli.dir;
    Ok(())
}
