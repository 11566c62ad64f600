//! `wbc.Model`: a robot model with its own kinematics workspace.

use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard};

use nalgebra::{DMatrix, Matrix4, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use wbc_core::com::{com, com_jacobian};
use wbc_core::jacobian::frame_jacobian;
use wbc_core::kinematics::{check_frames, forward_kinematics, frame_placement};
use wbc_core::{Data, FrameId, KinematicsError, Model};

use crate::config::PyControllerConfig;
use crate::convert::{configuration, matrix, vector};
use crate::errors::{config_error, detached, kinematics_error, model_error, unknown_frame};

/// A robot model loaded from URDF, with the workspace its kinematic queries write into.
///
/// Every query takes the joint configuration `q` (in the order of `joint_names`),
/// runs forward kinematics and answers from it. Queries on one model are serialised;
/// the GIL is released while they compute, so several models can be used from
/// several threads at once.
#[pyclass(name = "Model", module = "wbc", frozen)]
pub struct PyModel {
    /// Shared, never copied, with the controllers built from it (its own workspace beside).
    model: Arc<Model>,
    data: Mutex<Data>,
}

impl PyModel {
    pub(crate) fn new(model: impl Into<Arc<Model>>) -> PyModel {
        let model = model.into();
        let data = Mutex::new(Data::new(&model));
        PyModel { model, data }
    }

    /// The core model, shared.
    pub(crate) fn shared(&self) -> Arc<Model> {
        Arc::clone(&self.model)
    }

    fn frame_id(&self, name: &str) -> PyResult<FrameId> {
        self.model.frame(name).map_err(unknown_frame)
    }

    fn reference_id(&self, name: Option<&str>) -> PyResult<Option<FrameId>> {
        name.map(|n| self.frame_id(n)).transpose()
    }

    /// The workspace; a poisoned lock is harmless, every query rewrites it whole.
    fn workspace(&self) -> MutexGuard<'_, Data> {
        self.data.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Runs forward kinematics at `q`, then `query`, with the GIL released.
    fn compute<T: Send>(
        &self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        query: impl FnOnce(&Model, &Data) -> Result<T, KinematicsError> + Send,
    ) -> PyResult<T> {
        let q = configuration(q, self.model.nq())?;
        detached(
            py,
            || {
                let mut data = self.workspace();
                forward_kinematics(&self.model, &mut data, &q)?;
                query(&self.model, &data)
            },
            kinematics_error,
        )
    }
}

#[pymethods]
impl PyModel {
    /// Loads a URDF file; raises `wbc.ModelError` naming what is wrong.
    #[staticmethod]
    fn from_urdf(py: Python<'_>, path: PathBuf) -> PyResult<PyModel> {
        let model = detached(py, || Model::from_urdf_file(&path), model_error)?;
        Ok(PyModel::new(model))
    }

    /// Loads a URDF document given as a string; raises `wbc.ModelError`.
    #[staticmethod]
    fn from_urdf_string(py: Python<'_>, text: &str) -> PyResult<PyModel> {
        let text = text.to_owned();
        let model = detached(py, || Model::from_urdf_str(&text), model_error)?;
        Ok(PyModel::new(model))
    }

    /// This model with the frames `[[frames.extra]]` of `config` declares
    /// (sole, sensor or body frames the URDF lacks); raises `wbc.ConfigError`
    /// naming the entry. Frames it already has, identically, are kept.
    fn with_frames(&self, config: &PyControllerConfig) -> PyResult<PyModel> {
        let model = Model::clone(&self.model)
            .with_extra_frames(&config.inner.frames.extra)
            .map_err(config_error)?;
        Ok(PyModel::new(model))
    }

    /// Robot name from the URDF.
    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    /// Number of movable joints, the length of q.
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq()
    }

    /// Movable joint names, in the order of q.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }

    /// Index in q of the joint `name`; `KeyError` naming the closest joints otherwise.
    fn joint_index(&self, name: &str) -> PyResult<usize> {
        self.model.joint_index(name).ok_or_else(|| {
            PyKeyError::new_err(format!(
                "unknown joint '{name}'{}",
                self.model.joint_hint(name)
            ))
        })
    }

    /// Frame (link) names, root first.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model.frame_names().map(str::to_owned).collect()
    }

    /// Lower joint limits [rad or m], in the order of q (-inf for continuous joints).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.model.lower_limits())
    }

    /// Upper joint limits [rad or m], in the order of q (+inf for continuous joints).
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.model.upper_limits())
    }

    /// Sum of the link masses [kg], root link included.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Placement of `frame` in `reference` (the root link when None) as a 4x4
    /// homogeneous matrix.
    #[pyo3(signature = (q, frame, reference=None))]
    fn frame_placement<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        reference: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = self.frame_id(frame)?;
        let r = self.reference_id(reference)?;
        let m: Matrix4<f64> = self.compute(py, q, |model, data| {
            check_frames(model, data, std::iter::once(f).chain(r))?;
            Ok(frame_placement(data, f, r).to_homogeneous())
        })?;
        Ok(matrix(py, &m))
    }

    /// 6 x nq Jacobian of `frame` relative to `reference` (the root link when None),
    /// expressed in `reference`: rows 0-2 the velocity of the frame origin, rows 3-5
    /// the angular velocity.
    #[pyo3(signature = (q, frame, reference=None))]
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &str,
        reference: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = self.frame_id(frame)?;
        let r = self.reference_id(reference)?;
        let j = self.compute(py, q, |model, data| {
            let mut out = DMatrix::zeros(6, model.nq());
            frame_jacobian(model, data, f, r, &mut out)?;
            Ok(out)
        })?;
        Ok(matrix(py, &j))
    }

    /// Whole-body centre of mass in `reference` (the root link when None), shape (3,).
    #[pyo3(signature = (q, reference=None))]
    fn com<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        reference: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let r = self.reference_id(reference)?;
        let c: Vector3<f64> = self.compute(py, q, |model, data| {
            check_frames(model, data, r)?;
            Ok(com(data, r))
        })?;
        Ok(vector(py, c.as_slice()))
    }

    /// 3 x nq Jacobian of the centre of mass seen from `reference` (the root link when
    /// None), expressed in it.
    #[pyo3(signature = (q, reference=None))]
    fn com_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        reference: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let r = self.reference_id(reference)?;
        let j = self.compute(py, q, |model, data| {
            let mut out = DMatrix::zeros(3, model.nq());
            com_jacobian(model, data, r, &mut out)?;
            Ok(out)
        })?;
        Ok(matrix(py, &j))
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(name={:?}, nq={}, frames={}, total_mass={})",
            self.model.name,
            self.model.nq(),
            self.model.nframes(),
            self.model.total_mass()
        )
    }
}
