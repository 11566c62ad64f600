//! Every bad robot description is refused with a message naming what is wrong.

use wbc_core::{Model, ModelError};

const LINK: &str = r#"<link name="NAME"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>"#;

fn link(name: &str) -> String {
    LINK.replace("NAME", name)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
    )
}

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="r">{body}</robot>"#)
}

fn err(body: &str) -> (ModelError, String) {
    let e = Model::from_urdf_str(&robot(body)).expect_err("must be refused");
    let msg = e.to_string();
    (e, msg)
}

#[test]
fn unreadable_file_names_the_path() {
    let e = Model::from_urdf_file("/no/such/robot.urdf").unwrap_err();
    assert!(matches!(e, ModelError::Unreadable { .. }));
    assert!(e.to_string().contains("/no/such/robot.urdf"), "{e}");
}

#[test]
fn xml_error() {
    let e = Model::from_urdf_str("<robot name=\"r\"><link name=\"a\"></robot>").unwrap_err();
    assert!(matches!(e, ModelError::Xml(_)), "{e:?}");
    assert!(e.to_string().starts_with("URDF XML error"), "{e}");
}

#[test]
fn missing_parent_and_child() {
    let (e, m) = err(&(link("a") + &joint("j", "revolute", "ghost", "a", "")));
    assert!(matches!(e, ModelError::MissingParent { .. }));
    assert!(m.contains("'j'") && m.contains("'ghost'"), "{m}");
    let (e, m) = err(&(link("a") + &joint("j", "revolute", "a", "phantom", "")));
    assert!(matches!(e, ModelError::MissingChild { .. }));
    assert!(m.contains("'phantom'"), "{m}");
}

#[test]
fn cycle_and_several_roots() {
    // Every link a child: a pure cycle.
    let body = link("a")
        + &link("b")
        + &joint("ja", "revolute", "b", "a", "")
        + &joint("jb", "revolute", "a", "b", "");
    let (e, m) = err(&body);
    assert!(matches!(e, ModelError::Cycle { .. }), "{e:?}");
    assert!(m.contains("cycle"), "{m}");
    let (e, m) = err(&(link("a") + &link("b")));
    assert!(matches!(e, ModelError::SeveralRoots { .. }));
    assert!(m.contains("a, b"), "{m}");
}

#[test]
fn cycle_beside_a_tree() {
    let body = link("root")
        + &link("a")
        + &link("b")
        + &joint("ja", "revolute", "b", "a", "")
        + &joint("jb", "revolute", "a", "b", "");
    let (e, m) = err(&body);
    assert!(matches!(e, ModelError::Cycle { .. }), "{e:?}");
    assert!(m.contains("'a'") || m.contains("'b'"), "{m}");
}

#[test]
fn unknown_and_unsupported_joint_types() {
    let (e, m) = err(&(link("a") + &link("b") + &joint("hinge_j", "hinge", "a", "b", "")));
    assert!(matches!(e, ModelError::UnknownJointType { .. }), "{e:?}");
    assert!(m.contains("'hinge_j'") && m.contains("'hinge'"), "{m}");
    let (e, m) = err(&(link("a") + &link("b") + &joint("fl", "floating", "a", "b", "")));
    assert!(
        matches!(e, ModelError::UnsupportedJointType { .. }),
        "{e:?}"
    );
    assert!(m.contains("'fl'"), "{m}");
}

#[test]
fn zero_axis() {
    let (e, m) = err(&(link("a")
        + &link("b")
        + &joint("j0", "revolute", "a", "b", r#"<axis xyz="0 0 0"/>"#)));
    assert!(matches!(e, ModelError::ZeroAxis { .. }));
    assert!(m.contains("'j0'") && m.contains("axis"), "{m}");
}

#[test]
fn non_finite_numbers() {
    let (e, m) = err(&(link("a")
        + &link("b")
        + &joint("jn", "revolute", "a", "b", r#"<origin xyz="0 NaN 0"/>"#)));
    assert!(matches!(e, ModelError::NonFinite { .. }), "{e:?}");
    assert!(m.contains("'jn'") && m.contains("origin"), "{m}");
    let body = link("a").replace("mass value=\"1\"", "mass value=\"nan\"");
    let (_, m) = err(&body);
    assert!(m.contains("'a'") && m.contains("mass"), "{m}");
}

#[test]
fn negative_mass() {
    let (e, m) = err(&link("heavy").replace("mass value=\"1\"", "mass value=\"-2\""));
    assert!(matches!(e, ModelError::NegativeMass { .. }));
    assert!(m.contains("'heavy'") && m.contains("-2"), "{m}");
}

#[test]
fn an_inertia_of_rounding_residue_is_zero_not_indefinite() {
    // iCub's head (example-robot-data): ixz = 2.4e-35, zeros elsewhere, so
    // eigenvalues +-2.4e-35 (its ankle's reach +-1.4e-20).
    let residue = link("head")
        .replace("ixx=\"1\"", "ixx=\"0\"")
        .replace("iyy=\"1\"", "iyy=\"0\"")
        .replace("izz=\"1\"", "izz=\"0\"")
        .replace("ixz=\"0\"", "ixz=\"2.40741e-35\"");
    let model = Model::from_urdf_str(&robot(&residue)).expect("loads");
    assert_eq!(model.links()[0].inertia[(0, 2)], 2.40741e-35);
    assert_eq!(model.links()[0].inertia[(0, 0)], 0.0);
    // A small tensor that is truly indefinite is still refused.
    let small = link("bad")
        .replace("ixx=\"1\"", "ixx=\"1e-6\"")
        .replace("iyy=\"1\"", "iyy=\"1e-6\"")
        .replace("izz=\"1\"", "izz=\"1e-6\"")
        .replace("ixy=\"0\"", "ixy=\"5e-6\"");
    assert!(matches!(err(&small).0, ModelError::InertiaNotPsd { .. }));
}

#[test]
fn inertia_not_positive_semi_definite() {
    let (e, m) = err(&link("bad").replace("ixy=\"0\"", "ixy=\"5\""));
    assert!(matches!(e, ModelError::InertiaNotPsd { .. }), "{e:?}");
    assert!(
        m.contains("'bad'") && m.contains("positive semi-definite"),
        "{m}"
    );
}

#[test]
fn lower_limit_above_upper() {
    let j = joint("jl", "revolute", "a", "b", "")
        .replace("lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\"");
    let (e, m) = err(&(link("a") + &link("b") + &j));
    assert!(matches!(e, ModelError::LimitsInverted { .. }));
    assert!(m.contains("'jl'") && m.contains("lower limit 1"), "{m}");
}

#[test]
fn a_good_description_loads() {
    let body = link("a")
        + &link("b")
        + &link("c")
        + &joint("j1", "revolute", "a", "b", "")
        + &joint("j2", "fixed", "b", "c", "");
    let m = Model::from_urdf_str(&robot(&body)).unwrap();
    assert_eq!(m.nq(), 1);
    assert_eq!(m.frame_names().collect::<Vec<_>>(), ["a", "b", "c"]);
    assert_eq!(m.lower_limits(), [-1.0]);
    assert!(m.frame("nope").unwrap_err().to_string().contains("'nope'"));
}
