//! Foxglove's 3D messages of a run's log, `/tf` and `/scene`, built from the
//! model's kinematics at the measured joints and the controller's telemetry.
//!
//! They are the bytes `wbc.sim.foxglove_log` builds with the Foxglove SDK: the
//! same arithmetic in the same order (MuJoCo's `mju_mat2Quat`, the sole
//! corners' scalar sums), so a log does not depend on which of the two wrote it.

use std::sync::Arc;

use wbc_core::kinematics::{forward_kinematics, frame_placement};
use wbc_core::log::ChannelId;
use wbc_core::{Data, FrameId, Model, Telemetry};

use foxglove::messages::{
    line_primitive, Color, FrameTransform, FrameTransforms, LinePrimitive, Point3, Pose,
    Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, Timestamp, Vector3,
};
use foxglove::Encode;
use wbc_core::stabilizer::SupportPolygon;

/// What the 3D messages of one log instant are made of.
pub(crate) struct FrameInput {
    /// Controller time [s].
    pub(crate) t: f64,
    /// Their log time and their own stamp, ns since the Unix epoch.
    pub(crate) time_ns: u64,
    pub(crate) stamp_ns: u64,
    /// The plant's joint positions, in the model's order.
    pub(crate) q: Vec<f64>,
    /// The root body's world position and rotation matrix (row-major).
    pub(crate) root: ([f64; 3], [f64; 9]),
    /// The controller's telemetry of the step.
    pub(crate) tel: Telemetry,
}

/// The fixed part of the 3D messages: frames, soles, channels.
pub(crate) struct Frames3d {
    model: Arc<Model>,
    data: Data,
    world: String,
    root: String,
    /// (parent, child) of every URDF joint, names and frames.
    joints: Vec<(String, String, FrameId, FrameId)>,
    right: (String, FrameId),
    left: FrameId,
    sole: (f64, f64),
    pub(crate) tf: ChannelId,
    pub(crate) scene: ChannelId,
}

/// The names a [`Frames3d`] is built from.
pub(crate) struct FrameNames {
    pub(crate) world: String,
    pub(crate) root: String,
    pub(crate) right: String,
    pub(crate) left: String,
    pub(crate) joints: Vec<(String, String)>,
}

type Rgba = [f64; 4];
const ON: Rgba = [0.1, 0.8, 0.2, 1.0];
const OFF: Rgba = [0.6, 0.6, 0.6, 1.0];
const SUPPORT: Rgba = [0.2, 0.4, 1.0, 1.0];

impl Frames3d {
    /// The builder for `model`; the name of a frame the model lacks otherwise.
    pub(crate) fn new(
        model: Arc<Model>,
        names: FrameNames,
        sole: (f64, f64),
        channels: (ChannelId, ChannelId),
    ) -> Result<Frames3d, String> {
        let id = |n: &str| model.frame(n).map_err(|e| e.to_string());
        let joints = names
            .joints
            .into_iter()
            .map(|(p, c)| Ok((id(&p)?, id(&c)?, p, c)))
            .map(|r: Result<_, String>| r.map(|(pi, ci, p, c)| (p, c, pi, ci)))
            .collect::<Result<Vec<_>, String>>()?;
        let right = id(&names.right)?;
        let left = id(&names.left)?;
        let data = Data::new(&model);
        Ok(Frames3d {
            model,
            data,
            world: names.world,
            root: names.root,
            joints,
            right: (names.right, right),
            left,
            sole,
            tf: channels.0,
            scene: channels.1,
        })
    }

    /// The encoded `foxglove.FrameTransforms` and `foxglove.SceneUpdate`.
    pub(crate) fn encode(&mut self, x: &FrameInput) -> Result<(Vec<u8>, Vec<u8>), String> {
        forward_kinematics(&self.model, &mut self.data, &x.q).map_err(|e| e.to_string())?;
        // Seconds as the schema's uint32 (it lasts until 2106).
        let sec = u32::try_from(x.stamp_ns / 1_000_000_000).unwrap_or(u32::MAX);
        let stamp = Timestamp::new(sec, (x.stamp_ns % 1_000_000_000) as u32);
        let (p, r) = &x.root;
        let mut transforms = vec![transform(stamp, (&self.world, &self.root), p, r)];
        for (parent, child, pi, ci) in &self.joints {
            let (p, r) = placement(&self.data, *ci, *pi);
            transforms.push(transform(stamp, (parent, child), &p, &r));
        }
        let left = placement(&self.data, self.left, self.right.1);
        let scene = self.scene(stamp, left, &x.tel);
        Ok((encoded(&FrameTransforms { transforms })?, encoded(&scene)?))
    }

    fn scene(&self, stamp: Timestamp, left: ([f64; 3], [f64; 9]), tel: &Telemetry) -> SceneUpdate {
        let (length, width) = self.sole;
        let identity = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let right = sole_corners(&[0.0; 3], &identity, length, width);
        let left = sole_corners(&left.0, &left.1, length, width);
        let [cl, cr] = tel.in_contact;
        let mut lines = vec![
            line(&left, if cl { ON } else { OFF }, 2.0),
            line(&right, if cr { ON } else { OFF }, 2.0),
        ];
        let mut touching = Vec::new();
        for (corners, down) in [(&left, cl), (&right, cr)] {
            if down {
                touching.extend(corners.iter().map(|c| nalgebra::Vector2::new(c[0], c[1])));
            }
        }
        if !touching.is_empty() {
            let hull = SupportPolygon::from_points(&touching);
            let points: Vec<[f64; 3]> = hull.vertices().iter().map(|v| [v.x, v.y, 0.0]).collect();
            lines.push(line(&points, SUPPORT, 3.0));
        }
        let orange = |a| [1.0, 0.5, 0.0, a];
        let red = |a| [0.9, 0.1, 0.1, a];
        let com = tel.com;
        let mut spheres = vec![
            sphere(com, 0.02, orange(1.0)),
            sphere(tel.com_desired, 0.012, orange(0.4)),
            sphere([com[0], com[1], 0.0], 0.008, orange(0.6)),
        ];
        let zmp = [tel.zmp[0], tel.zmp[1], 0.0];
        if zmp.iter().all(|v| v.is_finite()) {
            spheres.push(sphere(zmp, 0.01, red(1.0)));
        }
        if let Some(d) = desired_zmp(tel) {
            spheres.push(sphere(d, 0.01, red(0.4)));
        }
        SceneUpdate {
            deletions: Vec::new(),
            entities: vec![SceneEntity {
                timestamp: Some(stamp),
                frame_id: self.right.0.clone(),
                id: "balance".into(),
                frame_locked: true,
                spheres,
                lines,
                ..Default::default()
            }],
        }
    }
}

/// A message's protobuf bytes (the Foxglove SDK's own encoding).
fn encoded(m: &impl Encode<Error = impl std::fmt::Display>) -> Result<Vec<u8>, String> {
    let mut buf = Vec::with_capacity(m.encoded_len().unwrap_or(1024));
    m.encode(&mut buf).map_err(|e| e.to_string())?;
    Ok(buf)
}

fn transform(
    stamp: Timestamp,
    (parent, child): (&str, &str),
    p: &[f64; 3],
    r: &[f64; 9],
) -> FrameTransform {
    let [w, x, y, z] = mat2quat(r);
    FrameTransform {
        timestamp: Some(stamp),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(Vector3 {
            x: p[0],
            y: p[1],
            z: p[2],
        }),
        rotation: Some(Quaternion { x, y, z, w }),
    }
}

fn sphere(p: [f64; 3], size: f64, [r, g, b, a]: Rgba) -> SpherePrimitive {
    SpherePrimitive {
        pose: Some(Pose {
            position: Some(Vector3 {
                x: p[0],
                y: p[1],
                z: p[2],
            }),
            orientation: None,
        }),
        size: Some(Vector3 {
            x: size,
            y: size,
            z: size,
        }),
        color: Some(Color { r, g, b, a }),
    }
}

/// A closed line through `points`, its thickness in screen pixels.
fn line(points: &[[f64; 3]], [r, g, b, a]: Rgba, thickness: f64) -> LinePrimitive {
    LinePrimitive {
        r#type: line_primitive::Type::LineLoop as i32,
        thickness,
        scale_invariant: true,
        points: points.iter().map(|&[x, y, z]| Point3 { x, y, z }).collect(),
        color: Some(Color { r, g, b, a }),
        ..Default::default()
    }
}

/// Placement of `frame` in `reference`: translation and rotation matrix
/// (row-major), read off the homogeneous matrix `Model.frame_placement` gives.
fn placement(data: &Data, frame: FrameId, reference: FrameId) -> ([f64; 3], [f64; 9]) {
    let m = frame_placement(data, frame, Some(reference)).to_homogeneous();
    let r = std::array::from_fn(|k| m[(k / 3, k % 3)]);
    ([m[(0, 3)], m[(1, 3)], m[(2, 3)]], r)
}

/// MuJoCo's `mju_mat2Quat` (w, x, y, z) of a row-major rotation matrix, step by step.
pub(crate) fn mat2quat(m: &[f64; 9]) -> [f64; 4] {
    let mut q = [0.0; 4];
    if m[0] + m[4] + m[8] > 0.0 {
        q[0] = 0.5 * (1.0 + m[0] + m[4] + m[8]).sqrt();
        q[1] = 0.25 * (m[7] - m[5]) / q[0];
        q[2] = 0.25 * (m[2] - m[6]) / q[0];
        q[3] = 0.25 * (m[3] - m[1]) / q[0];
    } else if m[0] > m[4] && m[0] > m[8] {
        q[1] = 0.5 * (1.0 + m[0] - m[4] - m[8]).sqrt();
        q[0] = 0.25 * (m[7] - m[5]) / q[1];
        q[2] = 0.25 * (m[1] + m[3]) / q[1];
        q[3] = 0.25 * (m[2] + m[6]) / q[1];
    } else if m[4] > m[8] {
        q[2] = 0.5 * (1.0 - m[0] + m[4] - m[8]).sqrt();
        q[0] = 0.25 * (m[2] - m[6]) / q[2];
        q[1] = 0.25 * (m[1] + m[3]) / q[2];
        q[3] = 0.25 * (m[5] + m[7]) / q[2];
    } else {
        q[3] = 0.5 * (1.0 - m[0] - m[4] + m[8]).sqrt();
        q[0] = 0.25 * (m[3] - m[1]) / q[3];
        q[1] = 0.25 * (m[2] + m[6]) / q[3];
        q[2] = 0.25 * (m[5] + m[7]) / q[3];
    }
    // mju_normalize4.
    let norm = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if norm < 1e-15 {
        q = [1.0, 0.0, 0.0, 0.0];
    } else if (norm - 1.0).abs() > 1e-15 {
        let inv = 1.0 / norm;
        for v in &mut q {
            *v *= inv;
        }
    }
    q
}

/// The four corners of a sole rectangle centred on a frame: the sums of
/// `wbc.sim.foxglove_log.sole_corners`, in its order (no fused multiply-add).
fn sole_corners(p: &[f64; 3], r: &[f64; 9], length: f64, width: f64) -> [[f64; 3]; 4] {
    let (hx, hy) = (length / 2.0, width / 2.0);
    [[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]
        .map(|[a, b]| std::array::from_fn(|j| a * r[3 * j] + b * r[3 * j + 1] + p[j]))
}

/// The desired ZMP of the whole robot: each foot's weighted by its normal force.
fn desired_zmp(tel: &Telemetry) -> Option<[f64; 3]> {
    let [f0, f1] = tel.normal_force;
    let total = f0 + f1;
    if total <= 0.0 {
        return None;
    }
    let z = &tel.zmp_desired;
    Some([
        (f0 * z[0][0] + f1 * z[1][0]) / total,
        (f0 * z[0][1] + f1 * z[1][1]) / total,
        0.0,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternions_of_the_identity_and_a_half_turn() {
        let id = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(mat2quat(&id), [1.0, 0.0, 0.0, 0.0]);
        let half_z = [-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(mat2quat(&half_z), [0.0, 0.0, 0.0, 1.0]);
    }
}
