//! No heap allocation after construction: counted by a global allocator.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use nalgebra::DMatrix;
use wbc_core::com::{com, com_jacobian};
use wbc_core::jacobian::frame_jacobian;
use wbc_core::kinematics::{forward_kinematics, frame_placement};
use wbc_core::reference::WalkParams;
use wbc_core::{Controller, ControllerConfig, Data, Model, ReferenceRequest};

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    // Per thread, so that tests running side by side do not see each other's.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    if COUNTING.with(|c| c.get()) {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by this thread while `f` runs.
fn count<F: FnOnce()>(f: F) -> u64 {
    let before = ALLOCATIONS.with(|a| a.get());
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(|a| a.get()) - before
}

#[test]
fn the_counter_sees_an_allocation() {
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 64]))) >= 1);
}

#[test]
fn kinematics_allocates_nothing_over_10k_calls() {
    let model = Model::from_urdf_file(common::hoap3_path()).unwrap();
    let mut data = Data::new(&model);
    let mut j6 = DMatrix::zeros(6, model.nq());
    let mut j3 = DMatrix::zeros(3, model.nq());
    let rf = model.frame("R_FOOT").unwrap();
    let lf = model.frame("L_FOOT").unwrap();
    let body = model.frame("WAIST").unwrap();
    let mut r = common::rng(1);
    let qs: Vec<Vec<f64>> = (0..16)
        .map(|_| common::random_q(&mut r, model.nq()))
        .collect();
    let mut acc = 0.0;
    let n = count(|| {
        for k in 0..10_000 {
            forward_kinematics(&model, &mut data, &qs[k % 16]).unwrap();
            frame_jacobian(&model, &data, lf, None, &mut j6).unwrap();
            frame_jacobian(&model, &data, lf, Some(rf), &mut j6).unwrap();
            frame_jacobian(&model, &data, body, Some(rf), &mut j6).unwrap();
            com_jacobian(&model, &data, None, &mut j3).unwrap();
            com_jacobian(&model, &data, Some(rf), &mut j3).unwrap();
            acc += frame_placement(&data, lf, Some(rf)).translation.x
                + com(&data, Some(rf)).z
                + j6[(0, 0)]
                + j3[(0, 0)];
        }
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0, "{n} allocations");
}

#[test]
fn the_controller_allocates_nothing_over_100k_walking_steps() {
    let model = Model::from_urdf_file(common::hoap3_path()).unwrap();
    let cfg =
        ControllerConfig::from_toml_file(common::hoap3_path().with_extension("toml")).unwrap();
    assert!(cfg.stabilizer.enabled);
    let mut ctrl = Controller::new(model.clone(), cfg).unwrap();
    let mut q = vec![0.0; model.nq()];
    for (name, v) in [
        ("R_LFE_R_KN_joint", 0.35),
        ("L_LFE_L_KN_joint", 0.35),
        ("R_KN_R_AFE_joint", -0.17),
        ("L_KN_L_AFE_joint", -0.17),
        ("R_LAA_R_LFE_joint", -0.17),
        ("L_LAA_L_LFE_joint", -0.17),
    ] {
        q[model.joint_index(name).unwrap()] = v;
    }
    // Uneven forces that move with the step, so the stabilizer works all the time.
    let forces = |k: usize| {
        let s = (k as f64 * 0.003).sin();
        [
            12.0 + 8.0 * s,
            10.0,
            11.0,
            9.0 - 5.0 * s,
            10.0,
            12.0 - 6.0 * s,
            9.0,
            11.0 + 4.0 * s,
        ]
    };
    ctrl.step(&q, &forces(0), 0.0).unwrap();
    ctrl.set_reference(ReferenceRequest::Walk {
        params: WalkParams::default(),
        from_stance: true,
    })
    .unwrap();
    let mut cmd = vec![0.0; model.nq()];
    let n = count(|| {
        for k in 1..=100_000 {
            let c = ctrl.step(&q, &forces(k), k as f64 * 1e-3).unwrap();
            cmd.copy_from_slice(c);
            q.copy_from_slice(&cmd);
        }
    });
    assert!(ctrl.telemetry().stabilizer_fade > 0.99);
    assert!(ctrl.telemetry().stabilizer_u.iter().any(|u| *u != 0.0));
    assert_eq!(n, 0, "{n} allocations");
}

#[test]
fn each_hierarchy_level_allocates_nothing() {
    let mut h = wbc_core::hierarchy::Hierarchy::new(26, 0.01, 1e-10);
    let j = DMatrix::from_fn(6, 26, |r, c| ((r * 7 + c * 3) % 11) as f64 * 0.1);
    let e = [0.1; 26];
    assert_eq!(count(|| h.reset(&[true; 26])), 0);
    for m in [6, 3, 1] {
        assert_eq!(
            count(|| assert!(!h.push(j.rows(0, m), &e[..m]).skipped)),
            0,
            "{m} rows"
        );
    }
    assert_eq!(count(|| h.push_joint_space(&e)), 0);
}

#[test]
fn the_kinematics_of_100_joint_chains_trees_and_humanoids_allocate_nothing() {
    use wbc_core::synthetic::{build, Family};
    for family in [Family::Chain, Family::Tree, Family::Humanoid] {
        let m = build(family, 100).unwrap();
        let model = Model::from_urdf_str(&m.urdf).unwrap();
        assert_eq!(model.nq(), 100);
        let mut data = Data::new(&model);
        let mut j6 = DMatrix::zeros(6, model.nq());
        let mut j3 = DMatrix::zeros(3, model.nq());
        let lf = model.frame(&m.left_foot).unwrap();
        let rf = model.frame(&m.right_foot).unwrap();
        let body = model.frame(&m.body).unwrap();
        let mut r = common::rng(2);
        let qs: Vec<Vec<f64>> = (0..16)
            .map(|_| common::random_q(&mut r, model.nq()))
            .collect();
        let mut acc = 0.0;
        let n = count(|| {
            for k in 0..2_000 {
                forward_kinematics(&model, &mut data, &qs[k % 16]).unwrap();
                frame_jacobian(&model, &data, lf, None, &mut j6).unwrap();
                frame_jacobian(&model, &data, rf, None, &mut j6).unwrap();
                frame_jacobian(&model, &data, body, Some(rf), &mut j6).unwrap();
                com_jacobian(&model, &data, Some(rf), &mut j3).unwrap();
                acc += frame_placement(&data, lf, Some(rf)).translation.x + j6[(0, 0)] + j3[(0, 0)];
            }
        });
        assert!(acc.is_finite(), "{}", m.name);
        assert_eq!(n, 0, "{}: {n} allocations", m.name);
    }
}

#[test]
fn a_100_joint_humanoid_walks_without_allocating() {
    use wbc_core::synthetic::{build, humanoid_config, humanoid_posture, Family};
    let m = build(Family::Humanoid, 100).unwrap();
    let model = Model::from_urdf_str(&m.urdf).unwrap();
    let mut ctrl = Controller::new(model.clone(), humanoid_config().unwrap()).unwrap();
    let mut q = humanoid_posture(&model);
    let q0 = q.clone();
    let weight = model.total_mass() * 9.81 / 8.0;
    let forces = |k: usize| {
        let s = (k as f64 * 0.003).sin();
        let w = weight;
        [
            w * (1.0 + 0.3 * s),
            w,
            w * (1.0 - 0.2 * s),
            w,
            w * (1.0 - 0.3 * s),
            w,
            w * (1.0 + 0.2 * s),
            w,
        ]
    };
    ctrl.step(&q, &forces(0), 0.0).unwrap();
    ctrl.set_reference(ReferenceRequest::Walk {
        params: WalkParams::default(),
        from_stance: true,
    })
    .unwrap();
    let mut cmd = vec![0.0; model.nq()];
    let mut lifted = 0.0f64;
    // The 2 s start ramp, then the first steps of the walk.
    let n = count(|| {
        for k in 1..=6_000 {
            let c = ctrl.step(&q, &forces(k), k as f64 * 1e-3).unwrap();
            cmd.copy_from_slice(c);
            q.copy_from_slice(&cmd);
            lifted = lifted.max(ctrl.telemetry().left_foot[2].abs());
        }
    });
    assert_eq!(n, 0, "{n} allocations");
    assert!(ctrl.telemetry().stabilizer_fade > 0.99);
    assert!(ctrl.telemetry().stabilizer_u.iter().any(|u| *u != 0.0));
    assert!(ctrl.telemetry().resolutions >= 1);
    // It walked: one foot rose above the other, and the legs moved.
    assert!(lifted > 0.005, "the feet parted by {lifted} m at most");
    let moved = q
        .iter()
        .zip(&q0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved > 0.01, "{moved}");
}

/// The very first step too, and the first after a stack change: what the
/// step keeps of the stack (the links it places, the frames they were
/// marked for) is sized when the controller is made.
#[test]
fn the_first_steps_allocate_nothing() {
    use wbc_core::task::{FrameTask, FrameTaskKind};
    let (model, cfg) = common::hoap3();
    let q = common::rest(&model);
    let mut ctrl = Controller::new(model.clone(), cfg).unwrap();
    let first = count(|| {
        ctrl.step(&q, &[10.0; 8], 0.0).unwrap();
    });
    assert_eq!(first, 0, "{first} allocations in the first step");
    let frame = FrameTask::new(
        model.frame("R_HAND").unwrap(),
        FrameTaskKind::Position,
        nalgebra::Isometry3::identity(),
        model.nq(),
    );
    let h = ctrl.insert_task(3, "hand", frame, 0.05).unwrap();
    let n = count(|| {
        ctrl.step(&q, &[10.0; 8], 1e-3).unwrap();
        ctrl.task_mut(h).unwrap().frame = model.frame("L_HAND").unwrap();
        ctrl.step(&q, &[10.0; 8], 2e-3).unwrap();
    });
    assert_eq!(n, 0, "{n} allocations after the stack changed");
}

#[test]
fn a_controller_with_inserted_tasks_allocates_nothing() {
    use wbc_core::task::{FrameTask, FrameTaskKind, PostureTask};
    let (model, cfg) = common::hoap3();
    let q0 = common::rest(&model);
    let mut ctrl = Controller::new(model.clone(), cfg).unwrap();
    let hand = model.frame("R_HAND").unwrap();
    let frame = FrameTask::new(
        hand,
        FrameTaskKind::Position,
        nalgebra::Isometry3::identity(),
        model.nq(),
    );
    let h = ctrl.insert_task(3, "hand", frame, 0.05).unwrap();
    let arm = PostureTask::new(vec![0, 1], vec![q0[0], q0[1]]).unwrap();
    ctrl.stack_mut().insert(1, "arm", arm, 0.02, 2.0).unwrap();
    let mut q = q0.clone();
    ctrl.step(&q, &[10.0; 8], 0.0).unwrap();
    let n = count(|| {
        for k in 1..=10_000 {
            if let Some(t) = ctrl.task_mut(h) {
                t.target.translation.x = 0.01 * (k as f64 * 1e-3).sin();
            }
            let c = ctrl.step(&q, &[10.0; 8], k as f64 * 1e-3).unwrap();
            q.copy_from_slice(c);
        }
    });
    assert_eq!(ctrl.telemetry().stack_len, 6);
    assert_eq!(n, 0, "{n} allocations");
}

#[test]
fn the_closed_loop_on_the_reduced_plant_allocates_nothing() {
    use wbc_core::plant::{GroundTilt, Noise, Plant, PlantDisturbances, ReducedPlant};
    let (model, cfg) = common::hoap3();
    let model = std::sync::Arc::new(model);
    let cfg = ReducedPlant::served(&cfg);
    let robot = wbc_core::RobotDescription::from_toml_file(
        common::hoap3_path().with_extension("robot.toml"),
    )
    .unwrap();
    let start = wbc_core::robot::configuration(&model, &robot.start(&cfg)).unwrap();
    let q0 = wbc_core::plant::settled_posture(&model, &cfg, &start, wbc_core::plant::SETTLE_STEPS)
        .unwrap();
    // Every disturbance on: payload, noise, a slowly tilting ground.
    let disturbances = PlantDisturbances {
        payload: Some((0.5, Some("R_HAND".into()), [0.0; 3])),
        noise: Some((Noise::new(3), 0.2)),
        tilt: GroundTilt {
            deg: [1.0, 0.5],
            start: 0.5,
            ramp: 5.0,
        },
        ..PlantDisturbances::default()
    };
    let mut plant = ReducedPlant::new(&model, &cfg, disturbances, &q0).unwrap();
    let mut ctrl = Controller::new(model.clone(), cfg).unwrap();
    ctrl.set_reference(ReferenceRequest::Walk {
        params: WalkParams::default(),
        from_stance: true,
    })
    .unwrap();
    let n = count(|| {
        for _ in 0..10_000 {
            let cmd = ctrl
                .step(plant.measured_q(), plant.forces(), plant.time())
                .unwrap();
            plant.apply(cmd).unwrap();
            plant.advance().unwrap();
            assert!(plant.fall().is_none());
        }
    });
    assert!((plant.time() - 10.0).abs() < 1e-9);
    assert_eq!(n, 0, "{n} allocations");
}

/// Reads the frames it lists, as many as they are; asks for no motion.
#[derive(Debug)]
struct ManyFrames {
    frames: Vec<wbc_core::FrameId>,
}

impl wbc_core::task::Task for ManyFrames {
    fn dim(&self) -> usize {
        1
    }
    fn frames(&self) -> Option<&[wbc_core::FrameId]> {
        Some(&self.frames)
    }
    fn compute(
        &mut self,
        _ctx: &wbc_core::task::TaskContext,
        error: &mut [f64],
        jacobian: &mut nalgebra::DMatrixViewMut<f64>,
    ) {
        error.fill(0.0);
        jacobian.fill(0.0);
    }
}

#[test]
fn a_task_reading_more_frames_than_the_model_has_links_allocates_nothing() {
    let (model, cfg) = common::hoap3();
    let q = common::rest(&model);
    let mut ctrl = Controller::new(model.clone(), cfg).unwrap();
    // Three times the model's frames, each one read thrice over.
    let hand = model.frame("R_HAND").unwrap();
    let many = ManyFrames {
        frames: vec![hand; 3 * model.nframes()],
    };
    let h = ctrl.insert_task(3, "many", many, 0.05).unwrap();
    let n = count(|| {
        for k in 0..5 {
            ctrl.step(&q, &[10.0; 8], k as f64 * 1e-3).unwrap();
            let _ = ctrl.task_mut(h).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in 5 steps after the change");
}
