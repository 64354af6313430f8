//! The exact Jacobian of the equations of motion (`lagrangian::linear`), checked against
//! Jacobians derived by hand and against central finite differences, and the static
//! equilibrium against closed forms.
//!
//! The hand-derived Jacobians use `∂q̈/∂x = M⁻¹(∂F/∂x − (∂M/∂x) q̈)` with every partial
//! derivative of `M` and `F` typed in from the closed-form equations of motion (written out
//! in each system's doc comment), so they share nothing with the library's derivation but the
//! system's definition.

mod common;
use common::CartPendulum;
use lagrangian::kinematics::{self, Kinematics};
use lagrangian::linear::{linearize, state_jacobian, static_equilibrium, EquilibriumOptions};
use lagrangian::models::boom_lift::{BoomLift, BoomLiftParams};
use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian::{DualScalar, Dynamics, EquationsOfMotion, Error, Lagrangian};

/// A small deterministic generator (xorshift64*): the same states on every run.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// `‖a − b‖∞ / max(1, ‖b‖∞)`.
fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

// ---------------------------------------------------------------------------------------------
// A planar chain of N point masses on rigid rods (absolute angles from the downward vertical).
//
// M_ij = μ_ij l_i l_j cos(θ_i − θ_j),  μ_ij = Σ_{k ≥ max(i,j)} m_k
// F_i  = −Σ_j μ_ij l_i l_j sin(θ_i − θ_j) θ̇_j² − g μ_ii l_i sin θ_i
// ∂M_ij/∂θ_k = −μ_ij l_i l_j sin(θ_i − θ_j)(δ_ik − δ_jk)
// ∂F_i/∂θ_k  = −Σ_j μ_ij l_i l_j cos(θ_i − θ_j) θ̇_j² (δ_ik − δ_jk) − g μ_ii l_i cos θ_i δ_ik
// ∂F_i/∂θ̇_k  = −2 μ_ik l_i l_k sin(θ_i − θ_k) θ̇_k
// ---------------------------------------------------------------------------------------------

const CHAIN: usize = 4;

#[derive(Debug, Clone)]
struct Chain {
    m: [f64; CHAIN],
    l: [f64; CHAIN],
    g: f64,
}

impl Chain {
    fn mu(&self, i: usize, j: usize) -> f64 {
        self.m[i.max(j)..].iter().sum()
    }

    /// `M`, `F`, and the hand-derived Jacobian `(∂q̈/∂θ, ∂q̈/∂θ̇)`.
    #[allow(clippy::type_complexity)]
    fn closed_form(
        &self,
        th: &SVector<f64, CHAIN>,
        w: &SVector<f64, CHAIN>,
    ) -> (
        SVector<f64, CHAIN>,
        SMatrix<f64, CHAIN, CHAIN>,
        SMatrix<f64, CHAIN, CHAIN>,
    ) {
        let (l, g) = (&self.l, self.g);
        let m = SMatrix::<f64, CHAIN, CHAIN>::from_fn(|i, j| {
            self.mu(i, j) * l[i] * l[j] * (th[i] - th[j]).cos()
        });
        let f = SVector::<f64, CHAIN>::from_fn(|i, _| {
            -(0..CHAIN)
                .map(|j| self.mu(i, j) * l[i] * l[j] * (th[i] - th[j]).sin() * w[j] * w[j])
                .sum::<f64>()
                - g * self.mu(i, i) * l[i] * th[i].sin()
        });
        let chol = m.cholesky().expect("M positive definite");
        let qdd = chol.solve(&f);
        let delta = |a: usize, b: usize| if a == b { 1.0 } else { 0.0 };
        let mut rhs_q = SMatrix::<f64, CHAIN, CHAIN>::zeros();
        let mut rhs_w = SMatrix::<f64, CHAIN, CHAIN>::zeros();
        for k in 0..CHAIN {
            for i in 0..CHAIN {
                let mut df = -g * self.mu(i, i) * l[i] * th[i].cos() * delta(i, k);
                let mut dm_qdd = 0.0;
                for j in 0..CHAIN {
                    let d = delta(i, k) - delta(j, k);
                    let c = self.mu(i, j) * l[i] * l[j];
                    df -= c * (th[i] - th[j]).cos() * w[j] * w[j] * d;
                    dm_qdd += -c * (th[i] - th[j]).sin() * d * qdd[j];
                }
                rhs_q[(i, k)] = df - dm_qdd;
                rhs_w[(i, k)] = -2.0 * self.mu(i, k) * l[i] * l[k] * (th[i] - th[k]).sin() * w[k];
            }
        }
        (qdd, chol.solve(&rhs_q), chol.solve(&rhs_w))
    }
}

impl Kinematics<CHAIN, { 2 * CHAIN }> for Chain {
    fn weights(&self) -> SVector<f64, { 2 * CHAIN }> {
        SVector::from_fn(|k, _| self.m[k / 2])
    }
    fn coordinates<D: DualScalar>(
        &self,
        _t: D,
        q: &SVector<D, CHAIN>,
    ) -> SVector<D, { 2 * CHAIN }> {
        let mut y = SVector::<D, { 2 * CHAIN }>::zeros();
        let (mut x, mut z) = (D::zero(), D::zero());
        for i in 0..CHAIN {
            x += q[i].sin() * self.l[i];
            z -= q[i].cos() * self.l[i];
            y[2 * i] = x;
            y[2 * i + 1] = z;
        }
        y
    }
}

impl Lagrangian<CHAIN> for Chain {
    fn kinetic_energy<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, CHAIN>,
        qd: &SVector<D, CHAIN>,
    ) -> D {
        kinematics::kinetic_energy(self, t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, CHAIN>) -> D {
        let y = self.coordinates(t, q);
        (0..CHAIN).fold(D::zero(), |u, i| u + y[2 * i + 1] * (self.m[i] * self.g))
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, CHAIN>,
        qd: &SVector<S, CHAIN>,
    ) -> EquationsOfMotion<CHAIN, S> {
        kinematics::equations_of_motion(self, t, q, qd)
    }
}

/// The same chain on the generic path (the default `equations_of_motion`).
struct GenericChain(Chain);
impl Lagrangian<CHAIN> for GenericChain {
    fn kinetic_energy<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, CHAIN>,
        qd: &SVector<D, CHAIN>,
    ) -> D {
        kinematics::kinetic_energy(&self.0, t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, CHAIN>) -> D {
        self.0.potential_energy(t, q)
    }
}

fn random_chain(rng: &mut Rng) -> (Chain, SVector<f64, CHAIN>, SVector<f64, CHAIN>) {
    let chain = Chain {
        m: [(); CHAIN].map(|_| rng.uniform(0.5, 5.0)),
        l: [(); CHAIN].map(|_| rng.uniform(0.3, 3.0)),
        g: rng.uniform(1.0, 25.0),
    };
    let th = SVector::from_fn(|_, _| rng.uniform(-3.0, 3.0));
    let w = SVector::from_fn(|_, _| rng.uniform(-5.0, 5.0));
    (chain, th, w)
}

#[test]
fn chain_jacobian_matches_the_hand_derived_one_on_both_paths() -> Result<(), Error> {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let (mut worst_q, mut worst_w) = (0.0_f64, 0.0_f64);
    for _ in 0..200 {
        let (chain, th, w) = random_chain(&mut rng);
        let (qdd, jq, jw) = chain.closed_form(&th, &w);
        for jac in [
            state_jacobian(&chain, 0.0, &th, &w)?,
            state_jacobian(&GenericChain(chain.clone()), 0.0, &th, &w)?,
        ] {
            assert!(rel(&jac.qdd, &qdd) < 1e-10);
            worst_q = worst_q.max(rel(&jac.wrt_q, &jq));
            worst_w = worst_w.max(rel(&jac.wrt_qd, &jw));
            assert_eq!(
                jac.wrt_t,
                SVector::<f64, CHAIN>::zeros(),
                "the chain is autonomous"
            );
        }
    }
    println!("chain: ∂q̈/∂q {worst_q:.1e}, ∂q̈/∂q̇ {worst_w:.1e}");
    assert!(
        worst_q < 1e-10 && worst_w < 1e-10,
        "{worst_q:e} {worst_w:e}"
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// A cart (mc, x) with a pendulum (m, l, θ), a viscous damper c on the cart, and a force on the
// cart Q_x = A sin ωt − b ẋ³ (a drive and a cubic drag: Q depends on t and q̇).
//
// M = [[mc + m, m l cos θ], [m l cos θ, m l²]]
// F = [m l θ̇² sin θ − c ẋ + A sin ωt − b ẋ³, −m g l sin θ]
// ∂M/∂θ = [[0, −m l sin θ], [−m l sin θ, 0]];  ∂F/∂θ = [m l θ̇² cos θ, −m g l cos θ]
// ∂F/∂ẋ = [−c − 3bẋ², 0];  ∂F/∂θ̇ = [2 m l θ̇ sin θ, 0];  ∂F/∂t = [A ω cos ωt, 0]
// ---------------------------------------------------------------------------------------------

/// The shared cart-pendulum (T, U, Φ of `tests/common`) with the force `Q_x` on the cart.
#[derive(Debug, Clone, Copy)]
struct DrivenCart {
    cart: CartPendulum,
    a: f64,
    omega: f64,
    b: f64,
}

impl Lagrangian<2> for DrivenCart {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        self.cart.kinetic_energy(t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 2>) -> D {
        self.cart.potential_energy(t, q)
    }
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        self.cart.dissipation(t, q, qd)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        _q: &SVector<D, 2>,
        qd: &SVector<D, 2>,
    ) -> SVector<D, 2> {
        SVector::from([
            (t * self.omega).sin() * self.a - qd[0].powi(3) * self.b,
            D::zero(),
        ])
    }
}

impl DrivenCart {
    #[allow(clippy::type_complexity)]
    fn closed_form(
        &self,
        t: f64,
        q: &SVector<f64, 2>,
        qd: &SVector<f64, 2>,
    ) -> (
        SVector<f64, 2>,
        SMatrix<f64, 2, 2>,
        SMatrix<f64, 2, 2>,
        SVector<f64, 2>,
    ) {
        let CartPendulum { mc, m, l, g, c } = self.cart;
        let (s, co) = q[1].sin_cos();
        let (xd, thd) = (qd[0], qd[1]);
        let mm = SMatrix::<f64, 2, 2>::new(mc + m, m * l * co, m * l * co, m * l * l);
        let f = SVector::<f64, 2>::new(
            m * l * thd * thd * s - c * xd + self.a * (self.omega * t).sin() - self.b * xd.powi(3),
            -m * g * l * s,
        );
        let chol = mm.cholesky().unwrap();
        let qdd = chol.solve(&f);
        let dm = SMatrix::<f64, 2, 2>::new(0.0, -m * l * s, -m * l * s, 0.0);
        let df_dth = SVector::<f64, 2>::new(m * l * thd * thd * co, -m * g * l * co) - dm * qdd;
        let rhs_q = SMatrix::<f64, 2, 2>::from_columns(&[SVector::zeros(), df_dth]);
        let rhs_w =
            SMatrix::<f64, 2, 2>::new(-c - 3.0 * self.b * xd * xd, 2.0 * m * l * thd * s, 0.0, 0.0);
        let rhs_t = SVector::<f64, 2>::new(self.a * self.omega * (self.omega * t).cos(), 0.0);
        (
            qdd,
            chol.solve(&rhs_q),
            chol.solve(&rhs_w),
            chol.solve(&rhs_t),
        )
    }
}

#[test]
fn driven_cart_jacobian_matches_the_hand_derived_one() -> Result<(), Error> {
    let mut rng = Rng(0x0dd_ba11_c0ff_ee00);
    let mut worst = [0.0_f64; 3];
    for _ in 0..200 {
        let cart = DrivenCart {
            cart: CartPendulum {
                mc: rng.uniform(0.5, 10.0),
                m: rng.uniform(0.5, 5.0),
                l: rng.uniform(0.3, 3.0),
                g: rng.uniform(1.0, 25.0),
                c: rng.uniform(0.0, 10.0),
            },
            a: rng.uniform(-20.0, 20.0),
            omega: rng.uniform(0.1, 10.0),
            b: rng.uniform(0.0, 2.0),
        };
        let t = rng.uniform(-20.0, 20.0);
        let q = SVector::from([rng.uniform(-5.0, 5.0), rng.uniform(-3.0, 3.0)]);
        let qd = SVector::from([rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)]);
        let (qdd, jq, jw, jt) = cart.closed_form(t, &q, &qd);
        let jac = state_jacobian(&cart, t, &q, &qd)?;
        assert!(rel(&jac.qdd, &qdd) < 1e-12);
        worst[0] = worst[0].max(rel(&jac.wrt_q, &jq));
        worst[1] = worst[1].max(rel(&jac.wrt_qd, &jw));
        worst[2] = worst[2].max(rel(&jac.wrt_t, &jt));
    }
    println!(
        "driven cart: ∂q̈/∂q {:.1e}, ∂q̈/∂q̇ {:.1e}, ∂q̈/∂t {:.1e}",
        worst[0], worst[1], worst[2]
    );
    assert!(worst.iter().all(|&e| e < 1e-10), "{worst:?}");
    Ok(())
}

/// A Jacobian that misses the derivative of `Q` (here the cubic drag) is caught: the check
/// above can fail.
#[test]
fn the_hand_derived_check_sees_a_missing_force_derivative() -> Result<(), Error> {
    let cart = DrivenCart {
        cart: CartPendulum {
            mc: 2.0,
            m: 1.0,
            l: 0.8,
            g: 9.81,
            c: 0.5,
        },
        a: 3.0,
        omega: 2.0,
        b: 1.5,
    };
    let (q, qd) = (SVector::from([0.3, 0.4]), SVector::from([1.2, -0.7]));
    let without_q = DrivenCart {
        a: 0.0,
        b: 0.0,
        ..cart
    };
    let (_, _, jw, _) = cart.closed_form(0.7, &q, &qd);
    let wrong = state_jacobian(&without_q, 0.7, &q, &qd)?;
    assert!(rel(&wrong.wrt_qd, &jw) > 1e-2);
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Central finite differences on the machines (structured path, drives, brakes, friction).
// ---------------------------------------------------------------------------------------------

/// Central differences of `accelerations` in every state direction and in t, step
/// `h = 1e-6·(1 + |x|)`; returns the largest error of the AD Jacobian relative to the largest
/// entry of each block.
fn fd_error<L: Lagrangian<N>, const N: usize>(
    model: &L,
    t: f64,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> Result<[f64; 3], Error> {
    let jac = state_jacobian(model, t, q, qd)?;
    let mut fq = SMatrix::<f64, N, N>::zeros();
    let mut fw = SMatrix::<f64, N, N>::zeros();
    for j in 0..N {
        let h = 1e-6 * (1.0 + q[j].abs());
        let (mut qp, mut qm) = (*q, *q);
        qp[j] += h;
        qm[j] -= h;
        fq.set_column(
            j,
            &((model.accelerations(t, &qp, qd)? - model.accelerations(t, &qm, qd)?) / (2.0 * h)),
        );
        let h = 1e-6 * (1.0 + qd[j].abs());
        let (mut wp, mut wm) = (*qd, *qd);
        wp[j] += h;
        wm[j] -= h;
        fw.set_column(
            j,
            &((model.accelerations(t, q, &wp)? - model.accelerations(t, q, &wm)?) / (2.0 * h)),
        );
    }
    let h = 1e-6 * (1.0 + t.abs());
    let ft = (model.accelerations(t + h, q, qd)? - model.accelerations(t - h, q, qd)?) / (2.0 * h);
    let scaled = |a: f64, b: f64| a / b.max(1e-300);
    Ok([
        scaled((jac.wrt_q - fq).amax(), jac.wrt_q.amax()),
        scaled((jac.wrt_qd - fw).amax(), jac.wrt_qd.amax()),
        scaled((jac.wrt_t - ft).amax(), jac.wrt_t.amax().max(1.0)),
    ])
}

#[test]
fn pile_press_jacobian_agrees_with_finite_differences_along_the_scenario() -> Result<(), Error> {
    let model = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    // The paper's scenario at a few instants: lifting and slewing, then braking, at states
    // taken from the simulated trajectory, away from the kinks of the drive profiles and the
    // brake engagement (there a central difference straddles two branches; see below).
    let stops = model.stop_times();
    let run = model.simulate()?;
    let mut checked = 0;
    for &t in &[0.37, 4.9, 19.7, 38.3, 41.7, 43.9] {
        let s = run
            .samples
            .iter()
            .find(|s| s.t >= t)
            .expect("sample in the run");
        if stops.iter().any(|&b| (b - s.t).abs() < 1e-3) {
            continue;
        }
        let err = fd_error(&model, s.t, &s.q, &s.qd)?;
        println!(
            "pile press t = {:6.2}: {:.1e} {:.1e} {:.1e}",
            s.t, err[0], err[1], err[2]
        );
        assert!(err.iter().all(|&e| e < 1e-6), "t = {}: {err:?}", s.t);
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} states away from the kinks");
    Ok(())
}

/// At a kink of a drive profile the derivative in t is the one of the branch the real part
/// selects: it equals one of the two one-sided differences, and the central difference lies
/// between them.
#[test]
fn at_a_kink_the_time_derivative_is_one_sided() -> Result<(), Error> {
    let model = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let t = model.stop_times()[0];
    let (q, qd) = (
        SVector::from([1.0, 0.01, 0.02, -0.01, 2.0, 0.004]),
        SVector::from([20.0, 0.05, 0.01, 0.0, 25.0, 0.05]),
    );
    let ad = state_jacobian(&model, t, &q, &qd)?.wrt_t;
    let h = 1e-7;
    let a0 = model.accelerations(t, &q, &qd)?;
    let right = (model.accelerations(t + h, &q, &qd)? - a0) / h;
    let left = (a0 - model.accelerations(t - h, &q, &qd)?) / h;
    let side = (ad - right).amax().min((ad - left).amax());
    println!(
        "kink at t = {t}: AD {:?}, right {:?}, left {:?}",
        ad.as_slice(),
        right.as_slice(),
        left.as_slice()
    );
    assert!(
        (right - left).amax() > 1e-3 * right.amax().max(left.amax()),
        "a real kink"
    );
    assert!(side < 1e-5 * ad.amax().max(1.0), "{side:e}");
    Ok(())
}

#[test]
fn boom_lift_jacobian_agrees_with_finite_differences() -> Result<(), Error> {
    let lift = BoomLift::new(BoomLiftParams::jlg_660sj())?;
    let q0 = lift.static_state().q;
    for (t, dq, qd) in [
        (0.0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
        (3.0, [0.02, -0.01, 0.005], [0.05, 0.01, -0.02]),
        (10.0, [-0.03, 0.02, -0.01], [-0.04, 0.03, 0.02]),
    ] {
        let q = q0 + SVector::from(dq);
        let err = fd_error(&lift, t, &q, &SVector::from(qd))?;
        println!(
            "boom lift t = {t}: {:.1e} {:.1e} {:.1e}",
            err[0], err[1], err[2]
        );
        assert!(err.iter().all(|&e| e < 1e-6), "t = {t}: {err:?}");
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Linearisation and equilibrium against closed forms.
// ---------------------------------------------------------------------------------------------

/// The double pendulum at rest: `M = [[(m₁+m₂)l₁², m₂l₁l₂], [m₂l₁l₂, m₂l₂²]]`,
/// `K = diag((m₁+m₂)gl₁, m₂gl₂)`, `C = 0`.
#[test]
fn double_pendulum_linearisation_at_rest() -> Result<(), Error> {
    let chain = Chain {
        m: [1.5, 0.7, 0.0, 0.0],
        l: [0.9, 0.6, 1.0, 1.0],
        g: 9.81,
    };
    // A two-link chain as the first two links of the four-link one with massless tips would
    // make M singular; build a 2-DOF system directly instead.
    struct Double(Chain);
    impl Lagrangian<2> for Double {
        fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
            let c = &self.0;
            let v1x = q[0].cos() * qd[0] * c.l[0];
            let v1z = q[0].sin() * qd[0] * c.l[0];
            let v2x = v1x + q[1].cos() * qd[1] * c.l[1];
            let v2z = v1z + q[1].sin() * qd[1] * c.l[1];
            (v1x * v1x + v1z * v1z) * (0.5 * c.m[0]) + (v2x * v2x + v2z * v2z) * (0.5 * c.m[1])
        }
        fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
            let c = &self.0;
            -(q[0].cos() * ((c.m[0] + c.m[1]) * c.l[0]) + q[1].cos() * (c.m[1] * c.l[1])) * c.g
        }
    }
    let (m1, m2, l1, l2, g) = (1.5, 0.7, 0.9, 0.6, 9.81);
    let zero = SVector::<f64, 2>::zeros();
    let lin = linearize(&Double(chain), 0.0, &zero, &zero)?;
    let m = SMatrix::<f64, 2, 2>::new(
        (m1 + m2) * l1 * l1,
        m2 * l1 * l2,
        m2 * l1 * l2,
        m2 * l2 * l2,
    );
    let k = SMatrix::<f64, 2, 2>::new((m1 + m2) * g * l1, 0.0, 0.0, m2 * g * l2);
    assert!(rel(&lin.mass, &m) < 1e-14);
    assert!(rel(&lin.stiffness, &k) < 1e-14);
    assert_eq!(lin.damping, SMatrix::<f64, 2, 2>::zeros());
    assert_eq!(lin.qdd, zero);
    Ok(())
}

/// The pile press hangs still at `q = 0` (its documented static state); from a disturbed guess
/// Newton's method returns to it in the coordinates the stiffness sees, and recognises the two
/// directions nothing holds statically: hoist drum with rope (`R q̇₁ = q̇₂`) and slew with the
/// slewing drive (`q̇₅ = i₂ q̇₆`).
#[test]
fn pile_press_equilibrium_with_its_free_hoist_and_slew() -> Result<(), Error> {
    let model = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let p = model.params();
    let guess = SVector::from([0.01, 0.02, 0.05, -0.03, 0.004, 0.001]);
    let eq = static_equilibrium(&model, 0.0, &guess, &EquilibriumOptions::default())?;
    println!(
        "pile press equilibrium: {} iterations, q = {:?}",
        eq.iterations,
        eq.q.as_slice()
    );
    assert_eq!(eq.free_directions, 2);
    assert!(
        eq.q[2].abs() < 1e-12 && eq.q[3].abs() < 1e-12,
        "no sway: {:?}",
        eq.q
    );
    assert!(
        (p.r * eq.q[0] - eq.q[1]).abs() < 1e-12,
        "rope at its static stretch"
    );
    assert!(
        (eq.q[4] - p.i2 * eq.q[5]).abs() < 1e-12,
        "slewing drive untwisted"
    );
    assert!(eq.residual.amax() < 1e-6, "{:?}", eq.residual);
    // The accelerations there vanish, as at the documented static state.
    assert!(model.accelerations(0.0, &eq.q, &SVector::zeros())?.amax() < 1e-9);
    Ok(())
}

/// Holding a coordinate fixed: the pendulum held at 0.3 rad carries the holding torque
/// `m g l sin 0.3` as its residual, the free cart settles where its spring balances it.
#[test]
fn fixed_coordinates_carry_their_reaction() -> Result<(), Error> {
    struct SprungCart;
    impl Lagrangian<2> for SprungCart {
        fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
            let bx = qd[0] + q[1].cos() * qd[1] * 0.8;
            let by = q[1].sin() * qd[1] * 0.8;
            qd[0] * qd[0] * 1.0 + (bx * bx + by * by) * 0.5
        }
        fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
            // Cart spring k = 40 N/m about x = 0.1, pendulum (m = 1, l = 0.8) under gravity.
            (q[0] - 0.1) * (q[0] - 0.1) * 20.0 - q[1].cos() * (9.81 * 0.8)
        }
    }
    let options = EquilibriumOptions {
        fixed: vec![1],
        ..EquilibriumOptions::default()
    };
    let eq = static_equilibrium(&SprungCart, 0.0, &SVector::from([0.5, 0.3]), &options)?;
    assert!((eq.q[0] - 0.1).abs() < 1e-12);
    assert_eq!(eq.q[1], 0.3);
    assert!(
        (eq.residual[1] + 9.81 * 0.8 * 0.3_f64.sin()).abs() < 1e-12,
        "{:?}",
        eq.residual
    );
    Ok(())
}

/// No equilibrium: a constant force on a free coordinate. The error carries the last iterate
/// and the residual (the force).
#[test]
fn a_loaded_free_coordinate_has_no_equilibrium() {
    struct Pushed;
    impl Lagrangian<1> for Pushed {
        fn kinetic_energy<D: DualScalar>(
            &self,
            _t: D,
            _q: &SVector<D, 1>,
            qd: &SVector<D, 1>,
        ) -> D {
            qd[0] * qd[0] * 0.5
        }
        fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
            q[0] * 3.0
        }
    }
    match static_equilibrium(
        &Pushed,
        0.0,
        &SVector::from([1.0]),
        &EquilibriumOptions::default(),
    ) {
        Err(Error::NotConverged { residual, last, .. }) => {
            assert_eq!(residual, 3.0);
            assert_eq!(last, vec![1.0]);
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

#[test]
fn equilibrium_options_are_checked() {
    let bad = [
        EquilibriumOptions {
            fixed: vec![4],
            ..Default::default()
        },
        EquilibriumOptions {
            step_tolerance: 0.0,
            ..Default::default()
        },
        EquilibriumOptions {
            rank_tolerance: f64::NAN,
            ..Default::default()
        },
        EquilibriumOptions {
            residual_tolerance: -1.0,
            ..Default::default()
        },
        EquilibriumOptions {
            max_iterations: 0,
            ..Default::default()
        },
    ];
    let cart = CartPendulum {
        mc: 2.0,
        m: 1.0,
        l: 0.8,
        g: 9.81,
        c: 0.5,
    };
    for options in bad {
        assert!(matches!(
            static_equilibrium(&cart, 0.0, &SVector::<f64, 2>::zeros(), &options),
            Err(Error::InvalidOption { .. })
        ));
    }
}

/// A NaN potential energy (whose gradient num-dual computes as zero) is refused by the
/// right-hand side and the linearisation instead of giving q̈ = 0 (issue 11, item 2).
#[test]
fn a_nan_energy_is_not_invisible() {
    struct NanWell;
    impl Lagrangian<1> for NanWell {
        fn kinetic_energy<D: DualScalar>(
            &self,
            _t: D,
            _q: &SVector<D, 1>,
            qd: &SVector<D, 1>,
        ) -> D {
            qd[0] * qd[0] * 0.5
        }
        fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 1>) -> D {
            if q[0].re() > 1.0 {
                D::from(f64::NAN)
            } else {
                q[0] * q[0]
            }
        }
    }
    let (q, qd) = (SVector::from([2.0]), SVector::from([0.0]));
    for r in [
        NanWell.accelerations(0.0, &q, &qd).map(|_| ()),
        NanWell.power_balance(0.0, &q, &qd).map(|_| ()),
        linearize(&NanWell, 0.0, &q, &qd).map(|_| ()),
    ] {
        match r {
            Err(Error::NonFinite { quantity, .. }) => {
                assert!(quantity.contains("potential energy"))
            }
            other => panic!("expected NonFinite naming U, got {other:?}"),
        }
    }
    assert!(NanWell
        .accelerations(0.0, &SVector::from([0.5]), &qd)
        .is_ok());
}

/// The boom lift's linearisation about its static state (valve closed) through the generic
/// path agrees with the Hessians of its `U` and `Φ` (what `BoomLift::modes` was assembled from by
/// hand before the Jacobian existed), and the modes come from it.
#[test]
fn boom_lift_linearisation_agrees_with_the_hessians_of_its_energies() -> Result<(), Error> {
    let lift = BoomLift::new(BoomLiftParams::jlg_660sj())?;
    let q = lift.static_state().q;
    let lin = lift.static_linearization()?;
    assert_eq!(lin.q, q, "the same static state with the valve closed");
    let (k, c) = (lift.stiffness_matrix(0.0, &q), lift.damping_matrix(0.0, &q));
    let (ek, ec) = (rel(&lin.stiffness, &k), rel(&lin.damping, &c));
    println!("boom lift: K {ek:.1e}, C {ec:.1e} (relative to the largest entry)");
    assert!(ek < 1e-10 && ec < 1e-10, "{ek:e} {ec:e}");
    assert!(lin.qdd.amax() < 1e-9, "an equilibrium: {:?}", lin.qdd);
    // With the flow on at t = 0 a column damping pushes against the commanded speed: not at
    // rest. (The default has no column damping, issue 19; 10⁵ N·s/m is its former value.)
    let mut damped = BoomLiftParams::jlg_660sj();
    damped.cylinder.damping = 1e5;
    let damped = BoomLift::new(damped)?;
    let q0 = damped.static_state().q;
    let moving = damped.linearization(0.0, &q0, &SVector::zeros())?;
    assert!(rel(&moving.stiffness, &damped.stiffness_matrix(0.0, &q0)) > 1e-6);
    let modes = lift.modes()?;
    let undamped = lin.undamped_modes()?;
    for n in 0..3 {
        assert_eq!(modes.frequency_hz[n], undamped.modes[n].frequency_hz);
    }
    Ok(())
}

/// The pile press at rest (`q = 0`, `t = 0`), every entry of `M`, `C`, `K` against its hand
/// formula from eqs. (2)–(23), and the modes that decouple at rest against their closed forms.
///
/// At rest the pile hangs at radius `L` below the boom tip on a rope of length `f = f_Q`:
/// - `M`: `θ₁`, `m₄` (vertical), `m₄f²` for both sways, `θ₅`, the slewing inertia
///   `J = θ₂₁ + m₂l₂² + m₃l₃² + m₄L²`, and `M₄₆ = m₄fL` (the across-plane sway moves the pile
///   along the slewing direction);
/// - `K`: the rope `a²S₁[[R², −R], [−R, 1]]` on `(q₁, q₂)`, the pendulum `m₄gf` on each sway, the
///   slewing drive `S₂[[1, −i₂], [−i₂, i₂²]]` on `(q₅, q₆)`;
/// - `C`: the rope damping `a²K[[R², −R], [−R, 1]]`, the motors' droop `c·sech²(c ω_ref(0)/M_r)`
///   on `q₁` and `q₅`, the bearing friction's slope `M_f/ω_s` on `q₆` (the brakes are not engaged
///   at `t = 0`).
#[test]
fn pile_press_linearisation_at_rest_matches_its_hand_formulas() -> Result<(), Error> {
    let model = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let p = model.params().clone();
    let lin = model.linearization()?;
    let f = p.f_q;
    let j = p.theta21 + p.m2 * p.l2 * p.l2 + p.m3 * p.l3 * p.l3 + p.m4 * p.l * p.l;
    let mut m = SMatrix::<f64, 6, 6>::zeros();
    m[(0, 0)] = p.theta1;
    m[(1, 1)] = p.m4;
    m[(2, 2)] = p.m4 * f * f;
    m[(3, 3)] = p.m4 * f * f;
    m[(4, 4)] = p.theta5;
    m[(5, 5)] = j;
    m[(3, 5)] = p.m4 * f * p.l;
    m[(5, 3)] = p.m4 * f * p.l;
    let (a2, r) = (p.falls * p.falls, p.r);
    let mut k = SMatrix::<f64, 6, 6>::zeros();
    k[(0, 0)] = a2 * p.s1 * r * r;
    k[(0, 1)] = -a2 * p.s1 * r;
    k[(1, 0)] = -a2 * p.s1 * r;
    k[(1, 1)] = a2 * p.s1;
    k[(2, 2)] = p.m4 * p.g * f;
    k[(3, 3)] = p.m4 * p.g * f;
    k[(4, 4)] = p.s2;
    k[(4, 5)] = -p.s2 * p.i2;
    k[(5, 4)] = -p.s2 * p.i2;
    k[(5, 5)] = p.s2 * p.i2 * p.i2;
    let droop = |motor: &lagrangian::models::drives::HydraulicMotor| {
        let x = motor.droop() * motor.speed_ref().value(0.0) / motor.relief_torque();
        motor.droop() / x.cosh().powi(2)
    };
    let mut c = SMatrix::<f64, 6, 6>::zeros();
    c[(0, 0)] = a2 * p.k * r * r + droop(model.hoist_motor());
    c[(0, 1)] = -a2 * p.k * r;
    c[(1, 0)] = -a2 * p.k * r;
    c[(1, 1)] = a2 * p.k;
    c[(4, 4)] = droop(model.slew_motor());
    c[(5, 5)] = p.slewing_friction_torque() / p.friction_slip_speed;
    let (em, ek, ec) = (
        (lin.mass - m).amax() / m.amax(),
        (lin.stiffness - k).amax() / k.amax(),
        (lin.damping - c).amax() / c.amax(),
    );
    println!("pile press at rest: M {em:.1e}, K {ek:.1e}, C {ec:.1e}");
    assert!(
        em < 1e-12 && ek < 1e-12 && ec < 1e-12,
        "{em:e} {ek:e} {ec:e}"
    );

    // Modes that decouple at rest: the in-plane sway at √(g/f) (undamped), the hoist rope at
    // √(a²S₁(R²/θ₁ + 1/m₄)) (undamped problem).
    let undamped = lin.undamped_modes()?;
    let has = |w: f64| {
        undamped
            .modes
            .iter()
            .any(|mode| (mode.omega - w).abs() < 1e-9 * w)
    };
    let sway = (p.g / f).sqrt();
    let rope = (a2 * p.s1 * (r * r / p.theta1 + 1.0 / p.m4)).sqrt();
    assert!(
        has(sway),
        "sway √(g/f) = {sway}: {:?}",
        undamped.modes.iter().map(|m| m.omega).collect::<Vec<_>>()
    );
    assert!(has(rope), "rope mode {rope}");
    let damped = lin.damped_modes()?;
    let in_plane = damped
        .underdamped()
        .find(|m| m.dominant_coordinate == 2)
        .expect("an in-plane sway mode");
    assert!((in_plane.natural_frequency - sway).abs() < 1e-9 * sway);
    assert!(
        in_plane.damping_ratio.abs() < 1e-9,
        "nothing damps the in-plane sway at rest"
    );
    Ok(())
}

/// Two masses hanging on springs in series (`k₁`, `k₂`), purely conservative: at the
/// equilibrium the net force is the gradient of U, ~0, so its size cannot judge the rounding.
/// Started *at* the closed-form equilibrium (where the residual is rounding), Newton's method
/// must accept it, not report "a free coordinate is loaded" (the stiffness is regular).
struct SeriesSprings;

const SERIES: (f64, f64, f64, f64) = (2.0, 3e3, 7e5, 9.81); // m, k₁, k₂, g

impl Lagrangian<2> for SeriesSprings {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        (qd[0] * qd[0] + qd[1] * qd[1]) * (0.5 * SERIES.0)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
        let (m, k1, k2, g) = SERIES;
        let e = q[1] - q[0];
        q[0] * q[0] * (0.5 * k1) + e * e * (0.5 * k2) + (q[0] + q[1]) * (m * g)
    }
}

#[test]
fn a_conservative_equilibrium_is_accepted_at_its_rounding_floor() -> Result<(), Error> {
    let (m, k1, k2, g) = SERIES;
    // k₁q₁ = −2mg, k₂(q₂ − q₁) = −mg.
    let exact = SVector::<f64, 2>::new(-2.0 * m * g / k1, -2.0 * m * g / k1 - m * g / k2);
    for q0 in [exact, SVector::zeros(), SVector::<f64, 2>::new(0.3, -0.2)] {
        let eq = static_equilibrium(&SeriesSprings, 0.0, &q0, &EquilibriumOptions::default())?;
        let err = (eq.q - exact).amax() / exact.amax();
        eprintln!(
            "[figure] series springs from {q0:?}: {} iterations, relative error {err:.1e}",
            eq.iterations
        );
        assert!(err < 1e-12, "{err:e}");
        assert_eq!(eq.free_directions, 0);
    }
    Ok(())
}
