//! Parameters of the pile-press crane: the paper's Appendix (ZYJ860B) and the values it does not
//! give, each documented with its source or calibration.

use crate::error::{largest, require_finite, require_non_negative, require_positive, Short};
use crate::Error;

/// Every parameter of the [`PilePress`](super::PilePress) model.
///
/// Fields are public so that a study can change any subset; [`validate`](Self::validate) (called
/// by every constructor that uses them) refuses a value outside its physical range and names it.
/// The defaults are [`zyj860b`](Self::zyj860b). Names follow the paper; where the paper uses one
/// letter for two things (`a` is the number of rope falls in eqs. (17)–(20) *and* a footstep
/// spacing in eqs. (25)–(29)) the fields have distinct names.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(deny_unknown_fields, default))]
pub struct PilePressParams {
    // ---- Appendix of the paper (ZYJ860B) ----
    /// θ₁: moment of inertia of the hoist motor and drum, on the motor shaft \[kg·m²\] (Appendix).
    pub theta1: f64,
    /// θ₅: moment of inertia of the slewing motor \[kg·m²\] (Appendix).
    pub theta5: f64,
    /// θ₂₁: moment of inertia of the slewing crane about its axis, besides m₂, m₃, m₄ \[kg·m²\]
    /// (Appendix).
    pub theta21: f64,
    /// i₁: hoist gear ratio \[–\] (Appendix). It appears in no equation of the paper (the hoist
    /// transmission enters only through `R`); kept for completeness.
    pub i1: f64,
    /// i₂: slewing gear ratio, motor angle per crane angle \[–\] (Appendix, eq. (22)).
    pub i2: f64,
    /// g: gravitational acceleration \[m/s²\] (Appendix).
    pub g: f64,
    /// a: number of rope falls (parts of line) of the hoist tackle \[–\] (Appendix, eqs. (17)–(20)).
    pub falls: f64,
    /// R: rope wound per hoist-motor radian, per fall \[m/rad\] (Appendix, eqs. (17), (20)).
    pub r: f64,
    /// m₂: boom mass, a point at radius L₂ \[kg\] (Appendix, eqs. (2)–(4)).
    pub m2: f64,
    /// m₃: counterweight mass, a point at radius L₃ \[kg\] (Appendix, eqs. (5)–(7)).
    pub m3: f64,
    /// m₄: pile mass \[kg\] (Appendix, eqs. (8)–(10)).
    pub m4: f64,
    /// S₁: stiffness of one rope fall \[N/m\] (Appendix, eqs. (18)–(20)).
    pub s1: f64,
    /// S₂: torsional stiffness of the slewing drive, on the motor side \[N·m/rad\] (Appendix,
    /// eqs. (18), (22)).
    pub s2: f64,
    /// K: damping coefficient of one rope fall \[N·s/m\] (Appendix, eq. (17)).
    pub k: f64,
    /// How S₁ and K enter the hoist rope: as printed in eqs. (17)–(20) (the hook stiffness
    /// a²S₁ and damping a²K, the default) or as the hook's own (S₁, K), the alternative reading
    /// that the paper's start time scale points to (see [`HookStiffness`]).
    pub hook_stiffness: HookStiffness,
    /// f_Q: rope length from the boom tip to the pile at `q₂ = 0` \[m\] (Appendix, eq. (21)).
    pub f_q: f64,
    /// L: boom radius, slewing axis to boom tip B \[m\] (Appendix, eqs. (8)–(9)).
    pub l: f64,
    /// L₂: radius of the boom's mass point \[m\] (Appendix, eqs. (2)–(3)).
    pub l2: f64,
    /// L₃: radius of the counterweight's mass point \[m\] (Appendix, eqs. (5)–(6)).
    pub l3: f64,
    /// α: initial slewing angle of the boom from the X axis \[rad\] (Appendix: 0°).
    pub alpha: f64,

    // ---- Geometry the paper does not give (no effect on the dynamics) ----
    /// X₀: x coordinate of the slewing axis \[m\] (eqs. (2), (5), (8); not given). Only shifts
    /// the drawing.
    pub x0: f64,
    /// H: height of the boom tip B above the footstep plane \[m\] (eq. (10); not given). Adds a
    /// constant to U; used only for drawing and as the lever arm of the horizontal pile force
    /// in the d'Alembert footstep forces (beyond the paper).
    pub h: f64,
    /// H₂: height of the boom's mass point \[m\] (eq. (4); not given; drawing only).
    pub h2: f64,
    /// H₃: height of the counterweight's mass point \[m\] (eq. (7); not given; drawing only).
    pub h3: f64,

    // ---- Slewing-bearing friction M_cq = −(G_d + G_o)·ϖ·sign(q̇₆) (Appendix) ----
    /// G_d: weight carried by the slewing bearing from the crane (boom and counterweight) \[N\]
    /// (not given; taken as (m₂ + m₃)·g).
    pub g_d: f64,
    /// G_o: weight carried by the slewing bearing from the pile \[N\] (not given; m₄·g).
    pub g_o: f64,
    /// ϖ: friction lever of the slewing bearing, friction coefficient × mean raceway radius \[m\]
    /// (not given; 0.005 · 0.5 m: a rolling slewing ring, μ ≈ 0.005, radius ≈ 0.5 m… see
    /// [`docs/models/pile-press.md`]).
    ///
    /// [`docs/models/pile-press.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/models/pile-press.md
    pub varpi: f64,
    /// Regularisation speed of `sign(q̇₆)` in M_cq: `sign(x) ≈ tanh(x/ε)` \[rad/s\].
    pub friction_slip_speed: f64,

    // ---- Hydraulic drives and brakes (not given; calibrated, see docs) ----
    /// Droop c₁ of the hoist motor's characteristic M = M_r·tanh(c·(ω_ref − ω)/M_r) \[N·m·s/rad\].
    pub hoist_droop: f64,
    /// Relief-valve torque M_r of the hoist motor \[N·m\] (calibrated to k = 1.19 at the start).
    pub hoist_relief_torque: f64,
    /// Sliding torque of the hoist brake on the motor shaft \[N·m\].
    pub hoist_brake_torque: f64,
    /// Regularisation speed of the hoist brake \[rad/s\].
    pub hoist_brake_slip_speed: f64,
    /// Engagement time of the hoist brake \[s\].
    pub hoist_brake_ramp: f64,
    /// Droop c₅ of the slewing motor \[N·m·s/rad\] (calibrated to the 57.3 rad/s peak).
    pub slew_droop: f64,
    /// Relief-valve torque of the slewing motor \[N·m\].
    pub slew_relief_torque: f64,
    /// Sliding torque of the slewing brake on the motor shaft \[N·m\]: chosen to hold the slewing
    /// motor's relief torque (300 N·m) with margin, not fitted; the rope force's excess after the
    /// brake saturates in it (125 N at 400 N·m, 135 N at 800 N·m; `examples/pile_press_brake.rs`).
    pub slew_brake_torque: f64,
    /// Regularisation speed of the slewing brake \[rad/s\] (0.5 rad/s, 1 % of the running speed:
    /// k after the brake converges as it shrinks, and 0.5 is within 0.001 of the limit).
    pub slew_brake_slip_speed: f64,
    /// Engagement time of the slewing brake \[s\].
    pub slew_brake_ramp: f64,

    // ---- Footstep forces, eqs. (25)–(29) (not given; least-squares fit to Table 1) ----
    /// G_m: weight of the machine without crane, counterweight and pile \[N\] (eq. (26)).
    pub g_m: f64,
    /// L_h: distance from the machine's centre to the slewing axis, along X \[m\] (eq. (28)).
    pub l_h: f64,
    /// Footstep spacing along X — the paper's `a` of eqs. (25), (29), renamed because `a` is also
    /// the number of rope falls \[m\].
    pub footstep_spacing_x: f64,
    /// Footstep spacing along Y — the paper's `b` of eqs. (25), (29) \[m\].
    pub footstep_spacing_y: f64,
}

/// How the rope stiffness S₁ and damping K of the Appendix enter the hoist (issue 19 item 7).
///
/// As printed, eqs. (17)–(20) give the hook (the pile on `a` falls) the stiffness `a²S₁`
/// = 39.3 MN/m and the damping `a²K`: a rope mode at 14 Hz, damped in ≈ 0.1 s. The paper's
/// start (the force rising for ≈ 0.5 s, ≈ 5 s of ringing, the pile speed peaking at 0.279 m/s)
/// fits a rope mode near 2.4 Hz, `√(S₁/m₄)`, which is what the same numbers give when S₁ and K
/// are the hook's. Both keep the static rope-fall force `m₄g/a` and the holding torque `m₄gR`;
/// the model's numbers for each are in `docs/models/pile-press.md` ("The rope's time scale").
///
/// ```
/// use lagrangian::models::pile_press::{HookStiffness, PilePressParams};
/// let mut p = PilePressParams::zyj860b();
/// assert_eq!(p.hook_stiffness, HookStiffness::Printed);
/// assert_eq!(p.hook_factor(), 6.0);
/// p.hook_stiffness = HookStiffness::S1AtHook;
/// assert_eq!(p.hook_factor(), 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
pub enum HookStiffness {
    /// Eqs. (17)–(20) as printed: `Δl = m₄g/(aS₁) + a(Rq₁ − q₂)`, `Φ = ½a²K(Rq̇₁ − q̇₂)²`;
    /// hook stiffness `a²S₁` (`"a2_s1"` in a parameter file). The default.
    #[default]
    #[cfg_attr(feature = "io", serde(rename = "a2_s1"))]
    Printed,
    /// S₁ and K read as the hook's: `Δl = m₄g/S₁ + (Rq₁ − q₂)`, `Φ = ½K(Rq̇₁ − q̇₂)²`; hook
    /// stiffness `S₁` (`"s1"` in a parameter file).
    #[cfg_attr(feature = "io", serde(rename = "s1"))]
    S1AtHook,
}

impl Default for PilePressParams {
    fn default() -> Self {
        Self::zyj860b()
    }
}

impl PilePressParams {
    /// The stiff variant of [`zyj860b`](Self::zyj860b) (issue 13): the slewing brake
    /// regularised at [`STIFF_SLIP_SPEED`] = 0.01 rad/s instead of 0.5 rad/s, closer to a dry
    /// brake that holds. The bearing friction's regularisation (`friction_slip_speed`,
    /// 1e-3 rad/s) is already below 0.01 and stays. Once the brake holds the slewing motor, its
    /// torque `−M_b·tanh(ω/ε)` acts as a viscous damper `M_b/ε = 4e4 N·m·s/rad` on a shaft of
    /// inertia θ₅ = 0.11 kg·m² (and what it drives): an eigenvalue of order −3e5 /s, which
    /// holds an explicit method to steps of ~1e-5 s once the brake engages (Dopri5 needs ~1.6
    /// million steps for the 45-s scenario, `Rodas4` ~5000: [`docs/integrators.md`]).
    ///
    /// ```
    /// use lagrangian::models::pile_press::{PilePressParams, STIFF_SLIP_SPEED};
    /// let p = PilePressParams::zyj860b_stiff();
    /// assert_eq!(p.slew_brake_slip_speed, STIFF_SLIP_SPEED);
    /// assert_eq!(p.theta1, PilePressParams::zyj860b().theta1);
    /// ```
    ///
    /// [`docs/integrators.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/integrators.md
    pub fn zyj860b_stiff() -> Self {
        Self {
            slew_brake_slip_speed: STIFF_SLIP_SPEED,
            ..Self::zyj860b()
        }
    }

    /// The ZYJ860B machine of the paper's Appendix, completed with the documented values the paper
    /// does not give (see the field docs and [`docs/models/pile-press.md`]).
    ///
    /// [`docs/models/pile-press.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/models/pile-press.md
    pub fn zyj860b() -> Self {
        let g = 9.81;
        Self {
            theta1: 0.051,
            theta5: 0.11,
            theta21: 8.0,
            i1: 6.54,
            i2: 500.0,
            g,
            falls: 6.0,
            r: 0.00176,
            m2: 5000.0,
            m3: 5510.0,
            m4: 4800.0,
            s1: 1_090_581.0,
            s2: 50.0,
            k: 2400.0,
            hook_stiffness: HookStiffness::Printed,
            f_q: 12.0,
            l: 6.0,
            l2: 2.8,
            l3: 2.0,
            alpha: 0.0,
            x0: 0.0,
            h: 16.0,
            h2: 4.0,
            h3: 2.0,
            g_d: (5000.0 + 5510.0) * g,
            g_o: 4800.0 * g,
            varpi: 0.0025,
            friction_slip_speed: 1e-3,
            hoist_droop: HOIST_DROOP,
            hoist_relief_torque: HOIST_RELIEF_TORQUE,
            hoist_brake_torque: 200.0,
            hoist_brake_slip_speed: 5.0,
            hoist_brake_ramp: 0.2,
            slew_droop: SLEW_DROOP,
            slew_relief_torque: SLEW_RELIEF_TORQUE,
            slew_brake_torque: SLEW_BRAKE_TORQUE,
            slew_brake_slip_speed: SLEW_BRAKE_SLIP_SPEED,
            slew_brake_ramp: 0.2,
            g_m: G_M,
            l_h: L_H,
            footstep_spacing_x: SPACING_X,
            footstep_spacing_y: SPACING_Y,
        }
    }

    /// Checks every parameter and names the first one out of its range.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] with the field's name, its value and the valid range.
    pub fn validate(&self) -> Result<(), Error> {
        let positive = [
            ("theta1", self.theta1, "kg·m²"),
            ("theta5", self.theta5, "kg·m²"),
            ("theta21", self.theta21, "kg·m²"),
            ("i1", self.i1, ""),
            ("i2", self.i2, ""),
            ("g", self.g, "m/s²"),
            ("falls", self.falls, ""),
            ("r", self.r, "m/rad"),
            ("m2", self.m2, "kg"),
            ("m3", self.m3, "kg"),
            ("m4", self.m4, "kg"),
            ("s1", self.s1, "N/m"),
            ("s2", self.s2, "N·m/rad"),
            ("f_q", self.f_q, "m"),
            ("l", self.l, "m"),
            ("friction_slip_speed", self.friction_slip_speed, "rad/s"),
            ("hoist_droop", self.hoist_droop, "N·m·s/rad"),
            ("hoist_relief_torque", self.hoist_relief_torque, "N·m"),
            (
                "hoist_brake_slip_speed",
                self.hoist_brake_slip_speed,
                "rad/s",
            ),
            ("slew_droop", self.slew_droop, "N·m·s/rad"),
            ("slew_relief_torque", self.slew_relief_torque, "N·m"),
            ("slew_brake_slip_speed", self.slew_brake_slip_speed, "rad/s"),
            ("footstep_spacing_x", self.footstep_spacing_x, "m"),
            ("footstep_spacing_y", self.footstep_spacing_y, "m"),
        ];
        for (name, v, unit) in positive {
            require_positive(name, v, unit)?;
        }
        let non_negative = [
            ("k", self.k, "N·s/m"),
            ("l2", self.l2, "m"),
            ("l3", self.l3, "m"),
            ("g_d", self.g_d, "N"),
            ("g_o", self.g_o, "N"),
            ("varpi", self.varpi, "m"),
            ("hoist_brake_torque", self.hoist_brake_torque, "N·m"),
            ("hoist_brake_ramp", self.hoist_brake_ramp, "s"),
            ("slew_brake_torque", self.slew_brake_torque, "N·m"),
            ("slew_brake_ramp", self.slew_brake_ramp, "s"),
            ("g_m", self.g_m, "N"),
        ];
        for (name, v, unit) in non_negative {
            require_non_negative(name, v, unit)?;
        }
        let finite = [
            ("alpha", self.alpha, "rad"),
            ("x0", self.x0, "m"),
            ("h", self.h, "m"),
            ("h2", self.h2, "m"),
            ("h3", self.h3, "m"),
            ("l_h", self.l_h, "m"),
        ];
        for (name, v, unit) in finite {
            require_finite(name, v, unit)?;
        }
        // The hoist must be able to hold the pile: the holding torque m₄·g·R below the relief
        // torque, else no speed can be held (the relief valve opens).
        // Products of valid values can overflow: then the value to name is the factor the user
        // wrote too large, not the torque compared with the product.
        let hold = self.holding_torque();
        if !hold.is_finite() {
            let (name, value) = largest(&[("m4", self.m4), ("g", self.g), ("r", self.r)]);
            return Err(Error::invalid_parameter(
                name,
                value,
                "a value for which the holding torque m4·g·r is finite",
            ));
        }
        if hold >= self.hoist_relief_torque {
            return Err(Error::invalid_parameter(
                "hoist_relief_torque",
                self.hoist_relief_torque,
                format!("a torque > the holding torque m4·g·R = {} N·m", Short(hold)),
            ));
        }
        let friction = self.slewing_friction_torque() / self.i2;
        if !friction.is_finite() {
            let (name, value) = if self.slewing_friction_torque().is_finite() {
                ("i2", self.i2)
            } else {
                largest(&[("g_d", self.g_d), ("g_o", self.g_o), ("varpi", self.varpi)])
            };
            return Err(Error::invalid_parameter(
                name,
                value,
                "a value for which the slewing friction on the motor shaft (g_d + g_o)·varpi/i2 \
                 is finite",
            ));
        }
        if friction >= self.slew_relief_torque {
            return Err(Error::invalid_parameter(
                "slew_relief_torque",
                self.slew_relief_torque,
                format!(
                    "a torque > the slewing friction on the motor shaft {} N·m",
                    Short(friction)
                ),
            ));
        }
        Ok(())
    }

    /// The force in one rope fall at static equilibrium, `S₁·Δl = m₄·g/a` \[N\] (eq. (20) with
    /// `R·q₁ = q₂`).
    pub fn static_rope_fall_force(&self) -> f64 {
        self.m4 * self.g / self.falls
    }

    /// The factor `c` of the hoist rope, `Δl = m₄g/(c·S₁) + c·(Rq₁ − q₂)` and
    /// `Φ = ½c²K(Rq̇₁ − q̇₂)²`: the number of falls `a` as printed, 1 when S₁ and K are read as
    /// the hook's ([`HookStiffness`]). The hook stiffness is `c²·S₁`.
    pub fn hook_factor(&self) -> f64 {
        match self.hook_stiffness {
            HookStiffness::Printed => self.falls,
            HookStiffness::S1AtHook => 1.0,
        }
    }

    /// The torque that holds the pile on the hoist motor shaft, `∂U/∂q₁ = m₄·g·R` \[N·m\].
    pub fn holding_torque(&self) -> f64 {
        self.m4 * self.g * self.r
    }

    /// The sliding torque of the slewing-bearing friction, `(G_d + G_o)·ϖ` \[N·m\].
    pub fn slewing_friction_torque(&self) -> f64 {
        (self.g_d + self.g_o) * self.varpi
    }
}

// Calibrated values (see docs/models/pile-press.md, "Calibration", and
// `tests/pile_press.rs`, which re-derives the footstep fit and checks the scenario's targets).
const HOIST_DROOP: f64 = 5.0;
const HOIST_RELIEF_TORQUE: f64 = 164.0;
const SLEW_DROOP: f64 = 9.0;
const SLEW_RELIEF_TORQUE: f64 = 300.0;
const SLEW_BRAKE_TORQUE: f64 = 400.0;
// Small enough that k after the slewing brake has converged (ω_s = 5 → 1.010, 2 → 1.0135,
// 0.5 → 1.0160, 0.2 → 1.0165 rad/s; the calibration test prints the scan).
const SLEW_BRAKE_SLIP_SPEED: f64 = 0.5;

/// The slewing brake's regularisation speed of the stiff variant
/// ([`PilePressParams::zyj860b_stiff`]) \[rad/s\]: the value issue 13 names.
pub const STIFF_SLIP_SPEED: f64 = 0.01;
const G_M: f64 = 6_309_808.9;
const L_H: f64 = 4.731_857;
const SPACING_X: f64 = 2.011_366;
const SPACING_Y: f64 = 1.611_902;
