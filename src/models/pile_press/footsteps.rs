//! Forces on the four footstep cylinders, eqs. (25)–(29), the paper's Tables 1 and 4, and the
//! least-squares fit of the machine values the paper does not give.

use super::PilePressParams;
use crate::error::require_positive;
use crate::Error;
use nalgebra::{SMatrix, SVector};

/// A range `(at sector start, at sector end)` of a footstep force in one slewing sector \[N\].
pub type SectorRange = (f64, f64);

/// Table 1 (theory): `[footstep]\[sector\]` = (value at the sector's start, at its end) \[N\], for
/// the sectors 0°–60°, 60°–120°, 120°–180° of q₆.
///
/// The paper's R₂ row is discontinuous at 120° (1.66 at the end of 60°–120°, 1.64 at the start
/// of 120°–180°); both are kept as printed.
pub const TABLE1_PAPER: [[SectorRange; 3]; 4] = [
    [(1.89e6, 1.92e6), (1.92e6, 1.82e6), (1.82e6, 1.74e6)],
    [(1.89e6, 1.73e6), (1.73e6, 1.66e6), (1.64e6, 1.74e6)],
    [(1.35e6, 1.33e6), (1.33e6, 1.40e6), (1.40e6, 1.51e6)],
    [(1.35e6, 1.49e6), (1.49e6, 1.55e6), (1.55e6, 1.51e6)],
];

/// Table 4 (measurement), same layout as [`TABLE1_PAPER`]. The printed R₁ row lists its three
/// ranges in the order 60°–120°, 120°–180°, 0°–60° (only that order is continuous:
/// 1.86→1.94→1.81→1.72); it is stored here in sector order.
pub const TABLE4_MEASURED: [[SectorRange; 3]; 4] = [
    [(1.86e6, 1.94e6), (1.94e6, 1.81e6), (1.81e6, 1.72e6)],
    [(1.88e6, 1.75e6), (1.75e6, 1.73e6), (1.73e6, 1.75e6)],
    [(1.36e6, 1.37e6), (1.37e6, 1.41e6), (1.41e6, 1.49e6)],
    [(1.37e6, 1.46e6), (1.46e6, 1.54e6), (1.54e6, 1.55e6)],
];

/// The four footstep forces and the terms they are made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootstepLoads {
    /// R₁ … R₄ \[N\]; footstep 1 at (+x, +y), 2 at (+x, −y), 3 at (−x, −y), 4 at (−x, +y) (the
    /// signs of eq. (29)).
    pub r: [f64; 4],
    /// G: total vertical load \[N\] (eq. (26) for the quasi-static formula).
    pub g_total: f64,
    /// M_x \[N·m\] (eq. (27)).
    pub m_x: f64,
    /// M_y \[N·m\] (eq. (28)).
    pub m_y: f64,
}

/// The spacings are the only divisors of eqs. (25)–(29): checked here, since the formulas take
/// parameters that need not have passed `PilePressParams::validate`.
fn check_spacings(p: &PilePressParams) -> Result<(), Error> {
    require_positive("footstep_spacing_x", p.footstep_spacing_x, "m")?;
    require_positive("footstep_spacing_y", p.footstep_spacing_y, "m")?;
    Ok(())
}

fn distribute(p: &PilePressParams, g_total: f64, m_x: f64, m_y: f64) -> FootstepLoads {
    let (bx, by) = (
        m_x / (2.0 * p.footstep_spacing_y),
        m_y / (2.0 * p.footstep_spacing_x),
    );
    let g4 = g_total / 4.0;
    FootstepLoads {
        r: [g4 + bx + by, g4 - bx + by, g4 - bx - by, g4 + bx - by],
        g_total,
        m_x,
        m_y,
    }
}

/// The quasi-static footstep forces of eqs. (25)–(29) at slewing angle `q6` with cable force
/// `f_c` \[N\] at the boom tip (the hook load; `m₄·g` at rest). `G = G_m + G₂ + G₃ + G_Q` with
/// `G_Q = m₄g` (eq. (26)), so `R₁+R₂+R₃+R₄ = G` whatever `f_c`.
///
/// # Errors
/// [`Error::InvalidParameter`] if a footstep spacing is not a finite length > 0, if `q6` or
/// `f_c` is not finite, or if the loads overflow.
pub fn footstep_forces(p: &PilePressParams, q6: f64, f_c: f64) -> Result<FootstepLoads, Error> {
    check_spacings(p)?;
    require_finite_input(&[("q6", q6), ("f_c", f_c)])?;
    let (s, c) = (p.alpha + q6).sin_cos();
    let (g2, g3, gq) = (p.m2 * p.g, p.m3 * p.g, p.m4 * p.g);
    let g_total = p.g_m + g2 + g3 + gq; // (26)
    let m_x = g2 * p.l2 * s - g3 * p.l3 * s + f_c * p.l * s; // (27)
    let m_y = g2 * (p.l_h + p.l2 * c) + g3 * (p.l_h - p.l3 * c) + f_c * (p.l_h + p.l * c); // (28)
    finite_loads(distribute(p, g_total, m_x, m_y)) // (25), (29)
}

/// Refuses the first non-finite input by name: a NaN or ∞ would otherwise come back as
/// `Ok` loads of NaN or ±∞ (found by `tests/fuzz.rs`).
fn require_finite_input(inputs: &[(&str, f64)]) -> Result<(), Error> {
    match inputs.iter().find(|(_, v)| !v.is_finite()) {
        Some(&(name, v)) => Err(Error::invalid_parameter(name, v, "a finite value")),
        None => Ok(()),
    }
}

/// Refuses loads that overflowed from finite inputs (products of huge parameters or inputs).
fn finite_loads(l: FootstepLoads) -> Result<FootstepLoads, Error> {
    let all = [l.r[0], l.r[1], l.r[2], l.r[3], l.g_total, l.m_x, l.m_y];
    match all.iter().find(|v| !v.is_finite()) {
        Some(&v) => Err(Error::invalid_parameter(
            "footstep loads",
            v,
            "finite loads: the parameters or the inputs are so large that their products overflow",
        )),
        None => Ok(l),
    }
}

/// Footstep forces with the pile's inertia (beyond the paper): the rope carries to the boom tip
/// B the force `m₄·(g − a₄)` of the pile (weight and d'Alembert force, `a₄` the pile's
/// acceleration). Its vertical part `V = m₄(g + Z̈₄)` replaces `G_Q` and `F_c`; its horizontal
/// part `(−m₄Ẍ₄, −m₄Ÿ₄)`, applied at the tip's height `H` above the footstep plane, adds
/// `−m₄Ÿ₄·H` to M_x and `−m₄Ẍ₄·H` to M_y. `pile_acc` is `(Ẍ₄, Ÿ₄, Z̈₄)` in the crane's frame
/// (X along the boom at q₆ = 0).
///
/// # Errors
/// [`Error::InvalidParameter`] if a footstep spacing is not a finite length > 0, if `q6` or a
/// component of `pile_acc` is not finite, or if the loads overflow.
pub fn footstep_forces_dynamic(
    p: &PilePressParams,
    q6: f64,
    pile_acc: [f64; 3],
) -> Result<FootstepLoads, Error> {
    check_spacings(p)?;
    require_finite_input(&[
        ("q6", q6),
        ("pile_acc[0]", pile_acc[0]),
        ("pile_acc[1]", pile_acc[1]),
        ("pile_acc[2]", pile_acc[2]),
    ])?;
    let (s, c) = (p.alpha + q6).sin_cos();
    let (g2, g3) = (p.m2 * p.g, p.m3 * p.g);
    let v = p.m4 * (p.g + pile_acc[2]);
    let (fx, fy) = (-p.m4 * pile_acc[0], -p.m4 * pile_acc[1]);
    let g_total = p.g_m + g2 + g3 + v;
    let m_x = g2 * p.l2 * s - g3 * p.l3 * s + v * p.l * s + fy * p.h;
    let m_y = g2 * (p.l_h + p.l2 * c) + g3 * (p.l_h - p.l3 * c) + v * (p.l_h + p.l * c) + fx * p.h;
    finite_loads(distribute(p, g_total, m_x, m_y))
}

/// The result of [`fit_footsteps_to_table1`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootstepFit {
    /// G_m \[N\].
    pub g_m: f64,
    /// L_h \[m\].
    pub l_h: f64,
    /// Footstep spacing along X (the paper's `a` of eq. (25)) \[m\].
    pub spacing_x: f64,
    /// Footstep spacing along Y (the paper's `b`) \[m\].
    pub spacing_y: f64,
    /// Root-mean-square residual over the 24 values of Table 1 \[N\].
    pub rms_residual: f64,
    /// Largest |residual| / value over the 24 values \[–\].
    pub max_relative_residual: f64,
}

/// Fits G_m, L_h and the two footstep spacings to the 24 values of Table 1 (each sector's start
/// and end, at q₆ = 0°, 60°, 120°, 180°), by linear least squares on the quasi-static eqs.
/// (25)–(29) with the static cable force `F_c = m₄g`.
///
/// With `u = (G_m, L_h/s_x, 1/s_x, 1/s_y)` each R_j is linear in `u`; the 24×4 system is solved
/// by SVD; then `L_h = u₂/u₃`, `s_x = 1/u₃`, `s_y = 1/u₄`. The other parameters of `p` (masses,
/// radii, g) are used as given.
///
/// # Errors
/// [`Error::InvalidParameter`] naming the parameter if a mass or g is not finite and > 0, if
/// another one used is not finite, or if a weight or moment made of them overflows (then no fit is attempted: the SVD of a matrix
/// with non-finite entries need not terminate); also if the SVD does not converge or the fit is
/// degenerate (a spacing or the body weight G_m comes out non-positive), or if a fitted value or the residuals are not
/// finite (the largest mass is named).
pub fn fit_footsteps_to_table1(p: &PilePressParams) -> Result<FootstepFit, Error> {
    // A negative or zero mass (or g) would be fitted as readily as a positive one: refuse it
    // as `validate` does, naming it.
    require_positive("m2", p.m2, "kg")?;
    require_positive("m3", p.m3, "kg")?;
    require_positive("m4", p.m4, "kg")?;
    require_positive("g", p.g, "m/s²")?;
    for (name, v) in [
        ("m2", p.m2),
        ("m3", p.m3),
        ("m4", p.m4),
        ("g", p.g),
        ("l2", p.l2),
        ("l3", p.l3),
        ("l", p.l),
        ("alpha", p.alpha),
    ] {
        if !v.is_finite() {
            return Err(Error::invalid_parameter(
                name,
                v,
                "a finite value (it enters the footstep fit)",
            ));
        }
    }
    let (g2, g3, gq) = (p.m2 * p.g, p.m3 * p.g, p.m4 * p.g);
    let f_c = gq;
    let c_arm = g2 * p.l2 - g3 * p.l3 + f_c * p.l;
    let w = g2 + g3 + f_c;
    // An overflowing sum is named by its largest mass, the parameter a user most likely
    // mistyped (the lengths and g are finite, checked above).
    let masses = [("m2", p.m2), ("m3", p.m3), ("m4", p.m4)];
    let (big, big_v) =
        masses.into_iter().fold(
            ("m2", p.m2),
            |a, b| if b.1.abs() > a.1.abs() { b } else { a },
        );
    for (name, v, term) in [
        ("m2", p.m2, g2 * p.l2),
        ("m3", p.m3, g3 * p.l3),
        ("m4", p.m4, f_c * p.l),
        (big, big_v, w),
        (big, big_v, c_arm),
    ] {
        if !term.is_finite() {
            return Err(Error::invalid_parameter(
                name,
                v,
                "a mass whose weights and moments m·g, m·g·l in the footstep fit are finite \
                 (the sum G₂ + G₃ + m₄g or the moment G₂l₂ − G₃l₃ + m₄gl overflows)",
            ));
        }
    }
    let sx = [1.0, -1.0, -1.0, 1.0]; // sign of M_x/(2b) in eq. (29)
    let sy = [1.0, 1.0, -1.0, -1.0]; // sign of M_y/(2a)
    let sectors = [(0.0_f64, 60.0_f64), (60.0, 120.0), (120.0, 180.0)];
    let mut a = SMatrix::<f64, 24, 4>::zeros();
    let mut b = SVector::<f64, 24>::zeros();
    let mut row = 0;
    for j in 0..4 {
        for (k, &(d0, d1)) in sectors.iter().enumerate() {
            for (deg, value) in [(d0, TABLE1_PAPER[j][k].0), (d1, TABLE1_PAPER[j][k].1)] {
                let (s, c) = (p.alpha + deg.to_radians()).sin_cos();
                a[(row, 0)] = 0.25;
                a[(row, 1)] = sy[j] * w / 2.0;
                a[(row, 2)] = sy[j] * c_arm * c / 2.0;
                a[(row, 3)] = sx[j] * c_arm * s / 2.0;
                b[row] = value - (g2 + g3 + gq) / 4.0;
                row += 1;
            }
        }
    }
    // A bounded number of sweeps (nalgebra's `svd` has none): 24×4 converges in a few dozen.
    let svd = a.try_svd(true, true, f64::EPSILON, 10_000).ok_or_else(|| {
        Error::invalid_parameter(
            "footstep fit",
            f64::NAN,
            "masses and lengths for which the fit's SVD converges (within 10 000 \
                 iterations)",
        )
    })?;
    let u = svd
        .solve(&b, 1e-12)
        .map_err(|_| Error::invalid_parameter("footstep fit", f64::NAN, "a solvable fit"))?;
    if !u.iter().all(|v| v.is_finite()) {
        return Err(Error::invalid_parameter(
            "footstep fit",
            f64::NAN,
            "masses and lengths for which the fitted values are finite",
        ));
    }
    if !(u[2] > 0.0 && u[3] > 0.0) {
        return Err(Error::invalid_parameter(
            "footstep_spacing",
            1.0 / u[2].min(u[3]),
            "a positive fitted spacing",
        ));
    }
    let res = a * u - b;
    let mut max_rel: f64 = 0.0;
    let mut row = 0;
    for row_values in TABLE1_PAPER.iter() {
        for &(v0, v1) in row_values {
            max_rel = max_rel
                .max((res[row] / v0).abs())
                .max((res[row + 1] / v1).abs());
            row += 2;
        }
    }
    // G_m is the weight of the machine's body: a fit that makes it ≤ 0 has only absorbed the
    // other weights (m₄ = 1e263 kg: Table 1's values, ~1e5 N, are lost in rounding next to
    // them), not fitted the table.
    if u[0] <= 0.0 {
        return Err(Error::invalid_parameter(
            big,
            big_v,
            "masses for which the fitted body weight G_m is positive (Table 1's loads are lost \
             in rounding next to weights this large; the largest mass is named)",
        ));
    }
    // The residuals' squares overflow long before the residuals do (m₃ = 2e218 kg gives
    // residuals near 1e219 N): scale by the largest before squaring.
    let scale = res.amax();
    let rms_residual = if scale > 0.0 {
        scale * ((res / scale).norm_squared() / 24.0).sqrt()
    } else {
        0.0
    };
    let fit = FootstepFit {
        g_m: u[0],
        l_h: u[1] / u[2],
        spacing_x: 1.0 / u[2],
        spacing_y: 1.0 / u[3],
        rms_residual,
        max_relative_residual: max_rel,
    };
    let values = [
        fit.g_m,
        fit.l_h,
        fit.spacing_x,
        fit.spacing_y,
        fit.rms_residual,
        fit.max_relative_residual,
    ];
    if values.iter().all(|v| v.is_finite()) {
        Ok(fit)
    } else {
        Err(Error::invalid_parameter(
            big,
            big_v,
            "masses for which the fitted values and the residuals of the footstep fit are \
             finite (the largest mass is named)",
        ))
    }
}
