//! A task's public fields changed through `task_mut` into a shape the stack
//! cannot hold: the step is refused naming the task or its level, not a panic
//! out of bounds; the shape restored, steps resume.

mod common;

use nalgebra::Isometry3;
use wbc_core::task::{FrameTask, FrameTaskKind, JointLimitsTask, PostureTask};
use wbc_core::{Controller, StepError};

use common::{stepped_hoap3 as controller, STANDING_FORCES as FORCES};

/// The step's refusal, the command held.
fn refused(c: &mut Controller, q: &[f64]) -> String {
    let held = c.command().to_vec();
    let e = c.step(q, &FORCES, 1e-3).expect_err("refused");
    assert!(matches!(e, StepError::InvalidStack { .. }), "{e}");
    assert_eq!(c.command(), held.as_slice());
    e.to_string()
}

#[test]
fn a_posture_changed_out_of_shape_is_refused_naming_it() {
    let (mut c, q) = controller();
    let nq = c.model().nq();
    let posture = PostureTask::new(vec![0], vec![0.0]).expect("one joint");
    let h = c.insert_task(0, "hold", posture, 0.5).expect("inserted");
    c.task_mut(h).expect("task").joints[0] = nq + 5;
    let e = refused(&mut c, &q);
    assert!(e.contains("task 'hold'") && e.contains("beyond"), "{e}");
    let t = c.task_mut(h).expect("task");
    t.joints = (0..10).collect();
    t.target = vec![0.0; 10];
    let e = refused(&mut c, &q);
    assert!(e.contains("'hold'") && e.contains("1 to 6 rows"), "{e}");
    c.task_mut(h).expect("task").target.pop();
    let e = refused(&mut c, &q);
    assert!(e.contains("10 joints but 9 targets"), "{e}");
    let t = c.task_mut(h).expect("task");
    t.joints = vec![0];
    t.target = vec![0.0];
    c.step(&q, &FORCES, 2e-3).expect("restored");
}

#[test]
fn a_comfort_posture_of_another_length_is_refused() {
    let (mut c, q) = controller();
    let name = c.stack().task_names().last().expect("a task").to_string();
    let h = c
        .stack()
        .handle::<JointLimitsTask>(&name)
        .expect("joint limits");
    let comfort = c.stack().task(h).expect("task").comfort.clone();
    for len in [comfort.len() + 50, comfort.len() - 1] {
        c.task_mut(h).expect("task").comfort.resize(len, 0.0);
        let e = refused(&mut c, &q);
        assert!(e.contains("joint-space task has"), "{e}");
    }
    c.task_mut(h).expect("task").comfort = comfort;
    c.step(&q, &FORCES, 2e-3).expect("restored");
}

#[test]
fn a_frame_task_made_for_another_model_is_refused_when_inserted() {
    let (mut c, _) = controller();
    let hand = c.model().frame("L_HAND").expect("hand");
    let task = FrameTask::new(hand, FrameTaskKind::Position, Isometry3::identity(), 3);
    let e = c.insert_task(0, "hand", task, 0.5).expect_err("refused");
    assert!(e.to_string().contains("made for 3 joints"), "{e}");
    let posture = PostureTask::new(vec![999], vec![0.0]).expect("one joint");
    let e = c.insert_task(0, "far", posture, 0.5).expect_err("refused");
    assert!(e.to_string().contains("joint index 999"), "{e}");
}

#[test]
fn a_posture_target_that_is_not_finite_is_refused_on_any_joint() {
    let (mut c, q) = controller();
    // The neck's pan is not among HOAP-3's controlled joints: no step reads it.
    let pan = c
        .model()
        .joint_index("CHEST_H_PAN_joint")
        .expect("neck pan");
    let knee = c.model().joint_index("R_LFE_R_KN_joint").expect("knee");
    let posture = PostureTask::new(vec![knee, pan], vec![q[knee], q[pan]]).expect("two joints");
    let h = c.insert_task(0, "hold", posture, 0.5).expect("inserted");
    c.step(&q, &FORCES, 1e-3).expect("finite targets");
    for bad in [f64::NAN, f64::INFINITY] {
        c.task_mut(h).expect("task").target[1] = bad;
        let e = refused(&mut c, &q);
        assert!(
            e.contains("task 'hold'")
                && e.contains(&format!("target[1] (joint index {pan}) is {bad}")),
            "{e}"
        );
    }
    c.task_mut(h).expect("task").target[1] = q[pan];
    c.step(&q, &FORCES, 2e-3).expect("restored");
}
