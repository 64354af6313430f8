//! Item 1 of issue 26: `∂q̈/∂p` by AD ([`lagrangian::sensitivity`]) against closed forms
//! (a pendulum's `∂θ̈/∂l`, `∂θ̈/∂g`, `∂θ̈/∂m`; a damped oscillator's `∂ẍ/∂c`, `∂ẍ/∂k`, `∂ẍ/∂m`),
//! against fourth-order central differences of both machines' *own* accelerations (the
//! [`Lagrangian`] impls, rebuilt with `with_parameter_values`, not the parametric energies) at
//! 100 random states for each of their 10 named parameters, and the one-pass [`jacobians`]
//! against the separate passes. Run with `--nocapture` for the largest errors.

use lagrangian::linear::state_jacobian;
use lagrangian::sensitivity::{jacobians, parameter_jacobian, AtParameters, Parametric};
use lagrangian::{DualScalar, Dynamics, Error, Lagrangian};
use nalgebra::{vector, SMatrix, SVector};

/// A small xorshift generator: reproducible states without a dependency.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// θ̈ = −(g/l) sin θ, p = (m, l, g).
struct Pendulum;
impl Parametric<1, 3> for Pendulum {
    fn parameter_names(&self) -> [&'static str; 3] {
        ["m [kg]", "l [m]", "g [m/s²]"]
    }
    fn parameters(&self) -> SVector<f64, 3> {
        vector![2.0, 1.5, 9.81]
    }
    fn kinetic_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, 3>,
        _t: D,
        _q: &SVector<D, 1>,
        qd: &SVector<D, 1>,
    ) -> D {
        qd[0] * qd[0] * p[0] * p[1] * p[1] * 0.5
    }
    fn potential_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, 3>,
        _t: D,
        q: &SVector<D, 1>,
    ) -> D {
        -q[0].cos() * p[0] * p[2] * p[1]
    }
}

/// m ẍ + c ẋ + k x = 0, p = (m, c, k).
#[derive(Debug)]
struct Oscillator;
impl Parametric<1, 3> for Oscillator {
    fn parameter_names(&self) -> [&'static str; 3] {
        ["m [kg]", "c [N·s/m]", "k [N/m]"]
    }
    fn parameters(&self) -> SVector<f64, 3> {
        vector![3.0, 0.7, 40.0]
    }
    fn kinetic_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, 3>,
        _t: D,
        _q: &SVector<D, 1>,
        qd: &SVector<D, 1>,
    ) -> D {
        qd[0] * qd[0] * p[0] * 0.5
    }
    fn potential_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, 3>,
        _t: D,
        q: &SVector<D, 1>,
    ) -> D {
        q[0] * q[0] * p[2] * 0.5
    }
    fn dissipation_with<D: DualScalar>(
        &self,
        p: &SVector<D, 3>,
        _t: D,
        _q: &SVector<D, 1>,
        qd: &SVector<D, 1>,
    ) -> D {
        qd[0] * qd[0] * p[1] * 0.5
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn pendulum_parameter_derivatives_match_the_closed_form() -> Result<(), Error> {
    let (m, l, g) = (2.0, 1.5, 9.81);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut worst = 0.0_f64;
    for _ in 0..100 {
        let th = rng.uniform(-3.0, 3.0);
        let om = rng.uniform(-5.0, 5.0);
        let j = parameter_jacobian(&Pendulum, 0.0, &vector![th], &vector![om])?;
        assert!(
            j.wrt_p[(0, 0)].abs() < 1e-15 * (g / l),
            "∂θ̈/∂m = {}",
            j.wrt_p[(0, 0)]
        );
        worst = worst
            .max(rel(j.wrt_p[(0, 1)], g / (l * l) * th.sin()))
            .max(rel(j.wrt_p[(0, 2)], -th.sin() / l))
            .max(rel(j.qdd[0], -(g / l) * th.sin()));
    }
    println!("pendulum: largest relative error of ∂θ̈/∂l, ∂θ̈/∂g {worst:.1e}");
    assert!(worst < 1e-13, "{worst:e}");
    let _ = m;
    Ok(())
}

#[test]
fn damped_oscillator_parameter_derivatives_match_the_closed_form() -> Result<(), Error> {
    let (m, c, k) = (3.0, 0.7, 40.0);
    let mut rng = Rng(12345);
    let mut worst = 0.0_f64;
    for _ in 0..100 {
        let x = rng.uniform(-1.0, 1.0);
        let v = rng.uniform(-4.0, 4.0);
        let j = parameter_jacobian(&Oscillator, 0.0, &vector![x], &vector![v])?;
        worst = worst
            .max(rel(j.wrt_p[(0, 0)], (c * v + k * x) / (m * m)))
            .max(rel(j.wrt_p[(0, 1)], -v / m))
            .max(rel(j.wrt_p[(0, 2)], -x / m));
    }
    println!("damped oscillator: largest relative error of ∂ẍ/∂(m, c, k) {worst:.1e}");
    assert!(worst < 1e-13, "{worst:e}");
    Ok(())
}

#[test]
fn one_pass_jacobians_equal_the_separate_passes() -> Result<(), Error> {
    let m = lagrangian::models::pile_press::PilePress::new(
        lagrangian::models::pile_press::PilePressParams::zyj860b(),
        lagrangian::models::pile_press::Scenario::paper(),
    )?;
    let q = vector![0.01, 0.002, 0.05, -0.03, 0.02, 0.1];
    let qd = vector![0.5, 0.05, -0.1, 0.2, 0.3, 0.02];
    let one = jacobians::<_, 6, 10, 22>(&m, 1.5, &q, &qd)?;
    let sep = parameter_jacobian(&m, 1.5, &q, &qd)?;
    let state = state_jacobian(&AtParameters::new(&m, m.parameters())?, 1.5, &q, &qd)?;
    let close = |a: &SMatrix<f64, 6, 6>, b: &SMatrix<f64, 6, 6>| (a - b).amax() <= 1e-12 * b.amax();
    assert!(close(&one.wrt_q, &state.wrt_q) && close(&one.wrt_qd, &state.wrt_qd));
    assert!((one.wrt_p - sep.wrt_p).amax() <= 1e-12 * sep.wrt_p.amax());
    // and the model's own state Jacobian (its kinematics route), to rounding
    let own = state_jacobian(&m, 1.5, &q, &qd)?;
    assert!(close(&one.wrt_q, &own.wrt_q) && close(&one.wrt_qd, &own.wrt_qd));
    Ok(())
}

/// `q̈` as a function of the parameters at a fixed state.
type Accelerations<'a, const N: usize, const P: usize> =
    dyn Fn(&SVector<f64, P>) -> Result<SVector<f64, N>, Error> + 'a;

/// Fourth-order central difference of `a(p)` in `p[k]` with step `h`; for a parameter whose
/// nominal value is 0 (the boom lift's `c_h`, which must stay ≥ 0) the second-order one-sided
/// difference `(−3a₀ + 4a₁ − a₂)/(2h)`.
fn difference<const N: usize, const P: usize>(
    a: &Accelerations<'_, N, P>,
    p: &SVector<f64, P>,
    k: usize,
    h: f64,
) -> Result<SVector<f64, N>, Error> {
    let at = |s: f64| {
        let mut q = *p;
        q[k] += s * h;
        a(&q)
    };
    if p[k] == 0.0 {
        return Ok((at(1.0)? * 4.0 - at(0.0)? * 3.0 - at(2.0)?) / (2.0 * h));
    }
    Ok((at(-2.0)? - at(2.0)? + (at(1.0)? - at(-1.0)?) * 8.0) / (12.0 * h))
}

/// The largest column-wise relative difference `‖AD_k − FD_k‖∞ / ‖AD_k‖∞` per parameter over
/// `states`, the accelerations from the model's own `Lagrangian` impl.
fn machine_check<M, const N: usize, const P: usize>(
    model: &M,
    rebuild: &dyn Fn(&SVector<f64, P>) -> Result<M, Error>,
    states: &[(f64, SVector<f64, N>, SVector<f64, N>)],
) -> Result<[f64; P], Error>
where
    M: Parametric<N, P> + Lagrangian<N>,
{
    let p0 = model.parameters();
    let mut worst = [0.0_f64; P];
    for (t, q, qd) in states {
        let j = parameter_jacobian(model, *t, q, qd)?;
        for k in 0..P {
            let a = |p: &SVector<f64, P>| rebuild(p)?.accelerations(*t, q, qd);
            // 1e-3 of the value, or one unit of a parameter whose nominal value is 0.
            let h = if p0[k] == 0.0 {
                1.0
            } else {
                1e-3 * p0[k].abs()
            };
            let fd = difference(&a, &p0, k, h)?;
            let ad = j.wrt_p.column(k);
            let scale = ad.amax();
            assert!(scale > 0.0, "{}: ∂q̈/∂p is zero", model.parameter_names()[k]);
            // The difference's own rounding: the stencil's weights (18/12) times ε|q̈|/h. Where a
            // parameter moves q̈ little against q̈ itself (SD1's damping at small u̇), this floor,
            // not the AD, sets the agreement; it is reported as such.
            let floor = 1.5 * f64::EPSILON * j.qdd.amax() / h;
            let diff = (ad - fd).amax();
            worst[k] = worst[k].max(diff / scale);
            assert!(
                diff <= 1e-7 * scale + 4.0 * floor,
                "{}: |AD − FD| = {diff:e} against |AD| = {scale:e} and the rounding floor {floor:e}",
                model.parameter_names()[k]
            );
        }
    }
    Ok(worst)
}

fn report<const P: usize>(what: &str, names: [&str; P], worst: [f64; P]) {
    for (n, w) in names.iter().zip(worst) {
        println!("{what}: {n}: largest relative difference {w:.1e}");
    }
}

#[test]
fn pile_press_parameter_derivatives_match_central_differences() -> Result<(), Error> {
    use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario, PARAMETER_NAMES};
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let mut rng = Rng(77);
    let states: Vec<_> = (0..100)
        .map(|_| {
            let mut u = |a: f64| rng.uniform(-a, a);
            let q = vector![u(0.02), u(0.005), u(0.1), u(0.1), u(0.05), u(0.5)];
            let qd = vector![u(2.0), u(0.05), u(0.2), u(0.2), u(2.0), u(0.1)];
            (rng.uniform(0.0, 30.0), q, qd)
        })
        .collect();
    let worst = machine_check(&m, &|p| m.with_parameter_values(p), &states)?;
    report("pile press", PARAMETER_NAMES, worst);
    Ok(())
}

#[test]
fn boom_lift_parameter_derivatives_match_central_differences() -> Result<(), Error> {
    use lagrangian::models::boom_lift::{BoomLift, BoomLiftParams, PARAMETER_NAMES};
    let m = BoomLift::new(BoomLiftParams::jlg_660sj())?;
    let q0 = m.static_state().q;
    let t_end = m.params().scenario.t_end;
    let mut rng = Rng(4242);
    let states: Vec<_> = (0..100)
        .map(|_| {
            let mut u = |a: f64| rng.uniform(-a, a);
            let q = q0 + vector![u(0.2), u(0.01), u(0.02)];
            let qd = vector![u(0.1), u(0.05), u(0.05)];
            (rng.uniform(0.0, t_end), q, qd)
        })
        .collect();
    let worst = machine_check(&m, &|p| m.with_parameter_values(p), &states)?;
    report("boom lift", PARAMETER_NAMES, worst);
    Ok(())
}

#[test]
fn a_non_finite_parameter_is_refused_by_name() {
    let e = AtParameters::new(&Oscillator, vector![3.0, f64::NAN, 40.0]).unwrap_err();
    assert!(e.to_string().contains("c [N·s/m]"), "{e}");
}
