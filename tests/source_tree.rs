//! The source tree's import graph is one-directional: the machine models (`src/models/`) sit on
//! top of the core and use it; no core module uses them (docs/design.md, "The import graph").
//!
//! The check reads the code of every `src/**/*.rs` outside `src/models/` (comments and doc
//! comments are skipped: a doc example may show the models, as a user would write it) and fails
//! naming each file and line that names `crate::models`, `lagrangian::models` or
//! `super::models`, or a grouped `use crate::{…}` that lists `models`. A file compiled only with
//! the feature `models` (its `mod` line has a `#[cfg(…)]` that needs it, such as
//! `study::machines`, the studies of the papers' machines) is exempt: it is part of the models'
//! layer, not of the core.

use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`, recursively, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// A line's code: empty for a comment line, cut at a trailing `//` comment.
fn code(line: &str) -> &str {
    let t = line.trim_start();
    if t.starts_with("//") {
        return "";
    }
    // A `//` inside a string literal (a URL) cuts the line short: that can only hide a path
    // written after it on the same line, never report one that is not there.
    line.split("//").next().unwrap_or("")
}

/// The 1-based lines of `text` whose code reaches into the models, with the line.
fn uses_of_the_models(text: &str) -> Vec<(usize, String)> {
    const PATHS: [&str; 3] = ["crate::models", "lagrangian::models", "super::models"];
    let mut hits = Vec::new();
    // A grouped `use crate::{…};` can list `models::…` on a line of its own: the statement is
    // followed to its `;` and reported at its first line.
    let mut grouped: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        let c = code(line);
        if PATHS.iter().any(|p| c.contains(p)) {
            hits.push((i + 1, line.trim().to_string()));
            continue;
        }
        if grouped.is_none() {
            let t = c.trim_start();
            let t = t.strip_prefix("pub ").unwrap_or(t);
            if t.starts_with("use crate::{") || t.starts_with("use lagrangian::{") {
                grouped = Some((i + 1, String::new()));
            }
        }
        if let Some((first, body)) = &mut grouped {
            body.push_str(c);
            body.push(' ');
            if c.contains(';') {
                let lists_models = body
                    .split(|ch: char| !(ch.is_alphanumeric() || ch == '_'))
                    .any(|word| word == "models");
                if lists_models {
                    hits.push((*first, body.trim().to_string()));
                }
                grouped = None;
            }
        }
    }
    hits
}

/// The files that a `mod` line with a `#[cfg(…)]` needing the feature `models` brings in: the
/// file of `mod name;` in `dir/parent.rs` is `dir/name.rs` or `dir/name/mod.rs` (for a parent
/// `mod.rs` or `lib.rs`, in its own folder; else in the folder named after the parent).
fn gated_on_models(src: &Path, files: &[PathBuf]) -> Vec<PathBuf> {
    let mut gated = Vec::new();
    for parent in files {
        let text = std::fs::read_to_string(parent).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let stem = parent.file_stem().unwrap().to_str().unwrap();
        let folder = if stem == "mod" || (stem == "lib" && parent.parent() == Some(src)) {
            parent.parent().unwrap().to_path_buf()
        } else {
            parent.with_extension("")
        };
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim();
            let t = t.strip_prefix("pub ").unwrap_or(t);
            let Some(name) = t.strip_prefix("mod ").and_then(|r| r.strip_suffix(';')) else {
                continue;
            };
            let needs_models = lines[..i]
                .iter()
                .rev()
                .map(|l| l.trim())
                .take_while(|l| l.starts_with("#["))
                .any(|l| {
                    l.starts_with("#[cfg(")
                        && l.contains("feature = \"models\"")
                        && !l.contains("not(")
                });
            if needs_models {
                for candidate in [
                    folder.join(format!("{name}.rs")),
                    folder.join(name).join("mod.rs"),
                ] {
                    if candidate.exists() {
                        gated.push(candidate);
                    }
                }
            }
        }
    }
    gated
}

#[test]
fn no_core_module_uses_the_models() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let models = src.join("models");
    let files = rust_files(&src);
    let gated = gated_on_models(&src, &files);
    let mut found = Vec::new();
    let mut checked = 0;
    for file in files
        .iter()
        .filter(|f| !f.starts_with(&models) && !gated.contains(f))
    {
        checked += 1;
        let text = std::fs::read_to_string(file).unwrap();
        for (line, what) in uses_of_the_models(&text) {
            let name = file.strip_prefix(src.parent().unwrap()).unwrap();
            found.push(format!("{}:{line}: {what}", name.display()));
        }
    }
    // The walk saw the core (lib.rs, shaping.rs, profile.rs, the integrators, …), not nothing.
    assert!(
        checked > 20,
        "only {checked} core files found under {src:?}"
    );
    assert!(
        found.is_empty(),
        "core modules that use the models (move what they need below both, as \
         lagrangian::profile::Profile was, or gate the file on the feature `models`):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_exempt_files_are_the_models_layer_of_the_studies_only() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let files = rust_files(&src);
    let gated: Vec<String> = gated_on_models(&src, &files)
        .iter()
        .filter(|f| !f.starts_with(src.join("models")))
        .map(|f| f.strip_prefix(&src).unwrap().display().to_string())
        .collect();
    // A new exemption is a decision, to be made here on purpose (and said in docs/design.md).
    assert_eq!(gated, ["study/machines.rs"]);
}

#[test]
fn the_check_sees_the_ways_a_path_to_the_models_is_written() {
    let text = "\
//! use lagrangian::models::drives::Profile; (a doc example: skipped)
use crate::models::drives::{HydraulicMotor, Profile};
/// [`Brake`](crate::models::drives::Brake) (a doc link: skipped)
let p = lagrangian::models::drives::Profile::constant(1.0); // a path in code
let x = 1; // crate::models in a trailing comment: skipped
use crate::{
    error::Short,
    models::SimulationFailure,
};
use crate::{error::Short, Error}; // a grouped use without the models
use super::models::Basis;
";
    let lines: Vec<usize> = uses_of_the_models(text).iter().map(|h| h.0).collect();
    assert_eq!(lines, [2, 4, 6, 11]);
    assert!(uses_of_the_models("use crate::profile::Profile;\nmod models_note;\n").is_empty());
}
