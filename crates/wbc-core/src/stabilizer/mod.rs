//! The ZMP-based stabilizer of section 2.2: ZMP of each foot from its force
//! sensors, weighted ZMP error (eq. 11-14), nonlinear PID (eq. 15-17),
//! spherical projection onto the CoM task (eq. 18-19) and body tilt (eq. 20).

pub mod contact;
pub mod desired_zmp;
pub mod foot_damping;
pub mod force_difference;
pub mod npid;
pub mod sphere;
#[allow(clippy::module_inception)]
pub mod stabilizer;
pub mod support_polygon;
pub mod zmp;

pub use contact::{ContactEstimate, ContactEstimator, FootFrames, Pads};
pub use desired_zmp::{cart_table_zmp, DesiredZmp, GRAVITY};
pub use foot_damping::{FootDamping, FootDampingParams, FootLoad};
pub use force_difference::{planned_left_share, ForceDifference, ForceDifferenceParams};
pub use npid::{nonlinear_gain, FastSign, Npid, Npid2, NpidParams};
pub use sphere::{spherical_projection, tilt_compensation, MAX_SPHERE_ANGLE};
pub use stabilizer::{Stabilizer, StabilizerOutput, StabilizerParams};
pub use support_polygon::SupportPolygon;
pub use zmp::{centre_of_pressure, foot_zmp, zmp_error, FootZmp};

/// A stabilizer parameter outside its valid range, named by its path in the
/// configuration (e.g. `npid_x.delta1`).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("invalid stabilizer parameter `{field}`: {reason}")]
pub struct ParamError {
    /// Path of the offending field.
    pub field: String,
    /// What is wrong with it.
    pub reason: &'static str,
}

impl ParamError {
    /// An error on `field`.
    pub fn new(field: &str, reason: &'static str) -> Self {
        Self {
            field: field.to_owned(),
            reason,
        }
    }

    /// The same error seen from the enclosing struct's field `parent`.
    pub fn within(self, parent: &str) -> Self {
        Self {
            field: format!("{parent}.{}", self.field),
            reason: self.reason,
        }
    }
}
