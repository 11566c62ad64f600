//! Python bindings of wbc-core: the extension module `wbc._wbc`, re-exported by the
//! `wbc` package. numpy arrays in and out; every core error becomes a Python exception
//! (see [`errors`]), none of them a panic.

mod convert;
mod errors;
mod model;

use pyo3::prelude::*;

#[pymodule]
fn _wbc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ModelError", m.py().get_type::<errors::ModelError>())?;
    m.add_class::<model::PyModel>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
