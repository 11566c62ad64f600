//! `wbc.ControllerConfig`: the controller's configuration, from and to TOML.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping};
use wbc_core::config::{Gains, SolverConfig};
use wbc_core::ControllerConfig;

use crate::convert::{real, Real};
use crate::errors::{config_error, detached, invalid};

const GAIN_NAMES: [&str; 4] = [
    "relative_feet_pose",
    "com",
    "body_orientation",
    "joint_limits",
];

const SOLVER_NAMES: [&str; 7] = [
    "damping",
    "rank_tolerance",
    "max_joint_velocity",
    "limit_margin",
    "limit_time",
    "feedforward",
    "active_set_refresh",
];

fn solver_real_mut<'a>(s: &'a mut SolverConfig, name: &str) -> Option<&'a mut f64> {
    match name {
        "damping" => Some(&mut s.damping),
        "rank_tolerance" => Some(&mut s.rank_tolerance),
        "max_joint_velocity" => Some(&mut s.max_joint_velocity),
        "limit_margin" => Some(&mut s.limit_margin),
        "limit_time" => Some(&mut s.limit_time),
        _ => None,
    }
}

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

impl PyControllerConfig {
    /// Applies `change` to a copy and keeps it only if the whole configuration
    /// still validates, so that a refused change leaves this one as it was.
    fn update(&mut self, change: impl FnOnce(&mut ControllerConfig)) -> PyResult<()> {
        let mut new = self.inner.clone();
        change(&mut new);
        new.validate().map_err(config_error)?;
        self.inner = new;
        Ok(())
    }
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

    /// The `[gains]` of the paper's four task kinds: relative_feet_pose, com,
    /// body_orientation, joint_limits (each in [0, 1], the share of the error
    /// closed per period), the gain of a `[[stack]]` task of that kind that sets
    /// none. Setting takes a mapping of some or all of them.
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
        let mut new = self.inner.gains.clone();
        for item in gains.items()?.iter() {
            let (key, value): (String, Bound<'_, PyAny>) = item.extract()?;
            let Real(value) = real(&value, &format!("gains.{key}"))?;
            let slot = gain_mut(&mut new, &key).ok_or_else(|| {
                invalid(
                    &format!("gains.{key}"),
                    format!("unknown gain, expected one of {}", GAIN_NAMES.join(", ")),
                )
            })?;
            *slot = value;
        }
        self.update(|c| c.gains = new)
    }

    /// The stack, highest priority first, as `[[stack]]` declares it (the
    /// paper's four levels when the file declares none): a list of levels
    /// `{"name": str, "tasks": [{"kind": str, ...}]}`, each task with the keys
    /// of a `[[stack]]` task (`name`, `frame`, `gain`, `weight`, `joints`,
    /// `target`). Setting takes the same form; the frames and joints are
    /// checked against the model when a `Controller` is built.
    #[getter]
    fn stack<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.inner.effective_stack())
            .map_err(|e| invalid("stack", e.to_string()))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    #[setter]
    fn set_stack(&mut self, py: Python<'_>, levels: &Bound<'_, PyAny>) -> PyResult<()> {
        let strict = PyDict::new(py);
        strict.set_item("allow_nan", false)?;
        let text: String = py
            .import("json")?
            .call_method("dumps", (levels,), Some(&strict))
            .map_err(|e| invalid("stack", format!("not JSON-like data: {e}")))?
            .extract()?;
        let levels = stack_levels(&text)?;
        if levels.is_empty() {
            return Err(invalid("stack", "needs at least one level"));
        }
        self.update(|c| c.stack = levels)
    }

    /// Whether the stabilizer acts at start-up (`stabilizer.enabled`).
    #[getter]
    fn stabilizer_enabled(&self) -> bool {
        self.inner.stabilizer.enabled
    }

    #[setter]
    fn set_stabilizer_enabled(&mut self, on: bool) -> PyResult<()> {
        self.update(|c| c.stabilizer.enabled = on)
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

    /// Solver options by name (`[solver]`): damping, rank_tolerance,
    /// max_joint_velocity, limit_margin, limit_time (numbers), feedforward
    /// (bool) and active_set_refresh (int >= 1). Setting takes a mapping of
    /// some or all of them.
    #[getter]
    fn solver<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let s = &self.inner.solver;
        d.set_item("damping", s.damping)?;
        d.set_item("rank_tolerance", s.rank_tolerance)?;
        d.set_item("max_joint_velocity", s.max_joint_velocity)?;
        d.set_item("limit_margin", s.limit_margin)?;
        d.set_item("limit_time", s.limit_time)?;
        d.set_item("feedforward", s.feedforward)?;
        d.set_item("active_set_refresh", s.active_set_refresh)?;
        Ok(d)
    }

    #[setter]
    fn set_solver(&mut self, options: &Bound<'_, PyMapping>) -> PyResult<()> {
        let mut solver = self.inner.solver.clone();
        for item in options.items()?.iter() {
            let (key, value): (String, Bound<'_, PyAny>) = item.extract()?;
            let field = format!("solver.{key}");
            if key == "feedforward" {
                solver.feedforward = value.extract().map_err(|_| {
                    invalid(&field, format!("must be a bool, got {}", type_name(&value)))
                })?;
            } else if key == "active_set_refresh" {
                solver.active_set_refresh = periods(&value)?;
            } else if let Some(slot) = solver_real_mut(&mut solver, &key) {
                let Real(x) = value.extract().map_err(|_| {
                    invalid(
                        &field,
                        format!("must be a number, got {}", type_name(&value)),
                    )
                })?;
                *slot = x;
            } else {
                return Err(invalid(
                    &field,
                    format!(
                        "unknown solver option, expected one of {}",
                        SOLVER_NAMES.join(", ")
                    ),
                ));
            }
        }
        self.update(|c| c.solver = solver)
    }

    /// Damping lambda of the pseudo-inverse (`solver.damping`, >= 0).
    #[getter]
    fn damping(&self) -> f64 {
        self.inner.solver.damping
    }

    #[setter]
    fn set_damping(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let Real(x) = real(value, "damping")?;
        self.update(|c| c.solver.damping = x)
    }

    /// Squared singular values below this leave the projectors
    /// (`solver.rank_tolerance`, >= 0).
    #[getter]
    fn rank_tolerance(&self) -> f64 {
        self.inner.solver.rank_tolerance
    }

    #[setter]
    fn set_rank_tolerance(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let Real(x) = real(value, "rank_tolerance")?;
        self.update(|c| c.solver.rank_tolerance = x)
    }

    /// Bound on every joint's speed in the command [rad/s]
    /// (`solver.max_joint_velocity`, > 0).
    #[getter]
    fn max_joint_velocity(&self) -> f64 {
        self.inner.solver.max_joint_velocity
    }

    #[setter]
    fn set_max_joint_velocity(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let Real(x) = real(value, "max_joint_velocity")?;
        self.update(|c| c.solver.max_joint_velocity = x)
    }

    /// How far inside each joint's limits the command stays [rad or m]
    /// (`solver.limit_margin`, >= 0).
    #[getter]
    fn limit_margin(&self) -> f64 {
        self.inner.solver.limit_margin
    }

    #[setter]
    fn set_limit_margin(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let Real(x) = real(value, "limit_margin")?;
        self.update(|c| c.solver.limit_margin = x)
    }

    /// Time constant of the approach to a limit [s] (`solver.limit_time`, > 0).
    #[getter]
    fn limit_time(&self) -> f64 {
        self.inner.solver.limit_time
    }

    #[setter]
    fn set_limit_time(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let Real(x) = real(value, "limit_time")?;
        self.update(|c| c.solver.limit_time = x)
    }

    /// Whether each task adds its reference's displacement over the next period
    /// (`solver.feedforward`).
    #[getter]
    fn feedforward(&self) -> bool {
        self.inner.solver.feedforward
    }

    #[setter]
    fn set_feedforward(&mut self, on: bool) -> PyResult<()> {
        self.update(|c| c.solver.feedforward = on)
    }

    /// Periods between cold starts of the joint-limit active set
    /// (`solver.active_set_refresh`, >= 1; 1: no warm start).
    #[getter]
    fn active_set_refresh(&self) -> u32 {
        self.inner.solver.active_set_refresh
    }

    #[setter]
    fn set_active_set_refresh(&mut self, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let n = periods(value)?;
        self.update(|c| c.solver.active_set_refresh = n)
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

/// The levels of `stack` from its JSON `text`; an error names the level or task
/// at fault (`stack[0].tasks[1]`) and what is wrong with it.
fn stack_levels(text: &str) -> PyResult<Vec<wbc_core::config::LevelConfig>> {
    use serde_json::Value;
    use wbc_core::config::{LevelConfig, TaskConfig};
    let expected =
        "a list of levels {\"name\": str, \"tasks\": [{\"kind\": str, ...}]} was expected";
    let value: Value = serde_json::from_str(text).map_err(|e| invalid("stack", e.to_string()))?;
    let Value::Array(raw) = value else {
        return Err(invalid("stack", expected));
    };
    let mut levels = Vec::with_capacity(raw.len());
    for (i, level) in raw.into_iter().enumerate() {
        let at = format!("stack[{i}]");
        if let Some(Value::Array(tasks)) = level.get("tasks") {
            for (j, task) in tasks.iter().enumerate() {
                if let Err(e) = serde_json::from_value::<TaskConfig>(task.clone()) {
                    return Err(invalid(&format!("{at}.tasks[{j}]"), e.to_string()));
                }
            }
        }
        let level = serde_json::from_value::<LevelConfig>(level)
            .map_err(|e| invalid(&at, e.to_string()))?;
        levels.push(level);
    }
    Ok(levels)
}

/// `solver.active_set_refresh` from Python: an int (not a bool) that fits;
/// the configuration's validation refuses 0.
fn periods(value: &Bound<'_, PyAny>) -> PyResult<u32> {
    let field = "solver.active_set_refresh";
    let expected = format!("must be an integer >= 1 (at most {})", u32::MAX);
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(invalid(field, "must be an integer >= 1, got bool"));
    }
    let n: i64 = match value.extract() {
        Ok(n) => n,
        // An int beyond 64 bits: named by its value, not its type.
        Err(_) if value.is_instance_of::<pyo3::types::PyInt>() => {
            return Err(invalid(field, format!("{expected}, got {}", value.str()?)))
        }
        Err(_) => {
            return Err(invalid(
                field,
                format!("must be an integer >= 1, got {}", type_name(value)),
            ))
        }
    };
    u32::try_from(n).map_err(|_| invalid(field, format!("{expected}, got {n}")))
}

/// The Python type name of `v`, for messages.
fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}
