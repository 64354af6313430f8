//! The paper's pile-press energies typed in directly, for the closed-form test and the bench:
//! the generic AD path with T from the positions (`PaperEnergies`) or from the speeds typed out
//! by hand (`PaperVelocities`), and the structured path (`PaperKinematics`).
#![allow(dead_code)]

use super::closed_form::Params;
use lagrangian::kinematics::{self, Kinematics};
use lagrangian::{DualScalar, EquationsOfMotion, Lagrangian};
use nalgebra::SVector;

/// The paper's energies typed in directly: T eq. (15) with the speeds of the positions
/// eqs. (2)–(10) (X0 = 0, α = 0, H = 0: constants that do not enter the equations), Φ eq. (17),
/// U eq. (19).
pub struct PaperEnergies(pub Params);

impl Lagrangian<6> for PaperEnergies {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        let p = &self.0;
        // Velocities of eqs. (2)–(10) by differentiating along (1, q̇) with a nested dual.
        use lagrangian::num_dual::{Dual, DualNum};
        let qs = SVector::<Dual<D>, 6>::from_fn(|i, _| Dual::new(q[i], qd[i]));
        let _ = t;
        let psi = qs[5];
        let f = -qs[1] + p.f_q;
        let radial = qs[2].sin() * qs[3].cos() * f + p.l;
        let x2 = psi.cos() * p.l2;
        let y2 = psi.sin() * p.l2;
        let x3 = -psi.cos() * p.l3;
        let y3 = -psi.sin() * p.l3;
        let x4 = radial * psi.cos() - f * qs[3].sin() * psi.sin();
        let y4 = radial * psi.sin() + f * qs[3].sin() * psi.cos();
        let z4 = -f * qs[2].cos() * qs[3].cos();
        let v2 = x2.eps * x2.eps + y2.eps * y2.eps;
        let v3 = x3.eps * x3.eps + y3.eps * y3.eps;
        let v4 = x4.eps * x4.eps + y4.eps * y4.eps + z4.eps * z4.eps;
        (qd[0] * qd[0] * p.theta1
            + v2 * p.m2
            + v3 * p.m3
            + v4 * p.m4
            + qd[4] * qd[4] * p.theta5
            + qd[5] * qd[5] * p.theta21)
            * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 6>) -> D {
        let p = &self.0;
        let f = -q[1] + p.f_q;
        elastic_energy(p, q) - f * q[2].cos() * q[3].cos() * (p.m4 * p.g)
    }
    fn dissipation<D: DualScalar>(&self, _t: D, _q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        let p = &self.0;
        let slip = qd[0] * p.r - qd[1];
        slip * slip * (0.5 * p.a * p.a * p.k)
    }
}

/// The paper's energies as a user of the generic path types them: T eq. (15) with the speeds of
/// the positions eqs. (2)–(10) differentiated by hand (ẋ₄ = … in terms of q, q̇ and the sines
/// and cosines of q), no nested dual; Φ and U as [`PaperEnergies`].
pub struct PaperVelocities(pub Params);

impl Lagrangian<6> for PaperVelocities {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        let p = &self.0;
        let (s3, c3) = (q[2].sin(), q[2].cos());
        let (s4, c4) = (q[3].sin(), q[3].cos());
        let (s6, c6) = (q[5].sin(), q[5].cos());
        let f = -q[1] + p.f_q;
        // ḟ = −q̇₂; the radial distance of the pile, r = l + f sin q₃ cos q₄, and its rate.
        let fd = -qd[1];
        let r = s3 * c4 * f + p.l;
        let rd = c3 * c4 * f * qd[2] - s3 * s4 * f * qd[3] + s3 * c4 * fd;
        // The tangential offset f sin q₄ and its rate.
        let w = f * s4;
        let wd = fd * s4 + f * c4 * qd[3];
        // Eqs. (2)–(10): x₂ = l₂ cos q₆, y₂ = l₂ sin q₆, x₃ = −l₃ cos q₆, y₃ = −l₃ sin q₆,
        // x₄ = r cos q₆ − w sin q₆, y₄ = r sin q₆ + w cos q₆, z₄ = −f cos q₃ cos q₄.
        let x2d = -s6 * qd[5] * p.l2;
        let y2d = c6 * qd[5] * p.l2;
        let x3d = s6 * qd[5] * p.l3;
        let y3d = -c6 * qd[5] * p.l3;
        let x4d = rd * c6 - r * s6 * qd[5] - wd * s6 - w * c6 * qd[5];
        let y4d = rd * s6 + r * c6 * qd[5] + wd * c6 - w * s6 * qd[5];
        let z4d = -fd * c3 * c4 + f * s3 * c4 * qd[2] + f * c3 * s4 * qd[3];
        (qd[0] * qd[0] * p.theta1
            + (x2d * x2d + y2d * y2d) * p.m2
            + (x3d * x3d + y3d * y3d) * p.m3
            + (x4d * x4d + y4d * y4d + z4d * z4d) * p.m4
            + qd[4] * qd[4] * p.theta5
            + qd[5] * qd[5] * p.theta21)
            * 0.5
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 6>) -> D {
        PaperEnergies(self.0).potential_energy(t, q)
    }
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        PaperEnergies(self.0).dissipation(t, q, qd)
    }
}

/// The rope falls and the slewing drive twist of U eq. (19), without the pile's weight.
fn elastic_energy<D: DualScalar>(p: &Params, q: &SVector<D, 6>) -> D {
    let dl = (q[0] * p.r - q[1]) * p.a + p.m4 * p.g / (p.a * p.s1);
    let dphi = q[4] - q[5] * p.i2;
    dl * dl * (0.5 * p.s1) + dphi * dphi * (0.5 * p.s2)
}

/// The same machine through `kinematics`: the positions eqs. (2)–(10) and the three rotors as
/// ten kinetic coordinates (Z2 and Z3 are constant).
pub struct PaperKinematics(pub Params);

impl Kinematics<6, 10> for PaperKinematics {
    fn weights(&self) -> SVector<f64, 10> {
        let p = &self.0;
        SVector::from([
            p.m2, p.m2, p.m3, p.m3, p.m4, p.m4, p.m4, p.theta1, p.theta5, p.theta21,
        ])
    }
    fn coordinates<D: DualScalar>(&self, _t: D, q: &SVector<D, 6>) -> SVector<D, 10> {
        let p = &self.0;
        // sin_cos: one evaluation of both, as a hand-written model would share them.
        let (s6, c6) = q[5].sin_cos();
        let (s3, c3) = q[2].sin_cos();
        let (s4, c4) = q[3].sin_cos();
        let f = -q[1] + p.f_q;
        let radial = s3 * c4 * f + p.l;
        let tangential = f * s4;
        SVector::from([
            c6 * p.l2,
            s6 * p.l2,
            -c6 * p.l3,
            -s6 * p.l3,
            radial * c6 - tangential * s6,
            radial * s6 + tangential * c6,
            -f * c3 * c4,
            q[0],
            q[4],
            q[5],
        ])
    }
    /// U eq. (19) with the pile's height −f cos q₃ cos q₄ from `y`, as a hand-written model
    /// shares it between the kinetic and the potential terms.
    fn potential_energy_from_coordinates<D: DualScalar>(
        &self,
        _t: D,
        q: &SVector<D, 6>,
        y: &SVector<D, 10>,
    ) -> Option<D> {
        Some(elastic_energy(&self.0, q) + y[6] * (self.0.m4 * self.0.g))
    }
}

impl Lagrangian<6> for PaperKinematics {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        kinematics::kinetic_energy(self, t, q, qd)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 6>) -> D {
        PaperEnergies(self.0).potential_energy(t, q)
    }
    fn dissipation<D: DualScalar>(&self, t: D, q: &SVector<D, 6>, qd: &SVector<D, 6>) -> D {
        PaperEnergies(self.0).dissipation(t, q, qd)
    }
    fn equations_of_motion<S: DualScalar>(
        &self,
        t: S,
        q: &SVector<S, 6>,
        qd: &SVector<S, 6>,
    ) -> EquationsOfMotion<6, S> {
        kinematics::equations_of_motion(self, t, q, qd)
    }
}
