//! A Grashof crank–rocker four-bar in three absolute link angles closed by two loop
//! constraints (`lagrangian::constraints`, docs/constraints.md): from a consistent start with the
//! crank turning, 10 s of free motion under gravity (Dopri5, every step projected onto the
//! loop), written as CSV with the multipliers λ — the pin force at the coupler–rocker joint B in
//! the ground frame — and the checks of the run: Freudenstein's equation and the energy.
//!
//! ```text
//! cargo run --release --example four_bar -- [FILE]
//! ```
//!
//! Writes `FILE` (default `target/four_bar.csv`): `t, θ2, θ3, θ4, θ̇2, λx, λy, T+U, freudenstein`.

use lagrangian::constraints::{accelerations, consistent_state, simulate, HolonomicConstraints};
use lagrangian::integrate::{uniform_grid, Dopri5, LagrangianProblem, Options};
use lagrangian::{DualScalar, Dynamics, Lagrangian};
use nalgebra::{vector, SVector};
use std::io::Write;

/// Uniform bars: ground `d` from O2 = (0, 0) to O4 = (d, 0), crank `r2`, coupler `r3`, rocker
/// `r4`, angles from the x axis, gravity along −y (the same four-bar as the tests').
struct FourBar {
    d: f64,
    r2: f64,
    r3: f64,
    r4: f64,
    m2: f64,
    m3: f64,
    m4: f64,
    g: f64,
}

impl Lagrangian<3> for FourBar {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 3>, v: &SVector<D, 3>) -> D {
        // The coupler's centre moves with the crank pin A and turns with θ3.
        let vx = -(q[0].sin() * v[0]) * self.r2 - q[1].sin() * v[1] * (0.5 * self.r3);
        let vy = q[0].cos() * v[0] * self.r2 + q[1].cos() * v[1] * (0.5 * self.r3);
        v[0] * v[0] * (self.m2 * self.r2 * self.r2 / 6.0)
            + v[2] * v[2] * (self.m4 * self.r4 * self.r4 / 6.0)
            + (vx * vx + vy * vy) * (0.5 * self.m3)
            + v[1] * v[1] * (self.m3 * self.r3 * self.r3 / 24.0)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 3>) -> D {
        (q[0].sin() * (self.m2 * 0.5 * self.r2 + self.m3 * self.r2)
            + q[1].sin() * (self.m3 * 0.5 * self.r3)
            + q[2].sin() * (self.m4 * 0.5 * self.r4))
            * self.g
    }
}

impl HolonomicConstraints<3, 2> for FourBar {
    /// B reached through the crank and coupler, minus B reached through the ground and rocker.
    fn constraints<D: DualScalar>(&self, _t: D, q: &SVector<D, 3>) -> SVector<D, 2> {
        vector![
            q[0].cos() * self.r2 + q[1].cos() * self.r3 - q[2].cos() * self.r4 - self.d,
            q[0].sin() * self.r2 + q[1].sin() * self.r3 - q[2].sin() * self.r4
        ]
    }
    fn constraint_scale(&self) -> f64 {
        self.d
    }
}

impl FourBar {
    /// Freudenstein's equation, zero on the loop.
    fn freudenstein(&self, th2: f64, th4: f64) -> f64 {
        let k3 = (self.r2.powi(2) - self.r3.powi(2) + self.r4.powi(2) + self.d.powi(2))
            / (2.0 * self.r2 * self.r4);
        self.d / self.r2 * th4.cos() - self.d / self.r4 * th2.cos() + k3 - (th2 - th4).cos()
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "target/four_bar.csv".into());
    let fb = FourBar {
        d: 4.0,
        r2: 1.0,
        r3: 3.5,
        r4: 3.0,
        m2: 1.0,
        m3: 3.5,
        m4: 3.0,
        g: 9.81,
    };
    // The crank at 0.3 rad turning at 6 rad/s; coupler and rocker solved from rough guesses.
    let (q0, v0) = consistent_state(
        &fb,
        0.0,
        &vector![0.3, 0.3, 1.5],
        &vector![6.0, 0.0, 0.0],
        &[0],
    )?;
    let grid = uniform_grid(0.0, 10.0, 0.01)?;
    let problem = LagrangianProblem::new(0.0, q0, v0, 10.0)?.with_output_times(&grid)?;
    let solver = Dopri5::new(Options::default().rtol(1e-10).atol(1e-10))?;
    let sol = simulate(&solver, &fb, &problem)?;

    if let Some(dir) = std::path::Path::new(&path).parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut out = std::io::BufWriter::new(std::fs::File::create(&path)?);
    writeln!(
        out,
        "t,theta2,theta3,theta4,dtheta2,lambda_x,lambda_y,energy,freudenstein"
    )?;
    let e0 = fb.energy(0.0, &q0, &v0).total;
    let (mut de, mut fr): (f64, f64) = (0.0, 0.0);
    for i in 0..sol.t.len() {
        let (t, q, v) = (sol.t[i], sol.q(i), sol.qd(i));
        let a = accelerations(&fb, t, &q, &v)?;
        let e = fb.energy(t, &q, &v).total;
        let f = fb.freudenstein(q[0], q[2]);
        (de, fr) = (de.max((e - e0).abs()), fr.max(f.abs()));
        writeln!(
            out,
            "{t},{},{},{},{},{},{},{e},{f:e}",
            q[0], q[1], q[2], v[0], a.lambda[0], a.lambda[1]
        )?;
    }
    out.flush()?;
    println!(
        "four-bar, 10 s: {} samples to {path}; largest |Δ(T+U)| = {de:.2e} J of {e0:.3} J, \
         largest Freudenstein residual {fr:.2e}",
        sol.t.len()
    );
    Ok(())
}
