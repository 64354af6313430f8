//! The pile-press equations of motion: `accelerations` by the AD paths against the hand-derived
//! closed form of the same equations (`tests/support/pile_press_closed_form.rs`, tested to
//! agree in `tests/pile_press_closed_form.rs`).
//!
//! Run: `cargo bench -p lagrangian-benches --bench pile_press`.

#[path = "../tests/support/pile_press_closed_form.rs"]
mod closed_form;
#[path = "../tests/support/pile_press_energies.rs"]
mod energies;

use criterion::{criterion_group, criterion_main, Criterion};
use energies::{PaperEnergies, PaperKinematics, PaperVelocities};
use lagrangian::kinematics::{self, Kinematics};
use lagrangian::linear;
use lagrangian::models::pile_press::rigid::{BodyInertias, RigidBodyPilePress};
use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario};
use lagrangian::num_dual::DualVec;
use lagrangian::{Dynamics, Lagrangian};
use nalgebra::{vector, Const, SVector};
use std::hint::black_box;

fn pile_press(c: &mut Criterion) {
    let p = closed_form::Params::zyj860b();
    let q = vector![12.0, 0.02, 0.04, -0.03, 40.0, 0.08];
    let qd = vector![50.0, 0.09, 0.1, -0.05, 51.0, 0.1];
    let zero = SVector::<f64, 6>::zeros();
    let generic = PaperEnergies(p);
    let typed = PaperVelocities(p);
    let structured = PaperKinematics(p);
    let reference = closed_form::accelerations(&p, &q, &qd, &zero).unwrap();
    for got in [
        generic.accelerations(0.0, &q, &qd).unwrap(),
        typed.accelerations(0.0, &q, &qd).unwrap(),
        lagrangian::derive_equations_of_motion_num_dual(&typed, 0.0, &q, &qd)
            .accelerations(0.0)
            .unwrap(),
        structured.accelerations(0.0, &q, &qd).unwrap(),
    ] {
        assert!((got - reference).amax() <= 1e-9 * reference.amax());
    }

    let mut g = c.benchmark_group("pile_press_accelerations");
    g.bench_function("generic_ad", |b| {
        b.iter(|| generic.accelerations(0.0, black_box(&q), black_box(&qd)))
    });
    // T typed from the speeds by hand, as a user of the generic path writes it (issue 18,
    // item 3): the default route (one `KineticJet` pass over T), and num-dual's three passes over T.
    g.bench_function("generic_velocities_ad", |b| {
        b.iter(|| typed.accelerations(0.0, black_box(&q), black_box(&qd)))
    });
    g.bench_function("generic_velocities_num_dual", |b| {
        b.iter(|| {
            lagrangian::derive_equations_of_motion_num_dual(
                &typed,
                0.0,
                black_box(&q),
                black_box(&qd),
            )
            .accelerations(0.0)
        })
    });
    g.bench_function("kinematics_ad", |b| {
        b.iter(|| structured.accelerations(0.0, black_box(&q), black_box(&qd)))
    });
    g.bench_function("closed_form", |b| {
        b.iter(|| closed_form::accelerations(&p, black_box(&q), black_box(&qd), &zero))
    });
    // The same hand-derived terms through the crate's own solve (finite checks and LDLᵀ), so
    // that the ratio measures the derivation alone.
    g.bench_function("closed_form_crate_solve", |b| {
        b.iter(|| closed_form::accelerations_crate_solve(&p, black_box(&q), black_box(&qd)))
    });
    g.finish();

    // The terms of the equations alone, without the solve, to see where the time goes.
    let mut g = c.benchmark_group("pile_press_terms");
    g.bench_function("kinematics_ad", |b| {
        b.iter(|| structured.equations_of_motion(0.0, black_box(&q), black_box(&qd)))
    });
    g.bench_function("closed_form", |b| {
        b.iter(|| closed_form::terms(&p, black_box(&q), black_box(&qd)))
    });
    g.bench_function("kinematics_positions_only", |b| {
        b.iter(|| structured.coordinates(0.0, black_box(&q)))
    });
    g.finish();

    // The passes one by one. The structured path makes one `MotionJet` pass over the positions
    // (J, γ and ∂U/∂q together) and the ∂Φ/∂q̇ pass; the first two rows are the two num-dual
    // passes it replaces, the third the pass over U it saves.
    type Grad = DualVec<f64, Const<6>>;
    let mut g = c.benchmark_group("pile_press_passes");
    g.bench_function("jacobian_of_positions", |b| {
        b.iter(|| {
            let qs =
                SVector::<Grad, 6>::from_fn(|i, _| Grad::from_re(black_box(q)[i]).derivative(i));
            structured.coordinates(Grad::from_re(0.0), &qs)
        })
    });
    g.bench_function("second_derivative_of_positions", |b| {
        b.iter(|| {
            kinematics::coordinate_motion(&structured, 0.0, black_box(&q), black_box(&qd), &zero)
        })
    });
    g.bench_function("potential_gradient", |b| {
        b.iter(|| structured.potential_gradient(0.0, black_box(&q)))
    });
    g.bench_function("dissipation_forces", |b| {
        b.iter(|| structured.dissipation_forces(0.0, black_box(&q), black_box(&qd)))
    });
    g.finish();

    // The solve alone: nalgebra's Cholesky (what the closed form uses) against the whole of
    // `EquationsOfMotion::accelerations` (finite checks and the crate's own LDLᵀ solve).
    let terms = structured.equations_of_motion(0.0, &q, &qd);
    let rhs = terms.forcing();
    let mut g = c.benchmark_group("pile_press_solve");
    g.bench_function("nalgebra_cholesky", |b| {
        b.iter(|| nalgebra::Cholesky::new(black_box(terms.mass_matrix)).map(|c| c.solve(&rhs)))
    });
    g.bench_function("crate_accelerations_from_terms", |b| {
        b.iter(|| black_box(&terms).accelerations(0.0))
    });
    g.finish();

    // The exact Jacobian (`lagrangian::linear`) against one right-hand side, on the model as
    // shipped (drives, brakes, friction through Q) and on the paper's energies alone.
    let shipped = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).unwrap();
    let mut g = c.benchmark_group("pile_press_jacobian");
    g.bench_function("accelerations_shipped", |b| {
        b.iter(|| shipped.accelerations(1.0, black_box(&q), black_box(&qd)))
    });
    g.bench_function("linearize_shipped", |b| {
        b.iter(|| linear::linearize(&shipped, 1.0, black_box(&q), black_box(&qd)))
    });
    g.bench_function("state_jacobian_shipped", |b| {
        b.iter(|| linear::state_jacobian(&shipped, 1.0, black_box(&q), black_box(&qd)))
    });
    g.bench_function("state_jacobian_kinematics_energies", |b| {
        b.iter(|| linear::state_jacobian(&structured, 0.0, black_box(&q), black_box(&qd)))
    });
    g.bench_function("state_jacobian_generic_energies", |b| {
        b.iter(|| linear::state_jacobian(&generic, 0.0, black_box(&q), black_box(&qd)))
    });
    g.finish();
}

/// The shipped model (mass points and rotors on `kinematics`) against the same model on the
/// rigid-body path (`pile_press::rigid`): with point masses (the same equations) and with the
/// boom and counterweight as bodies with inertia tensors (issue 14, item 2: goal ≤ 1.5×).
fn pile_press_bodies(c: &mut Criterion) {
    let press = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).unwrap();
    let pr = press.params();
    let points = RigidBodyPilePress::new(press.clone(), BodyInertias::points()).unwrap();
    let bodies =
        RigidBodyPilePress::new(press.clone(), BodyInertias::zyj860b_estimate(pr.m2, pr.m3))
            .unwrap();
    let q = vector![12.0, 0.02, 0.04, -0.03, 40.0, 0.08];
    let qd = vector![50.0, 0.09, 0.1, -0.05, 51.0, 0.1];
    let a = press.accelerations(1.0, &q, &qd).unwrap();
    let b = points.accelerations(1.0, &q, &qd).unwrap();
    assert!((a - b).amax() <= 1e-12 * a.amax());
    let mut g = c.benchmark_group("pile_press_bodies");
    g.bench_function("mass_points_shipped", |b| {
        b.iter(|| press.accelerations(1.0, black_box(&q), black_box(&qd)))
    });
    g.bench_function("bodies_as_points", |b| {
        b.iter(|| points.accelerations(1.0, black_box(&q), black_box(&qd)))
    });
    g.bench_function("bodies_with_inertia", |b| {
        b.iter(|| bodies.accelerations(1.0, black_box(&q), black_box(&qd)))
    });
    g.finish();
}

/// The shipped model's generalized forces alone (hoist and slewing drives, their brakes, the
/// slewing bearing's friction: `Q` of `Lagrangian::generalized_forces`), in the three phases of
/// the paper's scenario: both drives running (t = 1 s), the hoist braked and the slewing drive
/// running (t = 25 s), both braked (t = 35 s); and `accelerations` in the same phases.
fn pile_press_forces(c: &mut Criterion) {
    let press = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).unwrap();
    let q = vector![12.0, 0.02, 0.04, -0.03, 40.0, 0.08];
    let qd = vector![50.0, 0.09, 0.1, -0.05, 51.0, 0.1];
    let mut g = c.benchmark_group("pile_press_forces");
    for t in [1.0, 25.0, 35.0] {
        g.bench_function(format!("generalized_forces_t{t}"), |b| {
            b.iter(|| press.generalized_forces(black_box(t), black_box(&q), black_box(&qd)))
        });
        g.bench_function(format!("accelerations_shipped_t{t}"), |b| {
            b.iter(|| press.accelerations(black_box(t), black_box(&q), black_box(&qd)))
        });
    }
    g.finish();
}

criterion_group!(benches, pile_press, pile_press_bodies, pile_press_forces);
criterion_main!(benches);
