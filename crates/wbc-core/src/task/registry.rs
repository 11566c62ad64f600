//! Task kinds by name: how a `[[stack]]` task becomes a [`Task`].
//!
//! Adding a kind is one builder function registered under a name
//! (docs/design.md, "Adding a task kind"); the controller builds every
//! configured task through the registry it is given.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::{
    ComTask, FrameTask, FrameTaskKind, JointLimitsTask, OrientationTask, PostureTask,
    RelativeFramePoseTask, Task,
};
use crate::config::{ConfigError, ControllerConfig, TaskConfig};
use crate::model::{FrameId, Model};

/// What a builder sees: the model, the whole configuration and its task.
pub struct BuildContext<'a> {
    pub model: &'a Model,
    pub config: &'a ControllerConfig,
    pub task: &'a TaskConfig,
    /// Where the task is in the configuration, e.g. `stack[1].tasks[0]`.
    pub path: &'a str,
}

impl BuildContext<'_> {
    /// The dotted field of key `key` of this task, for error messages.
    pub fn field(&self, key: &str) -> String {
        format!("{}.{key}", self.path)
    }

    /// A refusal of this task's `key`.
    pub fn invalid(&self, key: &str, reason: impl Into<String>) -> ConfigError {
        ConfigError::Invalid {
            field: self.field(key),
            reason: reason.into(),
        }
    }

    /// The task's `frame`, required and in the model.
    pub fn frame(&self) -> Result<FrameId, ConfigError> {
        let name = self.task.frame.as_deref().ok_or_else(|| {
            self.invalid("frame", format!("required by kind '{}'", self.task.kind))
        })?;
        self.model
            .frame(name)
            .map_err(|e| ConfigError::UnknownFrame {
                field: self.field("frame"),
                frame: name.to_string(),
                hint: e.hint,
            })
    }

    /// The task's `target`, of `len` values when given.
    pub fn target(&self, len: usize) -> Result<Option<&[f64]>, ConfigError> {
        match &self.task.target {
            Some(v) if v.len() != len => Err(self.invalid(
                "target",
                format!(
                    "kind '{}' takes {len} values, got {}",
                    self.task.kind,
                    v.len()
                ),
            )),
            other => Ok(other.as_deref()),
        }
    }

    /// Refuses the parameters this kind does not read, among `frame`,
    /// `joints` and `target`, so that a misplaced key is not silently ignored.
    pub fn only(&self, used: &[&str]) -> Result<(), ConfigError> {
        let t = self.task;
        for (key, given) in [
            ("frame", t.frame.is_some()),
            ("joints", t.joints.is_some()),
            ("target", t.target.is_some()),
        ] {
            if given && !used.contains(&key) {
                return Err(self.invalid(key, format!("kind '{}' has no {key}", t.kind)));
            }
        }
        Ok(())
    }

    /// Model index of joint `name`, for this task's `joints`.
    pub fn joint(&self, name: &str) -> Result<usize, ConfigError> {
        self.model
            .joint_index(name)
            .ok_or_else(|| ConfigError::UnknownJoint {
                field: self.field("joints"),
                joint: name.to_string(),
                hint: self.model.joint_hint(name),
            })
    }
}

/// Builds one task from its configuration.
pub type TaskBuilder = fn(&BuildContext) -> Result<Box<dyn Task>, ConfigError>;

/// The task kinds a controller knows, by name.
#[derive(Clone)]
pub struct TaskRegistry {
    kinds: Vec<(String, TaskBuilder)>,
}

impl Default for TaskRegistry {
    fn default() -> Self {
        Self::builtin()
    }
}

impl std::fmt::Debug for TaskRegistry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.kinds()).finish()
    }
}

impl TaskRegistry {
    /// The built-in kinds.
    pub fn builtin() -> Self {
        let mut r = TaskRegistry { kinds: Vec::new() };
        r.register("relative_frame_pose", relative_frame_pose)
            .register("com", com)
            .register("orientation", orientation)
            .register("frame_pose", |c| frame(c, FrameTaskKind::Pose))
            .register("frame_position", |c| frame(c, FrameTaskKind::Position))
            .register("frame_orientation", |c| {
                frame(c, FrameTaskKind::Orientation)
            })
            .register("posture", posture)
            .register("joint_limits", joint_limits);
        r
    }

    /// Adds kind `kind` (or replaces the builder of a kind of that name).
    pub fn register(&mut self, kind: &str, build: TaskBuilder) -> &mut Self {
        match self.kinds.iter_mut().find(|(k, _)| k == kind) {
            Some(slot) => slot.1 = build,
            None => self.kinds.push((kind.to_string(), build)),
        }
        self
    }

    /// The kinds' names, in registration order.
    pub fn kinds(&self) -> impl Iterator<Item = &str> {
        self.kinds.iter().map(|(k, _)| k.as_str())
    }

    /// The task `ctx.task` describes; an unknown kind is refused with the
    /// nearest known ones.
    pub fn build(&self, ctx: &BuildContext) -> Result<Box<dyn Task>, ConfigError> {
        let kind = ctx.task.kind.as_str();
        match self.kinds.iter().find(|(k, _)| k == kind) {
            Some((_, build)) => build(ctx),
            None => Err(ctx.invalid(
                "kind",
                format!(
                    "unknown task kind '{kind}'{}",
                    crate::names::did_you_mean(kind, self.kinds())
                ),
            )),
        }
    }
}

fn vector(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

fn rpy(v: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(v[0], v[1], v[2])
}

fn relative_frame_pose(c: &BuildContext) -> Result<Box<dyn Task>, ConfigError> {
    c.only(&["frame"])?;
    Ok(Box::new(RelativeFramePoseTask::new(c.frame()?)))
}

fn com(c: &BuildContext) -> Result<Box<dyn Task>, ConfigError> {
    c.only(&["target"])?;
    Ok(Box::new(ComTask {
        target: c.target(3)?.map(vector),
    }))
}

fn orientation(c: &BuildContext) -> Result<Box<dyn Task>, ConfigError> {
    c.only(&["frame", "target"])?;
    let mut task = OrientationTask::new(c.frame()?);
    task.target = c.target(3)?.map(rpy);
    Ok(Box::new(task))
}

/// A frame task's `target`: `[x, y, z, roll, pitch, yaw]` for a pose, the
/// three values of its part otherwise; absent, the reference frame itself.
fn frame(c: &BuildContext, kind: FrameTaskKind) -> Result<Box<dyn Task>, ConfigError> {
    c.only(&["frame", "target"])?;
    let target = match kind {
        FrameTaskKind::Pose => c
            .target(6)?
            .map(|v| Isometry3::from_parts(Translation3::new(v[0], v[1], v[2]), rpy(&v[3..]))),
        FrameTaskKind::Position => c
            .target(3)?
            .map(|v| Isometry3::from_parts(vector(v).into(), UnitQuaternion::identity())),
        FrameTaskKind::Orientation => c
            .target(3)?
            .map(|v| Isometry3::from_parts(Translation3::identity(), rpy(v))),
    };
    let target = target.unwrap_or_else(Isometry3::identity);
    Ok(Box::new(FrameTask::new(
        c.frame()?,
        kind,
        target,
        c.model.nq(),
    )))
}

/// The comfort posture of `[joints.comfort]`, mid-range elsewhere (eq. 10).
fn comfort(c: &BuildContext) -> Result<Vec<f64>, ConfigError> {
    let model = c.model;
    let mut comfort = JointLimitsTask::new(model.lower_limits(), model.upper_limits()).comfort;
    for (name, &v) in &c.config.joints.comfort {
        let j = model
            .joint_index(name)
            .ok_or_else(|| ConfigError::UnknownJoint {
                field: "joints.comfort".into(),
                joint: name.clone(),
                hint: model.joint_hint(name),
            })?;
        let (lo, hi) = (model.lower_limits()[j], model.upper_limits()[j]);
        let (lo, hi) = (
            lo.max(-crate::controller::MAX_ABS_Q),
            hi.min(crate::controller::MAX_ABS_Q),
        );
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            return Err(ConfigError::Invalid {
                field: format!("joints.comfort.{name}"),
                reason: format!("{v} is outside the joint's range [{lo}, {hi}]"),
            });
        }
        comfort[j] = v;
    }
    Ok(comfort)
}

/// `joints` listed (at most six): an operational posture; absent: every
/// joint, joint-space. `target` defaults to the comfort posture.
fn posture(c: &BuildContext) -> Result<Box<dyn Task>, ConfigError> {
    c.only(&["joints", "target"])?;
    let comfort = comfort(c)?;
    match &c.task.joints {
        None => {
            let target = match c.target(c.model.nq())? {
                Some(v) => v.to_vec(),
                None => comfort,
            };
            Ok(Box::new(PostureTask::all_joints(target)))
        }
        Some(names) => {
            let joints = names
                .iter()
                .map(|n| c.joint(n))
                .collect::<Result<Vec<_>, _>>()?;
            let target = match c.target(joints.len())? {
                Some(v) => v.to_vec(),
                None => joints.iter().map(|&j| comfort[j]).collect(),
            };
            PostureTask::new(joints, target)
                .map(|t| Box::new(t) as Box<dyn Task>)
                .ok_or_else(|| {
                    c.invalid(
                        "joints",
                        format!(
                            "lists 1 to {} joints (leave it out for all)",
                            super::MAX_TASK_DIM
                        ),
                    )
                })
        }
    }
}

fn joint_limits(c: &BuildContext) -> Result<Box<dyn Task>, ConfigError> {
    c.only(&[])?;
    let model = c.model;
    let mut task = JointLimitsTask::new(model.lower_limits(), model.upper_limits());
    task.comfort = comfort(c)?;
    Ok(Box::new(task))
}
