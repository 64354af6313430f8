//! A study as a TOML file (feature `io`), and parameter overrides by key.
//!
//! ```toml
//! name = "pile_press_ramp_brake"      # names the result files
//! model = "pile_press"                # pile_press | boom_lift (see study::machines)
//! parameters = "my_crane.toml"        # optional: the model's parameter file (relative to
//!                                     # this file), else the model's defaults
//! sampling = "grid"                   # grid | list | latin_hypercube | monte_carlo
//! # seed = 1 and cases = 200 for latin_hypercube / monte_carlo; rows = [[…], …] for list
//!
//! [[parameter]]
//! key = "scenario.hoist_ramp"         # a key of the model's parameter file
//! unit = "s"
//! from = 0.05                         # grid: from/to/count or values = […];
//! to = 2.0                            # sampled: from/to is the range
//! count = 20
//!
//! [[figure]]                          # optional, feature `plot`
//! kind = "heat_map"                   # heat_map | lines
//! output = "k_dyn_slew_brake"
//! x = "params.slew_brake_torque"
//! y = "scenario.hoist_ramp"
//! ```

use super::{Axis, Column, Design, Range};
use crate::Error;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `base` with the numbers at the given keys replaced: each key is a dotted path of the value's
/// TOML form (`scenario.hoist_ramp`, `load.mass`, `cylinder.base_pin[1]` for an array element),
/// and the value there must already be a number. The result is deserialised again, so a value
/// that the type's own checks refuse is refused here too.
///
/// ```
/// use lagrangian::models::pile_press::config::PilePressConfig;
/// use lagrangian::study::spec::with_overrides;
/// let c = with_overrides(&PilePressConfig::default(), [("params.m4", 5000.0), ("scenario.hoist_ramp", 0.5)])?;
/// assert_eq!((c.params.m4, c.scenario.hoist_ramp), (5000.0, 0.5));
/// let e = with_overrides(&c, [("params.m44", 1.0)]).unwrap_err();
/// assert!(e.to_string().contains("m44"));
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// [`Error::ParameterFile`] naming the key for a path that does not exist, a value there that is not a
/// number, or a type that does not serialise to a table.
pub fn with_overrides<'a, T, I>(base: &T, overrides: I) -> Result<T, Error>
where
    T: Serialize + DeserializeOwned,
    I: IntoIterator<Item = (&'a str, f64)>,
{
    let bad = |key: &str, message: String| Error::ParameterFile {
        location: format!("override `{key}`"),
        message,
    };
    let mut root = toml::Value::try_from(base).map_err(|e| bad("", e.to_string()))?;
    for (key, v) in overrides {
        let mut node = &mut root;
        for part in key.split('.') {
            let (name, index) = match part.split_once('[') {
                Some((n, rest)) => {
                    let i = rest
                        .strip_suffix(']')
                        .and_then(|s| s.parse::<usize>().ok())
                        .ok_or_else(|| bad(key, format!("`{part}` is not name[index]")))?;
                    (n, Some(i))
                }
                None => (part, None),
            };
            let table = node
                .as_table_mut()
                .ok_or_else(|| bad(key, format!("`{name}` is below a value, not a table")))?;
            let keys: Vec<String> = table.keys().cloned().collect();
            node = table.get_mut(name).ok_or_else(|| {
                bad(
                    key,
                    format!(
                        "there is no key `{name}` here; the keys are {}",
                        keys.join(", ")
                    ),
                )
            })?;
            if let Some(i) = index {
                let arr = node
                    .as_array_mut()
                    .ok_or_else(|| bad(key, format!("`{name}` is not an array")))?;
                let n = arr.len();
                node = arr
                    .get_mut(i)
                    .ok_or_else(|| bad(key, format!("`{name}` has {n} elements, not {}", i + 1)))?;
            }
        }
        match node {
            toml::Value::Float(x) => *x = v,
            toml::Value::Integer(x) if v.fract() == 0.0 && v.abs() < 9.0e15 => *x = v as i64,
            other => {
                return Err(bad(
                    key,
                    format!(
                        "the value there is {} `{other}`, not a number that {v} could replace",
                        other.type_str()
                    ),
                ))
            }
        }
    }
    T::deserialize(root).map_err(|e| Error::ParameterFile {
        location: "overrides".into(),
        message: e.to_string(),
    })
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileParameter {
    key: String,
    #[serde(default = "dash")]
    unit: String,
    from: Option<f64>,
    to: Option<f64>,
    count: Option<usize>,
    values: Option<Vec<f64>>,
}

fn dash() -> String {
    "-".into()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: String,
    model: String,
    parameters: Option<PathBuf>,
    #[serde(default = "grid")]
    sampling: String,
    seed: Option<u64>,
    cases: Option<usize>,
    rows: Option<Vec<Vec<f64>>>,
    #[serde(default)]
    parameter: Vec<FileParameter>,
    #[serde(default)]
    figure: Vec<FigureSpec>,
}

fn grid() -> String {
    "grid".into()
}

/// A figure of a study's results (drawn by [`figure`](super::figure), feature `plot`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigureSpec {
    /// `heat_map` (the output coloured over the grid of `x` and `y`) or `lines` (the output
    /// against `x`, one line for each value of `y`).
    pub kind: String,
    /// The output drawn.
    pub output: String,
    /// The parameter on the horizontal axis.
    pub x: String,
    /// The parameter on the vertical axis (`heat_map`) or of the lines (`lines`).
    pub y: String,
    /// The file name in the output folder (default `<study>_<output>_<kind>.svg`).
    pub file: Option<String>,
    /// The title (default: the output against the two parameters).
    pub title: Option<String>,
}

/// A study read from a TOML file.
#[derive(Debug, Clone)]
pub struct StudySpec {
    /// The study's name (the result files' stem).
    pub name: String,
    /// The model (`pile_press` or `boom_lift`).
    pub model: String,
    /// The model's parameter file, resolved against the study file's folder.
    pub parameters: Option<PathBuf>,
    /// The cases.
    pub design: Design,
    /// The figures to draw.
    pub figures: Vec<FigureSpec>,
}

impl StudySpec {
    /// Parses a study file's text; `location` names it in errors and `dir` is the folder a
    /// relative `parameters` path is taken from.
    ///
    /// # Errors
    /// [`Error::ParameterFile`] for a syntax error, an unknown key, a missing or inconsistent setting
    /// (a grid parameter without `values` or `from`/`to`/`count`, a random sampling without
    /// `seed` and `cases`), a name unfit for a file name; the design's own errors.
    pub fn parse(text: &str, location: &str, dir: &Path) -> Result<Self, Error> {
        let bad = |message: String| Error::ParameterFile {
            location: location.to_string(),
            message,
        };
        let f: File = toml::from_str(text).map_err(|e| bad(e.to_string()))?;
        if f.name.is_empty()
            || !f
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(bad(format!(
                "name `{}`: the result files are named after it; use letters, digits, _ and -",
                f.name
            )));
        }
        let random = matches!(f.sampling.as_str(), "latin_hypercube" | "monte_carlo");
        if !random && (f.seed.is_some() || f.cases.is_some()) {
            return Err(bad(format!(
                "`seed` and `cases` are for latin_hypercube and monte_carlo, not sampling = \"{}\"",
                f.sampling
            )));
        }
        if f.sampling != "list" && f.rows.is_some() {
            return Err(bad(format!(
                "`rows` is for sampling = \"list\", not \"{}\"",
                f.sampling
            )));
        }
        let column = |p: &FileParameter| Column::new(p.key.clone(), p.unit.clone());
        let range = |p: &FileParameter| match (p.from, p.to) {
            (Some(a), Some(b)) => Ok(Range::new(column(p), a, b)),
            _ => Err(bad(format!(
                "parameter `{}`: a sampled parameter needs `from` and `to`",
                p.key
            ))),
        };
        let seeded = |what: &str| match (f.seed, f.cases) {
            (Some(s), Some(n)) => Ok((s, n)),
            _ => Err(bad(format!(
                "sampling = \"{what}\" needs `seed` and `cases`"
            ))),
        };
        let design = match f.sampling.as_str() {
            "grid" => {
                let axes = f
                    .parameter
                    .iter()
                    .map(|p| match (&p.values, p.from, p.to, p.count) {
                        (Some(v), None, None, None) => Ok(Axis::new(column(p), v.clone())),
                        (None, Some(a), Some(b), Some(n)) => Axis::linspace(column(p), a, b, n),
                        _ => Err(bad(format!(
                            "parameter `{}`: a grid axis needs either `values` or `from`, `to` \
                             and `count`",
                            p.key
                        ))),
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                Design::grid(axes)?
            }
            "list" => {
                let rows = f
                    .rows
                    .as_ref()
                    .ok_or_else(|| bad("sampling = \"list\" needs `rows = [[…], …]`".into()))?;
                Design::list(f.parameter.iter().map(column).collect(), rows)?
            }
            "latin_hypercube" => {
                let (s, n) = seeded("latin_hypercube")?;
                let r = f.parameter.iter().map(range).collect::<Result<_, _>>()?;
                Design::latin_hypercube(r, n, s)?
            }
            "monte_carlo" => {
                let (s, n) = seeded("monte_carlo")?;
                let r = f.parameter.iter().map(range).collect::<Result<_, _>>()?;
                Design::monte_carlo(r, n, s)?
            }
            other => {
                return Err(bad(format!(
                    "sampling `{other}`: expected grid, list, latin_hypercube or monte_carlo"
                )))
            }
        };
        Ok(Self {
            name: f.name,
            model: f.model,
            parameters: f.parameters.map(|p| dir.join(p)),
            design,
            figures: f.figure,
        })
    }

    /// Reads a study file.
    ///
    /// # Errors
    /// [`Error::ParameterFile`] if it cannot be read; otherwise as [`parse`](Self::parse).
    pub fn read(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::ParameterFile {
            location: path.display().to_string(),
            message: format!("cannot read the study file: {e}"),
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::parse(&text, &path.display().to_string(), dir)
    }
}
