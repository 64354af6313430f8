//! The pile press on the rigid-body path (`pile_press::rigid`): with point masses it is the
//! paper's model; with the boom and counterweight as bodies, `M` changes by their `I_zz` on
//! the slewing coordinate alone; the generic path agrees; and the scenario's dynamic
//! coefficients with and without the bodies' inertia.

mod common;

use common::rel_mat;
use lagrangian::integrate::{Dopri5, Options};
use lagrangian::models::pile_press::rigid::{BodyInertias, RigidBodyPilePress};
use lagrangian::models::pile_press::{PilePress, PilePressParams, PilePressRun, Scenario};
use lagrangian::{derive_equations_of_motion, EquationsOfMotion, Lagrangian};
use nalgebra::SVector;

fn press() -> PilePress {
    PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).expect("valid")
}

/// States along the scenario's range: lift, sways of a few degrees, slewing.
fn states() -> Vec<(f64, SVector<f64, 6>, SVector<f64, 6>)> {
    (0..50)
        .map(|k| {
            let s = k as f64 * 0.37;
            (
                s,
                SVector::from([
                    s.sin(),
                    0.5 * s.cos(),
                    0.05 * (2.0 * s).sin(),
                    0.04 * s.cos(),
                    3.0 * s,
                    0.9 * s.sin(),
                ]),
                SVector::from([
                    0.3 * s.cos(),
                    -0.1,
                    0.2 * s.sin(),
                    -0.15,
                    2.0 * s.cos(),
                    0.1 * s.sin(),
                ]),
            )
        })
        .collect()
}

/// `M` and `h` of two derivations, compared as `common::rel_mat` does.
fn max_rel(a: &EquationsOfMotion<6>, b: &EquationsOfMotion<6>) -> (f64, f64) {
    (
        rel_mat(&a.mass_matrix, &b.mass_matrix),
        rel_mat(&a.velocity_terms, &b.velocity_terms),
    )
}

#[test]
fn with_point_masses_it_is_the_papers_model() {
    let p = press();
    let rigid = RigidBodyPilePress::new(p.clone(), BodyInertias::points()).expect("valid");
    let (mut dm, mut dh) = (0.0f64, 0.0f64);
    for (t, q, qd) in states() {
        let (m, h) = max_rel(
            &rigid.equations_of_motion(t, &q, &qd),
            &p.equations_of_motion(t, &q, &qd),
        );
        dm = dm.max(m);
        dh = dh.max(h);
        let (a, b) = (
            rigid.generalized_forces(t, &q, &qd),
            p.generalized_forces(t, &q, &qd),
        );
        assert_eq!(a, b);
    }
    println!("points on the rigid-body path against the mass-point path: M {dm:.1e}, h {dh:.1e}");
    assert!(dm < 1e-13 && dh < 1e-12, "{dm:e} {dh:e}");
}

#[test]
fn the_bodies_add_their_vertical_moments_to_the_slewing_inertia_only() {
    let p = press();
    let pr = p.params();
    let est = BodyInertias::zyj860b_estimate(pr.m2, pr.m3);
    let rigid = RigidBodyPilePress::new(p.clone(), est).expect("valid");
    // The vertical moments written out here from the bodies the estimate describes: a uniform
    // beam 6.4 m long with a 0.6 m square section, and a 1.0 × 2.5 m block, m(a² + b²)/12.
    let added = pr.m2 * (6.4 * 6.4 + 0.6 * 0.6) / 12.0 + pr.m3 * (1.0 + 2.5 * 2.5) / 12.0;
    assert!((rigid.added_slewing_inertia() - added).abs() < 1e-12 * added);
    for (t, q, qd) in states() {
        let a = rigid.equations_of_motion(t, &q, &qd);
        let b = p.equations_of_motion(t, &q, &qd);
        let mut expected = b.mass_matrix;
        expected[(5, 5)] += added;
        let dm = rel_mat(&a.mass_matrix, &expected);
        let dh = rel_mat(&a.velocity_terms, &b.velocity_terms);
        assert!(dm < 1e-13, "M: {dm:e}");
        // About a fixed principal axis ω × Iω = 0 and ω̇ has no velocity part: h is unchanged.
        assert!(dh < 1e-12, "h: {dh:e}");
        // The generic path (the Hessian of the same T) agrees.
        let g = derive_equations_of_motion(&rigid, t, &q, &qd);
        let (gm, gh) = max_rel(&a, &g);
        assert!(gm < 1e-12 && gh < 1e-12, "generic: {gm:e} {gh:e}");
    }
    let points_inertia = pr.m2 * pr.l2 * pr.l2 + pr.m3 * pr.l3 * pr.l3 + pr.theta21;
    println!(
        "bodies' own I_zz: boom {:.0}, counterweight {:.0} kg·m², together {:.1} % of the \
         crane's points and rotor ({points_inertia:.0} kg·m², without the pile)",
        est.boom[2],
        est.counterweight[2],
        100.0 * added / points_inertia
    );
}

fn run(model: &RigidBodyPilePress) -> PilePressRun {
    let solver =
        Dopri5::new(Options::default().rtol(1e-9).atol(1e-9).max_step(0.01)).expect("options");
    model.simulate_with(&solver).expect("the scenario runs")
}

#[test]
fn the_dynamic_coefficients_with_and_without_the_bodies_inertia() {
    let p = press();
    let pr = p.params();
    let points = RigidBodyPilePress::new(p.clone(), BodyInertias::points()).expect("valid");
    let bodies = RigidBodyPilePress::new(p.clone(), BodyInertias::zyj860b_estimate(pr.m2, pr.m3))
        .expect("valid");
    let (a, b) = (run(&points), run(&bodies));
    let (ka, kb) = (
        a.rope_coefficients(&p).expect("coefficients"),
        b.rope_coefficients(&p).expect("coefficients"),
    );
    let peak_slew = |r: &PilePressRun| r.column(|s| s.qd[5].abs()).into_iter().fold(0.0, f64::max);
    let sway = |r: &PilePressRun| r.column(|s| s.q[3].abs()).into_iter().fold(0.0, f64::max);
    println!(
        "points:  k_start {:.5}, k_brake {:.5}, peak slewing speed {:.5} rad/s, peak sway q4 {:.3e} rad",
        ka[0].k, ka[1].k, peak_slew(&a), sway(&a)
    );
    println!(
        "bodies:  k_start {:.5}, k_brake {:.5}, peak slewing speed {:.5} rad/s, peak sway q4 {:.3e} rad",
        kb[0].k, kb[1].k, peak_slew(&b), sway(&b)
    );
    // The table of docs/models/pile-press.md ("The boom and counterweight as rigid bodies") is
    // this run's, rendered here and compared with the doc's text between its markers.
    let rows: [(&str, f64, f64, &str); 5] = [
        (
            "k_start of the rope force",
            ka[0].k,
            kb[0].k,
            "the hoist's start: the slewing inertia hardly enters it",
        ),
        (
            "k_brake",
            ka[1].k,
            kb[1].k,
            "the crane stops through the torsional mode against more inertia",
        ),
        (
            "Δ after the slewing brake [N]",
            ka[1].excess,
            kb[1].excess,
            "as k_brake, without the division by F_mean",
        ),
        (
            "peak slewing speed [rad/s]",
            peak_slew(&a),
            peak_slew(&b),
            "the same motor against 9 % more slewing inertia",
        ),
        (
            "peak sway across the boom plane q₄ [rad]",
            sway(&a),
            sway(&b),
            "the slewing start's kick, set by the motor's torque",
        ),
    ];
    let mut table = String::from(
        "| quantity | points (the paper's model) | with the bodies' inertia | difference | reason |\n\
         |---|---|---|---|---|\n",
    );
    for (what, x, y, why) in rows {
        table.push_str(&format!(
            "| {what} | {x:.5} | {y:.5} | {:+.2} % | {why} |\n",
            (y - x) / x * 100.0
        ));
    }
    println!("{table}");
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/models/pile-press.md"
    ))
    .expect("docs/models/pile-press.md");
    let begin = "<!-- rigid bodies: begin (generated by tests/pile_press_rigid.rs) -->\n";
    let from = doc.find(begin).expect("begin marker") + begin.len();
    let to = doc[from..]
        .find("<!-- rigid bodies: end -->")
        .expect("end marker")
        + from;
    assert!(
        doc[from..to] == table,
        "the rigid-body table of docs/models/pile-press.md is stale; this run prints:\n{table}"
    );
    // The same motor against more inertia: the crane slews no faster.
    assert!(peak_slew(&b) <= peak_slew(&a) * (1.0 + 1e-9));
    // The rope force's coefficients are those of the hoist, through the pile's sway: they
    // move little (the bodies add ~9 % to the slewing inertia).
    for k in 0..2 {
        assert!((ka[k].k - kb[k].k).abs() < 0.05, "{ka:?} {kb:?}");
    }
}
