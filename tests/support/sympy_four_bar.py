#!/usr/bin/env python3
"""The oracle of `tests/constraints_sympy.rs`: the four-bar of `tests/support/loops.rs`
(`FourBar::grashof()`) derived independently with sympy.physics.mechanics — rigid bodies in
rotating frames, `Lagrangian(...)`, and `LagrangesMethod(L, q, hol_coneqs=...)` — and its
accelerations and Lagrange multipliers solved at 200 random consistent states.

Run from the repository's root (needs `pip install sympy`; mpmath comes with it):

    python3 tests/support/sympy_four_bar.py > tests/support/four_bar_sympy.txt

The output is committed; CI does not run SymPy. Each data line holds, separated by spaces,
θ2 θ3 θ4 θ̇2 θ̇3 θ̇4 θ̈2 θ̈3 θ̈4 λ1 λ2 (rad, rad/s, rad/s², N). The multipliers are those of `lm.eom`,
M q̈ − F + Φ_qᵀ λ = 0 with `lam_coeffs = −Φ_q`, the crate's M q̈ + Φ_qᵀ λ = F for the same φ.
The states are drawn here (crank angle and rate uniform, the rocker from Freudenstein's
equation on the open branch, the coupler from the loop, the dependent rates from Φ_q q̇ = 0),
so that the Rust side only reads them.
"""

import math
import random

import mpmath
import sympy as sp
from sympy.physics.mechanics import (
    LagrangesMethod,
    Lagrangian,
    Point,
    ReferenceFrame,
    RigidBody,
    dynamicsymbols,
    inertia,
)

# FourBar::grashof() in tests/support/loops.rs.
D, R2, R3, R4 = 4.0, 1.0, 3.5, 3.0
M2, M3, M4, G = 1.0, 3.5, 3.0, 9.81


def model():
    th2, th3, th4 = dynamicsymbols("theta2 theta3 theta4")
    frame = ReferenceFrame("N")
    crank = frame.orientnew("crank", "Axis", [th2, frame.z])
    coupler = frame.orientnew("coupler", "Axis", [th3, frame.z])
    rocker = frame.orientnew("rocker", "Axis", [th4, frame.z])
    o2 = Point("O2")
    o2.set_vel(frame, 0)
    o4 = o2.locatenew("O4", D * frame.x)
    o4.set_vel(frame, 0)
    a = o2.locatenew("A", R2 * crank.x)
    a.v2pt_theory(o2, frame, crank)
    g2 = o2.locatenew("G2", R2 / 2 * crank.x)
    g2.v2pt_theory(o2, frame, crank)
    g3 = a.locatenew("G3", R3 / 2 * coupler.x)
    g3.v2pt_theory(a, frame, coupler)
    g4 = o4.locatenew("G4", R4 / 2 * rocker.x)
    g4.v2pt_theory(o4, frame, rocker)
    bodies = []
    for name, f, g, m, r in [
        ("crank", crank, g2, M2, R2),
        ("coupler", coupler, g3, M3, R3),
        ("rocker", rocker, g4, M4, R4),
    ]:
        # A uniform slender bar: m r²/12 about its centre, normal to the plane.
        body = RigidBody(name, g, f, m, (inertia(f, 0, 0, m * r * r / 12), g))
        body.potential_energy = m * G * g.pos_from(o2).dot(frame.y)
        bodies.append(body)
    lag = Lagrangian(frame, *bodies)
    # The loop closes at B: O2 → A → B against O2 → O4 → B.
    b_via_coupler = a.pos_from(o2) + R3 * coupler.x
    b_via_rocker = o4.pos_from(o2) + R4 * rocker.x
    gap = b_via_coupler - b_via_rocker
    coneqs = [gap.dot(frame.x), gap.dot(frame.y)]
    lm = LagrangesMethod(lag, [th2, th3, th4], hol_coneqs=coneqs, frame=frame)
    lm.form_lagranges_equations()
    q = [th2, th3, th4]
    qd = [s.diff(dynamicsymbols._t) for s in q]
    qdd = [s.diff(dynamicsymbols._t) for s in qd]
    lam = list(lm.lam_vec)
    # The equations as `lm.eom` states them, linear in (q̈, λ): M q̈ − F + Φ_qᵀ λ = 0 (SymPy's
    # own `mass_matrix`/`rhs()` pair the multipliers' columns with the opposite sign, so its
    # `rhs()` returns −λ of `lm.eom`), with the constraints' second derivatives, the last m rows
    # of `mass_matrix_full` and `forcing_full`.
    zero = {s: 0 for s in qdd + lam}
    top = lm.eom.jacobian(qdd + lam)
    top_rhs = -lm.eom.subs(zero)
    n = len(q)
    bottom = lm.mass_matrix_full[2 * n:, n:2 * n].row_join(sp.zeros(2, 2))
    bottom_rhs = lm.forcing_full[2 * n:, :]
    args = q + qd
    mm = sp.lambdify(args, top.col_join(bottom), modules="mpmath")
    ff = sp.lambdify(args, top_rhs.col_join(bottom_rhs), modules="mpmath")
    return mm, ff


def consistent(th2, w2):
    k1, k2 = D / R2, D / R4
    k3 = (R2 * R2 - R3 * R3 + R4 * R4 + D * D) / (2 * R2 * R4)
    s2, c2 = math.sin(th2), math.cos(th2)
    p, qs, r = k1 - c2, -s2, k3 - k2 * c2
    th4 = math.atan2(qs, p) + math.acos(-r / math.hypot(p, qs))
    bx = D + R4 * math.cos(th4) - R2 * c2
    by = R4 * math.sin(th4) - R2 * s2
    th3 = math.atan2(by, bx)
    # Φ_q q̇ = 0 for (θ̇3, θ̇4): r3 e3' ω3 − r4 e4' ω4 = −r2 e2' ω2, e' = (−sin, cos).
    a11, a12 = -R3 * math.sin(th3), R4 * math.sin(th4)
    a21, a22 = R3 * math.cos(th3), -R4 * math.cos(th4)
    b1, b2 = R2 * s2 * w2, -R2 * c2 * w2
    det = a11 * a22 - a12 * a21
    w3 = (b1 * a22 - a12 * b2) / det
    w4 = (a11 * b2 - a21 * b1) / det
    return [th2, th3, th4], [w2, w3, w4]


def main():
    mpmath.mp.dps = 30
    mm, ff = model()
    rng = random.Random(27)
    print("# four-bar (FourBar::grashof) by sympy.physics.mechanics.LagrangesMethod, "
          f"sympy {sp.__version__}; tests/support/sympy_four_bar.py")
    print("# theta2 theta3 theta4 dtheta2 dtheta3 dtheta4 ddtheta2 ddtheta3 ddtheta4 lambda1 lambda2")
    for _ in range(200):
        q, qd = consistent(rng.uniform(-math.pi, math.pi), rng.uniform(-8.0, 8.0))
        args = [mpmath.mpf(x) for x in q + qd]
        sol = mpmath.lu_solve(mpmath.matrix(mm(*args).tolist()), mpmath.matrix(ff(*args).tolist()))
        values = q + qd + [float(sol[i]) for i in range(5)]
        print(" ".join(repr(float(v)) for v in values))


if __name__ == "__main__":
    main()
