#!/bin/sh
# The comparison with SymPy + SciPy in one go (docs/performance.md, "Against SymPy + SciPy"):
# the Rust run's CPU time (target/scipy-compare/rust.json), then the script with lambdify's two
# module choices and once without cse; each prints the errors of both runs and the ratio. The
# script installs its pinned Python packages into target/scipy-venv if they are missing, or
# skips with a message. About three minutes on one core: a SciPy run of the shipped scenario
# takes seconds (about a minute without cse).
# Usage, from anywhere: bash benches/scipy/run.sh [RUST_ROUNDS] [PYTHON_ROUNDS] [NO_CSE_ROUNDS]
set -eu
cd "$(dirname "$0")/../.."
uptime
CARGO_BUILD_JOBS="${CARGO_BUILD_JOBS:-1}" cargo run --quiet --release -p lagrangian-benches --example scipy_rust_time -- "${1:-20}"
uptime
python3 benches/scipy/pile_press.py --rounds "${2:-3}" --modules numpy
uptime
python3 benches/scipy/pile_press.py --rounds "${2:-3}" --modules math
uptime
# Without cse=True: about ten times slower per run, so fewer rounds.
python3 benches/scipy/pile_press.py --rounds "${3:-1}" --modules numpy --no-cse
uptime
