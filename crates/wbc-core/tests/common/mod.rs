//! Shared by the integration tests: random URDF trees and random configurations.
#![allow(dead_code)]

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

fn v3(r: &mut StdRng, s: f64) -> String {
    format!(
        "{} {} {}",
        r.random_range(-s..s),
        r.random_range(-s..s),
        r.random_range(-s..s)
    )
}

/// A random tree of `n` links with revolute, continuous, prismatic and fixed joints,
/// random axes, offsets and rotations, and random positive-definite inertias.
pub fn random_urdf(seed: u64, n: usize) -> String {
    let mut r = rng(seed);
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"random\">\n");
    for i in 0..n {
        let (a, b, c) = (
            r.random_range(0.01..0.1),
            r.random_range(0.01..0.1),
            r.random_range(0.01..0.1),
        );
        s += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"{}\" rpy=\"{}\"/><mass value=\"{}\"/>\
             <inertia ixx=\"{}\" iyy=\"{}\" izz=\"{}\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n",
            v3(&mut r, 0.1),
            v3(&mut r, 3.0),
            r.random_range(0.05..2.0),
            b + c,
            a + c,
            a + b
        );
    }
    for i in 1..n {
        let parent = r.random_range(0..i);
        let kind = ["revolute", "continuous", "prismatic", "fixed"][r.random_range(0..4)];
        s += &format!(
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{parent}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"{}\"/>\
             <limit lower=\"-2\" upper=\"2\" effort=\"1\" velocity=\"1\"/></joint>\n",
            v3(&mut r, 0.3),
            v3(&mut r, 3.0),
            v3(&mut r, 1.0)
        );
    }
    s + "</robot>\n"
}

pub fn random_q(r: &mut StdRng, nq: usize) -> Vec<f64> {
    (0..nq).map(|_| r.random_range(-1.5..1.5)).collect()
}

pub fn hoap3_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/hoap3.urdf")
}

/// HOAP-3's model and controller configuration from `models/`.
pub fn hoap3() -> (wbc_core::Model, wbc_core::ControllerConfig) {
    let model = wbc_core::Model::from_urdf_file(hoap3_path()).expect("model");
    let cfg = wbc_core::ControllerConfig::from_toml_file(hoap3_path().with_extension("toml"))
        .expect("config");
    (model, cfg)
}

/// HOAP-3's rest posture (models/hoap3.robot.toml over the comfort posture of
/// models/hoap3.toml), in the model's joint order.
pub fn rest(model: &wbc_core::Model) -> Vec<f64> {
    let (_, cfg) = hoap3();
    let robot =
        wbc_core::RobotDescription::from_toml_file(hoap3_path().with_extension("robot.toml"))
            .expect("models/hoap3.robot.toml");
    wbc_core::robot::configuration(model, &robot.rest(&cfg)).expect("rest posture")
}

/// The force readings of HOAP-3 standing still: its weight over its 8 sensors.
pub const STANDING_FORCES: [f64; 8] = [10.8; 8];

/// A HOAP-3 controller after one step at its rest posture, and that posture.
pub fn stepped_hoap3() -> (wbc_core::Controller, Vec<f64>) {
    let (model, cfg) = hoap3();
    let q = rest(&model);
    let mut c = wbc_core::Controller::new(model, cfg).expect("controller");
    c.step(&q, &STANDING_FORCES, 0.0).expect("first step");
    (c, q)
}

/// `cases` per property from a fixed seed: the same cases on every run.
pub fn proptest_config(cases: u32, seed: u64) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    }
}

/// Any f64 a hostile caller may send: ordinary, huge, tiny, signed zeros, non-finite.
pub fn hostile_f64() -> impl proptest::strategy::Strategy<Value = f64> {
    use proptest::prelude::*;
    prop_oneof![
        4 => -3.0..3.0f64,
        1 => any::<f64>(),
        1 => prop::sample::select(vec![
            0.0, -0.0, 1e-320, -1e-320, 1e308, -1e308, 1e300, -1e300, 1e6, 100.0, -100.0,
            f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX, f64::MIN_POSITIVE,
        ]),
    ]
}

/// Whether every entry of `cmd` is finite and inside the model's joint limits.
pub fn inside_limits(model: &wbc_core::Model, cmd: &[f64]) -> bool {
    let (lo, hi) = (model.lower_limits(), model.upper_limits());
    cmd.len() == lo.len()
        && cmd
            .iter()
            .enumerate()
            .all(|(i, c)| c.is_finite() && lo[i] <= *c && *c <= hi[i])
}
