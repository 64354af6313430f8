#!/usr/bin/env python3
"""The 45 s pile-press run of tests/support/pile_press_scipy_case.json as a SymPy + SciPy user writes it.

The case is the shipped scenario of the crate (``PilePress::new(PilePressParams::zyj860b(),
Scenario::paper())``) written out as numbers. The equations of motion are derived with SymPy
from the paper's energies (T eq. (15) with the positions eqs. (2)-(10), U eq. (19), Rayleigh's
Phi eq. (17)) by plain differentiation and turned into one numeric function by
``lambdify(..., cse=True)``; the generalized forces, the drive laws of the case (two hydraulic
motors ``M_r*tanh(c*(w_ref(t) - w)/M_r)`` with ``w_ref`` by ``numpy.interp``, two brakes engaged
by a smoothstep, the slewing bearing's regularized Coulomb friction), are written in NumPy in the
right-hand side. It is integrated with ``scipy.integrate.solve_ivp(method="RK45")`` at the case's
tolerances, one ``solve_ivp`` call per segment between the breakpoints (every ``w_ref`` point and
every brake's engagement start and end; the Rust side makes the same times stop times), each
call recording its segment's midpoint (``t_eval``, the dense output) and end. Only the solve is
timed (``time.process_time``, several rounds, the median); the derivation is timed and printed
separately. ``--modules`` chooses lambdify's modules: ``numpy`` (its default) or ``math``
(``["math", "numpy"]``, faster on scalars; the drive laws' tanh then comes from ``math`` too);
``--no-cse`` lambdifies without common-subexpression elimination.

If the Rust side's figures exist (``target/scipy-compare/rust.json``, written by
``cargo run --release -p lagrangian-benches --example scipy_rust_time``), the script compares the
two: the errors of both runs against the Rust reference run (Dopri5 at rtol = atol = 1e-12) at
the sample times, and the ratio of the CPU times. ``bash benches/scipy/run.sh`` runs both.

Dependencies: when sympy, scipy or numpy cannot be imported, the script creates a venv under
target/scipy-venv, installs the pinned versions below into it and runs itself again there; when
that fails (no network, no venv module), it prints why and exits 0, skipped.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
VENV = os.path.join(ROOT, "target", "scipy-venv")
PINNED = ["numpy==2.4.6", "scipy==1.17.1", "sympy==1.14.0", "mpmath==1.3.0"]


def skip(why):
    print(f"pile_press.py: skipped: {why}")
    sys.exit(0)


def ensure_dependencies():
    """Imports numpy, scipy and sympy, or re-runs this script in a venv that has them."""
    try:
        import numpy  # noqa: F401
        import scipy  # noqa: F401
        import sympy  # noqa: F401
        return
    except ImportError as e:
        missing = e.name
    if os.environ.get("LAGRANGIAN_SCIPY_VENV") == "1":
        skip(f"{missing} is still missing inside {VENV}")
    python = os.path.join(VENV, "bin", "python")
    try:
        if not os.path.exists(python):
            print(f"pile_press.py: {missing} is missing; creating {VENV}", flush=True)
            subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
        subprocess.run(
            [python, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", *PINNED],
            check=True,
        )
    except (OSError, subprocess.CalledProcessError) as e:
        skip(f"could not install {' '.join(PINNED)} into {VENV} ({e})")
    env = dict(os.environ, LAGRANGIAN_SCIPY_VENV="1")
    sys.exit(subprocess.run([python, *sys.argv], env=env).returncode)


def derive(p, modules, cse=True):
    """M(q) and F(q, q') = -(h + dPhi/dq' + dU/dq) of M q'' + h + dPhi/dq' + dU/dq = Q, by SymPy.

    ``modules`` is lambdify's: ``"numpy"`` (its default with NumPy installed) or
    ``["math", "numpy"]`` (the scalar functions from ``math``, the matrices from NumPy; about three
    times faster on scalar arguments). ``cse=False`` leaves the common subexpressions in
    (about ten times slower with ``"numpy"``): what a script that forgets ``cse=True`` pays.
    """
    import sympy as sp

    q = sp.symbols("q1:7")
    qd = sp.symbols("qd1:7")
    P = {name: sp.Float(value) for name, value in p.items()}
    # The paper's positions, eqs. (2)-(10), with X0 = 0, alpha = 0, H = 0 (constants that do not
    # enter the equations): boom (2), counterweight (3), pile (4).
    psi = q[5]
    f = P["f_q"] - q[1]
    radial = sp.sin(q[2]) * sp.cos(q[3]) * f + P["l"]
    r2 = sp.Matrix([sp.cos(psi) * P["l2"], sp.sin(psi) * P["l2"]])
    r3 = sp.Matrix([-sp.cos(psi) * P["l3"], -sp.sin(psi) * P["l3"]])
    r4 = sp.Matrix(
        [
            radial * sp.cos(psi) - f * sp.sin(q[3]) * sp.sin(psi),
            radial * sp.sin(psi) + f * sp.sin(q[3]) * sp.cos(psi),
            -f * sp.cos(q[2]) * sp.cos(q[3]),
        ]
    )
    qv, qdv = sp.Matrix(q), sp.Matrix(qd)

    def speed2(r):
        v = r.jacobian(qv) * qdv
        return (v.T * v)[0]

    # T eq. (15).
    T = (
        P["theta1"] * qd[0] ** 2
        + P["m2"] * speed2(r2)
        + P["m3"] * speed2(r3)
        + P["m4"] * speed2(r4)
        + P["theta5"] * qd[4] ** 2
        + P["theta21"] * qd[5] ** 2
    ) / 2
    # U eq. (19): the rope falls (with the static stretch), the slewing drive's twist, gravity.
    dl = (q[0] * P["r"] - q[1]) * P["a"] + P["m4"] * P["g"] / (P["a"] * P["s1"])
    dphi = q[4] - q[5] * P["i2"]
    U = P["s1"] * dl**2 / 2 + P["s2"] * dphi**2 / 2 - f * sp.cos(q[2]) * sp.cos(q[3]) * P["m4"] * P["g"]
    # Phi eq. (17): the rope damping.
    Phi = P["a"] ** 2 * P["k"] * (qd[0] * P["r"] - qd[1]) ** 2 / 2

    # Lagrange's equations: d/dt dT/dq' - dT/dq + dPhi/dq' + dU/dq = Q, with
    # d/dt dT/dq' = (d2T/dq'dq) q' + (d2T/dq'dq') q''.
    dT_dqd = sp.Matrix([sp.diff(T, v) for v in qd])
    M = dT_dqd.jacobian(qdv)
    F = -(
        dT_dqd.jacobian(qv) * qdv
        - sp.Matrix([sp.diff(T, v) for v in q])
        + sp.Matrix([sp.diff(Phi, v) for v in qd])
        + sp.Matrix([sp.diff(U, v) for v in q])
    )
    return sp.lambdify([q, qd], [M, F], modules=modules, cse=cse)


def make_rhs(case, terms, modules):
    """The right-hand side x' = (q', M^-1 (F + Q(t, q'))) with the case's drive laws in NumPy."""
    import math

    import numpy as np

    tanh = math.tanh if modules == "math" else np.tanh

    def motor_law(m):
        t_ref, w_ref = (np.array(c) for c in zip(*m["speed_ref"]))
        c, m_r = m["droop"], m["relief_torque"]
        return lambda t, w: m_r * tanh(c * (np.interp(t, t_ref, w_ref) - w) / m_r)

    def brake_law(b):
        t_on, ramp, m_b, w_s = b["engage_time"], b["engage_ramp"], b["sliding_torque"], b["slip_speed"]

        def torque(t, w):
            u = min(max((t - t_on) / ramp, 0.0), 1.0)
            return -u * u * (3.0 - 2.0 * u) * m_b * tanh(w / w_s)

        return torque

    hoist, slew = motor_law(case["hoist_motor"]), motor_law(case["slew_motor"])
    hoist_brake, slew_brake = brake_law(case["hoist_brake"]), brake_law(case["slew_brake"])
    m_f, w_f = case["friction"]["sliding_torque"], case["friction"]["slip_speed"]

    def rhs(t, x):
        # tolist(): plain floats, which math's functions need to be fast (with "numpy" it changes
        # little).
        xs = x.tolist()
        m, f = terms(xs[:6], xs[6:])
        f = f.ravel()
        qd = xs[6:]
        f[0] += hoist(t, qd[0]) + hoist_brake(t, qd[0])
        f[4] += slew(t, qd[4]) + slew_brake(t, qd[4])
        f[5] -= m_f * tanh(qd[5] / w_f)
        return np.concatenate((x[6:], np.linalg.solve(m, f)))

    return rhs


def segment_ends(case):
    """Every w_ref breakpoint and brake engagement start and end in (0, t_end), then t_end."""
    times = {t for m in ("hoist_motor", "slew_motor") for t, _ in case[m]["speed_ref"]}
    for b in ("hoist_brake", "slew_brake"):
        times |= {case[b]["engage_time"], case[b]["engage_time"] + case[b]["engage_ramp"]}
    return sorted(t for t in times if 0.0 < t < case["t_end"]) + [case["t_end"]]


def solve(case, rhs):
    """One run: solve_ivp per segment; the sample times (the segments' midpoints and ends, in
    time order), the states at them, steps and evaluations."""
    import numpy as np
    from scipy.integrate import solve_ivp

    x = np.array(case["q0"] + case["qd0"], dtype=float)
    t0, sample_times, states, steps, nfev = 0.0, [], [], 0, 0
    for t1 in segment_ends(case):
        sol = solve_ivp(
            rhs, (t0, t1), x, method="RK45", rtol=case["rtol"], atol=case["atol"],
            t_eval=[0.5 * (t0 + t1), t1],
        )
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed on [{t0}, {t1}]: {sol.message}")
        x = sol.y[:, -1]
        states.extend((sol.y[:, 0].copy(), x.copy()))
        sample_times.extend((float(sol.t[0]), float(sol.t[-1])))
        # With t_eval, sol.t holds the requested times only: the steps are counted from nfev
        # (RK45: 2 evaluations to start, then 6 per step tried, accepted or rejected).
        steps += (sol.nfev - 2) // 6
        nfev += sol.nfev
        t0 = t1
    return sample_times, states, steps, nfev


def position_error(params, a, b):
    """The metric of benches/scenarios.rs: pile lift, sways times the rope length, slew times L (m)."""
    f = params["f_q"] - b[1]
    return max(
        abs(a[1] - b[1]),
        f * abs(a[2] - b[2]),
        f * abs(a[3] - b[3]),
        params["l"] * abs(a[5] - b[5]),
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default=os.path.join(ROOT, "tests", "support", "pile_press_scipy_case.json"))
    ap.add_argument("--rust", default=os.path.join(ROOT, "target", "scipy-compare", "rust.json"))
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument(
        "--modules",
        choices=["numpy", "math"],
        default="numpy",
        help='lambdify\'s modules: "numpy" (the default) or "math" (["math", "numpy"])',
    )
    ap.add_argument(
        "--cse",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="lambdify with cse=True (the default) or, --no-cse, without",
    )
    args = ap.parse_args()
    if args.rounds < 1:
        ap.error("--rounds must be at least 1")
    ensure_dependencies()
    import numpy as np
    import scipy
    import sympy

    with open(args.case) as fh:
        case = json.load(fh)
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, scipy {scipy.__version__}, sympy {sympy.__version__}")

    c0 = time.process_time()
    terms = derive(case["params"], "numpy" if args.modules == "numpy" else ["math", "numpy"], args.cse)
    derivation = time.process_time() - c0
    print(f"derivation (SymPy differentiation + lambdify, cse={args.cse}, modules {args.modules}): {derivation:.2f} s CPU")
    rhs = make_rhs(case, terms, args.modules)

    x0 = np.array(case["q0"] + case["qd0"], dtype=float)
    n = 2000
    c0 = time.process_time()
    for _ in range(n):
        rhs(0.5, x0)
    print(f"the right-hand side alone: {1e6 * (time.process_time() - c0) / n:.1f} us CPU per call")

    # Not timed: NumPy's and SciPy's first calls, over the first segment only (a whole run takes
    # seconds; the first calls' cost is in the first milliseconds).
    from scipy.integrate import solve_ivp

    solve_ivp(rhs, (0.0, segment_ends(case)[0]), x0, method="RK45", rtol=case["rtol"], atol=case["atol"])
    times = []
    for _ in range(args.rounds):
        c0 = time.process_time()
        sample_times, states, steps, nfev = solve(case, rhs)
        times.append(time.process_time() - c0)
    med = statistics.median(times)
    print(
        f"solve_ivp RK45 rtol={case['rtol']:g} atol={case['atol']:g}, {len(segment_ends(case))} segments: "
        f"{steps} steps tried (accepted + rejected), {nfev} evaluations; CPU per run over {args.rounds} rounds: "
        f"median {med:.3f} s (min {min(times):.3f}, max {max(times):.3f}); "
        f"{1e6 * med / nfev:.1f} us per evaluation, integrator included"
    )
    names = ["q1", "q2", "q3", "q4", "q5", "q6", "q1'", "q2'", "q3'", "q4'", "q5'", "q6'"]
    print("end state: " + ", ".join(f"{n} = {v:.9g}" for n, v in zip(names, states[-1])))

    if not os.path.exists(args.rust):
        print(f"no Rust figures at {args.rust}: run `cargo run --release -p lagrangian-benches --example scipy_rust_time` first for the errors and the ratio")
        return
    with open(args.rust) as fh:
        rust = json.load(fh)
    if rust.get("case") != case:
        raise SystemExit(f"{args.rust} was written for another case than {args.case}: rerun the Rust side")
    print("position errors (m) against the Rust reference (Dopri5 rtol = atol = 1e-12) at the sample times (segment midpoints and ends):")
    print("   t (s) |  SciPy RK45 |  Rust Dopri5 | |SciPy - Rust|")
    worst_py = worst_rs = 0.0
    if len(states) != len(rust["reference"]):
        raise SystemExit(f"{len(states)} samples here, {len(rust['reference'])} in {args.rust}")
    # Both sides compute their sample times from the case: they must be the same times.
    for t, ref in zip(sample_times, rust["reference"]):
        if abs(t - ref["t"]) > 1e-12 * max(1.0, abs(t)):
            raise SystemExit(f"sample at t = {t!r} s here, t = {ref['t']!r} s in {args.rust}")
    for x, ref, ours in zip(states, rust["reference"], rust["run"]):
        e_py = position_error(case["params"], x, ref["x"])
        e_rs = position_error(case["params"], ours["x"], ref["x"])
        e_both = position_error(case["params"], x, ours["x"])
        worst_py, worst_rs = max(worst_py, e_py), max(worst_rs, e_rs)
        print(f"{ref['t']:8.2f} | {e_py:11.2e} | {e_rs:12.2e} | {e_both:11.2e}")
    rt = rust["cpu_seconds"]
    ratios = sorted(t / r for t in times for r in rt)
    print(
        f"Rust ({rust['model']}): {rust['steps']} steps ({rust['rejected']} rejected), {rust['evaluations']} evaluations, CPU per run "
        f"median {1e3 * statistics.median(rt):.2f} ms (min {1e3 * min(rt):.2f}, max {1e3 * max(rt):.2f}) over {len(rt)} rounds"
    )
    print(
        f"ratio SciPy / Rust CPU time: median {med / statistics.median(rt):.0f}x "
        f"(over all pairs of rounds {ratios[0]:.0f}x to {ratios[-1]:.0f}x); goal >= 400x: "
        f"{'reached' if med / statistics.median(rt) >= 400 else 'not reached'}"
    )
    end_py = position_error(case["params"], states[-1], rust["reference"][-1]["x"])
    end_rs = position_error(case["params"], rust["run"][-1]["x"], rust["reference"][-1]["x"])
    print(
        f"worst position error over the {len(states)} samples: SciPy {worst_py:.2e} m, Rust {worst_rs:.2e} m; "
        f"at the end (45 s): SciPy {end_py:.2e} m, Rust {end_rs:.2e} m"
    )


if __name__ == "__main__":
    main()
