//! The bounds a scenario file puts on its reference's parameters, applied to the
//! same parameters given from Python (`Controller.set_reference_walk`) and read
//! by `wbc.scenario` (`REFERENCE_BOUNDS`), so that a walk that a scenario file
//! may not ask for cannot be set from Python either: the core's table, which
//! `wbc run`'s scenario reader applies too.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use wbc_core::reference::bounds::{reference_bound, REFERENCE_BOUNDS};

use crate::errors::invalid;

/// `x` as the messages write it: plainly, or with an exponent when very large or
/// small (`1e300`, not 301 digits).
fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `x`, the reference parameter `name`, within its scenario bounds; a
/// `wbc.ConfigError` for `reference.<name>` otherwise, worded as a scenario
/// file's (`10 is out of range: -0.2 to 0.2 m`).
pub(crate) fn check(name: &str, x: f64) -> PyResult<f64> {
    match reference_bound(name) {
        Some(r) if !r.contains(x) => Err(invalid(
            &format!("reference.{name}"),
            format!("{} is out of range: {}", number(x), r.expected),
        )),
        _ => Ok(x),
    }
}

/// `REFERENCE_BOUNDS` of the module: name to `(lo, hi, hi_included, expected)`.
pub(crate) fn as_dict(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for r in &REFERENCE_BOUNDS {
        d.set_item(r.name, (r.lo, r.hi, !r.open, r.expected))?;
    }
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::number;

    #[test]
    fn numbers_as_the_messages_write_them() {
        assert_eq!(number(10.0), "10");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(-0.25), "-0.25");
    }
}
