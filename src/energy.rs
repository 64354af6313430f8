//! Energy books of a run: the work of the forces `Q`, the energy dissipated through `Φ`, the
//! work of the explicit time dependence and the jumps at restarts, computed from the model
//! itself along a [`Solution`], so that the balance
//!
//! ```text
//! h(t) − h(t0) = W_Q(t) − W_Φ(t) + W_t(t) + Σ ΔE_restarts
//! ```
//!
//! is one call ([`energy_balance`]). `h = q̇·∂T/∂q̇ − T + U` is Jacobi's energy function (`T + U`
//! for a `T` quadratic in `q̇` with no explicit time), and along any motion of Lagrange's
//! equations
//!
//! ```text
//! dh/dt = Q·q̇ − q̇·∂Φ/∂q̇ − ∂L/∂t,     L = T − U,
//! W_Q = ∫ Q·q̇ dt,   W_Φ = ∫ q̇·∂Φ/∂q̇ dt  (= ∫ 2Φ dt for Φ quadratic in q̇),   W_t = −∫ ∂L/∂t dt.
//! ```
//!
//! Each power is taken from the model's own `T`, `U`, `Φ` and `Q` ([`powers`]: `Q·q̇` from
//! [`Lagrangian::generalized_forces`], the other two as directional derivatives by dual
//! numbers), so nothing is typed twice. `W_t` is the energy fed in (or taken out) by whatever
//! the model prescribes in time inside `T` or `U` — a driven coordinate, a commanded stroke;
//! a time-dependent command inside `Q` is part of `W_Q`. At each restart of
//! [`Solver::simulate`](crate::integrate::Solver::simulate) (an event action that changed the
//! state: a kick, an impact) the books record `ΔE = h(after) − h(before)` with its time. Stop
//! times leave the state continuous and so make no jump.
//!
//! The integrals are Gauss–Legendre quadratures (5 points per step) on the solution's dense
//! output, so the run needs it (the default of
//! [`LagrangianProblem`](crate::integrate::LagrangianProblem)). Their error is that of the
//! interpolant, not of the quadrature: why, and what it is for each integrator, is in
//! [`docs/energy.md`]. The residual of the balance ([`EnergyBooks::residual`]) is then a
//! measure of the run's accuracy (it is zero for the exact motion) and a check that the
//! solution belongs to the model.
//!
//! ```
//! use lagrangian::energy::energy_balance;
//! use lagrangian::integrate::{Dopri5, LagrangianProblem, Options, Solver};
//! use lagrangian::{DualScalar, Lagrangian};
//! use nalgebra::{vector, SVector};
//!
//! /// m ẍ + c ẋ + k x = F₀ sin ωt.
//! struct Driven { m: f64, c: f64, k: f64, f0: f64, w: f64 }
//! impl Lagrangian<1> for Driven {
//!     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
//!         v[0] * v[0] * (0.5 * self.m)
//!     }
//!     fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
//!         q[0] * q[0] * (0.5 * self.k)
//!     }
//!     fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
//!         v[0] * v[0] * (0.5 * self.c)
//!     }
//!     fn generalized_forces<D: DualScalar>(&self, t: D, _q: &SVector<D, 1>, _v: &SVector<D, 1>) -> SVector<D, 1> {
//!         SVector::from([(t * self.w).sin() * self.f0])
//!     }
//! }
//!
//! let model = Driven { m: 1.0, c: 0.2, k: 4.0, f0: 1.0, w: 1.5 };
//! let problem = LagrangianProblem::new(0.0, vector![0.0], vector![0.0], 20.0)?;
//! let sol = Dopri5::new(Options::default().rtol(1e-10).atol(1e-10))?.simulate(&model, &problem)?;
//! let books = energy_balance(&model, &sol)?;
//! let last = books.len() - 1;
//! assert!(books.dissipated[last] > 0.0); // the damper only takes energy out
//! assert_eq!(books.explicit_time_work[last], 0.0); // T and U do not depend on t
//! // h(t) − h(0) = W_Q − W_Φ to the run's accuracy.
//! assert!(books.max_residual() < 1e-8 * books.scale);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! [`docs/energy.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/energy.md

use crate::error::Short;
use crate::integrate::{Segment, Solution};
use crate::{Dynamics, Error, Lagrangian};
use nalgebra::{SMatrix, SVector};
use num_dual::Dual64;

/// The three powers of the energy balance at one state (W), from the model's own `T`, `U`, `Φ`
/// and `Q`: `dh/dt = forces − dissipated + explicit_time` along a motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Powers {
    /// `Q·q̇`: the power of the non-conservative forces.
    pub forces: f64,
    /// `q̇·∂Φ/∂q̇`: the power taken out through the Rayleigh function (`2Φ` for `Φ` quadratic
    /// in `q̇`; ≥ 0 for any `Φ` convex in `q̇` with its minimum at rest).
    pub dissipated: f64,
    /// `−∂L/∂t = ∂U/∂t − ∂T/∂t` at fixed `(q, q̇)`: the power fed in by the explicit time
    /// dependence of `T` and `U` (prescribed motions and commands inside the energies).
    pub explicit_time: f64,
}

/// The powers of the energy balance of `model` at `(t, q, q̇)`: `Q·q̇` from
/// [`Lagrangian::generalized_forces`], `q̇·∂Φ/∂q̇` as the derivative of `Φ(t, q, q̇ + ε q̇)` and
/// `∂T/∂t`, `∂U/∂t` as derivatives in `t` alone, by dual numbers (exact to rounding). No heap
/// allocation; four evaluations of the model's functions. A NaN or infinite value of the model
/// comes through as it is ([`energy_balance`] refuses it, with its time).
///
/// ```
/// use lagrangian::energy::powers;
/// use lagrangian::{DualScalar, Lagrangian};
/// use nalgebra::{vector, SVector};
/// /// A spring whose anchor is moved as a(t) = sin t.
/// struct Moved;
/// impl Lagrangian<1> for Moved {
///     fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
///         v[0] * v[0] * 0.5
///     }
///     fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 1>) -> D {
///         let s = q[0] - t.sin();
///         s * s * 0.5
///     }
///     fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
///         v[0] * v[0] * 1.5
///     }
/// }
/// let p = powers(&Moved, 0.0, &vector![0.2], &vector![2.0]);
/// assert_eq!(p.forces, 0.0);
/// assert!((p.dissipated - 3.0 * 4.0).abs() < 1e-14); // 2Φ = 3 v²
/// assert!((p.explicit_time - (-(0.2 - 0.0) * 1.0)).abs() < 1e-15); // ∂U/∂t = −(q − a)·ȧ
/// ```
pub fn powers<L: Lagrangian<N> + ?Sized, const N: usize>(
    model: &L,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Powers {
    powers_by_coordinate(model, t, q, qd).0
}

/// [`powers`], and the power `Qᵢ q̇ᵢ` of each coordinate's force (which sum to `Q·q̇`).
fn powers_by_coordinate<L: Lagrangian<N> + ?Sized, const N: usize>(
    model: &L,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> (Powers, SVector<f64, N>) {
    let each = model.generalized_forces(t, q, qd).component_mul(qd);
    let forces = each.sum();
    let qc: SVector<Dual64, N> = q.map(Dual64::from);
    let qdc: SVector<Dual64, N> = qd.map(Dual64::from);
    let qd_dir = SVector::<Dual64, N>::from_fn(|i, _| Dual64::new(qd[i], qd[i]));
    let dissipated = model.dissipation(Dual64::from(t), &qc, &qd_dir).eps;
    let t_only = Dual64::new(t, 1.0);
    let dt_kinetic = model.kinetic_energy(t_only, &qc, &qdc).eps;
    let dt_potential = model.potential_energy(t_only, &qc).eps;
    let powers = Powers {
        forces,
        dissipated,
        explicit_time: dt_potential - dt_kinetic,
    };
    (powers, each)
}

/// The energy jump at one restart of a run ([`Solution::restarts`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyJump {
    /// Time of the restart.
    pub t: f64,
    /// Index of the event whose action changed the state.
    pub event: usize,
    /// `h` of the state before the action (J).
    pub before: f64,
    /// `h` of the state after it (J).
    pub after: f64,
}

impl EnergyJump {
    /// `ΔE = after − before` (J): positive if the action fed energy in (a kick along the
    /// motion), negative if it took some out (an inelastic impact).
    pub fn jump(&self) -> f64 {
        self.after - self.before
    }
}

/// The energy books of a run at every entry of [`Solution::t`] ([`energy_balance`]): each
/// vector has one value per entry, the integrals from the start of the run `t0`.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyBooks {
    /// The solution's times.
    pub t: Vec<f64>,
    /// Jacobi's energy function `h = q̇·∂T/∂q̇ − T + U` of the state at each time (J).
    pub energy: Vec<f64>,
    /// `h` of the initial state, at `t0` (J).
    pub initial_energy: f64,
    /// `W_Q = ∫ Q·q̇ dt`: the work of the non-conservative forces (J).
    pub work_of_forces: Vec<f64>,
    /// `W_Φ = ∫ q̇·∂Φ/∂q̇ dt`: the energy dissipated through the Rayleigh function (J).
    pub dissipated: Vec<f64>,
    /// `W_t = −∫ ∂L/∂t dt`: the work of the explicit time dependence of `T` and `U` (J).
    pub explicit_time_work: Vec<f64>,
    /// `Σ ΔE` of the restarts up to each time (J); at a restart's time, the entry holding the
    /// state before the action excludes its jump and the one after includes it.
    pub jumps: Vec<f64>,
    /// Every restart's jump, in the run's order.
    pub restart_jumps: Vec<EnergyJump>,
    /// The work of each coordinate's force over the whole run, `∫ Qᵢ q̇ᵢ dt` for `i = 0 … N−1`
    /// (J): which drive fed energy in and which brake or friction took it out. They sum to the
    /// last [`work_of_forces`](Self::work_of_forces).
    pub work_by_coordinate: Vec<f64>,
    /// The energy that moves in the run, against which the residual is measured (J): the
    /// largest of `T`, `|h − h(t0)|`, `|W_Q|`, `W_Φ`, `|W_t|` over the run and `Σ|ΔE|`. The
    /// datum of `U` is arbitrary and does not enter (a crane's `m g z` is not energy that flows).
    pub scale: f64,
}

impl EnergyBooks {
    /// Number of entries.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no entries (never, for books [`energy_balance`] returned).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The residual of the balance at entry `i`,
    /// `h(tᵢ) − h(t0) − W_Q + W_Φ − W_t − Σ ΔE` (J): zero for the exact motion of the model.
    ///
    /// # Panics
    /// If `i ≥ len()`, like slice indexing.
    pub fn residual(&self, i: usize) -> f64 {
        self.energy[i] - self.initial_energy - self.work_of_forces[i] + self.dissipated[i]
            - self.explicit_time_work[i]
            - self.jumps[i]
    }

    /// The largest `|residual|` over the run (J).
    pub fn max_residual(&self) -> f64 {
        (0..self.len()).fold(0.0, |m, i| m.max(self.residual(i).abs()))
    }

    /// [`max_residual`](Self::max_residual) divided by [`scale`](Self::scale) (or by 1 J if
    /// nothing moved), to compare with a tolerance.
    pub fn relative_residual(&self) -> f64 {
        self.max_residual() / if self.scale > 0.0 { self.scale } else { 1.0 }
    }
}

/// 5-point Gauss–Legendre nodes on [−1, 1] and weights (exact for degree ≤ 9).
const GAUSS: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// The integrals `[W_Q, W_Φ, W_t]` over `[a, b]` of the run's time `s` on one step's
/// interpolant (`t = σ s`, `dt = σ ds`), and the work of each coordinate's force `∫ Qᵢ q̇ᵢ dt`.
fn step_integrals<L: Lagrangian<N> + ?Sized, const N: usize>(
    model: &L,
    seg: &Segment<N, 2>,
    a: f64,
    b: f64,
    sigma: f64,
) -> Result<([f64; 3], SVector<f64, N>), Error> {
    let mut out = [0.0; 3];
    let mut by_coordinate = SVector::<f64, N>::zeros();
    if b <= a {
        return Ok((out, by_coordinate));
    }
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    for (node, w) in GAUSS {
        let s = mid + half * node;
        let x: SMatrix<f64, N, 2> = seg.eval(s);
        let q: SVector<f64, N> = x.fixed_columns::<1>(0).into_owned();
        let qd: SVector<f64, N> = x.fixed_columns::<1>(1).into_owned();
        let (p, each) = powers_by_coordinate(model, sigma * s, &q, &qd);
        let values = [p.forces, p.dissipated, p.explicit_time];
        if let Some(j) = values.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                t: sigma * s,
                quantity: format!(
                    "{} = {} in the energy books",
                    [
                        "power of the forces Q·q̇",
                        "dissipated power q̇·∂Φ/∂q̇",
                        "−∂L/∂t"
                    ][j],
                    values[j]
                ),
            });
        }
        for (o, v) in out.iter_mut().zip(values) {
            *o += sigma * half * w * v;
        }
        by_coordinate += each * (sigma * half * w);
    }
    Ok((out, by_coordinate))
}

/// Jacobi's energy function and the kinetic energy of a `[q | q̇]` state.
fn energy_of<L: Lagrangian<N> + ?Sized, const N: usize>(
    model: &L,
    t: f64,
    x: &SMatrix<f64, N, 2>,
) -> Result<(f64, f64), Error> {
    let q: SVector<f64, N> = x.fixed_columns::<1>(0).into_owned();
    let qd: SVector<f64, N> = x.fixed_columns::<1>(1).into_owned();
    let e = model.energy(t, &q, &qd);
    if !(e.jacobi.is_finite() && e.kinetic.is_finite()) {
        return Err(Error::NonFinite {
            t,
            quantity: format!(
                "energy h = {} (T = {}) in the energy books",
                e.jacobi, e.kinetic
            ),
        });
    }
    Ok((e.jacobi, e.kinetic))
}

/// The energy books of `solution`, a run of `model` ([`Solver::simulate`], forward or
/// backward, with restarts or not; the partial solution of a failed run too): `h`, `W_Q`,
/// `W_Φ`, `W_t` and the restart jumps at every entry of [`Solution::t`], integrated along the
/// solution's dense output (see the [module](self) and [`docs/energy.md`]). The solution's steps
/// are used as they are: nothing is integrated again.
///
/// A solution of another model (or with states the model did not produce) shows as a residual
/// of the size of the discrepancy.
///
/// # Errors
/// [`Error::InvalidOption`] named `dense_output` if the solution has steps but no dense output
/// (a [`Problem`](crate::integrate::Problem) without `dense_output(true)`, or a
/// [`LagrangianProblem`](crate::integrate::LagrangianProblem) with `dense_output(false)`), or
/// named `solution` if it has no entries; [`Error::NonFinite`] (with its time) if a power or an
/// energy of the model is NaN or infinite along the run.
///
/// [`Solver::simulate`]: crate::integrate::Solver::simulate
/// [`docs/energy.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/energy.md
pub fn energy_balance<L: Lagrangian<N> + ?Sized, const N: usize>(
    model: &L,
    solution: &Solution<N, 2>,
) -> Result<EnergyBooks, Error> {
    let sol = solution;
    let n = sol.t.len();
    if n == 0 {
        return Err(Error::invalid_option(
            "solution",
            0.0,
            "a solution with at least one entry in t (this one is empty: the run integrated nothing)",
        ));
    }
    let sigma = if sol.reversed { -1.0 } else { 1.0 };
    let (s0, s_end, _) =
        sol.span
            .unwrap_or((sol.run_time(sol.t[0]), sol.run_time(sol.t[0]), sol.x[0]));
    if s_end != s0 && (!sol.dense_output || sol.segments.is_empty()) {
        return Err(Error::invalid_option(
            "dense_output",
            0.0,
            format!(
                "a solution with dense output (the energy books integrate along it over [{}, {}]): \
                 LagrangianProblem keeps it by default, Problem::dense_output(true) asks for it",
                Short(sigma * s0),
                Short(sigma * s_end)
            ),
        ));
    }
    let x_start = sol.segments.first().map_or(sol.x[0], |seg| seg.c[0]);
    let (initial_energy, _) = energy_of(model, sigma * s0, &x_start)?;

    let mut restart_jumps = Vec::with_capacity(sol.restarts.len());
    for r in &sol.restarts {
        let (before, _) = energy_of(model, r.t, &r.before)?;
        let (after, _) = energy_of(model, r.t, &r.after)?;
        restart_jumps.push(EnergyJump {
            t: r.t,
            event: r.index,
            before,
            after,
        });
    }

    let mut books = EnergyBooks {
        t: sol.t.clone(),
        energy: Vec::with_capacity(n),
        initial_energy,
        work_of_forces: Vec::with_capacity(n),
        dissipated: Vec::with_capacity(n),
        explicit_time_work: Vec::with_capacity(n),
        jumps: Vec::with_capacity(n),
        restart_jumps,
        work_by_coordinate: Vec::new(),
        scale: 0.0,
    };
    let mut acc = [0.0; 3];
    let mut by_coordinate = SVector::<f64, N>::zeros();
    let mut row = 0;
    // The integrals at every row inside a step, then the step's whole integral. A step ends
    // where the next one starts (a restart starts a new step inside the old one's last
    // interval, at the crossing) or at the end of the run.
    let push_rows = |upto: f64,
                     seg: Option<(&Segment<N, 2>, f64)>,
                     acc: &[f64; 3],
                     row: &mut usize,
                     books: &mut EnergyBooks|
     -> Result<(), Error> {
        while *row < n && sol.run_time(sol.t[*row]) <= upto {
            let part = match seg {
                Some((seg, a)) => {
                    step_integrals(model, seg, a, sol.run_time(sol.t[*row]).max(a), sigma)?.0
                }
                None => [0.0; 3],
            };
            books.work_of_forces.push(acc[0] + part[0]);
            books.dissipated.push(acc[1] + part[1]);
            books.explicit_time_work.push(acc[2] + part[2]);
            *row += 1;
        }
        Ok(())
    };
    for (m, seg) in sol.segments.iter().enumerate() {
        let a = seg.t0;
        let next = sol.segments.get(m + 1).map_or(s_end, |s| s.t0);
        let b = (seg.t0 + seg.h).min(next).min(s_end);
        push_rows(b, Some((seg, a)), &acc, &mut row, &mut books)?;
        let (whole, each) = step_integrals(model, seg, a, b, sigma)?;
        acc.iter_mut().zip(whole).for_each(|(x, y)| *x += y);
        by_coordinate += each;
    }
    books.work_by_coordinate = by_coordinate.as_slice().to_vec();
    push_rows(f64::INFINITY, None, &acc, &mut row, &mut books)?;

    // Energies and the restarts' jumps, row by row.
    let mut k = 0;
    let mut jump_sum = 0.0;
    let mut kinetic_max = 0.0_f64;
    for i in 0..n {
        let (t, x) = (sol.t[i], &sol.x[i]);
        let s = sol.run_time(t);
        while let Some(r) = sol.restarts.get(k) {
            let sr = sol.run_time(r.t);
            if s > sr || (s == sr && *x != r.before) {
                jump_sum += books.restart_jumps[k].jump();
                k += 1;
            } else {
                break;
            }
        }
        let (h, kinetic) = energy_of(model, t, x)?;
        kinetic_max = kinetic_max.max(kinetic.abs());
        books.energy.push(h);
        books.jumps.push(jump_sum);
    }
    let moved = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let energy_change = books
        .energy
        .iter()
        .fold(0.0_f64, |m, h| m.max((h - initial_energy).abs()));
    let jumps_total: f64 = books.restart_jumps.iter().map(|j| j.jump().abs()).sum();
    books.scale = [
        kinetic_max,
        energy_change,
        moved(&books.work_of_forces),
        moved(&books.dissipated),
        moved(&books.explicit_time_work),
        jumps_total,
    ]
    .iter()
    .fold(0.0_f64, |m, x| m.max(*x));
    Ok(books)
}
