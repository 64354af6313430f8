//! The boom lift's parameters as a vector for exact derivatives ([`Parametric`]): SD1's
//! stiffness and damping, the levelling spring and damper, the oil column's stiffness `k_h` and
//! damping `c_h`, g, and the masses of the load, the cabin and the jib head.
//!
//! The static state the scenario starts from (the commanded stroke `s₀`, [`BoomLift::new`]) is
//! held as solved for the nominal parameters: a varied parameter moves the equations, not the
//! command `s_cmd(t)`. `k_h` is varied as itself (not through β, A_c, V); the bodies' rotary
//! inertias and the geometry stay the model's own.

use super::{body, BoomLift, BODIES, DOF};
use crate::kinematics::Kinematics;
use crate::sensitivity::Parametric;
use crate::{DualScalar, Error};
use nalgebra::SVector;
use num_dual::Dual;

/// Number of parameters the boom lift exposes: [`PARAMETER_NAMES`].
pub const PARAMETERS: usize = 10;

/// The parameters of [`Parametric`] for [`BoomLift`], in the order of `p`, with units.
pub const PARAMETER_NAMES: [&str; PARAMETERS] = [
    "telescope.stiffness SD1 k [N/m]",
    "telescope.damping SD1 d [N·s/m]",
    "levelling.stiffness [N·m/rad]",
    "levelling.damping [N·m·s/rad]",
    "cylinder.damping c_h [N·s/m]",
    "oil-column stiffness k_h [N/m]",
    "gravity [m/s²]",
    "load.mass [kg]",
    "cabin.mass [kg]",
    "jib_head.mass [kg]",
];

/// The bodies whose mass is a parameter, with the index of that parameter.
const MASS_PARAMETERS: [(usize, usize); 3] = [(body::LOAD, 7), (body::CABIN, 8), (body::JIB, 9)];

impl BoomLift {
    /// A copy with the [`Parametric`] parameters set to `p` (order of [`PARAMETER_NAMES`]), the
    /// static state and the command unchanged: the model whose equations [`Parametric`]
    /// differentiates, for central differences of whole runs.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first value [`BoomLiftParams::validate`](super::BoomLiftParams::validate)
    /// refuses, or a `k_h` that is not finite and > 0.
    pub fn with_parameter_values(&self, p: &SVector<f64, PARAMETERS>) -> Result<Self, Error> {
        let mut m = self.clone();
        let q = &mut m.p;
        q.telescope.stiffness = p[0];
        q.telescope.damping = p[1];
        q.levelling.stiffness = p[2];
        q.levelling.damping = p[3];
        q.cylinder.damping = p[4];
        q.gravity = p[6];
        q.load.mass = p[7];
        q.cabin.mass = p[8];
        q.jib_head.mass = p[9];
        m.p.validate()?;
        if !(p[5].is_finite() && p[5] > 0.0) {
            return Err(Error::InvalidParameter {
                name: "oil-column stiffness k_h".into(),
                value: p[5],
                expected: "a finite stiffness > 0 N/m".into(),
            });
        }
        m.k_h = p[5];
        for (b, k) in MASS_PARAMETERS {
            m.weights[3 * b] = p[k];
            m.weights[3 * b + 1] = p[k];
        }
        Ok(m)
    }

    /// The bodies' weights `(m, m, I)` with the mass parameters from `p`.
    fn weights_with<D: DualScalar>(&self, p: &SVector<D, PARAMETERS>) -> [D; 3 * BODIES] {
        let mut w: [D; 3 * BODIES] = core::array::from_fn(|k| D::from(self.weights[k]));
        for (b, k) in MASS_PARAMETERS {
            w[3 * b] = p[k];
            w[3 * b + 1] = p[k];
        }
        w
    }
}

impl Parametric<DOF, PARAMETERS> for BoomLift {
    fn parameter_names(&self) -> [&'static str; PARAMETERS] {
        PARAMETER_NAMES
    }

    fn parameters(&self) -> SVector<f64, PARAMETERS> {
        let p = &self.p;
        SVector::from([
            p.telescope.stiffness,
            p.telescope.damping,
            p.levelling.stiffness,
            p.levelling.damping,
            p.cylinder.damping,
            self.k_h,
            p.gravity,
            self.weights[3 * body::LOAD],
            self.weights[3 * body::CABIN],
            self.weights[3 * body::JIB],
        ])
    }

    /// `T = Σ ½ mᵢ |ṙᵢ|² + ½ Iᵢ ωᵢ²` over the model's own body poses, the masses of the load,
    /// the cabin and the jib head from `p`.
    fn kinetic_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, PARAMETERS>,
        t: D,
        q: &SVector<D, DOF>,
        qd: &SVector<D, DOF>,
    ) -> D {
        let td = Dual::new(t, D::one());
        let qs = SVector::<Dual<D>, DOF>::from_fn(|i, _| Dual::new(q[i], qd[i]));
        let y = self.coordinates(td, &qs);
        let w = self.weights_with(p);
        let mut twice = D::zero();
        for (k, wk) in w.iter().enumerate() {
            twice += y[k].eps * y[k].eps * *wk;
        }
        twice * 0.5
    }

    /// Gravity, SD1 `½ k u²`, levelling `½ k_φ φ²` and the oil column `½ k_h (s(θ) − s_cmd(t))²`.
    fn potential_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, PARAMETERS>,
        t: D,
        q: &SVector<D, DOF>,
    ) -> D {
        let w = self.weights_with(p);
        let bodies = self.bodies(q);
        let mut weighted_heights = D::zero();
        for (b, pose) in bodies.iter().enumerate() {
            weighted_heights += pose.y * w[3 * b];
        }
        let springs = weighted_heights * p[6] + q[1] * q[1] * p[0] * 0.5 + q[2] * q[2] * p[2] * 0.5;
        if self.oil_column {
            let (s, _) = self.cylinder_length(q[0]);
            let ds = s - self.commanded_length(t);
            springs + ds * ds * p[5] * 0.5
        } else {
            springs
        }
    }

    /// `½ d u̇² + ½ c_φ φ̇² + ½ c_h (ṡ − ṡ_cmd(t))²`.
    fn dissipation_with<D: DualScalar>(
        &self,
        p: &SVector<D, PARAMETERS>,
        t: D,
        q: &SVector<D, DOF>,
        qd: &SVector<D, DOF>,
    ) -> D {
        let (_, ds) = self.cylinder_length(q[0]);
        let rel = ds * qd[0] - self.commanded_velocity(t);
        let column = if self.oil_column { p[4] } else { D::zero() };
        (qd[1] * qd[1] * p[1] + qd[2] * qd[2] * p[3] + rel * rel * column) * 0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::boom_lift::BoomLiftParams;
    use crate::sensitivity::AtParameters;
    use crate::Dynamics;
    use nalgebra::vector;

    #[test]
    fn parametric_terms_are_the_models_own_at_its_parameters() {
        let m = BoomLift::new(BoomLiftParams::jlg_660sj()).unwrap();
        let at = AtParameters::new(&m, m.parameters()).unwrap();
        let q = m.static_state().q + vector![0.01, 0.002, -0.003];
        let qd = vector![0.05, -0.02, 0.01];
        for t in [0.0, 3.0, 12.5] {
            let a = m.accelerations(t, &q, &qd).unwrap();
            let b = at.accelerations(t, &q, &qd).unwrap();
            assert!((a - b).amax() <= 1e-11 * a.amax().max(1.0), "{a} vs {b}");
        }
    }
}
