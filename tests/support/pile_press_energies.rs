//! The paper's pile-press energies typed in directly, for the closed-form test and the bench:
//! the generic AD path (`PaperEnergies`) and the structured path (`PaperKinematics`).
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
