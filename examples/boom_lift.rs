//! The JLG 660SJ boom lift of Doci, Bruqi & Qehaja (2016): the three-phase lifting scenario,
//! the comparison with the paper's figures, CSV, JSON and SVG plots like its Figs. 4–21.
//!
//! ```text
//! cargo run --release --example boom_lift -- [--out DIR] [--params FILE.toml] [--force]
//!     [--solver auto|dopri5|rodas4] [--variant paper|stiff] [--shaper none|zv|zvd|ei]
//! cargo run --release --example boom_lift -- [--params FILE.toml] --write-params FILE.toml [--force]
//! ```
//!
//! * `--out DIR`: write `DIR/boom_lift.csv` (every output every 10 ms), `DIR/summary.json` (the
//!   figures compared with the paper), `DIR/comparison.md` (the tables of
//!   docs/models/boom-lift.md §7, with the paper's defaults) and `DIR/fig*.svg` (default `DIR` = `target/boom_lift`,
//!   replaced on every run; a folder given here is checked before the run and its results are
//!   not overwritten without `--force`);
//! * `--params FILE.toml`: read the parameters from a TOML file whose keys override the JLG 660SJ
//!   defaults (an unknown key or a bad value is an error naming it; write a complete file with
//!   `--write-params` to start from);
//! * `--write-params FILE.toml`: write the parameters in use (the JLG 660SJ defaults unless
//!   `--params` is given) to FILE and exit;
//! * `--solver`: `dopri5` (Dormand–Prince, rtol = atol = 1e-9), `rodas4` (the L-stable
//!   Rosenbrock method with the exact Jacobian, same tolerances) or `auto` (the default): Dopri5,
//!   and Rodas4 instead when Dopri5's stiffness test fires (said on stdout);
//! * `--variant`: `paper` (the default: the model `scenario.cylinder` of the parameters names,
//!   the ideal cylinder `PrescribedBoomLift` by default, the oil column as a spring `BoomLift`
//!   with `cylinder = "compliant"`) or `stiff` (the
//!   chamber pressure as a state at the oil's bulk modulus, 1.4 GPa, with an ideal relief valve
//!   cracking at 80 bar, `HydraulicBoomLift::jlg_660sj_stiff`; with `--params`, the file's
//!   machine with that modulus and valve). On `stiff`, `auto` switches to Rodas4: the open
//!   valve fires Dopri5's stiffness test at the start;
//! * `--shaper zv|zvd|ei`: also runs the flow with its start and stop shaped for the three modes
//!   (the family's shaper for each, convolved; and for the lowest mode alone) against the
//!   unshaped flow, load 0 and 454 kg, on the oil-column model: prints a table, adds `shaping`
//!   to summary.json, writes fig_shaping_*.svg (docs/shaping.md). `none` (the default) runs the
//!   paper's only.
//! * `--help`, `--version`.

#[cfg(all(feature = "plot", feature = "io"))]
fn main() -> std::process::ExitCode {
    match app::main() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("boom_lift: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(not(all(feature = "plot", feature = "io")))]
fn main() -> std::process::ExitCode {
    eprintln!(
        "boom_lift: this example needs the `plot` and `io` features (on by default; \
         `--features plot,io` with `--no-default-features`)"
    );
    std::process::ExitCode::from(2)
}

#[cfg(all(feature = "plot", feature = "io"))]
#[path = "support/cli.rs"]
mod cli;

#[cfg(all(feature = "plot", feature = "io"))]
mod app {
    /// `println!` that ignores a closed pipe (`boom_lift | head`) instead of panicking.
    macro_rules! say {
        ($($t:tt)*) => {{
            use std::io::Write as _;
            let _ = writeln!(std::io::stdout(), $($t)*);
        }};
    }

    use super::cli::{write_file, AppError, ShaperChoice, SolverChoice};
    use lagrangian::models::boom_lift::hydraulic::{
        HydraulicBoomLift, ReliefValve, OIL_BULK_MODULUS,
    };
    use lagrangian::models::boom_lift::scenario::{self, Method, RunOptions, ScenarioRun};
    use lagrangian::models::boom_lift::{
        BoomLift, BoomLiftParams, BoomLiftSample, CylinderModel, PrescribedBoomLift,
    };
    use lagrangian::models::SimulationFailure;
    use lagrangian::output::{CsvTable, Derivative, RunMetadata, SolverMetadata};
    use lagrangian::plot::Reference;
    use lagrangian::Error;
    use std::path::{Path, PathBuf};

    fn io_err(path: &Path, e: impl std::fmt::Display) -> AppError {
        AppError::file(path, e)
    }

    /// Where the results go without `--out`.
    const DEFAULT_OUT: &str = "target/boom_lift";

    /// The command line, as `--help` shows it.
    #[derive(clap::Parser, Debug)]
    #[command(
        name = "boom_lift",
        version,
        about = "The JLG 660SJ telescopic boom lift (3 DOF) of Doci, Bruqi & Qehaja (2016), the\n\
                 three-phase lift (seed 001): prints the static state, the modes and the\n\
                 comparison with the paper's figures, and writes boom_lift.csv, summary.json\n\
                 and the figures as SVG.",
        after_help = super::cli::after_help(PARAMS_HELP)
    )]
    struct Cli {
        /// Output folder [default: target/boom_lift]
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Override the JLG 660SJ defaults with the keys of this file
        #[arg(long, value_name = "FILE.toml")]
        params: Option<PathBuf>,
        /// Write the parameters in use, commented with units, to this file and exit
        #[arg(long, value_name = "FILE.toml", conflicts_with = "out")]
        write_params: Option<PathBuf>,
        /// Overwrite the results in --out DIR, or the --write-params file
        #[arg(long)]
        force: bool,
        /// The integrator: auto = Dopri5, or Rodas4 where Dopri5's stiffness test fires
        #[arg(long, value_enum, default_value_t = SolverChoice::Auto)]
        solver: SolverChoice,
        /// The model: paper = the oil column as a spring; stiff = the chamber pressure as a
        /// state at the oil's bulk modulus with an ideal relief valve
        #[arg(long, value_enum, default_value_t = Variant::Paper)]
        variant: Variant,
        /// Shape the flow's start and stop for the three modes (the family's shaper for each,
        /// convolved) and compare with the unshaped flow, load 0 and 454 kg (table,
        /// summary.json `shaping`, fig_shaping_*.svg)
        #[arg(long, value_enum, default_value_t = ShaperChoice::None)]
        shaper: ShaperChoice,
    }

    /// Which model of the luffing cylinder runs (`--variant`).
    #[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
    enum Variant {
        /// The cylinder of the parameters' `scenario.cylinder`: the ideal cylinder with a
        /// prescribed stroke (PrescribedBoomLift, the default) or the oil column as a spring
        /// between s(θ) and the commanded stroke (BoomLift, "compliant")
        Paper,
        /// The chamber pressure as a state, 1.4 GPa oil, ideal relief valve at 80 bar
        /// (HydraulicBoomLift)
        Stiff,
    }

    /// The model a run integrates.
    enum Model {
        Prescribed(Box<PrescribedBoomLift>),
        Column(Box<BoomLift>),
        Hydraulic(Box<HydraulicBoomLift>),
    }

    impl Model {
        /// The oil-column model: the machine's static state, modes and summary.
        fn lift(&self) -> &BoomLift {
            match self {
                Model::Prescribed(l) => l.column_model(),
                Model::Column(l) => l,
                Model::Hydraulic(h) => h.column_model(),
            }
        }
    }

    /// The scenario with the chosen integrator; `auto` says on stdout when it switches.
    fn simulate(
        model: &Model,
        choice: SolverChoice,
    ) -> Result<(ScenarioRun, &'static str), SimulationFailure<Vec<BoomLiftSample>>> {
        let with = |method| {
            let opts = RunOptions {
                method,
                ..RunOptions::default()
            };
            match model {
                Model::Prescribed(lift) => scenario::run_prescribed(lift, &opts),
                Model::Column(lift) => scenario::run(lift, &opts),
                Model::Hydraulic(h) => scenario::run_hydraulic(h, &opts),
            }
        };
        match choice {
            SolverChoice::Dopri5 => with(Method::Dopri5).map(|r| (r, "Dopri5")),
            SolverChoice::Rodas4 => with(Method::Rodas4).map(|r| (r, "Rodas4")),
            SolverChoice::Auto => {
                let run = with(Method::Dopri5)?;
                match run.stats.stiffness_detected_at {
                    Some(t) => {
                        say!(
                            "Dopri5's stiffness test fired at t = {t:.2} s ({} steps): running \
                             Rodas4 instead (--solver dopri5 keeps Dopri5)",
                            run.stats.accepted
                        );
                        with(Method::Rodas4).map(|r| (r, "Rodas4"))
                    }
                    None => Ok((run, "Dopri5")),
                }
            }
        }
    }

    /// `--help` after the options, before the overwrite rule: what the parameter files hold.
    const PARAMS_HELP: &str =
        "Parameter files: --write-params writes every parameter in use (the JLG 660SJ\n\
         defaults, or those of --params: it completes a partial file); edit any subset and\n\
         pass it back with --params. An unknown key or a bad value is an error naming it, and\n\
         nothing is run.";

    /// The files a run writes into `--out` (`fig*.svg` covers the figures).
    fn is_result(name: &str) -> bool {
        matches!(name, "summary.json" | "boom_lift.csv" | "comparison.md")
            || (name.starts_with("fig") && name.ends_with(".svg"))
    }

    /// Parses the command line (clap exits with its message and status 2 on a bad one) and checks
    /// where the results will go, before any file is read or anything is run: returns the
    /// output folder, the parameter file and the `--write-params` file.
    #[allow(clippy::type_complexity)]
    fn parse_args() -> Result<
        (
            PathBuf,
            Option<PathBuf>,
            Option<PathBuf>,
            SolverChoice,
            Variant,
            ShaperChoice,
        ),
        AppError,
    > {
        let cli = <Cli as clap::Parser>::parse();
        match &cli.write_params {
            Some(path) => super::cli::check_new_file(path, cli.force)?,
            None => {
                let out = cli.out.as_deref().unwrap_or(Path::new(DEFAULT_OUT));
                super::cli::prepare_out_dir(out, cli.force || cli.out.is_none(), is_result)?;
            }
        }
        let out = cli.out.unwrap_or_else(|| PathBuf::from(DEFAULT_OUT));
        Ok((
            out,
            cli.params,
            cli.write_params,
            cli.solver,
            cli.variant,
            cli.shaper,
        ))
    }

    pub fn main() -> Result<(), AppError> {
        let (out, params_file, write_params, solver, variant, shaper) = parse_args()?;
        let params = match &params_file {
            Some(f) => {
                let text = std::fs::read_to_string(f).map_err(|e| io_err(f, e))?;
                BoomLiftParams::from_toml(&text, &f.display().to_string())?
            }
            None => BoomLiftParams::jlg_660sj(),
        };
        if let Some(f) = write_params {
            write_file(&f, &params.to_toml()?)?;
            say!("wrote {}", f.display());
            return Ok(());
        }
        let model = match variant {
            Variant::Paper => match params.scenario.cylinder {
                CylinderModel::Prescribed => {
                    Model::Prescribed(Box::new(PrescribedBoomLift::new(params)?))
                }
                CylinderModel::Compliant => Model::Column(Box::new(BoomLift::new(params)?)),
            },
            Variant::Stiff => {
                let mut p = params;
                p.cylinder.bulk_modulus = OIL_BULK_MODULUS;
                let h = HydraulicBoomLift::new(p, ReliefValve::default())?;
                let v = h.relief();
                say!(
                    "stiff variant: chamber pressure as a state, β = {:.2e} Pa, relief valve \
                     cracking at {:.1} bar with {:.0e} Pa override (the pressure relaxes at \
                     {:.2e} 1/s while it is open)",
                    OIL_BULK_MODULUS,
                    v.cracking_pressure / 1e5,
                    v.override_pressure,
                    h.relief_rate()
                );
                Model::Hydraulic(Box::new(h))
            }
        };
        let lift = model.lift();
        // The effective parameters and when the run started; the solver is the one that ran.
        let solver_metadata = |method: &str| {
            let o = RunOptions::default();
            SolverMetadata {
                method: method.into(),
                rtol: o.rtol,
                atol: o.atol,
                max_step_s: Some(o.max_step),
            }
        };
        let mut metadata = RunMetadata::now(
            solver_metadata(if solver == SolverChoice::Rodas4 {
                "Rodas4"
            } else {
                "Dopri5"
            }),
            params_file.as_deref(),
            lift.params(),
        );
        let (run, method) = match simulate(&model, solver) {
            Ok(run) => run,
            Err(f) => return Err(write_failure(&out, &f.partial, f.error, &metadata).into()),
        };
        metadata.solver = solver_metadata(method);
        let s = &run.summary;

        let st = lift.static_state();
        say!(
            "JLG 660SJ boom lift (seed 001), parameters: {}",
            params_file
                .as_ref()
                .map_or("BoomLiftParams::jlg_660sj()".to_string(), |f| f
                    .display()
                    .to_string())
        );
        say!(
            "static state: θ0 = {:.4} rad, u0 = {:.5} m, φ0 = {:.5} rad, s(θ0) = {:.4} m, \
             s_cmd(0) = {:.4} m, cylinder force {:.0} N ({:.2} MPa), k_h = {:.3e} N/m",
            st.q[0],
            st.q[1],
            st.q[2],
            st.cylinder_length,
            st.commanded_length,
            st.cylinder_force,
            st.cylinder_force / lift.params().cylinder.area / 1e6,
            lift.oil_column_stiffness()
        );
        let modes = lift.modes()?;
        for n in 0..3 {
            let v = modes.shape.column(n);
            say!(
                "mode {}: f = {:.3} Hz, ζ = {:.3}, shape (θ, u, φ) = ({:+.4}, {:+.4}, {:+.4})",
                n + 1,
                modes.frequency_hz[n],
                modes.damping_ratio[n],
                v[0],
                v[1],
                v[2]
            );
        }
        say!(
            "damped modes about the static state (exact linearisation):\n\n{}",
            lagrangian::linear::format_mode_table(&s.modes)
        );
        say!(
            "integration: {method}, {} accepted / {} rejected steps, {} rhs evaluations, {} \
             Jacobians",
            run.stats.accepted,
            run.stats.rejected,
            run.stats.rhs_evals,
            run.stats.jacobian_evals
        );
        if let Some(t) = run.stats.stiffness_detected_at {
            say!("Dopri5's stiffness test fired from t = {t:.2} s");
        }
        say!();
        say!(
            "cylinder: {}; SD1 {:?} on {:?}; start {:?}",
            match &model {
                Model::Prescribed(_) => "ideal, prescribed stroke (eq. (9) exactly)",
                Model::Column(_) => "compliant oil column",
                Model::Hydraulic(_) => "chamber pressure as a state",
            },
            lift.params().telescope.sd1_axis,
            lift.params().telescope.sd1_mass,
            lift.params().scenario.start
        );
        say!(
            "two supports (not comparable with the paper's rows, docs §7 (a)): front F_y {:.0} N \
             static, {:.0} N max; rear {:.0} N static, {:.0} N max",
            s.front_fy_static,
            s.front_fy_max,
            s.rear_fy_static,
            s.rear_fy_max
        );
        say!();
        say!("Comparison with the paper (docs/models/boom-lift.md §7):");
        say!();
        let comparison_md = match &model {
            // The variants table runs the paper's variants from these parameters.
            Model::Hydraulic(_) => scenario::comparison_markdown(&scenario::comparison(s)),
            _ => scenario::comparison_document(lift.params(), s, &RunOptions::default())?,
        };
        say!("{comparison_md}");
        say!();
        say!(
            "checks: max |ΣF_y − W − Σm·a_y|/W = {:.1e}, max Newton–Euler residual = {:.1e}",
            s.reaction_balance_residual_max,
            s.newton_euler_residual_max
        );

        std::fs::create_dir_all(&out).map_err(|e| io_err(&out, e))?;
        let md = out.join("comparison.md");
        std::fs::write(&md, &comparison_md).map_err(|e| io_err(&md, e))?;
        write_csv(&out.join("boom_lift.csv"), &run.samples)?;
        let json = serde_json::json!({
            "model": "lagrangian::models::boom_lift (JLG 660SJ, seed 001)",
            "metadata": metadata,
            "parameters": params_file.as_ref().map_or("jlg_660sj".to_string(), |f| f.display().to_string()),
            "summary": s,
            "static_state": {
                "theta_rad": st.q[0], "u_m": st.q[1], "phi_rad": st.q[2],
                "commanded_length_m": st.commanded_length,
                "cylinder_length_m": st.cylinder_length,
                "cylinder_force_N": st.cylinder_force,
            },
            "calibrated": {
                "cylinder.base_pin[1]_m": lift.params().cylinder.base_pin[1],
                "targets": "platform_vy_plateau_m_s = 0.25 (ideal cylinder, SD1 lifting on the tip)",
            },
            "modes": {
                "frequency_hz": modes.frequency_hz,
                "damping_ratio": modes.damping_ratio,
            },
            "integrator": {
                "method": method, "accepted": run.stats.accepted,
                "rejected": run.stats.rejected, "rhs_evals": run.stats.rhs_evals,
                "jacobian_evals": run.stats.jacobian_evals,
                "stiffness_detected_at_s": run.stats.stiffness_detected_at,
            },
            "variant": match &model {
                Model::Prescribed(_) => serde_json::json!("paper: the ideal cylinder, prescribed stroke"),
                Model::Column(_) => serde_json::json!("paper: the oil column as a spring"),
                Model::Hydraulic(h) => serde_json::json!({
                    "model": "stiff: the chamber pressure as a state, ideal relief valve",
                    "bulk_modulus_Pa": OIL_BULK_MODULUS,
                    "relief_cracking_pressure_Pa": h.relief().cracking_pressure,
                    "relief_override_pressure_Pa": h.relief().override_pressure,
                    "relief_rated_flow_m3_s": h.relief().rated_flow,
                }),
            },
            "comparison": scenario::comparison(s).iter().map(|r| serde_json::json!({
                "quantity": r.quantity, "paper": r.paper, "ours": r.ours,
                "unit": r.unit, "basis": r.basis.label(), "note": r.note,
            })).collect::<Vec<_>>(),
        });
        // The summary's fields are also at the top level, for simple consumers.
        let mut top = serde_json::to_value(s).map_err(|e| io_err(&out, e))?;
        if let (Some(t), serde_json::Value::Object(rest)) = (top.as_object_mut(), json) {
            t.extend(rest);
        }
        if let Some(kind) = shaper.kind() {
            let shaping = shaping::compare(&out, lift, kind)?;
            if let Some(t) = top.as_object_mut() {
                t.insert("shaping".into(), shaping);
            }
        }
        let path = out.join("summary.json");
        let text = serde_json::to_string_pretty(&top).map_err(|e| io_err(&path, e))?;
        write_file(&path, &text)?;
        plots(&out, lift, &run.samples)?;
        say!(
            "wrote {}/boom_lift.csv, summary.json and fig*.svg",
            out.display()
        );
        Ok(())
    }

    /// `--shaper`: the shaped flow against the unshaped one, load 0 and 454 kg.
    mod shaping {
        use lagrangian::models::boom_lift::scenario::{self, RunOptions};
        use lagrangian::models::boom_lift::{residual_oscillation, BoomLift, BoomLiftSample};
        use lagrangian::shaping::{Shaper, ShaperKind};
        use lagrangian::Error;
        use serde_json::{json, Value};
        use std::path::Path;

        /// The window after the end of the start (or of the stop) over which the residual
        /// oscillation is measured \[s\]: three periods of the slowest mode.
        const WINDOW: f64 = 3.0;
        /// The end of the paper's flow ramp to zero \[s\].
        const STOP_END: f64 = 14.0;

        type Outputs = [(&'static str, fn(&BoomLiftSample) -> f64); 2];
        const OUTPUTS: Outputs = [
            ("basket_vertical_acceleration_m_s2", |s| {
                s.platform_acceleration[1]
            }),
            ("front_wheel_Fy_N", |s| s.front_wheels.fy),
        ];

        /// Residual oscillations after the start (from `start_end`) and after the stop.
        fn residuals(
            s: &[BoomLiftSample],
            start_end: f64,
            stop_end: f64,
        ) -> Result<[[f64; 2]; 2], Error> {
            let r = |i: usize, t0: f64| residual_oscillation(s, t0, t0 + WINDOW, OUTPUTS[i].1);
            Ok([
                [r(0, start_end)?, r(1, start_end)?],
                [r(0, stop_end)?, r(1, stop_end)?],
            ])
        }

        pub fn compare(out: &Path, lift: &BoomLift, kind: ShaperKind) -> Result<Value, Error> {
            say!(
                "\nInput shaping ({kind:?} for every mode, convolved; oil-column model): residual \
                  oscillation = largest deviation from the window's straight line over {WINDOW} s \
                  after the start / the stop has ended\n"
            );
            say!("| load [kg] | shaper | duration [s] | a_y after start [m/s²] | F_y after start [N] | a_y after stop [m/s²] | F_y after stop [N] |");
            say!("|---|---|---|---|---|---|---|");
            let mut cases = Vec::new();
            for mass in [0.0, 454.0] {
                let mut p = lift.params().clone();
                p.load.mass = mass;
                let loaded = BoomLift::new(p)?;
                let all = loaded.mode_shapers(kind)?;
                let modes = loaded.static_linearization()?.damped_modes()?;
                let lowest = modes
                    .modes
                    .iter()
                    .find(|m| m.damped_frequency > 0.0)
                    .map(|m| (m.natural_frequency, m.damping_ratio));
                let lowest = match lowest {
                    Some((w, z)) => Shaper::of_kind(kind, w, z)?,
                    None => Shaper::identity(),
                };
                let t_end = STOP_END + all.duration() + WINDOW + 0.5;
                let mut rows = Vec::new();
                let mut runs = Vec::new();
                for (label, sh) in [
                    ("unshaped", Shaper::identity()),
                    ("lowest mode only", lowest),
                    ("all modes", all),
                ] {
                    let m = loaded.with_shaped_flow(&sh, &sh, t_end)?;
                    let run = scenario::run(&m, &RunOptions::default())?;
                    let r = residuals(&run.samples, sh.duration(), STOP_END + sh.duration())?;
                    rows.push((
                        label,
                        sh,
                        r,
                        run.summary.platform_rise,
                        run.summary.cylinder_stroke,
                    ));
                    runs.push(run.samples);
                }
                let base = rows[0].2;
                let pct = |v: f64, b: f64| (1.0 - v / b) * 100.0;
                let mut json_rows = Vec::new();
                for (label, sh, r, rise, stroke) in &rows {
                    say!(
                        "| {mass:.0} | {label} | {:.3} | {:.3e} ({:.2} %) | {:.3e} ({:.2} %) | {:.3e} ({:.2} %) | {:.3e} ({:.2} %) |",
                        sh.duration(),
                        r[0][0], pct(r[0][0], base[0][0]), r[0][1], pct(r[0][1], base[0][1]),
                        r[1][0], pct(r[1][0], base[1][0]), r[1][1], pct(r[1][1], base[1][1])
                    );
                    json_rows.push(json!({
                        "shaper": label,
                        "duration_s": sh.duration(),
                        "impulses": sh.impulses().iter().map(|i| [i.time, i.amplitude]).collect::<Vec<_>>(),
                        "after_start": {
                            "window_s": [sh.duration(), sh.duration() + WINDOW],
                            OUTPUTS[0].0: r[0][0], OUTPUTS[1].0: r[0][1],
                            "reduction_percent": [pct(r[0][0], base[0][0]), pct(r[0][1], base[0][1])],
                        },
                        "after_stop": {
                            "window_s": [STOP_END + sh.duration(), STOP_END + sh.duration() + WINDOW],
                            OUTPUTS[0].0: r[1][0], OUTPUTS[1].0: r[1][1],
                            "reduction_percent": [pct(r[1][0], base[1][0]), pct(r[1][1], base[1][1])],
                        },
                        "platform_rise_m": rise,
                        "cylinder_stroke_m": stroke,
                    }));
                }
                figures(out, mass, &runs[0], &runs[2])?;
                cases.push(json!({ "load_kg": mass, "t_end_s": t_end, "runs": json_rows }));
            }
            Ok(json!({ "kind": format!("{kind:?}"), "window_s": WINDOW, "cases": cases }))
        }

        fn figures(
            out: &Path,
            mass: f64,
            plain: &[BoomLiftSample],
            shaped: &[BoomLiftSample],
        ) -> Result<(), Error> {
            let ts = |s: &[BoomLiftSample], f: fn(&BoomLiftSample) -> f64| {
                s.iter().map(|x| (x.t, f(x))).collect::<Vec<_>>()
            };
            for (i, (name, title, label)) in [
                ("acceleration", "Basket vertical acceleration", "a_y [m/s²]"),
                ("front_wheel_force", "Front-wheel vertical force", "F_y [N]"),
            ]
            .into_iter()
            .enumerate()
            {
                lagrangian::plot::line_chart(
                    &out.join(format!("fig_shaping_{name}_{mass:.0}kg.svg")),
                    &format!("{title}, load {mass:.0} kg: unshaped and shaped flow"),
                    "t [s]",
                    label,
                    &[
                        ("unshaped", ts(plain, OUTPUTS[i].1)),
                        ("shaped", ts(shaped, OUTPUTS[i].1)),
                    ],
                )?;
            }
            Ok(())
        }
    }

    /// On a failed run or summary: writes what was computed (the CSV up to the failure and a
    /// summary.json with the error) and returns the error, for a non-zero exit.
    fn write_failure(
        out: &Path,
        samples: &[BoomLiftSample],
        error: Error,
        metadata: &RunMetadata<&BoomLiftParams>,
    ) -> Error {
        let written = std::fs::create_dir_all(out)
            .map_err(|e| io_err(out, e))
            .and_then(|()| Ok(write_csv(&out.join("boom_lift.csv"), samples)?))
            .and_then(|()| {
                let json = serde_json::json!({
                    "error": error.to_string(),
                    "t_error_s": error.time(),
                    "t_reached_s": samples.last().map(|s| s.t),
                    "samples": samples.len(),
                    "metadata": metadata,
                });
                let path = out.join("summary.json");
                let text = serde_json::to_string_pretty(&json).map_err(|e| io_err(&path, e))?;
                write_file(&path, &text)
            });
        match written {
            Ok(()) => eprintln!(
                "the run failed; wrote the {} samples computed and the error to {}",
                samples.len(),
                out.display()
            ),
            Err(e) => eprintln!("the run failed, and writing what was computed failed too: {e}"),
        }
        error
    }

    /// boom_lift.csv: every output at every sample; header and values from one column list.
    fn write_csv(path: &Path, samples: &[BoomLiftSample]) -> Result<(), Error> {
        type Wrench = fn(&BoomLiftSample) -> &lagrangian::models::boom_lift::Wrench;
        let wrenches: [(&str, Wrench); 5] = [
            ("front", |s| &s.front_wheels),
            ("rear", |s| &s.rear_wheels),
            ("front_clamp", |s| &s.front_clamp),
            ("turntable", |s| &s.turntable_joint),
            ("boom_root", |s| &s.boom_root),
        ];
        let mut table = CsvTable::<BoomLiftSample>::new()
            .column("t", "s", |s| s.t)
            .coordinates(
                &lagrangian::models::boom_lift::CSV_COORDINATES,
                Derivative::Position,
                |s, i| s.q[i],
            )
            .coordinates(
                &lagrangian::models::boom_lift::CSV_COORDINATES,
                Derivative::Velocity,
                |s, i| s.qd[i],
            )
            .column("cyl_length", "m", |s| s.cylinder.length)
            .column("cyl_stroke", "m", |s| s.cylinder.stroke)
            .column("piston_velocity", "m/s", |s| s.cylinder.velocity)
            .column("cyl_force", "N", |s| s.cylinder.force)
            .column("cyl_pressure", "Pa", |s| s.cylinder.pressure)
            .column("platform_x", "m", |s| s.platform_position[0])
            .column("platform_y", "m", |s| s.platform_position[1])
            .column("platform_vx", "m/s", |s| s.platform_velocity[0])
            .column("platform_vy", "m/s", |s| s.platform_velocity[1])
            .column("platform_ax", "m/s^2", |s| s.platform_acceleration[0])
            .column("platform_ay", "m/s^2", |s| s.platform_acceleration[1])
            .column("platform_vy_rigid", "m/s", |s| s.platform_vy_rigid)
            .column("boom_omega", "rad/s", |s| s.boom_angular_velocity);
        for (name, w) in wrenches {
            table = table
                .column(format_args!("{name}_Fx"), "N", move |s| w(s).fx)
                .column(format_args!("{name}_Fy"), "N", move |s| w(s).fy)
                .column(format_args!("{name}_Tz"), "N*m", move |s| w(s).tz);
        }
        table
            .column("pivot_pin_Fx", "N", |s| s.pivot_pin[0])
            .column("pivot_pin_Fy", "N", |s| s.pivot_pin[1])
            .column("cyl_pin_Fx", "N", |s| s.cylinder_pin[0])
            .column("cyl_pin_Fy", "N", |s| s.cylinder_pin[1])
            // The same joint and pin forces in the boom's own frame (x along the boom), as
            // MapleSim resolves them: the paper's "boom F_x" is boom_root_axial.
            .column("boom_root_axial", "N", |s| s.boom_root_local.fx)
            .column("boom_root_normal", "N", |s| s.boom_root_local.fy)
            .column("pivot_pin_axial", "N", |s| s.pivot_pin_local[0])
            .column("pivot_pin_normal", "N", |s| s.pivot_pin_local[1])
            .column("cyl_pin_axial", "N", |s| s.cylinder_pin_local[0])
            .column("cyl_pin_normal", "N", |s| s.cylinder_pin_local[1])
            .column("sum_m_ax", "N", |s| s.inertial_force[0])
            .column("sum_m_ay", "N", |s| s.inertial_force[1])
            .column("ne_res_theta", "N*m", |s| s.newton_euler_residual[0])
            .column("ne_res_u", "N", |s| s.newton_euler_residual[1])
            .column("ne_res_phi", "N*m", |s| s.newton_euler_residual[2])
            .write_file(path, samples)
    }

    type Series<'a> = (&'a str, Vec<f64>);

    fn plot(
        path: &Path,
        title: &str,
        y_label: &str,
        t: &[f64],
        series: &[Series<'_>],
        paper: &[Reference<'_>],
    ) -> Result<(), Error> {
        let curves: Vec<lagrangian::plot::Curve<'_>> = series
            .iter()
            .map(|(name, y)| (*name, t.iter().copied().zip(y.iter().copied()).collect()))
            .collect();
        lagrangian::plot::line_chart_with_references(path, title, "t [s]", y_label, &curves, paper)
    }

    /// The values the paper gives for a figure (seed 001, section 4's text), drawn over our
    /// curves. It gives the wheels' peaks as magnitudes (`|−1.32·10⁵| N`): they are drawn with
    /// the sign of our curves' extreme, `series` being the figure's curves.
    fn paper_values(figure: &str, series: &[Series<'_>]) -> Vec<Reference<'static>> {
        let extreme = series
            .iter()
            .flat_map(|(_, y)| y.iter().copied())
            .filter(|y| y.is_finite())
            .fold(0.0_f64, |a, y| if y.abs() > a.abs() { y } else { a });
        let signed = |v: f64| if extreme < 0.0 { -v } else { v };
        let level = |label, y, x| Reference::Level { label, y, x };
        match figure {
            "fig04_flow.svg" => vec![Reference::Points {
                label: "paper: 0.0009 m³/s to 12 s, 0 at 14 s",
                points: vec![(0.0, 9e-4), (12.0, 9e-4), (14.0, 0.0)],
                like: Some(0),
            }],
            "fig05_front_Fy.svg" => vec![level(
                "paper: |F_y| max 132 kN at the start",
                signed(1.32e5),
                Some((0.0, 4.0)),
            )],
            "fig06_front_Tz.svg" => vec![
                level(
                    "paper: |T_z| max 77 kN·m at the start",
                    signed(77_000.0),
                    Some((0.0, 4.0)),
                ),
                level(
                    "paper: |T_z| mean 55 kN·m",
                    signed(55_000.0),
                    Some((4.0, 12.0)),
                ),
            ],
            "fig07_rear_Fy.svg" => vec![level(
                "paper: |F_y| max 87 kN",
                signed(87_000.0),
                Some((0.0, 4.0)),
            )],
            "fig20_platform_vy.svg" => {
                vec![level("paper: 0.25 m/s", 0.25, Some((4.0, 12.0)))]
            }
            _ => Vec::new(),
        }
    }

    fn plots(out: &Path, lift: &BoomLift, s: &[BoomLiftSample]) -> Result<(), Error> {
        let t: Vec<f64> = s.iter().map(|x| x.t).collect();
        let c = |f: &dyn Fn(&BoomLiftSample) -> f64| s.iter().map(f).collect::<Vec<f64>>();
        let flow: Vec<f64> = t.iter().map(|&ti| lift.flow().value(ti)).collect();
        let figs: Vec<(&str, &str, &str, Vec<Series<'_>>)> = vec![
            (
                "fig04_flow.svg",
                "Fig. 4: flow of HM1",
                "q [m³/s]",
                vec![("q_HM1", flow)],
            ),
            (
                "fig05_front_Fy.svg",
                "Fig. 5: front wheels F_y",
                "F [N]",
                vec![
                    ("front F_y", c(&|x| x.front_wheels.fy)),
                    ("front clamp F_y", c(&|x| x.front_clamp.fy)),
                ],
            ),
            (
                "fig06_front_Tz.svg",
                "Fig. 6: front wheels T_z",
                "T [N·m]",
                vec![
                    ("at axle", c(&|x| x.front_wheels.tz)),
                    ("front clamp", c(&|x| x.front_clamp.tz)),
                ],
            ),
            (
                "fig07_rear_Fy.svg",
                "Fig. 7: rear wheels F_y",
                "F [N]",
                vec![("rear F_y", c(&|x| x.rear_wheels.fy))],
            ),
            (
                "fig08_rear_Tz.svg",
                "Fig. 8: rear wheels T_z (at axle)",
                "T [N·m]",
                vec![("rear T_z", c(&|x| x.rear_wheels.tz))],
            ),
            (
                "fig09_body_Fx.svg",
                "Fig. 9: turntable joint F_x",
                "F [N]",
                vec![("F_x", c(&|x| x.turntable_joint.fx))],
            ),
            (
                "fig10_body_Fy.svg",
                "Fig. 10: turntable joint F_y",
                "F [N]",
                vec![("F_y", c(&|x| x.turntable_joint.fy))],
            ),
            (
                "fig11_body_Tz.svg",
                "Fig. 11: turntable joint T_z",
                "T [N·m]",
                vec![("T_z", c(&|x| x.turntable_joint.tz))],
            ),
            (
                "fig12_boom_F.svg",
                "Fig. 12: boom root F_x, F_y",
                "F [N]",
                vec![
                    ("F_x", c(&|x| x.boom_root.fx)),
                    ("F_y", c(&|x| x.boom_root.fy)),
                ],
            ),
            (
                "fig13_boom_Tz.svg",
                "Fig. 13: boom root T_z",
                "T [N·m]",
                vec![("T_z", c(&|x| x.boom_root.tz))],
            ),
            (
                "fig14_boom_omega.svg",
                "Fig. 14: boom angular velocity ω_z",
                "ω [rad/s]",
                vec![("ω_z", c(&|x| x.boom_angular_velocity))],
            ),
            (
                "fig15_cylinder_force.svg",
                "Fig. 15: cylinder force",
                "F [N]",
                vec![("F_cyl", c(&|x| x.cylinder.force))],
            ),
            (
                "fig16_piston_stroke.svg",
                "Fig. 16: piston stroke",
                "s [m]",
                vec![("stroke", c(&|x| x.cylinder.stroke))],
            ),
            (
                "fig17_piston_velocity.svg",
                "Fig. 17: piston velocity",
                "v [m/s]",
                vec![("ṡ", c(&|x| x.cylinder.velocity))],
            ),
            (
                "fig18_piston_F.svg",
                "Fig. 18: rod pin force on the boom",
                "F [N]",
                vec![
                    ("F_x", c(&|x| x.cylinder_pin[0])),
                    ("F_y", c(&|x| x.cylinder_pin[1])),
                ],
            ),
            (
                "fig19_platform_y.svg",
                "Fig. 19: platform (K + Q) height",
                "y [m]",
                vec![("y", c(&|x| x.platform_position[1]))],
            ),
            (
                "fig20_platform_vy.svg",
                "Fig. 20: platform v_y",
                "v [m/s]",
                vec![
                    ("v_y", c(&|x| x.platform_velocity[1])),
                    ("rigid hydraulics", c(&|x| x.platform_vy_rigid)),
                ],
            ),
            (
                "fig21_platform_ay.svg",
                "Fig. 21: platform a_y",
                "a [m/s²]",
                vec![("a_y", c(&|x| x.platform_acceleration[1]))],
            ),
        ];
        for (file, title, label, series) in &figs {
            plot(
                &out.join(file),
                title,
                label,
                &t,
                series,
                &paper_values(file, series),
            )?;
        }
        Ok(())
    }
}
