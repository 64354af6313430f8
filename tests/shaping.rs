//! Input shapers (issue 17, item 5): the impulses sum to 1; ZV and ZVD leave no residual at
//! their design mode; ZVD's (and EI's) residual has zero slope there, by finite differences of
//! the residual curve, while ZV's has not; the EI conditions hold and agree with Singhose's
//! published fit; the insensitivity widths against their closed forms and the literature; the
//! residual of a simulated mass–spring–damper driven by shaped and unshaped commands against
//! the analytic V(ω, ζ); `apply` against the convolution evaluated pointwise; bad inputs
//! refused by name.
//!
//! `cargo test --test suite shaping:: -- --nocapture` prints the figures quoted in `docs/shaping.md`.

use lagrangian::integrate::{Dopri5, OdeSystem, Options, Problem, Solver};
use lagrangian::models::drives::{HydraulicMotor, Profile};
use lagrangian::nalgebra::{vector, SVector};
use lagrangian::shaping::{Shaper, ShaperKind, DEFAULT_VIBRATION_TOLERANCE};
use lagrangian::Error;
use std::f64::consts::PI;

const DAMPINGS: [f64; 7] = [0.0, 0.005, 0.02, 0.05, 0.1, 0.2, 0.3];
const FREQUENCIES: [f64; 4] = [0.01, 1.0, 37.0, 1e4];

/// Every shaper family at a given mode (EI at two tolerances).
fn all_shapers(omega: f64, zeta: f64) -> Result<Vec<(String, Shaper)>, Error> {
    Ok(vec![
        ("ZV".into(), Shaper::zv(omega, zeta)?),
        ("ZVD".into(), Shaper::zvd(omega, zeta)?),
        ("EI 5 %".into(), Shaper::ei(omega, zeta, 0.05)?),
        ("EI 10 %".into(), Shaper::ei(omega, zeta, 0.10)?),
    ])
}

// ---------------------------------------------------------------------------------------------
// (a) the impulses
// ---------------------------------------------------------------------------------------------

#[test]
fn impulses_sum_to_one_start_at_zero_and_increase() -> Result<(), Error> {
    let mut worst: f64 = 0.0;
    for omega in FREQUENCIES {
        for zeta in DAMPINGS {
            for (name, s) in all_shapers(omega, zeta)? {
                let imp = s.impulses();
                let sum: f64 = imp.iter().map(|i| i.amplitude).sum();
                worst = worst.max((sum - 1.0).abs());
                assert!(
                    (sum - 1.0).abs() <= 4.0 * f64::EPSILON,
                    "{name} ω={omega} ζ={zeta}: Σ = {sum}"
                );
                assert_eq!(imp[0].time, 0.0);
                assert!(
                    imp.windows(2).all(|w| w[1].time > w[0].time),
                    "{name}: {imp:?}"
                );
                assert!(imp.iter().all(|i| i.amplitude > 0.0), "{name}: {imp:?}");
                assert_eq!(s.duration(), imp[imp.len() - 1].time);
                assert_eq!(s.design(), Some((omega, zeta)));
            }
        }
    }
    println!("largest |Σ Aᵢ − 1| over the grid: {worst:e}");
    let id = Shaper::identity();
    assert_eq!(id.kind(), ShaperKind::Identity);
    assert_eq!(id.duration(), 0.0);
    assert_eq!(id.residual_vibration(3.0, 0.1)?, 1.0);
    Ok(())
}

/// The closed forms of Singer & Seering (1990), typed in from the paper's formulas: times are
/// multiples of half the damped period, amplitudes `[1, K]/(1+K)` and `[1, 2K, K²]/(1+K)²`.
#[test]
fn zv_and_zvd_are_singer_and_seerings_closed_forms() -> Result<(), Error> {
    let (omega, zeta) = (5.0_f64, 0.07_f64);
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    let k = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
    let zv = Shaper::zv(omega, zeta)?;
    let zvd = Shaper::zvd(omega, zeta)?;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(1.0);
    assert!(close(zv.impulses()[1].time, PI / wd));
    assert!(close(zv.impulses()[1].amplitude, k / (1.0 + k)));
    assert!(close(zvd.impulses()[2].time, 2.0 * PI / wd));
    assert!(close(
        zvd.impulses()[1].amplitude,
        2.0 * k / (1.0 + k).powi(2)
    ));
    assert!(close(
        zvd.impulses()[2].amplitude,
        k * k / (1.0 + k).powi(2)
    ));
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// (b) zero residual at the design mode
// ---------------------------------------------------------------------------------------------

#[test]
fn zv_and_zvd_leave_no_residual_at_their_design_mode() -> Result<(), Error> {
    let (mut undamped, mut damped): (f64, f64) = (0.0, 0.0);
    for omega in FREQUENCIES {
        for zeta in DAMPINGS {
            for s in [Shaper::zv(omega, zeta)?, Shaper::zvd(omega, zeta)?] {
                let v = s.residual_vibration(omega, zeta)?;
                if zeta == 0.0 {
                    undamped = undamped.max(v);
                    assert!(v <= 1e-15, "{:?} ω={omega}: V = {v:e}", s.kind());
                } else {
                    damped = damped.max(v);
                    assert!(v <= 1e-14, "{:?} ω={omega} ζ={zeta}: V = {v:e}", s.kind());
                }
            }
        }
    }
    println!("largest V at the design mode: undamped {undamped:e}, damped {damped:e}");
    // …and the same shapers do leave vibration off design, so the check above can fail.
    assert!(Shaper::zv(1.0, 0.0)?.residual_vibration(0.9, 0.0)? > 0.1);
    Ok(())
}

/// Undamped, the residual has closed forms: ZV `|cos(πr/2)|`, ZVD `cos²(πr/2)`, EI
/// `|(1 − V)/2 + (1 + V)/2·cos(πr)|` (from the impulse sums by hand).
#[test]
fn undamped_residual_curves_match_their_closed_forms() -> Result<(), Error> {
    let v = 0.05;
    let zv = Shaper::zv(2.0, 0.0)?;
    let zvd = Shaper::zvd(2.0, 0.0)?;
    let ei = Shaper::ei(2.0, 0.0, v)?;
    let ratios: Vec<f64> = (0..=400).map(|i| i as f64 * 0.005).collect();
    let mut worst: f64 = 0.0;
    for (s, exact) in [
        (
            &zv,
            &(|r: f64| (0.5 * PI * r).cos().abs()) as &dyn Fn(f64) -> f64,
        ),
        (&zvd, &|r: f64| (0.5 * PI * r).cos().powi(2)),
        (&ei, &|r: f64| {
            (0.5 * (1.0 - v) + 0.5 * (1.0 + v) * (PI * r).cos()).abs()
        }),
    ] {
        for (r, vr) in s.sensitivity_curve(2.0, 0.0, &ratios)? {
            worst = worst.max((vr - exact(r)).abs());
        }
    }
    assert!(worst < 1e-14, "{worst:e}");
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// (c) the slope of the residual at the design frequency, by finite differences
// ---------------------------------------------------------------------------------------------

/// One-sided difference quotients `(V(ω(1 ± h)) − V(ω))/(±h)` of the residual curve in the
/// frequency ratio (`V` itself is not differentiable where it is zero — it is a modulus — so
/// central differences would hide ZV's kink; one-sided ones show it).
fn one_sided_slopes(s: &Shaper, omega: f64, zeta: f64, h: f64) -> Result<(f64, f64), Error> {
    let v0 = s.residual_vibration(omega, zeta)?;
    let up = (s.residual_vibration(omega * (1.0 + h), zeta)? - v0) / h;
    let down = (v0 - s.residual_vibration(omega * (1.0 - h), zeta)?) / h;
    Ok((down, up))
}

#[test]
fn zvd_and_ei_have_zero_slope_at_the_design_frequency_and_zv_has_not() -> Result<(), Error> {
    let omega = 3.0;
    for zeta in [0.0, 0.02, 0.1, 0.2] {
        for s in [
            Shaper::zvd(omega, zeta)?,
            Shaper::ei(omega, zeta, DEFAULT_VIBRATION_TOLERANCE)?,
        ] {
            // A zero derivative: both one-sided quotients are O(h) and halve with h.
            let (d1, u1) = one_sided_slopes(&s, omega, zeta, 1e-5)?;
            let (d2, u2) = one_sided_slopes(&s, omega, zeta, 5e-6)?;
            println!(
                "{:?} ζ = {zeta}: slopes at h = 1e-5: {d1:+.3e} (below), {u1:+.3e} (above); \
                 h = 5e-6: {d2:+.3e}, {u2:+.3e}",
                s.kind()
            );
            for (a, b) in [(d1, d2), (u1, u2)] {
                assert!(a.abs() < 1e-4, "{:?} ζ={zeta}: slope {a:e}", s.kind());
                assert!(
                    (a / b - 2.0).abs() < 0.01,
                    "{:?} ζ={zeta}: not O(h): {a:e}, {b:e}",
                    s.kind()
                );
            }
        }
        // ZV: a kink, slopes ±π/2 undamped, not shrinking with h.
        let zv = Shaper::zv(omega, zeta)?;
        let (d, u) = one_sided_slopes(&zv, omega, zeta, 1e-5)?;
        println!("ZV ζ = {zeta}: slopes {d:+.4}, {u:+.4}");
        assert!(d < -1.0 && u > 1.0, "ZV ζ={zeta}: {d}, {u}");
        if zeta == 0.0 {
            assert!((u - PI / 2.0).abs() < 1e-4 && (d + PI / 2.0).abs() < 1e-4);
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// The EI conditions, and Singhose's fit
// ---------------------------------------------------------------------------------------------

/// The first local minimum of `V(r·ω)` walking from `r = 1` in steps of `step` (negative:
/// downward), refined by golden-section search between the neighbouring samples.
fn first_minimum(s: &Shaper, omega: f64, zeta: f64, step: f64) -> Result<(f64, f64), Error> {
    let v = |r: f64| s.residual_vibration(r * omega, zeta);
    let mut r = 1.0;
    while v(r + step)? < v(r)? {
        r += step;
    }
    let (mut a, mut b) = (r - step.abs(), r + step.abs());
    let g = (5.0_f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if v(c)? < v(d)? {
            b = d;
        } else {
            a = c;
        }
    }
    let r = 0.5 * (a + b);
    Ok((r, v(r)?))
}

#[test]
fn ei_conditions_hold_from_the_residual_curve() -> Result<(), Error> {
    let omega = 2.5;
    for v in [0.01, 0.05, 0.1, 0.2] {
        for zeta in [0.0, 0.01, 0.05, 0.1, 0.2, 0.3, 0.4] {
            let ei = Shaper::ei(omega, zeta, v)?;
            let at = ei.residual_vibration(omega, zeta)?;
            assert!((at - v).abs() < 1e-13, "V_tol={v} ζ={zeta}: V(ω_m) = {at}");
            // A zero below and above (to the golden section's resolution: V is linear in the
            // distance from a simple zero, so ~1e-8 at a ratio resolution of ~1e-9).
            let (r_lo, v_lo) = first_minimum(&ei, omega, zeta, -1e-3)?;
            let (r_hi, v_hi) = first_minimum(&ei, omega, zeta, 1e-3)?;
            assert!(
                v_lo < 1e-7 && v_hi < 1e-7,
                "V_tol={v} ζ={zeta}: {v_lo:e} {v_hi:e}"
            );
            // Between the zeros the hump stays at or below V_tol, its top at the design.
            let ratios: Vec<f64> = (0..=1000)
                .map(|i| r_lo + (r_hi - r_lo) * i as f64 / 1000.0)
                .collect();
            let top = ei
                .sensitivity_curve(omega, zeta, &ratios)?
                .into_iter()
                .fold(0.0_f64, |m, (_, x)| m.max(x));
            assert!(top <= v * (1.0 + 1e-12), "V_tol={v} ζ={zeta}: hump {top}");
            if v == 0.05 && [0.0, 0.1, 0.3].contains(&zeta) {
                println!("EI V_tol = {v}, ζ = {zeta}: zeros at r = {r_lo:.5} and {r_hi:.5}");
            }
        }
    }
    Ok(())
}

/// Singhose's `EI.m` (the MIT/Georgia Tech input-shaping toolbox, "a surface fit to data
/// calculated with GAMS", stated good for 0 < V < 0.2 and 0 < ζ < 0.25), typed in:
/// amplitudes, and times in units of the damped period `T_d`.
fn singhose_fit(v: f64, z: f64) -> ([f64; 3], [f64; 3]) {
    let a1 = 0.249684
        + 0.249623 * v
        + 0.800081 * z
        + 1.23328 * v * z
        + 0.495987 * z * z
        + 3.17316 * v * z * z;
    let a3 = 0.251489 + 0.21474 * v - 0.832493 * z + 1.41498 * v * z + 0.851806 * z * z
        - 4.90094 * v * z * z;
    let t2 = 0.499899
        + 0.461586 * v * z
        + 4.26169 * v * z * z
        + 1.75601 * v * z.powi(3)
        + 8.57843 * v * v * z
        - 108.644 * v * v * z * z
        + 336.989 * v * v * z.powi(3);
    ([a1, 1.0 - a1 - a3, a3], [0.0, t2, 1.0])
}

/// Singhose's fit and our EI are the same family of shapers normalised differently: the fit
/// puts the third impulse at exactly one damped period (`t₃ = T_d`), ours puts the top of the
/// hump (`V = V_tol`, zero slope) at the design frequency, which makes `t₃` a little shorter
/// (by up to 3.3 % here). Time-scaling a shaper moves its curve along ω at the same ζ and
/// leaves its amplitudes and its `t₂/t₃`, so those must agree with the fit, to the fit's
/// accuracy. That accuracy is known where the exact EI is (ζ = 0): at V ≤ 5 % the fit is off by
/// up to 7.8e-4 in the amplitudes and 1e-4 in `t₂/T_d`; the bounds (3e-3, 5e-4) are asserted
/// for V = 2 % and 5 % over ζ ≤ 0.25. At 10 % and 15 % the differences are printed only: there
/// the fit's own error at ζ = 0 is already 2.4e-3 and 4.2e-3 in the amplitudes, and its `t₂`
/// differences oscillate in ζ (the signature of the fit's large V²ζ² terms, since the exact
/// solution is smooth in ζ).
#[test]
fn ei_agrees_with_singhoses_published_fit() -> Result<(), Error> {
    let omega = 1.0;
    let (mut worst_a, mut worst_t, mut t3_min): (f64, f64, f64) = (0.0, 0.0, 1.0);
    for v in [0.02, 0.05, 0.1, 0.15] {
        for zeta in [0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.25] {
            let ei = Shaper::ei(omega, zeta, v)?;
            let td = 2.0 * PI / (omega * (1.0 - zeta * zeta).sqrt());
            let t3 = ei.duration();
            t3_min = t3_min.min(t3 / td);
            let (a, t) = singhose_fit(v, zeta);
            let mut da: f64 = 0.0;
            let mut dt: f64 = 0.0;
            for (i, imp) in ei.impulses().iter().enumerate() {
                da = da.max((imp.amplitude - a[i]).abs());
                dt = dt.max((imp.time / t3 - t[i]).abs());
            }
            println!("EI V_tol = {v}, ζ = {zeta}: |ΔA| ≤ {da:.1e}, |Δ(t₂/t₃)| = {dt:.1e}");
            if v <= 0.05 {
                worst_a = worst_a.max(da);
                worst_t = worst_t.max(dt);
            }
        }
    }
    println!(
        "EI against Singhose's fit (V 2 % and 5 %, ζ 0–0.25): amplitudes within {worst_a:.2e}, \
         t₂/t₃ within {worst_t:.2e}; our t₃ is {t3_min:.4}·T_d at the shortest (V ≤ 15 %)"
    );
    assert!(worst_a < 3e-3, "{worst_a:e}");
    assert!(worst_t < 5e-4, "{worst_t:e}");
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Insensitivity
// ---------------------------------------------------------------------------------------------

/// The widths of the band `V ≤ 5 %` for the undamped shapers, against closed forms derived
/// from the curves above — ZV: `|cos(πr/2)| = V` at `r = 1 ± (2/π)·asin V`; ZVD:
/// `cos²(πr/2) = V` at `1 ± (2/π)·asin √V`; EI: `(1 − V)/2 + (1 + V)/2·cos πr = V` at
/// `1 ± acos((1 − 3V)/(1 + V))/π` — and the values the literature quotes (Singhose, Seering &
/// Singer 1994 and later: ZV ≈ 0.06, ZVD ≈ 0.29, EI ≈ 0.40).
#[test]
fn insensitivity_widths_match_closed_forms_and_the_literature() -> Result<(), Error> {
    let v: f64 = 0.05;
    let omega = 7.0;
    let half = [
        2.0 / PI * v.asin(),
        2.0 / PI * v.sqrt().asin(),
        ((1.0 - 3.0 * v) / (1.0 + v)).acos() / PI,
    ];
    let literature = [0.06, 0.29, 0.40];
    let shapers = [
        Shaper::zv(omega, 0.0)?,
        Shaper::zvd(omega, 0.0)?,
        Shaper::ei(omega, 0.0, v)?,
    ];
    for ((s, h), lit) in shapers.iter().zip(half).zip(literature) {
        let (lo, hi) = s.insensitivity(omega, 0.0, v)?;
        println!(
            "{:?} undamped: V ≤ 5 % for r in [{lo:.5}, {hi:.5}], width {:.5} (closed form {:.5})",
            s.kind(),
            hi - lo,
            2.0 * h
        );
        assert!((lo - (1.0 - h)).abs() < 1e-12 && (hi - (1.0 + h)).abs() < 1e-12);
        assert!((hi - lo - lit).abs() < 0.005, "width {} vs {lit}", hi - lo);
    }
    // With damping (no closed form): print the widths for docs/shaping.md, and check the
    // edges are where V crosses 5 %.
    for zeta in [0.05, 0.1, 0.2] {
        for s in all_shapers(omega, zeta)?.into_iter().take(3) {
            let (lo, hi) = s.1.insensitivity(omega, zeta, v)?;
            for r in [lo, hi] {
                let x = s.1.residual_vibration(r * omega, zeta)?;
                assert!((x - v).abs() < 1e-12, "{} ζ={zeta}: V({r}) = {x}", s.0);
            }
            println!(
                "{} ζ = {zeta}: [{lo:.5}, {hi:.5}], width {:.5}",
                s.0,
                hi - lo
            );
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// (d) the residual of a simulated mass–spring–damper
// ---------------------------------------------------------------------------------------------

/// `m ẍ + c ẋ + k x = k u(t)`: a mass on a spring whose other end is moved to the commanded
/// position `u(t)` (a crane's trolley and its payload, linearised), with a damper to ground.
struct MassSpring {
    m: f64,
    c: f64,
    k: f64,
    u: Profile,
}

impl OdeSystem<2> for MassSpring {
    fn rhs(&self, t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
        Ok(vector![
            x[1],
            (self.k * (self.u.value(t) - x[0]) - self.c * x[1]) / self.m
        ])
    }
}

/// The amplitude of the free vibration at `t_end`, after the command has ended: with
/// `y = x − u_final`, `y = Re(B e^{λt})`, `λ = −ζω + iω_d`, so
/// `|B e^{λt}| = sqrt(y² + ((ẏ + ζωy)/ω_d)²)`.
fn ringing(omega: f64, zeta: f64, u: Profile, t_end: f64) -> Result<f64, Error> {
    let m = 2.0;
    let sys = MassSpring {
        m,
        c: 2.0 * zeta * omega * m,
        k: omega * omega * m,
        u,
    };
    let stops: Vec<f64> = sys.u.breakpoints().collect();
    let start = sys.u.value(0.0);
    let problem = Problem::new(0.0, vector![start, 0.0], t_end)?.with_stop_times(&stops)?;
    let solver = Dopri5::new(Options::default().rtol(1e-12).atol(1e-14))?;
    let sol = solver.solve(&sys, &problem)?;
    let x = sol.x.last().expect("a solution has a last state");
    let last = sys.u.points()[sys.u.points().len() - 1];
    assert!(last.0 < t_end, "the command must have ended");
    let y = x[0] - last.1;
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    Ok(y.hypot((x[1] + zeta * omega * y) / wd))
}

#[test]
fn simulated_residual_of_a_mass_spring_damper_matches_the_analytic_formula() -> Result<(), Error> {
    let design = 2.0;
    // A ramp of the position (0 → 1 m over 0.7 s) and a trapezoidal move (up and back down).
    let commands = [
        ("ramp", Profile::new(&[(0.5, 0.0), (1.2, 1.0)])?),
        (
            "trapezoid",
            Profile::new(&[(0.3, 0.0), (0.8, 1.0), (2.0, 1.0), (2.4, 0.2)])?,
        ),
    ];
    let mut worst: f64 = 0.0;
    for zeta in [0.0, 0.05] {
        for shaper in [
            Shaper::zv(design, zeta)?,
            Shaper::zvd(design, zeta)?,
            Shaper::ei(design, zeta, 0.05)?,
        ] {
            for ratio in [0.9, 1.15] {
                let omega = ratio * design;
                for (name, u) in &commands {
                    let shaped = shaper.apply(u)?;
                    let t_end = shaped.points()[shaped.points().len() - 1].0 + 3.0;
                    let unshaped = ringing(omega, zeta, u.clone(), t_end)?;
                    let with = ringing(omega, zeta, shaped, t_end)?;
                    // Convolution commutes: the shaped response is Σ Aᵢ x_u(t − tᵢ), so after
                    // both commands end its free vibration is the unshaped one's times
                    // Σ Aᵢ e^{λ(−tᵢ)} — modulus e^{ζωtₙ}·V(ω, ζ), whatever the command.
                    let analytic = shaper.residual_vibration(omega, zeta)?
                        * (zeta * omega * shaper.duration()).exp();
                    let measured = with / unshaped;
                    let err = (measured / analytic - 1.0).abs();
                    worst = worst.max(err);
                    if *name == "ramp" {
                        println!(
                            "{:?} ζ = {zeta}, system at {ratio}·ω_design, {name}: simulated \
                             ratio {measured:.9}, analytic {analytic:.9}, rel. error {err:.1e}",
                            shaper.kind()
                        );
                    }
                    assert!(
                        err < 1e-6,
                        "{:?} ζ={zeta} r={ratio} {name}: {measured} vs {analytic}",
                        shaper.kind()
                    );
                }
            }
        }
    }
    println!("largest relative error of the simulated residual ratio: {worst:.1e}");
    Ok(())
}

/// At the design mode itself the shaped command leaves (almost) nothing ringing: the ZV and ZVD
/// results above are ratios of something to ~0 there, so this checks the absolute amplitude.
#[test]
fn simulated_residual_at_the_design_mode_is_integration_error_only() -> Result<(), Error> {
    let (omega, zeta) = (2.0, 0.05);
    let u = Profile::new(&[(0.5, 0.0), (1.2, 1.0)])?;
    for shaper in [Shaper::zv(omega, zeta)?, Shaper::zvd(omega, zeta)?] {
        let shaped = shaper.apply(&u)?;
        let t_end = shaped.points()[shaped.points().len() - 1].0 + 3.0;
        let unshaped = ringing(omega, zeta, u.clone(), t_end)?;
        let with = ringing(omega, zeta, shaped, t_end)?;
        println!(
            "{:?} at its design mode: ringing {with:.2e} m (unshaped {unshaped:.3} m)",
            shaper.kind()
        );
        assert!(with < 1e-9 && unshaped > 0.1, "{with:e} {unshaped}");
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// (e) apply = the convolution, pointwise
// ---------------------------------------------------------------------------------------------

/// SplitMix64, for reproducible random times.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, a: f64, b: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        a + (b - a) * (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn apply_equals_the_convolution_at_random_times() -> Result<(), Error> {
    let mut rng = Rng(17);
    let profiles = [
        Profile::constant(3.5)?,
        Profile::new(&[(1.0, 0.0), (1.4, 2.0)])?,
        Profile::new(&[
            (-2.0, 1.0),
            (0.0, 1.0),
            (0.3, -4.0),
            (5.0, -4.0),
            (5.1, 7.0),
        ])?,
        // Breakpoints that coincide with shifted ones (spacing = half the ZV period).
        Profile::new(&[(0.0, 0.0), (PI / 2.0, 1.0), (PI, 0.0), (1.5 * PI, 1.0)])?,
    ];
    let mut worst: f64 = 0.0;
    for zeta in [0.0, 0.1] {
        let mut shapers = all_shapers(1.0, zeta)?;
        shapers.push(("identity".into(), Shaper::identity()));
        for (name, s) in &shapers {
            for p in &profiles {
                let shaped = s.apply(p)?;
                let reference = |t: f64| -> f64 {
                    s.impulses()
                        .iter()
                        .map(|i| i.amplitude * p.value(t - i.time))
                        .sum()
                };
                let via_fn = s.shape_fn(|t| p.value(t));
                let (first, last) = (p.points()[0].0, p.points()[p.points().len() - 1].0);
                let scale = p.points().iter().fold(1.0_f64, |m, q| m.max(q.1.abs()));
                for _ in 0..2000 {
                    let t = rng.uniform(first - 3.0, last + s.duration() + 3.0);
                    let err = (shaped.value(t) - reference(t)).abs() / scale;
                    worst = worst.max(err);
                    assert!(
                        err < 1e-14,
                        "{name}: t = {t}: {} vs {}",
                        shaped.value(t),
                        reference(t)
                    );
                    assert_eq!(via_fn(t), reference(t));
                }
                // Constant before the first and after the last breakpoint, like the profile.
                assert_eq!(shaped.points()[0].0, first);
                assert!((shaped.value(first - 10.0) - p.value(first - 10.0)).abs() < 1e-15 * scale);
                let end = last + s.duration();
                assert!(
                    (shaped.points()[shaped.points().len() - 1].0 - end).abs()
                        < 1e-15 * end.abs().max(1.0)
                );
                assert!(
                    (shaped.value(end + 10.0) - p.value(last + 10.0)).abs() < 1e-15 * scale,
                    "{name} {:?} {:?} {}",
                    p.points(),
                    shaped.points(),
                    shaped.value(end + 10.0) - p.value(last + 10.0)
                );
            }
        }
    }
    println!("largest |apply − Σ Aᵢ P(t − tᵢ)| / max|P| at random times: {worst:e}");
    Ok(())
}

#[test]
fn apply_to_motor_shapes_the_reference_speed_only() -> Result<(), Error> {
    let speed = Profile::new(&[(0.0, 0.0), (2.0, 50.0), (10.0, 50.0), (12.0, 0.0)])?;
    let motor = HydraulicMotor::new(5.0, 200.0, speed.clone())?;
    let zvd = Shaper::zvd(1.3, 0.04)?;
    let shaped = zvd.apply_to_motor(&motor)?;
    assert_eq!(shaped.droop(), 5.0);
    assert_eq!(shaped.relief_torque(), 200.0);
    assert_eq!(shaped.speed_ref(), &zvd.apply(&speed)?);
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// (f) bad inputs
// ---------------------------------------------------------------------------------------------

fn refused<T: std::fmt::Debug>(r: Result<T, Error>, name: &str, value: &str, valid: &str) {
    let e = r.expect_err("must be refused");
    let text = e.to_string();
    assert!(text.contains(&format!("`{name}` = {value}")), "{text}");
    assert!(text.contains(valid), "{text}");
}

#[test]
fn bad_inputs_are_refused_by_name() -> Result<(), Error> {
    for bad in [f64::NAN, 0.0, -1.0, f64::INFINITY] {
        refused(
            Shaper::zv(bad, 0.0),
            "natural_frequency",
            &format!("{bad}"),
            "> 0 rad/s",
        );
        refused(
            Shaper::zvd(bad, 0.0),
            "natural_frequency",
            &format!("{bad}"),
            "> 0 rad/s",
        );
        refused(
            Shaper::ei(bad, 0.0, 0.05),
            "natural_frequency",
            &format!("{bad}"),
            "> 0 rad/s",
        );
    }
    refused(
        Shaper::zv(1e-308, 0.0),
        "natural_frequency",
        "1e-308",
        "damped period",
    );
    for bad in [f64::NAN, -0.1, 1.0, 2.0] {
        refused(
            Shaper::zv(1.0, bad),
            "damping_ratio",
            &format!("{bad}"),
            "0 ≤ ζ < 1",
        );
        refused(
            Shaper::ei(1.0, bad, 0.05),
            "damping_ratio",
            &format!("{bad}"),
            "0 ≤ ζ < 1",
        );
    }
    for bad in [f64::NAN, 0.0, 1.0, -0.05] {
        refused(
            Shaper::ei(1.0, 0.1, bad),
            "vibration_tolerance",
            &format!("{bad}"),
            "0 < V < 1",
        );
    }
    // Past the end of the EI family: an error that says where it ended.
    let e = Shaper::ei(1.0, 0.9, 0.05).expect_err("no EI shaper at ζ = 0.9");
    assert!(matches!(e, Error::NotConverged { .. }), "{e}");
    assert!(
        e.to_string().contains("ζ = 0.9 and V_tol = 0.05")
            && e.to_string().contains("ends near ζ = 0.69"),
        "{e}"
    );
    let zvd = Shaper::zvd(2.0, 0.1)?;
    refused(
        zvd.residual_vibration(-1.0, 0.1),
        "omega",
        "-1",
        "≥ 0 rad/s",
    );
    refused(zvd.residual_vibration(1.0, 1.5), "zeta", "1.5", "0 ≤ ζ < 1");
    refused(
        zvd.sensitivity_curve(0.0, 0.1, &[1.0]),
        "design_frequency",
        "0",
        "> 0 rad/s",
    );
    refused(
        zvd.sensitivity_curve(2.0, 0.1, &[1.0, -0.5]),
        "ratios[1]",
        "-0.5",
        "ratio ≥ 0",
    );
    refused(
        zvd.sensitivity_curve(2.0, 0.1, &[1e308]),
        "ratios[0]",
        "1e308",
        "finite",
    );
    refused(
        zvd.insensitivity(2.0, 0.1, 1.5),
        "v_tol",
        "1.5",
        "0 < V < 1",
    );
    // EI leaves 5 % at its design frequency: no band at 3 %.
    let ei = Shaper::ei(2.0, 0.1, 0.05)?;
    refused(
        ei.insensitivity(2.0, 0.1, 0.03),
        "v_tol",
        "0.03",
        "at the design frequency",
    );
    // A profile ending near the top of the floating-point range: delayed by a (very slow)
    // shaper's half period its end overflows.
    let far = Profile::new(&[(0.0, 0.0), (f64::MAX, 1.0)])?;
    let slow = Shaper::zv(1e-300, 0.0)?;
    refused(
        slow.apply(&far),
        "profile point 1 time",
        "1.7976931348623157e308",
        "stays finite",
    );
    assert!(zvd.apply(&far).is_ok()); // 2 s later is still f64::MAX
    Ok(())
}
