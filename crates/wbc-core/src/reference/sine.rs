//! Experiment 1 (section 3.2): feet fixed, the desired CoM swings forward and
//! backward with an amplitude that grows until the robot falls.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use super::stance::StanceParams;
use super::{clean_time, length, require, Reference, ReferenceError, ReferenceSample};

/// `com.x(t) = base.com.x + A(t) sin(2 pi t / period)`, `A(t) = a0 + growth t`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct SineParams {
    /// The stance the sine is added to.
    pub base: StanceParams,
    /// Amplitude at `t = 0` (m); with 0 the motion also starts at rest.
    pub a0: f64,
    /// Growth of the amplitude (m/s).
    pub growth: f64,
    /// Period of the sine (s); the paper uses 1.5 s.
    pub period: f64,
}

impl Default for SineParams {
    fn default() -> Self {
        Self {
            base: StanceParams::default(),
            a0: 0.0,
            growth: 0.002,
            period: 1.5,
        }
    }
}

impl SineParams {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ReferenceError> {
        self.base.validate()?;
        require(length(self.a0), "a0", "must be finite, within ±1e6 m")?;
        require(
            length(self.growth),
            "growth",
            "must be finite, within ±1e6 m/s",
        )?;
        require(
            self.period.is_finite() && (1e-3..=1e6).contains(&self.period),
            "period",
            "must be 1 ms to 1e6 s",
        )?;
        Ok(())
    }
}

/// The growing CoM sine of experiment 1 around a fixed stance.
#[derive(Clone, Debug)]
pub struct SineReference {
    params: SineParams,
    base: ReferenceSample,
}

impl SineReference {
    /// A sine reference from checked parameters.
    pub fn new(params: &SineParams) -> Result<Self, ReferenceError> {
        params.validate()?;
        Ok(Self {
            params: params.clone(),
            base: params.base.to_sample(),
        })
    }

    /// Amplitude `A(t) = a0 + growth t` (m).
    pub fn amplitude(&self, t: f64) -> f64 {
        self.params.a0 + self.params.growth * clean_time(t)
    }
}

impl Reference for SineReference {
    fn sample(&self, t: f64) -> ReferenceSample {
        let t = clean_time(t);
        let mut s = self.base;
        s.com.x += self.amplitude(t) * (TAU * t / self.params.period).sin();
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> SineReference {
        SineReference::new(&SineParams {
            a0: 0.01,
            growth: 0.004,
            period: 1.5,
            ..SineParams::default()
        })
        .expect("valid")
    }

    #[test]
    fn amplitude_grows_linearly() {
        let r = reference();
        assert!((r.amplitude(0.0) - 0.01).abs() < 1e-15);
        assert!((r.amplitude(10.0) - 0.05).abs() < 1e-15);
        assert!((r.amplitude(-3.0) - 0.01).abs() < 1e-15);
    }

    #[test]
    fn sine_law_at_hand_computed_times() {
        let r = reference();
        let base_x = StanceParams::default().com[0];
        // Quarter period t = 0.375 s: sin = 1, A = 0.01 + 0.0015.
        let s = r.sample(0.375);
        assert!((s.com.x - base_x - 0.0115).abs() < 1e-15);
        // Three quarters into the 6th period, t = 1.5 * 5.75 = 8.625 s: sin = -1,
        // A = 0.01 + 0.004 * 8.625 = 0.0445.
        let s = r.sample(8.625);
        assert!((s.com.x - base_x + 0.0445).abs() < 1e-14);
        // Every half period the CoM is back over the base.
        for k in 0..20 {
            let s = r.sample(0.75 * k as f64);
            assert!((s.com.x - base_x).abs() < 1e-14);
        }
    }

    #[test]
    fn only_the_com_x_moves() {
        let r = reference();
        let a = r.sample(0.0);
        let b = r.sample(0.4);
        assert_eq!(a.left_in_right, b.left_in_right);
        assert_eq!(a.body, b.body);
        assert_eq!(a.com.y, b.com.y);
        assert_eq!(a.com.z, b.com.z);
    }

    #[test]
    fn zero_period_is_rejected() {
        let p = SineParams {
            period: 0.0,
            ..SineParams::default()
        };
        assert_eq!(SineReference::new(&p).expect_err("invalid").field, "period");
    }
}
