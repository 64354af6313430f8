//! Constrained models for the tests of `lagrangian::constraints`, each with the independent
//! form it is checked against (minimal coordinates, a closed form).
#![allow(dead_code)]

use lagrangian::constraints::HolonomicConstraints;
use lagrangian::{DualScalar, Lagrangian};
use nalgebra::{vector, SVector};

/// A point mass on a massless rod of length `l` from the origin, in Cartesian `(x, y)`, y up.
/// Constraint `φ = (x² + y² − l²)/2`.
pub struct CartesianPendulum {
    pub m: f64,
    pub l: f64,
    pub g: f64,
}

impl Lagrangian<2> for CartesianPendulum {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>, v: &SVector<D, 2>) -> D {
        (v[0] * v[0] + v[1] * v[1]) * (0.5 * self.m)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
        q[1] * (self.m * self.g)
    }
}

impl HolonomicConstraints<2, 1> for CartesianPendulum {
    fn constraints<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> SVector<D, 1> {
        vector![(q[0] * q[0] + q[1] * q[1] - self.l * self.l) * 0.5]
    }
    fn constraint_scale(&self) -> f64 {
        self.l * self.l
    }
}

/// The same pendulum with its one constraint declared twice: redundant.
pub struct RedundantPendulum(pub CartesianPendulum);

impl Lagrangian<2> for RedundantPendulum {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 2>, v: &SVector<D, 2>) -> D {
        self.0.kinetic_energy(t, q, v)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 2>) -> D {
        self.0.potential_energy(t, q)
    }
}

impl HolonomicConstraints<2, 2> for RedundantPendulum {
    fn constraints<D: DualScalar>(&self, t: D, q: &SVector<D, 2>) -> SVector<D, 2> {
        let c = self.0.constraints(t, q)[0];
        vector![c, c * 2.0]
    }
}

/// Two point masses on massless rods, `q = (x1, y1, x2, y2)`, y up, two distance constraints.
pub struct CartesianDoublePendulum {
    pub m1: f64,
    pub m2: f64,
    pub l1: f64,
    pub l2: f64,
    pub g: f64,
}

impl Lagrangian<4> for CartesianDoublePendulum {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 4>, v: &SVector<D, 4>) -> D {
        (v[0] * v[0] + v[1] * v[1]) * (0.5 * self.m1)
            + (v[2] * v[2] + v[3] * v[3]) * (0.5 * self.m2)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 4>) -> D {
        (q[1] * self.m1 + q[3] * self.m2) * self.g
    }
}

impl HolonomicConstraints<4, 2> for CartesianDoublePendulum {
    fn constraints<D: DualScalar>(&self, _t: D, q: &SVector<D, 4>) -> SVector<D, 2> {
        let (dx, dy) = (q[2] - q[0], q[3] - q[1]);
        vector![
            (q[0] * q[0] + q[1] * q[1] - self.l1 * self.l1) * 0.5,
            (dx * dx + dy * dy - self.l2 * self.l2) * 0.5
        ]
    }
    fn constraint_scale(&self) -> f64 {
        (self.l1 + self.l2).powi(2)
    }
}

/// The double pendulum in its minimal coordinates, the angles from the downward vertical.
pub struct DoublePendulum {
    pub m1: f64,
    pub m2: f64,
    pub l1: f64,
    pub l2: f64,
    pub g: f64,
}

impl Lagrangian<2> for DoublePendulum {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>, qd: &SVector<D, 2>) -> D {
        let v1sq = qd[0] * qd[0] * (self.l1 * self.l1);
        let v2sq = v1sq
            + qd[1] * qd[1] * (self.l2 * self.l2)
            + qd[0] * qd[1] * (q[0] - q[1]).cos() * (2.0 * self.l1 * self.l2);
        v1sq * (0.5 * self.m1) + v2sq * (0.5 * self.m2)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> D {
        -(q[0].cos() * ((self.m1 + self.m2) * self.l1) + q[1].cos() * (self.m2 * self.l2)) * self.g
    }
}

/// A slider–crank: crank of length `r` (inertia `j` about its fixed pivot, torque `torque`),
/// massless connecting rod of length `l` from the crank pin to a slider of mass `m` on the x
/// axis (force `force` along x). `q = (θ, x)`, constraint `φ = ((x − r cos θ)² + (r sin θ)² −
/// l²)/2`.
pub struct SliderCrank {
    pub r: f64,
    pub l: f64,
    pub j: f64,
    pub m: f64,
    pub torque: f64,
    pub force: f64,
}

impl Lagrangian<2> for SliderCrank {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>, v: &SVector<D, 2>) -> D {
        v[0] * v[0] * (0.5 * self.j) + v[1] * v[1] * (0.5 * self.m)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 2>) -> D {
        D::zero()
    }
    fn generalized_forces<D: DualScalar>(
        &self,
        _t: D,
        _q: &SVector<D, 2>,
        _v: &SVector<D, 2>,
    ) -> SVector<D, 2> {
        vector![D::from(self.torque), D::from(self.force)]
    }
}

impl HolonomicConstraints<2, 1> for SliderCrank {
    fn constraints<D: DualScalar>(&self, _t: D, q: &SVector<D, 2>) -> SVector<D, 1> {
        let dx = q[1] - q[0].cos() * self.r;
        let dy = q[0].sin() * self.r;
        vector![(dx * dx + dy * dy - self.l * self.l) * 0.5]
    }
    fn constraint_scale(&self) -> f64 {
        self.l * self.l
    }
}

impl SliderCrank {
    /// The slider position `x = f(θ)` and its first two derivatives, in closed form.
    pub fn kinematics(&self, th: f64) -> (f64, f64, f64) {
        let (s, c) = th.sin_cos();
        let r = self.r;
        let w = (self.l * self.l - r * r * s * s).sqrt();
        let f = r * c + w;
        let f1 = -r * s - r * r * s * c / w;
        let f2 = -r * c - r * r * (c * c - s * s) / w - r.powi(4) * s * s * c * c / w.powi(3);
        (f, f1, f2)
    }
}

/// A four-bar linkage of uniform bars: ground `d` from O2 = (0, 0) to O4 = (d, 0), crank `r2`
/// (angle θ2 at O2), coupler `r3` (θ3), rocker `r4` (θ4 at O4), all angles from the x axis,
/// gravity along −y. `q = (θ2, θ3, θ4)`, loop closure
/// `φ = r2 e(θ2) + r3 e(θ3) − d e_x − r4 e(θ4)` (two components, m).
pub struct FourBar {
    pub d: f64,
    pub r2: f64,
    pub r3: f64,
    pub r4: f64,
    pub m2: f64,
    pub m3: f64,
    pub m4: f64,
    pub g: f64,
}

impl FourBar {
    /// A Grashof crank–rocker: s + l = 1 + 4 ≤ p + q = 3.5 + 3, the shortest bar the crank.
    pub fn grashof() -> Self {
        FourBar {
            d: 4.0,
            r2: 1.0,
            r3: 3.5,
            r4: 3.0,
            m2: 1.0,
            m3: 3.5,
            m4: 3.0,
            g: 9.81,
        }
    }

    /// Freudenstein's equation `K1 cos θ4 − K2 cos θ2 + K3 − cos(θ2 − θ4)`, zero on the loop.
    pub fn freudenstein(&self, th2: f64, th4: f64) -> f64 {
        let k1 = self.d / self.r2;
        let k2 = self.d / self.r4;
        let k3 = (self.r2.powi(2) - self.r3.powi(2) + self.r4.powi(2) + self.d.powi(2))
            / (2.0 * self.r2 * self.r4);
        k1 * th4.cos() - k2 * th2.cos() + k3 - (th2 - th4).cos()
    }

    /// θ4 from Freudenstein's equation on the open branch (B above the ground line for the
    /// crank at θ2), and θ3 from the coupler's direction.
    pub fn position(&self, th2: f64) -> (f64, f64) {
        let k1 = self.d / self.r2;
        let k2 = self.d / self.r4;
        let k3 = (self.r2.powi(2) - self.r3.powi(2) + self.r4.powi(2) + self.d.powi(2))
            / (2.0 * self.r2 * self.r4);
        let (s2, c2) = th2.sin_cos();
        // (K1 − c2) cos θ4 − s2 sin θ4 = −(K3 − K2 c2)
        let (p, qs, r) = (k1 - c2, -s2, k3 - k2 * c2);
        let th4 = qs.atan2(p) + (-r / p.hypot(qs)).acos();
        let bx = self.d + self.r4 * th4.cos() - self.r2 * c2;
        let by = self.r4 * th4.sin() - self.r2 * s2;
        (by.atan2(bx), th4)
    }
}

impl Lagrangian<3> for FourBar {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 3>, v: &SVector<D, 3>) -> D {
        let (s2, c2) = (q[0].sin(), q[0].cos());
        let (s3, c3) = (q[1].sin(), q[1].cos());
        let vx = -(s2 * v[0]) * self.r2 - s3 * v[1] * (0.5 * self.r3);
        let vy = c2 * v[0] * self.r2 + c3 * v[1] * (0.5 * self.r3);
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

/// A bead of mass `m` on a hoop of radius `r` centred at the origin, the hoop's plane turning
/// about the vertical z axis at the prescribed rate `omega`; Cartesian `q = (x, y, z)`, gravity
/// along −z. Constraints: `(x² + y² + z² − r²)/2` (the hoop's sphere) and
/// `−x sin Ωt + y cos Ωt` (its plane): rheonomic.
pub struct Hoop {
    pub m: f64,
    pub r: f64,
    pub omega: f64,
    pub g: f64,
}

impl Lagrangian<3> for Hoop {
    fn kinetic_energy<D: DualScalar>(&self, _t: D, _q: &SVector<D, 3>, v: &SVector<D, 3>) -> D {
        (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) * (0.5 * self.m)
    }
    fn potential_energy<D: DualScalar>(&self, _t: D, q: &SVector<D, 3>) -> D {
        q[2] * (self.m * self.g)
    }
}

impl HolonomicConstraints<3, 2> for Hoop {
    fn constraints<D: DualScalar>(&self, t: D, q: &SVector<D, 3>) -> SVector<D, 2> {
        let wt = t * self.omega;
        vector![
            (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] - self.r * self.r) * 0.5,
            -(q[0] * wt.sin()) + q[1] * wt.cos()
        ]
    }
    fn constraint_scale(&self) -> f64 {
        self.r * self.r
    }
}

impl Hoop {
    /// The bead's `(q, q̇)` at hoop angle `θ` from the bottom, rate `θ̇`, time `t`.
    pub fn state(&self, t: f64, th: f64, thd: f64) -> (SVector<f64, 3>, SVector<f64, 3>) {
        let (s, c) = th.sin_cos();
        let (sw, cw) = (self.omega * t).sin_cos();
        let r = self.r;
        let q = vector![r * s * cw, r * s * sw, -r * c];
        let qd = vector![
            r * (c * thd * cw - s * self.omega * sw),
            r * (c * thd * sw + s * self.omega * cw),
            r * s * thd
        ];
        (q, qd)
    }

    /// The closed form `θ̈ = sin θ (Ω² cos θ − g/r)`.
    pub fn theta_dd(&self, th: f64) -> f64 {
        th.sin() * (self.omega * self.omega * th.cos() - self.g / self.r)
    }

    /// The hoop angle from a state: `θ = atan2(ρ, −z)` with ρ the signed distance from the
    /// axis along the hoop's plane.
    pub fn theta(&self, t: f64, q: &SVector<f64, 3>) -> f64 {
        let (sw, cw) = (self.omega * t).sin_cos();
        (q[0] * cw + q[1] * sw).atan2(-q[2])
    }
}

/// The four-bar in its one minimal coordinate, the crank angle θ2: θ3 and θ4 from
/// Freudenstein's closed-form position ([`FourBar::position`]'s formulas, generic over the
/// scalar), their rates from a nested dual over θ2, and the same `T` and `U` as [`FourBar`]'s.
pub struct MinimalFourBar(pub FourBar);

impl MinimalFourBar {
    fn coordinates<D: DualScalar>(&self, th2: D) -> (D, D) {
        let fb = &self.0;
        let k1 = fb.d / fb.r2;
        let k2 = fb.d / fb.r4;
        let k3 =
            (fb.r2.powi(2) - fb.r3.powi(2) + fb.r4.powi(2) + fb.d.powi(2)) / (2.0 * fb.r2 * fb.r4);
        let (s2, c2) = (th2.sin(), th2.cos());
        let p = -c2 + k1;
        let qs = -s2;
        let r = -(c2 * k2) + k3;
        let th4 = lagrangian::functions::atan2(qs, p) + (-r / (p * p + qs * qs).sqrt()).acos();
        let bx = th4.cos() * fb.r4 - c2 * fb.r2 + fb.d;
        let by = th4.sin() * fb.r4 - s2 * fb.r2;
        (lagrangian::functions::atan2(by, bx), th4)
    }

    /// `q = (θ2, θ3, θ4)` and `q̇` from `(θ2, θ̇2)`.
    pub fn lift<D: DualScalar>(&self, th2: D, w2: D) -> (SVector<D, 3>, SVector<D, 3>) {
        let seeded = lagrangian::num_dual::Dual::new(th2, D::one());
        let (th3, th4) = self.coordinates(seeded);
        (
            vector![th2, th3.re, th4.re],
            vector![w2, th3.eps * w2, th4.eps * w2],
        )
    }
}

impl Lagrangian<1> for MinimalFourBar {
    fn kinetic_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 1>, v: &SVector<D, 1>) -> D {
        let (qf, vf) = self.lift(q[0], v[0]);
        self.0.kinetic_energy(t, &qf, &vf)
    }
    fn potential_energy<D: DualScalar>(&self, t: D, q: &SVector<D, 1>) -> D {
        let (qf, _) = self.lift(q[0], D::zero());
        self.0.potential_energy(t, &qf)
    }
}
