//! The controller's typed configuration and its TOML form (see models/hoap3.toml).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::stabilizer::StabilizerParams;

pub mod stack;

pub use stack::{LevelConfig, TaskConfig};

/// Why a configuration was refused; the message names the file, line or field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read config file '{path}': {reason}")]
    Unreadable { path: String, reason: String },
    #[error("{origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("config field '{field}': {reason}")]
    Invalid { field: String, reason: String },
    /// `hint`: the closest names known ("; did you mean ...?"), or empty.
    #[error("config field '{field}': unknown frame '{frame}'{hint}")]
    UnknownFrame {
        field: String,
        frame: String,
        hint: String,
    },
    #[error("config field '{field}': unknown joint '{joint}'{hint}")]
    UnknownJoint {
        field: String,
        joint: String,
        hint: String,
    },
}

/// Frames the controller works with, by name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FramesConfig {
    /// Right sole centre: the reference frame of every task (section 2.1.2).
    pub right_foot: String,
    pub left_foot: String,
    /// Frames the FSR positions are given in (the ankle projection on each sole).
    pub right_sensors: String,
    pub left_sensors: String,
    /// The body kept upright (eq. 7).
    pub body: String,
    /// Frames the URDF lacks, declared here and added to the model (see
    /// [`crate::Model::with_extra_frames`]), in order: one may hang from another.
    #[serde(default)]
    pub extra: Vec<ExtraFrame>,
}

/// A frame fixed to a link (or to another frame) of the model, by its offset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExtraFrame {
    /// Name of the new frame; no link or frame of the model may have it.
    pub name: String,
    /// The link or frame it is fixed to.
    pub parent: String,
    /// Its origin in the parent frame, m.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Its orientation in the parent frame: roll, pitch, yaw about the fixed
    /// x, y, z axes, rad (URDF's `rpy`).
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// Shortest and longest control period `dt` a configuration takes, s.
pub const MIN_DT: f64 = 1e-6;
pub const MAX_DT: f64 = 1.0;

/// Why a declared frame with a NaN, an infinity or a far origin is refused.
pub(crate) const EXTRA_FRAME_OUT_OF_RANGE: &str =
    "xyz must be finite and within ±1e4 m (as a URDF origin), rpy finite";

impl ExtraFrame {
    /// Whether its angles are finite and its origin within
    /// [`crate::urdf::MAX_LENGTH`], as a URDF origin must be.
    pub(crate) fn in_range(&self) -> bool {
        let near = |x: &f64| x.abs() <= crate::urdf::MAX_LENGTH;
        self.xyz.iter().all(near) && self.rpy.iter().all(|x| x.is_finite())
    }
}

/// Soles and force sensors (docs/design.md, "HOAP-3 data", for HOAP-3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeetConfig {
    /// Sole rectangle, x extent (the alpha of section 2.2.3).
    pub sole_length: f64,
    /// Sole rectangle, y extent (the beta of section 2.2.3).
    pub sole_width: f64,
    /// FSR (x, y) in the right sensor frame, channels 0-3.
    #[serde(deserialize_with = "crate::exact_array::matrix")]
    pub right_fsr: [[f64; 2]; 4],
    /// FSR (x, y) in the left sensor frame, channels 0-3.
    #[serde(deserialize_with = "crate::exact_array::matrix")]
    pub left_fsr: [[f64; 2]; 4],
    /// Load (N) from which the robot's own ZMP measurement counts a foot
    /// (HOAP-3's ZMP sheet: 10 N). The margins of section 2.2.3 are also
    /// reported with the stance intervals taken from this load, or from the
    /// stabilizer's `min_force` if that is larger.
    #[serde(default = "default_zmp_min_force")]
    pub zmp_min_force: f64,
}

fn default_zmp_min_force() -> f64 {
    10.0
}

/// Gain of each of the paper's task kinds: the share of its error closed per
/// control period; the default of a `[[stack]]` task of that kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Gains {
    pub relative_feet_pose: f64,
    pub com: f64,
    pub body_orientation: f64,
    /// The beta of eq. (9).
    pub joint_limits: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Gains {
            relative_feet_pose: 0.05,
            com: 0.05,
            body_orientation: 0.02,
            joint_limits: 0.01,
        }
    }
}

/// Numerical settings of the resolution and of the command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverConfig {
    /// Damping lambda of the pseudo-inverse (straight knees are singular).
    pub damping: f64,
    /// Squared singular values below this leave the projectors.
    pub rank_tolerance: f64,
    /// Bound on every joint's speed in the command, rad/s (or m/s).
    pub max_joint_velocity: f64,
    /// The command stays this far inside each joint's limits.
    pub limit_margin: f64,
    /// Time constant of the approach to a limit, s: a joint at distance d from
    /// its limit (plus margin) moves towards it at most at d / limit_time.
    pub limit_time: f64,
    /// Adds each reference's displacement over the next period to its task's
    /// error (closed-loop IK feedforward), so that low gains do not mean lag.
    pub feedforward: bool,
    /// Periods between cold starts of the joint-limit active set. In the
    /// others, the joints held at a limit in the previous period start locked,
    /// so the stack is normally solved once; 1 starts cold every period.
    pub active_set_refresh: u32,
}

impl Default for SolverConfig {
    fn default() -> Self {
        SolverConfig {
            damping: 0.01,
            rank_tolerance: 1e-10,
            max_joint_velocity: 3.0,
            limit_margin: 0.005,
            limit_time: 0.05,
            feedforward: true,
            active_set_refresh: 1,
        }
    }
}

/// Which joints the controller moves, and the comfort posture (eq. 10).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JointsConfig {
    /// Joints the controller moves; all when absent. Others are held.
    pub controlled: Option<Vec<String>>,
    /// Comfort value per joint; mid-range for joints not listed.
    pub comfort: BTreeMap<String, f64>,
}

/// Everything the controller needs beside the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// Control period, s.
    #[serde(default = "default_dt")]
    pub dt: f64,
    pub frames: FramesConfig,
    pub feet: FeetConfig,
    #[serde(default)]
    pub gains: Gains,
    /// The levels of the stack, highest priority first (`[[stack]]`); the
    /// paper's four when empty ([`stack::paper_stack`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stack: Vec<LevelConfig>,
    #[serde(default)]
    pub solver: SolverConfig,
    #[serde(default)]
    pub stabilizer: StabilizerParams,
    #[serde(default)]
    pub joints: JointsConfig,
    /// Other stabilizers by name (`[stabilizer_variants.<name>]`), each a
    /// whole `[stabilizer]` table, so that laws are compared from one file.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub stabilizer_variants: BTreeMap<String, StabilizerParams>,
}

/// Deserializes a TOML document; a refusal names `origin` and the line.
/// The text of a configuration file, or the error naming it.
pub(crate) fn read_text(path: &Path) -> Result<String, ConfigError> {
    std::fs::read_to_string(path).map_err(|e| ConfigError::Unreadable {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}

pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    origin: &str,
) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| {
        // 1-based: the newlines before the span's start, plus one (`lines()`
        // would miss the line of a span that starts a line, as an unknown key's does).
        let line = e.span().map(|s| {
            text.as_bytes()[..s.start.min(text.len())]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1
        });
        let origin = match line {
            Some(l) => format!("{origin}, line {l}"),
            None => origin.to_string(),
        };
        ConfigError::Parse {
            origin,
            message: e.message().trim().to_string(),
        }
    })
}

fn default_dt() -> f64 {
    0.001
}

impl ControllerConfig {
    /// Parses the TOML form; `origin` names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let cfg: ControllerConfig = parse_toml(text, origin)?;
        cfg.validate()?;
        Ok(cfg)
    }

    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, ConfigError> {
        let path = path.as_ref();
        Self::from_toml_str(&read_text(path)?, &path.display().to_string())
    }

    /// This configuration with `[stabilizer_variants.<name>]` as its stabilizer;
    /// `"default"` is `[stabilizer]` itself. The `enabled` switch is kept.
    pub fn with_stabilizer_variant(&self, name: &str) -> Result<ControllerConfig, ConfigError> {
        let mut cfg = self.clone();
        if name != "default" {
            let v = self
                .stabilizer_variants
                .get(name)
                .ok_or_else(|| ConfigError::Invalid {
                    field: format!("stabilizer_variants.{name}"),
                    reason: format!(
                        "no such variant; the file defines: default{}",
                        self.stabilizer_variants
                            .keys()
                            .map(|k| format!(", {k}"))
                            .collect::<String>()
                    ),
                })?;
            cfg.stabilizer = StabilizerParams {
                enabled: self.stabilizer.enabled,
                ..v.clone()
            };
        }
        Ok(cfg)
    }

    /// The stack this configuration declares, or the paper's when it declares none.
    pub fn effective_stack(&self) -> Vec<LevelConfig> {
        if self.stack.is_empty() {
            stack::paper_stack(self)
        } else {
            self.stack.clone()
        }
    }

    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Checks the numbers that do not depend on the model.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |field: &str, reason: &str| {
            Err(ConfigError::Invalid {
                field: field.to_string(),
                reason: reason.to_string(),
            })
        };
        let positive = |x: f64| x.is_finite() && x > 0.0;
        // A balance controller's period: beyond a second the next step's time
        // soon leaves the range a step takes, below a microsecond no loop runs.
        if !(positive(self.dt) && (MIN_DT..=MAX_DT).contains(&self.dt)) {
            return bad("dt", "must be a control period from 1e-6 to 1 s");
        }
        if !positive(self.feet.sole_length) {
            return bad("feet.sole_length", "must be positive");
        }
        if !positive(self.feet.sole_width) {
            return bad("feet.sole_width", "must be positive");
        }
        if !(self.feet.zmp_min_force.is_finite() && self.feet.zmp_min_force >= 0.0) {
            return bad("feet.zmp_min_force", "must be finite and >= 0");
        }
        let mut names = std::collections::BTreeSet::new();
        for (i, f) in self.frames.extra.iter().enumerate() {
            let field = format!("frames.extra[{i}]");
            if f.name.is_empty() || f.parent.is_empty() {
                return bad(&field, "needs a name and a parent");
            }
            if !names.insert(f.name.as_str()) {
                return bad(&format!("{field}.name"), "is declared twice");
            }
            if !f.in_range() {
                return bad(&field, EXTRA_FRAME_OUT_OF_RANGE);
            }
        }
        for (name, fsr) in [
            ("feet.right_fsr", &self.feet.right_fsr),
            ("feet.left_fsr", &self.feet.left_fsr),
        ] {
            if fsr.iter().flatten().any(|x| !x.is_finite()) {
                return bad(name, "positions must be finite");
            }
        }
        for (name, g) in [
            ("gains.relative_feet_pose", self.gains.relative_feet_pose),
            ("gains.com", self.gains.com),
            ("gains.body_orientation", self.gains.body_orientation),
            ("gains.joint_limits", self.gains.joint_limits),
        ] {
            if !stack::gain_ok(g) {
                return bad(name, stack::GAIN_RULE);
            }
        }
        stack::validate(&self.stack, &self.gains)?;
        if !(self.solver.damping.is_finite() && self.solver.damping >= 0.0) {
            return bad("solver.damping", "must be >= 0");
        }
        if !(self.solver.rank_tolerance.is_finite() && self.solver.rank_tolerance >= 0.0) {
            return bad("solver.rank_tolerance", "must be >= 0");
        }
        if !positive(self.solver.max_joint_velocity) {
            return bad("solver.max_joint_velocity", "must be positive");
        }
        if !(self.solver.limit_margin.is_finite() && self.solver.limit_margin >= 0.0) {
            return bad("solver.limit_margin", "must be >= 0");
        }
        if let Some(names) = &self.joints.controlled {
            if names.is_empty() {
                return bad(
                    "joints.controlled",
                    "is empty: list the joints to move, or leave it out to move them all",
                );
            }
            let mut seen = std::collections::BTreeSet::new();
            if let Some(twice) = names.iter().find(|n| !seen.insert(n.as_str())) {
                return Err(ConfigError::Invalid {
                    field: "joints.controlled".into(),
                    reason: format!("joint '{twice}' is listed twice"),
                });
            }
        }
        if self.solver.active_set_refresh == 0 {
            return bad("solver.active_set_refresh", "must be >= 1");
        }
        if !positive(self.solver.limit_time) {
            return bad("solver.limit_time", "must be a positive number of seconds");
        }
        self.stabilizer
            .validate()
            .map_err(|e| ConfigError::Invalid {
                field: format!("stabilizer.{}", e.field),
                reason: e.reason.to_string(),
            })?;
        for (name, v) in &self.stabilizer_variants {
            v.validate().map_err(|e| ConfigError::Invalid {
                field: format!("stabilizer_variants.{name}.{}", e.field),
                reason: e.reason.to_string(),
            })?;
        }
        Ok(())
    }
}
