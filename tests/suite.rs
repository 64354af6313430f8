//! The integration tests, one binary: each file of `tests/` is a module of it, so that the crate's
//! models are compiled and linked once for all of them rather than once per file (35 binaries
//! took most of `cargo test`'s build). Two files stay binaries of their own (`Cargo.toml`'s
//! `[[test]]` list): `integrate_alloc` and `no_alloc_dynamics` count allocations with a
//! `#[global_allocator]`, which would count every other test's too.
//!
//! Run one file's tests by its module path: `cargo test --test suite pile_press::` (a filter
//! matches the start of a test's path). `suite_lists_every_test_file` fails when a file of
//! `tests/` is neither a module here nor a `[[test]]` of its own, so that no file goes unrun.

// Each file keeps its own `mod common;` and `#[path = "support/…"] mod …;` lines, as it had as a
// binary of its own, so a shared helper is compiled once per file that uses it: a few small
// modules, against rewriting every file's imports.
#![allow(clippy::duplicate_mod)]

#[path = "bodies.rs"]
mod bodies;
#[cfg(feature = "models")]
#[path = "boom_lift.rs"]
mod boom_lift;
#[cfg(feature = "models")]
#[path = "boom_lift_geometry.rs"]
mod boom_lift_geometry;
#[cfg(feature = "models")]
#[path = "boom_lift_held_out.rs"]
mod boom_lift_held_out;
#[cfg(feature = "models")]
#[path = "boom_lift_hydraulic.rs"]
mod boom_lift_hydraulic;
#[cfg(feature = "models")]
#[path = "boom_lift_prescribed.rs"]
mod boom_lift_prescribed;
#[path = "closed_form.rs"]
mod closed_form;
#[path = "constraints.rs"]
mod constraints;
#[path = "constraints_sympy.rs"]
mod constraints_sympy;
#[cfg(feature = "models")]
#[path = "drives.rs"]
mod drives;
#[path = "energy_books.rs"]
mod energy_books;
#[path = "finite_difference.rs"]
mod finite_difference;
#[cfg(feature = "models")]
#[path = "functions.rs"]
mod functions;
#[cfg(feature = "models")]
#[path = "fuzz.rs"]
mod fuzz;
#[path = "generic_route.rs"]
mod generic_route;
#[path = "hostile_inputs.rs"]
mod hostile_inputs;
#[path = "integrate_basic.rs"]
mod integrate_basic;
#[path = "integrate_convergence.rs"]
mod integrate_convergence;
#[path = "integrate_dop853.rs"]
mod integrate_dop853;
#[path = "integrate_events.rs"]
mod integrate_events;
#[path = "integrate_failures.rs"]
mod integrate_failures;
#[path = "integrate_lagrangian_route.rs"]
mod integrate_lagrangian_route;
#[path = "integrate_orbits.rs"]
mod integrate_orbits;
#[path = "integrate_stiff.rs"]
mod integrate_stiff;
#[cfg(feature = "models")]
#[path = "integrate_stiff_lagrangian.rs"]
mod integrate_stiff_lagrangian;
#[path = "integrate_stiffness.rs"]
mod integrate_stiffness;
#[path = "kinematics.rs"]
mod kinematics;
#[cfg(feature = "models")]
#[path = "linear.rs"]
mod linear;
#[cfg(feature = "models")]
#[path = "models_properties.rs"]
mod models_properties;
#[path = "modes.rs"]
mod modes;
#[cfg(feature = "models")]
#[path = "mutants.rs"]
mod mutants;
#[cfg(feature = "models")]
#[path = "pile_press.rs"]
mod pile_press;
#[path = "pile_press_closed_form.rs"]
mod pile_press_closed_form;
#[cfg(feature = "models")]
#[path = "pile_press_docs.rs"]
mod pile_press_docs;
#[cfg(feature = "models")]
#[path = "pile_press_held_out.rs"]
mod pile_press_held_out;
#[cfg(feature = "models")]
#[path = "pile_press_rigid.rs"]
mod pile_press_rigid;
// The SciPy comparison's case file is JSON (serde_json comes with `io`); it is the shipped
// pile-press scenario's (`models`).
#[cfg(all(feature = "io", feature = "models"))]
#[path = "pile_press_scipy_case.rs"]
mod pile_press_scipy_case;
#[path = "properties.rs"]
mod properties;
#[cfg(feature = "models")]
#[path = "reliability.rs"]
mod reliability;
#[cfg(feature = "models")]
#[path = "reliability_third.rs"]
mod reliability_third;
#[cfg(feature = "models")]
#[path = "response_peaks.rs"]
mod response_peaks;
#[cfg(feature = "models")]
#[path = "sensitivity_equations.rs"]
mod sensitivity_equations;
#[cfg(feature = "models")]
#[path = "sensitivity_runs.rs"]
mod sensitivity_runs;
#[path = "shaping.rs"]
mod shaping;
#[cfg(feature = "models")]
#[path = "shaping_models.rs"]
mod shaping_models;
#[path = "source_tree.rs"]
mod source_tree;

/// Every `tests/*.rs` is a module of this suite or a `[[test]]` target of its own.
#[test]
fn suite_lists_every_test_file() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let suite = std::fs::read_to_string(root.join("tests/suite.rs")).unwrap();
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(root.join("tests")).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let Some(stem) = name.strip_suffix(".rs") else {
            continue;
        };
        let module = format!("#[path = \"{name}\"]\nmod {stem};");
        let target = format!("path = \"tests/{name}\"");
        if stem != "suite" && !suite.contains(&module) && !manifest.contains(&target) {
            missing.push(name);
        }
    }
    assert!(
        missing.is_empty(),
        "tests/{missing:?}: not a module of tests/suite.rs nor a [[test]] of Cargo.toml, so never run"
    );
}
