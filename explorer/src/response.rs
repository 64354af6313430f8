//! The API's answers: a run's JSON with its status, and the library's errors as JSON.

use axum::http::StatusCode;
use lagrangian::Error;
use serde_json::{json, Value};

/// What a run answers: 200 with the run, or 422 with the library's error and the partial run.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The HTTP status.
    pub status: StatusCode,
    /// The body.
    pub body: Value,
}

impl Outcome {
    /// A run that completed.
    pub fn ok(body: Value) -> Self {
        Self {
            status: StatusCode::OK,
            body,
        }
    }

    /// A run that failed after it started: the body holds the error and what was computed.
    pub fn failed(body: Value) -> Self {
        Self {
            status: StatusCode::UNPROCESSABLE_ENTITY,
            body,
        }
    }

    /// A request refused before anything ran (400), with the library's error.
    pub fn refused(e: &Error) -> Self {
        Self {
            status: StatusCode::BAD_REQUEST,
            body: json!({ "ok": false, "error": error_json(e) }),
        }
    }

    /// An answer that is not the library's (unreadable JSON, busy, timeout).
    pub fn message(status: StatusCode, message: impl Into<String>) -> Self {
        Self {
            status,
            body: json!({ "ok": false, "error": { "message": message.into() } }),
        }
    }
}

/// The library's error as JSON: its text, and for a bad parameter or option its name, value
/// and valid range; for an integration error the time reached.
pub fn error_json(e: &Error) -> Value {
    let mut v = json!({ "message": e.to_string(), "t": e.time() });
    let named = match e {
        Error::InvalidParameter {
            name,
            value,
            expected,
        }
        | Error::InvalidOption {
            name,
            value,
            expected,
        } => Some((name, value, expected)),
        _ => None,
    };
    if let (Some((name, value, expected)), Some(o)) = (named, v.as_object_mut()) {
        o.insert("parameter".into(), json!(name));
        // JSON has no NaN or infinity: a non-finite value is given as text.
        o.insert(
            "value".into(),
            if value.is_finite() {
                json!(value)
            } else {
                json!(value.to_string())
            },
        );
        o.insert("expected".into(), json!(expected));
    }
    v
}
