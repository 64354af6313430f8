//! Parameters of the boom lift and their JLG 660SJ defaults.
//!
//! Every value the paper (Doci, Bruqi & Qehaja 2016) does not print is an engineering estimate
//! documented here and in [`docs/models/boom-lift.md`], with its source or its calibration.
//!
//! [`docs/models/boom-lift.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/models/boom-lift.md

use crate::error::{largest, require_finite, require_non_negative, require_positive};
use crate::Error;

/// Where the machine stands on the ground.
///
/// Frame of the whole model: planar, `x` horizontal and positive towards the front wheels (the
/// side over which the boom is luffed), `y` vertically up, origin on the ground under the slewing
/// axis.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(deny_unknown_fields))]
pub struct Supports {
    /// `x` of the front wheels' ground contact \[m\].
    pub front_wheel_x: f64,
    /// `x` of the rear wheels' ground contact \[m\] (must be behind the front wheels).
    pub rear_wheel_x: f64,
    /// Rolling radius of the tyres \[m\]: height of the axle above the contact, where the wheel
    /// moment `T_z` is referred.
    pub wheel_radius: f64,
    /// Centre of the slewing bearing (turntable–chassis joint) `[x, y]` \[m\].
    pub slew_bearing: [f64; 2],
}

/// A body fixed to the ground (chassis, turntable, counterweight): mass and centre of mass.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(deny_unknown_fields))]
pub struct FixedMass {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass `[x, y]` \[m\].
    pub cg: [f64; 2],
}

/// The boom's base section, pivoted at R1 on the turntable (paper: L2, mass m4).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(deny_unknown_fields))]
pub struct BoomBase {
    /// The boom pivot R1 `[x, y]` \[m\].
    pub pivot: [f64; 2],
    /// Mass \[kg\].
    pub mass: f64,
    /// Length \[m\]; the inertia about the centre of mass is that of a slender beam, m·L²/12.
    pub length: f64,
    /// Distance of the centre of mass from R1 along the boom axis \[m\].
    pub cg_along: f64,
}

/// The telescoping section on the translational joint T2 with the spring–damper SD1 (paper:
/// B1, masses m6).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(deny_unknown_fields))]
pub struct Telescope {
    /// Mass \[kg\].
    pub mass: f64,
    /// Length \[m\] (inertia m·L²/12 about its centre of mass).
    pub length: f64,
    /// Distance from R1 to the tip pin R2 along the boom axis when SD1 is unstretched (u = 0),
    /// i.e. the boom length of the scenario \[m\].
    pub tip_at_rest: f64,
    /// Distance of the centre of mass behind the tip pin R2 \[m\].
    pub cg_behind_tip: f64,
    /// SD1 stiffness k [N/m] (paper: 60 kN/m).
    pub stiffness: f64,
    /// SD1 damping d [N·s/m] (paper: 2 kN·s/m, printed "2 kNm/s").
    pub damping: f64,
    /// The direction in which SD1 acts: the paper says only that it "represents oscillations of
    /// boom while lifting" (see [`Sd1Axis`]).
    pub sd1_axis: Sd1Axis,
    /// Which bodies SD1 carries (see [`Sd1Mass`]).
    pub sd1_mass: Sd1Mass,
}

/// The direction of the paper's spring–damper SD1, which the paper does not state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(rename_all = "snake_case"))]
pub enum Sd1Axis {
    /// Along the boom axis, in the telescope's joint T2: `u` is the axial displacement of the
    /// carried bodies (at θ ≈ 0 perpendicular to the lifting motion).
    Axial,
    /// Perpendicular to the boom axis, in the lifting direction at the basket end: `u` is the
    /// deflection of the carried bodies normal to the boom, a lumped boom-bending spring.
    Lifting,
}

/// The bodies that ride on SD1 (move with its displacement `u`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(rename_all = "snake_case"))]
pub enum Sd1Mass {
    /// The basket end: jib head, cabin and load (954 kg with the defaults).
    Tip,
    /// The telescoping section together with the basket end (1954 kg with the defaults).
    TelescopeAndTip,
}

/// How the luffing cylinder HC1 imposes eq. (9), `ṡ = q_HM1/A_c`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(rename_all = "snake_case"))]
pub enum CylinderModel {
    /// Incompressible oil, as eq. (9) states: the stroke is a known function of time and the
    /// luffing angle is prescribed (rheonomic), `PrescribedBoomLift`.
    Prescribed,
    /// The oil column as a spring `k_h = β·A_c²/V` between the stroke and the commanded stroke,
    /// `BoomLift`.
    Compliant,
}

/// How the prescribed-stroke model starts (the boom is at the commanded speed in both).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(rename_all = "snake_case"))]
pub enum PrescribedStart {
    /// The bodies on SD1 and the platform at rest at t = 0, the boom already at the commanded
    /// speed: the flow step of Fig. 4 on an incompressible cylinder (the boom's speed jumps, the
    /// sprung masses' cannot).
    SprungMassAtRest,
    /// Every body moving with the boom at t = 0 (SD1's rate zero), as if the lift had been
    /// running before t = 0.
    MovingWithBoom,
}

/// A rigid part attached at the boom tip: its mass, its centre of mass relative to the tip pin
/// R2 in the frame of the body it rides on, and its inertia about its centre of mass.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(deny_unknown_fields))]
pub struct TipPart {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass relative to R2 `[along, normal]` in the body frame \[m\].
    pub offset: [f64; 2],
    /// Moment of inertia about the centre of mass \[kg·m²\].
    pub inertia: f64,
}

/// The luffing cylinder HC1 with piston P1, fed by the motor HM1.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(deny_unknown_fields))]
pub struct Cylinder {
    /// Base pin A on the turntable `[x, y]` \[m\].
    pub base_pin: [f64; 2],
    /// Rod pin B on the boom `[along, normal]` in the boom frame from R1 \[m\].
    pub boom_pin: [f64; 2],
    /// Piston area A_c \[m²\] (paper: 0.02 m²).
    pub area: f64,
    /// Effective bulk modulus β of oil and hoses \[Pa\].
    pub bulk_modulus: f64,
    /// Oil volume V under pressure \[m³\]; the oil-column stiffness is k_h = β·A_c²/V.
    pub oil_volume: f64,
    /// Viscous damping c_h of the oil column [N·s/m], acting on ṡ − ṡ_cmd.
    pub damping: f64,
    /// Barrel mass \[kg\].
    pub barrel_mass: f64,
    /// Distance of the barrel's centre of mass from A along the cylinder \[m\].
    pub barrel_cg: f64,
    /// Barrel inertia about its centre of mass \[kg·m²\].
    pub barrel_inertia: f64,
    /// Rod and piston mass \[kg\].
    pub rod_mass: f64,
    /// Distance of the rod's centre of mass from B along the cylinder \[m\].
    pub rod_cg: f64,
    /// Rod inertia about its centre of mass \[kg·m²\].
    pub rod_inertia: f64,
}

/// The platform levelling system, a torsional spring–damper on the platform's absolute tilt.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(deny_unknown_fields))]
pub struct Levelling {
    /// Torsional stiffness k_φ [N·m/rad].
    pub stiffness: f64,
    /// Torsional damping c_φ [N·m·s/rad].
    pub damping: f64,
}

/// The lifting scenario (section 4 of the paper).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(deny_unknown_fields))]
pub struct Scenario {
    /// Flow of HM1 into HC1, `[t, q]` breakpoints of a piecewise-linear profile [s, m³/s]
    /// (constant before the first and after the last; paper Fig. 4).
    pub flow: Vec<[f64; 2]>,
    /// Luffing angle θ of the static equilibrium at t = 0 \[rad\] (boom near its low position).
    pub boom_angle_start: f64,
    /// End of the simulation \[s\] (paper: 15 s).
    pub t_end: f64,
    /// Which cylinder model the scenario runs (`scenario::run_configured`).
    pub cylinder: CylinderModel,
    /// The initial velocities of the prescribed-stroke model.
    pub start: PrescribedStart,
}

/// All parameters of the boom-lift model. [`BoomLiftParams::jlg_660sj`] is the named default.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "io", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "io", serde(deny_unknown_fields))]
pub struct BoomLiftParams {
    /// Gravitational acceleration g [m/s²].
    pub gravity: f64,
    /// Wheel contacts and slewing bearing.
    pub supports: Supports,
    /// Chassis on the wheels (paper: mw).
    pub chassis: FixedMass,
    /// Turntable body (paper: C2, m2).
    pub turntable: FixedMass,
    /// Counterweight (paper: C3, m3).
    pub counterweight: FixedMass,
    /// Boom base section (paper: L2, m4).
    pub boom: BoomBase,
    /// Telescoping section on T2 with SD1 (paper: B1, m6).
    pub telescope: Telescope,
    /// Jib and levelling head fixed to the telescope tip (paper: B2, m7); offset in the boom frame.
    pub jib_head: TipPart,
    /// Cabin K on R2 (paper: m8); offset in the platform frame.
    pub cabin: TipPart,
    /// Load Q in the cabin; offset in the platform frame.
    pub load: TipPart,
    /// Luffing cylinder HC1 (paper: m5).
    pub cylinder: Cylinder,
    /// Platform levelling.
    pub levelling: Levelling,
    /// The lifting scenario.
    pub scenario: Scenario,
}

impl BoomLiftParams {
    /// The JLG 660SJ of the paper, lifting its restricted capacity Q = 454 kg with the boom
    /// retracted, from near horizontal.
    ///
    /// Printed by the paper or the machine's data: total mass 12519 kg (sum of all bodies but
    /// the load), Q = 454 kg, A_c = 0.02 m², the flow 0.0009 m³/s for 0–12 s ramped to 0 at
    /// 14 s, SD1 k = 60 kN/m and d = 2 kN·s/m, t_end = 15 s. Everything else is an estimate, see
    /// [`docs/models/boom-lift.md`] for each value and its source; the height of the cylinder's base
    /// pin, `cylinder.base_pin[1]`, is calibrated so that the platform rises at 0.25 m/s.
    ///
    /// ```
    /// use lagrangian::models::boom_lift::BoomLiftParams;
    /// let p = BoomLiftParams::jlg_660sj();
    /// assert!((p.machine_mass() - 12519.0).abs() < 1e-9);
    /// assert!(p.validate().is_ok());
    /// ```
    ///
    /// [`docs/models/boom-lift.md`]: https://github.com/lagrangian-rs/lagrangian/blob/main/docs/models/boom-lift.md
    pub fn jlg_660sj() -> Self {
        Self {
            gravity: 9.81,
            supports: Supports {
                front_wheel_x: 1.245,
                rear_wheel_x: -1.245,
                wheel_radius: 0.52,
                slew_bearing: [0.0, 1.25],
            },
            chassis: FixedMass {
                mass: 3039.0,
                cg: [0.0, 0.75],
            },
            turntable: FixedMass {
                mass: 1700.0,
                cg: [-1.0, 1.75],
            },
            counterweight: FixedMass {
                mass: 4600.0,
                cg: [-2.35, 1.45],
            },
            boom: BoomBase {
                pivot: [-1.5, 2.35],
                mass: 1300.0,
                length: 9.0,
                cg_along: 4.5,
            },
            telescope: Telescope {
                mass: 1000.0,
                length: 8.6,
                tip_at_rest: 9.4,
                cg_behind_tip: 4.3,
                stiffness: 60e3,
                damping: 2e3,
                sd1_axis: DEFAULT_SD1_AXIS,
                sd1_mass: DEFAULT_SD1_MASS,
            },
            jib_head: TipPart {
                mass: 250.0,
                offset: [0.3, 0.0],
                inertia: 25.0,
            },
            cabin: TipPart {
                mass: 250.0,
                offset: [0.55, -0.65],
                inertia: 55.0,
            },
            load: TipPart {
                mass: 454.0,
                offset: [0.55, -0.15],
                inertia: 0.0,
            },
            cylinder: Cylinder {
                base_pin: [-0.45, CALIBRATED_BASE_PIN_Y],
                boom_pin: [2.6, -0.30],
                area: 0.02,
                bulk_modulus: 1.0e9,
                oil_volume: 0.012,
                damping: 0.0,
                barrel_mass: 230.0,
                barrel_cg: 0.6,
                barrel_inertia: 38.0,
                rod_mass: 150.0,
                rod_cg: 0.6,
                rod_inertia: 25.0,
            },
            levelling: Levelling {
                stiffness: 2.7e5,
                damping: 2.2e3,
            },
            scenario: Scenario {
                flow: vec![[0.0, 9e-4], [12.0, 9e-4], [14.0, 0.0]],
                boom_angle_start: 0.0,
                t_end: 15.0,
                cylinder: CylinderModel::Prescribed,
                start: PrescribedStart::SprungMassAtRest,
            },
        }
    }

    /// A copy with every damper removed (oil column, SD1, levelling) and the flow set to zero,
    /// so that the commanded stroke is constant: a conservative, scleronomic system whose
    /// `T + U` is a constant of the motion.
    pub fn conservative(&self) -> Self {
        let mut p = self.clone();
        p.cylinder.damping = 0.0;
        p.telescope.damping = 0.0;
        p.levelling.damping = 0.0;
        p.scenario.flow = vec![[0.0, 0.0]];
        p
    }

    /// Mass of the machine without the load \[kg\] (the paper's 12519 kg).
    pub fn machine_mass(&self) -> f64 {
        self.chassis.mass
            + self.turntable.mass
            + self.counterweight.mass
            + self.boom.mass
            + self.telescope.mass
            + self.jib_head.mass
            + self.cabin.mass
            + self.cylinder.barrel_mass
            + self.cylinder.rod_mass
    }

    /// Mass of machine and load \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.machine_mass() + self.load.mass
    }

    /// The oil-column stiffness k_h = β·A_c²/V [N/m].
    pub fn oil_column_stiffness(&self) -> f64 {
        let c = &self.cylinder;
        c.bulk_modulus * c.area * c.area / c.oil_volume
    }

    /// Checks every parameter for its physical range.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad value (as `section.field`) and what
    /// would be valid.
    pub fn validate(&self) -> Result<(), Error> {
        require_positive("gravity", self.gravity, "m/s²")?;
        let s = &self.supports;
        require_finite("supports.front_wheel_x", s.front_wheel_x, "m")?;
        require_finite("supports.rear_wheel_x", s.rear_wheel_x, "m")?;
        if s.rear_wheel_x >= s.front_wheel_x {
            return Err(Error::invalid_parameter(
                "supports.rear_wheel_x",
                s.rear_wheel_x,
                format!(
                    "an x < supports.front_wheel_x = {} m (rear wheels behind the front wheels)",
                    s.front_wheel_x
                ),
            ));
        }
        require_non_negative("supports.wheel_radius", s.wheel_radius, "m")?;
        point("supports.slew_bearing", s.slew_bearing)?;
        for (name, b) in [
            ("chassis", &self.chassis),
            ("turntable", &self.turntable),
            ("counterweight", &self.counterweight),
        ] {
            require_non_negative(&format!("{name}.mass"), b.mass, "kg")?;
            point(&format!("{name}.cg"), b.cg)?;
        }
        let b = &self.boom;
        point("boom.pivot", b.pivot)?;
        require_positive("boom.mass", b.mass, "kg")?;
        require_positive("boom.length", b.length, "m")?;
        require_finite("boom.cg_along", b.cg_along, "m")?;
        let t = &self.telescope;
        require_positive("telescope.mass", t.mass, "kg")?;
        require_positive("telescope.length", t.length, "m")?;
        require_positive("telescope.tip_at_rest", t.tip_at_rest, "m")?;
        require_finite("telescope.cg_behind_tip", t.cg_behind_tip, "m")?;
        require_positive("telescope.stiffness", t.stiffness, "N/m")?;
        require_non_negative("telescope.damping", t.damping, "N·s/m")?;
        for (name, p) in [
            ("jib_head", &self.jib_head),
            ("cabin", &self.cabin),
            ("load", &self.load),
        ] {
            require_non_negative(&format!("{name}.mass"), p.mass, "kg")?;
            point(&format!("{name}.offset"), p.offset)?;
            require_non_negative(&format!("{name}.inertia"), p.inertia, "kg·m²")?;
        }
        // The platform rotation needs inertia: a cabin with mass and a centre of mass off the
        // pin, or a rotational inertia.
        let c = &self.cabin;
        let arm2 = c.offset[0] * c.offset[0] + c.offset[1] * c.offset[1];
        if c.mass * arm2 + c.inertia <= 0.0 {
            return Err(Error::invalid_parameter(
                "cabin.inertia",
                c.inertia,
                "an inertia > 0 kg·m², or a cabin mass > 0 with its centre of mass off the pin R2",
            ));
        }
        let h = &self.cylinder;
        point("cylinder.base_pin", h.base_pin)?;
        point("cylinder.boom_pin", h.boom_pin)?;
        require_positive("cylinder.area", h.area, "m²")?;
        require_positive("cylinder.bulk_modulus", h.bulk_modulus, "Pa")?;
        require_positive("cylinder.oil_volume", h.oil_volume, "m³")?;
        require_non_negative("cylinder.damping", h.damping, "N·s/m")?;
        require_non_negative("cylinder.barrel_mass", h.barrel_mass, "kg")?;
        require_finite("cylinder.barrel_cg", h.barrel_cg, "m")?;
        require_non_negative("cylinder.barrel_inertia", h.barrel_inertia, "kg·m²")?;
        require_non_negative("cylinder.rod_mass", h.rod_mass, "kg")?;
        require_finite("cylinder.rod_cg", h.rod_cg, "m")?;
        require_non_negative("cylinder.rod_inertia", h.rod_inertia, "kg·m²")?;
        let l = &self.levelling;
        require_positive("levelling.stiffness", l.stiffness, "N·m/rad")?;
        require_non_negative("levelling.damping", l.damping, "N·m·s/rad")?;
        // Valid masses whose weight, or its moment over the machine's reach, overflows would
        // only show as a static equilibrium that cannot be found (naming the start angle):
        // name the mass instead. The reach bounds every lever arm of a weight.
        let reach = b.length
            + t.length
            + [
                s.slew_bearing,
                b.pivot,
                self.chassis.cg,
                self.turntable.cg,
                self.counterweight.cg,
                self.jib_head.offset,
                self.cabin.offset,
                self.load.offset,
                h.base_pin,
                h.boom_pin,
            ]
            .iter()
            .flat_map(|p| p.iter())
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        let moment = self.total_mass() * self.gravity * reach;
        if !moment.is_finite() {
            let (name, value) = largest(&[
                ("chassis.mass", self.chassis.mass),
                ("turntable.mass", self.turntable.mass),
                ("counterweight.mass", self.counterweight.mass),
                ("boom.mass", b.mass),
                ("telescope.mass", t.mass),
                ("jib_head.mass", self.jib_head.mass),
                ("cabin.mass", self.cabin.mass),
                ("load.mass", self.load.mass),
                ("cylinder.barrel_mass", h.barrel_mass),
                ("cylinder.rod_mass", h.rod_mass),
                ("gravity", self.gravity),
            ]);
            return Err(Error::invalid_parameter(
                name,
                value,
                "a value for which the total weight and its moment over the machine's reach \
                 (Σm·g·reach) are finite",
            ));
        }
        let sc = &self.scenario;
        let th = sc.boom_angle_start;
        if !(th.is_finite() && th.abs() < 1.5) {
            return Err(Error::invalid_parameter(
                "scenario.boom_angle_start",
                th,
                "a finite angle in (−1.5, 1.5) rad",
            ));
        }
        require_positive("scenario.t_end", sc.t_end, "s")?;
        // Profile::new checks the flow points themselves.
        crate::models::drives::Profile::new(&self.flow_points()).map_err(|e| match e {
            // Name the field the user wrote, not the profile's internals.
            Error::InvalidParameter {
                name,
                value,
                expected,
            } => Error::InvalidParameter {
                name: name.replace("profile point ", "scenario.flow point "),
                value,
                expected,
            },
            other => other,
        })?;
        Ok(())
    }

    /// Reads parameters from TOML text: any subset of the keys that [`to_toml`](Self::to_toml)
    /// writes, each overriding the JLG 660SJ default; an unknown key or a value of the wrong type
    /// is an error naming it. The result is validated.
    ///
    /// ```
    /// use lagrangian::models::boom_lift::BoomLiftParams;
    /// let p = BoomLiftParams::jlg_660sj();
    /// assert_eq!(BoomLiftParams::from_toml(&p.to_toml()?, "inline")?, p);
    /// let heavier = BoomLiftParams::from_toml("[load]\nmass = 230.0\n", "inline")?;
    /// assert_eq!(heavier.load.mass, 230.0);
    /// assert_eq!(heavier.cabin, p.cabin);
    /// assert!(BoomLiftParams::from_toml("[load]\nmas = 230.0\n", "inline").is_err());
    /// # Ok::<(), lagrangian::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::ParameterFile`] naming `location` and the key (syntax, unknown key, wrong type);
    /// [`Error::InvalidParameter`] from [`validate`](Self::validate).
    #[cfg(feature = "io")]
    #[cfg_attr(docsrs, doc(cfg(feature = "io")))]
    pub fn from_toml(text: &str, location: &str) -> Result<Self, Error> {
        let config = |message: String| Error::ParameterFile {
            location: location.to_string(),
            message,
        };
        let user: toml::Table = toml::from_str(text).map_err(|e| config(e.to_string()))?;
        let mut merged =
            toml::Table::try_from(Self::jlg_660sj()).map_err(|e| config(e.to_string()))?;
        overlay(&mut merged, user, "").map_err(config)?;
        let p: Self = toml::Value::Table(merged)
            .try_into()
            .map_err(|e: toml::de::Error| config(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// The parameters as TOML text, every key commented with its meaning and unit.
    ///
    /// # Errors
    /// [`Error::ParameterFile`] if serialisation fails (it does not for finite values).
    #[cfg(feature = "io")]
    #[cfg_attr(docsrs, doc(cfg(feature = "io")))]
    pub fn to_toml(&self) -> Result<String, Error> {
        let plain = toml::to_string(self).map_err(|e| Error::ParameterFile {
            location: "BoomLiftParams".to_string(),
            message: e.to_string(),
        })?;
        let mut out = String::from(
            "# JLG 660SJ boom-lift parameters (lagrangian::models::boom_lift). Keep any subset:\n\
             # missing keys take the defaults of BoomLiftParams::jlg_660sj().\n",
        );
        let mut section = String::new();
        for line in plain.lines() {
            if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                section = format!("{name}.");
                out.push('\n');
                out.push_str(line);
            } else if let Some((key, _)) = line.split_once(" = ") {
                let full = format!("{section}{key}");
                let doc = KEY_DOCS
                    .iter()
                    .find(|(k, _)| *k == full)
                    .map_or("", |(_, d)| d);
                out.push_str(&format!("{line:<40} # {doc}"));
            } else {
                out.push_str(line);
            }
            out.push('\n');
        }
        Ok(out)
    }

    /// The flow breakpoints as `(t, q)` pairs.
    pub fn flow_points(&self) -> Vec<(f64, f64)> {
        self.scenario.flow.iter().map(|p| (p[0], p[1])).collect()
    }
}

/// Height of the cylinder's base pin A \[m\], calibrated (by bisection over full simulations of
/// the default model: ideal cylinder, SD1 lifting on the basket end) so that the platform's mean
/// vertical speed over 4 s < t < 12 s is the paper's 0.25 m/s (measured: 0.2500 m/s;
/// `summary.json` of the example, `platform_vy_plateau_m_s`).
pub(crate) const CALIBRATED_BASE_PIN_Y: f64 = 1.0465;

/// The default reading of SD1 (chosen by comparing both readings with the paper's Figs. 5–7
/// and 20–21, docs/models/boom-lift.md §7).
pub(crate) const DEFAULT_SD1_AXIS: Sd1Axis = Sd1Axis::Lifting;
/// The default mass on SD1 (same comparison).
pub(crate) const DEFAULT_SD1_MASS: Sd1Mass = Sd1Mass::Tip;

fn point(name: &str, p: [f64; 2]) -> Result<(), Error> {
    require_finite(&format!("{name}[0]"), p[0], "m")?;
    require_finite(&format!("{name}[1]"), p[1], "m")?;
    Ok(())
}

/// Every key of the parameter file with its meaning and unit (from the field docs; the test
/// `every_parameter_key_is_documented` keeps the two in step).
#[cfg(feature = "io")]
const KEY_DOCS: &[(&str, &str)] = &[
    ("gravity", "Gravitational acceleration g [m/s²]."),
    ("supports.front_wheel_x", "`x` of the front wheels' ground contact [m]."),
    ("supports.rear_wheel_x", "`x` of the rear wheels' ground contact [m] (must be behind the front wheels)."),
    ("supports.wheel_radius", "Rolling radius of the tyres [m]: height of the axle above the contact, where the wheel moment `T_z` is referred."),
    ("supports.slew_bearing", "Centre of the slewing bearing (turntable–chassis joint) `[x, y]` [m]."),
    ("chassis.mass", "Mass [kg]."),
    ("chassis.cg", "Centre of mass `[x, y]` [m]."),
    ("turntable.mass", "Mass [kg]."),
    ("turntable.cg", "Centre of mass `[x, y]` [m]."),
    ("counterweight.mass", "Mass [kg]."),
    ("counterweight.cg", "Centre of mass `[x, y]` [m]."),
    ("boom.pivot", "The boom pivot R1 `[x, y]` [m]."),
    ("boom.mass", "Mass [kg]."),
    ("boom.length", "Length [m]; the inertia about the centre of mass is that of a slender beam, m·L²/12."),
    ("boom.cg_along", "Distance of the centre of mass from R1 along the boom axis [m]."),
    ("telescope.mass", "Mass [kg]."),
    ("telescope.length", "Length [m] (inertia m·L²/12 about its centre of mass)."),
    ("telescope.tip_at_rest", "Distance from R1 to the tip pin R2 along the boom axis when SD1 is unstretched (u = 0), i.e. the boom length of the scenario [m]."),
    ("telescope.cg_behind_tip", "Distance of the centre of mass behind the tip pin R2 [m]."),
    ("telescope.stiffness", "SD1 stiffness k [N/m] (paper: 60 kN/m)."),
    ("telescope.damping", "SD1 damping d [N·s/m] (paper: 2 kN·s/m, printed \"2 kNm/s\")."),
    ("telescope.sd1_axis", "Direction of SD1: \"lifting\" (normal to the boom at the basket end, a boom-bending spring) or \"axial\" (along the telescope)."),
    ("telescope.sd1_mass", "Bodies on SD1: \"tip\" (jib head, cabin, load) or \"telescope_and_tip\"."),
    ("jib_head.mass", "Mass [kg]."),
    ("jib_head.offset", "Centre of mass relative to R2 `[along, normal]` in the body frame [m]."),
    ("jib_head.inertia", "Moment of inertia about the centre of mass [kg·m²]."),
    ("cabin.mass", "Mass [kg]."),
    ("cabin.offset", "Centre of mass relative to R2 `[along, normal]` in the body frame [m]."),
    ("cabin.inertia", "Moment of inertia about the centre of mass [kg·m²]."),
    ("load.mass", "Mass [kg]."),
    ("load.offset", "Centre of mass relative to R2 `[along, normal]` in the body frame [m]."),
    ("load.inertia", "Moment of inertia about the centre of mass [kg·m²]."),
    ("cylinder.base_pin", "Base pin A on the turntable `[x, y]` [m]."),
    ("cylinder.boom_pin", "Rod pin B on the boom `[along, normal]` in the boom frame from R1 [m]."),
    ("cylinder.area", "Piston area A_c [m²] (paper: 0.02 m²)."),
    ("cylinder.bulk_modulus", "Effective bulk modulus β of oil and hoses [Pa]."),
    ("cylinder.oil_volume", "Oil volume V under pressure [m³]; the oil-column stiffness is k_h = β·A_c²/V."),
    ("cylinder.damping", "Viscous damping c_h of the oil column [N·s/m], acting on ṡ − ṡ_cmd."),
    ("cylinder.barrel_mass", "Barrel mass [kg]."),
    ("cylinder.barrel_cg", "Distance of the barrel's centre of mass from A along the cylinder [m]."),
    ("cylinder.barrel_inertia", "Barrel inertia about its centre of mass [kg·m²]."),
    ("cylinder.rod_mass", "Rod and piston mass [kg]."),
    ("cylinder.rod_cg", "Distance of the rod's centre of mass from B along the cylinder [m]."),
    ("cylinder.rod_inertia", "Rod inertia about its centre of mass [kg·m²]."),
    ("levelling.stiffness", "Torsional stiffness k_φ [N·m/rad]."),
    ("levelling.damping", "Torsional damping c_φ [N·m·s/rad]."),
    ("scenario.flow", "Flow of HM1 into HC1, `[t, q]` breakpoints of a piecewise-linear profile [s, m³/s] (constant before the first and after the last; paper Fig. 4)."),
    ("scenario.boom_angle_start", "Luffing angle θ of the static equilibrium at t = 0 [rad] (boom near its low position)."),
    ("scenario.t_end", "End of the simulation [s] (paper: 15 s)."),
    ("scenario.cylinder", "Cylinder model: \"prescribed\" (incompressible, eq. (9) imposes the stroke) or \"compliant\" (oil column k_h = β·A_c²/V)."),
    ("scenario.start", "Prescribed model's start: \"sprung_mass_at_rest\" (flow step on a rigid boom) or \"moving_with_boom\"."),
];

/// Overrides `base` with `user`, key by key, refusing keys that `base` does not have.
#[cfg(feature = "io")]
fn overlay(base: &mut toml::Table, user: toml::Table, prefix: &str) -> Result<(), String> {
    for (key, value) in user {
        let path = format!("{prefix}{key}");
        match (base.get_mut(&key), value) {
            (None, _) => {
                let valid: Vec<&str> = base.keys().map(String::as_str).collect();
                return Err(format!(
                    "unknown key `{path}`; valid here: {}",
                    valid.join(", ")
                ));
            }
            (Some(toml::Value::Table(b)), toml::Value::Table(u)) => {
                overlay(b, u, &format!("{path}."))?
            }
            (Some(toml::Value::Table(_)), _) => {
                return Err(format!("`{path}` must be a table [{path}]"))
            }
            (Some(slot), v) => *slot = v,
        }
    }
    Ok(())
}

#[cfg(all(test, feature = "io"))]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_key_is_documented() {
        let text = BoomLiftParams::jlg_660sj().to_toml().unwrap();
        let keys: Vec<&str> = KEY_DOCS.iter().map(|(k, _)| *k).collect();
        let mut section = String::new();
        let mut seen = 0;
        for line in text.lines() {
            if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                section = format!("{name}.");
            } else if let Some((key, _)) = line.split_once(" = ") {
                let full = format!("{section}{}", key.trim());
                assert!(keys.contains(&full.as_str()), "no doc for `{full}`");
                seen += 1;
            }
        }
        assert_eq!(
            seen,
            KEY_DOCS.len(),
            "KEY_DOCS lists keys the file does not have"
        );
    }

    #[test]
    fn unknown_keys_and_wrong_types_name_the_key() {
        let e = BoomLiftParams::from_toml("[cylinder]\narea2 = 1.0\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("cylinder.area2"), "{e}");
        let e = BoomLiftParams::from_toml("[cylinder]\narea = \"big\"\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("area"), "{e}");
        let e = BoomLiftParams::from_toml("[cylinder]\narea = -1.0\n", "f.toml").unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { ref name, .. } if name == "cylinder.area"));
    }
}
