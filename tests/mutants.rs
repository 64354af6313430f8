//! Mutation evidence for the machine models' checks (issue 20, item 6): each test builds a
//! deliberately wrong model — a Coriolis term with its sign flipped, a body whose mass is left
//! out of T, a drive law with a wrong factor — and shows which check catches it, with the
//! correct model passing the same check by orders of magnitude. Where a check *cannot* see a
//! mutant (a self-consistent wrong model passes its own power balance), the test asserts that
//! too, so that the suite's claims about what each check covers are themselves tested.

#[path = "support/boom_hand.rs"]
mod boom_hand;
#[path = "support/eq23.rs"]
mod eq23;
use boom_hand::Hand;
use lagrangian::kinematics::{self, Kinematics};
use lagrangian::models::boom_lift::{body, BoomLift, BoomLiftParams, KINETIC};
use lagrangian::models::drives::HydraulicMotor;
use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use lagrangian::nalgebra::SVector;
use lagrangian::{DualScalar, Dynamics, EquationsOfMotion, Lagrangian};

fn lift() -> (BoomLift, Hand) {
    // The hand model writes SD1 along the telescope (the axial reading), whose Coriolis term
    // the mutants flip.
    let mut p = BoomLiftParams::jlg_660sj();
    p.telescope.sd1_axis = lagrangian::models::boom_lift::Sd1Axis::Axial;
    p.telescope.sd1_mass = lagrangian::models::boom_lift::Sd1Mass::TelescopeAndTip;
    let m = BoomLift::new(p.clone()).unwrap();
    let s0 = m.static_state().commanded_length;
    (m, Hand { p, s0 })
}

/// A moving state during the lift: the boom luffing and the telescope sliding, so that the
/// Coriolis term 2·m·r·ṙ·θ̇ of the telescope is active.
fn moving(m: &BoomLift, h: &Hand) -> (f64, [f64; 3], [f64; 3]) {
    let st = m.static_state();
    let theta = h.angle_on_path(3.0, st.commanded_length - st.cylinder_length);
    (3.0, [theta + 1e-3, 0.01, 0.02], [0.04, 0.12, -0.2])
}

/// The largest relative residual of Lagrange's equations of the hand energies with `q̈`.
fn lagrange_misfit(h: &Hand, t: f64, q: [f64; 3], qd: [f64; 3], qdd: &SVector<f64, 3>) -> f64 {
    let (res, scale) = h.lagrange_residual(t, q, qd, [qdd[0], qdd[1], qdd[2]]);
    (0..3).map(|i| res[i].abs() / scale[i]).fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------------------------
// Mutant 1: the boom lift's Coriolis term (∂M_θθ/∂u)·u̇·θ̇ in h_θ with its sign flipped.
// ---------------------------------------------------------------------------------------------

struct FlippedCoriolis(BoomLift);

impl Lagrangian<3> for FlippedCoriolis {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 3>, qd: &SVector<D, 3>) -> D {
        self.0.kinetic_energy(t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 3>) -> D {
        self.0.potential_energy(t, q)
    }
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, 3>, qd: &SVector<D, 3>) -> D {
        self.0.dissipation(t, q, qd)
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, 3>,
        qd: &SVector<S, 3>,
    ) -> EquationsOfMotion<3, S> {
        let mut eom = self.0.equations_of_motion(t, q, qd);
        // M_θθ grows with the telescope's reach as Σm(l₀ + u)²: its u-derivative times u̇θ̇ is
        // the Coriolis term 2·m·r·ṙ·θ̇ of the luffing equation. The mutant is evaluated at
        // plain f64 only, so the slope is taken at the real parts.
        let (tr, qr) = (t.re(), q.map(|x| x.re()));
        let du = SVector::<f64, 3>::new(0.0, 1e-5, 0.0);
        let z = SVector::zeros();
        let dm = (self.0.mass_matrix(tr, &(qr + du), &z)[(0, 0)]
            - self.0.mass_matrix(tr, &(qr - du), &z)[(0, 0)])
            / 2e-5;
        eom.velocity_terms[0] -= S::from(2.0 * dm) * qd[1] * qd[0];
        eom
    }
}

/// A sign slip in a Coriolis term: the independent Lagrange check sees it in the luffing
/// equation, and the power balance sees it too (the term does work, 2·(∂M_θθ/∂u)·u̇·θ̇²).
#[test]
fn flipped_coriolis_term_is_caught() {
    let (m, h) = lift();
    let (t, q, qd) = moving(&m, &h);
    let (qs, qds) = (SVector::from(q), SVector::from(qd));
    let good = m.accelerations(t, &qs, &qds).unwrap();
    let mutant = FlippedCoriolis(BoomLift::new(h.p.clone()).unwrap());
    let bad = mutant.accelerations(t, &qs, &qds).unwrap();
    let (fit_good, fit_bad) = (
        lagrange_misfit(&h, t, q, qd, &good),
        lagrange_misfit(&h, t, q, qd, &bad),
    );
    let pb_good = m
        .power_balance(t, &qs, &qds)
        .unwrap()
        .relative_residual()
        .abs();
    let pb_bad = mutant
        .power_balance(t, &qs, &qds)
        .unwrap()
        .relative_residual()
        .abs();
    eprintln!(
        "[figure] flipped Coriolis term: Lagrange misfit {fit_bad:.2e} (model {fit_good:.2e}), \
         power-balance residual {pb_bad:.2e} (model {pb_good:.2e})"
    );
    assert!(fit_good < 1e-9 && pb_good < 1e-10);
    assert!(
        fit_bad > 1e3 * 1e-9,
        "Lagrange check missed the mutant: {fit_bad:e}"
    );
    assert!(
        pb_bad > 1e3 * 1e-10,
        "power balance missed the mutant: {pb_bad:e}"
    );
}

// ---------------------------------------------------------------------------------------------
// Mutant 2: the cabin's mass left out of T (kept in U, so the statics are unchanged).
// ---------------------------------------------------------------------------------------------

struct MissingCabinMass(BoomLift);

impl Kinematics<3, KINETIC> for MissingCabinMass {
    fn weights(&self) -> SVector<f64, KINETIC> {
        let mut w = self.0.weights();
        w[3 * body::CABIN] = 0.0;
        w[3 * body::CABIN + 1] = 0.0;
        w
    }
    fn coordinates<D: DualScalar>(&self, t: D, q: &SVector<D, 3>) -> SVector<D, KINETIC> {
        self.0.coordinates(t, q)
    }
}

impl Lagrangian<3> for MissingCabinMass {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 3>, qd: &SVector<D, 3>) -> D {
        kinematics::kinetic_energy(self, t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 3>) -> D {
        self.0.potential_energy(t, q)
    }
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, 3>, qd: &SVector<D, 3>) -> D {
        self.0.dissipation(t, q, qd)
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, 3>,
        qd: &SVector<S, 3>,
    ) -> EquationsOfMotion<3, S> {
        kinematics::equations_of_motion(self, t, q, qd)
    }
}

/// A body missing from T: the model stays self-consistent — its own power balance holds to
/// rounding, and so would its energy drift and work–energy checks, which use its own T — and
/// the static state and static reactions are unchanged. Lagrange's equations of the energies
/// written from the documented masses catch it; so do the reactions the real model computes
/// from the mutant's accelerations (Newton–Euler about R1 fails).
#[test]
fn missing_body_mass_is_caught_only_by_the_independent_checks() {
    let (m, h) = lift();
    let (t, q, qd) = moving(&m, &h);
    let (qs, qds) = (SVector::from(q), SVector::from(qd));
    let mutant = MissingCabinMass(BoomLift::new(h.p.clone()).unwrap());
    let bad = mutant.accelerations(t, &qs, &qds).unwrap();
    let good = m.accelerations(t, &qs, &qds).unwrap();
    let pb_bad = mutant
        .power_balance(t, &qs, &qds)
        .unwrap()
        .relative_residual()
        .abs();
    assert!(pb_bad < 1e-10, "the mutant's own power balance: {pb_bad:e}");
    let fit_bad = lagrange_misfit(&h, t, q, qd, &bad);
    let fit_good = lagrange_misfit(&h, t, q, qd, &good);
    let ne_bad = m
        .sample_at(t, &qs, &qds, &bad)
        .newton_euler_residual
        .iter()
        .fold(0.0_f64, |a, r| a.max(r.abs()));
    eprintln!(
        "[figure] cabin mass missing from T: own power balance {pb_bad:.2e}; Lagrange misfit \
         {fit_bad:.2e} (model {fit_good:.2e}); Newton–Euler residual {ne_bad:.2e}"
    );
    assert!(fit_good < 1e-9);
    assert!(
        fit_bad > 1e3 * 1e-9,
        "Lagrange check missed the mutant: {fit_bad:e}"
    );
    assert!(
        ne_bad > 1e3 * 1e-10,
        "Newton–Euler missed the mutant: {ne_bad:e}"
    );
}

// ---------------------------------------------------------------------------------------------
// Mutant 3: the pile press's hoist-motor law with its droop counted twice.
// ---------------------------------------------------------------------------------------------

struct DoubledDroop {
    inner: PilePress,
    hoist: HydraulicMotor,
}

impl DoubledDroop {
    fn new() -> Self {
        let inner = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).unwrap();
        let h = inner.hoist_motor();
        let hoist =
            HydraulicMotor::new(2.0 * h.droop(), h.relief_torque(), h.speed_ref().clone()).unwrap();
        Self { inner, hoist }
    }
}

impl Lagrangian<6> for DoubledDroop {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        self.inner.kinetic_energy(t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 6>) -> D {
        self.inner.potential_energy(t, q)
    }
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        self.inner.dissipation(t, q, qd)
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        t: D,
        q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> SVector<D, 6> {
        let mut f = self.inner.generalized_forces(t, q, qd);
        f[0] += self.hoist.torque(t, qd[0]) - self.inner.hoist_motor().torque(t, qd[0]);
        f
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, 6>,
        qd: &SVector<S, 6>,
    ) -> EquationsOfMotion<6, S> {
        let mut eom = self.inner.equations_of_motion(t, q, qd);
        eom.generalized_forces = self.generalized_forces(t, q, qd);
        eom
    }
}

/// A wrong factor in a drive law: the power balance and every energy check of the model use
/// the model's own Q, so they pass; the hand values of eq. (23) catch it.
#[test]
fn wrong_drive_factor_is_caught_by_the_hand_formulas_only() {
    let good = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).unwrap();
    let mutant = DoubledDroop::new();
    let (q, qd) = (eq23::Q, SVector::from(eq23::CASES[2].1));
    let pb = mutant
        .power_balance(0.06, &q, &qd)
        .unwrap()
        .relative_residual()
        .abs();
    assert!(pb < 1e-10, "the mutant's own power balance: {pb:e}");
    let bad = eq23::mismatch(&|t, q, qd| mutant.generalized_forces(t, q, qd));
    let fine = eq23::mismatch(&|t, q, qd| good.generalized_forces(t, q, qd));
    eprintln!(
        "[figure] hoist droop doubled: own power balance {pb:.2e}; eq. (23) mismatch {bad:.2e} \
         (model {fine:.2e})"
    );
    assert!(fine < 1e-12);
    assert!(bad > 1e-2, "eq. (23) check missed the mutant: {bad:e}");
}
