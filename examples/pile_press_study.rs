//! The pile-press parameter study of docs/studies.md: the dynamic coefficients k of the rope-fall
//! force at the start and after the slewing brake against the hoist ramp and the slewing-brake
//! torque, a 20 × 20 grid of the paper's 45-s scenario (docs/studies/pile_press.toml), with its
//! heat maps and line charts.
//!
//! ```text
//! cargo run --release --example pile_press_study -- [--study FILE.toml]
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
    study_cli::main("pile_press");
}
