//! Redraws the figures of the shipped parameter studies (docs/studies/*.toml) from their
//! committed results (docs/studies/*.csv), without running a case: the heat maps and line
//! charts that `pile_press_study` and `boom_lift_study` draw after their 400 runs each.
//!
//! ```text
//! cargo run --release --example study_figures -- [OUT_DIR]   (default target/figures)
//! ```
//!
//! `scripts/render_figures.sh` runs it, with the model examples, and renders every SVG to PNG
//! to be looked at (docs/testing.md).

#[cfg(not(all(
    feature = "models",
    feature = "parallel",
    feature = "io",
    feature = "plot"
)))]
fn main() {
    eprintln!(
        "the study_figures example needs the `models`, `parallel`, `io` and `plot` features \
         (all on by default)"
    );
    std::process::exit(2);
}

#[cfg(all(
    feature = "models",
    feature = "parallel",
    feature = "io",
    feature = "plot"
))]
fn main() {
    if let Err(e) = app::run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

#[cfg(all(
    feature = "models",
    feature = "parallel",
    feature = "io",
    feature = "plot"
))]
mod app {
    use lagrangian::study::machines::{boom_lift_outputs, pile_press_outputs};
    use lagrangian::study::output::read_csv;
    use lagrangian::study::spec::StudySpec;
    use lagrangian::study::{figure, Shard};
    use lagrangian::Error;
    use std::path::{Path, PathBuf};

    pub fn run() -> Result<(), Error> {
        let out = std::env::args()
            .nth(1)
            .map_or_else(|| PathBuf::from("target/figures"), PathBuf::from);
        std::fs::create_dir_all(&out).map_err(|e| Error::OutputFile {
            path: out.display().to_string(),
            message: e.to_string(),
        })?;
        let studies = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/studies");
        for name in ["pile_press", "boom_lift"] {
            let spec = StudySpec::read(&studies.join(format!("{name}.toml")))?;
            let outputs = match spec.model.as_str() {
                "pile_press" => pile_press_outputs(),
                _ => boom_lift_outputs(),
            };
            let results = read_csv(
                &studies.join(format!("{name}.csv")),
                &spec.design,
                &outputs,
                Shard::ALL,
            )?;
            for fig in &spec.figures {
                let file = fig
                    .file
                    .clone()
                    .unwrap_or_else(|| format!("{}_{}_{}.svg", spec.name, fig.output, fig.kind));
                let path = out.join(file);
                figure::draw(&results, fig, &path)?;
                println!("wrote {}", path.display());
            }
        }
        Ok(())
    }
}
