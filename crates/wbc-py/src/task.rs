//! `wbc.TaskHandle`: a task of a controller's stack, its target and gain.

use nalgebra::{Isometry3, Vector3};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use wbc_core::task::{
    ComTask, FrameTask, JointLimitsTask, OrientationTask, PostureTask, RelativeFramePoseTask,
};
use wbc_core::{Controller, TaskHandle, TaskId};

use crate::controller::{bounded_target, placement, rotation, to_config, PyController};
use crate::convert::{fixed, matrix, real, real_array, vector, Real};
use crate::errors::{config_error, invalid};

/// A task reached by its own type: what its target is follows from it.
#[derive(Clone, Copy)]
pub(crate) enum Typed {
    RelativeFramePose(TaskHandle<RelativeFramePoseTask>),
    Com(TaskHandle<ComTask>),
    Orientation(TaskHandle<OrientationTask>),
    Frame(TaskHandle<FrameTask>),
    Posture(TaskHandle<PostureTask>),
    JointLimits(TaskHandle<JointLimitsTask>),
}

impl Typed {
    /// The typed handle of task `name`, for the built-in kinds.
    pub(crate) fn of(ctrl: &Controller, name: &str) -> Option<(TaskId, Typed)> {
        let s = ctrl.stack();
        let typed = None
            .or_else(|| s.handle(name).map(Typed::RelativeFramePose))
            .or_else(|| s.handle(name).map(Typed::Com))
            .or_else(|| s.handle(name).map(Typed::Orientation))
            .or_else(|| s.handle(name).map(Typed::Frame))
            .or_else(|| s.handle(name).map(Typed::Posture))
            .or_else(|| s.handle(name).map(Typed::JointLimits))?;
        Some((s.id(name)?, typed))
    }
}

/// A task of a controller's stack, returned by `Controller.insert_task` and
/// `Controller.task`. Its `target` is what the task tracks: for the
/// reference-driven kinds (relative_frame_pose, com, orientation) `None`
/// means the reference (with the stabilizer's correction); setting one fixes it.
#[pyclass(name = "TaskHandle", module = "wbc", frozen)]
pub struct PyTaskHandle {
    pub(crate) ctrl: Py<PyController>,
    pub(crate) id: TaskId,
    pub(crate) typed: Typed,
    pub(crate) name: String,
}

fn gone(name: &str) -> PyErr {
    PyKeyError::new_err(format!("task '{name}' is no longer in the stack"))
}

/// A 4x4 placement of `iso`.
fn homogeneous<'py>(py: Python<'py>, iso: &Isometry3<f64>) -> Bound<'py, PyAny> {
    matrix(py, &iso.to_homogeneous()).into_any()
}

#[pymethods]
impl PyTaskHandle {
    /// The task's name in the stack, telemetry and logs.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    /// Its level, 0 the highest priority (levels move when others are inserted).
    #[getter]
    fn level(&self) -> PyResult<usize> {
        let c = self.ctrl.get().lock();
        c.ctrl
            .stack()
            .tasks()
            .iter()
            .find(|t| t.id() == self.id)
            .map(|t| t.level())
            .ok_or_else(|| gone(&self.name))
    }

    /// Share of its error closed per period, in [0, 1].
    #[getter]
    fn gain(&self) -> PyResult<f64> {
        let c = self.ctrl.get().lock();
        c.ctrl.stack().gain(self.id).ok_or_else(|| gone(&self.name))
    }

    #[setter]
    fn set_gain(&self, gain: &Bound<'_, PyAny>) -> PyResult<()> {
        let Real(gain) = real(gain, "gain")?;
        let mut c = self.ctrl.get().lock();
        c.ctrl
            .stack_mut()
            .set_gain(self.id, gain)
            .map_err(config_error)
    }

    /// The target: a 4x4 placement (frame kinds, relative_frame_pose), a (3,)
    /// CoM, a 3x3 rotation (orientation), the joints' values (posture), the
    /// comfort posture (joint_limits); `None` where the reference drives it.
    #[getter]
    fn target<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let c = self.ctrl.get().lock();
        let ctrl = c.ctrl.stack();
        let g = || gone(&self.name);
        Ok(match self.typed {
            Typed::RelativeFramePose(h) => ctrl
                .task(h)
                .ok_or_else(g)?
                .target
                .map(|t| homogeneous(py, &t)),
            Typed::Com(h) => ctrl
                .task(h)
                .ok_or_else(g)?
                .target
                .map(|t| vector(py, t.as_slice()).into_any()),
            Typed::Orientation(h) => ctrl
                .task(h)
                .ok_or_else(g)?
                .target
                .map(|t| matrix(py, t.to_rotation_matrix().matrix()).into_any()),
            Typed::Frame(h) => Some(homogeneous(py, &ctrl.task(h).ok_or_else(g)?.target)),
            Typed::Posture(h) => Some(vector(py, &ctrl.task(h).ok_or_else(g)?.target).into_any()),
            Typed::JointLimits(h) => {
                Some(vector(py, &ctrl.task(h).ok_or_else(g)?.comfort).into_any())
            }
        })
    }

    #[setter]
    fn set_target(&self, py: Python<'_>, target: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let mut c = self.ctrl.get().lock();
        set_target(&mut c.ctrl, self.typed, &self.name, py, target)
    }

    fn __repr__(&self) -> String {
        format!("TaskHandle(name={:?})", self.name)
    }
}

/// Sets the target of `typed` from a Python value (`None`: back to the
/// reference, for the kinds it drives).
pub(crate) fn set_target(
    ctrl: &mut Controller,
    typed: Typed,
    name: &str,
    py: Python<'_>,
    target: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let nq = ctrl.model().nq();
    let required = || invalid("target", format!("task '{name}' needs a target"));
    let g = || gone(name);
    match typed {
        Typed::RelativeFramePose(h) => {
            let t = target.map(|t| placement("target", t)).transpose()?;
            ctrl.task_mut(h).ok_or_else(g)?.target = t;
        }
        Typed::Com(h) => {
            let t = target
                .map(|t| {
                    let v = fixed(t, "target", &[3]).map_err(|e| to_config(py, e))?;
                    bounded_target("target", &v).map(|()| v)
                })
                .transpose()?
                .map(|v| Vector3::new(v[0], v[1], v[2]));
            ctrl.task_mut(h).ok_or_else(g)?.target = t;
        }
        Typed::Orientation(h) => {
            let t = target
                .map(|t| {
                    let v = fixed(t, "target", &[3, 3]).map_err(|e| to_config(py, e))?;
                    rotation("target", &v)
                })
                .transpose()?;
            ctrl.task_mut(h).ok_or_else(g)?.target = t;
        }
        Typed::Frame(h) => {
            let t = placement("target", target.ok_or_else(required)?)?;
            ctrl.task_mut(h).ok_or_else(g)?.target = t;
        }
        Typed::Posture(h) => {
            let task = ctrl.task_mut(h).ok_or_else(g)?;
            let n = task.target.len();
            let v = values(target.ok_or_else(required)?, n)?;
            task.target = v;
        }
        Typed::JointLimits(h) => {
            let v = values(target.ok_or_else(required)?, nq)?;
            ctrl.task_mut(h).ok_or_else(g)?.comfort = v;
        }
    }
    Ok(())
}

/// `n` finite values.
fn values(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<f64>> {
    let (v, shape) = real_array(obj, "target")?;
    if shape != [n] {
        return Err(invalid("target", format!("must have shape ({n},)")));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(invalid("target", "must be finite"));
    }
    bounded_target("target", &v)?;
    Ok(v)
}
