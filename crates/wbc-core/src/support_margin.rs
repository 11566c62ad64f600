//! The support margin: how far the robot's ZMP stays inside its support
//! polygon, the quantity Fig. 8 of section 2.2.3 is drawn about.
//!
//! The paper's margins (`crate::margins`) follow each foot's own centre of
//! pressure from its landing to its lift-off. While a foot carries only a few
//! newtons, the pads that touched first carry all of it and its centre of
//! pressure sits on their edge, whatever the robot's balance. The support
//! margin weighs each foot by its load instead (the robot's ZMP, as in
//! eq. (13)) and measures it against the convex hull of the pads of the feet
//! in contact, so a lightly loaded foot counts for what it carries.

use nalgebra::{Vector2, Vector3};

use crate::stabilizer::{FootZmp, SupportPolygon};

/// The robot's ZMP: the mean of the feet in contact's centres of pressure
/// (`in_right`, in the right-sole frame), weighted by their normal forces;
/// `None` with no foot in contact.
pub fn robot_zmp(feet: &[FootZmp; 2], in_right: &[Vector3<f64>; 2]) -> Option<Vector2<f64>> {
    let mut total = 0.0;
    let mut moment = Vector2::zeros();
    for (foot, p) in feet.iter().zip(in_right) {
        if foot.in_contact {
            total += foot.normal_force;
            moment += p.xy() * foot.normal_force;
        }
    }
    (total > 0.0 && total.is_finite()).then(|| moment / total)
}

/// Signed distance of the robot's ZMP to its support polygon's boundary,
/// now and its smallest value over the run (m, positive inside).
#[derive(Clone, Copy, Debug, Default)]
pub struct SupportMargin {
    current: Option<f64>,
    min: Option<f64>,
}

impl SupportMargin {
    /// One sample: the ZMP against the polygon; no ZMP, no polygon or a
    /// non-finite distance leave the margin unknown for this sample.
    pub fn update(&mut self, polygon: &SupportPolygon, zmp: Option<Vector2<f64>>) {
        self.current = zmp
            .and_then(|z| polygon.margin(&z))
            .filter(|m| m.is_finite());
        if let Some(m) = self.current {
            self.min = Some(self.min.map_or(m, |old| old.min(m)));
        }
    }

    /// The margin at the last sample; `None` without support.
    pub fn current(&self) -> Option<f64> {
        self.current
    }

    /// The smallest margin since construction or [`Self::reset`].
    pub fn min(&self) -> Option<f64> {
        self.min
    }

    /// Forgets everything.
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn foot(force: f64, in_contact: bool) -> FootZmp {
        FootZmp {
            zmp: Vector2::zeros(),
            normal_force: force,
            in_contact,
        }
    }

    fn square(cx: f64, half: f64) -> SupportPolygon {
        SupportPolygon::from_points(&[
            Vector2::new(cx - half, -half),
            Vector2::new(cx + half, -half),
            Vector2::new(cx + half, half),
            Vector2::new(cx - half, half),
        ])
    }

    #[test]
    fn robot_zmp_weighs_the_feet_in_contact_by_their_load() {
        let at = [Vector3::new(0.0, 0.1, 0.0), Vector3::new(0.0, 0.0, 0.0)];
        let z = robot_zmp(&[foot(10.0, true), foot(30.0, true)], &at);
        assert!((z.unwrap() - Vector2::new(0.0, 0.025)).norm() < 1e-15);
        // A foot below the contact threshold carries no weight in it.
        let z = robot_zmp(&[foot(3.0, false), foot(30.0, true)], &at);
        assert_eq!(z, Some(Vector2::zeros()));
        assert_eq!(robot_zmp(&[foot(3.0, false), foot(0.0, false)], &at), None);
    }

    #[test]
    fn margin_inside_outside_and_its_minimum() {
        let mut m = SupportMargin::default();
        let poly = square(0.0, 0.02);
        m.update(&poly, Some(Vector2::new(0.005, 0.0)));
        assert!((m.current().unwrap() - 0.015).abs() < 1e-15);
        m.update(&poly, Some(Vector2::new(0.03, 0.0)));
        assert!((m.current().unwrap() + 0.01).abs() < 1e-15);
        m.update(&poly, Some(Vector2::zeros()));
        assert!((m.current().unwrap() - 0.02).abs() < 1e-15);
        assert!((m.min().unwrap() + 0.01).abs() < 1e-15);
        // No support: unknown now, the minimum stays.
        m.update(&SupportPolygon::default(), Some(Vector2::zeros()));
        assert_eq!(m.current(), None);
        assert!((m.min().unwrap() + 0.01).abs() < 1e-15);
        m.update(&poly, Some(Vector2::new(f64::NAN, 0.0)));
        assert_eq!(m.current(), None);
        m.reset();
        assert_eq!(m.min(), None);
    }
}
