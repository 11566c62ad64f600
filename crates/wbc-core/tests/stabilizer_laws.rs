//! The stabilizer's laws on the kinematic plant (q <- q_cmd), with force
//! readings synthesized for a chosen ZMP: the desired ZMP taken from the
//! reference leaves a tracked reference alone, and each term pushes the CoM
//! the way its sign says.

mod common;

use common::{hoap3, rest};

use nalgebra::{Isometry3, Point3, Vector2};
use wbc_core::kinematics::{forward_kinematics, frame_placement};
use wbc_core::stabilizer::{DesiredZmp, FastSign};
use wbc_core::{Controller, ControllerConfig, Data, Model, ReferenceRequest};

/// The 8 FSR readings (left 0-3, right 0-3) of a robot weighing `weight`
/// whose ZMP is `p` (right-foot frame) and whose feet are where `q` puts them:
/// the load is split between the feet so that their centres of pressure, at
/// `p.x` along each foot, average to `p`; each foot's load is split
/// bilinearly between its four pads, which reproduces its centre of pressure.
fn forces_for_zmp(model: &Model, cfg: &ControllerConfig, q: &[f64], p: Vector2<f64>) -> [f64; 8] {
    let weight = 86.4;
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q).expect("fk");
    let right = model.frame(&cfg.frames.right_foot).expect("frame");
    let mut out = [0.0; 8];
    let feet = [
        (&cfg.frames.left_sensors, &cfg.feet.left_fsr),
        (&cfg.frames.right_sensors, &cfg.feet.right_fsr),
    ];
    let centre = |fsr: &[[f64; 2]; 4]| {
        Vector2::new(
            fsr.iter().map(|f| f[0]).sum::<f64>() / 4.0,
            fsr.iter().map(|f| f[1]).sum::<f64>() / 4.0,
        )
    };
    let placement =
        |name: &str| frame_placement(&data, model.frame(name).expect("frame"), Some(right));
    // Lateral position of each foot's pad centre, in the right-foot frame.
    let y: Vec<f64> = feet
        .iter()
        .map(|(s, fsr)| {
            let c = centre(fsr);
            placement(s).transform_point(&Point3::new(c.x, c.y, 0.0)).y
        })
        .collect();
    let share_left = ((p.y - y[1]) / (y[0] - y[1])).clamp(0.0, 1.0);
    for (k, ((sensors, fsr), share)) in feet.iter().zip([share_left, 1.0 - share_left]).enumerate()
    {
        let pl = placement(sensors);
        let c = centre(fsr);
        let world_centre = pl.transform_point(&Point3::new(c.x, c.y, 0.0));
        // The foot's centre of pressure: at p.x, on the foot's own pad line.
        let target = pl.inverse_transform_point(&Point3::new(p.x, world_centre.y, 0.0));
        let (x0, x1) = (fsr[2][0], fsr[0][0]);
        let (y0, y1) = (fsr[0][1], fsr[1][1]);
        let u = (target.x - x0) / (x1 - x0);
        let v = (target.y - y0) / (y1 - y0);
        let f = weight * share;
        // Channels: 0 front/low y, 1 front/high y, 2 back/low y, 3 back/high y.
        out[4 * k] = f * u * (1.0 - v);
        out[4 * k + 1] = f * u * v;
        out[4 * k + 2] = f * (1.0 - u) * (1.0 - v);
        out[4 * k + 3] = f * (1.0 - u) * v;
    }
    out
}

/// Runs `steps` periods of `ctrl` on the kinematic plant, the measured ZMP
/// given by `zmp(k, telemetry com_desired history)`; returns the largest
/// |zmp_error| and |u| seen after the first 100 steps.
fn run(
    ctrl: &mut Controller,
    model: &Model,
    cfg: &ControllerConfig,
    steps: usize,
    mut zmp: impl FnMut(&[[f64; 3]]) -> Vector2<f64>,
) -> (f64, f64, Vec<f64>) {
    let mut q = rest(model);
    let mut history: Vec<[f64; 3]> = Vec::new();
    let (mut err, mut u) = (0.0f64, 0.0f64);
    for k in 0..steps {
        let p = if history.is_empty() {
            Vector2::new(0.0, 0.0)
        } else {
            zmp(&history)
        };
        let forces = if history.is_empty() {
            [10.8; 8]
        } else {
            forces_for_zmp(model, cfg, &q, p)
        };
        q = ctrl
            .step(&q, &forces, k as f64 * 1e-3)
            .expect("step")
            .to_vec();
        let t = ctrl.telemetry();
        history.push(t.com_desired);
        if k > 100 {
            err = err.max(t.zmp_error[0].abs().max(t.zmp_error[1].abs()));
            u = u.max(t.stabilizer_u[0].abs().max(t.stabilizer_u[1].abs()));
        }
    }
    (err, u, q)
}

/// Cart-table ZMP of the desired CoM, from its last three samples (one period late).
fn cart_table(history: &[[f64; 3]]) -> Vector2<f64> {
    let n = history.len();
    let c = history[n - 1];
    if n < 3 {
        return Vector2::new(c[0], c[1]);
    }
    let (a, b) = (history[n - 3], history[n - 2]);
    let acc = (c[0] - 2.0 * b[0] + a[0]) / 1e-6;
    Vector2::new(c[0] - b[2] / 9.81 * acc, c[1])
}

fn sine(ctrl: &mut Controller) {
    ctrl.set_reference(ReferenceRequest::Sine {
        a0: 0.01,
        growth: 0.0,
        period: 1.5,
    })
    .expect("valid");
}

#[test]
fn a_tracked_feasible_reference_gets_no_correction() {
    let (model, cfg) = hoap3();
    assert_eq!(cfg.stabilizer.desired_zmp, DesiredZmp::Reference);
    let mut ctrl = Controller::new(model.clone(), cfg.clone()).expect("controller");
    sine(&mut ctrl);
    // A 1 cm sine at 1.5 s: its ZMP swings 1.5 cm, inside the pads.
    let (err, u, _) = run(&mut ctrl, &model, &cfg, 3000, cart_table);
    // The measured ZMP lags the reference's by one period: 0.1 mm at most.
    assert!(err < 2e-4, "ZMP error {err}");
    assert!(u < 1e-4, "stabilizer output {u}");

    // The printed law's foot-centre ZMP fights the same motion.
    let mut paper = cfg.clone();
    paper.stabilizer.desired_zmp = DesiredZmp::FootCentre;
    let mut ctrl = Controller::new(model.clone(), paper.clone()).expect("controller");
    sine(&mut ctrl);
    let (err, u, _) = run(&mut ctrl, &model, &paper, 3000, cart_table);
    assert!(err > 1e-2, "foot-centre ZMP error {err}");
    assert!(u > 5e-4, "foot-centre stabilizer output {u}");
}

/// The mean desired-CoM correction along x over 2 s with the measured ZMP
/// held 1 cm ahead of the reference's, for one law.
fn response_to_a_zmp_ahead(kp: f64, ki: f64, sign: FastSign) -> f64 {
    let (model, mut cfg) = hoap3();
    cfg.stabilizer.fade_time = 0.0;
    cfg.stabilizer.foot_damping.enabled = false;
    for axis in [&mut cfg.stabilizer.npid_x, &mut cfg.stabilizer.npid_y] {
        axis.kp = kp;
        axis.ki = ki;
        axis.kd = 0.0;
        axis.fast_sign = sign;
    }
    let mut ctrl = Controller::new(model.clone(), cfg.clone()).expect("controller");
    let mut first: Option<Vector2<f64>> = None;
    let (_, _, _) = run(&mut ctrl, &model, &cfg, 2000, |h| {
        let c = h[h.len() - 1];
        let stance = *first.get_or_insert(Vector2::new(c[0], c[1]));
        stance + Vector2::new(0.01, 0.0)
    });
    ctrl.telemetry().stabilizer_u[0]
}

#[test]
fn each_term_pushes_the_com_the_way_its_sign_says() {
    // ZMP 1 cm ahead of the desired one: eps_x = -0.01.
    let integral = response_to_a_zmp_ahead(0.0, 0.5, FastSign::Dynamic);
    let dynamic = response_to_a_zmp_ahead(0.13, 0.0, FastSign::Dynamic);
    let fixed = response_to_a_zmp_ahead(0.13, 0.0, FastSign::Static);
    // Integral, static sign: the CoM goes back by ki * eps * t = 1 cm after 2 s.
    assert!((integral + 0.01).abs() < 1e-3, "integral {integral}");
    // Proportional: 0.13 * 0.01^-0.25 * 0.01 = 4.1 mm, forward with the dynamic sign.
    assert!((dynamic - 0.0041).abs() < 3e-4, "dynamic {dynamic}");
    assert!((fixed + 0.0041).abs() < 3e-4, "static {fixed}");
}

/// The left sole's placement in the right sole frame at `q`.
fn left_in_right(model: &Model, q: &[f64]) -> Isometry3<f64> {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q).expect("fk");
    frame_placement(
        &data,
        model.frame("L_FOOT").expect("frame"),
        Some(model.frame("R_FOOT").expect("frame")),
    )
}

/// The command after `steps` periods from the rest posture under fixed forces.
fn held(model: &Model, cfg: &ControllerConfig, forces: &[f64; 8], steps: usize) -> Vec<f64> {
    let mut ctrl = Controller::new(model.clone(), cfg.clone()).expect("controller");
    let mut q = rest(model);
    for k in 0..steps {
        q = ctrl
            .step(&q, forces, k as f64 * 1e-3)
            .expect("step")
            .to_vec();
    }
    q
}

#[test]
fn a_foot_loaded_on_its_toes_turns_toe_up() {
    let (model, cfg) = hoap3();
    assert!(cfg.stabilizer.foot_damping.enabled);
    // Left foot: 40 N on its two front pads; right foot: 40 N spread evenly.
    let forces = [20.0, 20.0, 0.0, 0.0, 10.0, 10.0, 10.0, 10.0];
    let pitch = |q: &[f64]| left_in_right(&model, q).rotation.euler_angles().1;
    let q = held(&model, &cfg, &forces, 500);
    // Pitch about +y below zero lifts the toe: the foot rolls back onto its heel.
    let turned = pitch(&q) - pitch(&rest(&model));
    assert!(turned < -0.01, "left foot pitch change {turned}");
}

#[test]
fn a_foot_touching_lightly_on_an_edge_yields_from_the_dampings_own_load() {
    let (model, cfg) = hoap3();
    assert_eq!(cfg.stabilizer.foot_damping_force(), 1.0);
    // Left foot: 3 N on its outer front pad (a touchdown); the right carries the rest.
    let forces = [0.0, 3.0, 0.0, 0.0, 20.85, 20.85, 20.85, 20.85];
    let angles = |cfg: &ControllerConfig| {
        let mut ctrl = Controller::new(model.clone(), cfg.clone()).expect("controller");
        let q = rest(&model);
        for k in 0..50 {
            ctrl.step(&q, &forces, k as f64 * 1e-3).expect("step");
        }
        ctrl.telemetry().foot_compliance[0]
    };
    let light = angles(&cfg);
    // 5 mm past the band on both axes for 50 ms: 0.5 rad/s each, less the return.
    // Roll up on the outer (+y) side, pitch toe up.
    assert!(light[0] > 0.02 && light[1] < -0.02, "from 1 N: {light:?}");
    let mut from_stance = cfg.clone();
    from_stance.stabilizer.foot_damping.min_force = None;
    assert_eq!(
        angles(&from_stance),
        [0.0, 0.0],
        "from the stabilizer's 5 N"
    );
}

#[test]
fn a_foot_loaded_beyond_its_planned_share_rises() {
    let (model, cfg) = hoap3();
    assert!(cfg.stabilizer.force_difference.enabled);
    let height = |q: &[f64]| left_in_right(&model, q).translation.z;
    let before = height(&rest(&model));
    // Standing, the reference's ZMP between the soles: about half each is planned.
    let rise: Vec<f64> = [
        [15.0, 15.0, 15.0, 15.0, 6.6, 6.6, 6.6, 6.6],
        [6.6, 6.6, 6.6, 6.6, 15.0, 15.0, 15.0, 15.0],
        [10.8; 8],
    ]
    .iter()
    .map(|forces| height(&held(&model, &cfg, forces, 300)) - before)
    .collect();
    // 33.6 N too much on the left: it rises towards its 2 mm bound; the
    // mirror case lowers it; an even split leaves it within a few microns.
    assert!(rise[0] > 5e-4, "left overloaded: {}", rise[0]);
    assert!(rise[1] < -5e-4, "right overloaded: {}", rise[1]);
    assert!(rise[2].abs() < 5e-5, "even split: {}", rise[2]);
}
