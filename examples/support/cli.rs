//! Checks shared by the model examples' command lines (`pile_press`, `boom_lift`), run before any
//! file is read or any simulation starts, so that a bad `--out` or a file that would be overwritten
//! costs the user nothing.
//!
//! The rule, as `--help` states it: without `--out`, an example writes to its folder under
//! `target/` and replaces what its previous run left there (that folder is scratch space that the
//! README's commands regenerate); a folder given with `--out`, and a `--write-params` file, are
//! never overwritten without `--force`.

use std::fmt;
use std::path::Path;

/// What stops a model example: an error of the library, or one of the example's own (its
/// command line, its output folder and the files it writes itself, such as summary.json). The
/// library's [`lagrangian::Error`] has no variant for these: they are the application's concern.
#[derive(Debug)]
pub enum AppError {
    /// From the library: a bad parameter or parameter file, a failed run, a figure or CSV file
    /// that could not be written.
    Lagrangian(lagrangian::Error),
    /// The command line was refused before anything ran (results would be overwritten).
    CommandLine(String),
    /// A folder or file of the example's own could not be created or written.
    File {
        /// The path involved.
        path: String,
        /// The operating system's (or the JSON encoder's) message, and what to do.
        message: String,
    },
}

impl AppError {
    /// A failure to create or write `path`.
    pub fn file(path: &Path, e: impl fmt::Display) -> Self {
        AppError::File {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}

impl fmt::Display for AppError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AppError::Lagrangian(e) => write!(f, "{e}"),
            AppError::CommandLine(message) => write!(f, "command line: {message}"),
            AppError::File { path, message } => write!(f, "{path}: {message}"),
        }
    }
}

impl std::error::Error for AppError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            AppError::Lagrangian(e) => Some(e),
            _ => None,
        }
    }
}

impl From<lagrangian::Error> for AppError {
    fn from(e: lagrangian::Error) -> Self {
        AppError::Lagrangian(e)
    }
}

/// Writes `text` to `path`, a file of the example's own.
pub fn write_file(path: &Path, text: &str) -> Result<(), AppError> {
    std::fs::write(path, text).map_err(|e| AppError::file(path, e))
}

fn refused(message: String) -> AppError {
    AppError::CommandLine(message)
}

/// Creates `dir` if needed and writes (then removes) a probe file in it, so that an unusable
/// output folder is reported before the simulation instead of after it. Unless `replace`, refuses
/// a folder that already holds results: entries whose file name `is_result` accepts.
///
/// # Errors
/// [`AppError::File`] naming `dir` if it cannot be created or written;
/// [`AppError::CommandLine`] listing the results found if `dir` holds some and `replace` is
/// false.
pub fn prepare_out_dir(
    dir: &Path,
    replace: bool,
    is_result: fn(&str) -> bool,
) -> Result<(), AppError> {
    let io = |what: &str, e: std::io::Error| AppError::File {
        path: dir.display().to_string(),
        message: format!("{what} ({e}); choose another --out"),
    };
    std::fs::create_dir_all(dir).map_err(|e| io("cannot create the output folder", e))?;
    // A probe file is the only portable test: permission bits say nothing of ACLs, read-only
    // mounts or quotas.
    let probe = dir.join(format!(".write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| io("cannot write into the output folder", e))?;
    let _ = std::fs::remove_file(&probe);
    if replace {
        return Ok(());
    }
    let mut found: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| io("cannot list the output folder", e))?
        .filter_map(|entry| entry.ok()?.file_name().into_string().ok())
        .filter(|name| is_result(name))
        .collect();
    if found.is_empty() {
        return Ok(());
    }
    found.sort();
    let n = found.len();
    let mut list = found.into_iter().take(3).collect::<Vec<_>>().join(", ");
    if n > 3 {
        list.push_str(&format!(" and {} more", n - 3));
    }
    Err(refused(format!(
        "`--out {}` already holds results ({list}); nothing was run. Pass --force to overwrite \
         them, or choose another --out",
        dir.display()
    )))
}

/// Refuses to replace an existing `path` (the `--write-params` file) unless `replace`.
///
/// # Errors
/// [`AppError::CommandLine`] naming `path` if it exists and `replace` is false.
pub fn check_new_file(path: &Path, replace: bool) -> Result<(), AppError> {
    if !replace && path.exists() {
        return Err(refused(format!(
            "`--write-params {}`: the file exists; pass --force to overwrite it, or choose \
             another name",
            path.display()
        )));
    }
    Ok(())
}

/// The text after the option list in `--help`: the example's own paragraph, then the overwrite
/// rule that both examples share.
pub fn after_help(example: &str) -> String {
    format!(
        "{example}\n\n\
         Output: without --out, the results go to the example's folder under target/ and replace\n\
         the previous run's. A folder given with --out is created if missing and checked for\n\
         writing before anything is read or run; if it already holds results, or if the\n\
         --write-params file exists, the example refuses (exit status 1) unless --force is\n\
         given. A bad command line exits with status 2."
    )
}

/// Which integrator runs a scenario (`--solver`).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverChoice {
    /// Dopri5, and Rodas4 instead when Dopri5's stiffness test fires
    Auto,
    /// Dormand–Prince 5(4)
    Dopri5,
    /// Rosenbrock 4(3), L-stable, with the exact Jacobian of the equations of motion
    Rodas4,
}

/// Which input shaper shapes the drives' commands (`--shaper`); with one, the example also runs
/// the unshaped scenario and compares the two.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShaperChoice {
    /// No shaping: the paper's scenario only
    None,
    /// Zero vibration (Singer & Seering)
    Zv,
    /// Zero vibration and derivative (Singer & Seering)
    Zvd,
    /// Extra insensitive, 5 % tolerance (Singhose et al.)
    Ei,
}

impl ShaperChoice {
    /// The shaper family, `None` for no shaping.
    pub fn kind(self) -> Option<lagrangian::shaping::ShaperKind> {
        use lagrangian::shaping::{ShaperKind, DEFAULT_VIBRATION_TOLERANCE};
        match self {
            ShaperChoice::None => None,
            ShaperChoice::Zv => Some(ShaperKind::Zv),
            ShaperChoice::Zvd => Some(ShaperKind::Zvd),
            ShaperChoice::Ei => Some(ShaperKind::Ei {
                vibration_tolerance: DEFAULT_VIBRATION_TOLERANCE,
            }),
        }
    }
}
