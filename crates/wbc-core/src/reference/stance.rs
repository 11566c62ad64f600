//! A constant reference: both feet still, CoM and body held (standing,
//! and the base of experiments 1 and 2).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::{length, require, Reference, ReferenceError, ReferenceSample};

/// A fixed stance, in the right sole frame. Defaults suit HOAP-3: sole
/// centres 0.088 m apart, CoM midway between them at 0.28 m (knees bent).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct StanceParams {
    /// Left sole position in the right sole frame (m).
    pub left_position: [f64; 3],
    /// Left sole orientation in the right sole frame, roll-pitch-yaw (rad).
    pub left_rpy: [f64; 3],
    /// Desired CoM in the right sole frame (m).
    pub com: [f64; 3],
    /// Desired body orientation in the right sole frame, roll-pitch-yaw (rad).
    pub body_rpy: [f64; 3],
}

impl Default for StanceParams {
    fn default() -> Self {
        Self {
            left_position: [0.0, 0.088, 0.0],
            left_rpy: [0.0; 3],
            com: [0.0, 0.044, 0.28],
            body_rpy: [0.0; 3],
        }
    }
}

fn finite(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn lengths(v: &[f64; 3]) -> bool {
    v.iter().all(|&x| length(x))
}

impl StanceParams {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ReferenceError> {
        require(
            lengths(&self.left_position),
            "left_position",
            "must be finite, within ±1e6 m",
        )?;
        require(finite(&self.left_rpy), "left_rpy", "must be finite")?;
        require(lengths(&self.com), "com", "must be finite, within ±1e6 m")?;
        require(finite(&self.body_rpy), "body_rpy", "must be finite")?;
        Ok(())
    }

    /// The sample these parameters describe.
    pub fn to_sample(&self) -> ReferenceSample {
        let [x, y, z] = self.left_position;
        let [lr, lp, ly] = self.left_rpy;
        let [br, bp, by] = self.body_rpy;
        ReferenceSample {
            left_in_right: Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_euler_angles(lr, lp, ly),
            ),
            com: Vector3::from(self.com),
            body: UnitQuaternion::from_euler_angles(br, bp, by),
        }
    }
}

/// The same sample at every time.
#[derive(Clone, Debug)]
pub struct StanceReference {
    sample: ReferenceSample,
}

impl StanceReference {
    /// A constant reference from checked parameters.
    pub fn new(params: &StanceParams) -> Result<Self, ReferenceError> {
        params.validate()?;
        Ok(Self {
            sample: params.to_sample(),
        })
    }

    /// A constant reference holding `sample` (e.g. the measured initial pose).
    pub fn from_sample(sample: ReferenceSample) -> Self {
        Self { sample }
    }
}

impl Reference for StanceReference {
    fn sample(&self, _t: f64) -> ReferenceSample {
        self.sample
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_and_as_configured() {
        let r = StanceReference::new(&StanceParams::default()).expect("valid");
        let s = r.sample(0.0);
        assert_eq!(s, r.sample(123.4));
        assert_eq!(s, r.sample(f64::NAN));
        assert!(
            (s.left_in_right.translation.vector - Vector3::new(0.0, 0.088, 0.0)).norm() < 1e-15
        );
        assert!(s.left_in_right.rotation.angle() < 1e-15);
        assert!((s.com - Vector3::new(0.0, 0.044, 0.28)).norm() < 1e-15);
        assert!(s.body.angle() < 1e-15);
    }

    #[test]
    fn orientations_follow_roll_pitch_yaw() {
        let p = StanceParams {
            body_rpy: [0.0, 0.1, 0.0],
            left_rpy: [0.0, 0.0, -0.2],
            ..StanceParams::default()
        };
        let s = StanceReference::new(&p).expect("valid").sample(1.0);
        assert!((s.body.scaled_axis() - Vector3::new(0.0, 0.1, 0.0)).norm() < 1e-15);
        assert!(
            (s.left_in_right.rotation.scaled_axis() - Vector3::new(0.0, 0.0, -0.2)).norm() < 1e-15
        );
    }

    #[test]
    fn non_finite_values_are_rejected() {
        let p = StanceParams {
            com: [0.0, f64::NAN, 0.28],
            ..StanceParams::default()
        };
        assert_eq!(StanceReference::new(&p).expect_err("invalid").field, "com");
    }
}
