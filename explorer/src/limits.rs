//! What one request may cost: refused up front (4xx naming the value and its range) rather
//! than computed.

use lagrangian::Error;
use std::time::Duration;

/// The server's limits on a request.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Largest request body \[bytes\] (413 beyond).
    pub body_bytes: usize,
    /// Longest simulated span of a pile-press run, `scenario.t_end` \[s\] (the paper's is 45 s).
    pub pile_press_t_end: f64,
    /// Longest simulated span of a boom-lift run, `t_end` \[s\] (the paper's is 15 s).
    pub boom_lift_t_end: f64,
    /// Smallest output step of a run \[s\] (the pile press's default is 2 ms, the boom lift's
    /// 10 ms).
    pub min_output_step: f64,
    /// Most samples returned per series (the run's samples are thinned to at most this).
    pub max_points: usize,
    /// Longest a run may take, waiting for a slot included (503 beyond).
    pub run_timeout: Duration,
    /// Runs computed at once; further requests wait for a slot (within `run_timeout`).
    pub concurrent_runs: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            body_bytes: 16 * 1024,
            pile_press_t_end: 120.0,
            boom_lift_t_end: 60.0,
            min_output_step: 1e-3,
            max_points: 5000,
            run_timeout: Duration::from_secs(30),
            concurrent_runs: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(2)
                .clamp(2, 8),
        }
    }
}

impl Limits {
    /// The limits as the API's `GET /api/limits` gives them.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "body_bytes": self.body_bytes,
            "pile_press_t_end_s": self.pile_press_t_end,
            "boom_lift_t_end_s": self.boom_lift_t_end,
            "min_output_step_s": self.min_output_step,
            "max_points": self.max_points,
            "run_timeout_s": self.run_timeout.as_secs_f64(),
            "concurrent_runs": self.concurrent_runs,
        })
    }

    /// Checks a run's span `t_end` against `max` and its `output_step` against
    /// [`min_output_step`](Self::min_output_step).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `t_end_name` or `output_step`.
    pub fn check_span(
        &self,
        t_end_name: &str,
        t_end: f64,
        max: f64,
        output_step: f64,
    ) -> Result<(), Error> {
        if t_end.is_nan() || t_end > max {
            return Err(Error::invalid_parameter(
                t_end_name,
                t_end,
                format!("an end time ≤ {max} s (the explorer's limit on a run's span)"),
            ));
        }
        if output_step.is_nan() || output_step < self.min_output_step {
            return Err(Error::invalid_parameter(
                "output_step",
                output_step,
                format!(
                    "a sample spacing ≥ {} s (the explorer's limit on a run's samples)",
                    self.min_output_step
                ),
            ));
        }
        Ok(())
    }

    /// The number of returned samples: `requested` (default 1500) within 2 …
    /// [`max_points`](Self::max_points).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `points`.
    pub fn points(&self, requested: Option<u64>) -> Result<usize, Error> {
        let n = requested.unwrap_or(1500);
        if n < 2 || n > self.max_points as u64 {
            return Err(Error::invalid_parameter(
                "points",
                n as f64,
                format!("2 to {} samples per series", self.max_points),
            ));
        }
        Ok(n as usize)
    }
}

/// The indices of at most `points` samples out of `n`, evenly strided, the last one included.
pub fn thin(n: usize, points: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let stride = n.div_ceil(points.max(2) - 1).max(1);
    let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    idx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thin_keeps_ends_and_bound() {
        for n in [1, 2, 3, 10, 22501, 1501] {
            for p in [2, 3, 100, 1500, 5000] {
                let i = thin(n, p);
                assert_eq!(i[0], 0);
                assert_eq!(*i.last().unwrap(), n - 1);
                assert!(i.len() <= p.max(2), "n {n} p {p}: {}", i.len());
                assert!(i.windows(2).all(|w| w[0] < w[1]));
            }
        }
        // Fewer samples than points: all of them.
        assert_eq!(thin(5, 100), vec![0, 1, 2, 3, 4]);
    }
}
