//! A bounded, seeded mutational fuzzer of the URDF and configuration parsers and
//! of the controller built from what they accept: any panic is a finding.
//!
//! `cargo run -p wbc-core --example fuzz_parsers -- [SECONDS] [SEED]` (10 s, seed 13);
//! exits 1 when an input panics, after printing it.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use wbc_core::{Controller, ControllerConfig, Model};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/");

/// Values that broke parsers and arithmetic before.
const HOSTILE: &[&str] = &[
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "NaN",
    "0",
    "-0",
    "1e999",
    "",
    "[]",
    "true",
    "\"x\"",
    "0.5",
    "10",
    "-1",
    "18446744073709551616",
];

/// One mutation of `text`: a byte flipped, a span removed, repeated or moved,
/// a number replaced by a hostile one, or nesting deepened.
fn mutate(rng: &mut StdRng, text: &str) -> String {
    let mut b = text.as_bytes().to_vec();
    if b.is_empty() {
        return HOSTILE[rng.random_range(0..HOSTILE.len())].to_owned();
    }
    let at = rng.random_range(0..b.len());
    let len = rng.random_range(0..64usize).min(b.len() - at);
    match rng.random_range(0..7) {
        0 => b[at] ^= 1 << rng.random_range(0..8),
        1 => {
            b.drain(at..at + len);
        }
        2 => {
            let span: Vec<u8> = b[at..at + len].to_vec();
            for _ in 0..rng.random_range(1..8) {
                b.splice(at..at, span.iter().copied());
            }
        }
        3 => b.truncate(at),
        4 => {
            // A number replaced by a hostile one.
            let starts: Vec<usize> = (0..b.len())
                .filter(|&i| {
                    (b[i].is_ascii_digit() || b[i] == b'-')
                        && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'.'))
                })
                .collect();
            if starts.is_empty() {
                return String::from_utf8_lossy(&b).into_owned();
            }
            let at = starts[rng.random_range(0..starts.len())];
            let end = b[at..]
                .iter()
                .position(|c| !(c.is_ascii_alphanumeric() || matches!(c, b'.' | b'-' | b'+')))
                .map_or(b.len(), |p| at + p);
            let v = HOSTILE[rng.random_range(0..HOSTILE.len())];
            b.splice(at..end, v.bytes());
        }
        5 => {
            let depth = rng.random_range(1..200);
            let open = "<a>".repeat(depth) + &"</a>".repeat(depth);
            b.splice(at..at, open.bytes());
        }
        _ => {
            let from = rng.random_range(0..b.len());
            let span: Vec<u8> = b[from..from + len.min(b.len() - from)].to_vec();
            b.splice(at..at, span);
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// Everything an accepted input reaches: the model, the configuration, the
/// controller and a few steps.
fn exercise(urdf: &str, toml: &str) {
    let (Ok(model), Ok(cfg)) = (
        Model::from_urdf_str(urdf),
        ControllerConfig::from_toml_str(toml, "fuzz.toml"),
    ) else {
        return;
    };
    let Ok(mut ctrl) = Controller::new(model.clone(), cfg) else {
        return;
    };
    let mut q = vec![0.0; model.nq()];
    for k in 0..3 {
        match ctrl.step(&q, &[10.0; 8], f64::from(k) * 1e-3) {
            Ok(cmd) => {
                let (lo, hi) = (model.lower_limits(), model.upper_limits());
                let inside = cmd
                    .iter()
                    .enumerate()
                    .all(|(i, c)| c.is_finite() && lo[i] <= *c && *c <= hi[i]);
                assert!(inside, "command outside the limits: {cmd:?}");
                q = cmd.to_vec();
            }
            Err(_) => return,
        }
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let seconds: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let seed: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(13);
    let read = |name: &str| std::fs::read_to_string(format!("{ROOT}{name}"));
    let (Ok(urdf), Ok(toml)) = (read("hoap3.urdf"), read("hoap3.toml")) else {
        eprintln!("fuzz_parsers: cannot read models/hoap3.urdf and models/hoap3.toml");
        std::process::exit(2);
    };
    // Findings are reported below, not by the default hook on stderr.
    std::panic::set_hook(Box::new(|_| {}));
    let mut rng = StdRng::seed_from_u64(seed);
    let deadline = Instant::now() + Duration::from_secs(seconds);
    let (mut runs, mut findings) = (0u64, 0u64);
    while Instant::now() < deadline {
        let (mut u, mut t) = (urdf.clone(), toml.clone());
        for _ in 0..rng.random_range(1..4) {
            if rng.random_bool(0.5) {
                u = mutate(&mut rng, &u);
            } else {
                t = mutate(&mut rng, &t);
            }
        }
        runs += 1;
        if catch_unwind(AssertUnwindSafe(|| exercise(&u, &t))).is_err() {
            findings += 1;
            if findings <= 3 {
                let name = std::env::temp_dir().join(format!("wbc-fuzz-finding-{findings}"));
                let _ = std::fs::write(name.with_extension("urdf"), &u);
                let _ = std::fs::write(name.with_extension("toml"), &t);
                eprintln!(
                    "finding {findings}: written to {}.{{urdf,toml}}",
                    name.display()
                );
            }
        }
    }
    println!("fuzz_parsers: {runs} executions in {seconds} s (seed {seed}), {findings} findings");
    if findings > 0 {
        std::process::exit(1);
    }
}
