//! The boom lift's geometry and dynamics checked independently of the model's code (issue 20,
//! item 3): the cylinder length by the law of cosines, every body's pose, the platform's
//! position, velocity and acceleration in closed form, the accelerations against Lagrange's
//! equations evaluated by finite differences of hand-written energies (every component, not
//! the projection on q̇ that power and energy balances see), the damping matrix entry by entry,
//! and the support, joint and pin reactions at moving states against Newton–Euler sums over the
//! bodies' accelerations.
//!
//! The hand model is `tests/support/boom_hand.rs`.

#[path = "support/boom_hand.rs"]
mod boom_hand;
use boom_hand::{cross, dot, frame, Hand, BARREL, BOOM, CABIN, CHASSIS, JIB, LOAD, ROD, TELESCOPE};
use lagrangian::models::boom_lift::{BoomLift, BoomLiftParams, Sd1Axis, Sd1Mass, BODIES};
use lagrangian::nalgebra::SVector;
use lagrangian::Dynamics;

fn model_and_hand(angle: f64) -> (BoomLift, Hand) {
    let mut p = BoomLiftParams::jlg_660sj();
    p.scenario.boom_angle_start = angle;
    // The hand model writes SD1 along the telescope (the axial reading); the lifting reading's
    // geometry is checked in tests/boom_lift.rs (static sag) and tests/boom_lift_prescribed.rs.
    p.telescope.sd1_axis = Sd1Axis::Axial;
    p.telescope.sd1_mass = Sd1Mass::TelescopeAndTip;
    let m = BoomLift::new(p.clone()).expect("valid parameters");
    let s0 = m.static_state().commanded_length;
    (m, Hand { p, s0 })
}

fn sv(a: [f64; 3]) -> SVector<f64, 3> {
    SVector::from(a)
}

fn arr(v: &SVector<f64, 3>) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

/// Moving states `(t, q, q̇)` of the paper's scenario, near the commanded path (the boom angle
/// where the cylinder has the commanded length less the static compression of the oil) at the
/// start, on the plateau, on the ramp-down and after it, with
/// luffing, telescope and platform rates of the sizes the scenario shows and larger.
fn moving_states(m: &BoomLift, h: &Hand) -> Vec<(f64, [f64; 3], [f64; 3])> {
    let st = m.static_state();
    let squeeze = st.commanded_length - st.cylinder_length;
    let on_path = |t: f64| h.angle_on_path(t, squeeze);
    vec![
        (
            0.5,
            [on_path(0.5) + 2e-3, st.q[1] + 4e-3, st.q[2] - 0.01],
            [0.03, -0.04, 0.05],
        ),
        (6.0, [on_path(6.0), -0.02, 0.01], [0.05, 0.02, -0.1]),
        (13.0, [on_path(13.0), -0.05, -0.03], [0.04, 0.1, 0.3]),
        (
            14.5,
            [on_path(14.5) + 1e-3, -0.06, 0.02],
            [-0.01, -0.05, 0.2],
        ),
    ]
}

#[test]
fn cylinder_length_follows_the_law_of_cosines() {
    let (m, h) = model_and_hand(0.0);
    let p = &h.p;
    // Triangle R1–A–B: |R1A| and |R1B| are fixed, the angle at R1 turns with θ.
    let ra = [
        p.cylinder.base_pin[0] - p.boom.pivot[0],
        p.cylinder.base_pin[1] - p.boom.pivot[1],
    ];
    let [b1, b2] = p.cylinder.boom_pin;
    let (la, lb) = (dot(ra, ra).sqrt(), (b1 * b1 + b2 * b2).sqrt());
    for theta in [-0.4_f64, -0.1, 0.0, 0.3, 0.8, 1.2669, 1.4] {
        let gamma = theta + b2.atan2(b1) - ra[1].atan2(ra[0]);
        let s = (la * la + lb * lb - 2.0 * la * lb * gamma.cos()).sqrt();
        let ds = la * lb * gamma.sin() / s;
        let (sm, dsm) = m.cylinder_length(theta);
        assert!((sm - s).abs() < 1e-14 * s, "θ = {theta}: s {sm} vs {s}");
        assert!(
            (dsm - ds).abs() < 1e-13 * ds.abs().max(1.0),
            "θ = {theta}: ds/dθ {dsm} vs {ds}"
        );
        // Also the hand model's s (from the pin coordinates), which the other tests use.
        assert!((h.cylinder([theta, 0.0, 0.0], [0.0; 3]).0 - s).abs() < 1e-14 * s);
    }
    // The default pins: at θ = 0 the cylinder is 1.8465 m long (docs/models/boom-lift.md §2.3).
    assert!((m.cylinder_length(0.0_f64).0 - 1.8465).abs() < 5e-4);
}

#[test]
fn bodies_tip_and_pins_are_where_the_closed_forms_put_them() {
    let (m, h) = model_and_hand(0.0);
    let p = &h.p;
    for q in [
        [0.0, 0.0, 0.0],
        [0.3, -0.05, 0.02],
        [1.1, 0.2, -0.3],
        [-0.35, 0.1, 0.4],
    ] {
        let poses = m.bodies(&sv(q));
        let hand = h.bodies(q, [0.0; 3]);
        for b in 0..BODIES {
            let (a, e) = (&poses[b], &hand[b]);
            assert!(
                (a.x - e.r[0]).abs() < 1e-13 && (a.y - e.r[1]).abs() < 1e-13,
                "body {b} at q = {q:?}: ({}, {}) vs {:?}",
                a.x,
                a.y,
                e.r
            );
            assert!((a.angle - e.angle).abs() < 1e-14, "body {b} angle");
        }
        let tip = m.tip_pin(&sv(q));
        let (e, _) = frame(q[0]);
        let l = p.telescope.tip_at_rest + q[1];
        assert!((tip[0] - (p.boom.pivot[0] + l * e[0])).abs() < 1e-13);
        assert!((tip[1] - (p.boom.pivot[1] + l * e[1])).abs() < 1e-13);
    }
    // A numeric anchor: at q = 0 the tip pin is 9.4 m in front of R1 = (−1.5, 2.35) and the
    // cabin's centre 0.55 m further and 0.65 m lower.
    let b = m.bodies(&sv([0.0; 3]));
    assert!((b[CABIN].x - (-1.5 + 9.4 + 0.55)).abs() < 1e-13);
    assert!((b[CABIN].y - (2.35 - 0.65)).abs() < 1e-13);
    assert!((b[BOOM].x - (-1.5 + 4.5)).abs() < 1e-13 && (b[CHASSIS].y - 0.75).abs() < 1e-15);
}

/// The platform (centre of mass of cabin and load): position and velocity from the hand closed
/// forms, and the acceleration in closed form,
/// `a_R2 = ü e + 2u̇θ̇ n + (l₀ + u)(θ̈ n − θ̇² e)`, `a_off = φ̈(o₁g − o₂f) − φ̇²(o₁f + o₂g)`.
#[test]
fn platform_motion_matches_its_closed_form() {
    let (m, h) = model_and_hand(0.0);
    let p = &h.p;
    for (t, q, qd) in moving_states(&m, &h) {
        let s = m.sample(t, &sv(q), &sv(qd)).unwrap();
        let qdd = arr(&s.qdd);
        let bodies = h.bodies(q, qd);
        let (mk, mq) = (p.cabin.mass, p.load.mass);
        let mix = |a: [f64; 2], b: [f64; 2]| {
            [
                (mk * a[0] + mq * b[0]) / (mk + mq),
                (mk * a[1] + mq * b[1]) / (mk + mq),
            ]
        };
        let pos = mix(bodies[CABIN].r, bodies[LOAD].r);
        let vel = mix(bodies[CABIN].v, bodies[LOAD].v);
        let (e, n) = frame(q[0]);
        let (f, g) = frame(q[2]);
        let l = p.telescope.tip_at_rest + q[1];
        let a_tip: [f64; 2] = core::array::from_fn(|k| {
            qdd[1] * e[k] + 2.0 * qd[1] * qd[0] * n[k] + l * (qdd[0] * n[k] - qd[0] * qd[0] * e[k])
        });
        let a_off = |o: [f64; 2]| -> [f64; 2] {
            core::array::from_fn(|k| {
                qdd[2] * (o[0] * g[k] - o[1] * f[k]) - qd[2] * qd[2] * (o[0] * f[k] + o[1] * g[k])
            })
        };
        let (ak, aq) = (a_off(p.cabin.offset), a_off(p.load.offset));
        let acc = mix(
            [a_tip[0] + ak[0], a_tip[1] + ak[1]],
            [a_tip[0] + aq[0], a_tip[1] + aq[1]],
        );
        for k in 0..2 {
            assert!(
                (s.platform_position[k] - pos[k]).abs() < 1e-13,
                "t = {t}: position"
            );
            assert!(
                (s.platform_velocity[k] - vel[k]).abs() < 1e-13,
                "t = {t}: velocity"
            );
            assert!(
                (s.platform_acceleration[k] - acc[k]).abs() < 1e-12 * acc[k].abs().max(1.0),
                "t = {t}: acceleration {:?} vs {acc:?}",
                s.platform_acceleration
            );
        }
        // The cylinder: length, rate and oil force from the hand forms.
        let (len, rate) = h.cylinder(q, qd);
        assert!((s.cylinder.length - len).abs() < 1e-14 * len);
        assert!((s.cylinder.velocity - rate).abs() < 1e-14);
        assert!((s.cylinder.commanded_length - h.commanded_length(t)).abs() < 1e-13);
        let force = h.oil_force(t, q, qd);
        assert!(
            (s.cylinder.force - force).abs() < 1e-9 * force.abs(),
            "t = {t}: oil force"
        );
    }
}

/// `q̈` from the model satisfies Lagrange's equations of the hand energies, every component,
/// at moving states of the driven scenario (oil-column damping, SD1, levelling, rheonomic
/// command all active) and at a second boom angle.
#[test]
fn accelerations_satisfy_lagranges_equations_by_finite_differences() {
    let mut worst: f64 = 0.0;
    for angle in [0.0, 0.6] {
        let (m, h) = model_and_hand(angle);
        let mut states = moving_states(&m, &h);
        if angle != 0.0 {
            // The second model: near its own static state only (its command starts there).
            states.truncate(1);
        }
        for (t, q, qd) in states {
            let qdd = arr(&m.accelerations(t, &sv(q), &sv(qd)).unwrap());
            let (res, scale) = h.lagrange_residual(t, q, qd, qdd);
            for i in 0..3 {
                let rel = res[i].abs() / scale[i];
                worst = worst.max(rel);
                assert!(
                    rel < 1e-9,
                    "θ₀ = {angle}, t = {t}, equation {i}: residual {:e} of {:e} (q̈ = {qdd:?})",
                    res[i],
                    scale[i]
                );
            }
        }
    }
    eprintln!("[figure] boom lift: worst |Lagrange residual| / largest term = {worst:.2e}");
}

/// `C = ∂²Φ/∂q̇²` entry by entry: `diag(0, d, c_φ) + c_h·(ds/dθ)²·e₁e₁ᵀ`, with ds/dθ from the
/// law of cosines (through the hand pin coordinates: ṡ/θ̇).
#[test]
fn damping_matrix_is_the_closed_form() {
    let (m, h) = model_and_hand(0.0);
    let p = &h.p;
    for (t, theta) in [(0.0, 0.0), (5.0, 0.4), (13.0, 1.0), (20.0, -0.3)] {
        let q = [theta, 0.05, -0.02];
        let ds = h.cylinder(q, [1.0, 0.0, 0.0]).1;
        let c = m.damping_matrix(t, &sv(q));
        let expect = [
            [p.cylinder.damping * ds * ds, 0.0, 0.0],
            [0.0, p.telescope.damping, 0.0],
            [0.0, 0.0, p.levelling.damping],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (c[(i, j)] - expect[i][j]).abs() < 1e-12 * expect[i][j].abs().max(1.0),
                    "t = {t}, θ = {theta}: C[{i}{j}] = {} vs {}",
                    c[(i, j)],
                    expect[i][j]
                );
            }
        }
    }
    // The numbers: SD1's d = 2 kN·s/m (the paper's), the levelling 2.2 kN·m·s/rad.
    let c = m.damping_matrix(0.0, &sv([0.0; 3]));
    assert_eq!((c[(1, 1)], c[(2, 2)]), (2e3, 2.2e3));
}

/// The reactions at moving states against Newton–Euler sums written from the bodies' hand
/// accelerations (with the model's q̈), and Newton–Euler on the boom, the telescope and the
/// platform closed with the hand cylinder-pin force, SD1 and levelling moments.
#[test]
fn reactions_at_moving_states_match_newton_euler_sums() {
    let (m, h) = model_and_hand(0.0);
    let p = &h.p;
    let w = m.total_weight();
    for (t, q, qd) in moving_states(&m, &h) {
        let s = m.sample(t, &sv(q), &sv(qd)).unwrap();
        let qdd = arr(&s.qdd);
        let bodies = h.bodies(q, qd);
        let acc = h.accelerations(q, qd, qdd);
        let all: Vec<usize> = (0..BODIES).collect();
        let tol = 1e-9 * w; // forces [N]; moments [N·m] on lever arms of metres
        let near = |a: f64, b: f64, what: &str| {
            assert!((a - b).abs() < tol, "t = {t}: {what}: {a} vs {b}");
        };
        // The whole machine on a clamp at the front contact.
        let xf = p.supports.front_wheel_x;
        let clamp = h.needed_wrench(&all, [xf, 0.0], &bodies, &acc);
        near(s.front_clamp.fx, clamp[0], "front clamp F_x");
        near(s.front_clamp.fy, clamp[1], "front clamp F_y");
        near(s.front_clamp.tz, clamp[2], "front clamp T_z");
        // Two supports: the rear force from the moment about the front contact.
        let rear = clamp[2] / (p.supports.rear_wheel_x - xf);
        near(s.rear_wheels.fy, rear, "rear wheels F_y");
        near(s.front_wheels.fy, clamp[1] - rear, "front wheels F_y");
        near(s.front_wheels.fx + s.rear_wheels.fx, clamp[0], "wheels F_x");
        // Chassis–turntable joint: everything but the chassis, about the bearing centre.
        let above: Vec<usize> = (1..BODIES).collect();
        let tt = h.needed_wrench(&above, p.supports.slew_bearing, &bodies, &acc);
        near(s.turntable_joint.fx, tt[0], "turntable F_x");
        near(s.turntable_joint.fy, tt[1], "turntable F_y");
        near(s.turntable_joint.tz, tt[2], "turntable T_z");
        // Boom root: boom, telescope, jib, cabin, load about R1.
        let boom_set = [BOOM, TELESCOPE, JIB, CABIN, LOAD];
        let root = h.needed_wrench(&boom_set, p.boom.pivot, &bodies, &acc);
        near(s.boom_root.fx, root[0], "boom root F_x");
        near(s.boom_root.fy, root[1], "boom root F_y");
        near(s.boom_root.tz, root[2], "boom root T_z");

        // The cylinder: moments of barrel and rod about A give the pin force normal to the
        // cylinder, the rod's axial balance (oil force on the piston) its axial part.
        let (b_pin, _) = h.rod_pin(q, qd);
        let a_pin = p.cylinder.base_pin;
        let d = [b_pin[0] - a_pin[0], b_pin[1] - a_pin[1]];
        let len = dot(d, d).sqrt();
        let ec = [d[0] / len, d[1] / len];
        let nc = [-ec[1], ec[0]];
        let cyl = h.needed_wrench(&[BARREL, ROD], a_pin, &bodies, &acc);
        let rod = h.needed_wrench(&[ROD], a_pin, &bodies, &acc);
        let normal = cyl[2] / len;
        let axial = rod[0] * ec[0] + rod[1] * ec[1] - h.oil_force(t, q, qd);
        let boom_on_rod = [
            axial * ec[0] + normal * nc[0],
            axial * ec[1] + normal * nc[1],
        ];
        near(s.cylinder_pin[0], -boom_on_rod[0], "cylinder pin F_x");
        near(s.cylinder_pin[1], -boom_on_rod[1], "cylinder pin F_y");
        near(s.pivot_pin[0], root[0] + boom_on_rod[0], "pivot pin F_x");
        near(s.pivot_pin[1], root[1] + boom_on_rod[1], "pivot pin F_y");

        // Newton–Euler with these forces: the model's q̈ must close all three balances.
        let lev = -p.levelling.stiffness * q[2] - p.levelling.damping * qd[2];
        let r_b = [b_pin[0] - p.boom.pivot[0], b_pin[1] - p.boom.pivot[1]];
        let about_r1 = root[2] - cross(r_b, [-boom_on_rod[0], -boom_on_rod[1]]) - lev;
        assert!(
            about_r1.abs() < 1e-9 * root[2].abs().max(w),
            "t = {t}: boom moment {about_r1}"
        );
        let (e, _) = frame(q[0]);
        let tele = h.needed_wrench(&[TELESCOPE, JIB, CABIN, LOAD], p.boom.pivot, &bodies, &acc);
        let sd1 = -p.telescope.stiffness * q[1] - p.telescope.damping * qd[1];
        let axial_balance = tele[0] * e[0] + tele[1] * e[1] - sd1;
        assert!(
            axial_balance.abs() < 1e-9 * w,
            "t = {t}: telescope {axial_balance}"
        );
        let (r2, _) = h.tip(q, qd);
        let plat = h.needed_wrench(&[CABIN, LOAD], r2, &bodies, &acc);
        assert!(
            (plat[2] - lev).abs() < 1e-9 * w,
            "t = {t}: platform {} vs {lev}",
            plat[2]
        );
        // Moving, not at rest: the inertial part is not negligible in these checks.
        let inertial = (clamp[1] - w).abs();
        eprintln!(
            "[figure] boom lift at t = {t}: Σ m a_y = {inertial:.3e} N, Σ m a_x = {:.3e} N",
            clamp[0]
        );
        assert!(
            inertial > 1e3 * tol,
            "t = {t}: Σ m a_y = {inertial} N is too small"
        );
    }
}
