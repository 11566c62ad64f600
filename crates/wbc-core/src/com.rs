//! Centre of mass and its Jacobian, absolute or in a frame (eq. 5-6: the right foot).

use nalgebra::{Dim, Matrix, StorageMut, Vector3};

use crate::data::Data;
use crate::jacobian::check_shape;
use crate::kinematics::{check_frames, joint_axis, KinematicsError};
use crate::model::{FrameId, JointKind, Model};

/// Whole-body CoM in `reference` (the root when `None`).
///
/// # Panics
/// As [`crate::kinematics::frame_transform`], for `reference`.
pub fn com(data: &Data, reference: Option<FrameId>) -> Vector3<f64> {
    match reference {
        Some(r) => {
            data.placements[r.0]
                .inverse_transform_point(&data.com.into())
                .coords
        }
        None => data.com,
    }
}

/// Writes the 3 x nq Jacobian of the CoM seen from `reference`, expressed in it.
///
/// A joint moves the CoM by the share of mass downstream of it; a joint on the
/// reference's chain moves the whole robot rigidly, i.e. the CoM by -w x (c - p).
pub fn com_jacobian<R: Dim, C: Dim, S: StorageMut<f64, R, C>>(
    model: &Model,
    data: &Data,
    reference: Option<FrameId>,
    out: &mut Matrix<f64, R, C, S>,
) -> Result<(), KinematicsError> {
    fill(model, data, reference, true, out)
}

/// [`com_jacobian`] with its rows left in the root's axes rather than turned
/// into `reference`'s (R_ref times it is [`com_jacobian`]), as
/// [`crate::jacobian::frame_jacobian_in_root_axes`].
pub fn com_jacobian_in_root_axes<R: Dim, C: Dim, S: StorageMut<f64, R, C>>(
    model: &Model,
    data: &Data,
    reference: Option<FrameId>,
    out: &mut Matrix<f64, R, C, S>,
) -> Result<(), KinematicsError> {
    fill(model, data, reference, false, out)
}

/// The CoM Jacobian, turned into `reference`'s axes when `turn`.
fn fill<R: Dim, C: Dim, S: StorageMut<f64, R, C>>(
    model: &Model,
    data: &Data,
    reference: Option<FrameId>,
    turn: bool,
    out: &mut Matrix<f64, R, C, S>,
) -> Result<(), KinematicsError> {
    check_shape(out, 3, model.nq())?;
    check_frames(model, data, reference)?;
    let total = data.subtree_mass[0];
    let inv = if total > 0.0 { 1.0 / total } else { 0.0 };
    // Link by link (each movable one fills the column of its joint), the
    // link's quantities read side by side.
    let per_link = (model.links.iter().zip(&data.axes))
        .zip(data.placements.iter().zip(&data.subtree_mass))
        .zip(&data.subtree_mc);
    for (((link, axis), (placement, &m)), mc) in per_link {
        let Some(j) = link.q_index else {
            continue;
        };
        let origin = placement.translation.vector;
        let v = match link.kind {
            JointKind::Prismatic => axis * (m * inv),
            _ => axis.cross(&(mc - origin * m)) * inv,
        };
        out[(0, j)] = v.x;
        out[(1, j)] = v.y;
        out[(2, j)] = v.z;
    }
    if let Some(r) = reference {
        let c = data.com;
        let mut cur = Some(r.0);
        while let Some(l) = cur {
            if let Some((j, kind, axis, origin)) = joint_axis(model, data, l) {
                let v = match kind {
                    JointKind::Prismatic => axis,
                    _ => axis.cross(&(c - origin)),
                };
                for k in 0..3 {
                    out[(k, j)] -= v[k];
                }
            }
            cur = model.links[l].parent;
        }
        if !turn {
            return Ok(());
        }
        let rt = data.placements[r.0].rotation.inverse();
        for j in 0..out.ncols() {
            let v = rt * Vector3::new(out[(0, j)], out[(1, j)], out[(2, j)]);
            out[(0, j)] = v.x;
            out[(1, j)] = v.y;
            out[(2, j)] = v.z;
        }
    }
    Ok(())
}
