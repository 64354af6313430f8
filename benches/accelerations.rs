//! Cost of `accelerations`: the generic AD path (Hessian of T), the structured `kinematics` path
//! (positions with duals), the rigid-body path `bodies` with the bobs as point bodies (positions
//! in space), and a hand-derived closed form, on planar pendulum chains.
//!
//! Chains of N = 2, 4, 8, 16, 32, all three paths at every N. N = 32 is cheap to build although
//! the generic path's `Dual2SVec<f64, 32>` carries a 32 × 32 Hessian (8 KiB) in every value: on
//! the shared 2-core machine, alternating the two versions of this file, the bench crate compiled
//! in 3.8–4.2 s with N ≤ 16 and 4.7–5.7 s with N = 32 (`cargo bench -p lagrangian-benches --bench accelerations
//! --no-run` after a change to this file, the library already built; to rerun, time it at
//! commit 4d133d9 and at its parent with N = 32 removed). The run needs between 768 KiB and
//! 1 MiB of stack (it overflows under `ulimit -s 768`, passes under `ulimit -s 1024`), within the
//! 8 MiB of the main thread and the 2 MiB of a spawned one.
//!
//! Run: `cargo bench -p lagrangian-benches --bench accelerations`, then `python3 benches/scaling_fit.py` for the table
//! and the growth exponents.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use lagrangian::bodies::{self, BodyPose, Inertia, RigidBodies};
use lagrangian::kinematics::{self, Kinematics};
use lagrangian::{DualScalar, Dynamics, EquationsOfMotion, Lagrangian};
use nalgebra::{SMatrix, SVector, Vector3};
use std::hint::black_box;

/// A planar chain of `N` point masses on massless links, angles from the downward vertical.
/// With `STRUCTURED` the kinetic energy comes from the positions through `kinematics`.
struct Chain<const N: usize, const STRUCTURED: bool> {
    m: [f64; N],
    l: [f64; N],
    g: f64,
}

impl<const N: usize, const S: bool> Chain<N, S> {
    fn new() -> Self {
        Self {
            m: [1.0; N],
            l: [0.5; N],
            g: 9.81,
        }
    }
}

/// Positions of the N bobs as 2N kinetic coordinates (x₁, y₁, x₂, y₂, …). `K = 2N` must be
/// spelled out because const generics cannot compute it.
fn bob_positions<D: DualScalar, const N: usize, const K: usize>(
    l: &[f64; N],
    q: &SVector<D, N>,
) -> SVector<D, K> {
    let mut y = SVector::<D, K>::from_element(D::zero());
    let (mut x, mut z) = (D::zero(), D::zero());
    for i in 0..N {
        x += q[i].sin() * l[i];
        z -= q[i].cos() * l[i];
        y[2 * i] = x;
        y[2 * i + 1] = z;
    }
    y
}

macro_rules! chain_impls {
    ($n:literal, $k:literal) => {
        impl Kinematics<$n, $k> for Chain<$n, true> {
            fn weights(&self) -> SVector<f64, $k> {
                SVector::from_fn(|k, _| self.m[k / 2])
            }
            fn coordinates<D: DualScalar>(&self, _t: D, q: &SVector<D, $n>) -> SVector<D, $k> {
                bob_positions::<D, $n, $k>(&self.l, q)
            }
        }
        impl Lagrangian<$n> for Chain<$n, true> {
            fn kinetic_energy<D: DualScalar>(
                &self,
                t: D,
                q: &SVector<D, $n>,
                qd: &SVector<D, $n>,
            ) -> D {
                kinematics::kinetic_energy(self, t, q, qd)
            }
            fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, $n>) -> D {
                let y = bob_positions::<D, $n, $k>(&self.l, q);
                (0..$n).fold(D::zero(), |u, i| u + y[2 * i + 1] * (self.m[i] * self.g))
            }
            fn equations_of_motion<S: DualScalar>(
                &self,
                t: S,
                q: &SVector<S, $n>,
                qd: &SVector<S, $n>,
            ) -> EquationsOfMotion<$n, S> {
                kinematics::equations_of_motion(self, t, q, qd)
            }
        }
        impl Lagrangian<$n> for Chain<$n, false> {
            fn kinetic_energy<D: DualScalar>(
                &self,
                _t: D,
                q: &SVector<D, $n>,
                qd: &SVector<D, $n>,
            ) -> D {
                // Bob velocities written out: ẋᵢ = Σⱼ≤ᵢ lⱼ θ̇ⱼ cos θⱼ, ẏᵢ = Σⱼ≤ᵢ lⱼ θ̇ⱼ sin θⱼ.
                let (mut vx, mut vy, mut t2) = (D::zero(), D::zero(), D::zero());
                for i in 0..$n {
                    vx += qd[i] * q[i].cos() * self.l[i];
                    vy += qd[i] * q[i].sin() * self.l[i];
                    t2 += (vx * vx + vy * vy) * self.m[i];
                }
                t2 * 0.5
            }
            fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, $n>) -> D {
                let y = bob_positions::<D, $n, $k>(&self.l, q);
                (0..$n).fold(D::zero(), |u, i| u + y[2 * i + 1] * (self.m[i] * self.g))
            }
        }
    };
}
chain_impls!(2, 4);
chain_impls!(4, 8);
chain_impls!(8, 16);
chain_impls!(16, 32);
chain_impls!(32, 64);

/// The same chain on the rigid-body path: each bob a point body at (x, 0, z), `U` differentiated
/// on its own as in the `kinematics` chain.
struct BodyChain<const N: usize> {
    chain: Chain<N, true>,
    parts: [Inertia; N],
}

impl<const N: usize> BodyChain<N> {
    fn new() -> Self {
        let chain = Chain::new();
        let parts = std::array::from_fn(|i| Inertia::point(chain.m[i]).expect("a mass"));
        Self { chain, parts }
    }
}

impl<const N: usize> RigidBodies<N, N> for BodyChain<N> {
    fn inertias(&self) -> &[Inertia; N] {
        &self.parts
    }
    fn poses<D: DualScalar>(&self, _t: D, q: &SVector<D, N>) -> [BodyPose<D>; N] {
        let (mut x, mut z) = (D::zero(), D::zero());
        std::array::from_fn(|i| {
            x += q[i].sin() * self.chain.l[i];
            z -= q[i].cos() * self.chain.l[i];
            BodyPose {
                position: Vector3::new(x, D::zero(), z),
                rotation: None,
            }
        })
    }
}

impl<const N: usize> Lagrangian<N> for BodyChain<N> {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, N>, qd: &SVector<D, N>) -> D {
        bodies::kinetic_energy(self, t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, N>) -> D {
        self.poses(t, q)
            .iter()
            .zip(&self.chain.m)
            .fold(D::zero(), |u, (p, m)| {
                u + p.position[2] * (m * self.chain.g)
            })
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, N>,
        qd: &SVector<S, N>,
    ) -> EquationsOfMotion<N, S> {
        bodies::equations_of_motion(self, t, q, qd)
    }
}

/// The textbook closed form of an N-chain: Mᵢⱼ = μᵢⱼ lᵢlⱼ cos(θᵢ − θⱼ),
/// hᵢ = Σⱼ μᵢⱼ lᵢlⱼ sin(θᵢ − θⱼ) θ̇ⱼ², ∂U/∂θᵢ = μᵢᵢ g lᵢ sin θᵢ with μᵢⱼ = Σₖ≥max(i,j) mₖ.
fn closed_form<const N: usize>(
    c: &Chain<N, false>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> SVector<f64, N> {
    let mut tail = [0.0; N];
    let mut acc = 0.0;
    for i in (0..N).rev() {
        acc += c.m[i];
        tail[i] = acc;
    }
    let (s, co) = (q.map(f64::sin), q.map(f64::cos));
    let mut m = SMatrix::<f64, N, N>::zeros();
    let mut rhs = SVector::<f64, N>::zeros();
    for i in 0..N {
        for j in 0..N {
            let mu = tail[i.max(j)] * c.l[i] * c.l[j];
            // cos(θi−θj), sin(θi−θj) from the sines and cosines computed once.
            let cij = co[i] * co[j] + s[i] * s[j];
            let sij = s[i] * co[j] - co[i] * s[j];
            m[(i, j)] = mu * cij;
            rhs[i] -= mu * sij * qd[j] * qd[j];
        }
        rhs[i] -= tail[i] * c.g * c.l[i] * s[i];
    }
    // Through the crate's own solve (finite checks and LDLᵀ), as the AD paths, so that the
    // ratios measure the derivation alone.
    EquationsOfMotion {
        mass_matrix: m,
        velocity_terms: SVector::zeros(),
        dissipation_forces: SVector::zeros(),
        potential_gradient: SVector::zeros(),
        generalized_forces: rhs,
        kinetic_energy: 0.0,
        potential_energy: 0.0,
        dissipation: 0.0,
    }
    .accelerations(0.0)
    .expect("chain mass matrix is SPD")
}

fn state<const N: usize>() -> (SVector<f64, N>, SVector<f64, N>) {
    (
        SVector::from_fn(|i, _| 0.3 + 0.1 * i as f64),
        SVector::from_fn(|i, _| 0.5 - 0.07 * i as f64),
    )
}

macro_rules! bench_n {
    ($group:expr, $n:literal) => {{
        let (q, qd) = state::<$n>();
        let generic = Chain::<$n, false>::new();
        let structured = Chain::<$n, true>::new();
        let with_bodies = BodyChain::<$n>::new();
        // The four paths must agree before their times mean anything.
        let a = generic.accelerations(0.0, &q, &qd).unwrap();
        let b = structured.accelerations(0.0, &q, &qd).unwrap();
        let c = closed_form(&generic, &q, &qd);
        let d = with_bodies.accelerations(0.0, &q, &qd).unwrap();
        assert!(
            (d - c).norm() <= 1e-9 * c.norm().max(1.0),
            "bodies vs closed form"
        );
        assert!(
            (a - c).norm() <= 1e-9 * c.norm().max(1.0),
            "generic vs closed form"
        );
        assert!(
            (b - c).norm() <= 1e-9 * c.norm().max(1.0),
            "structured vs closed form"
        );
        $group.bench_with_input(BenchmarkId::new("generic_ad", $n), &$n, |bch, _| {
            bch.iter(|| generic.accelerations(0.0, black_box(&q), black_box(&qd)))
        });
        $group.bench_with_input(BenchmarkId::new("kinematics_ad", $n), &$n, |bch, _| {
            bch.iter(|| structured.accelerations(0.0, black_box(&q), black_box(&qd)))
        });
        $group.bench_with_input(BenchmarkId::new("bodies_ad", $n), &$n, |bch, _| {
            bch.iter(|| with_bodies.accelerations(0.0, black_box(&q), black_box(&qd)))
        });
        $group.bench_with_input(BenchmarkId::new("closed_form", $n), &$n, |bch, _| {
            bch.iter(|| closed_form(&generic, black_box(&q), black_box(&qd)))
        });
    }};
}

fn chains(c: &mut Criterion) {
    let mut group = c.benchmark_group("chain_accelerations");
    bench_n!(group, 2);
    bench_n!(group, 4);
    bench_n!(group, 8);
    bench_n!(group, 16);
    bench_n!(group, 32);
    group.finish();
}

criterion_group!(benches, chains);
criterion_main!(benches);
