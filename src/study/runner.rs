//! Running the cases of a design on a rayon thread pool.

use super::progress::Meter;
use super::{CaseError, Column, Design, Progress, Row, Shard, StudyResults};
use crate::Error;
use rayon::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

/// One case as the run function sees it: its index and its parameter values by name.
#[derive(Debug, Clone, Copy)]
pub struct Case<'a> {
    /// Index of the case in the design.
    pub index: usize,
    /// Its values, in the order of `params`.
    pub values: &'a [f64],
    /// The design's parameters.
    pub params: &'a [Column],
}

impl Case<'_> {
    /// The value of the parameter `name`.
    ///
    /// # Errors
    /// A [`CaseError`] listing the parameters if the design has no `name`.
    pub fn value(&self, name: &str) -> Result<f64, CaseError> {
        self.params
            .iter()
            .position(|c| c.name == name)
            .map(|j| self.values[j])
            .ok_or_else(|| {
                let names: Vec<&str> = self.params.iter().map(|c| c.name.as_str()).collect();
                CaseError::new(
                    format!(
                        "the study has no parameter `{name}` (it has {})",
                        names.join(", ")
                    ),
                    None,
                )
            })
    }

    /// `(name, value)` for every parameter, e.g. as the overrides of a parameter file.
    pub fn pairs(&self) -> impl Iterator<Item = (&str, f64)> + '_ {
        self.params
            .iter()
            .map(|c| c.name.as_str())
            .zip(self.values.iter().copied())
    }
}

/// How long a study took: wall time and the sum of the cases' own times.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timing {
    /// Wall time of the whole run.
    pub wall: Duration,
    /// The cases' times added up (wall time of each case on its thread): `case_time / wall` is
    /// the average number of threads kept busy.
    pub case_time: Duration,
    /// Threads of the pool.
    pub threads: usize,
}

/// Runs a study: the cases of a [`Shard`] of a [`Design`] through a function, on a pool of
/// threads, with [`Progress`] on the terminal.
#[derive(Debug, Clone)]
pub struct Runner {
    threads: usize,
    progress: Progress,
    shard: Shard,
}

impl Default for Runner {
    fn default() -> Self {
        Self::new()
    }
}

impl Runner {
    /// All cases, as many threads as rayon's default (the `RAYON_NUM_THREADS` variable, else the
    /// logical cores), progress in [`Progress::Auto`] mode.
    pub fn new() -> Self {
        Self {
            threads: 0,
            progress: Progress::Auto,
            shard: Shard::ALL,
        }
    }

    /// The number of threads; 0 for rayon's default.
    pub fn threads(mut self, n: usize) -> Self {
        self.threads = n;
        self
    }

    /// The progress display.
    pub fn progress(mut self, p: Progress) -> Self {
        self.progress = p;
        self
    }

    /// Run only this shard's cases.
    pub fn shard(mut self, s: Shard) -> Self {
        self.shard = s;
        self
    }

    /// Runs `f` on every case of the shard and returns the rows in case order.
    ///
    /// `f` gets the [`Case`] and returns the outputs, one per entry of `outputs`, or a
    /// [`CaseError`]. A case whose `f` returns an error, panics, or returns the wrong number of
    /// outputs becomes a failed row; the others go on. The rows are collected by index from an
    /// indexed parallel iterator, so their order and values do not depend on the threads.
    ///
    /// Memory: the rows are the only thing kept per case (one `Vec` of parameters and one of
    /// outputs), whatever `f` allocates while it runs is freed when it returns.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for a bad output column or if the thread pool cannot be built;
    /// the cases' own failures are rows, not errors.
    pub fn run<F>(&self, design: &Design, outputs: &[Column], f: F) -> Result<StudyResults, Error>
    where
        F: Fn(&Case<'_>) -> Result<Vec<f64>, CaseError> + Sync,
    {
        for (i, c) in outputs.iter().enumerate() {
            c.check()?;
            if outputs[..i].iter().any(|d| d.name == c.name)
                || design.params().iter().any(|d| d.name == c.name)
            {
                return Err(Error::Study {
                    location: "outputs".into(),
                    message: format!(
                        "the output `{}` is named twice (as an output or a parameter)",
                        c.name
                    ),
                });
            }
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads)
            .build()
            .map_err(|e| {
                Error::invalid_option("threads", self.threads as f64, format!("a pool ({e})"))
            })?;
        let threads = pool.current_num_threads();
        let indices: Vec<usize> = self.shard.cases(design.len()).collect();
        let meter = Meter::new(self.progress, indices.len() as u64);
        let start = Instant::now();
        let timed: Vec<(Row, Duration)> = pool.install(|| {
            indices
                .par_iter()
                .map(|&i| {
                    let t0 = Instant::now();
                    let row = run_case(design, outputs.len(), i, &f);
                    meter.case_done(row.outcome.is_err());
                    (row, t0.elapsed())
                })
                .collect()
        });
        let wall = start.elapsed();
        meter.finish();
        let case_time = timed.iter().map(|(_, d)| *d).sum();
        Ok(StudyResults {
            params: design.params().to_vec(),
            outputs: outputs.to_vec(),
            total_cases: design.len(),
            shard: self.shard,
            rows: timed.into_iter().map(|(r, _)| r).collect(),
            timing: Timing {
                wall,
                case_time,
                threads,
            },
        })
    }
}

fn run_case<F>(design: &Design, n_out: usize, i: usize, f: &F) -> Row
where
    F: Fn(&Case<'_>) -> Result<Vec<f64>, CaseError> + Sync,
{
    let values = design.case(i);
    let case = Case {
        index: i,
        values,
        params: design.params(),
    };
    // A panic in one model run (a bug, or an assertion on a parameter the model did not expect)
    // is that case's failure, not the study's end.
    let outcome = match catch_unwind(AssertUnwindSafe(|| f(&case))) {
        Ok(Ok(v)) if v.len() == n_out => Ok(v),
        Ok(Ok(v)) => Err(CaseError::new(
            format!(
                "the run function returned {} outputs, the study declares {n_out}",
                v.len()
            ),
            None,
        )),
        Ok(Err(e)) => Err(e),
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            Err(CaseError::new(format!("panicked: {msg}"), None))
        }
    };
    Row {
        case: i,
        params: values.to_vec(),
        outcome,
    }
}
