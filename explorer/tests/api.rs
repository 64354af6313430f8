//! The API over real HTTP on a loopback port: the library's validation reaches the client as a
//! 4xx naming the parameter and its range, the limits are enforced, asset paths never reach the
//! filesystem, the answers carry the library's own values, and concurrent runs do not wait for
//! one another beyond the slots.

use explorer::Limits;
use serde_json::{json, Value};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

/// A server on 127.0.0.1 with `limits`, on a runtime of its own thread (kept for the test).
fn serve(limits: Limits) -> SocketAddr {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .expect("runtime");
        rt.block_on(async move {
            let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
                .await
                .expect("bind");
            tx.send(listener.local_addr().expect("addr")).expect("send");
            axum::serve(listener, explorer::app(limits))
                .await
                .expect("serve");
        });
    });
    rx.recv_timeout(Duration::from_secs(10)).expect("server up")
}

/// One HTTP/1.1 request with `Connection: close`: status and body.
fn http(addr: SocketAddr, method: &str, path: &str, body: &[u8]) -> (u16, Vec<u8>) {
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).unwrap();
    s.write_all(body).unwrap();
    let mut out = Vec::new();
    s.read_to_end(&mut out).expect("read");
    let split = out
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("header end");
    let head = String::from_utf8_lossy(&out[..split]).to_string();
    let status: u16 = head.split(' ').nth(1).unwrap().parse().unwrap();
    let mut body = out[split + 4..].to_vec();
    if head
        .to_ascii_lowercase()
        .contains("transfer-encoding: chunked")
    {
        body = dechunk(&body);
    }
    (status, body)
}

fn dechunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let end = b.windows(2).position(|w| w == b"\r\n").unwrap();
        let n = usize::from_str_radix(std::str::from_utf8(&b[..end]).unwrap().trim(), 16).unwrap();
        if n == 0 {
            return out;
        }
        out.extend_from_slice(&b[end + 2..end + 2 + n]);
        b = &b[end + 4 + n..];
    }
}

fn post(addr: SocketAddr, path: &str, body: &Value) -> (u16, Value) {
    let (status, b) = http(addr, "POST", path, body.to_string().as_bytes());
    (status, serde_json::from_slice(&b).expect("JSON answer"))
}

fn small_limits() -> Limits {
    Limits {
        concurrent_runs: 2,
        ..Limits::default()
    }
}

#[test]
fn bad_values_are_4xx_naming_the_parameter_and_range() {
    let addr = serve(small_limits());
    let cases = [
        (
            "/api/pile_press/run",
            json!({"params": {"f_q": -3.0}}),
            "f_q",
        ),
        (
            "/api/pile_press/run",
            json!({"params": {"slew_brake_torque": -1.0}}),
            "slew_brake_torque",
        ),
        (
            "/api/pile_press/run",
            json!({"scenario": {"hoist_ramp": 0.0}}),
            "hoist_ramp",
        ),
        (
            "/api/pile_press/run",
            json!({"scenario": {"t_end": 1e9}}),
            "t_end",
        ),
        (
            "/api/pile_press/run",
            json!({"scenario": {"output_step": 1e-6}}),
            "output_step",
        ),
        (
            "/api/pile_press/run",
            json!({"points": 1_000_000}),
            "points",
        ),
        (
            "/api/boom_lift/run",
            json!({"flow_ramp": -0.5}),
            "flow_ramp",
        ),
        ("/api/boom_lift/run", json!({"payload": -10.0}), "load.mass"),
        (
            "/api/boom_lift/run",
            json!({"t_end": 1e5}),
            "scenario.t_end",
        ),
    ];
    for (path, body, name) in cases {
        let (status, v) = post(addr, path, &body);
        assert_eq!(status, 400, "{body}: {v}");
        assert_eq!(v["error"]["parameter"], name, "{body}: {v}");
        let msg = v["error"]["message"].as_str().unwrap();
        assert!(msg.contains(&format!("`{name}`")), "{msg}");
        assert!(!v["error"]["expected"].as_str().unwrap().is_empty(), "{v}");
    }
}

#[test]
fn the_library_message_is_passed_through_unchanged() {
    // The text the client sees is the library's own Display of its validation error.
    let addr = serve(small_limits());
    let mut p = lagrangian::models::pile_press::PilePressParams::zyj860b();
    p.f_q = -3.0;
    let expected = p.validate().unwrap_err().to_string();
    let (_, v) = post(
        addr,
        "/api/pile_press/run",
        &json!({"params": {"f_q": -3.0}}),
    );
    assert_eq!(v["error"]["message"], expected);
}

#[test]
fn malformed_requests_are_400_and_large_bodies_413() {
    let addr = serve(small_limits());
    for body in [
        &b"{not json"[..],
        br#"{"params": {"f_q": "long"}}"#,
        br#"{"unknown_field": 1}"#,
        br#"{"params": {"no_such_param": 1}}"#,
        br#"{"shaper": "magic"}"#,
        br#"{"cylinder": "steam"}"#,
        br#"[1, 2, 3]"#,
    ] {
        for path in ["/api/pile_press/run", "/api/boom_lift/run"] {
            let (status, b) = http(addr, "POST", path, body);
            assert_eq!(status, 400, "{path} {}", String::from_utf8_lossy(body));
            let v: Value = serde_json::from_slice(&b).unwrap();
            assert!(v["error"]["message"].as_str().unwrap().len() > 10);
        }
    }
    let big = vec![b' '; Limits::default().body_bytes + 1];
    let (status, _) = http(addr, "POST", "/api/pile_press/run", &big);
    assert_eq!(status, 413);
}

#[test]
fn asset_paths_never_reach_the_filesystem() {
    let addr = serve(small_limits());
    let (status, body) = http(addr, "GET", "/", b"");
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&body).contains("lagrangian explorer"));
    for path in [
        "/app.js",
        "/style.css",
        "/vendor/uPlot.iife.min.js",
        "/index.html",
    ] {
        assert_eq!(http(addr, "GET", path, b"").0, 200, "{path}");
    }
    for path in [
        "/../Cargo.toml",
        "/%2e%2e/Cargo.toml",
        "/..%2fCargo.toml",
        "/assets/index.html",
        "/src/main.rs",
        "//etc/passwd",
        "/vendor/../../Cargo.toml",
        "/vendor/",
        "/Cargo.toml",
    ] {
        let (status, body) = http(addr, "GET", path, b"");
        assert_eq!(status, 404, "{path}");
        assert!(
            !String::from_utf8_lossy(&body).contains("[package]"),
            "{path}"
        );
    }
    // Only GET is served for the files; the API refuses other methods.
    assert_eq!(http(addr, "GET", "/api/pile_press/run", b"").0, 405);
}

#[test]
fn pile_press_answers_with_the_library_values() {
    let addr = serve(small_limits());
    let torque = 800.0;
    let (status, v) = post(
        addr,
        "/api/pile_press/run",
        &json!({"params": {"slew_brake_torque": torque}, "points": 600}),
    );
    assert_eq!(status, 200, "{v}");
    // The library's own run on the same parameters, in the test.
    let mut p = lagrangian::models::pile_press::PilePressParams::zyj860b();
    p.slew_brake_torque = torque;
    let model = lagrangian::models::pile_press::PilePress::new(
        p,
        lagrangian::models::pile_press::Scenario::paper(),
    )
    .unwrap();
    let (run, _) = model.simulate_auto().unwrap();
    let summary = run.summary(&model).unwrap();
    let row = v["comparison"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["quantity"] == "Table 2: k, slewing braked")
        .expect("k_brake row");
    assert_eq!(row["model"].as_f64().unwrap(), summary.k_dyn_slew_brake);
    assert_eq!(v["comparison_for_defaults"], false);
    assert!(v["t"].as_array().unwrap().len() <= 600);
    // The animation's pile position is the library's sample at that time.
    let t = v["t"].as_array().unwrap();
    let i = t.len() / 2;
    let ti = t[i].as_f64().unwrap();
    let s = run
        .samples
        .iter()
        .find(|s| s.t == ti)
        .expect("a sample of the run");
    for (k, j) in [("pile_x", 0), ("pile_y", 1), ("pile_z", 2)] {
        assert_eq!(v["series"][k][i].as_f64().unwrap(), s.pile_position[j]);
    }
    assert_eq!(
        v["modes"].as_array().unwrap().len(),
        summary.modes.len(),
        "{}",
        v["modes"]
    );
}

#[test]
fn a_shaper_reduces_the_residual_sway() {
    let addr = serve(small_limits());
    let (status, v) = post(
        addr,
        "/api/pile_press/run",
        &json!({"shaper": "zvd", "points": 400}),
    );
    assert_eq!(status, 200, "{v}");
    let sh = &v["shaping"];
    let (plain, shaped) = (
        sh["residual_sway_unshaped_rad"].as_f64().unwrap(),
        sh["residual_sway_shaped_rad"].as_f64().unwrap(),
    );
    // docs/shaping.md: two ZVD passes leave a small fraction of the unshaped residual sway.
    assert!(shaped < 0.5 * plain, "{shaped} vs {plain}");
    assert!(v["unshaped"]["q4"].as_array().unwrap().len() > 10);
}

#[test]
fn boom_lift_runs_both_cylinder_models() {
    let addr = serve(small_limits());
    for cylinder in ["prescribed", "compliant"] {
        let (status, v) = post(
            addr,
            "/api/boom_lift/run",
            &json!({"cylinder": cylinder, "flow_ramp": 0.5, "payload": 300.0}),
        );
        assert_eq!(status, 200, "{cylinder}: {v}");
        let mut p = lagrangian::models::boom_lift::BoomLiftParams::jlg_660sj();
        p.load.mass = 300.0;
        p.scenario.flow = lagrangian::models::boom_lift::scenario::ramped_in(&p.scenario.flow, 0.5);
        p.scenario.cylinder = serde_json::from_value(json!(cylinder)).unwrap();
        let run = lagrangian::models::boom_lift::scenario::run_configured(&p, &Default::default())
            .unwrap();
        let row = &v["comparison"][0];
        assert_eq!(row["quantity"], "platform v_y plateau, 4–12 s");
        assert_eq!(
            row["model"].as_f64().unwrap(),
            run.summary.platform_vy_plateau
        );
        let n = v["t"].as_array().unwrap().len();
        assert_eq!(v["anim"]["tip"].as_array().unwrap().len(), n);
    }
}

#[test]
fn a_run_that_fails_mid_way_answers_422_with_its_partial_trajectory() {
    // Hoisting at 10⁵ rad/s for 120 s: a finite speed, accepted by the library's validation;
    // Dopri5 runs out of steps part-way (no stiffness detected, so no switch to Rodas4).
    let addr = serve(small_limits());
    let body = json!({"scenario": {"t_end": 120.0, "hoist_speed": 1e5}, "points": 500});
    let (status, v) = post(addr, "/api/pile_press/run", &body);
    assert_eq!(status, 422, "{v}");
    // The library's own run fails the same way, with the same message.
    let mut sc = lagrangian::models::pile_press::Scenario::paper();
    sc.t_end = 120.0;
    sc.hoist_speed = 1e5;
    let model = lagrangian::models::pile_press::PilePress::new(
        lagrangian::models::pile_press::PilePressParams::zyj860b(),
        sc,
    )
    .unwrap();
    let f = model.simulate_auto().unwrap_err();
    assert_eq!(v["error"]["message"], f.error.to_string());
    let reached = f.partial.samples.last().unwrap().t;
    assert!(reached > 1.0 && reached < 120.0, "{reached}");
    let t = v["t"].as_array().unwrap();
    assert_eq!(t.last().unwrap().as_f64().unwrap(), reached);
    assert_eq!(v["stats"]["samples"], f.partial.samples.len());
    assert!(v["series"]["rope_fall_force"].as_array().unwrap().len() == t.len());
}

#[test]
fn a_failed_run_keeps_its_partial_trajectory() {
    // No parameter set of the page is known to make the integrator fail mid-run, so the answer
    // to a failure is built from a partial run of the library (the static state at three times)
    // and a library error, as `run` builds it from a `SimulationFailure`.
    use lagrangian::models::pile_press::{PilePress, PilePressParams, PilePressRun, Scenario};
    let model = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).unwrap();
    let (q, qd) = model.static_equilibrium();
    let t = [0.0, 0.1, 0.2];
    let partial = PilePressRun::from_states(&model, &t, &[q; 3], &[qd; 3]).unwrap();
    let error = lagrangian::Error::invalid_parameter("m4", -1.0, "a finite mass > 0 kg");
    let o =
        explorer::pile_press::failure(&model, &error, &partial, 1500, std::time::Instant::now());
    assert_eq!(o.status, 422);
    assert_eq!(o.body["ok"], false);
    assert_eq!(o.body["error"]["message"], error.to_string());
    assert_eq!(o.body["error"]["parameter"], "m4");
    assert_eq!(o.body["t"], json!(t));
    assert_eq!(o.body["series"]["pile_z"].as_array().unwrap().len(), 3);
}

/// 8 clients at once: every run answers 200 with the same values, and the latency per run is
/// printed (`cargo test -p explorer --test api -- --nocapture concurrent`). Timing is not
/// asserted: the machine is shared.
#[test]
fn eight_concurrent_clients() {
    let limits = Limits::default();
    let slots = limits.concurrent_runs;
    let addr = serve(limits);
    let body = json!({"points": 800});
    let t0 = Instant::now();
    let (single, _) = {
        let t = Instant::now();
        let (s, v) = post(addr, "/api/pile_press/run", &body);
        assert_eq!(s, 200);
        (t.elapsed(), v)
    };
    let handles: Vec<_> = (0..8)
        .map(|_| {
            let body = body.clone();
            std::thread::spawn(move || {
                let t = Instant::now();
                let (s, v) = post(addr, "/api/pile_press/run", &body);
                (s, t.elapsed(), v["summary"]["k_dyn_slew_brake"].as_f64())
            })
        })
        .collect();
    // While the runs compute, the page's files and the limits still answer at once: the runs
    // are on the blocking pool, not on the async workers.
    std::thread::sleep(Duration::from_millis(300));
    let t_page = Instant::now();
    assert_eq!(http(addr, "GET", "/", b"").0, 200);
    assert_eq!(http(addr, "GET", "/api/limits", b"").0, 200);
    let page_ms = t_page.elapsed().as_secs_f64() * 1e3;
    let results: Vec<_> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    let wall = t0.elapsed() - single;
    let k0 = results[0].2;
    for (s, _, k) in &results {
        assert_eq!(*s, 200);
        assert_eq!(*k, k0);
    }
    let mut lat: Vec<f64> = results.iter().map(|r| r.1.as_secs_f64() * 1e3).collect();
    lat.sort_by(f64::total_cmp);
    println!(
        "explorer 8 concurrent pile-press runs ({slots} slots): one run alone {:.0} ms; \
         latencies {} ms (min {:.0}, median {:.0}, max {:.0}); all 8 in {:.0} ms; the page and \
         the limits during the runs {page_ms:.1} ms",
        single.as_secs_f64() * 1e3,
        lat.iter()
            .map(|l| format!("{l:.0}"))
            .collect::<Vec<_>>()
            .join(", "),
        lat[0],
        (lat[3] + lat[4]) / 2.0,
        lat[7],
        wall.as_secs_f64() * 1e3
    );
}

#[test]
fn a_run_past_the_timeout_is_503_and_the_limits_are_served() {
    let limits = Limits {
        run_timeout: Duration::from_millis(1),
        concurrent_runs: 1,
        ..Limits::default()
    };
    let addr = serve(limits);
    let (status, v) = post(addr, "/api/pile_press/run", &json!({}));
    assert_eq!(status, 503, "{v}");
    assert!(v["error"]["message"].as_str().unwrap().contains("timeout"));
    let (status, b) = http(addr, "GET", "/api/limits", b"");
    assert_eq!(status, 200);
    let l: Value = serde_json::from_slice(&b).unwrap();
    assert_eq!(l["concurrent_runs"], 1);
    assert_eq!(l["pile_press_t_end_s"], 120.0);
}
