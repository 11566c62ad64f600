//! `wbc.Controller`: the whole-body controller of the core, one step per call.

use std::sync::{Mutex, MutexGuard};

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyIndexError, PyKeyError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use wbc_core::config::TaskConfig;
use wbc_core::reference::{
    AnyReference, ReferenceSample, StanceReference, WalkParams, MAX_REFERENCE_LENGTH,
};
use wbc_core::task::{BuildContext, TaskRegistry};
use wbc_core::{Controller, ReferenceRequest, Telemetry};

use crate::config::PyControllerConfig;
use crate::convert::{arg, fixed, matrix, real_array, shape_string, vector, LevelIndex, Real};
use crate::errors::{config_error, detached, guarded, internal_error, invalid, step_error};
use crate::model::PyModel;
use crate::task::{set_target, PyTaskHandle, Typed};

/// The controller and what the bindings keep beside it.
pub(crate) struct Inner {
    pub(crate) ctrl: Controller,
    /// Joint positions of the last accepted step (for the joint-state log).
    pub(crate) last_q: Vec<f64>,
    /// The telemetry of the last accepted step (a refused step leaves the
    /// controller's own part-updated); `None` before the first one.
    accepted: Option<Box<Telemetry>>,
}

/// The whole-body controller (Galdeano et al. 2021): the stack of the
/// configuration (by default the paper's four levels: relative feet pose,
/// CoM, body orientation, joint limits) with the ZMP stabilizer, all in the
/// right-foot frame.
///
/// Calls on one controller are serialised; the GIL is released during `step`.
#[pyclass(name = "Controller", module = "wbc", frozen)]
pub struct PyController {
    inner: Mutex<Inner>,
    joint_names: Vec<String>,
}

impl PyController {
    /// The controller; a poisoned lock is harmless, no core call panics.
    pub(crate) fn lock(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The controller's joints, in the order of q and of the command.
    pub(crate) fn joints(&self) -> &[String] {
        &self.joint_names
    }

    fn command_array<'py>(py: Python<'py>, inner: &Inner) -> Option<Bound<'py, PyAny>> {
        let c = inner.ctrl.command();
        (!c.is_empty()).then(|| vector(py, c).into_any())
    }

    /// One step on values already checked: the command written into `cmd`
    /// (left as it was when the step is refused, so that a loop reuses one
    /// buffer), or what `step` raises.
    pub(crate) fn step_into(
        &self,
        py: Python<'_>,
        q: &[f64],
        measured: Option<&[f64]>,
        f: &[f64],
        t: f64,
        cmd: &mut Vec<f64>,
    ) -> PyResult<()> {
        let result = py.detach(|| {
            let mut inner = self.lock();
            let inner = &mut *inner;
            let m = measured.unwrap_or(q);
            guarded(|| match inner.ctrl.step_with_measured(q, m, f, t) {
                Ok(out) => {
                    cmd.clear();
                    cmd.extend_from_slice(out);
                    inner.last_q.clear();
                    inner.last_q.extend_from_slice(q);
                    let tel = *inner.ctrl.telemetry();
                    match &mut inner.accepted {
                        Some(kept) => **kept = tel,
                        None => inner.accepted = Some(Box::new(tel)),
                    }
                    Ok(())
                }
                Err(e) => Err(e.to_string()),
            })
        });
        match result {
            Ok(Ok(())) => Ok(()),
            Ok(Err(message)) => {
                let inner = self.lock();
                Err(step_error(py, message, Self::command_array(py, &inner)))
            }
            Err(panic) => {
                let inner = self.lock();
                Err(internal_error(py, panic, Self::command_array(py, &inner)))
            }
        }
    }

    /// How many joints the controller drives.
    pub(crate) fn joint_count(&self) -> usize {
        self.joint_names.len()
    }

    fn set_reference(&self, request: ReferenceRequest) -> PyResult<()> {
        self.lock()
            .ctrl
            .set_reference(request)
            .map_err(config_error)
    }
}

fn array2<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    a: &[[f64; C]; R],
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((R, C), |(i, j)| a[i][j]).into_pyarray(py)
}

/// A rotation from 9 row-major values; `ConfigError` for `field` unless orthonormal
/// with determinant 1 (to 1e-6).
pub(crate) fn rotation(field: &str, v: &[f64]) -> PyResult<UnitQuaternion<f64>> {
    let m = Matrix3::from_row_slice(v);
    let off = (m.transpose() * m - Matrix3::identity()).abs().max();
    if off > 1e-6 || (m.determinant() - 1.0).abs() > 1e-6 {
        return Err(invalid(
            field,
            "must be a rotation matrix (orthonormal, determinant 1)",
        ));
    }
    Ok(UnitQuaternion::from_rotation_matrix(
        &Rotation3::from_matrix_unchecked(m),
    ))
}

/// `ConfigError` for `field` unless every entry of a target is within
/// ±`MAX_REFERENCE_LENGTH` (m or rad): beyond it (1e300 is finite) the task
/// errors overflow and every later step is refused, naming a joint.
pub(crate) fn bounded_target(field: &str, v: &[f64]) -> PyResult<()> {
    if v.iter().all(|x| x.abs() <= MAX_REFERENCE_LENGTH) {
        Ok(())
    } else {
        Err(invalid(field, "must be finite, within ±1e6 (m or rad)"))
    }
}

/// A rigid placement from a 4x4 homogeneous matrix; `ConfigError` for `field`.
pub(crate) fn placement(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<Isometry3<f64>> {
    let v = fixed(obj, field, &[4, 4]).map_err(|e| to_config(obj.py(), e))?;
    if v[12..16] != [0.0, 0.0, 0.0, 1.0] {
        return Err(invalid(field, "last row must be [0, 0, 0, 1]"));
    }
    bounded_target(field, &[v[3], v[7], v[11]])?;
    let r = [v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]];
    let rot = rotation(field, &r)?;
    Ok(Isometry3::from_parts(
        Translation3::new(v[3], v[7], v[11]),
        rot,
    ))
}

/// A shape or finiteness `ValueError` of a parameter becomes a `ConfigError`;
/// a `TypeError` stays one.
pub(crate) fn to_config(py: Python<'_>, e: PyErr) -> PyErr {
    if e.is_instance_of::<PyValueError>(py) {
        crate::errors::config_message(e.value(py).to_string())
    } else {
        e
    }
}

fn telemetry_dict<'py>(
    py: Python<'py>,
    t: &Telemetry,
    task_names: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", t.t)?;
    d.set_item("steps", t.steps)?;
    d.set_item("com_desired", vector(py, &t.com_desired))?;
    d.set_item("com", vector(py, &t.com))?;
    d.set_item("left_foot_desired", vector(py, &t.left_foot_desired))?;
    d.set_item("left_foot", vector(py, &t.left_foot))?;
    d.set_item("zmp_desired", array2(py, &t.zmp_desired))?;
    d.set_item("zmp_measured", array2(py, &t.zmp_measured))?;
    d.set_item("zmp", vector(py, &t.zmp))?;
    d.set_item("normal_force", vector(py, &t.normal_force))?;
    d.set_item("in_contact", PyList::new(py, t.in_contact)?)?;
    d.set_item("stabilizer_enabled", t.stabilizer_enabled)?;
    d.set_item("zmp_error", vector(py, &t.zmp_error))?;
    d.set_item("stabilizer_u", vector(py, &t.stabilizer_u))?;
    d.set_item("com_correction", vector(py, &t.com_correction))?;
    d.set_item("tilt", vector(py, &t.tilt))?;
    d.set_item("stabilizer_fade", t.stabilizer_fade)?;
    d.set_item("foot_compliance", array2(py, &t.foot_compliance))?;
    d.set_item("foot_height_offset", t.foot_height_offset)?;
    d.set_item(
        "relative_feet_pose_error",
        vector(py, &t.relative_feet_pose_error),
    )?;
    d.set_item("com_error", vector(py, &t.com_error))?;
    d.set_item(
        "body_orientation_error",
        vector(py, &t.body_orientation_error),
    )?;
    let n = t.stack_len.min(t.task_error_norms.len());
    d.set_item("task_error_norms", vector(py, &t.task_error_norms[..n]))?;
    let errors: Vec<_> = (0..n)
        .map(|k| vector(py, &t.task_errors[k][..t.task_rows[k]]))
        .collect();
    d.set_item("task_errors", errors)?;
    d.set_item("task_levels", t.task_levels[..n].to_vec())?;
    d.set_item("level_count", t.level_count)?;
    d.set_item("stack_len", t.stack_len)?;
    d.set_item("task_names", task_names)?;
    d.set_item("mx", t.mx)?;
    d.set_item("my", t.my)?;
    d.set_item("mx_min", t.mx_min)?;
    d.set_item("my_min", t.my_min)?;
    d.set_item("mx_min_robot", t.mx_min_robot)?;
    d.set_item("my_min_robot", t.my_min_robot)?;
    d.set_item("support_margin", t.support_margin)?;
    d.set_item("support_margin_min", t.support_margin_min)?;
    d.set_item("clamped", t.clamped)?;
    d.set_item("max_joint_step", t.max_joint_step)?;
    d.set_item("q_outside_limits", t.q_outside_limits)?;
    Ok(d)
}

/// Entries of a trace row ([`trace_values`], `Controller.trace_row`).
pub(crate) const TRACE_ROW_LEN: usize = 29;

/// The fields the plots keep of `t`, flat, in this order: `t`, `com_desired`
/// (3), `com` (3), `left_foot` (3), `left_foot_desired` (3), `zmp` (2),
/// `zmp_measured` (2 x 2, row-major), `normal_force` (2), `in_contact` (2, 1.0
/// or 0.0), `mx`, `my`, `support_margin`, `com_correction` (3).
pub(crate) fn trace_values(t: &Telemetry) -> [f64; TRACE_ROW_LEN] {
    let m = &t.zmp_measured;
    let mut row = [0.0; TRACE_ROW_LEN];
    let values = std::iter::once(t.t)
        .chain(t.com_desired)
        .chain(t.com)
        .chain(t.left_foot)
        .chain(t.left_foot_desired)
        .chain(t.zmp)
        .chain([m[0][0], m[0][1], m[1][0], m[1][1]])
        .chain(t.normal_force)
        .chain(t.in_contact.map(f64::from))
        .chain([t.mx, t.my, t.support_margin])
        .chain(t.com_correction);
    for (r, v) in row.iter_mut().zip(values) {
        *r = v;
    }
    row
}

/// Row `row` of `out`, a writable C-contiguous float64 array of shape
/// `(n, TRACE_ROW_LEN)`, as a mutable slice for `write`; a `TypeError` or
/// `ValueError` naming what is wrong otherwise.
fn write_row(out: &Bound<'_, PyAny>, row: usize, write: impl FnOnce(&mut [f64])) -> PyResult<()> {
    let untyped = out.cast::<PyUntypedArray>().map_err(|_| {
        PyTypeError::new_err(format!(
            "out must be a numpy.ndarray of float64, got {}",
            out.get_type()
                .name()
                .map_or_else(|_| "?".to_string(), |n| n.to_string())
        ))
    })?;
    let dtype = untyped.dtype();
    if !dtype.is_equiv_to(&numpy::dtype::<f64>(out.py())) {
        return Err(PyTypeError::new_err(format!(
            "out must have dtype float64, got {dtype}"
        )));
    }
    let shape = untyped.shape();
    if shape.len() != 2 || shape[1] != TRACE_ROW_LEN {
        return Err(crate::errors::argument_error(format!(
            "out must have shape (n, {TRACE_ROW_LEN}), got {}",
            shape_string(shape)
        )));
    }
    if row >= shape[0] {
        return Err(PyIndexError::new_err(format!(
            "row {row} is out of range for out of {} rows",
            shape[0]
        )));
    }
    if !untyped.is_c_contiguous() {
        return Err(crate::errors::argument_error("out must be C-contiguous"));
    }
    let array = out
        .cast::<PyArray2<f64>>()
        .map_err(|_| PyTypeError::new_err("out must be a numpy.ndarray of float64"))?;
    let mut rw = array.try_readwrite().map_err(|_| {
        crate::errors::argument_error("out must be writable (and not borrowed elsewhere)")
    })?;
    let flat = rw
        .as_slice_mut()
        .map_err(|_| crate::errors::argument_error("out must be C-contiguous"))?;
    let start = row * TRACE_ROW_LEN;
    match flat.get_mut(start..start + TRACE_ROW_LEN) {
        Some(dst) => {
            write(dst);
            Ok(())
        }
        None => Err(crate::errors::argument_error(
            "out is smaller than its shape",
        )),
    }
}

fn sample_dict<'py>(py: Python<'py>, s: &ReferenceSample) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(
        "left_in_right",
        matrix(py, &s.left_in_right.to_homogeneous()),
    )?;
    d.set_item("com", vector(py, s.com.as_slice()))?;
    d.set_item("body", matrix(py, s.body.to_rotation_matrix().matrix()))?;
    Ok(d)
}

#[pymethods]
impl PyController {
    /// Builds the controller for `model` with `config`; raises `wbc.ConfigError`
    /// when a frame or joint named by the configuration is not in the model, or a
    /// value is refused.
    #[new]
    fn new(
        py: Python<'_>,
        model: PyRef<'_, PyModel>,
        config: PyRef<'_, PyControllerConfig>,
    ) -> PyResult<PyController> {
        let model = model.shared();
        let config = config.inner.clone();
        let ctrl = detached(py, || Controller::new(model, config), config_error)?;
        let joint_names = ctrl.model().joint_names().to_vec();
        Ok(PyController {
            inner: Mutex::new(Inner {
                ctrl,
                last_q: Vec::new(),
                accepted: None,
            }),
            joint_names,
        })
    }

    /// One control period. `q`: joint positions, shape `(nq,)` in the order of
    /// `joint_names`; `forces`: the 8 FSR normal forces [N], shape `(8,)` (left
    /// sole channels 0-3, then right 0-3) or `(2, 4)` (row 0 left, row 1 right);
    /// `t`: time [s]. Returns the joint command, shape `(nq,)`, within the limits.
    ///
    /// Raises `wbc.StepError` (a ValueError) for a wrong shape or a non-finite
    /// entry, with `.command` the last safe command; `TypeError` for non-numbers.
    ///
    /// `measured`: the plant's joint positions, shape `(nq,)`; when given, the
    /// task errors come from them while the command integrates from `q`, so
    /// the servos' deflection under load is corrected.
    #[pyo3(signature = (q, forces, t, measured=None))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        forces: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = arg::t)] t: Real,
        measured: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = t.0;
        let nq = self.joint_names.len();
        let refuse = |message: String| {
            let inner = self.lock();
            step_error(py, message, Self::command_array(py, &inner))
        };
        let (q, q_shape) = real_array(q, "q")?;
        if q_shape != [nq] {
            return Err(refuse(format!(
                "q must have shape ({nq},) (one entry per joint), got {}",
                shape_string(&q_shape)
            )));
        }
        let (f, f_shape) = real_array(forces, "forces")?;
        if f_shape != [8] && f_shape != [2, 4] {
            return Err(refuse(format!(
                "forces must have shape (8,) (left sole channels 0-3, then right 0-3) \
                 or (2, 4) (row 0 left, row 1 right), got {}",
                shape_string(&f_shape)
            )));
        }
        let measured = match measured {
            Some(m) => {
                let (m, m_shape) = real_array(m, "measured")?;
                if m_shape != [nq] {
                    return Err(refuse(format!(
                        "measured must have shape ({nq},) (one entry per joint), got {}",
                        shape_string(&m_shape)
                    )));
                }
                Some(m)
            }
            None => None,
        };
        let mut cmd = Vec::with_capacity(nq);
        self.step_into(py, &q, measured.as_deref(), &f, t, &mut cmd)?;
        Ok(PyArray1::from_vec(py, cmd))
    }

    /// The last safe command, shape `(nq,)`; None before the first accepted step.
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyAny>> {
        Self::command_array(py, &self.lock())
    }

    /// Every value of the last step (see the stubs for the keys), plus `task_names`.
    fn telemetry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (t, names) = {
            let inner = self.lock();
            (*inner.ctrl.telemetry(), task_names(&inner.ctrl))
        };
        telemetry_dict(py, &t, names)
    }

    /// The telemetry of the last accepted step, as `telemetry()` gave it right
    /// after that step; None before the first accepted step. It differs from
    /// `telemetry()` only after a refused step, which leaves the controller's
    /// telemetry part-updated.
    fn accepted_telemetry<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let (t, names) = {
            let inner = self.lock();
            match inner.accepted.as_deref() {
                Some(t) => (*t, task_names(&inner.ctrl)),
                None => return Ok(None),
            }
        };
        telemetry_dict(py, &t, names).map(Some)
    }

    /// Writes the fields the plots keep of the last step's telemetry into row
    /// `row` of `out`, a writable C-contiguous float64 array of shape `(n, 29)`,
    /// without building the `telemetry()` dict. The row holds, in order: `t`,
    /// `com_desired` (3), `com` (3), `left_foot` (3), `left_foot_desired` (3),
    /// `zmp` (2), `zmp_measured` (2 x 2, row-major), `normal_force` (2),
    /// `in_contact` (2, 1.0 or 0.0), `mx`, `my`, `support_margin`,
    /// `com_correction` (3): the same values as `telemetry()`'s entries.
    ///
    /// Raises `TypeError` when `out` is not a float64 numpy array, `ValueError`
    /// for another shape or an array that is not writable or not C-contiguous,
    /// `IndexError` when `row` is not below `n`.
    fn trace_row(&self, out: &Bound<'_, PyAny>, row: usize) -> PyResult<()> {
        let values = trace_values(self.lock().ctrl.telemetry());
        write_row(out, row, |dst| dst.copy_from_slice(&values))
    }

    /// The stack's levels, highest priority first: a dict per level with
    /// `name`, `dim` (its rows; nq for the closing joint-space level) and
    /// `tasks` (their names).
    fn levels<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let inner = self.lock();
        let stack = inner.ctrl.stack();
        stack
            .levels()
            .iter()
            .enumerate()
            .map(|(l, name)| {
                let tasks: Vec<_> = stack.tasks().iter().filter(|t| t.level() == l).collect();
                let d = PyDict::new(py);
                d.set_item("name", name)?;
                let dim = match tasks.first() {
                    Some(t) if t.task().is_joint_space() => t.task().dim(),
                    _ => tasks.iter().map(|t| t.task().dim()).sum(),
                };
                d.set_item("dim", dim)?;
                d.set_item("tasks", tasks.iter().map(|t| t.name()).collect::<Vec<_>>())?;
                Ok(d)
            })
            .collect()
    }

    /// The stack's tasks in stack order (the order of telemetry and logs): a
    /// dict per task with `name`, `level`, `dim`, `gain`, `weight`.
    fn tasks<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let inner = self.lock();
        inner
            .ctrl
            .stack()
            .tasks()
            .iter()
            .map(|t| {
                let d = PyDict::new(py);
                d.set_item("name", t.name())?;
                d.set_item("level", t.level())?;
                d.set_item("dim", t.task().dim())?;
                d.set_item("gain", t.gain())?;
                d.set_item("weight", t.weight())?;
                Ok(d)
            })
            .collect()
    }

    /// Task names of the stack, highest priority first.
    #[getter]
    fn task_names(&self) -> Vec<String> {
        task_names(&self.lock().ctrl)
    }

    /// Whether the stabilizer acts; switching fades its output in or out, so the
    /// command does not jump.
    #[getter]
    fn stabilizer_enabled(&self) -> bool {
        self.lock().ctrl.stabilizer_enabled()
    }

    #[setter]
    fn set_stabilizer_enabled(&self, on: bool) {
        self.lock().ctrl.set_stabilizer_enabled(on);
    }

    /// The stance captured at the first step (None before it): `left_in_right`
    /// (4x4), `com` (3,), `body` (3x3), all in the right-foot frame.
    #[getter]
    fn stance<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let s = self.lock().ctrl.stance().copied();
        s.map(|s| sample_dict(py, &s)).transpose()
    }

    /// Joint names, in the order of q and of the command.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.joint_names.clone()
    }

    /// Number of joints.
    #[getter]
    fn nq(&self) -> usize {
        self.joint_names.len()
    }

    /// The configuration the controller was built with (a copy).
    #[getter]
    fn config(&self) -> PyControllerConfig {
        PyControllerConfig {
            inner: self.lock().ctrl.config().clone(),
        }
    }

    /// Names of the joints held at a limit by the last step.
    fn locked_joints(&self) -> Vec<String> {
        self.lock()
            .ctrl
            .locked_joints()
            .map(str::to_owned)
            .collect()
    }

    /// Hold the stance captured at the first step (the default).
    fn set_reference_stance(&self) -> PyResult<()> {
        self.set_reference(ReferenceRequest::Stance)
    }

    /// Experiment 1: the captured stance with the CoM moved along x by
    /// A(t) sin(2 pi t / period), A(t) = a0 + growth t [m, m/s, s].
    #[pyo3(
        signature = (a0=Real(0.0), growth=Real(0.002), period=Real(1.5)),
        text_signature = "($self, a0=0.0, growth=0.002, period=1.5)"
    )]
    fn set_reference_sine(
        &self,
        #[pyo3(from_py_with = arg::a0)] a0: Real,
        #[pyo3(from_py_with = arg::growth)] growth: Real,
        #[pyo3(from_py_with = arg::period)] period: Real,
    ) -> PyResult<()> {
        self.set_reference(ReferenceRequest::Sine {
            a0: a0.0,
            growth: growth.0,
            period: period.0,
        })
    }

    /// Cyclic walking (sections 3.4-3.5), left foot first. With `step_width` and
    /// `com_height` both None they are taken from the captured stance; give both
    /// to set them. The CoM comes down by `com_drop` over the start ramp. The
    /// parameters of a scenario file's `[reference]` obey its bounds
    /// (`REFERENCE_BOUNDS`: `step_length` -0.2 to 0.2 m, `step_height` 0 to
    /// 0.1 m, ...); `wbc.ConfigError` naming `reference.<name>` otherwise.
    #[pyo3(signature = (
        step_length=Real(WalkParams::default().step_length),
        step_height=Real(WalkParams::default().step_height),
        period=Real(WalkParams::default().period),
        double_support=Real(WalkParams::default().double_support),
        com_sway=Real(WalkParams::default().com_sway),
        start_ramp=Real(WalkParams::default().start_ramp),
        com_drop=Real(WalkParams::default().com_drop),
        step_width=None,
        com_height=None,
        com_offset=(Real(0.0), Real(0.0)),
    ),
    // The defaults as Python sees them (stubtest checks them against the stub).
    text_signature = "($self, step_length=0.03, step_height=0.02, period=3.0, \
        double_support=0.5, com_sway=1.0, start_ramp=2.0, com_drop=0.01, \
        step_width=None, com_height=None, com_offset=(0.0, 0.0))"
    )]
    #[allow(clippy::too_many_arguments)]
    fn set_reference_walk(
        &self,
        #[pyo3(from_py_with = arg::step_length)] step_length: Real,
        #[pyo3(from_py_with = arg::step_height)] step_height: Real,
        #[pyo3(from_py_with = arg::period)] period: Real,
        #[pyo3(from_py_with = arg::double_support)] double_support: Real,
        #[pyo3(from_py_with = arg::com_sway)] com_sway: Real,
        #[pyo3(from_py_with = arg::start_ramp)] start_ramp: Real,
        #[pyo3(from_py_with = arg::com_drop)] com_drop: Real,
        #[pyo3(from_py_with = arg::step_width)] step_width: Option<Real>,
        #[pyo3(from_py_with = arg::com_height)] com_height: Option<Real>,
        #[pyo3(from_py_with = arg::com_offset)] com_offset: (Real, Real),
    ) -> PyResult<()> {
        let defaults = WalkParams::default();
        let (from_stance, step_width, com_height) = match (step_width, com_height) {
            (None, None) => (true, defaults.step_width, defaults.com_height),
            (Some(w), Some(h)) => (false, w.0, h.0),
            _ => {
                return Err(invalid(
                    "reference.step_width",
                    "give both step_width and com_height, or neither (both from the stance)",
                ))
            }
        };
        // A scenario file's bounds, so that Python asks for no walk a file may not.
        let bounded = crate::bounds::check;
        let params = WalkParams {
            step_length: bounded("step_length", step_length.0)?,
            step_width,
            step_height: bounded("step_height", step_height.0)?,
            period: bounded("period", period.0)?,
            double_support: bounded("double_support", double_support.0)?,
            com_height,
            com_drop: bounded("com_drop", com_drop.0)?,
            com_sway: bounded("com_sway", com_sway.0)?,
            com_offset: [com_offset.0 .0, com_offset.1 .0],
            start_ramp: bounded("start_ramp", start_ramp.0)?,
            ..defaults
        };
        self.set_reference(ReferenceRequest::Walk {
            params,
            from_stance,
        })
    }

    /// A constant stance given whole, in the right-foot frame: `left_in_right` the
    /// left-foot placement (4x4), `com` (3,), `body` the body orientation (3x3).
    fn set_reference_pose(
        &self,
        py: Python<'_>,
        left_in_right: &Bound<'_, PyAny>,
        com: &Bound<'_, PyAny>,
        body: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let left = placement("left_in_right", left_in_right)?;
        let c = fixed(com, "com", &[3]).map_err(|e| to_config(py, e))?;
        bounded_target("com", &c)?;
        let b = fixed(body, "body", &[3, 3]).map_err(|e| to_config(py, e))?;
        let sample = ReferenceSample {
            left_in_right: left,
            com: Vector3::new(c[0], c[1], c[2]),
            body: rotation("body", &b)?,
        };
        self.set_reference(ReferenceRequest::Custom(AnyReference::Stance(
            StanceReference::from_sample(sample),
        )))
    }

    /// Inserts a task of `kind` as a new level at `index` (0 = highest
    /// priority; at most before the closing joint-space level, which a
    /// joint-space task joins instead) and returns its handle. `kind`: one of
    /// the `[[stack]]` kinds (relative_frame_pose, com, orientation,
    /// frame_pose, frame_position, frame_orientation, posture, joint_limits);
    /// `frame` and `joints` as in `[[stack]]`; `target` as `TaskHandle.target`
    /// (required by the frame kinds and by a posture); `gain` in [0, 1];
    /// `weight` > 0. Raises `wbc.ConfigError` naming the refused argument.
    #[pyo3(
        signature = (index, kind, name, frame=None, joints=None, target=None, gain=Real(0.05), weight=Real(1.0)),
        text_signature = "($self, index, kind, name, frame=None, joints=None, target=None, gain=0.05, weight=1.0)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn insert_task(
        slf: &Bound<'_, Self>,
        index: LevelIndex,
        kind: &str,
        name: &str,
        frame: Option<String>,
        joints: Option<Vec<String>>,
        target: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = arg::gain)] gain: Real,
        #[pyo3(from_py_with = arg::weight)] weight: Real,
    ) -> PyResult<PyTaskHandle> {
        let py = slf.py();
        // A level's place, not a list's: no counting from the end.
        let index = index.0;
        let this = slf.get();
        let mut inner = this.lock();
        let ctrl = &mut inner.ctrl;
        let spec = TaskConfig {
            frame,
            joints,
            ..TaskConfig::new(kind)
        };
        let model = std::sync::Arc::clone(ctrl.shared_model());
        let ctx = BuildContext {
            model: &model,
            config: ctrl.config(),
            task: &spec,
            path: "task",
        };
        let task = TaskRegistry::builtin().build(&ctx).map_err(config_error)?;
        let id = ctrl
            .stack_mut()
            .insert_boxed(index, name, task, gain.0, weight.0)
            .map_err(config_error)?;
        let Some((_, typed)) = Typed::of(ctrl, name) else {
            return Err(invalid("kind", format!("'{kind}' has no handle")));
        };
        let needs_target = matches!(typed, Typed::Frame(_) | Typed::Posture(_));
        if target.is_some() || needs_target {
            if let Err(e) = set_target(ctrl, typed, name, py, target) {
                // Not half inserted: the stack is as it was.
                ctrl.stack_mut().remove(id);
                return Err(e);
            }
        }
        Ok(PyTaskHandle {
            ctrl: slf.clone().unbind(),
            id,
            typed,
            name: name.to_string(),
        })
    }

    /// The handle of task `name` of the stack; `KeyError` when there is none.
    fn task(slf: &Bound<'_, Self>, name: &str) -> PyResult<PyTaskHandle> {
        let inner = slf.get().lock();
        let (id, typed) = Typed::of(&inner.ctrl, name)
            .ok_or_else(|| PyKeyError::new_err(format!("no task named '{name}'")))?;
        Ok(PyTaskHandle {
            ctrl: slf.clone().unbind(),
            id,
            typed,
            name: name.to_string(),
        })
    }

    /// `insert_task` for a frame task: `kind` "pose" (6 rows), "position" or
    /// "orientation" (3 rows); `target` the 4x4 placement of `frame` in the
    /// right-foot frame.
    #[pyo3(
        signature = (index, name, frame, kind="pose", target=None, gain=Real(0.05)),
        text_signature = "($self, index, name, frame, kind='pose', target=None, gain=0.05)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn insert_frame_task(
        slf: &Bound<'_, Self>,
        index: LevelIndex,
        name: &str,
        frame: &str,
        kind: &str,
        target: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = arg::gain)] gain: Real,
    ) -> PyResult<PyTaskHandle> {
        if !["pose", "position", "orientation"].contains(&kind) {
            return Err(invalid(
                "kind",
                format!("'{kind}' is not one of 'pose', 'position', 'orientation'"),
            ));
        }
        let target = target
            .ok_or_else(|| PyTypeError::new_err("insert_frame_task() needs a target (4x4)"))?;
        Self::insert_task(
            slf,
            index,
            &format!("frame_{kind}"),
            name,
            Some(frame.to_string()),
            None,
            Some(target),
            gain,
            Real(1.0),
        )
    }

    /// Changes the target (4x4, right-foot frame) of the frame task `name`;
    /// `KeyError` when there is no frame task of that name.
    fn set_frame_task_target(
        &self,
        py: Python<'_>,
        name: &str,
        target: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let mut inner = self.lock();
        match Typed::of(&inner.ctrl, name) {
            Some((_, typed @ Typed::Frame(_))) => {
                set_target(&mut inner.ctrl, typed, name, py, Some(target))
            }
            _ => Err(PyKeyError::new_err(format!("no frame task named '{name}'"))),
        }
    }

    /// Changes the gain (in [0, 1]) of the task `name`; `KeyError` for an unknown name.
    fn set_task_gain(
        &self,
        name: &str,
        #[pyo3(from_py_with = arg::gain)] gain: Real,
    ) -> PyResult<()> {
        let mut inner = self.lock();
        let id = inner
            .ctrl
            .stack()
            .id(name)
            .ok_or_else(|| PyKeyError::new_err(format!("no task named '{name}'")))?;
        inner
            .ctrl
            .stack_mut()
            .set_gain(id, gain.0)
            .map_err(config_error)
    }

    /// The robot model, shared with this controller (with a workspace of its own).
    #[getter]
    fn model(&self) -> PyModel {
        PyModel::new(std::sync::Arc::clone(self.lock().ctrl.shared_model()))
    }

    fn __repr__(&self) -> String {
        let inner = self.lock();
        format!(
            "Controller(model={:?}, nq={}, tasks={:?}, steps={})",
            inner.ctrl.model().name,
            self.joint_names.len(),
            task_names(&inner.ctrl),
            inner.ctrl.telemetry().steps
        )
    }
}

pub(crate) fn task_names(ctrl: &Controller) -> Vec<String> {
    ctrl.stack().task_names().map(str::to_owned).collect()
}

#[cfg(test)]
mod tests {
    use super::{trace_values, Telemetry, TRACE_ROW_LEN};

    #[test]
    fn a_trace_row_is_the_fields_in_their_order() {
        let t = Telemetry {
            t: 0.5,
            com_desired: [1.0, 2.0, 3.0],
            com: [4.0, 5.0, 6.0],
            left_foot: [7.0, 8.0, 9.0],
            left_foot_desired: [10.0, 11.0, 12.0],
            zmp: [13.0, 14.0],
            zmp_measured: [[15.0, 16.0], [17.0, 18.0]],
            normal_force: [19.0, 20.0],
            in_contact: [true, false],
            mx: 23.0,
            my: 24.0,
            support_margin: 25.0,
            com_correction: [26.0, 27.0, 28.0],
            tilt: [-1.0; 3],
            ..Telemetry::default()
        };
        let row = trace_values(&t);
        let mut want = [0.0; TRACE_ROW_LEN];
        want[0] = 0.5;
        for (k, w) in want.iter_mut().enumerate().skip(1) {
            *w = k as f64;
        }
        want[21] = 1.0;
        want[22] = 0.0;
        assert_eq!(row, want);
    }
}
