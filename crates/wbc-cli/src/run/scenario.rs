//! Scenario files: their TOML schema, and loading them with errors that name
//! the file, the line and the field. `wbc run` runs them on the reduced plant;
//! `wbc-sim --scenario` (Python, `wbc.scenario`) reads the same files and runs
//! them on the MuJoCo plant. Each plant refuses, naming the field, what it
//! cannot model.
//!
//! ```toml
//! name = "stability_sine"        # output folder name: at most 128 letters, digits, _ - .
//! title = "Exp. 1: ..."          # optional, for tables and plots
//! duration = 20.0                # s the reference runs; a plant that settles
//!                                # first (MuJoCo) adds its stance before, and
//!                                # every time below counts from the reference's start
//! model = "../models/hoap3.urdf" # relative to this file
//! config = "../models/hoap3.toml"
//! # or, instead of model and config (exactly one of the two forms):
//! # robot = "../models/hoap3.robot.toml"   # names its URDF and its config
//! stabilizer = true              # optional: true | false | "on" | "off" | "paper"
//!                                # (the config's [stabilizer_variants.paper]); default "on"
//!
//! [reference]                    # optional; stance when absent
//! kind = "sine"                  # "stance" | "sine" | "walk"
//! amplitude = 0.01               # sine: CoM x amplitude at t = 0, m (default 0.01)
//! period = 1.5                   # sine: s (default 1.5); walk: s per cycle
//! growth = 0.002                 # sine: amplitude growth, m/s (default 0)
//! # walk: step_length (m), step_height (m), period (s per cycle of two steps),
//! #       double_support (share of each half-cycle), start_ramp (s of sway
//! #       before the first step), com_sway (share of half the step width),
//! #       com_drop (m the CoM comes down over the start ramp). Those left out
//! #       come from the robot description's [sim.walk] when the scenario names
//! #       a robot, else from the library's defaults (0.03, 0.02, 3.0, 0.5, 2.0,
//! #       1.0, 0.01). The step width and the CoM height are the stance's.
//!
//! [gains]                        # optional overrides of the config's task gains
//! com = 0.05                     # relative_feet_pose, com, body_orientation, joint_limits
//!
//! [solver]                       # optional overrides of the config's [solver]
//! feedforward = false
//!
//! [disturbances]                 # all optional
//! com_offset = [0.005, 0.0, 0.0] # m: the real CoM is off the model's
//! payload = { mass = 0.5, position = [0.0, 0.0, -0.05], link = "R_HAND_LINK" }
//!                                # kg, m: in `link`'s frame, else in the right-foot frame
//! ground_tilt_deg = [0.0, 5.0]   # roll, pitch: seen as a ZMP bias h tan(angle)
//! tilt_start = 2.0               # s: the tilt starts growing then (default 0)
//! tilt_ramp = 10.0               # s: and reaches its value after this long (default 0)
//! sensor_noise = { std_n = 0.3, seed = 7 }  # N, per force sensor
//! slope = { deg = 5.0, start_x = 0.30 }     # a ramp up in the ground, start_x m
//!                                           # ahead of the feet (MuJoCo only)
//! ```
//!
//! The reduced plant refuses `slope` (its ground is a plane). The MuJoCo plant
//! refuses `com_offset`, a pitch in `ground_tilt_deg` (its tilting board turns
//! about the x axis: a roll) and a payload without `link` (docs/scenarios.md).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::Spanned;
use wbc_core::reference::bounds::reference_bound;
use wbc_core::reference::WalkParams;
use wbc_core::robot::{RobotDescription, UrdfSource};

use super::toml_path::key_path_at;
use crate::inputs::line_of;
use crate::reference::Reference;

/// Longest scenario name: an output folder's name, with room for the
/// `-paper` that `wbc-sim` appends, well inside a file name's 255 bytes.
pub const MAX_NAME: usize = 128;

/// The batch's own file in the output folder, which no run's folder may take.
pub const SUMMARY_FILE: &str = "summary.csv";

// The reduced plant's own bounds: the file refuses what the plant would.
use wbc_core::plant::{MAX_NOISE_N, MAX_OFFSET_M, MAX_PAYLOAD_KG, MAX_TILT_TIME_S};

/// A scenario file that could not be used.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    pub file: PathBuf,
    /// 1-based line and column, when the error has a place in the file.
    pub place: Option<(usize, usize)>,
    /// Dotted path of the field, when the error is about one.
    pub field: Option<String>,
    pub message: String,
}

impl std::fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "scenario {}", self.file.display())?;
        if let Some((line, column)) = self.place {
            write!(f, ":{line}:{column}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": field `{field}`")?;
        }
        write!(f, ": {}", self.message)
    }
}

fn column_of(text: &str, offset: usize) -> usize {
    let offset = offset.min(text.len());
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    text[start..offset].chars().count() + 1
}

/// Which stabilizer a scenario runs with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum StabilizerChoice {
    /// The configuration's `[stabilizer]`.
    On,
    /// No stabilizer.
    Off,
    /// The configuration's `[stabilizer_variants.paper]`: the printed law.
    Paper,
}

impl StabilizerChoice {
    /// Whether the stabilizer acts.
    pub fn enabled(self) -> bool {
        self != StabilizerChoice::Off
    }

    /// `on`, `off` or `paper`.
    pub fn name(self) -> &'static str {
        match self {
            StabilizerChoice::On => "on",
            StabilizerChoice::Off => "off",
            StabilizerChoice::Paper => "paper",
        }
    }
}

/// Solver overrides; each replaces the configuration's value.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverOverrides {
    /// `solver.feedforward`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feedforward: Option<bool>,
}

/// A ramp up in the ground along +x, then a plateau.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Slope {
    /// Angle of the ramp, degrees.
    pub deg: f64,
    /// Where the ramp starts, m ahead of the feet.
    pub start_x: f64,
}

/// Where the robot's model comes from.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ModelFile {
    /// A URDF file.
    File(PathBuf),
    /// A URDF inside an installed Python package (robot descriptions such as
    /// the G1's): only `wbc-sim` resolves it.
    Package { package: String, path: String },
}

/// Task gain overrides; each replaces the configuration's value.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainOverrides {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative_feet_pose: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub com: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body_orientation: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_limits: Option<f64>,
}

/// A mass fixed to the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// kg.
    pub mass: f64,
    /// m, in the frame of `link`, or in the reference frame without one.
    #[serde(deserialize_with = "wbc_core::exact_array::array")]
    pub position: [f64; 3],
    /// The link the mass is fixed to (it moves with it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link: Option<String>,
}

/// Gaussian noise on each force sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorNoise {
    /// Standard deviation, N.
    pub std_n: f64,
    /// Seed of the noise: the same seed gives the same noise.
    pub seed: u64,
}

/// Disturbances of the reduced plant.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Disturbances {
    /// m.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "wbc_core::exact_array::option"
    )]
    pub com_offset: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub payload: Option<Payload>,
    /// Roll, pitch, degrees.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "wbc_core::exact_array::option"
    )]
    pub ground_tilt_deg: Option<[f64; 2]>,
    /// When the tilt starts growing, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tilt_start: Option<f64>,
    /// How long the tilt takes to reach `ground_tilt_deg`, s (0: at once).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tilt_ramp: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor_noise: Option<SensorNoise>,
    /// A ramp in the ground (the MuJoCo plant's slope scene).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slope: Option<Slope>,
}

impl Disturbances {
    /// The ground's tilt (`ground_tilt_deg`, `tilt_start`, `tilt_ramp`), as
    /// the reduced plant sees it.
    pub fn ground_tilt(&self) -> wbc_core::plant::GroundTilt {
        wbc_core::plant::GroundTilt {
            deg: self.ground_tilt_deg.unwrap_or([0.0; 2]),
            start: self.tilt_start.unwrap_or(0.0),
            ramp: self.tilt_ramp.unwrap_or(0.0),
        }
    }
}

/// The parameters of a walk, in the order of the docs.
pub const WALK_PARAMETERS: [&str; 7] = [
    "step_length",
    "step_height",
    "period",
    "double_support",
    "start_ramp",
    "com_sway",
    "com_drop",
];

#[derive(Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
enum KindName {
    Stance,
    Sine,
    Walk,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawReference {
    kind: Spanned<KindName>,
    amplitude: Option<Spanned<f64>>,
    period: Option<Spanned<f64>>,
    growth: Option<Spanned<f64>>,
    step_length: Option<Spanned<f64>>,
    step_height: Option<Spanned<f64>>,
    double_support: Option<Spanned<f64>>,
    start_ramp: Option<Spanned<f64>>,
    com_sway: Option<Spanned<f64>>,
    com_drop: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Spanned<String>,
    title: Option<String>,
    duration: Spanned<f64>,
    model: Option<Spanned<String>>,
    config: Option<Spanned<String>>,
    robot: Option<Spanned<String>>,
    stabilizer: Option<Spanned<toml::Value>>,
    reference: Option<RawReference>,
    gains: Option<Spanned<GainOverrides>>,
    solver: Option<SolverOverrides>,
    disturbances: Option<Spanned<Disturbances>>,
}

/// A scenario, checked, with its paths resolved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scenario {
    pub name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    /// The scenario file.
    pub file: PathBuf,
    /// Line of `name` in the file (to point at duplicates).
    #[serde(skip)]
    pub name_line: usize,
    /// s.
    pub duration: f64,
    pub model: ModelFile,
    pub config: PathBuf,
    /// The robot description, when the file names one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<PathBuf>,
    pub stabilizer: StabilizerChoice,
    pub reference: Reference,
    pub gains: GainOverrides,
    pub solver: SolverOverrides,
    pub disturbances: Disturbances,
    /// Line and column of `disturbances.slope`, when given.
    #[serde(skip)]
    pub slope_place: Option<(usize, usize)>,
    /// Line and column of `disturbances.payload`'s `link`, when given.
    #[serde(skip)]
    pub link_place: Option<(usize, usize)>,
}

impl Scenario {
    /// The error for a payload `link` that `model` (read from `file`) does not have.
    pub fn check_link(&self, model: &wbc_core::Model, file: &Path) -> Result<(), ScenarioError> {
        let Some(link) = self
            .disturbances
            .payload
            .as_ref()
            .and_then(|p| p.link.as_ref())
        else {
            return Ok(());
        };
        if model.frame(link).is_ok() {
            return Ok(());
        }
        Err(ScenarioError {
            file: self.file.clone(),
            place: self.link_place,
            field: Some("disturbances.payload.link".into()),
            message: format!("the model {} has no link '{link}'", file.display()),
        })
    }

    /// Refuses what the reduced plant of `wbc run` cannot model, naming the field.
    pub fn check_reduced_plant(&self) -> Result<(), ScenarioError> {
        if self.disturbances.slope.is_some() {
            return Err(ScenarioError {
                file: self.file.clone(),
                place: self.slope_place,
                field: Some("disturbances.slope".into()),
                message: format!(
                    "the reduced plant of `wbc run` has a flat ground and cannot model a slope; \
                     run this scenario in MuJoCo: wbc-sim --scenario {}",
                    self.file.display()
                ),
            });
        }
        if let ModelFile::Package { package, path } = &self.model {
            return Err(ScenarioError {
                file: self.file.clone(),
                place: None,
                field: Some("robot".into()),
                message: format!(
                    "the robot's URDF is inside the Python package '{package}' ({path}), which \
                     `wbc run` cannot read; run this scenario in MuJoCo: wbc-sim --scenario {}",
                    self.file.display()
                ),
            });
        }
        Ok(())
    }
}

/// Reads and checks a scenario file.
pub fn load(file: &Path) -> Result<Scenario, ScenarioError> {
    let text = std::fs::read_to_string(file).map_err(|e| ScenarioError {
        file: file.to_path_buf(),
        place: None,
        field: None,
        message: format!("cannot read the file: {e}"),
    })?;
    parse(&text, file)
}

/// Parses and checks the text of the scenario file `file`.
pub fn parse(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
    let raw: RawScenario = toml::from_str(text).map_err(|e| from_toml_error(text, file, &e))?;
    Checker { text, file }.check(raw)
}

/// Turns a `toml` error into one that names the line and the field.
fn from_toml_error(text: &str, file: &Path, e: &toml::de::Error) -> ScenarioError {
    let message = e.message().trim().replace('\n', "; ");
    let Some(span) = e.span() else {
        return ScenarioError {
            file: file.to_path_buf(),
            place: None,
            field: None,
            message,
        };
    };
    let path = key_path_at(text, span.start);
    let named = |prefix: &str| {
        message
            .strip_prefix(prefix)
            .and_then(|rest| rest.split('`').next())
            .map(str::to_string)
    };
    let join = |mut parts: Vec<String>, leaf: String| {
        parts.push(leaf);
        parts.join(".")
    };
    let (field, place_offset) = if let Some(leaf) = named("missing field `") {
        // The span covers the table that lacks the field.
        let mut parts = path.containers.clone();
        if path.on_inline_table {
            parts.extend(path.key.clone());
        }
        let is_root = !path.on_header && !path.on_inline_table;
        let parts = if is_root { Vec::new() } else { parts };
        // A missing top-level field has no line of its own: point at the top.
        (
            Some(join(parts, leaf)),
            if is_root { 0 } else { span.start },
        )
    } else if let Some(leaf) = named("unknown field `") {
        (Some(join(path.containers.clone(), leaf)), span.start)
    } else {
        let p = path.value_path();
        (if p.is_empty() { None } else { Some(p) }, span.start)
    };
    ScenarioError {
        file: file.to_path_buf(),
        place: Some((line_of(text, place_offset), column_of(text, place_offset))),
        field,
        message,
    }
}

struct Checker<'a> {
    text: &'a str,
    file: &'a Path,
}

impl Checker<'_> {
    fn error(&self, offset: usize, field: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.file.to_path_buf(),
            place: Some((line_of(self.text, offset), column_of(self.text, offset))),
            field: Some(field.to_string()),
            message: message.into(),
        }
    }

    /// Where the field named by the dotted `field` is written in the table that
    /// starts at `table`: its `key =`, or the table's start if it is not found.
    fn at(&self, table: usize, field: &str) -> usize {
        let key = field.rsplit('.').next().unwrap_or(field);
        let rest = &self.text[table.min(self.text.len())..];
        let mut from = 0;
        while let Some(i) = rest[from..].find(key) {
            let i = from + i;
            let before = rest[..i].chars().next_back();
            let after = rest[i + key.len()..].trim_start_matches([' ', '\t']);
            if matches!(before, None | Some(' ' | '\t' | '\n' | '{' | ','))
                && after.starts_with('=')
            {
                return table + i;
            }
            from = i + key.len();
        }
        table
    }

    fn number(
        &self,
        v: &Spanned<f64>,
        field: &str,
        ok: impl Fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64, ScenarioError> {
        let x = *v.get_ref();
        if x.is_finite() && ok(x) {
            Ok(x)
        } else {
            Err(self.error(
                v.span().start,
                field,
                format!("{} is out of range: {expected}", shortest(x)),
            ))
        }
    }

    fn path(&self, v: &Spanned<String>, field: &str) -> Result<PathBuf, ScenarioError> {
        let dir = self.file.parent().unwrap_or(Path::new(""));
        let p = dir.join(v.get_ref());
        match std::fs::metadata(&p) {
            Ok(m) if m.is_file() => Ok(p),
            Ok(_) => Err(self.error(
                v.span().start,
                field,
                format!("{} is not a file", p.display()),
            )),
            Err(e) => Err(self.error(
                v.span().start,
                field,
                format!("cannot read {}: {e}", p.display()),
            )),
        }
    }

    fn check(&self, raw: RawScenario) -> Result<Scenario, ScenarioError> {
        let name = raw.name.get_ref();
        let name_ok = !name.is_empty()
            && name.len() <= MAX_NAME
            && name != "."
            && name != ".."
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
        if !name_ok {
            return Err(self.error(
                raw.name.span().start,
                "name",
                format!(
                    "{name:?} cannot name an output folder: use at most {MAX_NAME} letters, digits, '_', '-' and '.'"
                ),
            ));
        }
        if name == SUMMARY_FILE {
            return Err(self.error(
                raw.name.span().start,
                "name",
                format!("{name:?} is the batch's table in the output folder: choose another name"),
            ));
        }
        let duration = self.number(
            &raw.duration,
            "duration",
            |x| x > 0.0 && x <= 86_400.0,
            "above 0 s, at most one day",
        )?;
        let (model, config, robot, walk_defaults) = self.robot_or_files(&raw)?;
        let stabilizer = match &raw.stabilizer {
            None => StabilizerChoice::On,
            Some(v) => match v.get_ref() {
                toml::Value::Boolean(true) => StabilizerChoice::On,
                toml::Value::Boolean(false) => StabilizerChoice::Off,
                toml::Value::String(x) if x == "on" => StabilizerChoice::On,
                toml::Value::String(x) if x == "off" => StabilizerChoice::Off,
                toml::Value::String(x) if x == "paper" => StabilizerChoice::Paper,
                other => {
                    let expected = r#"true, false, "on", "off" or "paper""#;
                    let message = format!("{other} is not a stabilizer: {expected}");
                    return Err(self.error(v.span().start, "stabilizer", message));
                }
            },
        };
        let reference = match &raw.reference {
            None => Reference::Stance,
            Some(r) => self.reference(r, &walk_defaults)?,
        };
        let gains = match raw.gains {
            None => GainOverrides::default(),
            Some(g) => {
                let start = g.span().start;
                let g = g.into_inner();
                for (field, v) in [
                    ("gains.relative_feet_pose", g.relative_feet_pose),
                    ("gains.com", g.com),
                    ("gains.body_orientation", g.body_orientation),
                    ("gains.joint_limits", g.joint_limits),
                ] {
                    if let Some(v) = v {
                        if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                            return Err(self.error(self.at(start, field), field, format!("{} is out of range: a gain is a share of the error per period, 0 to 1", shortest(v))));
                        }
                    }
                }
                g
            }
        };
        let slope_place = raw.disturbances.as_ref().and_then(|d| {
            d.get_ref().slope.as_ref().map(|_| {
                let at = self.at(d.span().start, "disturbances.slope");
                (line_of(self.text, at), column_of(self.text, at))
            })
        });
        let link_place = raw.disturbances.as_ref().and_then(|d| {
            let payload = d.get_ref().payload.as_ref()?;
            payload.link.as_ref().map(|_| {
                let at = self.at(d.span().start, "disturbances.payload.link");
                (line_of(self.text, at), column_of(self.text, at))
            })
        });
        let disturbances = match raw.disturbances {
            None => Disturbances::default(),
            Some(d) => {
                let start = d.span().start;
                let d = d.into_inner();
                self.disturbances(&d, start)?;
                d
            }
        };
        Ok(Scenario {
            name: name.clone(),
            title: raw.title,
            file: self.file.to_path_buf(),
            name_line: line_of(self.text, raw.name.span().start),
            duration,
            model,
            config,
            robot,
            stabilizer,
            reference,
            gains,
            solver: raw.solver.unwrap_or_default(),
            disturbances,
            slope_place,
            link_place,
        })
    }

    /// The model, the configuration, the robot description and its `[sim.walk]`,
    /// from either `robot` or `model` and `config`.
    fn robot_or_files(
        &self,
        raw: &RawScenario,
    ) -> Result<(ModelFile, PathBuf, Option<PathBuf>, WalkParams), ScenarioError> {
        let both = "give either `robot` (a robot description) or `model` and `config`, not both";
        match (&raw.robot, &raw.model, &raw.config) {
            (Some(_), Some(m), _) => Err(self.error(m.span().start, "model", both)),
            (Some(_), None, Some(c)) => Err(self.error(c.span().start, "config", both)),
            (None, Some(m), Some(c)) => Ok((
                ModelFile::File(self.path(m, "model")?),
                self.path(c, "config")?,
                None,
                WalkParams::default(),
            )),
            (None, Some(_), None) | (None, None, None) => Err(ScenarioError {
                file: self.file.to_path_buf(),
                place: Some((1, 1)),
                field: Some(
                    if raw.model.is_some() {
                        "config"
                    } else {
                        "robot"
                    }
                    .into(),
                ),
                message: "missing: give `robot` (a robot description), or `model` and `config`"
                    .into(),
            }),
            (None, None, Some(_)) => Err(ScenarioError {
                file: self.file.to_path_buf(),
                place: Some((1, 1)),
                field: Some("model".into()),
                message: "missing: give `robot` (a robot description), or `model` and `config`"
                    .into(),
            }),
            (Some(r), None, None) => {
                let path = self.path(r, "robot")?;
                let at = r.span().start;
                let desc = RobotDescription::from_toml_file(&path).map_err(|e| {
                    self.error(
                        at,
                        "robot",
                        format!("robot description {}: {e}", path.display()),
                    )
                })?;
                let config = desc.config_path();
                if !config.is_file() {
                    return Err(self.error(
                        at,
                        "robot",
                        format!(
                            "robot description {}: field `config`: no such file {}",
                            path.display(),
                            config.display()
                        ),
                    ));
                }
                let model = match &desc.urdf {
                    UrdfSource::File(p) => {
                        let urdf = desc.dir.join(p);
                        if !urdf.is_file() {
                            return Err(self.error(
                                at,
                                "robot",
                                format!(
                                    "robot description {}: field `urdf`: no such file {}",
                                    path.display(),
                                    urdf.display()
                                ),
                            ));
                        }
                        ModelFile::File(urdf)
                    }
                    UrdfSource::Package { package, path } => ModelFile::Package {
                        package: package.clone(),
                        path: path.clone(),
                    },
                };
                let walk = self.walk_defaults(&desc, &path, at)?;
                Ok((model, config, Some(path), walk))
            }
        }
    }

    /// `[sim.walk]` of a robot description: the defaults of a walk's parameters.
    fn walk_defaults(
        &self,
        desc: &RobotDescription,
        path: &Path,
        at: usize,
    ) -> Result<WalkParams, ScenarioError> {
        let mut w = WalkParams::default();
        let Some(walk) = desc.sim.get("walk") else {
            return Ok(w);
        };
        let fail = |m: String| {
            self.error(
                at,
                "robot",
                format!("robot description {}: field `sim.walk`{m}", path.display()),
            )
        };
        let Some(table) = walk.as_table() else {
            return Err(fail(": must be a table".into()));
        };
        for (key, v) in table {
            let x = match v {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(i) => *i as f64,
                _ => return Err(fail(format!(".{key}: must be a number"))),
            };
            let slot = match key.as_str() {
                "step_length" => &mut w.step_length,
                "step_height" => &mut w.step_height,
                "period" => &mut w.period,
                "double_support" => &mut w.double_support,
                "start_ramp" => &mut w.start_ramp,
                "com_sway" => &mut w.com_sway,
                "com_drop" => &mut w.com_drop,
                _ => {
                    return Err(fail(format!(
                        ".{key}: unknown (known: {})",
                        WALK_PARAMETERS.join(", ")
                    )))
                }
            };
            *slot = x;
        }
        Ok(w)
    }

    fn disturbances(&self, d: &Disturbances, start: usize) -> Result<(), ScenarioError> {
        // The plant's own bounds (wbc::ReducedPlant refuses beyond them), so that
        // the file, not the run, is refused: a finite but huge value made the run
        // "fall" on a step refused for a force of 1e300 N.
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite() && x.abs() <= MAX_OFFSET_M);
        if let Some(c) = &d.com_offset {
            if !finite(c) {
                return Err(self.error(
                    self.at(start, "disturbances.com_offset"),
                    "disturbances.com_offset",
                    "values must be finite, at most 1e4 m",
                ));
            }
        }
        if let Some(p) = &d.payload {
            if !(p.mass.is_finite() && p.mass > 0.0 && p.mass <= MAX_PAYLOAD_KG) {
                return Err(self.error(
                    self.at(start, "disturbances.payload.mass"),
                    "disturbances.payload.mass",
                    format!(
                        "{} is out of range: above 0 kg, at most 1e6 kg",
                        shortest(p.mass)
                    ),
                ));
            }
            if !finite(&p.position) {
                return Err(self.error(
                    self.at(start, "disturbances.payload.position"),
                    "disturbances.payload.position",
                    "values must be finite, at most 1e4 m",
                ));
            }
        }
        if let Some(t) = &d.ground_tilt_deg {
            if !t.iter().all(|a| a.is_finite() && a.abs() < 45.0) {
                return Err(self.error(
                    self.at(start, "disturbances.ground_tilt_deg"),
                    "disturbances.ground_tilt_deg",
                    "roll and pitch must be finite, below 45 degrees",
                ));
            }
        }
        for (field, v) in [
            ("disturbances.tilt_start", d.tilt_start),
            ("disturbances.tilt_ramp", d.tilt_ramp),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && (0.0..=MAX_TILT_TIME_S).contains(&v)) {
                    return Err(self.error(
                        self.at(start, field),
                        field,
                        format!("{} is out of range: 0 to 1e9 s", shortest(v)),
                    ));
                }
            }
        }
        if let Some(sl) = &d.slope {
            if !(sl.deg.is_finite() && sl.deg > 0.0 && sl.deg < 45.0) {
                return Err(self.error(
                    self.at(start, "disturbances.slope.deg"),
                    "disturbances.slope.deg",
                    format!(
                        "{} is out of range: above 0, below 45 degrees",
                        shortest(sl.deg)
                    ),
                ));
            }
            if !(sl.start_x.is_finite() && (0.0..=10.0).contains(&sl.start_x)) {
                return Err(self.error(
                    self.at(start, "disturbances.slope.start_x"),
                    "disturbances.slope.start_x",
                    format!("{} is out of range: 0 to 10 m", shortest(sl.start_x)),
                ));
            }
        }
        if let Some(n) = &d.sensor_noise {
            if !(n.std_n.is_finite() && (0.0..=MAX_NOISE_N).contains(&n.std_n)) {
                return Err(self.error(
                    self.at(start, "disturbances.sensor_noise.std_n"),
                    "disturbances.sensor_noise.std_n",
                    format!("{} is out of range: 0 to 1e6 N", shortest(n.std_n)),
                ));
            }
        }
        Ok(())
    }

    fn reference(&self, r: &RawReference, walk: &WalkParams) -> Result<Reference, ScenarioError> {
        let kind_name = match r.kind.get_ref() {
            KindName::Stance => "stance",
            KindName::Sine => "sine",
            KindName::Walk => "walk",
        };
        let allowed: &[&str] = match r.kind.get_ref() {
            KindName::Stance => &[],
            KindName::Sine => &["amplitude", "period", "growth"],
            KindName::Walk => &WALK_PARAMETERS,
        };
        let given: [(&str, Option<usize>); 9] = [
            ("start_ramp", r.start_ramp.as_ref().map(|v| v.span().start)),
            ("amplitude", r.amplitude.as_ref().map(|v| v.span().start)),
            ("period", r.period.as_ref().map(|v| v.span().start)),
            ("growth", r.growth.as_ref().map(|v| v.span().start)),
            (
                "step_length",
                r.step_length.as_ref().map(|v| v.span().start),
            ),
            (
                "step_height",
                r.step_height.as_ref().map(|v| v.span().start),
            ),
            (
                "double_support",
                r.double_support.as_ref().map(|v| v.span().start),
            ),
            ("com_sway", r.com_sway.as_ref().map(|v| v.span().start)),
            ("com_drop", r.com_drop.as_ref().map(|v| v.span().start)),
        ];
        for (field, at) in given {
            if let (Some(at), false) = (at, allowed.contains(&field)) {
                let expected = if allowed.is_empty() {
                    "it takes no parameters".to_string()
                } else {
                    format!("its parameters are {}", allowed.join(", "))
                };
                return Err(self.error(
                    at,
                    &format!("reference.{field}"),
                    format!("not a parameter of kind \"{kind_name}\": {expected}"),
                ));
            }
        }
        // Each parameter within the core's table of reference bounds, the one
        // the Python bindings apply too.
        let num = |v: &Option<Spanned<f64>>, field: &str, default: f64| {
            let bound = reference_bound(field);
            let ok = |x: f64| bound.is_none_or(|b| b.contains(x));
            let expected = bound.map_or("", |b| b.expected);
            match v {
                // A default from the robot description's [sim.walk] obeys the same
                // bounds: refused here, at the reference, not by the run.
                None if ok(default) => Ok(default),
                None => Err(self.error(
                    r.kind.span().start,
                    &format!("reference.{field}"),
                    format!(
                    "{} (the robot description's [sim.walk] default) is out of range: {expected}",
                    shortest(default)
                ),
                )),
                Some(v) => self.number(v, &format!("reference.{field}"), ok, expected),
            }
        };
        Ok(match r.kind.get_ref() {
            KindName::Stance => Reference::Stance,
            KindName::Sine => Reference::Sine {
                amplitude: num(&r.amplitude, "amplitude", 0.01)?,
                period: num(&r.period, "period", 1.5)?,
                growth: num(&r.growth, "growth", 0.0)?,
            },
            KindName::Walk => Reference::Walk {
                step_length: num(&r.step_length, "step_length", walk.step_length)?,
                step_height: num(&r.step_height, "step_height", walk.step_height)?,
                period: num(&r.period, "period", walk.period)?,
                double_support: num(&r.double_support, "double_support", walk.double_support)?,
                start_ramp: num(&r.start_ramp, "start_ramp", walk.start_ramp)?,
                com_sway: num(&r.com_sway, "com_sway", walk.com_sway)?,
                com_drop: num(&r.com_drop, "com_drop", walk.com_drop)?,
            },
        })
    }
}

/// `x` as the shortest text that reads back to it, with an exponent when that is
/// shorter (`1e300`, not 301 digits); `NaN` and `inf` as Rust writes them.
fn shortest(x: f64) -> String {
    serde_json::Number::from_f64(x)
        .map_or_else(|| x.to_string(), |n| n.to_string().replace("e+", "e"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scenario text whose model and config are this crate's own
    /// Cargo.toml (any readable file will do for the paths).
    fn base() -> String {
        "name = \"ok\"\nduration = 2.0\nmodel = \"Cargo.toml\"\nconfig = \"Cargo.toml\"\nstabilizer = true\n".to_string()
    }

    fn file() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenario.toml")
    }

    fn err(text: &str) -> ScenarioError {
        match parse(text, &file()) {
            Ok(s) => panic!("accepted: {s:?}"),
            Err(e) => e,
        }
    }

    #[test]
    fn a_full_scenario_parses() -> Result<(), ScenarioError> {
        let text = base()
            + "[reference]\nkind = \"sine\"\namplitude = 0.02\ngrowth = 0.001\n"
            + "[gains]\ncom = 0.1\n"
            + "[disturbances]\ncom_offset = [0.005, 0.0, 0.0]\npayload = { mass = 0.5, position = [0.1, -0.15, 0.2] }\n"
            + "ground_tilt_deg = [0.0, 5.0]\nsensor_noise = { std_n = 0.3, seed = 7 }\n";
        let s = parse(&text, &file())?;
        assert_eq!(s.name, "ok");
        assert_eq!(
            s.reference,
            Reference::Sine {
                amplitude: 0.02,
                period: 1.5,
                growth: 0.001
            }
        );
        assert_eq!(s.gains.com, Some(0.1));
        assert_eq!(s.disturbances.payload.as_ref().map(|p| p.mass), Some(0.5));
        assert_eq!(
            s.model,
            ModelFile::File(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"))
        );
        assert_eq!(s.stabilizer, StabilizerChoice::On);
        Ok(())
    }

    /// The repository's folder of the paper's experiments as scenario files.
    fn experiments(robot: &str) -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/experiments")
            .join(robot)
    }

    #[test]
    fn the_experiment_files_parse_with_their_values() -> Result<(), ScenarioError> {
        let hoap3 = |name: &str| load(&experiments("hoap3").join(format!("{name}.toml")));
        let s = hoap3("stability-paper")?;
        assert_eq!((s.name.as_str(), s.duration), ("stability-paper", 40.0));
        assert_eq!(
            s.reference,
            Reference::Sine {
                amplitude: 0.0,
                period: 1.5,
                growth: 0.01
            }
        );
        assert_eq!(s.gains.com, Some(0.0005));
        assert_eq!(s.solver.feedforward, Some(false));
        assert_eq!(s.stabilizer, StabilizerChoice::On);
        assert!(s
            .robot
            .is_some_and(|r| r.ends_with("models/hoap3.robot.toml")));
        assert!(matches!(&s.model, ModelFile::File(p) if p.ends_with("models/hoap3.urdf")));
        assert!(s.config.ends_with("models/hoap3.toml"));
        let s = hoap3("slope")?;
        assert_eq!(s.duration, 16.0);
        assert_eq!(s.disturbances.ground_tilt_deg, Some([12.0, 0.0]));
        assert_eq!(
            (s.disturbances.tilt_start, s.disturbances.tilt_ramp),
            (Some(1.0), Some(12.0))
        );
        // Walks take the robot's [sim.walk] (models/hoap3.robot.toml).
        let walk = Reference::Walk {
            step_length: 0.03,
            step_height: 0.02,
            period: 3.0,
            double_support: 0.5,
            start_ramp: 2.0,
            com_sway: 1.0,
            com_drop: 0.01,
        };
        let s = hoap3("walk-slope")?;
        assert_eq!((s.duration, &s.reference), (40.0, &walk));
        assert_eq!(
            s.disturbances.slope,
            Some(Slope {
                deg: 5.0,
                start_x: 0.30
            })
        );
        assert!(s.check_reduced_plant().is_err());
        let s = hoap3("walk-payload")?;
        assert_eq!((s.duration, &s.reference), (20.0, &walk));
        assert_eq!(
            s.disturbances.payload,
            Some(Payload {
                mass: 0.5,
                position: [0.0; 3],
                link: Some("R_HAND".into())
            })
        );
        assert_eq!(
            (hoap3("walk")?.duration, hoap3("walk")?.reference),
            (60.0, walk)
        );
        assert_eq!(
            (hoap3("stand")?.duration, hoap3("stand")?.reference),
            (10.0, Reference::Stance)
        );
        // The G1's walks take its own pattern; its URDF is only in Python's reach.
        let g1 = load(&experiments("g1").join("walk.toml"))?;
        assert_eq!(
            g1.reference,
            Reference::Walk {
                step_length: 0.04,
                step_height: 0.03,
                period: 5.0,
                double_support: 0.6,
                start_ramp: 2.0,
                com_sway: 0.65,
                com_drop: 0.03,
            }
        );
        assert!(matches!(g1.model, ModelFile::Package { .. }));
        let e = g1.check_reduced_plant().err().map(|e| e.to_string());
        assert!(
            e.as_deref()
                .is_some_and(|e| e.contains("field `robot`") && e.contains("wbc-sim --scenario")),
            "{e:?}"
        );
        Ok(())
    }

    #[test]
    fn robot_and_model_together_are_refused() {
        let text = base().replace(
            "config = \"Cargo.toml\"\n",
            "config = \"Cargo.toml\"\nrobot = \"Cargo.toml\"\n",
        );
        let e = err(&text);
        assert_eq!(
            (e.field.as_deref(), e.place.map(|p| p.0)),
            (Some("model"), Some(3))
        );
        assert!(e.message.contains("not both"), "{e}");
        let e = err(&base().replace("config = \"Cargo.toml\"\n", ""));
        assert_eq!(e.field.as_deref(), Some("config"));
    }

    #[test]
    fn stabilizer_takes_a_bool_or_a_name() -> Result<(), ScenarioError> {
        for (value, choice) in [
            ("false", StabilizerChoice::Off),
            ("\"paper\"", StabilizerChoice::Paper),
            ("\"on\"", StabilizerChoice::On),
        ] {
            let text = base().replace("stabilizer = true", &format!("stabilizer = {value}"));
            assert_eq!(parse(&text, &file())?.stabilizer, choice);
        }
        let e = err(&base().replace("stabilizer = true", "stabilizer = \"printed\""));
        assert_eq!(
            (e.field.as_deref(), e.place.map(|p| p.0)),
            (Some("stabilizer"), Some(5))
        );
        let s = parse(&base().replace("stabilizer = true\n", ""), &file())?;
        assert_eq!(s.stabilizer, StabilizerChoice::On);
        Ok(())
    }

    #[test]
    fn a_slope_is_refused_by_the_reduced_plant_at_its_line() -> Result<(), ScenarioError> {
        let text = base() + "[disturbances]\nslope = { deg = 5.0, start_x = 0.3 }\n";
        let Err(e) = parse(&text, &file())?.check_reduced_plant() else {
            panic!("the reduced plant accepted a slope");
        };
        assert_eq!(
            (e.field.as_deref(), e.place),
            (Some("disturbances.slope"), Some((7, 1)))
        );
        assert!(e.message.contains("wbc-sim --scenario"), "{e}");
        let e = err(&(base() + "[disturbances]\nslope = { deg = 50.0, start_x = 0.3 }\n"));
        assert_eq!(e.field.as_deref(), Some("disturbances.slope.deg"));
        let e = err(&(base() + "[solver]\nfeedforward = false\ndamping = 1.0\n"));
        assert_eq!(e.field.as_deref(), Some("solver.damping"));
        Ok(())
    }

    #[test]
    fn wrong_type_names_line_and_field() {
        let e = err(&base().replace("duration = 2.0", "duration = \"2 s\""));
        assert_eq!(e.place.map(|p| p.0), Some(2));
        assert_eq!(e.field.as_deref(), Some("duration"));
        assert!(e.message.contains("expected f64"), "{e}");
        let e =
            err(&(base()
                + "[disturbances]\npayload = { mass = \"heavy\", position = [0, 0, 0] }\n"));
        assert_eq!(e.place.map(|p| p.0), Some(7));
        assert_eq!(e.field.as_deref(), Some("disturbances.payload.mass"));
    }

    #[test]
    fn disturbances_beyond_the_plants_bounds_are_refused_by_the_file() {
        // Each was accepted and made the run "fall" (exit 1) on a step refused
        // for a force of 1e300 N, or a ZMP printed with 300 digits.
        for (line, field) in [
            (
                "payload = { mass = 1e300, position = [0, 0, 0] }",
                "disturbances.payload.mass",
            ),
            (
                "payload = { mass = 1.0, position = [1e300, 0, 0] }",
                "disturbances.payload.position",
            ),
            ("com_offset = [1e300, 0.0, 0.0]", "disturbances.com_offset"),
            (
                "sensor_noise = { std_n = 1e300, seed = 1 }",
                "disturbances.sensor_noise.std_n",
            ),
            ("tilt_start = 1e300", "disturbances.tilt_start"),
            ("tilt_ramp = 1e300", "disturbances.tilt_ramp"),
        ] {
            let e = err(&(base() + "[disturbances]\n" + line + "\n"));
            assert_eq!(e.field.as_deref(), Some(field), "{line}: {e}");
            assert_eq!(e.place.map(|p| p.0), Some(7), "{line}: {e}");
            // The value as written, not in 301 digits.
            if !line.contains('[') {
                assert!(
                    e.message.starts_with("1e300 is out of range"),
                    "{line}: {e}"
                );
            }
        }
        let fits = "[disturbances]\npayload = { mass = 1e6, position = [1e4, 0, 0] }\n\
                    sensor_noise = { std_n = 1e6, seed = 1 }\ntilt_start = 1e9\n";
        assert!(parse(&(base() + fits), &file()).is_ok());
    }

    #[test]
    fn a_name_too_long_for_a_folder_is_refused() {
        let named =
            |n: usize| base().replace("name = \"ok\"", &format!("name = \"{}\"", "x".repeat(n)));
        let e = err(&named(MAX_NAME + 1));
        assert_eq!(e.place.map(|p| p.0), Some(1));
        assert_eq!(e.field.as_deref(), Some("name"));
        assert!(e.message.contains("at most 128"), "{e}");
        let fits = parse(&named(MAX_NAME), &file()).map(|s| s.name.len());
        assert_eq!(fits.ok(), Some(MAX_NAME));
    }

    #[test]
    fn the_name_of_the_batch_table_is_refused() {
        let e = err(&base().replace("name = \"ok\"", "name = \"summary.csv\""));
        assert_eq!(
            (e.place.map(|p| p.0), e.field.as_deref()),
            (Some(1), Some("name"))
        );
        assert!(e.message.contains("table"), "{e}");
        let near = base().replace("name = \"ok\"", "name = \"summary.csv2\"");
        assert_eq!(
            parse(&near, &file()).map(|s| s.name).ok().as_deref(),
            Some("summary.csv2")
        );
    }

    #[test]
    fn missing_field_is_named() {
        let e = err(&base().replace("duration = 2.0\n", ""));
        assert_eq!(e.field.as_deref(), Some("duration"));
        assert_eq!(e.place.map(|p| p.0), Some(1));
        let e = err(&(base() + "\n[disturbances]\npayload = { mass = 1.0 }\n"));
        assert_eq!(e.field.as_deref(), Some("disturbances.payload.position"));
        assert_eq!(e.place.map(|p| p.0), Some(8));
        let e = err(&(base() + "[reference]\namplitude = 1.0\n"));
        assert_eq!(e.field.as_deref(), Some("reference.kind"));
        assert_eq!(e.place.map(|p| p.0), Some(6));
    }

    #[test]
    fn unknown_key_is_named() {
        let e = err(&(base() + "durration = 3\n"));
        assert_eq!(e.field.as_deref(), Some("durration"));
        assert_eq!(e.place, Some((6, 1)));
        let e =
            err(&(base() + "[disturbances]\nsensor_noise = { std_n = 1.0, seed = 1, mean = 2 }\n"));
        assert_eq!(e.field.as_deref(), Some("disturbances.sensor_noise.mean"));
        let e = err(&(base() + "[reference]\nkind = \"sine\"\nstep_length = 0.1\n"));
        assert_eq!(e.field.as_deref(), Some("reference.step_length"));
        assert_eq!(e.place.map(|p| p.0), Some(8));
        assert!(e.message.contains("amplitude"), "{e}");
    }

    #[test]
    fn values_are_checked() {
        let e = err(&base().replace("duration = 2.0", "duration = -1.0"));
        assert_eq!(
            (e.field.as_deref(), e.place.map(|p| p.0)),
            (Some("duration"), Some(2))
        );
        let e = err(&base().replace("\"ok\"", "\"../up\""));
        assert_eq!(e.field.as_deref(), Some("name"));
        let e = err(&base().replace("model = \"Cargo.toml\"", "model = \"missing.urdf\""));
        assert_eq!(
            (e.field.as_deref(), e.place.map(|p| p.0)),
            (Some("model"), Some(3))
        );
        assert!(e.message.contains("missing.urdf"), "{e}");
        let e = err(&(base() + "[reference]\nkind = \"jump\"\n"));
        assert_eq!(
            (e.field.as_deref(), e.place.map(|p| p.0)),
            (Some("reference.kind"), Some(7))
        );
    }

    #[test]
    fn display_names_file_line_and_field() {
        let e = err(&base().replace("duration = 2.0", "duration = true"));
        let shown = e.to_string();
        assert!(shown.starts_with("scenario "), "{shown}");
        assert!(
            shown.contains("scenario.toml:2:12: field `duration`: "),
            "{shown}"
        );
    }
}
