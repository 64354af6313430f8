//! The pile-press equations of motion derived by hand, as a user would write them for MATLAB:
//! the baseline the AD path is measured against (`benches/pile_press.rs`) and tested against
//! (`tests/pile_press_closed_form.rs`). Written from the paper's positions eqs. (2)–(10), its
//! U eq. (19) and Φ eq. (17) (see docs/models/pile-press.md), independently of
//! `src/models/pile_press`.
//!
//! Derivation. Put ψ = q6 + α and f = f_Q − q2 (eq. 21). In the frame turning with the crane the
//! pile (eqs. 8–10) sits at
//!
//! ```text
//! u = L + f sin q3 cos q4   (radial),   v = f sin q4   (tangential),   w = −f cos q3 cos q4
//! ```
//!
//! and its absolute acceleration, in that frame, is
//!
//! ```text
//! A = (ü − 2v̇ψ̇ − vψ̈ − uψ̇²,  v̈ + 2u̇ψ̇ + uψ̈ − vψ̇²,  ẅ) = E q̈ + γ,
//! ```
//!
//! with E the 3×6 matrix of ∂(u, v, w)/∂q (the q6 column is (−v, u, 0)) and γ collecting the
//! second partials of (u, v, w) and the Coriolis and centripetal terms. Lagrange's equations of
//! the pile are Eᵀ m4 A; the boom and counterweight (eqs. 2–7) add (m2 L2² + m3 L3²) q̈6, and
//! the rotors θ1 q̈1, θ5 q̈5, θ21 q̈6. Hence
//!
//! ```text
//! M = m4 EᵀE + diag(θ1, 0, 0, 0, θ5, θ21 + m2 L2² + m3 L3²),     h = m4 Eᵀ γ.
//! ```
#![allow(dead_code)]

use nalgebra::{Cholesky, SMatrix, SVector};

/// The parameters the equations need (Appendix of the paper, ZYJ860B).
#[derive(Debug, Clone, Copy)]
pub struct Params {
    pub theta1: f64,
    pub theta5: f64,
    pub theta21: f64,
    pub i2: f64,
    pub g: f64,
    pub a: f64,
    pub r: f64,
    pub m2: f64,
    pub m3: f64,
    pub m4: f64,
    pub s1: f64,
    pub s2: f64,
    pub k: f64,
    pub f_q: f64,
    pub l: f64,
    pub l2: f64,
    pub l3: f64,
}

impl Params {
    pub fn zyj860b() -> Self {
        Self {
            theta1: 0.051,
            theta5: 0.11,
            theta21: 8.0,
            i2: 500.0,
            g: 9.81,
            a: 6.0,
            r: 0.00176,
            m2: 5000.0,
            m3: 5510.0,
            m4: 4800.0,
            s1: 1_090_581.0,
            s2: 50.0,
            k: 2400.0,
            f_q: 12.0,
            l: 6.0,
            l2: 2.8,
            l3: 2.0,
        }
    }
}

/// M, h, ∂Φ/∂q̇ and ∂U/∂q at one state.
pub struct Terms {
    pub mass_matrix: SMatrix<f64, 6, 6>,
    pub velocity_terms: SVector<f64, 6>,
    pub dissipation_forces: SVector<f64, 6>,
    pub potential_gradient: SVector<f64, 6>,
}

#[inline]
pub fn terms(p: &Params, q: &SVector<f64, 6>, qd: &SVector<f64, 6>) -> Terms {
    let (s3, c3) = q[2].sin_cos();
    let (s4, c4) = q[3].sin_cos();
    let f = p.f_q - q[1];
    let (d2, d3, d4, w6) = (qd[1], qd[2], qd[3], qd[5]);

    let (u, v) = (p.l + f * s3 * c4, f * s4);
    // First partials of (u, v, w) by (q2, q3, q4); f_q2 = −1.
    let (u2, u3, u4) = (-s3 * c4, f * c3 * c4, -f * s3 * s4);
    let (v2, v4) = (-s4, f * c4);
    let (w2, w3, w4) = (c3 * c4, f * s3 * c4, f * c3 * s4);
    // Rates and the quadratic forms Σ ∂²(·)/∂qj∂qk q̇j q̇k.
    let ud = u2 * d2 + u3 * d3 + u4 * d4;
    let vd = v2 * d2 + v4 * d4;
    let gu = 2.0 * (-c3 * c4) * d2 * d3 + 2.0 * (s3 * s4) * d2 * d4 - f * s3 * c4 * d3 * d3
        + 2.0 * (-f * c3 * s4) * d3 * d4
        - f * s3 * c4 * d4 * d4;
    let gv = 2.0 * (-c4) * d2 * d4 - f * s4 * d4 * d4;
    let gw = 2.0 * (-s3 * c4) * d2 * d3
        + 2.0 * (-c3 * s4) * d2 * d4
        + f * c3 * c4 * d3 * d3
        + 2.0 * (-f * s3 * s4) * d3 * d4
        + f * c3 * c4 * d4 * d4;
    let gamma = [
        gu - 2.0 * vd * w6 - u * w6 * w6,
        gv + 2.0 * ud * w6 - v * w6 * w6,
        gw,
    ];
    // E: rows (u, v, w), columns q1..q6.
    let e = [
        [0.0, u2, u3, u4, 0.0, -v],
        [0.0, v2, 0.0, v4, 0.0, u],
        [0.0, w2, w3, w4, 0.0, 0.0],
    ];

    let mut mass_matrix = SMatrix::<f64, 6, 6>::zeros();
    let mut velocity_terms = SVector::<f64, 6>::zeros();
    for i in 1..6 {
        for j in i..6 {
            let mij = p.m4 * (e[0][i] * e[0][j] + e[1][i] * e[1][j] + e[2][i] * e[2][j]);
            mass_matrix[(i, j)] = mij;
            mass_matrix[(j, i)] = mij;
        }
        velocity_terms[i] = p.m4 * (e[0][i] * gamma[0] + e[1][i] * gamma[1] + e[2][i] * gamma[2]);
    }
    mass_matrix[(0, 0)] += p.theta1;
    mass_matrix[(4, 4)] += p.theta5;
    mass_matrix[(5, 5)] += p.theta21 + p.m2 * p.l2 * p.l2 + p.m3 * p.l3 * p.l3;

    // Φ = ½a²K(Rq̇1 − q̇2)² (eq. 17).
    let slip = p.a * p.a * p.k * (p.r * qd[0] - qd[1]);
    let dissipation_forces = SVector::<f64, 6>::from([slip * p.r, -slip, 0.0, 0.0, 0.0, 0.0]);
    // U = ½S1Δl² + ½S2Δφ² + m4 g (H − f cos q3 cos q4) (eqs. 19–22).
    let rope = p.s1 * (p.m4 * p.g / (p.a * p.s1) + p.a * (p.r * q[0] - q[1]));
    let twist = p.s2 * (q[4] - p.i2 * q[5]);
    let m4g = p.m4 * p.g;
    let potential_gradient = SVector::<f64, 6>::from([
        rope * p.a * p.r,
        -rope * p.a + m4g * c3 * c4,
        m4g * f * s3 * c4,
        m4g * f * c3 * s4,
        twist,
        -p.i2 * twist,
    ]);
    Terms {
        mass_matrix,
        velocity_terms,
        dissipation_forces,
        potential_gradient,
    }
}

/// q̈ = M⁻¹(Q − h − ∂Φ/∂q̇ − ∂U/∂q), with the generalised forces Q given.
#[inline]
pub fn accelerations(
    p: &Params,
    q: &SVector<f64, 6>,
    qd: &SVector<f64, 6>,
    generalized_forces: &SVector<f64, 6>,
) -> Option<SVector<f64, 6>> {
    let t = terms(p, q, qd);
    let rhs = generalized_forces - t.velocity_terms - t.dissipation_forces - t.potential_gradient;
    Cholesky::new(t.mass_matrix).map(|c| c.solve(&rhs))
}

/// The same hand-derived terms through the crate's own solve
/// ([`lagrangian::EquationsOfMotion::accelerations`]: finite checks and `LDLᵀ`), so that a
/// ratio against it measures the derivation alone. The closed form does not evaluate the
/// energies; their finiteness test is still part of the solve.
#[inline]
pub fn accelerations_crate_solve(
    p: &Params,
    q: &SVector<f64, 6>,
    qd: &SVector<f64, 6>,
) -> Result<SVector<f64, 6>, lagrangian::Error> {
    let t = terms(p, q, qd);
    lagrangian::EquationsOfMotion {
        mass_matrix: t.mass_matrix,
        velocity_terms: t.velocity_terms,
        dissipation_forces: t.dissipation_forces,
        potential_gradient: t.potential_gradient,
        generalized_forces: SVector::zeros(),
        kinetic_energy: 0.0,
        potential_energy: 0.0,
        dissipation: 0.0,
    }
    .accelerations(0.0)
}
