//! The run against the paper, row by row: the paper's value, the model's, their difference and a
//! one-line reason for it (issue 19 item 8). The example `pile_press` prints
//! [`comparison_markdown`] and writes it to `DIR/comparison.md`; `docs/models/pile-press.md`
//! holds the same text between markers, and `tests/pile_press_docs.rs` renders it again from a
//! simulated run and checks that the two agree.
//!
//! Every row says what the paper's value is to the model ([`Basis`], issue 26 item 4): an
//! input, the target of a calibration ("fitted to this row", so its agreement is by
//! construction) or held out (used in no fit: a prediction). The inventory of every value the
//! paper reports, with its quote and section, is in `docs/models/pile-press.md`.
//!
//! The reasons are written for the defaults ([`PilePressParams::zyj860b`](super::PilePressParams::zyj860b),
//! [`Scenario::paper`](super::Scenario::paper)); a run on other parameters says so in the table's
//! header.

use super::{HookStiffness, PilePress, PilePressParams, PilePressRun, Scenario, Summary};
use crate::analysis::window_stats;
pub use crate::models::Basis;
use crate::Error;
use std::fmt::Write as _;

/// How the difference of a row is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Difference {
    /// `(model − paper)/paper` in %.
    Relative,
    /// `model − paper` in the row's unit (times, and δ, which is itself a percentage).
    Absolute,
}

/// One row of the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct ComparisonRow {
    /// What is compared, with where the paper gives it.
    pub quantity: &'static str,
    /// Unit of `paper` and `model`.
    pub unit: &'static str,
    /// The paper's value.
    pub paper: f64,
    /// The model's value.
    pub model: f64,
    /// How [`difference`](Self::difference) is given.
    pub kind: Difference,
    /// Input, fitted to this row or held out.
    pub basis: Basis,
    /// Why they differ (or agree), in one line.
    pub reason: &'static str,
}

impl ComparisonRow {
    /// The difference, in % ([`Difference::Relative`]) or in the row's unit.
    pub fn difference(&self) -> f64 {
        match self.kind {
            Difference::Relative => (self.model - self.paper) / self.paper * 100.0,
            Difference::Absolute => self.model - self.paper,
        }
    }

    /// The difference as printed: `+1.23 %`, or `+0.120 s`.
    pub fn difference_text(&self) -> String {
        match self.kind {
            Difference::Relative => format!("{:+.2} %", self.difference()),
            Difference::Absolute => format!("{:+.3} {}", self.difference(), self.unit),
        }
    }
}

/// Figures of the run's curves that [`Summary`] does not hold: the hoist stop (Fig. 16 after
/// 20 s) and the slewing mechanism's speed q̇₆ (Fig. 15), which the paper shows as curves and
/// (for q̇₆) describes with the slewing motor's numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveFigures {
    /// The window after the hoist stop, `[hoist_stop, slew_stop]` \[s\].
    pub hoist_stop_window_s: [f64; 2],
    /// Largest rope-fall force in that window \[N\].
    pub hoist_stop_force_max_n: f64,
    /// Its time \[s\].
    pub hoist_stop_force_max_t_s: f64,
    /// Smallest rope-fall force in that window \[N\].
    pub hoist_stop_force_min_n: f64,
    /// Its time \[s\].
    pub hoist_stop_force_min_t_s: f64,
    /// Mean slewing rate q̇₆ over `[slew_start, slew_stop]` \[rad/s\].
    pub slew_rate_mean_rad_s: f64,
    /// Largest q̇₆ over that window \[rad/s\].
    pub slew_rate_max_rad_s: f64,
    /// Its time \[s\].
    pub slew_rate_max_t_s: f64,
    /// The start's ringing of q̇₆: the last time in the slewing phase, from its start, at which
    /// q̇₆ is off its mean by more than 5 % \[s\].
    pub slew_rate_ringing_s: f64,
    /// Largest rope-fall force of the whole run \[N\].
    pub rope_force_max_n: f64,
    /// Its time \[s\].
    pub rope_force_max_t_s: f64,
    /// After the brake: the largest |q̇₆| from 1 s after `slew_stop` to the end \[rad/s\].
    pub slew_rate_after_brake_max_rad_s: f64,
    /// The largest |q̇₆| in the run's last second \[rad/s\].
    pub slew_rate_last_second_max_rad_s: f64,
}

impl CurveFigures {
    /// The figures from a run of `model`.
    ///
    /// # Errors
    /// As [`window_stats`], for a run that does not cover `[hoist_stop, slew_stop]` with two
    /// samples.
    pub fn from_run(model: &PilePress, run: &PilePressRun) -> Result<Self, Error> {
        let sc = model.scenario();
        let t = run.t();
        let w = [sc.hoist_stop, sc.slew_stop];
        let force = run.column(|s| s.rope_fall_force);
        let f = window_stats(&t, &force, w[0], w[1])?;
        let (t0, t1) = (t.first().copied().unwrap_or(0.0), sc.t_end);
        let all = window_stats(&t, &force, t0, t1)?;
        let slew = window_stats(&t, &run.column(|s| s.qd[5]), sc.slew_start, sc.slew_stop)?;
        let ringing = run
            .samples
            .iter()
            .filter(|s| {
                s.t >= sc.slew_start
                    && s.t <= sc.slew_stop
                    && (s.qd[5] - slew.mean).abs() > 0.05 * slew.mean.abs()
            })
            .map(|s| s.t - sc.slew_start)
            .fold(0.0, f64::max);
        let abs_max = |a: f64, b: f64| {
            run.samples
                .iter()
                .filter(|s| s.t >= a && s.t <= b)
                .map(|s| s.qd[5].abs())
                .fold(0.0, f64::max)
        };
        Ok(Self {
            hoist_stop_window_s: w,
            hoist_stop_force_max_n: f.max,
            hoist_stop_force_max_t_s: f.t_max,
            hoist_stop_force_min_n: f.min,
            hoist_stop_force_min_t_s: f.t_min,
            slew_rate_mean_rad_s: slew.mean,
            slew_rate_max_rad_s: slew.max,
            slew_rate_max_t_s: slew.t_max,
            slew_rate_ringing_s: ringing,
            rope_force_max_n: all.max,
            rope_force_max_t_s: all.t_max,
            slew_rate_after_brake_max_rad_s: abs_max(sc.slew_stop + 1.0, sc.t_end),
            slew_rate_last_second_max_rad_s: abs_max(sc.t_end - 1.0, sc.t_end),
        })
    }
}

/// The rows of the main comparison (Tables 2–3 and the values quoted in the text): `s` the
/// run's summary, `c` the figures of its curves that the summary does not hold.
pub fn comparison_rows(s: &Summary, c: &CurveFigures) -> Vec<ComparisonRow> {
    use Basis::{Fitted, HeldOut, Input};
    use Difference::{Absolute, Relative};
    let row = |quantity, unit, paper, model, kind, basis, reason| ComparisonRow {
        quantity,
        unit,
        paper,
        model,
        kind,
        basis,
        reason,
    };
    vec![
        row(
            "rope-fall force at rest m₄g/a",
            "N",
            7848.0,
            s.rope_force_static_n,
            Relative,
            Input,
            "exact: the static equilibrium of eq. (20)",
        ),
        row(
            "Table 2: F_max, start (0–10 s)",
            "N",
            9354.8,
            s.rope_force_max_start_n,
            Relative,
            Fitted,
            "the hoist relief torque is calibrated to k = 1.19 (bisection, 163.8 N·m)",
        ),
        row(
            "Table 2: F_mean, start",
            "N",
            7848.0,
            s.rope_force_mean_n,
            Relative,
            HeldOut,
            "the window mean includes the start transient and the sway's pendulum tension",
        ),
        row(
            "Table 2: k, start",
            "–",
            1.19,
            s.k_dyn_start,
            Relative,
            Fitted,
            "calibrated (hoist relief torque)",
        ),
        row(
            "Table 3: Δ = F_max − F_mean, start",
            "N",
            1506.8,
            s.rope_force_excess_start_n,
            Relative,
            Fitted,
            "follows from the calibrated k and the mean's +12 N",
        ),
        row(
            "Table 2: F_max, slewing braked (30–40 s)",
            "N",
            8106.0,
            s.rope_force_max_slew_brake_n,
            Relative,
            HeldOut,
            "short by Δ's 133 N: see Δ below",
        ),
        row(
            "Table 2: F_mean, slewing braked",
            "N",
            7848.0,
            s.rope_force_mean_slew_brake_n,
            Relative,
            HeldOut,
            "the static value, restored once the slew has stopped",
        ),
        row(
            "Table 2: k, slewing braked",
            "–",
            1.03,
            s.k_dyn_slew_brake,
            Relative,
            HeldOut,
            "k = 1 + Δ/F_mean hides Δ's −51 % in 1.4 %: compare Δ",
        ),
        row(
            "Table 3: Δ, slewing braked",
            "N",
            258.0,
            s.rope_force_excess_slew_brake_n,
            Relative,
            HeldOut,
            "our sway across the boom crosses zero at 30 s: 117–469 N over one sway period (docs)",
        ),
        row(
            "Table 3: δ against the measurement, start",
            "%",
            8.64,
            s.delta_start_percent,
            Absolute,
            Fitted,
            "our Δ is 12 N below the paper's theory, nearer the measured 1376.1 N",
        ),
        row(
            "Table 3: δ against the measurement, slewing braked",
            "%",
            9.76,
            s.delta_slew_brake_percent,
            Absolute,
            HeldOut,
            "our Δ (125 N) is below the measured 232.4 N, so δ is negative",
        ),
        row(
            "text: rope force peak at start (Fig. 16)",
            "N",
            9353.0,
            s.rope_force_max_start_n,
            Relative,
            Fitted,
            "as Table 2's F_max (the text rounds it to 9353 N)",
        ),
        row(
            "text: force rises for (Fig. 20)",
            "s",
            0.5,
            s.rope_force_rise_time_s,
            Absolute,
            HeldOut,
            "the printed hook stiffness a²S₁ rings at 15.7 Hz; S₁ at the hook (2.4 Hz) gives 0.14 s",
        ),
        row(
            "text: start oscillation lasts (Figs. 7, 16)",
            "s",
            5.0,
            s.rope_force_ringing_time_s,
            Absolute,
            HeldOut,
            "a²K damps the 15.7 Hz rope mode at ζ = 0.18; the S₁ reading rings for 2.5 s",
        ),
        row(
            "text: hoist motor steady speed (Fig. 5)",
            "rad/s",
            52.6,
            s.hoist_motor_speed_steady_rad_s,
            Relative,
            Input,
            "the scenario's set-point",
        ),
        row(
            "text: hoist motor settles within (Fig. 5)",
            "s",
            4.0,
            s.hoist_motor_settle_time_s,
            Absolute,
            HeldOut,
            "a fast lever (needed for k = 1.19) on the stiff printed rope; the S₁ reading: 1.7 s",
        ),
        row(
            "text: slewing motor mean speed (Fig. 13)",
            "rad/s",
            51.0,
            s.slew_motor_speed_mean_rad_s,
            Relative,
            Fitted,
            "calibrated (slewing set-point 51.2 rad/s)",
        ),
        row(
            "text: slewing motor peak speed (Fig. 13)",
            "rad/s",
            57.3,
            s.slew_motor_speed_max_rad_s,
            Relative,
            Fitted,
            "calibrated (slewing droop, relief torque and lever ramp)",
        ),
        row(
            "text: time of that peak",
            "s",
            0.4,
            s.slew_motor_speed_max_t_s,
            Absolute,
            Fitted,
            "calibrated with the peak",
        ),
        row(
            "text: pile steady speed q̇₂ (Fig. 7)",
            "m/s",
            0.162,
            s.pile_speed_steady_m_s,
            Relative,
            HeldOut,
            "R·q̇₁ = 0.00176·52.6 = 0.0926 m/s: the paper's R and speed cannot give 0.162",
        ),
        row(
            "text: pile peak speed q̇₂ (Fig. 7)",
            "m/s",
            0.279,
            s.pile_speed_max_m_s,
            Relative,
            HeldOut,
            "no overshoot on the stiff printed rope (the S₁ reading: 0.165 m/s); R caps the speed",
        ),
        row(
            "text: pile lift at 20 s (Fig. 6)",
            "m",
            3.5,
            s.pile_lift_at_20s_m,
            Relative,
            HeldOut,
            "R·q₁ at 52.6 rad/s for 20 s: 1.85 m (the text's 0.162 m/s would give 3.2 m)",
        ),
        row(
            "text: time of max q₃ = a quarter precession π/(2Ω)",
            "s",
            15.0,
            s.sway_precession_quarter_s,
            Absolute,
            HeldOut,
            "the swing plane turns against the boom at the slewing rate Ω",
        ),
        row(
            "text: max |q₃| near π/(2Ω) (Fig. 8)",
            "rad",
            0.052,
            s.sway_q3_window_max_rad,
            Relative,
            HeldOut,
            "compared over [½, 3/2]·π/(2Ω), where the swing lies nearer the boom plane",
        ),
        row(
            "text: time of that maximum",
            "s",
            15.0,
            s.sway_q3_window_max_t_s,
            Absolute,
            HeldOut,
            "the pendulum's phase within the window (period 6.5–7 s)",
        ),
        row(
            "text: max |q₄| before the brake (Fig. 10)",
            "rad",
            0.042,
            s.sway_q4_window_max_rad,
            Relative,
            HeldOut,
            "compared from 3/2·π/(2Ω) to the brake, the swing turned back across the boom",
        ),
        row(
            "text: time of that maximum",
            "s",
            27.0,
            s.sway_q4_window_max_t_s,
            Absolute,
            HeldOut,
            "the pendulum's phase within the window",
        ),
        row(
            "text: largest |q₄| of the run (Fig. 10)",
            "rad",
            0.042,
            s.sway_q4_max_rad,
            Relative,
            HeldOut,
            "ours is the slewing start's kick (at 1.8 s), larger than the paper's",
        ),
        row(
            "slewing angle at 30 s (Table 1 sweeps 0–180°)",
            "°",
            180.0,
            s.slew_angle_at_30s_deg,
            Relative,
            HeldOut,
            "q̇₆ = 51/500 rad/s turns 175° in 30 s",
        ),
        row(
            "text: time of the largest |q₄| (Fig. 10)",
            "s",
            27.0,
            s.sway_q4_max_t_s,
            Absolute,
            HeldOut,
            "our largest |q₄| is the slewing start's kick; the paper's 27 s is a swing in the slew",
        ),
        row(
            "text: slewing mechanism mean speed q̇₆ = 51/i₂ (Fig. 15)",
            "rad/s",
            51.0 / 500.0,
            c.slew_rate_mean_rad_s,
            Relative,
            Fitted,
            "q̇₆ = q̇₅/i₂ in the steady slew, and q̇₅'s mean is calibrated (the text's 51 is the motor's)",
        ),
        row(
            "text: slewing mechanism peak speed q̇₆ = 57.3/i₂ (Fig. 15)",
            "rad/s",
            57.3 / 500.0,
            c.slew_rate_max_rad_s,
            Relative,
            HeldOut,
            "the crane overshoots through the slewing drive's torsion (S₂): q̇₆ rings above q̇₅/i₂",
        ),
        row(
            "text: time of that peak (Fig. 15)",
            "s",
            0.4,
            c.slew_rate_max_t_s,
            Absolute,
            HeldOut,
            "the torsional mode's first peak lags the motor's",
        ),
    ]
}

/// Whether the run is on the defaults (the rows' reasons are written for them).
fn on_defaults(model: &PilePress) -> bool {
    *model.params() == PilePressParams::zyj860b() && *model.scenario() == Scenario::paper()
}

/// The comparison as Markdown: the main table ([`comparison_rows`]), the curves the paper
/// gives no number for ([`CurveFigures`]), Table 1 (the model's footstep forces against the
/// paper's theory) and Table 4 (against the paper's measurement, with Table 1's own deviation
/// from it), each row with its [`Basis`]. Deterministic: the same run gives the same text.
///
/// # Errors
/// As [`CurveFigures::from_run`].
pub fn comparison_markdown(
    model: &PilePress,
    run: &PilePressRun,
    s: &Summary,
) -> Result<String, Error> {
    let p = model.params();
    let c = CurveFigures::from_run(model, run)?;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "## Pile-press crane ZYJ860B: our model against the paper (seed 000)\n\n\
         Generated by `cargo run --release --example pile_press`{}.\n",
        if on_defaults(model) {
            ""
        } else {
            " on parameters other than the defaults: the reasons are the defaults' and may not \
             apply"
        }
    );
    if p.hook_stiffness != HookStiffness::Printed {
        let _ = writeln!(
            o,
            "Hook stiffness read as S₁ (`hook_stiffness = \"s1\"`), not the printed a²S₁.\n"
        );
    }
    let _ = writeln!(
        o,
        "| quantity | unit | paper | model | difference | basis | reason |\n\
         |---|---|---|---|---|---|---|"
    );
    for r in comparison_rows(s, &c) {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.quantity,
            r.unit,
            r.paper,
            number(r.model),
            r.difference_text(),
            r.basis.label(),
            r.reason
        );
    }
    curves_markdown(&mut o, &c);
    let _ = writeln!(
        o,
        "\n### Table 1: footstep forces per slewing sector (entry – exit), theory\n\n\
         | footstep | sector | paper entry | model entry | diff. | paper exit | model exit | diff. | q₆ at exit | basis | reason |\n\
         |---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &s.table1 {
        let reason = if r.exit_angle_deg < r.sector_deg[1] - 0.5 {
            "least-squares fit to Table 1; exit read where the slew stops"
        } else {
            "least-squares fit of G_m, L_h and the spacings to Table 1"
        };
        let _ = writeln!(
            o,
            "| R{} | {:.0}°–{:.0}° | {:.3e} | {:.4e} | {:+.2} % | {:.3e} | {:.4e} | {:+.2} % | {:.1}° | {} | {reason} |",
            r.footstep,
            r.sector_deg[0],
            r.sector_deg[1],
            r.paper_n[0],
            r.computed_n[0],
            r.deviation_percent[0],
            r.paper_n[1],
            r.computed_n[1],
            r.deviation_percent[1],
            r.exit_angle_deg,
            Basis::Fitted.label()
        );
    }
    let _ = writeln!(
        o,
        "\nLargest Table 1 deviation: {:.2} %. Footstep values fitted to Table 1: G_m = {:.0} N, \
         L_h = {:.4} m, spacing x (paper's a) = {:.4} m, spacing y (paper's b) = {:.4} m.",
        s.table1_max_deviation_percent, p.g_m, p.l_h, p.footstep_spacing_x, p.footstep_spacing_y
    );
    let _ = writeln!(
        o,
        "\n### Table 4: footstep forces per slewing sector (entry – exit), measured\n\n\
         | footstep | sector | measured entry | model entry | diff. | Table 1 diff. | measured exit | model exit | diff. | Table 1 diff. | basis | reason |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &s.table4 {
        // The model is fitted to the theory, so it misses the measurement where Table 1 does.
        let worst = r.theory_deviation_percent[0]
            .abs()
            .max(r.theory_deviation_percent[1].abs());
        let reason = if worst > 1.5 {
            "fitted to Table 1, which is off the measurement here too"
        } else {
            "fitted to Table 1, which is within 1.5 % of the measurement here"
        };
        let _ = writeln!(
            o,
            "| R{} | {:.0}°–{:.0}° | {:.3e} | {:.4e} | {:+.2} % | {:+.2} % | {:.3e} | {:.4e} | {:+.2} % | {:+.2} % | {} | {reason} |",
            r.footstep,
            r.sector_deg[0],
            r.sector_deg[1],
            r.measured_n[0],
            r.computed_n[0],
            r.deviation_percent[0],
            r.theory_deviation_percent[0],
            r.measured_n[1],
            r.computed_n[1],
            r.deviation_percent[1],
            r.theory_deviation_percent[1],
            Basis::HeldOut.label()
        );
    }
    let _ = writeln!(
        o,
        "\nLargest deviation from Table 4: model {:.2} %, the paper's Table 1 {:.2} %.",
        s.table4_max_deviation_percent, s.table4_theory_max_deviation_percent
    );
    Ok(o)
}

/// The curves of Figs. 15 and 16 that the paper describes without a number: the model's
/// figures, with what the paper says instead.
fn curves_markdown(o: &mut String, c: &CurveFigures) {
    let [a, b] = c.hoist_stop_window_s;
    let _ = writeln!(
        o,
        "\n### Curves the paper gives no number for\n\n\
         | quantity | unit | the paper says | model | basis | reason |\n|---|---|---|---|---|---|"
    );
    let rows: [(String, &str, &str, String, &str); 6] = [
        (
            format!("rope-fall force after the hoist stop, max over {a:.0}–{b:.0} s (Fig. 16)"),
            "N",
            "\"the maximum dynamic force at the starting time is 9,353 N\" (so the stop's is lower)",
            format!("{} at {:.3} s", number(c.hoist_stop_force_max_n), c.hoist_stop_force_max_t_s),
            "below the start's maximum, as Fig. 16; set by the assumed stop ramp and hoist brake (0.2 s)",
        ),
        (
            format!("rope-fall force after the hoist stop, min over {a:.0}–{b:.0} s (Fig. 16)"),
            "N",
            "\"from 20 s onwards, the pile velocity tends towards 0 m/s\"",
            format!("{} at {:.3} s", number(c.hoist_stop_force_min_n), c.hoist_stop_force_min_t_s),
            "the pile decelerates on the rope: the force dips below m₄g/a",
        ),
        (
            "q̇₆ off its mean by more than 5 % until (Fig. 15)".to_string(),
            "s",
            "\"oscillates around an average\" (no duration)",
            number(c.slew_rate_ringing_s),
            "never settles: the undamped sway pulls the crane (q̇₆ 0.098–0.107 rad/s over 20–30 s)",
        ),
        (
            "largest |q̇₆| from 1 s after the brake (Fig. 15)".to_string(),
            "rad/s",
            "\"By the 30th second, slewing ceases\"",
            number(c.slew_rate_after_brake_max_rad_s),
            "the crane rings on S₂ against the braked motor (2.3 Hz), 80 % of the slewing rate",
        ),
        (
            "largest |q̇₆| in the run's last second (Fig. 15)".to_string(),
            "rad/s",
            "\"slewing ceases\"",
            number(c.slew_rate_last_second_max_rad_s),
            "the ringing decays through the brake's slip and the bearing friction",
        ),
        (
            "largest rope-fall force of the whole run (Fig. 16)".to_string(),
            "N",
            "9,353 N \"at the starting time\"",
            format!("{} at {:.3} s", number(c.rope_force_max_n), c.rope_force_max_t_s),
            "the start's peak is the run's largest, as the paper says (its value fitted: Table 2's k)",
        ),
    ];
    for (i, (what, unit, says, model, reason)) in rows.into_iter().enumerate() {
        let basis = if i == 5 {
            Basis::Fitted
        } else {
            Basis::HeldOut
        };
        let _ = writeln!(
            o,
            "| {what} | {unit} | {says} | {model} | {} | {reason} |",
            basis.label()
        );
    }
}

/// A model value with four significant decimals (as the tables have always printed them).
fn number(v: f64) -> String {
    format!("{v:.4}")
}

/// The start's time scale and the brake for the two readings of the hook stiffness
/// ([`HookStiffness`]), as Markdown: `printed` and `s1` are the summaries of the paper's scenario
/// with `hook_stiffness` = [`HookStiffness::Printed`] and [`HookStiffness::S1AtHook`] on otherwise
/// equal parameters, `rope_hz` their damped rope-mode frequencies \[Hz\]. The example
/// `pile_press_brake -- --hook` prints it; `docs/models/pile-press.md` quotes it (checked by
/// `tests/pile_press_docs.rs`).
pub fn hook_reading_markdown(printed: &Summary, s1: &Summary, rope_hz: [f64; 2]) -> String {
    type Get = fn(&Summary) -> f64;
    let rows: [(&str, &str, Get); 9] = [
        ("force rises for [s] (Fig. 20)", "≈ 0.5", |s| {
            s.rope_force_rise_time_s
        }),
        ("start oscillation lasts [s] (Figs. 7, 16)", "≈ 5", |s| {
            s.rope_force_ringing_time_s
        }),
        ("hoist motor settles within [s] (Fig. 5)", "≈ 4", |s| {
            s.hoist_motor_settle_time_s
        }),
        ("pile peak speed [m/s] (Fig. 7)", "0.279", |s| {
            s.pile_speed_max_m_s
        }),
        ("pile steady speed [m/s] (Fig. 7)", "0.162", |s| {
            s.pile_speed_steady_m_s
        }),
        ("k_start (Table 2)", "1.19", |s| s.k_dyn_start),
        ("Δ start [N] (Table 3)", "1506.8", |s| {
            s.rope_force_excess_start_n
        }),
        ("k_brake (Table 2)", "1.03", |s| s.k_dyn_slew_brake),
        ("Δ brake [N] (Table 3)", "258.0", |s| {
            s.rope_force_excess_slew_brake_n
        }),
    ];
    let mut o = String::from(
        "| | paper | a²S₁ (printed, default) | S₁ (`hook_stiffness = \"s1\"`) |\n|---|---|---|---|\n",
    );
    let _ = writeln!(
        o,
        "| rope mode, damped [Hz] | – | {:.4} | {:.4} |",
        rope_hz[0], rope_hz[1]
    );
    for (what, paper, f) in rows {
        let _ = writeln!(o, "| {what} | {paper} | {:.4} | {:.4} |", f(printed), f(s1));
    }
    o
}
