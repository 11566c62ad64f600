//! The standard wbc telemetry channels, their JSON schemas, and
//! [`TelemetryLog`], which writes them.
//!
//! Every message has `t`, the controller time in s (its log time is the same
//! instant in ns). Vectors are objects `{x, y[, z]}` so that Foxglove plots
//! them by path, e.g. `/com.actual.x`. All quantities are SI (m, rad) and in
//! the right-foot sole frame, as everywhere in wbc. A value that is not finite
//! is written as `null` (JSON has no NaN).
//!
//! | topic | fields |
//! |---|---|
//! | `/joint_state` | `t`, `position[]`, `command[]` (model joint order; names in the schema description and the channel metadata `joint_names`) |
//! | `/com` | `t`, `desired{x,y,z}`, `actual{x,y,z}` |
//! | `/zmp` | `t`, `desired{x,y}`, `measured{x,y}`, `left{x,y}`, `right{x,y}` |
//! | `/stabilizer` | `t`, `zmp_error{x,y}`, `u{x,y}`, `com_correction{x,y,z}`, `tilt{x,y,z}`, `enabled` |
//! | `/task_errors` | `t`, `errors{<task>: []}`, `norms{<task>: n}` (task names in the schema and the channel metadata `task_names`) |
//! | `/margins` | `t`, `mx`, `my`, `mx_min`, `my_min`, `support_margin`, `support_margin_min` |

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde_json::{json, Value};

use super::messages::{self, schema_of};
use super::number::push_num;
use super::{ChannelId, LogError, LogOptions, McapLog};

/// Topic of the joint positions and commands.
pub const JOINT_STATE: &str = "/joint_state";
/// Topic of the centre of mass, desired and actual.
pub const COM: &str = "/com";
/// Topic of the zero-moment points.
pub const ZMP: &str = "/zmp";
/// Topic of the stabilizer's state and output.
pub const STABILIZER: &str = "/stabilizer";
/// Topic of the task errors of the stack.
pub const TASK_ERRORS: &str = "/task_errors";
/// Topic of the stability margins.
pub const MARGINS: &str = "/margins";

/// A generated schema with its description set (naming the joints or tasks
/// a channel is for).
fn with_description(mut schema: Value, description: String) -> String {
    schema["description"] = Value::String(description);
    schema.to_string()
}

/// The JSON schema of `/joint_state` for these joints (in model order).
pub fn joint_state_schema(joint_names: &[&str]) -> String {
    with_description(
        schema_of::<messages::JointState>(),
        format!(
            "Joint positions and commands [rad], one value per joint in this order: {}",
            joint_names.join(", ")
        ),
    )
}

/// The JSON schema of `/com`.
pub fn com_schema() -> String {
    schema_of::<messages::Com>().to_string()
}

/// The JSON schema of `/zmp`.
pub fn zmp_schema() -> String {
    schema_of::<messages::Zmp>().to_string()
}

/// The JSON schema of `/stabilizer`.
pub fn stabilizer_schema() -> String {
    schema_of::<messages::Stabilizer>().to_string()
}

/// The JSON schema of `/task_errors` for these tasks (in priority order):
/// the generated maps, with one named property per task.
pub fn task_errors_schema(task_names: &[&str]) -> String {
    let mut schema = schema_of::<messages::TaskErrors>();
    for (field, item) in [
        (
            "errors",
            json!({"type": "array", "items": {"type": "number"}}),
        ),
        ("norms", json!({"type": "number"})),
    ] {
        let properties: serde_json::Map<String, Value> = task_names
            .iter()
            .map(|n| ((*n).to_string(), item.clone()))
            .collect();
        schema["properties"][field]["properties"] = Value::Object(properties);
    }
    with_description(
        schema,
        format!(
            "Task errors, by task in priority order: {}",
            task_names.join(", ")
        ),
    )
}

/// The JSON schema of `/margins`.
pub fn margins_schema() -> String {
    schema_of::<messages::Margins>().to_string()
}

/// Appends `value` as a JSON string literal.
fn push_json_string(s: &mut String, value: &str) {
    s.push('"');
    for c in value.chars() {
        match c {
            '"' => s.push_str("\\\""),
            '\\' => s.push_str("\\\\"),
            '\n' => s.push_str("\\n"),
            '\r' => s.push_str("\\r"),
            '\t' => s.push_str("\\t"),
            c if u32::from(c) < 0x20 => {
                let _ = write!(s, "\\u{:04x}", u32::from(c));
            }
            c => s.push(c),
        }
    }
    s.push('"');
}

fn push_array(s: &mut String, values: &[f64]) {
    s.push('[');
    for (i, &v) in values.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        push_num(s, v);
    }
    s.push(']');
}

fn push_vec<const N: usize>(s: &mut String, v: &[f64; N]) {
    const AXES: [&str; 3] = ["\"x\":", "\"y\":", "\"z\":"];
    s.push('{');
    for (i, (&value, axis)) in v.iter().zip(AXES).enumerate() {
        if i > 0 {
            s.push(',');
        }
        s.push_str(axis);
        push_num(s, value);
    }
    s.push('}');
}

fn check_names(names: &[&str]) -> Result<(), LogError> {
    for (i, name) in names.iter().enumerate() {
        if name.is_empty() {
            return Err(LogError::BadName {
                name: String::new(),
                reason: "empty",
            });
        }
        if names[..i].contains(name) {
            return Err(LogError::BadName {
                name: (*name).to_string(),
                reason: "given twice",
            });
        }
    }
    Ok(())
}

/// The log time of controller time `t` (s) for a log whose time 0 is
/// `origin_ns`; `topic` names the channel in the error for a negative or
/// non-finite `t`.
pub fn log_time(topic: &'static str, origin_ns: u64, t: f64) -> Result<u64, LogError> {
    if !t.is_finite() || t < 0.0 {
        return Err(LogError::BadTime { topic, t });
    }
    // Saturates beyond ~584 years, which is not a controller time.
    Ok(origin_ns.saturating_add((t * 1e9).round() as u64))
}

/// The wall clock now, in ns since the Unix epoch (0 if the clock is before it).
pub fn unix_now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}

/// The channels of a [`TelemetryLog`].
#[derive(Debug, Clone, Copy)]
struct Channels {
    joint_state: ChannelId,
    com: ChannelId,
    zmp: ChannelId,
    stabilizer: ChannelId,
    task_errors: ChannelId,
    margins: ChannelId,
}

/// The joint and task layout of a [`TelemetryLog`]: what it was opened with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TelemetryNames {
    /// Joint names, in the order of `/joint_state` arrays.
    pub joints: Vec<String>,
    /// Task names, in the order of `/task_errors` arrays.
    pub tasks: Vec<String>,
}

/// The standard wbc channels on one [`McapLog`], written from plain slices.
///
/// Each method serialises its message into one reused buffer: once the buffer
/// has grown to the largest message, writing allocates nothing here.
#[derive(Debug)]
pub struct TelemetryLog {
    log: McapLog,
    channels: Channels,
    names: TelemetryNames,
    /// `"name":` of each task, escaped once.
    task_keys: Vec<String>,
    buf: String,
    /// Log time of controller time 0, in ns since the Unix epoch.
    time_origin_ns: u64,
}

impl TelemetryLog {
    /// Creates the file at `path` (default [`LogOptions`]) and opens the
    /// standard channels for these joints and tasks.
    pub fn create(
        path: impl AsRef<Path>,
        joint_names: &[&str],
        task_names: &[&str],
    ) -> Result<Self, LogError> {
        Self::create_with(path, LogOptions::default(), joint_names, task_names)
    }

    /// [`TelemetryLog::create`] with options.
    pub fn create_with(
        path: impl AsRef<Path>,
        options: LogOptions,
        joint_names: &[&str],
        task_names: &[&str],
    ) -> Result<Self, LogError> {
        // Refuse bad names before creating the file.
        check_names(joint_names)?;
        check_names(task_names)?;
        Self::open(
            McapLog::create_with(path, options)?,
            joint_names,
            task_names,
        )
    }

    /// Opens the standard channels on an existing log (which may carry other
    /// channels too, see [`TelemetryLog::log_mut`]).
    pub fn open(
        mut log: McapLog,
        joint_names: &[&str],
        task_names: &[&str],
    ) -> Result<Self, LogError> {
        check_names(joint_names)?;
        check_names(task_names)?;
        let list = |names: &[&str]| {
            let mut s = String::from("[");
            for (i, n) in names.iter().enumerate() {
                if i > 0 {
                    s.push(',');
                }
                push_json_string(&mut s, n);
            }
            s.push(']');
            s
        };
        let joint_meta = BTreeMap::from([("joint_names".to_string(), list(joint_names))]);
        let task_meta = BTreeMap::from([("task_names".to_string(), list(task_names))]);
        let channels = Channels {
            joint_state: log.channel_with_metadata(
                JOINT_STATE,
                "wbc.JointState",
                &joint_state_schema(joint_names),
                &joint_meta,
            )?,
            com: log.channel(COM, "wbc.Com", &com_schema())?,
            zmp: log.channel(ZMP, "wbc.Zmp", &zmp_schema())?,
            stabilizer: log.channel(STABILIZER, "wbc.Stabilizer", &stabilizer_schema())?,
            task_errors: log.channel_with_metadata(
                TASK_ERRORS,
                "wbc.TaskErrors",
                &task_errors_schema(task_names),
                &task_meta,
            )?,
            margins: log.channel(MARGINS, "wbc.Margins", &margins_schema())?,
        };
        let task_keys = task_names
            .iter()
            .map(|n| {
                let mut k = String::new();
                push_json_string(&mut k, n);
                k.push(':');
                k
            })
            .collect();
        let mut buf = String::new();
        // Room for a joint state message of a humanoid: no growth in the loop.
        buf.reserve(64 + 2 * 26 * joint_names.len().max(1));
        Ok(Self {
            log,
            channels,
            names: TelemetryNames {
                joints: joint_names.iter().map(|s| s.to_string()).collect(),
                tasks: task_names.iter().map(|s| s.to_string()).collect(),
            },
            task_keys,
            buf,
            time_origin_ns: 0,
        })
    }

    /// Sets the log time of controller time 0, in ns since the Unix epoch
    /// (default 0): with [`unix_now_ns`] at the start of a run, Foxglove shows
    /// the run at the date and hour it ran. Messages keep the controller time
    /// in their `t` field.
    pub fn set_time_origin_ns(&mut self, origin_ns: u64) {
        self.time_origin_ns = origin_ns;
    }

    /// The log time of controller time `t` (s), in ns; `topic` names the
    /// channel in the error for a negative or non-finite `t`.
    pub fn log_time_ns(&self, topic: &'static str, t: f64) -> Result<u64, LogError> {
        log_time(topic, self.time_origin_ns, t)
    }

    /// The joints and tasks this log was opened with.
    pub fn names(&self) -> &TelemetryNames {
        &self.names
    }

    /// The underlying log, e.g. to add channels of one's own.
    pub fn log_mut(&mut self) -> &mut McapLog {
        &mut self.log
    }

    /// Gives back the underlying log.
    pub fn into_inner(self) -> McapLog {
        self.log
    }

    /// See [`McapLog::flush`].
    pub fn flush(&mut self) -> Result<(), LogError> {
        self.log.flush()
    }

    /// See [`McapLog::finish`].
    pub fn finish(&mut self) -> Result<(), LogError> {
        self.log.finish()
    }

    fn begin(&mut self, t: f64) {
        self.buf.clear();
        self.buf.push_str("{\"t\":");
        push_num(&mut self.buf, t);
    }

    fn end(&mut self, channel: ChannelId, time_ns: u64) -> Result<(), LogError> {
        self.buf.push('}');
        self.log.write(channel, time_ns, self.buf.as_bytes())
    }

    /// `/joint_state`: measured positions and commands, in joint order.
    pub fn joint_state(
        &mut self,
        t: f64,
        position: &[f64],
        command: &[f64],
    ) -> Result<(), LogError> {
        let time = self.log_time_ns(JOINT_STATE, t)?;
        let n = self.names.joints.len();
        for (field, got) in [("position", position.len()), ("command", command.len())] {
            if got != n {
                return Err(LogError::Length {
                    topic: JOINT_STATE,
                    field,
                    expected: n,
                    got,
                });
            }
        }
        self.begin(t);
        self.buf.push_str(",\"position\":");
        push_array(&mut self.buf, position);
        self.buf.push_str(",\"command\":");
        push_array(&mut self.buf, command);
        self.end(self.channels.joint_state, time)
    }

    /// `/com`: desired and actual centre of mass.
    pub fn com(&mut self, t: f64, desired: &[f64; 3], actual: &[f64; 3]) -> Result<(), LogError> {
        let time = self.log_time_ns(COM, t)?;
        self.begin(t);
        self.buf.push_str(",\"desired\":");
        push_vec(&mut self.buf, desired);
        self.buf.push_str(",\"actual\":");
        push_vec(&mut self.buf, actual);
        self.end(self.channels.com, time)
    }

    /// `/zmp`: desired, measured (both feet), and each foot's own.
    pub fn zmp(
        &mut self,
        t: f64,
        desired: &[f64; 2],
        measured: &[f64; 2],
        left: &[f64; 2],
        right: &[f64; 2],
    ) -> Result<(), LogError> {
        let time = self.log_time_ns(ZMP, t)?;
        self.begin(t);
        for (key, v) in [
            (",\"desired\":", desired),
            (",\"measured\":", measured),
            (",\"left\":", left),
            (",\"right\":", right),
        ] {
            self.buf.push_str(key);
            push_vec(&mut self.buf, v);
        }
        self.end(self.channels.zmp, time)
    }

    /// `/stabilizer`: ZMP error, NPID output, CoM and body corrections, and
    /// the feet's compliance (roll and pitch, left then right) and height
    /// offset.
    #[allow(clippy::too_many_arguments)]
    pub fn stabilizer(
        &mut self,
        t: f64,
        zmp_error: &[f64; 2],
        u: &[f64; 2],
        com_correction: &[f64; 3],
        tilt: &[f64; 3],
        enabled: bool,
        feet: (&[[f64; 2]; 2], f64),
    ) -> Result<(), LogError> {
        let time = self.log_time_ns(STABILIZER, t)?;
        self.begin(t);
        self.buf.push_str(",\"zmp_error\":");
        push_vec(&mut self.buf, zmp_error);
        self.buf.push_str(",\"u\":");
        push_vec(&mut self.buf, u);
        self.buf.push_str(",\"com_correction\":");
        push_vec(&mut self.buf, com_correction);
        self.buf.push_str(",\"tilt\":");
        push_vec(&mut self.buf, tilt);
        self.buf.push_str(",\"enabled\":");
        self.buf.push_str(if enabled { "true" } else { "false" });
        let (compliance, offset) = feet;
        self.buf.push_str(",\"foot_compliance_left\":");
        push_vec(&mut self.buf, &compliance[0]);
        self.buf.push_str(",\"foot_compliance_right\":");
        push_vec(&mut self.buf, &compliance[1]);
        self.buf.push_str(",\"foot_height_offset\":");
        push_num(&mut self.buf, offset);
        self.end(self.channels.stabilizer, time)
    }

    /// `/task_errors`: one error vector per task, in the order of the task
    /// names; the norms are computed here.
    pub fn task_errors(&mut self, t: f64, errors: &[&[f64]]) -> Result<(), LogError> {
        let time = self.log_time_ns(TASK_ERRORS, t)?;
        if errors.len() != self.task_keys.len() {
            return Err(LogError::Length {
                topic: TASK_ERRORS,
                field: "errors",
                expected: self.task_keys.len(),
                got: errors.len(),
            });
        }
        self.begin(t);
        self.buf.push_str(",\"errors\":{");
        for (i, (key, e)) in self.task_keys.iter().zip(errors).enumerate() {
            if i > 0 {
                self.buf.push(',');
            }
            self.buf.push_str(key);
            push_array(&mut self.buf, e);
        }
        self.buf.push_str("},\"norms\":{");
        for (i, (key, e)) in self.task_keys.iter().zip(errors).enumerate() {
            if i > 0 {
                self.buf.push(',');
            }
            self.buf.push_str(key);
            push_num(&mut self.buf, e.iter().map(|v| v * v).sum::<f64>().sqrt());
        }
        self.buf.push('}');
        self.end(self.channels.task_errors, time)
    }

    /// `/margins`: the paper's margins `[mx, my, mx_min, my_min]`, the
    /// support margin `[now, min]` (`crate::support_margin`) and the minima
    /// by the robot's ZMP rule `[mx_min, my_min]`.
    pub fn margins(
        &mut self,
        t: f64,
        paper: [f64; 4],
        support: [f64; 2],
        robot: [f64; 2],
    ) -> Result<(), LogError> {
        let time = self.log_time_ns(MARGINS, t)?;
        self.begin(t);
        let [mx, my, mx_min, my_min] = paper;
        for (key, v) in [
            (",\"mx\":", mx),
            (",\"my\":", my),
            (",\"mx_min\":", mx_min),
            (",\"my_min\":", my_min),
            (",\"support_margin\":", support[0]),
            (",\"support_margin_min\":", support[1]),
            (",\"mx_min_robot\":", robot[0]),
            (",\"my_min_robot\":", robot[1]),
        ] {
            self.buf.push_str(key);
            push_num(&mut self.buf, v);
        }
        self.end(self.channels.margins, time)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::TestPath;
    use serde_json::Value;
    use std::collections::BTreeMap;

    const JOINTS: [&str; 3] = ["R_KN_joint", "L_KN_joint", "odd \"name\""];
    const TASKS: [&str; 4] = ["feet", "com", "orientation", "joint_limits"];

    fn write_steps(log: &mut TelemetryLog, steps: usize) -> Result<(), LogError> {
        let feet = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let com = [1e-3, -2e-3, 0.0];
        let orientation = [0.0; 3];
        let limits = [0.1, 0.2, 0.3];
        for i in 0..steps {
            let t = i as f64 * 1e-3;
            log.joint_state(t, &[0.1, 0.2, t], &[0.1, 0.2, f64::NAN])?;
            log.com(t, &[0.01, 0.0, 0.2], &[0.011, 0.0, 0.2])?;
            log.zmp(t, &[0.0; 2], &[1e-3, 0.0], &[0.0, 0.04], &[0.0, -0.04])?;
            let feet_state = (&[[0.01, -0.02], [0.0, 0.03]], 1e-3);
            log.stabilizer(
                t,
                &[1e-3, 0.0],
                &[2e-3, 0.0],
                &[0.0; 3],
                &[0.0; 3],
                true,
                feet_state,
            )?;
            log.task_errors(t, &[&feet, &com, &orientation, &limits])?;
            log.margins(
                t,
                [0.05, 0.03, 0.04, 0.02],
                [0.01, 0.005],
                [0.045, f64::NAN],
            )?;
        }
        Ok(())
    }

    #[test]
    fn schemas_are_json_and_name_their_fields() -> Result<(), serde_json::Error> {
        for schema in [
            joint_state_schema(&JOINTS),
            com_schema(),
            zmp_schema(),
            stabilizer_schema(),
            task_errors_schema(&TASKS),
            margins_schema(),
        ] {
            let v: Value = serde_json::from_str(&schema)?;
            assert_eq!(v["type"], "object");
            assert_eq!(v["properties"]["t"]["type"], "number");
        }
        let js: Value = serde_json::from_str(&joint_state_schema(&JOINTS))?;
        let description = js["description"].as_str().unwrap_or_default();
        assert!(description.contains("R_KN_joint, L_KN_joint, odd \"name\""));
        let te: Value = serde_json::from_str(&task_errors_schema(&TASKS))?;
        assert_eq!(
            te["properties"]["norms"]["properties"]["com"]["type"],
            "number"
        );
        Ok(())
    }

    #[test]
    fn telemetry_round_trip() -> Result<(), Box<dyn std::error::Error>> {
        let path = TestPath::new("telemetry");
        let mut log = TelemetryLog::create(&path.0, &JOINTS, &TASKS)?;
        write_steps(&mut log, 1)?;
        let warm = log.buf.capacity();
        write_steps(&mut log, 1499)?;
        assert_eq!(log.buf.capacity(), warm, "the message buffer is reused");
        log.finish()?;

        let bytes = std::fs::read(&path.0)?;
        let mut counts = BTreeMap::<String, usize>::new();
        let mut last = BTreeMap::<String, Value>::new();
        for m in mcap::MessageStream::new(&bytes)? {
            let m = m?;
            let v: Value = serde_json::from_slice(&m.data)?;
            let t = v["t"].as_f64().ok_or("no t")?;
            assert_eq!(m.log_time, (t * 1e9).round() as u64);
            *counts.entry(m.channel.topic.clone()).or_insert(0) += 1;
            if m.channel.topic == JOINT_STATE {
                let names = &m.channel.metadata["joint_names"];
                let names: Vec<String> = serde_json::from_str(names)?;
                assert_eq!(names, JOINTS);
            }
            last.insert(m.channel.topic.clone(), v);
        }
        for topic in [JOINT_STATE, COM, ZMP, STABILIZER, TASK_ERRORS, MARGINS] {
            assert_eq!(counts.get(topic), Some(&1500), "{topic}");
        }
        assert_eq!(last[JOINT_STATE]["command"][2], Value::Null, "NaN is null");
        assert_eq!(last[COM]["actual"]["x"], 0.011);
        assert_eq!(last[ZMP]["left"]["y"], 0.04);
        assert_eq!(last[STABILIZER]["enabled"], true);
        assert_eq!(last[STABILIZER]["u"]["x"], 2e-3);
        assert_eq!(last[TASK_ERRORS]["errors"]["com"][1], -2e-3);
        let norm = last[TASK_ERRORS]["norms"]["joint_limits"]
            .as_f64()
            .ok_or("no norm")?;
        assert!((norm - 0.14f64.sqrt()).abs() < 1e-12);
        assert_eq!(last[MARGINS]["my_min"], 0.02);
        assert_eq!(last[MARGINS]["mx_min_robot"], 0.045);
        assert_eq!(last[MARGINS]["my_min_robot"], Value::Null);
        assert_eq!(last[STABILIZER]["foot_compliance_left"]["y"], -0.02);
        assert_eq!(last[STABILIZER]["foot_compliance_right"]["y"], 0.03);
        assert_eq!(last[STABILIZER]["foot_height_offset"], 1e-3);
        Ok(())
    }

    #[test]
    fn layout_errors_are_reported() -> Result<(), Box<dyn std::error::Error>> {
        let path = TestPath::new("layout");
        let mut log = TelemetryLog::create(&path.0, &JOINTS, &TASKS)?;
        let e = log.joint_state(0.0, &[0.0; 3], &[0.0; 2]).err();
        assert!(matches!(
            e,
            Some(LogError::Length {
                field: "command",
                expected: 3,
                got: 2,
                ..
            })
        ));
        assert!(matches!(
            log.task_errors(0.0, &[&[0.0]]),
            Err(LogError::Length { .. })
        ));
        assert!(matches!(
            log.margins(f64::NAN, [0.0; 4], [0.0; 2], [0.0; 2]),
            Err(LogError::BadTime { .. })
        ));
        let dup = TelemetryLog::create(&path.0, &["a", "a"], &TASKS).err();
        assert!(matches!(dup, Some(LogError::BadName { .. })));
        Ok(())
    }
}
