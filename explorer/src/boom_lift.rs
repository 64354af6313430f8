//! `POST /api/boom_lift/run`: the JLG 660SJ lifting scenario of the library
//! ([`lagrangian::models::boom_lift`]) with the flow ramp, payload and cylinder model the page
//! sends, its comparison with the paper and its modes.

use crate::limits::{thin, Limits};
use crate::response::{error_json, Outcome};
use lagrangian::models::boom_lift::scenario::{self, RunOptions, ScenarioRun};
use lagrangian::models::boom_lift::{
    body, BoomLift, BoomLiftParams, BoomLiftSample, CylinderModel, PrescribedBoomLift,
};
use lagrangian::Error;
use serde::Deserialize;
use serde_json::{json, Value};

/// A point `[x, y]` of the drawing \[m\].
type Vec2 = [f64; 2];

/// Longest flow ramp-in \[s\]: the flow's plateau ends at 12 s in the paper's scenario.
pub const MAX_FLOW_RAMP: f64 = 10.0;

/// The request: what an engineer varies, every other value the paper's
/// ([`BoomLiftParams::jlg_660sj`]).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// Ramp-in of the flow from 0 to its plateau \[s\]; 0 (the default) is the paper's step
    /// ([`scenario::ramped_in`]).
    #[serde(default)]
    pub flow_ramp: Option<f64>,
    /// Payload in the basket, the library's `load.mass` \[kg\] (paper: 454 kg).
    #[serde(default)]
    pub payload: Option<f64>,
    /// The cylinder model (`prescribed`, the paper's eq. (9), or `compliant`).
    #[serde(default)]
    pub cylinder: Option<CylinderModel>,
    /// End of the run, the library's `scenario.t_end` \[s\] (paper: 15 s).
    #[serde(default)]
    pub t_end: Option<f64>,
    /// Output step \[s\] (default 10 ms).
    #[serde(default)]
    pub output_step: Option<f64>,
    /// Samples returned per series (default 1500).
    #[serde(default)]
    pub points: Option<u64>,
}

/// A request checked against the limits and by the library's validation.
#[derive(Debug, Clone)]
pub struct Prepared {
    params: BoomLiftParams,
    geometry: BoomLift,
    opts: RunOptions,
    points: usize,
}

/// Checks `req` against the limits, builds the parameters and the model it names (the library's
/// [`BoomLiftParams::validate`] and static equilibrium, refused before the run).
///
/// # Errors
/// The first [`Error::InvalidParameter`].
pub fn prepare(req: Request, limits: &Limits) -> Result<Prepared, Error> {
    let mut params = BoomLiftParams::jlg_660sj();
    let opts = RunOptions {
        output_step: req.output_step.unwrap_or(RunOptions::default().output_step),
        ..RunOptions::default()
    };
    if let Some(t) = req.t_end {
        params.scenario.t_end = t;
    }
    limits.check_span(
        "scenario.t_end",
        params.scenario.t_end,
        limits.boom_lift_t_end,
        opts.output_step,
    )?;
    let points = limits.points(req.points)?;
    if let Some(ramp) = req.flow_ramp {
        if !(0.0..=MAX_FLOW_RAMP).contains(&ramp) {
            return Err(Error::invalid_parameter(
                "flow_ramp",
                ramp,
                format!(
                    "a ramp-in time 0 ≤ t ≤ {MAX_FLOW_RAMP} s (0 is the paper's step; the flow's \
                     plateau ends at 12 s)"
                ),
            ));
        }
        if ramp > 0.0 {
            params.scenario.flow = scenario::ramped_in(&params.scenario.flow, ramp);
        }
    }
    if let Some(m) = req.payload {
        params.load.mass = m;
    }
    if let Some(c) = req.cylinder {
        params.scenario.cylinder = c;
    }
    params.validate()?;
    let geometry = match params.scenario.cylinder {
        CylinderModel::Prescribed => PrescribedBoomLift::new(params.clone())?
            .column_model()
            .clone(),
        CylinderModel::Compliant => BoomLift::new(params.clone())?,
    };
    Ok(Prepared {
        params,
        geometry,
        opts,
        points,
    })
}

/// The defaults the page starts from.
pub fn defaults() -> Value {
    let p = BoomLiftParams::jlg_660sj();
    json!({
        "flow_ramp": 0.0,
        "payload": p.load.mass,
        "cylinder": p.scenario.cylinder,
        "t_end": p.scenario.t_end,
        "output_step": RunOptions::default().output_step,
        "flow": p.scenario.flow,
    })
}

/// Runs a prepared request (blocking).
pub fn run(p: &Prepared) -> Outcome {
    let started = std::time::Instant::now();
    match scenario::run_configured(&p.params, &p.opts) {
        Ok(run) => Outcome::ok(success(p, &run, started)),
        Err(f) => {
            let mut body = trajectory(p, &f.partial);
            merge(
                &mut body,
                json!({
                    "ok": false,
                    "error": error_json(&f.error),
                    "comparison": [],
                    "modes": [],
                    "stats": {"samples": f.partial.len(),
                              "elapsed_ms": started.elapsed().as_secs_f64() * 1e3},
                }),
            );
            Outcome::failed(body)
        }
    }
}

fn success(p: &Prepared, run: &ScenarioRun, started: std::time::Instant) -> Value {
    let comparison: Vec<Value> = scenario::comparison(&run.summary)
        .iter()
        .map(|r| {
            json!({
                "quantity": r.quantity,
                "unit": r.unit,
                "paper": r.paper,
                "model": r.ours,
                "difference": r.relative_difference()
                    .map(|d| format!("{:+.2} %", d * 100.0))
                    .unwrap_or_else(|| "—".into()),
                "reason": r.note,
                "source": r.source,
            })
        })
        .collect();
    let mut body = trajectory(p, &run.samples);
    let extra = json!({
        "ok": true,
        "error": Value::Null,
        "comparison": comparison,
        "comparison_for_defaults": p.params == BoomLiftParams::jlg_660sj(),
        "modes": run.summary.modes,
        "stats": {
            "accepted": run.stats.accepted,
            "rejected": run.stats.rejected,
            "rhs_evals": run.stats.rhs_evals,
            "samples": run.samples.len(),
            "elapsed_ms": started.elapsed().as_secs_f64() * 1e3,
        },
    });
    merge(&mut body, extra);
    body
}

fn merge(into: &mut Value, from: Value) {
    if let (Some(a), Value::Object(b)) = (into.as_object_mut(), from) {
        a.extend(b);
    }
}

/// The paper's values drawn over the plots (seed 001, section 4's text, as
/// `examples/boom_lift.rs` draws them); the wheels' peaks are magnitudes, drawn with the sign
/// of our curve's extreme.
fn paper_values(samples: &[BoomLiftSample]) -> Value {
    let extreme = |f: &dyn Fn(&BoomLiftSample) -> f64| {
        samples
            .iter()
            .map(f)
            .filter(|y| y.is_finite())
            .fold(0.0_f64, |a, y| if y.abs() > a.abs() { y } else { a })
    };
    let signed = |v: f64, e: f64| if e < 0.0 { -v } else { v };
    let front_fy = extreme(&|s| s.front_clamp.fy);
    let front_tz = extreme(&|s| s.front_clamp.tz);
    let rear_fy = extreme(&|s| s.rear_wheels.fy);
    json!({
        "flow": [
            {"label": "paper: 0.0009 m³/s to 12 s, 0 at 14 s", "points": [[0.0, 9e-4], [12.0, 9e-4], [14.0, 0.0]], "series": "flow"},
        ],
        "wheels": [
            {"label": "paper: front |F_y| max 132 kN", "y": signed(1.32e5, front_fy), "x": [0.0, 4.0]},
            {"label": "paper: rear |F_y| max 87 kN", "y": signed(87_000.0, rear_fy), "x": [0.0, 4.0]},
        ],
        "front_tz": [
            {"label": "paper: |T_z| max 77 kN·m", "y": signed(77_000.0, front_tz), "x": [0.0, 4.0]},
            {"label": "paper: |T_z| mean 55 kN·m", "y": signed(55_000.0, front_tz), "x": [4.0, 12.0]},
        ],
        "platform_v": [
            {"label": "paper: v_y 0.25 m/s", "y": 0.25, "x": [4.0, 12.0]},
        ],
    })
}

fn trajectory(p: &Prepared, samples: &[BoomLiftSample]) -> Value {
    let idx = thin(samples.len(), p.points);
    let col = |f: &dyn Fn(&BoomLiftSample) -> f64| -> Vec<f64> {
        idx.iter().map(|&i| f(&samples[i])).collect()
    };
    let g = &p.geometry;
    let pp = g.params();
    let pts = |f: &dyn Fn(&BoomLiftSample) -> Vec2| -> Vec<Vec2> {
        idx.iter().map(|&i| f(&samples[i])).collect()
    };
    let rod_pin = |theta: f64| -> Vec2 {
        let (s, c) = theta.sin_cos();
        let [ba, bn] = pp.cylinder.boom_pin;
        let pv = pp.boom.pivot;
        [c * ba - s * bn + pv[0], s * ba + c * bn + pv[1]]
    };
    json!({
        "machine": "boom_lift",
        "t": col(&|s| s.t),
        "series": {
            "flow": col(&|s| g.flow().value(s.t)),
            "front_fy": col(&|s| s.front_wheels.fy),
            "front_clamp_fy": col(&|s| s.front_clamp.fy),
            "rear_fy": col(&|s| s.rear_wheels.fy),
            "front_tz": col(&|s| s.front_wheels.tz),
            "front_clamp_tz": col(&|s| s.front_clamp.tz),
            "cylinder_force": col(&|s| s.cylinder.force),
            "stroke": col(&|s| s.cylinder.stroke),
            "piston_velocity": col(&|s| s.cylinder.velocity),
            "platform_y": col(&|s| s.platform_position[1]),
            "platform_vy": col(&|s| s.platform_velocity[1]),
            "platform_vy_rigid": col(&|s| s.platform_vy_rigid),
            "platform_ax": col(&|s| s.platform_acceleration[0]),
            "platform_ay": col(&|s| s.platform_acceleration[1]),
            "boom_omega": col(&|s| s.boom_angular_velocity),
            "theta": col(&|s| s.q[0]),
            "u": col(&|s| s.q[1]),
            "phi": col(&|s| s.q[2]),
        },
        "anim": {
            "tip": pts(&|s| g.tip_pin(&s.q)),
            "rod_pin": pts(&|s| rod_pin(s.q[0])),
            "cabin": pts(&|s| { let b = g.bodies(&s.q)[body::CABIN]; [b.x, b.y] }),
            "load": pts(&|s| { let b = g.bodies(&s.q)[body::LOAD]; [b.x, b.y] }),
            "platform": pts(&|s| s.platform_position),
        },
        "geometry": {
            "pivot": pp.boom.pivot,
            "boom_length": pp.boom.length,
            "telescope_length": pp.telescope.length,
            "tip_at_rest": pp.telescope.tip_at_rest,
            "base_pin": pp.cylinder.base_pin,
            "front_wheel_x": pp.supports.front_wheel_x,
            "rear_wheel_x": pp.supports.rear_wheel_x,
            "wheel_radius": pp.supports.wheel_radius,
            "slew_bearing": pp.supports.slew_bearing,
            "counterweight": pp.counterweight.cg,
            "cabin_offset": pp.cabin.offset,
        },
        "t_end": pp.scenario.t_end,
        "paper": paper_values(samples),
    })
}
