//! What the tasks track: the requested pattern, made concrete once the
//! stance is known, sampled this period, the one before and the one after.

use nalgebra::{UnitQuaternion, Vector3};

use crate::config::ConfigError;
use crate::data::Data;
use crate::kinematics::frame_placement;
use crate::reference::request::{build_reference, default_sample, ReferenceRequest};
use crate::reference::{AnyReference, Reference, ReferenceSample};
use crate::stabilizer::FootFrames;

/// The pattern, its time origin and the stance it starts from.
#[derive(Debug, Clone)]
pub(crate) struct ReferenceState {
    pub(crate) request: ReferenceRequest,
    /// The request made concrete once the stance is known.
    reference: Option<AnyReference>,
    /// Stance captured at the first step: reference of every pattern.
    pub(crate) stance: Option<ReferenceSample>,
    /// CoM height above the feet at the first step.
    pub(crate) h_com: f64,
    t0: Option<f64>,
    /// The last period's samples by the time they were taken at: a period
    /// asks again for the instants of the one before (its `prev` is the
    /// last `now`, its `now` the last `next`, when the clock's rounding
    /// gives the same bits), and the pattern is a function of time alone.
    recent: Recent,
}

/// Samples keyed by the exact bits of their time; empty slots are `None`.
type Recent = [Option<(u64, ReferenceSample)>; 3];

/// The reference this period (`now`), the one before (`prev`, only for the
/// desired ZMP's acceleration) and the one after (`next`, for the desired
/// ZMP); `ahead` is `next` with the feedforward on, `now` without.
pub(crate) struct Samples {
    pub(crate) prev: ReferenceSample,
    pub(crate) now: ReferenceSample,
    pub(crate) next: ReferenceSample,
    pub(crate) ahead: ReferenceSample,
}

impl ReferenceState {
    pub(crate) fn new() -> Self {
        ReferenceState {
            request: ReferenceRequest::Stance,
            reference: None,
            stance: None,
            h_com: 0.0,
            t0: None,
            recent: [None; 3],
        }
    }

    /// Chooses the pattern; checked now if the stance is known, else as given.
    pub(crate) fn set(&mut self, request: ReferenceRequest) -> Result<(), ConfigError> {
        let built = match &self.stance {
            Some(st) => Some(build_reference(&request, st, self.h_com)?),
            None => {
                // Check the parameters as given; the stance fills in the rest later.
                let as_given = match &request {
                    ReferenceRequest::Walk { params, .. } => ReferenceRequest::Walk {
                        params: params.clone(),
                        from_stance: false,
                    },
                    other => other.clone(),
                };
                build_reference(&as_given, &default_sample(), 0.3)?;
                None
            }
        };
        self.request = request;
        self.reference = built;
        self.t0 = None;
        self.recent = [None; 3];
        Ok(())
    }

    /// The samples at `t` (the stance captured from `data` at the first call);
    /// `prev` and `next` are sampled only when `from_reference` (the desired
    /// ZMP) or `feedforward` need them. A request set before the first step
    /// that the stance makes invalid (a walk's step width from feet the
    /// wrong way round) is refused once and replaced by the stance, rather
    /// than dropped in silence.
    pub(crate) fn samples(
        &mut self,
        t: f64,
        dt: f64,
        data: &Data,
        frames: &FootFrames,
        from_reference: bool,
        feedforward: bool,
    ) -> Result<Samples, ConfigError> {
        if self.stance.is_none() {
            self.capture_stance(data, frames);
        }
        let t0 = *self.t0.get_or_insert(t);
        let stance = self.stance.unwrap_or_else(default_sample);
        if self.reference.is_none() {
            // Checked by set_reference as given; the stance may still refuse it.
            match build_reference(&self.request, &stance, self.h_com) {
                Ok(r) => self.reference = Some(r),
                Err(e) => {
                    self.request = ReferenceRequest::Stance;
                    self.t0 = None;
                    return Err(e);
                }
            }
        }
        let ahead = feedforward || from_reference;
        let (prev, now, next) = match &self.reference {
            Some(r) => {
                let last = &self.recent;
                let mut taken: Recent = [None; 3];
                let mut at = |slot: usize, time: f64| {
                    let bits = time.to_bits();
                    let known = last.iter().flatten().find(|(b, _)| *b == bits);
                    let sample = known.map_or_else(|| r.sample(time), |(_, s)| *s);
                    taken[slot] = Some((bits, sample));
                    sample
                };
                let s = at(1, t - t0);
                let prev = if from_reference {
                    at(0, t - t0 - dt)
                } else {
                    s
                };
                let next = if ahead { at(2, t - t0 + dt) } else { s };
                self.recent = taken;
                (prev, s, next)
            }
            None => (stance, stance, stance),
        };
        Ok(Samples {
            prev,
            now,
            next,
            ahead: if feedforward { next } else { now },
        })
    }

    /// Section 2.1 defaults: the feet where they are, the CoM above the centre of
    /// the support polygon at its current height, the body upright.
    fn capture_stance(&mut self, data: &Data, frames: &FootFrames) {
        let left = frame_placement(data, frames.left, Some(frames.right));
        let com = crate::com::com(data, Some(frames.right));
        let centre = left.translation.vector * 0.5;
        let (_, _, yaw) = left.rotation.euler_angles();
        self.stance = Some(ReferenceSample {
            left_in_right: left,
            com: Vector3::new(centre.x, centre.y, com.z),
            body: UnitQuaternion::from_euler_angles(0.0, 0.0, 0.5 * yaw),
        });
        self.h_com = (com.z - centre.z).max(1e-3);
    }
}
