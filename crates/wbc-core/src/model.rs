//! The immutable robot model: a tree of links, each attached to its parent by one joint.

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};

use crate::error::UnknownFrame;

/// How a link moves relative to its parent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (URDF revolute and continuous).
    Revolute,
    /// Translation along the axis.
    Prismatic,
    /// No motion; the link is a frame rigidly attached to its parent.
    Fixed,
}

/// One link and the joint that attaches it to its parent.
#[derive(Debug, Clone)]
pub struct Link {
    pub name: String,
    /// Parent link index; `None` for the root. Parents come before children.
    pub parent: Option<usize>,
    /// Name of the joint from the parent (empty for the root).
    pub joint_name: String,
    pub kind: JointKind,
    /// Joint origin in the parent link frame (the child frame at q = 0).
    pub placement: Isometry3<f64>,
    /// Joint axis in the child frame (equal in the parent's at q = 0).
    pub axis: Unit<Vector3<f64>>,
    /// Index in q of the joint, for movable joints.
    pub q_index: Option<usize>,
    pub mass: f64,
    /// Centre of mass in the link frame.
    pub com: Vector3<f64>,
    /// Rotational inertia about the CoM, link-frame axes.
    pub inertia: Matrix3<f64>,
}

/// A frame of the model: every link is one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FrameId(pub usize);

/// Immutable robot model, built once (see [`crate::urdf`]) and shared by every workspace.
#[derive(Debug, Clone)]
pub struct Model {
    pub name: String,
    pub(crate) links: Vec<Link>,
    pub(crate) joint_names: Vec<String>,
    /// Link moved by each joint of q.
    pub(crate) joint_link: Vec<usize>,
    pub(crate) lower: Vec<f64>,
    pub(crate) upper: Vec<f64>,
    pub(crate) total_mass: f64,
    pub(crate) by_name: HashMap<String, usize>,
    /// Each link's joint origin as a rotation matrix (as Pinocchio keeps
    /// it), with its joint axis when that is a coordinate axis: what the
    /// forward kinematics composes.
    pub(crate) local: Vec<LocalFrame>,
    /// The links in the order the forward kinematics places them: by depth
    /// in the tree, so that links placed one after the other mostly lie on
    /// different branches and their chains of products overlap; frames
    /// added to the model afterwards come last (`Model::add_frame`).
    pub(crate) placement_order: Vec<usize>,
    /// A hash of the tree's structure (each link's name, parent, joint kind
    /// and index in q), updated by `add_frame`: a stack records it, and a
    /// controller refuses a stack built for another tree.
    pub(crate) structure: u64,
}

/// A hash of a tree's structure: each link's name, parent, joint kind and
/// index in q (`Model::structure`).
pub(crate) fn structure_of(links: &[Link]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::hash::DefaultHasher::new();
    for l in links {
        (&l.name, l.parent, l.q_index, l.kind as u8).hash(&mut h);
    }
    h.finish()
}

/// A link's joint origin in its parent, in the form the forward kinematics uses.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LocalFrame {
    /// The origin's rotation; `None` for the identity (most URDF joints).
    pub(crate) rotation: Option<Matrix3<f64>>,
    pub(crate) translation: Vector3<f64>,
    /// The joint axis as (index, sign) when it is +-x, +-y or +-z.
    pub(crate) principal: Option<(usize, f64)>,
}

impl LocalFrame {
    pub(crate) fn of(link: &Link) -> Self {
        let r = link.placement.rotation.to_rotation_matrix().into_inner();
        let a = link.axis.into_inner();
        let principal = match (a.x == 0.0, a.y == 0.0, a.z == 0.0) {
            (false, true, true) => Some((0, a.x)),
            (true, false, true) => Some((1, a.y)),
            (true, true, false) => Some((2, a.z)),
            _ => None,
        };
        LocalFrame {
            rotation: (r != Matrix3::identity()).then_some(r),
            translation: link.placement.translation.vector,
            principal,
        }
    }
}

impl Model {
    /// Number of movable joints, the length of q.
    pub fn nq(&self) -> usize {
        self.joint_names.len()
    }

    /// Movable joint names in the order of q.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Index in q of a joint, by name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joint_names.iter().position(|n| n == name)
    }

    pub fn lower_limits(&self) -> &[f64] {
        &self.lower
    }

    pub fn upper_limits(&self) -> &[f64] {
        &self.upper
    }

    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// Links in topological order (root first).
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Number of frames (one per link).
    pub fn nframes(&self) -> usize {
        self.links.len()
    }

    /// Frame names, in frame-index order.
    pub fn frame_names(&self) -> impl Iterator<Item = &str> {
        self.links.iter().map(|l| l.name.as_str())
    }

    /// The frame of that name, or an error naming it.
    pub fn frame(&self, name: &str) -> Result<FrameId, UnknownFrame> {
        self.by_name
            .get(name)
            .map(|&i| FrameId(i))
            .ok_or_else(|| UnknownFrame {
                name: name.to_string(),
                hint: self.frame_hint(name),
            })
    }

    /// The closest frame names to `name`, as the tail of an error message.
    pub fn frame_hint(&self, name: &str) -> String {
        crate::names::did_you_mean(name, self.frame_names())
    }

    /// The closest joint names to `name`, as the tail of an error message.
    pub fn joint_hint(&self, name: &str) -> String {
        crate::names::did_you_mean(name, self.joint_names.iter().map(String::as_str))
    }

    /// The name of a frame; `None` for an id the model lacks.
    pub fn frame_name(&self, frame: FrameId) -> Option<&str> {
        self.links.get(frame.0).map(|l| l.name.as_str())
    }

    /// The link moved by joint `j` of q; `None` past the model's joints.
    pub fn joint_link(&self, j: usize) -> Option<FrameId> {
        self.joint_link.get(j).copied().map(FrameId)
    }

    /// Assembles a model from links already in topological order; used by the URDF loader.
    pub(crate) fn from_links(name: String, links: Vec<Link>) -> Model {
        let mut joint_names = Vec::new();
        let mut joint_link = Vec::new();
        for (i, l) in links.iter().enumerate() {
            if l.q_index.is_some() {
                joint_names.push(l.joint_name.clone());
                joint_link.push(i);
            }
        }
        let by_name = links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.clone(), i))
            .collect();
        let total_mass = links.iter().map(|l| l.mass).sum();
        let links_local = links.iter().map(LocalFrame::of).collect();
        // Parents precede their children (topological order), so each
        // depth is known when its link is reached.
        let mut depth = vec![0usize; links.len()];
        for (i, l) in links.iter().enumerate() {
            if let Some(p) = l.parent {
                depth[i] = depth[p] + 1;
            }
        }
        let mut placement_order: Vec<usize> = (0..links.len()).collect();
        placement_order.sort_by_key(|&i| (depth[i], i));
        let structure = structure_of(&links);
        Model {
            name,
            lower: vec![f64::NEG_INFINITY; joint_names.len()],
            upper: vec![f64::INFINITY; joint_names.len()],
            links,
            joint_names,
            joint_link,
            total_mass,
            by_name,
            local: links_local,
            placement_order,
            structure,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::testing::hoap3;

    /// Every link is placed once, after its parent, the shallower first.
    #[test]
    fn links_are_placed_by_depth_after_their_parents() {
        let (model, _) = hoap3();
        let order = &model.placement_order;
        let mut seen = vec![false; model.links.len()];
        let mut depth = vec![0usize; model.links.len()];
        let mut last = 0;
        for &i in order {
            assert!(!seen[i], "link {i} placed twice");
            if let Some(p) = model.links[i].parent {
                assert!(seen[p], "link {i} before its parent {p}");
                depth[i] = depth[p] + 1;
            }
            assert!(depth[i] >= last, "link {i} out of depth order");
            last = depth[i];
            seen[i] = true;
        }
        assert!(seen.iter().all(|&s| s));
        // The legs' and arms' joints interleave: the second link placed is
        // not the first one's child.
        assert_ne!(model.links[order[2]].parent, Some(order[1]));
    }
}
