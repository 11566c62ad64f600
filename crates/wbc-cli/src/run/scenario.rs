//! Scenario files of `wbc run`: their TOML schema, and loading them with
//! errors that name the file, the line and the field.
//!
//! ```toml
//! name = "stability_sine"        # output folder name: letters, digits, _ - .
//! duration = 20.0                # s
//! model = "../models/hoap3.urdf" # relative to this file
//! config = "../models/hoap3.toml"
//! stabilizer = true
//!
//! [reference]                    # optional; stance when absent
//! kind = "sine"                  # "stance" | "sine" | "walk"
//! amplitude = 0.01               # sine: CoM x amplitude at t = 0, m (default 0.01)
//! period = 1.5                   # sine: s (default 1.5); walk: s per cycle (default 2.0)
//! growth = 0.002                 # sine: amplitude growth, m/s (default 0)
//! # walk: step_length (m, 0.03), step_height (m, 0.02), period (s per cycle of
//! #       two steps, 2.0), double_support (share of each half-cycle, 0.3),
//! #       start_ramp (s of sway before the first step, 2.0); the step width and
//! #       the CoM height are those of the initial stance.
//!
//! [gains]                        # optional overrides of the config's task gains
//! com = 0.05                     # relative_feet_pose, com, body_orientation, joint_limits
//!
//! [disturbances]                 # all optional
//! com_offset = [0.005, 0.0, 0.0] # m: the real CoM is off the model's
//! payload = { mass = 0.5, position = [0.0, 0.0, -0.05], link = "R_HAND_LINK" }
//!                                # kg, m: in `link`'s frame, else in the right-foot frame
//! ground_tilt_deg = [0.0, 5.0]   # roll, pitch: seen as a ZMP bias h tan(angle)
//! tilt_start = 2.0               # s: the tilt starts growing then (default 0)
//! tilt_ramp = 10.0               # s: and reaches its value after this long (default 0)
//! sensor_noise = { std_n = 0.3, seed = 7 }  # N, per force sensor
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::Spanned;
use wbc_core::reference::WalkParams;

use super::toml_path::key_path_at;
use crate::inputs::line_of;
use crate::reference::Reference;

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
}

impl Disturbances {
    /// Ground roll and pitch at time `t`, rad.
    pub fn tilt_at(&self, t: f64) -> [f64; 2] {
        let full = self.ground_tilt_deg.unwrap_or([0.0; 2]);
        let start = self.tilt_start.unwrap_or(0.0);
        let ramp = self.tilt_ramp.unwrap_or(0.0);
        let share = if t < start {
            0.0
        } else if ramp > 0.0 {
            ((t - start) / ramp).min(1.0)
        } else {
            1.0
        };
        full.map(|a| (a * share).to_radians())
    }
}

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
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Spanned<String>,
    duration: Spanned<f64>,
    model: Spanned<String>,
    config: Spanned<String>,
    stabilizer: bool,
    reference: Option<RawReference>,
    gains: Option<Spanned<GainOverrides>>,
    disturbances: Option<Spanned<Disturbances>>,
}

/// A scenario, checked, with its paths resolved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scenario {
    pub name: String,
    /// The scenario file.
    pub file: PathBuf,
    /// Line of `name` in the file (to point at duplicates).
    #[serde(skip)]
    pub name_line: usize,
    /// s.
    pub duration: f64,
    pub model: PathBuf,
    pub config: PathBuf,
    pub stabilizer: bool,
    pub reference: Reference,
    pub gains: GainOverrides,
    pub disturbances: Disturbances,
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
                format!("{x} is out of range: {expected}"),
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
                    "{name:?} cannot name an output folder: use letters, digits, '_', '-' and '.'"
                ),
            ));
        }
        let duration = self.number(
            &raw.duration,
            "duration",
            |x| x > 0.0 && x <= 86_400.0,
            "above 0 s, at most one day",
        )?;
        let model = self.path(&raw.model, "model")?;
        let config = self.path(&raw.config, "config")?;
        let reference = match &raw.reference {
            None => Reference::Stance,
            Some(r) => self.reference(r)?,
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
                            return Err(self.error(self.at(start, field), field, format!("{v} is out of range: a gain is a share of the error per period, 0 to 1")));
                        }
                    }
                }
                g
            }
        };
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
            file: self.file.to_path_buf(),
            name_line: line_of(self.text, raw.name.span().start),
            duration,
            model,
            config,
            stabilizer: raw.stabilizer,
            reference,
            gains,
            disturbances,
        })
    }

    fn disturbances(&self, d: &Disturbances, start: usize) -> Result<(), ScenarioError> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if let Some(c) = &d.com_offset {
            if !finite(c) {
                return Err(self.error(
                    self.at(start, "disturbances.com_offset"),
                    "disturbances.com_offset",
                    "values must be finite",
                ));
            }
        }
        if let Some(p) = &d.payload {
            if !(p.mass.is_finite() && p.mass > 0.0) {
                return Err(self.error(
                    self.at(start, "disturbances.payload.mass"),
                    "disturbances.payload.mass",
                    format!("{} is out of range: above 0 kg", p.mass),
                ));
            }
            if !finite(&p.position) {
                return Err(self.error(
                    self.at(start, "disturbances.payload.position"),
                    "disturbances.payload.position",
                    "values must be finite",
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
                if !(v.is_finite() && v >= 0.0) {
                    return Err(self.error(
                        self.at(start, field),
                        field,
                        format!("{v} is out of range: 0 s or more"),
                    ));
                }
            }
        }
        if let Some(n) = &d.sensor_noise {
            if !(n.std_n.is_finite() && n.std_n >= 0.0) {
                return Err(self.error(
                    self.at(start, "disturbances.sensor_noise.std_n"),
                    "disturbances.sensor_noise.std_n",
                    format!("{} is out of range: 0 N or more", n.std_n),
                ));
            }
        }
        Ok(())
    }

    fn reference(&self, r: &RawReference) -> Result<Reference, ScenarioError> {
        let kind_name = match r.kind.get_ref() {
            KindName::Stance => "stance",
            KindName::Sine => "sine",
            KindName::Walk => "walk",
        };
        let allowed: &[&str] = match r.kind.get_ref() {
            KindName::Stance => &[],
            KindName::Sine => &["amplitude", "period", "growth"],
            KindName::Walk => &[
                "step_length",
                "step_height",
                "period",
                "double_support",
                "start_ramp",
            ],
        };
        let given: [(&str, Option<usize>); 7] = [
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
        let num = |v: &Option<Spanned<f64>>,
                   field: &str,
                   default: f64,
                   ok: fn(f64) -> bool,
                   expected: &str| match v {
            None => Ok(default),
            Some(v) => self.number(v, &format!("reference.{field}"), ok, expected),
        };
        let walk = WalkParams::default();
        Ok(match r.kind.get_ref() {
            KindName::Stance => Reference::Stance,
            KindName::Sine => Reference::Sine {
                amplitude: num(
                    &r.amplitude,
                    "amplitude",
                    0.01,
                    |x| (0.0..=0.2).contains(&x),
                    "0 to 0.2 m",
                )?,
                period: num(
                    &r.period,
                    "period",
                    1.5,
                    |x| (1e-3..=1e6).contains(&x),
                    "1 ms to 1e6 s",
                )?,
                growth: num(
                    &r.growth,
                    "growth",
                    0.0,
                    |x| (0.0..=0.1).contains(&x),
                    "0 to 0.1 m/s",
                )?,
            },
            KindName::Walk => Reference::Walk {
                step_length: num(
                    &r.step_length,
                    "step_length",
                    walk.step_length,
                    |x| x.abs() <= 0.2,
                    "-0.2 to 0.2 m",
                )?,
                step_height: num(
                    &r.step_height,
                    "step_height",
                    walk.step_height,
                    |x| (0.0..=0.1).contains(&x),
                    "0 to 0.1 m",
                )?,
                period: num(
                    &r.period,
                    "period",
                    walk.period,
                    |x| (1e-3..=1e6).contains(&x),
                    "1 ms to 1e6 s",
                )?,
                double_support: num(
                    &r.double_support,
                    "double_support",
                    walk.double_support,
                    |x| (0.0..1.0).contains(&x),
                    "0 to below 1",
                )?,
                start_ramp: num(
                    &r.start_ramp,
                    "start_ramp",
                    walk.start_ramp,
                    |x| (0.0..=1e6).contains(&x),
                    "0 to 1e6 s",
                )?,
            },
        })
    }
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
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml")
        );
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
