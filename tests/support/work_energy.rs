//! The work–energy quadrature shared by `tests/properties.rs` and `tests/models_properties.rs`.

use lagrangian::integrate::Solution;
use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian::{Dynamics, Lagrangian};
use proptest::test_runner::TestCaseError;

/// Five-point Gauss–Legendre nodes and weights on [−1, 1] (exact for polynomials of degree 9).
pub const GAUSS5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_099_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_099_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// Column `j` of a `[q | q̇]` state.
pub fn col<const N: usize>(x: &SMatrix<f64, N, 2>, j: usize) -> SVector<f64, N> {
    x.fixed_columns::<1>(j).into_owned()
}

/// The integrals of a run for its work–energy balance, by Gauss–Legendre quadrature over each
/// accepted step on the dense output.
pub struct WorkEnergy {
    /// `h(t_end) − h(0)` (Jacobi's energy function).
    pub energy_change: f64,
    /// `∫ Q·q̇ − ∂Φ/∂q̇·q̇ − ∂L/∂t dt`.
    pub net: f64,
    /// `∫ |Q·q̇| + |∂Φ/∂q̇·q̇| + |∂L/∂t| dt`: the energy that flowed, for the scale.
    pub flowed: f64,
    /// `∫ Q·q̇ dt`.
    pub work: f64,
    /// `∫ ∂Φ/∂q̇·q̇ dt`.
    pub dissipated: f64,
}

pub fn work_energy<L: Lagrangian<N>, const N: usize>(
    model: &L,
    sol: &Solution<N, 2>,
) -> Result<WorkEnergy, TestCaseError> {
    let (mut net, mut flowed, mut work, mut dissipated) = (0.0, 0.0, 0.0, 0.0);
    let zero = SVector::<f64, N>::zeros();
    for w in sol.t.windows(2) {
        let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
        for &(xi, wi) in &GAUSS5 {
            let t = mid + half * xi;
            let x = sol
                .dense(t)
                .map_err(|e| TestCaseError::fail(format!("dense output: {e}")))?;
            let pb = model.power_balance_with(t, &col(&x, 0), &col(&x, 1), &zero);
            let wh = wi * half;
            net += wh * (pb.generalized_force_power - pb.dissipated_power - pb.explicit_time_power);
            flowed += wh
                * (pb.generalized_force_power.abs()
                    + pb.dissipated_power.abs()
                    + pb.explicit_time_power.abs());
            work += wh * pb.generalized_force_power;
            dissipated += wh * pb.dissipated_power;
        }
    }
    let last = sol.len() - 1;
    let e0 = model.energy(sol.t[0], &sol.q(0), &sol.qd(0)).jacobi;
    let e1 = model
        .energy(sol.t[last], &sol.q(last), &sol.qd(last))
        .jacobi;
    Ok(WorkEnergy {
        energy_change: e1 - e0,
        net,
        flowed,
        work,
        dissipated,
    })
}

/// The work–energy balance of a whole run, `h(t_end) − h(0)` against the integral of
/// `Q·q̇ − ∂Φ/∂q̇·q̇ − ∂L/∂t`, relative to `energy_scale` (the caller's measure of the run's
/// energy) plus the energy that flowed. Returns `(residual / scale, work of Q, dissipated
/// energy, scale)`.
pub fn work_energy_balance<L: Lagrangian<N>, const N: usize>(
    model: &L,
    sol: &Solution<N, 2>,
    energy_scale: f64,
) -> Result<(f64, f64, f64, f64), TestCaseError> {
    let we = work_energy(model, sol)?;
    let scale = energy_scale + we.flowed;
    Ok((
        (we.energy_change - we.net) / scale,
        we.work,
        we.dissipated,
        scale,
    ))
}
