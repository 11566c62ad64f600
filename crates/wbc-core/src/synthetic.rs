//! Synthetic robot descriptions for studies of cost against robot size:
//! serial chains, branching trees and humanoid-shaped trees with a chosen
//! number of revolute joints, as URDF text that [`Model::from_urdf_str`] (and
//! any other URDF reader) loads.
//!
//! Every number follows from the link's index, so one size always gives the
//! same file, byte for byte. Links are solid cylinders (radius 3 cm for the
//! chains and trees) with masses of 0.2 to 7 kg and their own inertias; the
//! joint axes cycle through z, y, x and an oblique axis, so that no two
//! consecutive joints turn about the same line.
//!
//! The humanoid has two 6-joint legs ending in sole frames (`l_sole`,
//! `r_sole`) and sensor frames at the ankle projections (`l_sole_ankle`,
//! `r_sole_ankle`), a 2-joint torso, and arms whose joint count grows with
//! the size asked for (a neck joint takes an odd one); [`humanoid_config`]
//! is a controller configuration for it and [`humanoid_posture`] a standing
//! posture with the knees bent.

use std::fmt::Write;

use crate::config::{ConfigError, ControllerConfig};
use crate::model::Model;

/// The shape of a synthetic model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// One serial chain from the base.
    Chain,
    /// Segments of three joints, two from the base, then two from the end of
    /// each segment (a binary tree of short chains).
    Tree,
    /// Legs, torso, arms and feet; see the module documentation.
    Humanoid,
}

impl Family {
    /// `chain`, `tree` or `humanoid`.
    pub fn as_str(self) -> &'static str {
        match self {
            Family::Chain => "chain",
            Family::Tree => "tree",
            Family::Humanoid => "humanoid",
        }
    }

    /// The fewest revolute joints a model of this family has.
    pub fn min_joints(self) -> usize {
        match self {
            Family::Chain | Family::Tree => 1,
            Family::Humanoid => HUMANOID_MIN_JOINTS,
        }
    }
}

/// Legs (12), torso (2) and one joint per arm.
pub const HUMANOID_MIN_JOINTS: usize = 16;
/// The most joints a synthetic model may have.
pub const MAX_JOINTS: usize = 2000;

/// A size the family cannot be built with.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("a synthetic {family} has {min} to {max} joints, not {joints}")]
pub struct SizeError {
    pub family: &'static str,
    pub joints: usize,
    pub min: usize,
    pub max: usize,
}

/// A synthetic model: its URDF text and the three frames that stand for the
/// feet and the body in the kinematics the controller step needs.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticModel {
    /// `chain-25`, `tree-50`, `humanoid-100`...
    pub name: String,
    pub family: Family,
    /// Revolute joints, the length of q.
    pub joints: usize,
    pub urdf: String,
    pub left_foot: String,
    pub right_foot: String,
    pub body: String,
}

/// Builds a model of `family` with `joints` revolute joints.
pub fn build(family: Family, joints: usize) -> Result<SyntheticModel, SizeError> {
    let (min, max) = (family.min_joints(), MAX_JOINTS);
    if !(min..=max).contains(&joints) {
        return Err(SizeError {
            family: family.as_str(),
            joints,
            min,
            max,
        });
    }
    Ok(match family {
        Family::Chain => chain(joints),
        Family::Tree => tree(joints),
        Family::Humanoid => humanoid(joints),
    })
}

/// A number in [0, 1) that varies from one index to the next without pattern
/// (the fractional part of a multiple of the golden ratio).
fn wobble(i: usize) -> f64 {
    ((i as f64 + 1.0) * 0.618_033_988_749_895).fract()
}

/// Unit axis of joint `k`: z, y, x, then an oblique axis, in turn.
fn axis(k: usize) -> &'static str {
    ["0 0 1", "0 1 0", "1 0 0", "0 0.6 0.8"][k % 4]
}

/// Appends a link that is a solid cylinder of `mass`, `length` and `radius`
/// along the link's z axis, from its origin to `dir * length` (dir = +1 or -1).
fn cylinder(s: &mut String, name: &str, mass: f64, length: f64, radius: f64, dir: f64) {
    let axial = 0.5 * mass * radius * radius;
    let transverse = mass * (3.0 * radius * radius + length * length) / 12.0;
    let _ = writeln!(
        s,
        "  <link name=\"{name}\">\n    <inertial>\n      <origin xyz=\"0 0 {:.6}\" rpy=\"0 0 0\"/>\n      \
         <mass value=\"{mass:.6}\"/>\n      <inertia ixx=\"{transverse:.9}\" iyy=\"{transverse:.9}\" \
         izz=\"{axial:.9}\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\n    </inertial>\n  </link>",
        0.5 * dir * length
    );
}

/// Appends a link that is a solid box of `mass` and sides `x`, `y`, `z`,
/// centred at (0, 0, `cz`).
fn boxed(s: &mut String, name: &str, mass: f64, [x, y, z]: [f64; 3], cz: f64) {
    let i = |a: f64, b: f64| mass * (a * a + b * b) / 12.0;
    let _ = writeln!(
        s,
        "  <link name=\"{name}\">\n    <inertial>\n      <origin xyz=\"0 0 {cz:.6}\" rpy=\"0 0 0\"/>\n      \
         <mass value=\"{mass:.6}\"/>\n      <inertia ixx=\"{:.9}\" iyy=\"{:.9}\" izz=\"{:.9}\" \
         ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\n    </inertial>\n  </link>",
        i(y, z),
        i(x, z),
        i(x, y)
    );
}

/// Appends a massless link (a frame).
fn frame(s: &mut String, name: &str) {
    let _ = writeln!(s, "  <link name=\"{name}\"/>");
}

#[allow(clippy::too_many_arguments)]
fn revolute(
    s: &mut String,
    name: &str,
    parent: &str,
    child: &str,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: &str,
    (lower, upper): (f64, f64),
) {
    let _ = writeln!(
        s,
        "  <joint name=\"{name}\" type=\"revolute\">\n    <parent link=\"{parent}\"/>\n    \
         <child link=\"{child}\"/>\n    <origin xyz=\"{:.6} {:.6} {:.6}\" rpy=\"{:.6} {:.6} {:.6}\"/>\n    \
         <axis xyz=\"{axis}\"/>\n    <limit lower=\"{lower:.6}\" upper=\"{upper:.6}\" effort=\"50\" \
         velocity=\"6\"/>\n  </joint>",
        xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]
    );
}

fn fixed(s: &mut String, name: &str, parent: &str, child: &str, xyz: [f64; 3]) {
    let _ = writeln!(
        s,
        "  <joint name=\"{name}\" type=\"fixed\">\n    <parent link=\"{parent}\"/>\n    \
         <child link=\"{child}\"/>\n    <origin xyz=\"{:.6} {:.6} {:.6}\" rpy=\"0 0 0\"/>\n  </joint>",
        xyz[0], xyz[1], xyz[2]
    );
}

fn header(name: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<!-- Synthetic model {name}, written by wbc_core::synthetic. -->\n\
         <robot name=\"{name}\">\n"
    )
}

/// Length (m) and mass (kg) of link `k` of a chain or a tree: 4 to 12 cm,
/// lighter towards the end (`k` of `n`).
fn segment(k: usize, n: usize) -> (f64, f64) {
    let length = 0.04 + 0.08 * wobble(k);
    let taper = 1.0 - 0.6 * (k as f64 / n as f64);
    (length, 12.0 * length * taper + 0.1)
}

/// Limits of joint `k`: about +-1.5 to +-2.5 rad, not symmetric.
fn limits(k: usize) -> (f64, f64) {
    (-1.5 - wobble(k + 7), 1.5 + wobble(k + 13))
}

fn chain(n: usize) -> SyntheticModel {
    let name = format!("chain-{n}");
    let mut s = header(&name);
    boxed(&mut s, "base", 2.0, [0.15, 0.15, 0.05], 0.0);
    let mut parent_length = 0.025;
    for k in 1..=n {
        let (length, mass) = segment(k, n);
        let child = format!("link_{k}");
        cylinder(&mut s, &child, mass, length, 0.03, 1.0);
        let parent = if k == 1 {
            "base".to_string()
        } else {
            format!("link_{}", k - 1)
        };
        // A small twist at every joint, so that the chain is not planar at q = 0.
        let rpy = [0.1 * wobble(k + 3), 0.0, 0.2 * wobble(k + 5)];
        revolute(
            &mut s,
            &format!("joint_{k}"),
            &parent,
            &child,
            [0.0, 0.0, parent_length],
            rpy,
            axis(k),
            limits(k),
        );
        parent_length = length;
    }
    s += "</robot>\n";
    SyntheticModel {
        name,
        family: Family::Chain,
        joints: n,
        urdf: s,
        left_foot: format!("link_{n}"),
        right_foot: format!("link_{}", n.div_ceil(2)),
        body: "link_1".to_string(),
    }
}

fn tree(n: usize) -> SyntheticModel {
    let name = format!("tree-{n}");
    let mut s = header(&name);
    boxed(&mut s, "base", 2.0, [0.15, 0.15, 0.05], 0.0);
    // Segment g holds joints 3g + 1 to 3g + 3; segments 0 and 1 start at the
    // base, segment g >= 2 at the end of segment (g - 2) / 2. `side` is the
    // base's branch each segment is on.
    let segments = n.div_ceil(3);
    let mut side = vec![0usize; segments];
    let mut last = vec![0usize; segments];
    let mut length_of = vec![0.0; n + 1];
    for g in 0..segments {
        let first = 3 * g + 1;
        let end = (3 * g + 3).min(n);
        last[g] = end;
        let (parent, parent_length, lateral) = if g < 2 {
            side[g] = g;
            ("base".to_string(), 0.025, if g == 0 { 0.05 } else { -0.05 })
        } else {
            let p = (g - 2) / 2;
            side[g] = side[p];
            (
                format!("link_{}", last[p]),
                length_of[last[p]],
                if g % 2 == 0 { 0.03 } else { -0.03 },
            )
        };
        for k in first..=end {
            let (length, mass) = segment(k, n);
            length_of[k] = length;
            let child = format!("link_{k}");
            cylinder(&mut s, &child, mass, length, 0.03, 1.0);
            let (parent, xyz, rpy) = if k == first {
                // The branch leans out to its side.
                let lean = if lateral > 0.0 { -0.5 } else { 0.5 };
                (
                    parent.clone(),
                    [0.0, lateral, parent_length],
                    [lean, 0.0, 0.3 * wobble(k)],
                )
            } else {
                (
                    format!("link_{}", k - 1),
                    [0.0, 0.0, length_of[k - 1]],
                    [0.1 * wobble(k + 3), 0.0, 0.2 * wobble(k + 5)],
                )
            };
            revolute(
                &mut s,
                &format!("joint_{k}"),
                &parent,
                &child,
                xyz,
                rpy,
                axis(k),
                limits(k),
            );
        }
    }
    s += "</robot>\n";
    // The feet: the last link, and the last one of the other branch of the
    // base (or the middle of the only segment when there is one).
    let left = n;
    let other = 1 - side[segments - 1];
    let right = (0..segments)
        .rev()
        .find(|&g| side[g] == other)
        .map_or(n.div_ceil(2), |g| last[g]);
    SyntheticModel {
        name,
        family: Family::Tree,
        joints: n,
        urdf: s,
        left_foot: format!("link_{left}"),
        right_foot: format!("link_{right}"),
        body: "link_1".to_string(),
    }
}

/// Leg joints from the hip, with their axes and limits (rad), the same for
/// both legs except the sign of the yaw and roll ranges.
const LEG: [(&str, &str, f64, f64); 6] = [
    ("hip_yaw", "0 0 1", -0.6, 0.6),
    ("hip_roll", "1 0 0", -0.5, 0.5),
    ("hip_pitch", "0 1 0", -1.6, 1.0),
    ("knee", "0 1 0", 0.05, 2.3),
    ("ankle_pitch", "0 1 0", -1.0, 1.0),
    ("ankle_roll", "1 0 0", -0.5, 0.5),
];

/// Hip pitch, knee and ankle pitch of the standing posture (rad).
const BENT: [(&str, f64); 3] = [("hip_pitch", -0.3), ("knee", 0.6), ("ankle_pitch", -0.3)];

/// Sole rectangle of the humanoid, m; the sole centre is 2 cm ahead of the ankle.
const SOLE: (f64, f64) = (0.16, 0.08);
const SOLE_AHEAD: f64 = 0.02;
const ANKLE_HEIGHT: f64 = 0.05;

fn humanoid(n: usize) -> SyntheticModel {
    let name = format!("humanoid-{n}");
    let mut s = header(&name);
    let arm = (n - 14) / 2;
    let neck = (n - 14) % 2 == 1;

    boxed(&mut s, "pelvis", 3.0, [0.12, 0.2, 0.1], 0.0);
    boxed(&mut s, "torso_yaw", 0.5, [0.08, 0.08, 0.04], 0.01);
    boxed(&mut s, "torso", 6.0, [0.12, 0.22, 0.28], 0.14);
    revolute(
        &mut s,
        "waist_yaw",
        "pelvis",
        "torso_yaw",
        [0.0, 0.0, 0.05],
        [0.0; 3],
        "0 0 1",
        (-0.8, 0.8),
    );
    revolute(
        &mut s,
        "waist_pitch",
        "torso_yaw",
        "torso",
        [0.0, 0.0, 0.03],
        [0.0; 3],
        "0 1 0",
        (-0.4, 0.9),
    );
    if neck {
        boxed(&mut s, "head", 0.8, [0.12, 0.12, 0.12], 0.07);
        revolute(
            &mut s,
            "neck_yaw",
            "torso",
            "head",
            [0.0, 0.0, 0.3],
            [0.0; 3],
            "0 0 1",
            (-1.2, 1.2),
        );
    }

    // Arms: 45 cm and 2.5 kg each, hanging along the torso at q = 0, cut into
    // `arm` equal segments; the axes cycle through pitch, roll and yaw.
    for (side, y) in [("l", 1.0), ("r", -1.0)] {
        let length = 0.45 / arm as f64;
        let mass = 2.5 / arm as f64;
        for k in 1..=arm {
            let child = format!("{side}_arm_{k}");
            cylinder(&mut s, &child, mass, length, 0.035, -1.0);
            let (parent, xyz) = if k == 1 {
                ("torso".to_string(), [0.0, y * 0.15, 0.27])
            } else {
                (format!("{side}_arm_{}", k - 1), [0.0, 0.0, -length])
            };
            let axis = ["0 1 0", "1 0 0", "0 0 1"][(k - 1) % 3];
            let reach = 1.6 + 0.4 * wobble(k);
            revolute(
                &mut s,
                &format!("{side}_arm_{k}_joint"),
                &parent,
                &child,
                xyz,
                [0.0; 3],
                axis,
                (-reach, reach),
            );
        }
    }

    // Legs: 22 cm thigh and shank, the ankle 5 cm above the sole.
    for (side, y) in [("l", 1.0), ("r", -1.0)] {
        let links: [(&str, f64, f64, f64); 6] = [
            // (link, mass, length along -z, offset of the joint below its parent's origin)
            ("hip_yaw_link", 0.4, 0.04, 0.05),
            ("hip_roll_link", 0.6, 0.02, 0.04),
            ("thigh", 3.0, 0.22, 0.0),
            ("shank", 1.8, 0.22, 0.22),
            ("ankle_link", 0.3, 0.02, 0.22),
            ("foot", 0.8, ANKLE_HEIGHT, 0.0),
        ];
        for (k, ((joint, axis, lo, hi), (link, mass, length, drop))) in
            LEG.iter().zip(links.iter()).enumerate()
        {
            let child = format!("{side}_{link}");
            cylinder(&mut s, &child, *mass, *length, 0.05, -1.0);
            let (parent, xyz) = if k == 0 {
                ("pelvis".to_string(), [0.0, y * 0.06, -drop])
            } else {
                (format!("{side}_{}", links[k - 1].0), [0.0, 0.0, -drop])
            };
            // Yaw and roll ranges mirrored between the legs.
            let (lo, hi) = if y < 0.0 && *axis != "0 1 0" {
                (-hi, -lo)
            } else {
                (*lo, *hi)
            };
            revolute(
                &mut s,
                &format!("{side}_{joint}"),
                &parent,
                &child,
                xyz,
                [0.0; 3],
                axis,
                (lo, hi),
            );
        }
        let foot = format!("{side}_foot");
        frame(&mut s, &format!("{side}_sole"));
        fixed(
            &mut s,
            &format!("{side}_sole_joint"),
            &foot,
            &format!("{side}_sole"),
            [SOLE_AHEAD, 0.0, -ANKLE_HEIGHT],
        );
        frame(&mut s, &format!("{side}_sole_ankle"));
        fixed(
            &mut s,
            &format!("{side}_sole_ankle_joint"),
            &foot,
            &format!("{side}_sole_ankle"),
            [0.0, 0.0, -ANKLE_HEIGHT],
        );
    }
    s += "</robot>\n";
    SyntheticModel {
        name,
        family: Family::Humanoid,
        joints: n,
        urdf: s,
        left_foot: "l_sole".to_string(),
        right_foot: "r_sole".to_string(),
        body: "pelvis".to_string(),
    }
}

/// A controller configuration for the synthetic humanoid of any size: its
/// sole and sensor frames, a 16 x 8 cm sole with a force sensor near each
/// corner, the default gains, solver and stabilizer, every joint controlled,
/// and the comfort posture of [`humanoid_posture`] (mid-range, 0, for the
/// arms and the neck).
pub fn humanoid_config() -> Result<ControllerConfig, ConfigError> {
    let (length, width) = SOLE;
    // Channels 0-3: front right, front left, back right, back left, each 1 cm
    // inside its corner of the sole (whose centre is 2 cm ahead of the
    // ankle), relative to the ankle projection on the sole.
    let fsr = "[[0.09, -0.03], [0.09, 0.03], [-0.05, -0.03], [-0.05, 0.03]]";
    let mut text = format!(
        "dt = 0.001\n\n[frames]\nright_foot = \"r_sole\"\nleft_foot = \"l_sole\"\n\
         right_sensors = \"r_sole_ankle\"\nleft_sensors = \"l_sole_ankle\"\nbody = \"pelvis\"\n\n\
         [feet]\nsole_length = {length}\nsole_width = {width}\nright_fsr = {fsr}\nleft_fsr = {fsr}\n\n\
         [joints.comfort]\nwaist_yaw = 0.0\nwaist_pitch = 0.0\n"
    );
    for side in ["l", "r"] {
        for (joint, v) in BENT {
            let _ = writeln!(text, "{side}_{joint} = {v}");
        }
        for joint in ["hip_yaw", "hip_roll", "ankle_roll"] {
            let _ = writeln!(text, "{side}_{joint} = 0.0");
        }
    }
    ControllerConfig::from_toml_str(&text, "the synthetic humanoid's configuration")
}

/// The humanoid's standing posture: knees bent by 0.6 rad, hips and ankles
/// pitched by -0.3 rad so that the soles stay flat, every other joint at 0.
/// Joints the model lacks are skipped.
pub fn humanoid_posture(model: &Model) -> Vec<f64> {
    let mut q = vec![0.0; model.nq()];
    for side in ["l", "r"] {
        for (joint, v) in BENT {
            if let Some(j) = model.joint_index(&format!("{side}_{joint}")) {
                q[j] = v;
            }
        }
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::com::com;
    use crate::kinematics::{forward_kinematics, frame_placement};
    use crate::{Data, JointKind};

    fn load(family: Family, n: usize) -> (SyntheticModel, Model) {
        let m = build(family, n).expect("size");
        let model = Model::from_urdf_str(&m.urdf).expect("loads");
        (m, model)
    }

    #[test]
    fn every_family_has_the_joints_asked_for_all_revolute() {
        for family in [Family::Chain, Family::Tree, Family::Humanoid] {
            for n in [16, 17, 25, 50, 100] {
                let (m, model) = load(family, n);
                assert_eq!(model.nq(), n, "{}", m.name);
                assert_eq!(m.joints, n);
                let revolute = model
                    .links()
                    .iter()
                    .filter(|l| l.kind == JointKind::Revolute)
                    .count();
                assert_eq!(revolute, n, "{}", m.name);
                for f in [&m.left_foot, &m.right_foot, &m.body] {
                    assert!(model.frame(f).is_ok(), "{}: {f}", m.name);
                }
                assert_ne!(m.left_foot, m.right_foot, "{}", m.name);
            }
        }
        for n in [1, 2, 6, 7, 12] {
            assert_eq!(load(Family::Chain, n).1.nq(), n);
            assert_eq!(load(Family::Tree, n).1.nq(), n);
        }
    }

    #[test]
    fn the_same_size_gives_the_same_file() {
        assert_eq!(build(Family::Tree, 25), build(Family::Tree, 25));
        assert_ne!(build(Family::Tree, 25), build(Family::Tree, 26));
    }

    #[test]
    fn sizes_out_of_range_are_refused_by_name() {
        let e = build(Family::Humanoid, 15).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a synthetic humanoid has 16 to 2000 joints, not 15"
        );
        assert!(build(Family::Chain, 0).is_err());
        assert!(build(Family::Tree, MAX_JOINTS + 1).is_err());
    }

    #[test]
    fn a_chain_is_one_path_and_a_tree_branches() {
        let (_, chain) = load(Family::Chain, 25);
        let parents: Vec<Option<usize>> = chain.links().iter().map(|l| l.parent).collect();
        assert!(parents
            .iter()
            .skip(1)
            .enumerate()
            .all(|(i, p)| *p == Some(i)));
        let (m, tree) = load(Family::Tree, 25);
        let mut children = vec![0; tree.links().len()];
        for l in tree.links() {
            if let Some(p) = l.parent {
                children[p] += 1;
            }
        }
        // The base and the end of every full segment with children fork in two.
        assert_eq!(children[0], 2);
        assert_eq!(children.iter().filter(|&&c| c == 2).count(), 4);
        // Feet on the two branches of the base: their chains meet only there.
        let chain_of = |name: &str| {
            let mut l = Some(tree.frame(name).unwrap().0);
            let mut out = vec![];
            while let Some(i) = l {
                out.push(i);
                l = tree.links()[i].parent;
            }
            out
        };
        let (a, b) = (chain_of(&m.left_foot), chain_of(&m.right_foot));
        assert_eq!(a.iter().filter(|i| b.contains(i)).count(), 1);
    }

    #[test]
    fn the_humanoid_stands_on_flat_level_feet_with_its_com_between_them() {
        for n in [16, 25, 50, 100] {
            let (m, model) = load(Family::Humanoid, n);
            // 3 + 0.5 + 6 + 2 x 6.9 (legs) + 2 x 2.5 (arms), + 0.8 with a neck;
            // each mass is written with 6 decimals (an arm segment of 2.5 / 18 kg).
            let mass = 28.3 + if n % 2 == 1 { 0.8 } else { 0.0 };
            assert!(
                (model.total_mass() - mass).abs() < 1e-4,
                "{n}: {}",
                model.total_mass()
            );
            let q = humanoid_posture(&model);
            let mut data = Data::new(&model);
            forward_kinematics(&model, &mut data, &q).unwrap();
            let rf = model.frame(&m.right_foot).unwrap();
            let lf = model.frame(&m.left_foot).unwrap();
            let left = frame_placement(&data, lf, Some(rf));
            // Left sole 12 cm to the left, level with the right one and parallel to it.
            assert!(
                (left.translation.vector - nalgebra::Vector3::new(0.0, 0.12, 0.0)).norm() < 1e-12
            );
            assert!(left.rotation.angle() < 1e-12);
            let soles = frame_placement(&data, rf, None);
            assert!(soles.rotation.angle() < 1e-12, "the soles are flat");
            let c = com(&data, Some(rf));
            assert!((c.y - 0.06).abs() < 1e-9, "{n}: com y {}", c.y);
            assert!(c.x.abs() < 0.08 && c.z > 0.4 && c.z < 0.7, "{n}: com {c:?}");
        }
    }

    #[test]
    fn the_humanoid_config_fits_every_size() {
        let cfg = humanoid_config().unwrap();
        assert_eq!(cfg.frames.right_sensors, "r_sole_ankle");
        assert_eq!(cfg.feet.left_fsr[0], [0.09, -0.03]);
        assert_eq!(cfg.feet.left_fsr[3], [-0.05, 0.03]);
        for n in [16, 51, 100] {
            let (_, model) = load(Family::Humanoid, n);
            assert!(crate::Controller::new(model, cfg.clone()).is_ok(), "{n}");
        }
    }
}
