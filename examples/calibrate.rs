//! The pile press's hand calibrations redone as identifications (issue 26, items 3–5): each fit
//! takes the unknowns the paper does not give, fits them to some of the paper's reported values
//! on the exact sensitivities, and predicts others it did not use (held out).
//!
//! ```text
//! cargo run --release --example calibrate                # start, rope and slew: about 2 min
//! cargo run --release --example calibrate -- --only start
//! cargo run --release --example calibrate -- --only brake # slow: see below
//! ```
//!
//! Writes `target/calibrate/summary.json` (key `identification`: each fit's unknowns,
//! residuals, covariance, combinations and held-out predictions) and prints Markdown tables
//! as docs/models/pile-press.md quotes them.
//!
//! The fits:
//!
//! 1. **start**: the hoist relief torque to Table 2's F_max at the start (9354.8 N); held out:
//!    Table 2's F_mean at the start (7848 N). Replaces the bisection on k_start.
//! 2. **rope**: the rope's stiffness S₁ and damping K (the printed reading) to the pile's peak
//!    speed (0.279 m/s, Fig. 7) and Table 2's F_max at the start, the hoist relief torque held;
//!    held out: F_mean at the start and the pile's steady speed (0.162 m/s, Fig. 7).
//! 3. **slew**: the slewing motor's droop and relief torque to the slewing motor's peak speed
//!    (57.3 rad/s, Fig. 13) and its mean over the slew (51 rad/s); held out: the slewing
//!    mechanism's peak q̇₆ (57.3/i₂ rad/s, Fig. 15). Replaces the grid search (the lever ramp
//!    0.12 s and the set-point 51.2 rad/s held).
//! 4. **brake** (only with `--only brake`): the slewing brake's torque and slip speed to
//!    Table 3's Δ after the brake (258 N) and Table 2's k there (1.03), then the torque alone to
//!    Δ. The runs start at the brake's engagement (the brake values act from there only) from
//!    the model's own state, but each goes through the brake's slip, which makes the slewing
//!    motor stiff for Dopri5: on a loaded machine the two fits did not finish within 20
//!    minutes (from 0 s at rtol 1e-9: not within 25). Not yet reported (issue 26).
//!
//! Uncertainty of a reported value: 1 % of it, the agreement this project's comparison tables
//! ask of a reproduction; each interval is then the range of the unknown that keeps its fitted
//! rows within that agreement (a choice, stated in docs/sensitivities.md).

use clap::Parser;
use lagrangian::identification::{
    identifiability, identify, predict, Experiment, FitOptions, HeldOutPrediction, Identification,
    Prediction, Target, Unknown,
};
use lagrangian::integrate::{Dopri5, Options, Problem, SecondOrder, Solver};
use lagrangian::models::pile_press::{
    DriveParameters, PilePress, PilePressParams, Scenario, DRIVE_PARAMETERS,
};
use lagrangian::sensitivity::run::{window_maximum, window_mean, Output, Sensitivities};
use lagrangian::sensitivity::{Parametric, Subset};
use lagrangian::{DualScalar, Error};
use nalgebra::{DMatrix, DVector, SVector};
use std::time::Instant;

#[derive(Parser)]
#[command(about = "Fit the pile press's unknown drive values to the paper (issue 26)")]
struct Cli {
    /// Run one fit only: start, rope, slew or brake.
    #[arg(long)]
    only: Option<String>,
    /// Output directory.
    #[arg(long, default_value = "target/calibrate")]
    out: std::path::PathBuf,
}

/// A quantity of the run, generic over the scalar (no drive parameter enters it).
#[derive(Clone, Copy)]
enum Quantity {
    /// The elastic rope-fall force `S₁Δl·c/a` of the comparison tables [N].
    RopeFallForce {
        s1: f64,
        c: f64,
        r: f64,
        m4g: f64,
        falls: f64,
    },
    /// `q̇₂`, the pile's speed [m/s].
    PileSpeed,
    /// `q̇₅` [rad/s].
    SlewMotorSpeed,
    /// `q̇₆` [rad/s].
    SlewSpeed,
}

impl<const Q: usize> Output<6, Q> for Quantity {
    fn value<D: DualScalar>(
        &self,
        _p: &SVector<D, Q>,
        _t: D,
        q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> D {
        match *self {
            Quantity::RopeFallForce {
                s1,
                c,
                r,
                m4g,
                falls,
            } => ((q[0] * r - q[1]) * c + m4g / (c * s1)) * (s1 * c / falls),
            Quantity::PileSpeed => qd[1],
            Quantity::SlewMotorSpeed => qd[4],
            Quantity::SlewSpeed => qd[5],
        }
    }
}

/// A window statistic of a quantity.
#[derive(Clone, Copy)]
enum Statistic {
    Max(Quantity, (f64, f64)),
    Mean(Quantity, (f64, f64)),
    /// `max − mean` over the window.
    Excess(Quantity, (f64, f64)),
    /// `max / mean` over the window.
    Coefficient(Quantity, (f64, f64)),
}

/// A fit's experiment: a sensitivity run of the drive parameters `idx` to `t_end`, and the
/// statistics of each target.
struct DriveExperiment<'a, M, const P: usize, const Q: usize> {
    subset: Subset<'a, M, P, Q>,
    stats: Vec<Statistic>,
    t_end: f64,
    stops: Vec<f64>,
    rtol: f64,
    /// Where the sensitivity runs start: `(t₀, q, q̇)`, the static state at 0, or the model's
    /// own state at a time before which the unknowns do not act (their sensitivities are zero
    /// there).
    start: (f64, SVector<f64, 6>, SVector<f64, 6>),
    runs: usize,
}

/// Grid spacing for locating maxima: 2.5 ms, below a sixth of the rope mode's period (64 ms).
const GRID_STEP: f64 = 2.5e-3;

impl<M: Parametric<6, P>, const P: usize, const Q: usize> DriveExperiment<'_, M, P, Q> {
    fn run<const C: usize>(&mut self, theta: &[f64]) -> Result<Prediction, Error> {
        self.runs += 1;
        let p = SVector::<f64, Q>::from_column_slice(theta);
        let sys = Sensitivities::<_, 6, Q, C>::with_parameters(&self.subset, p)?;
        let (t0, q0, qd0) = self.start;
        let problem = Problem::new(t0, sys.state(&q0, &qd0), self.t_end)?
            .with_stop_times(&self.stops)?
            .dense_output(true);
        let opts = Options::default()
            .rtol(self.rtol)
            .atol(self.rtol * 1e-2)
            .max_steps(50_000_000);
        let sol = Dopri5::new(opts)?.solve(&sys, &problem)?;
        let m = self.stats.len();
        let mut values = DVector::zeros(m);
        let mut jac = DMatrix::zeros(m, Q);
        for (i, st) in self.stats.iter().enumerate() {
            let grid = |w: (f64, f64)| (((w.1 - w.0) / GRID_STEP).ceil() as usize).max(8);
            let half = |w: (f64, f64)| 2 * grid(w);
            let (y, dy): (f64, SVector<f64, Q>) = match *st {
                Statistic::Max(y, w) => {
                    let mx = window_maximum(&sys, &y, &sol, w, grid(w))?;
                    (mx.value, mx.sensitivity)
                }
                Statistic::Mean(y, w) => window_mean(&sys, &y, &sol, w, half(w))?,
                Statistic::Excess(y, w) => {
                    let mx = window_maximum(&sys, &y, &sol, w, grid(w))?;
                    let (mean, dmean) = window_mean(&sys, &y, &sol, w, half(w))?;
                    (mx.value - mean, mx.sensitivity - dmean)
                }
                Statistic::Coefficient(y, w) => {
                    let mx = window_maximum(&sys, &y, &sol, w, grid(w))?;
                    let (mean, dmean) = window_mean(&sys, &y, &sol, w, half(w))?;
                    (
                        mx.value / mean,
                        (mx.sensitivity * mean - dmean * mx.value) / (mean * mean),
                    )
                }
            };
            values[i] = y;
            jac.row_mut(i).copy_from(&dy.transpose());
        }
        Ok(Prediction {
            values,
            jacobian: Some(jac),
        })
    }
}

impl<M: Parametric<6, P>, const P: usize> Experiment for DriveExperiment<'_, M, P, 1> {
    fn predict(&mut self, theta: &[f64], _with_jacobian: bool) -> Result<Prediction, Error> {
        self.run::<4>(theta)
    }
}

impl<M: Parametric<6, P>, const P: usize> Experiment for DriveExperiment<'_, M, P, 2> {
    fn predict(&mut self, theta: &[f64], _with_jacobian: bool) -> Result<Prediction, Error> {
        self.run::<6>(theta)
    }
}

/// One fit's record in summary.json.
#[derive(serde::Serialize)]
struct FitRecord {
    name: String,
    replaces: String,
    fitted_to: Vec<Target>,
    result: Result<Identification, String>,
    held_out: Vec<HeldOutPrediction>,
    runs: usize,
    seconds: f64,
}

fn target(name: &str, value: f64) -> Result<Target, Error> {
    Target::new(name, value, 0.01 * value.abs())
}

fn markdown(r: &FitRecord) -> String {
    let mut s = format!("#### Fit `{}` (replaces {})\n\n", r.name, r.replaces);
    match &r.result {
        Err(e) => s += &format!("Refused: {e}\n\n"),
        Ok(fit) => {
            s += "| unknown | start | fitted | standard error | 95 % interval | on a bound |\n|---|---|---|---|---|---|\n";
            for u in &fit.unknowns {
                s += &format!(
                    "| {} | {:.4} | {:.4} | {:.3e} | [{:.4}, {:.4}] | {} |\n",
                    u.name,
                    u.initial,
                    u.value,
                    u.standard_error,
                    u.interval_95.0,
                    u.interval_95.1,
                    if u.at_bound { "yes" } else { "no" }
                );
            }
            s += "\n| row | basis | paper | model | (model − paper)/σ |\n|---|---|---|---|---|\n";
            for res in &fit.residuals {
                s += &format!(
                    "| {} | fitted to this row | {} | {:.4} | {:+.3} |\n",
                    res.name, res.target, res.predicted, res.normalized
                );
            }
            for h in &r.held_out {
                s += &format!(
                    "| {} | held out | {} | {:.4} ± {:.2e} | {:+.3} |\n",
                    h.name, h.reported, h.predicted, h.predicted_standard_error, h.z
                );
            }
            s += &format!(
                "\nχ² = {:.3e} for {} degrees of freedom; {} ({} iterations, {} runs, {:.0} s). \
                 Combinations (singular value: weights on the unknowns in units of their scales): {}\n\n",
                fit.chi_square,
                fit.degrees_of_freedom,
                fit.termination,
                fit.iterations,
                r.runs,
                r.seconds,
                fit.combinations
                    .iter()
                    .map(|c| format!("{:.3e}: {c}", c.singular_value))
                    .collect::<Vec<_>>()
                    .join("; ")
            );
        }
    }
    s
}

#[allow(clippy::too_many_arguments)]
fn fit<M: Parametric<6, P>, const P: usize, const Q: usize>(
    name: &str,
    replaces: &str,
    m: &PilePress,
    drives: &M,
    idx: [usize; Q],
    unknowns: &[Unknown],
    fitted: Vec<(Statistic, Target)>,
    held: Vec<(Statistic, Target)>,
    (t_end, rtol, max_evaluations, acts_from): (f64, f64, usize, f64),
) -> Result<FitRecord, Error>
where
    for<'a> DriveExperiment<'a, M, P, Q>: Experiment,
{
    let clock = Instant::now();
    let (q0, qd0) = m.static_equilibrium();
    let start = if acts_from > 0.0 {
        // The model's own run up to where the unknowns begin to act.
        let before: Vec<f64> = m
            .stop_times()
            .into_iter()
            .filter(|t| *t < acts_from)
            .collect();
        let problem = Problem::new(
            0.0,
            SecondOrder::<PilePress, 6>::state(&q0, &qd0),
            acts_from,
        )?
        .with_stop_times(&before)?;
        let opts = Options::default()
            .rtol(1e-11)
            .atol(1e-13)
            .max_steps(50_000_000);
        let sol = Dopri5::new(opts)?.solve(&SecondOrder::new(m), &problem)?;
        let x = sol.final_state().ok_or(Error::invalid_option(
            "acts_from",
            acts_from,
            "a time the run reaches",
        ))?;
        (
            acts_from,
            x.column(0).into_owned(),
            x.column(1).into_owned(),
        )
    } else {
        (0.0, q0, qd0)
    };
    let stops: Vec<f64> = m
        .stop_times()
        .into_iter()
        .filter(|t| *t > start.0 && *t < t_end)
        .collect();
    let mut e = DriveExperiment {
        subset: Subset::new(drives, idx)?,
        stats: fitted.iter().map(|(s, _)| *s).collect(),
        t_end,
        stops: stops.clone(),
        rtol,
        start,
        runs: 0,
    };
    let targets: Vec<Target> = fitted.iter().map(|(_, t)| t.clone()).collect();
    let options = FitOptions {
        max_evaluations,
        ..FitOptions::default()
    };
    let result = identify(&mut e, unknowns, &targets, &options);
    let mut runs = e.runs;
    let (result, held_out) = match result {
        Ok(fit) => {
            let mut h = DriveExperiment {
                subset: Subset::new(drives, idx)?,
                stats: held.iter().map(|(s, _)| *s).collect(),
                t_end,
                stops,
                rtol,
                start,
                runs: 0,
            };
            let held_targets: Vec<Target> = held.iter().map(|(_, t)| t.clone()).collect();
            let out = if held_targets.is_empty() {
                Vec::new()
            } else {
                predict(&mut h, &fit, &held_targets)?
            };
            runs += h.runs;
            (Ok(fit), out)
        }
        Err(err @ Error::IllPosedFit { .. }) => {
            let combos = identifiability(&mut e, unknowns, &targets)?;
            runs = e.runs;
            let s: Vec<String> = combos
                .iter()
                .map(|c| format!("{:.3e}: {c}", c.singular_value))
                .collect();
            (
                Err(format!("{err} [singular values: {}]", s.join("; "))),
                Vec::new(),
            )
        }
        // A fit that runs out of evaluations is a result too: recorded with its last values.
        Err(err @ Error::NotConverged { .. }) => (Err(err.to_string()), Vec::new()),
        Err(err) => return Err(err),
    };
    Ok(FitRecord {
        name: name.into(),
        replaces: replaces.into(),
        fitted_to: targets,
        result,
        held_out,
        runs,
        seconds: clock.elapsed().as_secs_f64(),
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cli = Cli::parse();
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let drives = DriveParameters::new(&m)?;
    let names = drives.parameter_names();
    let p = m.params();
    let rope = Quantity::RopeFallForce {
        s1: p.s1,
        c: p.hook_factor(),
        r: p.r,
        m4g: p.m4 * p.g,
        falls: p.falls,
    };
    let sc = m.scenario();
    // The brake fit runs only when asked for (see the header).
    let run = |n: &str| match cli.only.as_deref() {
        None => n != "brake",
        Some(o) => o == n,
    };
    let mut records = Vec::new();
    if run("start") {
        let holding = p.holding_torque();
        let w = (0.0, 10.0);
        records.push(fit::<_, DRIVE_PARAMETERS, 1>(
            "start",
            "the bisection of the hoist relief torque on k_start (163.8 N·m)",
            &m,
            &drives,
            [0],
            &[Unknown::new(names[0], 120.0, (1.05 * holding, 2000.0))?],
            vec![(
                Statistic::Max(rope, w),
                target("Table 2: F_max, start (0–10 s) [N]", 9354.8)?,
            )],
            vec![(
                Statistic::Mean(rope, w),
                target("Table 2: F_mean, start [N]", 7848.0)?,
            )],
            (10.0, 1e-9, 200, 0.0),
        )?);
    }
    if run("rope") {
        let pn = m.parameter_names();
        let start = (0.0, 10.0);
        let steady = (
            0.5 * (sc.hoist_start + sc.hoist_ramp + sc.hoist_stop),
            sc.hoist_stop,
        );
        // Two starts: the printed values, and the hook reading's (S₁ and K at the hook, i.e.
        // a²S₁ = S₁ printed: S₁/a², K/a² under the printed reading), since χ² may have more
        // than one minimum.
        let a2 = p.hook_factor() * p.hook_factor();
        for (label, s1, k) in [
            ("rope, from the printed S₁, K", p.s1, p.k),
            (
                "rope, from S₁/a², K/a² (the hook reading)",
                p.s1 / a2,
                p.k / a2,
            ),
        ] {
            records.push(fit::<_, 10, 2>(
                label,
                "the printed reading of the rope's stiffness and damping (S₁, K as given)",
                &m,
                &m,
                [6, 8],
                &[
                    Unknown::new(pn[6], s1, (1e3, 1e9))?.with_scale(p.s1)?,
                    Unknown::new(pn[8], k, (1.0, 1e7))?.with_scale(p.k)?,
                ],
                vec![
                    (
                        Statistic::Max(Quantity::PileSpeed, start),
                        target("pile peak speed q̇₂ (Fig. 7) [m/s]", 0.279)?,
                    ),
                    (
                        Statistic::Max(rope, start),
                        target("Table 2: F_max, start (0–10 s) [N]", 9354.8)?,
                    ),
                ],
                vec![
                    (
                        Statistic::Mean(rope, start),
                        target("Table 2: F_mean, start [N]", 7848.0)?,
                    ),
                    (
                        Statistic::Mean(Quantity::PileSpeed, steady),
                        target("pile steady speed q̇₂ (Fig. 7) [m/s]", 0.162)?,
                    ),
                ],
                (sc.hoist_stop, 1e-9, 200, 0.0),
            )?);
        }
    }
    if run("slew") {
        let w = (sc.slew_start, sc.slew_stop);
        records.push(fit::<_, DRIVE_PARAMETERS, 2>(
            "slew",
            "the grid search of the slewing droop and relief torque (9 N·m·s/rad, 300 N·m)",
            &m,
            &drives,
            [1, 2],
            &[
                Unknown::new(names[1], 5.0, (0.5, 100.0))?,
                Unknown::new(names[2], 200.0, (20.0, 2000.0))?,
            ],
            vec![
                (
                    Statistic::Max(Quantity::SlewMotorSpeed, (0.0, 2.0)),
                    target("slewing motor peak speed (Fig. 13) [rad/s]", 57.3)?,
                ),
                (
                    Statistic::Mean(Quantity::SlewMotorSpeed, w),
                    target("slewing motor mean speed (Fig. 13) [rad/s]", 51.0)?,
                ),
            ],
            vec![(
                Statistic::Max(Quantity::SlewSpeed, (0.0, 2.0)),
                target(
                    "slewing mechanism peak speed 57.3/i₂ (Fig. 15) [rad/s]",
                    57.3 / p.i2,
                )?,
            )],
            (sc.slew_stop, 1e-9, 200, 0.0),
        )?);
    }
    if run("brake") {
        let w = (
            sc.slew_stop,
            (m.slew_brake_engage_time() + 10.0).min(sc.t_end),
        );
        let brake_rows = || -> Result<Vec<(Statistic, Target)>, Error> {
            Ok(vec![
                (
                    Statistic::Excess(rope, w),
                    target("Table 3: Δ, slewing braked [N]", 258.0)?,
                ),
                (
                    Statistic::Coefficient(rope, w),
                    target("Table 2: k, slewing braked", 1.03)?,
                ),
            ])
        };
        records.push(fit::<_, DRIVE_PARAMETERS, 2>(
            "brake pair",
            "the chosen slewing brake (400 N·m, 0.5 rad/s)",
            &m,
            &drives,
            [3, 4],
            &[
                Unknown::new(names[3], 400.0, (300.0, 5000.0))?,
                Unknown::new(names[4], 0.5, (0.05, 5.0))?,
            ],
            brake_rows()?,
            Vec::new(),
            // The brake acts from its engagement only: the runs start there from the model's
            // own state. 1e-7: the brake's slip makes the motor stiff for Dopri5; Δ needs the
            // force to ~0.1 N of 7 848 (1e-5), which 1e-7 keeps. At most 20 runs per fit.
            (w.1, 1e-7, 20, m.slew_brake().engage_time()),
        )?);
        let mut rows = brake_rows()?;
        let k_row = rows.pop().expect("two rows");
        records.push(fit::<_, DRIVE_PARAMETERS, 1>(
            "brake torque",
            "the chosen slewing brake torque (400 N·m)",
            &m,
            &drives,
            [3],
            &[Unknown::new(names[3], 400.0, (300.0, 5000.0))?],
            rows,
            vec![k_row],
            // The brake acts from its engagement only: the runs start there from the model's
            // own state. 1e-7: the brake's slip makes the motor stiff for Dopri5; Δ needs the
            // force to ~0.1 N of 7 848 (1e-5), which 1e-7 keeps. At most 20 runs per fit.
            (w.1, 1e-7, 20, m.slew_brake().engage_time()),
        )?);
    }
    std::fs::create_dir_all(&cli.out)?;
    let json = serde_json::json!({ "identification": records });
    let path = cli.out.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json)?)?;
    for r in &records {
        print!("{}", markdown(r));
    }
    println!("Wrote {}", path.display());
    Ok(())
}
