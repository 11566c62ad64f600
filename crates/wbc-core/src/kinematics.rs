//! Forward kinematics: every link placement and the mass distribution, in one pass.

use nalgebra::{Isometry3, IsometryMatrix3, Matrix3, Rotation3, UnitQuaternion, Vector3};

use crate::data::Data;
use crate::model::{FrameId, JointKind, Model};

/// Why a kinematic query was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KinematicsError {
    #[error("q has {got} entries, the model has {expected} joints")]
    ConfigurationLength { expected: usize, got: usize },
    #[error("q[{index}] ('{joint}') is not finite")]
    NonFinite { index: usize, joint: String },
    #[error("output has shape {got:?}, expected {expected:?}")]
    OutputShape {
        expected: (usize, usize),
        got: (usize, usize),
    },
}

/// Computes every link placement and the CoM quantities for configuration `q`.
pub fn forward_kinematics(
    model: &Model,
    data: &mut Data,
    q: &[f64],
) -> Result<(), KinematicsError> {
    kinematics_pass(model, data, q, None)
}

/// [`forward_kinematics`] placing only the links `placed` marks (the others
/// keep their last placement): the controller's, which marks the frames its
/// step reads, the links with mass, and their ancestors, so that the
/// placements it reads and the CoM are the same bits as the full pass gives
/// (the CoM Jacobian's column of a joint with nothing placed beyond it is
/// zero either way, its zeros' signs aside).
// A stage of its own in the instruction profile (benches/callgrind_step.sh).
#[inline(never)]
pub(crate) fn forward_kinematics_of(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    placed: &[bool],
) -> Result<(), KinematicsError> {
    kinematics_pass(model, data, q, Some(placed))
}

#[inline(always)]
fn kinematics_pass(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    placed: Option<&[bool]>,
) -> Result<(), KinematicsError> {
    if q.len() != model.nq() {
        data.valid = false;
        return Err(KinematicsError::ConfigurationLength {
            expected: model.nq(),
            got: q.len(),
        });
    }
    if let Some(index) = q.iter().position(|x| !x.is_finite()) {
        data.valid = false;
        return Err(KinematicsError::NonFinite {
            index,
            joint: model.joint_names[index].clone(),
        });
    }
    // By depth, not in the links' order: a link waits for its parent's
    // placement, and the links in between, on other branches, need not.
    for &i in &model.placement_order {
        if placed.is_some_and(|p| !p.get(i).copied().unwrap_or(true)) {
            continue;
        }
        let (link, local) = (&model.links[i], &model.local[i]);
        // The parent's rotation and origin, then the joint origin's.
        let (pr, pt) = match link.parent {
            Some(p) => {
                let parent = &data.placements[p];
                (*parent.rotation.matrix(), parent.translation.vector)
            }
            None => (Matrix3::identity(), Vector3::zeros()),
        };
        let mut r = match &local.rotation {
            Some(o) => pr * o,
            None => pr,
        };
        let mut t = pr * local.translation + pt;
        match (link.kind, link.q_index) {
            (JointKind::Revolute, Some(j)) => match local.principal {
                Some((k, sign)) => turn_about(&mut r, k, sign, q[j]),
                None => r *= Rotation3::from_axis_angle(&link.axis, q[j]).matrix(),
            },
            (JointKind::Prismatic, Some(j)) => t += r * (link.axis.into_inner() * q[j]),
            _ => {}
        }
        if link.q_index.is_some() {
            data.axes[i] = match local.principal {
                Some((k, sign)) => axis_column(&r, k, sign),
                None => r * link.axis.into_inner(),
            };
        }
        data.placements[i] =
            IsometryMatrix3::from_parts(t.into(), Rotation3::from_matrix_unchecked(r));
    }
    // Mass-weighted CoMs, summed from the leaves up (parents precede children).
    // A massless link (a sole, a sensor, a frame) adds nothing: its term is
    // zero, not a product by zero.
    for ((mc, link), placement) in data
        .subtree_mc
        .iter_mut()
        .zip(&model.links)
        .zip(&data.placements)
    {
        *mc = if link.mass != 0.0 {
            placement.transform_point(&link.com.into()).coords * link.mass
        } else {
            Vector3::zeros()
        };
    }
    for i in (1..model.links.len()).rev() {
        if let (Some(p), true) = (model.links[i].parent, data.subtree_mass[i] != 0.0) {
            let child = data.subtree_mc[i];
            data.subtree_mc[p] += child;
        }
    }
    let m = data.subtree_mass[0];
    data.com = if m > 0.0 {
        data.subtree_mc[0] / m
    } else {
        Vector3::zeros()
    };
    data.valid = true;
    Ok(())
}

/// `r` (columns: the frame's axes) turned by `angle` about its own axis
/// `k` (times `sign`): two columns change, as in Pinocchio's revolute joints.
#[inline(always)]
fn turn_about(r: &mut Matrix3<f64>, k: usize, sign: f64, angle: f64) {
    // The `libm` crate's (musl's, in Rust), not the platform's: the forward
    // kinematics about a fifth faster than with glibc's, and the same bits
    // whatever the system's libm or the CPU glibc would pick a variant for
    // (a joint about another axis goes through nalgebra's, the platform's).
    let (s, c) = libm::sincos(angle);
    let s = sign * s;
    // The next two axes in turn, as constants: with every column index known
    // the matrix stays in registers, where an index read at run time would
    // keep it in memory.
    match k {
        0 => turn_columns::<1, 2>(r, c, s),
        1 => turn_columns::<2, 0>(r, c, s),
        _ => turn_columns::<0, 1>(r, c, s),
    }
}

/// Columns `A` and `B` of `r` turned by the angle of cosine `c` and sine `s`.
#[inline(always)]
fn turn_columns<const A: usize, const B: usize>(r: &mut Matrix3<f64>, c: f64, s: f64) {
    let (ca, cb) = (r.column(A).into_owned(), r.column(B).into_owned());
    r.set_column(A, &(ca * c + cb * s));
    r.set_column(B, &(cb * c - ca * s));
}

/// Column `k` of `r` times `sign`: a joint's world axis about its own axis `k`.
#[inline(always)]
fn axis_column(r: &Matrix3<f64>, k: usize, sign: f64) -> Vector3<f64> {
    match k {
        0 => r.column(0) * sign,
        1 => r.column(1) * sign,
        _ => r.column(2) * sign,
    }
}

/// Placement of `frame` in `reference` (the root when `None`), its rotation
/// as a matrix: the form the kinematics compute, with no conversion.
#[inline]
pub fn frame_transform(
    data: &Data,
    frame: FrameId,
    reference: Option<FrameId>,
) -> IsometryMatrix3<f64> {
    let of = data.placements[frame.0];
    match reference {
        Some(r) => data.placements[r.0].inv_mul(&of),
        None => of,
    }
}

/// Placement of `frame` in `reference` (the root when `None`), its rotation
/// as a unit quaternion ([`frame_transform`] converted).
#[inline]
pub fn frame_placement(data: &Data, frame: FrameId, reference: Option<FrameId>) -> Isometry3<f64> {
    let rel = frame_transform(data, frame, reference);
    Isometry3::from_parts(
        rel.translation,
        UnitQuaternion::from_rotation_matrix(&rel.rotation),
    )
}

/// Origin of `frame` in `reference` (the root when `None`): the translation
/// of [`frame_placement`], the same figures, without composing the rotations.
pub fn frame_position(data: &Data, frame: FrameId, reference: Option<FrameId>) -> Vector3<f64> {
    let of = data.placements[frame.0].translation.vector;
    match reference {
        Some(r) => {
            data.placements[r.0]
                .inverse_transform_point(&of.into())
                .coords
        }
        None => of,
    }
}

/// World axis and origin of the joint that moves `link`, when it is movable.
pub(crate) fn joint_axis(
    model: &Model,
    data: &Data,
    link: usize,
) -> Option<(usize, JointKind, Vector3<f64>, Vector3<f64>)> {
    let l = &model.links[link];
    let j = l.q_index?;
    Some((
        j,
        l.kind,
        data.axes[link],
        data.placements[link].translation.vector,
    ))
}
