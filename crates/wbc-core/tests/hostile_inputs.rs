//! The reproducers of the hostile-input campaign: each gives a clear error or a
//! correct result, never a panic, a NaN or a command outside the limits.

mod common;

use std::path::Path;

use wbc_core::{ConfigError, Controller, ControllerConfig, Model, ModelError, StepError};

const FORCES: [f64; 8] = [10.8; 8];
const KNEE: &str = "R_LFE_R_KN_joint";
const KNEE_LIMIT: &str =
    r#"<limit lower="0.087266" upper="2.268928" effort="4.5" velocity="4.76"/>"#;

fn urdf() -> String {
    std::fs::read_to_string(common::hoap3_path()).expect("models/hoap3.urdf")
}

fn toml() -> String {
    std::fs::read_to_string(common::hoap3_path().with_extension("toml")).expect("hoap3.toml")
}

fn config(edit: impl Fn(&mut ControllerConfig)) -> ControllerConfig {
    let mut cfg = ControllerConfig::from_toml_str(&toml(), "hoap3.toml").expect("valid");
    edit(&mut cfg);
    cfg
}

fn model() -> Model {
    Model::from_urdf_str(&urdf()).expect("HOAP-3")
}

/// The URDF with the right knee's `<limit>` element replaced.
fn knee_limit(replacement: &str) -> String {
    let text = urdf();
    assert!(text.contains(KNEE_LIMIT));
    text.replace(KNEE_LIMIT, replacement)
}

/// Every joint in the middle of its range.
fn mid(model: &Model) -> Vec<f64> {
    let (lo, hi) = (model.lower_limits(), model.upper_limits());
    lo.iter().zip(hi).map(|(l, h)| 0.5 * (l + h)).collect()
}

fn inside(model: &Model, cmd: &[f64]) -> bool {
    let (lo, hi) = (model.lower_limits(), model.upper_limits());
    cmd.iter()
        .enumerate()
        .all(|(i, c)| c.is_finite() && lo[i] <= *c && *c <= hi[i])
}

fn invalid_field(e: ConfigError) -> String {
    match e {
        ConfigError::Invalid { field, .. } => field,
        other => panic!("expected an invalid field, got {other:?}"),
    }
}

#[test]
fn a_margin_wider_than_a_joint_range_is_refused_naming_the_joint() {
    let e = Controller::new(model(), config(|c| c.solver.limit_margin = 0.5)).err();
    let e = e.expect("refused");
    let msg = e.to_string();
    assert!(
        msg.contains("solver.limit_margin") && msg.contains("_joint"),
        "{msg}"
    );
}

#[test]
fn a_slow_limit_damper_steps_from_zero_inside_the_limits() {
    let model = model();
    let mut ctrl =
        Controller::new(model.clone(), config(|c| c.solver.limit_time = 10.0)).expect("accepted");
    let mut q = vec![0.0; model.nq()];
    for k in 0..200 {
        let cmd = ctrl
            .step(&q, &FORCES, k as f64 * 1e-3)
            .expect("step")
            .to_vec();
        assert!(inside(&model, &cmd), "step {k}: {cmd:?}");
        q = cmd;
    }
}

#[test]
fn a_revolute_joint_without_limit_is_refused_naming_it() {
    let model = Model::from_urdf_str(&knee_limit("")).expect("urdf-rs reads it");
    let e = Controller::new(model, config(|_| {}))
        .err()
        .expect("refused");
    let msg = e.to_string();
    assert!(msg.contains(KNEE) && msg.contains("[0, 0]"), "{msg}");
}

/// A `<mimic>` on a fixed joint drives nothing (TALOS's fingers): the model is
/// the one without it, joint for joint and frame for frame; on a moving joint
/// it is still refused (above).
#[test]
fn a_mimic_on_a_fixed_joint_is_left_alone() {
    let plain = model();
    let tagged = urdf().replacen(
        r#"<joint name="H_ROLL_HEAD_fixed" type="fixed">"#,
        &format!(
            r#"<joint name="H_ROLL_HEAD_fixed" type="fixed"><mimic joint="{KNEE}" multiplier="2"/>"#
        ),
        1,
    );
    assert_ne!(tagged, urdf());
    let m = Model::from_urdf_str(&tagged).expect("a mimic on a fixed joint");
    assert_eq!((m.nq(), m.nframes()), (plain.nq(), plain.nframes()));
    let (mut a, mut b) = (wbc_core::Data::new(&plain), wbc_core::Data::new(&m));
    let q = mid(&plain);
    wbc_core::kinematics::forward_kinematics(&plain, &mut a, &q).expect("fk");
    wbc_core::kinematics::forward_kinematics(&m, &mut b, &q).expect("fk");
    assert!(plain.frame_names().eq(m.frame_names()));
    assert_eq!(a.placements(), b.placements());
}

#[test]
fn a_narrow_joint_at_its_limit_is_commanded_inside() {
    // Both knees 0.1 rad wide, around the comfort posture of the config.
    let narrow = r#"<limit lower="0.3" upper="0.4" effort="4.5" velocity="4.76"/>"#;
    let model = Model::from_urdf_str(&knee_limit(narrow)).expect("model");
    let mut ctrl = Controller::new(model.clone(), config(|_| {})).expect("accepted");
    let mut q = vec![0.0; model.nq()];
    let knee = model.joint_index(KNEE).expect("knee");
    for k in 0..100 {
        q[knee] = 0.4;
        let cmd = ctrl
            .step(&q, &FORCES, k as f64 * 1e-3)
            .expect("step")
            .to_vec();
        assert!(inside(&model, &cmd), "step {k}: {cmd:?}");
        q = cmd;
    }
}

#[test]
fn a_huge_q_is_refused_and_the_last_command_held() {
    let model = model();
    let mut ctrl = Controller::new(model.clone(), config(|_| {})).expect("controller");
    let q = mid(&model);
    let good = ctrl.step(&q, &FORCES, 0.0).expect("step").to_vec();
    let mut bad = q.clone();
    bad[3] = 1e308;
    let e = ctrl.step(&bad, &FORCES, 0.001).expect_err("refused");
    assert!(
        matches!(e, StepError::JointOutOfRange { index: 3, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("1e308"), "{e}");
    assert_eq!(ctrl.command(), good.as_slice());
    let mut big = FORCES;
    big[5] = -1e300;
    let e = ctrl.step(&q, &big, 0.001).expect_err("refused");
    assert!(e.to_string().contains("right sole, channel 1"), "{e}");
    let e = ctrl.step(&q, &FORCES, 1e300).expect_err("refused");
    assert!(matches!(e, StepError::TimeOutOfRange { .. }), "{e}");
    assert_eq!(ctrl.command(), good.as_slice());
    assert!(ctrl.step(&q, &FORCES, 0.001).is_ok());
}

#[test]
fn a_comfort_posture_outside_the_range_is_refused() {
    let cfg = config(|c| {
        c.joints.comfort.insert(KNEE.into(), 1e308);
    });
    let field = invalid_field(Controller::new(model(), cfg).err().expect("refused"));
    assert_eq!(field, format!("joints.comfort.{KNEE}"));
}

#[test]
fn a_measured_q_beyond_the_limits_is_brought_back_inside() {
    let model = model();
    let mut ctrl = Controller::new(model.clone(), config(|_| {})).expect("controller");
    let mut q = mid(&model);
    let knee = model.joint_index(KNEE).expect("knee");
    q[knee] = 100.0;
    let cmd = ctrl.step(&q, &FORCES, 0.0).expect("step").to_vec();
    assert!(inside(&model, &cmd), "{cmd:?}");
    assert!(cmd[knee] <= model.upper_limits()[knee]);
    assert_eq!(ctrl.telemetry().q_outside_limits, 1);
    assert!(ctrl.telemetry().clamped);
}

#[test]
fn an_empty_or_repeated_controlled_list_is_refused() {
    // The file's own list, replaced.
    let controlled = |list: &str| {
        let text = toml();
        let start = text.find("controlled = [").expect("a controlled list");
        let end = start + text[start..].find(']').expect("its end") + 1;
        format!("{}controlled = {list}{}", &text[..start], &text[end..])
    };
    let e = ControllerConfig::from_toml_str(&controlled("[]"), "c.toml").expect_err("empty");
    assert_eq!(invalid_field(e), "joints.controlled");
    let twice = controlled(&format!("[\"{KNEE}\", \"WAIST_CHEST_joint\", \"{KNEE}\"]"));
    let e = ControllerConfig::from_toml_str(&twice, "c.toml").expect_err("twice");
    assert!(e.to_string().contains("listed twice"), "{e}");
}

#[test]
fn an_extra_array_entry_is_refused_with_its_line() {
    let text = toml().replace(
        "[[0.0555, -0.0285], [0.0555, 0.0185]",
        "[[0.0555, -0.0285, 9], [0.0555, 0.0185]",
    );
    let e = ControllerConfig::from_toml_str(&text, "c.toml").expect_err("refused");
    let line = 1 + toml()
        .lines()
        .position(|l| l.starts_with("right_fsr"))
        .expect("line");
    let msg = e.to_string();
    assert!(msg.contains(&format!("c.toml, line {line}")), "{msg}");
    assert!(
        msg.contains("invalid length 3, expected exactly 2"),
        "{msg}"
    );
}

#[test]
fn an_unknown_key_is_cited_at_its_own_line() {
    // A key that starts its line: the error's span starts there too.
    let text = toml().replacen("[gains]\n", "[gains]\nbogus_gain = 1.0\n", 1);
    let line = 1 + text
        .lines()
        .position(|l| l.starts_with("bogus_gain"))
        .expect("line");
    let e = ControllerConfig::from_toml_str(&text, "c.toml").expect_err("refused");
    let msg = e.to_string();
    assert!(msg.contains(&format!("c.toml, line {line}:")), "{msg}");
    assert!(msg.contains("bogus_gain"), "{msg}");

    let robot = "name = \"r\"\nurdf = \"r.urdf\"\nconfig = \"r.toml\"\nbogus = 1\n";
    let e = wbc_core::RobotDescription::from_toml_str(robot, "r.robot.toml", Path::new("."))
        .expect_err("refused");
    assert!(e.to_string().contains("r.robot.toml, line 4:"), "{e}");
}

#[test]
fn hostile_urdf_values_are_refused_by_name() {
    let with = |limit: &str| Model::from_urdf_str(&knee_limit(limit)).expect_err("refused");
    let e = with(r#"<limit lower="0" upper="1" effort="1" velocity="-2"/>"#);
    assert!(
        matches!(
            e,
            ModelError::OutOfRange {
                field: "limit velocity",
                ..
            }
        ),
        "{e}"
    );
    let e = with(r#"<limit lower="0" upper="1" effort="1e999" velocity="1"/>"#);
    assert!(
        matches!(
            e,
            ModelError::NonFinite {
                field: "effort",
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string()
            .starts_with(&format!("joint '{KNEE}' <limit> (line ")),
        "{e}"
    );
    let e = with(&format!(r#"{KNEE_LIMIT}<mimic joint="nowhere"/>"#));
    assert_eq!(
        e,
        ModelError::MimicUnsupported {
            joint: KNEE.into(),
            leader: "nowhere".into()
        }
    );
    let heavy = urdf().replacen("<mass value=\"", "<mass value=\"1e308\" was=\"", 2);
    let e = Model::from_urdf_str(&heavy).expect_err("too heavy");
    assert!(
        matches!(e, ModelError::OutOfRange { field: "mass", .. }),
        "{e}"
    );
}

#[test]
fn deep_xml_is_refused_before_parsing_and_an_empty_texture_accepted() {
    let deep = urdf().replacen("<robot", &format!("{}<robot", ""), 1);
    let nested = format!("{}{}", "<x>".repeat(20_000), "</x>".repeat(20_000));
    let deep = deep.replacen(
        "</robot>",
        &format!("<link name=\"deep\">{nested}</link></robot>"),
        1,
    );
    let e = Model::from_urdf_str(&deep).expect_err("too deep");
    assert!(matches!(e, ModelError::TooDeep { .. }), "{e}");
    let textured = urdf().replacen(
        "</robot>",
        "<material name=\"plain\"><texture/></material></robot>",
        1,
    );
    assert_eq!(
        Model::from_urdf_str(&textured).expect("accepted").nq(),
        model().nq()
    );
}

#[test]
fn a_non_finite_sensor_position_names_its_array() {
    let text = toml().replace("left_fsr = [[0.0555,", "left_fsr = [[nan,");
    let e = ControllerConfig::from_toml_str(&text, "c.toml").expect_err("refused");
    assert_eq!(invalid_field(e), "feet.left_fsr");
}

#[test]
fn a_finite_but_huge_reference_is_refused_naming_its_parameter() {
    use wbc_core::reference::WalkParams;
    use wbc_core::ReferenceRequest;
    // Each was accepted and made every later step fail with "the solution for
    // q[0] ('WAIST_CHEST_joint') is not finite": a frozen robot, the error naming
    // a joint, not the reference.
    let model = model();
    let mut ctrl = Controller::new(model.clone(), config(|_| {})).expect("controller");
    let q = mid(&model);
    ctrl.step(&q, &FORCES, 0.0).expect("step");
    let walk = |edit: fn(&mut WalkParams)| {
        let mut params = WalkParams::default();
        edit(&mut params);
        ReferenceRequest::Walk {
            params,
            from_stance: true,
        }
    };
    for (request, field) in [
        (walk(|p| p.step_length = 1.7e308), "reference.step_length"),
        (walk(|p| p.step_height = 1.7e308), "reference.step_height"),
        (walk(|p| p.com_sway = 1e300), "reference.com_sway"),
        (
            walk(|p| p.com_offset = [1e300, 0.0]),
            "reference.com_offset",
        ),
        (
            ReferenceRequest::Sine {
                a0: 1.7e308,
                growth: 0.0,
                period: 1.5,
            },
            "reference.a0",
        ),
        (
            ReferenceRequest::Sine {
                a0: 0.0,
                growth: 1.7e308,
                period: 1.5,
            },
            "reference.growth",
        ),
    ] {
        let e = ctrl.set_reference(request).expect_err("refused");
        assert_eq!(invalid_field(e), field);
    }
    // Refused, the stance is still tracked: every step is accepted, inside the limits.
    let mut q = ctrl.command().to_vec();
    for k in 1..3000 {
        q = ctrl
            .step(&q, &FORCES, k as f64 * 1e-3)
            .expect("step")
            .to_vec();
        assert!(inside(&model, &q));
    }
    let sine = ReferenceRequest::Sine {
        a0: 1e6,
        growth: 1e6,
        period: 1.5,
    };
    ctrl.set_reference(sine).expect("at the bound");
}

/// One frame for both feet, or both sensor sets, or the body on the right
/// foot (the frame every task is expressed in), is refused when the
/// controller is built, naming the field; so is a URDF with no mass.
#[test]
fn degenerate_frames_and_a_massless_robot_are_refused() {
    type Edit = fn(&mut ControllerConfig);
    let cases: [(&str, Edit); 3] = [
        ("frames.left_foot", |c| {
            c.frames.left_foot = c.frames.right_foot.clone()
        }),
        ("frames.left_sensors", |c| {
            c.frames.left_sensors = c.frames.right_sensors.clone()
        }),
        ("frames.body", |c| {
            c.frames.body = c.frames.right_foot.clone()
        }),
    ];
    for (field, edit) in cases {
        let e = Controller::new(model(), config(edit)).err().expect(field);
        assert_eq!(invalid_field(e), field);
    }
    // The body on the left foot is an odd but real task: kept.
    assert!(Controller::new(
        model(),
        config(|c| c.frames.body = c.frames.left_foot.clone())
    )
    .is_ok());
    let massless = zero_masses(&urdf());
    let model = Model::from_urdf_str(&massless).expect("a valid URDF");
    assert_eq!(model.total_mass(), 0.0);
    let e = Controller::new(model, config(|_| {}))
        .err()
        .expect("massless");
    assert!(e.to_string().contains("mass"), "{e}");
    assert_eq!(invalid_field(e), "model");
}

/// The URDF with every `<mass value="...">` set to zero.
fn zero_masses(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find("<mass value=\"") {
        let start = at + "<mass value=\"".len();
        out.push_str(&rest[..start]);
        out.push('0');
        let end = rest[start..].find('"').expect("closing quote") + start;
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// Time may stand still or leap ahead (a late period), never run back: a
/// step before the last accepted one is refused naming both times, and the
/// last command is held; a refused step leaves the last time as it was.
#[test]
fn time_running_backwards_is_refused_and_the_last_command_held() {
    let model = model();
    let mut ctrl = Controller::new(model.clone(), config(|_| {})).expect("controller");
    let q = mid(&model);
    ctrl.step(&q, &FORCES, 0.0).expect("first");
    let held = ctrl.step(&q, &FORCES, 0.002).expect("second").to_vec();
    let e = ctrl.step(&q, &FORCES, 0.001).expect_err("back");
    assert_eq!(
        e,
        StepError::TimeWentBack {
            t: 0.001,
            last: 0.002
        }
    );
    assert!(
        e.to_string().contains("0.001") && e.to_string().contains("0.002"),
        "{e}"
    );
    assert_eq!(ctrl.command(), held.as_slice());
    assert!(ctrl.step(&q, &FORCES, -100.0).is_err());
    assert!(ctrl.step(&q, &FORCES, 0.002).is_ok(), "the same time again");
    assert!(ctrl.step(&q, &FORCES, 4.25).is_ok(), "a leap ahead");
    assert!(ctrl.step(&q, &FORCES, 0.5).is_err());
}
