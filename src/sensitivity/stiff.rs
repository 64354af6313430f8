//! Rodas4 on the forward sensitivities with the exact augmented Jacobian, sharing one
//! factorisation of the iteration matrix across the `P` sensitivity blocks.
//!
//! For the state `[x | S₁ … S_P]` (`x = [q | v]`, `Sₖ = ∂x/∂pₖ`) with `ẋ = f`, `Ṡₖ = J Sₖ + ∂f/∂pₖ`,
//! the Jacobian is block lower triangular with `J` on the diagonal,
//!
//! ```text
//! J_aug = [[J, 0, …, 0], [H₁, J, 0, …], …, [H_P, 0, …, J]],   Hₖ = ∂(J Sₖ + ∂f/∂pₖ)/∂x,
//! ```
//!
//! so the stage equations `(I/(hγ) − J_aug) k = r` are solved by block forward substitution:
//! the state block with the one factorisation of `E = I/(hγ) − J` (its second-order reduction to
//! `N × N`), then each sensitivity block with the same factorisation, `E kₖ = rₖ + Hₖ k_x`. The
//! method is then Rodas4 applied exactly to the augmented system (a Rosenbrock method needs the
//! exact Jacobian for its order): `Hₖ·k_x` (only the `q̇`-rows are non-zero) comes, for all `k` at
//! once, from one evaluation with a nested dual number — an outer one along `k_x` around the
//! inner `P`-component one of the sensitivity directions — per stage, and `∂(δₖq̈)/∂t` from one
//! such evaluation along `t` per step.

use super::run::Sensitivities;
use super::{acceleration_tangents, parametric_equations_of_motion, Parametric, Seeds};
use crate::integrate::{
    Derivatives, Failure, OdeSystem, Problem, Rodas4, SecondOrderJacobian, Solution, Stats,
    StepJacobian,
};
use crate::{DualScalar, Error};
use nalgebra::{Const, SMatrix, SVector};
use num_dual::{Derivative, Dual, DualVec};

type Inner<const P: usize> = DualVec<f64, Const<P>>;
type Outer<const P: usize> = Dual<Inner<P>>;

/// `M a = F` in the arithmetic of `S` (Gaussian elimination without pivoting, `M` symmetric
/// positive definite), so that every derivative the scalar carries passes through the solve.
/// `None` if a pivot's real part is not positive.
fn solve_spd<S: DualScalar, const N: usize>(
    mut m: SMatrix<S, N, N>,
    mut f: SVector<S, N>,
) -> Option<SVector<S, N>> {
    for k in 0..N {
        let piv = m[(k, k)];
        if piv.re().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        for i in k + 1..N {
            let l = m[(i, k)] / piv;
            for j in k..N {
                let mkj = m[(k, j)];
                m[(i, j)] -= l * mkj;
            }
            let fk = f[k];
            f[i] -= l * fk;
        }
    }
    for k in (0..N).rev() {
        let mut s = f[k];
        for j in k + 1..N {
            s -= m[(k, j)] * f[j];
        }
        f[k] = s / m[(k, k)];
    }
    Some(f)
}

/// The derivative along one direction `(δt, δq, δq̇)` of `q̈` and of the `P` sensitivity
/// right-hand sides `δₖq̈` at `(t, x)`: an outer `Dual64`-like number around the inner
/// `P`-component one, the accelerations solved in that arithmetic. Returns `(J·δ, [Hₖ·δ])` as
/// an `N`-vector and an `N × P` matrix.
fn second_directional<M, const N: usize, const P: usize, const C: usize>(
    sys: &Sensitivities<'_, M, N, P, C>,
    t: f64,
    x: &SMatrix<f64, N, C>,
    (dt, dq, dqd): (f64, &SVector<f64, N>, &SVector<f64, N>),
) -> Result<(SVector<f64, N>, SMatrix<f64, N, P>), Error>
where
    M: Parametric<N, P> + ?Sized,
{
    let s = sys.split(x);
    let inner = |re: f64, row: SVector<f64, P>| Inner::<P>::new(re, Derivative::some(row));
    let q = SVector::<Outer<P>, N>::from_fn(|i, _| {
        Outer::new(
            inner(s.q[i], s.dq_dp.row(i).transpose()),
            Inner::from_re(dq[i]),
        )
    });
    let qd = SVector::<Outer<P>, N>::from_fn(|i, _| {
        Outer::new(
            inner(s.qd[i], s.dqd_dp.row(i).transpose()),
            Inner::from_re(dqd[i]),
        )
    });
    let p = SVector::<Outer<P>, P>::from_fn(|k, _| {
        Outer::from_re(Inner::<P>::from_re(sys.parameters()[k]).derivative(k))
    });
    let tt = Outer::new(Inner::<P>::from_re(t), Inner::from_re(dt));
    let eom = parametric_equations_of_motion(sys.model(), &p, tt, &q, &qd);
    let m = eom.mass_matrix;
    let a = solve_spd(m, eom.forcing())
        .ok_or_else(|| crate::spd::not_positive_definite(t, &m.map(|x| x.re.re)))?;
    let mut jd = SVector::<f64, N>::zeros();
    let mut hd = SMatrix::<f64, N, P>::zeros();
    for i in 0..N {
        jd[i] = a[i].eps.re;
        if let Some(e) = &a[i].eps.eps.0 {
            hd.set_row(i, &e.transpose());
        }
    }
    if jd.iter().chain(hd.iter()).all(|v| v.is_finite()) {
        Ok((jd, hd))
    } else {
        Err(Error::NonFinite {
            t,
            quantity: "second derivative of q̈ (Rodas4's sensitivity Jacobian)".into(),
        })
    }
}

/// The augmented Jacobian at one step's start `(t, x)`: the state's (second-order) one, and the
/// coupling blocks `Hₖ`, applied on demand — `Hₖ·δ` for all `k` is one directional pass — rather
/// than formed (`N × N × P` entries, and a nested dual over all of `q` or `q̇` whose values
/// would not fit a thread's stack for the machines).
pub(crate) struct AugmentedJacobian<
    's,
    'a,
    M: ?Sized,
    const N: usize,
    const P: usize,
    const C: usize,
> {
    state: SecondOrderJacobian<N>,
    sys: &'s Sensitivities<'a, M, N, P, C>,
    t: f64,
    x: SMatrix<f64, N, C>,
}

pub(crate) struct AugmentedFactored<
    's,
    'a,
    M: ?Sized,
    const N: usize,
    const P: usize,
    const C: usize,
> {
    state: <SecondOrderJacobian<N> as StepJacobian<N, 2>>::Factored,
    sign: f64,
    sys: &'s Sensitivities<'a, M, N, P, C>,
    t: f64,
    x: SMatrix<f64, N, C>,
}

/// `σ·[Hₖ·(δq, δq̇)]` for every `k` (NaN if it cannot be evaluated: the stage then fails and the
/// step is retried smaller, as for a non-finite right-hand side).
fn coupling<M, const N: usize, const P: usize, const C: usize>(
    sys: &Sensitivities<'_, M, N, P, C>,
    t: f64,
    x: &SMatrix<f64, N, C>,
    sign: f64,
    d: &SMatrix<f64, N, 2>,
) -> SMatrix<f64, N, P>
where
    M: Parametric<N, P> + ?Sized,
{
    let (dq, dqd) = (d.column(0).into_owned(), d.column(1).into_owned());
    match second_directional(sys, t, x, (0.0, &dq, &dqd)) {
        Ok((_, h)) => h * sign,
        Err(_) => SMatrix::from_element(f64::NAN),
    }
}

/// Columns `(i, j)` of `m` as an `N × 2` block.
fn pair<const N: usize, const C: usize>(
    m: &SMatrix<f64, N, C>,
    i: usize,
    j: usize,
) -> SMatrix<f64, N, 2> {
    SMatrix::<f64, N, 2>::from_columns(&[m.column(i).into_owned(), m.column(j).into_owned()])
}

fn put<const N: usize, const C: usize>(
    m: &mut SMatrix<f64, N, C>,
    i: usize,
    j: usize,
    b: &SMatrix<f64, N, 2>,
) {
    m.set_column(i, &b.column(0));
    m.set_column(j, &b.column(1));
}

impl<'s, 'a, M, const N: usize, const P: usize, const C: usize> StepJacobian<N, C>
    for AugmentedJacobian<'s, 'a, M, N, P, C>
where
    M: Parametric<N, P> + ?Sized,
{
    type Factored = AugmentedFactored<'s, 'a, M, N, P, C>;
    fn is_finite(&self) -> bool {
        StepJacobian::<N, 2>::is_finite(&self.state)
    }
    fn times(&self, v: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        let vx = pair(v, 0, 1);
        let h = coupling(self.sys, self.t, &self.x, self.state.sign, &vx);
        let mut out = SMatrix::<f64, N, C>::zeros();
        put(&mut out, 0, 1, &self.state.times(&vx));
        for k in 0..P {
            let mut b = self.state.times(&pair(v, 2 + k, 2 + P + k));
            b.set_column(1, &(b.column(1) + h.column(k)));
            put(&mut out, 2 + k, 2 + P + k, &b);
        }
        out
    }
    fn factor(&self, h: f64) -> Option<Self::Factored> {
        Some(AugmentedFactored {
            state: StepJacobian::<N, 2>::factor(&self.state, h)?,
            sign: self.state.sign,
            sys: self.sys,
            t: self.t,
            x: self.x,
        })
    }
    /// Block forward substitution with the one factorisation: `E k_x = r_x`, then
    /// `E kₖ = rₖ + σHₖ k_x` for every `k`.
    fn solve(f: &Self::Factored, rhs: SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        let kx = SecondOrderJacobian::<N>::solve(&f.state, pair(&rhs, 0, 1));
        let h = coupling(f.sys, f.t, &f.x, f.sign, &kx);
        let mut out = SMatrix::<f64, N, C>::zeros();
        put(&mut out, 0, 1, &kx);
        for k in 0..P {
            let mut r = pair(&rhs, 2 + k, 2 + P + k);
            r.set_column(1, &(r.column(1) + h.column(k)));
            put(
                &mut out,
                2 + k,
                2 + P + k,
                &SecondOrderJacobian::<N>::solve(&f.state, r),
            );
        }
        out
    }
    fn negated(self) -> Self {
        Self {
            state: StepJacobian::<N, 2>::negated(self.state),
            ..self
        }
    }
}

struct Stiff<'s, 'a, M: ?Sized, const N: usize, const P: usize, const C: usize>(
    &'s Sensitivities<'a, M, N, P, C>,
);

impl<'s, 'a, M, const N: usize, const P: usize, const C: usize> Derivatives<N, C>
    for Stiff<'s, 'a, M, N, P, C>
where
    M: Parametric<N, P> + ?Sized,
{
    type Jacobian = AugmentedJacobian<'s, 'a, M, N, P, C>;
    fn rhs(&self, t: f64, x: &SMatrix<f64, N, C>) -> Result<SMatrix<f64, N, C>, Error> {
        self.0.rhs(t, x)
    }
    // The sensitivity system keeps `OdeSystem::project`'s default (no invariant manifold):
    // a constrained model's projection would have to carry its tangent into the sensitivity
    // columns as well, which the forward sensitivities do not do.
    fn project(&self, t: f64, x: &mut SMatrix<f64, N, C>) -> Result<bool, Error> {
        self.0.project(t, x)
    }
    fn derivatives(
        &self,
        t: f64,
        x: &SMatrix<f64, N, C>,
        _f0: &SMatrix<f64, N, C>,
        _stats: &mut Stats,
    ) -> Result<(Self::Jacobian, SMatrix<f64, N, C>), Error> {
        // J_q and J_v: two first-order passes seeded on q and on q̇.
        let q = x.column(0).into_owned();
        let qd = x.column(1).into_owned();
        let mut seeds = Seeds::<N, P, N>::zeros();
        seeds.q = SMatrix::identity();
        let (_, jq) =
            acceleration_tangents(self.0.model(), self.0.parameters(), t, &q, &qd, &seeds)?;
        let mut seeds = Seeds::<N, P, N>::zeros();
        seeds.qd = SMatrix::identity();
        let (_, jv) =
            acceleration_tangents(self.0.model(), self.0.parameters(), t, &q, &qd, &seeds)?;
        // ∂q̈/∂t and ∂(δₖq̈)/∂t: one nested pass along t.
        let zero = SVector::<f64, N>::zeros();
        let (at, ht) = second_directional(self.0, t, x, (1.0, &zero, &zero))?;
        let mut ft = SMatrix::<f64, N, C>::zeros();
        ft.set_column(1, &at);
        ft.fixed_columns_mut::<P>(2 + P).copy_from(&ht);
        Ok((
            AugmentedJacobian {
                state: SecondOrderJacobian {
                    wrt_q: jq,
                    wrt_v: jv,
                    sign: 1.0,
                },
                sys: self.0,
                t,
                x: *x,
            },
            ft,
        ))
    }
}

/// Rodas4 on the forward sensitivities with the exact augmented Jacobian (see the module
/// documentation): the stiff counterpart of solving [`Sensitivities`] with Dopri5, with the
/// same events, stop times, dense output and failure handling. Its error control covers the
/// sensitivities as well as the state.
///
/// # Errors
/// As [`Solver::solve`](crate::integrate::Solver::solve).
pub fn solve_rodas4<M, const N: usize, const P: usize, const C: usize>(
    solver: &Rodas4,
    system: &Sensitivities<'_, M, N, P, C>,
    problem: &Problem<'_, N, C>,
) -> Result<Solution<N, C>, Failure<N, C>>
where
    M: Parametric<N, P> + ?Sized,
{
    solver.run(&Stiff(system), problem)
}
