//! The reduced cart-table plant through the `Plant` trait: its measurements,
//! its closed loop with the controller, its fall and its refusals.

use std::path::Path;
use std::sync::Arc;

use wbc_core::plant::{FallCause, Plant, PlantDisturbances, ReducedError, ReducedPlant, G};
use wbc_core::robot::{self, RobotDescription};
use wbc_core::{Controller, ControllerConfig, Model};

fn models() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

fn hoap3() -> (Arc<Model>, ControllerConfig) {
    let model = Arc::new(Model::from_urdf_file(models().join("hoap3.urdf")).expect("model"));
    let cfg = ControllerConfig::from_toml_file(models().join("hoap3.toml")).expect("config");
    (model, cfg)
}

/// HOAP-3's start posture (models/hoap3.robot.toml).
fn hoap3_start(model: &Model, cfg: &ControllerConfig) -> Vec<f64> {
    let robot = RobotDescription::from_toml_file(models().join("hoap3.robot.toml")).expect("robot");
    robot::configuration(model, &robot.start(cfg)).expect("posture")
}

fn plant_at(q: &[f64], disturbances: PlantDisturbances) -> Result<ReducedPlant, ReducedError> {
    let (model, cfg) = hoap3();
    ReducedPlant::new(&model, &cfg, disturbances, q)
}

/// Any plant, the controller's closed loop: `steps` periods or the fall.
fn closed_loop<P: Plant>(
    plant: &mut P,
    ctrl: &mut Controller,
    steps: usize,
) -> Result<(), P::Error> {
    for _ in 0..steps {
        let cmd = ctrl
            .step(plant.measured_q(), plant.forces(), plant.time())
            .expect("step");
        plant.apply(cmd)?;
        plant.advance()?;
        if plant.fall().is_some() {
            break;
        }
    }
    Ok(())
}

#[test]
fn the_served_configuration_differs_in_the_two_sole_settings_alone() {
    let (_, cfg) = hoap3();
    assert!(cfg.stabilizer.force_difference.enabled);
    assert_eq!(cfg.stabilizer.foot_damping.min_force, Some(1.0));
    let served = ReducedPlant::served(&cfg);
    assert!(!served.stabilizer.force_difference.enabled);
    assert_eq!(
        served.stabilizer.foot_damping_force(),
        cfg.stabilizer.min_force
    );
    let mut back = served.clone();
    back.stabilizer.force_difference.enabled = true;
    back.stabilizer.foot_damping.min_force = Some(1.0);
    assert_eq!(back, cfg);
}

#[test]
fn standing_still_puts_the_weight_on_both_feet() -> Result<(), ReducedError> {
    let (model, cfg) = hoap3();
    let q = hoap3_start(&model, &cfg);
    let mut plant = ReducedPlant::new(&model, &cfg, PlantDisturbances::default(), &q)?;
    for _ in 0..3 {
        plant.apply(&q)?;
        plant.advance()?;
    }
    let m = plant.measurement();
    assert_eq!(m.contact, [true, true]);
    let sum: f64 = plant.forces().iter().sum();
    assert!((sum - model.total_mass() * G).abs() < 1e-9, "{sum}");
    assert!(m.support.contains(&m.out.zmp), "{:?}", m.out.zmp);
    assert!(plant.fall().is_none());
    Ok(())
}

#[test]
fn each_period_measures_the_last_command_one_period_on() -> Result<(), ReducedError> {
    let (model, cfg) = hoap3();
    let q0 = hoap3_start(&model, &cfg);
    let mut plant = ReducedPlant::new(&model, &cfg, PlantDisturbances::default(), &q0)?;
    assert_eq!(plant.time(), 0.0);
    assert_eq!(plant.dt(), cfg.dt);
    assert_eq!(plant.measured_q(), &q0[..]);
    let mut q = q0.clone();
    for k in 1..=5 {
        let before = plant.measured_q().to_vec();
        q[0] += 1e-3;
        plant.apply(&q)?;
        // Applying alone changes nothing of the period's measurement.
        assert_eq!(plant.measured_q(), &before[..]);
        assert_eq!(plant.command(), &q[..]);
        plant.advance()?;
        assert_eq!(plant.time(), k as f64 * cfg.dt);
        assert_eq!(plant.measured_q(), &q[..]);
    }
    Ok(())
}

#[test]
fn a_lifted_foot_carries_nothing() -> Result<(), ReducedError> {
    let (model, cfg) = hoap3();
    let mut q = hoap3_start(&model, &cfg);
    let mut plant = ReducedPlant::new(&model, &cfg, PlantDisturbances::default(), &q)?;
    // Bend the left knee more: the left sole rises.
    let j = model.joint_index("L_LFE_L_KN_joint").expect("knee");
    q[j] += 0.3;
    plant.apply(&q)?;
    plant.advance()?;
    assert_eq!(plant.measurement().contact, [false, true]);
    assert!(
        plant.forces()[..4].iter().all(|&f| f == 0.0),
        "{:?}",
        plant.forces()
    );
    Ok(())
}

/// A foot that lifts and touches down again moves the ground frame by
/// nothing: the CoM acceleration stays smooth across both contact changes
/// (a jump of the reconstructed ground by 1 um would show as 1 m/s^2 at
/// dt = 1 ms). Measured directly: with one foot lifted the ZMP, between
/// the feet, is off the support, which would end a closed loop.
#[test]
fn lift_off_and_touchdown_keep_the_com_acceleration_smooth() -> Result<(), ReducedError> {
    let (model, cfg) = hoap3();
    let q0 = hoap3_start(&model, &cfg);
    let mut plant = ReducedPlant::new(&model, &cfg, PlantDisturbances::default(), &q0)?;
    let m0 = *plant.measurement();
    let j = model.joint_index("L_LFE_L_KN_joint").expect("knee");
    let n = 1000;
    let mut q = q0.clone();
    let mut contacts = Vec::new();
    let mut acc = Vec::new();
    assert_eq!(m0.contact, [true, true]);
    for k in 1..n + 200 {
        let s = (k.min(n) as f64) / n as f64;
        // Up and back with no jump of velocity or acceleration.
        let bump = 0.5 * (1.0 - (std::f64::consts::TAU * s).cos());
        q[j] = q0[j] + 0.2 * bump * bump;
        let m = plant.measure(&q, [0.0; 2])?;
        contacts.push(m.contact);
        if k >= 2 {
            // The plant's acceleration, read back from its ZMP.
            acc.push([
                (m.com[0] - m.out.zmp[0]) / m.com[2] * G,
                (m.com[1] - m.out.zmp[1]) / m.com[2] * G,
            ]);
        }
    }
    assert!(
        contacts.contains(&[false, true]),
        "the left foot never lifted"
    );
    assert_eq!(contacts.last(), Some(&[true, true]));
    let jump = acc
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).abs().max((w[1][1] - w[0][1]).abs()))
        .fold(0.0, f64::max);
    assert!(jump < 0.01, "{jump} m/s^2 in one period");
    Ok(())
}

#[test]
fn a_zmp_off_the_support_is_a_fall_at_that_period_and_the_plant_stays() -> Result<(), ReducedError>
{
    let (model, cfg) = hoap3();
    let q = hoap3_start(&model, &cfg);
    // The real CoM 20 cm ahead of the model's: the ZMP is off the feet at once.
    let disturbances = PlantDisturbances {
        com_offset: [0.2, 0.0, 0.0],
        ..PlantDisturbances::default()
    };
    let mut plant = ReducedPlant::new(&model, &cfg, disturbances, &q)?;
    assert!(plant.fall().is_none(), "judged when the period ends");
    plant.apply(&q)?;
    plant.advance()?;
    let fall = *plant.fall().expect("fell");
    assert_eq!(fall.t, 0.0);
    let FallCause::ZmpLeftSupport { zmp, contact } = fall.cause;
    assert!(zmp[0] > 0.15 && contact == [true, true], "{zmp:?}");
    assert!(
        fall.cause.to_string().starts_with("the ZMP (0.19"),
        "{}",
        fall.cause
    );
    // The period ended; the plant stays there.
    assert_eq!(plant.time(), cfg.dt);
    let forces = *plant.forces();
    plant.advance()?;
    assert_eq!(plant.time(), cfg.dt);
    assert_eq!(*plant.forces(), forces);
    assert_eq!(plant.fall(), Some(&fall));
    Ok(())
}

#[test]
fn bad_joint_positions_are_refused() -> Result<(), ReducedError> {
    let (model, cfg) = hoap3();
    let q = hoap3_start(&model, &cfg);
    let short = &q[..3];
    assert!(matches!(
        plant_at(short, PlantDisturbances::default()),
        Err(ReducedError::BadJoints {
            what: "wrong length",
            nq: 26
        })
    ));
    let mut plant = plant_at(&q, PlantDisturbances::default())?;
    let mut nan = q.clone();
    nan[4] = f64::NAN;
    let e = plant.apply(&nan).expect_err("NaN");
    assert_eq!(
        e.to_string(),
        "joint positions: not finite (the model has 26 joints)"
    );
    assert!(plant.apply(short).is_err());
    assert_eq!(plant.command(), &q[..], "a refused command changes nothing");
    let unknown = PlantDisturbances {
        payload: Some((1.0, Some("NO_SUCH_LINK".into()), [0.0; 3])),
        ..PlantDisturbances::default()
    };
    assert!(matches!(
        plant_at(&q, unknown),
        Err(ReducedError::UnknownPayloadLink(..))
    ));
    // Beyond the plant's bounds: refused by name, not forces of 1e300 N later.
    let heavy = PlantDisturbances {
        payload: Some((-2.0, None, [0.0; 3])),
        ..PlantDisturbances::default()
    };
    let e = plant_at(&q, heavy).map(|_| ()).expect_err("negative mass");
    assert_eq!(
        e.to_string(),
        "disturbances.payload.mass: -2 is not in [0, 1e6] kg"
    );
    let far = PlantDisturbances {
        com_offset: [0.0, 1e300, 0.0],
        ..PlantDisturbances::default()
    };
    assert!(matches!(
        plant_at(&q, far),
        Err(ReducedError::BadDisturbance {
            field: "com_offset",
            ..
        })
    ));
    Ok(())
}

/// Closed loop on the reduced plant: the CoM carries `offset` (a load the
/// kinematics does not see). Returns the controller's CoM offset from its
/// reference along x after `steps`, the last ZMP error along x and the
/// stabilizer's output along x at period 600.
fn stand_with_offset(
    cfg: ControllerConfig,
    offset: f64,
    steps: usize,
) -> Result<(f64, f64, f64), ReducedError> {
    let (model, _) = hoap3();
    let disturbances = PlantDisturbances {
        com_offset: [offset, 0.0, 0.0],
        ..PlantDisturbances::default()
    };
    let q = hoap3_start(&model, &cfg);
    let mut plant = ReducedPlant::new(&model, &cfg, disturbances, &q)?;
    let mut ctrl = Controller::new(model.clone(), cfg).expect("controller");
    closed_loop(&mut plant, &mut ctrl, steps.min(601))?;
    let first_u = ctrl.telemetry().stabilizer_u[0];
    closed_loop(&mut plant, &mut ctrl, steps.saturating_sub(601))?;
    assert!(plant.fall().is_none());
    let t = ctrl.telemetry();
    Ok((t.com[0] - t.com_desired[0], t.zmp_error[0], first_u))
}

/// A load 1 cm ahead of the CoM puts the ZMP 1 cm ahead: the static-sign
/// integral moves the robot's own CoM 1 cm back, until the ZMP error is
/// gone; the dynamic-sign proportional term first pushes forward.
#[test]
fn on_the_reduced_plant_the_integral_removes_a_load_and_the_fast_term_leans_into_it(
) -> Result<(), ReducedError> {
    let (_, cfg) = hoap3();
    assert_eq!(
        cfg.stabilizer.npid_x.fast_sign,
        wbc_core::stabilizer::FastSign::Dynamic
    );
    let (shift, error, first_u) = stand_with_offset(cfg.clone(), 0.01, 12_000)?;
    assert!((shift + 0.01).abs() < 1e-3, "CoM shift {shift}");
    assert!(error.abs() < 5e-4, "ZMP error left {error}");
    // 0.1 s after the fade-in started (0.5 s), the fast term dominates.
    let mut fast_only = cfg.clone();
    fast_only.stabilizer.npid_x.ki = 0.0;
    let (_, _, u_fast) = stand_with_offset(fast_only, 0.01, 700)?;
    assert!(u_fast > 1e-4, "fast term {u_fast}");
    assert!(first_u.is_finite());
    // Without the stabilizer the kinematic CoM stays on its reference.
    let mut off = cfg;
    off.stabilizer.enabled = false;
    let (shift, error, _) = stand_with_offset(off, 0.01, 3000)?;
    assert!(shift.abs() < 1e-3 && error < -0.009, "{shift} {error}");
    Ok(())
}

#[test]
fn the_plants_view_in_the_right_foot_frame_is_the_controllers() -> Result<(), ReducedError> {
    let (model, cfg) = hoap3();
    let q = hoap3_start(&model, &cfg);
    let plant = ReducedPlant::new(&model, &cfg, PlantDisturbances::default(), &q)?;
    let mut ctrl = Controller::new(model.clone(), cfg).expect("controller");
    ctrl.step(plant.measured_q(), plant.forces(), 0.0)
        .expect("step");
    let (com, left) = plant.in_right_foot();
    let t = ctrl.telemetry();
    for i in 0..3 {
        assert!((com[i] - t.com[i]).abs() < 1e-12, "{com:?} {:?}", t.com);
        assert!(
            (left[i] - t.left_foot[i]).abs() < 1e-12,
            "{left:?} {:?}",
            t.left_foot
        );
    }
    Ok(())
}

#[test]
fn settling_a_model_too_heavy_for_the_sensors_names_its_mass() {
    let (_, cfg) = hoap3();
    let text = std::fs::read_to_string(models().join("hoap3.urdf")).expect("urdf");
    // The chest at the largest mass a URDF may give a link: 1e6 kg.
    let heavy = text.replacen("<mass value=\"3.26\"/>", "<mass value=\"1e6\"/>", 1);
    assert_ne!(heavy, text);
    let model = Arc::new(Model::from_urdf_str(&heavy).expect("masses up to 1e6 kg are accepted"));
    let q0 = hoap3_start(&model, &cfg);
    let e = wbc_core::plant::settled_posture(&model, &cfg, &q0, 10).expect_err("refused");
    let message = e.to_string();
    assert!(
        matches!(e, wbc_core::plant::SettleError::TooHeavy { mass, .. } if mass > 1e6),
        "{message}"
    );
    assert!(
        message.contains("the model's mass of 1.000") && message.contains("<mass>"),
        "{message}"
    );
    // HOAP-3 as it is settles.
    let (model, _) = hoap3();
    let q0 = hoap3_start(&model, &cfg);
    wbc_core::plant::settled_posture(&model, &cfg, &q0, 10).expect("settled");
}

/// Feet and sensor frames the URDF lacks, declared in `[[frames.extra]]` (as
/// the G1's are): the plant adds them as the controller does, and measures
/// what it measures on the URDF's own frames at the same places; a
/// declaration it cannot take is refused naming the entry.
#[test]
fn the_plant_takes_the_frames_the_configuration_declares() -> Result<(), ReducedError> {
    let (model, cfg) = hoap3();
    let q = hoap3_start(&model, &cfg);
    let mut declared = cfg.clone();
    let f = &mut declared.frames;
    for (field, name) in [
        (&mut f.right_foot, "right_sole"),
        (&mut f.left_foot, "left_sole"),
        (&mut f.right_sensors, "right_pads"),
        (&mut f.left_sensors, "left_pads"),
    ] {
        f.extra.push(wbc_core::config::ExtraFrame {
            name: name.to_string(),
            parent: std::mem::replace(field, name.to_string()),
            xyz: [0.0; 3],
            rpy: [0.0; 3],
        });
    }
    let mut plain = ReducedPlant::new(&model, &cfg, PlantDisturbances::default(), &q)?;
    let mut extra = ReducedPlant::new(&model, &declared, PlantDisturbances::default(), &q)?;
    for _ in 0..3 {
        for plant in [&mut plain, &mut extra] {
            plant.apply(&q)?;
            plant.advance()?;
        }
    }
    let total: f64 = extra.forces().iter().sum();
    assert!((total - model.total_mass() * G).abs() < 1e-9, "{total}");
    for (a, b) in plain.forces().iter().zip(extra.forces()) {
        assert!(
            (a - b).abs() < 1e-9,
            "{:?} against {:?}",
            plain.forces(),
            extra.forces()
        );
    }
    declared.frames.extra[0].parent = "R_FOOTX".into();
    let refused = ReducedPlant::new(&model, &declared, PlantDisturbances::default(), &q);
    match refused {
        Err(e @ ReducedError::Frames(_)) => {
            let text = e.to_string();
            assert!(
                text.contains("frames.extra[0]") && text.contains("R_FOOTX"),
                "{text}"
            );
        }
        other => panic!("expected the entry refused, got {:?}", other.map(|_| ())),
    }
    Ok(())
}
