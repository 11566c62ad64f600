//! The workspace of the kinematic algorithms: every buffer sized once from the model.

use nalgebra::{IsometryMatrix3, Vector3};

use crate::lanes::Block;
use crate::model::Model;

/// The identity placement in the form of [`Data`]'s frames: three columns
/// and an origin, each padded to four lanes.
pub(crate) const IDENTITY_FRAME: [Block; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0; 4],
];

/// Results of [`crate::kinematics::forward_kinematics`] for one configuration.
#[derive(Debug, Clone)]
pub struct Data {
    /// Placement of every link frame in the root frame, its rotation a matrix.
    pub(crate) placements: Vec<IsometryMatrix3<f64>>,
    /// The same placements as the forward kinematics computes them: the
    /// rotation's three columns and the origin, each padded to four lanes.
    pub(crate) frames: Vec<[Block; 4]>,
    /// Each link's joint axis in the root frame (zero for a fixed joint),
    /// turned once per configuration rather than once per Jacobian column.
    pub(crate) axes: Vec<Vector3<f64>>,
    /// Mass of each link's subtree (the link and its descendants); model-constant.
    pub(crate) subtree_mass: Vec<f64>,
    /// (link, parent) for each link whose subtree has mass, the leaves'
    /// first: the order in which the subtrees' sums are carried up.
    pub(crate) mass_edges: Vec<(usize, usize)>,
    /// Sum over each subtree of mass x CoM position, in the root frame.
    pub(crate) subtree_mc: Vec<Vector3<f64>>,
    /// Whole-body CoM in the root frame.
    pub(crate) com: Vector3<f64>,
}

impl Data {
    /// A workspace for `model`; the only allocation of the kinematics.
    pub fn new(model: &Model) -> Data {
        let n = model.links.len();
        let mut subtree_mass: Vec<f64> = model.links.iter().map(|l| l.mass).collect();
        for i in (1..n).rev() {
            if let Some(p) = model.links[i].parent {
                subtree_mass[p] += subtree_mass[i];
            }
        }
        let mass_edges = (1..n)
            .rev()
            .filter(|&i| subtree_mass[i] != 0.0)
            .filter_map(|i| Some((i, model.links[i].parent?)))
            .collect();
        Data {
            mass_edges,
            placements: vec![IsometryMatrix3::identity(); n],
            frames: vec![IDENTITY_FRAME; n],
            axes: vec![Vector3::zeros(); n],
            subtree_mass,
            subtree_mc: vec![Vector3::zeros(); n],
            com: Vector3::zeros(),
        }
    }

    /// Placements of all frames in the root frame, after forward kinematics.
    pub fn placements(&self) -> &[IsometryMatrix3<f64>] {
        &self.placements
    }
}
