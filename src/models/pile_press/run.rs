//! Running the scenario and the outputs at every sample: coordinates, rope and footstep forces,
//! and the summary compared with the paper.

use super::footsteps::{footstep_forces, footstep_forces_dynamic, TABLE1_PAPER, TABLE4_MEASURED};
use super::PilePress;
use crate::analysis::{phase_coefficients, sector_stats, window_stats, PhaseCoefficient};
use crate::integrate::{
    uniform_grid, Dopri5, Options, Problem, Rodas4, SecondOrder, Solver, Stats,
};
use crate::kinematics::coordinate_motion;
use crate::linear::{mode_table, ModeRow};
use crate::models::SimulationFailure;
use crate::{Dynamics, Error, Lagrangian};
use nalgebra::SVector;

/// Every output of the model at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time \[s\].
    pub t: f64,
    /// q₁…q₆ \[rad, m, rad, rad, rad, rad\].
    pub q: SVector<f64, 6>,
    /// q̇₁…q̇₆.
    pub qd: SVector<f64, 6>,
    /// q̈₁…q̈₆.
    pub qdd: SVector<f64, 6>,
    /// Force in one rope fall, `S₁·Δl` \[N\] (eq. (20)).
    pub rope_fall_force: f64,
    /// Force in one rope fall with damping, `S₁·Δl + K·Δl̇` \[N\].
    pub rope_fall_force_damped: f64,
    /// Hook load `a·(S₁Δl + KΔl̇)` \[N\].
    pub hook_load: f64,
    /// Hoist-motor torque \[N·m\].
    pub hoist_torque: f64,
    /// Slewing-motor torque \[N·m\].
    pub slew_torque: f64,
    /// Pile position (X₄, Y₄, Z₄) \[m\] (eqs. (8)–(10)).
    pub pile_position: [f64; 3],
    /// Pile acceleration (Ẍ₄, Ÿ₄, Z̈₄) \[m/s²\].
    pub pile_acceleration: [f64; 3],
    /// R₁…R₄ of eqs. (25)–(29) with `F_c` = the elastic hook load `a·S₁·Δl` \[N\].
    pub footsteps: [f64; 4],
    /// R₁…R₄ with the pile's weight and d'Alembert force at the boom tip (beyond the paper) \[N\].
    pub footsteps_dynamic: [f64; 4],
    /// Mechanical energy T + U \[J\].
    pub energy: f64,
}

impl PilePress {
    /// All outputs at one state.
    ///
    /// # Errors
    /// As [`Dynamics::accelerations`].
    pub fn sample(
        &self,
        t: f64,
        q: &SVector<f64, 6>,
        qd: &SVector<f64, 6>,
    ) -> Result<Sample, Error> {
        let p = self.params();
        let qdd = self.accelerations(t, q, qd)?;
        let motion = coordinate_motion(self, t, q, qd, &qdd);
        let pos = [motion.position[6], motion.position[7], motion.position[8]];
        let acc = [
            motion.acceleration[6],
            motion.acceleration[7],
            motion.acceleration[8],
        ];
        let fall = self.rope_fall_force(q);
        Ok(Sample {
            t,
            q: *q,
            qd: *qd,
            qdd,
            rope_fall_force: fall,
            rope_fall_force_damped: self.rope_fall_force_damped(q, qd),
            hook_load: self.hook_load(q, qd),
            hoist_torque: self.hoist_torque(t, qd),
            slew_torque: self.slew_torque(t, qd),
            pile_position: pos,
            pile_acceleration: acc,
            footsteps: footstep_forces(p, q[5], p.falls * fall)?.r,
            footsteps_dynamic: footstep_forces_dynamic(p, q[5], acc)?.r,
            energy: self.energy(t, q, qd).total,
        })
    }
}

/// `(rtol, atol, max_step [s])` of [`PilePress::simulate`]'s Dormand–Prince run.
pub const DOPRI5_SETTINGS: (f64, f64, f64) = (1e-9, 1e-9, 0.01);
/// `(rtol, atol, max_step [s])` of the Rodas4 run [`PilePress::simulate_auto`] switches to.
pub const RODAS4_SETTINGS: (f64, f64, f64) = (1e-8, 1e-8, 0.01);

/// The integrator that [`PilePress::simulate_auto`] ran.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AutoSolver {
    /// Dormand–Prince at [`DOPRI5_SETTINGS`]: its stiffness test never fired.
    Dopri5,
    /// Rodas4 at [`RODAS4_SETTINGS`], because Dopri5's stiffness test fired.
    Rodas4 {
        /// When the test fired \[s\].
        stiffness_at: f64,
        /// Dopri5's accepted steps up to the end of its run.
        dopri5_steps: usize,
    },
}

fn options((rtol, atol, max_step): (f64, f64, f64)) -> Options {
    Options::default().rtol(rtol).atol(atol).max_step(max_step)
}

impl PilePress {
    /// Runs the scenario from the static equilibrium with the default solver: Dormand–Prince
    /// 5(4) at [`DOPRI5_SETTINGS`] (`rtol = atol = 1e-9`, steps ≤ 10 ms), every phase switch a
    /// stop time, outputs every [`Scenario::output_step`](super::Scenario::output_step).
    ///
    /// # Errors
    /// A [`SimulationFailure`]: the integrator's [`Error`] (with the time the solution reached)
    /// or an output error, and the outputs at every output time reached before it (`?` turns it
    /// into the [`Error`]).
    pub fn simulate(&self) -> Result<PilePressRun, SimulationFailure<PilePressRun>> {
        let solver = Dopri5::new(options(DOPRI5_SETTINGS))
            .map_err(|e| SimulationFailure::new(e, PilePressRun::empty()))?;
        self.simulate_with(&solver)
    }

    /// The scenario as the example's default `--solver auto` runs it: [`simulate`](Self::simulate),
    /// and again with Rodas4 at [`RODAS4_SETTINGS`] (exact Jacobian) if Dopri5's stiffness test
    /// fired (on the defaults it does, near 39.9 s, in the slewing brake's stick phase).
    ///
    /// # Errors
    /// As [`simulate`](Self::simulate), of the run that was kept.
    pub fn simulate_auto(
        &self,
    ) -> Result<(PilePressRun, AutoSolver), SimulationFailure<PilePressRun>> {
        let run = self.simulate()?;
        let Some(stiffness_at) = run.stats.stiffness_detected_at else {
            return Ok((run, AutoSolver::Dopri5));
        };
        let solver = Rodas4::new(options(RODAS4_SETTINGS))
            .map_err(|e| SimulationFailure::new(e, PilePressRun::empty()))?;
        let chosen = AutoSolver::Rodas4 {
            stiffness_at,
            dopri5_steps: run.stats.accepted,
        };
        Ok((self.simulate_with(&solver)?, chosen))
    }

    /// Runs the scenario with any solver of the shared integrator.
    ///
    /// # Errors
    /// As [`simulate`](Self::simulate).
    pub fn simulate_with<S: Solver>(
        &self,
        solver: &S,
    ) -> Result<PilePressRun, SimulationFailure<PilePressRun>> {
        self.simulate_model(self, solver)
    }

    /// The scenario integrated on `model` (a variant of this machine with the same coordinates,
    /// e.g. [`RigidBodyPilePress`](super::rigid::RigidBodyPilePress)), from this model's static
    /// state, stop times and output grid; the samples are this model's outputs at the variant's
    /// states.
    pub(crate) fn simulate_model<L: Lagrangian<6>, S: Solver>(
        &self,
        model: &L,
        solver: &S,
    ) -> Result<PilePressRun, SimulationFailure<PilePressRun>> {
        let refused = |e| SimulationFailure::new(e, PilePressRun::empty());
        let sc = self.scenario();
        let (q0, qd0) = self.static_equilibrium();
        let grid = uniform_grid(0.0, sc.t_end, sc.output_step).map_err(refused)?;
        let problem = Problem::new(0.0, SecondOrder::<L, 6>::state(&q0, &qd0), sc.t_end)
            .and_then(|p| p.with_stop_times(&self.stop_times()))
            .and_then(|p| p.with_output_times(&grid))
            .map_err(refused)?;
        let (sol, error) = match solver.solve_second_order(&SecondOrder::new(model), &problem) {
            Ok(sol) => (sol, None),
            Err(f) => (*f.partial, Some(f.error)),
        };
        // The outputs at every output time reached, up to the first that cannot be evaluated.
        let mut run = PilePressRun::empty();
        run.stats = sol.stats;
        run.samples.reserve_exact(sol.t.len());
        for i in 0..sol.t.len() {
            match self.sample(sol.t[i], &sol.q(i), &sol.qd(i)) {
                Ok(s) => run.samples.push(s),
                Err(e) => return Err(SimulationFailure::new(error.unwrap_or(e), run)),
            }
        }
        match error {
            None => Ok(run),
            Some(e) => Err(SimulationFailure::new(e, run)),
        }
    }
}

/// One row of the Table 1 comparison: a footstep in a slewing sector.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize))]
pub struct Table1Row {
    /// Footstep 1…4.
    pub footstep: usize,
    /// Sector `\[from, to\]` of q₆ \[°\].
    pub sector_deg: [f64; 2],
    /// Computed force at sector entry and exit \[N\].
    #[cfg_attr(feature = "io", serde(rename = "computed_N"))]
    pub computed_n: [f64; 2],
    /// The paper's Table 1 values \[N\].
    #[cfg_attr(feature = "io", serde(rename = "paper_N"))]
    pub paper_n: [f64; 2],
    /// Relative deviations (computed − paper)/paper at entry and exit \[%\].
    pub deviation_percent: [f64; 2],
    /// The q₆ reached at exit \[°\] (less than `to` if the slew stopped inside the sector).
    pub exit_angle_deg: f64,
}

/// One row of the Table 4 comparison: a footstep in a slewing sector, the model and the paper's
/// theory (Table 1) against the paper's measurement (Table 4).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize))]
pub struct Table4Row {
    /// Footstep 1…4.
    pub footstep: usize,
    /// Sector `\[from, to\]` of q₆ \[°\].
    pub sector_deg: [f64; 2],
    /// Measured force at sector entry and exit, Table 4 \[N\].
    #[cfg_attr(feature = "io", serde(rename = "measured_N"))]
    pub measured_n: [f64; 2],
    /// Computed force at sector entry and exit (as in [`Table1Row::computed_n`]) \[N\].
    #[cfg_attr(feature = "io", serde(rename = "computed_N"))]
    pub computed_n: [f64; 2],
    /// The paper's theory, Table 1 \[N\].
    #[cfg_attr(feature = "io", serde(rename = "theory_N"))]
    pub theory_n: [f64; 2],
    /// (computed − measured)/measured at entry and exit \[%\].
    pub deviation_percent: [f64; 2],
    /// (Table 1 − Table 4)/Table 4 at entry and exit: the paper's own theory against its
    /// measurement \[%\].
    pub theory_deviation_percent: [f64; 2],
}

/// The figures of a run compared with the paper (see the example `pile_press`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize))]
pub struct Summary {
    /// `m₄g/a` \[N\].
    #[cfg_attr(feature = "io", serde(rename = "rope_force_static_N"))]
    pub rope_force_static_n: f64,
    /// Mean rope-fall force over the start window \[N\] (paper 7848.0).
    #[cfg_attr(feature = "io", serde(rename = "rope_force_mean_N"))]
    pub rope_force_mean_n: f64,
    /// Peak rope-fall force in the start window \[N\] (paper 9354.8).
    #[cfg_attr(feature = "io", serde(rename = "rope_force_max_start_N"))]
    pub rope_force_max_start_n: f64,
    /// Time of that peak \[s\].
    pub rope_force_max_start_t_s: f64,
    /// Mean rope-fall force over the slew-brake window \[N\] (paper 7848.0).
    #[cfg_attr(feature = "io", serde(rename = "rope_force_mean_slew_brake_N"))]
    pub rope_force_mean_slew_brake_n: f64,
    /// Peak rope-fall force in the slew-brake window \[N\] (paper 8106.0).
    #[cfg_attr(feature = "io", serde(rename = "rope_force_max_slew_brake_N"))]
    pub rope_force_max_slew_brake_n: f64,
    /// Time of that peak \[s\].
    pub rope_force_max_slew_brake_t_s: f64,
    /// `Δ = F_max − F_mean` over the start window \[N\] (Table 3: 1506.8 N).
    #[cfg_attr(feature = "io", serde(rename = "rope_force_excess_start_N"))]
    pub rope_force_excess_start_n: f64,
    /// `Δ = F_max − F_mean` over the slew-brake window \[N\] (Table 3: 258.0 N).
    #[cfg_attr(feature = "io", serde(rename = "rope_force_excess_slew_brake_N"))]
    pub rope_force_excess_slew_brake_n: f64,
    /// Time from the start to the first peak of the rope-fall force that exceeds the start
    /// window's mean by half its Δ \[s\] (paper: "increases for about 0.5 s", Fig. 20).
    pub rope_force_rise_time_s: f64,
    /// Time from the start to the last sample of the start window at which the rope-fall force
    /// is off the window's mean by more than 10 % of its Δ \[s\] (paper: the pile speed
    /// "oscillates for 5 s", Fig. 7; the force "varies tremendously in 5 s", Fig. 16).
    pub rope_force_ringing_time_s: f64,
    /// k at the start (paper 1.19).
    pub k_dyn_start: f64,
    /// k after the slew brake (paper 1.03).
    pub k_dyn_slew_brake: f64,
    /// Table 3's δ for the start \[%\] (paper 8.64 %).
    pub delta_start_percent: f64,
    /// Table 3's δ for the slew brake \[%\] (paper 9.76 %).
    pub delta_slew_brake_percent: f64,
    /// Mean hoist-motor speed over the second half of hoisting \[rad/s\] (paper 52.6).
    pub hoist_motor_speed_steady_rad_s: f64,
    /// Last time before the hoist stop at which q̇₁ is off its steady value by more than 1 % \[s\]
    /// (paper: "about 4 s").
    pub hoist_motor_settle_time_s: f64,
    /// Mean slewing-motor speed while slewing \[rad/s\] (paper 51).
    pub slew_motor_speed_mean_rad_s: f64,
    /// Peak slewing-motor speed \[rad/s\] (paper 57.3).
    pub slew_motor_speed_max_rad_s: f64,
    /// Time of that peak \[s\] (paper 0.4 s).
    pub slew_motor_speed_max_t_s: f64,
    /// Mean pile speed q̇₂ over the second half of hoisting \[m/s\] (paper 0.162).
    pub pile_speed_steady_m_s: f64,
    /// Peak pile speed q̇₂ \[m/s\] (paper 0.279).
    pub pile_speed_max_m_s: f64,
    /// q₂ at the hoist stop \[m\] (paper 3.5 m at 20 s).
    pub pile_lift_at_20s_m: f64,
    /// max |q₃| \[rad\] (paper 0.052 rad).
    pub sway_q3_max_rad: f64,
    /// Time of max |q₃| \[s\] (paper 15 s).
    pub sway_q3_max_t_s: f64,
    /// max |q₄| \[rad\] (paper 0.042 rad).
    pub sway_q4_max_rad: f64,
    /// Time of max |q₄| \[s\] (paper 27 s).
    pub sway_q4_max_t_s: f64,
    /// Mean slewing rate Ω = mean q̇₆ over the slewing phase \[rad/s\].
    pub slew_rate_mean_rad_s: f64,
    /// A quarter turn of the swing plane relative to the boom, `π/(2Ω)` \[s\]: a swing started
    /// across the boom (q₄) by the slewing start lies in the boom plane (q₃) after it and across
    /// the boom again after two (the paper's q₃ maximum at 15 s, q₄ at 27 s).
    pub sway_precession_quarter_s: f64,
    /// The windows in which the sway maxima are compared \[s\]: q₃ over `[½, 3/2]·π/(2Ω)`, where the
    /// swing plane is nearer the boom plane; q₄ from `3/2·π/(2Ω)` to the slewing stop.
    pub sway_windows_s: [[f64; 2]; 2],
    /// max |q₃| in its window \[rad\] (paper 0.052 rad at 15 s); NaN if the window is empty.
    pub sway_q3_window_max_rad: f64,
    /// Its time \[s\].
    pub sway_q3_window_max_t_s: f64,
    /// max |q₄| in its window \[rad\] (paper 0.042 rad at 27 s); NaN if the window is empty.
    pub sway_q4_window_max_rad: f64,
    /// Its time \[s\].
    pub sway_q4_window_max_t_s: f64,
    /// q₆ at the slew stop \[°\].
    pub slew_angle_at_30s_deg: f64,
    /// q₆ at the end of the run \[°\].
    pub slew_angle_final_deg: f64,
    /// Table 1 comparison, 12 rows.
    pub table1: Vec<Table1Row>,
    /// Largest |deviation| in Table 1 \[%\].
    pub table1_max_deviation_percent: f64,
    /// Table 4 (measured) comparison, 12 rows.
    pub table4: Vec<Table4Row>,
    /// Largest |deviation| of the model from Table 4 \[%\].
    pub table4_max_deviation_percent: f64,
    /// Largest |deviation| of the paper's Table 1 from its Table 4 \[%\].
    pub table4_theory_max_deviation_percent: f64,
    /// The damped small-oscillation modes about the static state ([`PilePress::modes`]).
    pub modes: Vec<ModeRow>,
    /// Number of samples.
    pub samples: usize,
}

/// The outputs of one run at the output times.
#[derive(Debug, Clone, PartialEq)]
pub struct PilePressRun {
    /// The samples, in time order.
    pub samples: Vec<Sample>,
    /// The integrator's counters (zero if built with [`from_states`](Self::from_states)).
    pub stats: Stats,
}

/// The paper's measured Table 2/3 figures that the summary's δ uses (the theory columns are
/// compared in the example's table).
pub(crate) mod paper {
    pub const F_MAX_START_MEASURED: f64 = 9224.7;
    pub const F_MEAN_START_MEASURED: f64 = 7848.6;
    pub const F_MAX_BRAKE_MEASURED: f64 = 8080.7;
    pub const F_MEAN_BRAKE_MEASURED: f64 = 7848.3;
}

impl PilePressRun {
    /// A run with no samples.
    fn empty() -> Self {
        Self {
            samples: Vec::new(),
            stats: Stats::default(),
        }
    }

    /// Outputs at the given states (e.g. the output times of a solution).
    ///
    /// # Errors
    /// As [`PilePress::sample`]; [`Error::InvalidOption`] if the slices differ in length.
    pub fn from_states(
        model: &PilePress,
        t: &[f64],
        q: &[SVector<f64, 6>],
        qd: &[SVector<f64, 6>],
    ) -> Result<Self, Error> {
        if t.len() != q.len() || t.len() != qd.len() {
            return Err(Error::invalid_option(
                "states",
                q.len() as f64,
                format!("as many q and q̇ as times ({})", t.len()),
            ));
        }
        let samples = (0..t.len())
            .map(|i| model.sample(t[i], &q[i], &qd[i]))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            samples,
            stats: Stats::default(),
        })
    }

    /// The times.
    pub fn t(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.t).collect()
    }

    /// One output as a column, e.g. `run.column(|s| s.rope_fall_force)`.
    pub fn column(&self, f: impl Fn(&Sample) -> f64) -> Vec<f64> {
        self.samples.iter().map(f).collect()
    }

    /// Linear interpolation of an output at time `t` (clamped to the run).
    pub fn at(&self, t: f64, f: impl Fn(&Sample) -> f64) -> f64 {
        let s = &self.samples;
        let i = s.partition_point(|x| x.t <= t);
        if i == 0 {
            return s.first().map_or(f64::NAN, &f);
        }
        if i >= s.len() {
            return s.last().map_or(f64::NAN, &f);
        }
        let (a, b) = (&s[i - 1], &s[i]);
        let w = (t - a.t) / (b.t - a.t);
        f(a) + w * (f(b) - f(a))
    }

    /// The dynamic coefficients of the rope-fall force at the start `\[start, start + 10 s\]` and
    /// after the slew brake `\[stop, brake + 10 s\]` (the windows of Figs. 20 and 21; `stop` is
    /// `slew_stop` and `brake` the slewing brake's engagement, `slew_stop` too unless the
    /// commands are shaped, [`PilePress::with_shaped_commands`]; the window ends at `t_end` at
    /// the latest).
    ///
    /// # Errors
    /// As [`phase_coefficients`].
    pub fn rope_coefficients(&self, model: &PilePress) -> Result<[PhaseCoefficient; 2], Error> {
        let sc = model.scenario();
        let t = self.t();
        let f = self.column(|s| s.rope_fall_force);
        let t0 = sc.hoist_start.min(sc.slew_start);
        let w = [
            (t0, t0 + 10.0),
            (
                sc.slew_stop,
                (model.slew_brake_engage_time() + 10.0).min(sc.t_end),
            ),
        ];
        let k = phase_coefficients(&t, &f, &w)?;
        Ok([k[0], k[1]])
    }

    /// Table 1 computed from the run: the quasi-static footstep forces at the entry and exit of
    /// each slewing sector.
    ///
    /// # Errors
    /// As [`sector_stats`] (e.g. the slew never reached a sector's start).
    pub fn table1(&self, model: &PilePress) -> Result<Vec<Table1Row>, Error> {
        let alpha = model.params().alpha;
        let t_stop = model.slew_brake_engage_time();
        // The slew sweep: samples up to the end of the slewing motion (1 s after the brake).
        let sweep: Vec<&Sample> = self
            .samples
            .iter()
            .filter(|s| s.t <= t_stop + 1.0)
            .collect();
        let angle: Vec<f64> = sweep
            .iter()
            .map(|s| (s.q[5] + alpha).to_degrees())
            .collect();
        let bounds = [0.0, 60.0, 120.0, 180.0];
        let mut rows = Vec::with_capacity(12);
        for (j, paper_row) in TABLE1_PAPER.iter().enumerate() {
            let y: Vec<f64> = sweep.iter().map(|s| s.footsteps[j]).collect();
            let st = sector_stats(&angle, &y, &bounds)?;
            for (k, s) in st.iter().enumerate() {
                let paper = paper_row[k];
                rows.push(Table1Row {
                    footstep: j + 1,
                    sector_deg: [s.from, s.to],
                    computed_n: [s.at_entry, s.at_exit],
                    paper_n: [paper.0, paper.1],
                    deviation_percent: [
                        (s.at_entry - paper.0) / paper.0 * 100.0,
                        (s.at_exit - paper.1) / paper.1 * 100.0,
                    ],
                    exit_angle_deg: s.exit_angle,
                });
            }
        }
        Ok(rows)
    }

    /// Table 4 (the paper's measurement) against the model's footstep forces at the sectors'
    /// entries and exits (as [`table1`](Self::table1)) and against the paper's theory (Table 1).
    ///
    /// # Errors
    /// As [`table1`](Self::table1).
    pub fn table4(&self, model: &PilePress) -> Result<Vec<Table4Row>, Error> {
        let t1 = self.table1(model)?;
        let pct = |a: f64, b: f64| (a - b) / b * 100.0;
        Ok(t1
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let m = TABLE4_MEASURED[i / 3][i % 3];
                let measured = [m.0, m.1];
                Table4Row {
                    footstep: r.footstep,
                    sector_deg: r.sector_deg,
                    measured_n: measured,
                    computed_n: r.computed_n,
                    theory_n: r.paper_n,
                    deviation_percent: [
                        pct(r.computed_n[0], measured[0]),
                        pct(r.computed_n[1], measured[1]),
                    ],
                    theory_deviation_percent: [
                        pct(r.paper_n[0], measured[0]),
                        pct(r.paper_n[1], measured[1]),
                    ],
                }
            })
            .collect())
    }

    /// max |y| over the samples in `[from, to]` and its time; NaN for an empty window.
    fn abs_max_in(&self, from: f64, to: f64, f: impl Fn(&Sample) -> f64) -> (f64, f64) {
        self.samples
            .iter()
            .filter(|s| s.t >= from && s.t <= to)
            .map(|s| (f(s).abs(), s.t))
            .fold((f64::NAN, f64::NAN), |a, b| {
                if a.0.is_nan() || b.0 > a.0 {
                    b
                } else {
                    a
                }
            })
    }

    /// The start's time scale from the rope-fall force in the start window: the time to its
    /// first peak above `mean + Δ/2` and the time to its last excursion beyond `mean ± Δ/10`
    /// (NaN if there is none).
    fn start_time_scale(&self, k0: &PhaseCoefficient) -> (f64, f64) {
        let w: Vec<&Sample> = self
            .samples
            .iter()
            .filter(|s| s.t >= k0.t0 && s.t <= k0.t1)
            .collect();
        let f = |i: usize| w[i].rope_fall_force;
        let rise = (1..w.len().saturating_sub(1))
            .find(|&i| f(i) > f(i - 1) && f(i) >= f(i + 1) && f(i) - k0.mean > 0.5 * k0.excess)
            .map_or(f64::NAN, |i| w[i].t - k0.t0);
        let ringing = w
            .iter()
            .filter(|s| (s.rope_fall_force - k0.mean).abs() > 0.1 * k0.excess)
            .map(|s| s.t - k0.t0)
            .fold(f64::NAN, f64::max);
        (rise, ringing)
    }

    /// The summary of the run against the paper.
    ///
    /// # Errors
    /// As [`window_stats`] and [`table1`](Self::table1) when the run is too short for a window.
    pub fn summary(&self, model: &PilePress) -> Result<Summary, Error> {
        use super::run::paper::*;
        let p = model.params();
        let sc = model.scenario();
        let t = self.t();
        let [k0, k1] = self.rope_coefficients(model)?;
        let half = |a: f64, b: f64| (0.5 * (a + b), b);
        let (h0, h1) = half(sc.hoist_start + sc.hoist_ramp, sc.hoist_stop);
        let qd1 = self.column(|s| s.qd[0]);
        let hoist = window_stats(&t, &qd1, h0, h1)?;
        let settle = self
            .samples
            .iter()
            .filter(|s| {
                s.t <= sc.hoist_stop && (s.qd[0] - hoist.mean).abs() > 0.01 * hoist.mean.abs()
            })
            .map(|s| s.t)
            .fold(0.0, f64::max);
        let qd5 = self.column(|s| s.qd[4]);
        let slew = window_stats(&t, &qd5, sc.slew_start, sc.slew_stop)?;
        let qd2 = self.column(|s| s.qd[1]);
        let pile = window_stats(&t, &qd2, h0, h1)?;
        let t_first = t.first().copied().unwrap_or(0.0);
        let pile_all = window_stats(&t, &qd2, t_first, sc.hoist_stop)?;
        let absmax = |i: usize| {
            self.samples
                .iter()
                .map(|s| (s.q[i].abs(), s.t))
                .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
        };
        let (q3m, q3t) = absmax(2);
        let (q4m, q4t) = absmax(3);
        let omega = window_stats(&t, &self.column(|s| s.qd[5]), sc.slew_start, sc.slew_stop)?.mean;
        let quarter = std::f64::consts::FRAC_PI_2 / omega.abs();
        let sway_windows = [
            [sc.slew_start + 0.5 * quarter, sc.slew_start + 1.5 * quarter],
            [sc.slew_start + 1.5 * quarter, sc.slew_stop],
        ];
        let (q3w, q3wt) = self.abs_max_in(sway_windows[0][0], sway_windows[0][1], |s| s.q[2]);
        let (q4w, q4wt) = self.abs_max_in(sway_windows[1][0], sway_windows[1][1], |s| s.q[3]);
        let (rise, ringing) = self.start_time_scale(&k0);
        let table1 = self.table1(model)?;
        let table4 = self.table4(model)?;
        let max_abs = |it: &mut dyn Iterator<Item = f64>| it.fold(0.0_f64, |a, b| a.max(b.abs()));
        let t4max = max_abs(&mut table4.iter().flat_map(|r| r.deviation_percent));
        let t4theory = max_abs(&mut table4.iter().flat_map(|r| r.theory_deviation_percent));
        let tmax = table1
            .iter()
            .flat_map(|r| r.deviation_percent)
            .fold(0.0_f64, |a, b| a.max(b.abs()));
        let d_start = crate::analysis::excess_deviation_percent(
            k0.excess,
            F_MAX_START_MEASURED - F_MEAN_START_MEASURED,
        )?;
        let d_brake = crate::analysis::excess_deviation_percent(
            k1.excess,
            F_MAX_BRAKE_MEASURED - F_MEAN_BRAKE_MEASURED,
        )?;
        Ok(Summary {
            rope_force_static_n: p.static_rope_fall_force(),
            rope_force_mean_n: k0.mean,
            rope_force_max_start_n: k0.max,
            rope_force_max_start_t_s: k0.t_max,
            rope_force_mean_slew_brake_n: k1.mean,
            rope_force_max_slew_brake_n: k1.max,
            rope_force_max_slew_brake_t_s: k1.t_max,
            rope_force_excess_start_n: k0.excess,
            rope_force_excess_slew_brake_n: k1.excess,
            rope_force_rise_time_s: rise,
            rope_force_ringing_time_s: ringing,
            k_dyn_start: k0.k,
            k_dyn_slew_brake: k1.k,
            delta_start_percent: d_start,
            delta_slew_brake_percent: d_brake,
            hoist_motor_speed_steady_rad_s: hoist.mean,
            hoist_motor_settle_time_s: settle,
            slew_motor_speed_mean_rad_s: slew.mean,
            slew_motor_speed_max_rad_s: slew.max,
            slew_motor_speed_max_t_s: slew.t_max,
            pile_speed_steady_m_s: pile.mean,
            pile_speed_max_m_s: pile_all.max,
            pile_lift_at_20s_m: self.at(sc.hoist_stop, |s| s.q[1]),
            sway_q3_max_rad: q3m,
            sway_q3_max_t_s: q3t,
            sway_q4_max_rad: q4m,
            sway_q4_max_t_s: q4t,
            slew_rate_mean_rad_s: omega,
            sway_precession_quarter_s: quarter,
            sway_windows_s: sway_windows,
            sway_q3_window_max_rad: q3w,
            sway_q3_window_max_t_s: q3wt,
            sway_q4_window_max_rad: q4w,
            sway_q4_window_max_t_s: q4wt,
            slew_angle_at_30s_deg: (self.at(sc.slew_stop, |s| s.q[5]) + p.alpha).to_degrees(),
            slew_angle_final_deg: self
                .samples
                .last()
                .map_or(f64::NAN, |s| (s.q[5] + p.alpha).to_degrees()),
            table1,
            table1_max_deviation_percent: tmax,
            table4,
            table4_max_deviation_percent: t4max,
            table4_theory_max_deviation_percent: t4theory,
            modes: mode_table(&model.modes()?, &super::COORDINATE_NAMES),
            samples: self.samples.len(),
        })
    }
}
