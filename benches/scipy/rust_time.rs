//! The Rust side of the comparison with SymPy + SciPy, timed the way the script times its own:
//! the CPU time of the process (`clock_gettime(CLOCK_PROCESS_CPUTIME_ID)`, what Python's
//! `time.process_time` reads) for each of `ROUNDS` whole runs of the case
//! `tests/support/pile_press_scipy_case.json` — the shipped model,
//! `PilePress::new(PilePressParams::zyj860b(), Scenario::paper())`, through `SecondOrder`, from
//! its static equilibrium with its stop times,
//! which the case file writes out for the script (`tests/pile_press_scipy_case.rs` checks that
//! they agree) — with Dopri5 at the case's tolerances. Writes
//! `target/scipy-compare/rust.json` (the CPU times, the steps and evaluations, the states at the
//! sample times (segment ends and midpoints) of this run and of the reference run, Dopri5 at rtol = atol = 1e-12), which
//! `benches/scipy/pile_press.py` reads for the errors and the ratio.
//!
//! Run from the repository root (or all of it with `bash benches/scipy/run.sh`):
//! `cargo run --release -p lagrangian-benches --example scipy_rust_time [ROUNDS]`.

#[path = "../../tests/support/pile_press_closed_form.rs"]
mod closed_form;
#[path = "../../tests/support/pile_press_energies.rs"]
mod energies;
#[path = "../../tests/support/pile_press_scipy_case.rs"]
mod scipy_case;

use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use nalgebra::SMatrix;
use scipy_case::{dopri, Case};
use serde_json::json;
use std::hint::black_box;

/// The process's CPU time in seconds, as Python's `time.process_time()`.
fn process_time() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant the libc defines.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_PROCESS_CPUTIME_ID) failed");
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}

fn samples(times: &[f64], xs: &[SMatrix<f64, 6, 2>]) -> serde_json::Value {
    // [q, q̇] column-major: the order of the script's state vector.
    times
        .iter()
        .zip(xs)
        .map(|(t, x)| json!({ "t": t, "x": x.iter().collect::<Vec<_>>() }))
        .collect()
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

fn main() {
    let rounds: usize = match std::env::args().nth(1).map(|a| a.parse()) {
        None => 50,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("usage: scipy_rust_time [ROUNDS > 0]");
            std::process::exit(2);
        }
    };
    if let Err(e) = measure(rounds) {
        eprintln!("scipy_rust_time: {e}");
        std::process::exit(1);
    }
}

fn measure(rounds: usize) -> Result<(), String> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    // Read once: parsed for the run, and copied whole into rust.json so that the script can tell
    // that these figures are for its case.
    let case_path = std::path::Path::new(root).join(scipy_case::CASE_FILE);
    let in_file = |e: String| format!("{}: {e}", case_path.display());
    let case_text = std::fs::read_to_string(&case_path).map_err(|e| in_file(e.to_string()))?;
    let case = Case::parse(&case_text).map_err(in_file)?;
    let case_json: serde_json::Value =
        serde_json::from_str(&case_text).map_err(|e| in_file(e.to_string()))?;
    let model =
        PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).map_err(|e| e.to_string())?;
    // The file is the shipped scenario (the test checks every number); refuse a stale one here
    // too, where it would go unnoticed.
    case.check_shipped(&model)?;
    let times = case.sample_times();
    let (reference, ref_stats) = case.run(&model, &dopri(1e-12, 1e-12))?;
    let solver = dopri(case.rtol, case.atol);
    let (run, stats) = case.run(&model, &solver)?;
    let mut cpu = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let c0 = process_time();
        black_box(case.run(&model, black_box(&solver))?);
        cpu.push(process_time() - c0);
    }
    let worst = case.worst_error(&run, &reference);
    println!(
        "reference Dopri5 rtol = atol = 1e-12: {} steps, {} evaluations",
        ref_stats.accepted, ref_stats.rhs_evals
    );
    println!(
        "Dopri5 rtol = {} atol = {}: {} steps ({} rejected), {} evaluations; worst position error \
         at the {} sample times (segment ends and midpoints) {worst:.2e} m",
        case.rtol,
        case.atol,
        stats.accepted,
        stats.rejected,
        stats.rhs_evals,
        times.len()
    );
    let m = median(&cpu);
    println!(
        "CPU per run over {rounds} rounds: median {:.3} ms (min {:.3}, max {:.3}); {:.3} µs per \
         evaluation, integrator included",
        1e3 * m,
        1e3 * cpu.iter().copied().fold(f64::INFINITY, f64::min),
        1e3 * cpu.iter().copied().fold(0.0, f64::max),
        1e6 * m / stats.rhs_evals as f64
    );
    let end = run[run.len() - 1];
    println!("end state [q | q̇]: {:?}", end.iter().collect::<Vec<_>>());
    let out = json!({
        "case": case_json,
        "model": "PilePress::new(PilePressParams::zyj860b(), Scenario::paper()) (the shipped model)",
        "rtol": case.rtol,
        "atol": case.atol,
        "steps": stats.accepted,
        "rejected": stats.rejected,
        "evaluations": stats.rhs_evals,
        "cpu_seconds": cpu,
        "run": samples(&times, &run),
        "reference_steps": ref_stats.accepted,
        "reference": samples(&times, &reference),
    });
    let dir = std::path::Path::new(root).join("target/scipy-compare");
    let path = dir.join("rust.json");
    let text = serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(&dir)
        .and_then(|()| std::fs::write(&path, text))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}
