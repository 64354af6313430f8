//! `POST /api/pile_press/run`: the ZYJ860B scenario of the library
//! ([`lagrangian::models::pile_press`]) with the parameters the page sends, its comparison with
//! the paper, its modes and, with a shaper, the residual sway shaped against unshaped.

use crate::limits::{thin, Limits};
use crate::response::{error_json, Outcome};
use lagrangian::integrate::{Options, Rodas4};
use lagrangian::models::pile_press::comparison::{comparison_rows, CurveFigures};
use lagrangian::models::pile_press::{
    AutoSolver, CommandShapers, PilePress, PilePressParams, PilePressRun, Scenario, Summary,
    RODAS4_SETTINGS,
};
use lagrangian::models::SimulationFailure;
use lagrangian::shaping::{ShaperKind, DEFAULT_VIBRATION_TOLERANCE};
use lagrangian::Error;
use serde::Deserialize;
use serde_json::{json, Value};

/// The window after the slewing stop over which the residual sway is measured \[s\], as the
/// example `pile_press --shaper` measures it (longer than one sway period).
pub const RESIDUAL_WINDOW: f64 = 8.0;

/// Passes of the slewing shapers (docs/shaping.md: one pass leaves about 13 % of the sway, two
/// passes are the example's `shaped` case).
pub const SHAPER_PASSES: u32 = 2;

/// The shaper the page chose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShaperChoice {
    /// The paper's commands.
    #[default]
    None,
    /// Zero vibration.
    Zv,
    /// Zero vibration and derivative.
    Zvd,
    /// Extra insensitive at the library's default tolerance.
    Ei,
}

impl ShaperChoice {
    fn kind(self) -> Option<ShaperKind> {
        match self {
            ShaperChoice::None => None,
            ShaperChoice::Zv => Some(ShaperKind::Zv),
            ShaperChoice::Zvd => Some(ShaperKind::Zvd),
            ShaperChoice::Ei => Some(ShaperKind::Ei {
                vibration_tolerance: DEFAULT_VIBRATION_TOLERANCE,
            }),
        }
    }
}

/// The request: any subset of the library's parameters and scenario (the rest are the paper's
/// defaults), a shaper, and how many samples to return.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// Overrides of [`PilePressParams::zyj860b`] (the library's field names).
    #[serde(default)]
    pub params: PilePressParams,
    /// Overrides of [`Scenario::paper`].
    #[serde(default)]
    pub scenario: Scenario,
    /// The command shaper.
    #[serde(default)]
    pub shaper: ShaperChoice,
    /// Samples returned per series (default 1500).
    #[serde(default)]
    pub points: Option<u64>,
}

/// A request checked against the limits and by the library's own validation, ready to run.
#[derive(Debug, Clone)]
pub struct Prepared {
    model: PilePress,
    shaper: ShaperChoice,
    points: usize,
}

/// Checks `req`: the explorer's limits on the span and output step, then the library's
/// [`PilePress::new`] and [`Scenario::validate_summary`] (everything the summary needs, refused
/// before the run).
///
/// # Errors
/// The first [`Error::InvalidParameter`].
pub fn prepare(req: Request, limits: &Limits) -> Result<Prepared, Error> {
    let sc = &req.scenario;
    limits.check_span("t_end", sc.t_end, limits.pile_press_t_end, sc.output_step)?;
    let points = limits.points(req.points)?;
    let model = PilePress::new(req.params, req.scenario)?;
    model.scenario().validate_summary()?;
    Ok(Prepared {
        model,
        shaper: req.shaper,
        points,
    })
}

/// The defaults the page starts from, with the library's names.
pub fn defaults() -> Value {
    json!({
        "params": serde_json::to_value(PilePressParams::zyj860b()).unwrap_or(Value::Null),
        "scenario": serde_json::to_value(Scenario::paper()).unwrap_or(Value::Null),
        "shaper": "none",
    })
}

/// Runs a prepared request (blocking: call it on a blocking thread).
pub fn run(p: &Prepared) -> Outcome {
    let started = std::time::Instant::now();
    let model = &p.model;
    let (run, solver) = match simulate(model) {
        Ok(r) => r,
        Err(f) => return failure(model, &f.error, &f.partial, p.points, started),
    };
    let summary = match run.summary(model) {
        Ok(s) => s,
        Err(e) => return failure(model, &e, &run, p.points, started),
    };
    let Some(kind) = p.shaper.kind() else {
        let body = success(model, &run, &summary, solver, None, None, p.points, started);
        return Outcome::ok(body);
    };
    match shaped(model, &run, kind) {
        Ok(s) => {
            let shaping = shaping_json(p.shaper, &s);
            let body = success(
                &s.shaped_model,
                &s.shaped,
                &s.shaped_summary,
                s.solver,
                Some(shaping),
                Some(&s.plain),
                p.points,
                started,
            );
            Outcome::ok(body)
        }
        // The shaped run failed: its error and its partial trajectory.
        Err(ShapedFailure::Run(m, f)) => failure(&m, &f.error, &f.partial, p.points, started),
        // Before it: the error, and the unshaped run that was computed.
        Err(ShapedFailure::Before(e)) => failure(model, &e, &run, p.points, started),
    }
}

/// [`PilePress::simulate_auto`], and Rodas4 too where Dopri5 *failed* after its stiffness test
/// fired: `simulate_auto` switches only when Dopri5 completes (a stiff brake of 800 N·m with
/// shaped commands makes Dopri5 reach its step limit first; reported to the library).
fn simulate(model: &PilePress) -> Result<(PilePressRun, &'static str), Failure> {
    match model.simulate_auto() {
        Ok((run, AutoSolver::Dopri5)) => Ok((run, "Dopri5")),
        Ok((run, AutoSolver::Rodas4 { .. })) => Ok((run, "Rodas4 (Dopri5's stiffness test fired)")),
        Err(f) if f.partial.stats.stiffness_detected_at.is_some() => {
            let (rtol, atol, max_step) = RODAS4_SETTINGS;
            let options = Options::default().rtol(rtol).atol(atol).max_step(max_step);
            let solver = Rodas4::new(options).map_err(|e| SimulationFailure {
                error: e,
                partial: f.partial,
            })?;
            model
                .simulate_with(&solver)
                .map(|run| (run, "Rodas4 (Dopri5 failed after its stiffness test fired)"))
        }
        Err(f) => Err(f),
    }
}

type Failure = SimulationFailure<PilePressRun>;

/// The shaped case and the unshaped one over the same extended span, as
/// `examples/pile_press.rs --shaper` builds them (two passes of the slewing shapers).
struct Shaped {
    plain: PilePressRun,
    plain_residual: f64,
    shaped_model: PilePress,
    shaped: PilePressRun,
    shaped_summary: Summary,
    shaped_residual: f64,
    window: [f64; 2],
    rope_at_stop: f64,
    stop_duration: f64,
    solver: &'static str,
}

/// Why the shaped comparison failed: before the shaped run (design, the unshaped run), or in
/// the shaped run, whose partial trajectory is kept.
enum ShapedFailure {
    Before(Error),
    Run(Box<PilePress>, Failure),
}

impl From<Error> for ShapedFailure {
    fn from(e: Error) -> Self {
        ShapedFailure::Before(e)
    }
}

impl From<Failure> for ShapedFailure {
    fn from(f: Failure) -> Self {
        ShapedFailure::Before(f.error)
    }
}

fn shaped(
    model: &PilePress,
    run: &PilePressRun,
    kind: ShaperKind,
) -> Result<Shaped, ShapedFailure> {
    let (p, sc) = (model.params(), model.scenario());
    let rope = p.f_q - run.at(sc.slew_stop, |s| s.q[1]);
    let shapers = CommandShapers::design(model, kind, rope, SHAPER_PASSES)?;
    let mut ext = sc.clone();
    ext.t_end = sc.t_end.max(
        sc.slew_stop
            + shapers.slew_stop.duration()
            + sc.slew_stop_ramp.max(p.slew_brake_ramp)
            + RESIDUAL_WINDOW
            + 2.0,
    );
    let residual = |m: &PilePress, r: &PilePressRun| {
        let from = m.slew_stop_end();
        r.residual_sway(from, from + RESIDUAL_WINDOW)
    };
    let plain_model =
        PilePress::with_shaped_commands(p.clone(), ext.clone(), &CommandShapers::none())?;
    let plain = simulate(&plain_model)?.0;
    let plain_residual = residual(&plain_model, &plain)?;
    let shaped_model = PilePress::with_shaped_commands(p.clone(), ext, &shapers)?;
    let (shaped, solver) = match simulate(&shaped_model) {
        Ok(r) => r,
        Err(f) => return Err(ShapedFailure::Run(Box::new(shaped_model), f)),
    };
    let shaped_summary = shaped.summary(&shaped_model)?;
    let shaped_residual = residual(&shaped_model, &shaped)?;
    let from = shaped_model.slew_stop_end();
    Ok(Shaped {
        plain,
        plain_residual,
        window: [from, from + RESIDUAL_WINDOW],
        shaped_model,
        shaped,
        shaped_summary,
        shaped_residual,
        rope_at_stop: rope,
        solver,
        stop_duration: shapers.slew_stop.duration(),
    })
}

fn shaping_json(choice: ShaperChoice, s: &Shaped) -> Value {
    json!({
        "shaper": choice_name(choice),
        "passes": SHAPER_PASSES,
        "rope_length_at_slew_stop_m": s.rope_at_stop,
        "slew_stop_shaper_duration_s": s.stop_duration,
        "residual_window_s": s.window,
        "residual_sway_unshaped_rad": s.plain_residual,
        "residual_sway_shaped_rad": s.shaped_residual,
        "reduction_percent": (1.0 - s.shaped_residual / s.plain_residual) * 100.0,
        "t_end_s": s.shaped.samples.last().map(|x| x.t),
    })
}

fn choice_name(c: ShaperChoice) -> &'static str {
    match c {
        ShaperChoice::None => "none",
        ShaperChoice::Zv => "zv",
        ShaperChoice::Zvd => "zvd",
        ShaperChoice::Ei => "ei",
    }
}

/// The paper's values drawn over each plot (seed 000, section 2.3's text and Table 2; the same
/// as `examples/pile_press.rs` draws over its figures). Sways are amplitudes, drawn at ±.
pub fn paper_values() -> Value {
    json!({
        "rope_force": [
            {"label": "paper: max 9353 N at the start", "y": 9353.0, "x": [0.0, 5.0]},
            {"label": "paper: steady 7848 N", "y": 7848.0},
            {"label": "paper: F_max 8106 N, slewing braked", "y": 8106.0, "x": [30.0, 40.0]},
        ],
        "sway": [
            {"label": "paper: |q3| 0.052 rad at 15 s", "points": [[15.0, 0.052], [15.0, -0.052]], "series": "q3"},
            {"label": "paper: |q4| 0.042 rad at 27 s", "points": [[27.0, 0.042], [27.0, -0.042]], "series": "q4"},
        ],
        "slew_speed": [
            {"label": "paper: q̇5 max 57.3 rad/s at 0.4 s", "points": [[0.4, 57.3]], "series": "qd5"},
            {"label": "paper: q̇5 mean 51 rad/s", "y": 51.0},
        ],
        "hoist": [
            {"label": "paper: q̇1 steady 52.6 rad/s", "y": 52.6, "x": [4.0, 20.0]},
        ],
        "lift": [
            {"label": "paper: q2 3.5 m at 20 s", "points": [[20.0, 3.5]], "series": "q2"},
            {"label": "paper: q̇2 max 0.279 m/s", "y": 0.279, "x": [0.0, 5.0], "axis": "right"},
            {"label": "paper: q̇2 steady 0.162 m/s", "y": 0.162, "x": [5.0, 20.0], "axis": "right"},
        ],
    })
}

#[allow(clippy::too_many_arguments)]
fn success(
    model: &PilePress,
    run: &PilePressRun,
    summary: &Summary,
    solver: &str,
    shaping: Option<Value>,
    unshaped: Option<&PilePressRun>,
    points: usize,
    started: std::time::Instant,
) -> Value {
    // The rows that read figures off the curves need the run itself; if those cannot be read
    // (a run too short for the paper's windows), the table is left out rather than guessed.
    let comparison: Vec<Value> = match CurveFigures::from_run(model, run) {
        Ok(curves) => comparison_rows(summary, &curves)
            .iter()
            .map(|r| {
                json!({
                    "quantity": r.quantity,
                    "unit": r.unit,
                    "paper": r.paper,
                    "model": r.model,
                    "difference": r.difference_text(),
                    "basis": r.basis.label(),
                    "reason": r.reason,
                })
            })
            .collect(),
        Err(_) => Vec::new(),
    };
    let mut body = trajectory(model, run, points);
    let extra = json!({
        "ok": true,
        "error": Value::Null,
        "solver": solver,
        "stats": stats(run, started),
        "summary": {
            "k_dyn_start": summary.k_dyn_start,
            "k_dyn_slew_brake": summary.k_dyn_slew_brake,
            "rope_force_max_start_n": summary.rope_force_max_start_n,
            "rope_force_max_slew_brake_n": summary.rope_force_max_slew_brake_n,
            "slew_angle_final_deg": summary.slew_angle_final_deg,
        },
        "comparison": comparison,
        "comparison_for_defaults": model.params() == &PilePressParams::zyj860b()
            && model.scenario() == &Scenario::paper(),
        "modes": summary.modes,
        "shaping": shaping,
        "unshaped": unshaped.map(|u| {
            let idx = thin(u.samples.len(), points);
            json!({
                "t": idx.iter().map(|&i| u.samples[i].t).collect::<Vec<_>>(),
                "q3": idx.iter().map(|&i| u.samples[i].q[2]).collect::<Vec<_>>(),
                "q4": idx.iter().map(|&i| u.samples[i].q[3]).collect::<Vec<_>>(),
            })
        }),
    });
    merge(&mut body, extra);
    body
}

/// The answer to a run that failed: 422 with the library's error and the trajectory computed up
/// to the failure (`partial`), thinned to `points` samples.
pub fn failure(
    model: &PilePress,
    e: &Error,
    partial: &PilePressRun,
    points: usize,
    started: std::time::Instant,
) -> Outcome {
    let mut body = trajectory(model, partial, points);
    merge(
        &mut body,
        json!({
            "ok": false,
            "error": error_json(e),
            "stats": stats(partial, started),
            "comparison": [],
            "modes": model.modes().ok().map(|m| lagrangian::linear::mode_table(&m, &lagrangian::models::pile_press::COORDINATE_NAMES)),
        }),
    );
    Outcome::failed(body)
}

fn stats(run: &PilePressRun, started: std::time::Instant) -> Value {
    json!({
        "accepted": run.stats.accepted,
        "rejected": run.stats.rejected,
        "rhs_evals": run.stats.rhs_evals,
        "jacobian_evals": run.stats.jacobian_evals,
        "samples": run.samples.len(),
        "elapsed_ms": started.elapsed().as_secs_f64() * 1e3,
    })
}

fn merge(into: &mut Value, from: Value) {
    if let (Some(a), Value::Object(b)) = (into.as_object_mut(), from) {
        a.extend(b);
    }
}

/// The thinned samples: the series of the plots and what the animation draws.
fn trajectory(model: &PilePress, run: &PilePressRun, points: usize) -> Value {
    let idx = thin(run.samples.len(), points);
    let col = |f: &dyn Fn(&lagrangian::models::pile_press::Sample) -> f64| -> Vec<f64> {
        idx.iter().map(|&i| f(&run.samples[i])).collect()
    };
    let p = model.params();
    json!({
        "machine": "pile_press",
        "t": col(&|s| s.t),
        "series": {
            "rope_fall_force": col(&|s| s.rope_fall_force),
            "rope_fall_force_damped": col(&|s| s.rope_fall_force_damped),
            "q2": col(&|s| s.q[1]),
            "qd1": col(&|s| s.qd[0]),
            "qd2": col(&|s| s.qd[1]),
            "q3": col(&|s| s.q[2]),
            "q4": col(&|s| s.q[3]),
            "qd5": col(&|s| s.qd[4]),
            "q6": col(&|s| s.q[5]),
            "qd6": col(&|s| s.qd[5]),
            "rope_length": col(&|s| p.f_q - s.q[1]),
            "pile_x": col(&|s| s.pile_position[0]),
            "pile_y": col(&|s| s.pile_position[1]),
            "pile_z": col(&|s| s.pile_position[2]),
        },
        "geometry": {
            "x0": p.x0, "l": p.l, "h": p.h, "alpha": p.alpha, "f_q": p.f_q,
            "l2": p.l2, "l3": p.l3,
        },
        "t_end": model.scenario().t_end,
        "paper": paper_values(),
    })
}
