//! `wbc model`: what a URDF loads as: joints and their limits, frames, mass
//! and the centre of mass at q = 0.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;
use wbc_core::kinematics::forward_kinematics;

use crate::exit::CliError;
use crate::inputs;

#[derive(Debug, Args)]
pub struct ModelArgs {
    /// Robot model (URDF).
    #[arg(value_name = "URDF")]
    pub urdf: PathBuf,
    /// Print one JSON object instead of the text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct JointInfo {
    index: usize,
    name: String,
    /// rad (m for a prismatic joint).
    lower: f64,
    upper: f64,
}

#[derive(Debug, Serialize)]
struct ModelInfo {
    name: String,
    file: PathBuf,
    dof: usize,
    joints: Vec<JointInfo>,
    frames: Vec<String>,
    /// kg.
    total_mass: f64,
    /// In the root link frame at q = 0, m.
    com_at_zero: [f64; 3],
}

/// Prints the model's summary.
pub fn run(args: &ModelArgs) -> Result<(), CliError> {
    let model = inputs::load_model(&args.urdf)?;
    let mut data = wbc_core::Data::new(&model);
    let q = vec![0.0; model.nq()];
    forward_kinematics(&model, &mut data, &q)
        .map_err(|e| CliError::bad_input(format!("model {}: {e}", args.urdf.display())))?;
    let c = wbc_core::com::com(&data, None);
    let joints = model
        .joint_names()
        .iter()
        .zip(model.lower_limits().iter().zip(model.upper_limits()))
        .enumerate()
        .map(|(index, (name, (lower, upper)))| JointInfo {
            index,
            name: name.clone(),
            lower: *lower,
            upper: *upper,
        })
        .collect();
    let info = ModelInfo {
        name: model.name.clone(),
        file: args.urdf.clone(),
        dof: model.nq(),
        joints,
        frames: model.frame_names().map(str::to_string).collect(),
        total_mass: model.total_mass(),
        com_at_zero: [c.x, c.y, c.z],
    };
    let mut out = String::new();
    if args.json {
        out = serde_json::to_string_pretty(&info)
            .map_err(|e| CliError::runtime(format!("cannot encode the model summary: {e}")))?;
        out.push('\n');
    } else {
        let _ = writeln!(out, "model {} ({})", info.name, info.file.display());
        let _ = writeln!(out, "dof: {}", info.dof);
        let _ = writeln!(out, "total mass: {:.4} kg", info.total_mass);
        let _ = writeln!(
            out,
            "CoM at q = 0 (root frame): [{:.5}, {:.5}, {:.5}] m",
            c.x, c.y, c.z
        );
        let _ = writeln!(out, "joints (index, name, lower, upper):");
        for j in &info.joints {
            let _ = writeln!(
                out,
                "  {:>2}  {:<24} {:>9.4} {:>9.4}",
                j.index, j.name, j.lower, j.upper
            );
        }
        let _ = writeln!(out, "frames ({}):", info.frames.len());
        for f in &info.frames {
            let _ = writeln!(out, "  {f}");
        }
    }
    // A closed pipe (`wbc model ... | head`) is not an error.
    let _ = std::io::stdout().lock().write_all(out.as_bytes());
    Ok(())
}
