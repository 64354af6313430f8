//! Parameter studies (feature `parallel`): one function of a parameter set run over a grid, a
//! list or a seeded sample of cases on a rayon thread pool, with the results in the input order
//! and bit-identical whatever the number of threads.
//!
//! - [`Design`]: the cases — [`Design::grid`], [`Design::list`], [`Design::latin_hypercube`],
//!   [`Design::monte_carlo`] (the random numbers drawn up front from [`SplitMix64`]).
//! - [`Runner`]: runs the cases of a [`Shard`] of the design in parallel; a case that fails or
//!   panics becomes a row with the error's message and the time reached, and the study goes on.
//!   Progress on the terminal ([`Progress`]) for studies longer than a few seconds.
//! - [`Shard`] and [`merge`]: the same study split into shards by `--shard K/N` or the array-job
//!   index of Slurm or a Kubernetes Indexed Job, each shard writing its own file, and the merge
//!   that checks every case is present once.
//! - [`output`]: CSV (and, with feature `parquet`, Parquet) files whose columns are the parameters
//!   then the outputs, with the units in the column names and a JSON schema beside them.
//! - With feature `io`: [`spec`] (a study as a TOML file, its keys overriding a model's parameter
//!   file) and [`machines`] (the studies of the two paper models); with features `io` and `plot`:
//!   [`figure`] (heat maps and line charts of an output against two parameters).
//!
//! Each case's result depends on its inputs alone: the design is fixed before the parallel part,
//! the run function sees only its case, and the rows are collected by index. No floating-point
//! value is accumulated across cases (only the failure count and the timers, which are not part
//! of the rows), so the rows are the same bits at 1, 2 or 64 threads and in any shard.
//!
//! ```
//! use lagrangian::study::{Axis, CaseError, Column, Design, Progress, Runner};
//! // The peak of x(t) = A·sin(ωt) over 0 ≤ t ≤ 1 for a grid of A and ω.
//! let design = Design::grid(vec![
//!     Axis::linspace(Column::new("A", "m"), 1.0, 2.0, 3)?,
//!     Axis::linspace(Column::new("omega", "rad/s"), 1.0, 4.0, 4)?,
//! ])?;
//! let outputs = [Column::new("x_max", "m")];
//! let results = Runner::new().threads(2).progress(Progress::Quiet).run(&design, &outputs, |case| {
//!     let (a, w) = (case.value("A")?, case.value("omega")?);
//!     if w > 3.5 {
//!         return Err(CaseError::new("ω too high for this example", Some(0.5)));
//!     }
//!     let peak = (0..=1000).map(|i| a * (w * i as f64 / 1000.0).sin()).fold(f64::MIN, f64::max);
//!     Ok(vec![peak])
//! })?;
//! assert_eq!(results.rows.len(), 12);
//! assert_eq!(results.failures(), 3); // ω = 4 for the three amplitudes
//! let x_max = results.output(1, 0).unwrap(); // case 1 (A = 1, ω = 2), output 0
//! assert!((x_max - 1.0).abs() < 1e-6); // sin reaches 1 at t = π/4 < 1
//! # Ok::<(), lagrangian::Error>(())
//! ```

mod design;
#[cfg(all(feature = "plot", feature = "io"))]
#[cfg_attr(docsrs, doc(cfg(all(feature = "plot", feature = "io"))))]
pub mod figure;
#[cfg(all(feature = "io", feature = "models"))]
#[cfg_attr(docsrs, doc(cfg(all(feature = "io", feature = "models"))))]
pub mod machines;
pub mod output;
mod progress;
mod runner;
mod shard;
#[cfg(feature = "io")]
#[cfg_attr(docsrs, doc(cfg(feature = "io")))]
pub mod spec;

pub use design::{Axis, Design, Range, Sampling, SplitMix64, MAX_CASES};
pub use progress::Progress;
pub use runner::{Case, Runner, Timing};
pub use shard::{merge, Shard};

use crate::integrate::Failure;
use crate::Error;
use crate::SimulationFailure;

/// Names of the meta columns of the result files; a parameter or output may not take them.
pub(crate) const RESERVED: [&str; 3] = ["case", "error", "t_reached"];

/// A parameter or an output: its name and unit (`"-"` for a dimensionless one). The result
/// files' column is `name [unit]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// The name, e.g. `scenario.hoist_ramp` (a parameter file's key) or `k_dyn_start`.
    pub name: String,
    /// The unit, e.g. `s`, `N·m`, `-`.
    pub unit: String,
}

impl Column {
    /// A column.
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
        }
    }

    /// The column's header in the result files, `name [unit]`.
    pub fn header(&self) -> String {
        format!("{} [{}]", self.name, self.unit)
    }

    pub(crate) fn check(&self) -> Result<(), Error> {
        let bad = |why: &str| Error::Study {
            location: "columns".into(),
            message: format!("the column name `{}` {why}", self.name),
        };
        if self.name.trim().is_empty() {
            return Err(bad("is empty; give every parameter and output a name"));
        }
        // Commas and quotes are quoted by the CSV writer; a line break would make a header
        // that spreadsheet tools split. Brackets are fine (`cylinder.base_pin[1]`): the header
        // is compared whole, never parsed.
        if self.name.contains(['\n', '\r']) || self.unit.contains(['\n', '\r']) {
            return Err(bad("or its unit holds a line break"));
        }
        if RESERVED.contains(&self.name.as_str()) {
            return Err(bad(
                "is one of the result files' own columns (case, error, t_reached)",
            ));
        }
        Ok(())
    }
}

/// Why one case failed: the message, and the simulated time the run reached if it got going.
///
/// `?` makes one inside a run function from any [`lagrangian::Error`](Error), from an
/// integration's [`Failure`] and from a model's [`SimulationFailure`]:
///
/// ```
/// use lagrangian::integrate::{Dopri5, LagrangianProblem, Options, Solver};
/// use lagrangian::study::{Column, Design, Progress, Runner};
/// use lagrangian::{DualScalar, Lagrangian};
/// use nalgebra::{vector, SVector};
///
/// /// A mass `m` on a spring `k`, pushed off from x = 0 at 1 m/s.
/// struct Spring { m: f64, k: f64 }
/// impl Lagrangian<1> for Spring {
///     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
///         v[0] * v[0] * (0.5 * self.m)
///     }
///     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
///         q[0] * q[0] * (0.5 * self.k)
///     }
/// }
///
/// let params = vec![Column::new("mass", "kg"), Column::new("stiffness", "N/m")];
/// let design = Design::list(params, &[vec![1.0, 1.0], vec![1.0, 4.0], vec![0.0, 1.0]])?;
/// let solver = Dopri5::new(Options::default().rtol(1e-10).atol(1e-12))?;
/// let outputs = [Column::new("x_1", "m")];
/// let results = Runner::new().progress(Progress::Quiet).run(&design, &outputs, |case| {
///     let model = Spring { m: case.value("mass")?, k: case.value("stiffness")? }; // CaseError
///     let problem = LagrangianProblem::new(0.0, vector![0.0], vector![1.0], 1.0)?; // Error
///     let sol = solver.simulate(&model, &problem)?;                                // Failure
///     Ok(vec![sol.q(sol.len() - 1)[0]])
/// })?;
/// // x(1) = sin(ω)/ω with ω = √(k/m).
/// assert!((results.output(0, 0).unwrap() - 1f64.sin()).abs() < 1e-8);
/// assert!((results.output(1, 0).unwrap() - 2f64.sin() / 2.0).abs() < 1e-8);
/// // The massless case is its row's failure, with the integrator's message and time.
/// let failed = results.rows[2].outcome.as_ref().unwrap_err();
/// assert!(failed.message.contains("mass matrix"), "{}", failed.message);
/// assert_eq!(failed.t_reached, Some(0.0));
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CaseError {
    /// What went wrong (an [`Error`]'s message, or a panic's).
    pub message: String,
    /// The simulated time reached \[s\], if known.
    pub t_reached: Option<f64>,
}

impl CaseError {
    /// A failure with a message and the time reached.
    pub fn new(message: impl Into<String>, t_reached: Option<f64>) -> Self {
        Self {
            message: message.into(),
            t_reached,
        }
    }

    /// A failed simulation: its error's message, and the time reached — the error's own time
    /// (an integration error's), else `partial_end`, the last time the partial result holds.
    pub fn from_failure<T>(f: &SimulationFailure<T>, partial_end: Option<f64>) -> Self {
        Self {
            message: f.error.to_string(),
            t_reached: f.error.time().or(partial_end),
        }
    }
}

/// `?` on anything returning a [`lagrangian::Error`](Error) inside a study's run function: the
/// error's message, and its time if it has one.
impl From<Error> for CaseError {
    fn from(e: Error) -> Self {
        Self {
            t_reached: e.time(),
            message: e.to_string(),
        }
    }
}

/// `?` on an integration ([`Solver::solve`](crate::integrate::Solver::solve),
/// [`simulate`](crate::integrate::Solver::simulate), …) inside a study's run function: the
/// error's message, and the time reached — the error's own time, else the end of the partial
/// trajectory (a failed event action or integrand has no time of its own).
impl<const R: usize, const C: usize> From<Failure<R, C>> for CaseError {
    fn from(f: Failure<R, C>) -> Self {
        Self {
            message: f.error.to_string(),
            t_reached: f.error.time().or_else(|| f.t_reached()),
        }
    }
}

/// `?` on a model's run (`PilePress::simulate`, `boom_lift::scenario::run`) inside a study's
/// run function: as [`from_failure`](CaseError::from_failure) without a partial end time (use
/// that to give one).
impl<T> From<SimulationFailure<T>> for CaseError {
    fn from(f: SimulationFailure<T>) -> Self {
        Self::from_failure(&f, None)
    }
}

/// One case's row: its index in the design, its parameter values, and its outputs or failure.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Index of the case in the design.
    pub case: usize,
    /// The parameter values (in the design's column order).
    pub params: Vec<f64>,
    /// The outputs (in the study's output order), or why the case failed.
    pub outcome: Result<Vec<f64>, CaseError>,
}

impl Row {
    /// Whether two rows hold the same bits (NaN equal to the same NaN, unlike `==`).
    pub fn same_bits(&self, other: &Row) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        self.case == other.case
            && bits(&self.params) == bits(&other.params)
            && match (&self.outcome, &other.outcome) {
                (Ok(a), Ok(b)) => bits(a) == bits(b),
                (Err(a), Err(b)) => {
                    a.message == b.message
                        && a.t_reached.map(f64::to_bits) == b.t_reached.map(f64::to_bits)
                }
                _ => false,
            }
    }
}

/// The rows of a study (or of one shard of it), in case order.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyResults {
    /// The parameters' columns.
    pub params: Vec<Column>,
    /// The outputs' columns.
    pub outputs: Vec<Column>,
    /// Number of cases of the whole design (more than `rows.len()` for a shard).
    pub total_cases: usize,
    /// The shard these rows are ([`Shard::ALL`] for a whole study or a merge).
    pub shard: Shard,
    /// The rows, by increasing case index.
    pub rows: Vec<Row>,
    /// How long it took (not part of the results' identity: [`same_bits`](Self::same_bits)
    /// ignores it).
    pub timing: Timing,
}

impl StudyResults {
    /// Number of failed cases.
    pub fn failures(&self) -> usize {
        self.rows.iter().filter(|r| r.outcome.is_err()).count()
    }

    /// Output `j` of case `case`, `None` if that case is not in these rows or failed.
    pub fn output(&self, case: usize, j: usize) -> Option<f64> {
        let i = self.rows.binary_search_by_key(&case, |r| r.case).ok()?;
        self.rows[i].outcome.as_ref().ok()?.get(j).copied()
    }

    /// Index of the parameter or output named `name`: `(false, j)` for parameter `j`,
    /// `(true, j)` for output `j`.
    pub fn column_index(&self, name: &str) -> Option<(bool, usize)> {
        if let Some(j) = self.params.iter().position(|c| c.name == name) {
            return Some((false, j));
        }
        self.outputs
            .iter()
            .position(|c| c.name == name)
            .map(|j| (true, j))
    }

    /// Whether the two hold the same columns and rows, bit for bit (the timing aside).
    pub fn same_bits(&self, other: &StudyResults) -> bool {
        self.params == other.params
            && self.outputs == other.outputs
            && self.total_cases == other.total_cases
            && self.rows.len() == other.rows.len()
            && self
                .rows
                .iter()
                .zip(&other.rows)
                .all(|(a, b)| a.same_bits(b))
    }

    /// A one-line summary: cases, failures, wall time, rate (without the timing for results
    /// read from files, which have none).
    pub fn summary_line(&self) -> String {
        let head = format!(
            "{} of {} cases (shard {}), {} failed",
            self.rows.len(),
            self.total_cases,
            self.shard,
            self.failures()
        );
        let t = self.timing.wall.as_secs_f64();
        if self.timing.threads == 0 || t <= 0.0 {
            return head;
        }
        let busy = self.timing.case_time.as_secs_f64();
        format!(
            "{head}, {t:.2} s wall on {} thread{}, {:.1} cases/s, case time {busy:.2} s \
             ({:.2} threads busy on average)",
            self.timing.threads,
            if self.timing.threads == 1 { "" } else { "s" },
            self.rows.len() as f64 / t,
            busy / t,
        )
    }
}
