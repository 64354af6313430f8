//! The paper's three-phase lifting scenario (section 4): lifting at full flow for 0 < t < 12 s,
//! the flow ramped to zero by t = 14 s, standstill until 15 s; its outputs and the figures the
//! paper reports, side by side with ours.

use super::hydraulic::HydraulicBoomLift;
use super::params::CylinderModel;
use super::prescribed::PrescribedBoomLift;
use super::{BoomLift, BoomLiftParams, BoomLiftSample};
use crate::analysis::window_stats;
use crate::error::Short;
use crate::integrate::{
    uniform_grid, Dopri5, Options, Problem, Rodas4, SecondOrder, Solution, Solver, Stats,
    MAX_GRID_SAMPLES,
};
use crate::linear::{mode_table, ModeRow};
use crate::models::{Basis, SimulationFailure};
use crate::Error;

/// The paper's lifting speed of the platform [m/s] (Fig. 20 and the data of Fig. 1).
pub const PAPER_LIFT_SPEED: f64 = 0.25;

/// Integration and sampling settings of a scenario run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Spacing of the output samples \[s\].
    pub output_step: f64,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
    /// Absolute tolerance of the integrator.
    pub atol: f64,
    /// Largest step \[s\].
    pub max_step: f64,
    /// The integrator.
    pub method: Method,
}

/// The integrator of a scenario run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Dormand–Prince 5(4) ([`Dopri5`]).
    #[default]
    Dopri5,
    /// The L-stable Rosenbrock method with the model's exact Jacobian
    /// ([`Rodas4`]), for a stiff variant (a stiffer oil column).
    Rodas4,
}

impl Default for RunOptions {
    /// 10 ms samples, rtol = atol = 1e-9, steps ≤ 10 ms (the fastest mode, the platform on its
    /// levelling spring, has a period of about 0.18 s).
    fn default() -> Self {
        Self {
            output_step: 0.01,
            rtol: 1e-9,
            atol: 1e-9,
            max_step: 0.01,
            method: Method::Dopri5,
        }
    }
}

/// The result of a scenario run.
#[derive(Debug, Clone)]
pub struct ScenarioRun {
    /// Every output at every sample time.
    pub samples: Vec<BoomLiftSample>,
    /// The static state at t = 0 with q̇ = q̈ = 0 (the reactions of the machine at rest).
    pub at_rest: BoomLiftSample,
    /// Integrator counters.
    pub stats: Stats,
    /// The figures compared with the paper.
    pub summary: Summary,
}

/// The figures of a run that the paper reports (section 4 and Figs. 5–21). Forces in N,
/// moments in N·m, magnitudes where the paper prints `|−x|`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize))]
pub struct Summary {
    /// Mean vertical platform speed over 4 s < t < 12 s [m/s] (paper: 0.25).
    #[cfg_attr(feature = "io", serde(rename = "platform_vy_plateau_m_s"))]
    pub platform_vy_plateau: f64,
    /// Smallest and largest vertical platform speed over 4 s < t < 12 s [m/s].
    #[cfg_attr(feature = "io", serde(rename = "platform_vy_plateau_range_m_s"))]
    pub platform_vy_plateau_range: [f64; 2],
    /// Last time before 12 s at which the platform speed deviates from its rigid-hydraulics
    /// value by more than 5 % of 0.25 m/s \[s\] (paper: oscillations decay within about 3 s).
    #[cfg_attr(feature = "io", serde(rename = "oscillation_decay_time_s"))]
    pub oscillation_decay_time: f64,
    /// Largest deviation of the platform speed from its rigid value over 0–3 s [m/s].
    #[cfg_attr(feature = "io", serde(rename = "start_oscillation_m_s"))]
    pub start_oscillation: f64,
    /// Largest deviation over 12 s – t_end, after the stop [m/s].
    #[cfg_attr(feature = "io", serde(rename = "stop_oscillation_m_s"))]
    pub stop_oscillation: f64,
    /// Rise of the platform over the run \[m\] (Fig. 19).
    #[cfg_attr(feature = "io", serde(rename = "platform_rise_m"))]
    pub platform_rise: f64,
    /// Sum of the static vertical wheel reactions \[N\].
    #[cfg_attr(feature = "io", serde(rename = "reaction_sum_static_N"))]
    pub reaction_sum_static: f64,
    /// Weight of machine and load \[N\].
    #[cfg_attr(feature = "io", serde(rename = "total_weight_N"))]
    pub total_weight: f64,
    /// Static vertical reaction of the front wheels \[N\].
    #[cfg_attr(feature = "io", serde(rename = "front_Fy_static_N"))]
    pub front_fy_static: f64,
    /// Static vertical reaction of the rear wheels \[N\].
    #[cfg_attr(feature = "io", serde(rename = "rear_Fy_static_N"))]
    pub rear_fy_static: f64,
    /// Peak vertical reaction of the front wheels \[N\] (paper: 1.32·10⁵).
    #[cfg_attr(feature = "io", serde(rename = "front_Fy_max_N"))]
    pub front_fy_max: f64,
    /// Peak vertical reaction of the rear wheels \[N\] (paper: 8.7·10⁴).
    #[cfg_attr(feature = "io", serde(rename = "rear_Fy_max_N"))]
    pub rear_fy_max: f64,
    /// Half the peak-to-peak front F_y over 0–3 s \[N\] (paper: ΔF ≈ 2000).
    #[cfg_attr(feature = "io", serde(rename = "front_Fy_start_amplitude_N"))]
    pub front_fy_start_amplitude: f64,
    /// Half the peak-to-peak front F_y over 12 s – t_end \[N\] (paper: ΔF ≈ 200).
    #[cfg_attr(feature = "io", serde(rename = "front_Fy_stop_amplitude_N"))]
    pub front_fy_stop_amplitude: f64,
    /// Peak |F_x| of the front wheels \[N\] (paper: ≤ 450).
    #[cfg_attr(feature = "io", serde(rename = "front_Fx_max_N"))]
    pub front_fx_max: f64,
    /// Peak |T_z| of the front wheels at their axle [N·m] (paper: 77 000).
    #[cfg_attr(feature = "io", serde(rename = "front_Tz_max_Nm"))]
    pub front_tz_max: f64,
    /// Mean |T_z| of the front wheels at their axle over 4–12 s [N·m] (paper: 55 000).
    #[cfg_attr(feature = "io", serde(rename = "front_Tz_mean_Nm"))]
    pub front_tz_mean: f64,
    /// Peak F_y of a clamp at the front contact carrying the whole machine \[N\].
    #[cfg_attr(feature = "io", serde(rename = "front_clamp_Fy_max_N"))]
    pub front_clamp_fy_max: f64,
    /// Peak |T_z| of that clamp: the moment of all weights and d'Alembert forces about the
    /// front contact [N·m].
    #[cfg_attr(feature = "io", serde(rename = "front_clamp_Tz_max_Nm"))]
    pub front_clamp_tz_max: f64,
    /// Mean |T_z| of that clamp over 4–12 s [N·m].
    #[cfg_attr(feature = "io", serde(rename = "front_clamp_Tz_mean_Nm"))]
    pub front_clamp_tz_mean: f64,
    /// Half the peak-to-peak clamp T_z over 0–3 s [N·m] (paper's front T_z: ΔT ≈ 20 000).
    #[cfg_attr(feature = "io", serde(rename = "front_clamp_Tz_start_amplitude_Nm"))]
    pub front_clamp_tz_start_amplitude: f64,
    /// Half the peak-to-peak clamp T_z over 12 s – t_end [N·m] (paper's front T_z after the
    /// stop: ΔT ≈ 5000).
    #[cfg_attr(feature = "io", serde(rename = "front_clamp_Tz_stop_amplitude_Nm"))]
    pub front_clamp_tz_stop_amplitude: f64,
    /// Peak |F_x| of the clamp at the front contact (the whole horizontal force, Σ m ẍ) \[N\].
    #[cfg_attr(feature = "io", serde(rename = "front_clamp_Fx_max_N"))]
    pub front_clamp_fx_max: f64,
    /// Half the peak-to-peak total vertical support force ΣF_y = W + Σ m ÿ over 0–3 s \[N\].
    #[cfg_attr(feature = "io", serde(rename = "total_Fy_start_amplitude_N"))]
    pub total_fy_start_amplitude: f64,
    /// The same over 12 s – t_end \[N\].
    #[cfg_attr(feature = "io", serde(rename = "total_Fy_stop_amplitude_N"))]
    pub total_fy_stop_amplitude: f64,
    /// Boom-root force along the boom axis (boom frame), mean over 3.5–4.5 s \[N\].
    #[cfg_attr(feature = "io", serde(rename = "boom_axial_force_4s_N"))]
    pub boom_axial_force_4s: f64,
    /// The same, mean over 11.5–12 s \[N\] (paper: "F_x increasing until t = 12 s").
    #[cfg_attr(feature = "io", serde(rename = "boom_axial_force_12s_N"))]
    pub boom_axial_force_12s: f64,
    /// Boom-root force in the global x direction, mean over 3.5–4.5 s \[N\].
    #[cfg_attr(feature = "io", serde(rename = "boom_global_Fx_4s_N"))]
    pub boom_global_fx_4s: f64,
    /// The same, mean over 11.5–12 s \[N\].
    #[cfg_attr(feature = "io", serde(rename = "boom_global_Fx_12s_N"))]
    pub boom_global_fx_12s: f64,
    /// Peak cylinder force \[N\] (Fig. 15).
    #[cfg_attr(feature = "io", serde(rename = "cylinder_force_max_N"))]
    pub cylinder_force_max: f64,
    /// Peak cylinder pressure \[Pa\].
    #[cfg_attr(feature = "io", serde(rename = "cylinder_pressure_max_Pa"))]
    pub cylinder_pressure_max: f64,
    /// Cylinder stroke over the run \[m\] (Fig. 16; eq. (9) gives 0.585 m).
    #[cfg_attr(feature = "io", serde(rename = "cylinder_stroke_m"))]
    pub cylinder_stroke: f64,
    /// Mean boom angular velocity over 4–12 s [rad/s] (Fig. 14).
    #[cfg_attr(feature = "io", serde(rename = "boom_omega_plateau_rad_s"))]
    pub boom_omega_plateau: f64,
    /// Peak |T_z| of the rear wheels at their axle [N·m] (Fig. 8: no number).
    #[cfg_attr(feature = "io", serde(rename = "rear_Tz_max_Nm"))]
    pub rear_tz_max: f64,
    /// Half the peak-to-peak vertical force of the turntable–chassis joint (the body, Fig. 10)
    /// over 0–3 s \[N\].
    #[cfg_attr(feature = "io", serde(rename = "body_Fy_start_amplitude_N"))]
    pub body_fy_start_amplitude: f64,
    /// The same over 12 s – t_end \[N\].
    #[cfg_attr(feature = "io", serde(rename = "body_Fy_stop_amplitude_N"))]
    pub body_fy_stop_amplitude: f64,
    /// Peak |F_x| of the turntable–chassis joint \[N\] (Fig. 9).
    #[cfg_attr(feature = "io", serde(rename = "body_Fx_max_N"))]
    pub body_fx_max: f64,
    /// Moment of the turntable–chassis joint, mean over 3.5–4.5 s [N·m] (Fig. 11).
    #[cfg_attr(feature = "io", serde(rename = "body_Tz_4s_Nm"))]
    pub body_tz_4s: f64,
    /// The same, mean over 11.5–12 s [N·m] (Fig. 11: "inclined curve" over 4–12 s).
    #[cfg_attr(feature = "io", serde(rename = "body_Tz_12s_Nm"))]
    pub body_tz_12s: f64,
    /// Half the peak-to-peak boom-root moment over 0–3 s [N·m] (Fig. 13).
    #[cfg_attr(feature = "io", serde(rename = "boom_Tz_start_amplitude_Nm"))]
    pub boom_tz_start_amplitude: f64,
    /// Half the peak-to-peak boom-root force normal to the boom over 0–3 s \[N\] (Fig. 12).
    #[cfg_attr(feature = "io", serde(rename = "boom_normal_force_start_amplitude_N"))]
    pub boom_normal_force_start_amplitude: f64,
    /// Mean piston velocity over 4–12 s [m/s] (Fig. 17; eq. (9) gives 0.045).
    #[cfg_attr(feature = "io", serde(rename = "piston_velocity_plateau_m_s"))]
    pub piston_velocity_plateau: f64,
    /// Peak |a_y| of the platform over 0–3 s [m/s²] (Fig. 21).
    #[cfg_attr(feature = "io", serde(rename = "platform_ay_start_peak_m_s2"))]
    pub platform_ay_start_peak: f64,
    /// Peak |a_y| of the platform over 4–12 s [m/s²] (Fig. 21: "close to 0").
    #[cfg_attr(feature = "io", serde(rename = "platform_ay_plateau_peak_m_s2"))]
    pub platform_ay_plateau_peak: f64,
    /// Peak |a_y| of the platform over 12 s – t_end [m/s²].
    #[cfg_attr(feature = "io", serde(rename = "platform_ay_stop_peak_m_s2"))]
    pub platform_ay_stop_peak: f64,
    /// Largest |ΣF_y(wheels) − W − Σ m a_y| / W over the samples.
    #[cfg_attr(feature = "io", serde(rename = "reaction_balance_residual_max"))]
    pub reaction_balance_residual_max: f64,
    /// Largest Newton–Euler residual (boom, telescope, platform) over the samples.
    #[cfg_attr(feature = "io", serde(rename = "newton_euler_residual_max"))]
    pub newton_euler_residual_max: f64,
    /// The damped small-oscillation modes about the static state (`t = 0`), from the exact
    /// linearisation.
    pub modes: Vec<ModeRow>,
}

/// Runs the scenario from the static equilibrium with [`RunOptions::method`], stopping at the flow's
/// breakpoints (12 s and 14 s), and samples every output.
///
/// ```
/// use lagrangian::models::boom_lift::{scenario, BoomLift, BoomLiftParams};
/// let lift = BoomLift::new(BoomLiftParams::jlg_660sj())?;
/// let run = scenario::run(&lift, &scenario::RunOptions::default())?;
/// assert_eq!(run.samples.len(), 1501); // 0 … 15 s every 10 ms
/// assert!((run.summary.platform_vy_plateau - 0.25).abs() < 0.0025);
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// A [`SimulationFailure`] whose `partial` holds the samples at every output time reached:
/// [`Error::InvalidOption`] for bad options, [`Error::InvalidParameter`] naming
/// `scenario.t_end` for a scenario shorter than the windows of the [`Summary`] (it needs
/// t_end > 12 s) or with more samples than [`MAX_GRID_SAMPLES`] (both refused before the run,
/// with no samples); any integration error (with the time the solution reached); a summary
/// error (with every sample). `?` turns it into the [`Error`].
pub fn run(
    lift: &BoomLift,
    opts: &RunOptions,
) -> Result<ScenarioRun, SimulationFailure<Vec<BoomLiftSample>>> {
    let st = lift.static_state();
    let (sol, error) = integrate(lift, lift, &st.q, &nalgebra::SVector::zeros(), opts)?;
    finish(
        lift,
        0..sol.t.len(),
        |&i| lift.sample(sol.t[i], &sol.q(i), &sol.qd(i)),
        sol.stats,
        error,
        || column_modes(lift),
    )
}

/// Integrates `model` from `(q0, q̇0)` over the scenario of `column` (its end, stop times and
/// output grid) with `opts.method`: the solution reached, and the error that stopped it early.
fn integrate<L: crate::Lagrangian<N>, const N: usize>(
    model: &L,
    column: &BoomLift,
    q0: &nalgebra::SVector<f64, N>,
    qd0: &nalgebra::SVector<f64, N>,
    opts: &RunOptions,
) -> Result<(Solution<N, 2>, Option<Error>), SimulationFailure<Vec<BoomLiftSample>>> {
    let refused = |e| SimulationFailure::new(e, Vec::new());
    let grid = output_grid(column, opts).map_err(refused)?;
    let x0 = SecondOrder::<L, N>::state(q0, qd0);
    let problem = Problem::new(0.0, x0, column.params().scenario.t_end)
        .and_then(|p| p.with_stop_times(&column.stop_times()))
        .and_then(|p| p.with_output_times(&grid))
        .map_err(refused)?;
    let options = solver_options(opts);
    let system = SecondOrder::new(model);
    let result = match opts.method {
        Method::Dopri5 => Dopri5::new(options)
            .map_err(refused)?
            .solve_second_order(&system, &problem),
        Method::Rodas4 => Rodas4::new(options.step_ratio_bounds(0.2, 6.0))
            .map_err(refused)?
            .solve_second_order(&system, &problem),
    };
    Ok(match result {
        Ok(sol) => (sol, None),
        Err(f) => (*f.partial, Some(f.error)),
    })
}

/// The damped modes of the compliant model about its static state, valve closed.
fn column_modes(lift: &BoomLift) -> Result<Vec<ModeRow>, Error> {
    Ok(mode_table(
        &lift.static_linearization()?.damped_modes()?,
        &super::COORDINATE_NAMES,
    ))
}

/// The scenario on the ideal-cylinder model ([`PrescribedBoomLift`]): the luffing angle follows
/// eq. (9) exactly, the boom is at the commanded speed from t = 0, and `(u, φ)` start as
/// `scenario.start` says. The summary's modes are those of `(u, φ)` with the boom held (valve
/// closed).
///
/// ```
/// use lagrangian::models::boom_lift::{scenario, BoomLiftParams, PrescribedBoomLift};
/// let lift = PrescribedBoomLift::new(BoomLiftParams::jlg_660sj())?;
/// let run = scenario::run_prescribed(&lift, &scenario::RunOptions::default())?;
/// // eq. (9): the stroke is 50·∫y dt = 0.585 m exactly.
/// assert!((run.summary.cylinder_stroke - 0.585).abs() < 1e-9);
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// As [`run`].
pub fn run_prescribed(
    lift: &PrescribedBoomLift,
    opts: &RunOptions,
) -> Result<ScenarioRun, SimulationFailure<Vec<BoomLiftSample>>> {
    let column = lift.column_model();
    let (q0, qd0) = lift.initial_state();
    let (sol, error) = integrate(lift, column, &q0, &qd0, opts)?;
    finish(
        column,
        0..sol.t.len(),
        |&i| lift.sample(sol.t[i], &sol.q(i), &sol.qd(i)),
        sol.stats,
        error,
        || {
            let mut p = lift.params().clone();
            p.scenario.flow = vec![[0.0, 0.0]];
            let held = PrescribedBoomLift::new(p)?;
            let (q0, _) = held.initial_state();
            let lin = crate::linear::linearize(&held, 0.0, &q0, &nalgebra::SVector::zeros())?;
            Ok(mode_table(
                &lin.damped_modes()?,
                &["u SD1", "φ platform tilt"],
            ))
        },
    )
}

/// The scenario on the model that `params.scenario.cylinder` names: [`run_prescribed`] for
/// [`CylinderModel::Prescribed`] (the default), [`run`] for [`CylinderModel::Compliant`].
///
/// # Errors
/// As [`BoomLift::new`] (with no samples) and [`run`].
pub fn run_configured(
    params: &BoomLiftParams,
    opts: &RunOptions,
) -> Result<ScenarioRun, SimulationFailure<Vec<BoomLiftSample>>> {
    let refused = |e| SimulationFailure::new(e, Vec::new());
    match params.scenario.cylinder {
        CylinderModel::Prescribed => run_prescribed(
            &PrescribedBoomLift::new(params.clone()).map_err(refused)?,
            opts,
        ),
        CylinderModel::Compliant => run(&BoomLift::new(params.clone()).map_err(refused)?, opts),
    }
}

/// The same scenario on the stiff variant, the chamber pressure as a state with a relief valve
/// ([`HydraulicBoomLift`]), with the integrator of `opts.method` (Rodas4 with the variant's exact
/// Jacobian). The samples' cylinder force is `p·A_c`.
///
/// # Errors
/// As [`run`].
pub fn run_hydraulic(
    lift: &HydraulicBoomLift,
    opts: &RunOptions,
) -> Result<ScenarioRun, SimulationFailure<Vec<BoomLiftSample>>> {
    let refused = |e| SimulationFailure::new(e, Vec::new());
    let mech = lift.mechanics();
    let grid = output_grid(mech, opts).map_err(refused)?;
    let problem = Problem::new(0.0, lift.initial_state(), mech.params().scenario.t_end)
        .and_then(|p| p.with_stop_times(&mech.stop_times()))
        .and_then(|p| p.with_output_times(&grid))
        .map_err(refused)?;
    let options = solver_options(opts);
    let result = match opts.method {
        Method::Dopri5 => Dopri5::new(options).map_err(refused)?.solve(lift, &problem),
        Method::Rodas4 => Rodas4::new(options.step_ratio_bounds(0.2, 6.0))
            .map_err(refused)?
            .solve_with_jacobian(lift, &problem),
    };
    let (sol, error) = match result {
        Ok(sol) => (sol, None),
        Err(f) => (*f.partial, Some(f.error)),
    };
    finish(
        lift.column_model(),
        sol.t.iter().zip(&sol.x),
        |(t, x)| lift.sample(**t, x),
        sol.stats,
        error,
        || column_modes(lift.column_model()),
    )
}

/// The output times of a run: every `output_step` from 0 to `scenario.t_end`, refused up front
/// where the summary could not be formed.
fn output_grid(lift: &BoomLift, opts: &RunOptions) -> Result<Vec<f64>, Error> {
    let t_end = lift.params().scenario.t_end;
    // The summary's last window is 12 s – t_end: refused up front, not after the run.
    if t_end <= 12.0 + opts.output_step || opts.output_step.is_nan() {
        return Err(Error::invalid_parameter(
            "scenario.t_end",
            t_end,
            format!(
                "an end time > 12 s + output_step = {} s (the summary's window after the stop \
                 needs two samples)",
                Short(12.0 + opts.output_step)
            ),
        ));
    }
    // Too many samples for a valid output_step means the span is too long: the parameter file
    // sets `scenario.t_end`, not the sampling, so that is the value to name.
    uniform_grid(0.0, t_end, opts.output_step).map_err(|e| {
        if opts.output_step.is_finite() && opts.output_step > 0.0 {
            Error::invalid_parameter(
                "scenario.t_end",
                t_end,
                format!(
                    "an end time ≤ {} s with output_step = {} s (at most {} samples)",
                    Short(opts.output_step * (MAX_GRID_SAMPLES - 1) as f64),
                    Short(opts.output_step),
                    MAX_GRID_SAMPLES
                ),
            )
        } else {
            e
        }
    })
}

fn solver_options(opts: &RunOptions) -> Options {
    Options::default()
        .rtol(opts.rtol)
        .atol(opts.atol)
        .max_step(opts.max_step)
        .max_steps(1_000_000)
}

/// The samples at every output time reached (up to the first that cannot be evaluated), the
/// state at rest and the summary; a failed integration keeps its samples.
fn finish<S>(
    lift: &BoomLift,
    states: impl Iterator<Item = S>,
    sample: impl Fn(&S) -> Result<BoomLiftSample, Error>,
    stats: Stats,
    error: Option<Error>,
    modes: impl FnOnce() -> Result<Vec<ModeRow>, Error>,
) -> Result<ScenarioRun, SimulationFailure<Vec<BoomLiftSample>>> {
    let mut samples = Vec::with_capacity(states.size_hint().0);
    for s in states {
        match sample(&s) {
            Ok(s) => samples.push(s),
            Err(e) => return Err(SimulationFailure::new(error.unwrap_or(e), samples)),
        }
    }
    if let Some(e) = error {
        return Err(SimulationFailure::new(e, samples));
    }
    let z = nalgebra::SVector::zeros();
    let st = lift.static_state();
    let at_rest = lift.sample_at(0.0, &st.q, &z, &z);
    let summary = match modes().and_then(|m| summarize_with_modes(lift, &samples, &at_rest, m)) {
        Ok(s) => s,
        Err(e) => return Err(SimulationFailure::new(e, samples)),
    };
    Ok(ScenarioRun {
        samples,
        at_rest,
        stats,
        summary,
    })
}

/// The figures of [`Summary`] from a sampled run.
///
/// # Errors
/// [`Error::InvalidOption`] if the samples do not cover the windows 0–3 s, 4–12 s and
/// 12 s – t_end with at least two samples each.
pub fn summarize(
    lift: &BoomLift,
    samples: &[BoomLiftSample],
    at_rest: &BoomLiftSample,
) -> Result<Summary, Error> {
    summarize_with_modes(lift, samples, at_rest, column_modes(lift)?)
}

fn summarize_with_modes(
    lift: &BoomLift,
    samples: &[BoomLiftSample],
    at_rest: &BoomLiftSample,
    modes: Vec<ModeRow>,
) -> Result<Summary, Error> {
    let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let col = |f: &dyn Fn(&BoomLiftSample) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    let t_end = t.last().copied().unwrap_or(0.0);
    let vy = col(&|s| s.platform_velocity[1]);
    let dev = col(&|s| s.platform_velocity[1] - s.platform_vy_rigid);
    let plateau = window_stats(&t, &vy, 4.0, 12.0)?;
    let threshold = 0.05 * PAPER_LIFT_SPEED;
    let decay = samples
        .iter()
        .filter(|s| s.t < 12.0 && (s.platform_velocity[1] - s.platform_vy_rigid).abs() > threshold)
        .map(|s| s.t)
        .fold(0.0, f64::max);
    let front_fy = col(&|s| s.front_wheels.fy);
    let rear_fy = col(&|s| s.rear_wheels.fy);
    let front_fx = col(&|s| s.front_wheels.fx);
    let front_tz = col(&|s| s.front_wheels.tz.abs());
    let clamp_fy = col(&|s| s.front_clamp.fy);
    let clamp_tz = col(&|s| s.front_clamp.tz);
    let clamp_tz_abs = col(&|s| s.front_clamp.tz.abs());
    let force = col(&|s| s.cylinder.force);
    let boom_axial = col(&|s| s.boom_root_local.fx);
    let boom_fx = col(&|s| s.boom_root.fx);
    let body_fy = col(&|s| s.turntable_joint.fy);
    let body_tz = col(&|s| s.turntable_joint.tz);
    let ay = col(&|s| s.platform_acceleration[1]);
    let w = lift.total_weight();
    let balance = samples
        .iter()
        .map(|s| (s.front_wheels.fy + s.rear_wheels.fy - w - s.inertial_force[1]).abs() / w)
        .fold(0.0, f64::max);
    let newton = samples
        .iter()
        .flat_map(|s| s.newton_euler_residual)
        .fold(0.0, |m: f64, r| m.max(r.abs()));
    let (first, last) = match (samples.first(), samples.last()) {
        (Some(a), Some(b)) => (a, b),
        _ => {
            return Err(Error::invalid_option(
                "samples",
                0.0,
                "a non-empty sampled run",
            ))
        }
    };
    let full = (0.0, t_end);
    let omega = col(&|s| s.boom_angular_velocity);
    Ok(Summary {
        platform_vy_plateau: plateau.mean,
        platform_vy_plateau_range: [plateau.min, plateau.max],
        oscillation_decay_time: decay,
        start_oscillation: window_stats(&t, &dev, 0.0, 3.0)?.peak_abs(),
        stop_oscillation: window_stats(&t, &dev, 12.0, t_end)?.peak_abs(),
        platform_rise: last.platform_position[1] - first.platform_position[1],
        reaction_sum_static: at_rest.front_wheels.fy + at_rest.rear_wheels.fy,
        total_weight: w,
        front_fy_static: at_rest.front_wheels.fy,
        rear_fy_static: at_rest.rear_wheels.fy,
        front_fy_max: window_stats(&t, &front_fy, full.0, full.1)?.max,
        rear_fy_max: window_stats(&t, &rear_fy, full.0, full.1)?.max,
        front_fy_start_amplitude: window_stats(&t, &front_fy, 0.0, 3.0)?.amplitude(),
        front_fy_stop_amplitude: window_stats(&t, &front_fy, 12.0, t_end)?.amplitude(),
        front_fx_max: window_stats(&t, &front_fx, full.0, full.1)?.peak_abs(),
        front_tz_max: window_stats(&t, &front_tz, full.0, full.1)?.max,
        front_tz_mean: window_stats(&t, &front_tz, 4.0, 12.0)?.mean,
        front_clamp_fy_max: window_stats(&t, &clamp_fy, full.0, full.1)?.max,
        front_clamp_tz_max: window_stats(&t, &clamp_tz_abs, full.0, full.1)?.max,
        front_clamp_tz_mean: window_stats(&t, &clamp_tz_abs, 4.0, 12.0)?.mean,
        front_clamp_tz_start_amplitude: window_stats(&t, &clamp_tz, 0.0, 3.0)?.amplitude(),
        front_clamp_tz_stop_amplitude: window_stats(&t, &clamp_tz, 12.0, t_end)?.amplitude(),
        front_clamp_fx_max: window_stats(&t, &col(&|s| s.front_clamp.fx), full.0, full.1)?
            .peak_abs(),
        total_fy_start_amplitude: window_stats(&t, &clamp_fy, 0.0, 3.0)?.amplitude(),
        total_fy_stop_amplitude: window_stats(&t, &clamp_fy, 12.0, t_end)?.amplitude(),
        boom_axial_force_4s: window_stats(&t, &boom_axial, 3.5, 4.5)?.mean,
        boom_axial_force_12s: window_stats(&t, &boom_axial, 11.5, 12.0)?.mean,
        boom_global_fx_4s: window_stats(&t, &boom_fx, 3.5, 4.5)?.mean,
        boom_global_fx_12s: window_stats(&t, &boom_fx, 11.5, 12.0)?.mean,
        cylinder_force_max: window_stats(&t, &force, full.0, full.1)?.max,
        cylinder_pressure_max: window_stats(&t, &force, full.0, full.1)?.max
            / lift.params().cylinder.area,
        cylinder_stroke: last.cylinder.stroke,
        boom_omega_plateau: window_stats(&t, &omega, 4.0, 12.0)?.mean,
        rear_tz_max: window_stats(&t, &col(&|s| s.rear_wheels.tz.abs()), full.0, full.1)?.max,
        body_fy_start_amplitude: window_stats(&t, &body_fy, 0.0, 3.0)?.amplitude(),
        body_fy_stop_amplitude: window_stats(&t, &body_fy, 12.0, t_end)?.amplitude(),
        body_fx_max: window_stats(&t, &col(&|s| s.turntable_joint.fx), full.0, full.1)?.peak_abs(),
        body_tz_4s: window_stats(&t, &body_tz, 3.5, 4.5)?.mean,
        body_tz_12s: window_stats(&t, &body_tz, 11.5, 12.0)?.mean,
        boom_tz_start_amplitude: window_stats(&t, &col(&|s| s.boom_root.tz), 0.0, 3.0)?.amplitude(),
        boom_normal_force_start_amplitude: window_stats(
            &t,
            &col(&|s| s.boom_root_local.fy),
            0.0,
            3.0,
        )?
        .amplitude(),
        piston_velocity_plateau: window_stats(&t, &col(&|s| s.cylinder.velocity), 4.0, 12.0)?.mean,
        platform_ay_start_peak: window_stats(&t, &ay, 0.0, 3.0)?.peak_abs(),
        platform_ay_plateau_peak: window_stats(&t, &ay, 4.0, 12.0)?.peak_abs(),
        platform_ay_stop_peak: window_stats(&t, &ay, 12.0, t_end)?.peak_abs(),
        reaction_balance_residual_max: balance,
        newton_euler_residual_max: newton,
        modes,
    })
}

/// One line of the comparison with the paper.
#[derive(Debug, Clone, PartialEq)]
pub struct ComparisonRow {
    /// What is compared.
    pub quantity: &'static str,
    /// The paper's value (`None` where the paper gives only a shape, see `source`).
    pub paper: Option<f64>,
    /// Ours.
    pub ours: f64,
    /// Unit.
    pub unit: &'static str,
    /// Where the paper's value comes from (figure or text), or what it says where it gives no
    /// number.
    pub source: &'static str,
    /// Input, fitted to this row (a calibrated number or a reading chosen on it) or held out.
    pub basis: Basis,
    /// The one-line reason for the difference (or for the agreement: a calibrated row is not a
    /// validation). Details in docs/models/boom-lift.md §7.
    pub note: &'static str,
}

impl ComparisonRow {
    /// `(ours − paper)/|paper|`, or `None` without a paper value or with a paper value of 0.
    pub fn relative_difference(&self) -> Option<f64> {
        self.paper
            .filter(|p| *p != 0.0)
            .map(|p| (self.ours - p) / p.abs())
    }
}

/// The table "paper vs ours" of [`docs/models/boom-lift.md`] §7, from a summary: only the
/// comparisons that measure the same thing (the paper's front-wheel figures read as the one
/// frame that carries the whole machine, see §7 (a)), each with the reason for its difference.
///
/// [`docs/models/boom-lift.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/models/boom-lift.md
pub fn comparison(s: &Summary) -> Vec<ComparisonRow> {
    use Basis::{Fitted, HeldOut, Input};
    let row = |quantity, paper, ours, unit, source, basis, note| ComparisonRow {
        quantity,
        paper,
        ours,
        unit,
        source,
        basis,
        note,
    };
    let w = s.total_weight;
    vec![
        row(
            "platform v_y plateau, 4–12 s",
            Some(PAPER_LIFT_SPEED),
            s.platform_vy_plateau,
            "m/s",
            "Fig. 20, Fig. 1 data",
            Fitted,
            "calibrated (base-pin height A_y): agreement by construction",
        ),
        row(
            "start oscillation decays within",
            Some(3.0),
            s.oscillation_decay_time,
            "s",
            "text on Figs. 5, 20",
            Fitted,
            "SD1 reading and start chosen on it (§7 (c)); ours: v_y within 5 % of 0.25 m/s of rigid",
        ),
        row(
            "ΣF_y max (front frame carrying all)",
            Some(1.32e5),
            s.front_clamp_fy_max,
            "N",
            "Fig. 5, front wheels",
            HeldOut,
            "ΣF_y = W + Σmÿ; paper's machine ≈ 4 % heavier or mass counted twice",
        ),
        row(
            "front + rear F_y peaks",
            Some((1.32e5 + 8.7e4) / w),
            s.front_clamp_fy_max / w,
            "W",
            "Figs. 5, 7",
            HeldOut,
            "ours ΣF_y max / W: no support split can give 1.72 (§7 (a))",
        ),
        row(
            "ΔF_y at the start, 0–3 s",
            Some(2000.0),
            s.total_fy_start_amplitude,
            "N",
            "text on Fig. 5",
            Fitted,
            "ΣF_y half peak-to-peak; the SD1 reading and start were chosen on it (§7 (c))",
        ),
        row(
            "ΔF_y after the stop, 12–15 s",
            Some(200.0),
            s.total_fy_stop_amplitude,
            "N",
            "text on Fig. 5",
            Fitted,
            "ΣF_y half peak-to-peak, the ramp-down's kinks; SD1 reading chosen on it (§7 (c))",
        ),
        row(
            "F_x max",
            Some(450.0),
            s.front_clamp_fx_max,
            "N",
            "text on Fig. 5",
            HeldOut,
            "Σmẍ of the luffing boom; same order",
        ),
        row(
            "front T_z max",
            Some(77_000.0),
            s.front_clamp_tz_max,
            "N·m",
            "Fig. 6",
            HeldOut,
            "moment about the front contact: our centre of mass is further back (§7 (e))",
        ),
        row(
            "front T_z mean, 4–12 s",
            Some(55_000.0),
            s.front_clamp_tz_mean,
            "N·m",
            "Fig. 6",
            HeldOut,
            "W·(x_f − x_cg): the mass distribution, which no source gives (§7 (e))",
        ),
        row(
            "ΔT_z at the start (max − mean)",
            Some(77_000.0 - 55_000.0),
            s.front_clamp_tz_max - s.front_clamp_tz_mean,
            "N·m",
            "text on Fig. 6 (≈ 20 000)",
            HeldOut,
            "the paper's own arithmetic 77 000 − 55 000; ours includes the slow rise",
        ),
        row(
            "ΔT_z at the start, half peak-to-peak",
            Some(20_000.0),
            s.front_clamp_tz_start_amplitude,
            "N·m",
            "text on Fig. 6",
            Fitted,
            "if the paper's ΔT is an amplitude: SD1 mode, 0–3 s; SD1 reading chosen on it",
        ),
        row(
            "ΔT_z after the stop",
            Some(5000.0),
            s.front_clamp_tz_stop_amplitude,
            "N·m",
            "text on Fig. 6",
            HeldOut,
            "half peak-to-peak over 12–15 s; includes the slow deceleration",
        ),
        row(
            "cylinder stroke",
            Some(0.585),
            s.cylinder_stroke,
            "m",
            "Fig. 16 (curve); eq. (9): 50·∫y dt",
            Input,
            "imposed by the ideal cylinder (compliant: + change of oil compression)",
        ),
        row(
            "boom axial force, 4 s → 12 s",
            None,
            s.boom_axial_force_12s - s.boom_axial_force_4s,
            "N",
            "Fig. 12: F_x 'increasing until 12 s'",
            HeldOut,
            "boom frame: rises with θ as gravity turns into the axis (global F_x stays ≈ 0)",
        ),
        row(
            "boom ω_z plateau, 4–12 s",
            None,
            s.boom_omega_plateau,
            "rad/s",
            "Fig. 14: almost constant",
            HeldOut,
            "the ideal cylinder's θ̇(t); shape only",
        ),
        row(
            "platform rise",
            None,
            s.platform_rise,
            "m",
            "Fig. 19: curve only",
            HeldOut,
            "no number printed",
        ),
        row(
            "cylinder force max",
            None,
            s.cylinder_force_max,
            "N",
            "Fig. 15: curve only",
            HeldOut,
            "no number printed",
        ),
        row(
            "rear F_y max (two point supports)",
            Some(87_000.0),
            s.rear_fy_max,
            "N",
            "Fig. 7, rear wheels",
            HeldOut,
            "statically determinate split W·(x_f − x_cg)/(x_f − x_r) + dynamics; 1.32e5 + 8.7e4 > W (§7 (a))",
        ),
        row(
            "rear T_z max (wheel axle)",
            None,
            s.rear_tz_max,
            "N·m",
            "Fig. 8: 'similar as in front wheels, but with different intensity'",
            HeldOut,
            "a wheel carries r_w·F_x at its axle, no moment at the contact (§4)",
        ),
        row(
            "body F_y, half peak-to-peak 0–3 s",
            None,
            s.body_fy_start_amplitude,
            "N",
            "Fig. 10: 'higher oscillations that drop fast after 3 seconds'",
            HeldOut,
            "= ΣF_y less the fixed chassis' weight: the wheels' oscillation, as the paper says",
        ),
        row(
            "body F_y, half peak-to-peak 12–15 s",
            None,
            s.body_fy_stop_amplitude,
            "N",
            "Fig. 10: 'some small oscillations due to stoppage'",
            HeldOut,
            "= ΣF_y less the chassis' weight; smaller than the start's, as the paper says",
        ),
        row(
            "body F_x max",
            None,
            s.body_fx_max,
            "N",
            "Fig. 9: curve only",
            HeldOut,
            "= the wheels' F_x (the chassis does not move): the luffing boom's Σmẍ",
        ),
        row(
            "body T_z, 4 s → 12 s",
            None,
            s.body_tz_12s - s.body_tz_4s,
            "N·m",
            "Fig. 11: 'inclined curve … due to change of distance of Load Q'",
            HeldOut,
            "the basket's lever arm about the bearing shortens as the boom rises",
        ),
        row(
            "boom T_z, half peak-to-peak 0–3 s",
            None,
            s.boom_tz_start_amplitude,
            "N·m",
            "Fig. 13: 'higher intensity, … dynamic in nature'",
            HeldOut,
            "boom root moment: the SD1 mode's force on the boom's lever",
        ),
        row(
            "boom F_y (normal), half peak-to-peak 0–3 s",
            None,
            s.boom_normal_force_start_amplitude,
            "N",
            "Fig. 12: 'F(y) … higher intensity, … dynamic'",
            HeldOut,
            "boom frame, normal to the boom: carries SD1's force",
        ),
        row(
            "piston velocity, 4–12 s",
            Some(0.045),
            s.piston_velocity_plateau,
            "m/s",
            "Fig. 17 'corresponds to lifting Ramp function'; eq. (9): 50·0.0009",
            Input,
            "imposed by the ideal cylinder",
        ),
        row(
            "platform |a_y| max, 0–3 s",
            None,
            s.platform_ay_start_peak,
            "m/s²",
            "Fig. 21: 'oscillations at the start … higher frequencies and amplitudes'",
            HeldOut,
            "the flow step into the SD1 mode (and the platform's 5.6 Hz mode)",
        ),
        row(
            "platform |a_y| max, 4–12 s",
            None,
            s.platform_ay_plateau_peak,
            "m/s²",
            "Fig. 21: 'between 4 s < t < 12 s acceleration is close to 0'",
            HeldOut,
            "the lift at constant flow",
        ),
        row(
            "platform |a_y| max, 12–15 s",
            None,
            s.platform_ay_stop_peak,
            "m/s²",
            "Fig. 21: amplitudes 'drop significantly at the end of process'",
            HeldOut,
            "the ramp-down's kinks at 12 and 14 s",
        ),
    ]
}

/// A number with four significant digits, plain for 0.001 ≤ |v| < 10⁶ (so that the generated
/// tables read like the paper's figures).
pub fn format_value(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let digits = 3 - a.log10().floor() as i32;
        format!("{:.*}", digits.max(0) as usize, v)
    } else {
        format!("{v:.3e}")
    }
}

/// The comparison as a Markdown table (quantity, paper, ours, difference, basis, reason): what the
/// example prints and writes to `comparison.md`, and what docs/models/boom-lift.md §7 holds
/// (a test checks that the two agree).
pub fn comparison_markdown(rows: &[ComparisonRow]) -> String {
    let mut out = String::from(
        "| quantity | paper | ours | difference | basis | reason |\n|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let paper = match r.paper {
            Some(p) => format!("{} {} ({})", format_value(p), r.unit, r.source),
            None => format!("— ({})", r.source),
        };
        let diff = match (r.paper, r.relative_difference()) {
            (_, Some(d)) => format!("{:+.1} %", 100.0 * d),
            (Some(p), None) => format!("{} {}", format_value(r.ours - p), r.unit),
            (None, None) => "—".to_string(),
        };
        out.push_str(&format!(
            "| {} | {} | {} {} | {} | {} | {} |\n",
            r.quantity,
            paper,
            format_value(r.ours),
            r.unit,
            diff,
            r.basis.label(),
            r.note
        ));
    }
    out
}

/// One model variant of [`variants`]: the cylinder model, SD1's reading and the start.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    /// Short name.
    pub name: &'static str,
    /// The parameters it runs.
    pub params: BoomLiftParams,
}

/// The variants that the comparison of SD1's readings and of the cylinder models runs, from
/// `base` (the default first): SD1 lifting on the tip (default), SD1 lifting on telescope and
/// tip, SD1 axial on telescope and tip (the former default); the ideal cylinder with the sprung
/// masses moving with the boom at t = 0; the compliant column with the flow's step and with a
/// 0.5 s ramp-in.
pub fn variants(base: &BoomLiftParams) -> Vec<Variant> {
    use super::params::{PrescribedStart, Sd1Axis, Sd1Mass};
    let with = |name, f: &dyn Fn(&mut BoomLiftParams)| {
        let mut p = base.clone();
        f(&mut p);
        Variant { name, params: p }
    };
    vec![
        with("ideal cylinder, SD1 lifting on tip (default)", &|_| {}),
        with("ideal cylinder, SD1 lifting on telescope + tip", &|p| {
            p.telescope.sd1_axis = Sd1Axis::Lifting;
            p.telescope.sd1_mass = Sd1Mass::TelescopeAndTip;
        }),
        with("ideal cylinder, SD1 axial on telescope + tip", &|p| {
            p.telescope.sd1_axis = Sd1Axis::Axial;
            p.telescope.sd1_mass = Sd1Mass::TelescopeAndTip;
        }),
        with("ideal cylinder, sprung masses moving with boom", &|p| {
            p.scenario.start = PrescribedStart::MovingWithBoom;
        }),
        with("compliant column, flow step", &|p| {
            p.scenario.cylinder = CylinderModel::Compliant;
        }),
        with("compliant column, 0.5 s flow ramp-in", &|p| {
            p.scenario.cylinder = CylinderModel::Compliant;
            p.scenario.flow = ramped_in(&p.scenario.flow, 0.5);
        }),
    ]
}

/// The flow points with the opening step at the first point replaced by a linear ramp from 0
/// over `ramp` seconds (points inside the ramp are dropped): the documented soft start of the
/// compliant column. The stroke is shorter by `½·q₀·ramp/A_c`.
pub fn ramped_in(flow: &[[f64; 2]], ramp: f64) -> Vec<[f64; 2]> {
    let Some(&[t0, q0]) = flow.first() else {
        return Vec::new();
    };
    let mut out = vec![[t0, 0.0], [t0 + ramp, q0]];
    out.extend(flow.iter().skip(1).filter(|p| p[0] > t0 + ramp));
    out
}

/// The figures of Figs. 5–7 and 20–21 for each of the [`variants`], as a Markdown table with the
/// paper's values as its first row (docs/models/boom-lift.md §7).
///
/// # Errors
/// The first variant's run error.
pub fn variants_markdown(base: &BoomLiftParams, opts: &RunOptions) -> Result<String, Error> {
    let mut out = String::from(
        "| model | ΔF_y start [N] | ΔF_y stop [N] | decay [s] | ΔT_z start [N·m] | v_y 4–12 s [m/s] | stroke [m] |\n\
         |---|---|---|---|---|---|---|\n\
         | paper (text on Figs. 5, 6, 20) | ≈ 2000 | ≈ 200 | ≈ 3 | ≈ 20 000 | ≈ 0.25 | 0.585 |\n",
    );
    for v in variants(base) {
        let s = run_configured(&v.params, opts)
            .map_err(|f| f.error)?
            .summary;
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} ({}–{}) | {} |\n",
            v.name,
            format_value(s.total_fy_start_amplitude),
            format_value(s.total_fy_stop_amplitude),
            format_value(s.oscillation_decay_time),
            format_value(s.front_clamp_tz_start_amplitude),
            format_value(s.platform_vy_plateau),
            format_value(s.platform_vy_plateau_range[0]),
            format_value(s.platform_vy_plateau_range[1]),
            format_value(s.cylinder_stroke),
        ));
    }
    Ok(out)
}

/// The whole generated block of docs/models/boom-lift.md §7: the comparison of the default run
/// and the table of variants.
///
/// # Errors
/// As [`variants_markdown`].
pub fn comparison_document(
    base: &BoomLiftParams,
    default_run: &Summary,
    opts: &RunOptions,
) -> Result<String, Error> {
    Ok(format!(
        "{}\nThe same figures for SD1's readings and the cylinder models (`scenario::variants`); \
         the default's reading and start were chosen on these columns, so they are fitted:\n\n{}",
        comparison_markdown(&comparison(default_run)),
        variants_markdown(base, opts)?
    ))
}
