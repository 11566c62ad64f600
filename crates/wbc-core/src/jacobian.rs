//! Frame Jacobians, absolute or relative to another frame (eq. 4, 8 use the latter).

use nalgebra::{Dim, Matrix, StorageMut, Vector3};

use crate::data::Data;
use crate::kinematics::{check_frames, joint_axis, KinematicsError};
use crate::model::{FrameId, JointKind, Model};

pub(crate) fn check_shape<R: Dim, C: Dim, S: nalgebra::RawStorage<f64, R, C>>(
    out: &Matrix<f64, R, C, S>,
    rows: usize,
    cols: usize,
) -> Result<(), KinematicsError> {
    let got = out.shape();
    if got != (rows, cols) {
        return Err(KinematicsError::OutputShape {
            expected: (rows, cols),
            got,
        });
    }
    Ok(())
}

/// Writes the 6 x nq Jacobian of `frame` relative to `reference`, expressed in
/// `reference` (the root when `None`): rows 0-2 the velocity of the frame origin
/// seen from the reference, rows 3-5 the angular velocity.
///
/// A joint moving both frames moves neither relative to the other, so the
/// reference's own chain enters with the opposite sign and common joints cancel.
pub fn frame_jacobian<R: Dim, C: Dim, S: StorageMut<f64, R, C>>(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: Option<FrameId>,
    out: &mut Matrix<f64, R, C, S>,
) -> Result<(), KinematicsError> {
    fill::<true, R, C, S>(model, data, frame, reference, true, out)
}

/// Writes the 3 x nq angular rows of [`frame_jacobian`] (its rows 3-5, the
/// same figures), for an orientation task that needs no linear rows (eq. 8).
pub fn frame_angular_jacobian<R: Dim, C: Dim, S: StorageMut<f64, R, C>>(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: Option<FrameId>,
    out: &mut Matrix<f64, R, C, S>,
) -> Result<(), KinematicsError> {
    fill::<false, R, C, S>(model, data, frame, reference, true, out)
}

/// The rows of [`frame_jacobian`] (or, when `angular_only`, of
/// [`frame_angular_jacobian`]) left in the root's axes rather than turned
/// into `reference`'s: R_ref times them are those. For a task whose error
/// the stack turns instead ([`crate::task::Task::jacobian_in_root_axes`]),
/// three products per row of error rather than per column.
pub fn frame_jacobian_in_root_axes<R: Dim, C: Dim, S: StorageMut<f64, R, C>>(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: Option<FrameId>,
    angular_only: bool,
    out: &mut Matrix<f64, R, C, S>,
) -> Result<(), KinematicsError> {
    match angular_only {
        false => fill::<true, R, C, S>(model, data, frame, reference, false, out),
        true => fill::<false, R, C, S>(model, data, frame, reference, false, out),
    }
}

/// Both Jacobians, `out` checked first: the linear rows when `LINEAR`, then
/// the angular ones; turned into `reference`'s axes when `turn`.
fn fill<const LINEAR: bool, R: Dim, C: Dim, S: StorageMut<f64, R, C>>(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: Option<FrameId>,
    turn: bool,
    out: &mut Matrix<f64, R, C, S>,
) -> Result<(), KinematicsError> {
    let a = if LINEAR { 3 } else { 0 };
    check_shape(out, a + 3, model.nq())?;
    check_frames(model, data, std::iter::once(frame).chain(reference))?;
    zero(out);
    let p = data.placements[frame.0].translation.vector;
    add_chain::<LINEAR, R, C, S>(model, data, frame.0, &p, 1.0, out);
    if let Some(r) = reference {
        add_chain::<LINEAR, R, C, S>(model, data, r.0, &p, -1.0, out);
        if !turn {
            return Ok(());
        }
        // Only the columns of the two chains are non-zero: only they turn (a
        // common joint's column cancelled exactly to zero, and turns harmlessly twice).
        let rt = data.placements[r.0].rotation.inverse();
        for link in [frame.0, r.0] {
            let mut cur = Some(link);
            while let Some(l) = cur {
                if let Some(j) = model.links[l].q_index {
                    if LINEAR {
                        let v = rt * Vector3::new(out[(0, j)], out[(1, j)], out[(2, j)]);
                        for k in 0..3 {
                            out[(k, j)] = v[k];
                        }
                    }
                    let w = rt * Vector3::new(out[(a, j)], out[(a + 1, j)], out[(a + 2, j)]);
                    for k in 0..3 {
                        out[(k + a, j)] = w[k];
                    }
                }
                cur = model.links[l].parent;
            }
        }
    }
    Ok(())
}

/// Zeroes `out` element by element, column by column: the same stores as
/// `Matrix::fill`, without its strided iterator's bookkeeping per element.
pub(crate) fn zero<R: Dim, C: Dim, S: StorageMut<f64, R, C>>(out: &mut Matrix<f64, R, C, S>) {
    let (rows, cols) = out.shape();
    for j in 0..cols {
        for i in 0..rows {
            out[(i, j)] = 0.0;
        }
    }
}

/// Adds `sign` x the twist each joint on the chain of `link` gives the point
/// `p`: its linear part in rows 0-2 when `LINEAR`, then its angular part.
fn add_chain<const LINEAR: bool, R: Dim, C: Dim, S: StorageMut<f64, R, C>>(
    model: &Model,
    data: &Data,
    link: usize,
    p: &Vector3<f64>,
    sign: f64,
    out: &mut Matrix<f64, R, C, S>,
) {
    let a = if LINEAR { 3 } else { 0 };
    let mut cur = Some(link);
    while let Some(l) = cur {
        if let Some((j, kind, axis, origin)) = joint_axis(model, data, l) {
            let (v, w) = match kind {
                JointKind::Prismatic => (axis, Vector3::zeros()),
                _ if LINEAR => (axis.cross(&(p - origin)), axis),
                _ => (Vector3::zeros(), axis),
            };
            if LINEAR {
                add_scaled(out, 0, j, sign, &v);
            }
            add_scaled(out, a, j, sign, &w);
        }
        cur = model.links[l].parent;
    }
}

/// Adds `sign` x `v` to rows `row..row + 3` of column `j`: the bounds
/// checked once for the three, whose stores then cannot move the matrix's
/// strides (an index per entry reloads them after every store).
#[inline(always)]
fn add_scaled<R: Dim, C: Dim, S: StorageMut<f64, R, C>>(
    out: &mut Matrix<f64, R, C, S>,
    row: usize,
    j: usize,
    sign: f64,
    v: &Vector3<f64>,
) {
    let mut col = out.fixed_view_mut::<3, 1>(row, j);
    for k in 0..3 {
        col[k] += sign * v[k];
    }
}
