//! TOML parameter files for the pile-press model (feature `io`).
//!
//! A file has two optional tables, `[params]` (any field of [`PilePressParams`]) and
//! `[scenario]` (any field of [`Scenario`]); every key that is given overrides the default, and
//! an unknown key or a value of the wrong type is an [`Error::ParameterFile`] naming it. The values are
//! then checked as by [`PilePress::new`](super::PilePress::new).
//!
//! ```
//! use lagrangian::models::pile_press::config::{parse_config, defaults_toml};
//! let c = parse_config("[params]\nm4 = 5000.0\n[scenario]\nslew_stop = 28.0\n", "inline")?;
//! assert_eq!(c.params.m4, 5000.0);
//! assert_eq!(c.scenario.slew_stop, 28.0);
//! assert_eq!(c.params.m2, 5000.0); // untouched default
//! assert!(parse_config("[params]\nm44 = 1.0\n", "inline").is_err());
//! // The written defaults parse back to the defaults.
//! let d = parse_config(&defaults_toml()?, "defaults")?;
//! assert_eq!(d.params, lagrangian::models::pile_press::PilePressParams::zyj860b());
//! # Ok::<(), lagrangian::Error>(())
//! ```

use super::{PilePressParams, Scenario};
use crate::Error;
use serde::{Deserialize, Serialize};

/// The content of a parameter file: model parameters and scenario settings.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PilePressConfig {
    /// Model parameters.
    pub params: PilePressParams,
    /// Scenario settings.
    pub scenario: Scenario,
}

/// Parses TOML text (`location` names it in errors) and validates the result.
///
/// # Errors
/// [`Error::ParameterFile`] for a syntax error, an unknown key or a wrong type (the message names the
/// key); [`Error::InvalidParameter`] for a value out of its physical range.
pub fn parse_config(text: &str, location: &str) -> Result<PilePressConfig, Error> {
    let c: PilePressConfig = toml::from_str(text).map_err(|e| Error::ParameterFile {
        location: location.to_string(),
        message: e.to_string(),
    })?;
    c.params.validate()?;
    c.scenario.validate()?;
    Ok(c)
}

/// Reads and parses a parameter file.
///
/// # Errors
/// [`Error::ParameterFile`] naming `path` if the file cannot be read; otherwise as
/// [`parse_config`].
pub fn read_config(path: &std::path::Path) -> Result<PilePressConfig, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::ParameterFile {
        location: path.display().to_string(),
        message: format!("cannot be read ({e})"),
    })?;
    parse_config(&text, &path.display().to_string())
}

/// Unit and meaning of every key, for the comments of [`defaults_toml`].
const KEY_DOCS: &[(&str, &str)] = &[
    ("theta1", "kg·m², hoist motor + drum inertia (Appendix)"),
    ("theta5", "kg·m², slewing motor inertia (Appendix)"),
    (
        "theta21",
        "kg·m², crane inertia about the slewing axis (Appendix)",
    ),
    ("i1", "–, hoist gear ratio (Appendix; enters no equation)"),
    ("i2", "–, slewing gear ratio (Appendix, eq. 22)"),
    ("g", "m/s², gravity (Appendix)"),
    ("falls", "–, number of rope falls a (Appendix)"),
    ("r", "m/rad, rope per motor radian per fall R (Appendix)"),
    ("m2", "kg, boom point mass (Appendix)"),
    ("m3", "kg, counterweight point mass (Appendix)"),
    ("m4", "kg, pile mass (Appendix)"),
    ("s1", "N/m, stiffness of one rope fall (Appendix)"),
    (
        "s2",
        "N·m/rad, slewing-drive torsional stiffness (Appendix)",
    ),
    ("k", "N·s/m, damping of one rope fall (Appendix)"),
    (
        "hook_stiffness",
        "\"a2_s1\" as printed (hook a²·S1, a²·K) or \"s1\" (S1, K the hook's)",
    ),
    ("f_q", "m, rope length at q2 = 0 (Appendix)"),
    ("l", "m, boom radius L (Appendix)"),
    ("l2", "m, boom mass radius L2 (Appendix)"),
    ("l3", "m, counterweight radius L3 (Appendix)"),
    ("alpha", "rad, initial slewing angle (Appendix: 0)"),
    ("x0", "m, slewing axis x (not given; drawing only)"),
    (
        "h",
        "m, boom-tip height H (not given; drawing, d'Alembert footsteps)",
    ),
    ("h2", "m, boom mass height (not given; drawing only)"),
    ("h3", "m, counterweight height (not given; drawing only)"),
    (
        "g_d",
        "N, crane weight on the slewing bearing (not given: (m2+m3)·g)",
    ),
    (
        "g_o",
        "N, pile weight on the slewing bearing (not given: m4·g)",
    ),
    (
        "varpi",
        "m, bearing friction lever μ·r (not given; assumed)",
    ),
    ("friction_slip_speed", "rad/s, regularisation of sign(q̇6)"),
    ("hoist_droop", "N·m·s/rad, hoist motor droop (assumed)"),
    (
        "hoist_relief_torque",
        "N·m, hoist relief torque (calibrated: k = 1.19)",
    ),
    (
        "hoist_brake_torque",
        "N·m, hoist brake sliding torque (assumed)",
    ),
    (
        "hoist_brake_slip_speed",
        "rad/s, hoist brake regularisation",
    ),
    ("hoist_brake_ramp", "s, hoist brake engagement time"),
    (
        "slew_droop",
        "N·m·s/rad, slewing motor droop (calibrated: 57.3 rad/s at 0.4 s)",
    ),
    (
        "slew_relief_torque",
        "N·m, slewing relief torque (calibrated with slew_droop)",
    ),
    (
        "slew_brake_torque",
        "N·m, slewing brake sliding torque (holds the relief torque)",
    ),
    (
        "slew_brake_slip_speed",
        "rad/s, slewing brake regularisation",
    ),
    ("slew_brake_ramp", "s, slewing brake engagement time"),
    (
        "g_m",
        "N, machine weight G_m (least-squares fit to Table 1)",
    ),
    (
        "l_h",
        "m, machine centre to slewing axis L_h (fit to Table 1)",
    ),
    (
        "footstep_spacing_x",
        "m, footstep spacing along X, the paper's `a` of eq. 25 (fit)",
    ),
    (
        "footstep_spacing_y",
        "m, footstep spacing along Y, the paper's `b` of eq. 25 (fit)",
    ),
    ("t_end", "s, end of the run (paper: 45)"),
    ("output_step", "s, output sampling interval"),
    ("hoist_start", "s, hoisting starts (paper: 0)"),
    ("hoist_ramp", "s, operator's ramp of the hoist flow"),
    (
        "hoist_speed",
        "rad/s, steady hoist motor speed (paper: 52.6)",
    ),
    ("hoist_stop", "s, hoist stops and is braked (paper: 20)"),
    (
        "hoist_stop_ramp",
        "s, ramp of the hoist flow back to holding",
    ),
    ("slew_start", "s, slewing starts (paper: 0)"),
    (
        "slew_ramp",
        "s, operator's ramp of the slewing flow (calibrated)",
    ),
    (
        "slew_speed",
        "rad/s, steady slewing motor set-point (calibrated: phase mean 51)",
    ),
    ("slew_stop", "s, slewing is braked (paper: 30)"),
    ("slew_stop_ramp", "s, ramp of the slewing flow to zero"),
];

/// The full defaults as a TOML file, every key commented with its unit and source.
///
/// # Errors
/// [`Error::ParameterFile`] if serialisation fails (it does not for the defaults).
pub fn defaults_toml() -> Result<String, Error> {
    let text = toml::to_string(&PilePressConfig::default()).map_err(|e| Error::ParameterFile {
        location: "defaults".into(),
        message: e.to_string(),
    })?;
    let mut out = String::from(
        "# Pile-press crane (ZYJ860B) parameters and scenario: the defaults of\n\
         # lagrangian::models::pile_press. Delete any line to keep its default.\n",
    );
    for line in text.lines() {
        let key = line.split('=').next().unwrap_or("").trim();
        if let Some((_, doc)) = KEY_DOCS.iter().find(|(k, _)| *k == key) {
            out.push_str(&format!("{line:<40} # {doc}\n"));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    Ok(out)
}
