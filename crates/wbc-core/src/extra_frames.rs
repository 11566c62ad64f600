//! Frames declared in the configuration (`[[frames.extra]]`) added to a model
//! loaded from a URDF that lacks them: a sole frame on the sole plane, a body
//! frame, a sensor frame. Each is a massless link fixed to its parent.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use crate::config::{ConfigError, ExtraFrame};
use crate::model::{FrameId, JointKind, Link, Model};
use crate::urdf::MAX_LENGTH;

/// How far from 1 a placement's quaternion norm may be: a unit quaternion
/// stored in f32 is about 4e-8 off.
const UNIT_TOLERANCE: f64 = 1e-6;
/// How far a unit quaternion computed in f64 may be (a few ulp): beyond it,
/// the quaternion is normalised.
const ROUNDING: f64 = 1e-12;

impl Model {
    /// Adds a frame fixed to `parent` (a link or a frame) at `placement` in it.
    ///
    /// The model's mass, joints and existing frames are unchanged; the new
    /// frame comes after every other, so parents still precede children.
    /// A name the model has, a parent it lacks, a placement with a
    /// non-finite entry or an origin beyond [`MAX_LENGTH`], or a rotation whose quaternion is more than 1e-6
    /// from unit norm, is refused here, so that no workspace or placement
    /// meets one later; a quaternion off by more than rounding (one from
    /// f32 data) is normalised. The model's structure changes, so a stack
    /// built before is refused by a controller on the model after
    /// (`StepError::StackOfAnotherModel`).
    pub fn add_frame(
        &mut self,
        name: &str,
        parent: FrameId,
        placement: Isometry3<f64>,
    ) -> Result<FrameId, String> {
        if self.by_name.contains_key(name) {
            return Err(format!("the model already has a frame '{name}'"));
        }
        if parent.0 >= self.links.len() {
            return Err(format!(
                "frame '{name}': parent {} is not one of the model's {} frames",
                parent.0,
                self.links.len()
            ));
        }
        let entries = placement.translation.vector.iter();
        if !entries
            .chain(placement.rotation.coords.iter())
            .all(|v| v.is_finite())
        {
            return Err(format!("frame '{name}': its placement is not finite"));
        }
        // As a URDF origin: beyond, the positions and task errors overflow.
        let far = placement
            .translation
            .vector
            .iter()
            .any(|v| v.abs() > MAX_LENGTH);
        if far {
            return Err(format!(
                "frame '{name}': its origin is beyond ±{MAX_LENGTH:e} m, as no URDF origin may be"
            ));
        }
        // A rotation, not a scaling: the forward kinematics composes it as one.
        let norm = placement.rotation.coords.norm();
        if (norm - 1.0).abs() > UNIT_TOLERANCE {
            return Err(format!(
                "frame '{name}': its rotation is not a unit quaternion (norm {norm})"
            ));
        }
        let mut placement = placement;
        if (norm - 1.0).abs() > ROUNDING {
            placement.rotation = UnitQuaternion::new_normalize(*placement.rotation.quaternion());
        }
        let index = self.links.len();
        self.links.push(Link {
            name: name.to_string(),
            parent: Some(parent.0),
            joint_name: String::new(),
            kind: JointKind::Fixed,
            placement,
            axis: Vector3::z_axis(),
            q_index: None,
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        });
        self.local
            .push(crate::model::LocalFrame::of(&self.links[index]));
        // Placed last: its parent is placed before it, whatever its depth.
        self.placement_order.push(index);
        self.by_name.insert(name.to_string(), index);
        self.structure = crate::model::structure_of(&self.links);
        Ok(FrameId(index))
    }

    /// This model with the frames of `[[frames.extra]]` added, in order.
    ///
    /// A frame already in the model, fixed to the same parent at the same
    /// placement, is kept as it is (so that a model can be given its frames
    /// once and still be handed to the controller with the same configuration);
    /// any other name clash, or an unknown parent, is refused naming the entry.
    pub fn with_extra_frames(mut self, frames: &[ExtraFrame]) -> Result<Model, ConfigError> {
        for (i, f) in frames.iter().enumerate() {
            // The configuration's own check, for frames handed over without one.
            if !f.in_range() {
                return Err(ConfigError::Invalid {
                    field: format!("frames.extra[{i}]"),
                    reason: crate::config::EXTRA_FRAME_OUT_OF_RANGE.into(),
                });
            }
            let parent = self
                .frame(&f.parent)
                .map_err(|e| ConfigError::UnknownFrame {
                    field: format!("frames.extra[{i}].parent"),
                    frame: f.parent.clone(),
                    hint: e.hint,
                })?;
            let placement = placement_of(f);
            if let Ok(existing) = self.frame(&f.name) {
                let link = &self.links[existing.0];
                let same = link.kind == JointKind::Fixed
                    && link.parent == Some(parent.0)
                    && link.placement == placement;
                if same {
                    continue;
                }
            }
            self.add_frame(&f.name, parent, placement)
                .map_err(|reason| ConfigError::Invalid {
                    field: format!("frames.extra[{i}].name"),
                    reason,
                })?;
        }
        Ok(self)
    }
}

/// The placement of a declared frame in its parent, as URDF reads `xyz` and `rpy`.
fn placement_of(f: &ExtraFrame) -> Isometry3<f64> {
    let [x, y, z] = f.xyz;
    let [roll, pitch, yaw] = f.rpy;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Data;

    /// A hip and a foot on a knee (shared with the integration tests).
    const URDF: &str = include_str!("../tests/common/leg.urdf");

    fn frame(name: &str, parent: &str, xyz: [f64; 3], rpy: [f64; 3]) -> ExtraFrame {
        ExtraFrame {
            name: name.into(),
            parent: parent.into(),
            xyz,
            rpy,
        }
    }

    #[test]
    fn declared_frames_follow_their_parent() -> Result<(), Box<dyn std::error::Error>> {
        let model = Model::from_urdf_str(URDF)?;
        let mass = model.total_mass();
        let frames = [
            frame("sole", "foot", [0.05, 0.0, -0.04], [0.0, 0.0, 0.0]),
            // On the first one, turned a quarter about z.
            frame(
                "toe",
                "sole",
                [0.1, 0.0, 0.0],
                [0.0, 0.0, std::f64::consts::FRAC_PI_2],
            ),
        ];
        let model = model.with_extra_frames(&frames)?;
        assert_eq!(model.nq(), 1);
        assert_eq!(model.total_mass(), mass);
        let mut data = Data::new(&model);
        // Knee at 0.5 rad about y: the foot's frame turns by it about y.
        let q = [0.5];
        crate::kinematics::forward_kinematics(&model, &mut data, &q)?;
        let at = |name: &str| -> Result<Isometry3<f64>, crate::UnknownFrame> {
            Ok(crate::kinematics::frame_placement(
                &data,
                model.frame(name)?,
                None,
            ))
        };
        let (foot, sole, toe) = (at("foot")?, at("sole")?, at("toe")?);
        assert!((foot.rotation.angle() - 0.5).abs() < 1e-12);
        let p = foot.transform_point(&nalgebra::Point3::new(0.05, 0.0, -0.04));
        assert!((sole.translation.vector - p.coords).norm() < 1e-15);
        let t = sole.transform_point(&nalgebra::Point3::new(0.1, 0.0, 0.0));
        assert!((toe.translation.vector - t.coords).norm() < 1e-15);
        // The toe's x axis is the sole's y axis.
        let x = toe.rotation * Vector3::x();
        assert!((x - sole.rotation * Vector3::y()).norm() < 1e-15);
        // Declaring the same frames again changes nothing.
        let again = model.clone().with_extra_frames(&frames)?;
        assert_eq!(again.nframes(), model.nframes());
        Ok(())
    }

    /// A parent the model lacks and a placement with a NaN or an infinity
    /// are refused, naming the frame, and leave the model as it was; the
    /// last frame, or one just added, is a parent like any other.
    #[test]
    fn a_frame_on_no_parent_or_at_no_placement_is_refused() -> Result<(), Box<dyn std::error::Error>>
    {
        let mut model = Model::from_urdf_str(URDF)?;
        let n = model.nframes();
        for parent in [n, n + 1, 999, usize::MAX] {
            let e = model.add_frame("sole", FrameId(parent), Isometry3::identity());
            let e = e.err().unwrap_or_default();
            let named = e.contains("'sole'") && e.contains(&format!("parent {parent} "));
            assert!(named && e.contains(&format!("{n} frames")), "{e}");
        }
        let nan = Isometry3::translation(0.0, f64::NAN, 0.0);
        let far = Isometry3::translation(f64::INFINITY, 0.0, 0.0);
        let turned = Isometry3::rotation(Vector3::new(0.0, f64::NAN, 0.0));
        let mut unnormalised = Isometry3::identity();
        unnormalised.rotation = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(
            f64::NEG_INFINITY,
            0.0,
            0.0,
            0.0,
        ));
        for placement in [nan, far, turned, unnormalised] {
            let e = model.add_frame("sole", FrameId(1), placement);
            let e = e.err().unwrap_or_default();
            assert!(e.contains("'sole'") && e.contains("not finite"), "{e}");
        }
        // Finite but not a rotation: a quaternion of norm 2, or 0.
        for w in [2.0, 0.0, 1.0 + 2e-6] {
            let mut scaled = Isometry3::identity();
            scaled.rotation =
                UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, 0.0, 0.0, 0.0));
            let e = model.add_frame("sole", FrameId(1), scaled);
            let e = e.err().unwrap_or_default();
            assert!(
                e.contains("'sole'") && e.contains("not a unit quaternion"),
                "{e}"
            );
        }
        assert_eq!(model.nframes(), n);
        assert!(model.frame("sole").is_err());
        let sole = model.add_frame(
            "sole",
            FrameId(n - 1),
            Isometry3::translation(0.05, 0.0, 0.0),
        )?;
        assert_eq!(sole, FrameId(n));
        let toe = model.add_frame("toe", sole, Isometry3::translation(0.1, 0.0, 0.0))?;
        assert_eq!(model.frame_name(toe), Some("toe"));
        // A unit quaternion stored in f32 (4e-8 off): accepted, normalised.
        let turn = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.1);
        let f32_coords = turn.coords.map(|v| f64::from(v as f32)) * (1.0 + 4e-8);
        let mut coarse = Isometry3::identity();
        coarse.rotation = UnitQuaternion::new_unchecked(nalgebra::Quaternion::from(f32_coords));
        let heel = model.add_frame("heel", sole, coarse)?;
        let stored = model.links[heel.0].placement.rotation;
        assert!((stored.coords.norm() - 1.0).abs() < 1e-15);
        assert!(stored.angle_to(&turn) < 1e-6);
        assert_eq!(model.frame_name(FrameId(n + 3)), None);
        assert_eq!(model.joint_link(0), Some(FrameId(1)));
        assert_eq!(model.joint_link(1), None);
        let mut data = Data::new(&model);
        crate::kinematics::forward_kinematics(&model, &mut data, &[0.0])?;
        let at = crate::kinematics::frame_position(&data, toe, None);
        assert!((at - Vector3::new(0.15, 0.0, -0.3)).norm() < 1e-15, "{at}");
        Ok(())
    }

    /// Declared frames whose xyz or rpy is not finite, handed over without
    /// the configuration's check, are refused naming the entry.
    #[test]
    fn a_declared_frame_at_no_placement_is_refused() -> Result<(), Box<dyn std::error::Error>> {
        let model = Model::from_urdf_str(URDF)?;
        for (xyz, rpy) in [
            ([0.0, f64::NAN, 0.0], [0.0; 3]),
            ([0.0; 3], [0.0, 0.0, f64::INFINITY]),
        ] {
            let good = frame("sole", "foot", [0.0; 3], [0.0; 3]);
            let bad = frame("toe", "sole", xyz, rpy);
            let e = model.clone().with_extra_frames(&[good, bad]).err();
            assert!(
                matches!(&e, Some(ConfigError::Invalid { field, reason })
                    if field == "frames.extra[1]" && reason.contains("finite")),
                "{e:?}"
            );
        }
        Ok(())
    }

    #[test]
    fn bad_declarations_name_the_entry() -> Result<(), Box<dyn std::error::Error>> {
        let model = Model::from_urdf_str(URDF)?;
        let e = model
            .clone()
            .with_extra_frames(&[frame("sole", "fot", [0.0; 3], [0.0; 3])])
            .err();
        assert!(
            matches!(&e, Some(ConfigError::UnknownFrame { field, hint, .. })
                if field == "frames.extra[0].parent" && hint.contains("foot")),
            "{e:?}"
        );
        let e = model
            .with_extra_frames(&[frame("hip", "foot", [0.0, 0.0, -0.1], [0.0; 3])])
            .err();
        assert!(
            matches!(&e, Some(ConfigError::Invalid { field, .. }) if field == "frames.extra[0].name"),
            "{e:?}"
        );
        Ok(())
    }
}
