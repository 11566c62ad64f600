//! Reference motions sampled by the controller each period, all expressed in
//! the right sole frame (section 2.1.2) so that cyclic motions need no world
//! frame: a constant stance, the growing sine of experiment 1 (section 3.2)
//! and a switching-free walking pattern (sections 3.4-3.5).

pub mod bounds;
pub mod request;
pub mod sine;
pub mod stance;
pub mod walk;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

pub use request::ReferenceRequest;
pub use sine::{SineParams, SineReference};
pub use stance::{StanceParams, StanceReference};
pub use walk::{Support, WalkParams, WalkReference};

/// Desired values of the tasks at one instant, in the right sole frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSample {
    /// Desired pose of the left sole frame in the right sole frame (eq. 1-3).
    pub left_in_right: Isometry3<f64>,
    /// Desired CoM position (eq. 5).
    pub com: Vector3<f64>,
    /// Desired body orientation (eq. 7).
    pub body: UnitQuaternion<f64>,
}

/// Something that yields a [`ReferenceSample`] for any time, without allocating.
pub trait Reference {
    /// The desired values at time `t` (s). Times before 0, or non-finite,
    /// give the sample at 0.
    fn sample(&self, t: f64) -> ReferenceSample;
}

/// A reference parameter outside its valid range.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("invalid reference parameter `{field}`: {reason}")]
pub struct ReferenceError {
    /// Name of the offending field.
    pub field: &'static str,
    /// What is wrong with it.
    pub reason: &'static str,
}

/// Largest length a reference takes (m), and largest sine growth (m/s): the
/// step's bound on q. Beyond it (1e300 is finite) the task errors' squares
/// overflow, and every later step was refused for a non-finite solution that
/// named a joint, not the reference.
pub const MAX_REFERENCE_LENGTH: f64 = 1e6;

/// A finite value within ±[`MAX_REFERENCE_LENGTH`].
pub(crate) fn length(x: f64) -> bool {
    x.abs() <= MAX_REFERENCE_LENGTH
}

pub(crate) fn require(
    ok: bool,
    field: &'static str,
    reason: &'static str,
) -> Result<(), ReferenceError> {
    if ok {
        Ok(())
    } else {
        Err(ReferenceError { field, reason })
    }
}

/// Time made safe to evaluate: negative or non-finite times are 0.
pub(crate) fn clean_time(t: f64) -> f64 {
    if t.is_finite() && t > 0.0 {
        t
    } else {
        0.0
    }
}

/// Configuration of one of the reference kinds, as written in a config file
/// (`[reference.walk]`, `[reference.sine]` or `[reference.stance]`).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum ReferenceParams {
    /// Constant stance.
    Stance(StanceParams),
    /// Experiment 1: CoM sine of growing amplitude.
    Sine(SineParams),
    /// Cyclic walking.
    Walk(WalkParams),
}

impl Default for ReferenceParams {
    fn default() -> Self {
        Self::Stance(StanceParams::default())
    }
}

/// Any of the provided references, chosen at run time.
#[derive(Clone, Debug)]
pub enum AnyReference {
    /// Constant stance.
    Stance(StanceReference),
    /// Experiment 1.
    Sine(SineReference),
    /// Cyclic walking.
    Walk(WalkReference),
}

impl AnyReference {
    /// Builds the reference described by `params`, checking them.
    pub fn new(params: &ReferenceParams) -> Result<Self, ReferenceError> {
        Ok(match params {
            ReferenceParams::Stance(p) => Self::Stance(StanceReference::new(p)?),
            ReferenceParams::Sine(p) => Self::Sine(SineReference::new(p)?),
            ReferenceParams::Walk(p) => Self::Walk(WalkReference::new(p)?),
        })
    }
}

impl Reference for AnyReference {
    fn sample(&self, t: f64) -> ReferenceSample {
        match self {
            Self::Stance(r) => r.sample(t),
            Self::Sine(r) => r.sample(t),
            Self::Walk(r) => r.sample(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_reference_dispatches() {
        let walk = AnyReference::new(&ReferenceParams::Walk(WalkParams::default())).expect("valid");
        let direct = WalkReference::new(&WalkParams::default()).expect("valid");
        assert_eq!(walk.sample(3.3), direct.sample(3.3));
        let stance = AnyReference::new(&ReferenceParams::default()).expect("valid");
        assert_eq!(stance.sample(0.0), stance.sample(10.0));
    }

    #[test]
    fn params_parse_from_toml() {
        #[derive(Deserialize)]
        struct Cfg {
            reference: ReferenceParams,
        }
        let c: Cfg = toml::from_str("[reference.walk]\nstep_length = 0.04\n").expect("parses");
        match c.reference {
            ReferenceParams::Walk(w) => assert_eq!(w.step_length, 0.04),
            other => panic!("parsed as {other:?}"),
        }
        assert!(toml::from_str::<Cfg>("[reference.walk]\nstep_lenght = 0.04\n").is_err());
        assert!(toml::from_str::<Cfg>("[reference.jog]\n").is_err());
    }
}
