//! Python bindings of wbc-core: the extension module `wbc._wbc`, re-exported by the
//! `wbc` package. numpy arrays in and out; every core error becomes a Python exception
//! (see `errors.rs`), none of them a panic.

mod config;
mod controller;
mod convert;
mod errors;
mod logger;
mod model;

use pyo3::prelude::*;

#[pymodule]
fn _wbc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add("ConfigError", py.get_type::<errors::ConfigError>())?;
    let step_error = py.get_type::<errors::StepError>();
    // Before any accepted step there is no safe command.
    step_error.setattr("command", py.None())?;
    m.add("StepError", step_error)?;
    m.add_class::<model::PyModel>()?;
    m.add_class::<config::PyControllerConfig>()?;
    m.add_class::<controller::PyController>()?;
    m.add_class::<logger::PyMcapLogger>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
