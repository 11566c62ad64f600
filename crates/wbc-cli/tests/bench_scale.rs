//! `wbc bench-scale` from the outside: the models it lists and writes, the
//! shape of its report, and its errors. No timing is checked here.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use wbc_core::synthetic::{build, Family};

type TestResult = Result<(), Box<dyn std::error::Error>>;

fn wbc(args: &[&str]) -> Result<Output, std::io::Error> {
    Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args(args)
        .env_remove("EXAMPLE_ROBOT_DATA")
        .output()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn manifest(dir: &Path, body: &str) -> Result<PathBuf, std::io::Error> {
    let file = dir.join("models.toml");
    std::fs::write(&file, body)?;
    Ok(file)
}

#[test]
fn the_default_manifest_lists_every_model_and_writes_the_synthetic_files() -> TestResult {
    let dir = tempfile::tempdir()?;
    let urdf_dir = dir.path().join("urdf");
    let manifest = repo().join("benches/scale/models.toml");
    let o = wbc(&[
        "bench-scale",
        "--manifest",
        &manifest.display().to_string(),
        "--list",
        "--urdf-dir",
        &urdf_dir.display().to_string(),
    ])?;
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    let rows: Vec<Vec<&str>> = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let names: Vec<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(
        names,
        [
            "chain-6",
            "chain-12",
            "chain-25",
            "chain-50",
            "chain-100",
            "tree-6",
            "tree-12",
            "tree-25",
            "tree-50",
            "tree-100",
            "humanoid-16",
            "humanoid-25",
            "humanoid-50",
            "humanoid-100",
            "hoap3"
        ]
    );
    // The robots of example-robot-data are skipped, each with a warning.
    let err = text(&o.stderr);
    for robot in ["g1", "talos", "talos-full", "icub"] {
        assert!(err.contains(&format!("robot '{robot}'")), "{err}");
    }
    let hoap3 = &rows[14];
    assert_eq!(&hoap3[1..3], ["robot", "26"]);
    assert_eq!(&hoap3[4..], ["L_FOOT", "R_FOOT", "WAIST", "own"]);
    // Each synthetic file is the generator's text, byte for byte.
    for row in &rows[..14] {
        let family = match row[1] {
            "chain" => Family::Chain,
            "tree" => Family::Tree,
            _ => Family::Humanoid,
        };
        let joints: usize = row[2].parse()?;
        let m = build(family, joints)?;
        assert_eq!(Path::new(row[3]), urdf_dir.join(format!("{}.urdf", row[0])));
        assert_eq!(std::fs::read_to_string(row[3])?, m.urdf);
        assert_eq!(
            &row[4..7],
            [m.left_foot.as_str(), m.right_foot.as_str(), m.body.as_str()]
        );
        let step = if family == Family::Humanoid {
            "synthetic"
        } else {
            "none"
        };
        assert_eq!(row[7], step);
    }
    Ok(())
}

#[test]
fn the_report_has_the_kinematics_of_every_model_and_the_step_of_those_with_feet() -> TestResult {
    let manifest = repo().join("benches/scale/models.toml");
    let o = wbc(&[
        "bench-scale",
        "--manifest",
        &manifest.display().to_string(),
        "--only",
        "tree-12,humanoid-25",
        "--only",
        "hoap3",
        "--iterations",
        "200",
        "--steps",
        "50",
        "--json",
    ])?;
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let r: Value = serde_json::from_str(&text(&o.stdout))?;
    assert_eq!(r["iterations"], 200);
    assert_eq!(r["steps"], 50);
    let models = r["models"].as_array().ok_or("models")?;
    let get = |k: &str, m: &Value| m[k].clone();
    let names: Vec<Value> = models.iter().map(|m| get("name", m)).collect();
    assert_eq!(names, ["tree-12", "humanoid-25", "hoap3"]);
    let joints: Vec<Value> = models.iter().map(|m| get("joints", m)).collect();
    assert_eq!(joints, [12, 25, 26]);
    // Links: the base and one per joint; the humanoid's 4 sole frames; HOAP-3's 42.
    let links: Vec<Value> = models.iter().map(|m| get("links", m)).collect();
    assert_eq!(links, [13, 30, 42]);
    for m in models {
        assert!(m["kinematics_ns"].as_f64().ok_or("ns")? > 0.0);
        assert!(m["kinematics_p99_ns"].as_f64().ok_or("p99")? > 0.0);
    }
    assert!(models[0]["step"].is_null());
    assert_eq!(models[1]["step"]["config"], "synthetic");
    assert_eq!(models[2]["step"]["config"], "own");
    assert_eq!(
        models[1]["frames"],
        serde_json::json!(["l_sole", "r_sole", "pelvis"])
    );
    for m in &models[1..] {
        let s = &m["step"];
        assert!(s["median_ns"].as_f64().ok_or("median")? > 0.0);
        assert!(s["p99_ns"].as_f64().ok_or("p99")? >= s["median_ns"].as_f64().ok_or("m")?);
        assert!(s["resolutions_mean"].as_f64().ok_or("solves")? >= 1.0);
    }
    // The text table names every model.
    let o = wbc(&[
        "bench-scale",
        "--manifest",
        &manifest.display().to_string(),
        "--only",
        "chain-6",
        "--iterations",
        "100",
        "--steps",
        "1",
    ])?;
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let table = text(&o.stdout);
    assert!(
        table
            .lines()
            .nth(1)
            .is_some_and(|l| l.starts_with("chain-6 ")),
        "{table}"
    );
    Ok(())
}

#[test]
fn a_generic_configuration_steps_a_robot_without_its_own() -> TestResult {
    let dir = tempfile::tempdir()?;
    let hoap3 = repo().join("models/hoap3.urdf");
    let file = manifest(
        dir.path(),
        &format!(
            "[[robot]]\nname = \"h\"\nurdf = {:?}\n\
             frames = {{ left_foot = \"L_FOOT\", right_foot = \"R_FOOT\", body = \"WAIST\", \
             left_sensors = \"L_SOLE_ANKLE\", right_sensors = \"R_SOLE_ANKLE\" }}\n\
             sole = [0.108, 0.073]\nposture = {{ R_LFE_R_KN_joint = 0.35, L_LFE_L_KN_joint = 0.35 }}\n",
            hoap3.display().to_string()
        ),
    )?;
    let o = wbc(&[
        "bench-scale",
        "--manifest",
        &file.display().to_string(),
        "--iterations",
        "100",
        "--steps",
        "20",
        "--json",
    ])?;
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let r: Value = serde_json::from_str(&text(&o.stdout))?;
    assert_eq!(r["models"][0]["step"]["config"], "generic");
    assert_eq!(r["models"][0]["joints"], 26);
    Ok(())
}

#[test]
fn bad_manifests_exit_3_with_the_file_and_the_fault() -> TestResult {
    let dir = tempfile::tempdir()?;
    let run = |file: &Path, extra: &[&str]| {
        let f = file.display().to_string();
        let mut args = vec!["bench-scale", "--manifest", f.as_str(), "--list"];
        args.extend_from_slice(extra);
        wbc(&args)
    };
    let hoap3 = repo().join("models/hoap3.urdf").display().to_string();
    let cases: Vec<(String, &[&str], Vec<String>)> = vec![
        (
            "[[robot]]\nname = \"x\"\nurdf = \"no/such.urdf\"\nframes = { left_foot = \"a\", right_foot = \"b\", body = \"c\" }\n".into(),
            &[],
            vec!["no/such.urdf".into(), "No such file".into()],
        ),
        (
            format!("[[robot]]\nname = \"x\"\nurdf = {hoap3:?}\nframes = {{ left_foot = \"L_FOT\", right_foot = \"R_FOOT\", body = \"WAIST\" }}\n"),
            &[],
            vec!["robot 'x'".into(), "L_FOT".into(), "L_FOOT".into()],
        ),
        (
            format!("[[robot]]\nname = \"x\"\nurdf = {hoap3:?}\n"),
            &[],
            vec!["give `frames`".into()],
        ),
        (
            format!("[[robot]]\nname = \"x\"\nurdf = {hoap3:?}\nconfig = \"../missing.toml\"\n"),
            &[],
            vec!["missing.toml".into()],
        ),
        (
            format!("[[robot]]\nname = \"x\"\nurdf = {hoap3:?}\nframes = {{ left_foot = \"L_FOOT\", right_foot = \"R_FOOT\", body = \"WAIST\" }}\nposture = {{ knee = 1.0 }}\n"),
            &[],
            vec!["unknown joint 'knee'".into()],
        ),
        ("[synthetic]\nhumanoid = [12]\n".into(), &[], vec!["16 to 2000 joints, not 12".into()]),
        ("[synthetic]\nchains = [12]\n".into(), &[], vec!["models.toml:".into(), "chains".into()]),
        ("[synthetic]\nchain = [6]\n".into(), &["--only", "chain-7"], vec!["no model named 'chain-7'".into()]),
        (
            "[[robot]]\nname = \"x\"\nurdf = \"$WBC_SCALE_UNSET_VARIABLE/x.urdf\"\n".into(),
            &["--only", "x"],
            vec!["its variable is not set".into()],
        ),
    ];
    for (body, extra, needles) in &cases {
        let file = manifest(dir.path(), body)?;
        let o = run(&file, extra)?;
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{body}: {err}");
        for n in needles {
            assert!(err.contains(n.as_str()), "{body}: no '{n}' in {err}");
        }
    }
    let o = run(&dir.path().join("absent.toml"), &[])?;
    assert_eq!(o.status.code(), Some(3));
    assert!(text(&o.stderr).contains("absent.toml"));
    Ok(())
}
