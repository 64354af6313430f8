//! Static equilibrium by Newton's method with the exact stiffness.
//!
//! At rest (`q̇ = 0`, `q̈ = 0`) Lagrange's equations reduce to `F(t, q, 0) = 0`, i.e.
//! `∂U/∂q = Q(t, q, 0) − h(t, q, 0) − ∂Φ/∂q̇(t, q, 0)` (for a natural system simply
//! `∂U/∂q = Q`). Newton's method solves it with the stiffness `K = −∂F/∂q` from
//! [`linearize`](super::linearize), exact by automatic differentiation, and a backtracking line
//! search on the largest residual.
//!
//! Machines often have coordinates that nothing holds statically: the slew of a crane on a
//! frictionless bearing, a hoist drum with the rope, a cart on a level rail. There `K` is
//! singular, and the equilibrium is a set rather than a point. The Newton step is then the
//! minimum-norm least-squares solution (by a singular-value decomposition with a relative rank
//! threshold), which moves only the coordinates that the stiffness sees and leaves the free
//! directions where the initial guess put them; the number of free directions found is
//! reported. A caller can also hold coordinates fixed ([`EquilibriumOptions::fixed`]): their
//! residuals are then the reactions needed to hold them, and are not driven to zero.

use super::jacobian::rest_forces;
use super::{linearize, Linearization};
use crate::error::Short;
use crate::{Error, Lagrangian};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};

/// Options of [`static_equilibrium`].
///
/// Holding a coordinate with [`fixed`](Self::fixed): its residual is then the reaction the
/// support must supply, not driven to zero.
///
/// ```
/// use lagrangian::linear::{static_equilibrium, EquilibriumOptions};
/// use lagrangian::{DualScalar, Lagrangian};
/// use nalgebra::{vector, SVector};
///
/// /// Two masses m hanging in series from springs k₁ (to the ceiling) and k₂ (between them);
/// /// q = their heights.
/// struct Chain { m: f64, k1: f64, k2: f64, g: f64 }
/// impl Lagrangian<2> for Chain {
///     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
///         (qd[0] * qd[0] + qd[1] * qd[1]) * (0.5 * self.m)
///     }
///     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
///         let e = q[1] - q[0];
///         q[0] * q[0] * (0.5 * self.k1) + e * e * (0.5 * self.k2) + (q[0] + q[1]) * (self.m * self.g)
///     }
/// }
///
/// let (m, k1, k2, g) = (1.5, 200.0, 50.0, 9.81);
/// // Hold the upper mass at q₁ = a; only the lower one settles.
/// let a = 0.1;
/// let options = EquilibriumOptions { fixed: vec![0], max_iterations: 10, ..Default::default() };
/// let eq = static_equilibrium(&Chain { m, k1, k2, g }, 0.0, &vector![a, 0.0], &options)?;
/// assert_eq!(eq.q[0], a);
/// assert!((eq.q[1] - (a - m * g / k2)).abs() < 1e-12); // k₂ carries the lower weight
/// // The reaction on the held mass: the net force k₁a + 2mg acts downward (F = −∂U/∂q).
/// assert!((eq.residual[0] + (k1 * a + 2.0 * m * g)).abs() < 1e-10);
/// assert!(eq.residual[1].abs() < 1e-12);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumOptions {
    /// The most Newton iterations (default 50).
    pub max_iterations: usize,
    /// Converged when the Newton step is below `step_tolerance · (1 + ‖q‖∞)` in every
    /// coordinate (default 1e-12): Newton's method converges quadratically, so the residual is
    /// then at rounding level.
    pub step_tolerance: f64,
    /// Also converged when the largest residual of the free coordinates is at most this (N or
    /// N·m; default 0: only the step criterion).
    pub residual_tolerance: f64,
    /// Relative threshold on the singular values of the stiffness of the free coordinates:
    /// directions with `σ < rank_tolerance · σ_max` are treated as free (default 1e-10).
    pub rank_tolerance: f64,
    /// Coordinates held at their initial value (indices into `q`).
    pub fixed: Vec<usize>,
}

impl Default for EquilibriumOptions {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            step_tolerance: 1e-12,
            residual_tolerance: 0.0,
            rank_tolerance: 1e-10,
            fixed: Vec::new(),
        }
    }
}

/// A static equilibrium found by [`static_equilibrium`].
///
/// ```
/// use lagrangian::linear::{static_equilibrium, EquilibriumOptions};
/// use lagrangian::{DualScalar, Lagrangian};
/// use nalgebra::{vector, SVector};
///
/// /// A pendulum (m, l) under a trolley (mass mt) on a level frictionless rail: q = [x, θ].
/// /// Nothing holds x, so the equilibrium is θ = 0 for every x.
/// struct Trolley { mt: f64, m: f64, l: f64, g: f64 }
/// impl Lagrangian<2> for Trolley {
///     fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
///         qd[0] * qd[0] * (0.5 * (self.mt + self.m))
///             + qd[0] * qd[1] * q[1].cos() * (self.m * self.l)
///             + qd[1] * qd[1] * (0.5 * self.m * self.l * self.l)
///     }
///     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
///         -q[1].cos() * (self.m * self.g * self.l)
///     }
/// }
///
/// let (mt, m, l, g) = (4.0, 1.0, 2.0, 9.81);
/// let eq = static_equilibrium(
///     &Trolley { mt, m, l, g }, 0.0, &vector![0.7, 0.4], &EquilibriumOptions::default(),
/// )?;
/// assert!(eq.q[1].abs() < 1e-12); // hanging straight down
/// assert!((eq.q[0] - 0.7).abs() < 1e-12); // the free direction stays at the initial guess
/// assert_eq!(eq.free_directions, 1);
/// assert!(eq.residual.amax() < 1e-12);
/// assert!(eq.iterations > 0 && eq.iterations < 20);
/// // The linearisation there: K₂₂ = m g l, and the sway mode of the trolley–pendulum,
/// // ω² = (mt + m) g / (mt l), beside the rigid-body travel of the trolley.
/// let lin = &eq.linearization;
/// assert!((lin.stiffness[(1, 1)] - m * g * l).abs() < 1e-12);
/// assert!((lin.mass[(0, 1)] - m * l).abs() < 1e-12);
/// let modes = lin.undamped_modes()?;
/// assert_eq!(modes.rigid_body_count(), 1);
/// let sway = modes.elastic().next().unwrap();
/// assert!((sway.omega_squared - (mt + m) * g / (mt * l)).abs() < 1e-10);
/// # Ok::<(), lagrangian::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium<const N: usize> {
    /// The equilibrium coordinates.
    pub q: SVector<f64, N>,
    /// The residual `F(t, q, 0)` there: zero to rounding for the free coordinates, the holding
    /// reaction for the fixed ones.
    pub residual: SVector<f64, N>,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Directions of the free coordinates that the stiffness does not see (rigid-body
    /// directions: a crane's free slew, a hoist with its rope), from the last iteration.
    pub free_directions: usize,
    /// The scale of the forces the residual sums: the largest `|Q| + |h| + |∂Φ/∂q̇| + |∂U/∂q|`
    /// over the coordinates, at `q0` and every iterate (N or N·m).
    pub force_scale: f64,
    /// The largest residual of the free coordinates over [`force_scale`](Self::force_scale):
    /// at rounding level (≲ 1e-12) for an equilibrium the forces balance. An equilibrium whose
    /// residual is above 1e-8 of the forces is returned only where the residual is what one
    /// ulp of `q` changes (the forces vary linearly over it), else refused.
    pub relative_residual: f64,
    /// The linearisation at the equilibrium (for the modes).
    pub linearization: Linearization<N>,
}

/// The static equilibrium of `model` at time `t` near `q0`: `q̇ = q̈ = 0`, solved by Newton's
/// method with the exact stiffness and a line search.
///
/// ```
/// use lagrangian::linear::{static_equilibrium, EquilibriumOptions};
/// use lagrangian::{DualScalar, Lagrangian};
/// use nalgebra::{vector, SVector};
///
/// /// A mass m on a soft spring k₁ in series with a stiff spring k₂ (q = the two ends), and a
/// /// cubic hardening c₃ on the first: a non-linear equilibrium under gravity.
/// struct Hanging { m: f64, k1: f64, k2: f64, c3: f64, g: f64 }
/// impl Lagrangian<2> for Hanging {
///     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
///         (qd[0] * qd[0] + qd[1] * qd[1]) * (0.5 * self.m)
///     }
///     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
///         let e = q[1] - q[0];
///         q[0] * q[0] * (0.5 * self.k1) + q[0].powi(4) * (0.25 * self.c3)
///             + e * e * (0.5 * self.k2) + (q[0] + q[1]) * (self.m * self.g)
///     }
/// }
///
/// let s = Hanging { m: 1.0, k1: 10.0, k2: 1e4, c3: 50.0, g: 9.81 };
/// let eq = static_equilibrium(&s, 0.0, &vector![0.0, 0.0], &EquilibriumOptions::default())?;
/// // Spring 1 carries both weights (q points up, gravity down): k₁x + c₃x³ = −2mg.
/// let x = eq.q[0];
/// assert!((10.0 * x + 50.0 * x.powi(3) + 2.0 * 9.81).abs() < 1e-10);
/// // Spring 2 carries the lower mass: k₂(q₂ − q₁) = −mg.
/// assert!((1e4 * (eq.q[1] - eq.q[0]) + 9.81).abs() < 1e-10);
/// assert!(eq.iterations < 20 && eq.free_directions == 0);
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidOption`] for a fixed index out of range or a non-positive tolerance;
/// [`Error::NotConverged`] (with the last iterate and its residual) when the iterations run out
/// or the line search cannot reduce the residual; errors of [`linearize`] at an iterate.
pub fn static_equilibrium<L: Lagrangian<N> + ?Sized, const N: usize>(
    model: &L,
    t: f64,
    q0: &SVector<f64, N>,
    options: &EquilibriumOptions,
) -> Result<Equilibrium<N>, Error> {
    validate(options, N)?;
    let free: Vec<usize> = (0..N).filter(|i| !options.fixed.contains(i)).collect();
    let what = || format!("static equilibrium at t = {t}");
    let not_converged =
        |iterations, q: &SVector<f64, N>, r: f64, reason: &str| Error::NotConverged {
            what: what(),
            iterations,
            residual: r,
            last: q.iter().copied().collect(),
            reason: reason.into(),
        };

    let mut q = *q0;
    let (mut force, mut stiffness, mut scale) = rest_forces(model, t, &q)?;
    let mut norm = largest(&force, &free);
    let mut free_directions = 0;
    for iteration in 0..options.max_iterations {
        if norm <= options.residual_tolerance {
            return finish(model, t, q, force, iteration, free_directions, scale, &free);
        }
        let (step, nullity) = newton_step(&stiffness, &force, &free, options.rank_tolerance);
        free_directions = nullity;
        let small_step = step
            .iter()
            .all(|s| s.abs() <= options.step_tolerance * (1.0 + q.amax()));
        // Backtracking: the full Newton step first, halved until the residual falls.
        let mut alpha = 1.0;
        let accepted = loop {
            let trial = q + step * alpha;
            if let Ok((f, k, s)) = rest_forces(model, t, &trial) {
                let n = largest(&f, &free);
                if n.is_finite() && (n < norm || n == 0.0) {
                    break Some((trial, f, k, s, n));
                }
            }
            alpha *= 0.5;
            if alpha < 1e-10 || small_step {
                break None;
            }
        };
        let reduced = accepted.is_some();
        if let Some((trial, f, k, s, n)) = accepted {
            (q, force, stiffness, norm) = (trial, f, k, n);
            // The largest force seen on the way, q0's included: at the equilibrium of a
            // conservative system the net gradient is itself ~0.
            scale = scale.max(s);
        }
        if small_step {
            // Newton's step has vanished: either the residual is at its rounding floor (an
            // equilibrium), or the stiffness cannot see it (a load along a direction nothing
            // holds: no equilibrium).
            // With a regular stiffness a vanishing step *is* convergence: the residual is then
            // worth less than `step_tolerance` of displacement. (The net force alone cannot
            // tell: on a purely conservative system it is the gradient of U, whose size at the
            // equilibrium says nothing about the forces it balances.)
            if norm <= ROUNDING_FLOOR * scale
                || (free_directions == 0 && resolved(model, t, &q, &force, &stiffness, &free))
            {
                return finish(
                    model,
                    t,
                    q,
                    force,
                    iteration + 1,
                    free_directions,
                    scale,
                    &free,
                );
            }
            if free_directions == 0 {
                let ulp = q.iter().fold(0.0_f64, |m, v| m.max(v.next_up() - v));
                return Err(not_converged(
                    iteration + 1,
                    &q,
                    norm,
                    &format!(
                        "Newton's step vanished (below the resolution of q: at |q| = {} \
                         neighbouring doubles are {} apart) with the residual {} = {} of the \
                         forces' scale {}, and the forces do not vary linearly over one ulp of \
                         q there: no equilibrium can be resolved near this q (start from a q \
                         of the model's own scale)",
                        Short(q.amax()),
                        Short(ulp),
                        Short(norm),
                        Short(norm / scale),
                        Short(scale)
                    ),
                ));
            }
            return Err(not_converged(
                iteration + 1,
                &q,
                norm,
                "Newton's step vanished with the residual far above rounding: a force acts \
                 along a direction that nothing holds (a free coordinate is loaded), so there is \
                 no equilibrium; fix that coordinate, or check the forces",
            ));
        }
        if !reduced {
            return Err(not_converged(
                iteration + 1,
                &q,
                norm,
                "the line search could not reduce the residual along the Newton direction (no \
                 equilibrium nearby, or a singular stiffness the rank threshold does not see: \
                 try another initial guess, fix the free coordinates, or raise rank_tolerance)",
            ));
        }
    }
    Err(not_converged(
        options.max_iterations,
        &q,
        norm,
        "raise max_iterations, or start closer to the equilibrium",
    ))
}

/// The residual of an equilibrium at its rounding floor, relative to the forces it sums: far
/// above `f64::EPSILON` so that sums of many terms and ill-conditioned stiffness pass, far below
/// any load a model carries.
const ROUNDING_FLOOR: f64 = 1e-8;

fn validate(options: &EquilibriumOptions, n: usize) -> Result<(), Error> {
    if let Some(&i) = options.fixed.iter().find(|&&i| i >= n) {
        return Err(Error::invalid_option(
            "fixed",
            i as f64,
            format!("coordinate indices below N = {n}"),
        ));
    }
    for (name, v) in [
        ("step_tolerance", options.step_tolerance),
        ("rank_tolerance", options.rank_tolerance),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::invalid_option(name, v, "a finite value > 0"));
        }
    }
    if !(options.residual_tolerance.is_finite() && options.residual_tolerance >= 0.0) {
        return Err(Error::invalid_option(
            "residual_tolerance",
            options.residual_tolerance,
            "a finite value ≥ 0",
        ));
    }
    if options.max_iterations == 0 {
        return Err(Error::invalid_option(
            "max_iterations",
            0.0,
            "at least one iteration",
        ));
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn finish<L: Lagrangian<N> + ?Sized, const N: usize>(
    model: &L,
    t: f64,
    q: SVector<f64, N>,
    residual: SVector<f64, N>,
    iterations: usize,
    free_directions: usize,
    force_scale: f64,
    free: &[usize],
) -> Result<Equilibrium<N>, Error> {
    let norm = largest(&residual, free);
    let relative_residual = if norm == 0.0 { 0.0 } else { norm / force_scale };
    Ok(Equilibrium {
        q,
        residual,
        iterations,
        free_directions,
        force_scale,
        relative_residual,
        linearization: linearize(model, t, &q, &SVector::zeros())?,
    })
}

/// Whether a residual that Newton's step can no longer reduce is what the resolution of `q`
/// leaves: one ulp of each free coordinate changes the forces as the stiffness predicts (to
/// half of that change, beside the residuals themselves), and the residual is within a few
/// such changes. At `q = 1e300` with `U = sin q` an ulp is 1e284 and the forces change by
/// O(1), not by `K·ulp`: no equilibrium is resolved there.
fn resolved<L: Lagrangian<N> + ?Sized, const N: usize>(
    model: &L,
    t: f64,
    q: &SVector<f64, N>,
    force: &SVector<f64, N>,
    stiffness: &SMatrix<f64, N, N>,
    free: &[usize],
) -> bool {
    let mut floor = SVector::<f64, N>::zeros();
    for &i in free {
        let u = q[i].next_up() - q[i];
        let mut probe = *q;
        probe[i] += u;
        let Ok((f, _, _)) = rest_forces(model, t, &probe) else {
            return false;
        };
        for &r in free {
            // F(q + u·eᵢ) ≈ F(q) − K[:, i]·u.
            let predicted = -stiffness[(r, i)] * u;
            let change = f[r] - force[r];
            let slack = 0.5 * predicted.abs() + 2.0 * (force[r].abs() + f[r].abs());
            let off = (change - predicted).abs();
            if off.is_nan() || off > slack {
                return false;
            }
            floor[r] += predicted.abs();
        }
    }
    free.iter().all(|&r| force[r].abs() <= 4.0 * floor[r])
}

/// The largest residual among the free coordinates.
fn largest<const N: usize>(force: &SVector<f64, N>, free: &[usize]) -> f64 {
    free.iter().fold(0.0, |m: f64, &i| {
        if force[i].is_finite() {
            m.max(force[i].abs())
        } else {
            f64::INFINITY
        }
    })
}

/// The minimum-norm least-squares solution of `K_ff δq_f = F_f` over the free coordinates,
/// and the number of singular values below the rank threshold.
fn newton_step<const N: usize>(
    stiffness: &SMatrix<f64, N, N>,
    force: &SVector<f64, N>,
    free: &[usize],
    rank_tolerance: f64,
) -> (SVector<f64, N>, usize) {
    let k = DMatrix::from_fn(free.len(), free.len(), |a, b| stiffness[(free[a], free[b])]);
    let f = DVector::from_fn(free.len(), |a, _| force[free[a]]);
    let svd = k.svd(true, true);
    let sigma_max = svd.singular_values.max();
    let threshold = rank_tolerance * sigma_max;
    let free_directions = svd
        .singular_values
        .iter()
        .filter(|&&s| s <= threshold)
        .count();
    let mut step = SVector::<f64, N>::zeros();
    // F(q + δq) ≈ F − K δq with K = −∂F/∂q, so δq = K⁺F.
    if let Ok(x) = svd.solve(&f, threshold.max(f64::MIN_POSITIVE)) {
        for (a, &i) in free.iter().enumerate() {
            step[i] = x[a];
        }
    }
    (step, free_directions)
}
