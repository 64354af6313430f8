//! Issue 26, item 3: identification on the machines' exact sensitivities.
//!
//! Synthetic data: the targets are outputs of plain runs of each machine's *own* model
//! (`with_parameter_values`, integrated as a [`SecondOrder`] run) at known parameters; the fit
//! predicts them with [`Sensitivities`] runs of the [`Parametric`] equations. Checked:
//!
//! - noise-free targets: the known parameters recovered to ≤ 1e-8 (relative) from a start
//!   25–40 % off, on both machines;
//! - noisy targets (Gaussian, fixed seeds): the known parameters inside the fit's reported
//!   95 % intervals in 90–99 of 100 seeds (the pile press);
//! - a machine fit that cannot determine its unknowns is refused naming the combination.
//!
//! Run with `--nocapture` for the figures.

use lagrangian::identification::{
    identifiability, identify, predict, Experiment, FitOptions, Prediction, Target, Unknown,
};
use lagrangian::integrate::{Dopri5, Options, Problem, SecondOrder, Solver};
use lagrangian::models::boom_lift::{BoomLift, BoomLiftParams};
use lagrangian::models::pile_press::{PilePress, PilePressParams, Scenario, DRIVE_PARAMETER_NAMES};
use lagrangian::sensitivity::run::{output_sensitivity, window_maximum, Output, Sensitivities};
use lagrangian::sensitivity::{AtParameters, Parametric, Subset};
use lagrangian::{DualScalar, Error};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};

type Res = Result<(), Box<dyn std::error::Error>>;

/// Numbers in scientific notation, for the printed figures.
fn sci(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.2e}")).collect();
    format!("[{}]", parts.join(", "))
}

fn options(rtol: f64) -> Options {
    Options::default()
        .rtol(rtol)
        .atol(rtol * 1e-2)
        .max_steps(10_000_000)
}

/// What a machine run reports as targets: an output at sample times, and its maximum over
/// the whole run.
struct RunExperiment<'a, M: ?Sized, Y, const N: usize, const P: usize, const Q: usize> {
    subset: Subset<'a, M, P, Q>,
    output: Y,
    times: Vec<f64>,
    x0: (SVector<f64, N>, SVector<f64, N>),
    stops: Vec<f64>,
    t_end: f64,
    rtol: f64,
    runs: usize,
}

impl<M, Y, const N: usize, const P: usize, const Q: usize> RunExperiment<'_, M, Y, N, P, Q>
where
    M: Parametric<N, P>,
    Y: Output<N, Q>,
{
    /// A plain run of the [`Parametric`] equations at `theta` ([`AtParameters`]): the values
    /// alone, for the fit's trial points; the maximum by the same grid and golden section as
    /// the targets.
    fn values_only(&self, theta: &[f64]) -> Result<Prediction, Error> {
        let p = SVector::<f64, Q>::from_column_slice(theta);
        let model = AtParameters::new(&self.subset, p)?;
        let output = &self.output;
        let values = plain_targets(
            &model,
            &|t, x| output.value(&p, t, &x.column(0).into_owned(), &x.column(1).into_owned()),
            &self.times,
            &self.x0,
            &self.stops,
            self.t_end,
            self.rtol,
        )?;
        Ok(Prediction {
            values: DVector::from_vec(values),
            jacobian: None,
        })
    }

    /// The sensitivity run at `theta`: values and `∂y/∂θ`. `C = 2(1 + Q)`.
    fn with_sensitivities<const C: usize>(&self, theta: &[f64]) -> Result<Prediction, Error> {
        let p = SVector::<f64, Q>::from_column_slice(theta);
        let sys = Sensitivities::<_, N, Q, C>::with_parameters(&self.subset, p)?;
        let problem = Problem::new(0.0, sys.state(&self.x0.0, &self.x0.1), self.t_end)?
            .with_stop_times(&self.stops)?
            .dense_output(true);
        let sol = Dopri5::new(options(self.rtol))?.solve(&sys, &problem)?;
        let m = self.times.len() + 1;
        let mut values = DVector::zeros(m);
        let mut jacobian = DMatrix::zeros(m, Q);
        for (i, &t) in self.times.iter().enumerate() {
            let (y, dy) = output_sensitivity(&sys, &self.output, t, &sol.dense(t)?);
            values[i] = y;
            jacobian.row_mut(i).copy_from(&dy.transpose());
        }
        let max = window_maximum(&sys, &self.output, &sol, (0.0, self.t_end), 400)?;
        values[m - 1] = max.value;
        jacobian
            .row_mut(m - 1)
            .copy_from(&max.sensitivity.transpose());
        Ok(Prediction {
            values,
            jacobian: Some(jacobian),
        })
    }
}

/// Targets from a plain run of `model` (the machine's own equations), with the maximum found
/// by a grid search and golden section on the dense output (not `window_maximum`).
fn plain_targets<L: lagrangian::Lagrangian<N>, const N: usize>(
    model: &L,
    y: &dyn Fn(f64, &SMatrix<f64, N, 2>) -> f64,
    times: &[f64],
    x0: &(SVector<f64, N>, SVector<f64, N>),
    stops: &[f64],
    t_end: f64,
    rtol: f64,
) -> Result<Vec<f64>, Error> {
    let problem = Problem::new(0.0, SecondOrder::<L, N>::state(&x0.0, &x0.1), t_end)?
        .with_stop_times(stops)?
        .dense_output(true);
    let sol = Dopri5::new(options(rtol))?.solve(&SecondOrder::new(model), &problem)?;
    let f = |t: f64| -> Result<f64, Error> { Ok(y(t, &sol.dense(t)?)) };
    let mut out: Vec<f64> = times.iter().map(|&t| f(t)).collect::<Result<_, _>>()?;
    let grid = 400;
    let h = t_end / grid as f64;
    let (mut best_i, mut best) = (0, f(0.0)?);
    for i in 1..=grid {
        let v = f(h * i as f64)?;
        if v > best {
            (best_i, best) = (i, v);
        }
    }
    let (mut lo, mut hi) = (
        (h * (best_i as f64 - 1.0)).max(0.0),
        (h * (best_i as f64 + 1.0)).min(t_end),
    );
    let r = 0.5 * (5.0_f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (m1, m2) = (hi - r * (hi - lo), lo + r * (hi - lo));
        if f(m1)? < f(m2)? {
            lo = m1;
        } else {
            hi = m2;
        }
    }
    out.push(best.max(f(0.5 * (lo + hi))?));
    Ok(out)
}

/// The pile press's hook load `c·S₁·Δl + c²·K·(Rq̇₁ − q̇₂)`, `Δl = c(Rq₁ − q₂) + m₄g/(cS₁)`,
/// with p = (S₁, K) of [`Subset`] `[6, 8]`.
struct HookLoad {
    c: f64,
    r: f64,
    m4g: f64,
}
impl Output<6, 2> for HookLoad {
    fn value<D: DualScalar>(
        &self,
        p: &SVector<D, 2>,
        _t: D,
        q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> D {
        let (s1, k) = (p[0], p[1]);
        let dl = (q[0] * self.r - q[1]) * self.c + (s1 * self.c).recip() * self.m4g;
        dl * s1 * self.c + (qd[0] * self.r - qd[1]) * k * (self.c * self.c)
    }
}

/// The pile press over its first 2 s (hoist start): the hook load at eight times and its
/// maximum, as functions of the rope-fall stiffness S₁ and damping K.
fn pile_press_experiment(
    m: &PilePress,
    rtol: f64,
) -> Result<RunExperiment<'_, PilePress, HookLoad, 6, 10, 2>, Error> {
    let t_end = 2.0;
    Ok(RunExperiment {
        subset: Subset::<_, 10, 2>::new(m, [6, 8])?,
        output: HookLoad {
            c: m.params().hook_factor(),
            r: m.params().r,
            m4g: m.params().m4 * m.params().g,
        },
        times: vec![0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2, 1.6],
        x0: m.static_equilibrium(),
        stops: m.stop_times().into_iter().filter(|t| *t < t_end).collect(),
        t_end,
        rtol,
        runs: 0,
    })
}

impl Experiment for RunExperiment<'_, PilePress, HookLoad, 6, 10, 2> {
    fn predict(&mut self, theta: &[f64], with_jacobian: bool) -> Result<Prediction, Error> {
        self.runs += 1;
        if with_jacobian {
            self.with_sensitivities::<6>(theta)
        } else {
            self.values_only(theta)
        }
    }
}

fn pile_press_targets(m: &PilePress, truth: [f64; 2]) -> Result<Vec<f64>, Error> {
    let e = pile_press_experiment(m, 1e-12)?;
    let full = e.subset.full_values(&SVector::from(truth));
    let own = m.with_parameter_values(&full)?;
    plain_targets(
        &own,
        &|_t, x| own.hook_load(&x.column(0).into_owned(), &x.column(1).into_owned()),
        &e.times,
        &e.x0,
        &e.stops,
        e.t_end,
        1e-12,
    )
}

fn named_targets(names: &[String], values: &[f64], sigma: &[f64]) -> Vec<Target> {
    names
        .iter()
        .zip(values)
        .zip(sigma)
        .map(|((n, v), s)| Target::new(n.clone(), *v, *s).expect("finite"))
        .collect()
}

fn hook_names(times: &[f64]) -> Vec<String> {
    let mut n: Vec<String> = times
        .iter()
        .map(|t| format!("hook load at {t} s [N]"))
        .collect();
    n.push("hook load max over [0, 2] s [N]".into());
    n
}

#[test]
fn pile_press_rope_stiffness_and_damping_are_recovered_from_noise_free_targets() -> Res {
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let truth = [m.params().s1, m.params().k];
    let values = pile_press_targets(&m, truth)?;
    let mut e = pile_press_experiment(&m, 1e-12)?;
    let names = hook_names(&e.times);
    let sigma: Vec<f64> = values.iter().map(|v| 1e-3 * v.abs()).collect();
    let targets = named_targets(&names, &values, &sigma);
    let names = e.subset.parameter_names();
    let unknowns = [
        Unknown::new(names[0], 1.25 * truth[0], (0.2 * truth[0], 5.0 * truth[0]))?,
        Unknown::new(
            names[1],
            0.6 * truth[1],
            (0.01 * truth[1], 100.0 * truth[1]),
        )?,
    ];
    let fit = identify(&mut e, &unknowns, &targets, &FitOptions::default())?;
    let err: Vec<f64> = fit
        .values()
        .iter()
        .zip(truth)
        .map(|(v, t)| (v - t).abs() / t)
        .collect();
    println!(
        "pile press (S1, K) from {:?}: fitted {:?}, relative errors {}, χ² {:.1e}, \
         {} evaluations, {} iterations ({}); singular values {:?}",
        unknowns.iter().map(|u| u.initial).collect::<Vec<_>>(),
        fit.values(),
        sci(&err),
        fit.chi_square,
        fit.evaluations,
        fit.iterations,
        fit.termination,
        fit.combinations
            .iter()
            .map(|c| c.singular_value)
            .collect::<Vec<_>>()
    );
    assert!(err.iter().all(|e| *e <= 1e-8), "{err:?}");
    assert_eq!(
        fit.evaluations, e.runs,
        "evaluations counted as the experiment ran"
    );
    Ok(())
}

/// A normal deviate from a fixed seed: SplitMix64 and Box–Muller.
struct Normal(u64);
impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn sample(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

#[test]
fn pile_press_noisy_fits_cover_the_truth_with_their_95_percent_intervals() -> Res {
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let truth = [m.params().s1, m.params().k];
    let exact = pile_press_targets(&m, truth)?;
    // 0.1 % of each value (≈ 47 N): K is then determined to about 6 %, S₁ to about 1 %, where
    // the fit is close to linear. At 0.5 % (K's standard error 29 %) the linearised intervals
    // covered S₁ 97 times and K only 88 (docs/sensitivities.md, "Identification"): the
    // intervals of a fit that is nonlinear over its own uncertainty are too narrow.
    let sigma: Vec<f64> = exact.iter().map(|v| 1e-3 * v.abs()).collect();
    // The runs' error (rtol 1e-9: ≲ 1e-4 N) is far below the noise.
    let mut e = pile_press_experiment(&m, 1e-9)?;
    let names = hook_names(&e.times);
    let pnames = e.subset.parameter_names();
    let unknowns = [
        Unknown::new(pnames[0], truth[0], (0.2 * truth[0], 5.0 * truth[0]))?,
        Unknown::new(pnames[1], truth[1], (0.01 * truth[1], 100.0 * truth[1]))?,
    ];
    let seeds = 100;
    let mut covered = [0usize; 2];
    let mut chi2 = 0.0;
    let mut rel_se = [0.0; 2];
    for seed in 0..seeds {
        let mut normal = Normal(0x1d_2026_1224 + seed);
        let noisy: Vec<f64> = exact
            .iter()
            .zip(&sigma)
            .map(|(v, s)| v + s * normal.sample())
            .collect();
        let targets = named_targets(&names, &noisy, &sigma);
        let fit = identify(&mut e, &unknowns, &targets, &FitOptions::default())?;
        for k in 0..2 {
            let (lo, hi) = fit.unknowns[k].interval_95;
            covered[k] += usize::from(lo <= truth[k] && truth[k] <= hi);
            rel_se[k] += fit.unknowns[k].standard_error / truth[k] / seeds as f64;
        }
        chi2 += fit.chi_square / seeds as f64;
    }
    println!(
        "pile press, {seeds} noisy fits: truth inside the 95 % intervals {covered:?} times; \
         mean χ² {chi2:.2} for {} degrees of freedom; mean relative standard errors {}; \
         {} runs",
        names.len() - 2,
        sci(&rel_se),
        e.runs
    );
    for c in covered {
        assert!((90..=99).contains(&c), "{covered:?}");
    }
    Ok(())
}

/// The boom lift's SD1 deflection u = q₂, with p = (SD1 k, SD1 d).
struct Deflection;
impl Output<3, 2> for Deflection {
    fn value<D: DualScalar>(
        &self,
        _p: &SVector<D, 2>,
        _t: D,
        q: &SVector<D, 3>,
        _qd: &SVector<D, 3>,
    ) -> D {
        -q[1]
    }
}

impl Experiment for RunExperiment<'_, BoomLift, Deflection, 3, 10, 2> {
    fn predict(&mut self, theta: &[f64], with_jacobian: bool) -> Result<Prediction, Error> {
        self.runs += 1;
        if with_jacobian {
            self.with_sensitivities::<6>(theta)
        } else {
            self.values_only(theta)
        }
    }
}

#[test]
fn boom_lift_sd1_stiffness_and_damping_are_recovered_from_noise_free_targets() -> Res {
    let m = BoomLift::new(BoomLiftParams::jlg_660sj())?;
    let all = m.parameters();
    let truth = [all[0], all[1]];
    let t_end = m.params().scenario.t_end;
    let mut e = RunExperiment {
        subset: Subset::<_, 10, 2>::new(&m, [0, 1])?,
        output: Deflection,
        times: vec![0.2, 0.4, 0.6, 0.9, 1.3, 2.0, 3.0],
        x0: (m.static_state().q, SVector::zeros()),
        stops: m.stop_times(),
        t_end,
        rtol: 1e-12,
        runs: 0,
    };
    let own = m.with_parameter_values(&e.subset.full_values(&SVector::from(truth)))?;
    let values = plain_targets(
        &own,
        &|_t, x| -x[(1, 0)],
        &e.times,
        &e.x0,
        &e.stops,
        t_end,
        1e-12,
    )?;
    let mut names: Vec<String> = e.times.iter().map(|t| format!("−u at {t} s [m]")).collect();
    names.push("max −u [m]".into());
    let sigma: Vec<f64> = values.iter().map(|v| 1e-3 * v.abs().max(1e-3)).collect();
    let targets = named_targets(&names, &values, &sigma);
    let pn = e.subset.parameter_names();
    let unknowns = [
        Unknown::new(pn[0], 0.7 * truth[0], (0.1 * truth[0], 10.0 * truth[0]))?,
        Unknown::new(pn[1], 1.4 * truth[1], (0.01 * truth[1], 100.0 * truth[1]))?,
    ];
    let fit = identify(&mut e, &unknowns, &targets, &FitOptions::default())?;
    let err: Vec<f64> = fit
        .values()
        .iter()
        .zip(truth)
        .map(|(v, t)| (v - t).abs() / t)
        .collect();
    println!(
        "boom lift (SD1 k, d): fitted {:?} (truth {truth:?}), relative errors {}, \
         {} evaluations; combinations {:?}",
        fit.values(),
        sci(&err),
        fit.evaluations,
        fit.combinations
    );
    assert!(err.iter().all(|e| *e <= 1e-8), "{err:?}");
    Ok(())
}

/// The hook load with p = (m₄, g): `c·S₁·Δl + c²·K·(Rq̇₁ − q̇₂)`, `Δl = c(Rq₁ − q₂) + m₄g/(cS₁)`.
struct HookLoadOfMassAndGravity {
    c: f64,
    r: f64,
    s1: f64,
    k: f64,
}
impl Output<6, 2> for HookLoadOfMassAndGravity {
    fn value<D: DualScalar>(
        &self,
        p: &SVector<D, 2>,
        _t: D,
        q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> D {
        let dl = (q[0] * self.r - q[1]) * self.c + p[0] * p[1] / (self.s1 * self.c);
        dl * (self.s1 * self.c) + (qd[0] * self.r - qd[1]) * (self.k * self.c * self.c)
    }
}

/// The load cell reads the hook load, in which m₄ and g enter only as the weight m₄·g: a fit
/// of both to hook loads at fixed states is refused, naming the combination of m₄ and g.
#[test]
fn a_fit_of_the_pile_mass_and_gravity_to_hook_loads_is_refused() -> Res {
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let two = Subset::<_, 10, 2>::new(&m, [2, 9])?;
    let out = HookLoadOfMassAndGravity {
        c: m.params().hook_factor(),
        r: m.params().r,
        s1: m.params().s1,
        k: m.params().k,
    };
    let (q0, qd0) = m.static_equilibrium();
    // The static state and two stretched, moving ones.
    let states = [
        (q0, qd0),
        (
            q0 + SVector::<f64, 6>::from([1e-3, 0.0, 0.0, 0.0, 0.0, 0.0]),
            qd0,
        ),
        (
            q0,
            qd0 + SVector::<f64, 6>::from([0.0, 0.01, 0.0, 0.0, 0.0, 0.0]),
        ),
    ];
    let pv = two.parameters();
    let mut exp = |theta: &[f64], _: bool| -> Result<Prediction, Error> {
        let p = SVector::<f64, 2>::from_column_slice(theta);
        let sys = Sensitivities::<_, 6, 2, 6>::with_parameters(&two, p)?;
        let mut values = DVector::zeros(3);
        let mut j = DMatrix::zeros(3, 2);
        for (i, (q, qd)) in states.iter().enumerate() {
            let (y, dy) = output_sensitivity(&sys, &out, 0.0, &sys.state(q, qd));
            values[i] = y;
            j.row_mut(i).copy_from(&dy.transpose());
        }
        Ok(Prediction {
            values,
            jacobian: Some(j),
        })
    };
    let truth = exp(&[pv[0], pv[1]], true)?.values;
    // The model's own hook load at those states.
    for (i, (q, qd)) in states.iter().enumerate() {
        let own = m.hook_load(q, qd);
        assert!(
            (own - truth[i]).abs() <= 1e-9 * own.abs(),
            "{own} vs {}",
            truth[i]
        );
    }
    let targets: Vec<Target> = (0..3)
        .map(|i| Target::new(format!("hook load at state {i} [N]"), truth[i], 100.0))
        .collect::<Result<_, _>>()?;
    let n = two.parameter_names();
    let unknowns = [
        Unknown::new(n[0], 1.1 * pv[0], (0.5 * pv[0], 2.0 * pv[0]))?.with_scale(pv[0])?,
        Unknown::new(n[1], 9.7, (9.0, 10.5))?.with_scale(pv[1])?,
    ];
    let combos = identifiability(&mut exp, &unknowns, &targets)?;
    let e = identify(&mut exp, &unknowns, &targets, &FitOptions::default()).unwrap_err();
    println!(
        "refused: {e}; singular values {:?}",
        combos.iter().map(|c| c.singular_value).collect::<Vec<_>>()
    );
    let msg = e.to_string();
    assert!(matches!(e, Error::IllPosedFit { .. }), "{msg}");
    assert!(
        msg.contains("m4 pile mass") && msg.contains("g gravity"),
        "{msg}"
    );
    Ok(())
}

#[test]
fn held_out_predictions_carry_the_fits_uncertainty() -> Res {
    // Fit S₁ and K to the hook load's first four samples and its maximum, predict the other
    // four: with noise-free targets the held-out predictions are exact to the runs' tolerance,
    // and their standard errors are g Cov gᵀ of the fit.
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let truth = [m.params().s1, m.params().k];
    let values = pile_press_targets(&m, truth)?;
    let all = pile_press_experiment(&m, 1e-12)?;
    let names = hook_names(&all.times);
    let sigma: Vec<f64> = values.iter().map(|v| 1e-3 * v.abs()).collect();
    let fit_rows = [0, 1, 2, 3, 8];
    let held_rows = [4, 5, 6, 7];
    let pick = |rows: &[usize]| -> Vec<Target> {
        rows.iter()
            .map(|&i| Target::new(names[i].clone(), values[i], sigma[i]).expect("finite"))
            .collect()
    };
    let mut fit_exp = pile_press_experiment(&m, 1e-12)?;
    fit_exp.times = vec![0.05, 0.1, 0.2, 0.3];
    let pn = fit_exp.subset.parameter_names();
    let unknowns = [
        Unknown::new(pn[0], 1.1 * truth[0], (0.2 * truth[0], 5.0 * truth[0]))?,
        Unknown::new(pn[1], 0.8 * truth[1], (0.01 * truth[1], 100.0 * truth[1]))?,
    ];
    let fit = identify(
        &mut fit_exp,
        &unknowns,
        &pick(&fit_rows),
        &FitOptions::default(),
    )?;
    // The held-out experiment predicts rows 4–7 (its maximum row is dropped).
    let mut held = pile_press_experiment(&m, 1e-12)?;
    held.times = vec![0.5, 0.8, 1.2, 1.6];
    let mut held_only = |theta: &[f64], jac: bool| -> Result<Prediction, Error> {
        let p = held.predict(theta, jac)?;
        let j = p.jacobian.expect("asked");
        Ok(Prediction {
            values: p.values.rows(0, 4).into_owned(),
            jacobian: Some(j.rows(0, 4).into_owned()),
        })
    };
    let out = predict(&mut held_only, &fit, &pick(&held_rows))?;
    for h in &out {
        println!(
            "held out {}: reported {:.3}, predicted {:.3} ± {:.2e}, z {:.1e}",
            h.name, h.reported, h.predicted, h.predicted_standard_error, h.z
        );
        assert!(
            (h.predicted - h.reported).abs() <= 1e-7 * h.reported.abs(),
            "{h:?}"
        );
        assert!(h.predicted_standard_error > 0.0);
    }
    Ok(())
}

/// The drive parameters' `∂q̈/∂p` (issue 26, item 1, for the values the hand calibrations set)
/// against fourth-order central differences of the model *rebuilt* by `PilePress::new`
/// (`with_drive_values`), at 100 random states and times over the whole scenario (the levers'
/// ramps, the steady lift and slew, the stops and the brake).
#[test]
fn drive_parameter_derivatives_match_central_differences_of_the_rebuilt_model() -> Res {
    use lagrangian::models::pile_press::{DriveParameters, DRIVE_PARAMETERS};
    use lagrangian::sensitivity::parameter_jacobian;
    use lagrangian::Dynamics;
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let d = DriveParameters::new(&m)?;
    let p0 = d.parameters();
    let mut normal = Normal(26);
    let mut worst = [0.0_f64; DRIVE_PARAMETERS];
    let mut compared = [0usize; DRIVE_PARAMETERS];
    for case in 0..100 {
        // Times cluster where the drives act: the starts, the hoist stop, the slewing brake.
        let t = [0.03, 0.2, 5.0, 20.1, 30.1, 30.4, 35.0][case % 7] + 0.01 * normal.uniform();
        let q = SVector::<f64, 6>::from_fn(|i, _| {
            [0.05, 0.002, 0.05, 0.05, 0.05, 0.01][i] * normal.sample()
        });
        // Running speeds before the brake; while it acts, motor speeds near its slip speed
        // (0.5 rad/s), where its torque depends on it (at 40 rad/s tanh is saturated).
        let braking = t > 30.0;
        let qd = SVector::<f64, 6>::from_fn(|i, _| {
            let (mean, spread) = match (i, braking) {
                (0, _) | (4, false) => (40.0, 15.0),
                (4, true) => (0.0, 1.0),
                (5, false) => (0.08, 0.02),
                _ => (0.0, 0.05),
            };
            mean + spread * normal.sample()
        });
        let ad = parameter_jacobian(&d, t, &q, &qd)?;
        for k in 0..DRIVE_PARAMETERS {
            // 1e-3: fourth-order truncation ~1e-12, rounding ε‖q̈‖/h ten times below 1e-4's.
            let h = 1e-3 * p0[k].abs();
            let at = |s: f64| -> Result<SVector<f64, 6>, Error> {
                let mut p = p0;
                p[k] += s * h;
                d.with_drive_values(&p)?.accelerations(t, &q, &qd)
            };
            let fd = (at(-2.0)? - at(2.0)? + (at(1.0)? - at(-1.0)?) * 8.0) / (12.0 * h);
            let col = ad.wrt_p.column(k).into_owned();
            // The difference's rounding, ≈ ε·‖q̈‖/h, bounds what it can confirm.
            let floor = 4.0 * f64::EPSILON * ad.qdd.amax() / h;
            let e = (col - fd).amax();
            assert!(
                e <= 1e-6 * col.amax() + floor,
                "{}: t = {t}, {col} vs {fd}",
                DRIVE_PARAMETER_NAMES[k]
            );
            // The relative figure where the parameter moves q̈ by more than 1e-6 of q̈ and
            // the column stands well above that floor (a brake column is zero before 30 s;
            // the solve's own rounding, cond(M)·ε, is what the difference sees below that).
            if col.amax() > (1e3 * floor).max(1e-6 * ad.qdd.amax()) {
                worst[k] = worst[k].max(e / col.amax());
                compared[k] += 1;
            }
        }
    }
    for k in 0..DRIVE_PARAMETERS {
        assert!(
            compared[k] >= 10,
            "{}: compared at {} states",
            DRIVE_PARAMETER_NAMES[k],
            compared[k]
        );
    }
    println!("drive parameters, 100 states: states where the column exceeds 1e-6·‖q̈‖ and 1e3× the FD floor {compared:?}");
    println!(
        "drive parameters, 100 states: largest relative |AD − FD| per parameter {}",
        sci(&worst)
    );
    Ok(())
}

/// The elastic rope-fall force `S₁Δl·c/a` of the comparison tables (no drive value enters it).
struct RopeFallForce {
    s1: f64,
    c: f64,
    r: f64,
    m4g: f64,
    falls: f64,
}
impl Output<6, 1> for RopeFallForce {
    fn value<D: DualScalar>(
        &self,
        _p: &SVector<D, 1>,
        _t: D,
        q: &SVector<D, 6>,
        _qd: &SVector<D, 6>,
    ) -> D {
        ((q[0] * self.r - q[1]) * self.c + self.m4g / (self.c * self.s1))
            * (self.s1 * self.c / self.falls)
    }
}

impl Experiment
    for RunExperiment<
        '_,
        lagrangian::models::pile_press::DriveParameters<'_>,
        RopeFallForce,
        6,
        5,
        1,
    >
{
    fn predict(&mut self, theta: &[f64], with_jacobian: bool) -> Result<Prediction, Error> {
        self.runs += 1;
        if with_jacobian {
            self.with_sensitivities::<4>(theta)
        } else {
            self.values_only(theta)
        }
    }
}

/// The hoist relief torque identified from Table 2's F_max at the start (the fit of
/// `examples/calibrate.rs`, replacing the bisection on k_start), checked by the model's own
/// pipeline: the model rebuilt with the fitted value, run by `simulate`, summarised as the
/// comparison table is (sampled output, `rope_coefficients`).
#[test]
fn the_identified_hoist_relief_torque_reproduces_table_2_through_the_models_own_summary() -> Res {
    use lagrangian::models::pile_press::DriveParameters;
    let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper())?;
    let d = DriveParameters::new(&m)?;
    let p = m.params();
    let t_end = 10.0;
    let mut e = RunExperiment {
        subset: Subset::<_, 5, 1>::new(&d, [0])?,
        output: RopeFallForce {
            s1: p.s1,
            c: p.hook_factor(),
            r: p.r,
            m4g: p.m4 * p.g,
            falls: p.falls,
        },
        times: Vec::new(),
        x0: m.static_equilibrium(),
        stops: m.stop_times().into_iter().filter(|t| *t < t_end).collect(),
        t_end,
        rtol: 1e-10,
        runs: 0,
    };
    let f_max = 9354.8;
    let targets = [Target::new(
        "Table 2: F_max, start [N]",
        f_max,
        0.01 * f_max,
    )?];
    let name = DRIVE_PARAMETER_NAMES[0];
    let unknowns = [Unknown::new(
        name,
        120.0,
        (1.05 * p.holding_torque(), 2000.0),
    )?];
    let fit = identify(&mut e, &unknowns, &targets, &FitOptions::default())?;
    let torque = fit.unknowns[0].value;
    let mut rebuilt = p.clone();
    rebuilt.hoist_relief_torque = torque;
    let own = PilePress::new(rebuilt, Scenario::paper())?;
    let run = own.simulate().map_err(|f| f.error)?;
    let k = run.rope_coefficients(&own)?[0];
    println!(
        "hoist relief torque identified: {torque:.4} ± {:.2} N·m ({} runs); the model's own \
         summary: F_max {:.3} N (Table 2: 9354.8), k {:.4} (1.19), F_mean {:.2} N (held out, \
         7848); the bisection on k gave 163.8 N·m",
        fit.unknowns[0].standard_error, e.runs, k.max, k.k, k.mean
    );
    // The summary samples the run at its output step, the fit's maximum is the dense one's:
    // the two agree to the sampling (the peak's curvature over half a step).
    assert!((k.max - f_max).abs() <= 0.5, "{}", k.max);
    assert!((torque - 163.8).abs() <= 0.5, "{torque}");
    Ok(())
}
