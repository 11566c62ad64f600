//! Plants: what a closed loop drives.
//!
//! A [`Plant`] is whatever a controller runs against, one control period at a
//! time: it tells the time, the joint positions the controller is given and the
//! 8 force readings (left sole channels 0-3, then right), takes the command,
//! advances one period and says whether, and why, it fell. The loop is the same
//! whatever the plant:
//!
//! ```text
//! loop {
//!     cmd = controller.step(plant.measured_q(), plant.forces(), plant.time())
//!     plant.apply(cmd)
//!     plant.advance()
//!     if plant.fall() is some: stop
//! }
//! ```
//!
//! [`ReducedPlant`] is the reduced cart-table plant of `wbc run`: ideal position
//! servos, rigid flat feet, the cart-table ZMP of the kinematic CoM turned into
//! the 8 readings ([`fsr_forces`]); it falls when that ZMP leaves the support
//! polygon ([`Polygon`]). The MuJoCo plant of `wbc-sim` is the other one, in
//! Python (`wbc.plant.Plant`, the protocol `wbc.plants.PlantProtocol`);
//! docs/plants.md compares the two.

mod disturbances;
mod forces;
pub mod reduced;
mod settle;
mod support;

pub use disturbances::{
    GroundTilt, Noise, PlantDisturbances, MAX_NOISE_N, MAX_OFFSET_M, MAX_PAYLOAD_KG, MAX_TILT_DEG,
    MAX_TILT_TIME_S,
};
pub use forces::{cart_table_zmp, fsr_forces, Feet, FootPlacement, PlantError, PlantOutput, G};
pub use reduced::{Measurement, ReducedError, ReducedPlant, CONTACT_HEIGHT};
pub use settle::{settled_posture, SettleError, SETTLE_STEPS};
pub use support::Polygon;

/// What a closed loop needs from a plant, once per control period.
///
/// A period starts with a measurement ([`time`](Plant::time),
/// [`measured_q`](Plant::measured_q), [`forces`](Plant::forces)), takes a
/// command ([`apply`](Plant::apply)) and ends with [`advance`](Plant::advance),
/// after which [`fall`](Plant::fall) tells whether the plant fell in the period
/// that ended. None of these allocates on the reduced plant.
pub trait Plant {
    /// Why the plant could not take a command or advance.
    type Error: std::error::Error;

    /// The control period, s.
    fn dt(&self) -> f64;

    /// The time of the current period, s.
    fn time(&self) -> f64;

    /// The joint positions the controller is given this period, in the
    /// model's joint order, rad.
    fn measured_q(&self) -> &[f64];

    /// The 8 normal force readings of this period, N: left sole channels 0-3,
    /// then right sole channels 0-3.
    fn forces(&self) -> &[f64; 8];

    /// Takes the controller's command (joint positions, model order, rad) for
    /// this period; a command of the wrong length or not finite is refused.
    fn apply(&mut self, q_cmd: &[f64]) -> Result<(), Self::Error>;

    /// Ends the period: the time moves one period on. The plant first judges
    /// the period's state (a fall is latched, at this period's time); a plant
    /// that has not fallen then measures the new period. A fallen plant
    /// measures no more and stays where it fell: advancing it again does
    /// nothing.
    fn advance(&mut self) -> Result<(), Self::Error>;

    /// The first fall, if the plant fell.
    fn fall(&self) -> Option<&Fall>;
}

/// A plant's fall: when, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fall {
    /// Time of the period in which the plant fell, s.
    pub t: f64,
    pub cause: FallCause,
}

/// Why a plant fell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FallCause {
    /// The ZMP (ground frame, m) left the support polygon of the feet on the
    /// ground (`[left, right]`): the cart-table tips over an edge.
    ZmpLeftSupport { zmp: [f64; 2], contact: [bool; 2] },
}

impl std::fmt::Display for FallCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FallCause::ZmpLeftSupport { zmp, contact } => write!(
                f,
                "the ZMP ({:.4}, {:.4}) m left the support polygon ({})",
                zmp[0],
                zmp[1],
                match contact {
                    [true, true] => "both feet",
                    [true, false] => "left foot",
                    _ => "right foot",
                }
            ),
        }
    }
}
