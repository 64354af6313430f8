//! The command line of the parameter-study examples (`pile_press_study`, `boom_lift_study`, and
//! `pile_press --study FILE.toml`): runs a study file with `lagrangian::study::machines::run_file`,
//! one shard of it, or the merge of its shards, and prints what the results say.

use lagrangian::study::figure::Cells;
use lagrangian::study::machines::{files_to_write, run_file, FileRun};
use lagrangian::study::{Progress, Shard, StudyResults};
use lagrangian::Error;
use std::path::{Path, PathBuf};

/// The options after the program name (the `--help` header is each example's own: [`main`]).
#[derive(clap::Parser, Debug)]
#[command(version, long_about = None)]
pub struct StudyArgs {
    /// The study file [default: the example's own, docs/studies/<name>.toml]
    #[arg(long, value_name = "FILE.toml")]
    pub study: Option<PathBuf>,
    /// Output folder for the CSV, schema, Parquet (feature `parquet`) and SVG files [default:
    /// target/studies, whose previous results are replaced]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Overwrite this study's results already in --out (without it, a named --out that holds
    /// them is refused and nothing is run)
    #[arg(long)]
    pub force: bool,
    /// Worker threads [default: RAYON_NUM_THREADS, else every core]
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Run shard K of N (K from 0) and write <name>.shard-K-of-N.csv and its identity file;
    /// without it, the array-job index of Slurm (SLURM_ARRAY_TASK_ID/_COUNT) or a Kubernetes
    /// Indexed Job (JOB_COMPLETION_INDEX with STUDY_SHARD_COUNT) is used if set
    #[arg(long, value_name = "K/N", conflicts_with = "merge")]
    pub shard: Option<String>,
    /// Merge the N shard files in --out into <name>.csv (checks every case is present once and
    /// that every shard is of this study: study file, parameters, crate version), draw the
    /// figures, and exit
    #[arg(long, value_name = "N")]
    pub merge: Option<usize>,
    /// No progress bar (it shows on a terminal for studies longer than 2 s)
    #[arg(long)]
    pub quiet: bool,
}

/// The `main` of a study example: its command line, and `docs/studies/<name>.toml` without
/// `--study`; exits with status 1 and the error's message on failure (2 for a bad command line).
#[allow(dead_code)] // used by the study examples, not by pile_press
pub fn main(name: &str) {
    use clap::{CommandFactory, FromArgMatches};
    let (bin, machine) = match name {
        "pile_press" => (
            "pile_press_study",
            "the ZYJ860B pile-press crane: the rope-fall force's dynamic coefficients \
                         against the hoist ramp and the slewing-brake torque",
        ),
        _ => (
            "boom_lift_study",
            "the JLG 660SJ boom lift: the front wheels' peak reaction against the flow's \
              ramp-in and the basket load",
        ),
    };
    let about = format!(
        "Parameter study of {machine} (docs/studies.md), on every core, with shards for array \
         jobs and their checked merge. Without --study: docs/studies/{name}.toml."
    );
    let matches = StudyArgs::command().name(bin).about(about).get_matches();
    let args = StudyArgs::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    let default = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs/studies")
        .join(format!("{name}.toml"));
    if let Err(e) = run(&args, &default) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

/// Runs the study the arguments name (`default_study` without `--study`), prints its summary
/// and, for the whole study, what it says.
pub fn run(args: &StudyArgs, default_study: &Path) -> Result<(), Error> {
    let shard = match &args.shard {
        Some(s) => Some(Shard::parse(s)?),
        None if args.merge.is_none() => Shard::from_env()?,
        None => None,
    };
    let how = FileRun {
        out: args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("target/studies")),
        threads: args.threads.unwrap_or(0),
        progress: if args.quiet {
            Progress::Quiet
        } else {
            Progress::Auto
        },
        shard,
        merge: args.merge,
    };
    let path = args.study.as_deref().unwrap_or(default_study);
    if args.out.is_some() && !args.force {
        let existing: Vec<String> = files_to_write(path, &how)?
            .into_iter()
            .filter(|f| f.exists())
            .filter_map(|f| Some(f.file_name()?.to_string_lossy().into_owned()))
            .collect();
        if !existing.is_empty() {
            return Err(Error::OutputFile {
                path: how.out.display().to_string(),
                message: format!(
                    "`--out` already holds this study's results ({}); nothing was run. Pass \
                     --force to overwrite them, or choose another --out",
                    existing.join(", ")
                ),
            });
        }
    }
    let report = run_file(path, &how)?;
    let r = &report.results;
    println!(
        "study `{}` ({}): {}",
        report.spec.name,
        path.display(),
        r.summary_line()
    );
    for f in &report.written {
        println!("  wrote {}", f.display());
    }
    for row in r.rows.iter().filter(|r| r.outcome.is_err()).take(5) {
        if let Err(e) = &row.outcome {
            println!(
                "  case {} {:?} failed (t reached {}): {}",
                row.case,
                row.params,
                e.t_reached.map_or("–".into(), |t| format!("{t} s")),
                e.message
            );
        }
    }
    if shard.is_none() {
        match report.spec.model.as_str() {
            "pile_press" => pile_press_findings(r),
            "boom_lift" => boom_lift_findings(r),
            _ => {}
        }
    }
    Ok(())
}

/// Output `z` over the grid of `x` and `y`.
fn table(r: &StudyResults, x: &str, y: &str, z: &str) -> Option<Cells> {
    lagrangian::study::figure::cells(r, x, y, z).ok()
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        })
}

/// The pile press: how k at the start depends on the hoist ramp, how k after the slewing brake
/// depends on the brake torque, and the largest brake torque of the grid that keeps k after the
/// brake below a few limits.
fn pile_press_findings(r: &StudyResults) {
    let (ramp, torque) = ("scenario.hoist_ramp", "params.slew_brake_torque");
    let Some(Cells {
        x: ramps,
        y: torques,
        z: k0,
    }) = table(r, ramp, torque, "k_dyn_start")
    else {
        return;
    };
    let Some(Cells { x: _, y: _, z: k1 }) = table(r, ramp, torque, "k_dyn_slew_brake") else {
        return;
    };
    println!("\nk at the start against the hoist ramp (its range over the brake torques):");
    println!("| hoist ramp [s] | k_start min | k_start max |");
    println!("|---:|---:|---:|");
    for (ix, t) in ramps.iter().enumerate().step_by(3) {
        let (a, b) = range(k0.iter().map(|row| row[ix]));
        println!("| {t:.3} | {a:.4} | {b:.4} |");
    }
    println!(
        "\nk after the slewing brake against the brake torque (its range over the hoist ramps):"
    );
    println!("| brake torque [N·m] | k_brake min | k_brake max |");
    println!("|---:|---:|---:|");
    for (iy, m) in torques.iter().enumerate().step_by(2) {
        let (a, b) = range(k1[iy].iter().copied());
        println!("| {m:.0} | {a:.4} | {b:.4} |");
    }
    println!("\nThe largest brake torque of the grid with k_brake ≤ limit at that and every smaller torque, for every hoist ramp:");
    println!("| limit | brake torque [N·m] |");
    println!("|---:|---:|");
    for limit in [1.010, 1.0125, 1.015, 1.0165] {
        let ok = |iy: usize| k1[iy].iter().all(|&k| k.is_finite() && k <= limit);
        let n = (0..torques.len()).take_while(|&iy| ok(iy)).count();
        let text = if n == 0 {
            format!("none (k_brake > {limit} already at {} N·m)", torques[0])
        } else {
            format!("{:.0}", torques[n - 1])
        };
        println!("| {limit} | {text} |");
    }
}

/// The boom lift: the front wheels' peak reaction and its ratio to the static reaction against
/// the flow's ramp-in and the basket load.
fn boom_lift_findings(r: &StudyResults) {
    let (ramp, load) = ("scenario.flow_ramp_in", "load.mass");
    let Some(Cells {
        x: ramps,
        y: loads,
        z: peak,
    }) = table(r, ramp, load, "front_fy_max")
    else {
        return;
    };
    let Some(Cells {
        x: _,
        y: _,
        z: factor,
    }) = table(r, ramp, load, "front_fy_dynamic_factor")
    else {
        return;
    };
    let Some(Cells { x: _, y: _, z: amp }) = table(r, ramp, load, "front_fy_start_amplitude")
    else {
        return;
    };
    println!("\nFront-wheel peak reaction [N] / peak ÷ static [-] / start-up amplitude [N]:");
    let picks: Vec<usize> = (0..ramps.len())
        .step_by(4)
        .chain([ramps.len() - 1])
        .collect();
    print!("| load [kg] \\ ramp-in [s] |");
    for &ix in &picks {
        print!(" {:.2} |", ramps[ix]);
    }
    println!();
    println!("|---:|{}", "---:|".repeat(picks.len()));
    for iy in (0..loads.len()).step_by(4).chain([loads.len() - 1]) {
        print!("| {:.0} |", loads[iy]);
        for &ix in &picks {
            print!(
                " {:.0} / {:.4} / {:.0} |",
                peak[iy][ix], factor[iy][ix], amp[iy][ix]
            );
        }
        println!();
    }
}

/// `pile_press --study FILE.toml [--out DIR] [--force]`: the study of `path` with the defaults
/// of the other options.
#[allow(dead_code)] // used by pile_press, not by the study examples
pub fn run_path(path: &Path, out: Option<PathBuf>, force: bool) -> Result<(), Error> {
    let args = StudyArgs {
        study: Some(path.to_path_buf()),
        out,
        force,
        threads: None,
        shard: None,
        merge: None,
        quiet: false,
    };
    run(&args, path)
}
