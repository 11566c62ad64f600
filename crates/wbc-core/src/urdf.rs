//! Building a [`Model`] from URDF (through `urdf-rs`), with every bad input named.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::ModelError;
use crate::model::{JointKind, Link, Model};
use crate::urdf_prescan::{prescan, MAX_URDF_BYTES};

/// Largest |length| accepted in an origin, m: beyond, positions lose all precision.
pub const MAX_LENGTH: f64 = 1e4;
/// Largest link mass and inertia entry accepted (kg, kg m^2): the total stays finite.
pub const MAX_MASS: f64 = 1e6;

impl Model {
    /// Loads a URDF file.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let unreadable = |reason: String| ModelError::Unreadable {
            path: path.display().to_string(),
            reason,
        };
        let bytes = std::fs::metadata(path)
            .map_err(|e| unreadable(e.to_string()))?
            .len();
        if bytes > MAX_URDF_BYTES as u64 {
            return Err(ModelError::TooLarge {
                bytes,
                limit: MAX_URDF_BYTES,
            });
        }
        let text = std::fs::read_to_string(path).map_err(|e| unreadable(e.to_string()))?;
        Model::from_urdf_str(&text)
    }

    /// Loads a URDF document held in memory.
    pub fn from_urdf_str(text: &str) -> Result<Model, ModelError> {
        let text = prescan(text)?;
        let robot = urdf_rs::read_from_string(&text).map_err(|e| classify_xml_error(&text, e))?;
        build(&robot)
    }
}

/// Turns urdf-rs's message for an unknown joint type into an error naming the joint.
fn classify_xml_error(text: &str, e: urdf_rs::UrdfError) -> ModelError {
    let msg = e.to_string();
    if let Some(rest) = msg.split("unknown variant `").nth(1) {
        let kind = rest.split('`').next().unwrap_or("").to_string();
        let needle = format!("type=\"{kind}\"");
        if let Some(pos) = text
            .find(&needle)
            .or_else(|| text.find(&format!("type='{kind}'")))
        {
            let before = &text[..pos];
            if let Some(start) = before.rfind("<joint") {
                let joint = attribute(&text[start..pos], "name").unwrap_or_default();
                return ModelError::UnknownJointType { joint, kind };
            }
        }
        return ModelError::UnknownJointType {
            joint: String::new(),
            kind,
        };
    }
    ModelError::Xml(msg)
}

fn attribute(tag: &str, name: &str) -> Option<String> {
    let key = format!("{name}=");
    let i = tag.find(&key)? + key.len();
    let quote = tag[i..].chars().next()?;
    let rest = &tag[i + 1..];
    Some(rest[..rest.find(quote)?].to_string())
}

fn finite3(v: &[f64; 3], element: &str, field: &'static str) -> Result<Vector3<f64>, ModelError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::new(v[0], v[1], v[2]))
    } else {
        Err(ModelError::NonFinite {
            element: element.to_string(),
            field,
        })
    }
}

/// `value` if it is within [0, `max`], else an error naming `element` and `field`.
fn bounded(
    value: f64,
    max: f64,
    element: &str,
    field: &'static str,
    expected: &'static str,
) -> Result<f64, ModelError> {
    if !value.is_finite() {
        return Err(ModelError::NonFinite {
            element: element.to_string(),
            field,
        });
    }
    if !(0.0..=max).contains(&value) {
        return Err(ModelError::OutOfRange {
            element: element.to_string(),
            field,
            value,
            expected,
        });
    }
    Ok(value)
}

fn pose(p: &urdf_rs::Pose, element: &str) -> Result<Isometry3<f64>, ModelError> {
    let xyz = finite3(&p.xyz.0, element, "origin xyz")?;
    for x in xyz.iter() {
        bounded(
            x.abs(),
            MAX_LENGTH,
            element,
            "origin xyz",
            "|x| at most 1e4 m",
        )?;
    }
    let rpy = finite3(&p.rpy.0, element, "origin rpy")?;
    Ok(Isometry3::from_parts(
        Translation3::from(xyz),
        UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
    ))
}

struct LinkInertia {
    mass: f64,
    com: Vector3<f64>,
    inertia: Matrix3<f64>,
}

fn link_inertia(link: &urdf_rs::Link) -> Result<LinkInertia, ModelError> {
    let element = format!("link '{}'", link.name);
    let inertial = &link.inertial;
    let mass = inertial.mass.value;
    if !mass.is_finite() {
        return Err(ModelError::NonFinite {
            element,
            field: "mass",
        });
    }
    if mass < 0.0 {
        return Err(ModelError::NegativeMass {
            link: link.name.clone(),
            mass,
        });
    }
    bounded(mass, MAX_MASS, &element, "mass", "at most 1e6 kg")?;
    let i = &inertial.inertia;
    let m = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    for x in m.iter() {
        bounded(
            x.abs(),
            MAX_MASS,
            &element,
            "inertia",
            "|entry| at most 1e6 kg m^2",
        )?;
    }
    let eig = m.symmetric_eigenvalues();
    // Relative to the tensor's size, but never finer than 1e-18 kg m^2: a
    // tensor of rounding residue (iCub's head: ixz = 2.4e-35, zeros elsewhere;
    // its ankle: eigenvalues +-1.4e-20) is zero, not indefinite.
    let scale = eig.amax().max(1e-9);
    if eig.iter().any(|&l| l < -1e-9 * scale) {
        return Err(ModelError::InertiaNotPsd {
            link: link.name.clone(),
            eigenvalues: [eig[0], eig[1], eig[2]],
        });
    }
    let origin = pose(&inertial.origin, &format!("{element} inertial"))?;
    let r = origin.rotation.to_rotation_matrix();
    Ok(LinkInertia {
        mass,
        com: origin.translation.vector,
        inertia: r.matrix() * m * r.matrix().transpose(),
    })
}

struct JointSpec {
    name: String,
    kind: JointKind,
    placement: Isometry3<f64>,
    axis: Unit<Vector3<f64>>,
    limits: (f64, f64),
}

fn joint_spec(j: &urdf_rs::Joint) -> Result<JointSpec, ModelError> {
    let element = format!("joint '{}'", j.name);
    let kind = match j.joint_type {
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        ref other => {
            return Err(ModelError::UnsupportedJointType {
                joint: j.name.clone(),
                kind: format!("{other:?}").to_lowercase(),
            })
        }
    };
    // On a fixed joint a <mimic> drives nothing (TALOS's fingers in
    // example-robot-data): left as the joint is, fixed.
    if let (Some(m), false) = (&j.mimic, kind == JointKind::Fixed) {
        return Err(ModelError::MimicUnsupported {
            joint: j.name.clone(),
            leader: m.joint.clone(),
        });
    }
    let placement = pose(&j.origin, &element)?;
    if kind != JointKind::Fixed {
        let l = &j.limit;
        bounded(l.effort, f64::MAX, &element, "limit effort", "0 or more")?;
        bounded(
            l.velocity,
            f64::MAX,
            &element,
            "limit velocity",
            "0 or more",
        )?;
    }
    let axis = finite3(&j.axis.xyz.0, &element, "axis")?;
    let axis = if kind == JointKind::Fixed && axis.norm() == 0.0 {
        Vector3::x_axis()
    } else {
        Unit::try_new(axis, 1e-12).ok_or(ModelError::ZeroAxis {
            joint: j.name.clone(),
        })?
    };
    let (lo, hi) = match j.joint_type {
        urdf_rs::JointType::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
        _ => (j.limit.lower, j.limit.upper),
    };
    if lo.is_nan() || hi.is_nan() {
        return Err(ModelError::NonFinite {
            element,
            field: "limit",
        });
    }
    if kind != JointKind::Fixed && lo > hi {
        return Err(ModelError::LimitsInverted {
            joint: j.name.clone(),
            lower: lo,
            upper: hi,
        });
    }
    Ok(JointSpec {
        name: j.name.clone(),
        kind,
        placement,
        axis,
        limits: (lo, hi),
    })
}

fn build(robot: &urdf_rs::Robot) -> Result<Model, ModelError> {
    if robot.links.is_empty() {
        return Err(ModelError::NoLink);
    }
    let mut index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if index.insert(l.name.as_str(), i).is_some() {
            return Err(ModelError::Duplicate {
                what: "link",
                name: l.name.clone(),
            });
        }
    }
    let inertias = robot
        .links
        .iter()
        .map(link_inertia)
        .collect::<Result<Vec<_>, _>>()?;

    let mut joint_names: HashMap<&str, ()> = HashMap::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut specs = Vec::with_capacity(robot.joints.len());
    for (k, j) in robot.joints.iter().enumerate() {
        if joint_names.insert(j.name.as_str(), ()).is_some() {
            return Err(ModelError::Duplicate {
                what: "joint",
                name: j.name.clone(),
            });
        }
        let p = *index
            .get(j.parent.link.as_str())
            .ok_or_else(|| ModelError::MissingParent {
                joint: j.name.clone(),
                link: j.parent.link.clone(),
            })?;
        let c = *index
            .get(j.child.link.as_str())
            .ok_or_else(|| ModelError::MissingChild {
                joint: j.name.clone(),
                link: j.child.link.clone(),
            })?;
        if let Some(first) = parent_joint[c] {
            return Err(ModelError::SeveralParents {
                link: j.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: j.name.clone(),
            });
        }
        parent_joint[c] = Some(k);
        children[p].push(k);
        specs.push(joint_spec(j)?);
    }

    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint[i].is_none())
        .collect();
    if roots.len() > 1 {
        let names: Vec<&str> = roots
            .iter()
            .map(|&i| robot.links[i].name.as_str())
            .collect();
        return Err(ModelError::SeveralRoots {
            roots: names.join(", "),
        });
    }
    let Some(&root) = roots.first() else {
        return Err(ModelError::Cycle {
            link: robot.links[0].name.clone(),
        });
    };

    // Depth-first order from the root, children in declaration order; q follows it.
    let mut links: Vec<Link> = Vec::with_capacity(robot.links.len());
    let mut stack: Vec<(usize, Option<usize>)> = vec![(root, None)];
    let mut nq = 0;
    let mut limits = Vec::new();
    while let Some((li, parent)) = stack.pop() {
        let inertia = &inertias[li];
        let (joint_name, kind, placement, axis, q_index) = match parent_joint[li] {
            None => (
                String::new(),
                JointKind::Fixed,
                Isometry3::identity(),
                Vector3::x_axis(),
                None,
            ),
            Some(k) => {
                let s = &specs[k];
                let q_index = if s.kind == JointKind::Fixed {
                    None
                } else {
                    nq += 1;
                    limits.push(s.limits);
                    Some(nq - 1)
                };
                (s.name.clone(), s.kind, s.placement, s.axis, q_index)
            }
        };
        let me = links.len();
        links.push(Link {
            name: robot.links[li].name.clone(),
            parent,
            joint_name,
            kind,
            placement,
            axis,
            q_index,
            mass: inertia.mass,
            com: inertia.com,
            inertia: inertia.inertia,
        });
        for &k in children[li].iter().rev() {
            stack.push((index[robot.joints[k].child.link.as_str()], Some(me)));
        }
    }
    if links.len() < robot.links.len() {
        let seen: HashMap<&str, ()> = links.iter().map(|l| (l.name.as_str(), ())).collect();
        let missing = robot
            .links
            .iter()
            .find(|l| !seen.contains_key(l.name.as_str()));
        return Err(ModelError::Cycle {
            link: missing.map(|l| l.name.clone()).unwrap_or_default(),
        });
    }
    let mut model = Model::from_links(robot.name.clone(), links);
    for (j, (lo, hi)) in limits.into_iter().enumerate() {
        model.lower[j] = lo;
        model.upper[j] = hi;
    }
    Ok(model)
}
