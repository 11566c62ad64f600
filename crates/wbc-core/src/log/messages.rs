//! The shapes of the standard wbc messages, from which `schemars` generates
//! their JSON schemas (field docs become the schemas' descriptions). The
//! messages themselves are written by hand into a reused buffer (see
//! [`super::TelemetryLog`]), so these types are never built.

#![allow(dead_code)] // shapes for the schema generator only

use std::collections::BTreeMap;

use schemars::generate::SchemaSettings;
use schemars::JsonSchema;
use serde_json::Value;

/// A planar vector [m] (null when not finite).
#[derive(JsonSchema)]
#[schemars(inline)]
pub(crate) struct Xy {
    pub x: f64,
    pub y: f64,
}

/// A vector (null entries when not finite).
#[derive(JsonSchema)]
#[schemars(inline)]
pub(crate) struct Xyz {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// Joint positions and commands [rad], one value per joint in model order.
#[derive(JsonSchema)]
#[schemars(title = "wbc.JointState")]
pub(crate) struct JointState {
    /// controller time [s]
    t: f64,
    /// measured joint positions q [rad]
    position: Vec<f64>,
    /// commanded joint positions q_cmd [rad]
    command: Vec<f64>,
}

/// Centre of mass in the right-foot sole frame [m]
#[derive(JsonSchema)]
#[schemars(title = "wbc.Com")]
pub(crate) struct Com {
    /// controller time [s]
    t: f64,
    /// reference CoM [m]
    desired: Xyz,
    /// CoM from the kinematics [m]
    actual: Xyz,
}

/// Zero-moment points in the right-foot sole frame [m]
#[derive(JsonSchema)]
#[schemars(title = "wbc.Zmp")]
pub(crate) struct Zmp {
    /// controller time [s]
    t: f64,
    /// reference ZMP [m]
    desired: Xy,
    /// ZMP from the 8 force sensors [m]
    measured: Xy,
    /// centre of pressure of the left foot [m]
    left: Xy,
    /// centre of pressure of the right foot [m]
    right: Xy,
}

/// ZMP stabilizer: error, NPID output and the corrections it makes
#[derive(JsonSchema)]
#[schemars(title = "wbc.Stabilizer")]
pub(crate) struct Stabilizer {
    /// controller time [s]
    t: f64,
    /// weighted ZMP error, eq. (14) [m]
    zmp_error: Xy,
    /// NPID output, eq. (15) [m]
    u: Xy,
    /// CoM correction after the spherical projection, eq. (18) [m]
    com_correction: Xyz,
    /// body orientation correction, eq. (20) [rad, rotation vector]
    tilt: Xyz,
    /// whether the stabilizer acts
    enabled: bool,
    /// foot damping's roll and pitch of the left foot [rad]
    foot_compliance_left: Xy,
    /// foot damping's roll and pitch of the right foot [rad]
    foot_compliance_right: Xy,
    /// foot force difference control's raise of the left foot over the right [m]
    foot_height_offset: f64,
}

/// Task errors, by task in priority order
#[derive(JsonSchema)]
#[schemars(title = "wbc.TaskErrors")]
pub(crate) struct TaskErrors {
    /// controller time [s]
    t: f64,
    /// error vector of each task, per control period
    errors: BTreeMap<String, Vec<f64>>,
    /// Euclidean norm of each task error
    norms: BTreeMap<String, f64>,
}

/// Stability margins of the ZMP to the support polygon, section 2.2.3 [m]
#[derive(JsonSchema)]
#[schemars(title = "wbc.Margins")]
pub(crate) struct Margins {
    /// controller time [s]
    t: f64,
    /// current margin along x [m]
    mx: f64,
    /// current margin along y [m]
    my: f64,
    /// smallest margin along x over the interval [m]
    mx_min: f64,
    /// smallest margin along y over the interval [m]
    my_min: f64,
    /// the robot's ZMP inside the support polygon of the feet in contact [m]
    support_margin: f64,
    /// smallest support margin over the run [m]
    support_margin_min: f64,
    /// smallest margin along x, a foot counted from the robot's ZMP load [m]
    mx_min_robot: f64,
    /// smallest margin along y, a foot counted from the robot's ZMP load [m]
    my_min_robot: f64,
}

/// The JSON schema of `T` (draft 2020-12, every subschema inlined, so that
/// Foxglove reads the fields without resolving references).
pub(crate) fn schema_of<T: JsonSchema>() -> Value {
    let settings = SchemaSettings::draft2020_12().with(|s| s.inline_subschemas = true);
    settings
        .into_generator()
        .into_root_schema_for::<T>()
        .to_value()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_carry_the_field_docs_inline() {
        let zmp = schema_of::<Zmp>();
        assert_eq!(zmp["title"], "wbc.Zmp");
        assert_eq!(
            zmp["$schema"],
            "https://json-schema.org/draft/2020-12/schema"
        );
        assert_eq!(
            zmp["description"],
            "Zero-moment points in the right-foot sole frame [m]"
        );
        let measured = &zmp["properties"]["measured"];
        assert_eq!(measured["description"], "ZMP from the 8 force sensors [m]");
        assert_eq!(measured["properties"]["x"]["type"], "number");
        assert_eq!(measured["required"], serde_json::json!(["x", "y"]));
        assert!(zmp.get("$defs").is_none(), "no references: {zmp}");
        let required = zmp["required"].as_array().map(Vec::len);
        assert_eq!(required, Some(5));
        let stabilizer = schema_of::<Stabilizer>();
        assert_eq!(stabilizer["properties"]["enabled"]["type"], "boolean");
    }
}
