//! `[[stack]]`: the ordered levels of the hierarchy and their tasks.
//!
//! ```toml
//! [[stack]]                       # highest priority first
//! name = "relative_feet_pose"
//! tasks = [{ kind = "relative_frame_pose", frame = "L_FOOT" }]
//! ```
//!
//! A task's `gain` defaults to the `[gains]` entry of its kind (the paper's
//! four kinds) and is required for the others; `weight` (default 1) scales
//! its rows against the other tasks of its level. When `[[stack]]` is absent
//! the paper's four levels (section 2.3) are used: [`paper_stack`].

use serde::{Deserialize, Serialize};

use super::{ConfigError, ControllerConfig, Gains};

/// One level of the stack: tasks solved together, below every level before it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelConfig {
    /// Shown in telemetry and logs; its first task takes it by default.
    pub name: String,
    pub tasks: Vec<TaskConfig>,
}

/// One task of a level: its kind (a name of the task registry) and parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskConfig {
    /// `relative_frame_pose`, `com`, `orientation`, `frame_pose`,
    /// `frame_position`, `frame_orientation`, `posture`, `joint_limits`, or a
    /// kind registered with `TaskRegistry::register`.
    pub kind: String,
    /// Name in telemetry and logs; by default the level's name for its first
    /// task, `<level>.<kind>` for the others.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The frame the task moves, for the kinds that have one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// Share of the error closed per period, in [0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain: Option<f64>,
    /// Weight of the task's rows inside its level, > 0.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub weight: f64,
    /// Joints of a `posture` task (all when absent: a joint-space posture).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<Vec<String>>,
    /// A fixed target: frame kinds `[x, y, z]` and/or roll-pitch-yaw (pose:
    /// all six), `com` `[x, y, z]`, `posture` one value per joint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<Vec<f64>>,
}

fn one() -> f64 {
    1.0
}

fn is_one(w: &f64) -> bool {
    *w == 1.0
}

impl TaskConfig {
    /// A task of `kind` with every parameter left to its default.
    pub fn new(kind: &str) -> Self {
        TaskConfig {
            kind: kind.to_string(),
            name: None,
            frame: None,
            gain: None,
            weight: 1.0,
            joints: None,
            target: None,
        }
    }

    /// The gain from `[gains]` for the paper's four kinds.
    pub fn default_gain(&self, gains: &Gains) -> Option<f64> {
        match self.kind.as_str() {
            "relative_frame_pose" => Some(gains.relative_feet_pose),
            "com" => Some(gains.com),
            "orientation" => Some(gains.body_orientation),
            "joint_limits" => Some(gains.joint_limits),
            _ => None,
        }
    }
}

/// The paper's stack (section 2.3): relative feet pose, CoM, body
/// orientation, joint limits, each alone at its level, gains from `[gains]`.
pub fn paper_stack(config: &ControllerConfig) -> Vec<LevelConfig> {
    let with_frame = |kind: &str, frame: &str| TaskConfig {
        frame: Some(frame.to_string()),
        ..TaskConfig::new(kind)
    };
    let f = &config.frames;
    [
        (
            "relative_feet_pose",
            with_frame("relative_frame_pose", &f.left_foot),
        ),
        ("com", TaskConfig::new("com")),
        ("body_orientation", with_frame("orientation", &f.body)),
        ("joint_limits", TaskConfig::new("joint_limits")),
    ]
    .into_iter()
    .map(|(name, task)| LevelConfig {
        name: name.to_string(),
        tasks: vec![task],
    })
    .collect()
}

/// The name of task `t` of `level`.
pub fn task_name(level: &LevelConfig, t: usize) -> String {
    match &level.tasks[t].name {
        Some(n) => n.clone(),
        None if t == 0 => level.name.clone(),
        None => format!("{}.{}", level.name, level.tasks[t].kind),
    }
}

/// Whether a gain is a share of the error closed per period, in [0, 1].
pub(crate) fn gain_ok(gain: f64) -> bool {
    gain.is_finite() && (0.0..=1.0).contains(&gain)
}

/// Why a gain is refused.
pub(crate) const GAIN_RULE: &str = "must be in [0, 1] (share of the error closed per period)";

/// Whether a task's weight, which scales its rows in its level, is positive.
pub(crate) fn weight_ok(weight: f64) -> bool {
    weight.is_finite() && weight > 0.0
}

/// The checks that need no model: names, gains, weights, counts.
pub(crate) fn validate(stack: &[LevelConfig], gains: &Gains) -> Result<(), ConfigError> {
    let bad = |field: String, reason: &str| {
        Err(ConfigError::Invalid {
            field,
            reason: reason.to_string(),
        })
    };
    let mut names = std::collections::BTreeSet::new();
    for (l, level) in stack.iter().enumerate() {
        if level.name.is_empty() {
            return bad(format!("stack[{l}].name"), "must not be empty");
        }
        if level.tasks.is_empty() {
            return bad(
                format!("stack[{l}].tasks"),
                "a level needs at least one task",
            );
        }
        for (t, task) in level.tasks.iter().enumerate() {
            let field = |k: &str| format!("stack[{l}].tasks[{t}].{k}");
            // A gain the kind needs and lacks is refused once the kind is known.
            match task.gain.or(task.default_gain(gains)) {
                Some(g) if !gain_ok(g) => return bad(field("gain"), GAIN_RULE),
                _ => {}
            }
            if !weight_ok(task.weight) {
                return bad(field("weight"), "must be positive");
            }
            if task
                .target
                .as_ref()
                .is_some_and(|v| v.iter().any(|x| !x.is_finite()))
            {
                return bad(field("target"), "must be finite");
            }
            let name = task_name(level, t);
            if !names.insert(name.clone()) {
                return Err(ConfigError::Invalid {
                    field: field("name"),
                    reason: format!("task name '{name}' is used twice in the stack"),
                });
            }
        }
    }
    Ok(())
}
