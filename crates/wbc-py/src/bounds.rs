//! The bounds a scenario file puts on its reference's parameters, applied to the
//! same parameters given from Python (`Controller.set_reference_walk`) and read
//! by `wbc.scenario` (`REFERENCE_BOUNDS`), so that a walk that a scenario file
//! may not ask for cannot be set from Python either. They are those of `wbc run`'s
//! scenario reader (`crates/wbc-cli/src/run/scenario.rs`).

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::invalid;

/// One parameter's range: `lo <= x <= hi` (`x < hi` when `open`), with the
/// range as the error message writes it.
pub(crate) struct Range {
    pub(crate) name: &'static str,
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) open: bool,
    pub(crate) expected: &'static str,
}

impl Range {
    fn contains(&self, x: f64) -> bool {
        x >= self.lo && (x < self.hi || (!self.open && x == self.hi))
    }
}

const fn range(name: &'static str, lo: f64, hi: f64, expected: &'static str) -> Range {
    Range {
        name,
        lo,
        hi,
        open: false,
        expected,
    }
}

/// Every parameter of a scenario's `[reference]` (sine and walk; `period` is
/// both's).
pub(crate) const REFERENCE: [Range; 9] = [
    range("amplitude", 0.0, 0.2, "0 to 0.2 m"),
    range("period", 1e-3, 1e6, "1 ms to 1e6 s"),
    range("growth", 0.0, 0.1, "0 to 0.1 m/s"),
    range("step_length", -0.2, 0.2, "-0.2 to 0.2 m"),
    range("step_height", 0.0, 0.1, "0 to 0.1 m"),
    Range {
        name: "double_support",
        lo: 0.0,
        hi: 1.0,
        open: true,
        expected: "0 to below 1",
    },
    range("start_ramp", 0.0, 1e6, "0 to 1e6 s"),
    range("com_sway", 0.0, 2.0, "0 to 2"),
    range("com_drop", 0.0, 0.2, "0 to 0.2 m"),
];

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
    match REFERENCE.iter().find(|r| r.name == name) {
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
    for r in &REFERENCE {
        d.set_item(r.name, (r.lo, r.hi, !r.open, r.expected))?;
    }
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::{number, REFERENCE};

    #[test]
    fn ranges_and_numbers() {
        let dsup = REFERENCE
            .iter()
            .find(|r| r.name == "double_support")
            .unwrap();
        assert!(dsup.contains(0.0) && dsup.contains(0.99) && !dsup.contains(1.0));
        let len = REFERENCE.iter().find(|r| r.name == "step_length").unwrap();
        assert!(len.contains(-0.2) && len.contains(0.2) && !len.contains(0.21));
        assert!(!len.contains(f64::NAN));
        assert_eq!(number(10.0), "10");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(-0.25), "-0.25");
    }
}
