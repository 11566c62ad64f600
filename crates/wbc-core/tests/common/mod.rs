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
