#!/bin/sh
# The comparison with SymPy + SciPy in one go (docs/performance.md, "Against SymPy + SciPy"):
# the Rust run's CPU time (target/scipy-compare/rust.json), then the script with lambdify's two
# module choices and once without cse; each prints the errors of both runs and the ratio. The
# script installs its pinned Python packages into target/scipy-venv if they are missing, or
# skips with a message.
# Usage, from anywhere: bash benches/scipy/run.sh [RUST_ROUNDS] [PYTHON_ROUNDS] [NO_CSE_ROUNDS]
set -eu
cd "$(dirname "$0")/../.."
CARGO_BUILD_JOBS="${CARGO_BUILD_JOBS:-1}" cargo run --quiet --release -p lagrangian-benches --example scipy_rust_time -- "${1:-50}"
python3 benches/scipy/pile_press.py --rounds "${2:-5}" --modules numpy
python3 benches/scipy/pile_press.py --rounds "${2:-5}" --modules math
# Without cse=True: about ten times slower per run, so fewer rounds.
python3 benches/scipy/pile_press.py --rounds "${3:-3}" --modules numpy --no-cse
