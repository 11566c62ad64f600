//! The ranges a reference's parameters must lie in, one table for every way
//! of setting them: scenario files (`wbc run`, `wbc-sim`) and Python
//! (`Controller.set_reference_walk`), so that no reader allows what another
//! refuses.

/// One parameter's range: `lo <= x <= hi` (`x < hi` when `open`), with the
/// range as the error messages write it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamRange {
    pub name: &'static str,
    pub lo: f64,
    pub hi: f64,
    pub open: bool,
    pub expected: &'static str,
}

impl ParamRange {
    /// Whether `x` is in the range (never for NaN).
    pub fn contains(&self, x: f64) -> bool {
        x >= self.lo && (x < self.hi || (!self.open && x == self.hi))
    }
}

const fn closed(name: &'static str, lo: f64, hi: f64, expected: &'static str) -> ParamRange {
    ParamRange {
        name,
        lo,
        hi,
        open: false,
        expected,
    }
}

/// Every parameter of a reference (sine and walk; `period` is both's).
pub const REFERENCE_BOUNDS: [ParamRange; 9] = [
    closed("amplitude", 0.0, 0.2, "0 to 0.2 m"),
    closed("period", 1e-3, 1e6, "1 ms to 1e6 s"),
    closed("growth", 0.0, 0.1, "0 to 0.1 m/s"),
    closed("step_length", -0.2, 0.2, "-0.2 to 0.2 m"),
    closed("step_height", 0.0, 0.1, "0 to 0.1 m"),
    ParamRange {
        name: "double_support",
        lo: 0.0,
        hi: 1.0,
        open: true,
        expected: "0 to below 1",
    },
    closed("start_ramp", 0.0, 1e6, "0 to 1e6 s"),
    closed("com_sway", 0.0, 2.0, "0 to 2"),
    closed("com_drop", 0.0, 0.2, "0 to 0.2 m"),
];

/// The range of the parameter `name`, if it has one.
pub fn reference_bound(name: &str) -> Option<&'static ParamRange> {
    REFERENCE_BOUNDS.iter().find(|r| r.name == name)
}

#[cfg(test)]
mod tests {
    use super::reference_bound;

    #[test]
    fn closed_and_open_ends_and_nan() {
        let dsup = reference_bound("double_support").expect("a bound");
        assert!(dsup.contains(0.0) && dsup.contains(0.99) && !dsup.contains(1.0));
        let len = reference_bound("step_length").expect("a bound");
        assert!(len.contains(-0.2) && len.contains(0.2) && !len.contains(0.21));
        assert!(!len.contains(f64::NAN) && !len.contains(-0.2000001));
        assert!(reference_bound("gait").is_none());
    }
}
