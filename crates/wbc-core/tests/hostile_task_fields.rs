//! Random edits of the built-in tasks' public fields through `task_mut`,
//! between random steps: each step gives an error naming the problem, or a
//! finite command inside the limits; never a panic.

mod common;

use common::{hostile_f64, inside_limits as inside};

use nalgebra::{Isometry3, Vector3};
use proptest::prelude::*;
use wbc_core::task::{ComTask, FrameTask, FrameTaskKind, JointLimitsTask, PostureTask};
use wbc_core::Controller;

/// One edit of a task's fields.
#[derive(Debug, Clone)]
enum Edit {
    PostureJoints(Vec<usize>),
    PostureTargets(Vec<f64>),
    ComfortLength(usize),
    Comfort(usize, f64),
    ComTarget(Option<[f64; 3]>),
    FrameKind(u8),
    FrameTarget([f64; 3]),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        prop::collection::vec(0usize..40, 0..9).prop_map(Edit::PostureJoints),
        prop::collection::vec(hostile_f64(), 0..9).prop_map(Edit::PostureTargets),
        (0usize..60).prop_map(Edit::ComfortLength),
        (0usize..30, hostile_f64()).prop_map(|(i, v)| Edit::Comfort(i, v)),
        prop::option::of(prop::array::uniform3(hostile_f64())).prop_map(Edit::ComTarget),
        (0u8..3).prop_map(Edit::FrameKind),
        prop::array::uniform3(hostile_f64()).prop_map(Edit::FrameTarget),
    ]
}

proptest! {
    #![proptest_config(common::proptest_config(256, 29))]

    #[test]
    fn edited_task_fields_give_an_error_or_a_command_inside_the_limits(
        edits in prop::collection::vec((edit(), 1usize..4), 1..8),
    ) {
        let (model, cfg) = common::hoap3();
        let nq = model.nq();
        let mut q = common::rest(&model);
        let mut c = Controller::new(model.clone(), cfg).expect("controller");
        let posture = PostureTask::new(vec![4], vec![0.5]).expect("one joint");
        let p = c.insert_task(1, "hold", posture, 0.3).expect("posture");
        let com = c.insert_task(2, "fixed_com", ComTask::default(), 0.3).expect("com");
        let hand = c.model().frame("L_HAND").expect("hand");
        let target = Isometry3::translation(0.1, 0.1, 0.3);
        let frame = FrameTask::new(hand, FrameTaskKind::Position, target, nq);
        let f = c.insert_task(3, "hand", frame, 0.3).expect("hand");
        let name = c.stack().task_names().last().expect("a task").to_string();
        let limits = c.stack().handle::<JointLimitsTask>(&name).expect("joint limits");
        let mut k = 0;
        for (e, steps) in edits {
            match e {
                Edit::PostureJoints(j) => c.task_mut(p).expect("posture").joints = j,
                Edit::PostureTargets(t) => c.task_mut(p).expect("posture").target = t,
                Edit::ComfortLength(n) => {
                    c.task_mut(limits).expect("limits").comfort.resize(n, 0.0)
                }
                Edit::Comfort(i, v) => {
                    let comfort = &mut c.task_mut(limits).expect("limits").comfort;
                    if let Some(x) = comfort.get_mut(i) {
                        *x = v;
                    }
                }
                Edit::ComTarget(t) => {
                    c.task_mut(com).expect("com").target = t.map(Vector3::from)
                }
                Edit::FrameKind(kind) => {
                    let kinds = [FrameTaskKind::Pose, FrameTaskKind::Position, FrameTaskKind::Orientation];
                    c.task_mut(f).expect("hand").kind = kinds[usize::from(kind)];
                }
                Edit::FrameTarget(t) => {
                    c.task_mut(f).expect("hand").target = Isometry3::translation(t[0], t[1], t[2])
                }
            }
            for _ in 0..steps {
                let held = c.command().to_vec();
                match c.step(&q, &[10.8; 8], k as f64 * 1e-3) {
                    Ok(cmd) => {
                        prop_assert!(inside(&model, cmd), "{cmd:?}");
                        q = cmd.to_vec();
                    }
                    Err(e) => {
                        prop_assert!(!e.to_string().is_empty());
                        prop_assert_eq!(c.command(), held.as_slice());
                    }
                }
                k += 1;
            }
        }
    }
}
