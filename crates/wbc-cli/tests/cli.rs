//! The `wbc` binary from the outside: exit codes, error messages, outputs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

type TestResult = Result<(), Box<dyn std::error::Error>>;

fn wbc(args: &[&str]) -> Result<Output, std::io::Error> {
    Command::new(env!("CARGO_BIN_EXE_wbc")).args(args).output()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn model() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/hoap3.urdf")
}

/// A folder with a config file and a scenario file of `body` appended to a
/// valid head; returns the folder and the scenario's path.
fn scenario(head: bool, body: &str) -> Result<(tempfile::TempDir, PathBuf), std::io::Error> {
    let dir = tempfile::tempdir()?;
    std::fs::copy(
        model().with_extension("toml"),
        dir.path().join("controller.toml"),
    )?;
    // HOAP-3's postures beside its configuration, as in models/.
    std::fs::copy(
        model().with_extension("robot.toml"),
        dir.path().join("controller.robot.toml"),
    )?;
    let mut text = String::new();
    if head {
        text.push_str(&format!(
            "name = \"run1\"\nduration = 0.5\nmodel = {:?}\nconfig = \"controller.toml\"\nstabilizer = false\n",
            model().display().to_string()
        ));
    }
    text.push_str(body);
    let file = dir.path().join("scenario.toml");
    std::fs::write(&file, text)?;
    Ok((dir, file))
}

fn run_scenario(file: &Path, out: &Path) -> Result<Output, std::io::Error> {
    wbc(&[
        "run",
        &file.display().to_string(),
        "--out",
        &out.display().to_string(),
    ])
}

fn assert_bad_input(o: &Output, file: &Path, line: usize, field: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(3), "exit code; stderr: {err}");
    let place = format!("{}:{line}:", file.display());
    assert!(err.contains(&place), "no {place} in: {err}");
    let field = format!("field `{field}`");
    assert!(err.contains(&field), "no {field} in: {err}");
    assert_eq!(err.lines().count(), 1, "one message: {err}");
}

#[test]
fn missing_field() -> TestResult {
    let (_dir, file) = scenario(false, "name = \"a\"\nmodel = \"x\"\n")?;
    let o = run_scenario(&file, &file.with_extension("out"))?;
    assert_bad_input(&o, &file, 1, "duration");
    assert!(stderr(&o).contains("missing field"), "{}", stderr(&o));

    let (_dir, file) = scenario(true, "[disturbances]\npayload = { mass = 0.5 }\n")?;
    let o = run_scenario(&file, &file.with_extension("out"))?;
    assert_bad_input(&o, &file, 7, "disturbances.payload.position");
    Ok(())
}

#[test]
fn wrong_type() -> TestResult {
    let (_dir, file) = scenario(
        true,
        "[reference]\nkind = \"sine\"\namplitude = \"large\"\n",
    )?;
    let o = run_scenario(&file, &file.with_extension("out"))?;
    assert_bad_input(&o, &file, 8, "reference.amplitude");
    assert!(stderr(&o).contains("expected f64"), "{}", stderr(&o));
    Ok(())
}

#[test]
fn unknown_key() -> TestResult {
    let (_dir, file) = scenario(true, "[disturbances]\nground_tilt = [0.0, 5.0]\n")?;
    let o = run_scenario(&file, &file.with_extension("out"))?;
    assert_bad_input(&o, &file, 7, "disturbances.ground_tilt");
    assert!(
        stderr(&o).contains("ground_tilt_deg"),
        "lists the known keys: {}",
        stderr(&o)
    );
    Ok(())
}

#[test]
fn unreadable_file() -> TestResult {
    let dir = tempfile::tempdir()?;
    let file = dir.path().join("nowhere.toml");
    let o = run_scenario(&file, &dir.path().join("out"))?;
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains(&file.display().to_string()), "{err}");
    assert!(err.contains("cannot read"), "{err}");
    Ok(())
}

#[test]
fn bad_model_and_config() -> TestResult {
    let (dir, file) = scenario(true, "")?;
    std::fs::write(dir.path().join("controller.toml"), "dt = = 1\n")?;
    let o = run_scenario(&file, &dir.path().join("out"))?;
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("controller.toml:1"), "{err}");

    let (dir, file) = scenario(false, "name = \"m\"\nduration = 1.0\nmodel = \"robot.urdf\"\nconfig = \"controller.toml\"\nstabilizer = false\n")?;
    std::fs::write(
        dir.path().join("robot.urdf"),
        "<robot name=\"r\"><link name=\"a\"/>",
    )?;
    let o = run_scenario(&file, &dir.path().join("out"))?;
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("robot.urdf"), "{err}");
    Ok(())
}

#[test]
fn usage_errors_exit_2() -> TestResult {
    assert_eq!(wbc(&["run"])?.status.code(), Some(2));
    assert_eq!(
        wbc(&["bench", "--duration", "soon"])?.status.code(),
        Some(2)
    );
    assert_eq!(wbc(&["bench", "--fifo", "120"])?.status.code(), Some(2));
    let help = wbc(&["--help"])?;
    assert_eq!(help.status.code(), Some(0));
    let text = String::from_utf8_lossy(&help.stdout);
    for code in [
        "0  ok",
        "1  a run failed",
        "2  usage",
        "3  bad input",
        "4  runtime",
    ] {
        assert!(text.contains(code), "{code} not in --help: {text}");
    }
    Ok(())
}

#[test]
fn runs_write_summary_log_and_table() -> TestResult {
    let (dir, ok) = scenario(
        true,
        "[disturbances]\nsensor_noise = { std_n = 0.2, seed = 3 }\n",
    )?;
    let falls = dir.path().join("falls.toml");
    std::fs::write(
        &falls,
        format!(
            "name = \"falls\"\nduration = 30.0\nmodel = {:?}\nconfig = \"controller.toml\"\nstabilizer = false\n\
             [reference]\nkind = \"sine\"\namplitude = 0.0\ngrowth = 0.01\n",
            model().display().to_string()
        ),
    )?;
    let out = dir.path().join("out");
    let o = wbc(&[
        "run",
        &ok.display().to_string(),
        &falls.display().to_string(),
        "--jobs",
        "2",
        "--out",
        &out.display().to_string(),
    ])?;
    assert_eq!(o.status.code(), Some(1), "one run fell: {}", stderr(&o));

    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run1/summary.json"))?)?;
    assert_eq!(summary["status"], "ok");
    assert_eq!(summary["steps"], 500);
    // The summary names the stack the configuration declares, not a fixed text.
    assert_eq!(
        summary["controller"],
        "wbc_core::Controller with the ZMP stabilizer, stack: \
         relative_feet_pose > com > body_orientation > joint_limits"
    );
    let fell: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("falls/summary.json"))?)?;
    assert_eq!(fell["status"], "fell");
    assert!(
        fell["fall"]["t"]
            .as_f64()
            .is_some_and(|t| t > 0.5 && t < 30.0),
        "{fell}"
    );

    let bytes = std::fs::read(out.join("run1/run.mcap"))?;
    let mut zmp = 0;
    for m in mcap::MessageStream::new(&bytes)? {
        if m?.channel.topic == "/zmp" {
            zmp += 1;
        }
    }
    assert_eq!(zmp, 500);

    let csv = std::fs::read_to_string(out.join("summary.csv"))?;
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3, "{csv}");
    assert!(lines[0].starts_with("name,status,"));
    assert!(
        lines[1].starts_with("run1,ok,") && lines[2].starts_with("falls,fell,"),
        "{csv}"
    );
    Ok(())
}

#[test]
fn duplicate_names_are_refused() -> TestResult {
    let (dir, a) = scenario(true, "")?;
    let b = dir.path().join("copy.toml");
    std::fs::copy(&a, &b)?;
    let o = wbc(&[
        "run",
        &a.display().to_string(),
        &b.display().to_string(),
        "--out",
        &dir.path().join("o").display().to_string(),
    ])?;
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("field `name`") && err.contains("copy.toml:1"),
        "{err}"
    );
    Ok(())
}

#[test]
fn bench_json_has_the_documented_keys() -> TestResult {
    let dir = tempfile::tempdir()?;
    let log = dir.path().join("bench.mcap");
    let o = wbc(&[
        "bench",
        "--duration",
        "1s",
        "--json",
        "--mcap",
        &log.display().to_string(),
    ])?;
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout)?;
    for hist in ["step_ns", "wake_jitter_ns"] {
        for key in ["p50", "p90", "p99", "p999", "max"] {
            assert!(v[hist][key].is_u64(), "{hist}.{key} in {v}");
        }
        assert!(v[hist]["p50"].as_u64() <= v[hist]["max"].as_u64());
    }
    assert!(v["deadline_misses"].is_u64());
    assert!(v["allocations_per_step"].is_number());
    assert_eq!(v["steps"], 1000);
    assert_eq!(v["rate_hz"], 1000.0);
    assert!(v["duration_s"].as_f64().is_some_and(|d| d >= 0.99), "{v}");

    let dropped = v["telemetry_dropped"].as_u64().unwrap_or(u64::MAX);
    let bytes = std::fs::read(&log)?;
    let joint_states = mcap::MessageStream::new(&bytes)?
        .filter(|m| m.as_ref().is_ok_and(|m| m.channel.topic == "/joint_state"))
        .count() as u64;
    assert_eq!(joint_states + dropped, 1000);
    Ok(())
}

#[test]
fn killed_bench_leaves_a_readable_log() -> TestResult {
    let dir = tempfile::tempdir()?;
    let log = dir.path().join("killed.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args([
            "bench",
            "--duration",
            "30s",
            "--json",
            "--mcap",
            &log.display().to_string(),
        ])
        .stdout(std::process::Stdio::null())
        .spawn()?;
    std::thread::sleep(std::time::Duration::from_millis(1500));
    child.kill()?; // SIGKILL: no chance to finish the file
    child.wait()?;
    let bytes = std::fs::read(&log)?;
    let stream =
        mcap::MessageStream::new_with_options(&bytes, mcap::read::Options::IgnoreEndMagic.into())?;
    let mut n = 0u64;
    for m in stream {
        if m.is_err() {
            break;
        }
        n += 1;
    }
    // About 1.5 s of 2 messages per step, less the last 100 ms at most.
    assert!(n > 1000, "only {n} messages survived");
    // `wbc log recover` rewrites them into a complete, indexed file.
    let fixed = dir.path().join("recovered.mcap");
    let o = wbc(&[
        "log",
        "recover",
        &log.display().to_string(),
        &fixed.display().to_string(),
    ])?;
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("{n} messages, ")));
    let bytes = std::fs::read(&fixed)?;
    let summary = mcap::Summary::read(&bytes)?.ok_or("no summary")?;
    assert_eq!(summary.stats.ok_or("no statistics")?.message_count, n);
    assert_eq!(mcap::MessageStream::new(&bytes)?.count() as u64, n);
    // Not a log: exit 3 naming the file.
    let o = wbc(&[
        "log",
        "recover",
        &model().display().to_string(),
        &fixed.display().to_string(),
    ])?;
    assert_eq!(o.status.code(), Some(3));
    assert!(stderr(&o).contains("not an MCAP file"), "{}", stderr(&o));
    Ok(())
}

#[test]
fn interrupted_bench_finishes_its_log() -> TestResult {
    let dir = tempfile::tempdir()?;
    let log = dir.path().join("sigint.mcap");
    let child = Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args([
            "bench",
            "--duration",
            "30s",
            "--json",
            "--mcap",
            &log.display().to_string(),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()?;
    // Long enough for the handler to be installed even on a loaded machine.
    std::thread::sleep(std::time::Duration::from_millis(1500));
    // SAFETY: kill with a pid we own and a valid signal.
    let rc = unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    assert_eq!(rc, 0);
    let o = child.wait_with_output()?;
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout)?;
    let steps = v["steps"].as_u64().unwrap_or(0);
    assert!(steps > 0 && steps < 30_000, "{v}");
    // A finished file: the strict reader and the summary both work.
    let bytes = std::fs::read(&log)?;
    assert!(mcap::Summary::read(&bytes)?.is_some());
    assert!(mcap::MessageStream::new(&bytes)?.all(|m| m.is_ok()));
    Ok(())
}

#[test]
fn model_prints_joints_mass_and_com() -> TestResult {
    let o = wbc(&["model", &model().display().to_string(), "--json"])?;
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout)?;
    assert_eq!(v["dof"], 26);
    assert_eq!(v["joints"].as_array().map(Vec::len), Some(26));
    let mass = v["total_mass"].as_f64().unwrap_or(0.0);
    assert!((mass - 8.8024).abs() < 1e-4, "{mass}");
    assert!(v["com_at_zero"].as_array().is_some_and(|c| c.len() == 3));
    let frames: Vec<&str> = v["frames"]
        .as_array()
        .map(|f| f.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    for f in ["R_FOOT", "L_FOOT", "WAIST"] {
        assert!(frames.contains(&f), "{f} in {frames:?}");
    }
    let knee = &v["joints"]
        .as_array()
        .and_then(|j| j.iter().find(|j| j["name"] == "R_LFE_R_KN_joint"))
        .cloned()
        .unwrap_or(Value::Null);
    assert!(knee["lower"].as_f64() < knee["upper"].as_f64(), "{knee}");

    let text = wbc(&["model", &model().display().to_string()])?;
    assert_eq!(text.status.code(), Some(0));
    let out = String::from_utf8_lossy(&text.stdout);
    assert!(
        out.contains("dof: 26") && out.contains("8.8024 kg"),
        "{out}"
    );

    let bad = wbc(&["model", "/nonexistent/robot.urdf"])?;
    assert_eq!(bad.status.code(), Some(3));
    Ok(())
}

#[test]
fn bench_runs_the_controller_without_allocating() -> TestResult {
    let o = wbc(&["bench", "--duration", "1s", "--json", "--reference", "walk"])?;
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout)?;
    assert_eq!(v["allocations_per_step"], 0.0, "{v}");
    assert_eq!(v["allocations"], 0, "{v}");
    assert!(
        v["workload"]
            .as_str()
            .is_some_and(|w| w.starts_with("wbc_core::Controller::step")),
        "{v}"
    );
    Ok(())
}

/// The shipped walking scenarios (experiments 3 and 4, with and without the
/// stabilizer) walk to their end on the reduced plant, feet lifted.
#[test]
fn shipped_walking_scenarios_walk_to_the_end() -> TestResult {
    let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let names = [
        "walk_slope_on",
        "walk_slope_off",
        "walk_payload_on",
        "walk_payload_off",
    ];
    let out = tempfile::tempdir()?;
    let mut args = vec!["run".to_string()];
    for name in names {
        args.push(scenarios.join(format!("{name}.toml")).display().to_string());
    }
    args.extend(["--jobs".into(), "2".into(), "--out".into()]);
    args.push(out.path().display().to_string());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = wbc(&args)?;
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for name in names {
        let s: Value = serde_json::from_str(&std::fs::read_to_string(
            out.path().join(name).join("summary.json"),
        )?)?;
        assert_eq!(s["status"], "ok", "{name}: {s}");
        // A third of the time or more on one foot: it walked.
        let single = s["single_support_steps"].as_f64().unwrap_or(0.0);
        let steps = s["steps"].as_f64().unwrap_or(f64::INFINITY);
        assert!(single > steps / 3.0, "{name}: {single} of {steps} steps");
    }
    Ok(())
}

#[test]
fn an_empty_scenario_names_its_missing_field() -> TestResult {
    let (dir, file) = scenario(false, "")?;
    let o = run_scenario(&file, &dir.path().join("out"))?;
    assert_bad_input(&o, &file, 1, "name");
    Ok(())
}

#[test]
fn an_extra_array_entry_is_refused() -> TestResult {
    let (dir, file) = scenario(true, "[disturbances]\nground_tilt_deg = [0.0, 1.0, 2.0]\n")?;
    let o = run_scenario(&file, &dir.path().join("out"))?;
    assert_bad_input(&o, &file, 7, "disturbances.ground_tilt_deg");
    assert!(stderr(&o).contains("invalid length 3"), "{}", stderr(&o));
    Ok(())
}

#[test]
fn too_many_jobs_are_capped_with_a_note() -> TestResult {
    let (dir, file) = scenario(true, "")?;
    let out = dir.path().join("out");
    let o = wbc(&[
        "run",
        &file.display().to_string(),
        "-j",
        "65535",
        "--out",
        &out.display().to_string(),
    ])?;
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--jobs 65535 capped to 1"),
        "{}",
        stderr(&o)
    );
    Ok(())
}

#[test]
fn reference_times_that_would_overflow_are_refused() -> TestResult {
    for (field, value) in [("period", "1e-320"), ("start_ramp", "1e308")] {
        let body = format!("[reference]\nkind = \"walk\"\n{field} = {value}\n");
        let (dir, file) = scenario(true, &body)?;
        let o = run_scenario(&file, &dir.path().join("out"))?;
        assert_bad_input(&o, &file, 8, &format!("reference.{field}"));
    }
    Ok(())
}

#[test]
fn errors_in_tables_cite_the_field_line() -> TestResult {
    let cases = [
        (
            "[gains]\ncom = 0.01\njoint_limits = 2.0\n",
            8,
            "gains.joint_limits",
        ),
        (
            "[disturbances]\ntilt_ramp = 1.0\ntilt_start = -1.0\n",
            8,
            "disturbances.tilt_start",
        ),
        (
            "[disturbances]\n\nsensor_noise = { seed = 1, std_n = -0.3 }\n",
            8,
            "disturbances.sensor_noise.std_n",
        ),
    ];
    for (body, line, field) in cases {
        let (dir, file) = scenario(true, body)?;
        let o = run_scenario(&file, &dir.path().join("out"))?;
        assert_bad_input(&o, &file, line, field);
    }
    Ok(())
}

#[test]
fn an_unknown_payload_link_is_bad_input() -> TestResult {
    let body =
        "[disturbances]\npayload = { mass = 0.5, position = [0.0, 0.0, 0.0], link = \"NOPE\" }\n";
    let (dir, file) = scenario(true, body)?;
    let o = run_scenario(&file, &dir.path().join("out"))?;
    // Its line too: the payload is on line 7, after the 5 lines of the head.
    assert_bad_input(&o, &file, 7, "disturbances.payload.link");
    assert!(stderr(&o).contains("has no link 'NOPE'"), "{}", stderr(&o));
    Ok(())
}

#[test]
fn a_posture_outside_its_joints_limits_is_bad_input() -> TestResult {
    // The wrist's -30 degrees written in degrees: refused before any run,
    // naming the description, its table and the joint (it ran, clamped).
    let (dir, file) = scenario(true, "[reference]\nkind = \"stance\"\n")?;
    let robot = dir.path().join("controller.robot.toml");
    let text = std::fs::read_to_string(&robot)?;
    assert!(text.contains("R_EB_R_WR_joint = -0.523599"));
    std::fs::write(
        &robot,
        text.replace("R_EB_R_WR_joint = -0.523599", "R_EB_R_WR_joint = -30.0"),
    )?;
    let out = dir.path().join("out");
    let o = run_scenario(&file, &out)?;
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains(&format!("robot description {}", robot.display())),
        "{err}"
    );
    assert!(
        err.contains("'postures.rest.R_EB_R_WR_joint': -30 is outside the joint's limits"),
        "{err}"
    );
    assert!(!out.exists(), "nothing ran");
    Ok(())
}

#[test]
fn a_walk_default_of_the_description_out_of_range_is_bad_input() -> TestResult {
    // A [sim.walk] step length of 2e6 m in the description, no step length in
    // the scenario: refused at the reference (it was a runtime error).
    let dir = tempfile::tempdir()?;
    for ext in ["urdf", "toml"] {
        std::fs::copy(
            model().with_extension(ext),
            dir.path().join(format!("hoap3.{ext}")),
        )?;
    }
    let text = std::fs::read_to_string(model().with_extension("robot.toml"))?;
    let line = text
        .lines()
        .find(|l| l.starts_with("step_length = "))
        .ok_or("no [sim.walk] step_length")?;
    std::fs::write(
        dir.path().join("hoap3.robot.toml"),
        text.replace(line, "step_length = 2e6"),
    )?;
    let file = dir.path().join("s.toml");
    std::fs::write(
        &file,
        "name = \"w\"\nduration = 0.5\nrobot = \"hoap3.robot.toml\"\n[reference]\nkind = \"walk\"\n",
    )?;
    let o = run_scenario(&file, &dir.path().join("out"))?;
    assert_bad_input(&o, &file, 5, "reference.step_length");
    assert!(
        stderr(&o).contains("[sim.walk] default) is out of range"),
        "{}",
        stderr(&o)
    );
    Ok(())
}

#[test]
fn sigterm_stops_capped_workers_and_finishes_the_table() -> TestResult {
    let dir = tempfile::tempdir()?;
    std::fs::copy(model().with_extension("toml"), dir.path().join("c.toml"))?;
    std::fs::copy(
        model().with_extension("robot.toml"),
        dir.path().join("c.robot.toml"),
    )?;
    let mut files = Vec::new();
    for k in 0..3 {
        let file = dir.path().join(format!("long{k}.toml"));
        std::fs::write(
            &file,
            format!(
                "name = \"long{k}\"\nduration = 3600.0\nmodel = {:?}\nconfig = \"c.toml\"\nstabilizer = true\n",
                model().display().to_string()
            ),
        )?;
        files.push(file.display().to_string());
    }
    let out = dir.path().join("out");
    let mut args = vec![
        "run".to_owned(),
        "-j".into(),
        "65535".into(),
        "--out".into(),
    ];
    args.push(out.display().to_string());
    args.extend(files);
    let child = Command::new(env!("CARGO_BIN_EXE_wbc"))
        .args(&args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()?;
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()?;
    assert!(kill.success());
    let o = child.wait_with_output()?;
    // Interrupted: exit 130, as wbc-sim's, and every run is in the table.
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let table = std::fs::read_to_string(out.join("summary.csv"))?;
    assert_eq!(table.matches(",interrupted,").count(), 3, "{table}");
    Ok(())
}

fn experiment(robot: &str, name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/experiments")
        .join(robot)
        .join(format!("{name}.toml"))
}

/// The paper's experiments as scenario files (the ones `wbc-sim` runs in
/// MuJoCo) run on the reduced plant where it can model them.
#[test]
fn experiment_files_run_on_the_reduced_plant() -> TestResult {
    let out = tempfile::tempdir()?;
    let files: Vec<String> = ["walk", "stability", "slope"]
        .iter()
        .map(|n| experiment("hoap3", n).display().to_string())
        .collect();
    let mut args = vec!["run"];
    args.extend(files.iter().map(String::as_str));
    let dir = out.path().display().to_string();
    args.extend(["--jobs", "2", "--out", &dir]);
    let o = wbc(&args)?;
    // Experiment 1 grows its sine until the fall: exit code 1.
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let summary = |name: &str| -> Result<Value, Box<dyn std::error::Error>> {
        let text = std::fs::read_to_string(out.path().join(name).join("summary.json"))?;
        Ok(serde_json::from_str(&text)?)
    };
    let walk = summary("walk")?;
    assert_eq!(walk["status"], "ok", "{walk}");
    assert_eq!(walk["steps"], 60_000);
    assert_eq!(walk["title"], "Walking on flat ground for 60 s");
    assert_eq!(walk["stabilizer_variant"], "on");
    // The walking pattern is HOAP-3's [sim.walk].
    assert_eq!(walk["reference"]["period"], 3.0);
    assert_eq!(walk["reference"]["double_support"], 0.5);
    assert_eq!(walk["reference"]["com_drop"], 0.01);
    let single = walk["single_support_steps"].as_f64().unwrap_or(0.0);
    assert!(single > 20_000.0, "{single} steps on one foot");
    let sine = summary("stability")?;
    assert_eq!(sine["status"], "fell", "{sine}");
    let t = sine["fall"]["t"].as_f64().unwrap_or(f64::NAN);
    assert!((1.0..10.0).contains(&t), "fell at {t} s");
    let amplitude = sine["sine_amplitude_m"].as_f64().unwrap_or(f64::NAN);
    assert!((amplitude - 0.01 * sine["simulated_s"].as_f64().unwrap_or(0.0)).abs() < 1e-12);
    let slope = summary("slope")?;
    assert_eq!(slope["status"], "ok", "{slope}");
    assert_eq!(slope["steps"], 16_000);
    assert_eq!(
        slope["disturbances"]["ground_tilt_deg"],
        serde_json::json!([12.0, 0.0])
    );
    Ok(())
}

/// What the reduced plant cannot model is refused by name before any run.
#[test]
fn wbc_run_refuses_a_slope_and_a_urdf_inside_a_python_package() -> TestResult {
    let out = tempfile::tempdir()?;
    let slope = experiment("hoap3", "walk-slope");
    let o = run_scenario(&slope, out.path())?;
    assert_bad_input(&o, &slope, 13, "disturbances.slope");
    assert!(stderr(&o).contains("wbc-sim --scenario"), "{}", stderr(&o));
    let g1 = experiment("g1", "walk");
    let o = run_scenario(&g1, out.path())?;
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("field `robot`") && err.contains("example-robot-data"),
        "{err}"
    );
    assert!(!out.path().join("summary.csv").exists());
    Ok(())
}

/// `stabilizer = "paper"` runs the configuration's printed law.
#[test]
fn the_paper_stabilizer_runs_from_a_scenario() -> TestResult {
    let (dir, file) = scenario(true, "")?;
    let text =
        std::fs::read_to_string(&file)?.replace("stabilizer = false", "stabilizer = \"paper\"");
    std::fs::write(&file, text)?;
    let o = run_scenario(&file, &dir.path().join("out"))?;
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s: Value = serde_json::from_str(&std::fs::read_to_string(
        dir.path().join("out/run1/summary.json"),
    )?)?;
    assert_eq!(
        (&s["stabilizer"], &s["stabilizer_variant"]),
        (&Value::Bool(true), &Value::from("paper"))
    );
    Ok(())
}

#[test]
fn bench_compare_stages_need_the_feature_or_add_up() -> TestResult {
    let o = wbc(&[
        "bench-compare",
        "--model",
        &model().display().to_string(),
        "--config",
        &model().with_extension("toml").display().to_string(),
        "--iterations",
        "1000",
        "--stages",
    ])?;
    if !cfg!(feature = "stage-timing") {
        assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(&o));
        assert!(stderr(&o).contains("stage-timing"), "{}", stderr(&o));
        return Ok(());
    }
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let report: Value = serde_json::from_slice(&o.stdout)?;
    let stages = report["stages"].as_array().ok_or("no stages")?;
    assert_eq!(stages.len(), 14);
    let (mut top, mut hierarchy, mut solve) = (0.0, 0.0, 0.0);
    for s in stages {
        let share = s["share"].as_f64().ok_or("share")?;
        assert!(share > 0.0, "a stage never timed: {s}");
        if s["in_solve"].as_bool() == Some(true) {
            hierarchy += share;
        } else {
            top += share;
        }
        if s["stage"] == "active-set solve" {
            solve = share;
        }
    }
    // Disjoint parts of each step: together at most the whole loop's time.
    assert!(top <= 1.0, "stages add up to {top} of the steps' time");
    assert!(
        hierarchy <= solve,
        "hierarchy {hierarchy} beyond the solve {solve}"
    );
    Ok(())
}

/// A configuration that parses but asks the model for what it lacks (a
/// joint it does not have, a margin wider than a joint's range) is a bad
/// input found before anything runs: exit 3, the config file and the line
/// of the statement setting the field, no output folder.
#[test]
fn what_the_config_asks_of_the_model_is_checked_before_the_run() -> TestResult {
    for (from, to, statement, field) in [
        (
            "\"WAIST_CHEST_joint\",",
            "\"WAIST_CHESTX_joint\",",
            "controlled = [",
            "joints.controlled",
        ),
        (
            "limit_margin = 0.005",
            "limit_margin = 0.5",
            "limit_margin =",
            "solver.limit_margin",
        ),
    ] {
        let (dir, file) = scenario(true, "")?;
        let config = dir.path().join("controller.toml");
        let text = std::fs::read_to_string(&config)?;
        assert!(text.contains(from), "{from}");
        std::fs::write(&config, text.replacen(from, to, 1))?;
        let line = text
            .lines()
            .position(|l| l.starts_with(statement))
            .map(|i| i + 1)
            .ok_or(statement)?;
        let out = dir.path().join("o");
        let o = run_scenario(&file, &out)?;
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(3), "{err}");
        let place = format!("{}:{line}:", config.display());
        assert!(
            err.contains(&place) && err.contains(field),
            "no {place} {field} in {err}"
        );
        assert!(!out.exists(), "{}", out.display());
    }
    Ok(())
}

/// A negative rate or duration is refused by its range, naming the value,
/// not taken for an unknown flag.
#[test]
fn negative_bench_numbers_are_refused_by_their_range() -> TestResult {
    for (flag, value, says) in [
        ("--rate", "-5", "the rate must be"),
        ("--duration", "-1s", "above zero"),
    ] {
        let o = wbc(&["bench", flag, value])?;
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(value) && err.contains(says), "{err}");
        assert!(!err.contains("unexpected argument"), "{err}");
    }
    Ok(())
}
