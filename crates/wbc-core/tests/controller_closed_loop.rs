//! The controller on a kinematic plant (q <- q_cmd): convergence, limits, bounds.
mod common;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use wbc_core::reference::{AnyReference, StanceReference, WalkParams};
use wbc_core::{Controller, Model, ReferenceRequest, StepError};

use common::{hoap3, rest};

/// Even weight on the 8 FSRs: both feet in contact, ZMP at the FSR centres.
const FORCES: [f64; 8] = [10.8; 8];

fn within_limits(model: &Model, q: &[f64]) -> bool {
    q.iter()
        .zip(model.lower_limits().iter().zip(model.upper_limits()))
        .all(|(x, (l, u))| *x >= *l && *x <= *u)
}

#[test]
fn the_four_tasks_converge_from_the_rest_posture() {
    let (model, mut cfg) = hoap3();
    cfg.stabilizer.enabled = false;
    let mut q = rest(&model);
    let mut ctrl = Controller::new(model.clone(), cfg).unwrap();
    ctrl.step(&q, &FORCES, 0.0).unwrap();
    // A stance away from where the robot stands: feet wider and turned, CoM forward and lower.
    let mut target = *ctrl.stance().unwrap();
    target.left_in_right *= Isometry3::from_parts(
        Translation3::new(0.01, 0.01, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, -0.1),
    );
    target.com += Vector3::new(0.01, 0.0, -0.015);
    target.body = UnitQuaternion::from_euler_angles(0.0, 0.03, 0.0) * target.body;
    ctrl.set_reference(ReferenceRequest::Custom(AnyReference::Stance(
        StanceReference::from_sample(target),
    )))
    .unwrap();
    let mut last_move = f64::INFINITY;
    // 4 s: the waist's comfort (mid-range) is reached through the null space
    // of the three tasks, its slowest mode.
    for k in 0..4000 {
        let cmd = ctrl.step(&q, &FORCES, k as f64 * 1e-3).unwrap().to_vec();
        assert!(within_limits(&model, &cmd), "step {k} leaves the limits");
        last_move = cmd
            .iter()
            .zip(&q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        q = cmd;
    }
    let t = ctrl.telemetry();
    let n = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(
        n(&t.relative_feet_pose_error) < 1e-4,
        "{:?}",
        t.relative_feet_pose_error
    );
    assert!(n(&t.com_error) < 1e-4, "{:?}", t.com_error);
    assert!(
        n(&t.body_orientation_error) < 1e-4,
        "{:?}",
        t.body_orientation_error
    );
    // The joint-space level has settled too: nothing moves any more.
    assert!(last_move < 1e-6, "still moving by {last_move}");
    assert!((t.com[0] - target.com.x).abs() < 1e-4);
}

/// The walking pattern keeps the feet parallel: the rest posture with the hip
/// yaw and roll and the ankle roll at zero.
fn walk_start(model: &Model) -> Vec<f64> {
    let mut q = rest(model);
    for n in [
        "WAIST_R_LR_joint",
        "R_LR_R_LAA_joint",
        "R_AFE_R_AAA_joint",
        "WAIST_L_LR_joint",
        "L_LR_L_LAA_joint",
        "L_AFE_L_AAA_joint",
    ] {
        q[model.joint_index(n).unwrap()] = 0.0;
    }
    q
}

/// Worst CoM and relative-feet position errors over one walking cycle after
/// the start ramp, on the kinematic plant.
fn walking_lag(feedforward: bool) -> (f64, f64) {
    let (model, mut cfg) = hoap3();
    cfg.stabilizer.enabled = false;
    cfg.solver.feedforward = feedforward;
    let mut q = walk_start(&model);
    let mut ctrl = Controller::new(model, cfg).unwrap();
    let walk = WalkParams::default();
    let (from, to) = (walk.start_ramp, walk.start_ramp + 2.0 * walk.period);
    ctrl.set_reference(ReferenceRequest::Walk {
        params: walk,
        from_stance: true,
    })
    .unwrap();
    let inf = |e: &[f64]| e.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let (mut com, mut rfp) = (0.0f64, 0.0f64);
    for k in 0..(to / 1e-3) as usize {
        let t = k as f64 * 1e-3;
        q = ctrl.step(&q, &FORCES, t).unwrap().to_vec();
        if t >= from {
            let tel = ctrl.telemetry();
            com = com.max(inf(&tel.com_error));
            rfp = rfp.max(inf(&tel.relative_feet_pose_error[..3]));
        }
    }
    (com, rfp)
}

#[test]
fn feedforward_removes_the_tracking_lag_of_a_walk() {
    let (com_ff, rfp_ff) = walking_lag(true);
    let (com_lag, rfp_lag) = walking_lag(false);
    println!("worst CoM error {com_ff:.2e} (without feedforward {com_lag:.2e}), feet {rfp_ff:.2e} ({rfp_lag:.2e})");
    // Without it, a first-order tracker of gain k lags a motion of speed v by v / k.
    assert!(com_lag > 5e-3, "CoM lag {com_lag}");
    assert!(
        com_ff < 1e-3 && com_ff < com_lag / 10.0,
        "CoM {com_ff} vs {com_lag}"
    );
    assert!(
        rfp_ff < 1e-3 && rfp_ff < rfp_lag / 3.0,
        "feet {rfp_ff} vs {rfp_lag}"
    );
}

#[test]
fn ten_walking_cycles_stay_inside_the_limits() {
    let (model, mut cfg) = hoap3();
    cfg.stabilizer.enabled = false;
    let mut q = walk_start(&model);
    let mut ctrl = Controller::new(model.clone(), cfg).unwrap();
    let walk = WalkParams::default();
    let cycles = 10.0 * walk.period + walk.start_ramp;
    ctrl.set_reference(ReferenceRequest::Walk {
        params: walk,
        from_stance: true,
    })
    .unwrap();
    let steps = (cycles / 1e-3) as usize;
    let mut worst_rfp: f64 = 0.0;
    for k in 0..steps {
        let cmd = ctrl.step(&q, &FORCES, k as f64 * 1e-3).unwrap().to_vec();
        assert!(within_limits(&model, &cmd), "step {k} leaves the limits");
        q = cmd;
        if k > 1000 {
            let e = ctrl.telemetry().relative_feet_pose_error;
            worst_rfp = worst_rfp.max(e[..3].iter().map(|x| x.abs()).fold(0.0, f64::max));
        }
    }
    // The feet follow the pattern closely (the feedforward leaves no lag).
    assert!(worst_rfp < 1e-3, "relative feet error up to {worst_rfp}");
}

#[test]
fn an_unreachable_reference_gives_bounded_commands() {
    let (model, cfg) = hoap3();
    let bound = cfg.solver.max_joint_velocity * cfg.dt + 1e-12;
    let mut q = rest(&model);
    let mut ctrl = Controller::new(model.clone(), cfg).unwrap();
    ctrl.step(&q, &FORCES, 0.0).unwrap();
    // CoM 0.2 m above where the legs can reach: straight-knee singularity.
    let mut target = *ctrl.stance().unwrap();
    target.com.z += 0.2;
    ctrl.set_reference(ReferenceRequest::Custom(AnyReference::Stance(
        StanceReference::from_sample(target),
    )))
    .unwrap();
    for k in 0..3000 {
        let cmd = ctrl.step(&q, &FORCES, k as f64 * 1e-3).unwrap().to_vec();
        assert!(cmd.iter().all(|x| x.is_finite()));
        let jump = cmd
            .iter()
            .zip(&q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(jump <= bound, "step {k}: jump {jump} above {bound}");
        assert!(within_limits(&model, &cmd));
        q = cmd;
    }
    // Best effort: the legs stretched to the singularity, as far as the knee limit allows.
    for n in ["R_LFE_R_KN_joint", "L_LFE_L_KN_joint"] {
        let knee = q[model.joint_index(n).unwrap()];
        assert!(knee < 0.15, "{n} at {knee}");
    }
}

#[test]
fn bad_inputs_are_refused_and_the_last_command_held() {
    let (model, cfg) = hoap3();
    let q = rest(&model);
    let mut ctrl = Controller::new(model.clone(), cfg).unwrap();
    let held = ctrl.step(&q, &FORCES, 0.0).unwrap().to_vec();
    let mut bad_q = q.clone();
    bad_q[3] = f64::NAN;
    assert!(matches!(
        ctrl.step(&bad_q, &FORCES, 0.001),
        Err(StepError::NonFiniteJoint { index: 3, .. })
    ));
    bad_q[3] = f64::INFINITY;
    assert!(matches!(
        ctrl.step(&bad_q, &FORCES, 0.001),
        Err(StepError::NonFiniteJoint { .. })
    ));
    assert!(matches!(
        ctrl.step(&q[..5], &FORCES, 0.001),
        Err(StepError::ConfigurationLength { got: 5, .. })
    ));
    // A bad measured configuration is named as such, not as q.
    let e = ctrl
        .step_with_measured(&q, &bad_q, &FORCES, 0.001)
        .expect_err("measured inf");
    assert!(
        matches!(
            &e,
            StepError::NonFiniteJoint {
                input: "measured",
                index: 3,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().starts_with("measured[3] ("), "{e}");
    let e = ctrl
        .step_with_measured(&q, &q[..5], &FORCES, 0.001)
        .expect_err("measured short");
    assert_eq!(
        e.to_string(),
        format!("measured has 5 entries, the model has {} joints", q.len())
    );
    bad_q[3] = 1e7;
    let e = ctrl
        .step_with_measured(&bad_q, &q, &FORCES, 0.001)
        .expect_err("q too large");
    assert!(
        matches!(
            &e,
            StepError::JointOutOfRange {
                input: "q",
                index: 3,
                ..
            }
        ),
        "{e}"
    );
    let mut f = FORCES;
    f[6] = f64::NAN;
    let e = ctrl.step(&q, &f, 0.001).unwrap_err();
    assert!(matches!(
        e,
        StepError::NonFiniteForce {
            index: 6,
            channel: 2,
            ..
        }
    ));
    assert!(e.to_string().contains("right sole, channel 2"), "{e}");
    f[6] = f64::NEG_INFINITY;
    assert!(ctrl.step(&q, &f, 0.001).is_err());
    assert!(matches!(
        ctrl.step(&q, &FORCES[..7], 0.001),
        Err(StepError::ForcesLength { got: 7 })
    ));
    assert!(matches!(
        ctrl.step(&q, &FORCES, f64::NAN),
        Err(StepError::NonFiniteTime { .. })
    ));
    assert_eq!(ctrl.command(), held.as_slice());
    assert_eq!(ctrl.telemetry().steps, 1);
}

#[test]
fn switching_the_stabilizer_while_running_does_not_jump() {
    let (model, cfg) = hoap3();
    let fade = cfg.stabilizer.fade_time;
    let limit = cfg
        .stabilizer
        .npid_x
        .output_limit
        .max(cfg.stabilizer.npid_y.output_limit);
    let mut q = rest(&model);
    let mut ctrl = Controller::new(model, cfg).unwrap();
    // More weight on the toes of both feet: a steady ZMP error for the stabilizer.
    let forces = [16.0, 16.0, 5.6, 5.6, 16.0, 16.0, 5.6, 5.6];
    let mut last = [0.0; 3];
    let mut worst: f64 = 0.0;
    let mut at = |k: usize, ctrl: &mut Controller, q: &mut Vec<f64>| {
        *q = ctrl.step(q, &forces, k as f64 * 1e-3).unwrap().to_vec();
        let c = ctrl.telemetry().com_correction;
        let d = (0..3).map(|i| (c[i] - last[i]).abs()).fold(0.0, f64::max);
        last = c;
        d
    };
    for k in 0..1500 {
        if k == 500 {
            ctrl.set_stabilizer_enabled(false);
        }
        if k == 1000 {
            ctrl.set_stabilizer_enabled(true);
        }
        let d = at(k, &mut ctrl, &mut q);
        if k > 1 {
            worst = worst.max(d);
        }
        if k == 499 {
            assert!(
                ctrl.telemetry().com_correction[0].abs() > 1e-4,
                "the stabilizer acts"
            );
        }
        if k == 999 {
            assert_eq!(
                ctrl.telemetry().com_correction,
                [0.0; 3],
                "faded out after {fade} s"
            );
        }
    }
    // The correction never moves by more than the fade rate allows (plus the NPID's own change).
    let bound = 2.0 * limit * 1e-3 / fade;
    assert!(worst <= bound, "largest step {worst} above {bound}");
    assert!(ctrl.telemetry().com_correction[0].abs() > 1e-4, "back on");
}

#[test]
fn a_robot_in_the_air_gets_no_stabilizer_correction() {
    let (model, cfg) = hoap3();
    let mut q = rest(&model);
    let mut ctrl = Controller::new(model.clone(), cfg).unwrap();
    for k in 0..1000 {
        q = ctrl.step(&q, &[0.0; 8], k as f64 * 1e-3).unwrap().to_vec();
        let t = ctrl.telemetry();
        assert_eq!(t.in_contact, [false, false]);
        assert_eq!(t.com_correction, [0.0; 3]);
        assert_eq!(t.tilt, [0.0; 3]);
        assert!(t.zmp.iter().all(|z| z.is_nan()), "no ZMP without force");
    }
    assert!(within_limits(&model, &q));
}
