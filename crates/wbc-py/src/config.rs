//! `wbc.ControllerConfig`: the controller's configuration, from and to TOML.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping};
use wbc_core::config::Gains;
use wbc_core::ControllerConfig;

use crate::convert::Real;
use crate::errors::{config_error, detached, invalid};

const GAIN_NAMES: [&str; 4] = [
    "relative_feet_pose",
    "com",
    "body_orientation",
    "joint_limits",
];

fn gain_mut<'a>(g: &'a mut Gains, name: &str) -> Option<&'a mut f64> {
    match name {
        "relative_feet_pose" => Some(&mut g.relative_feet_pose),
        "com" => Some(&mut g.com),
        "body_orientation" => Some(&mut g.body_orientation),
        "joint_limits" => Some(&mut g.joint_limits),
        _ => None,
    }
}

/// Everything the controller needs beside the model (see models/hoap3.toml).
///
/// Every change is checked at once; a refused one raises `wbc.ConfigError` and
/// leaves the configuration as it was.
#[pyclass(name = "ControllerConfig", module = "wbc")]
pub struct PyControllerConfig {
    pub(crate) inner: ControllerConfig,
}

#[pymethods]
impl PyControllerConfig {
    /// Reads a TOML file; raises `wbc.ConfigError` naming the file, line or field.
    #[staticmethod]
    fn from_toml(py: Python<'_>, path: PathBuf) -> PyResult<PyControllerConfig> {
        let inner = detached(py, || ControllerConfig::from_toml_file(&path), config_error)?;
        Ok(PyControllerConfig { inner })
    }

    /// Parses a TOML document; `origin` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, origin="<string>"))]
    fn from_toml_string(py: Python<'_>, text: &str, origin: &str) -> PyResult<PyControllerConfig> {
        let (text, origin) = (text.to_owned(), origin.to_owned());
        let inner = detached(
            py,
            || ControllerConfig::from_toml_str(&text, &origin),
            config_error,
        )?;
        Ok(PyControllerConfig { inner })
    }

    /// The TOML form, which `from_toml_string` reads back to an equal configuration.
    fn to_toml(&self) -> String {
        self.inner.to_toml_string()
    }

    /// Control period [s].
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }

    /// Task gains by name: relative_feet_pose, com, body_orientation, joint_limits
    /// (each in [0, 1], the share of the error closed per period). Setting takes a
    /// mapping of some or all of them.
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let g = &self.inner.gains;
        for (name, v) in GAIN_NAMES.iter().zip([
            g.relative_feet_pose,
            g.com,
            g.body_orientation,
            g.joint_limits,
        ]) {
            d.set_item(name, v)?;
        }
        Ok(d)
    }

    #[setter]
    fn set_gains(&mut self, gains: &Bound<'_, PyMapping>) -> PyResult<()> {
        let mut new = self.inner.clone();
        for item in gains.items()?.iter() {
            let (key, Real(value)): (String, Real) = item.extract()?;
            let slot = gain_mut(&mut new.gains, &key).ok_or_else(|| {
                invalid(
                    &format!("gains.{key}"),
                    format!("unknown gain, expected one of {}", GAIN_NAMES.join(", ")),
                )
            })?;
            *slot = value;
        }
        new.validate().map_err(config_error)?;
        self.inner = new;
        Ok(())
    }

    /// Whether the stabilizer acts at start-up (`stabilizer.enabled`).
    #[getter]
    fn stabilizer_enabled(&self) -> bool {
        self.inner.stabilizer.enabled
    }

    #[setter]
    fn set_stabilizer_enabled(&mut self, on: bool) {
        self.inner.stabilizer.enabled = on;
    }

    /// Names of the stabilizers the file defines besides `default` (`[stabilizer]`),
    /// from its `[stabilizer_variants.<name>]` tables.
    #[getter]
    fn stabilizer_variants(&self) -> Vec<String> {
        self.inner.stabilizer_variants.keys().cloned().collect()
    }

    /// Makes `[stabilizer_variants.<name>]` (or `default`, `[stabilizer]`) the
    /// stabilizer in use; the on/off switch is kept. Raises `wbc.ConfigError`
    /// for an unknown name, listing the known ones.
    fn use_stabilizer_variant(&mut self, name: &str) -> PyResult<()> {
        self.inner = self
            .inner
            .with_stabilizer_variant(name)
            .map_err(config_error)?;
        Ok(())
    }

    /// Whether each task adds its reference's displacement over the next period
    /// (`solver.feedforward`).
    #[getter]
    fn feedforward(&self) -> bool {
        self.inner.solver.feedforward
    }

    #[setter]
    fn set_feedforward(&mut self, on: bool) {
        self.inner.solver.feedforward = on;
    }

    /// Bound on every joint's speed in the command [rad/s].
    #[getter]
    fn max_joint_velocity(&self) -> f64 {
        self.inner.solver.max_joint_velocity
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .extract::<PyRef<'_, PyControllerConfig>>()
            .map(|o| o.inner == self.inner)
            .unwrap_or(false)
    }

    fn __repr__(&self) -> String {
        format!(
            "ControllerConfig(dt={}, right_foot={:?}, left_foot={:?}, body={:?})",
            self.inner.dt,
            self.inner.frames.right_foot,
            self.inner.frames.left_foot,
            self.inner.frames.body
        )
    }
}
