//! The ZYJ860B pile-press crane lifting and slewing a pile at the same time (seed 000, section
//! 2.2.3): runs the paper's scenario, prints the comparison with the paper (Tables 1–4 and the
//! values quoted in the text, each row with its reason), and writes every output as CSV, a JSON
//! summary and SVG plots equivalent to the paper's Figs. 4–17 and 20–25.
//!
//! ```text
//! cargo run --release --example pile_press -- [--out DIR] [--params FILE.toml] [--force]
//!     [--solver auto|dopri5|rodas4] [--shaper none|zv|zvd|ei]
//! cargo run --release --example pile_press -- --write-params FILE.toml [--force]
//! ```
//!
//! - `--out DIR`: output folder (default `target/pile_press`, replaced on every run); a folder
//!   given here is checked before the run and its results are not overwritten without `--force`.
//! - `--params FILE.toml`: a TOML file with `[params]` and/or `[scenario]` tables whose keys
//!   override the defaults; an unknown key or a bad value is an error naming it, and nothing is run.
//! - `--write-params FILE.toml`: writes the full defaults, commented with units, and exits.
//! - `--solver`: `dopri5` (Dormand–Prince, rtol = atol = 1e-9, the model's `simulate`),
//!   `rodas4` (the L-stable Rosenbrock method with the exact Jacobian, rtol = atol = 1e-8), or
//!   `auto` (the default): Dopri5, and Rodas4 instead when Dopri5's stiffness test fires (said
//!   on stdout; the Dopri5 run is then discarded). For a model known to be stiff (a slewing
//!   brake regularised at 0.01 rad/s, `PilePressParams::zyj860b_stiff`) choose `rodas4`.
//! - `--shaper zv|zvd|ei`: also runs the scenario with the hoist and slewing references shaped
//!   for the computed rope and sway modes (one and two passes of the slewing shapers, and the
//!   rope ±20 % at the slew stop) against the unshaped one, extended to the same end: prints a
//!   table, adds `shaping` to summary.json, writes fig_shaping_sway.svg and
//!   fig_shaping_rope_force.svg (docs/shaping.md). `none` (the default) runs the paper's only.
//! - `--help`, `--version`.

#[cfg(not(all(feature = "plot", feature = "io")))]
fn main() {
    eprintln!(
        "the pile_press example needs the `plot` and `io` features (on by default; \
         `--features plot,io` with `--no-default-features`)"
    );
    std::process::exit(2);
}

#[cfg(all(feature = "plot", feature = "io"))]
#[path = "support/cli.rs"]
mod cli;

#[cfg(all(feature = "plot", feature = "io", feature = "parallel"))]
#[path = "support/study_cli.rs"]
mod study_cli;

#[cfg(all(feature = "plot", feature = "io"))]
fn main() {
    if let Err(e) = app::run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

#[cfg(all(feature = "plot", feature = "io"))]
mod app {
    use super::cli::{write_file as write, AppError, ShaperChoice, SolverChoice};
    use lagrangian::integrate::{Dopri5, Options, Rodas4};
    use lagrangian::models::pile_press::config::{defaults_toml, read_config, PilePressConfig};
    use lagrangian::models::pile_press::{PilePress, PilePressRun, Sample, Summary};
    use lagrangian::output::{CsvTable, Derivative, RunMetadata, SolverMetadata};
    use lagrangian::plot::Reference;
    use lagrangian::Error;
    use std::path::{Path, PathBuf};

    fn io_err(path: &Path, e: impl std::fmt::Display) -> AppError {
        AppError::file(path, e)
    }

    /// Where the results go without `--out`.
    const DEFAULT_OUT: &str = "target/pile_press";

    /// The command line, as `--help` shows it.
    #[derive(clap::Parser, Debug)]
    #[command(
        name = "pile_press",
        version,
        about = "The ZYJ860B pile-press crane (6 DOF) lifting and slewing a pile, the scenario of\n\
                 the paper (seed 000, 45 s): prints the comparison with Tables 1-3 and writes\n\
                 pile_press.csv, summary.json, comparison.md and the figures as SVG.",
        after_help = super::cli::after_help(PARAMS_HELP)
    )]
    struct Cli {
        /// Output folder [default: target/pile_press]
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Override the defaults with the [params] and [scenario] keys of this file
        #[arg(long, value_name = "FILE.toml")]
        params: Option<PathBuf>,
        /// Write the defaults, commented with units, to this file and exit
        #[arg(long, value_name = "FILE.toml", conflicts_with_all = ["out", "params"])]
        write_params: Option<PathBuf>,
        /// Overwrite the results in --out DIR, or the --write-params file
        #[arg(long)]
        force: bool,
        /// The integrator: auto = Dopri5, or Rodas4 where Dopri5's stiffness test fires
        #[arg(long, value_enum, default_value_t = SolverChoice::Auto)]
        solver: SolverChoice,
        /// Shape the slewing start and stop and the hoist command for the computed sway and
        /// rope modes, and compare with the unshaped scenario (table, summary.json `shaping`,
        /// fig_shaping_*.svg)
        #[arg(long, value_enum, default_value_t = ShaperChoice::None)]
        shaper: ShaperChoice,
        /// Run the parameter study of this file instead, into --out [default: target/studies]
        /// (docs/studies.md; needs --features parallel)
        #[arg(long, value_name = "FILE.toml", conflicts_with_all = ["params", "write_params"])]
        study: Option<PathBuf>,
    }

    /// The integrators' settings `(rtol, atol, max_step)`, as run and as summary.json's
    /// `metadata.solver` records them: the library's, as `PilePress::simulate_auto` runs them.
    use lagrangian::models::pile_press::{
        AutoSolver, DOPRI5_SETTINGS as DOPRI5, RODAS4_SETTINGS as RODAS4,
    };

    /// summary.json's record of the integrator `method` (`Dopri5` or `Rodas4`).
    fn solver_metadata(method: &str) -> SolverMetadata {
        let (rtol, atol, max_step) = if method == "Rodas4" { RODAS4 } else { DOPRI5 };
        SolverMetadata {
            method: method.into(),
            rtol,
            atol,
            max_step_s: Some(max_step),
        }
    }

    /// The scenario with the chosen integrator; `auto` says on stdout when it switches.
    fn simulate(
        model: &PilePress,
        choice: SolverChoice,
    ) -> Result<(PilePressRun, &'static str), lagrangian::models::SimulationFailure<PilePressRun>>
    {
        let options = |(rtol, atol, max_step): (f64, f64, f64)| {
            Options::default().rtol(rtol).atol(atol).max_step(max_step)
        };
        let rodas4 = || {
            let solver = Rodas4::new(options(RODAS4)).expect("valid options");
            model.simulate_with(&solver).map(|run| (run, "Rodas4"))
        };
        let dopri5 = || {
            let solver = Dopri5::new(options(DOPRI5)).expect("valid options");
            model.simulate_with(&solver)
        };
        match choice {
            SolverChoice::Dopri5 => dopri5().map(|run| (run, "Dopri5")),
            SolverChoice::Rodas4 => rodas4(),
            SolverChoice::Auto => model.simulate_auto().map(|(run, chosen)| match chosen {
                AutoSolver::Dopri5 => (run, "Dopri5"),
                AutoSolver::Rodas4 {
                    stiffness_at,
                    dopri5_steps,
                } => {
                    println!(
                        "Dopri5's stiffness test fired at t = {stiffness_at:.2} s ({dopri5_steps} \
                         steps): running Rodas4 instead (--solver dopri5 keeps Dopri5)"
                    );
                    (run, "Rodas4")
                }
            }),
        }
    }

    /// `--help` after the options, before the overwrite rule: what the parameter files hold.
    const PARAMS_HELP: &str =
        "Parameter files: --write-params writes every model parameter and scenario setting;\n\
         edit any subset and pass it back with --params. An unknown key or a bad value is an\n\
         error naming it, and nothing is run.";

    struct Args {
        out: PathBuf,
        params: Option<PathBuf>,
        write_params: Option<PathBuf>,
        solver: SolverChoice,
        shaper: ShaperChoice,
    }

    /// The files a run writes into `--out` (`fig*.svg` covers the figures).
    fn is_result(name: &str) -> bool {
        matches!(name, "summary.json" | "pile_press.csv" | "comparison.md")
            || (name.starts_with("fig") && name.ends_with(".svg"))
    }

    /// Parses the command line (clap exits with its message and status 2 on a bad one) and checks
    /// where the results will go, before any file is read or anything is run.
    fn parse_args() -> Result<Args, AppError> {
        let cli = <Cli as clap::Parser>::parse();
        if let Some(study) = &cli.study {
            // The study's own command line (examples/support/study_cli.rs) with its defaults.
            #[cfg(feature = "parallel")]
            super::study_cli::run_path(study, cli.out.clone(), cli.force)?;
            #[cfg(feature = "parallel")]
            std::process::exit(0);
            #[cfg(not(feature = "parallel"))]
            return Err(AppError::CommandLine(format!(
                "--study {}: a study needs the `parallel` feature (--features parallel)",
                study.display()
            )));
        }
        match &cli.write_params {
            Some(path) => super::cli::check_new_file(path, cli.force)?,
            None => {
                let out = cli.out.as_deref().unwrap_or(Path::new(DEFAULT_OUT));
                super::cli::prepare_out_dir(out, cli.force || cli.out.is_none(), is_result)?;
            }
        }
        Ok(Args {
            out: cli.out.unwrap_or_else(|| PathBuf::from(DEFAULT_OUT)),
            params: cli.params,
            write_params: cli.write_params,
            solver: cli.solver,
            shaper: cli.shaper,
        })
    }

    pub fn run() -> Result<(), AppError> {
        let args = parse_args()?;
        if let Some(path) = &args.write_params {
            write(path, &defaults_toml()?)?;
            println!("wrote the default parameters to {}", path.display());
            return Ok(());
        }
        let config = match &args.params {
            Some(path) => read_config(path)?,
            None => PilePressConfig::default(),
        };
        let model = PilePress::new(config.params, config.scenario)?;
        // What the summary needs is checked before running, not after.
        model.scenario().validate_summary()?;
        // The effective parameters (the file's over the defaults) and when the run started;
        // the solver is the one that ran, filled in below.
        let effective = PilePressConfig {
            params: model.params().clone(),
            scenario: model.scenario().clone(),
        };
        let mut metadata = RunMetadata::now(
            solver_metadata(if args.solver == SolverChoice::Rodas4 {
                "Rodas4"
            } else {
                "Dopri5"
            }),
            args.params.as_deref(),
            &effective,
        );
        let started = std::time::Instant::now();
        let (run, solver) = match simulate(&model, args.solver) {
            Ok(run) => run,
            Err(f) => return Err(write_failure(&args.out, &f.partial, f.error, &metadata).into()),
        };
        metadata.solver = solver_metadata(solver);
        let elapsed = started.elapsed();
        let summary = match run.summary(&model) {
            Ok(s) => s,
            Err(e) => return Err(write_failure(&args.out, &run, e, &metadata).into()),
        };
        std::fs::create_dir_all(&args.out).map_err(|e| io_err(&args.out, e))?;
        let table = match comparison(&model, &run, &summary) {
            Ok(t) => t,
            Err(e) => return Err(write_failure(&args.out, &run, e, &metadata).into()),
        };
        print!("{table}");
        println!(
            "\n{} samples, {solver}: {} accepted steps ({} rejected), {} right-hand sides, {} \
             Jacobians, {:.0} ms",
            summary.samples,
            run.stats.accepted,
            run.stats.rejected,
            run.stats.rhs_evals,
            run.stats.jacobian_evals,
            elapsed.as_secs_f64() * 1e3
        );
        if let Some(t) = run.stats.stiffness_detected_at {
            println!(
                "Dopri5's stiffness test fired from t = {t:.2} s: the step is limited by \
                 stability from there on (see docs/performance.md)"
            );
        }
        let modes = lagrangian::linear::format_mode_table(&summary.modes);
        println!("\nSmall-oscillation modes about the static state (t = 0, damped):\n\n{modes}");
        write(
            &args.out.join("comparison.md"),
            &format!("{table}\n{modes}"),
        )?;
        write_csv(&args.out.join("pile_press.csv"), &run)?;
        let mut top = serde_json::to_value(&summary)
            .map_err(|e| io_err(&args.out.join("summary.json"), e))?;
        if let Some(t) = top.as_object_mut() {
            let m = serde_json::to_value(&metadata)
                .map_err(|e| io_err(&args.out.join("summary.json"), e))?;
            t.insert("metadata".into(), m);
        }
        if let Some(kind) = args.shaper.kind() {
            let shaping = shaping::compare(&args.out, &model, &run, kind)?;
            if let Some(t) = top.as_object_mut() {
                t.insert("shaping".into(), shaping);
            }
        }
        let json = serde_json::to_string_pretty(&top)
            .map_err(|e| io_err(&args.out.join("summary.json"), e))?;
        write(&args.out.join("summary.json"), &json)?;
        plots(&args.out, &model, &run, &summary)?;
        bode(&args.out, &model)?;
        println!("wrote {}", args.out.display());
        Ok(())
    }

    /// On a failed run or summary: writes what was computed (the CSV up to the failure and a
    /// summary.json with the error) and returns the error, for a non-zero exit. A failure to
    /// write is reported besides, the run's error is the one returned.
    fn write_failure(
        out: &Path,
        run: &PilePressRun,
        error: Error,
        metadata: &RunMetadata<&PilePressConfig>,
    ) -> Error {
        let written = std::fs::create_dir_all(out)
            .map_err(|e| io_err(out, e))
            .and_then(|()| Ok(write_csv(&out.join("pile_press.csv"), run)?))
            .and_then(|()| {
                let json = serde_json::json!({
                    "error": error.to_string(),
                    "t_error_s": error.time(),
                    "t_reached_s": run.samples.last().map(|s| s.t),
                    "samples": run.samples.len(),
                    "integrator": {
                        "accepted": run.stats.accepted, "rejected": run.stats.rejected,
                        "stage_failures": run.stats.stage_failures,
                        "rhs_evals": run.stats.rhs_evals,
                    },
                    "metadata": metadata,
                });
                let path = out.join("summary.json");
                let text = serde_json::to_string_pretty(&json).map_err(|e| io_err(&path, e))?;
                write(&path, &text)
            });
        match written {
            Ok(()) => eprintln!(
                "the run failed; wrote the {} samples computed and the error to {}",
                run.samples.len(),
                out.display()
            ),
            Err(e) => eprintln!("the run failed, and writing what was computed failed too: {e}"),
        }
        error
    }

    /// `--shaper`: the shaped scenario against the unshaped one.
    mod shaping {
        use lagrangian::models::pile_press::{CommandShapers, PilePress, PilePressRun, Summary};
        use lagrangian::shaping::ShaperKind;
        use lagrangian::Error;
        use serde_json::{json, Value};
        use std::path::Path;

        /// The window after the slewing stop over which the residual sway is measured \[s\]:
        /// longer than one sway period (7.0 s at the longest rope compared, 12.2 m).
        const RESIDUAL_WINDOW: f64 = 8.0;

        struct Case {
            label: String,
            model: PilePress,
            run: PilePressRun,
            summary: Summary,
            residual: f64,
        }

        fn case(label: String, model: PilePress) -> Result<Case, Error> {
            let run = model.simulate()?;
            let summary = run.summary(&model)?;
            let from = model.slew_stop_end();
            let residual = run.residual_sway(from, from + RESIDUAL_WINDOW)?;
            Ok(Case {
                label,
                model,
                run,
                summary,
                residual,
            })
        }

        fn footstep_ranges(run: &PilePressRun, dynamic: bool) -> Vec<[f64; 2]> {
            (0..4)
                .map(|j| {
                    let y = run.column(|s| {
                        if dynamic {
                            s.footsteps_dynamic[j]
                        } else {
                            s.footsteps[j]
                        }
                    });
                    let lo = y.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    [lo, hi]
                })
                .collect()
        }

        fn to_json(c: &Case, reference: Option<&Case>) -> Value {
            json!({
                "label": c.label,
                "rope_length_at_slew_stop_m": c.model.params().f_q - c.run.at(c.model.scenario().slew_stop, |s| s.q[1]),
                "residual_sway_rad": c.residual,
                "residual_sway_reduction_percent": reference.map(|r| (1.0 - c.residual / r.residual) * 100.0),
                "residual_window_s": [c.model.slew_stop_end(), c.model.slew_stop_end() + RESIDUAL_WINDOW],
                "k_start": c.summary.k_dyn_start,
                "k_brake": c.summary.k_dyn_slew_brake,
                "slew_brake_engages_s": c.model.slew_brake_engage_time(),
                "slew_stop_ends_s": c.model.slew_stop_end(),
                "slew_angle_final_deg": c.summary.slew_angle_final_deg,
                "pile_lift_final_m": c.run.samples.last().map(|s| s.q[1]),
                "footstep_range_N": footstep_ranges(&c.run, false),
                "footstep_range_dynamic_N": footstep_ranges(&c.run, true),
            })
        }

        /// Runs the unshaped scenario (extended to cover the shaped stop and the window after it),
        /// the shaped one with one and two passes of the slewing shapers, and the two-pass
        /// shapers with the rope ±20 % longer at the slew stop; prints the table, writes the
        /// figures and returns summary.json's `shaping`.
        pub fn compare(
            out: &Path,
            model: &PilePress,
            run: &PilePressRun,
            kind: ShaperKind,
        ) -> Result<Value, Error> {
            let (p, sc) = (model.params(), model.scenario());
            let rope = p.f_q - run.at(sc.slew_stop, |s| s.q[1]);
            let one = CommandShapers::design(model, kind, rope, 1)?;
            let two = CommandShapers::design(model, kind, rope, 2)?;
            let mut ext = sc.clone();
            ext.t_end = sc.t_end.max(
                sc.slew_stop
                    + two.slew_stop.duration()
                    + sc.slew_stop_ramp.max(p.slew_brake_ramp)
                    + RESIDUAL_WINDOW
                    + 2.0,
            );
            let build = |f_q: f64, shapers: &CommandShapers| {
                let mut q = p.clone();
                q.f_q = f_q;
                PilePress::with_shaped_commands(q, ext.clone(), shapers)
            };
            let none = CommandShapers::none();
            let plain = case("unshaped".into(), build(p.f_q, &none)?)?;
            let shaped1 = case(format!("{kind:?}, 1 pass"), build(p.f_q, &one)?)?;
            let shaped2 = case(format!("{kind:?}, 2 passes"), build(p.f_q, &two)?)?;
            let mut robustness = Vec::new();
            println!(
                "\nInput shaping ({kind:?}; slewing shapers designed at the rope length {rope:.3} m at \
                 the stop, rope mode for the hoist):\n"
            );
            println!(
                "| case | residual sway [rad] | reduction | k_start | k_brake | slew stop ends [s] | \
                 final q6 [°] |"
            );
            println!("|---|---|---|---|---|---|---|");
            let line = |c: &Case, r: &Case| {
                println!(
                    "| {} | {:.3e} | {:.1} % | {:.4} | {:.4} | {:.2} | {:.3} |",
                    c.label,
                    c.residual,
                    (1.0 - c.residual / r.residual) * 100.0,
                    c.summary.k_dyn_start,
                    c.summary.k_dyn_slew_brake,
                    c.model.slew_stop_end(),
                    c.summary.slew_angle_final_deg
                )
            };
            for c in [&plain, &shaped1, &shaped2] {
                line(c, &plain);
            }
            for factor in [0.8, 1.2] {
                let f_q = p.f_q + (factor - 1.0) * rope;
                let base = case(format!("unshaped, rope ×{factor}"), build(f_q, &none)?)?;
                let shaped = case(
                    format!("{kind:?} 2 passes, rope ×{factor}"),
                    build(f_q, &two)?,
                )?;
                line(&base, &base);
                line(&shaped, &base);
                robustness.push(json!({
                    "rope_length_factor": factor,
                    "unshaped": to_json(&base, None),
                    "shaped": to_json(&shaped, Some(&base)),
                }));
            }
            figures(out, &plain, &shaped2)?;
            let shaper = |s: &lagrangian::shaping::Shaper| {
                json!({
                    "design_rad_s_and_zeta": s.design(),
                    "duration_s": s.duration(),
                    "impulses": s.impulses().iter().map(|i| [i.time, i.amplitude]).collect::<Vec<_>>(),
                })
            };
            Ok(json!({
                "kind": format!("{kind:?}"),
                "rope_length_at_slew_stop_m": rope,
                "shapers": {
                    "hoist": shaper(&two.hoist),
                    "slew_start_one_pass": shaper(&one.slew_start),
                    "slew_stop_one_pass": shaper(&one.slew_stop),
                    "slew_start": shaper(&two.slew_start),
                    "slew_stop": shaper(&two.slew_stop),
                },
                "t_end_s": ext.t_end,
                "unshaped": to_json(&plain, None),
                "shaped_one_pass": to_json(&shaped1, Some(&plain)),
                "shaped": to_json(&shaped2, Some(&plain)),
                "robustness": robustness,
            }))
        }

        fn figures(out: &Path, plain: &Case, shaped: &Case) -> Result<(), Error> {
            let ts = |c: &Case, f: &dyn Fn(&lagrangian::models::pile_press::Sample) -> f64| {
                c.run
                    .samples
                    .iter()
                    .step_by(10)
                    .map(|s| (s.t, f(s)))
                    .collect::<Vec<_>>()
            };
            lagrangian::plot::line_chart(
                &out.join("fig_shaping_sway.svg"),
                "Pile sway, unshaped and shaped slewing (2 passes)",
                "t [s]",
                "sway [rad]",
                &[
                    ("q3 unshaped", ts(plain, &|s| s.q[2])),
                    ("q4 unshaped", ts(plain, &|s| s.q[3])),
                    ("q3 shaped", ts(shaped, &|s| s.q[2])),
                    ("q4 shaped", ts(shaped, &|s| s.q[3])),
                ],
            )?;
            lagrangian::plot::line_chart(
                &out.join("fig_shaping_rope_force.svg"),
                "Rope-fall force S1·Δl, unshaped and shaped",
                "t [s]",
                "F [N]",
                &[
                    ("unshaped", ts(plain, &|s| s.rope_fall_force)),
                    ("shaped", ts(shaped, &|s| s.rope_fall_force)),
                ],
            )
        }
    }

    /// The comparison table (Markdown), also written to DIR/comparison.md: rendered by the
    /// library, so that the docs' copy can be checked against a run (tests/pile_press_docs.rs).
    fn comparison(
        model: &PilePress,
        run: &PilePressRun,
        s: &Summary,
    ) -> Result<String, lagrangian::Error> {
        lagrangian::models::pile_press::comparison::comparison_markdown(model, run, s)
    }

    /// pile_press.csv: every output at every sample; header and values from one column list.
    fn write_csv(path: &Path, run: &PilePressRun) -> Result<(), Error> {
        let xyz = ["X4", "Y4", "Z4"];
        let mut table = CsvTable::<Sample>::new()
            .column("t", "s", |s| s.t)
            .coordinates(
                &lagrangian::models::pile_press::CSV_COORDINATES,
                Derivative::Position,
                |s, i| s.q[i],
            )
            .coordinates(
                &lagrangian::models::pile_press::CSV_COORDINATES,
                Derivative::Velocity,
                |s, i| s.qd[i],
            )
            .coordinates(
                &lagrangian::models::pile_press::CSV_COORDINATES,
                Derivative::Acceleration,
                |s, i| s.qdd[i],
            )
            .column("rope_fall_force", "N", |s| s.rope_fall_force)
            .column("rope_fall_force_damped", "N", |s| s.rope_fall_force_damped)
            .column("hook_load", "N", |s| s.hook_load)
            .column("hoist_torque", "N*m", |s| s.hoist_torque)
            .column("slew_torque", "N*m", |s| s.slew_torque);
        for (j, x) in xyz.iter().enumerate() {
            table = table.column(format_args!("pile_{x}"), "m", move |s| s.pile_position[j]);
        }
        for (j, x) in xyz.iter().enumerate() {
            table = table.column(format_args!("pile_{x}dd"), "m/s^2", move |s| {
                s.pile_acceleration[j]
            });
        }
        for j in 0..4 {
            table = table.column(format_args!("R{}", j + 1), "N", move |s| s.footsteps[j]);
        }
        for j in 0..4 {
            table = table.column(format_args!("R{}_dynamic", j + 1), "N", move |s| {
                s.footsteps_dynamic[j]
            });
        }
        table
            .column("energy", "J", |s| s.energy)
            .write_file(path, &run.samples)
    }

    type Series<'a> = (&'a str, Vec<(f64, f64)>);
    type Figure = (
        &'static str,
        &'static str,
        &'static str,
        Box<dyn Fn(&Sample) -> f64>,
    );

    fn plot(
        path: &Path,
        title: &str,
        xlabel: &str,
        ylabel: &str,
        series: &[Series],
        paper: &[Reference<'_>],
    ) -> Result<(), Error> {
        lagrangian::plot::line_chart_with_references(path, title, xlabel, ylabel, series, paper)
    }

    /// The values the paper gives for a figure (seed 000, section 2.3's text and Table 2),
    /// drawn over our curves. The sways are amplitudes, drawn at ±.
    fn paper_values(figure: &str) -> Vec<Reference<'static>> {
        let level = |label, y, x| Reference::Level { label, y, x };
        let at = |label, points: &[(f64, f64)]| Reference::Points {
            label,
            points: points.to_vec(),
            like: None,
        };
        match figure {
            "fig05_qd1" => vec![level("paper: steady 52.6 rad/s", 52.6, Some((4.0, 20.0)))],
            "fig06_q2" => vec![at("paper: 3.5 m at 20 s", &[(20.0, 3.5)])],
            "fig07_qd2" => vec![
                level("paper: max 0.279 m/s", 0.279, Some((0.0, 5.0))),
                level("paper: steady 0.162 m/s", 0.162, Some((5.0, 20.0))),
            ],
            "fig08_q3" => vec![at(
                "paper: amplitude 0.052 rad at 15 s",
                &[(15.0, 0.052), (15.0, -0.052)],
            )],
            "fig10_q4" => vec![at(
                "paper: amplitude 0.042 rad at 27 s",
                &[(27.0, 0.042), (27.0, -0.042)],
            )],
            "fig13_qd5" => vec![
                at("paper: max 57.3 rad/s at 0.4 s", &[(0.4, 57.3)]),
                level("paper: mean 51 rad/s", 51.0, None),
            ],
            "fig16_rope_force" => vec![
                level("paper: max 9353 N at the start", 9353.0, Some((0.0, 5.0))),
                level("paper: steady 7848 N", 7848.0, None),
            ],
            "fig20_rope_force_start" => vec![
                level("paper, model: F_max 9354.8 N", 9354.8, None),
                level("paper, measured: F_max 9224.7 N", 9224.7, None),
                level("paper: F_mean 7848 N", 7848.0, None),
            ],
            "fig21_rope_force_slew_brake" => vec![
                level("paper, model: F_max 8106 N", 8106.0, None),
                level("paper, measured: F_max 8080.7 N", 8080.7, None),
                level("paper: F_mean 7848 N", 7848.0, None),
            ],
            _ => Vec::new(),
        }
    }

    /// The receptance from the slewing-motor torque (a force on q5) to the two sways q3, q4 and
    /// the slew q6, about the static state, with the damped modal frequencies marked and
    /// labelled f1, f2, … (where the peaks of lightly damped modes sit;
    /// tests/response_peaks.rs). The linearisation about the static state has no path from the
    /// slewing torque to the sway in the boom plane q3 (its receptance is exactly zero): the
    /// figure says so in a note instead of a legend entry with no curve.
    fn bode(dir: &Path, model: &PilePress) -> Result<(), Error> {
        use lagrangian::linear::{log_space, DampedModeKind};
        let lin = model.linearization()?;
        let marks: Vec<f64> = lin
            .damped_modes()?
            .modes
            .iter()
            .filter(|m| m.kind == DampedModeKind::Underdamped)
            .map(|m| m.damped_frequency_hz)
            .collect();
        let omega = log_space(
            2.0 * std::f64::consts::PI * 0.01,
            2.0 * std::f64::consts::PI * 30.0,
            2000,
        )?;
        let response = lin.frequency_response(4, &[2, 3, 5], &omega)?;
        lagrangian::plot::bode_plot(
            &dir.join("bode_slew_torque_to_sway.svg"),
            "Receptance: slewing-motor torque Q5 to the sways and the slew (static state)",
            &response,
            &[
                "q3 sway in the boom plane [rad/(N·m)]",
                "q4 sway across [rad/(N·m)]",
                "q6 slew [rad/(N·m)]",
            ],
            &marks,
        )
    }

    fn plots(
        dir: &Path,
        model: &PilePress,
        run: &PilePressRun,
        summary: &Summary,
    ) -> Result<(), Error> {
        // Table 1's forces at the entry and exit of each slewing sector, on the curve of their
        // footstep.
        let labels = ["R1 paper (Table 1)", "R2 paper", "R3 paper", "R4 paper"];
        let table1: Vec<Reference<'_>> = (0..4)
            .map(|j| Reference::Points {
                label: labels[j],
                points: summary
                    .table1
                    .iter()
                    .filter(|r| r.footstep == j + 1)
                    .flat_map(|r| {
                        [
                            (r.sector_deg[0], r.paper_n[0]),
                            (r.sector_deg[1], r.paper_n[1]),
                        ]
                    })
                    .collect(),
                like: Some(j),
            })
            .collect();
        // Thin the samples for drawing (every 10th: 20 ms), keep the full data for the windows.
        let thin: Vec<&Sample> = run.samples.iter().step_by(10).collect();
        let ts = |f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> {
            thin.iter().map(|s| (s.t, f(s))).collect()
        };
        let figs: [Figure; 12] = [
            (
                "fig04_q1",
                "Fig. 4: hoist motor angle q1",
                "q1 [rad]",
                Box::new(|s| s.q[0]),
            ),
            (
                "fig05_qd1",
                "Fig. 5: hoist motor speed q̇1",
                "q̇1 [rad/s]",
                Box::new(|s| s.qd[0]),
            ),
            (
                "fig06_q2",
                "Fig. 6: pile lift q2",
                "q2 [m]",
                Box::new(|s| s.q[1]),
            ),
            (
                "fig07_qd2",
                "Fig. 7: pile speed q̇2",
                "q̇2 [m/s]",
                Box::new(|s| s.qd[1]),
            ),
            (
                "fig08_q3",
                "Fig. 8: sway in the boom plane q3",
                "q3 [rad]",
                Box::new(|s| s.q[2]),
            ),
            (
                "fig09_qd3",
                "Fig. 9: q̇3",
                "q̇3 [rad/s]",
                Box::new(|s| s.qd[2]),
            ),
            (
                "fig10_q4",
                "Fig. 10: sway across the boom plane q4",
                "q4 [rad]",
                Box::new(|s| s.q[3]),
            ),
            (
                "fig11_qd4",
                "Fig. 11: q̇4",
                "q̇4 [rad/s]",
                Box::new(|s| s.qd[3]),
            ),
            (
                "fig12_q5",
                "Fig. 12: slewing motor angle q5",
                "q5 [rad]",
                Box::new(|s| s.q[4]),
            ),
            (
                "fig13_qd5",
                "Fig. 13: slewing motor speed q̇5",
                "q̇5 [rad/s]",
                Box::new(|s| s.qd[4]),
            ),
            (
                "fig14_q6",
                "Fig. 14: slewing angle q6",
                "q6 [rad]",
                Box::new(|s| s.q[5]),
            ),
            (
                "fig15_qd6",
                "Fig. 15: slewing speed q̇6",
                "q̇6 [rad/s]",
                Box::new(|s| s.qd[5]),
            ),
        ];
        for (name, title, ylabel, f) in figs.iter() {
            plot(
                &dir.join(format!("{name}.svg")),
                title,
                "t [s]",
                ylabel,
                &[("ours", ts(f.as_ref()))],
                &paper_values(name),
            )?;
        }
        plot(
            &dir.join("fig16_rope_force.svg"),
            "Fig. 16: force in one rope fall S1·Δl",
            "t [s]",
            "F [N]",
            &[
                ("S1·Δl", ts(&|s| s.rope_fall_force)),
                ("S1·Δl + K·Δl̇", ts(&|s| s.rope_fall_force_damped)),
            ],
            &paper_values("fig16_rope_force"),
        )?;
        let by_angle = |j: usize, dynamic: bool| -> Vec<(f64, f64)> {
            let alpha = model.params().alpha;
            thin.iter()
                .filter(|s| s.t <= model.scenario().slew_stop + 1.0)
                .map(|s| {
                    (
                        (s.q[5] + alpha).to_degrees(),
                        if dynamic {
                            s.footsteps_dynamic[j]
                        } else {
                            s.footsteps[j]
                        },
                    )
                })
                .collect()
        };
        plot(
            &dir.join("fig17_footsteps_vs_q6.svg"),
            "Fig. 17: footstep forces R1…R4 against q6 (eqs. 25–29)",
            "q6 [°]",
            "R [N]",
            &[
                ("R1", by_angle(0, false)),
                ("R2", by_angle(1, false)),
                ("R3", by_angle(2, false)),
                ("R4", by_angle(3, false)),
            ],
            &table1,
        )?;
        let window = |t0: f64, t1: f64| -> Vec<(f64, f64)> {
            run.samples
                .iter()
                .filter(|s| s.t >= t0 && s.t <= t1)
                .map(|s| (s.t, s.rope_fall_force))
                .collect()
        };
        let sc = model.scenario();
        // The force peaks within the first 0.05 s, which the 10-s axis squeezes against its
        // start: a second panel shows the first 0.1 s.
        lagrangian::plot::line_chart_with_detail(
            &dir.join("fig20_rope_force_start.svg"),
            "Fig. 20: rope-fall force when starting to lift and slew (0–10 s)",
            "t [s]",
            "F [N]",
            &[("ours", window(0.0, 10.0))],
            &paper_values("fig20_rope_force_start"),
            (0.0, 0.1),
        )?;
        plot(
            &dir.join("fig21_rope_force_slew_brake.svg"),
            "Fig. 21: rope-fall force when braking the slewing (30–40 s)",
            "t [s]",
            "F [N]",
            &[(
                "ours",
                window(sc.slew_stop, (sc.slew_stop + 10.0).min(sc.t_end)),
            )],
            &paper_values("fig21_rope_force_slew_brake"),
        )?;
        for j in 0..4 {
            plot(
                &dir.join(format!("fig{}_footstep_R{}.svg", 22 + j, j + 1)),
                &format!("Fig. {}: force on footstep {}", 22 + j, j + 1),
                "t [s]",
                &format!("R{} [N]", j + 1),
                &[
                    ("eqs. 25–29", ts(&|s| s.footsteps[j])),
                    ("with pile inertia", ts(&|s| s.footsteps_dynamic[j])),
                ],
                &[],
            )?;
        }
        Ok(())
    }
}
