//! One scenario run: the loop of controller (PLACEHOLDER), reduced plant,
//! disturbances, telemetry, fall detection and summary.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use indicatif::ProgressBar;
use serde::Serialize;
use wbc_core::log::TelemetryLog;
use wbc_core::Model;

use super::plant::{self, Feet, FootPlacement};
use super::scenario::Scenario;
use super::support::Polygon;
use crate::exit::CliError;
use crate::reference::Reference;

/// Control period, s.
const DT: f64 = 1e-3;

/// PLACEHOLDER geometry, until the feet come from the controller
/// configuration (sensor positions) and the model's kinematics (foot
/// placements): HOAP-3's sensors (shared/hoap3/figures.md section 3), feet
/// side by side as at q = 0, in the right-foot sole frame.
fn placeholder_feet() -> Result<Feet, plant::PlantError> {
    Feet::new(
        FootPlacement {
            origin: [-0.014, 0.083],
            yaw: 0.0,
            fsr: [
                [0.0555, -0.0185],
                [0.0555, 0.0285],
                [-0.0275, -0.0185],
                [-0.0275, 0.0285],
            ],
        },
        FootPlacement {
            origin: [-0.014, 0.005],
            yaw: 0.0,
            fsr: [
                [0.0555, -0.0285],
                [0.0555, 0.0185],
                [-0.0275, -0.0285],
                [-0.0275, 0.0185],
            ],
        },
    )
}

/// PLACEHOLDER initial CoM (HOAP-3 at q = 0, figures.md), until it comes
/// from the model's kinematics at the initial posture.
const PLACEHOLDER_COM0: [f64; 3] = [0.0, 0.044, 0.317];

/// What the controller stands in as, in the summary.
pub const CONTROLLER: &str =
    "placeholder: the CoM follows its reference exactly (no controller yet)";

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Ok,
    Fell,
    Interrupted,
}

/// The fall of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Fall {
    /// s.
    pub t: f64,
    pub cause: String,
}

/// `summary.json` of a run.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    pub name: String,
    pub scenario: PathBuf,
    pub status: Status,
    pub fall: Option<Fall>,
    /// Requested, s.
    pub duration_s: f64,
    /// Simulated, s.
    pub simulated_s: f64,
    pub steps: u64,
    pub dt_s: f64,
    pub stabilizer: bool,
    pub reference: Reference,
    pub disturbances: super::scenario::Disturbances,
    pub gains: super::scenario::GainOverrides,
    /// Robot plus payload, kg.
    pub mass_kg: f64,
    /// Smallest stability margins over the run, m.
    pub min_mx: f64,
    pub min_my: f64,
    /// Largest distance between measured and desired ZMP, m.
    pub max_zmp_error: f64,
    /// RMS of the CoM tracking error, m.
    pub rms_com_error: f64,
    /// Steps where the plant could not reproduce the ZMP (clamped to the sensors).
    pub zmp_clamped_steps: u64,
    pub wall_s: f64,
    pub mcap: PathBuf,
    pub controller: &'static str,
}

/// A small deterministic normal generator (SplitMix64 and Box-Muller), so
/// that a seed gives the same noise everywhere.
struct Noise {
    state: u64,
    spare: Option<f64>,
}

impl Noise {
    fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // In (0, 1]: never 0, for the logarithm.
        ((z >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let a = std::f64::consts::TAU * self.uniform();
        self.spare = Some(r * a.sin());
        r * a.cos()
    }
}

fn io_error(context: &str, e: impl std::fmt::Display) -> CliError {
    CliError::runtime(format!("{context}: {e}"))
}

fn sub3(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Second finite difference of the last three positions.
fn accel(c: &[[f64; 3]; 3], k: u64) -> [f64; 3] {
    if k < 2 {
        return [0.0; 3];
    }
    let mut a = [0.0; 3];
    for (i, a) in a.iter_mut().enumerate() {
        *a = (c[2][i] - 2.0 * c[1][i] + c[0][i]) / (DT * DT);
    }
    a
}

/// Runs one scenario; writes `run.mcap` and `summary.json` into `dir`.
pub fn simulate(
    scenario: &Scenario,
    model: &Model,
    dir: &Path,
    progress: &ProgressBar,
    stop: &AtomicBool,
) -> Result<RunSummary, CliError> {
    let wall = Instant::now();
    std::fs::create_dir_all(dir)
        .map_err(|e| io_error(&format!("cannot create {}", dir.display()), e))?;
    let mcap = dir.join("run.mcap");
    let joints: Vec<&str> = model.joint_names().iter().map(String::as_str).collect();
    let mut log = TelemetryLog::create(&mcap, &joints, &["com"])
        .map_err(|e| io_error("cannot create the MCAP log", e))?;

    let feet = placeholder_feet().map_err(|e| CliError::bad_input(format!("feet: {e}")))?;
    let support = Polygon::hull(&feet.sensors());
    let sensors = feet.sensors();
    let [centre_l, centre_r] = feet.centres();
    let mid = [
        0.5 * (centre_r[0] + centre_l[0]),
        0.5 * (centre_r[1] + centre_l[1]),
    ];

    let d = &scenario.disturbances;
    let robot_mass = model.total_mass();
    let (payload_mass, payload_pos) = d
        .payload
        .as_ref()
        .map_or((0.0, [0.0; 3]), |p| (p.mass, p.position));
    let mass = robot_mass + payload_mass;
    let com_offset = d.com_offset.unwrap_or([0.0; 3]);
    let [roll, pitch] = d.ground_tilt_deg.unwrap_or([0.0; 2]).map(f64::to_radians);
    let mut noise = d
        .sensor_noise
        .as_ref()
        .map(|n| (Noise::new(n.seed), n.std_n));

    let steps = (scenario.duration / DT).round() as u64;
    let q0 = vec![0.0; model.nq()];
    let mut reference_hist = [PLACEHOLDER_COM0; 3];
    let mut real_hist = [PLACEHOLDER_COM0; 3];
    let mut status = Status::Ok;
    let mut fall = None;
    let (mut min_mx, mut min_my) = (f64::INFINITY, f64::INFINITY);
    let mut max_zmp_error: f64 = 0.0;
    let mut com_sq = 0.0;
    let mut clamped_steps = 0;
    let mut done = 0;
    let log_err = |e| io_error("MCAP log", e);

    for k in 0..steps {
        if stop.load(Ordering::Relaxed) {
            status = Status::Interrupted;
            break;
        }
        let t = k as f64 * DT;
        let c_ref = scenario.reference.com(t, &PLACEHOLDER_COM0, &mid);

        // PLACEHOLDER: here the controller steps (q_cmd from q, the 8 forces
        // and t), the ideal servos apply q <- q_cmd, and the CoM comes from
        // the model's kinematics at q. Until then the CoM follows its
        // reference exactly, and the joints stay at q0.
        let c_model = c_ref;

        // The real robot: the CoM is off the model's, a payload adds mass.
        let off = [
            c_model[0] + com_offset[0],
            c_model[1] + com_offset[1],
            c_model[2] + com_offset[2],
        ];
        let mut c_real = [0.0; 3];
        for i in 0..3 {
            c_real[i] = (robot_mass * off[i] + payload_mass * payload_pos[i]) / mass;
        }
        reference_hist = [reference_hist[1], reference_hist[2], c_ref];
        real_hist = [real_hist[1], real_hist[2], c_real];
        let a_real = accel(&real_hist, k);
        let a_ref = accel(&reference_hist, k);

        // A tilted ground under a CoM kept vertical: a ZMP bias h tan(angle).
        let h = c_real[2];
        let bias = [h * pitch.tan(), -h * roll.tan()];
        let out = plant::fsr_forces(&c_real, &a_real, &feet, mass, &bias)
            .map_err(|e| CliError::runtime(format!("plant at t = {t} s: {e}")))?;
        let mut forces = out.forces;
        if let Some((rng, std_n)) = noise.as_mut() {
            for f in &mut forces {
                *f = (*f + *std_n * rng.normal()).max(0.0);
            }
        }
        if out.clamped {
            clamped_steps += 1;
        }

        let nan2 = [f64::NAN; 2];
        let measured = plant::cop_of(&forces, &sensors).unwrap_or(nan2);
        let left = plant::cop_of(&forces[..4], &sensors[..4]).unwrap_or(nan2);
        let right = plant::cop_of(&forces[4..], &sensors[4..]).unwrap_or(nan2);
        let desired = plant::cart_table_zmp(&c_ref, &a_ref);
        let zmp_error =
            ((measured[0] - desired[0]).powi(2) + (measured[1] - desired[1]).powi(2)).sqrt();
        if zmp_error.is_finite() {
            max_zmp_error = max_zmp_error.max(zmp_error);
        }
        let [mx, my] = support.margins(&measured);
        min_mx = min_mx.min(mx);
        min_my = min_my.min(my);
        let com_error = sub3(&c_ref, &c_real);
        com_sq += com_error.iter().map(|e| e * e).sum::<f64>();

        log.joint_state(t, &q0, &q0).map_err(log_err)?;
        log.com(t, &c_ref, &c_real).map_err(log_err)?;
        log.zmp(t, &desired, &measured, &left, &right)
            .map_err(log_err)?;
        log.task_errors(t, &[&com_error]).map_err(log_err)?;
        log.margins(t, mx, my, min_mx, min_my).map_err(log_err)?;
        done = k + 1;
        if k % 100 == 0 {
            progress.set_position(k);
        }

        // The cart-table tips once its ZMP leaves the support polygon.
        if !support.contains(&out.zmp) {
            status = Status::Fell;
            fall = Some(Fall {
                t,
                cause: format!(
                    "the ZMP ({:.4}, {:.4}) m left the support polygon",
                    out.zmp[0], out.zmp[1]
                ),
            });
            break;
        }
    }
    log.finish().map_err(log_err)?;
    progress.set_position(done);

    let summary = RunSummary {
        name: scenario.name.clone(),
        scenario: scenario.file.clone(),
        status,
        fall,
        duration_s: scenario.duration,
        simulated_s: done as f64 * DT,
        steps: done,
        dt_s: DT,
        stabilizer: scenario.stabilizer,
        reference: scenario.reference.clone(),
        disturbances: scenario.disturbances.clone(),
        gains: scenario.gains.clone(),
        mass_kg: mass,
        min_mx: if done > 0 { min_mx } else { f64::NAN },
        min_my: if done > 0 { min_my } else { f64::NAN },
        max_zmp_error,
        rms_com_error: if done > 0 {
            (com_sq / done as f64).sqrt()
        } else {
            0.0
        },
        zmp_clamped_steps: clamped_steps,
        wall_s: wall.elapsed().as_secs_f64(),
        mcap,
        controller: CONTROLLER,
    };
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| io_error("cannot encode summary.json", e))?;
    let path = dir.join("summary.json");
    std::fs::write(&path, json + "\n")
        .map_err(|e| io_error(&format!("cannot write {}", path.display()), e))?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_seeded_and_standard() {
        let mut a = Noise::new(7);
        let mut b = Noise::new(7);
        let xs: Vec<f64> = (0..20_000).map(|_| a.normal()).collect();
        assert!(xs
            .iter()
            .zip((0..20_000).map(|_| b.normal()))
            .all(|(x, y)| *x == y));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }

    #[test]
    fn placeholder_feet_are_valid() {
        assert!(placeholder_feet().is_ok());
    }
}
