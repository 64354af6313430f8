//! The case of the comparison with SymPy + SciPy (`tests/support/pile_press_scipy_case.json`): the
//! shipped 45 s pile-press scenario (`PilePress::new(PilePressParams::zyj860b(),
//! Scenario::paper())`) written out as data — the paper's energies' parameters, the start state
//! and the numbers of the drive laws (the hydraulic motors' droops, relief torques and `ω_ref(t)`
//! points, the brakes, the bearing friction) — read here for `benches/scipy_compare.rs`,
//! `benches/scipy/rust_time.rs` and `tests/pile_press_scipy_case.rs`, and by
//! `benches/scipy/pile_press.py` for SciPy. [`Driven`] is the Rust twin of the script's
//! equations (the paper's energies with the drive laws typed in as the script types them); the
//! tests check it, and the file's numbers, against the shipped model, which is what the Rust side
//! of the comparison runs.
#![allow(dead_code)]

use super::closed_form::Params;
use super::energies::PaperKinematics;
use lagrangian::integrate::{Dopri5, Options, Problem, SecondOrder, Solver, Stats};
use lagrangian::kinematics::{self, Kinematics};
use lagrangian::models::drives::Profile;
use lagrangian::models::pile_press::PilePress;
use lagrangian::{DualScalar, EquationsOfMotion, Lagrangian};
use nalgebra::{SMatrix, SVector};
use serde_json::Value;

/// The case file, relative to the repository root.
pub const CASE_FILE: &str = "tests/support/pile_press_scipy_case.json";

/// A hydraulic motor's law `M = M_r·tanh(c·(ω_ref(t) − ω)/M_r)`, as the script types it.
#[derive(Debug, Clone)]
pub struct Motor {
    /// The droop `c`, N·m·s/rad.
    pub droop: f64,
    /// The relief torque `M_r`, N·m.
    pub relief_torque: f64,
    /// The no-load speed `ω_ref(t)`, rad/s (`numpy.interp` of the points in the script).
    pub speed_ref: Profile,
}

impl Motor {
    fn torque<D: DualScalar>(&self, t: D, omega: D) -> D {
        let m_r = self.relief_torque;
        ((self.speed_ref.value_dual(t) - omega) * (self.droop / m_r)).tanh() * m_r
    }
}

/// A brake's law `M = −s(t)·M_b·tanh(ω/ω_s)`, `s` the smoothstep `3u² − 2u³` of
/// `u = (t − t_on)/ramp` clamped to [0, 1].
#[derive(Debug, Clone, Copy)]
pub struct BrakeLaw {
    /// `M_b`, N·m.
    pub sliding_torque: f64,
    /// `ω_s`, rad/s.
    pub slip_speed: f64,
    /// `t_on`, s.
    pub engage_time: f64,
    /// The ramp, s (> 0 in the case).
    pub engage_ramp: f64,
}

impl BrakeLaw {
    fn engagement<D: DualScalar>(&self, t: D) -> D {
        let u = (t - self.engage_time) / self.engage_ramp;
        if u.re() <= 0.0 {
            D::zero()
        } else if u.re() >= 1.0 {
            D::one()
        } else {
            u * u * (-u * 2.0 + 3.0)
        }
    }
    fn torque<D: DualScalar>(&self, t: D, omega: D) -> D {
        -self.engagement(t) * self.sliding_torque * (omega / self.slip_speed).tanh()
    }
}

/// The bearing friction `M = −M_f·tanh(ω/ω_s)`.
#[derive(Debug, Clone, Copy)]
pub struct FrictionLaw {
    /// `M_f`, N·m.
    pub sliding_torque: f64,
    /// `ω_s`, rad/s.
    pub slip_speed: f64,
}

/// The case file's contents.
pub struct Case {
    pub params: Params,
    pub t_end: f64,
    pub rtol: f64,
    pub atol: f64,
    pub x0: SMatrix<f64, 6, 2>,
    pub hoist_motor: Motor,
    pub slew_motor: Motor,
    pub hoist_brake: BrakeLaw,
    pub slew_brake: BrakeLaw,
    pub friction: FrictionLaw,
}

fn number(v: &Value, key: &str) -> Result<f64, String> {
    v.get(key)
        .and_then(Value::as_f64)
        .ok_or_else(|| format!("{key}: a number expected"))
}

fn object<'a>(v: &'a Value, key: &str) -> Result<&'a Value, String> {
    v.get(key)
        .filter(|o| o.is_object())
        .ok_or_else(|| format!("{key}: an object expected"))
}

fn vector6(v: &Value, key: &str) -> Result<SVector<f64, 6>, String> {
    let a = v
        .get(key)
        .and_then(Value::as_array)
        .filter(|a| a.len() == 6)
        .ok_or_else(|| format!("{key}: an array of 6 numbers expected"))?;
    let mut out = SVector::zeros();
    for (i, x) in a.iter().enumerate() {
        out[i] = x.as_f64().ok_or_else(|| format!("{key}[{i}]: a number"))?;
    }
    Ok(out)
}

fn profile(v: &Value, key: &str) -> Result<Profile, String> {
    let a = v
        .get(key)
        .and_then(Value::as_array)
        .ok_or_else(|| format!("{key}: an array of [t, value] pairs expected"))?;
    let points = a
        .iter()
        .map(|p| match p.as_array().map(Vec::as_slice) {
            Some([t, y]) => t.as_f64().zip(y.as_f64()),
            _ => None,
        })
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| format!("{key}: every point a [t, value] pair of numbers"))?;
    Profile::new(&points).map_err(|e| format!("{key}: {e}"))
}

fn motor(v: &Value, key: &str) -> Result<Motor, String> {
    let m = object(v, key)?;
    let named = |e: String| format!("{key}.{e}");
    Ok(Motor {
        droop: number(m, "droop").map_err(named)?,
        relief_torque: number(m, "relief_torque").map_err(named)?,
        speed_ref: profile(m, "speed_ref").map_err(named)?,
    })
}

fn brake(v: &Value, key: &str) -> Result<BrakeLaw, String> {
    let b = object(v, key)?;
    let named = |e: String| format!("{key}.{e}");
    let law = BrakeLaw {
        sliding_torque: number(b, "sliding_torque").map_err(named)?,
        slip_speed: number(b, "slip_speed").map_err(named)?,
        engage_time: number(b, "engage_time").map_err(named)?,
        engage_ramp: number(b, "engage_ramp").map_err(named)?,
    };
    // The twin divides by both (a step brake would need another law than the script's).
    if !(law.slip_speed > 0.0 && law.engage_ramp > 0.0) {
        return Err(format!("{key}: slip_speed and engage_ramp must be > 0"));
    }
    Ok(law)
}

impl Case {
    /// Parses the case from JSON text.
    pub fn parse(text: &str) -> Result<Self, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let p = object(&v, "params")?;
        let params = Params {
            theta1: number(p, "theta1")?,
            theta5: number(p, "theta5")?,
            theta21: number(p, "theta21")?,
            i2: number(p, "i2")?,
            g: number(p, "g")?,
            a: number(p, "a")?,
            r: number(p, "r")?,
            m2: number(p, "m2")?,
            m3: number(p, "m3")?,
            m4: number(p, "m4")?,
            s1: number(p, "s1")?,
            s2: number(p, "s2")?,
            k: number(p, "k")?,
            f_q: number(p, "f_q")?,
            l: number(p, "l")?,
            l2: number(p, "l2")?,
            l3: number(p, "l3")?,
        };
        let mut x0 = SMatrix::<f64, 6, 2>::zeros();
        x0.set_column(0, &vector6(&v, "q0")?);
        x0.set_column(1, &vector6(&v, "qd0")?);
        let f = object(&v, "friction")?;
        let friction = FrictionLaw {
            sliding_torque: number(f, "sliding_torque").map_err(|e| format!("friction.{e}"))?,
            slip_speed: number(f, "slip_speed").map_err(|e| format!("friction.{e}"))?,
        };
        if friction.slip_speed.is_nan() || friction.slip_speed <= 0.0 {
            return Err("friction.slip_speed must be > 0".into());
        }
        Ok(Self {
            params,
            t_end: number(&v, "t_end")?,
            rtol: number(&v, "rtol")?,
            atol: number(&v, "atol")?,
            x0,
            hoist_motor: motor(&v, "hoist_motor")?,
            slew_motor: motor(&v, "slew_motor")?,
            hoist_brake: brake(&v, "hoist_brake")?,
            slew_brake: brake(&v, "slew_brake")?,
            friction,
        })
    }

    /// Reads the case file of the repository at `root` (`env!("CARGO_MANIFEST_DIR")` of the
    /// crate, or its parent for the benches' package). Panics on a missing or malformed file:
    /// it is the repository's own.
    pub fn load(root: &str) -> Result<Self, String> {
        let path = std::path::Path::new(root).join(CASE_FILE);
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        Self::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The twin of the script's equations for this case.
    pub fn model(&self) -> Driven {
        Driven {
            paper: PaperKinematics(self.params),
            hoist_motor: self.hoist_motor.clone(),
            slew_motor: self.slew_motor.clone(),
            hoist_brake: self.hoist_brake,
            slew_brake: self.slew_brake,
            friction: self.friction,
        }
    }

    /// Every breakpoint of the two `ω_ref` profiles and every brake's engagement start and end
    /// inside (0, t_end), sorted, without repeats: the stop times, and the ends of the script's
    /// segments (it computes them the same way).
    pub fn stop_times(&self) -> Vec<f64> {
        let brakes = [self.hoist_brake, self.slew_brake]
            .into_iter()
            .flat_map(|b| [b.engage_time, b.engage_time + b.engage_ramp]);
        let mut s: Vec<f64> = self
            .hoist_motor
            .speed_ref
            .breakpoints()
            .chain(self.slew_motor.speed_ref.breakpoints())
            .chain(brakes)
            .filter(|&t| t > 0.0 && t < self.t_end)
            .collect();
        s.sort_by(f64::total_cmp);
        s.dedup();
        s
    }

    /// The times at which the runs are compared: every stop time, the midpoint of every
    /// segment and the end, sorted.
    pub fn sample_times(&self) -> Vec<f64> {
        let mut ends = self.stop_times();
        ends.push(self.t_end);
        let mut s = Vec::with_capacity(2 * ends.len());
        let mut t0 = 0.0;
        for &t1 in &ends {
            s.push(0.5 * (t0 + t1));
            s.push(t1);
            t0 = t1;
        }
        s
    }

    /// The problem from t = 0 to t_end with the stop times, recording the states at
    /// [`sample_times`](Self::sample_times) (the mid-segment ones interpolated by the dense
    /// output, the rest stop times or the end).
    pub fn problem(&self) -> Problem<'static, 6, 2> {
        Problem::new(0.0, self.x0, self.t_end)
            .and_then(|p| p.with_stop_times(&self.stop_times()))
            .and_then(|p| p.with_output_times(&self.sample_times()))
            .expect("the case file gives a valid problem")
    }

    /// One run of `model` (the shipped `PilePress` on the Rust side of the comparison, or the
    /// twin): the states at the sample times and the statistics.
    pub fn run<L: Lagrangian<6>, S: Solver>(
        &self,
        model: &L,
        solver: &S,
    ) -> Result<(Vec<SMatrix<f64, 6, 2>>, Stats), String> {
        let sol = solver
            .solve(&SecondOrder::new(model), &self.problem())
            .map_err(|e| format!("the run of {CASE_FILE}: {e}"))?;
        Ok((sol.x, sol.stats))
    }
}

/// Dopri5 at the given tolerances, with room for the 1e-12 reference run's steps.
pub fn dopri(rtol: f64, atol: f64) -> Dopri5 {
    Dopri5::new(
        Options::default()
            .rtol(rtol)
            .atol(atol)
            .max_steps(10_000_000),
    )
    .expect("valid options")
}

impl Case {
    /// Whether the file is still the shipped scenario where a stale one would go unnoticed in
    /// the Rust side's figures: its stop times, start and end (the test checks every number).
    pub fn check_shipped(&self, model: &PilePress) -> Result<(), String> {
        let (q0, qd0) = model.static_equilibrium();
        if self.stop_times() != model.stop_times()
            || self.x0 != SecondOrder::<PilePress, 6>::state(&q0, &qd0)
            || self.t_end != model.scenario().t_end
        {
            return Err(format!(
                "{CASE_FILE} is not the shipped scenario (stop times, start or end differ): \
                 regenerate it (tests/pile_press_scipy_case.rs)"
            ));
        }
        Ok(())
    }

    /// The worst [`position_error`] of a run against a reference, over the sample times.
    pub fn worst_error(&self, run: &[SMatrix<f64, 6, 2>], reference: &[SMatrix<f64, 6, 2>]) -> f64 {
        run.iter()
            .zip(reference)
            .map(|(a, b)| position_error(&self.params, a, b))
            .fold(0.0, f64::max)
    }
}

/// The metric of `benches/scenarios.rs` (m): the pile's lift, its two sways times the rope
/// length, the slewing angle times the boom radius L.
pub fn position_error(p: &Params, a: &SMatrix<f64, 6, 2>, b: &SMatrix<f64, 6, 2>) -> f64 {
    let f = p.f_q - b[(1, 0)];
    [
        (a[(1, 0)] - b[(1, 0)]).abs(),
        f * (a[(2, 0)] - b[(2, 0)]).abs(),
        f * (a[(3, 0)] - b[(3, 0)]).abs(),
        p.l * (a[(5, 0)] - b[(5, 0)]).abs(),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// The script's equations in Rust: the paper's energies on the structured path with
/// Q = (hoist motor + hoist brake, 0, 0, 0, slewing motor + slewing brake, bearing friction),
/// each law typed in from the case file as the script types it.
pub struct Driven {
    pub paper: PaperKinematics,
    pub hoist_motor: Motor,
    pub slew_motor: Motor,
    pub hoist_brake: BrakeLaw,
    pub slew_brake: BrakeLaw,
    pub friction: FrictionLaw,
}

impl Driven {
    /// Q(t, q̇) in `f64`.
    pub fn forces(&self, t: f64, qd: &SVector<f64, 6>) -> SVector<f64, 6> {
        self.generalized_forces(t, &SVector::zeros(), qd)
    }
}

impl Kinematics<6, 10> for Driven {
    fn weights(&self) -> SVector<f64, 10> {
        self.paper.weights()
    }
    fn coordinates<D: DualScalar>(&self, t: D, q: &SVector<D, 6>) -> SVector<D, 10> {
        self.paper.coordinates(t, q)
    }
    fn potential_energy_from_coordinates<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, 6>,
        y: &SVector<D, 10>,
    ) -> Option<D> {
        self.paper.potential_energy_from_coordinates(t, q, y)
    }
}

impl Lagrangian<6> for Driven {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        self.paper.kinetic_energy(t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 6>) -> D {
        self.paper.potential_energy(t, q)
    }
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        self.paper.dissipation(t, q, qd)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        _q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> SVector<D, 6> {
        let zero = D::zero();
        let f = self.friction;
        SVector::from([
            self.hoist_motor.torque(t, qd[0]) + self.hoist_brake.torque(t, qd[0]),
            zero,
            zero,
            zero,
            self.slew_motor.torque(t, qd[4]) + self.slew_brake.torque(t, qd[4]),
            -(qd[5] / f.slip_speed).tanh() * f.sliding_torque,
        ])
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, 6>,
        qd: &SVector<S, 6>,
    ) -> EquationsOfMotion<6, S> {
        kinematics::equations_of_motion(self, t, q, qd)
    }
}
