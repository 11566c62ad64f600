//! Python bindings of wbc-core: the extension module `wbc._wbc`, re-exported by the
//! `wbc` package. numpy arrays in and out; every core error becomes a Python exception
//! (see `errors.rs`); a panic of the core is caught at the boundary.

mod bounds;
mod config;
mod controller;
mod convert;
mod errors;
mod frame_clock;
mod frames3d;
mod log_writer;
mod logger;
mod model;
mod monitors;
mod mujoco_loop;
mod plant;
mod task;
mod zmp;

use pyo3::prelude::*;

#[pymodule]
fn _wbc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let c = errors::classes(py)?;
    for (name, class) in [
        ("Error", &c.error),
        ("ModelError", &c.model),
        ("ConfigError", &c.config),
        ("StepError", &c.step),
        ("InternalError", &c.internal),
        ("ArgumentError", &c.argument),
        ("LogFileError", &c.log_file),
    ] {
        m.add(name, class.bind(py))?;
    }
    // Before any accepted step there is no safe command.
    c.step.bind(py).setattr("command", py.None())?;
    c.internal.bind(py).setattr("command", py.None())?;
    m.add_class::<model::PyModel>()?;
    m.add_class::<config::PyControllerConfig>()?;
    m.add_class::<controller::PyController>()?;
    m.add_class::<task::PyTaskHandle>()?;
    m.add_class::<logger::PyMcapLogger>()?;
    m.add_class::<plant::PyReducedPlant>()?;
    m.add_class::<plant::PyPlantFall>()?;
    m.add_class::<monitors::PyFootEdgeCore>()?;
    m.add_class::<monitors::PyFallCore>()?;
    m.add_class::<mujoco_loop::PyMujocoLoop>()?;
    m.add_class::<frame_clock::PyFrameClock>()?;
    m.add_function(wrap_pyfunction!(zmp::centre_of_pressure, m)?)?;
    m.add("REFERENCE_BOUNDS", bounds::as_dict(py)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
