//! The case of the comparison with SymPy + SciPy (`benches/scipy/pile_press_case.json`): the
//! paper's pile-press energies (`PaperKinematics`) driven by the open-loop, piecewise-linear
//! torques of the file, read here for `benches/scipy_compare.rs`, `benches/scipy/rust_time.rs`
//! and `tests/pile_press_scipy_case.rs`, and by `benches/scipy/pile_press.py` for SciPy, so
//! that both sides run the same problem.
#![allow(dead_code)]

use super::closed_form::Params;
use super::energies::PaperKinematics;
use lagrangian::integrate::{Problem, SecondOrder, Solver, Stats};
use lagrangian::kinematics::{self, Kinematics};
use lagrangian::models::drives::Profile;
use lagrangian::{DualScalar, EquationsOfMotion, Lagrangian};
use nalgebra::{SMatrix, SVector};
use serde_json::Value;

/// The case file, relative to the repository root.
pub const CASE_FILE: &str = "benches/scipy/pile_press_case.json";

/// The case file's contents.
pub struct Case {
    pub params: Params,
    pub t_end: f64,
    pub rtol: f64,
    pub atol: f64,
    pub x0: SMatrix<f64, 6, 2>,
    /// The hoist torque's excess over the holding torque m₄·g·r, N·m.
    pub hoist: Profile,
    /// The slewing motor's torque, N·m.
    pub slew: Profile,
}

fn number(v: &Value, key: &str) -> Result<f64, String> {
    v.get(key)
        .and_then(Value::as_f64)
        .ok_or_else(|| format!("{key}: a number expected"))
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

impl Case {
    /// Parses the case from JSON text.
    pub fn parse(text: &str) -> Result<Self, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let p = v.get("params").ok_or("params: missing")?;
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
        Ok(Self {
            params,
            t_end: number(&v, "t_end")?,
            rtol: number(&v, "rtol")?,
            atol: number(&v, "atol")?,
            x0,
            hoist: profile(&v, "hoist_torque_over_holding")?,
            slew: profile(&v, "slew_torque")?,
        })
    }

    /// Reads the case file of the repository at `root` (`env!("CARGO_MANIFEST_DIR")` of the
    /// crate, or its parent for the benches' package). Panics on a missing or malformed file:
    /// it is the repository's own.
    pub fn load(root: &str) -> Self {
        let path = std::path::Path::new(root).join(CASE_FILE);
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        Self::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    /// The model with the case's forcing.
    pub fn model(&self) -> Driven {
        Driven {
            paper: PaperKinematics(self.params),
            holding: self.holding_torque(),
            hoist: self.hoist.clone(),
            slew: self.slew.clone(),
        }
    }

    /// m₄·g·r, the hoist torque that holds the pile at rest (in the order the script computes it).
    pub fn holding_torque(&self) -> f64 {
        self.params.m4 * self.params.g * self.params.r
    }

    /// The breakpoints of both profiles inside (0, t_end), sorted: the stop times, and the ends
    /// of the script's segments.
    pub fn stop_times(&self) -> Vec<f64> {
        let mut s: Vec<f64> = self
            .hoist
            .breakpoints()
            .chain(self.slew.breakpoints())
            .filter(|&t| t > 0.0 && t < self.t_end)
            .collect();
        s.sort_by(f64::total_cmp);
        s.dedup();
        s
    }

    /// The times at which the runs are compared: every stop time and the end.
    pub fn sample_times(&self) -> Vec<f64> {
        let mut s = self.stop_times();
        s.push(self.t_end);
        s
    }

    /// The problem from t = 0 to t_end with the stop times, recording the states at
    /// [`sample_times`](Self::sample_times) (each a stop time or the end: no interpolation).
    pub fn problem(&self) -> Problem<'static, 6, 2> {
        Problem::new(0.0, self.x0, self.t_end)
            .and_then(|p| p.with_stop_times(&self.stop_times()))
            .and_then(|p| p.with_output_times(&self.sample_times()))
            .expect("the case file gives a valid problem")
    }

    /// One run: the states at the sample times and the statistics.
    pub fn run<S: Solver>(&self, model: &Driven, solver: &S) -> (Vec<SMatrix<f64, 6, 2>>, Stats) {
        let sol = solver
            .solve(&SecondOrder::new(model), &self.problem())
            .expect("the case runs");
        (sol.x, sol.stats)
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

/// The paper's energies on the structured path with Q = (m₄gr + hoist(t), 0, 0, 0, slew(t), 0).
pub struct Driven {
    pub paper: PaperKinematics,
    pub holding: f64,
    pub hoist: Profile,
    pub slew: Profile,
}

impl Driven {
    /// Q(t) in `f64`.
    pub fn forces(&self, t: f64) -> SVector<f64, 6> {
        SVector::from([
            self.holding + self.hoist.value(t),
            0.0,
            0.0,
            0.0,
            self.slew.value(t),
            0.0,
        ])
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
        _qd: &SVector<D, 6>,
    ) -> SVector<D, 6> {
        let zero = D::zero();
        SVector::from([
            self.hoist.value_dual(t) + self.holding,
            zero,
            zero,
            zero,
            self.slew.value_dual(t),
            zero,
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
