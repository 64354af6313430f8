#!/usr/bin/env python3
"""Fit the growth exponent of `accelerations` against N from criterion's saved medians.

Run after `cargo bench -p lagrangian-benches --bench accelerations`:  python3 benches/scaling_fit.py
Prints the median of every path at every N, the ratio to the closed form, the local exponent
log2(t(2N) / t(N)) between successive chains, and per path the least-squares slope of log(time)
against log(N) over every N >= 4 that path has results for (N = 4, 8, 16, 32 when the bench ran
in full); the N used are printed with each slope, so a missing chain cannot go unnoticed.
"""
import json
import math
import pathlib
import sys

root = pathlib.Path(__file__).resolve().parent.parent / "target" / "criterion" / "chain_accelerations"
if not root.is_dir():
    sys.exit(f"no criterion results under {root}: run `cargo bench -p lagrangian-benches --bench accelerations` first")

paths = ["generic_ad", "kinematics_ad", "bodies_ad", "closed_form"]
medians = {}
for path in paths:
    if not (root / path).is_dir():
        continue
    for d in sorted((root / path).iterdir()):
        est = d / "new" / "estimates.json"
        if est.is_file():
            medians[(path, int(d.name))] = json.loads(est.read_text())["median"]["point_estimate"]

ns = sorted({n for (_, n) in medians})
print("N    " + "".join(f"{p:>16}" for p in paths)
      + "   generic/closed  kinematics/closed  bodies/closed")
for n in ns:
    row = [medians.get((p, n), float("nan")) for p in paths]
    closed = row[3]
    print(f"{n:<4} " + "".join(f"{v:13.1f} ns" for v in row)
          + f"   {row[0] / closed:13.1f}x  {row[1] / closed:16.1f}x  {row[2] / closed:12.1f}x")


def slope(xs, ys):
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)


# N = 2 is dominated by fixed costs (checks, the Cholesky set-up), not by the growth in N.
FIT_MIN_N = 4

print()
print("local exponent log2(t(2N)/t(N)):")
for p in paths:
    steps = [
        f"{n}->{2 * n}: {math.log2(medians[(p, 2 * n)] / medians[(p, n)]):.2f}"
        for n in ns
        if (p, n) in medians and (p, 2 * n) in medians
    ]
    print(f"  {p:>14}: " + ", ".join(steps))

print()
for p in paths:
    fit_ns = [n for n in ns if n >= FIT_MIN_N and (p, n) in medians]
    missing = [n for n in ns if n >= FIT_MIN_N and (p, n) not in medians]
    note = f"; no result for N = {missing}" if missing else ""
    if len(fit_ns) >= 2:
        ys = [medians[(p, n)] for n in fit_ns]
        used = ", ".join(str(n) for n in fit_ns)
        print(f"growth exponent {p:>14}: N^{slope(fit_ns, ys):.2f}  (fit over N = {used}{note})")
    else:
        print(f"growth exponent {p:>14}: not fitted, fewer than two N >= {FIT_MIN_N}{note}")
