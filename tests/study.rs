//! Parameter studies (`lagrangian::study`, feature `parallel`) on a cheap, closed-form system: the
//! rows are in input order and bit-identical at 1, 2 and 4 threads, failures and panics become
//! rows, the same study run as three separate processes (this test binary re-executed, one shard
//! each) merges into the single-process result bit for bit, and the result files read back.
#![cfg(feature = "parallel")]

use lagrangian::study::{
    merge, output, Axis, CaseError, Column, Design, Progress, Range, Runner, Shard, StudyResults,
};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// A damped oscillator `x'' + 2ζω x' + ω² x = 0`, `x(0) = 1`, `x'(0) = 0`, integrated by RK4 with
/// 2000 steps over one second; the outputs are x(1) and its error against the closed form
/// `e^{−ζωt}(cos ω_d t + ζω/ω_d sin ω_d t)`. Underdamped only: ζ ≥ 1 fails at t = 0 (a case
/// error), ω above 90 panics (a bug stand-in), so the study exercises both kinds of failure.
fn oscillator(omega: f64, zeta: f64) -> Result<Vec<f64>, CaseError> {
    if zeta >= 1.0 {
        return Err(CaseError::new(
            format!("ζ = {zeta} is not underdamped"),
            Some(0.0),
        ));
    }
    assert!(omega <= 90.0, "ω = {omega} beyond the test's range");
    let f = |x: f64, v: f64| (v, -2.0 * zeta * omega * v - omega * omega * x);
    let (mut x, mut v) = (1.0, 0.0);
    let n = 2000;
    let h = 1.0 / n as f64;
    for _ in 0..n {
        let k1 = f(x, v);
        let k2 = f(x + 0.5 * h * k1.0, v + 0.5 * h * k1.1);
        let k3 = f(x + 0.5 * h * k2.0, v + 0.5 * h * k2.1);
        let k4 = f(x + h * k3.0, v + h * k3.1);
        x += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
    }
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    let exact = (-zeta * omega).exp() * (wd.cos() + zeta * omega / wd * wd.sin());
    Ok(vec![x, x - exact])
}

fn outputs() -> Vec<Column> {
    vec![Column::new("x_1", "m"), Column::new("x_1_error", "m")]
}

/// 300 Latin-hypercube cases over ω ∈ [1, 100) rad/s (the top tenth panics) and ζ ∈ [0, 1.2)
/// (the top sixth fails).
fn design() -> Design {
    Design::latin_hypercube(
        vec![
            Range::new(Column::new("omega", "rad/s"), 1.0, 100.0),
            Range::new(Column::new("zeta", "-"), 0.0, 1.2),
        ],
        300,
        2026,
    )
    .unwrap()
}

fn run(threads: usize, shard: Shard) -> StudyResults {
    Runner::new()
        .threads(threads)
        .progress(Progress::Quiet)
        .shard(shard)
        .run(&design(), &outputs(), |c| {
            oscillator(c.value("omega")?, c.value("zeta")?)
        })
        .unwrap()
}

fn quiet_panics() {
    // The panicking cases are expected: keep their messages out of the test output, and every
    // other panic (a failing assertion) as it is.
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let msg = info
                .payload()
                .downcast_ref::<String>()
                .map_or("", |s| s.as_str());
            if !msg.contains("beyond the test's range") {
                default(info);
            }
        }));
    });
}

#[test]
fn rows_are_in_order_correct_and_the_same_bits_at_1_2_and_4_threads() {
    quiet_panics();
    let d = design();
    let one = run(1, Shard::ALL);
    assert_eq!(one.timing.threads, 1);
    for (i, r) in one.rows.iter().enumerate() {
        assert_eq!(r.case, i);
        assert_eq!(r.params, d.case(i));
        let (omega, zeta) = (r.params[0], r.params[1]);
        match &r.outcome {
            Ok(o) => {
                // RK4's phase error per step is (ωh)⁵/120, so (ωh)⁴·ωt/120 at t = 1 (3e-6 at
                // ω = 90, h = 5e-4); a wrong integrator or a mixed-up case is off by O(1).
                let tol = 1e-12 + (omega * 5e-4).powi(4) * omega / 10.0;
                assert!(o[1].abs() < tol, "case {i}: ω = {omega}, error {}", o[1]);
            }
            Err(e) if zeta >= 1.0 => {
                assert!(e.message.contains("not underdamped"), "{}", e.message);
                assert_eq!(e.t_reached, Some(0.0));
            }
            Err(e) => {
                assert!(omega > 90.0, "case {i} failed: {}", e.message);
                assert!(e.message.starts_with("panicked: ω ="), "{}", e.message);
                assert_eq!(e.t_reached, None);
            }
        }
    }
    // Both kinds of failure occur and are counted (ζ ≥ 1: a sixth of the strata; ω > 90 a tenth).
    let expected = one
        .rows
        .iter()
        .filter(|r| r.params[1] >= 1.0 || r.params[0] > 90.0)
        .count();
    assert_eq!(one.failures(), expected);
    assert!(expected > 60 && expected < 100, "{expected}");
    for threads in [2, 4] {
        let many = run(threads, Shard::ALL);
        assert_eq!(many.timing.threads, threads);
        assert!(one.same_bits(&many), "{threads} threads differ from one");
    }
}

#[test]
fn a_run_function_with_the_wrong_number_of_outputs_fails_its_case_only() {
    let d = Design::list(vec![Column::new("n", "-")], &[vec![1.0], vec![2.0]]).unwrap();
    let r = Runner::new()
        .progress(Progress::Quiet)
        .run(&d, &outputs(), |c| Ok(vec![0.0; c.value("n")? as usize]))
        .unwrap();
    assert_eq!(r.failures(), 1);
    let e = r.rows[0].outcome.as_ref().unwrap_err();
    assert!(e
        .message
        .contains("returned 1 outputs, the study declares 2"));
    assert!(r.rows[1].outcome.is_ok());
    // An unknown parameter name is the case's error too, naming what exists.
    let r = Runner::new()
        .progress(Progress::Quiet)
        .run(&d, &outputs(), |c| Ok(vec![c.value("m")?, 0.0]))
        .unwrap();
    assert!(r.rows[0]
        .outcome
        .as_ref()
        .unwrap_err()
        .message
        .contains("it has n"));
    // An output named like a parameter or a meta column is refused up front.
    let bad = Runner::new().run(&d, &[Column::new("n", "-")], |_| Ok(vec![0.0]));
    assert!(bad.unwrap_err().to_string().contains("named twice"));
    let bad = Runner::new().run(&d, &[Column::new("error", "-")], |_| Ok(vec![0.0]));
    assert!(bad.is_err());
}

/// The shard files of the 3-process test go here; each child writes its own.
fn shard_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("study_three_processes")
}

fn shard_path(dir: &Path, s: Shard) -> PathBuf {
    dir.join(format!("shard-{}-of-{}.csv", s.index(), s.count()))
}

/// Not a test of its own: the body of one of the three processes of
/// [`three_processes_merge_to_the_single_process_result`], which re-executes this binary with
/// `STUDY_TEST_SHARD=K/3` and only this test selected. Without the variable it does nothing.
#[test]
fn shard_worker_process() {
    let Ok(spec) = std::env::var("STUDY_TEST_SHARD") else {
        return;
    };
    quiet_panics();
    let shard = Shard::parse(&spec).unwrap();
    let r = run(2, shard);
    output::write_csv(&r, &shard_path(&shard_dir(), shard)).unwrap();
}

#[test]
fn three_processes_merge_to_the_single_process_result() {
    quiet_panics();
    let dir = shard_dir();
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let exe = std::env::current_exe().unwrap();
    let children: Vec<_> = (0..3)
        .map(|k| {
            Command::new(&exe)
                .args(["--exact", "shard_worker_process", "--test-threads", "1"])
                .env("STUDY_TEST_SHARD", format!("{k}/3"))
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let single = run(2, Shard::ALL);
    for c in children {
        let out = c.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "a shard process failed: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let d = design();
    let parts: Vec<StudyResults> = (0..3)
        .map(|k| {
            let s = Shard::new(k, 3).unwrap();
            let p = output::read_csv(&shard_path(&dir, s), &d, &outputs(), s).unwrap();
            // Interleaved shards: case i is in shard i mod 3.
            assert!(p.rows.iter().all(|r| r.case % 3 == k));
            assert_eq!(p.rows.len(), 100);
            p
        })
        .collect();
    let merged = merge(parts.clone()).unwrap();
    assert!(merged.same_bits(&single));
    // The merged file is the single-process file, byte for byte.
    let (a, b) = (dir.join("single.csv"), dir.join("merged.csv"));
    output::write_csv(&single, &a).unwrap();
    output::write_csv(&merged, &b).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());

    // A missing shard and a shard given twice are refused, naming the cases.
    let e = merge(parts[..2].to_vec()).unwrap_err().to_string();
    assert!(
        e.contains("100 of 300 cases are missing (cases 2, 5, 8"),
        "{e}"
    );
    let e = merge(vec![parts[0].clone(), parts[0].clone()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("case 0 is present twice"), "{e}");
    assert!(e.starts_with("study merge: "), "{e}");
    // A file of another design is refused when read.
    let other = Design::latin_hypercube(
        vec![
            Range::new(Column::new("omega", "rad/s"), 1.0, 100.0),
            Range::new(Column::new("zeta", "-"), 0.0, 1.2),
        ],
        300,
        7,
    )
    .unwrap();
    let s = Shard::new(0, 3).unwrap();
    let e = output::read_csv(&shard_path(&dir, s), &other, &outputs(), s).unwrap_err();
    assert!(e.to_string().contains("not the design's"), "{e}");
}

#[test]
fn csv_round_trips_failures_and_has_units_in_its_header() {
    quiet_panics();
    let r = run(2, Shard::ALL);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("study_round_trip.csv");
    output::write_csv(&r, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "case,omega [rad/s],zeta [-],x_1 [m],x_1_error [m],error,t_reached [s]"
    );
    let back = output::read_csv(&path, &design(), &outputs(), Shard::ALL).unwrap();
    assert!(back.same_bits(&r));
    let failed = text
        .lines()
        .find(|l| l.contains("not underdamped"))
        .unwrap();
    // Empty outputs, the message, and t_reached = 0.
    assert!(failed.ends_with(",0.0"), "{failed}");
    assert!(failed.contains(",,,"), "{failed}");
    let schema = output::schema_json(&r, "oscillator", &design().sampling().to_string());
    assert!(schema.contains(
        r#""header": "omega [rad/s]", "name": "omega", "unit": "rad/s", "role": "parameter""#
    ));
    assert!(schema.contains(r#""sampling": "latin_hypercube (seed 2026)""#));
    assert!(schema.contains(&format!(r#""failures": {}"#, r.failures())));
}

#[test]
fn shards_from_the_array_job_environment() {
    let vars = |pairs: &'static [(&'static str, &'static str)]| {
        move |k: &str| {
            pairs
                .iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    };
    assert_eq!(Shard::from_vars(vars(&[])).unwrap(), None);
    let k8s = vars(&[("JOB_COMPLETION_INDEX", "3"), ("STUDY_SHARD_COUNT", "5")]);
    assert_eq!(
        Shard::from_vars(k8s).unwrap(),
        Some(Shard::new(3, 5).unwrap())
    );
    let slurm = vars(&[
        ("SLURM_ARRAY_TASK_ID", "0"),
        ("SLURM_ARRAY_TASK_COUNT", "2"),
    ]);
    assert_eq!(
        Shard::from_vars(slurm).unwrap(),
        Some(Shard::new(0, 2).unwrap())
    );
    // Errors name the variable.
    let e = Shard::from_vars(vars(&[("JOB_COMPLETION_INDEX", "3")])).unwrap_err();
    assert!(e.to_string().contains("STUDY_SHARD_COUNT"), "{e}");
    let e = Shard::from_vars(vars(&[
        ("SLURM_ARRAY_TASK_ID", "x"),
        ("SLURM_ARRAY_TASK_COUNT", "2"),
    ]))
    .unwrap_err();
    assert!(e.to_string().contains("SLURM_ARRAY_TASK_ID"), "{e}");
    let e = Shard::from_vars(vars(&[
        ("SLURM_ARRAY_TASK_ID", "4"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
    ]))
    .unwrap_err();
    assert!(e.to_string().contains("0 ≤ K < N"), "{e}");
    for bad in ["3", "3/3", "a/2", "-1/2", "1/0"] {
        let e = Shard::parse(bad).unwrap_err().to_string();
        assert!(!e.contains("parameter file"), "{bad}: {e}");
    }
    // A count (or Slurm's offset) without its index would run the whole study in every task of
    // the array: refused, naming both variables; so are two schedulers' indices at once. None of
    // these is a parameter file, and the messages do not say so.
    for (pairs, names) in [
        (
            &[("SLURM_ARRAY_TASK_COUNT", "4")][..],
            ["SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_ID"],
        ),
        (
            &[("SLURM_ARRAY_TASK_MIN", "1")][..],
            ["SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_ID"],
        ),
        (
            &[("STUDY_SHARD_COUNT", "8")][..],
            ["STUDY_SHARD_COUNT", "JOB_COMPLETION_INDEX"],
        ),
        (
            &[
                ("SLURM_ARRAY_TASK_ID", "0"),
                ("SLURM_ARRAY_TASK_COUNT", "2"),
                ("JOB_COMPLETION_INDEX", "0"),
                ("STUDY_SHARD_COUNT", "2"),
            ][..],
            ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"],
        ),
    ] {
        let e = Shard::from_vars(vars(pairs)).unwrap_err().to_string();
        assert!(e.contains(names[0]) && e.contains(names[1]), "{e}");
        assert!(e.starts_with("study environment variable"), "{e}");
    }
    let e = Shard::from_vars(vars(&[("JOB_COMPLETION_INDEX", "3")])).unwrap_err();
    assert!(!e.to_string().contains("parameter file"), "{e}");
    // Every case is in exactly one shard.
    let mut seen = [0; 17];
    for k in 0..4 {
        for i in Shard::new(k, 4).unwrap().cases(17) {
            seen[i] += 1;
        }
    }
    assert!(seen.iter().all(|&n| n == 1));
}

#[test]
fn a_grid_visits_every_combination_once() {
    let d = Design::grid(vec![
        Axis::linspace(Column::new("a", "-"), 0.0, 1.0, 4).unwrap(),
        Axis::linspace(Column::new("b", "-"), -1.0, 1.0, 5).unwrap(),
        Axis::new(Column::new("c", "-"), vec![7.0, 8.0]),
    ])
    .unwrap();
    assert_eq!(d.len(), 40);
    let mut all: Vec<[u64; 3]> = (0..d.len())
        .map(|i| {
            let c = d.case(i);
            [c[0].to_bits(), c[1].to_bits(), c[2].to_bits()]
        })
        .collect();
    all.sort_unstable();
    all.dedup();
    assert_eq!(all.len(), 40);
}

#[cfg(feature = "parquet")]
#[test]
fn parquet_holds_the_csv_values() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;
    quiet_panics();
    let r = run(2, Shard::ALL);
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("study.parquet");
    output::write_parquet(&r, &path).unwrap();
    let reader = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap();
    let meta = reader.metadata();
    assert_eq!(meta.file_metadata().num_rows(), 300);
    let names: Vec<String> = meta
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    assert_eq!(names, output::headers(&r.params, &r.outputs));
    let kv = meta.file_metadata().key_value_metadata().unwrap();
    assert!(kv
        .iter()
        .any(|k| k.key == "unit:omega [rad/s]" && k.value.as_deref() == Some("rad/s")));
    for (i, row) in reader.get_row_iter(None).unwrap().enumerate() {
        let row = row.unwrap();
        let want = &r.rows[i];
        assert_eq!(row.get_long(0).unwrap() as usize, want.case);
        assert_eq!(
            row.get_double(1).unwrap().to_bits(),
            want.params[0].to_bits()
        );
        match &want.outcome {
            Ok(o) => assert_eq!(row.get_double(3).unwrap().to_bits(), o[0].to_bits()),
            Err(e) => {
                assert!(row.get_double(3).is_err()); // null
                assert_eq!(row.get_string(5).unwrap(), &e.message);
            }
        }
    }
}

/// Issue 28, item 9: a huge count aborted the process (an allocation of 8 TB, or a "capacity
/// overflow" panic) before the MAX_CASES check. Each is an error naming the count now, with
/// nothing allocated.
#[test]
fn huge_counts_are_refused_before_anything_is_allocated() {
    use lagrangian::study::spec::StudySpec;
    use lagrangian::study::MAX_CASES;
    for n in [MAX_CASES + 1, 1_000_000_000_000, 1 << 62, usize::MAX] {
        let e = Axis::linspace(Column::new("x", "-"), 0.0, 1.0, n).unwrap_err();
        assert!(e.to_string().contains("x: count"), "{e}");
        let r = vec![Range::new(Column::new("x", "-"), 0.0, 1.0)];
        assert!(Design::monte_carlo(r.clone(), n, 1).is_err());
        assert!(Design::latin_hypercube(r, n, 1).is_err());
    }
    assert!(Axis::linspace(Column::new("x", "-"), 0.0, 1.0, MAX_CASES).is_ok());
    // Through a study file, as the CLI reads it.
    for count in ["1000000000000", "4611686018427387904"] {
        let text = format!(
            "name = \"big\"\nmodel = \"pile_press\"\n[[parameter]]\nkey = \"params.m4\"\n\
             from = 1.0\nto = 2.0\ncount = {count}\n"
        );
        let e = StudySpec::parse(&text, "big.toml", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("params.m4: count") && e.contains(&format!("{MAX_CASES}")),
            "{e}"
        );
    }
    // Many one-value axes: the case count stays 1, the table of values is what is bounded.
    let axes: Vec<Axis> = (0..3)
        .map(|j| Axis::new(Column::new(format!("a{j}"), "-"), vec![1.0]))
        .collect();
    assert_eq!(Design::grid(axes).unwrap().len(), 1);
}
