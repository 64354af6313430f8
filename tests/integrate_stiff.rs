//! `Rodas4` (Hairer & Wanner's RODAS) on Hairer's stiff test problems, against the published
//! reference solutions; its order, L-stability, counters, stage-failure retries and the shared
//! driver (stop times, events, dense output).
//!
//! Reference solutions, all from the *Test Set for IVP Solvers* (F. Mazzia, C. Magherini et al.,
//! University of Bari, release 2.4, http://www.dm.uniba.it/~testset/), subroutine `solut` of the
//! problem files `vdpol.f`, `rober.f` and `hires.f` (the same values as the report's tables
//! "Reference solution at the end of the integration interval"): computed there with RADAU5 /
//! RADAU at `rtol = atol = h0 = 1.1e-18` in extended precision.
//!
//! Run with `-- --nocapture` for the tables quoted in `docs/integrators.md`. The tolerance sweeps
//! are opt-in: `RODAS_SWEEP=1 cargo test --test suite integrate_stiff:: -- --nocapture` (a few seconds
//! in debug builds).

// rodas.f's end points are kept as it printed them (`%.16e`), one digit beyond f64's.
#![allow(clippy::excessive_precision)]

use lagrangian::integrate::{
    Direction, Dopri5, Event, FiniteDifferenceJacobian, OdeJacobian, OdeSystem, Options, Problem,
    Rodas4, Solution, Solver, StopReason,
};
use lagrangian::nalgebra::{matrix, vector, SMatrix, SVector};
use lagrangian::Error;

// ------------------------------------------------------------------------------------------
// The problems
// ------------------------------------------------------------------------------------------

/// Van der Pol in Hairer's scaling: y1' = y2, y2' = ((1 − y1²)·y2 − y1)/ε.
struct VanDerPol {
    eps: f64,
}
impl OdeSystem<2> for VanDerPol {
    fn rhs(&self, _t: f64, y: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
        Ok(vector![
            y[1],
            ((1.0 - y[0] * y[0]) * y[1] - y[0]) / self.eps
        ])
    }
}
impl OdeJacobian<2> for VanDerPol {
    fn jacobian(&self, _t: f64, y: &SVector<f64, 2>) -> Result<SMatrix<f64, 2, 2>, Error> {
        Ok(matrix![
            0.0, 1.0;
            (-2.0 * y[0] * y[1] - 1.0) / self.eps, (1.0 - y[0] * y[0]) / self.eps
        ])
    }
}

/// Test Set, vdpol.f: ε = 1e-6, y(0) = (2, 0), t ∈ [0, 2].
const VDPOL_REF: [f64; 2] = [0.170_616_773_217_048_3e1, -0.892_809_701_024_797_5];

/// Robertson's chemical kinetics (Test Set, rober.f; Hairer & Wanner II, section IV.1).
struct Robertson;
impl OdeSystem<3> for Robertson {
    fn rhs(&self, _t: f64, y: &SVector<f64, 3>) -> Result<SVector<f64, 3>, Error> {
        let (a, b, c) = (0.04 * y[0], 1e4 * y[1] * y[2], 3e7 * y[1] * y[1]);
        Ok(vector![-a + b, a - b - c, c])
    }
}
impl OdeJacobian<3> for Robertson {
    fn jacobian(&self, _t: f64, y: &SVector<f64, 3>) -> Result<SMatrix<f64, 3, 3>, Error> {
        Ok(matrix![
            -0.04, 1e4 * y[2], 1e4 * y[1];
            0.04, -1e4 * y[2] - 6e7 * y[1], -1e4 * y[1];
            0.0, 6e7 * y[1], 0.0
        ])
    }
}

/// Test Set, rober.f: y(1e11).
const ROBER_REF: [f64; 3] = [
    0.208_334_014_970_125_5e-7,
    0.833_336_077_033_471_3e-13,
    0.999_999_979_166_505,
];

/// HIRES, "High Irradiance RESponse" (Schäfer 1975; Test Set, hires.f; Hairer & Wanner II,
/// section IV.10), with the Test Set's k1 … k9, oks.
struct Hires;
const K: [f64; 9] = [1.71, 0.43, 8.32, 0.69, 0.035, 8.32, 280.0, 0.69, 0.69];
const OKS: f64 = 0.0007;
impl OdeSystem<8> for Hires {
    fn rhs(&self, _t: f64, y: &SVector<f64, 8>) -> Result<SVector<f64, 8>, Error> {
        let [k1, k2, k3, k4, k5, k6, k7, k8, k9] = K;
        let f7 = k7 * y[5] * y[7] - (k2 + k8 + k9) * y[6];
        Ok(SVector::<f64, 8>::from([
            -k1 * y[0] + k2 * y[1] + k6 * y[2] + OKS,
            k1 * y[0] - (k2 + k3) * y[1],
            -(k6 + k1) * y[2] + k2 * y[3] + k5 * y[4],
            k3 * y[1] + k1 * y[2] - (k4 + k2) * y[3],
            -(k5 + k1) * y[4] + k2 * (y[5] + y[6]),
            -k7 * y[5] * y[7] + k8 * y[3] + k1 * y[4] - k2 * y[5] + k8 * y[6],
            f7,
            -f7,
        ]))
    }
}
impl OdeJacobian<8> for Hires {
    fn jacobian(&self, _t: f64, y: &SVector<f64, 8>) -> Result<SMatrix<f64, 8, 8>, Error> {
        let [k1, k2, k3, k4, k5, k6, k7, k8, k9] = K;
        let mut j = SMatrix::<f64, 8, 8>::zeros();
        j[(0, 0)] = -k1;
        j[(0, 1)] = k2;
        j[(0, 2)] = k6;
        j[(1, 0)] = k1;
        j[(1, 1)] = -(k2 + k3);
        j[(2, 2)] = -(k6 + k1);
        j[(2, 3)] = k2;
        j[(2, 4)] = k5;
        j[(3, 1)] = k3;
        j[(3, 2)] = k1;
        j[(3, 3)] = -(k4 + k2);
        j[(4, 4)] = -(k5 + k1);
        j[(4, 5)] = k2;
        j[(4, 6)] = k2;
        j[(5, 3)] = k8;
        j[(5, 4)] = k1;
        j[(5, 5)] = -k7 * y[7] - k2;
        j[(5, 6)] = k8;
        j[(5, 7)] = -k7 * y[5];
        j[(6, 5)] = k7 * y[7];
        j[(6, 6)] = -(k2 + k8 + k9);
        j[(6, 7)] = k7 * y[5];
        j[(7, 5)] = -k7 * y[7];
        j[(7, 6)] = k2 + k8 + k9;
        j[(7, 7)] = -k7 * y[5];
        Ok(j)
    }
}

/// Test Set, hires.f: y(321.8122).
const HIRES_REF: [f64; 8] = [
    0.737_131_257_332_566_8e-3,
    0.144_248_572_631_618_5e-3,
    0.588_872_974_096_757_5e-4,
    0.117_565_134_328_314_9e-2,
    0.238_635_619_883_133_1e-2,
    0.623_896_825_274_279_6e-2,
    0.284_999_839_518_576_9e-2,
    0.285_000_160_481_423_1e-2,
];
const HIRES_T_END: f64 = 321.8122;
const HIRES_Y0: [f64; 8] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057];

fn solver(rtol: f64, atol: f64, h0: Option<f64>) -> Rodas4 {
    let mut o = Rodas4::default_options().rtol(rtol).atol(atol);
    if let Some(h) = h0 {
        o = o.initial_step(h);
    }
    Rodas4::new(o).expect("valid options")
}

fn last<const R: usize>(sol: &Solution<R, 1>) -> SVector<f64, R> {
    sol.final_state().expect("the run integrated something")
}

/// The largest componentwise relative error.
fn relative_error<const R: usize>(y: &SVector<f64, R>, reference: &[f64; R]) -> f64 {
    (0..R)
        .map(|i| ((y[i] - reference[i]) / reference[i]).abs())
        .fold(0.0, f64::max)
}

/// The error measure of the Test Set's "mescd" (mixed error significant correct digits, its
/// `−log10` is the mescd): `max |yᵢ − refᵢ| / (atol/rtol + |refᵢ|)`, the error relative to what
/// the tolerances ask for, so that a component far below `atol/rtol` is judged absolutely.
fn mixed_error<const R: usize>(
    y: &SVector<f64, R>,
    reference: &[f64; R],
    rtol: f64,
    atol: f64,
) -> f64 {
    (0..R)
        .map(|i| (y[i] - reference[i]).abs() / (atol / rtol + reference[i].abs()))
        .fold(0.0, f64::max)
}

fn row<const R: usize>(label: &str, sol: &Solution<R, 1>, err: f64) {
    let s = &sol.stats;
    println!(
        "{label:<34} err {err:9.2e}  steps {:5} (accepted {:5}, rejected {:3})  f {:6}  jac {:5}  \
         LU {:5}  solves {:6}",
        s.accepted + s.rejected,
        s.accepted,
        s.rejected,
        s.rhs_evals,
        s.jacobian_evals,
        s.factorizations,
        s.linear_solves
    );
}

/// With an analytic Jacobian and no stage failures, rodas.f's bookkeeping: `NFCN = NJAC + 5·NSTEP`,
/// `NDEC = NSTEP`, `NSOL = 6·NSTEP`, `NJAC = NACCPT`.
fn assert_rodas_counts<const R: usize>(sol: &Solution<R, 1>) {
    let s = &sol.stats;
    let steps = s.accepted + s.rejected;
    assert_eq!(s.jacobian_evals, s.accepted, "{s:?}");
    assert_eq!(s.factorizations, steps, "{s:?}");
    assert_eq!(s.linear_solves, 6 * steps, "{s:?}");
    assert_eq!(s.rhs_evals, s.jacobian_evals + 5 * steps, "{s:?}");
}

/// What Hairer's own `rodas.f` (version of October 28, 1996, from siconos/siconos
/// `externals/hairer/`, compiled with gfortran 12.2 at -O2 and -O0, bit-identical) printed for
/// the same problem, tolerances and `h0`, with analytic Jacobian and every default: NSTEP,
/// NACCPT, NFCN, NJAC, NDEC, NSOL and y(t_end). See docs/integrators.md for how it was run.
struct RodasF<const R: usize> {
    nstep: usize,
    naccpt: usize,
    nfcn: usize,
    njac: usize,
    ndec: usize,
    nsol: usize,
    y: [f64; R],
}

/// The port takes Hairer's steps: every counter equal, the end point to rounding.
/// (`stats.rejected` also counts rejections before the first accepted step, which rodas.f's
/// NREJCT leaves out, so it is compared as NSTEP − NACCPT.)
fn assert_matches_rodas_f<const R: usize>(sol: &Solution<R, 1>, h: &RodasF<R>) {
    let s = &sol.stats;
    assert_eq!(s.accepted + s.rejected, h.nstep, "NSTEP: {s:?}");
    assert_eq!(s.accepted, h.naccpt, "NACCPT: {s:?}");
    assert_eq!(s.rhs_evals, h.nfcn, "NFCN: {s:?}");
    assert_eq!(s.jacobian_evals, h.njac, "NJAC: {s:?}");
    assert_eq!(s.factorizations, h.ndec, "NDEC: {s:?}");
    assert_eq!(s.linear_solves, h.nsol, "NSOL: {s:?}");
    let y = last(sol);
    let diff = (0..R)
        .map(|i| (y[i] - h.y[i]).abs() / h.y[i].abs())
        .fold(0.0, f64::max);
    println!("    rodas.f: same counts; end point differs by {diff:.1e} relative");
    assert!(
        diff < 1e-9,
        "end point {y:?} against rodas.f {:?}: {diff:e}",
        h.y
    );
}

// ------------------------------------------------------------------------------------------
// Hairer's stiff test problems against the Test Set's reference solutions
// ------------------------------------------------------------------------------------------

#[test]
fn van_der_pol_eps_1e_6_reaches_the_test_set_reference() {
    let vdp = VanDerPol { eps: 1e-6 };
    let p = Problem::new(0.0, vector![2.0, 0.0], 2.0).expect("valid problem");
    println!("Van der Pol, ε = 1e-6, y(0) = (2, 0), t = 2 (Test Set vdpol.f):");
    let hairer = [
        RodasF {
            nstep: 1072,
            naccpt: 1060,
            nfcn: 6420,
            njac: 1060,
            ndec: 1072,
            nsol: 6432,
            y: [1.7061675353961641e+00, -8.9280991134490439e-01],
        },
        RodasF {
            nstep: 5011,
            naccpt: 5003,
            nfcn: 30058,
            njac: 5003,
            ndec: 5011,
            nsol: 30066,
            y: [1.7061677309212782e+00, -8.9280970234363299e-01],
        },
    ];
    for ((tol, bound), h) in [(1e-6, 1e-4), (1e-8, 1e-6)].into_iter().zip(&hairer) {
        let sol = solver(tol, tol, Some(1e-6))
            .solve_with_jacobian(&vdp, &p)
            .expect("Rodas4 integrates van der Pol");
        let err = relative_error(&last(&sol), &VDPOL_REF);
        let mixed = mixed_error(&last(&sol), &VDPOL_REF, tol, tol);
        row(&format!("rtol = atol = {tol:.0e}"), &sol, err);
        println!("    mixed error {mixed:.2e} = {:.2} × rtol", mixed / tol);
        assert_rodas_counts(&sol);
        assert_matches_rodas_f(&sol, h);
        assert!(mixed < tol, "tol {tol}: mixed error {mixed:e} ≥ rtol");
        assert!(err < bound, "tol {tol}: relative error {err:e} ≥ {bound:e}");
    }
}

#[test]
fn van_der_pol_with_hairers_driver_settings() {
    // dr_rodas.f of Hairer's distribution: y(0) = (2, −0.66), rtol = 1e-4, atol = 1e-6·rtol,
    // h0 = 1e-6, analytic Jacobian, autonomous. Run unmodified, it prints "fcn= 2016 jac= 321
    // step= 339 accpt= 321 rejct= 16 dec= 339 sol= 2034" (two of the 18 rejections come before
    // the first accepted step, which its NREJCT does not count).
    let vdp = VanDerPol { eps: 1e-6 };
    let p = Problem::new(0.0, vector![2.0, -0.66], 2.0).expect("valid problem");
    let sol = solver(1e-4, 1e-10, Some(1e-6))
        .solve_with_jacobian(&vdp, &p)
        .expect("Rodas4 integrates van der Pol");
    let y = last(&sol);
    println!("dr_rodas.f settings: y(2) = ({:.10e}, {:.10e})", y[0], y[1]);
    row("rtol 1e-4, atol 1e-10, h0 1e-6", &sol, f64::NAN);
    assert_rodas_counts(&sol);
    assert_matches_rodas_f(
        &sol,
        &RodasF {
            nstep: 339,
            naccpt: 321,
            nfcn: 2016,
            njac: 321,
            ndec: 339,
            nsol: 2034,
            y: [1.7061572228085220e+00, -8.9282094763826925e-01],
        },
    );
    // The limit cycle: by t = 2 the solution has passed one fast transition and lies on the
    // slow branch next to the Test Set's trajectory from (2, 0) (the two starts differ by a
    // transient of a few ε); RADAU5 at rtol 1e-4 from (2, −0.66) printed (1.706161101,
    // −0.8928074777) (third-party run, see docs/integrators.md).
    assert!(relative_error(&y, &VDPOL_REF) < 1e-3, "{y:?}");
}

#[test]
fn robertson_to_1e11_reaches_the_test_set_reference() {
    let p = Problem::new(0.0, vector![1.0, 0.0, 0.0], 1e11).expect("valid problem");
    println!("Robertson, t = 1e11 (Test Set rober.f):");
    let hairer = [
        RodasF {
            nstep: 413,
            naccpt: 412,
            nfcn: 2477,
            njac: 412,
            ndec: 413,
            nsol: 2478,
            y: [
                2.0833444407168120e-08,
                8.3333779343975456e-14,
                9.9999997916647398e-01,
            ],
        },
        RodasF {
            nstep: 1410,
            naccpt: 1409,
            nfcn: 8459,
            njac: 1409,
            ndec: 1410,
            nsol: 8460,
            y: [
                2.0833401974508952e-08,
                8.3333609613331652e-14,
                9.9999997916651839e-01,
            ],
        },
    ];
    for ((rtol, atol, bound), h) in [(1e-6, 1e-12, 1e-3), (1e-8, 1e-14, 1e-5)]
        .into_iter()
        .zip(&hairer)
    {
        let sol = solver(rtol, atol, Some(1e-6))
            .solve_with_jacobian(&Robertson, &p)
            .expect("Rodas4 integrates Robertson");
        let y = last(&sol);
        let err = relative_error(&y, &ROBER_REF);
        let mixed = mixed_error(&y, &ROBER_REF, rtol, atol);
        row(&format!("rtol {rtol:.0e}, atol {atol:.0e}"), &sol, err);
        println!("    mixed error {mixed:.2e} = {:.2} × rtol", mixed / rtol);
        assert!(mixed < rtol, "rtol {rtol}: mixed error {mixed:e} ≥ rtol");
        assert_rodas_counts(&sol);
        assert_matches_rodas_f(&sol, h);
        // Each linear stage conserves y1 + y2 + y3 (its Jacobian's rows sum to zero).
        assert!((y.sum() - 1.0).abs() < 1e-12, "mass {}", y.sum());
        assert!(
            err < bound,
            "rtol {rtol}: relative error {err:e} ≥ {bound:e}"
        );
    }
}

#[test]
fn hires_reaches_the_test_set_reference() {
    let p = Problem::new(0.0, SVector::from(HIRES_Y0), HIRES_T_END).expect("valid problem");
    println!("HIRES, t = 321.8122 (Test Set hires.f):");
    let hairer = [
        RodasF {
            nstep: 78,
            naccpt: 76,
            nfcn: 466,
            njac: 76,
            ndec: 78,
            nsol: 468,
            y: [
                7.3713612938031874e-04,
                1.4424954052887597e-04,
                5.8888170949792939e-05,
                1.1756610022785612e-03,
                2.3864861661365608e-03,
                6.2395035860250180e-03,
                2.8499927965431717e-03,
                2.8500072034568333e-03,
            ],
        },
        RodasF {
            nstep: 488,
            naccpt: 488,
            nfcn: 2928,
            njac: 488,
            ndec: 488,
            nsol: 2928,
            y: [
                7.3713126398951376e-04,
                1.4424857394386594e-04,
                5.8887298649101089e-05,
                1.1756513556842668e-03,
                2.3863563987846130e-03,
                6.2389688797950347e-03,
                2.8499985371020684e-03,
                2.8500014628979370e-03,
            ],
        },
    ];
    for ((tol, bound), h) in [(1e-6, 1e-3), (1e-9, 1e-6)].into_iter().zip(&hairer) {
        let sol = solver(tol, tol, Some(1e-6))
            .solve_with_jacobian(&Hires, &p)
            .expect("Rodas4 integrates HIRES");
        let err = relative_error(&last(&sol), &HIRES_REF);
        let mixed = mixed_error(&last(&sol), &HIRES_REF, tol, tol);
        row(&format!("rtol = atol = {tol:.0e}"), &sol, err);
        println!("    mixed error {mixed:.2e} = {:.2} × rtol", mixed / tol);
        assert!(mixed < tol, "tol {tol}: mixed error {mixed:e} ≥ rtol");
        assert_rodas_counts(&sol);
        assert_matches_rodas_f(&sol, h);
        assert!(err < bound, "tol {tol}: relative error {err:e} ≥ {bound:e}");
    }
}

#[test]
fn finite_difference_jacobians_reach_the_same_references() {
    // Solver::solve differences f; FiniteDifferenceJacobian does the same for solve_with_jacobian.
    let tol = 1e-8;
    let p = Problem::new(0.0, SVector::from(HIRES_Y0), HIRES_T_END).expect("valid problem");
    let s = solver(tol, tol, Some(1e-6));
    let exact = s.solve_with_jacobian(&Hires, &p).expect("exact Jacobian");
    let fd = s.solve(&Hires, &p).expect("differenced Jacobian");
    let wrapped = s
        .solve_with_jacobian(&FiniteDifferenceJacobian::new(Hires).autonomous(true), &p)
        .expect("wrapped");
    for (label, sol) in [
        ("exact", &exact),
        ("Solver::solve", &fd),
        ("wrapper", &wrapped),
    ] {
        let err = relative_error(&last(sol), &HIRES_REF);
        row(&format!("HIRES {tol:.0e} {label}"), sol, err);
        assert!(err < 1e-5, "{label}: {err:e}");
    }
    // R + 1 = 9 evaluations per Jacobian beyond rodas.f's NFCN on the Solver::solve path.
    let s_fd = &fd.stats;
    assert_eq!(
        s_fd.rhs_evals,
        s_fd.jacobian_evals * (1 + 9) + 5 * (s_fd.accepted + s_fd.rejected)
    );
    // The differenced Jacobian agrees with the analytic one to ~1e-7 relative.
    let y = SVector::<f64, 8>::from([1e-3, 2e-4, 5e-5, 1e-3, 2e-3, 6e-3, 3e-3, 3e-3]);
    let ja = Hires.jacobian(0.0, &y).expect("analytic");
    let jf = FiniteDifferenceJacobian::new(Hires)
        .jacobian(0.0, &y)
        .expect("differences");
    let scale = ja.abs().max();
    assert!(
        (ja - jf).abs().max() < 1e-6 * scale,
        "{:e}",
        (ja - jf).abs().max()
    );
}

/// Work–precision tables (opt-in: `RODAS_SWEEP=1`).
#[test]
fn tolerance_sweeps() {
    if std::env::var_os("RODAS_SWEEP").is_none() {
        return;
    }
    let vdp = VanDerPol { eps: 1e-6 };
    let pv = Problem::new(0.0, vector![2.0, 0.0], 2.0).expect("valid");
    let pr = Problem::new(0.0, vector![1.0, 0.0, 0.0], 1e11).expect("valid");
    let ph = Problem::new(0.0, SVector::from(HIRES_Y0), HIRES_T_END).expect("valid");
    for k in 4..=10 {
        let tol = 10f64.powi(-k);
        let s = solver(tol, tol, Some(1e-6));
        if let Ok(sol) = s.solve_with_jacobian(&vdp, &pv) {
            let y = last(&sol);
            row(
                &format!("vdpol tol {tol:.0e}"),
                &sol,
                relative_error(&y, &VDPOL_REF),
            );
            println!("    mixed {:.2e}", mixed_error(&y, &VDPOL_REF, tol, tol));
        }
        let sr = solver(tol, tol * 1e-6, Some(1e-6));
        if let Ok(sol) = sr.solve_with_jacobian(&Robertson, &pr) {
            let y = last(&sol);
            row(
                &format!("rober rtol {tol:.0e} atol {:.0e}", tol * 1e-6),
                &sol,
                relative_error(&y, &ROBER_REF),
            );
            println!(
                "    mixed {:.2e}",
                mixed_error(&y, &ROBER_REF, tol, tol * 1e-6)
            );
        }
        if let Ok(sol) = s.solve_with_jacobian(&Hires, &ph) {
            let y = last(&sol);
            row(
                &format!("hires tol {tol:.0e}"),
                &sol,
                relative_error(&y, &HIRES_REF),
            );
            println!("    mixed {:.2e}", mixed_error(&y, &HIRES_REF, tol, tol));
        }
    }
}

// ------------------------------------------------------------------------------------------
// Order and stability
// ------------------------------------------------------------------------------------------

/// `y' = y·cos t`, exact `exp(sin t)`: smooth and non-autonomous, so `∂f/∂t` matters.
struct Growth {
    with_time_derivative: bool,
}
impl OdeSystem<1> for Growth {
    fn rhs(&self, t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        Ok(x * t.cos())
    }
}
impl OdeJacobian<1> for Growth {
    fn jacobian(&self, t: f64, _x: &SVector<f64, 1>) -> Result<SMatrix<f64, 1, 1>, Error> {
        Ok(matrix![t.cos()])
    }
    fn time_derivative(&self, t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        Ok(if self.with_time_derivative {
            x * -t.sin()
        } else {
            SVector::zeros()
        })
    }
}

fn slope(h: &[f64], e: &[f64]) -> f64 {
    let n = h.len() as f64;
    let lx: Vec<f64> = h.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = e.iter().map(|v| v.ln()).collect();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// Largest error over the steps, and over θ = 0.1, 0.3, …, 0.9 of every step (dense output).
fn errors(sol: &Solution<1, 1>) -> (f64, f64) {
    let exact = |t: f64| t.sin().exp();
    let step = sol
        .t
        .iter()
        .zip(&sol.x)
        .map(|(t, x)| (x[0] - exact(*t)).abs())
        .fold(0.0, f64::max);
    let mut dense: f64 = 0.0;
    for w in sol.t.windows(2) {
        for theta in [0.1, 0.3, 0.5, 0.7, 0.9] {
            let t = w[0] + theta * (w[1] - w[0]);
            let x = sol.dense(t).map_or(f64::NAN, |x| x[0]);
            dense = dense.max((x - exact(t)).abs());
        }
    }
    (step, dense)
}

/// Fixed-step orders of the step and of the dense output, with the exact derivatives, without
/// `∂f/∂t`, and with differences (Solver::solve).
#[test]
fn fixed_step_order_is_four_with_the_time_derivative() {
    let t_end = 6.0;
    let p = Problem::new(0.0, vector![1.0], t_end)
        .expect("valid")
        .dense_output(true);
    let ns = [20usize, 40, 80, 160];
    let hs: Vec<f64> = ns.iter().map(|&n| t_end / n as f64).collect();
    let run = |h: f64, which: u8| {
        let s = Rodas4::new(Options::default().fixed_step(h)).expect("valid");
        let sol = match which {
            0 => s.solve_with_jacobian(
                &Growth {
                    with_time_derivative: true,
                },
                &p,
            ),
            1 => s.solve_with_jacobian(
                &Growth {
                    with_time_derivative: false,
                },
                &p,
            ),
            _ => s.solve(
                &Growth {
                    with_time_derivative: true,
                },
                &p,
            ),
        };
        errors(&sol.expect("fixed-step run"))
    };
    let mut orders = Vec::new();
    for (which, label) in [
        (0u8, "exact J, ∂f/∂t"),
        (1, "exact J, no ∂f/∂t"),
        (2, "differences"),
    ] {
        let (es, ed): (Vec<f64>, Vec<f64>) = hs.iter().map(|&h| run(h, which)).unzip();
        let (ps, pd) = (slope(&hs, &es), slope(&hs, &ed));
        println!(
            "{label:<20} step errors {:?}  order {ps:.2}; dense errors {:?}  order {pd:.2}",
            es.iter().map(|e| format!("{e:.1e}")).collect::<Vec<_>>(),
            ed.iter().map(|e| format!("{e:.1e}")).collect::<Vec<_>>()
        );
        orders.push((ps, pd));
    }
    let (p_exact, d_exact) = orders[0];
    assert!((p_exact - 4.0).abs() < 0.25, "order {p_exact}");
    // CONTRO is a 3rd-order interpolant (local error O(h⁴)).
    assert!(d_exact > 3.5, "dense order {d_exact}");
    assert!((orders[2].0 - 4.0).abs() < 0.25, "FD order {}", orders[2].0);
    // Without ∂f/∂t the method is not the one whose order conditions were solved.
    assert!(orders[1].0 < 3.0, "order without ∂f/∂t {}", orders[1].0);
}

/// Tolerance proportionality: the global error falls with the tolerance.
#[test]
fn adaptive_error_follows_the_tolerance() {
    let p = Problem::new(0.0, vector![1.0], 6.0).expect("valid");
    let mut prev = f64::INFINITY;
    for tol in [1e-5, 1e-7, 1e-9] {
        let sol = solver(tol, tol, None)
            .solve_with_jacobian(
                &Growth {
                    with_time_derivative: true,
                },
                &p,
            )
            .expect("adaptive run");
        let (e, _) = errors(&sol);
        println!(
            "y' = y cos t, tol {tol:.0e}: max error {e:.2e} in {} steps",
            sol.stats.accepted
        );
        assert!(e < 100.0 * tol && e < prev / 10.0, "tol {tol}: {e:e}");
        prev = e;
    }
}

struct Linear<const R: usize>(SMatrix<f64, R, R>);
impl<const R: usize> OdeSystem<R> for Linear<R> {
    fn rhs(&self, _t: f64, x: &SVector<f64, R>) -> Result<SVector<f64, R>, Error> {
        Ok(self.0 * x)
    }
}
impl<const R: usize> OdeJacobian<R> for Linear<R> {
    fn jacobian(&self, _t: f64, _x: &SVector<f64, R>) -> Result<SMatrix<f64, R, R>, Error> {
        Ok(self.0)
    }
}

/// One fixed step of `y' = λy`: the stability function `R(hλ)`.
fn stability(z: f64) -> f64 {
    let p = Problem::new(0.0, vector![1.0], 1.0).expect("valid");
    let sol = Rodas4::new(Options::default().fixed_step(1.0))
        .expect("valid")
        .solve_with_jacobian(&Linear(matrix![z]), &p)
        .expect("one step");
    last(&sol)[0]
}

#[test]
fn l_stability_damps_infinitely_stiff_components() {
    // R(z) → 0 as z → −∞ (stiffly accurate) and |R| ≤ 1 on the negative axis.
    let mut prev = f64::INFINITY;
    for k in 0..=8 {
        let z = -(10f64.powi(k));
        let r = stability(z);
        println!("R({z:.0e}) = {r:.3e}");
        assert!(r.abs() <= 1.0, "|R({z})| = {}", r.abs());
        if k >= 2 {
            // L-stability: |R(z)| = O(1/|z|).
            assert!(r.abs() < 10.0 / z.abs(), "R({z}) = {r:e}");
            assert!(r.abs() < prev, "R not decreasing at {z}");
        }
        prev = r.abs();
    }
    assert!(stability(-1e6).abs() < 1e-5);
    // A-stability on the imaginary axis: a rotation y' = [[0, ω], [−ω, 0]]y keeps |y| ≤ |y0| for
    // any hω.
    for omega in [0.5, 2.0, 10.0, 1e3, 1e6] {
        let p = Problem::new(0.0, vector![1.0, 0.0], 1.0).expect("valid");
        let sol = Rodas4::new(Options::default().fixed_step(1.0))
            .expect("valid")
            .solve_with_jacobian(&Linear(matrix![0.0, omega; -omega, 0.0]), &p)
            .expect("one step");
        let norm = last(&sol).norm();
        println!("|R(i·{omega:e})| = {norm:.6}");
        assert!(norm <= 1.0 + 1e-12, "|R(i{omega})| = {norm}");
    }
}

// ------------------------------------------------------------------------------------------
// Failures in trial steps, and failures that end the run
// ------------------------------------------------------------------------------------------

/// y' = −y on y ≥ 0 only: below zero the model refuses (an `Err`) or returns NaN. The exact
/// solution e^(−t) never leaves the domain, but the stages of a too-large trial step do.
struct Domain {
    nan: bool,
}
impl OdeSystem<1> for Domain {
    fn rhs(&self, t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        if x[0] < 0.0 {
            if self.nan {
                return Ok(vector![f64::NAN]);
            }
            return Err(Error::invalid_parameter(
                "x",
                x[0],
                format!("x ≥ 0 (at t = {t})"),
            ));
        }
        Ok(-x)
    }
}
impl OdeJacobian<1> for Domain {
    fn jacobian(&self, _t: f64, _x: &SVector<f64, 1>) -> Result<SMatrix<f64, 1, 1>, Error> {
        Ok(matrix![-1.0])
    }
}

#[test]
fn a_trial_step_that_leaves_the_domain_is_retried_smaller() {
    for nan in [false, true] {
        // An initial step of 50: the stage arguments x + Σ aᵢⱼkⱼ overshoot below zero.
        let p = Problem::new(0.0, vector![1.0], 10.0).expect("valid");
        let sol = solver(1e-8, 1e-12, Some(50.0))
            .solve_with_jacobian(&Domain { nan }, &p)
            .expect("the retries find a step that stays in the domain");
        let err = (last(&sol)[0] - (-10.0f64).exp()).abs();
        println!("domain (nan = {nan}): {:?}, error {err:.2e}", sol.stats);
        assert!(sol.stats.rejected > 0);
        assert!(err < 1e-9, "{err:e}");
    }
}

/// A model that cannot be evaluated from t = 1 on, while its solution x = t stays smooth.
struct Ends;
impl OdeSystem<1> for Ends {
    fn rhs(&self, t: f64, _x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        if t >= 1.0 {
            Err(Error::MassMatrixNotPositiveDefinite {
                t,
                coordinate: 0,
                pivot: 0.0,
            })
        } else {
            Ok(vector![1.0])
        }
    }
}
impl OdeJacobian<1> for Ends {
    fn jacobian(&self, _t: f64, _x: &SVector<f64, 1>) -> Result<SMatrix<f64, 1, 1>, Error> {
        Ok(matrix![0.0])
    }
}

#[test]
fn a_model_error_ends_the_run_with_the_partial_trajectory() {
    let p = Problem::new(0.0, vector![0.0], 2.0).expect("valid");
    let failure = solver(1e-8, 1e-10, None)
        .solve_with_jacobian(&Ends, &p)
        .expect_err("the model cannot be evaluated beyond t = 1");
    println!("{failure}");
    assert!(matches!(failure.error, Error::MassMatrixNotPositiveDefinite { t, .. } if t >= 1.0));
    let reached = failure.t_reached().expect("some steps were accepted");
    assert!(reached > 0.99 && reached < 1.0, "reached {reached}");
    for (t, x) in failure.partial.t.iter().zip(&failure.partial.x) {
        assert!((x[0] - t).abs() < 1e-12);
    }
}

#[test]
fn matrix_states_are_refused_with_a_message() {
    let p = Problem::new(0.0, SMatrix::<f64, 1, 2>::new(1.0, 0.0), 1.0).expect("valid");
    struct Pair;
    impl OdeSystem<1, 2> for Pair {
        fn rhs(&self, _t: f64, x: &SMatrix<f64, 1, 2>) -> Result<SMatrix<f64, 1, 2>, Error> {
            Ok(SMatrix::<f64, 1, 2>::new(x[1], -x[0]))
        }
    }
    let failure = Rodas4::default()
        .solve(&Pair, &p)
        .expect_err("C = 2 is not supported");
    assert!(failure.to_string().contains("column-vector"), "{failure}");
    assert!(failure.partial.t.is_empty());
}

// ------------------------------------------------------------------------------------------
// The shared driver: stop times, output times, events, dense output
// ------------------------------------------------------------------------------------------

/// A block on a frictionless floor pushed by 2 N (0 ≤ t < 20), −1 N (20 ≤ t < 30), 0 after;
/// m = 1 kg. The motion is piecewise quadratic.
struct Pushed;
fn force(t: f64) -> f64 {
    if t < 20.0 {
        2.0
    } else if t < 30.0 {
        -1.0
    } else {
        0.0
    }
}
impl OdeSystem<2> for Pushed {
    fn rhs(&self, t: f64, x: &SVector<f64, 2>) -> Result<SVector<f64, 2>, Error> {
        Ok(vector![x[1], force(t)])
    }
}
impl OdeJacobian<2> for Pushed {
    fn jacobian(&self, _t: f64, _x: &SVector<f64, 2>) -> Result<SMatrix<f64, 2, 2>, Error> {
        Ok(matrix![0.0, 1.0; 0.0, 0.0])
    }
}
fn pushed_exact(t: f64) -> f64 {
    // x(20) = 400, v(20) = 40; x(30) = 400 + 400 − 50 = 750, v(30) = 30.
    if t < 20.0 {
        t * t
    } else if t < 30.0 {
        let s = t - 20.0;
        400.0 + 40.0 * s - 0.5 * s * s
    } else {
        750.0 + 30.0 * (t - 30.0)
    }
}

#[test]
fn stop_times_output_times_and_events_through_the_shared_driver() {
    let grid: Vec<f64> = (0..=40).map(|i| i as f64).collect();
    let p = Problem::new(0.0, vector![0.0, 0.0], 40.0)
        .expect("valid")
        .dense_output(true)
        .with_stop_times(&[20.0, 30.0])
        .expect("valid")
        .with_output_times(&grid)
        .expect("valid")
        .record_steps(true)
        .with_event(Event::new(|_t, x: &SVector<f64, 2>| x[0] - 100.0).direction(Direction::Rising))
        .with_event(
            Event::new(|_t, x: &SVector<f64, 2>| x[0] - 800.0)
                .direction(Direction::Rising)
                .terminal(true),
        );
    let sol = solver(1e-8, 1e-8, None)
        .solve_with_jacobian(&Pushed, &p)
        .expect("runs");
    assert!(sol.steps_t.contains(&20.0) && sol.steps_t.contains(&30.0));
    for (t, x) in sol.t.iter().zip(&sol.x) {
        assert!(
            (x[0] - pushed_exact(*t)).abs() < 1e-9 * (1.0 + t * t),
            "t {t}"
        );
    }
    // x = 100 at t = 10; x = 800 at 30 + 50/30.
    assert_eq!(sol.events.len(), 2);
    assert!(
        (sol.events[0].t - 10.0).abs() < 1e-10,
        "{}",
        sol.events[0].t
    );
    let t800 = 30.0 + 50.0 / 30.0;
    assert!(
        (sol.events[1].t - t800).abs() < 1e-10,
        "{}",
        sol.events[1].t
    );
    assert_eq!(sol.stop, StopReason::Event(1));
    // The dense output of a quadratic motion is exact (CONTRO is a cubic).
    for i in 0..200 {
        let t = 0.1 + i as f64 * 0.15;
        let x = sol.dense(t).expect("inside the span")[0];
        assert!(
            (x - pushed_exact(t)).abs() < 1e-9 * (1.0 + t * t),
            "dense at {t}"
        );
    }
}

#[test]
fn rodas4_takes_far_fewer_steps_than_dopri5_on_a_stiff_problem() {
    // Robertson to t = 40, both at 1e-6: Dopri5 is held to |hλ| < 3.3 with λ ≈ −1e4.
    let p = Problem::new(0.0, vector![1.0, 0.0, 0.0], 40.0).expect("valid");
    let r = solver(1e-6, 1e-10, None)
        .solve_with_jacobian(&Robertson, &p)
        .expect("Rodas4");
    let d = Dopri5::new(Options::default().rtol(1e-6).atol(1e-10))
        .expect("valid")
        .solve(&Robertson, &p)
        .expect("Dopri5");
    let (yr, yd) = (last(&r), last(&d));
    println!(
        "Robertson to 40: Rodas4 {:?}\n                  Dopri5 {:?}",
        r.stats, d.stats
    );
    // Two independent methods agree (to their tolerances) ...
    assert!((yr - yd).abs().max() < 1e-5, "{yr:?} vs {yd:?}");
    // ... and Dopri5 pays for stability: > 100× the evaluations (measured 483 against 207 524).
    assert!(100 * r.stats.rhs_evals < d.stats.rhs_evals);
}

/// Prothero–Robinson: `y' = λ(y − sin t) + cos t`, λ = −1e6, exact `y = sin t` whatever λ: stiff
/// *and* non-autonomous, so the steps rest on `∂f/∂t` at `|hλ| ≫ 1`.
struct ProtheroRobinson;
const PR_LAMBDA: f64 = -1e6;
impl OdeSystem<1> for ProtheroRobinson {
    fn rhs(&self, t: f64, y: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        Ok(vector![PR_LAMBDA * (y[0] - t.sin()) + t.cos()])
    }
}
impl OdeJacobian<1> for ProtheroRobinson {
    fn jacobian(&self, _t: f64, _y: &SVector<f64, 1>) -> Result<SMatrix<f64, 1, 1>, Error> {
        Ok(matrix![PR_LAMBDA])
    }
    fn time_derivative(&self, t: f64, _y: &SVector<f64, 1>) -> Result<SVector<f64, 1>, Error> {
        Ok(vector![-PR_LAMBDA * t.cos() - t.sin()])
    }
}

#[test]
fn prothero_robinson_stiff_and_non_autonomous() {
    let p = Problem::new(0.0, vector![0.0], 10.0)
        .expect("valid")
        .dense_output(true);
    let s = solver(1e-6, 1e-6, None);
    let exact = s
        .solve_with_jacobian(&ProtheroRobinson, &p)
        .expect("exact derivatives");
    let fd = s.solve(&ProtheroRobinson, &p).expect("differences");
    for (label, sol) in [("exact", &exact), ("differences", &fd)] {
        let err = sol
            .t
            .iter()
            .zip(&sol.x)
            .map(|(t, y)| (y[0] - t.sin()).abs())
            .fold(0.0, f64::max);
        row(&format!("Prothero–Robinson λ = −1e6, {label}"), sol, err);
        assert!(err < 1e-6, "{label}: {err:e}");
        let dense = (1..1000)
            .map(|i| i as f64 * 0.01)
            .map(|t| (sol.dense(t).map_or(f64::NAN, |y| y[0]) - t.sin()).abs())
            .fold(0.0, f64::max);
        println!(
            "    dense output error {dense:.2e} (largest step {:.2})",
            largest_step(sol)
        );
        // An explicit method would need |hλ| < 3.3: 3e6 steps.
        assert!(sol.stats.accepted < 1000, "{label}: {:?}", sol.stats);
    }
    // The error estimate does not see the interpolant: on this problem the step values are
    // slaved to sin t whatever h, the estimate stays small, the steps grow to 2.7 s and the
    // cubic interpolant between them misses sin t by 0.2. Bounding the step restores it, at
    // the 3rd order of CONTRO (errors 1.4e-5 … 2.4e-8 for h = 0.1 … 0.0125).
    let mut hs = vec![];
    let mut es = vec![];
    for max_step in [0.1, 0.05, 0.025, 0.0125] {
        let bounded = Rodas4::new(
            Rodas4::default_options()
                .rtol(1e-6)
                .atol(1e-6)
                .max_step(max_step),
        )
        .expect("valid")
        .solve_with_jacobian(&ProtheroRobinson, &p)
        .expect("runs");
        let dense = (1..1000)
            .map(|i| i as f64 * 0.01 + 0.003)
            .map(|t| (bounded.dense(t).map_or(f64::NAN, |y| y[0]) - t.sin()).abs())
            .fold(0.0, f64::max);
        println!(
            "    max_step {max_step}: dense output error {dense:.2e} in {} steps",
            bounded.stats.accepted
        );
        hs.push(max_step);
        es.push(dense);
    }
    let order = slope(&hs, &es);
    println!("    dense-output order on Prothero–Robinson: {order:.2}");
    assert!((order - 3.0).abs() < 0.3, "{es:?}, order {order}");
}

fn largest_step(sol: &Solution<1, 1>) -> f64 {
    sol.t.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max)
}
