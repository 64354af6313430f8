//! The boom-lift parameter study of docs/studies.md: the peak vertical reaction of the front
//! wheels against the ramp-in time of the lifting flow and the load in the basket, a 20 × 20
//! grid of the paper's 15-s lifting scenario (docs/studies/boom_lift.toml), with its heat maps.
//!
//! ```text
//! cargo run --release --example boom_lift_study -- [--study FILE.toml]
//!     [--out DIR [--force]] [--threads N] [--shard K/N | --merge N] [--quiet]
//! ```
//!
//! - `--shard K/N` (or Slurm's `SLURM_ARRAY_TASK_ID`/`SLURM_ARRAY_TASK_COUNT`, or a Kubernetes
//!   Indexed Job's `JOB_COMPLETION_INDEX` with `STUDY_SHARD_COUNT`): runs one shard and writes
//!   `<name>.shard-K-of-N.csv`; `--merge N` merges the N shard files, checking every case is
//!   present once, and writes what a single run writes (docs/studies.md).
//! - Results: `<name>.csv`, `<name>.schema.json` (units), `<name>.parquet` with feature
//!   `parquet`, and the study file's figures as SVG, in `--out` (default `target/studies`).

#[path = "support/study_cli.rs"]
mod study_cli;

fn main() {
    study_cli::main("boom_lift");
}
