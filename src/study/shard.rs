//! Splitting a study into shards for an array job, and merging the shards' results.

use super::{Row, StudyResults, Timing};
use crate::Error;
use std::fmt;

/// Shard `index` of `count` (0-based): the cases `index, index + count, index + 2·count, …` of
/// the design. Interleaved rather than in blocks, so that each shard gets cases from the whole
/// design and neighbouring grid cases of similar cost spread over the machines.
///
/// ```
/// use lagrangian::study::Shard;
/// let s = Shard::parse("1/3")?;
/// assert_eq!(s.cases(8).collect::<Vec<_>>(), vec![1, 4, 7]);
/// // Slurm's array index (the offset from the array's first index), or Kubernetes'.
/// let env = |k: &str| match k {
///     "SLURM_ARRAY_TASK_ID" => Some("12".to_string()),
///     "SLURM_ARRAY_TASK_MIN" => Some("10".to_string()),
///     "SLURM_ARRAY_TASK_COUNT" => Some("4".to_string()),
///     _ => None,
/// };
/// assert_eq!(Shard::from_vars(env)?, Some(Shard::new(2, 4)?));
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// The whole study as one shard.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] unless `count ≥ 1` and `index < count`.
    pub fn new(index: usize, count: usize) -> Result<Self, Error> {
        if count == 0 || index >= count {
            return Err(Error::invalid_option(
                "shard",
                index as f64,
                format!(
                    "a shard index K with 0 ≤ K < N for N = {count} shards (N ≥ 1; K counts from 0)"
                ),
            ));
        }
        Ok(Self { index, count })
    }

    /// The shard's index (from 0).
    pub fn index(&self) -> usize {
        self.index
    }

    /// The number of shards.
    pub fn count(&self) -> usize {
        self.count
    }

    /// `K/N` as `--shard K/N` writes it, K from 0 to N − 1.
    ///
    /// # Errors
    /// [`Error::Study`] for text that is not `K/N` with integers, else as [`new`](Self::new).
    pub fn parse(text: &str) -> Result<Self, Error> {
        let bad = || Error::Study {
            location: "--shard".into(),
            message: format!(
                "`{text}` is not K/N with integers 0 ≤ K < N (e.g. 0/4 … 3/4 for four shards)"
            ),
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        Self::new(k, n)
    }

    /// The shard an array job's environment names, read through `var`:
    /// - Slurm (`sbatch --array=A-B`): `SLURM_ARRAY_TASK_ID` minus `SLURM_ARRAY_TASK_MIN`
    ///   (0 if unset) of `SLURM_ARRAY_TASK_COUNT` shards;
    /// - a Kubernetes Indexed Job: `JOB_COMPLETION_INDEX` of `STUDY_SHARD_COUNT` shards (the Job
    ///   sets the index; the count is the Job's `completions`, which Kubernetes does not export,
    ///   so the manifest sets `STUDY_SHARD_COUNT` to it: see docs/studies.md).
    ///
    /// `None` when none of these variables is set (a study on one machine).
    ///
    /// # Errors
    /// [`Error::Study`] naming the variable for a value that is not an integer, a missing
    /// count, an index out of range, a count (or Slurm's offset) set without its index, or both
    /// a Slurm and a Kubernetes index.
    pub fn from_vars(var: impl Fn(&str) -> Option<String>) -> Result<Option<Self>, Error> {
        let int = |name: &str| -> Result<Option<usize>, Error> {
            match var(name) {
                None => Ok(None),
                Some(v) => v.trim().parse().map(Some).map_err(|_| Error::Study {
                    location: format!("environment variable {name}"),
                    message: format!("`{v}` is not a non-negative integer"),
                }),
            }
        };
        let need = |name: &str, for_: &str| Error::Study {
            location: format!("environment variable {name}"),
            message: format!("{for_} is set but {name} is not: the number of shards is needed"),
        };
        let wrap = |r: Result<Self, Error>, what: &str| {
            r.map_err(|e| Error::Study {
                location: what.to_string(),
                message: e.to_string(),
            })
        };
        // A count or offset without its index would otherwise run the whole study in every
        // task of the array, each writing the whole table: refuse it, naming what is missing.
        for (alone, index) in [
            ("SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_ID"),
            ("SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_ID"),
            ("STUDY_SHARD_COUNT", "JOB_COMPLETION_INDEX"),
        ] {
            if var(alone).is_some() && var(index).is_none() {
                return Err(Error::Study {
                    location: format!("environment variable {alone}"),
                    message: format!(
                        "{alone} is set but {index} is not: the shard's index is needed (unset \
                         {alone} to run the whole study in one process)"
                    ),
                });
            }
        }
        if var("SLURM_ARRAY_TASK_ID").is_some() && var("JOB_COMPLETION_INDEX").is_some() {
            return Err(Error::Study {
                location: "environment variables SLURM_ARRAY_TASK_ID and JOB_COMPLETION_INDEX"
                    .into(),
                message: "both a Slurm array index and a Kubernetes Indexed Job index are set; \
                          unset one of them, or give --shard K/N"
                    .into(),
            });
        }
        if let Some(id) = int("SLURM_ARRAY_TASK_ID")? {
            let count = int("SLURM_ARRAY_TASK_COUNT")?
                .ok_or_else(|| need("SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_ID"))?;
            let min = int("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let index = id.checked_sub(min).ok_or_else(|| Error::Study {
                location: "environment variable SLURM_ARRAY_TASK_ID".into(),
                message: format!("{id} is below SLURM_ARRAY_TASK_MIN = {min}"),
            })?;
            // An array with a step (--array=0-9:2) has gaps between its indices: refuse it
            // rather than leave cases unrun.
            return wrap(Self::new(index, count), "Slurm array (use --array=0-N-1)").map(Some);
        }
        if let Some(index) = int("JOB_COMPLETION_INDEX")? {
            let count = int("STUDY_SHARD_COUNT")?
                .ok_or_else(|| need("STUDY_SHARD_COUNT", "JOB_COMPLETION_INDEX"))?;
            return wrap(Self::new(index, count), "Kubernetes Indexed Job").map(Some);
        }
        Ok(None)
    }

    /// [`from_vars`](Self::from_vars) on the process's environment.
    ///
    /// # Errors
    /// As [`from_vars`](Self::from_vars).
    pub fn from_env() -> Result<Option<Self>, Error> {
        Self::from_vars(|k| std::env::var(k).ok())
    }

    /// The case indices of this shard of a design of `total` cases, in increasing order.
    pub fn cases(&self, total: usize) -> impl Iterator<Item = usize> {
        (self.index..total).step_by(self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Merges the results of the shards of one study into the whole study's results, checking that
/// they have the same columns and number of cases and that every case is present exactly once.
/// The rows are sorted by case; the timings are added (wall time as the longest shard's).
///
/// # Errors
/// [`Error::Study`] naming the first mismatch: different columns or case counts, a case given
/// twice, or the missing cases (the first ten of them, and how many).
pub fn merge(parts: Vec<StudyResults>) -> Result<StudyResults, Error> {
    let bad = |message: String| Error::Study {
        location: "merge".into(),
        message,
    };
    let first = parts
        .first()
        .ok_or_else(|| bad("no shard results to merge".into()))?;
    let (params, outputs, total) = (
        first.params.clone(),
        first.outputs.clone(),
        first.total_cases,
    );
    let mut timing = Timing::default();
    let mut slots: Vec<Option<Row>> = vec![None; total];
    for (k, part) in parts.into_iter().enumerate() {
        if part.params != params || part.outputs != outputs || part.total_cases != total {
            return Err(bad(format!(
                "part {k} (shard {}) is of another study: its columns or number of cases ({}) \
                 differ from part 0's ({total})",
                part.shard, part.total_cases
            )));
        }
        timing.wall = timing.wall.max(part.timing.wall);
        timing.case_time += part.timing.case_time;
        timing.threads += part.timing.threads;
        for row in part.rows {
            let case = row.case;
            let slot = slots.get_mut(case).ok_or_else(|| {
                bad(format!(
                    "part {k} has case {case}, beyond the study's {total} cases"
                ))
            })?;
            if slot.is_some() {
                return Err(bad(format!(
                    "case {case} is present twice (again in part {k}, shard {})",
                    part.shard
                )));
            }
            *slot = Some(row);
        }
    }
    let missing: Vec<usize> = (0..total).filter(|&i| slots[i].is_none()).collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(bad(format!(
            "{} of {total} cases are missing (cases {}{}): a shard's file is absent or incomplete",
            missing.len(),
            shown.join(", "),
            if missing.len() > 10 { ", …" } else { "" }
        )));
    }
    Ok(StudyResults {
        params,
        outputs,
        total_cases: total,
        shard: Shard::ALL,
        rows: slots.into_iter().flatten().collect(),
        timing,
    })
}
