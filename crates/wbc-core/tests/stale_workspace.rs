//! Queries handed a workspace made before `Model::add_frame`, another
//! model's workspace, or a frame id the model lacks: an error naming it,
//! never an out-of-bounds panic.

use nalgebra::{DMatrix, Isometry3, Point3, Vector3};
use wbc_core::com::{com, com_jacobian, com_jacobian_in_root_axes};
use wbc_core::jacobian::{frame_angular_jacobian, frame_jacobian, frame_jacobian_in_root_axes};
use wbc_core::kinematics::{
    check_frames, forward_kinematics, frame_placement, frame_position, frame_transform,
};
use wbc_core::synthetic::{build, Family};
use wbc_core::{Data, FrameId, KinematicsError, Model};

const LEG: &str = include_str!("common/leg.urdf");

const Q: [f64; 1] = [0.4];

/// The value an output holds until a query writes it.
const UNWRITTEN: f64 = 7.0;

/// Every query returning a `Result`, for `frame` seen from `reference`
/// (the CoM's from `reference`): its name and answer. A refused query has
/// left its output as it was.
fn answers(
    model: &Model,
    data: &Data,
    frame: FrameId,
    reference: Option<FrameId>,
) -> Vec<(&'static str, Result<(), KinematicsError>)> {
    type Query<'a> = &'a dyn Fn(&mut DMatrix<f64>) -> Result<(), KinematicsError>;
    let nq = model.nq();
    let queries: [(&str, usize, Query); 7] = [
        ("frame_jacobian", 6, &|out| {
            frame_jacobian(model, data, frame, reference, out)
        }),
        ("frame_angular_jacobian", 3, &|out| {
            frame_angular_jacobian(model, data, frame, reference, out)
        }),
        ("frame_jacobian_in_root_axes", 6, &|out| {
            frame_jacobian_in_root_axes(model, data, frame, reference, false, out)
        }),
        ("frame_jacobian_in_root_axes (angular)", 3, &|out| {
            frame_jacobian_in_root_axes(model, data, frame, reference, true, out)
        }),
        ("com_jacobian", 3, &|out| {
            com_jacobian(model, data, reference, out)
        }),
        ("com_jacobian_in_root_axes", 3, &|out| {
            com_jacobian_in_root_axes(model, data, reference, out)
        }),
        ("check_frames", 0, &|_| {
            check_frames(model, data, std::iter::once(frame).chain(reference))
        }),
    ];
    queries
        .into_iter()
        .map(|(name, rows, query)| {
            let mut out = DMatrix::from_element(rows, nq, UNWRITTEN);
            let answer = query(&mut out);
            if answer.is_err() {
                assert!(
                    out.iter().all(|&v| v == UNWRITTEN),
                    "{name} wrote its output before refusing"
                );
            }
            (name, answer)
        })
        .collect()
}

/// The leg, and the leg with a sole frame 5 cm in front of the foot.
fn leg_and_sole() -> (Model, Model, FrameId) {
    let leg = Model::from_urdf_str(LEG).expect("the leg loads");
    let mut with_sole = leg.clone();
    let foot = with_sole.frame("foot").expect("a foot");
    let placement = Isometry3::translation(0.05, 0.0, -0.04);
    let sole = with_sole
        .add_frame("sole", foot, placement)
        .expect("a frame on the foot");
    (leg, with_sole, sole)
}

/// A workspace made before a frame was added is refused by every query,
/// whichever frames it is asked about (the new one, older ones, none), and
/// by the forward kinematics; one made after answers them all.
#[test]
fn a_workspace_made_before_add_frame_is_refused_by_every_query() {
    let (leg, model, sole) = leg_and_sole();
    let mut stale = Data::new(&leg);
    forward_kinematics(&leg, &mut stale, &Q).expect("the leg's own workspace");
    let (hip, foot) = (FrameId(0), model.frame("foot").expect("a foot"));
    let stale_error = KinematicsError::WorkspaceOfAnotherModel {
        expected: leg.nframes() + 1,
        got: leg.nframes(),
    };
    let cases = [
        (sole, None),
        (foot, Some(sole)),
        (sole, Some(hip)),
        (foot, None),
        (hip, Some(foot)),
    ];
    for (frame, reference) in cases {
        for (name, answer) in answers(&model, &stale, frame, reference) {
            assert_eq!(
                answer,
                Err(stale_error.clone()),
                "{name} {frame:?} {reference:?}"
            );
        }
    }
    assert_eq!(check_frames(&model, &stale, []), Err(stale_error.clone()));
    let fk = forward_kinematics(&model, &mut stale, &Q);
    assert_eq!(fk, Err(stale_error));

    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &Q).expect("the model's own workspace");
    for (frame, reference) in cases {
        for (name, answer) in answers(&model, &data, frame, reference) {
            assert_eq!(answer, Ok(()), "{name} {frame:?} {reference:?}");
        }
    }
    // The sole is where it was put on the foot.
    let at_foot = frame_placement(&data, foot, None);
    let want = at_foot.transform_point(&Point3::new(0.05, 0.0, -0.04));
    let got = frame_position(&data, sole, None);
    assert!((got - want.coords).norm() < 1e-15, "{got} against {want}");
}

/// A frame id beyond the model's frames, as the frame or as the reference,
/// is refused by every query, naming the id and the model's frame count.
#[test]
fn a_frame_the_model_lacks_is_refused_by_every_query() {
    let model = Model::from_urdf_str(LEG).expect("the leg loads");
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &Q).expect("the model's own workspace");
    let frames = model.nframes();
    for bad in [frames, frames + 1, 999, usize::MAX] {
        let error = Err(KinematicsError::FrameOutOfRange { frame: bad, frames });
        for (name, answer) in answers(&model, &data, FrameId(0), Some(FrameId(bad))) {
            assert_eq!(answer, error, "{name}, reference {bad}");
        }
        for (name, answer) in answers(&model, &data, FrameId(bad), Some(FrameId(1))) {
            // The CoM's queries read no frame but the reference.
            if !name.starts_with("com") {
                assert_eq!(answer, error, "{name}, frame {bad}");
            }
        }
        let message = check_frames(&model, &data, [FrameId(bad)]).map_err(|e| e.to_string());
        assert_eq!(
            message,
            Err(format!("frame {bad} is not one of the model's 2 frames"))
        );
    }
}

/// Another model's workspace, larger or smaller, is refused by every query
/// even when the frames asked about are in both.
#[test]
fn a_workspace_of_another_model_is_refused_by_every_query() {
    let model = Model::from_urdf_str(LEG).expect("the leg loads");
    let chain = build(Family::Chain, 6).expect("a valid size").urdf;
    let others = [
        Model::from_urdf_str(r#"<robot name="one"><link name="base"/></robot>"#),
        Model::from_urdf_str(&chain),
    ];
    for other in others {
        let other = other.expect("the other model loads");
        assert_ne!(other.nframes(), model.nframes());
        let mut data = Data::new(&other);
        forward_kinematics(&other, &mut data, &vec![0.1; other.nq()]).expect("its own");
        let error = Err(KinematicsError::WorkspaceOfAnotherModel {
            expected: model.nframes(),
            got: other.nframes(),
        });
        for (frame, reference) in [(FrameId(0), None), (FrameId(1), Some(FrameId(0)))] {
            for (name, answer) in answers(&model, &data, frame, reference) {
                assert_eq!(answer, error, "{name}, {}'s workspace", other.name);
            }
        }
    }
}

/// Wherever `check_frames` accepts a workspace and frames, the queries that
/// do not check them answer, and agree with one another.
#[test]
fn the_plain_queries_answer_what_check_frames_accepts() {
    let (_, model, _) = leg_and_sole();
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &Q).expect("the model's own workspace");
    let frames = (0..model.nframes()).map(FrameId);
    for frame in frames.clone() {
        for reference in frames.clone().map(Some).chain([None]) {
            let both = std::iter::once(frame).chain(reference);
            assert_eq!(check_frames(&model, &data, both), Ok(()));
            let transform = frame_transform(&data, frame, reference);
            let placement = frame_placement(&data, frame, reference);
            let position = frame_position(&data, frame, reference);
            let gap = (placement.translation.vector - transform.translation.vector).norm();
            assert!(gap < 1e-15, "{frame:?} in {reference:?}");
            assert!((position - transform.translation.vector).norm() < 1e-15);
            let c: Vector3<f64> = com(&data, reference);
            assert!(c.iter().all(|v| v.is_finite()));
        }
    }
}
