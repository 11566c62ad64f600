//! The stack: ordered levels of tasks, each task with its name, gain and
//! weight, built from `[[stack]]` (crate::config::stack) through a
//! [`TaskRegistry`], and reached afterwards through typed handles.
//!
//! Levels are strictly prioritised (eq. 21-27); the tasks of one level are
//! stacked into one error of at most [`MAX_TASK_DIM`] rows, each task's rows
//! scaled by its weight. Joint-space tasks (eq. 9-10) make up the last
//! level, which closes the stack (eq. 26); their weighted errors add up.

use std::marker::PhantomData;

use nalgebra::{DMatrix, Vector3};

use crate::config::stack::{gain_ok, task_name, weight_ok, GAIN_RULE};
use crate::config::{ConfigError, ControllerConfig, LevelConfig};
use crate::model::{FrameId, Model};
use crate::task::{BuildContext, Targets, Task, TaskContext, TaskRegistry, MAX_TASK_DIM};
use crate::telemetry::{Telemetry, MAX_STACK};

/// A task of the stack, whatever its type; stable across insertions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TaskId(u32);

/// A task of the stack known to be a `T`: the task itself through
/// [`Stack::task`] and [`Stack::task_mut`], its gain through its id.
#[derive(Debug)]
pub struct TaskHandle<T> {
    id: TaskId,
    kind: PhantomData<fn() -> T>,
}

impl<T> Clone for TaskHandle<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for TaskHandle<T> {}

impl<T> TaskHandle<T> {
    pub fn id(&self) -> TaskId {
        self.id
    }
}

/// Which of the paper's telemetry vectors a task fills (its first task of
/// each of the three operational kinds in the configured stack).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    FeetPose,
    Com,
    BodyOrientation,
}

/// One task in the stack.
#[derive(Debug)]
pub struct StackTask {
    id: TaskId,
    name: String,
    level: usize,
    task: Box<dyn Task>,
    gain: f64,
    weight: f64,
    role: Option<Role>,
    /// `Task::jacobian_in_root_axes`, read once when the task joins the
    /// stack: the value checked is the one the step uses.
    root_axes: bool,
}

impl StackTask {
    pub fn id(&self) -> TaskId {
        self.id
    }
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Index of its level, 0 the highest priority.
    pub fn level(&self) -> usize {
        self.level
    }
    pub fn gain(&self) -> f64 {
        self.gain
    }
    pub fn weight(&self) -> f64 {
        self.weight
    }
    pub fn task(&self) -> &dyn Task {
        self.task.as_ref()
    }
}

/// Per level: its stacked error (gain-scaled, plus feedforward, weighted) and
/// Jacobian, filled by the stack each step for the solver; preallocated.
#[derive(Debug, Clone)]
pub struct LevelBuffers {
    pub(crate) errors: Vec<Vec<f64>>,
    pub(crate) jacobians: Vec<DMatrix<f64>>,
    pub(crate) rows: [usize; MAX_STACK],
    pub(crate) joint_space: [bool; MAX_STACK],
    pub(crate) count: usize,
}

impl LevelBuffers {
    pub(crate) fn new(nq: usize) -> Self {
        LevelBuffers {
            errors: (0..MAX_STACK)
                .map(|_| vec![0.0; nq.max(MAX_TASK_DIM)])
                .collect(),
            jacobians: (0..MAX_STACK)
                .map(|_| DMatrix::zeros(MAX_TASK_DIM, nq))
                .collect(),
            rows: [0; MAX_STACK],
            joint_space: [false; MAX_STACK],
            count: 0,
        }
    }
}

/// The ordered levels and their tasks.
#[derive(Debug)]
pub struct Stack {
    levels: Vec<String>,
    /// Ordered by level; a level's tasks are contiguous.
    tasks: Vec<StackTask>,
    next_id: u32,
    /// Drawn afresh at each change that may change the frames the tasks read
    /// (the stack built, a task inserted, removed or handed out to be
    /// changed), from one count for every stack: two stacks never share one,
    /// so a stack swapped for another is seen as a change too.
    revision: u64,
    /// A joint-space task's error before it is added to its level's.
    scratch: Vec<f64>,
    /// The model's frame count: a task reading a frame beyond it is refused.
    frames: usize,
    /// The structure of the model it was built for (`Model::structure`)
    /// and its name: a controller refuses another tree's stack.
    model: (u64, String),
    feedforward: [f64; MAX_TASK_DIM],
}

/// A revision no stack has had: see `Stack::revision`.
fn next_revision() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// The first frame `task` says it reads that a model of `frames` frames lacks.
fn unknown_frame_of(task: &dyn Task, frames: usize) -> Option<usize> {
    let f = task.frames()?.iter().find(|f| f.0 >= frames)?;
    Some(f.0)
}

impl Stack {
    /// The stack `config` declares (the paper's when it declares none), each
    /// task built by `registry`; errors name the field, e.g. `stack[1].tasks[0].frame`.
    pub fn build(
        model: &Model,
        config: &ControllerConfig,
        registry: &TaskRegistry,
    ) -> Result<Stack, ConfigError> {
        let levels: Vec<LevelConfig> = config.effective_stack();
        crate::config::stack::validate(&levels, &config.gains)?;
        let mut stack = Stack {
            levels: Vec::new(),
            tasks: Vec::new(),
            next_id: 0,
            revision: next_revision(),
            scratch: vec![0.0; model.nq()],
            frames: model.nframes(),
            model: (model.structure, model.name.clone()),
            feedforward: [0.0; MAX_TASK_DIM],
        };
        let mut roles: Vec<Role> = Vec::new();
        for (l, level) in levels.iter().enumerate() {
            for (t, spec) in level.tasks.iter().enumerate() {
                let path = format!("stack[{l}].tasks[{t}]");
                let ctx = BuildContext {
                    model,
                    config,
                    task: spec,
                    path: &path,
                };
                let task = registry.build(&ctx)?;
                task.check(model.nq())
                    .map_err(|reason| ConfigError::Invalid {
                        field: path.clone(),
                        reason,
                    })?;
                let role = match spec.kind.as_str() {
                    "relative_frame_pose" => Some(Role::FeetPose),
                    "com" => Some(Role::Com),
                    "orientation" => Some(Role::BodyOrientation),
                    _ => None,
                }
                .filter(|r| !roles.contains(r));
                roles.extend(role);
                let gain = spec
                    .gain
                    .or(spec.default_gain(&config.gains))
                    .ok_or_else(|| {
                        ctx.invalid("gain", "required for this kind (share in [0, 1])")
                    })?;
                let id = stack.fresh_id();
                stack.tasks.push(StackTask {
                    id,
                    name: task_name(level, t),
                    level: l,
                    root_axes: task.jacobian_in_root_axes(),
                    task,
                    gain,
                    weight: spec.weight,
                    role,
                });
            }
            stack.levels.push(level.name.clone());
        }
        stack
            .check(model.nq())
            .map_err(|(l, reason)| ConfigError::Invalid {
                field: format!("stack[{l}]"),
                reason,
            })?;
        Ok(stack)
    }

    fn fresh_id(&mut self) -> TaskId {
        self.next_id += 1;
        TaskId(self.next_id)
    }

    /// The shape rules: at most [`MAX_STACK`] levels and tasks, at most
    /// [`MAX_TASK_DIM`] rows per operational level, joint-space tasks only
    /// in the last level and alone there with their kind; the failing level.
    fn check(&self, nq: usize) -> Result<(), (usize, String)> {
        if self.levels.len() > MAX_STACK || self.tasks.len() > MAX_STACK {
            return Err((
                self.levels.len().min(MAX_STACK),
                format!("the stack holds at most {MAX_STACK} levels and {MAX_STACK} tasks"),
            ));
        }
        let last = self.levels.len().saturating_sub(1);
        for l in 0..self.levels.len() {
            let tasks = || self.tasks.iter().filter(move |t| t.level == l);
            let joint = tasks().filter(|t| t.task.is_joint_space()).count();
            // Saturating: a custom task's `dim` may be any number.
            let rows = tasks().fold(0usize, |n, t| n.saturating_add(t.task.dim()));
            if joint > 0 && (l != last || joint != tasks().count()) {
                return Err((
                    l,
                    "joint-space tasks (joint_limits, posture over every joint) close the stack: \
                     they make up the last level alone"
                        .into(),
                ));
            }
            if joint > 0 && tasks().any(|t| t.task.dim() != nq) {
                return Err((l, format!("a joint-space task has {nq} rows")));
            }
            if let Some(t) = tasks().find(|t| !turns_in_threes(t.root_axes, t.task.as_ref())) {
                return Err((l, format!("task '{}': {ROOT_AXES_ROWS}", t.name)));
            }
            if joint == 0 && !(1..=MAX_TASK_DIM).contains(&rows) {
                return Err((
                    l,
                    format!("an operational level has 1 to {MAX_TASK_DIM} rows, this one {rows}"),
                ));
            }
        }
        Ok(())
    }

    /// Level names, highest priority first.
    pub fn levels(&self) -> &[String] {
        &self.levels
    }

    /// Every task, in stack order (level by level).
    pub fn tasks(&self) -> &[StackTask] {
        &self.tasks
    }

    /// Task names in stack order: the index of a task in telemetry and logs.
    pub fn task_names(&self) -> impl Iterator<Item = &str> {
        self.tasks.iter().map(|t| t.name.as_str())
    }

    pub fn id(&self, name: &str) -> Option<TaskId> {
        self.tasks.iter().find(|t| t.name == name).map(|t| t.id)
    }

    /// The handle of task `name` if it is a `T`.
    pub fn handle<T: Task>(&self, name: &str) -> Option<TaskHandle<T>> {
        let t = self.tasks.iter().find(|t| t.name == name)?;
        t.task.as_ref().as_any().is::<T>().then_some(TaskHandle {
            id: t.id,
            kind: PhantomData,
        })
    }

    fn entry(&self, id: TaskId) -> Option<&StackTask> {
        self.tasks.iter().find(|t| t.id == id)
    }

    fn entry_mut(&mut self, id: TaskId) -> Option<&mut StackTask> {
        self.tasks.iter_mut().find(|t| t.id == id)
    }

    /// The task of `handle`; `None` once it is no longer in the stack.
    pub fn task<T: Task>(&self, handle: TaskHandle<T>) -> Option<&T> {
        self.entry(handle.id)?.task.as_ref().as_any().downcast_ref()
    }

    /// The task of `handle`, to change its target.
    pub fn task_mut<T: Task>(&mut self, handle: TaskHandle<T>) -> Option<&mut T> {
        self.revision = next_revision();
        self.entry_mut(handle.id)?
            .task
            .as_mut()
            .as_any_mut()
            .downcast_mut()
    }

    pub fn gain(&self, id: TaskId) -> Option<f64> {
        self.entry(id).map(|t| t.gain)
    }

    /// Sets a task's gain, in [0, 1].
    pub fn set_gain(&mut self, id: TaskId, gain: f64) -> Result<(), ConfigError> {
        let t = self.entry_mut(id).ok_or_else(|| ConfigError::Invalid {
            field: "task".into(),
            reason: "no such task in the stack".into(),
        })?;
        if !gain_ok(gain) {
            return Err(ConfigError::Invalid {
                field: format!("task '{}'", t.name),
                reason: format!("gain {GAIN_RULE}"),
            });
        }
        t.gain = gain;
        Ok(())
    }

    /// Inserts `task` as a new level at `level` (0 = highest priority; at most
    /// before the closing joint-space level). A joint-space task joins the
    /// closing level instead. `weight` > 0 scales it inside its level.
    pub fn insert<T: Task>(
        &mut self,
        level: usize,
        name: &str,
        task: T,
        gain: f64,
        weight: f64,
    ) -> Result<TaskHandle<T>, ConfigError> {
        let id = self.insert_boxed(level, name, Box::new(task), gain, weight)?;
        Ok(TaskHandle {
            id,
            kind: PhantomData,
        })
    }

    /// [`Stack::insert`] for a task whose type is known only at run time.
    pub fn insert_boxed(
        &mut self,
        level: usize,
        name: &str,
        task: Box<dyn Task>,
        gain: f64,
        weight: f64,
    ) -> Result<TaskId, ConfigError> {
        let bad = |reason: String| {
            Err(ConfigError::Invalid {
                field: format!("task '{name}'"),
                reason,
            })
        };
        if name.is_empty() || self.tasks.iter().any(|t| t.name == name) {
            return bad("a task needs a name not already in the stack".into());
        }
        if !gain_ok(gain) {
            return bad(format!("gain {GAIN_RULE}"));
        }
        if !weight_ok(weight) {
            return bad("weight must be positive".into());
        }
        let closing = self
            .tasks
            .last()
            .filter(|t| t.task.is_joint_space())
            .map(|t| t.level);
        let nq = self.scratch.len();
        let joint_space = task.is_joint_space();
        if joint_space && task.dim() != nq {
            return bad(format!("a joint-space task has {nq} rows"));
        }
        if !joint_space && !(1..=MAX_TASK_DIM).contains(&task.dim()) {
            return bad(format!("an operational task has 1 to {MAX_TASK_DIM} rows"));
        }
        if let Some(f) = unknown_frame_of(task.as_ref(), self.frames) {
            let frames = self.frames;
            return bad(format!("it reads frame {f}, the model has {frames}"));
        }
        if let Err(reason) = task.check(nq) {
            return bad(reason);
        }
        let root_axes = task.jacobian_in_root_axes();
        if !turns_in_threes(root_axes, task.as_ref()) {
            return bad(ROOT_AXES_ROWS.into());
        }
        let new_level = !joint_space || closing.is_none();
        if self.tasks.len() >= MAX_STACK || (new_level && self.levels.len() >= MAX_STACK) {
            return bad("the stack is full".into());
        }
        let id = self.fresh_id();
        let (at, new_level) = match (joint_space, closing) {
            (true, Some(l)) => (l, false),
            (true, None) => (self.levels.len(), true),
            (false, Some(l)) => (level.min(l), true),
            (false, None) => (level.min(self.levels.len()), true),
        };
        if new_level {
            for t in self.tasks.iter_mut().filter(|t| t.level >= at) {
                t.level += 1;
            }
            self.levels.insert(at, name.to_string());
        }
        let pos = self
            .tasks
            .iter()
            .position(|t| t.level > at)
            .unwrap_or(self.tasks.len());
        self.revision = next_revision();
        self.tasks.insert(
            pos,
            StackTask {
                id,
                name: name.to_string(),
                level: at,
                root_axes,
                task,
                gain,
                weight,
                role: None,
            },
        );
        Ok(id)
    }

    /// Takes task `id` out of the stack (and its level, if it was alone
    /// there); false when it is not in the stack.
    pub fn remove(&mut self, id: TaskId) -> bool {
        let Some(pos) = self.tasks.iter().position(|t| t.id == id) else {
            return false;
        };
        self.revision = next_revision();
        let level = self.tasks.remove(pos).level;
        if !self.tasks.iter().any(|t| t.level == level) {
            self.levels.remove(level);
            for t in self.tasks.iter_mut().filter(|t| t.level > level) {
                t.level -= 1;
            }
        }
        true
    }

    /// Changes whenever the frames the tasks read may have changed.
    pub(crate) fn revision(&self) -> u64 {
        self.revision
    }

    /// The name and frame count of the model the stack was built for, when
    /// `model` is another one.
    pub(crate) fn other_model(&self, model: &Model) -> Option<(&str, usize)> {
        (self.model.0 != model.structure).then_some((self.model.1.as_str(), self.frames))
    }

    /// Where the stack breaks its shape rules now (a task's fields changed
    /// through `task_mut`: its rows, its joints), and why: `check` and each
    /// task's own `Task::check`. Allocates only for the answer.
    pub(crate) fn misshapen(&self) -> Option<(String, String)> {
        let nq = self.scratch.len();
        if let Some((t, reason)) = self
            .tasks
            .iter()
            .find_map(|t| t.task.check(nq).err().map(|r| (t, r)))
        {
            return Some((format!("task '{}'", t.name), reason));
        }
        let (l, reason) = self.check(nq).err()?;
        let level = self.levels.get(l).map_or("", String::as_str);
        Some((format!("stack level {l} ('{level}')"), reason))
    }

    /// The first task reading a frame the model lacks (one changed through
    /// `task_mut`), and the frame.
    pub(crate) fn unknown_frame(&self, frames: usize) -> Option<(&str, usize)> {
        self.tasks
            .iter()
            .find_map(|t| unknown_frame_of(t.task.as_ref(), frames).map(|f| (t.name.as_str(), f)))
    }

    /// Calls `mark` with every frame a task reads ([`Task::frames`]); false
    /// when a task may read any frame.
    pub(crate) fn frames_read(&self, mut mark: impl FnMut(FrameId)) -> bool {
        let mut known = true;
        for t in &self.tasks {
            match t.task.frames() {
                Some(frames) => frames.iter().copied().for_each(&mut mark),
                None => known = false,
            }
        }
        known
    }

    /// Every task's error and Jacobian at this step into `out`, level by
    /// level: the error scaled by its gain plus, with `feedforward`, the
    /// target's displacement to `next` (operational tasks), then by its
    /// weight. The errors before any scaling go to `tel`, task by task.
    ///
    /// A task whose rows no longer fit its level (a `dim()` or
    /// `is_joint_space()` that changed without the stack being told) stops
    /// the evaluation: the stack's place and why, instead of a slice out of
    /// bounds.
    pub(crate) fn evaluate(
        &mut self,
        ctx: &TaskContext,
        next: &Targets,
        feedforward: bool,
        out: &mut LevelBuffers,
        tel: &mut Telemetry,
    ) -> Result<(), (String, String)> {
        let nq = ctx.model.nq();
        out.count = self.levels.len();
        let mut level = usize::MAX;
        let mut row = 0;
        for (k, entry) in self.tasks.iter_mut().enumerate() {
            let joint_space = entry.task.is_joint_space();
            if entry.level != level {
                level = entry.level;
                row = 0;
                out.joint_space[level] = joint_space;
            }
            let m = entry.task.dim();
            // The closing level's joint-space tasks are summed, nq rows each.
            let fits = if joint_space {
                m == nq && out.joint_space[level]
            } else {
                !out.joint_space[level] && m <= MAX_TASK_DIM.saturating_sub(row)
            };
            if !fits {
                let name = format!("task '{}'", entry.name);
                return Err(self.misshapen().unwrap_or_else(|| {
                    (
                        name,
                        format!(
                            "its {m} rows do not fit its level: a task's rows change only \
                             through Stack::task_mut"
                        ),
                    )
                }));
            }
            tel.task_levels[k] = level;
            // Read once: the loops below write through other references.
            let (gain, weight) = (entry.gain, entry.weight);
            if joint_space {
                let e = &mut self.scratch[..m];
                let mut j = out.jacobians[level].view_mut((0, 0), (0, nq));
                entry.task.compute(ctx, e, &mut j);
                tel.task_error_norms[k] = norm(e);
                tel.task_rows[k] = 0;
                let dst = &mut out.errors[level][..m];
                // The branches taken once, outside the loop, so that it vectorises.
                let weighted = weight != 1.0;
                let each = dst.iter_mut().zip(e.iter());
                // The level's first task is copied, so that one task alone is exact.
                match (row == 0, weighted) {
                    (true, false) => each.for_each(|(d, x)| *d = x * gain),
                    (true, true) => each.for_each(|(d, x)| *d = x * gain * weight),
                    (false, false) => each.for_each(|(d, x)| *d += x * gain),
                    (false, true) => each.for_each(|(d, x)| *d += x * gain * weight),
                }
                row = m;
            } else {
                let e = &mut out.errors[level][row..row + m];
                let mut j = out.jacobians[level].view_mut((row, 0), (m, nq));
                entry.task.compute(ctx, e, &mut j);
                match entry.role {
                    Some(Role::FeetPose) => tel.relative_feet_pose_error.copy_from_slice(&e[..6]),
                    Some(Role::Com) => tel.com_error.copy_from_slice(&e[..3]),
                    Some(Role::BodyOrientation) => {
                        tel.body_orientation_error.copy_from_slice(&e[..3])
                    }
                    None => {}
                }
                tel.task_errors[k][..m].copy_from_slice(e);
                tel.task_rows[k] = m;
                tel.task_error_norms[k] = norm(e);
                e.iter_mut().for_each(|x| *x *= gain);
                if feedforward {
                    let ff = &mut self.feedforward[..m];
                    entry.task.feedforward(ctx.targets, next, ff);
                    e.iter_mut().zip(ff.iter()).for_each(|(x, f)| *x += f);
                }
                if weight != 1.0 {
                    e.iter_mut().for_each(|x| *x *= weight);
                    j.iter_mut().for_each(|x| *x *= weight);
                }
                if entry.root_axes {
                    // Into the Jacobian's axes (Task::jacobian_in_root_axes).
                    let turn = ctx.data.placements[ctx.reference.0].rotation;
                    for v in e.chunks_exact_mut(3) {
                        let w = turn * Vector3::new(v[0], v[1], v[2]);
                        v.copy_from_slice(w.as_slice());
                    }
                }
                row += m;
            }
            out.rows[level] = row;
        }
        tel.stack_len = self.tasks.len();
        tel.level_count = self.levels.len();
        Ok(())
    }
}

/// Why a task fails [`turns_in_threes`].
const ROOT_AXES_ROWS: &str = "a task with its Jacobian in the root's axes has 3 or 6 rows";

/// The stack turns a root-axes task's error three rows at a time
/// (`Task::jacobian_in_root_axes`): such an operational task has 3 or 6 rows.
fn turns_in_threes(root_axes: bool, task: &dyn Task) -> bool {
    task.is_joint_space() || !root_axes || task.dim().is_multiple_of(3)
}

fn norm(e: &[f64]) -> f64 {
    e.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::TaskConfig;
    use crate::testing::hoap3;

    fn refused(edit: impl FnOnce(&mut ControllerConfig)) -> String {
        let (model, mut cfg) = hoap3();
        edit(&mut cfg);
        match Stack::build(&model, &cfg, &TaskRegistry::builtin()) {
            Ok(_) => panic!("accepted"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn errors_name_the_field() {
        let e = refused(|c| c.stack[1].tasks[0] = TaskConfig::new("comm"));
        assert!(
            e.contains("'stack[1].tasks[0].kind'") && e.contains("did you mean 'com'"),
            "{e}"
        );
        let e = refused(|c| c.stack[0].tasks[0].frame = Some("L_FOT".into()));
        assert!(
            e.contains("'stack[0].tasks[0].frame': unknown frame 'L_FOT'; did you mean 'L_FOOT'"),
            "{e}"
        );
        let e = refused(|c| c.stack[1].tasks[0].frame = Some("L_FOOT".into()));
        assert!(
            e.contains("'stack[1].tasks[0].frame'") && e.contains("no frame"),
            "{e}"
        );
        let e = refused(|c| c.stack[2].tasks[0].gain = Some(1.5));
        assert!(e.contains("'stack[2].tasks[0].gain'"), "{e}");
        let e = refused(|c| c.stack[0].tasks.push(TaskConfig::new("com")));
        assert!(e.contains("'stack[0]'") && e.contains("1 to 6 rows"), "{e}");
        let e = refused(|c| c.stack.swap(2, 3));
        assert!(e.contains("'stack[2]'") && e.contains("last level"), "{e}");
        let e = refused(|c| {
            c.stack[1].tasks.push(TaskConfig {
                name: Some("com".into()),
                ..TaskConfig::new("com")
            })
        });
        assert!(e.contains("used twice"), "{e}");
    }

    /// The levels the stack hands the solver: each root-axes task's Jacobian
    /// and error are its reference-frame ones turned by the right sole's
    /// rotation (the error after its gain and feedforward), the telemetry
    /// stays in the reference frame, and the hierarchy solves both alike.
    #[test]
    fn the_levels_are_the_reference_frames_turned_into_the_roots_axes() {
        use crate::com::com_jacobian;
        use crate::hierarchy::Hierarchy;
        use crate::jacobian::{frame_angular_jacobian, frame_jacobian};
        use crate::kinematics::forward_kinematics;
        use nalgebra::{Isometry3, UnitQuaternion, Vector3 as V3};

        let (model, cfg) = hoap3();
        let mut stack = Stack::build(&model, &cfg, &TaskRegistry::builtin()).expect("stack");
        let mut data = crate::Data::new(&model);
        // Hips turned and rolled: the right sole far from the root's axes.
        let mut q = vec![0.0; model.nq()];
        for (name, v) in [
            ("WAIST_R_LR_joint", 0.5),
            ("R_LR_R_LAA_joint", -0.3),
            ("WAIST_L_LR_joint", -0.2),
            ("R_LAA_R_LFE_joint", -0.4),
        ] {
            q[model.joint_index(name).expect(name)] = v;
        }
        forward_kinematics(&model, &mut data, &q).expect("fk");
        let rf = model.frame("R_FOOT").unwrap();
        let targets = Targets {
            left_in_right: Isometry3::new(V3::new(0.01, 0.1, 0.0), V3::new(0.0, 0.0, 0.1)),
            com: V3::new(0.01, 0.02, 0.2),
            body: UnitQuaternion::from_euler_angles(0.05, -0.02, 0.1),
            com_correction: V3::new(1e-3, -2e-3, 0.0),
            tilt: V3::new(0.0, 1e-3, 0.0),
        };
        let next = Targets {
            com: targets.com + V3::new(1e-4, 0.0, 0.0),
            ..targets
        };
        let ctx = TaskContext {
            model: &model,
            data: &data,
            q: &q,
            reference: rf,
            targets: &targets,
        };
        let mut out = LevelBuffers::new(model.nq());
        let mut tel = Telemetry::default();
        stack
            .evaluate(&ctx, &next, true, &mut out, &mut tel)
            .expect("the stack fits its levels");
        let turn = *data.placements()[rf.0].rotation.matrix();
        let nq = model.nq();
        let mut jr = DMatrix::zeros(6, nq);
        let mut jc = DMatrix::zeros(3, nq);
        let mut jo = DMatrix::zeros(3, nq);
        let body = model.frame("WAIST").unwrap();
        frame_jacobian(
            &model,
            &data,
            model.frame("L_FOOT").unwrap(),
            Some(rf),
            &mut jr,
        )
        .unwrap();
        com_jacobian(&model, &data, Some(rf), &mut jc).unwrap();
        frame_angular_jacobian(&model, &data, body, Some(rf), &mut jo).unwrap();
        let mut h_root = Hierarchy::new(nq, 0.01, 1e-10);
        let mut h_ref = h_root.clone();
        h_root.reset(&vec![true; nq]);
        h_ref.reset(&vec![true; nq]);
        for (k, j_ref) in [jr, jc, jo].iter().enumerate() {
            let t = &stack.tasks()[k];
            let m = j_ref.nrows();
            let mut ff = [0.0; MAX_TASK_DIM];
            t.task().feedforward(&targets, &next, &mut ff[..m]);
            // The telemetry's error, gain-scaled, plus the feedforward: the
            // level's error in the reference frame.
            let e_ref: Vec<f64> = (0..m)
                .map(|i| tel.task_errors[k][i] * t.gain() + ff[i])
                .collect();
            for b in (0..m).step_by(3) {
                let want_j = turn * j_ref.rows(b, 3);
                let got_j = out.jacobians[k].rows(b, 3);
                assert!(
                    (got_j - &want_j).amax() < 1e-12,
                    "level {k} Jacobian rows {b}.."
                );
                let want_e = turn * V3::from_column_slice(&e_ref[b..b + 3]);
                let got_e = V3::from_column_slice(&out.errors[k][b..b + 3]);
                assert!(
                    (got_e - want_e).amax() < 1e-15,
                    "level {k} error rows {b}.."
                );
            }
            h_root.push(out.jacobians[k].rows(0, m), &out.errors[k][..m]);
            h_ref.push(j_ref.as_view(), &e_ref);
        }
        assert!(tel.com_error.iter().any(|&x| x != 0.0));
        let diff = (h_root.dq() - h_ref.dq()).amax();
        assert!(diff < 1e-12, "{diff}");
        assert!(h_ref.dq().amax() > 1e-4, "a displacement worth comparing");
    }

    #[test]
    fn insertion_keeps_the_closing_level_last_and_handles_typed() {
        let (model, cfg) = hoap3();
        let mut stack = Stack::build(&model, &cfg, &TaskRegistry::builtin()).expect("stack");
        let com = crate::task::ComTask::default();
        let h = stack.insert(99, "com2", com, 0.1, 1.0).expect("insert");
        let names: Vec<&str> = stack.task_names().collect();
        assert_eq!(names[3..], ["com2", "joint_limits"]);
        assert!(stack.task_mut(h).is_some());
        assert!(stack.handle::<crate::task::PostureTask>("com2").is_none());
        assert!(stack.remove(h.id()));
        assert!(stack.task(h).is_none());
        assert_eq!(stack.levels().len(), 4);
    }
}
