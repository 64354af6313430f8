//! The hand-derived pile-press equations (`tests/support/pile_press_closed_form.rs`, the
//! performance baseline) against the AD path at random states: both must describe the same
//! machine before comparing their speed means anything.

#[path = "support/pile_press_closed_form.rs"]
mod closed_form;
#[path = "support/pile_press_energies.rs"]
mod energies;

use energies::{PaperEnergies, PaperKinematics, PaperVelocities};

use lagrangian::{derive_equations_of_motion, Dynamics, Lagrangian};
use nalgebra::{vector, SVector};
use proptest::prelude::*;

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(1e-300)
}

proptest! {
    #[test]
    fn closed_form_equals_ad(
        q1 in -100.0..100.0f64, q2 in -3.0..6.0f64, q3 in -0.6..0.6f64, q4 in -0.6..0.6f64,
        q5 in -100.0..100.0f64, q6 in -3.2..3.2f64,
        v in prop::array::uniform6(-2.0..2.0f64),
        speed in prop::array::uniform2(-60.0..60.0f64),
    ) {
        let p = closed_form::Params::zyj860b();
        let model = PaperEnergies(p);
        let q = vector![q1, q2, q3, q4, q5, q6];
        let qd = vector![speed[0], v[1] * 0.2, v[2], v[3], speed[1], v[5] * 0.2];
        let ad = derive_equations_of_motion(&model, 0.0, &q, &qd);
        let hand = closed_form::terms(&p, &q, &qd);
        let ms = ad.mass_matrix.amax();
        for (a, b) in hand.mass_matrix.iter().zip(ad.mass_matrix.iter()) {
            prop_assert!(rel(*a, *b, ms) < 1e-12, "M {a} vs {b}");
        }
        let hs = ad.velocity_terms.amax().max(1.0);
        for (a, b) in hand.velocity_terms.iter().zip(ad.velocity_terms.iter()) {
            prop_assert!(rel(*a, *b, hs) < 1e-10, "h {a} vs {b}");
        }
        let us = ad.potential_gradient.amax();
        for (a, b) in hand.potential_gradient.iter().zip(ad.potential_gradient.iter()) {
            prop_assert!(rel(*a, *b, us) < 1e-10, "dU {a} vs {b}");
        }
        let ds = ad.dissipation_forces.amax().max(1.0);
        for (a, b) in hand.dissipation_forces.iter().zip(ad.dissipation_forces.iter()) {
            prop_assert!(rel(*a, *b, ds) < 1e-10, "dPhi {a} vs {b}");
        }
        let fast = PaperKinematics(p).equations_of_motion(0.0, &q, &qd);
        for (a, b) in fast.mass_matrix.iter().zip(ad.mass_matrix.iter()) {
            prop_assert!(rel(*a, *b, ms) < 1e-12, "kinematics M {a} vs {b}");
        }
        for (a, b) in fast.velocity_terms.iter().zip(ad.velocity_terms.iter()) {
            prop_assert!(rel(*a, *b, hs) < 1e-10, "kinematics h {a} vs {b}");
        }
        // T with the speeds typed out by hand, on the same generic path.
        let typed = derive_equations_of_motion(&PaperVelocities(p), 0.0, &q, &qd);
        for (a, b) in hand.mass_matrix.iter().zip(typed.mass_matrix.iter()) {
            prop_assert!(rel(*a, *b, ms) < 1e-12, "velocities M {a} vs {b}");
        }
        for (a, b) in hand.velocity_terms.iter().zip(typed.velocity_terms.iter()) {
            prop_assert!(rel(*a, *b, hs) < 1e-10, "velocities h {a} vs {b}");
        }
        for (a, b) in hand.potential_gradient.iter().zip(typed.potential_gradient.iter()) {
            prop_assert!(rel(*a, *b, us) < 1e-10, "velocities dU {a} vs {b}");
        }
        for (a, b) in hand.dissipation_forces.iter().zip(typed.dissipation_forces.iter()) {
            prop_assert!(rel(*a, *b, ds) < 1e-10, "velocities dPhi {a} vs {b}");
        }
        let qdd_typed = PaperVelocities(p).accelerations(0.0, &q, &qd).unwrap();
        let qdd_ad = ad.accelerations(0.0).unwrap();
        let qdd_fast = PaperKinematics(p).accelerations(0.0, &q, &qd).unwrap();
        let qdd_hand = closed_form::accelerations(&p, &q, &qd, &SVector::zeros()).unwrap();
        let s = qdd_ad.amax();
        for (a, b) in qdd_hand.iter().zip(qdd_ad.iter()) {
            prop_assert!(rel(*a, *b, s) < 1e-10, "qdd {a} vs {b}");
        }
        for (a, b) in qdd_fast.iter().zip(qdd_ad.iter()) {
            prop_assert!(rel(*a, *b, s) < 1e-10, "kinematics qdd {a} vs {b}");
        }
        for (a, b) in qdd_typed.iter().zip(qdd_hand.iter()) {
            prop_assert!(rel(*a, *b, s) < 1e-10, "velocities qdd {a} vs {b}");
        }
    }
}
