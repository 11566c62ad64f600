//! A declared frame's origin is bounded as a URDF origin is (±1e4 m): one
//! far beyond, finite still, was accepted as the reference frame and every
//! step was refused for a non-finite solution, the robot frozen.

mod common;

use nalgebra::Isometry3;
use wbc_core::{ConfigError, Controller, ExtraFrame};

fn far_sole(x: f64) -> Result<Controller, ConfigError> {
    let (model, mut cfg) = common::hoap3();
    cfg.frames.extra.push(ExtraFrame {
        name: "far_sole".into(),
        parent: cfg.frames.right_foot.clone(),
        xyz: [x, 0.0, 0.0],
        rpy: [0.0; 3],
    });
    cfg.frames.right_foot = "far_sole".into();
    Controller::new(model, cfg)
}

#[test]
fn a_declared_frame_beyond_a_urdf_origin_is_refused_naming_it() {
    for x in [f64::MAX, -1e300, 1e4 * (1.0 + 1e-15)] {
        match far_sole(x) {
            Err(ConfigError::Invalid { field, reason }) => {
                assert_eq!(field, "frames.extra[0]");
                assert!(reason.contains("1e4 m"), "{reason}");
            }
            Err(e) => panic!("x = {x}: {e}"),
            Ok(_) => panic!("x = {x}: accepted"),
        }
    }
    far_sole(1e4).map(|_| ()).expect("at the bound");
    let (mut model, _) = common::hoap3();
    let foot = model.frame("R_FOOT").expect("foot");
    let e = model.add_frame("far", foot, Isometry3::translation(0.0, 1e300, 0.0));
    assert!(e.expect_err("refused").contains("'far'"));
}
