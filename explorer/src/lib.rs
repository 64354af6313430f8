//! The explorer: the two machines of `lagrangian` in a browser. One page (embedded in the
//! binary, [`assets`]) and a JSON API that runs the library's own models with the parameters the
//! page sends ([`pile_press`], [`boom_lift`]), validated by the library's own validation and
//! bounded by [`Limits`]. docs/explorer.md describes the API.
//!
//! | route | |
//! |---|---|
//! | `GET /` and the page's files | [`assets::ASSETS`] |
//! | `GET /api/limits` | the [`Limits`] in force |
//! | `GET /api/pile_press/defaults`, `GET /api/boom_lift/defaults` | the paper's values |
//! | `POST /api/pile_press/run` | [`pile_press::Request`] → the run |
//! | `POST /api/boom_lift/run` | [`boom_lift::Request`] → the run |
//!
//! Runs are computed on tokio's blocking pool, at most [`Limits::concurrent_runs`] at once;
//! a request waits for a slot and its run within [`Limits::run_timeout`], and is answered 503
//! past it.

pub mod assets;
pub mod boom_lift;
pub mod limits;
pub mod pile_press;
pub mod response;

pub use limits::Limits;
pub use response::Outcome;

use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, State};
use axum::http::{header, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use std::sync::Arc;
use tokio::sync::Semaphore;

/// What the handlers share.
#[derive(Debug)]
pub struct AppState {
    /// The limits in force.
    pub limits: Limits,
    /// One permit per run that may be computed at once.
    permits: Arc<Semaphore>,
}

/// The application: every route, with `limits`.
pub fn app(limits: Limits) -> Router {
    let body_limit = limits.body_bytes;
    let state = Arc::new(AppState {
        permits: Arc::new(Semaphore::new(limits.concurrent_runs.max(1))),
        limits,
    });
    Router::new()
        .route("/api/limits", get(get_limits))
        .route(
            "/api/pile_press/defaults",
            get(|| async { Json(pile_press::defaults()) }),
        )
        .route(
            "/api/boom_lift/defaults",
            get(|| async { Json(boom_lift::defaults()) }),
        )
        .route("/api/pile_press/run", post(run_pile_press))
        .route("/api/boom_lift/run", post(run_boom_lift))
        .fallback(get(asset))
        .layer(DefaultBodyLimit::max(body_limit))
        .with_state(state)
}

async fn get_limits(State(s): State<Arc<AppState>>) -> Json<serde_json::Value> {
    Json(s.limits.to_json())
}

/// The embedded file at the request's path, or 404: the path is only compared with
/// [`assets::ASSETS`], never joined to a directory.
async fn asset(uri: Uri) -> Response {
    match assets::lookup(uri.path()) {
        Some(a) => (
            [
                (header::CONTENT_TYPE, a.content_type),
                (header::CACHE_CONTROL, "no-cache"),
                (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
            ],
            a.body,
        )
            .into_response(),
        None => reply(Outcome::message(
            StatusCode::NOT_FOUND,
            format!("no such page: {}", uri.path()),
        )),
    }
}

fn reply(o: Outcome) -> Response {
    (o.status, Json(o.body)).into_response()
}

/// The request body as `T`, or 400 with serde's message (an unknown field, a string for a
/// number, a value out of the type's range).
fn parse<T: serde::de::DeserializeOwned>(body: &Bytes) -> Result<T, Response> {
    let body: &[u8] = if body.iter().all(u8::is_ascii_whitespace) {
        b"{}"
    } else {
        body
    };
    serde_json::from_slice(body).map_err(|e| {
        reply(Outcome::message(
            StatusCode::BAD_REQUEST,
            format!("the request is not a valid run request: {e}"),
        ))
    })
}

async fn run_pile_press(State(s): State<Arc<AppState>>, body: Bytes) -> Response {
    let req: pile_press::Request = match parse(&body) {
        Ok(r) => r,
        Err(r) => return r,
    };
    match pile_press::prepare(req, &s.limits) {
        Ok(p) => run_limited(&s, move || pile_press::run(&p)).await,
        Err(e) => reply(Outcome::refused(&e)),
    }
}

async fn run_boom_lift(State(s): State<Arc<AppState>>, body: Bytes) -> Response {
    let req: boom_lift::Request = match parse(&body) {
        Ok(r) => r,
        Err(r) => return r,
    };
    match boom_lift::prepare(req, &s.limits) {
        Ok(p) => run_limited(&s, move || boom_lift::run(&p)).await,
        Err(e) => reply(Outcome::refused(&e)),
    }
}

/// Runs `f` on the blocking pool once a slot is free, answering 503 if the slot and the run
/// together take longer than the timeout. A run past the timeout cannot be stopped (the
/// library's integrators have no cancellation): it finishes on its thread and keeps its slot
/// until then, so the number of runs computing at once stays bounded.
async fn run_limited<F>(s: &AppState, f: F) -> Response
where
    F: FnOnce() -> Outcome + Send + 'static,
{
    let timeout = s.limits.run_timeout;
    let deadline = tokio::time::Instant::now() + timeout;
    let permit = match tokio::time::timeout_at(deadline, s.permits.clone().acquire_owned()).await {
        Ok(Ok(p)) => p,
        _ => {
            return reply(Outcome::message(
                StatusCode::SERVICE_UNAVAILABLE,
                format!(
                    "the server is busy: {} runs are computing and none finished within the \
                     run timeout of {} s; try again",
                    s.limits.concurrent_runs,
                    timeout.as_secs_f64()
                ),
            ))
        }
    };
    let task = tokio::task::spawn_blocking(move || {
        let _slot = permit;
        f()
    });
    match tokio::time::timeout_at(deadline, task).await {
        Ok(Ok(o)) => reply(o),
        Ok(Err(e)) => reply(Outcome::message(
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("the run stopped unexpectedly (a bug, please report it): {e}"),
        )),
        Err(_) => reply(Outcome::message(
            StatusCode::SERVICE_UNAVAILABLE,
            format!(
                "the run took longer than the run timeout of {} s; shorten the span or choose \
                 gentler parameters",
                timeout.as_secs_f64()
            ),
        )),
    }
}
