//! A robot's description (`models/<robot>.robot.toml`): where its URDF and its
//! controller configuration are, its postures, and the simulated plant's data.
//!
//! ```toml
//! name = "hoap3"
//! urdf = "hoap3.urdf"          # relative to this file, or
//! # urdf = { package = "example_robot_data", path = "robots/.../g1.urdf" }
//! config = "hoap3.toml"        # the controller configuration
//!
//! [postures.rest]              # over the configuration's [joints.comfort]
//! CHEST_H_PAN_joint = 0.0
//! [postures.start]             # over the rest posture
//! WAIST_R_LR_joint = 0.0
//!
//! [sim]                        # the MuJoCo plant's data, read by the Python package
//! [sim.walk]                   # the walk parameters a scenario leaves out (both
//!                              # scenario readers: `wbc run`, `wbc-sim`)
//! ```
//!
//! The rest posture is the controller's comfort posture (`[joints.comfort]`,
//! eq. 10) completed by `[postures.rest]` for the joints the controller does
//! not move; the start posture is the rest posture changed by
//! `[postures.start]`. Each number is written once, in one of the two files.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::config::{ConfigError, ControllerConfig};
use crate::model::Model;

/// Where the URDF is: a file beside the description, or inside an installed
/// Python package (resolved by the Python side).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum UrdfSource {
    /// Path relative to the description file.
    File(String),
    /// A path inside the data of an installed Python package.
    Package { package: String, path: String },
}

/// Joint values by joint name, rad (or m).
pub type Posture = BTreeMap<String, f64>;

/// The posture tables of a description.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Postures {
    /// Values over the comfort posture: the joints the controller does not move.
    #[serde(default)]
    pub rest: Posture,
    /// Values over the rest posture, for the start of a run.
    #[serde(default)]
    pub start: Posture,
}

/// A parsed robot description.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotDescription {
    pub name: String,
    pub urdf: UrdfSource,
    /// The controller configuration, relative to the description file.
    pub config: String,
    #[serde(default)]
    pub postures: Postures,
    /// The simulated plant's data, read by the Python package (`wbc.robot`);
    /// its `walk` table also by `wbc run`'s scenario reader.
    #[serde(default)]
    pub sim: toml::Table,
    /// Folder of the description file: the base of its relative paths.
    #[serde(skip)]
    pub dir: PathBuf,
}

impl RobotDescription {
    /// Parses a description; `dir` is the base of its relative paths and
    /// `origin` names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str, dir: &Path) -> Result<Self, ConfigError> {
        let mut d: RobotDescription = crate::config::parse_toml(text, origin)?;
        d.dir = dir.to_path_buf();
        for (table, posture) in [("rest", &d.postures.rest), ("start", &d.postures.start)] {
            if let Some((joint, _)) = posture.iter().find(|(_, v)| !v.is_finite()) {
                return Err(ConfigError::Invalid {
                    field: format!("postures.{table}.{joint}"),
                    reason: "must be finite".into(),
                });
            }
        }
        Ok(d)
    }

    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, ConfigError> {
        let path = path.as_ref();
        let text = crate::config::read_text(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_toml_str(&text, &path.display().to_string(), dir)
    }

    /// The description that goes with a controller configuration by the
    /// layout of `models/`: `NAME.robot.toml` beside `NAME.toml`, if there is one.
    pub fn beside(config_path: &Path) -> Option<PathBuf> {
        let stem = config_path.file_stem()?.to_str()?;
        let path = config_path.with_file_name(format!("{stem}.robot.toml"));
        path.is_file().then_some(path)
    }

    /// The controller configuration's path.
    pub fn config_path(&self) -> PathBuf {
        self.dir.join(&self.config)
    }

    /// The URDF's path, when it is a file beside the description.
    pub fn urdf_path(&self) -> Result<PathBuf, ConfigError> {
        match &self.urdf {
            UrdfSource::File(p) => Ok(self.dir.join(p)),
            UrdfSource::Package { package, .. } => Err(ConfigError::Invalid {
                field: "urdf".into(),
                reason: format!(
                    "is in the Python package '{package}': load this robot with wbc.robot (Python)"
                ),
            }),
        }
    }

    /// The rest posture: `config`'s comfort posture completed by `[postures.rest]`.
    pub fn rest(&self, config: &ControllerConfig) -> Posture {
        rest_posture(config, &self.postures.rest)
    }

    /// The start posture: the rest posture changed by `[postures.start]`.
    pub fn start(&self, config: &ControllerConfig) -> Posture {
        let mut p = self.rest(config);
        p.extend(self.postures.start.iter().map(|(k, v)| (k.clone(), *v)));
        p
    }
}

/// The comfort posture of `config` with `over` on top of it.
pub fn rest_posture(config: &ControllerConfig, over: &Posture) -> Posture {
    let mut p = config.joints.comfort.clone();
    p.extend(over.iter().map(|(k, v)| (k.clone(), *v)));
    p
}

/// How far past a joint's limit a posture value may lie and be taken as the
/// limit (rad or m): a limit written with six digits (1.570796) and the value
/// with more (1.5707963).
pub const POSTURE_TOLERANCE: f64 = 1e-6;

/// The index of joint `name` of the posture table `table`, its `value`
/// refused outside the joint's limits by more than [`POSTURE_TOLERANCE`] (one
/// written in degrees would otherwise run, clamped), and a joint the model
/// lacks refused at `table`.
fn posture_entry(model: &Model, table: &str, name: &str, value: f64) -> Result<usize, ConfigError> {
    let j = model
        .joint_index(name)
        .ok_or_else(|| ConfigError::UnknownJoint {
            field: table.to_string(),
            joint: name.to_string(),
            hint: model.joint_hint(name),
        })?;
    let (lo, hi) = (model.lower_limits()[j], model.upper_limits()[j]);
    if (lo - POSTURE_TOLERANCE..=hi + POSTURE_TOLERANCE).contains(&value) {
        return Ok(j);
    }
    Err(ConfigError::Invalid {
        field: format!("{table}.{name}"),
        reason: format!(
            "{value} is outside the joint's limits [{lo}, {hi}] (rad, or m for a prismatic joint)"
        ),
    })
}

impl RobotDescription {
    /// Refuses a `[postures.rest]` or `[postures.start]` entry that names a
    /// joint `model` lacks or lies outside its joint's limits, naming the table
    /// and the joint: a description's own values, checked before any run.
    pub fn check_postures(&self, model: &Model) -> Result<(), ConfigError> {
        for (table, posture) in [
            ("rest", &self.postures.rest),
            ("start", &self.postures.start),
        ] {
            for (name, &v) in posture {
                posture_entry(model, &format!("postures.{table}"), name, v)?;
            }
        }
        Ok(())
    }
}

/// `posture` as a configuration of `model`: the joints it names, zero for
/// the others, each clamped into its joint's limits. A joint the model lacks
/// is refused, and so is a value outside its joint's limits by more than
/// [`POSTURE_TOLERANCE`].
pub fn configuration(model: &Model, posture: &Posture) -> Result<Vec<f64>, ConfigError> {
    let mut q = vec![0.0; model.nq()];
    for (name, &v) in posture {
        q[posture_entry(model, "postures", name, v)?] = v;
    }
    for ((x, lo), hi) in q
        .iter_mut()
        .zip(model.lower_limits())
        .zip(model.upper_limits())
    {
        if lo <= hi {
            *x = x.clamp(*lo, *hi);
        }
    }
    Ok(q)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn models() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
    }

    /// HOAP-3's description, with its configuration and model.
    fn hoap3() -> Result<(RobotDescription, ControllerConfig, Model), Box<dyn std::error::Error>> {
        let path = models().join("hoap3.toml");
        let robot = RobotDescription::from_toml_file(
            RobotDescription::beside(&path).ok_or("no hoap3.robot.toml")?,
        )?;
        let config = ControllerConfig::from_toml_file(robot.config_path())?;
        let model = Model::from_urdf_file(robot.urdf_path()?)?;
        Ok((robot, config, model))
    }

    #[test]
    fn hoap3_postures_come_from_the_two_files() -> Result<(), Box<dyn std::error::Error>> {
        let (robot, config, model) = hoap3()?;
        assert_eq!(robot.name, "hoap3");
        let rest = robot.rest(&config);
        // Every joint of the model has a rest value; the comfort ones are the config's.
        assert_eq!(rest.len(), model.nq());
        for (joint, v) in &config.joints.comfort {
            assert_eq!(rest.get(joint), Some(v));
        }
        let start = robot.start(&config);
        assert_eq!(start.len(), model.nq());
        let changed: Vec<&String> = start
            .iter()
            .filter(|(k, v)| rest.get(*k) != Some(v))
            .map(|(k, _)| k)
            .collect();
        assert_eq!(changed.len(), robot.postures.start.len());
        let q = configuration(&model, &start)?;
        assert_eq!(q.len(), model.nq());
        Ok(())
    }

    #[test]
    fn a_posture_outside_its_joints_limits_is_refused() -> Result<(), Box<dyn std::error::Error>> {
        let (robot, config, model) = hoap3()?;
        let mut start = robot.start(&config);
        // The wrist's -30 degrees written in degrees.
        let wrist = "R_EB_R_WR_joint";
        assert!(configuration(&model, &start).is_ok());
        start.insert(wrist.into(), -30.0);
        let e = configuration(&model, &start).expect_err("-30 rad");
        assert!(
            matches!(&e, ConfigError::Invalid { field, reason }
                if field == "postures.R_EB_R_WR_joint" && reason.starts_with("-30 is outside")),
            "{e}"
        );
        // On a bound is inside; a hair past it (more digits than the URDF's) is
        // the bound.
        let j = model.joint_index(wrist).ok_or("wrist")?;
        start.insert(wrist.into(), model.lower_limits()[j]);
        assert_eq!(configuration(&model, &start)?[j], model.lower_limits()[j]);
        start.insert(wrist.into(), model.lower_limits()[j] - 0.5e-6);
        assert_eq!(configuration(&model, &start)?[j], model.lower_limits()[j]);
        // The description's own tables, named by table and joint.
        let mut bad = robot.clone();
        bad.postures.rest.insert(wrist.into(), -30.0);
        let e = bad.check_postures(&model).expect_err("-30 rad");
        assert!(
            matches!(&e, ConfigError::Invalid { field, .. } if field == "postures.rest.R_EB_R_WR_joint"),
            "{e}"
        );
        assert!(robot.check_postures(&model).is_ok());
        let mut unknown = robot.clone();
        unknown.postures.start.insert("R_WRIST".into(), 0.0);
        assert!(matches!(
            unknown.check_postures(&model),
            Err(ConfigError::UnknownJoint { field, .. }) if field == "postures.start"
        ));
        Ok(())
    }

    #[test]
    fn bad_descriptions_name_the_field() {
        let dir = Path::new(".");
        let e = RobotDescription::from_toml_str("name = \"r\"\nconfig = \"c.toml\"\n", "r", dir);
        assert!(
            matches!(&e, Err(ConfigError::Parse { message, .. }) if message.contains("urdf")),
            "{e:?}"
        );
        let text =
            "name = \"r\"\nurdf = \"r.urdf\"\nconfig = \"c.toml\"\n[postures.rest]\nj = nan\n";
        let e = RobotDescription::from_toml_str(text, "r", dir);
        assert!(
            matches!(&e, Err(ConfigError::Invalid { field, .. }) if field == "postures.rest.j"),
            "{e:?}"
        );
        let text =
            "name = \"r\"\nurdf = { package = \"p\", path = \"x.urdf\" }\nconfig = \"c.toml\"\n";
        let d = RobotDescription::from_toml_str(text, "r", dir);
        assert!(matches!(
            d.map(|d| d.urdf_path()),
            Ok(Err(ConfigError::Invalid { .. }))
        ));
    }
}
