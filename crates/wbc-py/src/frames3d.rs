//! Foxglove's 3D messages of a run's log, `/tf` and `/scene`, built from the
//! model's kinematics at the measured joints and the controller's telemetry.
//!
//! They are the bytes `wbc.sim.foxglove_log` builds with the Foxglove SDK: the
//! same arithmetic in the same order (MuJoCo's `mju_mat2Quat`, numpy's
//! fused multiply-adds of the sole corners), so a log does not depend on which
//! of the two wrote it.

use std::sync::Arc;

use wbc_core::kinematics::{forward_kinematics, frame_placement};
use wbc_core::log::ChannelId;
use wbc_core::{Data, FrameId, KinematicsError, Model, Telemetry};

use crate::proto::{boolean, double, doubles, message, string, uint};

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
    pub(crate) fn encode(&mut self, x: &FrameInput) -> Result<(Vec<u8>, Vec<u8>), KinematicsError> {
        forward_kinematics(&self.model, &mut self.data, &x.q)?;
        let stamp = (x.stamp_ns / 1_000_000_000, x.stamp_ns % 1_000_000_000);
        let mut tf = Vec::with_capacity(4096);
        let (p, r) = &x.root;
        transform(&mut tf, stamp, (&self.world, &self.root), p, r);
        for (parent, child, pi, ci) in &self.joints {
            let (p, r) = placement(&self.data, *ci, *pi);
            transform(&mut tf, stamp, (parent, child), &p, &r);
        }
        let left = placement(&self.data, self.left, self.right.1);
        let scene = self.scene(stamp, left, &x.tel);
        Ok((tf, scene))
    }

    fn scene(&self, stamp: (u64, u64), left: ([f64; 3], [f64; 9]), tel: &Telemetry) -> Vec<u8> {
        let (length, width) = self.sole;
        let identity = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let right = sole_corners(&[0.0; 3], &identity, length, width);
        let left = sole_corners(&left.0, &left.1, length, width);
        let [cl, cr] = tel.in_contact;
        let mut lines: Vec<(Vec<[f64; 3]>, Rgba, f64)> = vec![
            (left.to_vec(), if cl { ON } else { OFF }, 2.0),
            (right.to_vec(), if cr { ON } else { OFF }, 2.0),
        ];
        let mut touching = Vec::new();
        for (corners, down) in [(&left, cl), (&right, cr)] {
            if down {
                touching.extend(corners.iter().map(|c| (c[0], c[1])));
            }
        }
        if !touching.is_empty() {
            let hull = convex_hull(touching);
            lines.push((
                hull.iter().map(|&(x, y)| [x, y, 0.0]).collect(),
                SUPPORT,
                3.0,
            ));
        }
        let orange = |a| [1.0, 0.5, 0.0, a];
        let red = |a| [0.9, 0.1, 0.1, a];
        let com = tel.com;
        let mut spheres = vec![
            (com, 0.02, orange(1.0)),
            (tel.com_desired, 0.012, orange(0.4)),
            ([com[0], com[1], 0.0], 0.008, orange(0.6)),
        ];
        let zmp = [tel.zmp[0], tel.zmp[1], 0.0];
        if zmp.iter().all(|v| v.is_finite()) {
            spheres.push((zmp, 0.01, red(1.0)));
        }
        if let Some(d) = desired_zmp(tel) {
            spheres.push((d, 0.01, red(0.4)));
        }
        let mut out = Vec::with_capacity(2048);
        message(&mut out, 2, |e| {
            timestamp(e, 1, stamp);
            string(e, 2, &self.right.0);
            string(e, 3, "balance");
            boolean(e, 5, true);
            for (p, size, color) in &spheres {
                message(e, 9, |s| {
                    message(s, 1, |pose| message(pose, 1, |v| doubles(v, p)));
                    message(s, 2, |v| doubles(v, &[*size; 3]));
                    message(s, 3, |c| doubles(c, color));
                });
            }
            for (points, color, thickness) in &lines {
                message(e, 11, |l| {
                    uint(l, 1, 1); // LineLoop
                    double(l, 3, *thickness);
                    boolean(l, 4, true);
                    for p in points {
                        message(l, 5, |v| doubles(v, p));
                    }
                    message(l, 6, |c| doubles(c, color));
                });
            }
        });
        out
    }
}

fn timestamp(buf: &mut Vec<u8>, field: u32, (sec, nsec): (u64, u64)) {
    message(buf, field, |t| {
        uint(t, 1, sec);
        uint(t, 2, nsec);
    });
}

/// One `FrameTransform` of a `FrameTransforms` (its field 1).
fn transform(
    buf: &mut Vec<u8>,
    stamp: (u64, u64),
    (parent, child): (&str, &str),
    p: &[f64; 3],
    r: &[f64; 9],
) {
    let [w, x, y, z] = mat2quat(r);
    message(buf, 1, |f| {
        timestamp(f, 1, stamp);
        string(f, 2, parent);
        string(f, 3, child);
        message(f, 4, |v| doubles(v, p));
        message(f, 5, |v| doubles(v, &[x, y, z, w]));
    });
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

/// The four corners of a sole rectangle centred on a frame, as numpy's
/// `local @ r.T + p` rounds them (one product, then two fused multiply-adds).
fn sole_corners(p: &[f64; 3], r: &[f64; 9], length: f64, width: f64) -> [[f64; 3]; 4] {
    let (hx, hy) = (length / 2.0, width / 2.0);
    let local = [
        [hx, hy, 0.0],
        [-hx, hy, 0.0],
        [-hx, -hy, 0.0],
        [hx, -hy, 0.0],
    ];
    local.map(|[a, b, c]| {
        std::array::from_fn(|j| {
            let row = &r[3 * j..3 * j + 3];
            c.mul_add(row[2], b.mul_add(row[1], a * row[0])) + p[j]
        })
    })
}

/// The convex hull, counter-clockwise (Andrew's monotone chain), as
/// `wbc.sim.foxglove_log.convex_hull` gives it: the distinct points sorted,
/// all of them when fewer than three.
fn convex_hull(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let half = |seq: &mut dyn Iterator<Item = (f64, f64)>| {
        let mut out: Vec<(f64, f64)> = Vec::new();
        for p in seq {
            while out.len() >= 2 {
                let ((ax, ay), (bx, by)) = (out[out.len() - 2], out[out.len() - 1]);
                if (bx - ax) * (p.1 - ay) - (by - ay) * (p.0 - ax) > 0.0 {
                    break;
                }
                out.pop();
            }
            out.push(p);
        }
        out.pop();
        out
    };
    let mut hull = half(&mut pts.iter().copied());
    hull.extend(half(&mut pts.iter().rev().copied()));
    hull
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
    fn the_hull_of_a_square_and_of_fewer_than_three_points() {
        let sq = vec![(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0), (0.5, 0.5)];
        assert_eq!(
            convex_hull(sq),
            [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
        );
        assert_eq!(convex_hull(vec![(1.0, 0.0), (1.0, 0.0)]), [(1.0, 0.0)]);
    }

    #[test]
    fn quaternions_of_the_identity_and_a_half_turn() {
        let id = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(mat2quat(&id), [1.0, 0.0, 0.0, 0.0]);
        let half_z = [-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(mat2quat(&half_z), [0.0, 0.0, 0.0, 1.0]);
    }
}
