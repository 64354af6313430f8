//! The pile press's parameters as a vector for exact derivatives ([`Parametric`]): the masses
//! and inertias of eq. (15), the rope and slewing-drive stiffnesses and the rope damping of
//! eqs. (17)–(22), and g.
//!
//! The drives, brakes and bearing friction are held as [`PilePress::new`] built them from the
//! nominal parameters (their holding torque, relief torques and friction torque do not follow a
//! varied `m₄` or `g`); the geometry (eqs. (2)–(10)) is the model's own
//! [`Kinematics::coordinates`].

use super::{PilePress, KINETIC_COORDINATES};
use crate::kinematics::Kinematics;
use crate::sensitivity::Parametric;
use crate::{DualScalar, Error, Lagrangian};
use nalgebra::SVector;
use num_dual::Dual;

/// Number of parameters the pile press exposes: [`PARAMETER_NAMES`].
pub const PARAMETERS: usize = 10;

/// The parameters of [`Parametric`] for [`PilePress`], in the order of `p`, with units.
pub const PARAMETER_NAMES: [&str; PARAMETERS] = [
    "m2 boom mass [kg]",
    "m3 counterweight mass [kg]",
    "m4 pile mass [kg]",
    "theta1 hoist-motor inertia [kg·m²]",
    "theta5 slewing-motor inertia [kg·m²]",
    "theta21 crane inertia [kg·m²]",
    "s1 rope-fall stiffness [N/m]",
    "s2 slewing-drive stiffness [N·m/rad]",
    "k rope-fall damping [N·s/m]",
    "g gravity [m/s²]",
];

impl PilePress {
    /// A copy with the [`Parametric`] parameters set to `p` (order of [`PARAMETER_NAMES`]), the
    /// drives, brakes and friction unchanged: the model whose equations
    /// [`Parametric`] differentiates, for central differences of whole runs.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first value [`PilePressParams::validate`](super::PilePressParams::validate)
    /// refuses.
    pub fn with_parameter_values(&self, p: &SVector<f64, PARAMETERS>) -> Result<Self, Error> {
        let mut m = self.clone();
        let q = &mut m.p;
        [
            q.m2, q.m3, q.m4, q.theta1, q.theta5, q.theta21, q.s1, q.s2, q.k, q.g,
        ] = [p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9]];
        m.p.validate()?;
        Ok(m)
    }
}

impl Parametric<6, PARAMETERS> for PilePress {
    fn parameter_names(&self) -> [&'static str; PARAMETERS] {
        PARAMETER_NAMES
    }

    fn parameters(&self) -> SVector<f64, PARAMETERS> {
        let p = &self.p;
        SVector::from([
            p.m2, p.m3, p.m4, p.theta1, p.theta5, p.theta21, p.s1, p.s2, p.k, p.g,
        ])
    }

    /// Eq. (15): `½ Σ wₖ ẏₖ²` over the model's own coordinates, the weights from `p`.
    fn kinetic_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, PARAMETERS>,
        t: D,
        q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> D {
        let td = Dual::new(t, D::one());
        let qs = SVector::<Dual<D>, 6>::from_fn(|i, _| Dual::new(q[i], qd[i]));
        let y = self.coordinates(td, &qs);
        let w: [D; KINETIC_COORDINATES] = [
            p[0], p[0], p[0], p[1], p[1], p[1], p[2], p[2], p[2], p[3], p[4], p[5],
        ];
        let mut twice = D::zero();
        for k in 0..KINETIC_COORDINATES {
            twice += y[k].eps * y[k].eps * w[k];
        }
        twice * 0.5
    }

    /// Eqs. (18)–(22) with `m₄`, `g`, `S₁`, `S₂` from `p`.
    fn potential_energy_with<D: DualScalar>(
        &self,
        p: &SVector<D, PARAMETERS>,
        _t: D,
        q: &SVector<D, 6>,
    ) -> D {
        let c = self.p.hook_factor();
        let (m4, s1, s2, g) = (p[2], p[6], p[7], p[9]);
        let dl = (q[0] * self.p.r - q[1]) * c + m4 * g / (s1 * c);
        let dphi = q[4] - q[5] * self.p.i2;
        dl * dl * s1 * 0.5 + dphi * dphi * s2 * 0.5 + self.pile_height(q) * m4 * g
    }

    /// Eq. (17) with `K` from `p` (zero in the conservative variant).
    fn dissipation_with<D: DualScalar>(
        &self,
        p: &SVector<D, PARAMETERS>,
        _t: D,
        _q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> D {
        if self.conservative {
            return D::zero();
        }
        let c = self.p.hook_factor();
        let v = qd[0] * self.p.r - qd[1];
        v * v * p[8] * (0.5 * c * c)
    }

    /// Eq. (23), the model's own (no parameter of `p` enters it).
    fn generalized_forces_with<D: DualScalar>(
        &self,
        _p: &SVector<D, PARAMETERS>,
        t: D,
        q: &SVector<D, 6>,
        qd: &SVector<D, 6>,
    ) -> SVector<D, 6> {
        self.generalized_forces(t, q, qd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::pile_press::{PilePressParams, Scenario};
    use crate::sensitivity::AtParameters;
    use crate::Dynamics;
    use nalgebra::vector;

    #[test]
    fn parametric_terms_are_the_models_own_at_its_parameters() {
        let m = PilePress::new(PilePressParams::zyj860b(), Scenario::paper()).unwrap();
        let at = AtParameters::new(&m, m.parameters()).unwrap();
        let q = vector![0.3, 0.02, 0.05, -0.03, 0.2, 0.01];
        let qd = vector![1.0, 0.05, -0.1, 0.2, 0.3, 0.02];
        for t in [0.0, 1.3, 4.0] {
            let a = m.accelerations(t, &q, &qd).unwrap();
            let b = at.accelerations(t, &q, &qd).unwrap();
            assert!((a - b).amax() <= 1e-12 * a.amax().max(1.0), "{a} vs {b}");
        }
    }
}
