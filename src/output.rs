//! Results out (feature `io`): CSV tables whose header and rows come from one list of columns,
//! a [`Solution`]'s trajectory as CSV with named, unit-suffixed columns, and the metadata that
//! makes a result file traceable (crate version, UTC time, solver, tolerances, command line).
//!
//! A column is declared once, with its name, its unit and the function that reads its value
//! from a row; the header cell `name [unit]` and every row's value come from that one
//! declaration, so that the header cannot drift from the data.
//!
//! ```
//! use lagrangian::output::{Coordinate, CsvTable, Derivative};
//! struct Row { t: f64, q: [f64; 2], force: f64 }
//! const COORDINATES: [Coordinate; 2] = [
//!     Coordinate::new("lift", "m"),
//!     Coordinate::new("sway", "rad"),
//! ];
//! let table = CsvTable::<Row>::new()
//!     .column("t", "s", |r| r.t)
//!     .coordinates(&COORDINATES, Derivative::Position, |r, i| r.q[i])
//!     .column("rope_force", "N", |r| r.force);
//! assert_eq!(table.header(), ["t [s]", "q1_lift [m]", "q2_sway [rad]", "rope_force [N]"]);
//! let mut csv = Vec::new();
//! table.write(&mut csv, "in-memory CSV", &[Row { t: 0.5, q: [1.25, -0.1], force: 1.9e6 }])?;
//! assert_eq!(
//!     String::from_utf8(csv).unwrap(),
//!     "t [s],q1_lift [m],q2_sway [rad],rope_force [N]\n0.5,1.25,-0.1,1900000.0\n"
//! );
//! # Ok::<(), lagrangian::Error>(())
//! ```

use crate::integrate::Solution;
use crate::Error;
use std::fmt;
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

/// A generalised coordinate's name and unit, for column headers: coordinate `i` (from 0) of
/// `Coordinate::new("sway_boom_plane", "rad")` heads the columns `q{i+1}_sway_boom_plane [rad]`,
/// `qd{i+1}_sway_boom_plane [rad/s]` and `qdd{i+1}_sway_boom_plane [rad/s^2]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Coordinate {
    /// What the coordinate is, as a column-name fragment (`sway_boom_plane`).
    pub name: &'static str,
    /// Its unit (`rad`, `m`).
    pub unit: &'static str,
}

impl Coordinate {
    /// A coordinate named `name` in `unit`.
    pub const fn new(name: &'static str, unit: &'static str) -> Self {
        Coordinate { name, unit }
    }
}

/// Which time derivative of the coordinates a group of columns holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Derivative {
    /// `q`: columns `q1_…`, in the coordinate's unit.
    Position,
    /// `q̇`: columns `qd1_…`, in the unit per second.
    Velocity,
    /// `q̈`: columns `qdd1_…`, in the unit per second squared (`/s^2`: headers stay ASCII, for
    /// every spreadsheet and shell tool).
    Acceleration,
}

impl Derivative {
    fn prefix_and_suffix(self) -> (&'static str, &'static str) {
        match self {
            Derivative::Position => ("q", ""),
            Derivative::Velocity => ("qd", "/s"),
            Derivative::Acceleration => ("qdd", "/s^2"),
        }
    }
}

struct Column<'a, R: ?Sized> {
    header: String,
    value: Box<dyn Fn(&R) -> f64 + 'a>,
}

/// The columns of a CSV table over rows of type `R`: each with a name, a unit and the function
/// that reads its value from a row. [`header`](Self::header) and [`write`](Self::write) both
/// walk this one list. Values are written in the shortest scientific notation that reads back
/// as the same `f64` (`1.9e6`, `-1e-1`); NaN and infinities as `NaN`, `inf`, `-inf`.
pub struct CsvTable<'a, R: ?Sized> {
    columns: Vec<Column<'a, R>>,
}

impl<R: ?Sized> Default for CsvTable<'_, R> {
    fn default() -> Self {
        CsvTable {
            columns: Vec::new(),
        }
    }
}

impl<R: ?Sized> fmt::Debug for CsvTable<'_, R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CsvTable")
            .field("header", &self.header())
            .finish()
    }
}

impl<'a, R: ?Sized> CsvTable<'a, R> {
    /// A table without columns.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the column `name [unit]` (use `-` as the unit of a dimensionless quantity), whose
    /// value in a row is `value(row)`.
    pub fn column(
        mut self,
        name: impl fmt::Display,
        unit: impl fmt::Display,
        value: impl Fn(&R) -> f64 + 'a,
    ) -> Self {
        self.columns.push(Column {
            header: format!("{name} [{unit}]"),
            value: Box::new(value),
        });
        self
    }

    /// Adds one column per coordinate, named as [`Coordinate`] says for `derivative`, whose
    /// value in a row is `value(row, i)` for coordinate `i` (from 0).
    pub fn coordinates(
        mut self,
        coordinates: &[Coordinate],
        derivative: Derivative,
        value: impl Fn(&R, usize) -> f64 + Clone + 'a,
    ) -> Self {
        let (prefix, per_time) = derivative.prefix_and_suffix();
        for (i, c) in coordinates.iter().enumerate() {
            let v = value.clone();
            self = self.column(
                format_args!("{prefix}{}_{}", i + 1, c.name),
                format_args!("{}{per_time}", c.unit),
                move |r| v(r, i),
            );
        }
        self
    }

    /// The header cells, `name [unit]`, in column order.
    pub fn header(&self) -> Vec<String> {
        self.columns.iter().map(|c| c.header.clone()).collect()
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// Whether the table has no column.
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }

    /// Writes the header and one line per row to `writer` (`name` names it in errors). Each
    /// value is the shortest decimal that reads back as the same `f64` (`0.2`, `1900000.0`,
    /// `1e-300`), as the studies' CSV writes it (`study::output::format_f64`).
    ///
    /// # Errors
    /// [`Error::OutputFile`] naming `name` if writing fails.
    pub fn write<'r, W: std::io::Write>(
        &self,
        writer: W,
        name: &str,
        rows: impl IntoIterator<Item = &'r R>,
    ) -> Result<(), Error>
    where
        R: 'r,
    {
        let err = |e: &dyn fmt::Display| Error::OutputFile {
            path: name.to_string(),
            message: e.to_string(),
        };
        let mut w = csv::Writer::from_writer(writer);
        w.write_record(self.columns.iter().map(|c| c.header.as_str()))
            .map_err(|e| err(&e))?;
        let mut cells: Vec<String> = Vec::with_capacity(self.columns.len());
        for row in rows {
            cells.clear();
            cells.extend(
                self.columns
                    .iter()
                    .map(|c| crate::error::round_trip((c.value)(row))),
            );
            w.write_record(&cells).map_err(|e| err(&e))?;
        }
        w.flush().map_err(|e| err(&e))
    }

    /// Writes the table to the file `path` (created or replaced).
    ///
    /// # Errors
    /// [`Error::OutputFile`] naming `path` if it cannot be created or written.
    pub fn write_file<'r>(
        &self,
        path: &Path,
        rows: impl IntoIterator<Item = &'r R>,
    ) -> Result<(), Error>
    where
        R: 'r,
    {
        let name = path.display().to_string();
        let file = std::fs::File::create(path).map_err(|e| Error::OutputFile {
            path: name.clone(),
            message: e.to_string(),
        })?;
        self.write(std::io::BufWriter::new(file), &name, rows)
    }
}

/// The columns `t [s]`, `q1_… [unit]`, …, `qd1_… [unit/s]`, … of a second-order solution, over
/// the row indices `0..solution.len()`; add columns (an energy, a force) before writing it with
/// [`CsvTable::write`] over `0..solution.len()`, or use [`write_solution_csv`].
pub fn solution_table<'a, const N: usize>(
    solution: &'a Solution<N, 2>,
    coordinates: &[Coordinate; N],
) -> CsvTable<'a, usize> {
    CsvTable::new()
        .column("t", "s", move |&i| solution.t[i])
        .coordinates(coordinates, Derivative::Position, move |k: &usize, i| {
            solution.x[*k][(i, 0)]
        })
        .coordinates(coordinates, Derivative::Velocity, move |k: &usize, i| {
            solution.x[*k][(i, 1)]
        })
}

/// Writes a second-order solution's times, coordinates and velocities to the CSV file `path`,
/// one line per entry of [`Solution::t`], with the columns of [`solution_table`].
///
/// ```no_run
/// use lagrangian::integrate::{Dopri5, Options, Problem, SecondOrder, Solver};
/// use lagrangian::output::{write_solution_csv, Coordinate};
/// # use lagrangian::{DualScalar, Lagrangian};
/// # use nalgebra::SVector;
/// # struct Pendulum;
/// # impl Lagrangian<1> for Pendulum {
/// #     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, qd: &SVector<D, 1>) -> D { qd[0] * qd[0] * 0.5 }
/// #     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D { -q[0].cos() * 9.81 }
/// # }
/// # let (model, problem) = (Pendulum, Problem::new(0.0, nalgebra::matrix![0.5, 0.0], 2.0)?);
/// let solution = Dopri5::new(Options::default())?.solve(&SecondOrder::new(&model), &problem)?;
/// write_solution_csv("pendulum.csv".as_ref(), &solution, &[Coordinate::new("angle", "rad")])?;
/// // t [s],q1_angle [rad],qd1_angle [rad/s]
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// [`Error::OutputFile`] naming `path` if it cannot be created or written.
pub fn write_solution_csv<const N: usize>(
    path: &Path,
    solution: &Solution<N, 2>,
    coordinates: &[Coordinate; N],
) -> Result<(), Error> {
    let rows: Vec<usize> = (0..solution.len()).collect();
    solution_table(solution, coordinates).write_file(path, &rows)
}

/// This crate's version, `CARGO_PKG_VERSION` at build time.
pub const CRATE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// `time` as an ISO 8601 UTC timestamp to the second, `YYYY-MM-DDThh:mm:ssZ` (times before
/// 1970 count back from it; the proleptic Gregorian calendar).
///
/// ```
/// use std::time::{Duration, UNIX_EPOCH};
/// let t = UNIX_EPOCH + Duration::from_secs(1_000_000_000);
/// assert_eq!(lagrangian::output::utc_timestamp(t), "2001-09-09T01:46:40Z");
/// ```
pub fn utc_timestamp(time: SystemTime) -> String {
    let secs: i64 = match time.duration_since(UNIX_EPOCH) {
        Ok(d) => d.as_secs() as i64,
        Err(e) => -(e.duration().as_secs_f64().ceil() as i64),
    };
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// The Gregorian date of `days` since 1970-01-01: Howard Hinnant's `civil_from_days`
/// (chrono-Compatible Low-Level Date Algorithms), exact for every `i64` day count used here.
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097); // [0, 146096]
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365; // [0, 399]
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100); // [0, 365]
    let mp = (5 * doy + 2) / 153; // [0, 11], from March
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

/// The integrator of a run and its tolerances, for [`RunMetadata`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SolverMetadata {
    /// The method (`Dopri5`, `Rodas4`, …).
    pub method: String,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step \[s\], if limited.
    pub max_step_s: Option<f64>,
}

/// What a result file needs to be traced back to the run that wrote it: the crate's version,
/// when (UTC), the command line, the solver and its tolerances, and the parameters (the
/// effective set, and the file they were read from if any). Serialise it into the file's
/// `metadata` key.
///
/// ```
/// use lagrangian::output::{RunMetadata, SolverMetadata, CRATE_VERSION};
/// let solver = SolverMetadata { method: "Dopri5".into(), rtol: 1e-9, atol: 1e-9, max_step_s: None };
/// let m = RunMetadata::now(solver, None, [("m4", 800.0)]);
/// assert_eq!(m.crate_version, CRATE_VERSION); // this crate's, not the caller's
/// assert!(m.created_utc.ends_with('Z') && m.created_utc.len() == 20);
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunMetadata<P> {
    /// `lagrangian`'s version ([`CRATE_VERSION`]).
    pub crate_version: String,
    /// When the run started, ISO 8601 UTC ([`utc_timestamp`]).
    pub created_utc: String,
    /// The program and its arguments (lossy UTF-8).
    pub command_line: Vec<String>,
    /// The integrator and its tolerances.
    pub solver: SolverMetadata,
    /// The parameter file the run read, if any.
    pub parameters_file: Option<String>,
    /// The parameters in effect (the file's values over the defaults).
    pub parameters: P,
}

impl<P> RunMetadata<P> {
    /// The metadata of a run starting now, with this process's command line.
    pub fn now(solver: SolverMetadata, parameters_file: Option<&Path>, parameters: P) -> Self {
        RunMetadata {
            crate_version: CRATE_VERSION.to_string(),
            created_utc: utc_timestamp(SystemTime::now()),
            command_line: std::env::args_os()
                .map(|a| a.to_string_lossy().into_owned())
                .collect(),
            solver,
            parameters_file: parameters_file.map(|p| p.display().to_string()),
            parameters,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn timestamps_match_known_dates() {
        // Unix times converted by GNU `date -u -d @N`, across leap days, a century
        // that is not a leap year (2100), one that is (2000) and before the epoch.
        for (secs, text) in [
            (0, "1970-01-01T00:00:00Z"),
            (951_782_400, "2000-02-29T00:00:00Z"),
            (1_709_251_199, "2024-02-29T23:59:59Z"),
            (1_798_761_600, "2027-01-01T00:00:00Z"),
            (4_107_542_400, "2100-03-01T00:00:00Z"),
        ] {
            assert_eq!(
                utc_timestamp(UNIX_EPOCH + Duration::from_secs(secs)),
                text,
                "{secs}"
            );
        }
        assert_eq!(
            utc_timestamp(UNIX_EPOCH - Duration::from_secs(1)),
            "1969-12-31T23:59:59Z"
        );
        assert_eq!(
            utc_timestamp(UNIX_EPOCH - Duration::from_secs(86_400 * 365)),
            "1969-01-01T00:00:00Z"
        );
    }

    #[test]
    fn header_and_rows_come_from_one_column_list() {
        const C: [Coordinate; 2] = [Coordinate::new("lift", "m"), Coordinate::new("sway", "rad")];
        let table = CsvTable::<[f64; 5]>::new()
            .column("t", "s", |r| r[0])
            .coordinates(&C, Derivative::Velocity, |r, i| r[1 + i])
            .coordinates(&C, Derivative::Acceleration, |r, i| r[3 + i]);
        assert_eq!(
            table.header(),
            [
                "t [s]",
                "qd1_lift [m/s]",
                "qd2_sway [rad/s]",
                "qdd1_lift [m/s^2]",
                "qdd2_sway [rad/s^2]"
            ]
        );
        let rows = [[0.0, 0.1 + 0.2, -1e-300, f64::NAN, 1e300]];
        let mut out = Vec::new();
        table.write(&mut out, "memory", &rows).unwrap();
        let text = String::from_utf8(out).unwrap();
        let line = text.lines().nth(1).unwrap();
        // The shortest round-trip decimals, as the studies' CSV (issue 29, item 7: this
        // table wrote `0e0,3.0000000000000004e-1`).
        assert_eq!(line, "0.0,0.30000000000000004,-1e-300,NaN,1e300");
        // Every value reads back as the same f64 (NaN as NaN).
        let back: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(back.len(), table.len());
        for (a, b) in back.iter().zip(rows[0]) {
            assert!(a == &b || (a.is_nan() && b.is_nan()), "{a} vs {b}");
        }
    }

    #[test]
    fn a_solution_is_written_with_named_columns_and_its_own_values() {
        use crate::integrate::{Dopri5, Options, Problem, SecondOrder, Solver};
        use crate::{DualScalar, Lagrangian};
        use nalgebra::SVector;
        // A free particle in 2-D: q(t) = q0 + v t exactly, so every written value is known.
        struct Free;
        impl Lagrangian<2> for Free {
            fn kinetic_energy<D: DualScalar>(
                &self,
                _t: D,
                _q: &SVector<D, 2>,
                qd: &SVector<D, 2>,
            ) -> D {
                (qd[0] * qd[0] + qd[1] * qd[1]) * 0.5
            }
            fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
                q[0] * 0.0
            }
        }
        let problem = Problem::new(0.0, nalgebra::matrix![1.0, 2.0; -3.0, 0.5], 1.0)
            .unwrap()
            .with_output_times(&[0.0, 0.25, 1.0])
            .unwrap();
        let sol = Dopri5::new(Options::default())
            .unwrap()
            .solve(&SecondOrder::new(&Free), &problem)
            .unwrap();
        let path =
            std::env::temp_dir().join(format!("lagrangian_output_{}.csv", std::process::id()));
        let coords = [Coordinate::new("x", "m"), Coordinate::new("y", "m")];
        write_solution_csv(&path, &sol, &coords).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("t [s],q1_x [m],q2_y [m],qd1_x [m/s],qd2_y [m/s]")
        );
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 3);
        for r in &rows {
            let t = r[0];
            let expected = [t, 1.0 + 2.0 * t, -3.0 + 0.5 * t, 2.0, 0.5];
            for (a, b) in r.iter().zip(expected) {
                assert!((a - b).abs() < 1e-12, "t = {t}: {a} vs {b}");
            }
        }
        let e = write_solution_csv("/nonexistent-dir/x.csv".as_ref(), &sol, &coords).unwrap_err();
        assert!(
            matches!(&e, Error::OutputFile { path, .. } if path == "/nonexistent-dir/x.csv"),
            "{e:?}"
        );
    }
}
