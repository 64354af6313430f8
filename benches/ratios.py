#!/usr/bin/env python3
"""CPU time per call of the pile-press functions, and their ratios to the hand-derived closed
form, over interleaved rounds: the figures of README.md and docs/performance.md, as ranges.

Each function is called `n` times in a process of its own (`examples/jacobian_cost.rs` or
`examples/generic_cost.rs`, at the bench's state, after its check against the closed form) and its CPU time (user + system, from `getrusage` of the child) is
taken; the same process with `n = 0` (start-up, construction, the check against the closed
form) is subtracted. The rounds are interleaved — round 1 runs every function once, then
round 2, … — so that a change of the machine's load falls on every function alike, and each
ratio is formed within a round, then reported as the range over the rounds.

    cargo build --release --example jacobian_cost --example generic_cost
    python3 benches/ratios.py                  # 5 rounds, ~0.4 s of calls per function
    python3 benches/ratios.py --rounds 3 --seconds 1
    python3 benches/ratios.py --callgrind      # also instructions per call (valgrind)

Instructions (`--callgrind`) do not depend on the load: `(total(n=1000) − total(n=0))/1000`
from callgrind's "Collected" line, the same to within about 1 % for every run of the same
build (the start-up subtracted is not quite the same in every process). Each time and each
count is divided by the closed form's measured in the same binary: the closed form's own cost
moves with its inlining into the harness (1 135–1 136 instructions in `generic_cost`,
1 291–1 324 in `jacobian_cost`).
"""

import argparse
import os
import re
import resource
import statistics
import subprocess
import sys

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "target", "release", "examples")

# (function, what it is): functions of `examples/jacobian_cost.rs`, or of
# `examples/generic_cost.rs` where prefixed `generic_cost:`. The first is the reference of the
# first ratio column, the second that of the second.
FUNCTIONS = [
    ("closed_form_nalgebra_cholesky", "hand closed form, nalgebra's Cholesky"),
    ("closed_form_crate_solve", "hand closed form, the crate's solve"),
    ("accelerations_shipped", "PilePress::accelerations as shipped, t = 1 s (drives running)"),
    ("accelerations_shipped_t25", "PilePress::accelerations as shipped, t = 25 s (hoist braked)"),
    ("accelerations_shipped_t35", "PilePress::accelerations as shipped, t = 35 s (both braked)"),
    ("generalized_forces_t1", "PilePress::generalized_forces alone, t = 1 s"),
    ("generalized_forces_t25", "PilePress::generalized_forces alone, t = 25 s"),
    ("generalized_forces_t35", "PilePress::generalized_forces alone, t = 35 s"),
    ("accelerations_kinematics_energies", "paper's energies, kinematics path"),
    ("accelerations_generic_energies", "paper's energies, generic path (T differentiates the positions)"),
    ("generic_cost:closed_form", "hand closed form, nalgebra's Cholesky, in generic_cost's binary"),
    ("generic_cost:velocities_new", "paper's energies, generic path, T typed from the speeds (one `KineticJet` pass)"),
    ("generic_cost:velocities_old", "the same T by num-dual's three passes over T (the route before)"),
]


def command(function, n):
    binary, _, name = function.rpartition(":")
    return [os.path.join(EXAMPLES, binary or "jacobian_cost"), name, str(n)]


def cpu_of(function, n):
    """CPU seconds (user + system) of one `jacobian_cost function n` process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(command(function, n), check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def per_call(function, n):
    """CPU seconds per call: the run with n calls minus the run with none."""
    return (cpu_of(function, n) - cpu_of(function, 0)) / n


def instructions(function):
    def collected(n):
        out = subprocess.run(
            ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null"] + command(function, n),
            check=True, capture_output=True, text=True,
        ).stderr
        return int(re.search(r"Collected : (\d+)", out).group(1))
    return (collected(1000) - collected(0)) / 1000


def span(values, fmt):
    lo, hi = min(values), max(values)
    return fmt.format(lo) if fmt.format(lo) == fmt.format(hi) else (fmt.format(lo) + "–" + fmt.format(hi))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=0.4, help="CPU time of calls per function and round")
    ap.add_argument("--callgrind", action="store_true", help="also count instructions per call")
    ap.add_argument("--only", nargs="*", help="a subset of the functions (the two references are always run)")
    args = ap.parse_args()
    for binary in ("jacobian_cost", "generic_cost"):
        if not os.path.exists(os.path.join(EXAMPLES, binary)):
            sys.exit("build them first: cargo build --release --example jacobian_cost --example generic_cost")
    functions = [f for f in FUNCTIONS if not args.only or f[0] in args.only or f is FUNCTIONS[0] or f is FUNCTIONS[1]]
    # A function of generic_cost is measured against the closed form in its own binary.
    if any(f[0].startswith("generic_cost:") for f in functions) and not any(f[0] == "generic_cost:closed_form" for f in functions):
        functions.append(next(f for f in FUNCTIONS if f[0] == "generic_cost:closed_form"))

    # Calls per run: about `seconds` of CPU each, from a short calibration run.
    counts = {}
    for name, _ in functions:
        estimate = max(per_call(name, 20_000), 1e-9)
        counts[name] = max(10_000, int(args.seconds / estimate))

    times = {name: [] for name, _ in functions}
    for r in range(args.rounds):
        for name, _ in functions:
            times[name].append(per_call(name, counts[name]))
        print(f"round {r + 1}/{args.rounds} done", file=sys.stderr)

    ref1, ref2 = functions[0][0], functions[1][0]
    load = os.getloadavg()
    print(f"CPU time per call, {args.rounds} interleaved rounds (load average at the end "
          f"{load[0]:.2f}, {load[1]:.2f}, {load[2]:.2f}; {os.cpu_count()} CPUs)")
    print()
    head = ("| function | what | CPU time per call [ns] (median; range) "
            "| / hand closed form, nalgebra Cholesky (same binary) | / hand closed form, crate solve |")
    if args.callgrind:
        head += " instructions per call | / closed form (nalgebra, same binary), instructions |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    # The cost of a small function moves with how it is inlined into its harness, so each one is
    # divided by the closed form measured in the same binary, in time and in instructions. The
    # crate's solve is only in jacobian_cost: that column is across binaries for generic_cost.
    same_binary_reference = {name: ("generic_cost:closed_form" if name.startswith("generic_cost:") else ref1)
                             for name, _ in functions}
    counted = {name for name, _ in functions} | set(same_binary_reference.values())
    instr = {name: instructions(name) for name in counted} if args.callgrind else {}
    for name, what in functions:
        ns = [x * 1e9 for x in times[name]]
        r1 = [a / b for a, b in zip(times[name], times[same_binary_reference[name]])]
        r2 = [a / b for a, b in zip(times[name], times[ref2])]
        row = (f"| `{name}` | {what} | {statistics.median(ns):.0f} ({span(ns, '{:.0f}')}) "
               f"| {span(r1, '{:.2f}')}× | {span(r2, '{:.2f}')}× |")
        if args.callgrind:
            row += f" {instr[name]:.0f} | {instr[name] / instr[same_binary_reference[name]]:.2f}× |"
        print(row)


if __name__ == "__main__":
    main()
