//! The generic path's default route (`derive_equations_of_motion`: one `KineticJet` pass over T)
//! against num-dual's three passes over T (`derive_equations_of_motion_num_dual`) at random
//! states, term by term: the pile press with T from the positions and with the speeds typed by
//! hand, pendulum chains, and kinetic energies that are not quadratic in q̇ (a relativistic
//! particle; a T with q̇³ terms and an explicit time), with `f64` states and with dual-number
//! states as the linearisation uses them; and a 20-link chain (above the jet's size) against its
//! closed form.

#[path = "support/pile_press_closed_form.rs"]
mod closed_form;
#[path = "support/pile_press_energies.rs"]
mod energies;
#[path = "support/seeds.rs"]
mod seeds;

use energies::{PaperEnergies, PaperVelocities};
use lagrangian::num_dual::{DualSVec64, DualStruct};
use lagrangian::{
    derive_equations_of_motion, derive_equations_of_motion_num_dual, DualScalar, Dynamics,
    EquationsOfMotion, Lagrangian,
};
use nalgebra::{vector, SVector};
use proptest::prelude::*;

/// The largest difference between two vectors, entry by entry, relative to the larger of the
/// two entries; an entry below a billionth of the vectors' largest (a result of cancellation) is
/// judged against that billionth instead of its own size.
fn rel<'a>(a: impl IntoIterator<Item = &'a f64>, b: impl IntoIterator<Item = &'a f64>) -> f64 {
    let (a, b): (Vec<f64>, Vec<f64>) = (
        a.into_iter().copied().collect(),
        b.into_iter().copied().collect(),
    );
    assert_eq!(a.len(), b.len());
    let floor = 1e-9 * largest(&a).max(largest(&b));
    a.iter().zip(&b).fold(0.0_f64, |m, (x, y)| {
        let size = x.abs().max(y.abs()).max(floor);
        if size == 0.0 {
            m
        } else {
            m.max((x - y).abs() / size)
        }
    })
}

/// The largest absolute entry.
fn largest(a: &[f64]) -> f64 {
    a.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// The largest difference between an exact derivative and its difference quotient, relative to
/// the larger of the derivative's largest entry and `floor`.
fn rel_fd(exact: &[f64], quotient: &[f64], floor: f64) -> f64 {
    assert_eq!(exact.len(), quotient.len());
    let diff = exact
        .iter()
        .zip(quotient)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    diff / largest(exact).max(floor)
}

/// The largest relative difference over every term and energy of two sets of equations.
fn worst<const N: usize>(a: &EquationsOfMotion<N>, b: &EquationsOfMotion<N>) -> f64 {
    [
        rel(a.mass_matrix.iter(), b.mass_matrix.iter()),
        rel(a.velocity_terms.iter(), b.velocity_terms.iter()),
        rel(a.dissipation_forces.iter(), b.dissipation_forces.iter()),
        rel(a.potential_gradient.iter(), b.potential_gradient.iter()),
        rel(a.generalized_forces.iter(), b.generalized_forces.iter()),
        rel(&[a.kinetic_energy], &[b.kinetic_energy]),
        rel(&[a.potential_energy], &[b.potential_energy]),
        rel(&[a.dissipation], &[b.dissipation]),
    ]
    .iter()
    .fold(0.0_f64, |m, e| m.max(*e))
}

/// Both routes at one state.
fn routes<L: Lagrangian<N>, const N: usize>(
    model: &L,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> f64 {
    worst(
        &derive_equations_of_motion(model, t, q, qd),
        &derive_equations_of_motion_num_dual(model, t, q, qd),
    )
}

/// A planar chain of `N` point masses with the bob velocities written out, as in
/// `benches/accelerations.rs`.
struct Chain<const N: usize> {
    m: [f64; N],
    l: [f64; N],
}

impl<const N: usize> Chain<N> {
    fn new() -> Self {
        Self {
            m: std::array::from_fn(|i| 1.0 + 0.3 * i as f64),
            l: std::array::from_fn(|i| 0.5 + 0.1 * i as f64),
        }
    }
}

impl<const N: usize> Lagrangian<N> for Chain<N> {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, N>, qd: &SVector<D, N>) -> D {
        let (mut vx, mut vy, mut t2) = (D::zero(), D::zero(), D::zero());
        for i in 0..N {
            vx += qd[i] * q[i].cos() * self.l[i];
            vy += qd[i] * q[i].sin() * self.l[i];
            t2 += (vx * vx + vy * vy) * self.m[i];
        }
        t2 * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, N>) -> D {
        let mut z = D::zero();
        let mut u = D::zero();
        for i in 0..N {
            z -= q[i].cos() * self.l[i];
            u += z * (self.m[i] * 9.81);
        }
        u
    }
}

/// A relativistic particle in the plane in polar coordinates `(r, θ)`, in a Kepler field:
/// `T = −mc²√(1 − (ṙ² + r²θ̇²)/c²)`, not a polynomial in q̇ (its mass matrix depends on q̇).
struct Relativistic {
    m: f64,
    c: f64,
    k: f64,
}

impl Lagrangian<2> for Relativistic {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        let v2 = qd[0] * qd[0] + q[0] * q[0] * qd[1] * qd[1];
        -(-v2 / (self.c * self.c) + 1.0).sqrt() * (self.m * self.c * self.c)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
        -q[0].recip() * self.k
    }
}

/// A kinetic energy with q̇³ terms, a product of three velocities and an explicit time: every
/// order of the jet meets every other.
struct Cubic;

impl Lagrangian<3> for Cubic {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 3>, qd: &SVector<D, 3>) -> D {
        (qd[0] * qd[0] + qd[1] * qd[1] * 2.0 + qd[2] * qd[2] * (q[0].cos() + 2.0)) * 0.5
            + qd[0].powi(3) * q[1].sin() * 0.1
            + qd[0] * qd[1] * qd[2] * t.cos() * 0.2
            + (qd[1] * q[2] + t).exp() * 0.05
            + qd[2] / (q[1] * q[1] + 1.0)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 3>) -> D {
        q[0] * q[0] * 0.5 + (q[1] * t).sin() + q[2].powi(4)
    }
    fn dissipation<D: DualScalar>(&self, _t: D, q: &SVector<D, 3>, qd: &SVector<D, 3>) -> D {
        qd[0] * qd[0] * q[1].cos() * 0.1
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        _q: &SVector<D, 3>,
        qd: &SVector<D, 3>,
    ) -> SVector<D, 3> {
        SVector::from([t.sin(), -qd[1], D::zero()])
    }
}

/// The tolerance of the comparison: both routes are exact, so they differ by rounding alone.
const TOLERANCE: f64 = 1e-12;

proptest! {
    #![proptest_config(seeds::seeded(ProptestConfig::default(), "generic_route_pile_press"))]
    #[test]
    fn pile_press_routes_agree(
        q in prop::array::uniform6(-1.0..1.0f64),
        v in prop::array::uniform6(-2.0..2.0f64),
    ) {
        let p = closed_form::Params::zyj860b();
        let q = vector![q[0] * 100.0, q[1] * 3.0 + 1.5, q[2] * 0.6, q[3] * 0.6, q[4] * 100.0, q[5] * 3.2];
        let qd = vector![v[0] * 30.0, v[1] * 0.2, v[2], v[3], v[4] * 30.0, v[5] * 0.2];
        let e = routes(&PaperVelocities(p), 0.0, &q, &qd);
        prop_assert!(e < TOLERANCE, "velocities typed by hand: {e:e}");
        let e = routes(&PaperEnergies(p), 0.0, &q, &qd);
        prop_assert!(e < TOLERANCE, "T from the positions: {e:e}");
    }
}

proptest! {
    #![proptest_config(seeds::seeded(ProptestConfig::default(), "generic_route_chains"))]
    #[test]
    fn chain_routes_agree(
        q in prop::array::uniform8(-1.5..1.5f64),
        v in prop::array::uniform8(-3.0..3.0f64),
        t in -5.0..5.0f64,
    ) {
        let q8 = SVector::<f64, 8>::from(q);
        let v8 = SVector::<f64, 8>::from(v);
        let e = routes(&Chain::<8>::new(), t, &q8, &v8);
        prop_assert!(e < TOLERANCE, "8-chain: {e:e}");
        let q3 = q8.fixed_rows::<3>(0).into_owned();
        let v3 = v8.fixed_rows::<3>(0).into_owned();
        let e = routes(&Chain::<3>::new(), t, &q3, &v3);
        prop_assert!(e < TOLERANCE, "3-chain: {e:e}");
        // The largest N on the jet (above it the default is num-dual's route itself).
        let q16 = SVector::<f64, 16>::from_fn(|i, _| q[i % 8] * (1.0 - 0.05 * i as f64));
        let v16 = SVector::<f64, 16>::from_fn(|i, _| v[(i + 3) % 8]);
        let e = routes(&Chain::<16>::new(), t, &q16, &v16);
        prop_assert!(e < TOLERANCE, "16-chain: {e:e}");
    }
}

proptest! {
    #![proptest_config(seeds::seeded(ProptestConfig::default(), "generic_route_not_quadratic"))]
    #[test]
    fn routes_agree_for_a_kinetic_energy_not_quadratic_in_the_velocities(
        r in 0.5..3.0f64, theta in -3.0..3.0f64,
        v in prop::array::uniform2(-1.0..1.0f64),
        q in prop::array::uniform3(-1.5..1.5f64),
        w in prop::array::uniform3(-2.0..2.0f64),
        t in -3.0..3.0f64,
    ) {
        // Speeds up to 0.8 c.
        let particle = Relativistic { m: 2.0, c: 3.0, k: 5.0 };
        let qd = vector![v[0] * 1.7, v[1] * 1.7 / r];
        let e = routes(&particle, t, &vector![r, theta], &qd);
        prop_assert!(e < TOLERANCE, "relativistic particle: {e:e}");
        let e = routes(&Cubic, t, &SVector::from(q), &SVector::from(w));
        prop_assert!(e < TOLERANCE, "T with q̇³ terms: {e:e}");
    }
}

/// The relativistic particle's mass matrix against its closed form,
/// `M = γ m (I' + γ² v vᵀ/c²)` in the metric of the polar coordinates: in Cartesian terms
/// `∂²T/∂v² = γ m (1 + γ² v vᵀ/c²)`, and `v = (ṙ, r θ̇)` maps by `diag(1, r)`.
#[test]
fn relativistic_mass_matrix_has_its_closed_form() {
    let particle = Relativistic {
        m: 2.0,
        c: 3.0,
        k: 5.0,
    };
    let (r, rd, thd) = (1.3, 1.1, 0.9);
    let m = particle.mass_matrix(0.0, &vector![r, 0.4], &vector![rd, thd]);
    let v = vector![rd, r * thd];
    let gamma = 1.0 / (1.0 - v.norm_squared() / 9.0).sqrt();
    let cart =
        (nalgebra::Matrix2::identity() + v * v.transpose() * (gamma * gamma / 9.0)) * (gamma * 2.0);
    let jac = nalgebra::Matrix2::new(1.0, 0.0, 0.0, r);
    let expected = jac.transpose() * cart * jac;
    let e = rel(m.iter(), expected.iter());
    assert!(e < 1e-14, "M {m} against {expected}: {e:e}");
}

/// The value and the derivative parts of each term, one group per term and per part (the
/// value, then `∂/∂xₖ` for k = 0…5), so that each group is judged on its own scale.
fn groups(e: &EquationsOfMotion<6, DualSVec64<6>>) -> Vec<Vec<f64>> {
    let terms: [Vec<DualSVec64<6>>; 4] = [
        e.mass_matrix.iter().copied().collect(),
        e.velocity_terms.iter().copied().collect(),
        e.potential_gradient.iter().copied().collect(),
        e.dissipation_forces.iter().copied().collect(),
    ];
    let mut out = Vec::new();
    for term in &terms {
        out.push(term.iter().map(|x| x.re()).collect());
        for k in 0..6 {
            out.push(
                term.iter()
                    .map(|x| x.eps.unwrap_generic(nalgebra::Const::<6>, nalgebra::U1)[k])
                    .collect(),
            );
        }
    }
    out
}

/// The two routes with the state a dual number (as `linear` differentiates the terms): the
/// value and every derivative part of every term agree, group by group, and the derivatives of
/// `M` and `h` agree with central differences of the `f64` route.
#[test]
fn routes_agree_on_dual_states() {
    let p = closed_form::Params::zyj860b();
    let model = PaperVelocities(p);
    let q0 = vector![12.0, 0.02, 0.04, -0.03, 40.0, 0.08];
    let qd0 = vector![50.0, 0.09, 0.1, -0.05, 51.0, 0.1];
    for seed_velocities in [false, true] {
        let wrt = if seed_velocities { "q̇" } else { "q" };
        let lift = |x: &SVector<f64, 6>, seeded: bool| {
            SVector::<DualSVec64<6>, 6>::from_fn(|i, _| {
                let d = DualSVec64::<6>::from_re(x[i]);
                if seeded {
                    d.derivative(i)
                } else {
                    d
                }
            })
        };
        let (q, qd) = (lift(&q0, !seed_velocities), lift(&qd0, seed_velocities));
        let t = DualSVec64::<6>::from_re(0.0);
        let (ga, gb) = (
            groups(&derive_equations_of_motion(&model, t, &q, &qd)),
            groups(&derive_equations_of_motion_num_dual(&model, t, &q, &qd)),
        );
        for (g, (a, b)) in ga.iter().zip(&gb).enumerate() {
            let e = rel(a, b);
            assert!(e < TOLERANCE, "seeded on {wrt}, group {g}: {e:e}");
        }
        // Independent of both routes' dual arithmetic: ∂M/∂xₖ and ∂h/∂xₖ against central
        // differences of the f64 route (step 1e-4 of the coordinate's size: truncation
        // O(h²) ≈ 1e-8 relative, rounding ε·|term|/h).
        for k in 0..6 {
            let x0 = if seed_velocities { qd0[k] } else { q0[k] };
            let x_size = x0.abs().max(1e-2);
            let h = 1e-4 * x_size;
            let at = |dx: f64| {
                let (mut q, mut qd) = (q0, qd0);
                if seed_velocities {
                    qd[k] += dx;
                } else {
                    q[k] += dx;
                }
                derive_equations_of_motion(&model, 0.0, &q, &qd)
            };
            let (plus, minus) = (at(h), at(-h));
            let dm: Vec<f64> = (plus.mass_matrix - minus.mass_matrix)
                .iter()
                .map(|x| x / (2.0 * h))
                .collect();
            let dh: Vec<f64> = (plus.velocity_terms - minus.velocity_terms)
                .iter()
                .map(|x| x / (2.0 * h))
                .collect();
            // A difference quotient's rounding is about ε·|term|/h = 2e-12·|term|/|x|, so it is
            // judged against the larger of the derivative's largest entry and 1e-3·|term|/|x| (a
            // term that does not depend on x, as M on the slewing angle, has only rounding there).
            let (em, eh) = (
                rel_fd(&ga[1 + k], &dm, 1e-3 * largest(&ga[0]) / x_size),
                rel_fd(&ga[7 + 1 + k], &dh, 1e-3 * largest(&ga[7]) / x_size),
            );
            assert!(em < 1e-6, "∂M/∂{wrt}{}: {em:e}", k + 1);
            assert!(eh < 1e-6, "∂h/∂{wrt}{}: {eh:e}", k + 1);
        }
        // The derivatives are there: h depends on the sway rates and the slewing rate
        // (Coriolis and centrifugal terms), M on the sway angles.
        let nonzero = |g: &Vec<f64>| g.iter().any(|x| *x != 0.0);
        if seed_velocities {
            for k in [2, 3, 5] {
                assert!(nonzero(&ga[7 + 1 + k]), "∂h/∂q̇{} all zero", k + 1);
            }
        } else {
            assert!(nonzero(&ga[1 + 2]), "∂M/∂q₃ all zero");
        }
    }
}

/// The comparison can fail: a model whose pile mass, or whose smallest inertia, differs by one
/// part in 10¹⁰ is seen.
#[test]
fn the_comparison_sees_a_small_difference() {
    let p = closed_form::Params::zyj860b();
    let mut other = p;
    other.m4 *= 1.0 + 1e-10;
    let q = vector![12.0, 0.02, 0.04, -0.03, 40.0, 0.08];
    let qd = vector![50.0, 0.09, 0.1, -0.05, 51.0, 0.1];
    let a = derive_equations_of_motion(&PaperVelocities(p), 0.0, &q, &qd);
    let b = derive_equations_of_motion_num_dual(&PaperVelocities(other), 0.0, &q, &qd);
    assert!(worst(&a, &b) > 1e-11);
    // And in the smallest entry of M: the hoist drum's inertia θ₁ (M₁₁ = θ₁ = 0.051 beside
    // entries of 10⁵), by one part in 10¹⁰.
    let mut small = p;
    small.theta1 *= 1.0 + 1e-10;
    let c = derive_equations_of_motion_num_dual(&PaperVelocities(small), 0.0, &q, &qd);
    assert!(worst(&a, &c) > 1e-11);
}

/// Above the jet's size (N > 16) the default route, `Dynamics::mass_matrix` and
/// `Dynamics::velocity_terms` take their own branches: a 20-link chain against its closed form,
/// `M_ij = μ_ij l_i l_j cos(q_i − q_j)`, `h_i = Σ_j μ_ij l_i l_j sin(q_i − q_j) q̇_j²` and
/// `∂U/∂q_i = g l_i sin q_i Σ_{k≥i} m_k`, with `μ_ij = Σ_{k≥max(i,j)} m_k`.
#[test]
fn a_chain_above_the_jet_size_has_its_closed_form() {
    const N: usize = 20;
    let chain = Chain::<N>::new();
    let q = SVector::<f64, N>::from_fn(|i, _| 0.7 * (1.3 * i as f64).sin());
    let qd = SVector::<f64, N>::from_fn(|i, _| 1.5 * (0.9 * i as f64 + 0.4).cos());
    let mu = |i: usize, j: usize| chain.m[i.max(j)..].iter().sum::<f64>();
    let m = nalgebra::SMatrix::<f64, N, N>::from_fn(|i, j| {
        mu(i, j) * chain.l[i] * chain.l[j] * (q[i] - q[j]).cos()
    });
    let h = SVector::<f64, N>::from_fn(|i, _| {
        (0..N)
            .map(|j| mu(i, j) * chain.l[i] * chain.l[j] * (q[i] - q[j]).sin() * qd[j] * qd[j])
            .sum()
    });
    let du = SVector::<f64, N>::from_fn(|i, _| 9.81 * chain.l[i] * q[i].sin() * mu(i, i));
    let eom = derive_equations_of_motion(&chain, 0.0, &q, &qd);
    for (what, e) in [
        ("M", rel(eom.mass_matrix.iter(), m.iter())),
        ("h", rel(eom.velocity_terms.iter(), h.iter())),
        ("∂U/∂q", rel(eom.potential_gradient.iter(), du.iter())),
        (
            "Dynamics::mass_matrix",
            rel(chain.mass_matrix(0.0, &q, &qd).iter(), m.iter()),
        ),
        (
            "Dynamics::velocity_terms",
            rel(chain.velocity_terms(0.0, &q, &qd).iter(), h.iter()),
        ),
    ] {
        assert!(e < 1e-13, "{what}: {e:e}");
    }
    let t = 0.5 * (qd.transpose() * m * qd)[0];
    assert!((eom.kinetic_energy - t).abs() < 1e-13 * t, "T");
}
