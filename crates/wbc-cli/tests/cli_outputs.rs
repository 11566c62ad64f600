//! `wbc` from an empty folder: the default model, runtime errors (exit 4) in
//! one line, and MCAP logs stamped with the wall clock.

use std::process::{Command, Output};
use std::time::{SystemTime, UNIX_EPOCH};

type TestResult = Result<(), Box<dyn std::error::Error>>;

fn wbc_in(dir: &std::path::Path, args: &[&str]) -> Result<Output, std::io::Error> {
    Command::new(env!("CARGO_BIN_EXE_wbc"))
        .current_dir(dir)
        .args(args)
        .output()
}

fn now_ns() -> Result<u64, Box<dyn std::error::Error>> {
    Ok(u64::try_from(
        SystemTime::now().duration_since(UNIX_EPOCH)?.as_nanos(),
    )?)
}

#[test]
fn an_unwritable_log_is_a_one_line_runtime_error() -> TestResult {
    let dir = tempfile::tempdir()?;
    let log = dir.path().join("no-such-folder").join("bench.mcap");
    let o = wbc_in(
        dir.path(),
        &[
            "bench",
            "--duration",
            "100ms",
            "--mcap",
            &log.display().to_string(),
        ],
    )?;
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(4), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains(&log.display().to_string()), "{err}");
    Ok(())
}

#[test]
fn bench_from_an_empty_folder_logs_wall_clock_times() -> TestResult {
    let dir = tempfile::tempdir()?;
    let before = now_ns()?;
    let o = wbc_in(
        dir.path(),
        &["bench", "--duration", "200ms", "--mcap", "bench.mcap"],
    )?;
    let after = now_ns()?;
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let bytes = std::fs::read(dir.path().join("bench.mcap"))?;
    let times: Vec<u64> = mcap::MessageStream::new(&bytes)?
        .filter_map(Result::ok)
        .filter(|m| m.channel.topic == "/com")
        .map(|m| m.log_time)
        .collect();
    assert!(times.len() >= 150, "{} messages", times.len());
    assert!(times.windows(2).all(|w| w[1] > w[0]), "increasing");
    let (first, last) = (times[0], times[times.len() - 1]);
    assert!(
        before <= first && last <= after,
        "{before} <= {first} .. {last} <= {after}"
    );
    Ok(())
}
