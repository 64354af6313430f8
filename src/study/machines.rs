//! The studies of the two paper models (feature `io`): each case builds the model from a
//! parameter file plus the case's overrides, runs the paper's scenario with the model's own
//! runner, and returns a few scalars; and [`run_file`], a whole study from a TOML file.
//!
//! - Pile press ([`pile_press_case`]): the keys are those of the pile press's parameter file
//!   (`params.*`, `scenario.*`, see `models::pile_press::config`); the outputs are the dynamic
//!   coefficients `k` of the rope-fall force at the start and after the slewing brake and the
//!   force peaks, from [`PilePressRun::rope_coefficients`](crate::models::pile_press::PilePressRun::rope_coefficients).
//! - Boom lift ([`boom_lift_case`]): the keys are those of the boom lift's parameter file
//!   (`load.mass`, …), and one derived key, `scenario.flow_ramp_in` \[s\]: the paper's flow is a
//!   step to 0.0009 m³/s at t = 0 (no ramp-in parameter exists), so a ramp-in time τ > 0
//!   replaces its first breakpoint by a linear ramp from 0 at t = 0 to the same flow at t = τ
//!   (τ = 0 keeps the step); the outputs are the front wheels' vertical reaction (peak, static,
//!   their ratio, start-up amplitude) from [`scenario::run`].

use super::spec::{with_overrides, StudySpec};
use super::{output, Case, CaseError, Column, Progress, Runner, Shard, StudyResults};
use crate::models::boom_lift::{scenario, BoomLift, BoomLiftParams};
use crate::models::pile_press::config::{read_config, PilePressConfig};
use crate::models::pile_press::PilePress;
use crate::Error;
use std::path::{Path, PathBuf};

/// The derived boom-lift key: the ramp-in time of the flow \[s\].
pub const FLOW_RAMP_IN: &str = "scenario.flow_ramp_in";

/// The outputs of [`pile_press_case`].
pub fn pile_press_outputs() -> Vec<Column> {
    vec![
        Column::new("k_dyn_start", "-"),
        Column::new("k_dyn_slew_brake", "-"),
        Column::new("rope_force_max_start", "N"),
        Column::new("rope_force_max_slew_brake", "N"),
        Column::new("rope_force_mean_start", "N"),
    ]
}

/// One pile-press case: `base` with the case's values at its keys, the paper's scenario run by
/// [`PilePress::simulate`], the outputs of [`pile_press_outputs`].
///
/// # Errors
/// A [`CaseError`]: a bad override or parameter value, or the run's failure with the time it
/// reached.
pub fn pile_press_case(base: &PilePressConfig, case: &Case<'_>) -> Result<Vec<f64>, CaseError> {
    let c = with_overrides(base, case.pairs())?;
    c.params.validate()?;
    c.scenario.validate()?;
    let model = PilePress::new(c.params, c.scenario)?;
    let run = model.simulate().map_err(|f| {
        let end = f.partial.samples.last().map(|s| s.t);
        CaseError::from_failure(&f, end)
    })?;
    let [k0, k1] = run.rope_coefficients(&model)?;
    Ok(vec![k0.k, k1.k, k0.max, k1.max, k0.mean])
}

/// The outputs of [`boom_lift_case`].
pub fn boom_lift_outputs() -> Vec<Column> {
    vec![
        Column::new("front_fy_max", "N"),
        Column::new("front_fy_static", "N"),
        Column::new("front_fy_dynamic_factor", "-"),
        Column::new("front_fy_start_amplitude", "N"),
        Column::new("rear_fy_max", "N"),
    ]
}

/// One boom-lift case: `base` with the case's values at its keys (and [`FLOW_RAMP_IN`]), the
/// paper's lifting scenario run by [`scenario::run`] with its default options, the outputs of
/// [`boom_lift_outputs`].
///
/// # Errors
/// A [`CaseError`]: a bad override or parameter value (a ramp-in not within `[0, s)` of the
/// flow's next breakpoint `s`), or the run's failure with the time it reached.
pub fn boom_lift_case(base: &BoomLiftParams, case: &Case<'_>) -> Result<Vec<f64>, CaseError> {
    let mut p = with_overrides(base, case.pairs().filter(|(k, _)| *k != FLOW_RAMP_IN))?;
    if let Ok(tau) = case.value(FLOW_RAMP_IN) {
        p.scenario.flow = ramped_flow(&p.scenario.flow, tau)?;
    }
    let lift = BoomLift::new(p)?;
    let run = scenario::run(&lift, &scenario::RunOptions::default()).map_err(|f| {
        let end = f.partial.last().map(|s| s.t);
        CaseError::from_failure(&f, end)
    })?;
    let s = &run.summary;
    Ok(vec![
        s.front_fy_max,
        s.front_fy_static,
        s.front_fy_max / s.front_fy_static,
        s.front_fy_start_amplitude,
        s.rear_fy_max,
    ])
}

/// The flow breakpoints with the first one, `(t₀, q₀)`, replaced by a ramp from 0 at `t₀` to
/// `q₀` at `t₀ + τ`.
fn ramped_flow(flow: &[[f64; 2]], tau: f64) -> Result<Vec<[f64; 2]>, Error> {
    let Some(&[t0, q0]) = flow.first() else {
        return Err(Error::invalid_parameter(
            FLOW_RAMP_IN,
            tau,
            "a flow profile to ramp in",
        ));
    };
    let next = flow.get(1).map_or(f64::INFINITY, |p| p[0]);
    if !(tau.is_finite() && tau >= 0.0 && t0 + tau < next) {
        return Err(Error::invalid_parameter(
            FLOW_RAMP_IN,
            tau,
            format!("a ramp-in time ≥ 0 s ending before the flow's next breakpoint at {next} s"),
        ));
    }
    if tau == 0.0 {
        return Ok(flow.to_vec());
    }
    let mut out = vec![[t0, 0.0], [t0 + tau, q0]];
    out.extend_from_slice(&flow[1..]);
    Ok(out)
}

/// How [`run_file`] runs a study file.
#[derive(Debug, Clone)]
pub struct FileRun {
    /// Output folder.
    pub out: PathBuf,
    /// Threads (0: rayon's default).
    pub threads: usize,
    /// Progress display.
    pub progress: Progress,
    /// Run only this shard, writing `<name>.shard-K-of-N.csv`; `None`: the whole study.
    pub shard: Option<Shard>,
    /// Instead of running: merge the `N` shard files of the study in `out` into `<name>.csv`.
    pub merge: Option<usize>,
}

impl FileRun {
    /// The whole study into `out`, default threads, automatic progress.
    pub fn new(out: impl Into<PathBuf>) -> Self {
        Self {
            out: out.into(),
            threads: 0,
            progress: Progress::Auto,
            shard: None,
            merge: None,
        }
    }
}

/// What [`run_file`] did.
#[derive(Debug, Clone)]
pub struct FileReport {
    /// The study as read.
    pub spec: StudySpec,
    /// Its results (one shard's, or the whole study's).
    pub results: StudyResults,
    /// The files written.
    pub written: Vec<PathBuf>,
}

/// The file of shard `k` of `n` of study `name` in `dir`.
pub fn shard_file(dir: &Path, name: &str, shard: Shard) -> PathBuf {
    dir.join(format!(
        "{name}.shard-{}-of-{}.csv",
        shard.index(),
        shard.count()
    ))
}

/// The identity file beside a shard's results ([`shard_file`] with `.identity.json` for `.csv`).
pub fn identity_file(dir: &Path, name: &str, shard: Shard) -> PathBuf {
    shard_file(dir, name, shard).with_extension("identity.json")
}

/// What makes a study's results this study's, beyond the design and the columns that
/// [`output::read_csv`] checks row by row: the study file's text, the model's parameters as
/// resolved (the parameter file the study names, or the model's defaults, as TOML), and the
/// crate's version. Each shard writes it beside its results ([`identity_file`]); the merge
/// compares every shard's with its own and refuses any difference, naming it (a shard run with
/// another parameter file, an edited study file, another version of the crate).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StudyIdentity {
    /// The study's name.
    pub study: String,
    /// The version of `lagrangian` that ran it.
    pub crate_version: String,
    /// The study file's path as given (not compared: the same file may be reached by two paths).
    pub study_file: String,
    /// The study file's text.
    pub study_text: String,
    /// The model's base parameters as resolved, as TOML (the cases' values replace some of them).
    pub parameters: String,
}

impl StudyIdentity {
    /// The differences from `other` (empty if none), each naming what differs and both values;
    /// `this` and `that` name the two sides in the messages.
    pub fn differences(&self, other: &StudyIdentity, this: &str, that: &str) -> Vec<String> {
        let mut d = Vec::new();
        if self.study != other.study {
            d.push(format!(
                "study name `{}` in {this}, `{}` in {that}",
                self.study, other.study
            ));
        }
        if self.crate_version != other.crate_version {
            d.push(format!(
                "lagrangian version {} in {this}, {} in {that}",
                self.crate_version, other.crate_version
            ));
        }
        if self.study_text != other.study_text {
            let (a, b) = (self.study_text.lines(), other.study_text.lines());
            let line = a
                .clone()
                .zip(b.clone())
                .position(|(x, y)| x != y)
                .unwrap_or(a.clone().count().min(b.clone().count()));
            d.push(format!(
                "the study file's text ({} in {this}, {} in {that}) first differs at line {}: \
                 `{}` against `{}`",
                self.study_file,
                other.study_file,
                line + 1,
                a.clone().nth(line).unwrap_or("(end of file)"),
                b.clone().nth(line).unwrap_or("(end of file)")
            ));
        }
        if self.parameters != other.parameters {
            let leaves = |text: &str| {
                let mut out = Vec::new();
                if let Ok(t) = text.parse::<toml::Table>() {
                    flatten("", &toml::Value::Table(t), &mut out);
                }
                out
            };
            let (a, b) = (leaves(&self.parameters), leaves(&other.parameters));
            let find = |v: &[(String, String)], k: &str| {
                v.iter()
                    .find(|(key, _)| key == k)
                    .map_or("(absent)".to_string(), |(_, x)| x.clone())
            };
            let mut keys: Vec<&String> = a.iter().chain(&b).map(|(k, _)| k).collect();
            keys.sort();
            keys.dedup();
            let diff: Vec<String> = keys
                .into_iter()
                .filter(|k| find(&a, k) != find(&b, k))
                .map(|k| format!("{k} = {} in {this}, {} in {that}", find(&a, k), find(&b, k)))
                .collect();
            d.push(format!(
                "the model's base parameters differ ({}{}): the shard was run with another \
                 parameter file",
                diff.iter().take(5).cloned().collect::<Vec<_>>().join("; "),
                if diff.len() > 5 {
                    format!("; and {} more", diff.len() - 5)
                } else {
                    String::new()
                }
            ));
        }
        d
    }
}

/// Every leaf of a TOML value as `(dotted.key[i], value)`.
fn flatten(prefix: &str, v: &toml::Value, out: &mut Vec<(String, String)>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), x, out);
            }
        }
        leaf => out.push((prefix.to_string(), leaf.to_string())),
    }
}

/// The base of each case: a model's parameters as resolved from the study's parameter file.
enum Base {
    PilePress(PilePressConfig),
    BoomLift(BoomLiftParams),
}

impl Base {
    fn read(spec: &StudySpec, path: &Path) -> Result<Self, Error> {
        match (spec.model.as_str(), &spec.parameters) {
            ("pile_press", Some(p)) => Ok(Base::PilePress(read_config(p)?)),
            ("pile_press", None) => Ok(Base::PilePress(PilePressConfig::default())),
            ("boom_lift", Some(p)) => {
                let text = std::fs::read_to_string(p).map_err(|e| Error::ParameterFile {
                    location: p.display().to_string(),
                    message: format!("cannot read the parameter file: {e}"),
                })?;
                Ok(Base::BoomLift(BoomLiftParams::from_toml(
                    &text,
                    &p.display().to_string(),
                )?))
            }
            ("boom_lift", None) => Ok(Base::BoomLift(BoomLiftParams::jlg_660sj())),
            (other, _) => Err(Error::ParameterFile {
                location: path.display().to_string(),
                message: format!("model `{other}`: expected pile_press or boom_lift"),
            }),
        }
    }

    fn outputs(&self) -> Vec<Column> {
        match self {
            Base::PilePress(_) => pile_press_outputs(),
            Base::BoomLift(_) => boom_lift_outputs(),
        }
    }

    fn toml(&self) -> Result<String, Error> {
        let text = match self {
            Base::PilePress(c) => toml::to_string(c),
            Base::BoomLift(p) => toml::to_string(p),
        };
        text.map_err(|e| Error::OutputFile {
            path: "the study's identity".into(),
            message: format!("the base parameters do not serialise: {e}"),
        })
    }
}

fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    std::fs::write(path, text).map_err(|e| Error::OutputFile {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Runs (or merges) the study of a TOML file ([`StudySpec`]) for its model, and writes
/// `<name>.csv` (or one shard's file and its [`StudyIdentity`]), `<name>.schema.json`, with
/// feature `parquet` `<name>.parquet`, and with feature `plot` the figures of the file.
///
/// # Errors
/// The study file's and the model parameter file's errors; [`Error::ParameterFile`] for an unknown
/// model; [`Error::Study`] for a shard whose identity file is missing or differs from this
/// study's, and the merge's errors; [`Error::OutputFile`] for a file that cannot be written.
pub fn run_file(path: &Path, how: &FileRun) -> Result<FileReport, Error> {
    let spec = StudySpec::read(path)?;
    let base = Base::read(&spec, path)?;
    let outputs = base.outputs();
    let identity = StudyIdentity {
        study: spec.name.clone(),
        crate_version: env!("CARGO_PKG_VERSION").to_string(),
        study_file: path.display().to_string(),
        study_text: std::fs::read_to_string(path).map_err(|e| Error::ParameterFile {
            location: path.display().to_string(),
            message: format!("cannot read the study file: {e}"),
        })?,
        parameters: base.toml()?,
    };
    std::fs::create_dir_all(&how.out).map_err(|e| Error::OutputFile {
        path: how.out.display().to_string(),
        message: e.to_string(),
    })?;
    let mut written = Vec::new();
    let results = if let Some(n) = how.merge {
        let parts = (0..n)
            .map(|k| {
                let s = Shard::new(k, n)?;
                check_identity(&identity_file(&how.out, &spec.name, s), &identity, s)?;
                output::read_csv(
                    &shard_file(&how.out, &spec.name, s),
                    &spec.design,
                    &outputs,
                    s,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        super::merge(parts)?
    } else {
        let runner = Runner::new()
            .threads(how.threads)
            .progress(how.progress)
            .shard(how.shard.unwrap_or(Shard::ALL));
        match &base {
            Base::PilePress(b) => runner.run(&spec.design, &outputs, |c| pile_press_case(b, c))?,
            Base::BoomLift(b) => runner.run(&spec.design, &outputs, |c| boom_lift_case(b, c))?,
        }
    };
    let sampling = spec.design.sampling().to_string();
    if let (Some(s), None) = (how.shard, how.merge) {
        let f = shard_file(&how.out, &spec.name, s);
        output::write_csv(&results, &f)?;
        written.push(f);
        let id = identity_file(&how.out, &spec.name, s);
        let text = serde_json::to_string_pretty(&identity).map_err(|e| Error::OutputFile {
            path: id.display().to_string(),
            message: e.to_string(),
        })?;
        write_text(&id, &text)?;
        written.push(id);
        return Ok(FileReport {
            spec,
            results,
            written,
        });
    }
    let csv = how.out.join(format!("{}.csv", spec.name));
    output::write_csv(&results, &csv)?;
    written.push(csv);
    let schema = how.out.join(format!("{}.schema.json", spec.name));
    write_text(
        &schema,
        &output::schema_json(&results, &spec.name, &sampling),
    )?;
    written.push(schema);
    #[cfg(feature = "parquet")]
    {
        let pq = how.out.join(format!("{}.parquet", spec.name));
        output::write_parquet(&results, &pq)?;
        written.push(pq);
    }
    #[cfg(feature = "plot")]
    for fig in &spec.figures {
        let path = how.out.join(figure_file(&spec.name, fig));
        super::figure::draw(&results, fig, &path)?;
        written.push(path);
    }
    Ok(FileReport {
        spec,
        results,
        written,
    })
}

/// The file name of a figure of study `name`: its own, else `<name>_<output>_<kind>.svg`.
#[cfg(feature = "plot")]
fn figure_file(name: &str, fig: &super::spec::FigureSpec) -> String {
    fig.file
        .clone()
        .unwrap_or_else(|| format!("{name}_{}_{}.svg", fig.output, fig.kind))
}

/// The files [`run_file`] would write for `how` (the shard's two files, or the whole study's),
/// so that a caller can refuse to overwrite them.
///
/// # Errors
/// As [`StudySpec::read`].
pub fn files_to_write(path: &Path, how: &FileRun) -> Result<Vec<PathBuf>, Error> {
    let spec = StudySpec::read(path)?;
    if let (Some(s), None) = (how.shard, how.merge) {
        return Ok(vec![
            shard_file(&how.out, &spec.name, s),
            identity_file(&how.out, &spec.name, s),
        ]);
    }
    let mut f = vec![
        how.out.join(format!("{}.csv", spec.name)),
        how.out.join(format!("{}.schema.json", spec.name)),
    ];
    #[cfg(feature = "parquet")]
    f.push(how.out.join(format!("{}.parquet", spec.name)));
    #[cfg(feature = "plot")]
    f.extend(
        spec.figures
            .iter()
            .map(|fig| how.out.join(figure_file(&spec.name, fig))),
    );
    Ok(f)
}

/// Reads a shard's identity file and compares it with the merge's own.
fn check_identity(file: &Path, ours: &StudyIdentity, shard: Shard) -> Result<(), Error> {
    let bad = |message: String| Error::Study {
        location: format!("merge, shard {shard} ({})", file.display()),
        message,
    };
    let text = std::fs::read_to_string(file).map_err(|e| {
        bad(format!(
            "cannot read the shard's identity file ({e}): every shard writes one beside its \
             results; without it the shard cannot be shown to be of this study"
        ))
    })?;
    let theirs: StudyIdentity = serde_json::from_str(&text)
        .map_err(|e| bad(format!("the identity file is not one a shard writes: {e}")))?;
    let d = theirs.differences(ours, &format!("shard {shard}"), "this merge");
    if d.is_empty() {
        Ok(())
    } else {
        Err(bad(format!(
            "the shard is of another study: {}",
            d.join("; ")
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramped_flow_replaces_the_step() {
        let f = [[0.0, 9e-4], [12.0, 9e-4], [14.0, 0.0]];
        assert_eq!(ramped_flow(&f, 0.0).unwrap(), f.to_vec());
        assert_eq!(
            ramped_flow(&f, 1.5).unwrap(),
            vec![[0.0, 0.0], [1.5, 9e-4], [12.0, 9e-4], [14.0, 0.0]]
        );
        assert!(ramped_flow(&f, 12.0).is_err());
        assert!(ramped_flow(&f, -1.0).is_err());
    }
}
