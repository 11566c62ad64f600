//! `wbc.centre_of_pressure`: the core's centre of pressure of force-sensor readings.

use numpy::PyArray1;
use pyo3::prelude::*;
use wbc_core::stabilizer::centre_of_pressure as core_cop;

use crate::convert::{real_array, shape_string};

/// Centre of pressure of normal forces measured at sensor positions.
///
/// `forces` has shape (n,) [N] and `positions` (n, 2) [m], in one frame; the
/// result is their force-weighted mean (2,) in that frame, or `None` when no
/// force acts. Negative or non-finite readings count as zero, as in the
/// controller's own estimate of each foot's ZMP.
#[pyfunction]
pub(crate) fn centre_of_pressure<'py>(
    py: Python<'py>,
    forces: &Bound<'py, PyAny>,
    positions: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
    let (f, fshape) = real_array(forces, "forces")?;
    let (p, pshape) = real_array(positions, "positions")?;
    if fshape.len() != 1 || pshape != [f.len(), 2] {
        return Err(crate::errors::argument_error(format!(
            "forces (n,) and positions (n, 2) expected, got {} and {}",
            shape_string(&fshape),
            shape_string(&pshape)
        )));
    }
    let points: Vec<[f64; 2]> = p.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
    Ok(core_cop(&f, &points).map(|c| PyArray1::from_slice(py, &c)))
}
