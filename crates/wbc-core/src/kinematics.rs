//! Forward kinematics: every link placement and the mass distribution, in one pass.

use nalgebra::{
    Isometry3, IsometryMatrix3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3,
};

use crate::data::{Data, IDENTITY_FRAME};
use crate::lanes::{in_lanes, InLanes, Lanes};
use crate::model::{FrameId, JointKind, Model};

/// Why a kinematic query was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    #[error("q has {got} entries, the model has {expected} joints")]
    ConfigurationLength { expected: usize, got: usize },
    #[error("q[{index}] ('{joint}') is not finite")]
    NonFinite { index: usize, joint: String },
    /// The workspace's link count is not the model's: a `Data` made for
    /// another model, or for this one before `Model::add_frame` (only the
    /// sizes are compared).
    #[error(
        "the workspace holds {got} links, the model has {expected}: a Data made for another model, or before frames were added"
    )]
    WorkspaceOfAnotherModel { expected: usize, got: usize },
    /// A frame id the model does not have: one of a larger model's, or made up.
    #[error("frame {frame} is not one of the model's {frames} frames")]
    FrameOutOfRange { frame: usize, frames: usize },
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
    kinematics_pass(model, data, q, &model.placement_order)
}

/// [`forward_kinematics`] placing only the links `placed` lists, parents
/// first (the others keep their last placement): the controller's, which
/// lists the frames its step reads, the links with mass, and their
/// ancestors, so that the placements it reads and the CoM are the same bits
/// as the full pass gives (the CoM Jacobian's column of a joint with nothing
/// placed beyond it is zero either way, its zeros' signs aside).
// A stage of its own in the instruction profile (benches/callgrind_step.sh).
#[inline(never)]
pub(crate) fn forward_kinematics_of(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    placed: &[usize],
) -> Result<(), KinematicsError> {
    kinematics_pass(model, data, q, placed)
}

#[inline(always)]
fn kinematics_pass(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    placed: &[usize],
) -> Result<(), KinematicsError> {
    if q.len() != model.nq() {
        return Err(KinematicsError::ConfigurationLength {
            expected: model.nq(),
            got: q.len(),
        });
    }
    if data.frames.len() != model.links.len() {
        return Err(KinematicsError::WorkspaceOfAnotherModel {
            expected: model.links.len(),
            got: data.frames.len(),
        });
    }
    // One pass without an early exit (it vectorises); the entry is looked
    // for only when there is one.
    if !q.iter().fold(true, |ok, x| ok & x.is_finite()) {
        if let Some(index) = q.iter().position(|x| !x.is_finite()) {
            return Err(KinematicsError::NonFinite {
                index,
                joint: model.joint_names[index].clone(),
            });
        }
    }
    in_lanes(Placements {
        model,
        data: &mut *data,
        q,
        placed,
    });
    // Summed from the leaves up (parents precede children).
    for &(i, p) in &data.mass_edges {
        let child = data.subtree_mc[i];
        data.subtree_mc[p] += child;
    }
    let m = data.subtree_mass[0];
    data.com = if m > 0.0 {
        data.subtree_mc[0] / m
    } else {
        Vector3::zeros()
    };
    Ok(())
}

/// The placement pass of [`kinematics_pass`], in lanes: a rotation's
/// columns and an origin are one register each (the fourth lane zero), and
/// every entry is the sum nalgebra's products make, in its order (column
/// by column, left to right), so the same bits as `Matrix3` arithmetic.
struct Placements<'a> {
    model: &'a Model,
    data: &'a mut Data,
    q: &'a [f64],
    /// The links to place, parents first.
    placed: &'a [usize],
}

impl InLanes for Placements<'_> {
    type Output = ();

    #[inline(always)]
    fn run<L: Lanes>(self) {
        let Placements {
            model,
            data,
            q,
            placed,
        } = self;
        // By depth (`Model::placement_order`), not in the links' order: a
        // link waits for its parent's placement, and the links in between,
        // on other branches, need not.
        for &i in placed {
            let (link, local) = (&model.links[i], &model.local[i]);
            // The parent's rotation and origin, then the joint origin's.
            let parent = link.parent.map_or(&IDENTITY_FRAME, |p| &data.frames[p]);
            let pr = [0, 1, 2].map(|k| L::load(&parent[k]));
            let mut t = times::<L>(&pr, &local.translation).add(L::load(&parent[3]));
            let mut r = match &local.rotation {
                Some(o) => [0, 1, 2].map(|k| times::<L>(&pr, &o.column(k).into_owned())),
                None => pr,
            };
            match (link.kind, link.q_index) {
                (JointKind::Revolute, Some(j)) => match local.principal {
                    Some((k, sign)) => turn_about(&mut r, k, sign, q[j]),
                    None => {
                        let turn = Rotation3::from_axis_angle(&link.axis, q[j]);
                        r = [0, 1, 2]
                            .map(|k| times::<L>(&r, &turn.matrix().column(k).into_owned()));
                    }
                },
                (JointKind::Prismatic, Some(j)) => {
                    t = t.add(times::<L>(&r, &(link.axis.into_inner() * q[j])));
                }
                _ => {}
            }
            if link.q_index.is_some() {
                let axis = match local.principal {
                    Some((k, sign)) => axis_column(&r, k, sign),
                    None => times::<L>(&r, &link.axis.into_inner()),
                };
                data.axes[i] = vector(axis);
            }
            let frame = &mut data.frames[i];
            for (slot, v) in frame.iter_mut().zip([r[0], r[1], r[2], t]) {
                v.store(slot);
            }
            let [x, y, z, o] = &*frame;
            data.placements[i] = IsometryMatrix3::from_parts(
                Translation3::new(o[0], o[1], o[2]),
                Rotation3::from_matrix_unchecked(Matrix3::new(
                    x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2],
                )),
            );
        }
        // Mass-weighted CoMs of the links (their subtrees' sums follow). A
        // massless link (a sole, a sensor, a frame) adds nothing: its term is
        // zero, not a product by zero.
        for ((mc, link), frame) in data
            .subtree_mc
            .iter_mut()
            .zip(&model.links)
            .zip(&data.frames)
        {
            *mc = if link.mass != 0.0 {
                let r = [0, 1, 2].map(|k| L::load(&frame[k]));
                let at = times::<L>(&r, &link.com).add(L::load(&frame[3]));
                vector(at.mul(L::splat(link.mass)))
            } else {
                Vector3::zeros()
            };
        }
    }
}

/// The matrix of columns `c` times `v`: `(c0 v0 + c1 v1) + c2 v2`, nalgebra's order.
#[inline(always)]
fn times<L: Lanes>(c: &[L; 3], v: &Vector3<f64>) -> L {
    c[0].mul(L::splat(v.x))
        .add(c[1].mul(L::splat(v.y)))
        .add(c[2].mul(L::splat(v.z)))
}

/// The first three lanes.
#[inline(always)]
fn vector<L: Lanes>(v: L) -> Vector3<f64> {
    let mut b = [0.0; 4];
    v.store(&mut b);
    Vector3::new(b[0], b[1], b[2])
}

/// The columns `r` (the frame's axes) turned by `angle` about the frame's
/// own axis `k` (times `sign`): two columns change, as in Pinocchio's
/// revolute joints.
#[inline(always)]
fn turn_about<L: Lanes>(r: &mut [L; 3], k: usize, sign: f64, angle: f64) {
    // The `libm` crate's (musl's, in Rust), not the platform's: the forward
    // kinematics about a fifth faster than with glibc's, and the same bits
    // whatever the system's libm or the CPU glibc would pick a variant for
    // (a joint about another axis goes through nalgebra's, the platform's).
    let (s, c) = libm::sincos(angle);
    let (s, c) = (L::splat(sign * s), L::splat(c));
    // The next two axes in turn, as constants: with every column index known
    // the columns stay in registers, where an index read at run time would
    // keep them in memory.
    match k {
        0 => turn_columns::<L, 1, 2>(r, c, s),
        1 => turn_columns::<L, 2, 0>(r, c, s),
        _ => turn_columns::<L, 0, 1>(r, c, s),
    }
}

/// Columns `A` and `B` of `r` turned by the angle of cosine `c` and sine `s`.
#[inline(always)]
fn turn_columns<L: Lanes, const A: usize, const B: usize>(r: &mut [L; 3], c: L, s: L) {
    let (ca, cb) = (r[A], r[B]);
    r[A] = ca.mul(c).add(cb.mul(s));
    r[B] = cb.mul(c).sub(ca.mul(s));
}

/// Column `k` of `r` times `sign`: a joint's world axis about its own axis `k`.
#[inline(always)]
fn axis_column<L: Lanes>(r: &[L; 3], k: usize, sign: f64) -> L {
    let column = match k {
        0 => r[0],
        1 => r[1],
        _ => r[2],
    };
    column.mul(L::splat(sign))
}

/// Refuses a workspace sized for another model (or made before
/// `Model::add_frame`) and a frame `model` lacks: an error where reading
/// them would panic out of bounds.
///
/// The queries returning a `Result` check with it; the plain ones
/// ([`frame_transform`], [`frame_placement`], [`frame_position`],
/// [`crate::com::com`]) are given no model to check against, so their
/// callers do.
pub fn check_frames(
    model: &Model,
    data: &Data,
    frames: impl IntoIterator<Item = FrameId>,
) -> Result<(), KinematicsError> {
    let links = model.links.len();
    if data.placements.len() != links {
        return Err(KinematicsError::WorkspaceOfAnotherModel {
            expected: links,
            got: data.placements.len(),
        });
    }
    match frames.into_iter().find(|f| f.0 >= links) {
        Some(f) => Err(KinematicsError::FrameOutOfRange {
            frame: f.0,
            frames: links,
        }),
        None => Ok(()),
    }
}

/// Placement of `frame` in `reference` (the root when `None`), its rotation
/// as a matrix: the form the kinematics compute, with no conversion.
///
/// # Panics
/// For a frame beyond `data`'s links (one added to the model after `data`
/// was made, or another model's): [`check_frames`] refuses it beforehand.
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
///
/// # Panics
/// As [`frame_transform`].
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
///
/// # Panics
/// As [`frame_transform`].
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::{build, Family};

    fn chain(joints: usize) -> Model {
        let urdf = build(Family::Chain, joints).expect("a valid size").urdf;
        Model::from_urdf_str(&urdf).expect("a synthetic chain loads")
    }

    /// A workspace made for another model is refused by name, before any
    /// placement is read or written.
    #[test]
    fn a_workspace_of_another_model_is_refused() {
        let (small, large) = (chain(3), chain(5));
        let mut data = Data::new(&small);
        let err = forward_kinematics(&large, &mut data, &[0.0; 5]).unwrap_err();
        assert_eq!(
            err,
            KinematicsError::WorkspaceOfAnotherModel {
                expected: large.links.len(),
                got: small.links.len(),
            }
        );
        assert!(data
            .placements()
            .iter()
            .all(|p| *p == IsometryMatrix3::identity()));
        assert!(err.to_string().contains("another model"));
    }

    use crate::testing::signed_draw as draw;

    /// Prismatic joints along oblique, non-unit and negative axes, and
    /// revolute and continuous joints about oblique axes, with and without
    /// an rpy origin, on two branches; a massless tip at the end of each.
    const OBLIQUE: &str = r#"<robot name="oblique">
      <link name="base"><inertial><origin xyz="0.01 -0.02 0.03"/><mass value="3.2"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="a1"><inertial><origin xyz="0.1 0.05 -0.2"/><mass value="1.3"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="a2"><inertial><origin xyz="-0.03 0.07 0.11"/><mass value="0.7"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="a3"><inertial><origin xyz="0.2 -0.1 0.05"/><mass value="0.9"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="a4"><inertial><origin xyz="0 0 -0.3"/><mass value="0.4"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="a_tip"/>
      <link name="b1"><inertial><origin xyz="0.02 0.3 -0.01"/><mass value="1.1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="b2"><inertial><origin xyz="-0.15 0.01 0.09"/><mass value="0.6"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="b3"><inertial><origin xyz="0.05 0.05 0.05"/><mass value="0.3"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="b_tip"/>
      <joint name="a1" type="continuous"><parent link="base"/><child link="a1"/>
        <origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.7 1.1"/><axis xyz="1 2 -0.5"/></joint>
      <joint name="a2" type="prismatic"><parent link="a1"/><child link="a2"/>
        <origin xyz="-0.05 0.12 -0.4" rpy="-0.4 0.25 2.0"/><axis xyz="0.3 -1 0.7"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="a3" type="prismatic"><parent link="a2"/><child link="a3"/>
        <origin xyz="0.2 0.0 0.1"/><axis xyz="0 -2.5 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="a4" type="revolute"><parent link="a3"/><child link="a4"/>
        <origin xyz="0.03 -0.07 -0.25"/><axis xyz="-0.2 0.5 0.9"/>
        <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
      <joint name="a_tip" type="fixed"><parent link="a4"/><child link="a_tip"/>
        <origin xyz="0.01 0.02 -0.05" rpy="1.2 0.1 -0.6"/></joint>
      <joint name="b1" type="prismatic"><parent link="base"/><child link="b1"/>
        <origin xyz="0 0.25 0" rpy="0.9 0.4 -1.3"/><axis xyz="-1 1 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="b2" type="revolute"><parent link="b1"/><child link="b2"/>
        <origin xyz="0.1 0.1 -0.1" rpy="-1.5 0.0 0.35"/><axis xyz="0.6 0 0.8"/>
        <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
      <joint name="b3" type="prismatic"><parent link="b2"/><child link="b3"/>
        <origin xyz="-0.02 0.3 0.04" rpy="0.05 -0.3 0.0"/><axis xyz="0.001 0.002 -3"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="b_tip" type="fixed"><parent link="b3"/><child link="b_tip"/>
        <origin xyz="0.07 0 0"/></joint>
    </robot>"#;

    /// A tree of `joints` joints (each link hung from an earlier one, drawn),
    /// their kinds in turn prismatic, revolute, continuous, prismatic, fixed,
    /// on oblique axes drawn (some prismatic ones on a coordinate axis, scaled
    /// and signed), their origins turned by an rpy drawn (every fourth not).
    fn oblique_tree(joints: usize, seed: u64) -> String {
        let mut s = seed;
        let mut urdf = String::from(r#"<robot name="oblique_tree">"#);
        let inertia = r#"<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>"#;
        for k in 0..=joints {
            let mass = if k % 5 == 3 {
                0.0
            } else {
                0.2 + draw(&mut s).abs()
            };
            let c = [0; 3].map(|_| 0.2 * draw(&mut s));
            urdf += &format!(
                r#"<link name="l{k}"><inertial><origin xyz="{} {} {}"/><mass value="{mass}"/>{inertia}</inertial></link>"#,
                c[0], c[1], c[2]
            );
        }
        for k in 1..=joints {
            let parent = (draw(&mut s).abs() * k as f64) as usize;
            let kind = ["prismatic", "revolute", "continuous", "prismatic", "fixed"][k % 5];
            let xyz = [0; 3].map(|_| 0.3 * draw(&mut s));
            let rpy = [0; 3].map(|_| if k % 4 == 0 { 0.0 } else { 3.0 * draw(&mut s) });
            let axis = if kind == "prismatic" && k % 3 == 0 {
                let mut a = [0.0; 3];
                a[k / 3 % 3] = 4.0 * draw(&mut s);
                a
            } else {
                [0; 3].map(|_| 2.0 * draw(&mut s))
            };
            urdf += &format!(
                r#"<joint name="j{k}" type="{kind}"><parent link="l{parent}"/><child link="l{k}"/>
                   <origin xyz="{} {} {}" rpy="{} {} {}"/><axis xyz="{} {} {}"/>
                   <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
                xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2], axis[0], axis[1], axis[2]
            );
        }
        urdf + "</robot>"
    }

    /// Every link's placement as plain nalgebra composes it, in link order
    /// (parents first): the parent's placement, times the joint origin,
    /// times the joint's motion (a turn about the axis, a translation along
    /// it by `axis * q`, which the parent-and-origin rotation then turns).
    fn reference_placements(model: &Model, q: &[f64]) -> Vec<IsometryMatrix3<f64>> {
        let mut world: Vec<IsometryMatrix3<f64>> = Vec::with_capacity(model.links().len());
        for link in model.links() {
            let parent = link
                .parent
                .map_or(IsometryMatrix3::identity(), |p| world[p]);
            let origin = IsometryMatrix3::from_parts(
                link.placement.translation,
                link.placement.rotation.to_rotation_matrix(),
            );
            let at_origin = parent * origin;
            world.push(match (link.kind, link.q_index) {
                (JointKind::Revolute, Some(j)) => {
                    at_origin * Rotation3::from_axis_angle(&link.axis, q[j])
                }
                (JointKind::Prismatic, Some(j)) => {
                    at_origin * Translation3::from(link.axis.into_inner() * q[j])
                }
                _ => at_origin,
            });
        }
        world
    }

    /// The bits of a placement: its rotation's nine entries, then its origin.
    fn placement_bits(p: &IsometryMatrix3<f64>) -> Vec<u64> {
        let rotation = p.rotation.matrix().iter();
        rotation
            .chain(p.translation.vector.iter())
            .map(|v| v.to_bits())
            .collect()
    }

    /// The forward kinematics on prismatic joints (any axis) and on
    /// revolute joints about oblique axes gives plain nalgebra's products
    /// bit for bit, through the public entry and in the portable lanes
    /// alike, over many configurations (up to the largest accepted), and
    /// the CoM the mass-weighted mean of the links' CoMs. A turn about a
    /// coordinate axis is left out: it is Pinocchio's two-column update, not
    /// nalgebra's product, so a link beyond one would not compare.
    #[test]
    fn prismatic_and_oblique_joints_are_nalgebras_products_bit_for_bit() {
        let mut models = vec![Model::from_urdf_str(OBLIQUE).expect("the oblique model loads")];
        for seed in [3, 11, 29] {
            let urdf = oblique_tree(30, seed);
            models.push(Model::from_urdf_str(&urdf).expect("the oblique tree loads"));
        }
        let mut seed = 17u64;
        for model in &models {
            let links = model.links();
            for (link, local) in links.iter().zip(&model.local) {
                let principal = link.kind == JointKind::Revolute && local.principal.is_some();
                assert!(
                    !principal,
                    "{}: '{}' turns about a coordinate axis",
                    model.name, link.name
                );
            }
            let kinds = [JointKind::Prismatic, JointKind::Revolute, JointKind::Fixed];
            for kind in kinds {
                assert!(
                    links.iter().any(|l| l.kind == kind),
                    "{}: no {kind:?}",
                    model.name
                );
            }
            let mut data = Data::new(model);
            for round in 0..400 {
                let scale = [0.1, 1.0, 4.0, 1e3, crate::controller::MAX_ABS_Q][round % 5];
                let q: Vec<f64> = (0..model.nq()).map(|_| draw(&mut seed) * scale).collect();
                forward_kinematics(model, &mut data, &q).expect("a finite configuration");
                let portable = pass(model, &q, true);
                let want = reference_placements(model, &q);
                for (i, link) in links.iter().enumerate() {
                    let bits = placement_bits(&want[i]);
                    let at = || format!("{} link '{}', q = {q:?}", model.name, link.name);
                    assert_eq!(placement_bits(&data.placements()[i]), bits, "{}", at());
                    assert_eq!(placement_bits(&portable.placements[i]), bits, "{}", at());
                    // The world axis of an oblique joint is its rotation times the axis.
                    if link.q_index.is_some() && model.local[i].principal.is_none() {
                        let axis = want[i].rotation * link.axis.into_inner();
                        let axis_bits = |a: &Vector3<f64>| a.map(f64::to_bits);
                        assert_eq!(axis_bits(&data.axes[i]), axis_bits(&axis), "{}", at());
                    }
                }
                // The CoM, not to the bit by design: the terms (mass times
                // world CoM) are the same bits, the placements being so, but
                // the pass sums them up the tree, leaves first, and this in
                // link order. Each of the four sums (of the terms, of the
                // masses) is within (n - 1) eps of its terms' magnitudes, and
                // the two divisions within eps: 4n eps of the mean magnitude.
                let (mut sum, mut magnitude, mut mass) = (Vector3::zeros(), Vector3::zeros(), 0.0);
                for (link, placement) in links.iter().zip(&want) {
                    let term = (placement * nalgebra::Point3::from(link.com)).coords * link.mass;
                    sum += term;
                    magnitude += term.abs();
                    mass += link.mass;
                }
                let com = sum / mass;
                let n = links.len() as f64;
                let bound = magnitude / mass * 4.0 * n * f64::EPSILON;
                let got = crate::com::com(&data, None);
                for k in 0..3 {
                    assert!(
                        (got[k] - com[k]).abs() <= bound[k],
                        "{}: CoM[{k}] {} against {}, bound {}",
                        model.name,
                        got[k],
                        com[k],
                        bound[k]
                    );
                }
            }
        }
    }

    /// The placements, axes and CoMs of one pass, in the portable lanes or
    /// in the CPU's.
    fn pass(model: &Model, q: &[f64], portable: bool) -> Data {
        let mut data = Data::new(model);
        let work = Placements {
            model,
            data: &mut data,
            q,
            placed: &model.placement_order,
        };
        if portable {
            work.run::<crate::lanes::Portable>();
        } else {
            in_lanes(work);
        }
        data
    }

    /// The AVX pass gives the portable one's bits, on HOAP-3 (turns about
    /// principal axes) and on a synthetic tree (oblique axes too), at
    /// configurations up to the largest accepted.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx_pass_gives_the_portable_bits() {
        if !std::arch::is_x86_feature_detected!("avx") {
            return;
        }
        let tree = build(Family::Tree, 40).expect("a valid size").urdf;
        let models = [
            crate::testing::hoap3().0,
            Model::from_urdf_str(&tree).expect("a synthetic tree loads"),
        ];
        let mut seed = 7u64;
        for model in &models {
            for scale in [0.0, 1.0, 4.0, 1e3, crate::controller::MAX_ABS_Q] {
                let q: Vec<f64> = (0..model.nq())
                    .map(|_| crate::testing::signed_draw(&mut seed) * scale)
                    .collect();
                let (portable, avx) = (pass(model, &q, true), pass(model, &q, false));
                let bits = |d: &Data| {
                    let mut out: Vec<u64> = d
                        .frames
                        .as_flattened()
                        .as_flattened()
                        .iter()
                        .map(|v| v.to_bits())
                        .collect();
                    out.extend(d.axes.iter().flat_map(|a| a.iter().map(|v| v.to_bits())));
                    out.extend(
                        d.subtree_mc
                            .iter()
                            .flat_map(|a| a.iter().map(|v| v.to_bits())),
                    );
                    out
                };
                assert_eq!(bits(&avx), bits(&portable), "scale {scale}");
                // The placements are the frames' first three lanes.
                for (p, f) in avx.placements.iter().zip(&avx.frames) {
                    assert_eq!(p.translation.vector.as_slice(), &f[3][..3]);
                    for (k, column) in f.iter().take(3).enumerate() {
                        assert_eq!(p.rotation.matrix().column(k).as_slice(), &column[..3]);
                    }
                }
            }
        }
    }
}
