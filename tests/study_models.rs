//! Small studies of the two paper models (`lagrangian::study::machines`, features `parallel` and
//! `io`): every case equals the model built by hand with the same values, the rows are the same
//! bits at 1 and 2 threads, a bad value is a failed row naming it, and the trends are the
//! physical ones (a shorter hoist ramp, a harder brake: a larger dynamic coefficient).
#![cfg(all(feature = "parallel", feature = "io"))]

use lagrangian::models::boom_lift::{scenario, BoomLift, BoomLiftParams};
use lagrangian::models::pile_press::config::PilePressConfig;
use lagrangian::models::pile_press::PilePress;
use lagrangian::study::machines::{
    boom_lift_case, boom_lift_outputs, pile_press_case, pile_press_outputs, FLOW_RAMP_IN,
};
use lagrangian::study::{Axis, Column, Design, Progress, Runner};

/// The paper's scenario shortened to 12 s (hoist braked at 4 s, slew at 5 s) to keep the test
/// quick: both analysis windows, [0, 10] s and [5, 12] s, still lie within the run.
fn short_pile_press() -> PilePressConfig {
    let mut c = PilePressConfig::default();
    c.scenario.t_end = 12.0;
    c.scenario.hoist_stop = 4.0;
    c.scenario.slew_stop = 5.0;
    c.scenario.output_step = 0.005;
    c
}

#[test]
fn pile_press_cases_are_the_hand_built_models_and_follow_the_physics() {
    let base = short_pile_press();
    let ramps = vec![0.05, 0.6];
    let torques = vec![200.0, 800.0];
    let design = Design::grid(vec![
        Axis::new(Column::new("scenario.hoist_ramp", "s"), ramps.clone()),
        Axis::new(
            Column::new("params.slew_brake_torque", "N·m"),
            torques.clone(),
        ),
    ])
    .unwrap();
    let run = |threads| {
        Runner::new()
            .threads(threads)
            .progress(Progress::Quiet)
            .run(&design, &pile_press_outputs(), |c| {
                pile_press_case(&base, c)
            })
            .unwrap()
    };
    let one = run(1);
    assert_eq!(one.failures(), 0, "{:?}", one.rows);
    assert!(one.same_bits(&run(2)));
    for r in &one.rows {
        let mut c = base.clone();
        c.scenario.hoist_ramp = r.params[0];
        c.params.slew_brake_torque = r.params[1];
        let model = PilePress::new(c.params, c.scenario).unwrap();
        let [k0, k1] = model.simulate().unwrap().rope_coefficients(&model).unwrap();
        let want = [k0.k, k1.k, k0.max, k1.max, k0.mean];
        let got = r.outcome.as_ref().unwrap();
        assert!(
            got.iter()
                .zip(want)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "case {}: {got:?} vs {want:?}",
            r.case
        );
        // The mean over the start window is the static rope-fall force m4·g/a = 7848 N to within
        // the oscillation's share (the pile hangs still on average).
        assert!((k0.mean - 7848.0).abs() / 7848.0 < 0.05, "{}", k0.mean);
    }
    let k = |case: usize, j: usize| one.output(case, j).unwrap();
    // Cases: (ramp, torque) = (0.05, 200), (0.05, 800), (0.6, 200), (0.6, 800).
    // A slower hoist ramp lifts the pile more gently: smaller k at the start.
    assert!(
        k(2, 0) < k(0, 0),
        "k_start {} (0.6 s) vs {} (0.05 s)",
        k(2, 0),
        k(0, 0)
    );
    // A harder slewing brake stops the boom more abruptly: larger k after the brake.
    assert!(
        k(1, 1) > k(0, 1),
        "k_brake {} (800 N·m) vs {} (200 N·m)",
        k(1, 1),
        k(0, 1)
    );
    // Dynamic coefficients are peaks over means: ≥ 1.
    assert!(one
        .rows
        .iter()
        .all(|r| r.outcome.as_ref().unwrap()[..2].iter().all(|&k| k >= 1.0)));
}

#[test]
fn a_bad_pile_press_value_fails_its_case_and_names_the_parameter() {
    let base = short_pile_press();
    let design = Design::list(
        vec![Column::new("params.slew_brake_torque", "N·m")],
        &[vec![-5.0], vec![400.0]],
    )
    .unwrap();
    let r = Runner::new()
        .progress(Progress::Quiet)
        .run(&design, &pile_press_outputs(), |c| {
            pile_press_case(&base, c)
        })
        .unwrap();
    assert_eq!(r.failures(), 1);
    let e = r.rows[0].outcome.as_ref().unwrap_err();
    assert!(e.message.contains("slew_brake_torque"), "{}", e.message);
    assert_eq!(e.t_reached, None); // refused before the run
    assert!(r.rows[1].outcome.is_ok());
    // An unknown key is refused naming it.
    let design = Design::list(vec![Column::new("params.brake", "N·m")], &[vec![1.0]]).unwrap();
    let r = Runner::new()
        .progress(Progress::Quiet)
        .run(&design, &pile_press_outputs(), |c| {
            pile_press_case(&base, c)
        })
        .unwrap();
    let e = r.rows[0].outcome.as_ref().unwrap_err();
    assert!(e.message.contains("no key `brake`"), "{}", e.message);
}

#[test]
fn boom_lift_ramp_in_and_load_are_the_hand_built_model() {
    let base = BoomLiftParams::jlg_660sj();
    let design = Design::list(
        vec![
            Column::new(FLOW_RAMP_IN, "s"),
            Column::new("load.mass", "kg"),
        ],
        &[vec![1.0, 200.0], vec![0.0, 454.0]],
    )
    .unwrap();
    let r = Runner::new()
        .threads(2)
        .progress(Progress::Quiet)
        .run(&design, &boom_lift_outputs(), |c| boom_lift_case(&base, c))
        .unwrap();
    assert_eq!(r.failures(), 0, "{:?}", r.rows);
    let mut p = base.clone();
    let q = p.scenario.flow[0][1];
    p.scenario.flow = vec![[0.0, 0.0], [1.0, q], [12.0, q], [14.0, 0.0]];
    p.load.mass = 200.0;
    let s = scenario::run(&BoomLift::new(p).unwrap(), &Default::default())
        .unwrap()
        .summary;
    let got = r.rows[0].outcome.as_ref().unwrap();
    assert_eq!(got[0].to_bits(), s.front_fy_max.to_bits());
    assert_eq!(got[1].to_bits(), s.front_fy_static.to_bits());
    assert_eq!(got[2], s.front_fy_max / s.front_fy_static);
    // The paper's case (step of the flow, 454 kg) is the model's default run.
    let s = scenario::run(&BoomLift::new(base).unwrap(), &Default::default())
        .unwrap()
        .summary;
    assert_eq!(r.rows[1].outcome.as_ref().unwrap()[0], s.front_fy_max);
    // The peak is above the static reaction, and ramping the flow in softens the start-up
    // oscillation (1 s ramp at 200 kg against the step at 454 kg: both effects lower it).
    assert!(got[2] > 1.0);
    assert!(got[3] < r.rows[1].outcome.as_ref().unwrap()[3]);
}

#[test]
fn study_files_and_array_keys() {
    use lagrangian::study::spec::{with_overrides, StudySpec};
    let base = BoomLiftParams::jlg_660sj();
    let p = with_overrides(&base, [("cylinder.base_pin[1]", 1.2), ("load.mass", 100.0)]).unwrap();
    assert_eq!((p.cylinder.base_pin[1], p.load.mass), (1.2, 100.0));
    assert_eq!(p.cylinder.base_pin[0], base.cylinder.base_pin[0]);
    let e = with_overrides(&base, [("cylinder.base_pin[2]", 1.0)]).unwrap_err();
    assert!(e.to_string().contains("has 2 elements"), "{e}");
    let e = with_overrides(&base, [("scenario.flow", 1.0)]).unwrap_err();
    assert!(e.to_string().contains("not a number"), "{e}");
    // The study files of docs/studies parse into 20 × 20 grids; inconsistent files are refused.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/studies");
    for name in ["pile_press.toml", "boom_lift.toml"] {
        let s = StudySpec::read(&dir.join(name)).unwrap();
        assert_eq!(s.design.len(), 400, "{name}");
    }
    let here = std::path::Path::new(".");
    let head = "name = \"x\"\nmodel = \"pile_press\"\n";
    let axis = "[[parameter]]\nkey = \"params.m4\"\nfrom = 1.0\nto = 2.0\n";
    for (body, want) in [
        (
            format!("{head}seed = 1\n{axis}count = 3\n"),
            "`seed` and `cases` are for",
        ),
        (
            format!("{head}sampling = \"latin_hypercube\"\n{axis}"),
            "needs `seed` and `cases`",
        ),
        (
            format!("{head}{axis}"),
            "needs either `values` or `from`, `to` and `count`",
        ),
        (
            format!("{head}sampling = \"sobol\"\n{axis}"),
            "sampling `sobol`",
        ),
        (
            format!("name = \"a b\"\nmodel = \"pile_press\"\n{axis}count = 2\n"),
            "name `a b`",
        ),
    ] {
        let e = StudySpec::parse(&body, "test", here)
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{body}: {e}");
    }
    let s = StudySpec::parse(
        &format!("{head}sampling = \"monte_carlo\"\nseed = 5\ncases = 7\n{axis}"),
        "test",
        here,
    )
    .unwrap();
    assert_eq!(s.design.len(), 7);
}

/// Issue 28, item 10: `--merge` took a shard run with another base parameter file (gravity 3.7
/// instead of 9.81) and wrote a mixed table. Each shard now writes its study's identity (study
/// file, resolved parameters, crate version) and the merge refuses any difference, naming it;
/// shards of the same study still merge, and a shard without its identity file is refused.
#[test]
fn a_merge_refuses_a_shard_of_another_study_and_names_the_difference() {
    use lagrangian::study::machines::{identity_file, run_file, FileRun};
    use lagrangian::study::Shard;
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("study_identity");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let study = dir.join("lift.toml");
    std::fs::write(
        &study,
        "name = \"lift\"\nmodel = \"boom_lift\"\nparameters = \"base.toml\"\n\
         [[parameter]]\nkey = \"load.mass\"\nunit = \"kg\"\nvalues = [0.0, 200.0]\n",
    )
    .unwrap();
    let base = dir.join("base.toml");
    let shard = |k: usize, gravity: f64| {
        std::fs::write(&base, format!("gravity = {gravity:?}\n")).unwrap();
        let mut how = FileRun::new(&dir);
        how.progress = Progress::Quiet;
        how.shard = Some(Shard::new(k, 2).unwrap());
        run_file(&study, &how).unwrap()
    };
    let merge = || {
        std::fs::write(&base, "gravity = 9.81\n").unwrap();
        let mut how = FileRun::new(&dir);
        how.progress = Progress::Quiet;
        how.merge = Some(2);
        run_file(&study, &how)
    };
    let r0 = shard(0, 9.81);
    let r1 = shard(1, 9.81);
    assert_eq!(r0.written.len() + r1.written.len(), 4); // two results files, two identities
    let whole = merge().unwrap();
    assert_eq!(whole.results.rows.len(), 2);
    // Shard 1 again, on Mars.
    shard(1, 3.7);
    let e = merge().unwrap_err().to_string();
    assert!(e.starts_with("study merge, shard 1/2"), "{e}");
    assert!(
        e.contains("gravity = 3.7 in shard 1/2, 9.81 in this merge"),
        "{e}"
    );
    // An edited study file (the same design: a comment added) is another study too.
    shard(1, 9.81);
    let text = std::fs::read_to_string(&study).unwrap();
    std::fs::write(&study, format!("# edited\n{text}")).unwrap();
    let e = merge().unwrap_err().to_string();
    assert!(
        e.contains("the study file's text") && e.contains("line 1"),
        "{e}"
    );
    std::fs::write(&study, &text).unwrap();
    assert!(merge().is_ok());
    // Another crate version.
    let id = identity_file(&dir, "lift", Shard::new(0, 2).unwrap());
    let json = std::fs::read_to_string(&id).unwrap();
    let version = env!("CARGO_PKG_VERSION");
    std::fs::write(&id, json.replace(version, "0.0.1-other")).unwrap();
    let e = merge().unwrap_err().to_string();
    assert!(
        e.contains(&format!(
            "lagrangian version 0.0.1-other in shard 0/2, {version}"
        )),
        "{e}"
    );
    // No identity file: refused, saying why.
    std::fs::remove_file(&id).unwrap();
    let e = merge().unwrap_err().to_string();
    assert!(e.contains("identity file"), "{e}");
}
