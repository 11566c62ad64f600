//! `wbc.ReducedPlant`: the reduced cart-table plant of `wbc run`, one period
//! per `step`, with the operations of the plant protocol (`wbc.plants`).

use std::sync::{Mutex, MutexGuard};

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use wbc_core::plant::{
    settled_posture, GroundTilt, Noise, Plant, PlantDisturbances, ReducedError, ReducedPlant,
    SettleError, MAX_NOISE_N, MAX_PAYLOAD_KG, SETTLE_STEPS,
};

use crate::config::PyControllerConfig;
use crate::convert::{arg, configuration, fixed, vector, Real};
use crate::errors::{config_error, config_message, detached, invalid, model_message, step_error};
use crate::model::PyModel;

/// A fall of a plant: the time of the period it fell in [s] and why.
#[pyclass(name = "PlantFall", module = "wbc", frozen, get_all)]
pub struct PyPlantFall {
    /// Time of the period the plant fell in, s.
    time: f64,
    /// What happened, in words.
    cause: String,
}

#[pymethods]
impl PyPlantFall {
    fn __repr__(&self) -> String {
        format!("PlantFall(time={}, cause={:?})", self.time, self.cause)
    }
}

/// The reduced cart-table plant of `wbc run`: ideal position servos (the
/// command is the next period's measured `q`), rigid flat feet, the cart-table
/// ZMP of the kinematic CoM turned into the 8 force readings; it falls when
/// that ZMP leaves the support polygon. The disturbances are a scenario's
/// (`[disturbances]`, docs/scenarios.md): `com_offset` [m], a payload
/// (`payload_mass` [kg] at `payload_position` [m] in `payload_link`'s frame,
/// the right-foot frame without a link), a ground seen tilted by
/// `ground_tilt_deg` (roll, pitch) from `tilt_start` [s] over `tilt_ramp` [s],
/// force noise of `noise_std` [N] from `noise_seed`.
///
/// Raises `wbc.ConfigError` naming the argument (an unknown frame or link, a
/// value out of range), `ValueError` for a `q0` of the wrong shape or not finite.
#[pyclass(name = "ReducedPlant", module = "wbc", frozen)]
pub struct PyReducedPlant {
    inner: Mutex<ReducedPlant>,
    nq: usize,
    joint_names: Vec<String>,
}

/// A plant error: a bad name or value is the caller's (`ConfigError`),
/// joint positions a `ValueError`, like a measurement the plant refuses.
fn plant_error(e: ReducedError) -> PyErr {
    match e {
        ReducedError::UnknownFrame { .. } | ReducedError::Frames(_) => {
            config_message(e.to_string())
        }
        ReducedError::UnknownPayloadLink(name, hint) => invalid(
            "payload_link",
            format!("the model has no link '{name}'{hint}"),
        ),
        // The core's field as this constructor's keyword argument.
        ReducedError::BadDisturbance { field, reason } => invalid(
            match field {
                "payload.mass" => "payload_mass",
                "payload.position" => "payload_position",
                "sensor_noise.std_n" => "noise_std",
                other => other,
            },
            reason,
        ),
        other => crate::errors::argument_error(format!("reduced plant: {other}")),
    }
}

/// A finite real argument, in `[lo, hi]`; `ConfigError` naming it otherwise.
fn bounded(field: &str, v: Real, lo: f64, hi: f64) -> PyResult<f64> {
    if v.0.is_finite() && (lo..=hi).contains(&v.0) {
        Ok(v.0)
    } else {
        Err(invalid(
            field,
            format!("must be finite and within [{lo}, {hi}], got {}", v.0),
        ))
    }
}

/// An optional array argument of `N` finite entries; `ConfigError` naming it.
fn array<const N: usize>(field: &str, obj: Option<&Bound<'_, PyAny>>) -> PyResult<[f64; N]> {
    let Some(obj) = obj else {
        return Ok([0.0; N]);
    };
    let v = fixed(obj, field, &[N]).map_err(|e| invalid(field, e.value(obj.py()).to_string()))?;
    let mut out = [0.0; N];
    out.copy_from_slice(&v);
    Ok(out)
}

impl PyReducedPlant {
    /// The plant; a poisoned lock is harmless, no core call panics.
    fn lock(&self) -> MutexGuard<'_, ReducedPlant> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }
}

#[pymethods]
impl PyReducedPlant {
    #[new]
    #[pyo3(signature = (
        model, config, q0, *, com_offset=None, payload_mass=Real(0.0), payload_position=None,
        payload_link=None, ground_tilt_deg=None, tilt_start=Real(0.0), tilt_ramp=Real(0.0),
        noise_std=Real(0.0), noise_seed=0
    ), text_signature = "(model, config, q0, *, com_offset=None, payload_mass=0.0, \
        payload_position=None, payload_link=None, ground_tilt_deg=None, tilt_start=0.0, \
        tilt_ramp=0.0, noise_std=0.0, noise_seed=0)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        model: PyRef<'_, PyModel>,
        config: PyRef<'_, PyControllerConfig>,
        q0: &Bound<'_, PyAny>,
        com_offset: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = arg::payload_mass)] payload_mass: Real,
        payload_position: Option<&Bound<'_, PyAny>>,
        payload_link: Option<String>,
        ground_tilt_deg: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = arg::tilt_start)] tilt_start: Real,
        #[pyo3(from_py_with = arg::tilt_ramp)] tilt_ramp: Real,
        #[pyo3(from_py_with = arg::noise_std)] noise_std: Real,
        #[pyo3(from_py_with = arg::noise_seed)] noise_seed: u64,
    ) -> PyResult<PyReducedPlant> {
        let model = model.shared();
        let q0 = configuration(q0, model.nq())?;
        // These two decide whether there is a payload or noise at all (a NaN or
        // negative one would make none): checked here, before that choice.
        let mass = bounded("payload_mass", payload_mass, 0.0, MAX_PAYLOAD_KG)?;
        let position = array::<3>("payload_position", payload_position)?;
        let deg = array::<2>("ground_tilt_deg", ground_tilt_deg)?;
        let noise_std = bounded("noise_std", noise_std, 0.0, MAX_NOISE_N)?;
        let disturbances = PlantDisturbances {
            com_offset: array::<3>("com_offset", com_offset)?,
            payload: (mass > 0.0 || payload_link.is_some()).then_some((
                mass,
                payload_link,
                position,
            )),
            noise: (noise_std > 0.0).then(|| (Noise::new(noise_seed), noise_std)),
            // Its angles and times are checked by the plant itself.
            tilt: GroundTilt {
                deg,
                start: tilt_start.0,
                ramp: tilt_ramp.0,
            },
        };
        let config = config.inner.clone();
        let plant = detached(
            py,
            || ReducedPlant::new(&model, &config, disturbances, &q0),
            plant_error,
        )?;
        Ok(PyReducedPlant {
            inner: Mutex::new(plant),
            nq: model.nq(),
            joint_names: model.joint_names().to_vec(),
        })
    }

    /// `config` as this plant serves it: the force difference control off and
    /// the foot damping counting a foot from the stabilizer's load (rigid
    /// soles; docs/plants.md). `wbc run` drives the controller with it.
    #[staticmethod]
    fn served(config: PyRef<'_, PyControllerConfig>) -> PyControllerConfig {
        PyControllerConfig {
            inner: ReducedPlant::served(&config.inner),
        }
    }

    /// `q0` after `steps` periods of the stance reference on ideal servos
    /// (stabilizer off, the weight spread evenly): `wbc run`'s start posture,
    /// with `wbc run`'s number of periods when `steps` is None.
    #[staticmethod]
    #[pyo3(signature = (model, config, q0, steps=None))]
    fn settled_posture<'py>(
        py: Python<'py>,
        model: PyRef<'_, PyModel>,
        config: PyRef<'_, PyControllerConfig>,
        q0: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = arg::steps)] steps: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let steps = steps.unwrap_or(SETTLE_STEPS);
        let model = model.shared();
        let q0 = configuration(q0, model.nq())?;
        let config = config.inner.clone();
        let q = detached(
            py,
            || settled_posture(&model, &config, &q0, steps),
            |e| match e {
                SettleError::Config(e) => config_error(e),
                SettleError::Step(e) => step_error(py, e.to_string(), None),
                e @ SettleError::TooHeavy { .. } => model_message(e.to_string()),
            },
        )?;
        Ok(vector(py, &q))
    }

    /// Time of the current period [s].
    #[getter]
    fn time(&self) -> f64 {
        self.lock().time()
    }

    /// The control period [s] (the configuration's `dt`).
    #[getter]
    fn dt(&self) -> f64 {
        self.lock().dt()
    }

    /// Robot plus payload [kg].
    #[getter]
    fn mass(&self) -> f64 {
        self.lock().mass()
    }

    /// The joint order of `q`, `set_command` and `command`: the model's.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.joint_names.clone()
    }

    /// The joint positions the controller is given this period [rad].
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.lock().measured_q())
    }

    /// The command applied this period [rad] (at first, the start posture).
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector(py, self.lock().command())
    }

    /// The 8 force readings of this period [N], shape (2, 4): row 0 the left
    /// sole's channels 0-3, row 1 the right sole's.
    fn fsr_forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let f = *self.lock().forces();
        Array2::from_shape_fn((2, 4), |(i, j)| f[4 * i + j]).into_pyarray(py)
    }

    /// Takes the command for this period (shape `(nq,)`, finite; `ValueError`
    /// otherwise). It is the next period's measured `q`.
    fn set_command(&self, py: Python<'_>, q_cmd: &Bound<'_, PyAny>) -> PyResult<()> {
        let q = configuration(q_cmd, self.nq)?;
        let mut guard = self.lock();
        let plant: &mut ReducedPlant = &mut guard;
        detached(py, || plant.apply(&q), plant_error)
    }

    /// Ends the period, `time` one period on: a ZMP off the support polygon
    /// is a fall (latched at this period's time; the plant then measures no
    /// more and stays, a further `step` does nothing); otherwise the plant
    /// measures its command.
    fn step(&self, py: Python<'_>) -> PyResult<()> {
        let mut guard = self.lock();
        let plant: &mut ReducedPlant = &mut guard;
        detached(py, || plant.advance(), plant_error)
    }

    /// The first fall, or `None`.
    fn check_fall(&self) -> Option<PyPlantFall> {
        self.lock().fall().map(|f| PyPlantFall {
            time: f.t,
            cause: f.cause.to_string(),
        })
    }

    /// The CoM and the left sole's origin in the right sole frame of this
    /// period [m], each shape (3,).
    fn right_foot_view<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (com, left) = self.lock().in_right_foot();
        (vector(py, &com), vector(py, &left))
    }

    fn __repr__(&self) -> String {
        let plant = self.lock();
        format!(
            "ReducedPlant(t={}, nq={}, fell={})",
            plant.time(),
            self.nq,
            plant.fall().is_some()
        )
    }
}
